#include "taskgrasp/mapping/world_octree_fcl.hpp"

#include <octomap/OcTree.h>

namespace taskgrasp::mapping {

std::shared_ptr<fcl::OcTree<double>> to_fcl_octree(const WorldOctree& world) {
    auto tree = std::make_shared<fcl::OcTree<double>>(world.octomap_snapshot());
    // FCL takes the occupancy threshold from the tree; a leaf below it is free for FCL too.
    tree->setOccupancyThres(world.params().occupancy_threshold);
    tree->setFreeThres(world.params().occupancy_threshold);
    return tree;
}

std::shared_ptr<fcl::CollisionObject<double>> to_fcl_collision_object(const WorldOctree& world) {
    return std::make_shared<fcl::CollisionObject<double>>(to_fcl_octree(world));
}

}  // namespace taskgrasp::mapping
