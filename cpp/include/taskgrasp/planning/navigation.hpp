// Base navigation (thesis 2.5.4, 3.3, 3.7.1, appendix B): a 2D costmap from W and a planner for
// the differential-drive base. A costmap cell is an obstacle when any leaf of W above it between
// the floor and max_height (appendix B: 2.0 m) is occupied or never observed (unknown cells are
// lethal, appendix B track_unknown_space / unknown_cost_value 255), or when it lies outside W's
// room box; cells within the inflation radius (0.385 m) of an obstacle are lethal for the base's
// centre. The planner runs A* on the 8-connected grid of non-lethal cells, shortens the path by
// line of sight, and times it as turn-in-place plus straight drives at the speed limits of
// 3.7.1. Frame W; (x, y) on the floor, yaw about +z_W; m, rad, s.
//
// With a footprint (NavParams::footprint) the planner also keeps the base's whole body, not
// only its centre, off the obstacles W has *seen* (a leaf that is not free and no longer at the
// initial occupancy: it was hit). Unseen space stays lethal for the centre, but cannot be asked of the body:
// W does not see the low space next to the robot, so every turn in place would be refused. It
// (1) adds a cost to cells nearer a seen obstacle than the footprint's circumscribed radius, so
// that paths keep their distance where they can; (2) accepts a line-of-sight shortcut only if
// the footprint along it, at its heading, stays off seen obstacles; and (3) when it can, ends
// with a straight approach along the goal's heading, so that the base need not turn in place
// at the goal (next to the table, where grasping bases are).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "taskgrasp/core/enum_names.hpp"
#include "taskgrasp/mapping/world_octree.hpp"

namespace taskgrasp::planning {

struct CostmapParams {
    double resolution = 0.025;      ///< m (appendix B global_costmap resolution)
    double min_height = 0.0;        ///< m: leaves whose centre is above this count (the floor top)
    double max_height = 2.0;        ///< m: max_obstacle_height (appendix B)
    double inflation_radius = 0.385;  ///< m (appendix B)
};

enum class CostCell : std::uint8_t { kFree = 0, kInflated = 1, kObstacle = 2 };

inline constexpr EnumNames<CostCell, 3> kCostCellNames{{
    {CostCell::kFree, "free"},
    {CostCell::kInflated, "inflated"},
    {CostCell::kObstacle, "obstacle"},
}};
static_assert(names_complete(kCostCellNames));

class Costmap {
   public:
    /// Builds the costmap over W's room box. Throws InvalidInput for a resolution <= 0,
    /// max_height <= min_height, a negative inflation radius; ResourceLimit beyond 10^8 cells.
    static Costmap from_world(const mapping::WorldOctree& world, const CostmapParams& params = {});

    const CostmapParams& params() const { return params_; }
    int width() const { return width_; }
    int height() const { return height_; }
    const Eigen::Vector2d& origin() const { return origin_; }  ///< W (x, y) of cell (0, 0)'s corner
    /// Cell (ix, iy) containing p (may be outside the grid).
    Eigen::Vector2i cell_of(const Eigen::Vector2d& p_W) const;
    Eigen::Vector2d center_of(int ix, int iy) const;
    bool inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width_ && iy < height_; }
    /// The cell's state; outside the grid: kObstacle.
    CostCell at(int ix, int iy) const;
    CostCell at(const Eigen::Vector2d& p_W) const;
    /// True when the base's centre may stand at p (the cell is kFree).
    bool centre_free(const Eigen::Vector2d& p_W) const { return at(p_W) == CostCell::kFree; }
    /// True when no obstacle cell lies under the footprint polygon (x, y in B) at (x, y, yaw).
    bool footprint_free(const std::vector<Eigen::Vector2d>& polygon, double x, double y, double yaw) const;
    /// True when no cell with a *seen* obstacle (a W leaf hit at least once) lies under the
    /// footprint polygon at (x, y, yaw); unseen cells do not count.
    bool footprint_clear(const std::vector<Eigen::Vector2d>& polygon, double x, double y, double yaw) const;
    /// Whether cell (ix, iy) holds a seen obstacle (outside the grid: false).
    bool seen(int ix, int iy) const {
        return inside(ix, iy) && seen_[static_cast<std::size_t>(iy) * width_ + ix] != 0;
    }
    /// Cells by state.
    std::int64_t count(CostCell c) const;
    /// Row-major (iy, ix) cell states, for pictures.
    const std::vector<std::uint8_t>& cells() const { return cells_; }

