#include "taskgrasp/sim/scene_builder.hpp"

#include <cmath>
#include <limits>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/sim/primitives.hpp"

namespace taskgrasp::sim {
namespace {

void require_positive(double v, const std::string& what) {
    if (!(v > 0.0) || !std::isfinite(v)) {
        throw InvalidInput(what + " must be finite and > 0 (m); got " + std::to_string(v));
    }
}

Pose planar_pose(const Eigen::Vector2d& xy, double z, double yaw) {
    return pose_from_xyz_rpy(Eigen::Vector3d(xy.x(), xy.y(), z), Eigen::Vector3d(0, 0, yaw));
}

TriangleMesh box_at(const Eigen::Vector3d& size, const Eigen::Vector3d& center) {
    Pose T = Pose::Identity();
    T.translation() = center;
    return make_centered_box(size).transformed(T);
}

}  // namespace

void add_room(Scene& scene, const RoomSpec& s) {
    require_positive(s.size.x(), "room size x");
    require_positive(s.size.y(), "room size y");
    require_positive(s.wall_height, "room wall height");
    require_positive(s.wall_thickness, "room wall thickness");
    require_positive(s.floor_thickness, "room floor thickness");
    const double t = s.wall_thickness;
    const Eigen::Vector3d floor_size(s.size.x() + 2 * t, s.size.y() + 2 * t, s.floor_thickness);
    scene.add_element("floor", ElementKind::kFloor, planar_pose(s.center_xy, 0.0, 0.0),
                      {box_at(floor_size, Eigen::Vector3d(0, 0, -0.5 * s.floor_thickness))},
                      "room");
    const double hx = 0.5 * (s.size.x() + t), hy = 0.5 * (s.size.y() + t), hz = 0.5 * s.wall_height;
    const Eigen::Vector3d along_x(s.size.x() + 2 * t, t, s.wall_height);
    const Eigen::Vector3d along_y(t, s.size.y(), s.wall_height);
    const Pose T_W_R = planar_pose(s.center_xy, 0.0, 0.0);
    scene.add_element("wall_0", ElementKind::kWall, T_W_R,
                      {box_at(along_y, Eigen::Vector3d(hx, 0, hz))}, "room");
    scene.add_element("wall_1", ElementKind::kWall, T_W_R,
                      {box_at(along_x, Eigen::Vector3d(0, hy, hz))}, "room");
    scene.add_element("wall_2", ElementKind::kWall, T_W_R,
                      {box_at(along_y, Eigen::Vector3d(-hx, 0, hz))}, "room");
    scene.add_element("wall_3", ElementKind::kWall, T_W_R,
                      {box_at(along_x, Eigen::Vector3d(0, -hy, hz))}, "room");
}

int add_table(Scene& scene, const TableSpec& s, const std::string& name) {
    require_positive(s.top_size.x(), "table top size x");
    require_positive(s.top_size.y(), "table top size y");
    require_positive(s.height, "table height");
    require_positive(s.top_thickness, "table top thickness");
    require_positive(s.leg_width, "table leg width");
    if (s.top_thickness >= s.height) throw InvalidInput("table top thicker than the table height");
    if (2 * s.leg_width >= std::min(s.top_size.x(), s.top_size.y())) {
        throw InvalidInput("table legs wider than half the table top");
    }
    // Frame O of the table: on the floor under the centre of the top, so the top face is at
    // z = height in O and in W.
    std::vector<TriangleMesh> parts;
    parts.push_back(box_at(Eigen::Vector3d(s.top_size.x(), s.top_size.y(), s.top_thickness),
                           Eigen::Vector3d(0, 0, s.height - 0.5 * s.top_thickness)));
    const double leg_h = s.height - s.top_thickness;
    const double lx = 0.5 * s.top_size.x() - 0.5 * s.leg_width - 0.02;
    const double ly = 0.5 * s.top_size.y() - 0.5 * s.leg_width - 0.02;
    for (int sx : {-1, 1}) {
        for (int sy : {-1, 1}) {
            parts.push_back(box_at(Eigen::Vector3d(s.leg_width, s.leg_width, leg_h),
                                   Eigen::Vector3d(sx * lx, sy * ly, 0.5 * leg_h)));
        }
    }
    const int id = scene.add_element(name, ElementKind::kTable, planar_pose(s.center_xy, 0, s.yaw),
                                     std::move(parts), "table");
    scene.set_table_plane(Eigen::Vector4d(0, 0, 1, -s.height));
    return id;
}

int add_box_obstacle(Scene& scene, const std::string& name, const Eigen::Vector3d& size,
                     const Eigen::Vector2d& xy, double yaw) {
    for (int i = 0; i < 3; ++i) require_positive(size[i], "obstacle '" + name + "' size");
    return scene.add_element(name, ElementKind::kObstacle, planar_pose(xy, 0.0, yaw),
                             {make_box(size)}, "box");
}

Pose resting_pose(const std::vector<TriangleMesh>& parts, const Eigen::Matrix3d& R_W_O,
                  const Eigen::Vector2d& xy, double support_z) {
    Pose T = Pose::Identity();
    T.linear() = R_W_O;
    pose_from_matrix(T.matrix(), "object orientation");
    double min_z = std::numeric_limits<double>::infinity();
    for (const auto& part : parts) {
        min_z = std::min(min_z, (part.vertices * R_W_O.transpose()).col(2).minCoeff());
    }
    if (!std::isfinite(min_z)) throw InvalidInput("resting_pose: the object has no vertices");
    T.translation() = Eigen::Vector3d(xy.x(), xy.y(), support_z - min_z);
    return T;
}

int add_object_on_table(Scene& scene, const std::string& name, const ObjectModel& model,
                        const Eigen::Vector2d& xy, const Eigen::Matrix3d& R_W_O) {
    const double table_z = -scene.table_plane().w();
    return scene.add_element(name, ElementKind::kObject,
                             resting_pose(model.parts, R_W_O, xy, table_z), model.parts,
                             model.name);
}

void set_default_object_region(Scene& scene, const Eigen::Vector3d& size, double below) {
    const std::vector<int> ids = scene.object_ids();
    if (ids.empty()) throw Error("scene '" + scene.name() + "' has no objects for a region");
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (int id : ids) {
        for (const auto& part : scene.element(id).parts_W()) {
            const auto [a, b] = part.bounds();
            lo = lo.cwiseMin(a);
            hi = hi.cwiseMax(b);
        }
    }
    // Bottom on the table top, or on the objects' lowest point when there is no table.
    const double table_z = scene.has_table() ? -scene.table_plane().w() : lo.z();
    OrientedBox region;
    region.size = size;
    region.T_W_B.translation() =
        Eigen::Vector3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), table_z - below + 0.5 * size.z());
    scene.set_object_region(region);
}

}  // namespace taskgrasp::sim
