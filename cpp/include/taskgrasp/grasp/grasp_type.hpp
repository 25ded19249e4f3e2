// A grasp type as data (thesis 4.6.4, 4.7.2): the contact vectors of the fingers (and palm)
// with their contact normals, the constraint boxes that must stay free, the calibration offset
// of the gripper frame (4.6.7) and the straight-line approach distance.
//
// All geometry is in the grasp-type model frame g: origin at the grasp centre (where the
// fingers close), +z the approach direction (out of the palm towards the object), +y the
// closing axis of opposed fingers. Lengths in m.
#pragma once

#include <string>
#include <vector>

#include "taskgrasp/core/types.hpp"

namespace taskgrasp::grasp {

/// One finger (or palm) contact as a straight motion (4.6.4): the contact starts at `start`
/// (the fully open position) and closes along `direction` over `length` (d_f, positive voxels);
/// the `spacing` (d_s) behind `start`, against the closing direction, must be free (penalty
/// voxels: room to place the finger and the limit of the opening).
struct ContactVector {
    Eigen::Vector3d start = Eigen::Vector3d::Zero();      ///< open position in g (m)
    Eigen::Vector3d direction = Eigen::Vector3d::UnitY(); ///< unit closing direction in g
    /// Unit direction the contact pad faces, in g; the object's surface normal at the contact
    /// is expected to be its opposite. Usually equal to `direction`.
    Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
    double length = 0.0375;   ///< d_f, m, > 0
    double spacing = 0.015;   ///< d_s, m, >= 0
};

/// An axis-aligned box of g that must be free of the object (palm, wrist, finger bodies).
struct ConstraintBox {
    Eigen::Vector3d min = Eigen::Vector3d::Zero();  ///< m, in g
    Eigen::Vector3d max = Eigen::Vector3d::Zero();  ///< m, in g, > min on every axis
};

struct GraspType {
    std::string name;
    std::vector<ContactVector> fingers;  ///< at least one
    bool has_palm_contact = false;       ///< whether `palm` is a contact (lateral, tripodal)
    ContactVector palm;                  ///< the palm contact vector when has_palm_contact
    std::vector<ConstraintBox> constraints;  ///< wrist/palm boxes, swept by the approach
    /// T_g_G: the gripper (grasp) frame G of the robot relative to the model frame g; the
    /// final grasp pose is T_W_Gf = T_W_g * T_g_G (4.6.7). Identity when the model is built in G.
    Pose frame_offset = Pose::Identity();
    double approach_distance = 0.10;  ///< m, pre-grasp this far back along +z of g, >= 0

    /// Number of contacts (fingers plus the palm contact): the correlation threshold N.
    int contact_count() const { return static_cast<int>(fingers.size()) + (has_palm_contact ? 1 : 0); }
    /// The fingers followed by the palm contact when there is one.
    std::vector<ContactVector> contacts() const;
    /// Throws InvalidInput naming the field when the type is not usable (no name, no finger,
    /// non-finite values, non-unit directions or normals, non-positive lengths, negative
    /// spacing, empty boxes, a frame offset that is not rigid, negative approach distance).
    void validate() const;
};

/// A named set of grasp types (one gripper).
struct GripperModel {
    std::string name;
    std::vector<GraspType> types;

    /// The type called `name`; throws UnknownName listing the known types.
    const GraspType& type(const std::string& name) const;
    /// Validates every type and that names are unique and non-empty.
    void validate() const;
};

}  // namespace taskgrasp::grasp
