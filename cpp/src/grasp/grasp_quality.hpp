// Force closure of planned grasps; private to the grasp module (used by grasp_planner.cpp).
#pragma once

#include <vector>

#include "taskgrasp/grasp/grasp_planner.hpp"
#include "taskgrasp/perception/nearest_neighbors.hpp"

namespace taskgrasp::grasp {

struct QualitySummary {
    std::size_t evaluated = 0;     ///< distinct contact sets given the test
    std::size_t contact_sets = 0;  ///< distinct contact sets among the grasps
};

/// Fills quality_evaluated / force_closure / epsilon_evaluated / epsilon of `grasps`.
/// `finger_ids[i]` are grasp i's finger contacts as indices into `ds` (the planner's downsampled
/// cloud with normals, W), `nn` a k-d tree over ds. Each distinct contact set is tested once
/// (neighbouring grasps often touch the same points), the sets of the grasps with the highest
/// correlation per contact first, at most params.quality_limit of them (0: all), by the linear
/// programme (in_force_closure); the first params.epsilon_limit of them in closure also get
/// epsilon from the hull (evaluate_force_closure). Patch normals are the mean cloud normal
/// within the patch radius; torques are about the touched object's centroid, scaled by its
/// largest point distance from it.
QualitySummary evaluate_grasp_quality(std::vector<Grasp>& grasps, const std::vector<std::vector<int>>& finger_ids,
                                      const PointCloud& ds, const perception::NearestNeighbors& nn,
                                      const std::vector<const GraspType*>& types, const PlannerParams& params,
                                      int threads);

}  // namespace taskgrasp::grasp
