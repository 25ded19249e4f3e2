#include "taskgrasp/robot/ik.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/random.hpp"

namespace taskgrasp::robot {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Rotation error as a rotation vector in the root frame: R_goal = exp([w]) R.
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_goal) {
    const Eigen::AngleAxisd aa(R_goal * R.transpose());
    return aa.angle() * aa.axis();
}

}  // namespace

void require_rigid(const Pose& T, const std::string& what) {
    (void)pose_from_matrix(T.matrix(), what);
}

IkSolver::IkSolver(const RobotModel& model, const std::string& tip_link, const IkParams& params)
    : model_(&model), tip_(model.link_index(tip_link)), params_(params) {
    if (!(params.position_tolerance > 0) || !(params.orientation_tolerance > 0) || params.max_iterations < 1 ||
        params.max_attempts < 1 || !(params.time_budget >= 0) || !(params.damping >= 0) || !(params.max_step > 0)) {
        throw InvalidInput("IK parameters: tolerances, max_step must be > 0, iterations and attempts >= 1, "
                           "time_budget and damping >= 0");
    }
    chain_vars_ = model.chain_variables(tip_);
    if (chain_vars_.empty()) throw InvalidInput("IK: no joint variable moves link '" + tip_link + "'");
    for (int l = tip_; model.links()[l].parent_joint >= 0;) {
        const int ji = model.links()[l].parent_joint;
        chain_joints_.insert(chain_joints_.begin(), ji);
        l = model.joints()[ji].parent_link;
    }
    // Reach bound: the first movable joint's origin does not move; every later joint origin
    // (and the tip) sits at a fixed distance from the previous one.
    std::size_t first = 0;
    while (model.joints()[chain_joints_[first]].type == JointType::kFixed) ++first;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.dof());
    const Joint& j0 = model.joints()[chain_joints_[first]];
    reach_origin_ = (model.fk(zero, j0.parent_link) * j0.T_parent_joint).translation();
    reach_ = 0.0;
    for (std::size_t k = first + 1; k < chain_joints_.size(); ++k) {
        const Joint& j = model.joints()[chain_joints_[k]];
        if (j.type == JointType::kPrismatic) reach_ = std::numeric_limits<double>::infinity();
        reach_ += j.T_parent_joint.translation().norm();
    }
    if (j0.type == JointType::kPrismatic) reach_ = std::numeric_limits<double>::infinity();
    for (int ji : chain_joints_) {
        const int v = model.joints()[ji].variable;
        int col = -1;
        for (std::size_t c = 0; c < chain_vars_.size(); ++c) col = chain_vars_[c] == v ? static_cast<int>(c) : col;
        chain_cols_.push_back(v < 0 ? -1 : col);
    }
}

std::pair<double, double> IkSolver::errors(const Eigen::VectorXd& q, const Pose& T_goal) const {
    const Pose T = model_->fk(q, tip_);
    return {(T_goal.translation() - T.translation()).norm(),
            rotation_error(T.linear(), T_goal.linear()).norm()};
}

