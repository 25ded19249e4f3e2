// Generalized ICP written out (rather than pcl::GeneralizedIterativeClosestPoint) so that the
// GICP_6P search can rotate the source normals by the current estimate in every iteration.
//
// Per outer iteration: transform the source by the estimate T; pair every source point with its
// nearest target point (xyz, or 6D point + scale * normal with the normal rotated by T) within
// the gate; then minimise sum_i r_i^T M_i r_i, r_i = q_i - T p_i, M_i = (C_t + R C_s R^T)^-1,
// over T by Levenberg-Marquardt on the left perturbation T <- [exp(w) | v] T (a minimal
// 6-vector). By default M_i is recomputed at every step's rotation (mahalanobis_per_step, the
// behaviour before issue 19); without it M_i is fixed per outer iteration, as Segal et al. and
// PCL's GICP do, about twice as fast but a different path (docs/registration.md). The target's k-d trees and covariances come from a
// GicpTarget, built once per target; the source's covariances once per registration.
// Sums run over fixed blocks in a fixed order, so the result does not depend on the thread count.
#include "taskgrasp/registration/gicp.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "gicp_target.hpp"
#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/threads.hpp"

namespace taskgrasp::registration {

Method method_from_string(const std::string& name) {
    Method m{};
    if (enum_from_name(kMethodNames, name, m)) return m;
    throw UnknownName("unknown registration method '" + name + "'; known: " +
                      enum_name_list(kMethodNames));
}

void GicpParams::validate() const {
    auto fail = [](const std::string& what) { throw InvalidInput("GICP parameters: " + what); };
    if (max_iterations < 1) fail("max_iterations = " + std::to_string(max_iterations) + "; must be >= 1");
    if (!(max_correspondence_distance > 0.0) || !std::isfinite(max_correspondence_distance)) {
        fail("max_correspondence_distance must be finite and > 0 m");
    }
    if (!(transformation_epsilon >= 0.0) || !std::isfinite(transformation_epsilon)) {
        fail("transformation_epsilon must be finite and >= 0");
    }
    if (!(fitness_epsilon >= 0.0) || !std::isfinite(fitness_epsilon)) {
        fail("fitness_epsilon must be finite and >= 0");
    }
    if (!(normal_scale >= 0.0) || !std::isfinite(normal_scale)) {
        fail("normal_scale must be finite and >= 0");
    }
    if (covariance_k < 3) fail("covariance_k = " + std::to_string(covariance_k) + "; must be >= 3");
    if (!(covariance_epsilon > 0.0 && covariance_epsilon <= 1.0)) {
        fail("covariance_epsilon must be in (0, 1]");
    }
    if (max_inner_iterations < 1) fail("max_inner_iterations must be >= 1");
    if (min_points < 3) fail("min_points must be >= 3");
    if (min_correspondences < 3) fail("min_correspondences must be >= 3");
    if (threads < 0) fail("threads must be >= 0 (0: automatic)");
    trust.validate();
}

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
constexpr int kBlock = 256;  // points per partial sum (fixed: results independent of threads)

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
    Eigen::Matrix3d S;
    S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return S;
}

/// [exp(w) | v] o T for the 6-vector (w, v).
Pose apply_increment(const Vector6d& delta, const Pose& T) {
    Pose D = Pose::Identity();
    const Eigen::Vector3d w = delta.head<3>();
    const double angle = w.norm();
    if (angle > 0.0) D.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
    D.translation() = delta.tail<3>();
    Pose out = D * T;
    // Re-orthonormalise so that thousands of compositions stay rigid.
    const Eigen::Quaterniond q(out.linear());
    out.linear() = q.normalized().toRotationMatrix();
    return out;
}

/// One correspondence: source point, target point and the Mahalanobis matrix of the pair.
struct Pair {
    int source;
    int target;
    Eigen::Matrix3d M;
};

/// The weight of pair pr at the source rotation R: the target's axis and the source's, rotated.
detail::PlanePairWeight pair_weight(const detail::PlaneCovariances& cov_s, const detail::PlaneCovariances& cov_t,
                                    const Pair& pr, const Eigen::Matrix3d& R) {
    return {cov_t.axes[static_cast<std::size_t>(pr.target)], R * cov_s.axes[static_cast<std::size_t>(pr.source)],
            cov_t.eps};
}

