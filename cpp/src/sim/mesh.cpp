// TriangleMesh geometry (normals, areas, volume, watertightness) and area-uniform surface
// sampling, the ground truth that the simulated sensors and the evaluation compare against.
#include "taskgrasp/sim/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/random.hpp"

namespace taskgrasp::sim {
namespace {

// Stream of derive_seed() used by sample_surface, so that other consumers of the same user seed
// draw independent numbers.
constexpr std::uint64_t kSampleSurfaceStream = 0x53616D706C655355ULL;  // "SampleSU"

// Number of uniform draws per sampled point: face choice and two barycentric coordinates.
constexpr std::uint64_t kDrawsPerPoint = 3;

Eigen::Vector3d vertex(const TriangleMesh& mesh, int index) {
    return mesh.vertices.row(index).transpose();
}

// Twice the area vector of triangle `t` (right-hand rule), without normalisation.
Eigen::Vector3d area_vector(const TriangleMesh& mesh, Eigen::Index t) {
    const Eigen::Vector3d a = vertex(mesh, mesh.triangles(t, 0));
    const Eigen::Vector3d b = vertex(mesh, mesh.triangles(t, 1));
    const Eigen::Vector3d c = vertex(mesh, mesh.triangles(t, 2));
    return (b - a).cross(c - a);
}

std::string prefix(const std::string& what) { return what.empty() ? "mesh" : what; }

}  // namespace

void TriangleMesh::validate(const std::string& what) const {
    const std::string name = prefix(what);
    if (triangles.rows() == 0) {
        throw InvalidInput(name + ": mesh has no triangles; a mesh needs at least one triangle");
    }
    for (Eigen::Index i = 0; i < vertices.rows(); ++i) {
        if (!vertices.row(i).allFinite()) {
            std::ostringstream msg;
            msg << name << ": vertex " << i << " = (" << vertices(i, 0) << ", " << vertices(i, 1)
                << ", " << vertices(i, 2) << ") is not finite; vertex coordinates must be finite "
                << "metres";
            throw InvalidInput(msg.str());
        }
    }
    const Eigen::Index n = vertices.rows();
    for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
        for (int k = 0; k < 3; ++k) {
            const int index = triangles(t, k);
            if (index < 0 || index >= n) {
                std::ostringstream msg;
                msg << name << ": triangle " << t << " refers to vertex " << index
                    << " but the mesh has " << n << " vertices; indices must be in [0, " << n
                    << ")";
                throw InvalidInput(msg.str());
            }
        }
    }
}

TriangleMesh TriangleMesh::transformed(const Pose& T_A_B) const {
    if (!T_A_B.matrix().allFinite()) {
        throw InvalidInput(
            "TriangleMesh::transformed: the pose has non-finite entries; a finite rigid "
            "transform is required");
    }
    TriangleMesh out;
    // Row-major points: p_A^T = p_B^T R^T + t^T for every row at once.
    out.vertices = (vertices * T_A_B.linear().transpose()).rowwise() +
                   T_A_B.translation().transpose();
    out.triangles = triangles;
    // A reflection (det < 0, not a rigid motion but representable in an Isometry3d) would
    // turn the mesh inside out; keep the triangles facing outward.
    if (T_A_B.linear().determinant() < 0.0) {
        out.triangles.col(1).swap(out.triangles.col(2));
    }
    return out;
}

TriangleMesh TriangleMesh::scaled(const Eigen::Vector3d& scale) const {
    if (!scale.allFinite() || (scale.array() == 0.0).any()) {
        std::ostringstream msg;
        msg << "TriangleMesh::scaled: scale (" << scale.x() << ", " << scale.y() << ", "
            << scale.z() << ") is not accepted; every factor must be finite and non-zero";
        throw InvalidInput(msg.str());
    }
    TriangleMesh out;
    out.vertices = vertices * scale.asDiagonal();
    out.triangles = triangles;
    // A negative product of factors mirrors the mesh; swapping two corners keeps it outward.
    if (scale.prod() < 0.0) {
        out.triangles.col(1).swap(out.triangles.col(2));
    }
    return out;
}

Points TriangleMesh::face_normals() const {
    Points normals(triangles.rows(), 3);
    for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
        const Eigen::Vector3d n = area_vector(*this, t);
        const double length = n.norm();
        // A degenerate (zero-area) triangle has no direction; report a zero row rather than
        // NaN so that callers can detect it with a norm test.
        if (length > 0.0) {
            normals.row(t) = (n / length).transpose();
        } else {
            normals.row(t).setZero();
        }
    }
    return normals;
}

Eigen::VectorXd TriangleMesh::face_areas() const {
    Eigen::VectorXd areas(triangles.rows());
    for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
        areas(t) = 0.5 * area_vector(*this, t).norm();
    }
    return areas;
}

double TriangleMesh::volume() const {
    if (vertices.rows() == 0) return 0.0;
    // Tetrahedra are taken from the first vertex instead of the frame origin: the sum is the
    // same for a closed mesh, but it does not lose digits for a mesh far from the origin.
    const Eigen::Vector3d o = vertex(*this, 0);
    double six_volume = 0.0;
    for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
        const Eigen::Vector3d a = vertex(*this, triangles(t, 0)) - o;
        const Eigen::Vector3d b = vertex(*this, triangles(t, 1)) - o;
        const Eigen::Vector3d c = vertex(*this, triangles(t, 2)) - o;
        six_volume += a.dot(b.cross(c));
    }
    return six_volume / 6.0;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> TriangleMesh::bounds() const {
    if (vertices.rows() == 0) {
        throw InvalidInput(
            "TriangleMesh::bounds: mesh has no vertices; bounds need at least one vertex");
    }
    return {vertices.colwise().minCoeff().transpose(), vertices.colwise().maxCoeff().transpose()};
}

