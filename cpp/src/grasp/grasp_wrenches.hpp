// The generator wrenches of finger contacts (thesis appendix A), shared by the force-closure
// test (a linear programme, force_closure_lp.cpp) and the epsilon quality (Qhull,
// force_closure.cpp).
#pragma once

#include <Eigen/Core>

#include "taskgrasp/grasp/force_closure.hpp"

namespace taskgrasp::grasp::detail {

constexpr int kWrenchDim = 6;

using Wrenches = Eigen::Matrix<double, Eigen::Dynamic, kWrenchDim, Eigen::RowMajor>;

/// Throws InvalidInput (prefixed with `who`) for the bad inputs evaluate_force_closure lists.
void validate_contacts(const Points& contacts, const Points& normals, const Eigen::Vector3d& com,
                       double torque_scale, const ForceClosureParams& p, const char* who);

/// One row per generator: unit normal force inside the linearised cone, torque about `com`
/// divided by `torque_scale` (the contact model of evaluate_force_closure).
Wrenches generator_wrenches(const Points& contacts, const Points& normals, const Eigen::Vector3d& com,
                            double torque_scale, const ForceClosureParams& p);

/// True when the rows of W span all 6 dimensions (the first requirement of force closure).
bool spans_wrench_space(const Wrenches& W);

}  // namespace taskgrasp::grasp::detail
