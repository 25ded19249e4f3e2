#include "taskgrasp/registration/transform_similarity.hpp"

#include <cmath>
#include <string>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"

namespace taskgrasp::registration {

double transform_similarity(const Pose& T_estimate, const Pose& T_ideal) {
    return transform_similarity(T_estimate, T_ideal, Points::Zero(1, 3));
}

double transform_similarity(const Pose& T_estimate, const Pose& T_ideal, const Points& points) {
    const Pose A = pose_from_matrix(T_estimate.matrix(), "transform_similarity T_estimate");
    const Pose B = pose_from_matrix(T_ideal.matrix(), "transform_similarity T_ideal");
    if (points.rows() == 0) throw InvalidInput("transform_similarity: at least one point is required");
    require_finite(points, "transform_similarity points");
    double sum = 0.0;
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
        const Eigen::Vector3d p = points.row(i).transpose();
        sum += (A * p - B * p).norm();
    }
    return sum / static_cast<double>(points.rows());
}

bool registration_failed(double ts_m, double threshold_m) {
    if (std::isnan(ts_m) || ts_m < 0.0) {
        throw InvalidInput("registration_failed: TS must be a distance >= 0 m, got " + std::to_string(ts_m));
    }
    if (!(threshold_m > 0.0) || !std::isfinite(threshold_m)) {
        throw InvalidInput("registration_failed: threshold must be finite and > 0 m");
    }
    return ts_m > threshold_m;
}

}  // namespace taskgrasp::registration
