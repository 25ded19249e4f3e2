// Tests of TriangleMesh, the primitive solids and surface sampling: each property is checked
// against an independent analytic value, so a wrong winding, a missing face or a biased sampler
// fails here.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/sim/mesh.hpp"
#include "taskgrasp/sim/primitives.hpp"

namespace taskgrasp::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Vector3d row(const Points& P, Eigen::Index i) { return P.row(i).transpose(); }

Eigen::Vector3d corner(const TriangleMesh& m, Eigen::Index t, int k) {
    return row(m.vertices, m.triangles(t, k));
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return a;
    const Eigen::Vector3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
    const Eigen::Vector3d cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
    }
    const double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

double distance_to_triangle(const TriangleMesh& m, Eigen::Index t, const Eigen::Vector3d& p) {
    return (p - closest_on_triangle(p, corner(m, t, 0), corner(m, t, 1), corner(m, t, 2))).norm();
}

// Largest signed distance of any vertex in front of any face plane: <= 0 for a convex mesh.
double convexity_violation(const TriangleMesh& m) {
    const Points n = m.face_normals();
    double worst = -std::numeric_limits<double>::infinity();
    for (Eigen::Index t = 0; t < m.triangles.rows(); ++t) {
        const Eigen::Vector3d a = corner(m, t, 0);
        for (Eigen::Index v = 0; v < m.vertices.rows(); ++v) {
            worst = std::max(worst, row(n, t).dot(row(m.vertices, v) - a));
        }
    }
    return worst;
}

// Every face normal points away from the vertex centroid (inside any convex solid).
void expect_normals_point_outward(const TriangleMesh& m) {
    const Eigen::Vector3d centroid = m.vertices.colwise().mean().transpose();
    const Points n = m.face_normals();
    for (Eigen::Index t = 0; t < m.triangles.rows(); ++t) {
        const Eigen::Vector3d face_centre =
            (corner(m, t, 0) + corner(m, t, 1) + corner(m, t, 2)) / 3.0;
        ASSERT_GT(row(n, t).dot(face_centre - centroid), 0.0) << "face " << t;
    }
}

// The checks every closed convex primitive must pass.
void expect_closed_convex(const TriangleMesh& m) {
    EXPECT_NO_THROW(m.validate("test mesh"));
    EXPECT_TRUE(m.is_watertight());
    EXPECT_GT(m.volume(), 0.0);
    EXPECT_LE(convexity_violation(m), 1e-9);
    expect_normals_point_outward(m);
    EXPECT_GT(m.face_areas().minCoeff(), 0.0);  // no degenerate triangles
}

// Area of the regular n-gon inscribed in an ellipse with semi-axes a, b.
double polygon_area(double a, double b, int n) { return 0.5 * n * a * b * std::sin(2 * kPi / n); }

void expect_vec_near(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected, double tol) {
    EXPECT_LE((actual - expected).cwiseAbs().maxCoeff(), tol)
        << "actual " << actual.transpose() << " expected " << expected.transpose();
}

// ---- primitives -------------------------------------------------------------------------

TEST(Primitives, BoxIsExact) {
    const Eigen::Vector3d size(0.3, 0.2, 0.5);
    const TriangleMesh m = make_box(size);
    EXPECT_EQ(m.num_vertices(), 8u);
    EXPECT_EQ(m.num_triangles(), 12u);
    expect_closed_convex(m);
    EXPECT_NEAR(m.volume(), 0.3 * 0.2 * 0.5, 1e-15);
    EXPECT_NEAR(m.face_areas().sum(), 2 * (0.3 * 0.2 + 0.3 * 0.5 + 0.2 * 0.5), 1e-15);
    const auto [lo, hi] = m.bounds();
    expect_vec_near(lo, {-0.15, -0.1, 0.0}, 0.0);
    expect_vec_near(hi, {0.15, 0.1, 0.5}, 0.0);
}

TEST(Primitives, BoxFaceNormalsAreTheSixAxes) {
    const TriangleMesh m = make_box({1.0, 2.0, 3.0});
    const Points n = m.face_normals();
    // Each axis direction is the normal of exactly two triangles.
    for (int axis = 0; axis < 3; ++axis) {
        for (double sign : {-1.0, 1.0}) {
            Eigen::Vector3d e = Eigen::Vector3d::Zero();
            e(axis) = sign;
            int hits = 0;
            for (Eigen::Index t = 0; t < n.rows(); ++t) hits += (row(n, t) - e).norm() < 1e-12;
            EXPECT_EQ(hits, 2) << "axis " << axis << " sign " << sign;
        }
    }
}

