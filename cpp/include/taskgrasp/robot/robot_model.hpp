// Kinematic model of the robot (thesis 2.6): a tree of links joined by fixed, revolute,
// continuous and prismatic joints, loaded from a URDF (urdfdom stays inside urdf_loader.cpp).
//
// Joint values: the model's variables are its movable joints that are not mimics, in URDF tree
// order (depth first from the root, children in file order); a mimic joint takes
// multiplier * value + offset of the joint it mimics. Every pose is T_<root>_<link>, the link's
// frame in the root link's frame (the base footprint B for the taskgrasp robot); lengths in m,
// angles in rad.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "taskgrasp/core/types.hpp"

namespace taskgrasp::robot {

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };

/// One collision element of a link: a box (size = edge lengths), a cylinder along its z
/// (size = radius, length, 0) or a sphere (size = radius, 0, 0), placed at T_link_shape.
struct CollisionShape {
    enum class Kind { kBox, kCylinder, kSphere };
    Kind kind = Kind::kBox;
    Eigen::Vector3d size = Eigen::Vector3d::Zero();
    Pose T_link_shape = Pose::Identity();
};

struct Joint {
    std::string name;
    JointType type = JointType::kFixed;
    int parent_link = -1;
    int child_link = -1;
    Pose T_parent_joint = Pose::Identity();  ///< joint frame in the parent link at value 0
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit axis in the joint frame
    double lower = 0.0, upper = 0.0;  ///< limits (rad or m); continuous: -inf, +inf
    double max_velocity = 0.0;        ///< rad/s or m/s (0: not given)
    int variable = -1;     ///< index of the variable driving it (-1: fixed)
    double multiplier = 1.0, offset = 0.0;  ///< value = multiplier * q[variable] + offset
    bool mimic = false;
    std::string mimic_joint;  ///< the joint a mimic joint follows (must be a variable)
};

struct Link {
    std::string name;
    int parent_joint = -1;          ///< -1 for the root
    std::vector<int> child_joints;
    std::vector<CollisionShape> collision;
};

class RobotModel {
   public:
    /// Builds the model from plain data (what the URDF loader produces). `joints` must be in
    /// tree order (a joint's parent link is the root or the child of an earlier joint). Throws
    /// InvalidInput for an inconsistent tree, non-finite values, lower > upper, a zero axis.
    RobotModel(std::string name, std::vector<Link> links, std::vector<Joint> joints);

    const std::string& name() const { return name_; }
    const std::vector<Link>& links() const { return links_; }
    const std::vector<Joint>& joints() const { return joints_; }
    const std::string& root_link() const { return links_.front().name; }

    /// Number of variables (independent joint values).
    int dof() const { return static_cast<int>(variable_joints_.size()); }
    /// Name of the joint of each variable, and its limits.
    std::vector<std::string> variable_names() const;
    const Eigen::VectorXd& lower_limits() const { return lower_; }
    const Eigen::VectorXd& upper_limits() const { return upper_; }
    const Eigen::VectorXd& max_velocities() const { return max_velocity_; }
    /// Index of a variable by joint name, or of a link by name. Throw UnknownName.
    int variable_index(const std::string& joint_name) const;
    int link_index(const std::string& link_name) const;
    bool has_link(const std::string& link_name) const { return link_by_name_.count(link_name) > 0; }

    /// q clamped into the limits.
    Eigen::VectorXd clamp(const Eigen::VectorXd& q) const;
    /// True when every value is within the limits (plus `tolerance`).
    bool within_limits(const Eigen::VectorXd& q, double tolerance = 1e-9) const;
    /// Throws InvalidInput unless q has dof() finite values.
    void check_configuration(const Eigen::VectorXd& q, const std::string& what) const;

    /// Poses of every link (index as in links()) at configuration q, T_root_link.
    std::vector<Pose> link_poses(const Eigen::VectorXd& q) const;
    /// Pose of one link, T_root_link (only the chain to it is evaluated).
    Pose fk(const Eigen::VectorXd& q, int link) const;
    Pose fk(const Eigen::VectorXd& q, const std::string& link) const { return fk(q, link_index(link)); }

    /// Variables that move `link` (root-to-link order): the chain of an IK problem.
    std::vector<int> chain_variables(int link) const;
    /// Geometric Jacobian (6 x dof) of the origin of `link`, in the root frame: rows 0-2 linear
    /// velocity (m per unit q), rows 3-5 angular velocity (rad per unit q). Columns of
    /// variables that do not move the link are zero.
    Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(const Eigen::VectorXd& q, int link) const;

    /// True when link a is the parent or child of link b through one joint.
    bool adjacent(int a, int b) const;
    /// The link reached from `link` up through fixed joints only (the rigid body it belongs to).
    int rigid_root(int link) const;
    /// True when `link` is `ancestor` or below it in the tree.
    bool is_descendant(int link, int ancestor) const;

   private:
    double joint_value(const Joint& j, const Eigen::VectorXd& q) const;
    Pose joint_transform(const Joint& j, const Eigen::VectorXd& q) const;

    std::string name_;
    std::vector<Link> links_;
    std::vector<Joint> joints_;
    std::vector<int> variable_joints_;
    Eigen::VectorXd lower_, upper_, max_velocity_;
    std::map<std::string, int> link_by_name_;
    std::map<std::string, int> variable_by_name_;
};

/// Parses a URDF document (urdfdom). Box, cylinder and sphere collision elements become
/// CollisionShapes (a mesh element is counted in `skipped_meshes` when given, not dropped
/// silently). Throws MalformedFile when urdfdom rejects the text or a joint type is floating or
/// planar, InvalidInput when the tree is inconsistent.
RobotModel parse_urdf(const std::string& xml, int* skipped_meshes = nullptr);
/// Reads and parses a URDF file. Throws IoError when it cannot be read, as parse_urdf otherwise.
RobotModel load_urdf(const std::string& path, int* skipped_meshes = nullptr);

}  // namespace taskgrasp::robot
