// Plain value types shared by every module. Row-major so that a C-contiguous NumPy (N,3)
// array maps onto them without a copy.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace taskgrasp {

/// N x 3 matrix of points or vectors, one per row, metres (or unit vectors for normals).
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// M x 3 matrix of vertex indices, one triangle per row.
using Triangles = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// Rigid transform. A transform that maps frame B coordinates into W is named T_W_B.
using Pose = Eigen::Isometry3d;

}  // namespace taskgrasp
