// Conversions between taskgrasp::PointCloud (double, row-major) and PCL clouds (float).
// Private to the perception module so that no public header includes PCL.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "taskgrasp/core/point_cloud.hpp"

namespace taskgrasp::perception::detail {

inline pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl_xyz(const PointCloud& cloud) {
    auto out = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    out->resize(cloud.size());
    for (Eigen::Index i = 0; i < cloud.points.rows(); ++i) {
        (*out)[static_cast<std::size_t>(i)].getVector3fMap() = cloud.points.row(i).cast<float>();
    }
    return out;
}

inline pcl::PointCloud<pcl::PointNormal>::Ptr to_pcl_normal(const PointCloud& cloud) {
    auto out = pcl::make_shared<pcl::PointCloud<pcl::PointNormal>>();
    out->resize(cloud.size());
    for (Eigen::Index i = 0; i < cloud.points.rows(); ++i) {
        auto& p = (*out)[static_cast<std::size_t>(i)];
        p.getVector3fMap() = cloud.points.row(i).cast<float>();
        if (cloud.has_normals()) {
            p.getNormalVector3fMap() = cloud.normals.row(i).cast<float>();
        } else {
            p.getNormalVector3fMap().setZero();
        }
        p.curvature = 0.0f;
    }
    return out;
}

}  // namespace taskgrasp::perception::detail
