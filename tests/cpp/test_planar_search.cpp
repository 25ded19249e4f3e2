// The correlative x / y / yaw search and GICP's planar mode: known offsets are recovered, the
// odometry is kept when nothing is better, the pinned degrees of freedom stay put, bad input
// is a typed error.
#include <gtest/gtest.h>

#include <cmath>

#include "surface_samples.hpp"
#include "taskgrasp/core/error.hpp"
#include "taskgrasp/registration/gicp.hpp"
#include "taskgrasp/registration/planar_search.hpp"

using namespace taskgrasp;
using namespace taskgrasp::registration;
using taskgrasp::testing_clouds::box_surface;

namespace {

constexpr double kDeg = M_PI / 180.0;

// An asymmetric object: a 9 x 6 x 15 cm box with a 4 x 10 x 3 cm handle on one side, standing
// 1.3 m from the origin (as the object stands from the robot), bottom faces left out.
PointCloud object(std::uint64_t seed, int box_faces = 0x3f & ~(1 << 4)) {
    PointCloud body = box_surface({0.09, 0.06, 0.15}, 60000.0, seed, box_faces);
    PointCloud handle = box_surface({0.04, 0.10, 0.03}, 60000.0, seed + 1, 0x3f & ~(1 << 4));
    for (Eigen::Index i = 0; i < handle.points.rows(); ++i) handle.points.row(i) += Eigen::RowVector3d(0.09, -0.02, 0.08);
    PointCloud c;
    c.points.resize(body.points.rows() + handle.points.rows(), 3);
    c.normals.resize(c.points.rows(), 3);
    c.points << body.points, handle.points;
    c.normals << body.normals, handle.normals;
    for (Eigen::Index i = 0; i < c.points.rows(); ++i) c.points.row(i) += Eigen::RowVector3d(1.3, 0.0, 0.72);
    return c;
}

Pose planar_motion(double yaw, double x, double y) {
    Pose T = Pose::Identity();
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, 0.0);
    return T;
}

// Mean distance (m) over `pts` between where two transforms put them.
double mean_difference(const Pose& A, const Pose& B, const Points& pts) {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < pts.rows(); ++i) {
        const Eigen::Vector3d p = pts.row(i).transpose();
        sum += (A * p - B * p).norm();
    }
    return sum / static_cast<double>(pts.rows());
}

}  // namespace

TEST(PlanarSearch, RecoversABaseErrorFarBeyondGicpsCorrespondenceDistance) {
    const PointCloud target = object(11);
    // The scan as a robot 8 deg and (-0.20, 0.14) m off its believed pose would see it: the
    // true transform from the scan's frame to the target's is this planar motion.
    const Pose T_true = planar_motion(8.0 * kDeg, 0.20, -0.14);
    const PointCloud source = object(21).transformed(T_true.inverse());
    const PlanarSearchResult r = planar_search(source, target);
    // Within about one step of the 1 cm / 1 deg grid, over the object.
    EXPECT_LT(mean_difference(r.T_target_source, T_true, source.points), 0.012);
    EXPECT_NEAR(r.yaw, 8.0 * kDeg, 1.01 * kDeg);
    EXPECT_GT(r.score, static_cast<int>(1.5 * source.size()));
    EXPECT_EQ(r.points, static_cast<int>(source.size()));
    EXPECT_EQ(r.hypotheses, 25L * 61 * 61);  // defaults: +-12 steps of yaw, +-30 of offset
}

TEST(PlanarSearch, KeepsTheOdometryWhenTheCloudsAlreadyAgree) {
    const PointCloud target = object(31);
    const PlanarSearchResult r = planar_search(target, target);
    EXPECT_EQ(r.score, 2 * r.points);
    EXPECT_NEAR(r.yaw, 0.0, 1e-12);
    EXPECT_NEAR(r.offset.norm(), 0.0, 1e-12);
    EXPECT_TRUE(r.T_target_source.isApprox(Pose::Identity(), 1e-12));
}

