#include "taskgrasp/planning/base_poses.hpp"


#include <algorithm>
#include <cmath>
#include <numeric>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/random.hpp"
#include "taskgrasp/core/threads.hpp"
#include "taskgrasp/planning/arm_checker.hpp"

namespace taskgrasp::planning {

namespace {

constexpr double kTwoPi = 6.283185307179586;

void check_seed(const robot::IkSolver& ik, const Eigen::VectorXd& q_seed) {
    ik.model().check_configuration(q_seed, "base-pose IK seed");
}

}  // namespace

mapping::WorldBox BaseFootprint::box(const Pose& T_W_B) const {
    Eigen::Vector2d lo = polygon.front(), hi = polygon.front();
    for (const auto& p : polygon) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    mapping::WorldBox b;
    b.T_W_B = T_W_B * Eigen::Translation3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()),
                                           0.5 * (floor_clearance + height));
    b.size = Eigen::Vector3d(hi.x() - lo.x(), hi.y() - lo.y(), height - floor_clearance);
    return b;
}

double BaseFootprint::circumradius() const {
    double r = 0.0;
    for (const auto& p : polygon) r = std::max(r, p.norm());
    return r;
}

void check_footprint(const BaseFootprint& fp) {
    if (fp.polygon.size() < 3) throw InvalidInput("base footprint: at least 3 vertices (x, y in B, m) expected");
    for (const auto& p : fp.polygon) {
        if (!p.allFinite()) throw InvalidInput("base footprint: vertices must be finite");
    }
    if (!(fp.height > 0) || !std::isfinite(fp.height) || !(fp.floor_clearance >= 0) || !(fp.floor_clearance < fp.height)) {
        throw InvalidInput("base footprint: height > 0 and 0 <= floor_clearance < height expected (m)");
    }
}

Pose planar_pose(double x, double y, double yaw) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw)) {
        throw InvalidInput("planar base pose: x, y, yaw must be finite");
    }
    Pose T = Pose::Identity();
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, 0.0);
    return T;
}

Eigen::Vector3d planar_xyyaw(const Pose& T_W_B) {
    const Eigen::Vector3d x = T_W_B.linear().col(0);
    return {T_W_B.translation().x(), T_W_B.translation().y(), std::atan2(x.y(), x.x())};
}

bool base_pose_free(const mapping::WorldOctree& world, const BaseFootprint& fp, const Pose& T_W_B) {
    check_footprint(fp);
    return world.is_box_free(fp.box(T_W_B));
}

double modelling_circle_radius(double d_A, double z_A, double z_view) {
    const double dz = z_view - z_A;
    const double r2 = d_A * d_A - dz * dz;
    return r2 < 0 ? -1.0 : std::sqrt(r2);
}

std::vector<ModellingBasePose> modelling_base_poses(const robot::IkSolver& ik, const std::vector<Pose>& views_W,
                                                    const Eigen::Vector3d& box_center_W,
                                                    const mapping::WorldOctree* world, const BaseFootprint& footprint,
                                                    const Eigen::VectorXd& q_seed, const ModellingBaseParams& params,
                                                    std::uint64_t seed, BaseSampleStats* stats) {
    if (params.samples_per_view < 1 || params.keep_per_view < 0) {
        throw InvalidInput("modelling base poses: samples_per_view >= 1 and keep_per_view >= 0 expected");
    }
    if (!box_center_W.allFinite()) throw InvalidInput("modelling base poses: box centre must be finite");
    check_seed(ik, q_seed);
    if (world) check_footprint(footprint);
    BaseSampleStats st;
    std::vector<ModellingBasePose> out;
    // A (the chain's first joint) in B: its offset from B's origin, and its height.
    const Eigen::Vector3d A_B = ik.reach_origin();
    const double d_A = ik.reach_bound();
    for (std::size_t v = 0; v < views_W.size(); ++v) {
        robot::require_rigid(views_W[v], "view pose T_W_E[" + std::to_string(v) + "]");
        const Eigen::Vector3d E = views_W[v].translation();
        const double r_A = modelling_circle_radius(d_A, A_B.z(), E.z());
        int kept_here = 0;
        const std::uint64_t s = derive_seed(seed, v);
        for (int k = 0; k < params.samples_per_view; ++k) {
            ++st.sampled;
            if (r_A < 0) {
                ++st.out_of_reach;
                continue;
            }
            const double rho = r_A * std::sqrt(uniform01(s, 2 * k));
            const double phi = kTwoPi * uniform01(s, 2 * k + 1);
            const Eigen::Vector2d a(E.x() + rho * std::cos(phi), E.y() + rho * std::sin(phi));
            const double yaw = std::atan2(box_center_W.y() - a.y(), box_center_W.x() - a.x());
            const Eigen::Rotation2Dd R(yaw);
            const Eigen::Vector2d b = a - R * A_B.head<2>();
            const Pose T_W_B = planar_pose(b.x(), b.y(), yaw);
            if (world && !base_pose_free(*world, footprint, T_W_B)) {
                ++st.not_free;
                continue;
            }
            const robot::IkResult r = ik.solve(T_W_B.inverse() * views_W[v], q_seed, derive_seed(s, 1000 + k));
            if (!r.success) {
                ++st.ik_failed;
                continue;
            }
            ++st.kept;
            out.push_back({static_cast<int>(v), T_W_B, r.q});
            if (params.keep_per_view > 0 && ++kept_here >= params.keep_per_view) {
                // The remaining draws of this view are not made; count them as not sampled.
                break;
            }
        }
    }
    if (stats) *stats = st;
    return out;
}

