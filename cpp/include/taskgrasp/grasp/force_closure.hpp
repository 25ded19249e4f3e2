// Force closure and the epsilon quality of a set of finger contacts (thesis appendix A): the
// grasp wrench space (GWS) is the convex hull (Qhull) of the wrenches that unit normal forces
// inside linearised Coulomb friction cones can apply at each contact; the grasp is in force
// closure when the origin lies strictly inside that hull, and its epsilon quality is the radius
// of the largest origin-centred ball inside it (Ferrari-Canny, L1 / sum-of-forces GWS).
#pragma once

#include <Eigen/Core>

#include "taskgrasp/core/types.hpp"

namespace taskgrasp::grasp {

/// Contact model of the force-closure test.
struct ForceClosureParams {
    double friction = 0.8;       ///< Coulomb coefficient mu (appendix A: rubber pads)
    int cone_edges = 8;          ///< edges of the polyhedral friction cone, >= 3
    /// A contact is a finger patch, not a point (appendix A): `patch_points` points on a circle
    /// of this radius (m) in the contact's tangent plane each get a friction cone, so that two
    /// opposed pads can resist torque about the line between them as soft fingertips do.
    /// 0 gives hard point contacts (then two contacts can never be in force closure).
    double patch_radius = 0.01;
    int patch_points = 4;        ///< points per patch when patch_radius > 0, >= 3
};

/// Outcome of the test.
struct GraspQuality {
    bool force_closure = false;  ///< origin strictly inside the GWS
    /// Radius of the largest ball around the origin inside the GWS, in the units of a unit
    /// normal force (torques divided by the torque scale); 0 when not in force closure.
    double epsilon = 0.0;
};

/// Force closure of contacts on an object.
/// - `contacts`: k x 3 contact points (m) in any frame F, k >= 1;
/// - `normals`: k x 3 outward unit surface normals of the object at the contacts, in F (the
///   finger pushes along -normal);
/// - `center_of_mass`: the object's centre of mass (m) in F; torques are taken about it;
/// - `torque_scale`: length (m, > 0) that torques are divided by so that epsilon does not depend
///   on the object's size (usually the largest distance of the object's points from the CoM).
/// Contact i with unit normal n has the tangent basis t1 = n.unitOrthogonal() (Eigen),
/// t2 = n x t1; patch point j lies at angle 2 pi j / patch_points and cone edge k at angle
/// 2 pi k / cone_edges in that basis, and every generator f = -n + mu (cos t1 + sin t2) has
/// unit normal force (a contact spreading its unit normal force over its patch is a convex
/// combination of them). Only the phase of this polyhedral approximation depends on the frame
/// F: epsilon is exactly invariant to translations and to a common scaling of contacts, CoM,
/// torque scale and patch radius, and invariant to rotations only up to the approximation
/// (measured up to ~5% at the defaults, ~1% for point contacts with 16 edges).
/// Degenerate wrench sets (all wrenches in a lower-dimensional subspace, as for contacts on one
/// line) are not in force closure and get epsilon 0. Throws InvalidInput for mismatched or
/// empty arrays, non-finite values, normals that are not unit length within 1e-3, a torque
/// scale <= 0, or parameters out of range (friction < 0, cone_edges < 3, patch_radius < 0,
/// patch_points < 3 with patch_radius > 0). Throws Error only if Qhull fails on a full-rank
/// wrench set even with joggled input (not expected in practice). Thread-safe.
GraspQuality evaluate_force_closure(const Points& contacts, const Points& normals,
                                    const Eigen::Vector3d& center_of_mass, double torque_scale,
                                    const ForceClosureParams& params = {});

/// The force-closure test of evaluate_force_closure alone, without epsilon: whether the origin
/// lies strictly inside the GWS, decided by a linear programme (COIN-OR Clp) instead of the
/// hull, so much faster (docs/grasp_benchmarks.md). Same inputs, frames, units and contact
/// model as evaluate_force_closure; agrees with its force_closure but on grasps within
/// rounding of the boundary (a test compares the two). Throws InvalidInput for the same bad
/// inputs, Error only if Clp fails on a full-rank wrench set (not expected). Thread-safe.
bool in_force_closure(const Points& contacts, const Points& normals, const Eigen::Vector3d& center_of_mass,
                      double torque_scale, const ForceClosureParams& params = {});

}  // namespace taskgrasp::grasp
