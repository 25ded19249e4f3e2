// The force-closure test as a linear programme (COIN-OR Clp), without the wrench-space hull.
//
// The origin lies strictly inside conv(W) exactly when it is a convex combination of the
// generators w_i with every weight strictly positive (the relative interior of a polytope,
// which is its interior once W spans R^6). So the test maximises the smallest weight t:
//     max t   s.t.   sum_i lambda_i w_i = 0,   sum_i lambda_i = 1,   lambda_i >= t,
// written with lambda_i = t + mu_i, mu_i >= 0, t free: 7 equality rows and m + 1 columns.
// t* > 0 exactly in force closure; the programme is infeasible when 0 is not in W's affine
// hull, which is outside too. Qhull needs the whole 6-D hull (thousands of facets for the 72
// generators of a 3-finger grasp) to answer the same question; the programme needs a few
// pivots: measured in docs/grasp_benchmarks.md.
#include <ClpSimplex.hpp>
#include <CoinPackedMatrix.hpp>

#include <vector>

#include "grasp_wrenches.hpp"
#include "taskgrasp/core/error.hpp"
#include "taskgrasp/grasp/force_closure.hpp"

namespace taskgrasp::grasp {
namespace {

using detail::kWrenchDim;
using detail::Wrenches;

// t* is a weight of a convex combination of O(1) wrenches: at most 1 / m, and rounding noise
// near 1e-15 on a boundary case. Above this the origin is inside by more than rounding.
constexpr double kWeightTolerance = 1e-10;

double smallest_weight(const Wrenches& W) {
    const int m = static_cast<int>(W.rows());
    const int rows = kWrenchDim + 1, cols = m + 1;
    // Column-major: column i < m is mu_i (its wrench, then 1 in the sum row); column m is t
    // (the sum of the wrenches, then m).
    std::vector<double> values;
    std::vector<int> row_index;
    std::vector<CoinBigIndex> starts;
    values.reserve(static_cast<std::size_t>(cols) * rows);
    row_index.reserve(values.capacity());
    const Eigen::Matrix<double, 1, kWrenchDim> sum = W.colwise().sum();
    for (int c = 0; c < cols; ++c) {
        starts.push_back(static_cast<CoinBigIndex>(values.size()));
        for (int r = 0; r < kWrenchDim; ++r) {
            const double v = c < m ? W(c, r) : sum(r);
            if (v != 0.0) {
                values.push_back(v);
                row_index.push_back(r);
            }
        }
        values.push_back(c < m ? 1.0 : double(m));
        row_index.push_back(kWrenchDim);
    }
    starts.push_back(static_cast<CoinBigIndex>(values.size()));
    const CoinPackedMatrix matrix(true, rows, cols, static_cast<CoinBigIndex>(values.size()), values.data(),
                                  row_index.data(), starts.data(), nullptr);
    std::vector<double> col_lo(cols, 0.0), col_hi(cols, COIN_DBL_MAX), objective(cols, 0.0);
    col_lo[m] = -COIN_DBL_MAX;  // t is free: negative when the origin is outside
    objective[m] = 1.0;
    std::vector<double> row_lo(rows, 0.0), row_hi(rows, 0.0);
    row_lo[kWrenchDim] = row_hi[kWrenchDim] = 1.0;

    ClpSimplex lp;
    lp.setLogLevel(0);
    lp.loadProblem(matrix, col_lo.data(), col_hi.data(), objective.data(), row_lo.data(), row_hi.data());
    lp.setOptimizationDirection(-1.0);  // maximise t
    lp.primal();
    // Infeasible: 0 is not even in W's affine hull (the generators span R^6 but lie on a
    // hyperplane off the origin, as those of contacts that all push one way): outside.
    if (lp.isProvenPrimalInfeasible()) return -1.0;
    if (lp.status() != 0) {  // unbounded cannot happen (t <= 1 / m): an iteration limit or error
        throw Error("in_force_closure: Clp ended with status " + std::to_string(lp.status()) + " on " +
                    std::to_string(m) + " wrenches");
    }
    return lp.primalColumnSolution()[m];
}

}  // namespace

bool in_force_closure(const Points& contacts, const Points& normals, const Eigen::Vector3d& center_of_mass,
                      double torque_scale, const ForceClosureParams& params) {
    detail::validate_contacts(contacts, normals, center_of_mass, torque_scale, params, "in_force_closure");
    const Wrenches W = detail::generator_wrenches(contacts, normals, center_of_mass, torque_scale, params);
    if (W.rows() <= kWrenchDim || !detail::spans_wrench_space(W)) return false;
    return smallest_weight(W) > kWeightTolerance;
}

}  // namespace taskgrasp::grasp
