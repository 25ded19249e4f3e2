// The gripper orientations searched by stage 1 (thesis 4.6.2, table 4.1).
#pragma once

#include <cstddef>
#include <vector>

#include "taskgrasp/core/types.hpp"

namespace taskgrasp::grasp {

/// Angles (rad) of each search axis; every combination is one orientation.
/// - roll alpha: spin of the hand about its approach axis (+z of the model frame g);
/// - pitch beta: elevation of the approach direction in W; negative points down at the table
///   (beta = -pi/2 is a top-down grasp), as in the thesis's beta: [-pi/2, pi/6];
/// - yaw gamma: azimuth of the approach direction in W (rotation around the object).
struct OrientationSearch {
    std::vector<double> roll;
    std::vector<double> pitch;
    std::vector<double> yaw;
};

/// Values start, start + step, ... below `stop` (half-open, so [0, 2pi) at pi/6 has 12 values
/// and [-pi/2, pi/6) has 4, giving the thesis's 576 orientations). Throws InvalidInput for a
/// step <= 0, non-finite bounds or stop < start.
std::vector<double> angle_range(double start, double stop, double step);

/// R_W_g for (roll, pitch, yaw): Rz(yaw) * Ry(pi/2 - pitch) * Rz(roll), so that the approach
/// axis z_g points along (cos pitch cos yaw, cos pitch sin yaw, sin pitch) in W.
Eigen::Matrix3d search_rotation(double roll, double pitch, double yaw);

struct Orientation {
    double roll = 0, pitch = 0, yaw = 0;  ///< rad
    Eigen::Matrix3d R_W_g = Eigen::Matrix3d::Identity();
};

/// Every combination of the search's angles, in roll-major then pitch then yaw order, with
/// repeated rotations dropped (at pitch = +-pi/2 roll and yaw turn about the same axis, so
/// (roll, yaw) pairs with the same sum are one rotation); `duplicates` (when not null) receives
/// how many were dropped. Throws InvalidInput when an axis is empty or an angle is not finite.
std::vector<Orientation> distinct_orientations(const OrientationSearch& search,
                                               std::size_t* duplicates = nullptr);

}  // namespace taskgrasp::grasp
