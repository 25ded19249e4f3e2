// Tests of the preset object library: every object is made of closed convex outward parts,
// sits in frame O (bottom centre of its bounding box) and has the dimensions of DESIGN.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/sim/object_library.hpp"

namespace taskgrasp::sim {
namespace {

const std::vector<std::string> kExpectedNames = {
    "tin_can",     "box",          "cone",           "pyramid",         "spray_bottle",
    "drill",       "banana",       "softball",       "baseball",        "orange",
    "pear",        "tuna_can",     "tomato_soup_can", "chips_can",      "cracker_box",
    "sugar_box",   "mustard_bottle", "bleach_cleanser", "window_cleaner"};

// Bounding-box extent (m) each object is meant to have: DESIGN.md's true sizes, the YCB sizes,
// and this project's choices for box, cone and pyramid (documented in object_library.cpp).
const std::map<std::string, Eigen::Vector3d>& expected_dimensions() {
    static const std::map<std::string, Eigen::Vector3d> dims = {
        {"tin_can", {0.105, 0.105, 0.22}},
        {"box", {0.09, 0.06, 0.15}},
        {"cone", {0.11, 0.11, 0.20}},
        {"pyramid", {0.10, 0.10, 0.15}},
        {"spray_bottle", {0.09, 0.09, 0.26}},
        {"drill", {0.19, 0.065, 0.22}},
        {"softball", {0.097, 0.097, 0.097}},
        {"baseball", {0.073, 0.073, 0.073}},
        {"orange", {0.073, 0.073, 0.069}},
        {"pear", {0.066, 0.066, 0.10}},
        {"tuna_can", {0.085, 0.085, 0.033}},
        {"tomato_soup_can", {0.066, 0.066, 0.101}},
        {"chips_can", {0.075, 0.075, 0.25}},
        {"cracker_box", {0.16, 0.06, 0.21}},
        {"sugar_box", {0.09, 0.038, 0.175}},
        {"mustard_bottle", {0.095, 0.058, 0.19}},
        {"bleach_cleanser", {0.10, 0.068, 0.25}},
        {"window_cleaner", {0.11, 0.06, 0.27}},
    };
    return dims;
}

Eigen::Vector3d row(const Points& P, Eigen::Index i) { return P.row(i).transpose(); }

double convexity_violation(const TriangleMesh& m) {
    const Points n = m.face_normals();
    double worst = -std::numeric_limits<double>::infinity();
    for (Eigen::Index t = 0; t < m.triangles.rows(); ++t) {
        const Eigen::Vector3d a = row(m.vertices, m.triangles(t, 0));
        for (Eigen::Index v = 0; v < m.vertices.rows(); ++v) {
            worst = std::max(worst, row(n, t).dot(row(m.vertices, v) - a));
        }
    }
    return worst;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds_of(const ObjectModel& model) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const TriangleMesh& part : model.parts) {
        const auto [plo, phi] = part.bounds();
        lo = lo.cwiseMin(plo);
        hi = hi.cwiseMax(phi);
    }
    return {lo, hi};
}

TEST(ObjectLibrary, NamesAreTheDesignList) {
    EXPECT_EQ(library_object_names(), kExpectedNames);
    EXPECT_EQ(&library_object_names(), &library_object_names());  // stable storage
}

class EveryObject : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryObject, PartsAreClosedConvexAndOutward) {
    const ObjectModel model = make_library_object(GetParam());
    EXPECT_EQ(model.name, GetParam());
    ASSERT_FALSE(model.parts.empty());
    for (std::size_t k = 0; k < model.parts.size(); ++k) {
        SCOPED_TRACE("part " + std::to_string(k));
        const TriangleMesh& part = model.parts[k];
        EXPECT_NO_THROW(part.validate("part"));
        EXPECT_TRUE(part.is_watertight());
        EXPECT_GT(part.volume(), 0.0);
        EXPECT_GT(part.face_areas().minCoeff(), 0.0);
        EXPECT_LE(convexity_violation(part), 1e-9);
        // Convex part: every face normal points away from the vertex centroid.
        const Eigen::Vector3d centroid = part.vertices.colwise().mean().transpose();
        const Points n = part.face_normals();
        for (Eigen::Index t = 0; t < part.triangles.rows(); ++t) {
            const Eigen::Vector3d c = (row(part.vertices, part.triangles(t, 0)) +
                                       row(part.vertices, part.triangles(t, 1)) +
                                       row(part.vertices, part.triangles(t, 2))) /
                                      3.0;
            ASSERT_GT(row(n, t).dot(c - centroid), 0.0) << "face " << t;
        }
    }
}