/// Sum over the pairs in fixed blocks, added in block order (thread-count independent).
template <class Acc, class Fn>
Acc block_sum(int n, int threads, const Acc& zero, Fn&& term) {
    const int blocks = (n + kBlock - 1) / kBlock;
    std::vector<Acc> partial(static_cast<std::size_t>(blocks), zero);
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int blk = 0; blk < blocks; ++blk) {
        Acc acc = zero;
        const int end = std::min(n, (blk + 1) * kBlock);
        for (int k = blk * kBlock; k < end; ++k) term(k, acc);
        partial[static_cast<std::size_t>(blk)] = acc;
    }
    Acc total = zero;
    for (const auto& p : partial) total += p;
    return total;
}

struct System {
    Matrix6d H = Matrix6d::Zero();
    Vector6d b = Vector6d::Zero();
    double cost = 0.0;
    System& operator+=(const System& o) {
        H += o.H;
        b += o.b;
        cost += o.cost;
        return *this;
    }
};

class Problem {
   public:
    /// With `refresh`, every linearisation and cost recomputes the pairs' Mahalanobis matrices
    /// at its rotation (GicpParams::mahalanobis_per_step); otherwise they stay as the outer
    /// iteration set them.
    Problem(const PointCloud& source, const PointCloud& target, const detail::PlaneCovariances& cov_s,
            const detail::PlaneCovariances& cov_t, bool refresh, int threads)
        : source_(source), target_(target), cov_s_(cov_s), cov_t_(cov_t), refresh_(refresh), threads_(threads) {}

    /// The pair's weight (C_t + R C_s R^T)^-1 at rotation R, in closed form (plane_weight.hpp).
    detail::PlanePairWeight weight(const Pair& pr, const Eigen::Matrix3d& R) const {
        return pair_weight(cov_s_, cov_t_, pr, R);
    }

    Eigen::Matrix3d mahalanobis(const Pair& pr, const Eigen::Matrix3d& R) const {
        if (!refresh_) return pr.M;
        return weight(pr, R).matrix();
    }

    double cost(const std::vector<Pair>& pairs, const Pose& T) const {
        return block_sum(static_cast<int>(pairs.size()), threads_, 0.0, [&](int k, double& acc) {
            const Pair& pr = pairs[static_cast<std::size_t>(k)];
            const Eigen::Vector3d r = residual(pr, T);
            acc += refresh_ ? weight(pr, T.linear()).quadratic(r) : r.dot(pr.M * r);
        });
    }

    /// The Gauss-Newton system at T (J of r(w, v) ~ r + [p]x w - v).
    System linearise(const std::vector<Pair>& pairs, const Pose& T) const {
        return block_sum(static_cast<int>(pairs.size()), threads_, System{}, [&](int k, System& acc) {
            const Pair& pr = pairs[static_cast<std::size_t>(k)];
            const Eigen::Vector3d p = T * Eigen::Vector3d(source_.points.row(pr.source).transpose());
            const Eigen::Vector3d r = target_.points.row(pr.target).transpose() - p;
            const Eigen::Matrix3d M = mahalanobis(pr, T.linear());
            const Eigen::Vector3d Mr = M * r;
            acc.cost += r.dot(Mr);
            // J = [ [p]x | -I ]: J^T M J and J^T M r written out in 3x3 blocks.
            const Eigen::Matrix3d S = skew(p);
            const Eigen::Matrix3d StM = S.transpose() * M;
            acc.H.topLeftCorner<3, 3>().noalias() += StM * S;
            acc.H.topRightCorner<3, 3>().noalias() -= StM;
            acc.H.bottomRightCorner<3, 3>() += M;
            acc.b.head<3>().noalias() += S.transpose() * Mr;
            acc.b.tail<3>() -= Mr;
        });
    }

