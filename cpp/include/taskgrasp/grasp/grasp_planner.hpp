// The grasp planner of thesis chapter 4: stage 1 (normal histograms) picks orientations, stage
// 2a (voxel cross-correlation) positions, stage 2b verifies contacts against the cloud, then the
// table filter, force-closure quality (appendix A) and task-ranking overlaps (4.6.6).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "taskgrasp/core/enum_names.hpp"
#include "taskgrasp/core/point_cloud.hpp"
#include "taskgrasp/grasp/collision_boxes.hpp"
#include "taskgrasp/grasp/force_closure.hpp"
#include "taskgrasp/grasp/grasp_type.hpp"
#include "taskgrasp/grasp/orientation_search.hpp"

namespace taskgrasp::grasp {

enum class BackendChoice { Auto, Fft, Sparse };

inline constexpr EnumNames<BackendChoice, 3> kBackendChoiceNames{{
    {BackendChoice::Auto, "auto"},
    {BackendChoice::Fft, "fft"},
    {BackendChoice::Sparse, "sparse"},
}};
static_assert(names_complete(kBackendChoiceNames));

/// Planner parameters; lengths in m, angles in rad, the box and table in W.
struct PlannerParams {
    double resolution = 0.01;          ///< V_res, voxel edge of V_o and V_g
    double bin_rad = 0.5235987755982988;  ///< histogram bin (pi/6); must divide pi
    double bin_tolerance = 0.0;        ///< soft binning of object normals (NormalHistogram)
    OrientationSearch search;          ///< empty axes: table 4.1 at `bin_rad`
    double normal_threshold = 0.7794228634059948;  ///< n_th = 0.9 cos(pi/6)
    /// Object box V_o, axis-aligned in W: when box_size is zero, the cloud's bounds grown by
    /// box_margin on every side; otherwise the box of that size around box_center (points
    /// outside it are ignored and counted).
    Eigen::Vector3d box_center = Eigen::Vector3d::Zero();
    Eigen::Vector3d box_size = Eigen::Vector3d::Zero();
    double box_margin = 0.02;
    BackendChoice backend = BackendChoice::Auto;
    int penalty = -255;                ///< value of constraint voxels
    /// Bound on the memory of the grids and correlation buffers (bytes); ResourceLimit above it.
    std::int64_t max_memory_bytes = std::int64_t(1) << 30;
    int threads = 0;                   ///< 0: TASKGRASP_THREADS or all cores
    bool has_table = false;            ///< drop grasps whose boxes pass below `table_plane`
    Eigen::Vector4d table_plane = Eigen::Vector4d(0, 0, 1, 0);  ///< n.p + d = 0, n up
    double table_tolerance = 0.0;      ///< how far (m) a box corner may dip below the plane
    /// Keep one grasp per orientation and 3 x 3 x 3 voxels (greedily the highest correlation,
    /// ties to the lower voxel index): grasps one voxel apart are the same grasp at the grid's
    /// resolution, and counting each would flood the task ranking with copies.
    bool suppress_neighbours = true;
    bool evaluate_quality = true;      ///< run the force-closure test
    /// The force-closure test (a linear programme, tens of microseconds a set) runs on at most
    /// this many distinct finger-contact sets, those of the grasps with the highest correlation
    /// per contact first; 0 tests all. Grasps left out have quality_evaluated = false.
    std::size_t quality_limit = 0;
    /// Epsilon (a 6-D convex hull, milliseconds a set) is computed for the first this many of
    /// those sets that are in force closure (0: none); the others have epsilon_evaluated = false.
    std::size_t epsilon_limit = 5;
    ForceClosureParams force_closure;
};

/// One grasp pose of one grasp type.
struct Grasp {
    std::string type;
    Pose T_W_g = Pose::Identity();   ///< model frame at the candidate voxel centre
    Pose T_W_Gf = Pose::Identity();  ///< final grasp pose (T_W_g * frame_offset)
    Pose T_W_Gp = Pose::Identity();  ///< pre-grasp: T_W_Gf moved back along the approach
    std::int64_t correlation = 0;    ///< C(x) of stage 2a
    double rank = 0.0;               ///< stage-1 rank of its orientation
    Orientation orientation;
    /// Per contact (fingers, then the palm contact): the object point it touches and that
    /// point's outward normal, in W.
    Points contacts, contact_normals;
    bool quality_evaluated = false;  ///< whether force_closure was computed
    bool force_closure = false;
    bool epsilon_evaluated = false;  ///< whether epsilon was computed (PlannerParams::epsilon_limit)
    double epsilon = 0.0;
    AlignedBox tips_W, wrist_W;      ///< collision boxes in W
    /// Tips-tips plus wrist-wrist box overlaps with every other grasp of the result (all
    /// types): the "secure" rank; the "handover" rank is 2 (n - 1) - overlaps.
    int overlaps = 0;
};

/// What each grasp type went through.
struct TypeStats {
    std::string type;
    std::size_t orientations_kept = 0;   ///< stage-1 matches = correlations run
    std::size_t candidates = 0;          ///< positions with C >= contacts
    std::size_t rejected_missing_contact = 0;  ///< a contact segment crosses no surface voxel
    std::size_t rejected_normals = 0;    ///< a contact normal disagrees beyond n_th
    std::size_t rejected_table = 0;      ///< a box corner below the table plane
    std::size_t suppressed = 0;          ///< verified but within a voxel of a better one
    std::size_t grasps = 0;
};

struct PlanStats {
    std::size_t orientations_searched = 0;  ///< distinct orientations per type
    std::size_t duplicate_orientations = 0;  ///< search combinations that repeat a rotation
    std::size_t orientations_kept = 0;      ///< summed over types
    std::size_t correlations = 0;           ///< kernels correlated, summed over types
    std::string backend;                    ///< "fft" or "sparse"
    std::size_t points = 0, points_outside_box = 0, surface_voxels = 0, histogram_normals = 0;
    Eigen::Vector3i grid_dims = Eigen::Vector3i::Zero();
    Eigen::Vector3d grid_min = Eigen::Vector3d::Zero();
    Eigen::Vector3i fft_dims = Eigen::Vector3i::Zero();  ///< padded FFT sizes (fft backend)
    int threads = 1;
    std::size_t contact_sets = 0;         ///< distinct finger-contact sets among the grasps
    std::size_t quality_evaluations = 0;  ///< of those, how many got the force-closure test
    double histogram_s = 0, correlation_s = 0, verification_s = 0, quality_s = 0, ranking_s = 0,
           total_s = 0;
    std::vector<TypeStats> types;
};

struct PlanResult {
    std::vector<Grasp> grasps;  ///< by type (request order), then orientation, then voxel
    PlanStats stats;
};

/// Plans grasps of `types` (empty: all of the gripper's) on `cloud_W`, the object points (no
/// table) with outward unit normals, in W. Throws InvalidInput for an empty cloud, missing or
/// non-unit normals, non-finite values or bad parameters; UnknownName for a type the gripper
/// does not have; ResourceLimit when the grids would need more than max_memory_bytes.
PlanResult plan_grasps(const PointCloud& cloud_W, const GripperModel& gripper,
                       const std::vector<std::string>& types, const PlannerParams& params);

/// Table 4.1's search at `step` (rad): roll [0, 2pi), pitch [-pi/2, pi/6), yaw [0, 2pi).
OrientationSearch default_search(double step);

/// Fills Grasp::overlaps for every grasp from their boxes (O(n^2) box tests) on `threads`
/// threads (0: TASKGRASP_THREADS or all cores).
void count_overlaps(std::vector<Grasp>& grasps, int threads = 0);

}  // namespace taskgrasp::grasp
