// Euclidean clustering: splitting a cloud of several objects into connected pieces.
#pragma once

#include <vector>

#include "taskgrasp/core/point_cloud.hpp"

namespace taskgrasp::perception {

/// Label of every point (0, 1, ... by decreasing cluster size): two points share a cluster when
/// a chain of points less than `tolerance_m` apart joins them. Throws InvalidInput for an
/// invalid cloud or tolerance <= 0.
std::vector<int> euclidean_cluster_labels(const PointCloud& cloud, double tolerance_m);

}  // namespace taskgrasp::perception
