#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/random.hpp"
#include "taskgrasp/grasp/force_closure.hpp"

using namespace taskgrasp;
using namespace taskgrasp::grasp;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHalf = 0.05;                         // half width of the test box / sphere radius
const double kTorqueScale = kHalf * std::sqrt(3.0);    // box corner distance from the CoM

Points rows(std::initializer_list<Eigen::Vector3d> vs) {
    Points P(static_cast<Eigen::Index>(vs.size()), 3);
    Eigen::Index i = 0;
    for (const auto& v : vs) P.row(i++) = v.transpose();
    return P;
}

// Two contacts on the opposite x faces of the box, through the CoM at the origin.
Points box_contacts() { return rows({{kHalf, 0, 0}, {-kHalf, 0, 0}}); }
Points box_normals() { return rows({{1, 0, 0}, {-1, 0, 0}}); }

// Three contacts 120 degrees apart on the equator of a sphere centred at the origin.
void equator(Points& contacts, Points& normals) {
    contacts.resize(3, 3);
    normals.resize(3, 3);
    for (int i = 0; i < 3; ++i) {
        const double a = 2.0 * kPi * i / 3.0 + 0.3;
        normals.row(i) << std::cos(a), std::sin(a), 0.0;
        contacts.row(i) = kHalf * normals.row(i);
    }
}

ForceClosureParams point_contacts(double mu, int edges) {
    ForceClosureParams p;
    p.friction = mu;
    p.cone_edges = edges;
    p.patch_radius = 0.0;
    return p;
}

// Generator wrenches exactly as the header documents them, each with unit normal force.
std::vector<Eigen::Matrix<double, 6, 1>> documented_wrenches(const Points& c, const Points& n,
                                                             const Eigen::Vector3d& com,
                                                             double ts,
                                                             const ForceClosureParams& p) {
    const int points = p.patch_radius > 0.0 ? p.patch_points : 1;
    std::vector<Eigen::Matrix<double, 6, 1>> W;
    for (Eigen::Index i = 0; i < c.rows(); ++i) {
        const Eigen::Vector3d ni = n.row(i).transpose();
        const Eigen::Vector3d t1 = ni.unitOrthogonal(), t2 = ni.cross(t1);
        for (int j = 0; j < points; ++j) {
            const double a = 2.0 * kPi * j / points;
            const Eigen::Vector3d at =
                c.row(i).transpose() + p.patch_radius * (std::cos(a) * t1 + std::sin(a) * t2);
            for (int k = 0; k < p.cone_edges; ++k) {
                const double t = 2.0 * kPi * k / p.cone_edges;
                const Eigen::Vector3d f =
                    -ni + p.friction * (std::cos(t) * t1 + std::sin(t) * t2);
                Eigen::Matrix<double, 6, 1> w;
                w << f, ((at - com) / ts).cross(f);
                W.push_back(w);
            }
        }
    }
    return W;
}

// Independent answer: enumerate every 6-subset of the wrenches, keep the hyperplanes through
// them that support the whole set (the hull's facets) and take the origin's smallest distance
// inside them. Exact, and affordable for a dozen wrenches (924 subsets).
GraspQuality brute_force(const std::vector<Eigen::Matrix<double, 6, 1>>& W) {
    const int n = static_cast<int>(W.size());
    double depth = std::numeric_limits<double>::infinity();
    bool any_facet = false;
    std::vector<int> idx(6);
    for (int i = 0; i < 6; ++i) idx[i] = i;
    while (true) {
        Eigen::MatrixXd D(5, 6);  // dynamic: GCC misreads fixed-size 5x6 JacobiSVD as uninitialised
        for (int r = 0; r < 5; ++r) D.row(r) = (W[idx[r + 1]] - W[idx[0]]).transpose();
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(D, Eigen::ComputeFullV);
        if (svd.singularValues()(4) > 1e-9) {
            const Eigen::Matrix<double, 6, 1> a = svd.matrixV().col(5);  // unit null vector
            const double b = a.dot(W[idx[0]]);
            double lo = 0.0, hi = 0.0;
            for (const auto& w : W) {
                lo = std::min(lo, a.dot(w) - b);
                hi = std::max(hi, a.dot(w) - b);
            }
            // a.w <= b for all w: facet with outward normal a, origin depth b; mirrored case.
            if (hi <= 1e-10) { any_facet = true; depth = std::min(depth, b); }
            if (lo >= -1e-10) { any_facet = true; depth = std::min(depth, -b); }
        }
        int k = 5;
        while (k >= 0 && idx[k] == n - 6 + k) --k;
        if (k < 0) break;
        ++idx[k];
        for (int j = k + 1; j < 6; ++j) idx[j] = idx[j - 1] + 1;
    }
    if (!any_facet || depth <= 1e-12) return {};
    return {true, depth};
}

