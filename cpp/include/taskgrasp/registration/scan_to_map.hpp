// Base localisation against the room map (issue 19): at a stop, the lidar returns (expressed in
// W from the believed base pose) are matched against the occupied leaves of W on fixed structure
// (walls, table, obstacles) to correct the base's planar pose. Two stages:
//  1. a correlative x / y / yaw search (Olson's correlative scan matching) of the scan's
//     horizontal footprint on a 2-D likelihood grid of the map, over the window the base error
//     allows: robust to an initial error beyond ICP's basin;
//  2. a point-to-plane ICP restricted to the base's three planar degrees of freedom (PCL's ICP
//     with TransformationEstimationPointToPlane and WarpPointRigid3D), in stages of decreasing
//     correspondence distance.
// The result says whether it can be trusted: enough points, the inlier fraction, and the
// conditioning of the final point-to-plane problem in x, y and yaw (a scene that constrains one
// direction poorly, one wall or a corridor, is degenerate). PCL-free header.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "taskgrasp/core/enum_names.hpp"
#include "taskgrasp/core/types.hpp"

namespace taskgrasp::registration {

/// Lengths in m, angles in rad; the map's and the scan's frame is W (z up).
struct ScanToMapParams {
    double min_height = 0.10;       ///< only returns and map leaves with z in [min, max] are
    double max_height = 2.30;       ///< matched: the floor and ceiling say nothing about x, y, yaw
    double source_leaf = 0.05;      ///< voxel leaf the scan is thinned to before matching, > 0
    bool coarse = true;             ///< run the correlative search
    double max_offset = 0.25;       ///< half-width of the x / y window of the search, > 0
    double max_yaw = 7.0 * M_PI / 180.0;  ///< yaws in [-max_yaw, max_yaw] are searched, >= 0
    double grid_cell = 0.02;        ///< likelihood grid cell and offset step, > 0
    double yaw_step = 0.5 * M_PI / 180.0;  ///< > 0
    double sigma = 0.05;            ///< the likelihood grid's Gaussian about a map point, > 0
    int normals_k = 12;             ///< neighbours of the map normals (PCA), >= 3
    double max_correspondence = 0.30;  ///< first ICP stage's correspondence distance, > 0
    double min_correspondence = 0.10;  ///< the last stage's (halved from the first), > 0
    int max_iterations = 30;        ///< ICP iterations per stage, >= 1
    double transformation_epsilon = 1e-8;  ///< ICP's convergence test, > 0
    double inlier_distance = 0.05;  ///< a point within this point-to-plane distance of its map
                                    ///< neighbour (itself within min_correspondence) is an inlier
    int min_points = 100;           ///< fewer matched scan points: too few to trust
    double min_inlier_fraction = 0.4;  ///< inliers / scan points in the height band, in [0, 1]
    double min_information = 0.02;  ///< smallest eigenvalue of the per-inlier information
                                    ///< matrix in (x, y, yaw * 1 m), in [0, 1]
    int threads = 0;                ///< 0: TASKGRASP_THREADS or all hardware threads

    /// Throws InvalidInput naming the first bad field.
    void validate() const;
};

/// Whether a localisation can be trusted, and why not.
enum class LocalisationStatus {
    kTrusted,        ///< enough inliers, well conditioned in x, y and yaw
    kTooFewPoints,   ///< fewer than min_points scan or map points to match
    kPoorFit,        ///< inlier fraction below min_inlier_fraction
    kDegenerate,     ///< some direction of x, y, yaw is barely constrained (one wall, a corridor)
    kOutsideWindow,  ///< the correction left the search window: not the base error it bounds
};

inline constexpr EnumNames<LocalisationStatus, 5> kLocalisationStatusNames{{
    {LocalisationStatus::kTrusted, "trusted"},
    {LocalisationStatus::kTooFewPoints, "too_few_points"},
    {LocalisationStatus::kPoorFit, "poor_fit"},
    {LocalisationStatus::kDegenerate, "degenerate"},
    {LocalisationStatus::kOutsideWindow, "outside_window"},
}};
static_assert(names_complete(kLocalisationStatusNames));

inline const char* to_string(LocalisationStatus status) { return enum_name(kLocalisationStatusNames, status); }

/// The estimate, whatever the status (the caller applies it only when trusted).
struct ScanToMapResult {
    LocalisationStatus status = LocalisationStatus::kTooFewPoints;
    Pose T_W_B = Pose::Identity();       ///< corrected base pose: correction * believed
    Pose correction = Pose::Identity();  ///< T_W_W: maps the believed scan onto the map
    Eigen::Vector3d delta = Eigen::Vector3d::Zero();   ///< the correction of the base: dx, dy (m,
                                                       ///< of its origin in W), dyaw (rad)
    Eigen::Vector3d coarse = Eigen::Vector3d::Zero();  ///< the same after the correlative search
    double coarse_score = 0.0;      ///< mean likelihood of the scan at the search's best, [0, 1]
    double rmse = 0.0;              ///< point-to-plane RMS of the inliers (m)
    double inlier_fraction = 0.0;
    Eigen::Vector3d information = Eigen::Vector3d::Zero();  ///< eigenvalues, ascending, of
                                    ///< sum(J J^T) / inliers with J = (n_x, n_y, n x p . z / 1 m)
    Eigen::Vector3d weakest = Eigen::Vector3d::Zero();  ///< eigenvector of the smallest one
    int source_points = 0;          ///< scan points matched (band, exclusions, thinned)
    int target_points = 0;          ///< map points matched
    int inliers = 0;
    int iterations = 0;             ///< ICP iterations over all stages

    bool trusted() const { return status == LocalisationStatus::kTrusted; }
};

/// Localises the base: `scan_W` (N, 3) the returns in W as the robot believes it (from the
/// believed base pose `T_W_B`), `map_W` (M, 3) points of the map's fixed structure (W's
/// occupied leaf centres), `exclude` (K, 6) axis-aligned boxes (min x y z, max x y z in W, m)
/// whose scan and map points are left out (the object being modelled). Yaw is estimated about
/// the believed base origin. Throws InvalidInput for an empty scan or map, non-finite values, a
/// non-rigid or non-finite pose, a box with min > max, or bad parameters.
ScanToMapResult localise_scan(const Points& scan_W, const Points& map_W, const Pose& T_W_B,
                              const Eigen::Matrix<double, Eigen::Dynamic, 6>& exclude,
                              const ScanToMapParams& params = {});

}  // namespace taskgrasp::registration
