// Navigation: costmap from W (obstacles 0 - 2 m, unknown lethal, inflation) and the
// differential-drive planner with its motion time.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/planning/navigation.hpp"

using namespace taskgrasp;
using namespace taskgrasp::planning;
using taskgrasp::mapping::WorldOctree;

namespace {

Pose at(double x, double y, double z) { return Pose(Eigen::Translation3d(x, y, z)); }

// Room -1 .. 4 x -2 .. 2 m (0.1 m leaves). world(): observed free above the floor except one
// layer at 2.2 - 2.3 m (above max_obstacle_height). world_with_pillar(): free except a pillar
// x 1.4 .. 1.8, y -1.0 .. 0.6 left unobserved (W's initial occupancy: an obstacle).
WorldOctree world() {
    WorldOctree w(Eigen::Vector3d(-1.0, -2.0, -0.1), Eigen::Vector3d(4.0, 2.0, 2.5));
    w.free_box(at(1.5, 0.0, 1.1), Eigen::Vector3d(4.96, 3.96, 2.16));  // z 0.02 .. 2.18
    w.free_box(at(1.5, 0.0, 2.4), Eigen::Vector3d(4.96, 3.96, 0.16));  // z 2.32 .. 2.48
    return w;  // the leaves 2.2 - 2.3 m stay unobserved: a board above max_obstacle_height
}

WorldOctree world_with_pillar() {
    WorldOctree w(Eigen::Vector3d(-1.0, -2.0, -0.1), Eigen::Vector3d(4.0, 2.0, 2.5));
    // Free everything above the floor except the pillar's columns (x 1.4 .. 1.8, y -1.0 .. 0.6).
    w.free_box(at(0.2, 0.0, 1.2), Eigen::Vector3d(2.36, 3.96, 2.36));    // x -1.0 .. 1.4
    w.free_box(at(2.9, 0.0, 1.2), Eigen::Vector3d(2.16, 3.96, 2.36));    // x 1.8 .. 4.0
    w.free_box(at(1.6, -1.5, 1.2), Eigen::Vector3d(0.36, 0.96, 2.36));   // y -2.0 .. -1.0
    w.free_box(at(1.6, 1.3, 1.2), Eigen::Vector3d(0.36, 1.36, 2.36));    // y 0.6 .. 2.0
    return w;
}

}  // namespace

TEST(Costmap, ObstaclesUnknownAndInflation) {
    const WorldOctree w = world_with_pillar();
    const Costmap cm = Costmap::from_world(w);
    EXPECT_EQ(cm.at(Eigen::Vector2d(1.6, -0.2)), CostCell::kObstacle);   // in the pillar
    EXPECT_EQ(cm.at(Eigen::Vector2d(1.2, -0.2)), CostCell::kInflated);   // 0.2 m from it
    EXPECT_EQ(cm.at(Eigen::Vector2d(1.0, -0.2)), CostCell::kFree);       // 0.4 m from it
    EXPECT_EQ(cm.at(Eigen::Vector2d(1.6, 0.95)), CostCell::kInflated);   // 0.35 m beyond its end
    EXPECT_EQ(cm.at(Eigen::Vector2d(0.0, 0.0)), CostCell::kFree);
    EXPECT_EQ(cm.at(Eigen::Vector2d(-0.8, 0.0)), CostCell::kInflated);   // near the room's edge
    EXPECT_EQ(cm.at(Eigen::Vector2d(9.0, 0.0)), CostCell::kObstacle);    // outside the room
    EXPECT_GT(cm.count(CostCell::kFree), 0);
    // Obstacles above max_obstacle_height do not block the base.
    const Costmap high = Costmap::from_world(world());
    EXPECT_EQ(high.at(Eigen::Vector2d(1.6, -0.2)), CostCell::kFree);
    CostmapParams low;
    low.max_height = 2.4;
    EXPECT_EQ(Costmap::from_world(world(), low).at(Eigen::Vector2d(1.6, -0.2)), CostCell::kObstacle);
    // The footprint test uses obstacle cells only.
    const std::vector<Eigen::Vector2d> fp{{-0.545, -0.35}, {0.37, -0.35}, {0.37, 0.35}, {-0.545, 0.35}};
    EXPECT_TRUE(cm.footprint_free(fp, 0.9, -0.2, 0.0));
    EXPECT_FALSE(cm.footprint_free(fp, 1.1, -0.2, 0.0));
    EXPECT_THROW(Costmap::from_world(w, CostmapParams{0.0, 0.0, 2.0, 0.385}), InvalidInput);
}

