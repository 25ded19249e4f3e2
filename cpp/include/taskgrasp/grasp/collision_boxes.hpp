// The fingertip and wrist collision boxes of a grasp (thesis 4.6.6, 4.6.7): used to drop grasps
// that pass below the table and to count grasp overlaps for task ranking.
#pragma once

#include <array>

#include "taskgrasp/core/types.hpp"
#include "taskgrasp/grasp/grasp_type.hpp"

namespace taskgrasp::grasp {

struct AlignedBox {
    Eigen::Vector3d min = Eigen::Vector3d::Zero();
    Eigen::Vector3d max = Eigen::Vector3d::Zero();
    /// Overlap on every axis (touching counts), as the thesis's per-axis test.
    bool overlaps(const AlignedBox& o) const {
        return (max.array() >= o.min.array()).all() && (min.array() <= o.max.array()).all();
    }
    std::array<Eigen::Vector3d, 8> corners() const;
};

/// Boxes of a grasp type in its model frame g.
struct GripperBoxes {
    AlignedBox tips;   ///< around every finger contact segment, grown by one voxel
    AlignedBox wrist;  ///< around the constraint boxes (the tips box when there are none), grown by one voxel
};

/// Throws InvalidInput for resolution <= 0.
GripperBoxes gripper_boxes(const GraspType& type, double resolution);

/// Axis-aligned box of W around the 8 corners of `box_g` mapped by T_W_g.
AlignedBox world_box(const AlignedBox& box_g, const Pose& T_W_g);

/// Whether any corner of the tips or wrist box, mapped by T_W_g, lies below the plane
/// n.p + d = 0 (n unit, pointing up, into the free side) by more than `tolerance` (m).
bool passes_below_plane(const GripperBoxes& boxes, const Pose& T_W_g, const Eigen::Vector4d& plane,
                        double tolerance = 0.0);

}  // namespace taskgrasp::grasp
