// Surface-normal estimation with normals oriented towards the sensor (thesis 3.5: "the direction
// facing the lidar's view is chosen").
#pragma once

#include <cstddef>

#include "taskgrasp/core/point_cloud.hpp"

namespace taskgrasp::perception {

/// Result of normal estimation.
struct NormalEstimation {
    PointCloud cloud;               ///< points with unit normals (only points that got one)
    std::vector<int> kept_indices;  ///< index in the input of each output point
    std::size_t dropped = 0;        ///< points whose neighbourhood was degenerate (no normal)
};

/// PCA normals from the `k` nearest neighbours (PCL NormalEstimationOMP), each flipped to
/// point towards its viewpoint: `viewpoints` has one row per point or a single row for all
/// (m, the frame of the cloud). Points with fewer than 3 usable neighbours get no normal and
/// are counted in `dropped`. `threads` = 0 uses resolve_threads(0). Throws InvalidInput for an
/// invalid cloud, k < 3, or a viewpoints array of the wrong size.
NormalEstimation estimate_normals(const PointCloud& cloud, const Points& viewpoints, int k,
                                  int threads = 0);

}  // namespace taskgrasp::perception
