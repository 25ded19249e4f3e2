// PLY and PCD files of point clouds with normals (read and write), on PCL's io module.
#pragma once

#include <string>

#include "taskgrasp/core/point_cloud.hpp"

namespace taskgrasp {

/// Reads a .ply or .pcd file (chosen by extension). Normals are read when the file has
/// nx, ny, nz fields. Throws IoError when the file cannot be opened, MalformedFile when its
/// content is not a point cloud, InvalidInput for an unsupported extension.
PointCloud read_point_cloud(const std::string& path);

/// Writes points (and normals when present) to a .ply or .pcd file (by extension),
/// binary by default. Throws IoError when the file cannot be written.
void write_point_cloud(const std::string& path, const PointCloud& cloud, bool binary = true);

}  // namespace taskgrasp
