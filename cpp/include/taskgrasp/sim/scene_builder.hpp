// Building blocks of preset and YAML scenes: a room (floor and walls), a table, box obstacles,
// and objects resting on the table.
#pragma once

#include "taskgrasp/sim/object_library.hpp"
#include "taskgrasp/sim/scene.hpp"

namespace taskgrasp::sim {

/// A rectangular room: floor top at z = 0, four walls; all lengths in m, yaw in rad.
struct RoomSpec {
    Eigen::Vector2d center_xy = Eigen::Vector2d(1.0, 0.0);
    Eigen::Vector2d size = Eigen::Vector2d(6.0, 6.0);  ///< inner extent along x, y
    double wall_height = 2.5;
    double wall_thickness = 0.1;
    double floor_thickness = 0.05;
};

/// A four-legged table: top of size `top_size` (x, y) whose upper face is at `height`.
struct TableSpec {
    Eigen::Vector2d center_xy = Eigen::Vector2d(1.3, 0.0);
    double yaw = 0.0;
    Eigen::Vector2d top_size = Eigen::Vector2d(0.8, 1.2);
    double height = 0.72;
    double top_thickness = 0.04;
    double leg_width = 0.05;
};

/// Adds "floor" and "wall_0".."wall_3". Throws InvalidInput for non-positive sizes.
void add_room(Scene& scene, const RoomSpec& spec);

/// Adds the table (one element, top and legs as parts) and sets the scene's table plane.
int add_table(Scene& scene, const TableSpec& spec, const std::string& name = "table");

/// Adds a box obstacle of edge lengths `size` standing on the floor at (x, y) with yaw.
int add_box_obstacle(Scene& scene, const std::string& name, const Eigen::Vector3d& size,
                     const Eigen::Vector2d& xy, double yaw);

/// The pose T_W_O that gives `parts` (frame O) the orientation `R_W_O` and rests them on the
/// plane z = support_z with the origin of O above (x, y): min z of the rotated parts equals
/// support_z. This is how a lying object is put on a table.
Pose resting_pose(const std::vector<TriangleMesh>& parts, const Eigen::Matrix3d& R_W_O,
                  const Eigen::Vector2d& xy, double support_z);

/// Adds `model` resting on the table at (x, y) with orientation R_W_O (default upright).
int add_object_on_table(Scene& scene, const std::string& name, const ObjectModel& model,
                        const Eigen::Vector2d& xy,
                        const Eigen::Matrix3d& R_W_O = Eigen::Matrix3d::Identity());

/// Sets the object region (box O of the thesis) of `size` (m) centred over the bounding box
/// of the scene's objects in x, y, its bottom `below` m under the table plane (or under the
/// objects' lowest point when there is no table). Throws Error when the scene has no objects.
void set_default_object_region(Scene& scene, const Eigen::Vector3d& size, double below = 0.0);

}  // namespace taskgrasp::sim
