// Navigation: costmap from W (obstacles 0 - 2 m, unknown lethal, inflation) and the
// differential-drive planner with its motion time.
#include <gtest/gtest.h>

#include <cmath>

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