TEST_P(EveryObject, RestsOnTableCentredWithMeasuredDimensions) {
    const ObjectModel model = make_library_object(GetParam());
    const auto [lo, hi] = bounds_of(model);
    EXPECT_NEAR(lo.z(), 0.0, 1e-15);
    EXPECT_NEAR(lo.x() + hi.x(), 0.0, 1e-15);
    EXPECT_NEAR(lo.y() + hi.y(), 0.0, 1e-15);
    EXPECT_NEAR((model.dimensions - (hi - lo)).cwiseAbs().maxCoeff(), 0.0, 1e-15);
}

TEST_P(EveryObject, DimensionsAreTheRealSizes) {
    const ObjectModel model = make_library_object(GetParam());
    const auto it = expected_dimensions().find(GetParam());
    if (it == expected_dimensions().end()) {
        // The banana is an arc (specified by length and thickness, tested separately).
        ASSERT_EQ(GetParam(), "banana");
        return;
    }
    EXPECT_LE((model.dimensions - it->second).cwiseAbs().maxCoeff(), 1e-3)
        << model.dimensions.transpose() << " vs " << it->second.transpose();
}

TEST_P(EveryObject, SolidFitsItsBoxAndIsNotTiny) {
    const ObjectModel model = make_library_object(GetParam());
    double volume = 0.0;
    for (const TriangleMesh& part : model.parts) volume += part.volume();
    const double box = model.dimensions.prod();
    // Overlapping parts can add up to more than the solid, but never to more than twice the box,
    // and a real object fills a noticeable fraction of its box.
    EXPECT_LT(volume, 2.0 * box);
    EXPECT_GT(volume, 0.1 * box);
}

TEST_P(EveryObject, IsDeterministic) {
    const ObjectModel a = make_library_object(GetParam());
    const ObjectModel b = make_library_object(GetParam());
    ASSERT_EQ(a.parts.size(), b.parts.size());
    for (std::size_t k = 0; k < a.parts.size(); ++k) {
        EXPECT_TRUE(a.parts[k].vertices == b.parts[k].vertices);
        EXPECT_TRUE(a.parts[k].triangles == b.parts[k].triangles);
    }
}

INSTANTIATE_TEST_SUITE_P(Library, EveryObject, ::testing::ValuesIn(kExpectedNames),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                             return param_info.param;
                         });

TEST(ObjectLibrary, ThesisDimensionsAreExact) {
    // DESIGN.md: tin can d 10.5 h 22 cm, drill 19 x 6.5 x 22 cm, softball d 9.7, baseball d 7.3.
    const std::map<std::string, Eigen::Vector3d> truth = {
        {"tin_can", {0.105, 0.105, 0.22}},
        {"drill", {0.19, 0.065, 0.22}},
        {"softball", {0.097, 0.097, 0.097}},
        {"baseball", {0.073, 0.073, 0.073}},
    };
    for (const auto& [name, dims] : truth) {
        const ObjectModel model = make_library_object(name);
        EXPECT_LE((model.dimensions - dims).cwiseAbs().maxCoeff(), 1e-9)
            << name << ": " << model.dimensions.transpose();
    }
}