    /// Levenberg-Marquardt on fixed pairs from T; returns the improved pose.
    Pose optimise(const std::vector<Pair>& pairs, Pose T, int max_steps, double step_eps2,
                  bool planar) const {
        double lambda = 1e-6;
        for (int step = 0; step < max_steps; ++step) {
            System sys = linearise(pairs, T);
            Matrix6d H = sys.H.selfadjointView<Eigen::Upper>();
            Vector6d b = sys.b;
            if (planar) {
                // Only yaw (w_z) and the horizontal translation (v_x, v_y) move: pin the others.
                for (const int k : {0, 1, 5}) {
                    H.row(k).setZero();
                    H.col(k).setZero();
                    H(k, k) = 1.0;
                    b(k) = 0.0;
                }
            }
            bool accepted = false;
            Vector6d delta = Vector6d::Zero();
            for (int attempt = 0; attempt < 12 && !accepted; ++attempt) {
                Matrix6d A = H;
                A.diagonal() += lambda * H.diagonal().cwiseMax(1e-12);
                delta = A.ldlt().solve(-b);
                if (!delta.allFinite()) {
                    lambda *= 10.0;
                    continue;
                }
                const Pose T_try = apply_increment(delta, T);
                if (cost(pairs, T_try) <= sys.cost) {
                    T = T_try;
                    accepted = true;
                    lambda = std::max(lambda * 0.1, 1e-9);
                } else {
                    lambda *= 10.0;
                }
            }
            if (!accepted) break;  // no descent from here: a minimum for these pairs
            if (delta.head<3>().squaredNorm() <= step_eps2 && delta.tail<3>().squaredNorm() <= step_eps2) break;
        }
        return T;
    }

   private:
    Eigen::Vector3d residual(const Pair& pr, const Pose& T) const {
        return target_.points.row(pr.target).transpose() -
               T * Eigen::Vector3d(source_.points.row(pr.source).transpose());
    }

    const PointCloud& source_;
    const PointCloud& target_;
    const detail::PlaneCovariances& cov_s_;
    const detail::PlaneCovariances& cov_t_;
    bool refresh_;
    int threads_;
};

/// Nearest target feature of every source point, re-using last iteration's answer where that
/// is provably still the answer: a search at query q0 found the nearest feature at distance a
/// and the second nearest at b (both within the search radius Rb, else Rb); for a query q with
/// |q - q0| = delta, the nearest is still the same when a + 2 delta < b (triangle inequality),
/// and with none found it is still none within d_max while delta < Rb - d_max. So the result is
/// exactly that of a full search, and in the late iterations, when the estimate creeps by
/// micrometres, almost no point is searched again.
template <int D>
class Correspondences {
   public:
    Correspondences(const detail::NnIndex<D>& index, int n, double radius)
        : index_(index), radius_(radius), q0_(static_cast<std::size_t>(D) * n),
          a_(static_cast<std::size_t>(n)), b_(static_cast<std::size_t>(n)),
          match_(static_cast<std::size_t>(n), -1), searched_(static_cast<std::size_t>(n), 0),
          fresh_(static_cast<std::size_t>(n), 0) {}

    /// Point i's query is q (D values): its nearest target index (-1: none within the radius)
    /// and the squared feature distance to it. Thread-safe for distinct i.
    int find(int i, const double* q, double gate, double& d2) {
        const auto u = static_cast<std::size_t>(i);
        double* q0 = q0_.data() + static_cast<std::size_t>(D) * u;
        fresh_[u] = 0;
        if (searched_[u]) {
            const double delta = std::sqrt(detail::NnIndex<D>::squared_distance(q, q0));
            const int j = match_[u];
            // The 1e-6 margin covers the float rounding of the stored distances.
            const bool same = j < 0 ? delta + 1e-6 < radius_ - gate : a_[u] + 2.0 * delta + 1e-6 < b_[u];
            if (same) {
                d2 = j < 0 ? 0.0 : detail::NnIndex<D>::squared_distance(q, index_.feature(static_cast<std::size_t>(j)));
                return j;
            }
        }
        double d2a = 0.0, d2b = 0.0;
        const int j = index_.nearest_two(q, radius_ * radius_, d2a, d2b);
        std::copy(q, q + D, q0);
        a_[u] = std::sqrt(d2a);
        b_[u] = std::sqrt(d2b);
        match_[u] = j;
        searched_[u] = 1;
        fresh_[u] = 1;
        d2 = j < 0 ? 0.0 : detail::NnIndex<D>::squared_distance(q, index_.feature(static_cast<std::size_t>(j)));
        return j;
    }

