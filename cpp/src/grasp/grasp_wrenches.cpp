// The generator wrenches of finger contacts (thesis appendix A); see grasp_wrenches.hpp.
#include "grasp_wrenches.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <string>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"

namespace taskgrasp::grasp::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Smallest singular value of the wrench matrix, relative to the largest, below which the
// wrenches are taken to span fewer than 6 dimensions. Catching this before Qhull keeps nearly
// flat hulls (whose facets Qhull may report with offsets near rounding noise) out of the result.
constexpr double kRankTolerance = 1e-10;

}  // namespace

void validate_contacts(const Points& contacts, const Points& normals, const Eigen::Vector3d& com,
                       double torque_scale, const ForceClosureParams& p, const char* who) {
    const auto require = [who](bool ok, const std::string& message) {
        if (!ok) throw InvalidInput(std::string(who) + ": " + message);
    };
    require(contacts.rows() >= 1, "no contacts; give at least one contact point");
    require(normals.rows() == contacts.rows(),
            std::to_string(normals.rows()) + " normals for " + std::to_string(contacts.rows()) +
                " contacts; give one normal per contact");
    require_finite(contacts, std::string(who) + " contacts");
    require_finite(normals, std::string(who) + " normals");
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

}  // namespace taskgrasp::grasp::detail
