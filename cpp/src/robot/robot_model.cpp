#include "taskgrasp/robot/robot_model.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp::robot {

namespace {

bool finite_pose(const Pose& T) { return T.matrix().allFinite(); }

}  // namespace

RobotModel::RobotModel(std::string name, std::vector<Link> links, std::vector<Joint> joints)
    : name_(std::move(name)), links_(std::move(links)), joints_(std::move(joints)) {
    if (links_.empty()) throw InvalidInput("robot model '" + name_ + "': no links");
    for (std::size_t i = 0; i < links_.size(); ++i) {
        if (!link_by_name_.emplace(links_[i].name, static_cast<int>(i)).second) {
            throw InvalidInput("robot model: link '" + links_[i].name + "' appears twice");
        }
    }
    if (links_[0].parent_joint != -1) throw InvalidInput("robot model: link 0 must be the root");
    std::vector<bool> reached(links_.size(), false);
    reached[0] = true;
    const int n_links = static_cast<int>(links_.size());
    for (std::size_t ji = 0; ji < joints_.size(); ++ji) {
        Joint& j = joints_[ji];
        const std::string what = "robot model: joint '" + j.name + "'";
        if (j.parent_link < 0 || j.parent_link >= n_links || j.child_link < 0 || j.child_link >= n_links) {
            throw InvalidInput(what + " refers to a link that does not exist");
        }
        if (!reached[j.parent_link]) throw InvalidInput(what + ": joints are not in tree order");
        if (reached[j.child_link]) throw InvalidInput(what + ": its child link has two parents (a loop)");
        if (links_[j.child_link].parent_joint != static_cast<int>(ji)) {
            throw InvalidInput(what + ": the child link does not name it as its parent joint");
        }
        reached[j.child_link] = true;
        if (!finite_pose(j.T_parent_joint) || !j.axis.allFinite()) throw InvalidInput(what + ": non-finite origin or axis");
        if (j.type != JointType::kFixed) {
            if (j.axis.norm() < 1e-12) throw InvalidInput(what + ": zero axis");
            j.axis.normalize();
        }
        if (j.type == JointType::kContinuous) {
            j.lower = -std::numeric_limits<double>::infinity();
            j.upper = std::numeric_limits<double>::infinity();
        } else if (j.type != JointType::kFixed && !(j.lower <= j.upper)) {
            throw InvalidInput(what + ": lower limit above the upper limit");
        }
    }
    for (std::size_t i = 1; i < links_.size(); ++i) {
        if (!reached[i]) throw InvalidInput("robot model: link '" + links_[i].name + "' is not connected to the root");
    }
    // Variables: non-mimic movable joints in tree order.
    for (std::size_t ji = 0; ji < joints_.size(); ++ji) {
        Joint& j = joints_[ji];
        if (j.type == JointType::kFixed || j.mimic) continue;
        j.variable = static_cast<int>(variable_joints_.size());
        j.multiplier = 1.0;
        j.offset = 0.0;
        variable_by_name_[j.name] = j.variable;
        variable_joints_.push_back(static_cast<int>(ji));
    }
    for (Joint& j : joints_) {
        if (!j.mimic) continue;
        const auto it = variable_by_name_.find(j.mimic_joint);
        if (it == variable_by_name_.end()) {
            throw InvalidInput("robot model: mimic joint '" + j.name + "' follows '" + j.mimic_joint +
                               "', which is not a movable non-mimic joint");
        }
        if (!std::isfinite(j.multiplier) || !std::isfinite(j.offset)) {
            throw InvalidInput("robot model: mimic joint '" + j.name + "' has a non-finite multiplier or offset");
        }
        j.variable = it->second;
    }
    const int n = dof();
    lower_.resize(n);
    upper_.resize(n);
    max_velocity_.resize(n);
    for (int v = 0; v < n; ++v) {
        const Joint& j = joints_[variable_joints_[v]];
        lower_[v] = j.lower;
        upper_[v] = j.upper;
        max_velocity_[v] = j.max_velocity;
    }
}

std::vector<std::string> RobotModel::variable_names() const {
    std::vector<std::string> out;
    for (int ji : variable_joints_) out.push_back(joints_[ji].name);
    return out;
}

int RobotModel::variable_index(const std::string& joint_name) const {
    const auto it = variable_by_name_.find(joint_name);
    if (it == variable_by_name_.end()) {
        std::string known;
        for (const auto& kv : variable_by_name_) known += (known.empty() ? "" : ", ") + kv.first;
        throw UnknownName("unknown joint variable '" + joint_name + "'; known: " + known);
    }
    return it->second;
}

int RobotModel::link_index(const std::string& link_name) const {
    const auto it = link_by_name_.find(link_name);
    if (it == link_by_name_.end()) {
        std::string known;
        for (const auto& l : links_) known += (known.empty() ? "" : ", ") + l.name;
        throw UnknownName("unknown link '" + link_name + "'; known: " + known);
    }
    return it->second;
}

Eigen::VectorXd RobotModel::clamp(const Eigen::VectorXd& q) const { return q.cwiseMax(lower_).cwiseMin(upper_); }

