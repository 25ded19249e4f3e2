#include "taskgrasp/perception/nearest_neighbors.hpp"

#include <pcl/kdtree/kdtree_flann.h>

#include "pcl_conversions.hpp"
#include "taskgrasp/core/error.hpp"

namespace taskgrasp::perception {

struct NearestNeighbors::Impl {
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    std::size_t n = 0;
};

NearestNeighbors::NearestNeighbors(const Points& points) : impl_(std::make_unique<Impl>()) {
    if (points.rows() == 0) throw InvalidInput("nearest-neighbour search needs at least one point");
    if (!points.allFinite()) throw InvalidInput("nearest-neighbour points must be finite");
    impl_->tree.setInputCloud(detail::to_pcl_xyz(PointCloud(points)));
    impl_->n = static_cast<std::size_t>(points.rows());
}

NearestNeighbors::~NearestNeighbors() = default;
NearestNeighbors::NearestNeighbors(NearestNeighbors&&) noexcept = default;
NearestNeighbors& NearestNeighbors::operator=(NearestNeighbors&&) noexcept = default;

std::size_t NearestNeighbors::size() const { return impl_->n; }

namespace {
pcl::PointXYZ to_point(const Eigen::Vector3d& q) {
    if (!q.allFinite()) throw InvalidInput("nearest-neighbour query must be finite");
    return {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
}
}  // namespace

int NearestNeighbors::nearest(const Eigen::Vector3d& query, double* squared_distance) const {
    std::vector<int> idx(1);
    std::vector<float> d2(1);
    impl_->tree.nearestKSearch(to_point(query), 1, idx, d2);
    if (squared_distance) *squared_distance = d2[0];
    return idx[0];
}

std::vector<int> NearestNeighbors::nearest_k(const Eigen::Vector3d& query, int k) const {
    if (k < 1) throw InvalidInput("k must be >= 1");
    std::vector<int> idx;
    std::vector<float> d2;
    impl_->tree.nearestKSearch(to_point(query), std::min<int>(k, static_cast<int>(impl_->n)), idx, d2);
    return idx;
}

std::vector<int> NearestNeighbors::within(const Eigen::Vector3d& query, double radius) const {
    if (!(radius > 0.0)) throw InvalidInput("search radius must be > 0 m");
    std::vector<int> idx;
    std::vector<float> d2;
    impl_->tree.radiusSearch(to_point(query), radius, idx, d2);
    return idx;
}

}  // namespace taskgrasp::perception