std::vector<Pose> sample_grasp_base_poses(const Eigen::Vector3d& object_W, const GraspBaseParams& params,
                                          std::uint64_t seed, const mapping::WorldOctree* world,
                                          const BaseFootprint* footprint, BaseSampleStats* stats) {
    if (params.samples < 1 || !(params.inner_radius >= 0) || !(params.outer_radius > params.inner_radius) ||
        !std::isfinite(params.outer_radius)) {
        throw InvalidInput("grasp base poses: samples >= 1 and 0 <= inner_radius < outer_radius (m) expected");
    }
    if (!object_W.allFinite()) throw InvalidInput("grasp base poses: object position must be finite");
    if (world && !footprint) throw InvalidInput("grasp base poses: a footprint is needed to test freedom in W");
    if (footprint) check_footprint(*footprint);
    BaseSampleStats st;
    std::vector<Pose> out;
    const double r0 = params.inner_radius, r1 = params.outer_radius;
    for (int k = 0; k < params.samples; ++k) {
        ++st.sampled;
        const double u = uniform01(seed, 2 * k), w = uniform01(seed, 2 * k + 1);
        const double rho = std::sqrt(r0 * r0 + u * (r1 * r1 - r0 * r0));
        const double phi = kTwoPi * w;
        const double x = object_W.x() + rho * std::cos(phi), y = object_W.y() + rho * std::sin(phi);
        const Pose T_W_B = planar_pose(x, y, std::atan2(object_W.y() - y, object_W.x() - x));
        if (world && !base_pose_free(*world, *footprint, T_W_B)) {
            ++st.not_free;
            continue;
        }
        ++st.kept;
        out.push_back(T_W_B);
    }
    if (stats) *stats = st;
    return out;
}

bool grasp_reachable(const robot::IkSolver& ik, const Pose& T_W_B, const GraspPair& grasp,
                     const Eigen::VectorXd& q_seed, const ReachParams& params, std::uint64_t seed,
                     Eigen::VectorXd* q_pregrasp, const ArmChecker* checker) {
    const Pose T_B_W = T_W_B.inverse();
    const Pose Gp = T_B_W * grasp.T_W_Gp, Gf = T_B_W * grasp.T_W_Gf;
    // Cheap reject: both ends must be within the chain's reach.
    const double reach = ik.reach_bound() + ik.params().position_tolerance;
    if ((Gp.translation() - ik.reach_origin()).norm() > reach || (Gf.translation() - ik.reach_origin()).norm() > reach) {
        return false;
    }
    for (int t = 0; t < std::max(1, params.pregrasp_tries); ++t) {
        const robot::IkResult r = ik.solve(Gp, q_seed, derive_seed(seed, t), params.ik_attempts);
        if (!r.success) {
            if (r.status == robot::IkStatus::kOutOfReach) return false;
            continue;
        }
        // Another G_p solution may put the elbow elsewhere: an invalid one is one try spent.
        if (checker && !checker->valid(checker->arm(r.q))) continue;
        const CartesianPath line = cartesian_path(ik, r.q, Gf, params.line);
        bool valid = line.success;
        for (std::size_t k = 1; valid && checker && k < line.q.size(); ++k) valid = checker->valid(checker->arm(line.q[k]));
        if (valid) {
            if (q_pregrasp) *q_pregrasp = r.q;
            return true;
        }
    }
    return false;
}

