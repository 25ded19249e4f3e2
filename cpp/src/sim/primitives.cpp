// Watertight, outward-facing primitive solids. Every builder shares vertices between faces (so
// that each undirected edge is used by exactly two triangles in opposite directions) and places
// ring vertices at angle 0 first, so that a segment count divisible by 4 puts vertices on the
// +-x and +-y extremes and the bounding box equals the analytic one.
#include "taskgrasp/sim/primitives.hpp"

#include <array>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Upper bound on ring segments: far beyond any useful smoothness, low enough that a typo
// (1e9 segments) is reported instead of exhausting memory.
constexpr int kMaxSegments = 65536;
// Icosahedron subdivision levels accepted: level 7 already has 327,680 faces.
constexpr int kMaxSubdivisions = 7;

void require_positive(double value, const char* name, const char* fn) {
    if (!(std::isfinite(value) && value > 0.0)) {
        std::ostringstream msg;
        msg << fn << ": " << name << " = " << value
            << " is not accepted; it must be a positive finite length in metres";
        throw InvalidInput(msg.str());
    }
}

void require_non_negative(double value, const char* name, const char* fn) {
    if (!(std::isfinite(value) && value >= 0.0)) {
        std::ostringstream msg;
        msg << fn << ": " << name << " = " << value
            << " is not accepted; it must be a finite length >= 0 in metres";
        throw InvalidInput(msg.str());
    }
}

void require_segments(int segments, const char* fn) {
    if (segments < 3 || segments > kMaxSegments) {
        std::ostringstream msg;
        msg << fn << ": segments = " << segments << " is not accepted; it must be in [3, "
            << kMaxSegments << "]";
        throw InvalidInput(msg.str());
    }
}

// Builds vertices and triangles incrementally.
class MeshBuilder {
   public:
    int add_vertex(const Eigen::Vector3d& p) {
        vertices_.push_back(p);
        return static_cast<int>(vertices_.size()) - 1;
    }
    void add_triangle(int a, int b, int c) { triangles_.push_back({a, b, c}); }
    const Eigen::Vector3d& vertex(int i) const { return vertices_[static_cast<std::size_t>(i)]; }

    TriangleMesh build() const {
        TriangleMesh mesh;
        mesh.vertices.resize(static_cast<Eigen::Index>(vertices_.size()), 3);
        for (std::size_t i = 0; i < vertices_.size(); ++i) {
            mesh.vertices.row(static_cast<Eigen::Index>(i)) = vertices_[i].transpose();
        }
        mesh.triangles.resize(static_cast<Eigen::Index>(triangles_.size()), 3);
        for (std::size_t i = 0; i < triangles_.size(); ++i) {
            for (int k = 0; k < 3; ++k) {
                mesh.triangles(static_cast<Eigen::Index>(i), k) = triangles_[i][k];
            }
        }
        return mesh;
    }

   private:
    std::vector<Eigen::Vector3d> vertices_;
    std::vector<std::array<int, 3>> triangles_;
};

// Frustum after validation. A ring whose two semi-axes are zero is a single apex vertex, so a
// cone has no zero-area triangles and no duplicated vertices.
TriangleMesh build_frustum(double ax0, double ay0, double ax1, double ay1, double height,
                           int segments) {
    const bool bottom_point = ax0 == 0.0;
    const bool top_point = ax1 == 0.0;
    MeshBuilder b;

    // Ring (or apex) vertex indices: ring[k] for k in [0, segments), or a single apex.
    auto make_ring = [&](double ax, double ay, double z, bool point, int* centre) {
        // The apex, or the cap centre: a cap is a fan around its centre, which keeps every cap
        // triangle well shaped (a fan from a ring vertex would make slivers).
        *centre = b.add_vertex({0.0, 0.0, z});
        std::vector<int> ring;
        if (point) return ring;
        ring.reserve(static_cast<std::size_t>(segments));
        for (int k = 0; k < segments; ++k) {
            const double angle = 2.0 * kPi * k / segments;
            ring.push_back(b.add_vertex({ax * std::cos(angle), ay * std::sin(angle), z}));
        }
        return ring;
    };
    int c0 = -1, c1 = -1;
    const std::vector<int> bottom = make_ring(ax0, ay0, 0.0, bottom_point, &c0);
    const std::vector<int> top = make_ring(ax1, ay1, height, top_point, &c1);

    for (int k = 0; k < segments; ++k) {
        const std::size_t i0 = static_cast<std::size_t>(k);
        const std::size_t i1 = static_cast<std::size_t>((k + 1) % segments);
        if (!bottom_point) b.add_triangle(c0, bottom[i1], bottom[i0]);  // faces -z
        if (!top_point) b.add_triangle(c1, top[i0], top[i1]);           // faces +z
        if (top_point) b.add_triangle(bottom[i0], bottom[i1], c1);
        if (bottom_point) b.add_triangle(c0, top[i1], top[i0]);
    }
    if (!bottom_point && !top_point) {
        // Side of the convex hull of the two parallel rings. A side plane with horizontal
        // outward direction u touches each ring at its extreme vertex or edge in direction u,
        // so walking both rings by increasing edge-normal angle (as in a Minkowski sum) and
        // joining each edge to the other ring's current vertex yields exactly the hull faces.
        // For proportional ellipses the angles coincide and every quad is planar; for others a
        // naive quad strip would be non-convex.
        auto normal_angle = [&](double ax, double ay, int k) {
            const double mid = (2.0 * k + 1.0) * kPi / segments;
            const double angle = std::atan2(ax * std::sin(mid), ay * std::cos(mid));
            return angle < 0.0 ? angle + 2.0 * kPi : angle;
        };
        int i = 0, j = 0;  // current vertex of the bottom and top ring
        while (i < segments || j < segments) {
            const bool advance_bottom =
                j == segments ||
                (i < segments && normal_angle(ax0, ay0, i) <= normal_angle(ax1, ay1, j));
            const int b0 = bottom[static_cast<std::size_t>(i % segments)];
            const int t0 = top[static_cast<std::size_t>(j % segments)];
            if (advance_bottom) {
                ++i;
                b.add_triangle(b0, bottom[static_cast<std::size_t>(i % segments)], t0);
            } else {
                ++j;
                b.add_triangle(b0, top[static_cast<std::size_t>(j % segments)], t0);
            }
        }
    }
    return b.build();
}

}  // namespace

