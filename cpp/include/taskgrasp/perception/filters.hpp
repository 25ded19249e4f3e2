// Point-cloud filters of the appendix-B registration pipeline (on PCL).
#pragma once

#include <cstddef>

#include "taskgrasp/core/point_cloud.hpp"

namespace taskgrasp::perception {

/// Voxel-grid downsampling: one point per occupied cubic voxel of edge `leaf_m` (m), the
/// centroid of its points; normals (when present) are summed and renormalised (where they
/// cancel exactly, the normal of the input point nearest the centroid is used). Frame
/// unchanged. Throws InvalidInput for an invalid cloud or leaf_m not in (0, 10] m, and
/// ResourceLimit when the grid index would overflow (leaf too small for the extent).
PointCloud voxel_downsample(const PointCloud& cloud, double leaf_m);

/// Result of statistical outlier removal.
struct OutlierRemoval {
    PointCloud kept;                 ///< the inliers, in input order
    std::vector<int> kept_indices;   ///< their indices in the input
    std::size_t removed = 0;         ///< how many points were removed
};

/// Statistical outlier removal: a point is removed when its mean distance to its `k`
/// nearest neighbours exceeds the mean of that statistic over the cloud by more than
/// `std_multiplier` standard deviations (appendix B: k = 12, 2.0). Throws InvalidInput for an
/// invalid cloud, k < 1 or std_multiplier <= 0.
OutlierRemoval remove_statistical_outliers(const PointCloud& cloud, int k, double std_multiplier);

/// Points inside the box of size `size_m` centred on the origin of frame O, given T_W_O (the
/// cloud is in W). Normals are kept. Throws InvalidInput for a non-positive size.
PointCloud crop_box(const PointCloud& cloud, const Pose& T_W_O, const Eigen::Vector3d& size_m);

}  // namespace taskgrasp::perception