Eigen::Vector3d random_unit(std::uint64_t seed, std::uint64_t k) {
    Eigen::Vector3d v(standard_normal(seed, 3 * k), standard_normal(seed, 3 * k + 1),
                      standard_normal(seed, 3 * k + 2));
    return v.normalized();
}

}  // namespace

TEST(ForceClosure, AntipodalPatchesOnBoxAreInForceClosure) {
    const GraspQuality q =
        evaluate_force_closure(box_contacts(), box_normals(), Eigen::Vector3d::Zero(), kTorqueScale);
    EXPECT_TRUE(q.force_closure);
    EXPECT_GT(q.epsilon, 0.0);
    // With total normal force 1 no generator has a lateral (y) force above mu, so the
    // support function in that direction, and hence epsilon, is at most mu.
    EXPECT_LE(q.epsilon, 0.8 + 1e-12);
    RecordProperty("epsilon", std::to_string(q.epsilon));
    std::printf("antipodal box epsilon (mu 0.8, r 1 cm, 4 x 8): %.6f\n", q.epsilon);
}

TEST(ForceClosure, AntipodalPatchEpsilonIsTheirTorsionalCapacity) {
    // Known answer: squeezing and lateral loads are easy for two opposed pads; the weakest
    // direction is torsion about their line. The largest generator torque about x is
    // r mu / torque_scale (a cone edge perpendicular to a patch radius, which 4 patch points
    // and 8 edges in the same tangent basis contain), and the ball touches the hull there.
    for (const double r : {0.005, 0.01}) {
        for (const double mu : {0.5, 0.8}) {
            ForceClosureParams p;
            p.friction = mu;
            p.patch_radius = r;
            const GraspQuality q = evaluate_force_closure(box_contacts(), box_normals(),
                                                          Eigen::Vector3d::Zero(), kTorqueScale, p);
            EXPECT_NEAR(q.epsilon, r * mu / kTorqueScale, 1e-9) << "r " << r << " mu " << mu;
        }
    }
}

TEST(ForceClosure, AntipodalPointContactsCannotResistTorqueAboutTheirLine) {
    const GraspQuality q = evaluate_force_closure(box_contacts(), box_normals(),
                                                  Eigen::Vector3d::Zero(), kTorqueScale,
                                                  point_contacts(0.8, 8));
    EXPECT_FALSE(q.force_closure);
    EXPECT_EQ(q.epsilon, 0.0);
}

TEST(ForceClosure, TwoPointContactsAreDegenerateForAnyLineAndCoM) {
    // Forces applied on a line have no moment about it, whatever the CoM: the wrenches span
    // 5 dimensions. On a rotated line that moment is rounding noise rather than exact zeros.
    const Eigen::Vector3d d = Eigen::Vector3d(1, 2, 3).normalized();
    const Eigen::Vector3d com(0.01, -0.02, 0.005);
    const Points c = rows({com + kHalf * d, com - kHalf * d});
    const Points n = rows({d, -d});
    const GraspQuality q = evaluate_force_closure(c, n, Eigen::Vector3d(0.03, 0.01, -0.02), kTorqueScale,
                                                  point_contacts(0.8, 8));
    EXPECT_FALSE(q.force_closure);
    EXPECT_EQ(q.epsilon, 0.0);
}

