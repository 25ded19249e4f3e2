#include "taskgrasp/grasp/force_closure.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"

// Last: Qhull's headers (extern "C" themselves) define macros such as True, False, FORALLfacets.
#include <libqhull_r/qhull_ra.h>

namespace taskgrasp::grasp {
namespace {

constexpr int kWrenchDim = 6;
constexpr double kPi = 3.14159265358979323846;
// The origin must be this far inside every facet to count as strictly inside: wrenches are
// O(1) (unit normal forces, torques over the torque scale), so this is rounding noise.
constexpr double kInsideTolerance = 1e-12;
// Smallest singular value of the wrench matrix, relative to the largest, below which the
// wrenches are taken to span fewer than 6 dimensions. Catching this before Qhull keeps nearly
// flat hulls (whose facets Qhull may report with offsets near rounding noise) out of the result.
constexpr double kRankTolerance = 1e-10;

using Wrenches = Eigen::Matrix<double, Eigen::Dynamic, kWrenchDim, Eigen::RowMajor>;

void require(bool ok, const std::string& message) {
    if (!ok) throw InvalidInput("evaluate_force_closure: " + message);
}

void validate(const Points& contacts, const Points& normals, const Eigen::Vector3d& com,
              double torque_scale, const ForceClosureParams& p) {
    require(contacts.rows() >= 1, "no contacts; give at least one contact point");
    require(normals.rows() == contacts.rows(),
            std::to_string(normals.rows()) + " normals for " + std::to_string(contacts.rows()) +
                " contacts; give one normal per contact");
    require_finite(contacts, "evaluate_force_closure contacts");
    require_finite(normals, "evaluate_force_closure normals");
    for (Eigen::Index i = 0; i < normals.rows(); ++i) {
        const double norm = normals.row(i).norm();
        require(std::abs(norm - 1.0) <= 1e-3, "normal " + std::to_string(i) + " has length " +
                                                  std::to_string(norm) +
                                                  "; normals must be unit length within 1e-3");
    }
    require(com.allFinite(), "center_of_mass is not finite; only finite values are accepted");
    require(std::isfinite(torque_scale) && torque_scale > 0.0,
            "torque_scale = " + std::to_string(torque_scale) + "; it must be finite and > 0");
    require(std::isfinite(p.friction) && p.friction >= 0.0,
            "friction = " + std::to_string(p.friction) + "; it must be finite and >= 0");
    require(p.cone_edges >= 3, "cone_edges = " + std::to_string(p.cone_edges) +
                                   "; a friction cone needs at least 3 edges");
    require(std::isfinite(p.patch_radius) && p.patch_radius >= 0.0,
            "patch_radius = " + std::to_string(p.patch_radius) +
                "; it must be finite and >= 0 (0 for point contacts)");
    require(p.patch_radius == 0.0 || p.patch_points >= 3,
            "patch_points = " + std::to_string(p.patch_points) +
                "; a patch with patch_radius > 0 needs at least 3 points");
}

// Generator wrenches of every contact, one per row (thesis appendix A). Every generator has
// unit normal force: a contact spreading its unit normal force over its patch points is a
// convex combination of them, so the hull is the L1 GWS (total normal force 1) however finely
// the patch is sampled. Scaling the generators by 1 / patch_points instead would only shrink
// the hull, and epsilon, by that factor, and make patch and point contacts incomparable.
Wrenches generator_wrenches(const Points& contacts, const Points& normals,
                            const Eigen::Vector3d& com, double torque_scale,
                            const ForceClosureParams& p) {
    const bool patch = p.patch_radius > 0.0;
    const int per_contact = patch ? p.patch_points : 1;
    const Eigen::Index rows = contacts.rows() * per_contact * p.cone_edges;
    Wrenches W(rows, kWrenchDim);
    Eigen::Index row = 0;
    for (Eigen::Index c = 0; c < contacts.rows(); ++c) {
        const Eigen::Vector3d n = normals.row(c).transpose().normalized();
        // Any orthonormal tangent basis does: the patch ring and the cone edges are symmetric
        // about n, only their phase (and so the polyhedral approximation) depends on it.
        const Eigen::Vector3d t1 = n.unitOrthogonal();
        const Eigen::Vector3d t2 = n.cross(t1);
        for (int j = 0; j < per_contact; ++j) {
            const double a = 2.0 * kPi * j / per_contact;
            const Eigen::Vector3d point = contacts.row(c).transpose() +
                                          (patch ? p.patch_radius : 0.0) *
                                              (std::cos(a) * t1 + std::sin(a) * t2);
            const Eigen::Vector3d arm = (point - com) / torque_scale;
            for (int k = 0; k < p.cone_edges; ++k) {
                const double t = 2.0 * kPi * k / p.cone_edges;
                const Eigen::Vector3d f = -n + p.friction * (std::cos(t) * t1 + std::sin(t) * t2);
                W.row(row).head<3>() = f.transpose();
                W.row(row).tail<3>() = arm.cross(f).transpose();
                ++row;
            }
        }
    }
    return W;
}

// True when the wrenches span all 6 dimensions, the first requirement of force closure. The
// SVD of W itself resolves singular values to ~1e-16 of the largest; those of the Gram matrix
// W^T W would only be resolved to ~1e-8, too coarse for the tolerance.
bool spans_wrench_space(const Wrenches& W) {
    const Eigen::JacobiSVD<Wrenches> svd(W);
    const auto& sv = svd.singularValues();  // descending
    return sv(0) > 0.0 && sv(kWrenchDim - 1) > kRankTolerance * sv(0);
}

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
    validate(contacts, normals, center_of_mass, torque_scale, params);
    Wrenches W = generator_wrenches(contacts, normals, center_of_mass, torque_scale, params);
    // A 6D hull needs 7 affinely independent points; fewer, or wrenches in a subspace, can
    // never contain a ball around the origin.
    if (W.rows() <= kWrenchDim || !spans_wrench_space(W)) return {};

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
