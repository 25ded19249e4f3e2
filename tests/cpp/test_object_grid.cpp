// The object map M: ray clipping, log-odds updates, classification and ray walks.
#include <gtest/gtest.h>

#include <cmath>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/mapping/object_grid.hpp"

using namespace taskgrasp;
using namespace taskgrasp::mapping;

namespace {

// A 10 x 10 x 10 cell box of 1 cm cells centred on (1, 0, 0.5) in W.
ObjectGrid small_grid(ObjectGridParams p = {}) {
    p.resolution = 0.01;
    Pose T = Pose::Identity();
    T.translation() = Eigen::Vector3d(1.0, 0.0, 0.5);
    return ObjectGrid(T, Eigen::Vector3d(0.1, 0.1, 0.1), p);
}

Points row(double x, double y, double z) {
    Points p(1, 3);
    p << x, y, z;
    return p;
}

double logistic(double l) { return 1.0 / (1.0 + std::exp(-l)); }
double logit(double p) { return std::log(p / (1 - p)); }

}  // namespace

TEST(ClipSegment, KnownAnswers) {
    const Eigen::Vector3d lo(-1, -1, -1), hi(1, 1, 1);
    auto c = clip_segment_to_box({-3, 0, 0}, {3, 0, 0}, lo, hi);
    ASSERT_TRUE(c);
    EXPECT_NEAR(c->first, 2.0 / 6, 1e-12);
    EXPECT_NEAR(c->second, 4.0 / 6, 1e-12);
    c = clip_segment_to_box({0, 0, 0}, {4, 0, 0}, lo, hi);  // starts inside
    ASSERT_TRUE(c);
    EXPECT_NEAR(c->first, 0.0, 1e-12);
    EXPECT_NEAR(c->second, 0.25, 1e-12);
    c = clip_segment_to_box({-3, 0, 0}, {0.5, 0, 0}, lo, hi);  // ends inside
    ASSERT_TRUE(c);
    EXPECT_NEAR(c->second, 1.0, 1e-12);
    EXPECT_FALSE(clip_segment_to_box({-3, 2, 0}, {3, 2, 0}, lo, hi));  // parallel, outside
    EXPECT_FALSE(clip_segment_to_box({-3, 0, 0}, {-2, 0, 0}, lo, hi));  // stops short
    EXPECT_FALSE(clip_segment_to_box({-3, -3, 0}, {3, -1.5, 0}, lo, hi));  // passes beside
}

TEST(ObjectGrid, StartsUnknownWithTheRightShape) {
    const ObjectGrid g = small_grid();
    EXPECT_EQ(g.dims(), Eigen::Vector3i(10, 10, 10));
    const CellCounts c = g.counts();
    EXPECT_EQ(c.unknown, 1000);
    EXPECT_EQ(c.free + c.occupied + c.frontier, 0);
    EXPECT_DOUBLE_EQ(g.probability({3, 3, 3}), 0.5);
    // cell_of / center_W round trip, also for a rotated box
    Pose T = pose_from_xyz_rpy({0.2, -0.3, 0.8}, {0.1, -0.2, 0.7});
    ObjectGridParams p;
    p.resolution = 0.02;
    const ObjectGrid r(T, Eigen::Vector3d(0.3, 0.2, 0.1), p);
    for (const Eigen::Vector3i& c3 : {Eigen::Vector3i(0, 0, 0), Eigen::Vector3i(14, 9, 4), Eigen::Vector3i(7, 3, 2)}) {
        EXPECT_EQ(r.cell_of(r.center_W(c3)), c3);
    }
}

