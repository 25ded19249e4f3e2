#include "taskgrasp/core/pose.hpp"

#include <cmath>
#include <sstream>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp {

Pose pose_from_matrix(const Eigen::Matrix4d& T, const std::string& what, double tolerance) {
    if (!T.allFinite()) {
        throw InvalidInput(what + ": pose has non-finite entries; a 4x4 rigid transform is " +
                           "expected");
    }
    const Eigen::RowVector4d last = T.row(3);
    if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > tolerance) {
        std::ostringstream msg;
        msg << what << ": last row of the pose is (" << last << "), expected (0 0 0 1)";
        throw InvalidInput(msg.str());
    }
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    const double ortho_error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    const double det = R.determinant();
    if (ortho_error > tolerance || std::abs(det - 1.0) > tolerance) {
        std::ostringstream msg;
        msg << what << ": rotation block is not a rotation (max |R^T R - I| = " << ortho_error
            << ", det = " << det << "); a rigid transform with det +1 is expected (tolerance "
            << tolerance << ")";
        throw InvalidInput(msg.str());
    }
    Pose pose = Pose::Identity();
    pose.matrix() = T;
    return pose;
}

Pose pose_from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
    Pose pose = Pose::Identity();
    pose.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
    pose.translation() = xyz;
    return pose;
}

Pose view_frame(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W) {
    if (!eye_W.allFinite() || !target_W.allFinite()) {
        throw InvalidInput("view_frame: eye and target must be finite points (m)");
    }
    const Eigen::Vector3d d = target_W - eye_W;
    if (d.norm() < 1e-9) {
        throw InvalidInput("view_frame: eye and target coincide; the view direction is undefined");
    }
    const Eigen::Vector3d x = d.normalized();
    Eigen::Vector3d y = x.cross(Eigen::Vector3d::UnitZ());
    if (y.norm() < 1e-6) {
        throw InvalidInput(
            "view_frame: the view direction is parallel to z_W, so y = x cross z_W is undefined; "
            "use a view that is not straight up or down");
    }
    y.normalize();
    const Eigen::Vector3d z = x.cross(y).normalized();
    Pose pose = Pose::Identity();
    pose.linear().col(0) = x;
    pose.linear().col(1) = y;
    pose.linear().col(2) = z;
    pose.translation() = eye_W;
    return pose;
}

Pose view_pose_around(const Eigen::Vector3d& center_W, double azimuth, double elevation,
                      double distance) {
    if (!center_W.allFinite() || !std::isfinite(azimuth) || !std::isfinite(elevation) ||
        !std::isfinite(distance)) {
        throw InvalidInput("view_pose_around: centre, azimuth, elevation and distance must be finite");
    }
    if (!(distance > 0.0)) {
        throw InvalidInput("view_pose_around: distance must be > 0 m, got " + std::to_string(distance));
    }
    if (!(std::abs(elevation) < M_PI / 2)) {
        throw InvalidInput("view_pose_around: elevation must be in (-90, 90) deg, got " +
                           std::to_string(elevation * 180.0 / M_PI) +
                           " deg: the view frame of thesis 3.3 is undefined straight up or down");
    }
    const Eigen::Vector3d offset(std::cos(elevation) * std::cos(azimuth),
                                 std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
    return view_frame(center_W + distance * offset, center_W);
}

void require_finite(const Points& P, const std::string& what) {
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
        if (!P.row(i).allFinite()) {
            throw InvalidInput(what + ": row " + std::to_string(i) +
                               " is not finite (NaN or inf); only finite values are accepted");
        }
    }
}

}  // namespace taskgrasp
