#include <gtest/gtest.h>

#include <cmath>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/random.hpp"
#include "taskgrasp/sim/primitives.hpp"
#include "taskgrasp/sim/raycaster.hpp"

using namespace taskgrasp;
using namespace taskgrasp::sim;

namespace {

Pose at(double x, double y, double z) {
    Pose T = Pose::Identity();
    T.translation() << x, y, z;
    return T;
}

// Random unit directions in the cone of half-angle `half` around `axis`.
Points cone_directions(int n, const Eigen::Vector3d& axis, double half, std::uint64_t seed) {
    const Eigen::Vector3d a = axis.normalized();
    const Eigen::Vector3d u = a.unitOrthogonal(), v = a.cross(u);
    Points d(n, 3);
    for (int i = 0; i < n; ++i) {
        const double theta = half * std::sqrt(uniform01(seed, 2 * i));
        const double phi = 2 * M_PI * uniform01(seed, 2 * i + 1);
        d.row(i) = (std::cos(theta) * a + std::sin(theta) * (std::cos(phi) * u + std::sin(phi) * v)).transpose();
    }
    return d;
}

}  // namespace

TEST(RayCaster, PlaneDistanceAndNormalMatchAnalytic) {
    // Large thin slab whose top face is the plane z = 0.
    Scene scene("plane");
    scene.add_element("slab", ElementKind::kFloor, at(0, 0, -0.05),
                      {make_centered_box(Eigen::Vector3d(20, 20, 0.1))});
    const RayCaster caster(scene);
    const int n = 2000;
    const Eigen::Vector3d origin(0.3, -0.2, 1.7);
    const Points dirs = cone_directions(n, -Eigen::Vector3d::UnitZ(), 1.2, 1);
    Points origins(n, 3);
    origins.rowwise() = origin.transpose();
    const RayHits hits = caster.cast(origins, dirs, 0.0, 100.0, 2);
    ASSERT_EQ(hits.hits, static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d d = dirs.row(i).transpose().normalized();
        const double expected = origin.z() / -d.z();
        EXPECT_NEAR(hits.distance(i), expected, 1e-5);
        EXPECT_NEAR(hits.point(i, 2), 0.0, 1e-5);
        EXPECT_NEAR((hits.normal.row(i) - Eigen::RowVector3d(0, 0, 1)).norm(), 0.0, 1e-5);
        EXPECT_EQ(hits.element_id(i), 0);
    }
}

TEST(RayCaster, BoxFacesMatchAnalytic) {
    // Axis-aligned box [0.9, 1.1] x [-0.15, 0.15] x [0.5, 0.7]; rays from outside at random
    // directions; compare with the slab method.
    Scene scene("box");
    scene.add_element("box", ElementKind::kObject, at(1.0, 0.0, 0.6),
                      {make_centered_box(Eigen::Vector3d(0.2, 0.3, 0.2))});
    const RayCaster caster(scene);
    const Eigen::Vector3d lo(0.9, -0.15, 0.5), hi(1.1, 0.15, 0.7);
    const int n = 4000;
    Points origins(n, 3), dirs(n, 3);
    for (int i = 0; i < n; ++i) {
        Eigen::Vector3d o(standard_normal(2, 3 * i), standard_normal(2, 3 * i + 1), standard_normal(2, 3 * i + 2));
        o = Eigen::Vector3d(1.0, 0.0, 0.6) + 1.0 * o.normalized();
        const Eigen::Vector3d target = lo + (hi - lo).cwiseProduct(
            Eigen::Vector3d(uniform01(3, 3 * i), uniform01(3, 3 * i + 1), uniform01(3, 3 * i + 2)));
        origins.row(i) = o.transpose();
        dirs.row(i) = (target - o).normalized().transpose();
    }
    const RayHits hits = caster.cast(origins, dirs, 0.0, 10.0, 2);
    EXPECT_EQ(hits.hits, static_cast<std::size_t>(n));  // every ray aims at the box
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d o = origins.row(i).transpose(), d = dirs.row(i).transpose();
        double tnear = -1e300;
        int axis = -1;
        for (int k = 0; k < 3; ++k) {
            const double t1 = (lo[k] - o[k]) / d[k], t2 = (hi[k] - o[k]) / d[k];
            if (std::min(t1, t2) > tnear) {
                tnear = std::min(t1, t2);
                axis = k;
            }
        }
        EXPECT_NEAR(hits.distance(i), tnear, 1e-5);
        Eigen::Vector3d expected_n = Eigen::Vector3d::Zero();
        expected_n[axis] = d[axis] > 0 ? -1.0 : 1.0;
        EXPECT_LT((hits.normal.row(i).transpose() - expected_n).norm(), 1e-5) << "ray " << i;
    }
}

