// The world octree W as FCL collision geometry, for the planners (arm planning checks the robot's
// links against W). This header includes FCL; only modules that link FCL include it.
//
// FCL's octree collides with leaves whose log-odds are at or above the tree's occupancy
// threshold (0.5 in W). Space outside the room box has no nodes and does not collide in FCL, so
// a planner must keep the robot inside the room box (or test is_box_free) itself.
#pragma once

#include <fcl/geometry/octree/octree.h>
#include <fcl/narrowphase/collision_object.h>

#include <memory>

#include "taskgrasp/mapping/world_octree.hpp"

namespace taskgrasp::mapping {

/// FCL octree over a snapshot (deep copy) of W: later updates of `world` do not change it.
/// Coordinates are those of W (m).
std::shared_ptr<fcl::OcTree<double>> to_fcl_octree(const WorldOctree& world);

/// A collision object of that octree at the identity pose (its frame is W).
std::shared_ptr<fcl::CollisionObject<double>> to_fcl_collision_object(const WorldOctree& world);

}  // namespace taskgrasp::mapping