TriangleMesh make_box(const Eigen::Vector3d& size) {
    require_positive(size.x(), "size x", "make_box");
    require_positive(size.y(), "size y", "make_box");
    require_positive(size.z(), "size z", "make_box");
    TriangleMesh mesh;
    mesh.vertices.resize(8, 3);
    // Vertex (i, j, k) has index i + 2 j + 4 k: i, j pick -/+ half size in x, y; k picks z = 0
    // or z = size z.
    for (int k = 0; k < 2; ++k) {
        for (int j = 0; j < 2; ++j) {
            for (int i = 0; i < 2; ++i) {
                mesh.vertices.row(i + 2 * j + 4 * k) << (i - 0.5) * size.x(),
                    (j - 0.5) * size.y(), k * size.z();
            }
        }
    }
    mesh.triangles.resize(12, 3);
    mesh.triangles << 0, 2, 3, 0, 3, 1,  // -z
        4, 5, 7, 4, 7, 6,                // +z
        0, 1, 5, 0, 5, 4,                // -y
        2, 6, 7, 2, 7, 3,                // +y
        0, 4, 6, 0, 6, 2,                // -x
        1, 3, 7, 1, 7, 5;                // +x
    return mesh;
}

TriangleMesh make_centered_box(const Eigen::Vector3d& size) {
    require_positive(size.x(), "size x", "make_centered_box");
    require_positive(size.y(), "size y", "make_centered_box");
    require_positive(size.z(), "size z", "make_centered_box");
    TriangleMesh mesh = make_box(size);
    mesh.vertices.col(2).array() -= 0.5 * size.z();
    return mesh;
}

TriangleMesh make_frustum(double ax0, double ay0, double ax1, double ay1, double height,
                          int segments) {
    constexpr const char* kFn = "make_frustum";
    require_non_negative(ax0, "bottom semi-axis x", kFn);
    require_non_negative(ay0, "bottom semi-axis y", kFn);
    require_non_negative(ax1, "top semi-axis x", kFn);
    require_non_negative(ay1, "top semi-axis y", kFn);
    require_positive(height, "height", kFn);
    require_segments(segments, kFn);
    // A ring is either a proper ellipse or a single apex point; a flat segment (one semi-axis
    // zero) would make zero-area faces.
    if ((ax0 == 0.0) != (ay0 == 0.0) || (ax1 == 0.0) != (ay1 == 0.0)) {
        std::ostringstream msg;
        msg << kFn << ": semi-axes bottom (" << ax0 << ", " << ay0 << "), top (" << ax1 << ", "
            << ay1 << ") are not accepted; both semi-axes of a ring must be positive, or both "
            << "zero for an apex";
        throw InvalidInput(msg.str());
    }
    if (ax0 == 0.0 && ax1 == 0.0) {
        throw InvalidInput(std::string(kFn) +
                           ": bottom and top are both points; at least one ring must have "
                           "positive semi-axes");
    }
    return build_frustum(ax0, ay0, ax1, ay1, height, segments);
}

TriangleMesh make_cylinder(double radius, double height, int segments) {
    require_positive(radius, "radius", "make_cylinder");
    require_positive(height, "height", "make_cylinder");
    require_segments(segments, "make_cylinder");
    return build_frustum(radius, radius, radius, radius, height, segments);
}

TriangleMesh make_cone(double radius, double height, int segments) {
    require_positive(radius, "radius", "make_cone");
    require_positive(height, "height", "make_cone");
    require_segments(segments, "make_cone");
    return build_frustum(radius, radius, 0.0, 0.0, height, segments);
}

