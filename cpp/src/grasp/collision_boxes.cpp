#include "taskgrasp/grasp/collision_boxes.hpp"

#include <cmath>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp::grasp {

std::array<Eigen::Vector3d, 8> AlignedBox::corners() const {
    std::array<Eigen::Vector3d, 8> c;
    for (int i = 0; i < 8; ++i) {
        c[i] = {(i & 1) ? max.x() : min.x(), (i & 2) ? max.y() : min.y(), (i & 4) ? max.z() : min.z()};
    }
    return c;
}

GripperBoxes gripper_boxes(const GraspType& type, double resolution) {
    if (!(resolution > 0.0) || !std::isfinite(resolution)) {
        throw InvalidInput("collision box resolution must be a positive distance in m");
    }
    const Eigen::Vector3d grow = Eigen::Vector3d::Constant(resolution);
    GripperBoxes b;
    b.tips.min = Eigen::Vector3d::Constant(1e300);
    b.tips.max = Eigen::Vector3d::Constant(-1e300);
    for (const auto& c : type.fingers) {
        for (const Eigen::Vector3d& p : {c.start, Eigen::Vector3d(c.start + c.length * c.direction)}) {
            b.tips.min = b.tips.min.cwiseMin(p);
            b.tips.max = b.tips.max.cwiseMax(p);
        }
    }
    b.tips.min -= grow;
    b.tips.max += grow;
    if (type.constraints.empty()) {
        b.wrist = b.tips;
        return b;
    }
    b.wrist.min = Eigen::Vector3d::Constant(1e300);
    b.wrist.max = Eigen::Vector3d::Constant(-1e300);
    for (const auto& c : type.constraints) {
        b.wrist.min = b.wrist.min.cwiseMin(c.min);
        b.wrist.max = b.wrist.max.cwiseMax(c.max);
    }
    b.wrist.min -= grow;
    b.wrist.max += grow;
    return b;
}

AlignedBox world_box(const AlignedBox& box_g, const Pose& T_W_g) {
    AlignedBox out;
    out.min = Eigen::Vector3d::Constant(1e300);
    out.max = Eigen::Vector3d::Constant(-1e300);
    for (const auto& c : box_g.corners()) {
        const Eigen::Vector3d p = T_W_g * c;
        out.min = out.min.cwiseMin(p);
        out.max = out.max.cwiseMax(p);
    }
    return out;
}

bool passes_below_plane(const GripperBoxes& boxes, const Pose& T_W_g, const Eigen::Vector4d& plane,
                        double tolerance) {
    const Eigen::Vector3d n = plane.head<3>();
    for (const AlignedBox* box : {&boxes.tips, &boxes.wrist}) {
        for (const auto& c : box->corners()) {
            if (n.dot(T_W_g * c) + plane.w() < -tolerance) return true;
        }
    }
    return false;
}

}  // namespace taskgrasp::grasp