TEST(ForceClosure, ContactsOnOneFaceAreNotInForceClosure) {
    // Every wrench has the same normal force component, so they lie on a hyperplane that
    // misses the origin: this exercises Qhull's flat-simplex error (QH6154), which must come
    // back as "not in force closure" without a word on stderr.
    const Eigen::Vector3d up(0, 0, 1);
    const Points two = rows({{0.02, 0, kHalf}, {-0.02, 0, kHalf}});
    const Points three = rows({{0.02, 0, kHalf}, {-0.02, 0.01, kHalf}, {0, -0.03, kHalf}});
    for (const Points* c : {&two, &three}) {
        Points n(c->rows(), 3);
        n.rowwise() = up.transpose();
        for (double mu : {0.3, 0.8, 2.0}) {
            ForceClosureParams p;
            p.friction = mu;
            testing::internal::CaptureStderr();
            const GraspQuality q =
                evaluate_force_closure(*c, n, Eigen::Vector3d::Zero(), kTorqueScale, p);
            EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
            EXPECT_FALSE(q.force_closure) << c->rows() << " contacts, mu " << mu;
            EXPECT_EQ(q.epsilon, 0.0);
        }
    }
}

TEST(ForceClosure, ThreeContactsAroundSphereEquatorAreInForceClosure) {
    Points c, n;
    equator(c, n);
    const GraspQuality patch = evaluate_force_closure(c, n, Eigen::Vector3d::Zero(), kHalf);
    EXPECT_TRUE(patch.force_closure);
    EXPECT_GT(patch.epsilon, 0.0);
    const GraspQuality point =
        evaluate_force_closure(c, n, Eigen::Vector3d::Zero(), kHalf, point_contacts(0.8, 8));
    EXPECT_TRUE(point.force_closure);
    EXPECT_GT(point.epsilon, 0.0);
}

TEST(ForceClosure, FrictionlessContactsAreNotInForceClosure) {
    Points c, n;
    equator(c, n);
    ForceClosureParams p;
    p.friction = 0.0;
    EXPECT_FALSE(evaluate_force_closure(c, n, Eigen::Vector3d::Zero(), kHalf, p).force_closure);
}

TEST(ForceClosure, TooFewWrenchesAreNotInForceClosure) {
    // One point contact with a 3-edge cone: 3 wrenches cannot enclose a 6D ball.
    const GraspQuality q = evaluate_force_closure(rows({{kHalf, 0, 0}}), rows({{1, 0, 0}}),
                                                  Eigen::Vector3d::Zero(), kHalf,
                                                  point_contacts(1.0, 3));
    EXPECT_FALSE(q.force_closure);
    EXPECT_EQ(q.epsilon, 0.0);
    EXPECT_FALSE(evaluate_force_closure(rows({{kHalf, 0, 0}}), rows({{1, 0, 0}}),
                                        Eigen::Vector3d::Zero(), kHalf)
                     .force_closure);
}

TEST(ForceClosure, EpsilonGrowsWithFriction) {
    Points c, n;
    equator(c, n);
    for (const bool patch : {false, true}) {
        double previous = 0.0;
        for (const double mu : {0.3, 0.8, 1.2}) {
            ForceClosureParams p;
            p.friction = mu;
            if (!patch) p.patch_radius = 0.0;
            const GraspQuality q = evaluate_force_closure(c, n, Eigen::Vector3d::Zero(), kHalf, p);
            EXPECT_TRUE(q.force_closure) << "mu " << mu;
            EXPECT_GT(q.epsilon, previous + 1e-6) << "mu " << mu << " patch " << patch;
            previous = q.epsilon;
        }
    }
    double previous = 0.0;
    for (const double mu : {0.3, 0.8, 1.2}) {
        ForceClosureParams p;
        p.friction = mu;
        const double eps =
            evaluate_force_closure(box_contacts(), box_normals(), Eigen::Vector3d::Zero(),
                                   kTorqueScale, p)
                .epsilon;
        EXPECT_GT(eps, previous + 1e-6) << "box, mu " << mu;
        previous = eps;
    }
}

