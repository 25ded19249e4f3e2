// GicpTarget's data and the plane covariances (internal header, shared by gicp_target.cpp and
// gicp.cpp).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "nn_index.hpp"
#include "plane_weight.hpp"
#include "taskgrasp/registration/gicp.hpp"

namespace taskgrasp::registration {

struct GicpTarget::Impl {
    PointCloud cloud;
    std::unique_ptr<detail::NnIndex<3>> xyz;  ///< always
    std::unique_ptr<detail::NnIndex<6>> six;  ///< when the cloud has normals
    detail::PlaneCovariances covariances;
    int covariance_k = 0;
    double covariance_epsilon = 0.0;
    double normal_scale = 0.0;
};

namespace detail {

/// The cloud's points as a flat row-major array (xyz).
std::vector<double> xyz_features(const PointCloud& c);
/// (x, y, z, s nx, s ny, s nz) per point, row-major; the cloud has normals.
std::vector<double> six_d_features(const PointCloud& c, double scale);

/// C = U diag(eps, 1, 1) U^T from the principal axes U of each point's k nearest neighbours
/// (the smallest axis, the surface normal, gets eps): Segal et al.'s plane-to-plane model, kept
/// as that smallest axis per point (PlaneCovariances).
PlaneCovariances plane_covariances(const PointCloud& c, const NnIndex<3>& xyz, int k, double eps, int threads);

/// The quality report of a registration that ended at `result.T_target_source` (thresholds in
/// params.trust); `attempted` is false when it was not run (too few points).
RegistrationQuality assess(const PointCloud& source, const GicpTarget::Impl& target,
                           const PlaneCovariances& source_covariances,
                           const RegistrationResult& result, const GicpParams& params, bool attempted,
                           int threads);

}  // namespace detail
}  // namespace taskgrasp::registration
