// Collision geometry of the robot's links as FCL shapes (thesis 2.10: collision models a little
// larger than the robot), self-collision, and collision of chosen links against a world
// collision object (the world octree W from mapping/world_octree_fcl.hpp). FCL stays behind a
// pimpl; fcl::CollisionObject is only forward-declared. Poses T_root_link come from
// RobotModel::link_poses; T_W_root places the robot in W; m.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "taskgrasp/robot/robot_model.hpp"

namespace fcl {
template <typename S>
class CollisionObject;
template <typename S>
class CollisionGeometry;
}  // namespace fcl

namespace taskgrasp::robot {

class RobotCollision {
   public:
    /// FCL shapes for every collision element of `model`, each grown by `padding` (m, >= 0) on
    /// every side. Self-collision pairs: every two links with shapes except links of one rigid
    /// body (joined by fixed joints), a link and its nearest ancestor with shapes (adjacent
    /// links, seen through links without geometry), and the pairs named in `disabled_pairs`.
    /// Throws InvalidInput for a negative padding, UnknownName for an unknown link name.
    explicit RobotCollision(const RobotModel& model, double padding = 0.0,
                            const std::vector<std::pair<std::string, std::string>>& disabled_pairs = {});
    ~RobotCollision();
    RobotCollision(RobotCollision&&) noexcept;
    RobotCollision& operator=(RobotCollision&&) noexcept;

    const RobotModel& model() const;
    double padding() const;
    /// Links with at least one shape.
    const std::vector<int>& links_with_geometry() const;
    /// The self-collision pairs that are checked (link indices, a < b).
    const std::vector<std::pair<int, int>>& self_pairs() const;
    /// FCL geometry of each shape of `link` and its pose in the link (T_link_shape).
    std::vector<std::pair<std::shared_ptr<fcl::CollisionGeometry<double>>, Pose>> link_geometry(int link) const;

    /// The first colliding self pair at `link_poses` (T_root_link of every link), or (-1, -1).
    std::pair<int, int> first_self_collision(const std::vector<Pose>& link_poses) const;
    bool in_self_collision(const std::vector<Pose>& link_poses) const {
        return first_self_collision(link_poses).first >= 0;
    }
    /// The first of `links` whose shapes collide with `world` (placed in W by its own
    /// transform), with the robot's root at T_W_root; -1 when none does.
    int first_world_collision(const fcl::CollisionObject<double>& world, const Pose& T_W_root,
                              const std::vector<Pose>& link_poses, const std::vector<int>& links) const;
    /// Axis-aligned bounds (W, m) of the shapes of `links` at the given poses; false when none
    /// of them has a shape.
    bool bounds(const Pose& T_W_root, const std::vector<Pose>& link_poses, const std::vector<int>& links,
                Eigen::Vector3d* lo, Eigen::Vector3d* hi) const;
    /// Smallest extent (m) of any shape (a box's shortest edge, a cylinder's or sphere's
    /// diameter or a cylinder's length): the scale below which the fine path check samples.
    double smallest_extent() const;

   private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace taskgrasp::robot