TEST(Navigator, PlansAroundThePillarAndTimesTheMotion) {
    const Costmap cm = Costmap::from_world(world_with_pillar());
    const Eigen::Vector3d start(0.5, -0.2, 0.0), goal(2.8, -0.2, M_PI / 2);
    const NavParams p;
    const NavPath path = plan_base(cm, start, goal, p);
    ASSERT_TRUE(path.success()) << path.message;
    ASSERT_GE(path.waypoints.size(), 3u);  // at least one corner around the pillar
    EXPECT_EQ(path.waypoints.front(), start);
    EXPECT_EQ(path.waypoints.back(), goal);
    // Every point of the polyline is a free cell for the base centre.
    double length = 0.0;
    for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
        const Eigen::Vector2d a = path.waypoints[i - 1].head<2>(), b = path.waypoints[i].head<2>();
        length += (b - a).norm();
        for (int k = 0; k <= 200; ++k) EXPECT_TRUE(cm.centre_free(a + (b - a) * (k / 200.0)));
    }
    EXPECT_NEAR(path.length, length, 1e-9);
    EXPECT_GT(path.length, (goal - start).head<2>().norm() + 0.5);  // the detour around the pillar
    EXPECT_NEAR(path.duration, path.length / p.max_speed + path.rotation / p.max_turn_rate, 1e-9);
    EXPECT_GT(path.rotation, M_PI / 2 - 1e-9);  // at least the final turn
    // The grasp speed limits of 3.7.1 make the same path slower.
    NavParams slow;
    slow.max_speed = 0.15;
    slow.max_turn_rate = 14.3 * M_PI / 180.0;
    EXPECT_GT(plan_base(cm, start, goal, slow).duration, 4.0 * path.duration);
}

TEST(Navigator, BlockedAndUnreachableGoalsFailCleanly) {
    const Costmap cm = Costmap::from_world(world_with_pillar());
    EXPECT_EQ(plan_base(cm, {0.5, -0.2, 0}, {1.6, -0.2, 0}).status, NavStatus::kGoalBlocked);
    EXPECT_EQ(plan_base(cm, {1.6, -0.2, 0}, {0.5, -0.2, 0}).status, NavStatus::kStartBlocked);
    // A goal in a free pocket enclosed by never-observed space.
    WorldOctree w(Eigen::Vector3d(-1.0, -2.0, -0.1), Eigen::Vector3d(4.0, 2.0, 2.5));
    w.free_box(at(0.0, 0.0, 1.0), Eigen::Vector3d(1.96, 1.96, 1.96));
    w.free_box(at(3.0, 0.0, 1.0), Eigen::Vector3d(1.16, 1.96, 1.96));
    const Costmap pocket = Costmap::from_world(w);
    const NavPath none = plan_base(pocket, {0.0, 0.0, 0.0}, {3.0, 0.0, 0.0});
    EXPECT_EQ(none.status, NavStatus::kNoPath);
    EXPECT_TRUE(none.waypoints.empty());
    EXPECT_THROW(plan_base(cm, {NAN, 0, 0}, {1, 0, 0}), InvalidInput);
    NavParams bad;
    bad.max_speed = 0;
    EXPECT_THROW(plan_base(cm, {0.5, -0.2, 0}, {2.8, -0.2, 0}, bad), InvalidInput);
}