TEST(ObjectLibrary, RoundObjectsAreRound) {
    // Every vertex of the spheres is at the radius from the centre (0, 0, r).
    for (const auto& [name, radius] :
         std::vector<std::pair<std::string, double>>{{"softball", 0.0485}, {"baseball", 0.0365}}) {
        const ObjectModel model = make_library_object(name);
        ASSERT_EQ(model.parts.size(), 1u);
        const TriangleMesh& m = model.parts[0];
        for (Eigen::Index v = 0; v < m.vertices.rows(); ++v) {
            ASSERT_NEAR((row(m.vertices, v) - Eigen::Vector3d(0, 0, radius)).norm(), radius,
                        1e-12)
                << name;
        }
    }
    // The tin can is a single cylinder of the true radius.
    const TriangleMesh can = make_library_object("tin_can").parts.at(0);
    for (Eigen::Index v = 0; v < can.vertices.rows(); ++v) {
        const double r = std::hypot(can.vertices(v, 0), can.vertices(v, 1));
        ASSERT_TRUE(r < 1e-12 || std::abs(r - 0.0525) < 1e-12) << r;
    }
}

TEST(ObjectLibrary, DrillIsLongAlongXWithBodyOnTop) {
    const ObjectModel drill = make_library_object("drill");
    ASSERT_GE(drill.parts.size(), 3u);
    // Part of the solid reaches the top while the footprint at the top is narrower than the
    // battery at the bottom: the motor body is on top and the battery pack at the bottom.
    double top_width = 0.0, bottom_width = 0.0;
    for (const TriangleMesh& part : drill.parts) {
        const auto [lo, hi] = part.bounds();
        if (hi.z() > 0.22 - 1e-9) top_width = std::max(top_width, hi.y() - lo.y());
        if (lo.z() < 1e-9) bottom_width = std::max(bottom_width, hi.y() - lo.y());
    }
    EXPECT_NEAR(bottom_width, 0.065, 1e-9);
    EXPECT_GT(top_width, 0.03);
    EXPECT_LT(top_width, bottom_width);
}

TEST(ObjectLibrary, BananaIsAThinArcOnTheTable) {
    const ObjectModel banana = make_library_object("banana");
    EXPECT_GE(banana.parts.size(), 5u);
    EXPECT_LE(banana.parts.size(), 6u);
    // 3.5 - 4 cm thick, lying flat, longer than wide, and curved (wider than it is thick).
    EXPECT_GE(banana.dimensions.z(), 0.035);
    EXPECT_LE(banana.dimensions.z(), 0.040);
    EXPECT_GT(banana.dimensions.x(), 0.15);
    EXPECT_LT(banana.dimensions.x(), 0.19);
    EXPECT_GT(banana.dimensions.y(), banana.dimensions.z() + 0.02);
    // Length along the chain of segment centres is about 19 cm.
    double length = 0.0;
    Eigen::Vector3d previous;
    for (std::size_t k = 0; k < banana.parts.size(); ++k) {
        const Eigen::Vector3d centre = banana.parts[k].vertices.colwise().mean().transpose();
        if (k > 0) length += (centre - previous).norm();
        previous = centre;
    }
    // Centres of the end segments sit half a segment in from the tips.
    const double segment = length / (banana.parts.size() - 1);
    EXPECT_NEAR(length + segment, 0.19, 0.01);
    // Every segment touches or nearly touches the table (lying, not standing).
    for (const TriangleMesh& part : banana.parts) EXPECT_LT(part.bounds().first.z(), 0.003);
}