    /// Points searched afresh by the last find() of each (the others re-used their answer).
    std::size_t fresh() const { return static_cast<std::size_t>(std::count(fresh_.begin(), fresh_.end(), 1)); }

   private:
    const detail::NnIndex<D>& index_;
    double radius_;
    std::vector<double> q0_, a_, b_;
    std::vector<int> match_;
    std::vector<char> searched_, fresh_;
};

}  // namespace

RegistrationResult register_scans(const PointCloud& source, const PointCloud& target,
                                  const GicpParams& params, const Pose& T_target_source_initial) {
    params.validate();
    const bool six_d = params.method == Method::kGicp6P;
    source.validate("register_scans source", six_d);
    target.validate("register_scans target", six_d);
    return register_scans(source, GicpTarget(target, params), params, T_target_source_initial);
}

RegistrationResult register_scans(const PointCloud& source, const GicpTarget& target_prepared,
                                  const GicpParams& params, const Pose& T_target_source_initial) {
    params.validate();
    const bool six_d = params.method == Method::kGicp6P;
    source.validate("register_scans source", six_d);
    target_prepared.check_compatible(params);
    const GicpTarget::Impl& tgt = target_prepared.impl();
    const PointCloud& target = tgt.cloud;
    const Pose T0 = pose_from_matrix(T_target_source_initial.matrix(), "register_scans initial guess");
    const int threads = resolve_threads(params.threads);

    RegistrationResult result;
    result.T_target_source = T0;
    result.fitness = std::numeric_limits<double>::infinity();
    const auto min_points = static_cast<std::size_t>(params.min_points);
    if (source.size() < min_points || target.size() < min_points) {
        result.reason = "too few points (source " + std::to_string(source.size()) + ", target " +
                        std::to_string(target.size()) + "; min_points = " +
                        std::to_string(params.min_points) + "): registration not attempted";
        result.quality = detail::assess(source, tgt, {}, result, params, false, threads);
        return result;
    }

    // The source's covariances, once per registration (its k-d tree serves nothing else).
    const detail::NnIndex<3> src_xyz(detail::xyz_features(source));
    const auto cov_s = detail::plane_covariances(source, src_xyz, params.covariance_k,
                                                 params.covariance_epsilon, threads);
    const Problem problem(source, target, cov_s, tgt.covariances, params.mahalanobis_per_step, threads);

    const int n = static_cast<int>(source.size());
    const double d_max2 = params.max_correspondence_distance * params.max_correspondence_distance;
    const bool feature_gate = six_d && params.gate == Gate::kFeature;
    // The search bound: a pair is kept only when its gated distance is <= d_max, and the 6D
    // distance is never below the xyz one, so only the 6D search with the xyz gate is unbounded.
    // The search radius: 6D with the xyz gate is unbounded (the 6D distance of a pair within
    // d_max in xyz can be anything); otherwise a quarter beyond d_max, the slack that lets a
    // point without a partner skip the search while the estimate moves less than that.
    const double radius = (six_d && !feature_gate) ? std::numeric_limits<double>::infinity()
                                                   : 1.25 * params.max_correspondence_distance;
    std::vector<int> match(static_cast<std::size_t>(n), -1);
    std::vector<double> match_d2(static_cast<std::size_t>(n));
    std::vector<double> feature_d2(static_cast<std::size_t>(n));
    std::vector<Pair> pairs;
    pairs.reserve(static_cast<std::size_t>(n));
    const double s = params.normal_scale;
    Correspondences<3> search3(*tgt.xyz, six_d ? 0 : n, radius);
    std::unique_ptr<Correspondences<6>> search6;
    if (six_d) search6 = std::make_unique<Correspondences<6>>(*tgt.six, n, radius);

    const auto finish = [&](RegistrationResult& r) -> RegistrationResult& {
        r.quality = detail::assess(source, tgt, cov_s, r, params, true, threads);
        return r;
    };
    Pose T = T0;
    double prev_fitness = 0.0;
    bool have_step = false;
    Pose last_step = Pose::Identity();
    for (int iter = 0;; ++iter) {
        // Correspondences at T (GICP_6P: the normal rotated by T, too).
        const Eigen::Matrix3d R = T.linear();
#pragma omp parallel for num_threads(threads) schedule(static)
        for (int i = 0; i < n; ++i) {
            const Eigen::Vector3d p = T * Eigen::Vector3d(source.points.row(i).transpose());
            double q[6] = {p.x(), p.y(), p.z(), 0.0, 0.0, 0.0};
            double d2 = 0.0;
            int j = -1;
            if (six_d) {
                const Eigen::Vector3d nr = s * (R * Eigen::Vector3d(source.normals.row(i).transpose()));
                q[3] = nr.x();
                q[4] = nr.y();
                q[5] = nr.z();
                j = search6->find(i, q, params.max_correspondence_distance, d2);
            } else {
                j = search3.find(i, q, params.max_correspondence_distance, d2);
            }
            match[static_cast<std::size_t>(i)] = j;
            feature_d2[static_cast<std::size_t>(i)] = d2;
            if (j >= 0) match_d2[static_cast<std::size_t>(i)] = (target.points.row(j).transpose() - p).squaredNorm();
        }
        pairs.clear();
        double sum_d2 = 0.0;
        for (int i = 0; i < n; ++i) {
            const int j = match[static_cast<std::size_t>(i)];
            if (j < 0 || match_d2[static_cast<std::size_t>(i)] > d_max2) continue;
            if (feature_gate && feature_d2[static_cast<std::size_t>(i)] > d_max2) continue;
            pairs.push_back({i, j, Eigen::Matrix3d::Zero()});
            sum_d2 += match_d2[static_cast<std::size_t>(i)];
        }
        // Mahalanobis matrices of the pairs at T, fixed for this outer iteration (with
        // mahalanobis_per_step the Problem computes them at every trial instead).
        const int np = params.mahalanobis_per_step ? 0 : static_cast<int>(pairs.size());
#pragma omp parallel for num_threads(threads) schedule(static)
        for (int k = 0; k < np; ++k) {
            Pair& pr = pairs[static_cast<std::size_t>(k)];
            pr.M = pair_weight(cov_s, tgt.covariances, pr, R).matrix();
        }
        result.T_target_source = T;
        result.iterations = iter;
        result.correspondences = pairs.size();
        result.fitness = pairs.empty() ? std::numeric_limits<double>::infinity()
                                       : sum_d2 / static_cast<double>(pairs.size());
        if (pairs.size() < static_cast<std::size_t>(params.min_correspondences)) {
            result.converged = false;
            result.reason = "too few correspondences within " +
                            std::to_string(params.max_correspondence_distance) + " m (" +
                            std::to_string(pairs.size()) + " < min_correspondences = " +
                            std::to_string(params.min_correspondences) + ") after " +
                            std::to_string(iter) + " iterations";
            return finish(result);
        }
        if (have_step) {
            const double t2 = last_step.translation().squaredNorm();
            const double cos_angle = 0.5 * (last_step.linear().trace() - 1.0);
            if (t2 <= params.transformation_epsilon && cos_angle >= 1.0 - params.transformation_epsilon) {
                result.converged = true;
                result.reason = "converged: pose increment below transformation_epsilon";
                return finish(result);
            }
            const double change = std::abs(result.fitness - prev_fitness);
            if (prev_fitness > 0.0 ? change < params.fitness_epsilon * prev_fitness : change == 0.0) {
                result.converged = true;
                result.reason = "converged: relative fitness change below fitness_epsilon";
                return finish(result);
            }
        }
        if (iter >= params.max_iterations) {
            result.converged = false;
            result.reason = "not converged: reached max_iterations = " +
                            std::to_string(params.max_iterations) +
                            " before the transformation or fitness epsilon was met";
            return finish(result);
        }
        prev_fitness = result.fitness;
        // Inner steps stop once below 1 um / 1 urad (or a hundredth of the outer epsilon, if
        // that is larger): the outer test then sees the increments of the correspondences.
        const Pose T_new = problem.optimise(pairs, T, params.max_inner_iterations,
                                            std::max(1e-12, 1e-2 * params.transformation_epsilon),
                                            params.planar);
        last_step = T_new * T.inverse();
        have_step = true;
        T = T_new;
    }
}

}  // namespace taskgrasp::registration