namespace {

// world_with_pillar() with the pillar's leaves hit (seen), from a sensor at (0.5, -0.2, 1.0).
WorldOctree world_with_seen_pillar() {
    WorldOctree w = world_with_pillar();
    std::vector<Eigen::Vector3d> ends;
    for (double x = 1.45; x < 1.8; x += 0.1) {
        for (double y = -0.95; y < 0.6; y += 0.1) {
            for (double z = 0.15; z < 2.0; z += 0.1) ends.emplace_back(x, y, z);
        }
    }
    Points E(static_cast<Eigen::Index>(ends.size()), 3), O(1, 3);
    for (std::size_t i = 0; i < ends.size(); ++i) E.row(static_cast<Eigen::Index>(i)) = ends[i].transpose();
    O.row(0) = Eigen::RowVector3d(0.5, -0.2, 1.0);
    w.insert_scan(O, E);
    return w;
}

const std::vector<Eigen::Vector2d> kFootprint{{-0.385, -0.350}, {-0.545, -0.280}, {-0.545, 0.280}, {-0.385, 0.350},
                                             {0.205, 0.350},   {0.370, 0.280},   {0.370, -0.280}, {0.205, -0.350}};

// Poses along the path (turning in place at each waypoint to the next segment's heading,
// driving it straight, turning to the goal's yaw at the end) whose footprint meets a seen
// obstacle.
int body_contacts(const Costmap& cm, const NavPath& path) {
    int bad = 0;
    double heading = path.waypoints.front().z();
    const auto turn = [&](const Eigen::Vector2d& q, double to) {
        const double d = std::atan2(std::sin(to - heading), std::cos(to - heading));
        for (int k = 0; k <= 60; ++k) bad += cm.footprint_clear(kFootprint, q.x(), q.y(), heading + d * k / 60.0) ? 0 : 1;
        heading = to;
    };
    for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
        const Eigen::Vector2d a = path.waypoints[i - 1].head<2>(), b = path.waypoints[i].head<2>();
        if ((b - a).norm() < 1e-9) continue;
        turn(a, std::atan2(b.y() - a.y(), b.x() - a.x()));
        for (int k = 0; k <= 100; ++k) {
            const Eigen::Vector2d q = a + (b - a) * (k / 100.0);
            bad += cm.footprint_clear(kFootprint, q.x(), q.y(), heading) ? 0 : 1;
        }
    }
    turn(path.waypoints.back().head<2>(), path.waypoints.back().z());
    return bad;
}

// Smallest distance (m) from the path's centre line to a seen obstacle cell.
double min_clearance(const Costmap& cm, const NavPath& path) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
        const Eigen::Vector2d a = path.waypoints[i - 1].head<2>(), b = path.waypoints[i].head<2>();
        for (int k = 0; k <= 100; ++k) {
            const Eigen::Vector2d q = a + (b - a) * (k / 100.0);
            for (int iy = 0; iy < cm.height(); ++iy) {
                for (int ix = 0; ix < cm.width(); ++ix) {
                    if (cm.seen(ix, iy)) best = std::min(best, (cm.center_of(ix, iy) - q).norm());
                }
            }
        }
    }
    return best;
}

}  // namespace

TEST(Costmap, SeenObstaclesAreTheHitOnes) {
    const Costmap unseen = Costmap::from_world(world_with_pillar());
    const Costmap seen = Costmap::from_world(world_with_seen_pillar());
    // Both are obstacles for the centre and the footprint test ...
    EXPECT_EQ(unseen.at(Eigen::Vector2d(1.6, -0.2)), CostCell::kObstacle);
    EXPECT_EQ(seen.at(Eigen::Vector2d(1.6, -0.2)), CostCell::kObstacle);
    EXPECT_FALSE(unseen.footprint_free(kFootprint, 1.1, -0.2, 0.0));
    // ... but only the hit pillar counts for the body's clearance: unseen space is not asked of it.
    EXPECT_TRUE(unseen.footprint_clear(kFootprint, 1.1, -0.2, 0.0));
    EXPECT_FALSE(seen.footprint_clear(kFootprint, 1.1, -0.2, 0.0));
    EXPECT_TRUE(seen.footprint_clear(kFootprint, 0.9, -0.2, 0.0));
    const Eigen::Vector2i c = seen.cell_of(Eigen::Vector2d(1.6, -0.2));
    EXPECT_TRUE(seen.seen(c.x(), c.y()));
    EXPECT_FALSE(unseen.seen(c.x(), c.y()));
    EXPECT_FALSE(seen.seen(-5, -5));
}