TEST(ForceClosure, EpsilonIsInvariantToTranslation) {
    Points c, n;
    equator(c, n);
    const Eigen::Vector3d com(0.004, -0.003, 0.002), shift(0.7, -1.3, 2.1);
    const double ref = evaluate_force_closure(c, n, com, kHalf).epsilon;
    Points moved = c;
    moved.rowwise() += shift.transpose();
    EXPECT_NEAR(evaluate_force_closure(moved, n, com + shift, kHalf).epsilon, ref, 1e-9 * ref);
}

TEST(ForceClosure, EpsilonIsInvariantToRigidTransformUpToDiscretisation) {
    // A rotation changes only the phase of the cone edges and patch points about each normal
    // (their tangent basis is derived from the normal's coordinates), which moves epsilon by
    // at most the polyhedral approximation error: measured ~1% for 16-edge point contacts and
    // ~4.5% at the default 4 patch points x 8 edges over several rotations.
    Points c, n;
    equator(c, n);
    c.row(2) += Eigen::RowVector3d(0, 0, 0.01);  // break the symmetry
    const Eigen::Vector3d com(0.004, -0.003, 0.002);
    const Eigen::Isometry3d T = Eigen::Translation3d(0.3, -0.2, 1.0) *
                                Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, -2, 0.5).normalized());
    const Points c2 = (c * T.linear().transpose()).rowwise() + T.translation().transpose();
    const Points n2 = n * T.linear().transpose();
    struct Case { ForceClosureParams p; double tolerance; };
    for (const Case& k : {Case{point_contacts(0.8, 16), 0.025}, Case{ForceClosureParams{}, 0.1}}) {
        const double ref = evaluate_force_closure(c, n, com, kHalf, k.p).epsilon;
        const double moved = evaluate_force_closure(c2, n2, T * com, kHalf, k.p).epsilon;
        EXPECT_GT(ref, 0.0);
        EXPECT_NEAR(moved, ref, k.tolerance * ref) << k.p.cone_edges << " edges";
        std::printf("rigid transform, %d edges, patch r %g: %.6f vs %.6f\n", k.p.cone_edges,
                    k.p.patch_radius, ref, moved);
    }
}

TEST(ForceClosure, EpsilonIsInvariantToUniformScaling) {
    Points c, n;
    equator(c, n);
    const Eigen::Vector3d com(0.004, -0.003, 0.002);
    ForceClosureParams p;
    const double ref = evaluate_force_closure(c, n, com, kHalf, p).epsilon;
    const double ref_box =
        evaluate_force_closure(box_contacts(), box_normals(), com, kTorqueScale, p).epsilon;
    for (const double s : {0.1, 3.7, 40.0}) {
        ForceClosureParams ps = p;
        ps.patch_radius = s * p.patch_radius;  // the patch is a length too
        EXPECT_NEAR(evaluate_force_closure(s * c, n, s * com, s * kHalf, ps).epsilon, ref,
                    1e-9 * ref)
            << "scale " << s;
        EXPECT_NEAR(evaluate_force_closure(s * box_contacts(), box_normals(), s * com,
                                           s * kTorqueScale, ps)
                        .epsilon,
                    ref_box, 1e-9 * ref_box)
            << "scale " << s;
    }
}

