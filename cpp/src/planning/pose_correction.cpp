#include "taskgrasp/planning/pose_correction.hpp"

#include <cmath>

#include "taskgrasp/robot/ik.hpp"

namespace taskgrasp::planning {

Pose correct_grasp_pose(const Pose& T_corr, const Pose& T_W_G0) {
    robot::require_rigid(T_corr, "pose correction T_corr");
    robot::require_rigid(T_W_G0, "pose correction T_W_G0");
    return T_corr * T_W_G0;
}

Pose correct_base_pose(const Pose& T_corr, const Pose& T_W_B0, const Pose& T_W_G0) {
    robot::require_rigid(T_W_B0, "pose correction T_W_B0");
    const Pose T_W_G1 = correct_grasp_pose(T_corr, T_W_G0);
    const Eigen::Matrix3d R = T_corr.linear();
    Pose T_W_B1 = Pose::Identity();
    T_W_B1.linear() = R * T_W_B0.linear();
    T_W_B1.translation() = T_W_G1.translation() - R * (T_W_G0.translation() - T_W_B0.translation());
    return T_W_B1;
}

Pose correct_base_pose_planar(const Pose& T_corr, const Pose& T_W_B0, const Pose& T_W_G0) {
    const Pose B1 = correct_base_pose(T_corr, T_W_B0, T_W_G0);
    const Eigen::Vector3d x0 = T_W_B0.linear().col(0), x1 = B1.linear().col(0);
    const double dyaw = std::atan2(x1.y(), x1.x()) - std::atan2(x0.y(), x0.x());
    Pose out = T_W_B0;
    out.linear() = Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * T_W_B0.linear();
    out.translation().x() = B1.translation().x();
    out.translation().y() = B1.translation().y();
    return out;
}

}  // namespace taskgrasp::planning
