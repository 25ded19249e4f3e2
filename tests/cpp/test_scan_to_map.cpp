// Scan-to-map localisation of the base: a known planar offset in a room of four walls and a
// table is recovered, one wall alone is degenerate (the believed pose is kept), bad input and
// bad parameters are typed errors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/registration/scan_to_map.hpp"

using namespace taskgrasp;
using namespace taskgrasp::registration;

namespace {

constexpr double kDeg = M_PI / 180.0;
using Boxes = Eigen::Matrix<double, Eigen::Dynamic, 6>;

// Points on the rectangles origin + a u + b v (a, b uniform in [0, 1]), 1 cm noise.
void plane(std::vector<Eigen::Vector3d>& out, std::mt19937_64& rng, int n, const Eigen::Vector3d& o,
           const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::normal_distribution<double> N(0.0, 0.01);
    for (int i = 0; i < n; ++i) out.push_back(o + U(rng) * u + U(rng) * v + Eigen::Vector3d(N(rng), N(rng), N(rng)));
}

// A 6 x 6 x 2.5 m room about the origin (`walls` of x+, x-, y+, y-) and a table box.
Points room(std::uint64_t seed, int walls = 0xf, bool table = true) {
    std::mt19937_64 rng(seed);
    std::vector<Eigen::Vector3d> p;
    const Eigen::Vector3d z(0, 0, 2.5);
    if (walls & 1) plane(p, rng, 1500, {3, -3, 0}, {0, 6, 0}, z);
    if (walls & 2) plane(p, rng, 1500, {-3, -3, 0}, {0, 6, 0}, z);
    if (walls & 4) plane(p, rng, 1500, {-3, 3, 0}, {6, 0, 0}, z);
    if (walls & 8) plane(p, rng, 1500, {-3, -3, 0}, {6, 0, 0}, z);
    if (table) {
        plane(p, rng, 400, {0.6, -0.9, 0}, {1.2, 0, 0}, {0, 0, 0.75});
        plane(p, rng, 400, {0.6, -0.1, 0}, {1.2, 0, 0}, {0, 0, 0.75});
        plane(p, rng, 400, {0.6, -0.9, 0}, {0, 0.8, 0}, {0, 0, 0.75});
        plane(p, rng, 400, {1.8, -0.9, 0}, {0, 0.8, 0}, {0, 0, 0.75});
    }
    Points P(static_cast<Eigen::Index>(p.size()), 3);
    for (std::size_t i = 0; i < p.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = p[i].transpose();
    return P;
}

Pose planar(double x, double y, double yaw) { return pose_from_xyz_rpy({x, y, 0.0}, {0.0, 0.0, yaw}); }

// The returns as a robot believing itself at `believed` expresses them.
Points as_believed(const Points& P, const Pose& truth, const Pose& believed) {
    const Pose M = believed * truth.inverse();
    return ((P * M.linear().transpose()).rowwise() + M.translation().transpose()).eval();
}

double yaw_of(const Pose& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

}  // namespace

TEST(ScanToMap, RecoversAKnownOffset) {
    const Pose truth = planar(0.4, 0.3, 0.7);
    const Pose believed = planar(0.52, 0.3, 0.7 + 4.0 * kDeg);
    const auto r = localise_scan(as_believed(room(2), truth, believed), room(1), believed, Boxes(0, 6));
    ASSERT_TRUE(r.trusted()) << to_string(r.status);
    EXPECT_LT((r.T_W_B.translation() - truth.translation()).head<2>().norm(), 0.01);
    EXPECT_LT(std::abs(yaw_of(r.T_W_B) - yaw_of(truth)), 0.5 * kDeg);
    EXPECT_GT(r.inlier_fraction, 0.8);
}

TEST(ScanToMap, OneWallIsDegenerateAndKeepsTheBelievedPose) {
    const Pose truth = planar(0, 0, 0);
    const Pose believed = planar(0.1, 0.08, 3.0 * kDeg);
    const auto r = localise_scan(as_believed(room(2, 1, false), truth, believed), room(1, 1, false), believed,
                                 Boxes(0, 6));
    EXPECT_EQ(r.status, LocalisationStatus::kDegenerate);
    EXPECT_TRUE(r.T_W_B.isApprox(believed));
}

TEST(ScanToMap, BadInputIsATypedError) {
    const Points map = room(1);
    EXPECT_THROW(localise_scan(Points(0, 3), map, Pose::Identity(), Boxes(0, 6)), InvalidInput);
    EXPECT_THROW(localise_scan(map, Points(0, 3), Pose::Identity(), Boxes(0, 6)), InvalidInput);
    Points bad = map;
    bad(0, 0) = NAN;
    EXPECT_THROW(localise_scan(bad, map, Pose::Identity(), Boxes(0, 6)), InvalidInput);
    Boxes box(1, 6);
    box << 1, 1, 1, 0, 0, 0;
    EXPECT_THROW(localise_scan(map, map, Pose::Identity(), box), InvalidInput);
    ScanToMapParams p;
    p.min_correspondence = 1.0;
    EXPECT_THROW(p.validate(), InvalidInput);
    p = {};
    p.grid_cell = 0.0;
    EXPECT_THROW(localise_scan(map, map, Pose::Identity(), Boxes(0, 6), p), InvalidInput);
    p = {};
    p.grid_cell = 1e-5;
    EXPECT_THROW(p.validate(), ResourceLimit);
}
