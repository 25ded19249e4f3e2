// The quality report of a registration (quality.hpp): inliers at the result, their RMS
// distance, and the information GICP's cost holds about the base's degrees of freedom.
//
// Information: with r_i = q_i - (R p_i + t) and M_i = (C_t + R C_s R^T)^-1 (GICP's own
// weights), a small motion d = (x, y, yaw x radius) of the source about the vertical through the
// inliers' centroid c changes r_i by -J_i d, J_i = [e_x | e_y | e_z x (p_i - c) / radius]; the
// cost's Hessian in d is sum J_i^T M_i J_i. Divided by the inliers and by one agreeing pair's
// information along its normal (1 / (2 eps): both plane covariances have eps there), an
// eigenvalue near 1 means "pinned as by a face square to it", near eps / (1 + eps) ~ 0 "free"
// (a plane slides in itself, a cylinder turns about its axis).
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <string>

#include "gicp_target.hpp"
#include "taskgrasp/core/error.hpp"

namespace taskgrasp::registration {

void TrustParams::validate() const {
    auto fail = [](const std::string& what) { throw InvalidInput("registration trust parameters: " + what); };
    if (!(inlier_distance > 0.0) || !std::isfinite(inlier_distance)) fail("inlier_distance must be finite and > 0 m");
    if (!(min_overlap >= 0.0 && min_overlap <= 1.0)) fail("min_overlap must be in [0, 1]");
    if (!(max_rmse > 0.0) || !std::isfinite(max_rmse)) fail("max_rmse must be finite and > 0 m");
    if (!(max_condition >= 1.0) || std::isnan(max_condition)) fail("max_condition must be >= 1");
}

namespace detail {

RegistrationQuality assess(const PointCloud& source, const GicpTarget::Impl& target,
                           const PlaneCovariances& source_covariances,
                           const RegistrationResult& result, const GicpParams& params, bool attempted,
                           int threads) {
    RegistrationQuality q;
    if (!attempted) {
        q.trust = Trust::kUntrusted;
        q.reason = TrustReason::kTooFewPoints;
        q.condition = std::numeric_limits<double>::infinity();
        return q;
    }
    const TrustParams& tp = params.trust;
    const Pose& T = result.T_target_source;
    const Eigen::Matrix3d R = T.linear();
    const int n = static_cast<int>(source.size());
    std::vector<int> match(static_cast<std::size_t>(n), -1);
    std::vector<double> dist2(static_cast<std::size_t>(n), 0.0);
    const double bound2 = tp.inlier_distance * tp.inlier_distance;
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d p = T * Eigen::Vector3d(source.points.row(i).transpose());
        const double query[3] = {p.x(), p.y(), p.z()};
        double d2 = 0.0, second = 0.0;
        const int j = target.xyz->nearest_two(query, bound2, d2, second);
        if (j < 0) continue;
        match[static_cast<std::size_t>(i)] = j;
        dist2[static_cast<std::size_t>(i)] = (target.cloud.points.row(j).transpose() - p).squaredNorm();
    }
    // Serial sums in index order: the report does not depend on the thread count.
    double sum_d2 = 0.0;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
        if (match[static_cast<std::size_t>(i)] < 0 || dist2[static_cast<std::size_t>(i)] > bound2) {
            match[static_cast<std::size_t>(i)] = -1;
            continue;
        }
        ++q.inliers;
        sum_d2 += dist2[static_cast<std::size_t>(i)];
        centroid += T * Eigen::Vector3d(source.points.row(i).transpose());
    }
    q.overlap = n > 0 ? static_cast<double>(q.inliers) / n : 0.0;
    Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
    if (q.inliers > 0) {
        const double m = static_cast<double>(q.inliers);
        q.inlier_rmse = std::sqrt(sum_d2 / m);
        centroid /= m;
        double r2 = 0.0;
        for (int i = 0; i < n; ++i) {
            if (match[static_cast<std::size_t>(i)] < 0) continue;
            const Eigen::Vector3d d = T * Eigen::Vector3d(source.points.row(i).transpose()) - centroid;
            r2 += d.x() * d.x() + d.y() * d.y();
        }
        q.radius = std::sqrt(r2 / m);
        const double radius = std::max(q.radius, 1e-6);
        for (int i = 0; i < n; ++i) {
            const int j = match[static_cast<std::size_t>(i)];
            if (j < 0) continue;
            // GICP_3P without source covariances (too few points) cannot reach here: they exist
            // whenever the registration ran.
            const Eigen::Matrix3d M = PlanePairWeight(target.covariances.axes[static_cast<std::size_t>(j)],
                                                      R * source_covariances.axes[static_cast<std::size_t>(i)],
                                                      target.covariances.eps)
                                          .matrix();
            const Eigen::Vector3d d = T * Eigen::Vector3d(source.points.row(i).transpose()) - centroid;
            Eigen::Matrix3d J;
            J.col(0) = Eigen::Vector3d::UnitX();
            J.col(1) = Eigen::Vector3d::UnitY();
            J.col(2) = Eigen::Vector3d::UnitZ().cross(d) / radius;
            info.noalias() += J.transpose() * M * J;
        }
        info *= 2.0 * params.covariance_epsilon / m;
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(info);
    q.information = es.eigenvalues().cwiseMax(0.0);
    Eigen::Vector3d w = es.eigenvectors().col(0);
    Eigen::Index big = 0;
    w.cwiseAbs().maxCoeff(&big);
    if (w(big) < 0) w = -w;  // a fixed sign, so that equal inputs give equal reports
    q.weak_direction = w;
    q.condition = q.information(0) > 0.0 ? q.information(2) / q.information(0)
                                         : std::numeric_limits<double>::infinity();

    q.trust = Trust::kUntrusted;
    if (!result.converged) {
        q.reason = TrustReason::kNotConverged;
    } else if (q.overlap < tp.min_overlap) {
        q.reason = TrustReason::kLowOverlap;
    } else if (q.inlier_rmse > tp.max_rmse) {
        q.reason = TrustReason::kHighRmse;
    } else if (!(q.condition <= tp.max_condition)) {
        q.reason = TrustReason::kDegenerate;
    } else {
        q.trust = Trust::kTrusted;
        q.reason = TrustReason::kOk;
    }
    return q;
}

}  // namespace detail
}  // namespace taskgrasp::registration