IkResult IkSolver::solve(const Pose& T_goal, const Eigen::VectorXd& q_seed, std::uint64_t seed,
                         int max_attempts) const {
    const auto t0 = Clock::now();
    require_rigid(T_goal, "IK goal T_root_tip");
    model_->check_configuration(q_seed, "IK seed");
    const RobotModel& m = *model_;
    const int n = static_cast<int>(chain_vars_.size());
    const Eigen::VectorXd& lo = m.lower_limits();
    const Eigen::VectorXd& hi = m.upper_limits();
    const double tol_p = params_.position_tolerance, tol_o = params_.orientation_tolerance;
    // Converge well inside the tolerances so that the reported solution is not marginal.
    const double goal_p = 0.1 * tol_p, goal_o = 0.1 * tol_o;

    IkResult best;
    best.q = m.clamp(q_seed);
    best.position_error = best.orientation_error = std::numeric_limits<double>::infinity();
    double best_score = std::numeric_limits<double>::infinity();

    if ((T_goal.translation() - reach_origin_).norm() > reach_ + tol_p) {
        best.status = IkStatus::kOutOfReach;
        const auto e = errors(best.q, T_goal);
        best.position_error = e.first;
        best.orientation_error = e.second;
        best.seconds = seconds_since(t0);
        return best;
    }

    const double lambda2 = params_.damping * params_.damping;
    Eigen::VectorXd q(m.dof());
    Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, n);
    std::vector<Eigen::Vector3d> axes(chain_joints_.size()), origins(chain_joints_.size());
    bool out_of_time = false;
    const int attempts = max_attempts > 0 ? max_attempts : params_.max_attempts;
    for (int attempt = 0; attempt < attempts && !out_of_time; ++attempt) {
        q = m.clamp(q_seed);
        if (attempt > 0) {
            const std::uint64_t s = derive_seed(seed, static_cast<std::uint64_t>(attempt));
            for (int k = 0; k < n; ++k) {
                const int v = chain_vars_[k];
                const double a = std::isfinite(lo[v]) ? lo[v] : -M_PI;
                const double b = std::isfinite(hi[v]) ? hi[v] : M_PI;
                q[v] = a + (b - a) * uniform01(s, static_cast<std::uint64_t>(k));
            }
        }
        ++best.attempts;
        double ep = 0.0, eo = 0.0;
        for (int it = 0; it < params_.max_iterations; ++it) {
            // Forward pass along the chain: joint axes and origins in the root frame.
            Pose T = Pose::Identity();
            for (std::size_t k = 0; k < chain_joints_.size(); ++k) {
                const Joint& j = m.joints()[chain_joints_[k]];
                const Pose T_joint = T * j.T_parent_joint;
                axes[k] = T_joint.linear() * j.axis;
                origins[k] = T_joint.translation();
                if (j.type == JointType::kFixed) {
                    T = T_joint;
                } else if (j.type == JointType::kPrismatic) {
                    T = T_joint * Eigen::Translation3d((j.multiplier * q[j.variable] + j.offset) * j.axis);
                } else {
                    T = T_joint * Eigen::AngleAxisd(j.multiplier * q[j.variable] + j.offset, j.axis);
                }
            }
            Eigen::Matrix<double, 6, 1> e;
            e.head<3>() = T_goal.translation() - T.translation();
            e.tail<3>() = rotation_error(T.linear(), T_goal.linear());
            ep = e.head<3>().norm();
            eo = e.tail<3>().norm();
            ++best.iterations;
            if (ep <= goal_p && eo <= goal_o) break;
            J.setZero();
            for (std::size_t k = 0; k < chain_joints_.size(); ++k) {
                const Joint& j = m.joints()[chain_joints_[k]];
                if (j.variable < 0) continue;
                const int col = chain_cols_[k];
                if (j.type == JointType::kPrismatic) {
                    J.block<3, 1>(0, col) += j.multiplier * axes[k];
                } else {
                    J.block<3, 1>(0, col) += j.multiplier * axes[k].cross(T.translation() - origins[k]);
                    J.block<3, 1>(3, col) += j.multiplier * axes[k];
                }
            }
            const Eigen::Matrix<double, 6, 6> A = J * J.transpose() + lambda2 * Eigen::Matrix<double, 6, 6>::Identity();
            Eigen::VectorXd dq = J.transpose() * A.ldlt().solve(e);
            const double step = dq.cwiseAbs().maxCoeff();
            if (step > params_.max_step) dq *= params_.max_step / step;
            for (int c = 0; c < n; ++c) {
                const int v = chain_vars_[c];
                q[v] = std::min(hi[v], std::max(lo[v], q[v] + dq[c]));
            }
            if ((it & 15) == 15 && params_.time_budget > 0 && seconds_since(t0) > params_.time_budget) {
                out_of_time = true;
                break;
            }
        }
        const auto err = errors(q, T_goal);
        ep = err.first;
        eo = err.second;
        const double score = ep / tol_p + eo / tol_o;
        if (score < best_score) {
            best_score = score;
            best.q = q;
            best.position_error = ep;
            best.orientation_error = eo;
        }
        if (ep <= tol_p && eo <= tol_o) {
            best.success = true;
            best.status = IkStatus::kSolved;
            break;
        }
        if (params_.time_budget > 0 && seconds_since(t0) > params_.time_budget) out_of_time = true;
    }
    if (!best.success) best.status = out_of_time ? IkStatus::kTimeBudget : IkStatus::kAttempts;
    best.seconds = seconds_since(t0);
    return best;
}

}  // namespace taskgrasp::robot