TriangleMesh make_ellipsoid(const Eigen::Vector3d& semi_axes, int subdivisions) {
    constexpr const char* kFn = "make_ellipsoid";
    require_positive(semi_axes.x(), "semi-axis a", kFn);
    require_positive(semi_axes.y(), "semi-axis b", kFn);
    require_positive(semi_axes.z(), "semi-axis c", kFn);
    if (subdivisions < 0 || subdivisions > kMaxSubdivisions) {
        std::ostringstream msg;
        msg << kFn << ": subdivisions = " << subdivisions << " is not accepted; it must be in [0, "
            << kMaxSubdivisions << "]";
        throw InvalidInput(msg.str());
    }

    // Icosahedron with vertices at the poles (0, 0, +-1): the lowest point is then exactly a
    // vertex, and from level 1 on the equator is a polyline of vertices starting at 18 deg in
    // steps of 36 / 2^(level-1) deg, which includes 0 and 90 deg from level 2 on, so the mesh
    // reaches the analytic extent along x and y too.
    std::vector<Eigen::Vector3d> v;
    const double ring_z = 1.0 / std::sqrt(5.0);
    const double ring_r = 2.0 / std::sqrt(5.0);
    v.emplace_back(0.0, 0.0, 1.0);  // 0: north pole
    for (int k = 0; k < 5; ++k) {   // 1..5: upper ring
        const double angle = 2.0 * kPi * k / 5.0;
        v.emplace_back(ring_r * std::cos(angle), ring_r * std::sin(angle), ring_z);
    }
    for (int k = 0; k < 5; ++k) {  // 6..10: lower ring, offset by half a step
        const double angle = 2.0 * kPi * (k + 0.5) / 5.0;
        v.emplace_back(ring_r * std::cos(angle), ring_r * std::sin(angle), -ring_z);
    }
    v.emplace_back(0.0, 0.0, -1.0);  // 11: south pole
    std::vector<std::array<int, 3>> faces;
    for (int k = 0; k < 5; ++k) {
        const int u0 = 1 + k, u1 = 1 + (k + 1) % 5;
        const int l0 = 6 + k, l1 = 6 + (k + 1) % 5;
        faces.push_back({0, u0, u1});
        faces.push_back({u0, l0, u1});
        faces.push_back({u1, l0, l1});
        faces.push_back({11, l1, l0});
    }

    for (int level = 0; level < subdivisions; ++level) {
        // Edge midpoints are shared between the two faces of an edge, which keeps the mesh
        // watertight.
        std::map<std::pair<int, int>, int> midpoint;
        auto mid = [&](int a, int b) {
            const std::pair<int, int> key = a < b ? std::make_pair(a, b) : std::make_pair(b, a);
            const auto it = midpoint.find(key);
            if (it != midpoint.end()) return it->second;
            v.push_back((v[static_cast<std::size_t>(a)] + v[static_cast<std::size_t>(b)])
                            .normalized());
            const int index = static_cast<int>(v.size()) - 1;
            midpoint.emplace(key, index);
            return index;
        };
        std::vector<std::array<int, 3>> next;
        next.reserve(faces.size() * 4);
        for (const auto& f : faces) {
            const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
            next.push_back({f[0], ab, ca});
            next.push_back({f[1], bc, ab});
            next.push_back({f[2], ca, bc});
            next.push_back({ab, bc, ca});
        }
        faces.swap(next);
    }

    // Unit-sphere vertices mapped by diag(a, b, c) lie exactly on the ellipsoid; the affine map
    // keeps the polyhedron convex and outward. Shift by c so the south pole is at the origin.
    TriangleMesh mesh;
    mesh.vertices.resize(static_cast<Eigen::Index>(v.size()), 3);
    for (std::size_t i = 0; i < v.size(); ++i) {
        mesh.vertices.row(static_cast<Eigen::Index>(i))
            << semi_axes.x() * v[i].x(),
            semi_axes.y() * v[i].y(), semi_axes.z() * v[i].z() + semi_axes.z();
    }
    mesh.triangles.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (std::size_t i = 0; i < faces.size(); ++i) {
        for (int k = 0; k < 3; ++k) mesh.triangles(static_cast<Eigen::Index>(i), k) = faces[i][k];
    }
    return mesh;
}

TriangleMesh make_sphere(double radius, int subdivisions) {
    require_positive(radius, "radius", "make_sphere");
    return make_ellipsoid(Eigen::Vector3d::Constant(radius), subdivisions);
}

TriangleMesh make_pyramid(double base_x, double base_y, double height) {
    require_positive(base_x, "base_x", "make_pyramid");
    require_positive(base_y, "base_y", "make_pyramid");
    require_positive(height, "height", "make_pyramid");
    TriangleMesh mesh;
    mesh.vertices.resize(5, 3);
    const double hx = 0.5 * base_x, hy = 0.5 * base_y;
    mesh.vertices << -hx, -hy, 0.0,  // 0
        hx, -hy, 0.0,                // 1
        hx, hy, 0.0,                 // 2
        -hx, hy, 0.0,                // 3
        0.0, 0.0, height;            // 4: apex
    mesh.triangles.resize(6, 3);
    mesh.triangles << 0, 2, 1, 0, 3, 2,  // base, faces -z
        0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4;
    return mesh;
}

}  // namespace taskgrasp::sim
