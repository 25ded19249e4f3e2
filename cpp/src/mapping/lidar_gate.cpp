#include "taskgrasp/mapping/lidar_gate.hpp"

namespace taskgrasp::mapping {

const char* to_string(LidarGateRow row) {
    switch (row) {
        case LidarGateRow::kNavigation:
            return "navigation";
        case LidarGateRow::kNotPossible:
            return "not possible";
        case LidarGateRow::kNavigationEnded:
            return "navigation ended";
        case LidarGateRow::kMovingArm:
            return "moving arm/gripper";
        case LidarGateRow::kScanning:
            return "scanning";
    }
    return "unknown";
}

LidarGate lidar_gate(const RobotMotion& m) {
    if (!m.base_stationary) {
        if (!m.manipulator_moving) return {true, true, LidarGateRow::kNavigation};
        return {false, false, LidarGateRow::kNotPossible};
    }
    if (!m.manipulator_moving) return {true, false, LidarGateRow::kNavigationEnded};
    if (!m.movement_predefined) return {false, false, LidarGateRow::kMovingArm};
    return {true, true, LidarGateRow::kScanning};
}

}  // namespace taskgrasp::mapping
