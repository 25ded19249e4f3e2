// Coarse registration over the base's three degrees of freedom: an exhaustive, correlative
// search (in the manner of Olson's correlative scan matching) over a yaw about the vertical and
// a horizontal offset, before GICP refines all six. A mobile base that misses its goal by up to
// 15 cm / 5 deg moves a 1.2 m distant object by up to ~25 cm between two scans: beyond GICP's
// 12.5 cm correspondence distance and its basin. PCL-free header.
#pragma once

#include <Eigen/Core>

#include "taskgrasp/core/point_cloud.hpp"
#include "taskgrasp/core/types.hpp"

namespace taskgrasp::registration {

/// Search window and scoring; lengths in m, angles in rad. The clouds' frame has z up (W or a
/// frame that differs from W by a planar motion, as the base's believed frames do).
struct PlanarSearchParams {
    double max_offset = 0.30;        ///< half-width of the square of x/y offsets searched, > 0
    double offset_step = 0.01;       ///< offset grid step (and the score grid's cell), > 0
    double max_yaw = 0.21;           ///< yaws searched in [-max_yaw, max_yaw], >= 0
    double yaw_step = 0.0175;        ///< > 0
    double radius = 0.015;           ///< a source point scores when a target point with a
                                     ///< similar normal lies within about this distance, > 0
    int threads = 0;                 ///< 0: TASKGRASP_THREADS or all hardware threads

    /// Throws InvalidInput naming the first bad field.
    void validate() const;
};

/// The best hypothesis: T_target_source = translate(offset) * rotate_z(yaw) about the source
/// centroid's vertical. `score` (at most 2 x `points`) counts the source points with a matching
/// target point within the radius plus those with one within half of it;
/// of equal scores the smallest correction (in steps of yaw plus x plus y) wins, the odometry
/// being the prior; `hypotheses` were tried.
struct PlanarSearchResult {
    Pose T_target_source = Pose::Identity();
    double yaw = 0.0;                        ///< rad
    Eigen::Vector2d offset = Eigen::Vector2d::Zero();  ///< m, after the rotation
    int score = 0;
    int points = 0;
    long hypotheses = 0;
};

/// Searches the yaw x offset window for the T_target_source that puts the most source points
/// (m, with unit normals) next to a target point whose normal falls in the same or a
/// neighbouring direction bin (8 horizontal sectors of 45 deg, up, down), closer points
/// counting twice (see PlanarSearchResult::score). Throws InvalidInput
/// for empty or non-finite clouds, missing normals or bad parameters.
PlanarSearchResult planar_search(const PointCloud& source, const PointCloud& target,
                                 const PlanarSearchParams& params = {});

}  // namespace taskgrasp::registration