bool TriangleMesh::is_watertight() const {
    if (triangles.rows() == 0) return false;
    const Eigen::Index n = vertices.rows();
    // Directed edges encoded as one 64-bit key each; sorting them lets us find duplicates and
    // reverse edges without a hash map.
    auto key = [](int from, int to) {
        return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(from)) << 32) |
               static_cast<std::uint32_t>(to);
    };
    std::vector<std::uint64_t> edges;
    edges.reserve(static_cast<std::size_t>(triangles.rows()) * 3);
    for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
        const int a = triangles(t, 0), b = triangles(t, 1), c = triangles(t, 2);
        if (a < 0 || b < 0 || c < 0 || a >= n || b >= n || c >= n) return false;
        if (a == b || b == c || c == a) return false;
        edges.push_back(key(a, b));
        edges.push_back(key(b, c));
        edges.push_back(key(c, a));
    }
    std::sort(edges.begin(), edges.end());
    // A directed edge used twice means two triangles disagree on orientation or a third
    // triangle shares the edge: either way the surface is not an oriented 2-manifold.
    if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) return false;
    for (const std::uint64_t e : edges) {
        const int from = static_cast<int>(e >> 32);
        const int to = static_cast<int>(e & 0xFFFFFFFFULL);
        if (!std::binary_search(edges.begin(), edges.end(), key(to, from))) return false;
    }
    return true;
}

TriangleMesh merge_meshes(const std::vector<TriangleMesh>& meshes) {
    Eigen::Index num_vertices = 0, num_triangles = 0;
    for (const TriangleMesh& m : meshes) {
        num_vertices += m.vertices.rows();
        num_triangles += m.triangles.rows();
    }
    TriangleMesh out;
    out.vertices.resize(num_vertices, 3);
    out.triangles.resize(num_triangles, 3);
    Eigen::Index v = 0, t = 0;
    for (const TriangleMesh& m : meshes) {
        out.vertices.middleRows(v, m.vertices.rows()) = m.vertices;
        out.triangles.middleRows(t, m.triangles.rows()) =
            m.triangles.array() + static_cast<int>(v);
        v += m.vertices.rows();
        t += m.triangles.rows();
    }
    return out;
}

PointCloud sample_surface(const std::vector<TriangleMesh>& meshes, int count, std::uint64_t seed,
                          std::vector<int>* part_of_point) {
    if (count < 0) {
        throw InvalidInput("sample_surface: count = " + std::to_string(count) +
                           " is not accepted; the number of points must be >= 0");
    }
    // One cumulative-area table over the faces of every mesh, so a single draw picks a face of
    // the union with probability proportional to its area.
    std::vector<double> cumulative;
    std::vector<std::pair<int, Eigen::Index>> face_of_entry;  // (mesh, triangle)
    std::vector<Points> normals(meshes.size());
    double total = 0.0;
    for (std::size_t m = 0; m < meshes.size(); ++m) {
        const TriangleMesh& mesh = meshes[m];
        // An empty mesh in the list has no area to sample: it is skipped rather than refused.
        if (mesh.triangles.rows() == 0 && mesh.vertices.rows() == 0) continue;
        mesh.validate("sample_surface: mesh " + std::to_string(m));
        normals[m] = mesh.face_normals();
        const Eigen::VectorXd areas = mesh.face_areas();
        for (Eigen::Index t = 0; t < areas.size(); ++t) {
            if (!(areas(t) > 0.0)) continue;  // degenerate faces cannot be hit
            total += areas(t);
            cumulative.push_back(total);
            face_of_entry.emplace_back(static_cast<int>(m), t);
        }
    }
    if (!(total > 0.0) || !std::isfinite(total)) {
        throw InvalidInput(
            "sample_surface: the meshes have no surface area; at least one non-degenerate "
            "triangle is required");
    }

    PointCloud cloud(Points(count, 3), Points(count, 3));
    if (part_of_point != nullptr) part_of_point->assign(static_cast<std::size_t>(count), -1);
    const std::uint64_t stream = derive_seed(seed, kSampleSurfaceStream);
    for (int i = 0; i < count; ++i) {
        // Counter-based draws: point i depends only on (seed, i), never on earlier points.
        const std::uint64_t c = kDrawsPerPoint * static_cast<std::uint64_t>(i);
        const double target = uniform01(stream, c) * total;
        auto it = std::upper_bound(cumulative.begin(), cumulative.end(), target);
        if (it == cumulative.end()) --it;  // target rounded up to the total
        const auto& [m, t] = face_of_entry[static_cast<std::size_t>(it - cumulative.begin())];
        const TriangleMesh& mesh = meshes[static_cast<std::size_t>(m)];
        const Eigen::Vector3d a = vertex(mesh, mesh.triangles(t, 0));
        const Eigen::Vector3d b = vertex(mesh, mesh.triangles(t, 1));
        const Eigen::Vector3d p = vertex(mesh, mesh.triangles(t, 2));
        // Uniform point in a triangle (Osada et al. 2002): the square root makes the density
        // constant over the area instead of crowding towards vertex a.
        const double r1 = std::sqrt(uniform01(stream, c + 1));
        const double r2 = uniform01(stream, c + 2);
        const Eigen::Vector3d point = (1.0 - r1) * a + r1 * (1.0 - r2) * b + r1 * r2 * p;
        cloud.points.row(i) = point.transpose();
        cloud.normals.row(i) = normals[static_cast<std::size_t>(m)].row(t);
        if (part_of_point != nullptr) (*part_of_point)[static_cast<std::size_t>(i)] = m;
    }
    return cloud;
}

}  // namespace taskgrasp::sim