TEST(ForceClosure, TwoContactsNeedTheirLineInsideBothFrictionCones) {
    // Normals rotated by `tilt` about z away from antipodal. Fine cones (inscribed radius
    // mu cos(pi/16): atan 0.456 instead of 0.464) and small patches (lines between patch
    // points deviate by <= r / half distance = 0.04 rad) keep the margins unambiguous.
    ForceClosureParams p;
    p.friction = 0.5;
    p.cone_edges = 16;
    p.patch_points = 3;
    p.patch_radius = 0.002;
    const double limit = std::atan(p.friction);
    for (const double tilt : {0.0, limit - 0.06, limit + 0.07, limit + 0.3}) {
        const Points n = rows({{std::cos(tilt), std::sin(tilt), 0}, {-std::cos(tilt), std::sin(tilt), 0}});
        const GraspQuality q =
            evaluate_force_closure(box_contacts(), n, Eigen::Vector3d::Zero(), kTorqueScale, p);
        EXPECT_EQ(q.force_closure, tilt < limit) << "tilt " << tilt << " limit " << limit;
        EXPECT_EQ(q.epsilon > 0.0, tilt < limit) << "tilt " << tilt;
    }
}

TEST(ForceClosure, MatchesBruteForceFacetEnumeration) {
    // Four random point contacts with 3-edge cones on a sphere around a shifted CoM: 12
    // wrenches, few enough to enumerate every candidate facet.
    const ForceClosureParams p = point_contacts(0.6, 3);
    int closed = 0, open = 0;
    for (std::uint64_t seed = 1; seed <= 30; ++seed) {
        Points c(4, 3), n(4, 3);
        for (int i = 0; i < 4; ++i) {
            n.row(i) = random_unit(seed, static_cast<std::uint64_t>(i)).transpose();
            c.row(i) = kHalf * n.row(i);
        }
        const Eigen::Vector3d com = 0.2 * kHalf * random_unit(seed, 10);
        const GraspQuality got = evaluate_force_closure(c, n, com, kHalf, p);
        const GraspQuality want = brute_force(documented_wrenches(c, n, com, kHalf, p));
        EXPECT_EQ(got.force_closure, want.force_closure) << "seed " << seed;
        EXPECT_NEAR(got.epsilon, want.epsilon, 1e-9) << "seed " << seed;
        (want.force_closure ? closed : open) += 1;
    }
    // The seeds must exercise both outcomes for the comparison to mean anything.
    EXPECT_GE(closed, 3);
    EXPECT_GE(open, 3);
    std::printf("brute force, point contacts: %d in force closure, %d not\n", closed, open);
}

TEST(ForceClosure, PatchContactsMatchBruteForceFacetEnumeration) {
    // Two patch contacts of 3 points x 3 edges (18 wrenches, 18564 candidate facets): checks
    // the patch geometry and that every patch generator carries a unit normal force.
    ForceClosureParams p;
    p.friction = 0.7;
    p.cone_edges = 3;
    p.patch_points = 3;
    p.patch_radius = 0.01;
    int closed = 0, open = 0;
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
        Points c(2, 3), n(2, 3);
        const Eigen::Vector3d d = random_unit(seed, 0);
        // Nearly antipodal, so that some seeds are in force closure and some are not.
        const Eigen::Vector3d e = (-d + 2.0 * random_unit(seed, 1)).normalized();
        n << d.transpose(), e.transpose();
        c = kHalf * n;
        const Eigen::Vector3d com = 0.1 * kHalf * random_unit(seed, 2);
        const GraspQuality got = evaluate_force_closure(c, n, com, kHalf, p);
        const GraspQuality want = brute_force(documented_wrenches(c, n, com, kHalf, p));
        EXPECT_EQ(got.force_closure, want.force_closure) << "seed " << seed;
        EXPECT_NEAR(got.epsilon, want.epsilon, 1e-9) << "seed " << seed;
        (want.force_closure ? closed : open) += 1;
    }
    EXPECT_GE(closed, 2);
    EXPECT_GE(open, 2);
    std::printf("brute force, patch contacts: %d in force closure, %d not\n", closed, open);
}

