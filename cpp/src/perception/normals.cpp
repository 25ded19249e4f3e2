#include "taskgrasp/perception/normals.hpp"

#include <pcl/features/normal_3d_omp.h>

#include "pcl_conversions.hpp"
#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/threads.hpp"

namespace taskgrasp::perception {

NormalEstimation estimate_normals(const PointCloud& cloud, const Points& viewpoints, int k,
                                  int threads) {
    cloud.validate("estimate_normals");
    if (k < 3) {
        throw InvalidInput("estimate_normals: k = " + std::to_string(k) +
                           "; at least 3 neighbours define a plane");
    }
    if (viewpoints.rows() != 1 && viewpoints.rows() != cloud.points.rows()) {
        throw InvalidInput("estimate_normals: " + std::to_string(viewpoints.rows()) +
                           " viewpoints for " + std::to_string(cloud.size()) +
                           " points; give one viewpoint or one per point");
    }
    require_finite(viewpoints, "estimate_normals viewpoints");

    const auto input = detail::to_pcl_xyz(cloud);
    pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimator(
        static_cast<unsigned>(resolve_threads(threads)));
    estimator.setInputCloud(input);
    estimator.setKSearch(std::min<int>(k, static_cast<int>(cloud.size())));
    pcl::PointCloud<pcl::Normal> normals;
    estimator.compute(normals);

    NormalEstimation result;
    std::vector<Eigen::Vector3d> n_out;
    for (std::size_t i = 0; i < normals.size(); ++i) {
        Eigen::Vector3d n = normals[i].getNormalVector3fMap().cast<double>();
        if (!n.allFinite() || n.norm() < 0.5) {
            ++result.dropped;
            continue;
        }
        n.normalize();
        const auto row = static_cast<Eigen::Index>(viewpoints.rows() == 1 ? 0 : i);
        const Eigen::Vector3d to_sensor =
            viewpoints.row(row).transpose() - cloud.points.row(static_cast<Eigen::Index>(i)).transpose();
        if (n.dot(to_sensor) < 0.0) n = -n;
        result.kept_indices.push_back(static_cast<int>(i));
        n_out.push_back(n);
    }
    result.cloud = PointCloud(cloud.select(result.kept_indices).points);
    result.cloud.normals.resize(static_cast<Eigen::Index>(n_out.size()), 3);
    for (std::size_t j = 0; j < n_out.size(); ++j) {
        result.cloud.normals.row(static_cast<Eigen::Index>(j)) = n_out[j].transpose();
    }
    return result;
}

}  // namespace taskgrasp::perception