TEST(PlanarSearch, NormalsTellOppositeFacesApart) {
    // Only the +x face of the body in the source, the -x face of a copy 9 cm away in the target:
    // without normals the faces would overlap after a 9 cm shift; with them nothing matches.
    const PointCloud source = box_surface({0.09, 0.06, 0.15}, 60000.0, 41, 1 << 1);
    const PointCloud target = box_surface({0.09, 0.06, 0.15}, 60000.0, 42, 1 << 0);
    PlanarSearchParams p;
    p.max_yaw = 0.0;
    const PlanarSearchResult r = planar_search(source, target, p);
    EXPECT_EQ(r.score, 0);
    EXPECT_TRUE(r.T_target_source.isApprox(Pose::Identity(), 1e-12));  // ties keep the odometry
}

TEST(PlanarSearch, SameResultForAnyThreadCount) {
    const PointCloud target = object(51);
    const PointCloud source = object(52).transformed(planar_motion(-5.0 * kDeg, -0.1, 0.07));
    PlanarSearchParams one, two;
    one.threads = 1;
    two.threads = 2;
    const PlanarSearchResult a = planar_search(source, target, one);
    const PlanarSearchResult b = planar_search(source, target, two);
    EXPECT_EQ(a.score, b.score);
    EXPECT_TRUE(a.T_target_source.isApprox(b.T_target_source, 0.0));
}

TEST(PlanarSearch, RejectsBadInput) {
    const PointCloud good = object(61);
    PointCloud no_normals(good.points);
    EXPECT_THROW(planar_search(no_normals, good), InvalidInput);
    EXPECT_THROW(planar_search(good, PointCloud()), InvalidInput);
    PointCloud nan_cloud = good;
    nan_cloud.points(3, 1) = std::nan("");
    EXPECT_THROW(planar_search(nan_cloud, good), InvalidInput);
    PlanarSearchParams p;
    p.offset_step = 0.0;
    EXPECT_THROW(planar_search(good, good, p), InvalidInput);
    p = {};
    p.max_yaw = -0.1;
    EXPECT_THROW(planar_search(good, good, p), InvalidInput);
    p = {};
    p.radius = std::nan("");
    EXPECT_THROW(planar_search(good, good, p), InvalidInput);
    p = {};
    p.offset_step = 1e-5;  // 30,000 steps each side
    EXPECT_THROW(planar_search(good, good, p), ResourceLimit);
    p = {};
    p.threads = -1;
    EXPECT_THROW(planar_search(good, good, p), InvalidInput);
}

TEST(PlanarGicp, RecoversAPlanarOffsetAndLeavesTheRestOfTheInitialGuess) {
    const PointCloud target = object(71);
    const Pose T_true = planar_motion(3.0 * kDeg, 0.02, -0.015);
    const PointCloud source = object(72).transformed(T_true.inverse());
    // An initial guess with a tilt and a height the planar mode may not touch: every increment
    // is a planar motion D, so the result is D * initial.
    Pose initial = Pose::Identity();
    initial.translation().z() = 0.004;
    initial.linear() = Eigen::AngleAxisd(0.5 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
    for (const Method m : {Method::kGicp3P, Method::kGicp6P}) {
        GicpParams p;
        p.method = m;
        p.planar = true;
        const RegistrationResult r = register_scans(source, target, p);
        ASSERT_TRUE(r.converged) << r.reason;
        EXPECT_LT(mean_difference(r.T_target_source, T_true, source.points), 0.003);
        const RegistrationResult tilted = register_scans(source, target, p, initial);
        const Pose D = tilted.T_target_source * initial.inverse();
        EXPECT_NEAR(D.translation().z(), 0.0, 1e-9);
        EXPECT_NEAR(D.linear()(2, 2), 1.0, 1e-9);
        EXPECT_GT(D.translation().head<2>().norm(), 0.01);  // it did move in the plane
    }
}