TEST(ForceClosure, SmallPatchTendsToPointContactWhateverItsSampling) {
    // Each patch generator has unit normal force, so a vanishing patch gives the point-contact
    // epsilon for any number of patch points (a 1 / patch_points weighting would divide it).
    Points c, n;
    equator(c, n);
    const ForceClosureParams point = point_contacts(0.8, 8);
    const double ref = evaluate_force_closure(c, n, Eigen::Vector3d::Zero(), kHalf, point).epsilon;
    ASSERT_GT(ref, 0.0);
    for (const int points : {3, 4, 6}) {
        ForceClosureParams p = point;
        p.patch_radius = 1e-7;
        p.patch_points = points;
        EXPECT_NEAR(evaluate_force_closure(c, n, Eigen::Vector3d::Zero(), kHalf, p).epsilon, ref,
                    1e-4 * ref)
            << points << " patch points";
    }
}

TEST(ForceClosure, EpsilonIsTheSupportFunctionMinimum) {
    // For a hull around the origin, epsilon = min over unit u of max over wrenches of u.w:
    // every sampled direction bounds it from above, and the minimiser is attained at a facet
    // normal, which the brute force above checks; here the sampled bound must hold.
    Points c, n;
    equator(c, n);
    const ForceClosureParams p = point_contacts(0.8, 4);
    const GraspQuality q = evaluate_force_closure(c, n, Eigen::Vector3d::Zero(), kHalf, p);
    ASSERT_TRUE(q.force_closure);
    const auto W = documented_wrenches(c, n, Eigen::Vector3d::Zero(), kHalf, p);
    double best = std::numeric_limits<double>::infinity();
    for (std::uint64_t k = 0; k < 20000; ++k) {
        Eigen::Matrix<double, 6, 1> u;
        for (int d = 0; d < 6; ++d) u(d) = standard_normal(99, 6 * k + static_cast<std::uint64_t>(d));
        u.normalize();
        double h = -std::numeric_limits<double>::infinity();
        for (const auto& w : W) h = std::max(h, u.dot(w));
        best = std::min(best, h);
    }
    EXPECT_GE(best, q.epsilon - 1e-12);
    EXPECT_LT(best, 3.0 * q.epsilon);  // random sampling in 6D gets within a small factor
}

TEST(ForceClosure, ConcurrentCallsAgreeWithSerialOnes) {
    Points eq_c, eq_n;
    equator(eq_c, eq_n);
    struct Case { Points c, n; ForceClosureParams p; };
    const std::vector<Case> cases = {
        {box_contacts(), box_normals(), {}},
        {box_contacts(), box_normals(), point_contacts(0.8, 8)},  // Qhull error path
        {eq_c, eq_n, {}},
        {eq_c, eq_n, point_contacts(0.5, 6)},
    };
    std::vector<GraspQuality> serial;
    for (const auto& k : cases)
        serial.push_back(evaluate_force_closure(k.c, k.n, Eigen::Vector3d::Zero(), kHalf, k.p));
    constexpr int kThreads = 4, kRepeats = 12;
    std::vector<int> mismatches(kThreads, 0);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
        threads.emplace_back([&, t] {
            for (int r = 0; r < kRepeats; ++r) {
                const std::size_t i = static_cast<std::size_t>(t + r) % cases.size();
                const auto& k = cases[i];
                const GraspQuality q =
                    evaluate_force_closure(k.c, k.n, Eigen::Vector3d::Zero(), kHalf, k.p);
                if (q.force_closure != serial[i].force_closure || q.epsilon != serial[i].epsilon)
                    ++mismatches[static_cast<std::size_t>(t)];
            }
        });
    }
    for (auto& th : threads) th.join();
    for (int t = 0; t < kThreads; ++t) EXPECT_EQ(mismatches[static_cast<std::size_t>(t)], 0);
}

// ---- the linear-programme test (in_force_closure) against the hull (evaluate_force_closure) ----

