#include "taskgrasp/planning/cartesian.hpp"

#include <cmath>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp::planning {

namespace {

void check(const CartesianParams& p) {
    if (!(p.step > 0) || !(p.angle_step > 0) || !(p.max_joint_step > 0)) {
        throw InvalidInput("Cartesian parameters: step, angle_step and max_joint_step must be > 0");
    }
}

}  // namespace

std::vector<Pose> straight_line(const Pose& from, const Pose& to, const CartesianParams& params) {
    check(params);
    const double dist = (to.translation() - from.translation()).norm();
    const Eigen::Quaterniond qa(from.linear()), qb(to.linear());
    const double angle = qa.angularDistance(qb);
    const int n = std::max(1, static_cast<int>(std::max(std::ceil(dist / params.step - 1e-9),
                                                        std::ceil(angle / params.angle_step - 1e-9))));
    std::vector<Pose> out;
    out.reserve(n + 1);
    for (int k = 0; k <= n; ++k) {
        const double t = static_cast<double>(k) / n;
        Pose T = Pose::Identity();
        T.linear() = qa.slerp(t, qb).toRotationMatrix();
        T.translation() = (1 - t) * from.translation() + t * to.translation();
        out.push_back(T);
    }
    return out;
}

CartesianPath cartesian_path(const robot::IkSolver& ik, const Eigen::VectorXd& q_start, const Pose& T_B_to,
                             const CartesianParams& params) {
    check(params);
    robot::require_rigid(T_B_to, "Cartesian goal T_B_tip");
    ik.model().check_configuration(q_start, "Cartesian start q");
    CartesianPath out;
    const Pose from = ik.model().fk(q_start, ik.tip_link());
    out.waypoints = straight_line(from, T_B_to, params);
    out.q.push_back(q_start);
    for (std::size_t k = 1; k < out.waypoints.size(); ++k) {
        const robot::IkResult r = ik.solve(out.waypoints[k], out.q.back(), 0, 1);
        if (!r.success) {
            out.failed_waypoint = static_cast<int>(k);
            out.message = "IK failed at waypoint " + std::to_string(k) + " of " + std::to_string(out.waypoints.size() - 1);
            return out;
        }
        double jump = 0.0;
        for (int v : ik.chain()) jump = std::max(jump, std::abs(r.q[v] - out.q.back()[v]));
        if (jump > params.max_joint_step) {
            out.failed_waypoint = static_cast<int>(k);
            out.message = "joint jump of " + std::to_string(jump) + " rad at waypoint " + std::to_string(k) +
                          " (IK continuity lost)";
            return out;
        }
        out.q.push_back(r.q);
    }
    out.success = true;
    return out;
}

}  // namespace taskgrasp::planning
