// Pose correction (thesis 3.6, figure 3.7). GICP registers the planned object model to the
// re-scanned object and yields T_corr (W): planned points p map to observed points T_corr p.
// Grasp poses are relative to the object's surface, so the corrected grasp is
// T_W_G1 = T_corr T_W_G0. The corrected base B_1 keeps the planned arm configuration: the
// constraint T_B1_G1 = T_B0_G0 of 3.6 gives
//   R_W_B1 = R_corr R_W_B0                         (the thesis' second equation), and
//   p_W_B1 = p_W_G1 - R_corr (p_W_G0 - p_W_B0)     (its first: the planned base-to-gripper
//                                                   offset, rotated, subtracted from the corrected
//                                                   gripper position),
// i.e. T_W_B1 = T_corr T_W_B0. A planar base can only take the yaw and the floor-plane part:
// correct_base_pose_planar projects B_1 onto the floor (z, roll, pitch of B_0 kept).
#pragma once

#include "taskgrasp/core/types.hpp"

namespace taskgrasp::planning {

/// T_W_G1 = T_corr T_W_G0. Throws InvalidInput for non-rigid input.
Pose correct_grasp_pose(const Pose& T_corr, const Pose& T_W_G0);

/// B_1 by the equations of 3.6 (exact: T_B1_G1 = T_B0_G0 for the grasp G_0 given).
Pose correct_base_pose(const Pose& T_corr, const Pose& T_W_B0, const Pose& T_W_G0);

/// B_1 restricted to a planar base: the yaw of R_corr R_W_B0 about +z_W and the x, y of p_W_B1;
/// z and tilt of B_0 are kept. Equal to correct_base_pose when T_corr is planar (a rotation
/// about +z and a horizontal translation).
Pose correct_base_pose_planar(const Pose& T_corr, const Pose& T_W_B0, const Pose& T_W_G0);

}  // namespace taskgrasp::planning