TEST(ForceClosureLp, KnownAnswers) {
    Points eq_c, eq_n;
    equator(eq_c, eq_n);
    const Eigen::Vector3d o = Eigen::Vector3d::Zero();
    EXPECT_TRUE(in_force_closure(box_contacts(), box_normals(), o, kTorqueScale));           // patches
    EXPECT_FALSE(in_force_closure(box_contacts(), box_normals(), o, kTorqueScale, point_contacts(0.8, 8)));
    EXPECT_TRUE(in_force_closure(eq_c, eq_n, o, kHalf, point_contacts(0.5, 6)));
    EXPECT_FALSE(in_force_closure(eq_c, eq_n, o, kHalf, point_contacts(0.0, 6)));           // frictionless
    // Three contacts on one face push the same way: nothing holds the object against them.
    const Points face = rows({{kHalf, 0.02, 0}, {kHalf, -0.02, 0.01}, {kHalf, 0, -0.02}});
    const Points up = rows({{1, 0, 0}, {1, 0, 0}, {1, 0, 0}});
    EXPECT_FALSE(in_force_closure(face, up, o, kTorqueScale));
}

TEST(ForceClosureLp, AgreesWithTheHullOnRandomGrasps) {
    // Two or three contacts on a sphere of radius kHalf, normals tilted off the radial by up to
    // ~35 deg, friction 0.2 - 1.0, point and patch contacts: in and out of force closure both.
    int inside = 0, outside = 0, disagree = 0, boundary = 0;
    for (std::uint64_t k = 0; k < 400; ++k) {
        const int contacts = 2 + static_cast<int>(k % 2);
        Points c(contacts, 3), n(contacts, 3);
        for (int i = 0; i < contacts; ++i) {
            const Eigen::Vector3d r = random_unit(17, 10 * k + i);
            c.row(i) = kHalf * r.transpose();
            n.row(i) = (r + 0.7 * random_unit(29, 10 * k + i) * uniform01(31, k)).normalized().transpose();
        }
        ForceClosureParams p;
        p.friction = 0.2 + 0.8 * uniform01(37, k);
        p.cone_edges = 6;
        p.patch_points = 3;
        if (k % 3 == 0) p.patch_radius = 0.0;
        const GraspQuality hull = evaluate_force_closure(c, n, Eigen::Vector3d::Zero(), kTorqueScale, p);
        const bool lp = in_force_closure(c, n, Eigen::Vector3d::Zero(), kTorqueScale, p);
        if (hull.force_closure && hull.epsilon < 1e-6) {
            ++boundary;  // within rounding of the boundary either answer is right
            continue;
        }
        (hull.force_closure ? inside : outside) += 1;
        disagree += lp != hull.force_closure;
    }
    EXPECT_EQ(disagree, 0);
    EXPECT_GT(inside, 40);   // both outcomes are exercised
    EXPECT_GT(outside, 40);
    EXPECT_LT(boundary, 10);
}

TEST(ForceClosureLp, ConcurrentCallsAgreeWithSerialOnes) {
    Points eq_c, eq_n;
    equator(eq_c, eq_n);
    const bool a = in_force_closure(eq_c, eq_n, Eigen::Vector3d::Zero(), kHalf);
    const bool b = in_force_closure(box_contacts(), box_normals(), Eigen::Vector3d::Zero(), kHalf,
                                    point_contacts(0.8, 8));
    std::vector<int> wrong(4, 0);
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
        threads.emplace_back([&, t] {
            for (int r = 0; r < 20; ++r) {
                wrong[static_cast<std::size_t>(t)] +=
                    in_force_closure(eq_c, eq_n, Eigen::Vector3d::Zero(), kHalf) != a;
                wrong[static_cast<std::size_t>(t)] +=
                    in_force_closure(box_contacts(), box_normals(), Eigen::Vector3d::Zero(), kHalf,
                                     point_contacts(0.8, 8)) != b;
            }
        });
    }
    for (auto& th : threads) th.join();
    for (int w : wrong) EXPECT_EQ(w, 0);
}