TEST(Primitives, CenteredBoxIsCentred) {
    const TriangleMesh m = make_centered_box({2.0, 4.0, 6.0});
    expect_closed_convex(m);
    const auto [lo, hi] = m.bounds();
    expect_vec_near(lo, {-1.0, -2.0, -3.0}, 0.0);
    expect_vec_near(hi, {1.0, 2.0, 3.0}, 0.0);
    EXPECT_NEAR(m.volume(), 48.0, 1e-12);
}

TEST(Primitives, CylinderVolumeIsInscribedPrismVolume) {
    const double r = 0.05, h = 0.2;
    for (int n : {3, 4, 7, 48, 200}) {
        SCOPED_TRACE(n);
        const TriangleMesh m = make_cylinder(r, h, n);
        expect_closed_convex(m);
        const double expected = polygon_area(r, r, n) * h;
        EXPECT_NEAR(m.volume(), expected, 1e-12 * expected);
        EXPECT_LT(m.volume(), kPi * r * r * h);
        // Lateral area of the inscribed prism plus two polygon caps.
        const double side = n * 2 * r * std::sin(kPi / n) * h;
        EXPECT_NEAR(m.face_areas().sum(), side + 2 * polygon_area(r, r, n), 1e-12);
    }
}

TEST(Primitives, CylinderBoundsAreExactForSegmentsDivisibleBy4) {
    const TriangleMesh m = make_cylinder(0.0525, 0.22, 48);
    const auto [lo, hi] = m.bounds();
    expect_vec_near(lo, {-0.0525, -0.0525, 0.0}, 1e-15);
    expect_vec_near(hi, {0.0525, 0.0525, 0.22}, 1e-15);
}

TEST(Primitives, ConeHasSingleApexAndPyramidVolume) {
    const double r = 0.055, h = 0.2;
    for (int n : {3, 5, 48}) {
        SCOPED_TRACE(n);
        const TriangleMesh m = make_cone(r, h, n);
        expect_closed_convex(m);
        int apex = 0;
        for (Eigen::Index v = 0; v < m.vertices.rows(); ++v) {
            if (m.vertices(v, 2) == h) {
                ++apex;
                EXPECT_EQ(m.vertices(v, 0), 0.0);
                EXPECT_EQ(m.vertices(v, 1), 0.0);
            }
        }
        EXPECT_EQ(apex, 1);
        const double expected = polygon_area(r, r, n) * h / 3.0;
        EXPECT_NEAR(m.volume(), expected, 1e-12 * expected);
        EXPECT_NEAR(m.bounds().second.z(), h, 0.0);
    }
}

TEST(Primitives, FrustumVolumeMatchesPrismatoidFormula) {
    const int n = 48;
    // Circular, proportional elliptic, and an inverted cone (point at the bottom).
    struct Case {
        double ax0, ay0, ax1, ay1, h;
    };
    for (const Case& c : {Case{0.05, 0.05, 0.02, 0.02, 0.1}, Case{0.06, 0.03, 0.02, 0.01, 0.05},
                          Case{0.0, 0.0, 0.04, 0.03, 0.07}, Case{0.03, 0.02, 0.06, 0.04, 0.1}}) {
        SCOPED_TRACE(c.ax0);
        const TriangleMesh m = make_frustum(c.ax0, c.ay0, c.ax1, c.ay1, c.h, n);
        expect_closed_convex(m);
        const double a0 = polygon_area(c.ax0, c.ay0, n), a1 = polygon_area(c.ax1, c.ay1, n);
        const double expected = c.h / 3.0 * (a0 + a1 + std::sqrt(a0 * a1));
        EXPECT_NEAR(m.volume(), expected, 1e-12 * expected);
        const auto [lo, hi] = m.bounds();
        const double ax = std::max(c.ax0, c.ax1), ay = std::max(c.ay0, c.ay1);
        expect_vec_near(lo, {-ax, -ay, 0.0}, 1e-15);
        expect_vec_near(hi, {ax, ay, c.h}, 1e-15);
    }
}

