#include <gtest/gtest.h>

#include <cmath>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/sim/lidar.hpp"
#include "taskgrasp/sim/primitives.hpp"

using namespace taskgrasp;
using namespace taskgrasp::sim;

namespace {

constexpr double kDeg = M_PI / 180.0;

// A wall (plane x = 1.5, facing -x) and a box in front of it, both analytic.
Scene wall_scene() {
    Scene scene("wall");
    Pose T = Pose::Identity();
    T.translation() << 1.55, 0, 0;
    scene.add_element("wall", ElementKind::kWall, T, {make_centered_box(Eigen::Vector3d(0.1, 8, 8))});
    T.translation() << 1.0, 0.0, 0.0;
    scene.add_element("box", ElementKind::kObject, T, {make_centered_box(Eigen::Vector3d(0.2, 0.2, 0.2))});
    return scene;
}

// Distance from p to the surface of the axis-aligned box (centre c, half extents h).
double box_surface_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& c, const Eigen::Vector3d& h) {
    const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
    const double outside = q.cwiseMax(0.0).norm();
    const double inside = std::min(q.maxCoeff(), 0.0);
    return std::abs(outside + inside);
}

}  // namespace

TEST(Hokuyo, BeamLayoutAndCount) {
    const HokuyoParams p;
    const Points d = hokuyo_directions(p);
    ASSERT_EQ(d.rows(), 682);
    EXPECT_NEAR(std::atan2(d(0, 1), d(0, 0)), -0.5 * 239.77 * kDeg, 1e-4);
    EXPECT_NEAR(std::atan2(d(681, 1), d(681, 0)), 0.5 * 239.77 * kDeg, 1e-4);
    for (Eigen::Index b = 1; b < d.rows(); ++b) {
        const double step = std::acos(std::clamp(d.row(b).dot(d.row(b - 1)), -1.0, 1.0));
        EXPECT_NEAR(step, 0.352 * kDeg, 0.001 * kDeg);  // 0.352 deg a step
        EXPECT_DOUBLE_EQ(d(b, 2), 0.0);                  // scan plane is x-y of E
    }
    const Pose T = view_frame(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 1));
    const auto poses = hokuyo_sweep_poses(T, p);
    EXPECT_EQ(poses.size(), static_cast<std::size_t>(std::floor(40.0 / 0.25 + 1e-9)) + 1);
    // Lines rotate about E's y axis, symmetric about the view pose.
    const Eigen::Vector3d y = T.linear().col(1);
    for (const auto& P : poses) {
        EXPECT_TRUE(P.linear().col(1).isApprox(y, 1e-12));
        EXPECT_TRUE(P.translation().isApprox(T.translation()));
    }
    const double first = std::acos(poses.front().linear().col(0).dot(T.linear().col(0)));
    EXPECT_NEAR(first, 20.0 * kDeg, 1e-9);
}

TEST(Hokuyo, NoiseStatisticsMatchSigma) {
    const Scene scene = wall_scene();
    const RayCaster caster(scene);
    HokuyoParams noisy, exact;
    exact.range.range_sigma = 0.0;
    const Pose T = view_frame(Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(1.5, 0, 0.5));
    const Scan a = hokuyo_sweep(caster, T, noisy, 11, 2);
    const Scan b = hokuyo_sweep(caster, T, exact, 11, 2);
    ASSERT_EQ(a.size(), b.size());  // no return falls out of range at 1.5 m with 1 cm noise
    double sum = 0, sum2 = 0;
    for (Eigen::Index i = 0; i < a.points_E.rows(); ++i) {
        ASSERT_EQ(a.line(i), b.line(i));
        ASSERT_EQ(a.beam(i), b.beam(i));
        const double e = a.points_E.row(i).norm() - b.points_E.row(i).norm();
        sum += e;
        sum2 += e * e;
    }
    const double n = static_cast<double>(a.size());
    EXPECT_GT(n, 10000);
    EXPECT_NEAR(sum / n, 0.0, 3 * 0.01 / std::sqrt(n) + 1e-5);
    EXPECT_NEAR(std::sqrt(sum2 / n - (sum / n) * (sum / n)), 0.01, 0.0005);
}

TEST(Hokuyo, PointsLieOnTrueSurfacesWithinNoise) {
    const Scene scene = wall_scene();
    const RayCaster caster(scene);
    HokuyoParams p;
    const Pose T = view_frame(Eigen::Vector3d(0.1, -0.3, 0.6), Eigen::Vector3d(1.0, 0, 0));
    const Scan scan = hokuyo_sweep(caster, T, p, 5);
    const Points W = scan.points_W();
    const Points origins = scan.origins_W();
    int on_box = 0;
    for (Eigen::Index i = 0; i < W.rows(); ++i) {
        const Eigen::Vector3d q = W.row(i).transpose();
        double dist;
        if (scan.element_id(i) == 1) {
            dist = box_surface_distance(q, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Constant(0.1));
            ++on_box;
        } else {
            dist = std::abs(q.x() - 1.5);
        }
        EXPECT_LT(dist, 5 * 0.01 + 1e-6);  // within 5 sigma along the beam
        // The true normal faces the sensor (front faces only return).
        const Eigen::Vector3d to_sensor = origins.row(i).transpose() - q;
        EXPECT_GT(scan.true_normals_W.row(i).dot(to_sensor), 0.0);
    }
    EXPECT_GT(on_box, 200);
}