TEST(ForceClosure, AcceptsNearlyUnitNormalsAndIgnoresPatchPointsOfPointContacts) {
    ForceClosureParams p = point_contacts(0.8, 8);
    p.patch_points = 0;  // unused with patch_radius 0
    Points c, n;
    equator(c, n);
    const double ref = evaluate_force_closure(c, n, Eigen::Vector3d::Zero(), kHalf, p).epsilon;
    EXPECT_GT(ref, 0.0);
    EXPECT_NEAR(evaluate_force_closure(c, 1.0009 * n, Eigen::Vector3d::Zero(), kHalf, p).epsilon,
                ref, 1e-9);
}

// ---- invalid input ----

namespace {
void expect_invalid(const Points& c, const Points& n, const Eigen::Vector3d& com, double ts,
                    const ForceClosureParams& p) {
    EXPECT_THROW(evaluate_force_closure(c, n, com, ts, p), InvalidInput);
    EXPECT_THROW(in_force_closure(c, n, com, ts, p), InvalidInput);
}
}  // namespace

TEST(ForceClosureInput, RejectsEmptyContacts) {
    expect_invalid(Points(0, 3), Points(0, 3), Eigen::Vector3d::Zero(), 1.0, {});
}

TEST(ForceClosureInput, RejectsMismatchedRows) {
    expect_invalid(box_contacts(), rows({{1, 0, 0}}), Eigen::Vector3d::Zero(), 1.0, {});
}

TEST(ForceClosureInput, RejectsNonFiniteValues) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    Points c = box_contacts(), n = box_normals();
    c(1, 2) = nan;
    expect_invalid(c, box_normals(), Eigen::Vector3d::Zero(), 1.0, {});
    n(0, 0) = nan;
    expect_invalid(box_contacts(), n, Eigen::Vector3d::Zero(), 1.0, {});
    expect_invalid(box_contacts(), box_normals(), Eigen::Vector3d(0, inf, 0), 1.0, {});
}

TEST(ForceClosureInput, RejectsNonUnitNormals) {
    expect_invalid(box_contacts(), 1.01 * box_normals(), Eigen::Vector3d::Zero(), 1.0, {});
    expect_invalid(box_contacts(), rows({{0, 0, 0}, {-1, 0, 0}}), Eigen::Vector3d::Zero(), 1.0,
                   {});
}

TEST(ForceClosureInput, RejectsBadTorqueScale) {
    for (const double ts : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                            std::numeric_limits<double>::infinity()}) {
        expect_invalid(box_contacts(), box_normals(), Eigen::Vector3d::Zero(), ts, {});
    }
}

TEST(ForceClosureInput, RejectsBadFriction) {
    for (const double mu : {-0.1, std::numeric_limits<double>::quiet_NaN()}) {
        ForceClosureParams p;
        p.friction = mu;
        expect_invalid(box_contacts(), box_normals(), Eigen::Vector3d::Zero(), 1.0, p);
    }
}

TEST(ForceClosureInput, RejectsTooFewConeEdges) {
    ForceClosureParams p;
    p.cone_edges = 2;
    expect_invalid(box_contacts(), box_normals(), Eigen::Vector3d::Zero(), 1.0, p);
}

TEST(ForceClosureInput, RejectsBadPatchRadius) {
    for (const double r : {-0.001, std::numeric_limits<double>::quiet_NaN()}) {
        ForceClosureParams p;
        p.patch_radius = r;
        expect_invalid(box_contacts(), box_normals(), Eigen::Vector3d::Zero(), 1.0, p);
    }
}

TEST(ForceClosureInput, RejectsTooFewPatchPoints) {
    ForceClosureParams p;
    p.patch_points = 2;
    expect_invalid(box_contacts(), box_normals(), Eigen::Vector3d::Zero(), 1.0, p);
}

TEST(ForceClosureInput, MessageNamesTheProblem) {
    ForceClosureParams p;
    p.cone_edges = 1;
    try {
        evaluate_force_closure(box_contacts(), box_normals(), Eigen::Vector3d::Zero(), 1.0, p);
        FAIL() << "expected InvalidInput";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("cone_edges"), std::string::npos) << e.what();
    }
}
