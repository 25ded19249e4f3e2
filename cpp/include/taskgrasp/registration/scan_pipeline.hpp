// The appendix-B scan pipeline around registration: voxel filter, statistical outlier
// removal, normals oriented to the sensor (prepare_scan), and merging a registered scan into
// the model with a coarser voxel filter (merge_into_model).
#pragma once

#include <cstddef>

#include "taskgrasp/core/point_cloud.hpp"

namespace taskgrasp::registration {

/// Parameters of prepare_scan (appendix B; lengths in m).
struct PrepareParams {
    double voxel_leaf = 0.004;   ///< leaf_x/y/z
    int outlier_k = 12;          ///< meank
    double outlier_std = 2.0;    ///< std_thresh
    int normals_k = 16;          ///< neighbours of the PCA normal (perception.normals_k)
    int threads = 0;             ///< 0: resolve_threads(0)
};

/// A scan ready for registration, and what each stage removed.
struct PreparedScan {
    PointCloud cloud;                  ///< points with unit normals facing the sensor
    std::size_t input = 0;             ///< points in
    std::size_t after_voxel = 0;       ///< points after the voxel filter
    std::size_t outliers_removed = 0;  ///< removed by the statistical filter
    std::size_t normals_dropped = 0;   ///< points without a usable normal neighbourhood
};

/// Voxel filter, statistical outlier removal, then normals flipped towards the sensor.
/// `viewpoints` (m, the cloud's frame) has one row for the whole scan or one per input point;
/// with one per point, each voxel point takes the viewpoint of its nearest input point.
/// Throws InvalidInput for an invalid cloud, a viewpoints array of the wrong size, or
/// parameters out of range (as the perception functions define them).
PreparedScan prepare_scan(const PointCloud& scan, const Points& viewpoints,
                          const PrepareParams& params = PrepareParams());

/// The model after adding `registered_scan` (already in the model's frame): the union
/// downsampled with voxels of `leaf_m` (appendix B icp_leaf 6.5 mm). `model` may be empty
/// (the first scan). Throws InvalidInput when the scan is empty or invalid, the model is
/// invalid, one has normals and the other not, or leaf_m is out of (0, 10] m.
PointCloud merge_into_model(const PointCloud& model, const PointCloud& registered_scan,
                            double leaf_m = 0.0065);

}  // namespace taskgrasp::registration