TEST(Primitives, NonProportionalEllipticFrustumIsClosedAndConvex) {
    // Bottom elongated along x, top along y: the side quads are not planar.
    const TriangleMesh m = make_frustum(0.06, 0.03, 0.02, 0.04, 0.08, 32);
    expect_closed_convex(m);
    const auto [lo, hi] = m.bounds();
    expect_vec_near(lo, {-0.06, -0.04, 0.0}, 1e-15);
    expect_vec_near(hi, {0.06, 0.04, 0.08}, 1e-15);
}

TEST(Primitives, SphereVerticesOnSphereAndVolumeWithinTessellationError) {
    const double r = 0.0485;
    const double v_true = 4.0 / 3.0 * kPi * r * r * r;
    double previous_error = 1.0;
    for (int level = 0; level <= 5; ++level) {
        SCOPED_TRACE(level);
        const TriangleMesh m = make_sphere(r, level);
        if (level <= 3) {
            expect_closed_convex(m);  // the all-pairs convexity check is quadratic
        } else {
            EXPECT_TRUE(m.is_watertight());
        }
        EXPECT_EQ(m.num_triangles(), 20u << (2 * level));
        EXPECT_EQ(m.num_vertices(), 10u * (1u << (2 * level)) + 2u);  // Euler: V = F/2 + 2
        const Eigen::Vector3d centre(0, 0, r);
        for (Eigen::Index v = 0; v < m.vertices.rows(); ++v) {
            ASSERT_NEAR((row(m.vertices, v) - centre).norm(), r, 1e-15);
        }
        // Inscribed polyhedron: below the true volume, and above the ball that touches its
        // closest face plane (distance h_min from the centre).
        double h_min = r;
        const Points n = m.face_normals();
        for (Eigen::Index t = 0; t < m.triangles.rows(); ++t) {
            h_min = std::min(h_min, row(n, t).dot(corner(m, t, 0) - centre));
        }
        const double v = m.volume();
        EXPECT_LT(v, v_true);
        EXPECT_GT(v, 4.0 / 3.0 * kPi * h_min * h_min * h_min);
        // The relative error of an inscribed polyhedron shrinks like the face area, a factor
        // of about 4 a level; the level-0 icosahedron holds 60.5 % of the ball.
        const double error = 1.0 - v / v_true;
        if (level == 0) {
            EXPECT_NEAR(error, 1.0 - 0.6055, 1e-3);
        } else {
            EXPECT_LT(error, previous_error / 2.5);
            EXPECT_GT(error, previous_error / 5.0);
        }
        previous_error = error;
        // Lowest point is exactly at the origin.
        EXPECT_EQ(m.bounds().first.z(), 0.0);
        EXPECT_NEAR(m.bounds().second.z(), 2 * r, 1e-15);
    }
    EXPECT_LT(previous_error, 1e-3);  // level 5
}

TEST(Primitives, SphereBoundsAreExactFromLevel2) {
    const double r = 0.0365;
    for (int level = 2; level <= 4; ++level) {
        const auto [lo, hi] = make_sphere(r, level).bounds();
        expect_vec_near(lo, {-r, -r, 0.0}, 1e-15);
        expect_vec_near(hi, {r, r, 2 * r}, 1e-15);
    }
}

TEST(Primitives, EllipsoidIsAffineImageOfSphere) {
    const Eigen::Vector3d s(0.04, 0.025, 0.06);
    const int level = 3;
    const TriangleMesh m = make_ellipsoid(s, level);
    expect_closed_convex(m);
    for (Eigen::Index v = 0; v < m.vertices.rows(); ++v) {
        const Eigen::Vector3d p = row(m.vertices, v);
        const double q = std::pow(p.x() / s.x(), 2) + std::pow(p.y() / s.y(), 2) +
                         std::pow((p.z() - s.z()) / s.z(), 2);
        ASSERT_NEAR(q, 1.0, 1e-12);
    }
    const double unit_volume = make_sphere(1.0, level).volume();
    EXPECT_NEAR(m.volume(), s.prod() * unit_volume, 1e-12 * m.volume());
    const auto [lo, hi] = m.bounds();
    expect_vec_near(lo, {-s.x(), -s.y(), 0.0}, 1e-15);
    expect_vec_near(hi, {s.x(), s.y(), 2 * s.z()}, 1e-15);
}

