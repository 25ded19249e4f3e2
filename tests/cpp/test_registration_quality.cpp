// The quality report of register_scans (issue 19): known answers (a box recovered and trusted;
// a single wall and a can seen from the side reported degenerate in the direction the geometry
// leaves free), thread-count independence, and bad trust parameters.
#include <gtest/gtest.h>

#include <cmath>

#include "surface_samples.hpp"
#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/random.hpp"
#include "taskgrasp/registration/gicp.hpp"

using namespace taskgrasp;
using namespace taskgrasp::registration;
using taskgrasp::testing_clouds::box_surface;

namespace {

constexpr double kDeg = M_PI / 180.0;

Pose planar_offset(const Eigen::Vector3d& pivot, double yaw, double dx, double dy) {
    Pose T = Pose::Identity();
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = pivot - T.linear() * pivot + Eigen::Vector3d(dx, dy, 0.0);
    return T;
}

// The side of a vertical cylinder (radius r, height h, axis z through the origin), a sector of
// `sector` rad facing -x as a sensor would see it, outward normals.
PointCloud cylinder_side(double r, double h, double sector, int count, std::uint64_t seed) {
    PointCloud c;
    c.points.resize(count, 3);
    c.normals.resize(count, 3);
    std::uint64_t draw = 0;
    for (int i = 0; i < count; ++i) {
        const double a = M_PI + sector * (uniform01(seed, draw++) - 0.5);
        const double z = h * uniform01(seed, draw++);
        c.points.row(i) << r * std::cos(a), r * std::sin(a), z;
        c.normals.row(i) << std::cos(a), std::sin(a), 0.0;
    }
    return c;
}

GicpParams params(Method m) {
    GicpParams p;
    p.method = m;
    p.min_points = 10;
    return p;
}

class Quality : public ::testing::TestWithParam<Method> {};

// Two views of a box (two adjacent sides and the top in common, the second also a third side)
// with a known planar offset: recovered, trusted, the report's figures sensible. (Had the views
// shared only one side and the top, sliding along that side would be free, and the report says
// so; without the top, z would be.)
constexpr int kSharedSides = (1 << 0) | (1 << 2) | (1 << 5);  // the faces x = 0, y = 0 and the top

TEST_P(Quality, BoxWithKnownOffsetIsRecoveredAndTrusted) {
    const Eigen::Vector3d size(0.10, 0.08, 0.15);
    const PointCloud target = box_surface(size, 60000.0, 1, kSharedSides);
    const PointCloud second = box_surface(size, 60000.0, 2, kSharedSides | (1 << 1));
    const Pose T_off = planar_offset(size / 2, 2.0 * kDeg, 0.008, -0.005);
    const RegistrationResult r = register_scans(second.transformed(T_off), target, params(GetParam()));
    const Pose E = r.T_target_source * T_off;
    EXPECT_LT(E.translation().norm(), 0.002);
    const RegistrationQuality& q = r.quality;
    EXPECT_EQ(q.trust, Trust::kTrusted) << kTrustReasonNames[static_cast<std::size_t>(q.reason)].name;
    EXPECT_EQ(q.reason, TrustReason::kOk);
    EXPECT_GT(q.overlap, 0.65);  // the shared faces: 0.035 of the source's 0.047 m^2
    EXPECT_LT(q.overlap, 0.85);  // the unshared side has no partner but along its edges
    EXPECT_LT(q.inlier_rmse, 0.005);
    EXPECT_GT(q.information(0), 0.05);
    EXPECT_LT(q.condition, 10.0);
    EXPECT_GT(q.radius, 0.02);
}

// A single vertical wall (normal x): x and yaw are pinned, sliding along y is not.
TEST_P(Quality, SingleWallIsDegenerateAlongIt) {
    const PointCloud wall = box_surface(Eigen::Vector3d(0.3, 0.4, 0.3), 20000.0, 3, 1 << 0);
    const PointCloud other = box_surface(Eigen::Vector3d(0.3, 0.4, 0.3), 20000.0, 4, 1 << 0);
    const Pose T_off = planar_offset(Eigen::Vector3d(0.0, 0.2, 0.15), 1.0 * kDeg, 0.01, 0.0);
    const RegistrationResult r = register_scans(other.transformed(T_off), wall, params(GetParam()));
    const RegistrationQuality& q = r.quality;
    EXPECT_EQ(q.trust, Trust::kUntrusted);
    EXPECT_TRUE(r.converged) << r.reason;
    EXPECT_EQ(q.reason, TrustReason::kDegenerate);
    EXPECT_LT(q.information(0), 0.01);
    EXPECT_GT(std::abs(q.weak_direction.y()), 0.95) << q.weak_direction.transpose();
    EXPECT_GT(q.condition, 100.0);
}

// A can seen from one side: x and y are pinned by the curved face, the turn about its axis is
// not. Yaw in the report is about the inliers' centroid, a distance d in front of the axis, so
// the free turn shows as yaw with the matching sideways shift: (0, -d, radius), normalised.
TEST_P(Quality, CylinderSideIsDegenerateInYaw) {
    const PointCloud target = cylinder_side(0.0525, 0.22, 120.0 * kDeg, 3000, 5);
    const PointCloud second = cylinder_side(0.0525, 0.22, 120.0 * kDeg, 3000, 6);
    const Pose T_off = planar_offset(Eigen::Vector3d::Zero(), 2.0 * kDeg, 0.004, -0.003);
    const RegistrationResult r = register_scans(second.transformed(T_off), target, params(GetParam()));
    const RegistrationQuality& q = r.quality;
    EXPECT_EQ(q.trust, Trust::kUntrusted);
    EXPECT_TRUE(r.converged) << r.reason;
    EXPECT_EQ(q.reason, TrustReason::kDegenerate);
    const double d = 0.0525 * std::sin(60.0 * kDeg) / (60.0 * kDeg);  // centroid of the arc to the axis
    const Eigen::Vector3d turn = Eigen::Vector3d(0.0, -d, q.radius).normalized();
    EXPECT_GT(std::abs(q.weak_direction.dot(turn)), 0.95) << q.weak_direction.transpose();
    EXPECT_NEAR(q.radius, std::sqrt(0.0525 * 0.0525 - d * d), 0.002);
    EXPECT_GT(q.information(1), 0.05);  // the other two directions are pinned
    EXPECT_GT(q.condition, 100.0);
}

TEST_P(Quality, SameReportForAnyThreadCount) {
    const Eigen::Vector3d size(0.10, 0.08, 0.15);
    const PointCloud target = box_surface(size, 60000.0, 1, kSharedSides);
    const PointCloud source =
        box_surface(size, 60000.0, 2, kSharedSides | (1 << 1)).transformed(planar_offset(size / 2, 0.05, 0.01, 0.0));
    GicpParams p = params(GetParam());
    p.threads = 1;
    const RegistrationQuality a = register_scans(source, target, p).quality;
    for (const int threads : {2, 3}) {
        p.threads = threads;
        const RegistrationQuality b = register_scans(source, target, p).quality;
        EXPECT_EQ(a.inliers, b.inliers);
        EXPECT_EQ(a.inlier_rmse, b.inlier_rmse);
        EXPECT_TRUE(a.information == b.information);
        EXPECT_TRUE(a.weak_direction == b.weak_direction);
        EXPECT_EQ(a.reason, b.reason);
    }
}

INSTANTIATE_TEST_SUITE_P(Methods, Quality, ::testing::Values(Method::kGicp3P, Method::kGicp6P),
                         [](const ::testing::TestParamInfo<Method>& p) { return std::string(to_string(p.param)); });

TEST(QualityReport, NotAttemptedAndNotConvergedAreUntrusted) {
    const PointCloud box = box_surface(Eigen::Vector3d(0.1, 0.1, 0.1), 20000.0, 7);
    GicpParams p;
    p.min_points = static_cast<int>(box.size()) + 1;
    RegistrationResult r = register_scans(box, box, p);
    EXPECT_EQ(r.quality.trust, Trust::kUntrusted);
    EXPECT_EQ(r.quality.reason, TrustReason::kTooFewPoints);
    p = GicpParams();
    p.max_iterations = 1;
    r = register_scans(box.transformed(planar_offset(Eigen::Vector3d::Zero(), 0.1, 0.02, 0.0)), box, p);
    ASSERT_FALSE(r.converged);
    EXPECT_EQ(r.quality.reason, TrustReason::kNotConverged);
}

TEST(QualityReport, LowOverlapIsUntrusted) {
    // Of the source's three faces only one is in the target: an overlap of a third, plus the
    // strips along the shared edges within the inlier distance (2 cm of 30 cm on two faces).
    const Eigen::Vector3d size(0.3, 0.3, 0.3);
    const PointCloud target = box_surface(size, 4000.0, 8, (1 << 0) | (1 << 2));
    const PointCloud source = box_surface(size, 4000.0, 9, (1 << 0) | (1 << 3) | (1 << 5));
    GicpParams p;
    p.min_points = 10;
    p.trust.min_overlap = 0.5;
    const RegistrationResult r = register_scans(source, target, p);
    EXPECT_NEAR(r.quality.overlap, 1.0 / 3.0 + 2.0 * (0.02 / 0.3) / 3.0, 0.04);
    EXPECT_EQ(r.quality.reason, TrustReason::kLowOverlap);
}

TEST(QualityReport, BadTrustParametersAreRejected) {
    const PointCloud box = box_surface(Eigen::Vector3d(0.1, 0.1, 0.1), 20000.0, 7);
    for (int k = 0; k < 4; ++k) {
        GicpParams p;
        if (k == 0) p.trust.inlier_distance = 0.0;
        if (k == 1) p.trust.min_overlap = 1.5;
        if (k == 2) p.trust.max_rmse = std::nan("");
        if (k == 3) p.trust.max_condition = 0.5;
        EXPECT_THROW(p.validate(), InvalidInput) << k;
        EXPECT_THROW(register_scans(box, box, p), InvalidInput) << k;
    }
}

}  // namespace
