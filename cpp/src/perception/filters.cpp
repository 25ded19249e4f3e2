#include "taskgrasp/perception/filters.hpp"

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <cmath>
#include <limits>

#include "pcl_conversions.hpp"
#include "taskgrasp/core/error.hpp"

namespace taskgrasp::perception {

PointCloud voxel_downsample(const PointCloud& cloud, double leaf_m) {
    cloud.validate("voxel_downsample");
    if (!(leaf_m > 0.0 && leaf_m <= 10.0)) {
        throw InvalidInput("voxel_downsample: leaf size " + std::to_string(leaf_m) +
                           " m; accepted: 0 < leaf <= 10 m");
    }
    // PCL silently returns the input unchanged when its 32-bit voxel index would overflow;
    // refuse explicitly instead so that nothing passes through unfiltered unnoticed.
    const Eigen::Vector3d extent = cloud.points.colwise().maxCoeff() - cloud.points.colwise().minCoeff();
    const double cells = (std::floor(extent.x() / leaf_m) + 1) * (std::floor(extent.y() / leaf_m) + 1) *
                         (std::floor(extent.z() / leaf_m) + 1);
    if (cells > static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
        throw ResourceLimit("voxel_downsample: a " + std::to_string(leaf_m) +
                            " m leaf over this cloud's extent needs " + std::to_string(cells) +
                            " voxels, more than 2^31; use a larger leaf or crop the cloud");
    }
    const auto input = detail::to_pcl_normal(cloud);
    pcl::VoxelGrid<pcl::PointNormal> grid;
    grid.setInputCloud(input);
    const float leaf = static_cast<float>(leaf_m);
    grid.setLeafSize(leaf, leaf, leaf);
    grid.setDownsampleAllData(true);  // average the normals too
    pcl::PointCloud<pcl::PointNormal> output;
    grid.filter(output);

    PointCloud out;
    out.points.resize(static_cast<Eigen::Index>(output.size()), 3);
    if (cloud.has_normals()) out.normals.resize(out.points.rows(), 3);
    std::vector<Eigen::Index> cancelled;
    for (std::size_t k = 0; k < output.size(); ++k) {
        const auto row = static_cast<Eigen::Index>(k);
        out.points.row(row) = output[k].getVector3fMap().cast<double>().transpose();
        if (!cloud.has_normals()) continue;
        // The sum of unit normals points along the side most of the voxel's points face.
        const Eigen::Vector3d n = output[k].getNormalVector3fMap().cast<double>();
        if (n.norm() > 1e-6) {
            out.normals.row(row) = n.normalized().transpose();
        } else {
            cancelled.push_back(row);
        }
    }
    if (!cancelled.empty()) {
        // Equal and opposite normals in one voxel (two sides of a thin part) cancel: take the
        // normal of the input point nearest to the voxel's centroid instead.
        pcl::KdTreeFLANN<pcl::PointNormal> tree;
        tree.setInputCloud(input);
        pcl::Indices nearest(1);
        std::vector<float> sq_dist(1);
        for (const Eigen::Index row : cancelled) {
            tree.nearestKSearch(output[static_cast<std::size_t>(row)], 1, nearest, sq_dist);
            out.normals.row(row) = cloud.normals.row(nearest[0]);
        }
    }
    return out;
}

OutlierRemoval remove_statistical_outliers(const PointCloud& cloud, int k, double std_multiplier) {
    cloud.validate("remove_statistical_outliers");
    if (k < 1) throw InvalidInput("remove_statistical_outliers: k = " + std::to_string(k) +
                                  "; at least 1 neighbour is required");
    if (!(std_multiplier > 0.0) || !std::isfinite(std_multiplier)) {
        throw InvalidInput("remove_statistical_outliers: std multiplier must be finite and > 0");
    }
    OutlierRemoval result;
    if (cloud.size() <= static_cast<std::size_t>(k)) {
        // Too few points for the statistic: keep all rather than judge on fewer than k neighbours.
        result.kept = cloud;
        result.kept_indices.resize(cloud.size());
        for (std::size_t i = 0; i < cloud.size(); ++i) result.kept_indices[i] = static_cast<int>(i);
        return result;
    }
    const auto input = detail::to_pcl_xyz(cloud);
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(input);
    sor.setMeanK(k);
    sor.setStddevMulThresh(std_multiplier);
    pcl::Indices kept;
    sor.filter(kept);
    result.kept_indices.assign(kept.begin(), kept.end());
    result.kept = cloud.select(result.kept_indices);
    result.removed = cloud.size() - result.kept_indices.size();
    return result;
}

PointCloud crop_box(const PointCloud& cloud, const Pose& T_W_O, const Eigen::Vector3d& size_m) {
    cloud.validate("crop_box", false, /*allow_empty=*/true);
    if (!(size_m.array() > 0.0).all() || !size_m.allFinite()) {
        throw InvalidInput("crop_box: box size must be finite and positive (m)");
    }
    const Pose T_O_W = T_W_O.inverse();
    const Eigen::Vector3d half = 0.5 * size_m;
    std::vector<int> inside;
    for (Eigen::Index i = 0; i < cloud.points.rows(); ++i) {
        const Eigen::Vector3d p_O = T_O_W * Eigen::Vector3d(cloud.points.row(i).transpose());
        if ((p_O.cwiseAbs().array() <= half.array()).all()) inside.push_back(static_cast<int>(i));
    }
    return cloud.select(inside);
}

}  // namespace taskgrasp::perception