TEST(Primitives, PyramidIsExact) {
    const TriangleMesh m = make_pyramid(0.1, 0.08, 0.15);
    expect_closed_convex(m);
    EXPECT_EQ(m.num_vertices(), 5u);
    EXPECT_EQ(m.num_triangles(), 6u);
    EXPECT_NEAR(m.volume(), 0.1 * 0.08 * 0.15 / 3.0, 1e-15);
    const auto [lo, hi] = m.bounds();
    expect_vec_near(lo, {-0.05, -0.04, 0.0}, 0.0);
    expect_vec_near(hi, {0.05, 0.04, 0.15}, 0.0);
}

TEST(Primitives, BadSizesThrowInvalidInput) {
    for (double bad : {0.0, -0.1, kNaN, kInf, -kInf}) {
        SCOPED_TRACE(bad);
        EXPECT_THROW(make_box({bad, 1, 1}), InvalidInput);
        EXPECT_THROW(make_box({1, bad, 1}), InvalidInput);
        EXPECT_THROW(make_box({1, 1, bad}), InvalidInput);
        EXPECT_THROW(make_centered_box({1, 1, bad}), InvalidInput);
        EXPECT_THROW(make_cylinder(bad, 1, 8), InvalidInput);
        EXPECT_THROW(make_cylinder(1, bad, 8), InvalidInput);
        EXPECT_THROW(make_cone(bad, 1, 8), InvalidInput);
        EXPECT_THROW(make_cone(1, bad, 8), InvalidInput);
        EXPECT_THROW(make_frustum(1, 1, 1, 1, bad, 8), InvalidInput);
        EXPECT_THROW(make_sphere(bad, 2), InvalidInput);
        EXPECT_THROW(make_ellipsoid({1, bad, 1}, 2), InvalidInput);
        EXPECT_THROW(make_pyramid(bad, 1, 1), InvalidInput);
        EXPECT_THROW(make_pyramid(1, 1, bad), InvalidInput);
    }
    for (double bad : {-0.1, kNaN, kInf}) {
        EXPECT_THROW(make_frustum(bad, 1, 1, 1, 1, 8), InvalidInput);
        EXPECT_THROW(make_frustum(1, 1, 1, bad, 1, 8), InvalidInput);
    }
}

TEST(Primitives, BadFrustumRingsThrowInvalidInput) {
    EXPECT_THROW(make_frustum(1, 0, 1, 1, 1, 8), InvalidInput);  // flat bottom ring
    EXPECT_THROW(make_frustum(1, 1, 0, 1, 1, 8), InvalidInput);  // flat top ring
    EXPECT_THROW(make_frustum(0, 0, 0, 0, 1, 8), InvalidInput);  // no ring at all
    EXPECT_NO_THROW(make_frustum(1, 1, 0, 0, 1, 8));             // cone
}

TEST(Primitives, BadSegmentsAndSubdivisionsThrowInvalidInput) {
    for (int bad : {-1, 0, 1, 2, 65537}) {
        EXPECT_THROW(make_cylinder(1, 1, bad), InvalidInput);
        EXPECT_THROW(make_cone(1, 1, bad), InvalidInput);
        EXPECT_THROW(make_frustum(1, 1, 1, 1, 1, bad), InvalidInput);
    }
    EXPECT_NO_THROW(make_cylinder(1, 1, 3));
    for (int bad : {-1, 8, 100}) {
        EXPECT_THROW(make_sphere(1, bad), InvalidInput);
        EXPECT_THROW(make_ellipsoid({1, 1, 1}, bad), InvalidInput);
    }
    EXPECT_NO_THROW(make_sphere(1, 0));
}

TEST(Primitives, ErrorMessageSaysWhatIsAccepted) {
    try {
        make_cylinder(-1.0, 1.0, 8);
        FAIL() << "no exception";
    } catch (const InvalidInput& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("make_cylinder"), std::string::npos) << what;
        EXPECT_NE(what.find("radius"), std::string::npos) << what;
        EXPECT_NE(what.find("positive"), std::string::npos) << what;
    }
}

