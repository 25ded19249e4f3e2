// Triangle meshes of the simulated world: the true geometry that the lidars see and that
// later stages use as ground truth.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "taskgrasp/core/point_cloud.hpp"
#include "taskgrasp/core/types.hpp"

namespace taskgrasp::sim {

/// Vertices (m) and triangles (vertex indices, counter-clockwise seen from outside, so the
/// right-hand normal of every triangle points out of the solid).
struct TriangleMesh {
    Points vertices;
    Triangles triangles;

    std::size_t num_vertices() const { return static_cast<std::size_t>(vertices.rows()); }
    std::size_t num_triangles() const { return static_cast<std::size_t>(triangles.rows()); }

    /// Throws InvalidInput (naming `what`) when there are no triangles, vertices are not
    /// finite, or an index is out of range.
    void validate(const std::string& what) const;

    /// The mesh mapped by T_A_B (this mesh is in frame B).
    TriangleMesh transformed(const Pose& T_A_B) const;
    /// Vertices multiplied by `scale` per axis (for user meshes given in other units).
    TriangleMesh scaled(const Eigen::Vector3d& scale) const;

    /// Unit outward normal of every triangle (right-hand rule), one row each.
    Points face_normals() const;
    /// Area of every triangle (m^2).
    Eigen::VectorXd face_areas() const;
    /// Enclosed volume (m^3) by the divergence theorem; positive for outward-facing meshes.
    double volume() const;
    /// Axis-aligned bounds (min, max) of the vertices.
    std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds() const;
    /// True when every undirected edge is used by exactly two triangles, once in each
    /// direction (closed, consistently oriented 2-manifold).
    bool is_watertight() const;
};

/// Concatenation of meshes (indices shifted); used for export and for union bounds.
TriangleMesh merge_meshes(const std::vector<TriangleMesh>& meshes);

/// `count` points sampled uniformly by area on the union of `meshes` (frame of the meshes),
/// with the true face normals; `part_of_point` (when not null) receives the index of the mesh
/// each point lies on. Deterministic for a seed. Throws InvalidInput for count < 0 or no area.
PointCloud sample_surface(const std::vector<TriangleMesh>& meshes, int count, std::uint64_t seed,
                          std::vector<int>* part_of_point = nullptr);

}  // namespace taskgrasp::sim