TEST(RayCaster, TessellatedSphereWithinTessellationError) {
    const double r = 0.1;
    const int subdivisions = 4;
    Scene scene("sphere");
    scene.add_element("ball", ElementKind::kObject, at(0, 0, -r), {make_sphere(r, subdivisions)});
    const RayCaster caster(scene);
    // Inscribed icosphere: the chord sagitta bounds the radial error; edge ~ 1.05 r / 2^s.
    // Projected subdivision stretches edges by up to ~25 %, hence the 1.3 margin.
    const double edge = 1.3 * 1.0515 * r / std::pow(2.0, subdivisions);
    const double sagitta = r - std::sqrt(r * r - edge * edge / 3.0);
    const int n = 3000;
    Points origins(n, 3), dirs(n, 3);
    for (int i = 0; i < n; ++i) {
        Eigen::Vector3d o(standard_normal(4, 3 * i), standard_normal(4, 3 * i + 1), standard_normal(4, 3 * i + 2));
        o = 0.8 * o.normalized();
        origins.row(i) = o.transpose();
        dirs.row(i) = (-o).normalized().transpose();  // aimed at the centre
    }
    const RayHits hits = caster.cast(origins, dirs, 0.0, 10.0);
    ASSERT_EQ(hits.hits, static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        EXPECT_NEAR(hits.distance(i), 0.8 - r, sagitta + 1e-9);
        const Eigen::Vector3d radial = -dirs.row(i).transpose();
        EXPECT_GT(hits.normal.row(i).dot(radial), std::cos(1.5 * edge / r));
    }
}

TEST(RayCaster, OccludedObjectIsNotHit) {
    Scene scene("occlusion");
    const int front = scene.add_element("front", ElementKind::kObstacle, at(1.0, 0, 0),
                                        {make_centered_box(Eigen::Vector3d(0.1, 0.5, 0.5))});
    scene.add_element("back", ElementKind::kObject, at(2.0, 0, 0),
                      {make_centered_box(Eigen::Vector3d(0.1, 0.2, 0.2))});
    const RayCaster caster(scene);
    const int n = 500;
    Points origins = Points::Zero(n, 3);
    const Points dirs = cone_directions(n, Eigen::Vector3d::UnitX(), 0.05, 5);
    const RayHits hits = caster.cast(origins, dirs, 0.0, 10.0);
    for (int i = 0; i < n; ++i) {
        EXPECT_EQ(hits.element_id(i), front);
        EXPECT_NEAR(hits.point(i, 0), 0.95, 1e-6);
    }
    // Without the front box the same rays reach the back one.
    Scene alone("alone");
    alone.add_element("back", ElementKind::kObject, at(2.0, 0, 0),
                      {make_centered_box(Eigen::Vector3d(0.1, 0.2, 0.2))});
    const RayHits direct = RayCaster(alone).cast(origins, dirs, 0.0, 10.0);
    EXPECT_GT(direct.hits, 0u);
    const int back_alone = alone.element("back").id;
    for (int i = 0; i < n; ++i) {
        if (direct.element_id(i) >= 0) {
            EXPECT_EQ(direct.element_id(i), back_alone);
            EXPECT_NEAR(direct.point(i, 0), 1.95, 1e-6);
        }
    }
}

TEST(RayCaster, RangeWindowAndMisses) {
    Scene scene("range");
    scene.add_element("wall", ElementKind::kWall, at(3.0, 0, 0), {make_centered_box(Eigen::Vector3d(0.1, 4, 4))});
    const RayCaster caster(scene);
    Points o = Points::Zero(2, 3), d(2, 3);
    d << 1, 0, 0, -1, 0, 0;
    const RayHits short_range = caster.cast(o, d, 0.0, 2.0);
    EXPECT_EQ(short_range.hits, 0u);
    EXPECT_TRUE(std::isinf(short_range.distance(0)));
    EXPECT_EQ(short_range.element_id(0), -1);
    const RayHits long_range = caster.cast(o, d, 0.0, 5.0);
    EXPECT_EQ(long_range.hits, 1u);
    EXPECT_NEAR(long_range.distance(0), 2.95, 1e-9);
    EXPECT_EQ(long_range.element_id(1), -1);  // looking away
}

TEST(RayCaster, SameResultForAnyThreadCount) {
    Scene scene("threads");
    scene.add_element("ball", ElementKind::kObject, at(1, 0, 0), {make_sphere(0.2, 3)});
    const RayCaster caster(scene);
    const int n = 5000;
    Points origins = Points::Zero(n, 3);
    const Points dirs = cone_directions(n, Eigen::Vector3d::UnitX(), 0.3, 6);
    const RayHits a = caster.cast(origins, dirs, 0, 10, 1), b = caster.cast(origins, dirs, 0, 10, 2);
    EXPECT_EQ(a.hits, b.hits);
    EXPECT_TRUE((a.element_id.array() == b.element_id.array()).all());
    for (int i = 0; i < n; ++i) {
        if (a.element_id(i) >= 0) {
            EXPECT_EQ(a.distance(i), b.distance(i));
        }
    }
}

TEST(RayCaster, RejectsBadRays) {
    Scene scene("bad");
    scene.add_element("ball", ElementKind::kObject, at(1, 0, 0), {make_sphere(0.2, 2)});
    const RayCaster caster(scene);
    Points o = Points::Zero(2, 3), d = Points::Zero(2, 3);
    d(0, 0) = 1;
    EXPECT_THROW(caster.cast(o, d, 0, 10), InvalidInput);  // zero direction
    d(1, 1) = 1;
    EXPECT_THROW(caster.cast(o.topRows(1), d, 0, 10), InvalidInput);  // size mismatch
    Points nan = o;
    nan(0, 0) = std::nan("");
    EXPECT_THROW(caster.cast(nan, d, 0, 10), InvalidInput);
    EXPECT_THROW(caster.cast(o, d, 1.0, 0.5), InvalidInput);
    EXPECT_THROW(caster.cast(o, d, -1.0, 0.5), InvalidInput);
}
