// Base-pose selection (thesis 2.9): modelling base poses B_m under each view pose E (2.9.1) and
// grasping base poses B_g in an annulus around the object, ranked by how many grasps the arm
// reaches from them (2.9.2, 3.6), optionally re-ranked by reservoir-sampled pre-grasp clones
// (3.6.1, reservoir.hpp). Base poses are planar: T_W_B on the floor (z = 0), yaw about +z_W.
// Grasp poses T_W_Gp / T_W_Gf and view poses T_W_E are in W; m, rad.
#pragma once

#include <cstdint>
#include <vector>

#include "taskgrasp/mapping/world_octree.hpp"
#include "taskgrasp/planning/cartesian.hpp"
#include "taskgrasp/robot/ik.hpp"

namespace taskgrasp::planning {

class ArmChecker;  // arm_checker.hpp

/// The base's footprint polygon (x, y in B, m; appendix B) and the height (m) of the volume above
/// it that must be observed free in W for a base pose to be accepted (2.5.4).
struct BaseFootprint {
    std::vector<Eigen::Vector2d> polygon;
    double height = 2.0;
    /// m above the floor where the checked volume starts: W's leaf holding the floor surface is
    /// marked by floor returns, so it is not part of the test (one 0.10 m leaf).
    double floor_clearance = 0.0;
    /// The box over the polygon's x-y bounds from floor_clearance to `height`, placed at T_W_B.
    mapping::WorldBox box(const Pose& T_W_B) const;
    /// Radius (m) of the circle about B's origin that holds the polygon.
    double circumradius() const;
};

/// Throws InvalidInput unless the footprint has >= 3 finite vertices and a height > 0.
void check_footprint(const BaseFootprint& fp);

/// T_W_B of a planar base pose: position (x, y) on the floor, heading yaw (rad) about +z_W.
Pose planar_pose(double x, double y, double yaw);
/// (x, y, yaw) of a T_W_B (yaw of its x axis projected on the floor).
Eigen::Vector3d planar_xyyaw(const Pose& T_W_B);

/// True when the footprint box and the volume above it are observed free in W (2.5.4).
bool base_pose_free(const mapping::WorldOctree& world, const BaseFootprint& fp, const Pose& T_W_B);

/// Counts of a sampler's candidates: every sampled pose ends in exactly one of out_of_reach,
/// not_free, ik_failed, kept.
struct BaseSampleStats {
    int sampled = 0;
    int out_of_reach = 0;  ///< (modelling) the view is higher or lower than the arm reaches
    int not_free = 0;      ///< the footprint or the volume above it is not observed free in W
    int ik_failed = 0;     ///< (modelling) IK does not reach the view from the pose
    int kept = 0;
};

struct ModellingBaseParams {
    int samples_per_view = 20;  ///< base poses drawn in each view's circle
    int keep_per_view = 0;      ///< stop a view after this many accepted poses (0: keep all)
};

struct ModellingBasePose {
    int view = -1;                ///< index into the given views
    Pose T_W_B = Pose::Identity();
    Eigen::VectorXd q;            ///< the IK solution reaching the view from T_W_B
};

/// Radius r_A (m) of the circle of 2.9.1 under a view at height z_view: the horizontal reach
/// of an arm of length d_A whose base A is at height z_A, sqrt(d_A^2 - (z_view - z_A)^2); negative
/// when the view is out of vertical reach.
double modelling_circle_radius(double d_A, double z_A, double z_view);

/// 2.9.1: for every view pose T_W_E (tip = the IK solver's tip link, the eye-in-hand frame E),
/// base poses whose arm base A lies uniformly in the circle of radius r_A under the view
/// (d_A = the IK chain's reach bound, z_A its first joint's height), oriented to face
/// `box_center_W`; kept when IK reaches the view from the pose and (when `world` is given) the
/// footprint and the volume above it are free in W. Seeded; views in order, poses in draw order.
std::vector<ModellingBasePose> modelling_base_poses(const robot::IkSolver& ik, const std::vector<Pose>& views_W,
                                                    const Eigen::Vector3d& box_center_W,
                                                    const mapping::WorldOctree* world, const BaseFootprint& footprint,
                                                    const Eigen::VectorXd& q_seed, const ModellingBaseParams& params,
                                                    std::uint64_t seed, BaseSampleStats* stats = nullptr);

struct GraspBaseParams {
    int samples = 30;            ///< base poses drawn in the annulus
    double inner_radius = 0.385; ///< m: the navigation inflation radius (appendix B)
    double outer_radius = 1.10;  ///< m: the arm's dexterous reach from the object
};

/// 2.9.2: base poses with B's origin uniform (by area) in the annulus inner..outer radius around
/// object_W (x, y), each facing the object (the object at 0 deg in B). When `world` is given,
/// poses whose footprint or the volume above it is not free are dropped (counted in stats).
std::vector<Pose> sample_grasp_base_poses(const Eigen::Vector3d& object_W, const GraspBaseParams& params,
                                          std::uint64_t seed, const mapping::WorldOctree* world = nullptr,
                                          const BaseFootprint* footprint = nullptr,
                                          BaseSampleStats* stats = nullptr);

/// One grasp: pre-grasp and final grasp of the gripper frame G in W.
struct GraspPair {
    Pose T_W_Gp = Pose::Identity();
    Pose T_W_Gf = Pose::Identity();
};

struct ReachParams {
    CartesianParams line;     ///< the straight line G_p -> G_f
    int pregrasp_tries = 2;   ///< IK solutions of G_p tried as the line's start
    int ik_attempts = 4;      ///< IK attempts (seed + restarts) per G_p solution (0: the solver's)
};

/// Whether the arm reaches a grasp from base pose T_W_B (3.6): IK reaches G_p (ik_attempts
/// restarts, pregrasp_tries solutions), and the straight line from there to G_f is solved
/// waypoint by waypoint with IK continuity. With `checker` (an ArmChecker at the same T_W_B),
/// the G_p solution and every waypoint of the line must also be valid states (free of W, the
/// obstacle boxes and self-collision): an extension of 2.9.2, whose rank counts IK alone, so that
/// a base is not ranked for grasps whose hand meets the table (docs/mission.md). `q_pregrasp`,
/// when given, receives the G_p solution of the successful try.
bool grasp_reachable(const robot::IkSolver& ik, const Pose& T_W_B, const GraspPair& grasp,
                     const Eigen::VectorXd& q_seed, const ReachParams& params, std::uint64_t seed,
                     Eigen::VectorXd* q_pregrasp = nullptr, const ArmChecker* checker = nullptr);

struct RankedBase {
    int sample = -1;                ///< index into the given base poses
    Pose T_W_B = Pose::Identity();
    int rank = 0;                   ///< number of grasps reached (G_p, G_f and the straight line)
    std::vector<int> reachable;     ///< indices of those grasps
    int reservoir_rank = -1;        ///< clones that still reach their final grasp (-1: not computed)
    std::vector<int> clones_reaching;  ///< per grasp (all grasps): clones reaching it
};

/// Ranks every base pose: rank = grasps reached; with `clone_offsets_W` (reservoir.hpp, W
/// offsets) also reservoir_rank = over the grasps reached, the number of clones (the grasp's G_p
/// and G_f both shifted by the offset: the object seen elsewhere) that are still reached, each
/// solved locally from the grasp's own G_p solution (one IK attempt: a clone is at most half the
/// box away). Sorted best
/// first: by reservoir_rank when clones are given, then rank, ties to the earlier sample (2.9.2).
/// With `checkers` (one ArmChecker per base pose, at that pose), a grasp is reached only along
/// valid states (grasp_reachable); clones are still tested by IK alone (they stand for where the
/// object may be, not for a plan). Base poses are evaluated in parallel on `threads` threads (0:
/// resolve_threads); the result does not depend on the thread count. Throws InvalidInput for an
/// empty grasp list, non-rigid poses, no base poses, or checkers of another count or base pose.
std::vector<RankedBase> rank_grasp_base_poses(const robot::IkSolver& ik, const std::vector<Pose>& bases_W,
                                              const std::vector<GraspPair>& grasps, const Eigen::VectorXd& q_seed,
                                              const ReachParams& params,
                                              const std::vector<Eigen::Vector3d>* clone_offsets_W,
                                              std::uint64_t seed, int threads = 0,
                                              const std::vector<const ArmChecker*>* checkers = nullptr);

}  // namespace taskgrasp::planning
