// Point-cloud files as sensors write them: organised (width x height), NaN where the sensor had
// no return, float32 or float64, with the PCD VIEWPOINT (the sensor pose in the cloud's frame).
// read_point_cloud (point_cloud_io.hpp) refuses NaN because every algorithm downstream needs
// finite points; this reader keeps them so the caller can count what it drops and keep the
// image layout.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "taskgrasp/core/types.hpp"

namespace taskgrasp {

/// A cloud file's content, unvalidated values: row i of points / normals is pixel
/// (i % width, i / width) of an organised cloud (height > 1) or point i of an unorganised one.
struct RawCloudFile {
    Points points;                  ///< (N,3) m in the file's frame; NaN / inf as written
    Points normals;                 ///< (N,3) when the file has normal fields, else (0,3)
    std::uint32_t width = 0;        ///< points per row (N for an unorganised cloud)
    std::uint32_t height = 1;       ///< rows (1: unorganised)
    bool has_viewpoint = false;     ///< the PCD header has a VIEWPOINT line
    Eigen::Vector3d viewpoint_origin = Eigen::Vector3d::Zero();  ///< sensor origin, file frame, m
    Eigen::Vector4d viewpoint_orientation{1.0, 0.0, 0.0, 0.0};   ///< sensor rotation (w, x, y, z)
    std::string xyz_type;           ///< type of the x field: float32, float64, int8 ... uint32
};

/// Reads a .ply or .pcd file without checking its values (header checks as read_point_cloud:
/// IoError, MalformedFile, ResourceLimit, InvalidInput for another extension).
RawCloudFile read_raw_point_cloud(const std::string& path);

/// Writes (width*height, 3) points as a binary PCD (float32 x y z, or float64), organised when
/// height > 1, NaN allowed (is_dense false), with VIEWPOINT origin (m) and orientation (w, x, y,
/// z, unit). Throws InvalidInput for a size mismatch or a non-unit orientation, IoError when the
/// file cannot be written.
void write_raw_pcd(const std::string& path, const Points& points, std::uint32_t width,
                   std::uint32_t height, const Eigen::Vector3d& viewpoint_origin,
                   const Eigen::Vector4d& viewpoint_orientation, bool float32 = true);

}  // namespace taskgrasp
