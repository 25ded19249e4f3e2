#include "taskgrasp/grasp/force_closure.hpp"

#include <cstdio>
#include <memory>
#include <string>

#include "grasp_wrenches.hpp"
#include "taskgrasp/core/error.hpp"

// Last: Qhull's headers (extern "C" themselves) define macros such as True, False, FORALLfacets.
#include <libqhull_r/qhull_ra.h>

namespace taskgrasp::grasp {
namespace {

using detail::kWrenchDim;
using detail::Wrenches;

// The origin must be this far inside every facet to count as strictly inside: wrenches are
// O(1) (unit normal forces, torques over the torque scale), so this is rounding noise.
constexpr double kInsideTolerance = 1e-12;

// Qhull's messages go here rather than to stderr: degenerate grasps are an expected outcome,
// not an error to report. One shared sink; stdio locks each write, so threads may share it.
FILE* qhull_message_sink() {
    static FILE* const sink = std::fopen("/dev/null", "w");
    return sink;  // nullptr makes Qhull fall back to stderr, noisy but harmless
}

struct HullResult {
    int exit_code = 0;
    double min_depth = 0.0;  // smallest -offset over the facets: distance of origin inside
};

// Convex hull of the wrenches with its own qhT, so concurrent calls share no Qhull state.
// qh_new_qhull sets its own setjmp, so Qhull errors return here as an exit code.
HullResult hull_min_depth(Wrenches& W, const char* options) {
    std::string command = options;  // qh_new_qhull takes a mutable char*
    auto qh_storage = std::make_unique<qhT>();  // ~9 KB: keep it off OpenMP thread stacks
    qhT* qh = qh_storage.get();
    FILE* sink = qhull_message_sink();
    qh_zero(qh, sink);
    HullResult result;
    result.exit_code = qh_new_qhull(qh, kWrenchDim, static_cast<int>(W.rows()), W.data(),
                                    False, command.data(), nullptr, sink);
    if (result.exit_code == qh_ERRnone) {
        bool first = true;
        facetT* facet;
        FORALLfacets {
            // Qhull's facet planes have unit outward normals and normal . x + offset <= 0
            // inside, so -offset is the signed distance of the origin inside that facet.
            if (first || -facet->offset < result.min_depth) result.min_depth = -facet->offset;
            first = false;
        }
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    return result;
}

}  // namespace

GraspQuality evaluate_force_closure(const Points& contacts, const Points& normals,
                                    const Eigen::Vector3d& center_of_mass, double torque_scale,
                                    const ForceClosureParams& params) {
    detail::validate_contacts(contacts, normals, center_of_mass, torque_scale, params, "evaluate_force_closure");
    Wrenches W = detail::generator_wrenches(contacts, normals, center_of_mass, torque_scale, params);
    // A 6D hull needs 7 affinely independent points; fewer, or wrenches in a subspace, can
    // never contain a ball around the origin.
    if (W.rows() <= kWrenchDim || !detail::spans_wrench_space(W)) return {};

    // Default merging (C-0, and Qx in 6D) gives facet planes accurate to rounding; Qt would
    // only triangulate merged facets, which the planes do not need, at ~15% more time. QJ
    // alone would be ~1.8x faster but perturbs the input, so it is only the fallback.
    HullResult hull = hull_min_depth(W, "qhull");
    if (hull.exit_code == qh_ERRsingular) return {};  // QH6154 flat simplex: a 5D hull
    if (hull.exit_code != qh_ERRnone) {
        // Precision or topology trouble on a nearly degenerate hull: joggling the input
        // (QJ) always yields a simplicial hull, at the cost of perturbations of ~1e-11.
        hull = hull_min_depth(W, "qhull QJ");
        if (hull.exit_code == qh_ERRsingular) return {};
        if (hull.exit_code != qh_ERRnone) {
            throw Error("evaluate_force_closure: Qhull failed with exit code " +
                        std::to_string(hull.exit_code) + " on " + std::to_string(W.rows()) +
                        " wrenches, also with joggled input (QJ)");
        }
    }
    if (hull.min_depth <= kInsideTolerance) return {};
    return {true, hull.min_depth};
}

}  // namespace taskgrasp::grasp
