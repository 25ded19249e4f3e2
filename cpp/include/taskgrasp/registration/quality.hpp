// The quality report every registration returns (issue 19): how well the result fits, how much
// of the source overlaps the target, how well the geometry pins the base's degrees of freedom
// (x, y, yaw), and a trust verdict with its reason. PCL-free header.
#pragma once

#include <Eigen/Core>

#include "taskgrasp/core/enum_names.hpp"

namespace taskgrasp::registration {

/// Whether a registration can be used without ground truth.
enum class Trust {
    kTrusted,    ///< every check passed
    kUntrusted,  ///< a check failed: `TrustReason` says which
};

inline constexpr EnumNames<Trust, 2> kTrustNames{{
    {Trust::kTrusted, "trusted"},
    {Trust::kUntrusted, "untrusted"},
}};
static_assert(names_complete(kTrustNames));

/// The first check that failed, in this order (kOk when trusted).
enum class TrustReason {
    kOk,            ///< trusted
    kTooFewPoints,  ///< not attempted: fewer than min_points in a cloud
    kNotConverged,  ///< the iteration stopped without meeting its epsilons
    kLowOverlap,    ///< fewer than min_overlap of the source points have a target point near
    kHighRmse,      ///< the inliers' RMS distance exceeds max_rmse
    kDegenerate,    ///< a direction of x / y / yaw is not pinned (weak_direction)
};

inline constexpr EnumNames<TrustReason, 6> kTrustReasonNames{{
    {TrustReason::kOk, "ok"},
    {TrustReason::kTooFewPoints, "too_few_points"},
    {TrustReason::kNotConverged, "not_converged"},
    {TrustReason::kLowOverlap, "low_overlap"},
    {TrustReason::kHighRmse, "high_rmse"},
    {TrustReason::kDegenerate, "degenerate"},
}};
static_assert(names_complete(kTrustReasonNames));

/// Thresholds of the trust verdict (config `registration.trust`; lengths in m).
struct TrustParams {
    /// A source point is an inlier when its nearest target point (xyz, at the result) is at
    /// most this far, > 0.
    double inlier_distance = 0.02;
    /// Untrusted below this share of inliers among the source points, in [0, 1].
    double min_overlap = 0.3;
    /// Untrusted when the inliers' RMS distance exceeds this, > 0.
    double max_rmse = 0.012;
    /// Untrusted (degenerate) when the x / y / yaw information's condition number (largest /
    /// smallest eigenvalue) exceeds this, >= 1. A ratio, not the smallest eigenvalue itself:
    /// range noise spreads the covariances' normals and lowers every eigenvalue alike.
    double max_condition = 30.0;

    /// Throws InvalidInput naming the first value out of range.
    void validate() const;
};

/// Computed at the end of every registration (at T_target_source).
struct RegistrationQuality {
    double inlier_rmse = 0.0;  ///< m, RMS xyz distance of the inliers (0 without any)
    double overlap = 0.0;      ///< inliers / source points, [0, 1]
    std::size_t inliers = 0;
    /// Eigenvalues (ascending) of the 3x3 information of (x, y, yaw x radius) per inlier,
    /// relative to one pair whose normals agree (1 / (2 covariance_epsilon)); yaw is about the
    /// vertical (the target frame's z) through the inliers' centroid, scaled by `radius` so
    /// that all three are displacements in m.
    Eigen::Vector3d information = Eigen::Vector3d::Zero();
    /// Unit eigenvector (x, y, yaw x radius) of the smallest eigenvalue: the direction the
    /// geometry pins least (e.g. (0, 0, 1) for a can seen from the side: its yaw).
    Eigen::Vector3d weak_direction = Eigen::Vector3d::Zero();
    double condition = 0.0;    ///< largest / smallest eigenvalue (infinite when the smallest is 0)
    double radius = 0.0;       ///< m, RMS horizontal distance of the inliers from their centroid
    Trust trust = Trust::kUntrusted;
    TrustReason reason = TrustReason::kTooFewPoints;
};

}  // namespace taskgrasp::registration
