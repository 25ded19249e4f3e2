// GICP's closed-form pair weight (cpp/src/registration/plane_weight.hpp) against the general
// form it replaces, (C_t + R C_s R^T)^-1 by a 3x3 inverse: random axes and rotations, the
// parallel, antiparallel and perpendicular cases (where the 2x2 system is most and least
// conditioned), and every eps the parameters allow.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <random>

#include "../../cpp/src/registration/plane_weight.hpp"

using taskgrasp::registration::detail::PlaneCovariances;
using taskgrasp::registration::detail::PlanePairWeight;

namespace {

Eigen::Matrix3d general(const Eigen::Vector3d& n, const Eigen::Vector3d& u_s, const Eigen::Matrix3d& R, double eps) {
    PlaneCovariances c;
    c.eps = eps;
    c.axes = {n, u_s};
    return (c.matrix(0) + R * c.matrix(1) * R.transpose()).inverse();
}

void expect_same(const Eigen::Vector3d& n, const Eigen::Vector3d& u_s, const Eigen::Matrix3d& R, double eps,
                 const Eigen::Vector3d& r) {
    const Eigen::Matrix3d M = general(n, u_s, R, eps);
    const PlanePairWeight w(n, R * u_s, eps);
    // The weight reaches 1 / (2 eps) along a shared axis: compare relative to its size, and to
    // the digits the general inverse itself loses (its condition number is up to 1 / eps).
    const double scale = M.norm() * std::max(1.0, 1e-4 / eps);
    EXPECT_LE((w.matrix() - M).norm(), 1e-10 * scale) << "eps " << eps << "\n" << M << "\n" << w.matrix();
    EXPECT_NEAR(w.quadratic(r), r.dot(M * r), 1e-10 * scale * r.squaredNorm());
    EXPECT_LE((w.matrix() - w.matrix().transpose()).norm(), 1e-12 * scale);
}

}  // namespace

TEST(PlanePairWeight, MatchesTheGeneralInverseForRandomAxesAndRotations) {
    std::mt19937 rng(7);
    std::normal_distribution<double> g(0.0, 1.0);
    auto unit = [&] { return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized(); };
    for (const double eps : {1e-3, 1e-6, 0.05, 0.5, 1.0}) {
        for (int k = 0; k < 200; ++k) {
            const Eigen::Matrix3d R = Eigen::AngleAxisd(3.0 * g(rng), unit()).toRotationMatrix();
            expect_same(unit(), unit(), R, eps, Eigen::Vector3d(g(rng), g(rng), g(rng)));
        }
    }
}

TEST(PlanePairWeight, ParallelAntiparallelAndPerpendicularAxes) {
    const Eigen::Vector3d n = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
    const Eigen::Vector3d perp = n.unitOrthogonal();
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    const Eigen::Vector3d r(0.01, -0.02, 0.005);
    for (const double eps : {1e-3, 1e-6, 0.3}) {
        expect_same(n, n, I, eps, r);
        expect_same(n, -n, I, eps, r);
        expect_same(n, perp, I, eps, r);
        // Nearly parallel: the 2x2 determinant is smallest here.
        expect_same(n, (n + 1e-7 * perp).normalized(), I, eps, r);
    }
    // Known answer, shared axis: weight 1 / (2 eps) along it, 1 / 2 across.
    const PlanePairWeight w(n, n, 1e-3);
    EXPECT_NEAR(w.quadratic(n), 1.0 / (2.0 * 1e-3), 1e-6);
    EXPECT_NEAR(w.quadratic(perp), 0.5, 1e-12);
}