TEST(Navigator, FootprintPlanningKeepsTheBodyOffSeenObstaclesAndDrivesStraightIn) {
    const Costmap cm = Costmap::from_world(world_with_seen_pillar());
    // Round the seen pillar to a goal 0.55 m past its far side, facing it.
    const Eigen::Vector3d start(0.5, -0.2, 0.0), goal(2.35, -0.2, M_PI);
    NavParams centre;
    NavParams body;
    body.footprint = kFootprint;
    const NavPath a = plan_base(cm, start, goal, centre);
    const NavPath b = plan_base(cm, start, goal, body);
    ASSERT_TRUE(a.success()) << a.message;
    ASSERT_TRUE(b.success()) << b.message;
    EXPECT_EQ(body_contacts(cm, b), 0);
    // The clearance cost keeps the body's path further from the pillar than the centre's, which
    // runs along the inflation's edge (0.385 m).
    const double ca = min_clearance(cm, a), cb = min_clearance(cm, b);
    EXPECT_LT(ca, 0.45);
    EXPECT_GT(cb, ca + 0.05);
    // The body's path ends straight along the goal's heading: its last segment starts
    // `approach` m behind the goal, so no turn is left at the goal.
    const Eigen::Vector3d& pre = b.waypoints[b.waypoints.size() - 2];
    EXPECT_NEAR((goal.head<2>() - pre.head<2>()).norm(), body.approach, 1e-9);
    EXPECT_NEAR(std::cos(pre.z() - goal.z()), 1.0, 1e-9);
    for (std::size_t i = 1; i < b.waypoints.size(); ++i) {
        const Eigen::Vector2d p = b.waypoints[i - 1].head<2>(), q = b.waypoints[i].head<2>();
        for (int k = 0; k <= 200; ++k) EXPECT_TRUE(cm.centre_free(p + (q - p) * (k / 200.0)));
    }
    // Bad footprint parameters are refused.
    NavParams bad = body;
    bad.footprint.resize(2);
    EXPECT_THROW(plan_base(cm, start, goal, bad), InvalidInput);
    bad = body;
    bad.approach = -0.1;
    EXPECT_THROW(plan_base(cm, start, goal, bad), InvalidInput);
    bad = body;
    bad.clearance_cost = NAN;
    EXPECT_THROW(plan_base(cm, start, goal, bad), InvalidInput);
}

TEST(Navigator, AStartInsideTheInflationLeavesStraightToTheNearestFreeCell) {
    // The pillar (x 1.4 .. 1.8) inflates 0.385 m: x 1.2 is 0.2 m inside the band, x 1.0 free.
    const Costmap cm = Costmap::from_world(world_with_pillar());
    const Eigen::Vector3d start(1.1, -0.2, 0.0), goal(0.0, 1.0, 0.0);
    ASSERT_EQ(cm.at(start.head<2>()), CostCell::kInflated);
    EXPECT_EQ(plan_base(cm, start, goal).status, NavStatus::kStartBlocked);  // off by default
    NavParams p;
    p.start_escape = 0.15;
    const NavPath path = plan_base(cm, start, goal, p);
    ASSERT_TRUE(path.success()) << path.message;
    ASSERT_TRUE(path.escaped);
    ASSERT_GE(path.waypoints.size(), 3u);
    EXPECT_EQ(path.waypoints.front(), start);
    // The escape is the nearest free cell centre: 2 - 3 cells back from the band, not farther.
    const Eigen::Vector2d e = path.waypoints[1].head<2>();
    EXPECT_TRUE(e.isApprox(path.escape));
    EXPECT_TRUE(cm.centre_free(e));
    const double d = (e - start.head<2>()).norm();
    EXPECT_LE(d, 0.15);
    for (double x = -0.3; x <= 0.3; x += 0.025) {
        for (double y = -0.3; y <= 0.3; y += 0.025) {
            const Eigen::Vector2d q = start.head<2>() + Eigen::Vector2d(x, y);
            if ((q - start.head<2>()).norm() < d - 0.026) {
                EXPECT_FALSE(cm.centre_free(q)) << q.transpose();
            }
        }
    }
    // From there on every point is free for the centre.
    for (std::size_t i = 2; i < path.waypoints.size(); ++i) {
        const Eigen::Vector2d a = path.waypoints[i - 1].head<2>(), b = path.waypoints[i].head<2>();
        for (int k = 0; k <= 100; ++k) EXPECT_TRUE(cm.centre_free(a + (b - a) * (k / 100.0)));
    }
    // Deeper than the escape distance, or on an obstacle cell, the start stays blocked.
    EXPECT_EQ(plan_base(cm, {1.3, -0.2, 0.0}, goal, p).status, NavStatus::kStartBlocked);
    EXPECT_EQ(plan_base(cm, {1.6, -0.2, 0.0}, goal, p).status, NavStatus::kStartBlocked);
    // A start already free is planned exactly as without the escape.
    const NavPath free_start = plan_base(cm, {0.5, -0.2, 0.0}, goal, p);
    EXPECT_FALSE(free_start.escaped);
    EXPECT_EQ(free_start.waypoints, plan_base(cm, {0.5, -0.2, 0.0}, goal).waypoints);
    NavParams bad;
    bad.start_escape = -0.1;
    EXPECT_THROW(plan_base(cm, start, goal, bad), InvalidInput);
    bad.start_escape = std::numeric_limits<double>::infinity();
    EXPECT_THROW(plan_base(cm, start, goal, bad), InvalidInput);
}