TEST(Hokuyo, GrazingReturnsAreDroppedAndCounted) {
    // Sensor 2 cm above a large floor, looking along it: most beams meet it very obliquely.
    Scene scene("floor");
    Pose T = Pose::Identity();
    T.translation() << 0, 0, -0.05;
    scene.add_element("floor", ElementKind::kFloor, T, {make_centered_box(Eigen::Vector3d(20, 20, 0.1))});
    const RayCaster caster(scene);
    HokuyoParams p;
    p.sweep = 0.0;
    const Pose E = view_frame(Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d(1.0, 0, 0.0));
    const Scan scan = hokuyo_sweep(caster, E, p, 1);
    EXPECT_GT(scan.stats.grazing, 0u);
    EXPECT_EQ(scan.stats.rays, scan.stats.returns + scan.stats.no_hit + scan.stats.out_of_range +
                                   scan.stats.grazing);
    for (Eigen::Index i = 0; i < scan.points_E.rows(); ++i) {
        const Eigen::Vector3d d = (E.linear() * scan.points_E.row(i).transpose()).normalized();
        EXPECT_GE(-d.dot(scan.true_normals_W.row(i).transpose()), std::cos(p.range.max_incidence) - 1e-12);
        EXPECT_LE(scan.points_E.row(i).norm(), p.range.max_range);
    }
}

TEST(Hokuyo, DeterministicAcrossThreadsAndSeeds) {
    const Scene scene = wall_scene();
    const RayCaster caster(scene);
    const Pose T = view_frame(Eigen::Vector3d(0, 0.2, 0.4), Eigen::Vector3d(1.0, 0, 0));
    const HokuyoParams p;
    const Scan a = hokuyo_sweep(caster, T, p, 9, 1), b = hokuyo_sweep(caster, T, p, 9, 2);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(a.points_E, b.points_E);
    const Scan c = hokuyo_sweep(caster, T, p, 10, 2);
    EXPECT_NE(a.points_E, c.points_E);
}

TEST(Velodyne, LayoutAndRanges) {
    const VelodyneParams p;
    const Points d = velodyne_directions(p);
    ASSERT_EQ(d.rows(), 32 * 2250);
    double min_el = 1, max_el = -1;
    for (Eigen::Index i = 0; i < d.rows(); ++i) {
        const double el = std::asin(d(i, 2));
        min_el = std::min(min_el, el);
        max_el = std::max(max_el, el);
    }
    EXPECT_NEAR(min_el, -30.67 * kDeg, 1e-4);
    EXPECT_NEAR(max_el, 10.67 * kDeg, 1e-4);
    const Scene scene = wall_scene();
    const RayCaster caster(scene);
    Pose T = Pose::Identity();
    T.translation() << 0, 0, 1.8;
    const Scan scan = velodyne_scan(caster, T, p, 3);
    EXPECT_EQ(scan.stats.rays, static_cast<std::size_t>(32 * 2250));
    EXPECT_GT(scan.size(), 0u);
    for (Eigen::Index i = 0; i < scan.points_E.rows(); ++i) {
        EXPECT_GE(scan.points_E.row(i).norm(), p.range.min_range);
        EXPECT_LE(scan.points_E.row(i).norm(), p.range.max_range);
    }
}

TEST(Lidar, RejectsBadParameters) {
    const Scene scene = wall_scene();
    const RayCaster caster(scene);
    const Pose T = view_frame(Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(1, 0, 0.5));
    HokuyoParams p;
    p.range.max_range = -1;
    EXPECT_THROW(hokuyo_sweep(caster, T, p, 0), InvalidInput);
    p = HokuyoParams{};
    p.beams = 1;
    EXPECT_THROW(hokuyo_sweep(caster, T, p, 0), InvalidInput);
    p = HokuyoParams{};
    p.sweep_step = 0;
    EXPECT_THROW(hokuyo_sweep(caster, T, p, 0), InvalidInput);
    p = HokuyoParams{};
    p.range.range_sigma = -0.1;
    EXPECT_THROW(hokuyo_sweep(caster, T, p, 0), InvalidInput);
    EXPECT_THROW(simulate_scan(caster, {}, hokuyo_directions(HokuyoParams{}), RangeModel{}, 0), InvalidInput);
}
