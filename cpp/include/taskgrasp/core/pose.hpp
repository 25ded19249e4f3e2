// Rigid-transform helpers: validation of user-supplied 4x4 matrices and the view-frame
// construction of thesis section 3.3.
#pragma once

#include <string>

#include "taskgrasp/core/types.hpp"

namespace taskgrasp {

/// Tolerance on R^T R = I and det R = 1 when a 4x4 matrix is accepted as a rigid transform.
constexpr double kRigidTolerance = 1e-6;

/// Returns T as a Pose after checking that it is finite, its last row is (0,0,0,1) and its
/// rotation block is orthonormal with determinant +1 (to `tolerance`). Throws InvalidInput
/// naming `what` otherwise.
Pose pose_from_matrix(const Eigen::Matrix4d& T, const std::string& what,
                      double tolerance = kRigidTolerance);

/// Pose from a translation (m) and roll, pitch, yaw (rad), R = Rz(yaw) Ry(pitch) Rx(roll).
Pose pose_from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

/// Sensor (view) frame of thesis 3.3 at `eye_W` looking at `target_W`, both in W (m):
/// x = (target - eye)/|target - eye|, y = x cross z_W, z = x cross y (normalised).
/// Throws InvalidInput when eye == target or the view direction is parallel to z_W.
Pose view_frame(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W);

/// View frame of a sensor at (azimuth, elevation, distance) from `center_W` looking at it:
/// azimuth (rad) about +z_W from +x_W, elevation (rad) up from the horizontal, distance (m).
/// Throws InvalidInput for non-finite values, distance <= 0 or |elevation| >= pi/2 (where the
/// frame of thesis 3.3 is undefined).
Pose view_pose_around(const Eigen::Vector3d& center_W, double azimuth, double elevation,
                      double distance);

/// Throws InvalidInput naming `what` unless every entry of `P` is finite.
void require_finite(const Points& P, const std::string& what);

}  // namespace taskgrasp
