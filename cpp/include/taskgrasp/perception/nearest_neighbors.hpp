// A k-d tree over a fixed set of points (PCL's FLANN k-d tree behind a PCL-free header).
#pragma once

#include <memory>
#include <vector>

#include "taskgrasp/core/types.hpp"

namespace taskgrasp::perception {

/// Nearest-neighbour queries over `points` (m, any frame; queries in the same frame). Queries
/// are const and may run from several threads at once. Distances are computed in float by
/// FLANN, so they are exact to about 1e-7 relative.
class NearestNeighbors {
   public:
    /// Throws InvalidInput for an empty set or non-finite points.
    explicit NearestNeighbors(const Points& points);
    ~NearestNeighbors();
    NearestNeighbors(NearestNeighbors&&) noexcept;
    NearestNeighbors& operator=(NearestNeighbors&&) noexcept;

    std::size_t size() const;
    /// Index of the point nearest `query`, and its squared distance (m^2) when not null.
    int nearest(const Eigen::Vector3d& query, double* squared_distance = nullptr) const;
    /// Indices of the `k` nearest points, nearest first (fewer when the set is smaller).
    std::vector<int> nearest_k(const Eigen::Vector3d& query, int k) const;
    /// Indices of every point within `radius` (m) of `query`, in no particular order.
    std::vector<int> within(const Eigen::Vector3d& query, double radius) const;

   private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace taskgrasp::perception