TEST(ObjectGrid, ARayFreesWhatItCrossesAndMarksItsReturn) {
    ObjectGrid g = small_grid();
    // Along +x at the height and y of cell centres (y = 0.005, z = 0.505), from outside, a
    // return in cell x = 6.
    const Points origin = row(0.5, 0.005, 0.505);
    const Points end = row(1.015, 0.005, 0.505);
    const InsertStats st = g.insert_rays(origin, end, {1});
    EXPECT_EQ(st.rays_in_box, 1);
    EXPECT_EQ(st.hits_in_box, 1);
    EXPECT_EQ(st.cells_updated, 7);  // x = 0..5 free, 6 occupied
    for (int x = 0; x <= 5; ++x) {
        EXPECT_EQ(g.state({x, 5, 5}), CellState::kFree) << x;
        EXPECT_NEAR(g.probability({x, 5, 5}), 0.35, 1e-6);
    }
    EXPECT_EQ(g.state({6, 5, 5}), CellState::kOccupied);
    EXPECT_NEAR(g.probability({6, 5, 5}), 0.75, 1e-6);
    EXPECT_EQ(g.state({7, 5, 5}), CellState::kUnknown);  // behind the return: not seen
    // Frontiers: unknown cells sharing a face with the free ones (x 0..5): 4 sides x 6 cells.
    EXPECT_EQ(g.counts().frontier, 24);
    EXPECT_EQ(g.state({2, 6, 5}), CellState::kFrontier);
    EXPECT_EQ(g.state({2, 6, 6}), CellState::kUnknown);  // shares only an edge
    EXPECT_EQ(g.counts().free, 6);
    EXPECT_EQ(g.counts().occupied, 1);
    EXPECT_EQ(g.counts().unknown, 1000 - 6 - 1 - 24);
}

TEST(ObjectGrid, BeamsThroughTheBoxFreeItEvenWhenTheyEndOutside) {
    ObjectGrid g = small_grid();
    // A return 1 m behind the box (2.8.1: the beam still clears the box), and a ray without
    // a return.
    Points origins(2, 3), ends(2, 3);
    origins << 0.5, 0.005, 0.505, 0.5, 0.015, 0.505;
    ends << 2.0, 0.005, 0.505, 2.0, 0.015, 0.505;
    const InsertStats st = g.insert_rays(origins, ends, {1, 0});
    EXPECT_EQ(st.rays_in_box, 2);
    EXPECT_EQ(st.hits_in_box, 0);
    for (int x = 0; x < 10; ++x) {
        EXPECT_EQ(g.state({x, 5, 5}), CellState::kFree);
        EXPECT_EQ(g.state({x, 6, 5}), CellState::kFree);
    }
    EXPECT_EQ(g.counts().occupied, 0);
    // A return inside the box but beyond the sensor's range only frees space.
    ObjectGridParams p;
    p.max_range = 0.485;  // the box starts 0.45 m from the origin: 3.5 cells of it are in range
    ObjectGrid near = small_grid(p);
    near.insert_rays(row(0.5, 0.005, 0.505), row(1.015, 0.005, 0.505), {1});
    EXPECT_EQ(near.counts().occupied, 0);
    EXPECT_EQ(near.state({2, 5, 5}), CellState::kFree);
    EXPECT_EQ(near.state({5, 5, 5}), CellState::kUnknown);
}

TEST(ObjectGrid, LogOddsAccumulateAndClampAsOctoMap) {
    ObjectGrid g = small_grid();
    const Points origin = row(0.5, 0.005, 0.505), end = row(1.015, 0.005, 0.505);
    g.insert_rays(origin, end, {1});
    g.insert_rays(origin, end, {1});
    EXPECT_NEAR(g.probability({6, 5, 5}), logistic(2 * logit(0.75)), 1e-6);
    for (int i = 0; i < 20; ++i) g.insert_rays(origin, end, {1});
    EXPECT_NEAR(g.probability({6, 5, 5}), 0.98, 1e-6);  // clamped
    EXPECT_NEAR(g.probability({2, 5, 5}), 0.12, 1e-6);
    // A hit and a crossing in one scan count as a hit (one update per cell per scan).
    ObjectGrid h = small_grid();
    Points ends(2, 3);
    ends << 1.015, 0.005, 0.505, 2.0, 0.005, 0.505;
    h.insert_rays(origin, ends, {1, 1});
    EXPECT_NEAR(h.probability({6, 5, 5}), 0.75, 1e-6);
}

