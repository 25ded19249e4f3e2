#include "taskgrasp/perception/clusters.hpp"

#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <limits>

#include "pcl_conversions.hpp"
#include "taskgrasp/core/error.hpp"

namespace taskgrasp::perception {

std::vector<int> euclidean_cluster_labels(const PointCloud& cloud, double tolerance_m) {
    cloud.validate("clustered cloud");
    if (!(tolerance_m > 0.0)) throw InvalidInput("cluster tolerance must be > 0 m");
    auto pcl_cloud = detail::to_pcl_xyz(cloud);
    auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    tree->setInputCloud(pcl_cloud);
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(tolerance_m);
    ec.setMinClusterSize(1);
    ec.setMaxClusterSize(std::numeric_limits<int>::max());
    ec.setSearchMethod(tree);
    ec.setInputCloud(pcl_cloud);
    std::vector<pcl::PointIndices> clusters;
    ec.extract(clusters);  // sorted by decreasing size
    std::vector<int> labels(cloud.size(), -1);
    for (std::size_t c = 0; c < clusters.size(); ++c) {
        for (int i : clusters[c].indices) labels[static_cast<std::size_t>(i)] = static_cast<int>(c);
    }
    return labels;
}

}  // namespace taskgrasp::perception
