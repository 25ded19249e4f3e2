// RANSAC segmentation of the supporting table plane.
#pragma once

#include <cstdint>

#include "taskgrasp/core/point_cloud.hpp"

namespace taskgrasp::perception {

/// Parameters of table segmentation; distances in m, angles in rad, frame of the cloud.
struct TableParams {
    double distance_threshold = 0.02;  ///< max point-to-plane distance of an inlier
    int max_iterations = 1000;         ///< RANSAC iterations
    Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< expected plane normal (gravity up)
    double max_tilt = 0.2618;          ///< accepted angle between plane normal and `up` (15 deg)
    double min_height = 0.0;           ///< "above" starts this far over the inlier band
    double max_height = 1e9;           ///< and ends this far above the plane
    std::uint64_t seed = 0;            ///< RANSAC sampling seed
};

/// The plane n.p + d = 0 (n unit, n.up > 0), its inliers, and the points above it.
struct TableSegmentation {
    Eigen::Vector4d plane;        ///< (n_x, n_y, n_z, d)
    std::vector<int> inliers;     ///< indices of the plane's points in the input
    PointCloud above;             ///< points with distance in (threshold + min_height, max_height]
    std::vector<int> above_indices;
};

/// Largest plane whose normal is within max_tilt of `up`, refined by iterated least squares on
/// its inliers. Throws InvalidInput for an invalid cloud (fewer than 3 points) or parameters, and
/// Error when no such plane has at least 3 inliers.
TableSegmentation segment_table_plane(const PointCloud& cloud, const TableParams& params);

}  // namespace taskgrasp::perception