TEST(ObjectGrid, FirstNonFreeWalksFreeCellsToWhatTheNbvCounts) {
    ObjectGrid g = small_grid();
    g.insert_rays(row(0.5, 0.005, 0.505), row(1.015, 0.005, 0.505), {1});
    Eigen::Vector3i cell;
    auto s = g.first_non_free({0.5, 0.005, 0.505}, {1, 0, 0}, 2.0, &cell);
    ASSERT_TRUE(s);
    EXPECT_EQ(*s, CellState::kOccupied);
    EXPECT_EQ(cell, Eigen::Vector3i(6, 5, 5));
    // From above into the free row: the first cell is unknown (not adjacent to free) ...
    s = g.first_non_free({0.975, 0.005, 0.7}, {0, 0, -1}, 2.0, &cell);
    ASSERT_TRUE(s);
    EXPECT_EQ(*s, CellState::kUnknown);
    EXPECT_EQ(cell, Eigen::Vector3i(2, 5, 9));
    // ... and a ray along the frontier row next to the free cells meets a frontier first.
    s = g.first_non_free({0.5, 0.015, 0.505}, {1, 0, 0}, 2.0, &cell);
    ASSERT_TRUE(s);
    EXPECT_EQ(*s, CellState::kFrontier);
    EXPECT_FALSE(g.first_non_free({0.5, 0.5, 0.5}, {1, 0, 0}, 2.0));  // misses the box
}

TEST(ObjectGrid, SameResultOnOneAndTwoThreads) {
    ObjectGrid a = small_grid(), b = small_grid();
    Points ends(200, 3);
    for (int i = 0; i < 200; ++i) {
        const double t = 0.01 * i;
        ends.row(i) << 1.0 + 0.04 * std::cos(t * 7), 0.04 * std::sin(t * 5), 0.5 + 0.04 * std::sin(t * 3);
    }
    std::vector<std::uint8_t> ret(200, 1);
    a.insert_rays(row(0.3, 0.1, 0.9), ends, ret, 1);
    b.insert_rays(row(0.3, 0.1, 0.9), ends, ret, 2);
    EXPECT_EQ(a.states(), b.states());
    EXPECT_GT(a.counts().occupied, 50);
}

TEST(ObjectGrid, BadInputIsTyped) {
    ObjectGrid g = small_grid();
    Points two(2, 3);
    two.setZero();
    EXPECT_THROW(g.insert_rays(two, row(1, 0, 0.5), {1}), InvalidInput);     // origins vs rays
    EXPECT_THROW(g.insert_rays(row(0, 0, 0), row(1, 0, 0.5), {}), InvalidInput);  // flags
    EXPECT_THROW(g.insert_rays(row(0, 0, 0), row(std::nan(""), 0, 0.5), {1}), InvalidInput);
    ObjectGridParams p;
    p.prob_hit = 0.4;
    EXPECT_THROW(small_grid(p), InvalidInput);
    p = {};
    p.free_below = 0.7;
    EXPECT_THROW(small_grid(p), InvalidInput);
    Pose bad = Pose::Identity();
    bad.linear() *= 2.0;
    EXPECT_THROW(ObjectGrid(bad, Eigen::Vector3d(0.1, 0.1, 0.1)), InvalidInput);
    EXPECT_THROW(ObjectGrid(Pose::Identity(), Eigen::Vector3d(0.1, -0.1, 0.1)), InvalidInput);
    p = {};
    p.resolution = 1e-5;
    EXPECT_THROW(ObjectGrid(Pose::Identity(), Eigen::Vector3d(1, 1, 1), p), ResourceLimit);
}
