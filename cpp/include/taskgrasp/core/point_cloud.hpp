// A point cloud with optional per-point normals, the value that flows between modules.
#pragma once

#include <cstddef>
#include <string>

#include "taskgrasp/core/types.hpp"

namespace taskgrasp {

/// Points (m) and, optionally, unit normals, in one frame that the owner names (usually W).
/// `normals` is either empty (0 rows) or has as many rows as `points`.
struct PointCloud {
    Points points;
    Points normals;

    PointCloud() = default;
    explicit PointCloud(Points p) : points(std::move(p)) {}
    PointCloud(Points p, Points n) : points(std::move(p)), normals(std::move(n)) {}

    std::size_t size() const { return static_cast<std::size_t>(points.rows()); }
    bool empty() const { return points.rows() == 0; }
    bool has_normals() const { return normals.rows() > 0; }

    /// Throws InvalidInput (message names `what`) when the cloud is empty (unless allowed),
    /// has non-finite points, a normals array of the wrong size, or normals that are not unit
    /// length within 1e-3 (or required but missing).
    void validate(const std::string& what, bool require_normals = false,
                  bool allow_empty = false) const;

    /// The cloud mapped by T_A_B (this cloud is in frame B; the result is in frame A).
    PointCloud transformed(const Pose& T_A_B) const;

    /// Rows `indices` of this cloud (points and normals).
    PointCloud select(const std::vector<int>& indices) const;
};

}  // namespace taskgrasp