// The two fan-centre vertices of a frustum part (the cap centres, its axis end points): they
// are the vertices with the most incident triangles.
std::pair<Eigen::Vector3d, Eigen::Vector3d> cap_centres(const TriangleMesh& m) {
    std::vector<int> degree(m.num_vertices(), 0);
    for (Eigen::Index t = 0; t < m.triangles.rows(); ++t) {
        for (int k = 0; k < 3; ++k) ++degree[static_cast<std::size_t>(m.triangles(t, k))];
    }
    std::vector<int> order(degree.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::partial_sort(order.begin(), order.begin() + 2, order.end(),
                      [&](int a, int b) { return degree[a] > degree[b]; });
    return {row(m.vertices, order[0]), row(m.vertices, order[1])};
}

bool inside_convex(const TriangleMesh& m, const Eigen::Vector3d& p) {
    const Points n = m.face_normals();
    for (Eigen::Index t = 0; t < m.triangles.rows(); ++t) {
        if (row(n, t).dot(p - row(m.vertices, m.triangles(t, 0))) > 0.0) return false;
    }
    return true;
}

TEST(ObjectLibrary, BananaHasNoGapOnTheOutsideOfItsBends) {
    // Where two segments meet at an angle, the outside of the bend would open a wedge-shaped
    // gap unless the segments overlap there. Probe a point 0.9 r out from each joint along the
    // outer bisector: it must lie inside one of the two segments.
    const ObjectModel banana = make_library_object("banana");
    for (std::size_t k = 0; k + 1 < banana.parts.size(); ++k) {
        SCOPED_TRACE(k);
        const TriangleMesh& a = banana.parts[k];
        const TriangleMesh& b = banana.parts[k + 1];
        auto [a0, a1] = cap_centres(a);
        auto [b0, b1] = cap_centres(b);
        // Orient both axes along the banana: a1 and b0 are the ends facing each other.
        if ((a0 - b0).norm() + (a0 - b1).norm() < (a1 - b0).norm() + (a1 - b1).norm()) {
            std::swap(a0, a1);
        }
        if ((b1 - a1).norm() < (b0 - a1).norm()) std::swap(b0, b1);
        const Eigen::Vector3d da = (a1 - a0).normalized(), db = (b1 - b0).normalized();
        // The joint: closest point between the two axis lines.
        const Eigen::Vector3d w0 = a0 - b0;
        const double aa = da.dot(da), ab = da.dot(db), bb = db.dot(db);
        const double denom = aa * bb - ab * ab;
        ASSERT_GT(denom, 1e-6) << "segments are not bent";
        const double sa = (ab * db.dot(w0) - bb * da.dot(w0)) / denom;
        const double sb = (aa * db.dot(w0) - ab * da.dot(w0)) / denom;
        const Eigen::Vector3d joint = 0.5 * ((a0 + sa * da) + (b0 + sb * db));
        // Radius at the joint: distance of the far end ring of `a` from its axis.
        double radius = 0.0;
        for (Eigen::Index v = 0; v < a.vertices.rows(); ++v) {
            const Eigen::Vector3d p = row(a.vertices, v);
            if (std::abs((p - a1).dot(da)) < 1e-9) {
                radius = std::max(radius, (p - a1).norm());
            }
        }
        ASSERT_GT(radius, 0.0);
        const Eigen::Vector3d outward = (da - db).normalized();
        const Eigen::Vector3d probe = joint + 0.9 * radius * outward;
        EXPECT_TRUE(inside_convex(a, probe) || inside_convex(b, probe))
            << "gap at joint " << joint.transpose();
    }
}

TEST(ObjectLibrary, UnknownNameThrowsAndListsKnownNames) {
    EXPECT_THROW(make_library_object("teapot"), UnknownName);
    EXPECT_THROW(make_library_object(""), UnknownName);
    EXPECT_THROW(make_library_object("Tin_Can"), UnknownName);
    try {
        make_library_object("teapot");
        FAIL() << "no exception";
    } catch (const UnknownName& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("teapot"), std::string::npos) << what;
        for (const std::string& name : kExpectedNames) {
            EXPECT_NE(what.find(name), std::string::npos) << name << " missing in: " << what;
        }
    }
    // UnknownName is an InvalidInput (mapped to ValueError in Python).
    EXPECT_THROW(make_library_object("teapot"), InvalidInput);
}

}  // namespace
}  // namespace taskgrasp::sim
