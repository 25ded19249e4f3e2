#include "taskgrasp/core/point_cloud.hpp"

#include <cmath>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"

namespace taskgrasp {

namespace {
// Normals are stored unit length; this tolerance absorbs float32 round trips through files.
constexpr double kUnitTolerance = 1e-3;
}  // namespace

void PointCloud::validate(const std::string& what, bool require_normals, bool allow_empty) const {
    if (empty() && !allow_empty) {
        throw InvalidInput(what + ": the point cloud is empty; at least one point is required");
    }
    require_finite(points, what + " points");
    if (require_normals && !has_normals()) {
        throw InvalidInput(what + ": the point cloud has no normals; normals are required "
                                  "(estimate them with perception.estimate_normals)");
    }
    if (has_normals()) {
        if (normals.rows() != points.rows()) {
            throw InvalidInput(what + ": " + std::to_string(normals.rows()) + " normals for " +
                               std::to_string(points.rows()) +
                               " points; one normal per point is required");
        }
        require_finite(normals, what + " normals");
        for (Eigen::Index i = 0; i < normals.rows(); ++i) {
            const double n = normals.row(i).norm();
            if (std::abs(n - 1.0) > kUnitTolerance) {
                throw InvalidInput(what + ": normal " + std::to_string(i) + " has length " +
                                   std::to_string(n) + "; unit normals are required");
            }
        }
    }
}

PointCloud PointCloud::transformed(const Pose& T_A_B) const {
    PointCloud out;
    out.points = (points * T_A_B.linear().transpose()).rowwise() + T_A_B.translation().transpose();
    if (has_normals()) out.normals = normals * T_A_B.linear().transpose();
    return out;
}

PointCloud PointCloud::select(const std::vector<int>& indices) const {
    PointCloud out;
    out.points.resize(static_cast<Eigen::Index>(indices.size()), 3);
    if (has_normals()) out.normals.resize(static_cast<Eigen::Index>(indices.size()), 3);
    for (std::size_t k = 0; k < indices.size(); ++k) {
        const int i = indices[k];
        if (i < 0 || i >= points.rows()) {
            throw InvalidInput("PointCloud::select: index " + std::to_string(i) +
                               " is out of range [0, " + std::to_string(points.rows()) + ")");
        }
        out.points.row(static_cast<Eigen::Index>(k)) = points.row(i);
        if (has_normals()) out.normals.row(static_cast<Eigen::Index>(k)) = normals.row(i);
    }
    return out;
}

}  // namespace taskgrasp
