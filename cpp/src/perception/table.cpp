#include "taskgrasp/perception/table.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "pcl_conversions.hpp"
#include "taskgrasp/core/error.hpp"

namespace taskgrasp::perception {
namespace {

void check(const TableParams& p) {
    if (!(p.distance_threshold > 0.0) || !std::isfinite(p.distance_threshold)) {
        throw InvalidInput("segment_table_plane: distance_threshold must be finite and > 0 (m)");
    }
    if (p.max_iterations < 1) {
        throw InvalidInput("segment_table_plane: max_iterations must be >= 1");
    }
    if (!p.up.allFinite() || p.up.norm() < 1e-9) {
        throw InvalidInput("segment_table_plane: `up` must be a finite non-zero vector");
    }
    if (!(p.max_tilt >= 0.0 && p.max_tilt < M_PI / 2)) {
        throw InvalidInput("segment_table_plane: max_tilt must be in [0, pi/2) rad");
    }
    if (!(p.max_height > p.min_height)) {
        throw InvalidInput("segment_table_plane: max_height must exceed min_height");
    }
}

// Least-squares plane through `idx` (smallest-eigenvalue direction of the scatter matrix).
Eigen::Vector4d fit_plane(const Points& P, const std::vector<int>& idx, const Eigen::Vector3d& up) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i : idx) mean += P.row(i).transpose();
    mean /= static_cast<double>(idx.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (int i : idx) {
        const Eigen::Vector3d d = P.row(i).transpose() - mean;
        C += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
    Eigen::Vector3d n = eig.eigenvectors().col(0).normalized();
    if (n.dot(up) < 0.0) n = -n;
    return Eigen::Vector4d(n.x(), n.y(), n.z(), -n.dot(mean));
}

}  // namespace

TableSegmentation segment_table_plane(const PointCloud& cloud, const TableParams& params) {
    cloud.validate("segment_table_plane");
    check(params);
    if (cloud.size() < 3) {
        throw InvalidInput("segment_table_plane: " + std::to_string(cloud.size()) +
                           " points; at least 3 are needed for a plane");
    }
    const Eigen::Vector3d up = params.up.normalized();

    // PCL's RANSAC draws from a generator with a fixed seed; presenting the points in an order
    // drawn from our seed makes the samples (and so the result) a function of params.seed.
    std::vector<int> order(cloud.size());
    std::iota(order.begin(), order.end(), 0);
    std::mt19937_64 rng(params.seed);
    std::shuffle(order.begin(), order.end(), rng);
    const PointCloud shuffled = cloud.select(order);

    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(false);  // refined below on all inliers, in double
    seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setAxis(up.cast<float>());
    seg.setEpsAngle(params.max_tilt);
    seg.setDistanceThreshold(params.distance_threshold);
    seg.setMaxIterations(params.max_iterations);
    seg.setInputCloud(detail::to_pcl_xyz(shuffled));
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coefficients;
    seg.segment(inliers, coefficients);
    if (inliers.indices.size() < 3) {
        throw Error("segment_table_plane: no plane within " + std::to_string(params.max_tilt) +
                    " rad of `up` was found among " + std::to_string(cloud.size()) + " points");
    }

    TableSegmentation result;
    std::vector<int> original;
    original.reserve(inliers.indices.size());
    for (int i : inliers.indices) original.push_back(order[static_cast<std::size_t>(i)]);
    // Refine: least squares on the inliers, re-select the inliers around the new plane, repeat.
    // One pass keeps part of RANSAC's tilt, because the band truncates the noise of the far
    // edge asymmetrically; each pass shrinks that bias, so iterate until the plane settles.
    Eigen::Vector4d plane = fit_plane(cloud.points, original, up);
    for (int pass = 0; pass < 20; ++pass) {
        std::vector<int> band;
        for (Eigen::Index i = 0; i < cloud.points.rows(); ++i) {
            const double dist = plane.head<3>().dot(cloud.points.row(i).transpose()) + plane.w();
            if (std::abs(dist) <= params.distance_threshold) band.push_back(static_cast<int>(i));
        }
        if (band.size() < 3) break;
        const Eigen::Vector4d next = fit_plane(cloud.points, band, up);
        const double change = (next - plane).cwiseAbs().maxCoeff();
        plane = next;
        if (change < 1e-7) break;
    }
    // Final inlier set and the points above, against the returned plane.
    for (Eigen::Index i = 0; i < cloud.points.rows(); ++i) {
        const double dist = plane.head<3>().dot(cloud.points.row(i).transpose()) + plane.w();
        if (std::abs(dist) <= params.distance_threshold) {
            result.inliers.push_back(static_cast<int>(i));
        } else if (dist > params.distance_threshold + params.min_height &&
                   dist <= params.max_height) {
            result.above_indices.push_back(static_cast<int>(i));
        }
    }
    result.plane = plane;
    result.above = cloud.select(result.above_indices);
    return result;
}

}  // namespace taskgrasp::perception