// ---- TriangleMesh -----------------------------------------------------------------------

TEST(TriangleMesh, ValidateRejectsBadMeshes) {
    TriangleMesh empty;
    EXPECT_THROW(empty.validate("empty"), InvalidInput);

    TriangleMesh nan_vertex = make_box({1, 1, 1});
    nan_vertex.vertices(3, 1) = kNaN;
    EXPECT_THROW(nan_vertex.validate("nan"), InvalidInput);
    TriangleMesh inf_vertex = make_box({1, 1, 1});
    inf_vertex.vertices(0, 0) = kInf;
    EXPECT_THROW(inf_vertex.validate("inf"), InvalidInput);

    for (int bad : {-1, 8, 1000}) {
        TriangleMesh bad_index = make_box({1, 1, 1});
        bad_index.triangles(5, 2) = bad;
        EXPECT_THROW(bad_index.validate("index"), InvalidInput);
        EXPECT_FALSE(bad_index.is_watertight());
    }
    try {
        empty.validate("my part");
        FAIL() << "no exception";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("my part"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(make_box({1, 1, 1}).validate("box"));
}

TEST(TriangleMesh, WatertightDetectsHolesFlipsAndDuplicates) {
    const TriangleMesh box = make_box({1, 1, 1});
    ASSERT_TRUE(box.is_watertight());
    EXPECT_FALSE(TriangleMesh().is_watertight());

    TriangleMesh hole = box;
    hole.triangles.conservativeResize(11, 3);
    EXPECT_FALSE(hole.is_watertight());

    TriangleMesh flipped = box;
    std::swap(flipped.triangles(4, 1), flipped.triangles(4, 2));
    EXPECT_FALSE(flipped.is_watertight());

    // Both triangles of every face flipped: closed but inside out, still consistently
    // oriented, so watertight, with negative volume.
    TriangleMesh inside_out = box;
    inside_out.triangles.col(1).swap(inside_out.triangles.col(2));
    EXPECT_TRUE(inside_out.is_watertight());
    EXPECT_NEAR(inside_out.volume(), -1.0, 1e-15);

    TriangleMesh duplicated = box;
    duplicated.triangles.conservativeResize(13, 3);
    duplicated.triangles.row(12) = box.triangles.row(0);
    EXPECT_FALSE(duplicated.is_watertight());

    TriangleMesh degenerate = box;
    degenerate.triangles(0, 1) = degenerate.triangles(0, 0);
    EXPECT_FALSE(degenerate.is_watertight());
}

TEST(TriangleMesh, TransformedMovesVerticesAndKeepsVolume) {
    const TriangleMesh m = make_cylinder(0.05, 0.2, 16);
    Pose T = Pose::Identity();
    T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(1.0, -2.0, 0.5);
    const TriangleMesh t = m.transformed(T);
    EXPECT_TRUE(t.is_watertight());
    EXPECT_NEAR(t.volume(), m.volume(), 1e-15);
    for (Eigen::Index v = 0; v < m.vertices.rows(); ++v) {
        expect_vec_near(row(t.vertices, v), T * row(m.vertices, v), 1e-15);
    }
    const Points n0 = m.face_normals(), n1 = t.face_normals();
    for (Eigen::Index f = 0; f < n0.rows(); ++f) {
        expect_vec_near(row(n1, f), T.linear() * row(n0, f), 1e-12);
    }
    Pose bad = Pose::Identity();
    bad.translation().x() = kNaN;
    EXPECT_THROW(m.transformed(bad), InvalidInput);
}

TEST(TriangleMesh, ScaledScalesVolumeAndStaysOutward) {
    const TriangleMesh m = make_box({1, 1, 1});
    const TriangleMesh s = m.scaled({0.001, 0.002, 0.003});
    EXPECT_TRUE(s.is_watertight());
    EXPECT_NEAR(s.volume(), 6e-9, 1e-21);
    // A mirror (negative factor) keeps the solid outward-facing.
    const TriangleMesh mirrored = m.scaled({-2.0, 1.0, 1.0});
    EXPECT_TRUE(mirrored.is_watertight());
    EXPECT_NEAR(mirrored.volume(), 2.0, 1e-15);
    EXPECT_THROW(m.scaled({0.0, 1.0, 1.0}), InvalidInput);
    EXPECT_THROW(m.scaled({kNaN, 1.0, 1.0}), InvalidInput);
}

TEST(TriangleMesh, VolumeIsTranslationInvariantFarFromOrigin) {
    const TriangleMesh m = make_box({0.01, 0.02, 0.03});
    const TriangleMesh far = m.transformed(Pose(Eigen::Translation3d(1e4, -1e4, 1e4)));
    EXPECT_NEAR(far.volume(), m.volume(), 1e-12 * m.volume() + 1e-14);
}

TEST(TriangleMesh, NormalsAndAreasOfOneTriangle) {
    TriangleMesh m;
    m.vertices.resize(3, 3);
    m.vertices << 0, 0, 0, 2, 0, 0, 0, 3, 0;
    m.triangles.resize(1, 3);
    m.triangles << 0, 1, 2;
    expect_vec_near(row(m.face_normals(), 0), {0, 0, 1}, 0.0);
    EXPECT_DOUBLE_EQ(m.face_areas()(0), 3.0);
    EXPECT_FALSE(m.is_watertight());
    // A zero-area triangle reports a zero normal instead of NaN.
    m.vertices.row(2) << 4, 0, 0;
    EXPECT_EQ(m.face_normals().row(0).norm(), 0.0);
    EXPECT_EQ(m.face_areas()(0), 0.0);
}

TEST(TriangleMesh, BoundsOfEmptyMeshThrow) { EXPECT_THROW(TriangleMesh().bounds(), InvalidInput); }

TEST(TriangleMesh, MergeShiftsIndices) {
    const TriangleMesh a = make_box({1, 1, 1});
    const TriangleMesh b = make_cone(1, 1, 8).transformed(Pose(Eigen::Translation3d(5, 0, 0)));
    const TriangleMesh m = merge_meshes({a, b});
    EXPECT_EQ(m.num_vertices(), a.num_vertices() + b.num_vertices());
    EXPECT_EQ(m.num_triangles(), a.num_triangles() + b.num_triangles());
    EXPECT_TRUE(m.is_watertight());
    EXPECT_NEAR(m.volume(), a.volume() + b.volume(), 1e-12);
    EXPECT_NO_THROW(m.validate("merged"));
    const auto [lo, hi] = m.bounds();
    expect_vec_near(lo, {-0.5, -1.0, 0.0}, 1e-15);
    expect_vec_near(hi, {6.0, 1.0, 1.0}, 1e-15);
    EXPECT_EQ(merge_meshes({}).num_triangles(), 0u);
}

// ---- sample_surface ---------------------------------------------------------------------

// Each sampled point lies on `m` and carries the normal of a face it lies on.
void expect_samples_on_mesh(const TriangleMesh& m, const PointCloud& cloud) {
    const Points n = m.face_normals();
    ASSERT_TRUE(cloud.has_normals());
    ASSERT_EQ(cloud.normals.rows(), cloud.points.rows());
    for (Eigen::Index i = 0; i < cloud.points.rows(); ++i) {
        const Eigen::Vector3d p = row(cloud.points, i);
        const Eigen::Vector3d normal = row(cloud.normals, i);
        ASSERT_NEAR(normal.norm(), 1.0, 1e-12);
        bool matched = false;
        double nearest = std::numeric_limits<double>::infinity();
        for (Eigen::Index t = 0; t < m.triangles.rows(); ++t) {
            const double d = distance_to_triangle(m, t, p);
            nearest = std::min(nearest, d);
            if (d < 1e-9 && (row(n, t) - normal).norm() < 1e-12) matched = true;
        }
        ASSERT_LT(nearest, 1e-9) << "point " << i;
        ASSERT_TRUE(matched) << "point " << i << " normal does not match its face";
    }
}

TEST(SampleSurface, PointsLieOnTheMeshWithTheFaceNormal) {
    const std::vector<TriangleMesh> meshes = {
        make_sphere(0.05, 2), make_cylinder(0.03, 0.1, 12), make_cone(0.04, 0.08, 9),
        make_frustum(0.06, 0.03, 0.02, 0.04, 0.08, 10)};
    for (std::size_t k = 0; k < meshes.size(); ++k) {
        SCOPED_TRACE(k);
        const PointCloud cloud = sample_surface({meshes[k]}, 500, 42 + k);
        ASSERT_EQ(cloud.size(), 500u);
        expect_samples_on_mesh(meshes[k], cloud);
    }
}

TEST(SampleSurface, BoxSamplesAreOnFacesWithAxisNormals) {
    const Eigen::Vector3d size(0.1, 0.2, 0.4);
    const TriangleMesh box = make_box(size);
    const PointCloud cloud = sample_surface({box}, 2000, 3);
    const Eigen::Vector3d lo(-0.05, -0.1, 0.0), hi(0.05, 0.1, 0.4);
    for (Eigen::Index i = 0; i < cloud.points.rows(); ++i) {
        const Eigen::Vector3d p = row(cloud.points, i), n = row(cloud.normals, i);
        for (int a = 0; a < 3; ++a) {
            ASSERT_GE(p(a), lo(a) - 1e-15);
            ASSERT_LE(p(a), hi(a) + 1e-15);
        }
        // The normal is an axis direction, and the point is on that face's plane.
        int axis = 0;
        n.cwiseAbs().maxCoeff(&axis);
        ASSERT_NEAR(std::abs(n(axis)), 1.0, 1e-15);
        ASSERT_NEAR(n.norm(), 1.0, 1e-15);
        ASSERT_NEAR(p(axis), n(axis) > 0 ? hi(axis) : lo(axis), 1e-15);
    }
}

TEST(SampleSurface, CountsAreProportionalToArea) {
    // Box faces of areas 0.02 (z), 0.04 (y), 0.08 (x): counts per face must follow the area.
    const Eigen::Vector3d size(0.1, 0.2, 0.4);
    const int count = 60000;
    const PointCloud cloud = sample_surface({make_box(size)}, count, 11);
    const double area[3] = {size.y() * size.z(), size.x() * size.z(), size.x() * size.y()};
    const double total = 2 * (area[0] + area[1] + area[2]);
    for (int axis = 0; axis < 3; ++axis) {
        for (double sign : {-1.0, 1.0}) {
            int hits = 0;
            for (Eigen::Index i = 0; i < cloud.normals.rows(); ++i) {
                hits += cloud.normals(i, axis) * sign > 0.5;
            }
            const double p = area[axis] / total;
            const double sigma = std::sqrt(count * p * (1 - p));
            EXPECT_NEAR(hits, count * p, 5 * sigma) << "axis " << axis << " sign " << sign;
        }
    }
}

TEST(SampleSurface, UniformInsideOneTriangle) {
    // The four midpoint sub-triangles have equal area, so each gets a quarter of the points;
    // a sampler without the square-root correction crowds the corner at vertex 0.
    TriangleMesh tri;
    tri.vertices.resize(3, 3);
    tri.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0;
    tri.triangles.resize(1, 3);
    tri.triangles << 0, 1, 2;
    const int count = 40000;
    const PointCloud cloud = sample_surface({tri}, count, 5);
    int corner0 = 0, corner1 = 0, corner2 = 0, middle = 0;
    for (Eigen::Index i = 0; i < cloud.points.rows(); ++i) {
        const double x = cloud.points(i, 0), y = cloud.points(i, 1);
        ASSERT_GE(x, 0.0);
        ASSERT_GE(y, 0.0);
        ASSERT_LE(x + y, 1.0 + 1e-15);
        ASSERT_EQ(cloud.points(i, 2), 0.0);
        if (x + y < 0.5) {
            ++corner0;
        } else if (x > 0.5) {
            ++corner1;
        } else if (y > 0.5) {
            ++corner2;
        } else {
            ++middle;
        }
    }
    const double sigma = std::sqrt(count * 0.25 * 0.75);
    for (int n : {corner0, corner1, corner2, middle}) EXPECT_NEAR(n, count / 4.0, 5 * sigma);
}

TEST(SampleSurface, PartIndexNamesTheMeshOfEachPoint) {
    const TriangleMesh small = make_box({0.1, 0.1, 0.1});
    // Rotated so that its face normals differ from those of `small` in the same face order.
    Pose T_large = Pose(Eigen::Translation3d(1.0, 0.0, 0.0));
    T_large.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const TriangleMesh large = make_box({0.2, 0.2, 0.2}).transformed(T_large);
    const TriangleMesh empty;
    const int count = 20000;
    std::vector<int> part;
    const PointCloud cloud = sample_surface({small, empty, large}, count, 9, &part);
    ASSERT_EQ(part.size(), static_cast<std::size_t>(count));
    int on_large = 0;
    for (int i = 0; i < count; ++i) {
        const int k = part[static_cast<std::size_t>(i)];
        ASSERT_TRUE(k == 0 || k == 2) << k;  // never the empty mesh
        const bool is_large = cloud.points(i, 0) > 0.5;
        ASSERT_EQ(is_large, k == 2) << "point " << i;
        on_large += is_large;
    }
    // Areas are in ratio 1:4.
    const double p = 0.8, sigma = std::sqrt(count * p * (1 - p));
    EXPECT_NEAR(on_large, count * p, 5 * sigma);
    // Each point lies on its own part and carries that part's face normal.
    const TriangleMesh* by_part[3] = {&small, &empty, &large};
    for (int k : {0, 2}) {
        PointCloud mine;
        std::vector<Eigen::Index> rows;
        for (int i = 0; i < 2000; ++i) {
            if (part[static_cast<std::size_t>(i)] == k) rows.push_back(i);
        }
        mine.points.resize(static_cast<Eigen::Index>(rows.size()), 3);
        mine.normals.resize(static_cast<Eigen::Index>(rows.size()), 3);
        for (std::size_t r = 0; r < rows.size(); ++r) {
            mine.points.row(static_cast<Eigen::Index>(r)) = cloud.points.row(rows[r]);
            mine.normals.row(static_cast<Eigen::Index>(r)) = cloud.normals.row(rows[r]);
        }
        expect_samples_on_mesh(*by_part[k], mine);
    }
}

TEST(SampleSurface, SameSeedSameResultDifferentSeedDifferent) {
    const std::vector<TriangleMesh> meshes = {make_sphere(0.05, 2), make_box({0.1, 0.1, 0.1})};
    std::vector<int> part_a, part_b;
    const PointCloud a = sample_surface(meshes, 1000, 77, &part_a);
    const PointCloud b = sample_surface(meshes, 1000, 77, &part_b);
    const PointCloud c = sample_surface(meshes, 1000, 78);
    EXPECT_TRUE(a.points == b.points);
    EXPECT_TRUE(a.normals == b.normals);
    EXPECT_EQ(part_a, part_b);
    EXPECT_GT((a.points - c.points).cwiseAbs().maxCoeff(), 1e-3);
    // Point i depends only on (seed, i): a shorter request is a prefix of a longer one.
    const PointCloud prefix = sample_surface(meshes, 100, 77);
    EXPECT_TRUE(prefix.points == a.points.topRows(100));
}

TEST(SampleSurface, ZeroCountGivesEmptyCloud) {
    const PointCloud cloud = sample_surface({make_box({1, 1, 1})}, 0, 1);
    EXPECT_TRUE(cloud.empty());
    EXPECT_EQ(cloud.normals.rows(), 0);
}

TEST(SampleSurface, BadInputThrowsInvalidInput) {
    const TriangleMesh box = make_box({1, 1, 1});
    EXPECT_THROW(sample_surface({box}, -1, 1), InvalidInput);
    EXPECT_THROW(sample_surface({}, 10, 1), InvalidInput);
    EXPECT_THROW(sample_surface({TriangleMesh()}, 10, 1), InvalidInput);
    TriangleMesh flat;  // only a zero-area triangle
    flat.vertices.resize(3, 3);
    flat.vertices << 0, 0, 0, 1, 0, 0, 2, 0, 0;
    flat.triangles.resize(1, 3);
    flat.triangles << 0, 1, 2;
    EXPECT_THROW(sample_surface({flat}, 10, 1), InvalidInput);
    TriangleMesh nan_vertex = box;
    nan_vertex.vertices(0, 0) = kNaN;
    EXPECT_THROW(sample_surface({nan_vertex}, 10, 1), InvalidInput);
    TriangleMesh bad_index = box;
    bad_index.triangles(0, 0) = 99;
    EXPECT_THROW(sample_surface({box, bad_index}, 10, 1), InvalidInput);
}

}  // namespace
}  // namespace taskgrasp::sim
