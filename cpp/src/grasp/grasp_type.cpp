#include "taskgrasp/grasp/grasp_type.hpp"

#include <cmath>
#include <set>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp::grasp {

namespace {

void require_finite_vector(const Eigen::Vector3d& v, const std::string& what) {
    if (!v.allFinite()) throw InvalidInput(what + " must be finite");
}

void require_unit(const Eigen::Vector3d& v, const std::string& what) {
    require_finite_vector(v, what);
    if (std::abs(v.norm() - 1.0) > 1e-6) {
        throw InvalidInput(what + " must be a unit vector (norm " + std::to_string(v.norm()) + ")");
    }
}

void validate_contact(const ContactVector& c, const std::string& what) {
    require_finite_vector(c.start, what + ".start");
    require_unit(c.direction, what + ".direction");
    require_unit(c.normal, what + ".normal");
    if (!(c.length > 0.0) || !std::isfinite(c.length)) {
        throw InvalidInput(what + ".length must be a positive finite distance in m");
    }
    if (!(c.spacing >= 0.0) || !std::isfinite(c.spacing)) {
        throw InvalidInput(what + ".spacing must be a non-negative finite distance in m");
    }
}

}  // namespace

std::vector<ContactVector> GraspType::contacts() const {
    std::vector<ContactVector> all = fingers;
    if (has_palm_contact) all.push_back(palm);
    return all;
}

void GraspType::validate() const {
    const std::string what = "grasp type '" + name + "'";
    if (name.empty()) throw InvalidInput("a grasp type needs a non-empty name");
    if (fingers.empty()) throw InvalidInput(what + " needs at least one finger contact");
    for (std::size_t i = 0; i < fingers.size(); ++i) {
        validate_contact(fingers[i], what + " finger " + std::to_string(i));
    }
    if (has_palm_contact) validate_contact(palm, what + " palm contact");
    for (std::size_t i = 0; i < constraints.size(); ++i) {
        const auto& b = constraints[i];
        const std::string bw = what + " constraint box " + std::to_string(i);
        require_finite_vector(b.min, bw + ".min");
        require_finite_vector(b.max, bw + ".max");
        if (!(b.max.array() > b.min.array()).all()) {
            throw InvalidInput(bw + " needs max > min on every axis");
        }
    }
    const Eigen::Matrix3d R = frame_offset.linear();
    if (!frame_offset.matrix().allFinite() ||
        !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0) {
        throw InvalidInput(what + " frame_offset must be a finite rigid transform");
    }
    if (!(approach_distance >= 0.0) || !std::isfinite(approach_distance)) {
        throw InvalidInput(what + " approach_distance must be a non-negative distance in m");
    }
}

const GraspType& GripperModel::type(const std::string& type_name) const {
    std::string known;
    for (const auto& t : types) {
        if (t.name == type_name) return t;
        known += (known.empty() ? "" : ", ") + t.name;
    }
    throw UnknownName("gripper '" + name + "' has no grasp type '" + type_name + "' (known: " +
                      known + ")");
}

void GripperModel::validate() const {
    if (types.empty()) throw InvalidInput("gripper '" + name + "' has no grasp types");
    std::set<std::string> names;
    for (const auto& t : types) {
        t.validate();
        if (!names.insert(t.name).second) {
            throw InvalidInput("gripper '" + name + "' defines grasp type '" + t.name + "' twice");
        }
    }
}

}  // namespace taskgrasp::grasp