bool RobotModel::within_limits(const Eigen::VectorXd& q, double tolerance) const {
    if (q.size() != dof()) return false;
    for (int i = 0; i < dof(); ++i) {
        if (!(q[i] >= lower_[i] - tolerance && q[i] <= upper_[i] + tolerance)) return false;
    }
    return true;
}

void RobotModel::check_configuration(const Eigen::VectorXd& q, const std::string& what) const {
    if (q.size() != dof()) {
        throw InvalidInput(what + ": expected " + std::to_string(dof()) + " joint values, got " +
                           std::to_string(q.size()));
    }
    if (!q.allFinite()) throw InvalidInput(what + ": joint values must be finite");
}

double RobotModel::joint_value(const Joint& j, const Eigen::VectorXd& q) const {
    return j.multiplier * q[j.variable] + j.offset;
}

Pose RobotModel::joint_transform(const Joint& j, const Eigen::VectorXd& q) const {
    switch (j.type) {
        case JointType::kFixed:
            return j.T_parent_joint;
        case JointType::kRevolute:
        case JointType::kContinuous:
            return j.T_parent_joint * Eigen::AngleAxisd(joint_value(j, q), j.axis);
        case JointType::kPrismatic:
            return j.T_parent_joint * Eigen::Translation3d(joint_value(j, q) * j.axis);
    }
    return j.T_parent_joint;
}

std::vector<Pose> RobotModel::link_poses(const Eigen::VectorXd& q) const {
    check_configuration(q, "link_poses q");
    std::vector<Pose> out(links_.size(), Pose::Identity());
    for (const Joint& j : joints_) out[j.child_link] = out[j.parent_link] * joint_transform(j, q);
    return out;
}

Pose RobotModel::fk(const Eigen::VectorXd& q, int link) const {
    check_configuration(q, "fk q");
    if (link < 0 || link >= static_cast<int>(links_.size())) throw InvalidInput("fk: link index out of range");
    Pose T = Pose::Identity();
    for (int l = link; links_[l].parent_joint >= 0;) {
        const Joint& j = joints_[links_[l].parent_joint];
        T = joint_transform(j, q) * T;
        l = j.parent_link;
    }
    return T;
}

std::vector<int> RobotModel::chain_variables(int link) const {
    std::vector<int> out;
    for (int l = link; links_.at(l).parent_joint >= 0;) {
        const Joint& j = joints_[links_[l].parent_joint];
        if (j.variable >= 0) {
            bool seen = false;
            for (int v : out) seen = seen || v == j.variable;
            if (!seen) out.insert(out.begin(), j.variable);
        }
        l = j.parent_link;
    }
    return out;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> RobotModel::jacobian(const Eigen::VectorXd& q, int link) const {
    check_configuration(q, "jacobian q");
    if (link < 0 || link >= static_cast<int>(links_.size())) throw InvalidInput("jacobian: link index out of range");
    // Walk the chain root -> link, accumulating joint frames.
    std::vector<int> chain;
    for (int l = link; links_[l].parent_joint >= 0; l = joints_[links_[l].parent_joint].parent_link) {
        chain.insert(chain.begin(), links_[l].parent_joint);
    }
    Eigen::Matrix<double, 6, Eigen::Dynamic> J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, dof());
    std::vector<Pose> frames;  // joint frame (at value) in root, per chain entry
    std::vector<Eigen::Vector3d> axes_root;
    Pose T = Pose::Identity();
    for (int ji : chain) {
        const Joint& j = joints_[ji];
        const Pose T_joint = T * j.T_parent_joint;  // joint frame before its motion
        axes_root.push_back(T_joint.linear() * j.axis);
        frames.push_back(T_joint);
        T = T * joint_transform(j, q);
    }
    const Eigen::Vector3d p_tip = T.translation();
    for (std::size_t k = 0; k < chain.size(); ++k) {
        const Joint& j = joints_[chain[k]];
        if (j.variable < 0) continue;
        const Eigen::Vector3d& a = axes_root[k];
        if (j.type == JointType::kPrismatic) {
            J.block<3, 1>(0, j.variable) += j.multiplier * a;
        } else {
            J.block<3, 1>(0, j.variable) += j.multiplier * a.cross(p_tip - frames[k].translation());
            J.block<3, 1>(3, j.variable) += j.multiplier * a;
        }
    }
    return J;
}

bool RobotModel::adjacent(int a, int b) const {
    const auto parent_of = [&](int l) {
        const int pj = links_.at(l).parent_joint;
        return pj < 0 ? -1 : joints_[pj].parent_link;
    };
    return parent_of(a) == b || parent_of(b) == a;
}

int RobotModel::rigid_root(int link) const {
    int l = link;
    while (links_.at(l).parent_joint >= 0 && joints_[links_[l].parent_joint].type == JointType::kFixed) {
        l = joints_[links_[l].parent_joint].parent_link;
    }
    return l;
}

bool RobotModel::is_descendant(int link, int ancestor) const {
    for (int l = link; l >= 0;) {
        if (l == ancestor) return true;
        const int pj = links_.at(l).parent_joint;
        l = pj < 0 ? -1 : joints_[pj].parent_link;
    }
    return false;
}

}  // namespace taskgrasp::robot