namespace {

/// Reach of one grasp shifted by `offset` (W), seeded with a nearby solution.
bool shifted_reachable(const robot::IkSolver& ik, const Pose& T_W_B, const GraspPair& g, const Eigen::Vector3d& offset,
                       const Eigen::VectorXd& q_seed, const ReachParams& params, std::uint64_t seed) {
    GraspPair s = g;
    s.T_W_Gp.translation() += offset;
    s.T_W_Gf.translation() += offset;
    return grasp_reachable(ik, T_W_B, s, q_seed, params, seed);
}

}  // namespace

std::vector<RankedBase> rank_grasp_base_poses(const robot::IkSolver& ik, const std::vector<Pose>& bases_W,
                                              const std::vector<GraspPair>& grasps, const Eigen::VectorXd& q_seed,
                                              const ReachParams& params,
                                              const std::vector<Eigen::Vector3d>* clone_offsets_W,
                                              std::uint64_t seed, int threads,
                                              const std::vector<const ArmChecker*>* checkers) {
    if (grasps.empty()) throw InvalidInput("rank base poses: the grasp list is empty (at least one grasp expected)");
    if (bases_W.empty()) throw InvalidInput("rank base poses: no base poses to rank");
    check_seed(ik, q_seed);
    for (std::size_t i = 0; i < bases_W.size(); ++i) robot::require_rigid(bases_W[i], "base pose T_W_B[" + std::to_string(i) + "]");
    for (std::size_t i = 0; i < grasps.size(); ++i) {
        robot::require_rigid(grasps[i].T_W_Gp, "grasp T_W_Gp[" + std::to_string(i) + "]");
        robot::require_rigid(grasps[i].T_W_Gf, "grasp T_W_Gf[" + std::to_string(i) + "]");
    }
    if (clone_offsets_W) {
        for (const auto& o : *clone_offsets_W) {
            if (!o.allFinite()) throw InvalidInput("rank base poses: clone offsets must be finite");
        }
    }
    if (checkers) {
        if (checkers->size() != bases_W.size()) {
            throw InvalidInput("rank base poses: " + std::to_string(checkers->size()) + " arm checkers for " +
                               std::to_string(bases_W.size()) + " base poses (one per base pose expected)");
        }
        for (std::size_t i = 0; i < bases_W.size(); ++i) {
            const ArmChecker* c = (*checkers)[i];
            if (c == nullptr) throw InvalidInput("rank base poses: arm checker " + std::to_string(i) + " is missing");
            if (!c->T_W_B().isApprox(bases_W[i], 1e-9)) {
                throw InvalidInput("rank base poses: arm checker " + std::to_string(i) +
                                   " is placed at another base pose than T_W_B[" + std::to_string(i) + "]");
            }
        }
    }
    const int n = static_cast<int>(bases_W.size());
    std::vector<RankedBase> out(n);
    ReachParams local = params;  // clones: one local IK attempt from the grasp's G_p solution
    local.pregrasp_tries = 1;
    local.ik_attempts = 1;
    const int nt = resolve_threads(threads);
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt)
    for (int b = 0; b < n; ++b) {
        RankedBase& r = out[b];
        r.sample = b;
        r.T_W_B = bases_W[b];
        const std::uint64_t sb = derive_seed(seed, b);
        if (clone_offsets_W) r.clones_reaching.assign(grasps.size(), 0);
        for (std::size_t g = 0; g < grasps.size(); ++g) {
            Eigen::VectorXd q_pre;
            const std::uint64_t sg = derive_seed(sb, g);
            if (grasp_reachable(ik, r.T_W_B, grasps[g], q_seed, params, sg, &q_pre, checkers ? (*checkers)[b] : nullptr)) {
                ++r.rank;
                r.reachable.push_back(static_cast<int>(g));
            } else {
                continue;  // clones of a grasp the base does not reach are not counted
            }
            if (!clone_offsets_W) continue;
            int count = 0;
            for (std::size_t c = 0; c < clone_offsets_W->size(); ++c) {
                count += shifted_reachable(ik, r.T_W_B, grasps[g], (*clone_offsets_W)[c], q_pre, local,
                                           derive_seed(sg, 1 + c))
                             ? 1
                             : 0;
            }
            r.clones_reaching[g] = count;
        }
        if (clone_offsets_W) r.reservoir_rank = std::accumulate(r.clones_reaching.begin(), r.clones_reaching.end(), 0);
    }
    std::stable_sort(out.begin(), out.end(), [&](const RankedBase& a, const RankedBase& b) {
        if (clone_offsets_W && a.reservoir_rank != b.reservoir_rank) return a.reservoir_rank > b.reservoir_rank;
        return a.rank > b.rank;
    });
    return out;
}

}  // namespace taskgrasp::planning
