// Cartesian straight-line planner (thesis 2.9.2, 3.6): the tip moves on the straight line
// G_p -> G_f (positions interpolated linearly, orientations by slerp); every waypoint is solved
// by a local IK step seeded with the previous waypoint's solution, and consecutive solutions may
// differ by at most max_joint_step per joint (IK continuity: no jump to another arm branch).
// Poses are in the robot's root frame B (T_B_tip); m, rad.
#pragma once

#include <string>
#include <vector>

#include "taskgrasp/robot/ik.hpp"

namespace taskgrasp::planning {

struct CartesianParams {
    double step = 0.01;               ///< m between waypoints
    double angle_step = 0.0349;       ///< rad between waypoints (2 deg)
    double max_joint_step = 0.25;     ///< rad, largest joint change between consecutive waypoints
};

struct CartesianPath {
    bool success = false;
    int failed_waypoint = -1;            ///< first waypoint not reached (-1 when success)
    std::string message;
    std::vector<Pose> waypoints;         ///< T_B_tip, from (index 0) to `to` (last)
    std::vector<Eigen::VectorXd> q;      ///< full configurations of the reached waypoints
};

/// Waypoints from `from` to `to` (both included): max(1, ceil(distance / step),
/// ceil(angle / angle_step)) segments.
std::vector<Pose> straight_line(const Pose& from, const Pose& to, const CartesianParams& params);

/// The straight line from the tip pose of q_start (full configuration; its FK is the line's
/// start) to T_B_to. Throws InvalidInput for bad parameters, a non-rigid goal or a bad q_start.
CartesianPath cartesian_path(const robot::IkSolver& ik, const Eigen::VectorXd& q_start, const Pose& T_B_to,
                             const CartesianParams& params = {});

}  // namespace taskgrasp::planning
