// GICP's pair weight M = (C_t + R C_s R^T)^-1 for Segal et al.'s plane covariances, in closed
// form (internal header: gicp.cpp, gicp_target.cpp, quality.cpp, tests/cpp).
//
// Why not the 3x3 inverse: every plane covariance is C = U diag(eps, 1, 1) U^T = I - a u u^T
// with a = 1 - eps and u the point's surface axis, so C_t + R C_s R^T = 2 I - a (n n^T + m m^T)
// with n the target's axis and m = R u_s the rotated source axis: a rank-2 change of 2 I, whose
// inverse Woodbury's identity gives from n . m alone. GICP evaluates it for every pair at every
// trial step of Levenberg-Marquardt (mahalanobis_per_step); the general form (two 3x3 products
// and an inverse, ~180 flops) was a quarter of GICP_6P's time (perf, docs/registration.md), the
// closed form is ~25 flops for the cost and ~45 for the matrix.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace taskgrasp::registration::detail {

/// C_i = I - (1 - eps) u_i u_i^T, kept as the unit axes u_i (the smallest principal axis of each
/// point's neighbourhood: its surface normal, up to sign) and eps.
struct PlaneCovariances {
    std::vector<Eigen::Vector3d> axes;
    double eps = 1e-3;

    std::size_t size() const { return axes.size(); }
    /// C_i as a matrix (for checks and reports; GICP itself uses PlanePairWeight).
    Eigen::Matrix3d matrix(std::size_t i) const {
        return Eigen::Matrix3d::Identity() - (1.0 - eps) * axes[i] * axes[i].transpose();
    }
};

/// M = (C_t + R C_s R^T)^-1 for the target axis n and the rotated source axis m (unit vectors)
/// of two plane covariances with the same eps in (0, 1]:
///   M = I / 2 - V B^-1 V^T / 4,  V = [n m],  B = [[p, q], [q, p]],  p = 1/2 - 1/a,  q = (n . m) / 2.
/// B^-1 = [[p, -q], [-q, p]] / ((p - q)(p + q)); (p - q)(p + q) >= eps / a^2 > 0 (the least at
/// n = +-m), so it is always defined.
class PlanePairWeight {
   public:
    PlanePairWeight(const Eigen::Vector3d& n, const Eigen::Vector3d& m, double eps) : n_(n), m_(m) {
        // With P = a p = -(1 + eps) / 2 and Q = a q = a (n . m) / 2, p / det = a P / ((P - Q)(P + Q)):
        // no division by a, so eps = 1 (a = 0, C = I, M = I / 2) needs no case of its own. The
        // factors are written with 1 - n . m = |n - m|^2 / 2 and 1 + n . m = |n + m|^2 / 2, which
        // keep their digits where the axes are (anti)parallel and det is smallest (>= eps).
        const double a = 1.0 - eps;
        const double minus = 0.5 * (n - m).squaredNorm(), plus = 0.5 * (n + m).squaredNorm();
        const double det = 0.25 * (minus + eps * plus) * (plus + eps * minus);  // (P + Q)(P - Q)
        p_over_ = -0.125 * a * (1.0 + eps) / det;
        q_over_ = 0.125 * a * a * n.dot(m) / det;
    }

    /// r^T M r.
    double quadratic(const Eigen::Vector3d& r) const {
        const double alpha = n_.dot(r), beta = m_.dot(r);
        return 0.5 * r.squaredNorm() - (p_over_ * (alpha * alpha + beta * beta) - 2.0 * q_over_ * alpha * beta);
    }

    /// M itself (symmetric).
    Eigen::Matrix3d matrix() const {
        Eigen::Matrix3d M = 0.5 * Eigen::Matrix3d::Identity();
        M.noalias() -= p_over_ * (n_ * n_.transpose() + m_ * m_.transpose());
        M.noalias() += q_over_ * (n_ * m_.transpose() + m_ * n_.transpose());
        return M;
    }

   private:
    Eigen::Vector3d n_, m_;
    double p_over_ = 0.0, q_over_ = 0.0;
};

}  // namespace taskgrasp::registration::detail