   private:
    CostmapParams params_;
    int width_ = 0, height_ = 0;
    Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
    std::vector<std::uint8_t> cells_;
    std::vector<std::uint8_t> seen_;
    template <typename Blocked>
    bool polygon_over(const std::vector<Eigen::Vector2d>& polygon, double x, double y, double yaw,
                      Blocked blocked) const;
};

struct NavParams {
    double max_speed = 0.7;            ///< m/s (3.7.1; 0.15 when grasping)
    double max_turn_rate = 1.0000736;  ///< rad/s (57.3 deg/s; 14.3 deg/s when grasping)
    /// The base's footprint polygon (B frame, m); empty: the centre alone is planned.
    std::vector<Eigen::Vector2d> footprint;
    /// With a footprint: extra A* cost per cell step at a seen obstacle, falling linearly to 0
    /// at the footprint's circumscribed radius (in cell steps).
    double clearance_cost = 4.0;
    /// With a footprint: length (m) of the straight final approach along the goal's heading.
    double approach = 0.5;
    /// A start whose centre lies on an inflated cell (localisation after a stop can leave the
    /// believed pose a few cm inside the inflation band) leaves by a straight move to the nearest
    /// free cell within this distance (m), the body clear of seen obstacles and the centre of
    /// obstacle cells along it; 0: such a start is kStartBlocked.
    double start_escape = 0.0;
};

enum class NavStatus { kSolved, kStartBlocked, kGoalBlocked, kNoPath };

inline constexpr EnumNames<NavStatus, 4> kNavStatusNames{{
    {NavStatus::kSolved, "solved"},
    {NavStatus::kStartBlocked, "start_blocked"},
    {NavStatus::kGoalBlocked, "goal_blocked"},
    {NavStatus::kNoPath, "no_path"},
}};
static_assert(names_complete(kNavStatusNames));

inline const char* to_string(NavStatus s) { return enum_name(kNavStatusNames, s); }

struct NavPath {
    NavStatus status = NavStatus::kNoPath;
    bool success() const { return status == NavStatus::kSolved; }
    std::vector<Eigen::Vector3d> waypoints;  ///< (x, y, yaw): start, corners of the shortened path, goal
    double length = 0.0;     ///< m driven
    double rotation = 0.0;   ///< rad turned in place (sum of |turns|, the final turn to the goal yaw included)
    double duration = 0.0;   ///< s: length / max_speed + rotation / max_turn_rate
    int expanded = 0;        ///< A* cells expanded
    std::string message;
    /// The start was on an inflated cell and the path leaves it by a straight move to `escape`
    /// (W, m; NavParams::start_escape), the waypoint after the start.
    bool escaped = false;
    Eigen::Vector2d escape = Eigen::Vector2d::Zero();
};

/// Plans the base from start (x, y, yaw) to goal (x, y, yaw) on the costmap. Throws
/// InvalidInput for non-finite poses, non-positive speed limits or a negative start_escape.
NavPath plan_base(const Costmap& costmap, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                  const NavParams& params = {});

/// Duration (s) of driving the polyline of waypoints (turn in place to each segment's heading,
/// drive it, turn to the last waypoint's yaw), and its length and rotation.
void time_path(const std::vector<Eigen::Vector3d>& waypoints, const NavParams& params, double* length,
               double* rotation, double* duration);

}  // namespace taskgrasp::planning
