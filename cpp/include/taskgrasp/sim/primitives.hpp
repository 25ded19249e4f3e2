// Watertight, outward-facing primitive solids. Each is built in its own frame with the origin
// at the centre of its bottom face (z = 0 is the bottom, +z up) unless stated otherwise, so that
// an object placed at the origin of a table-top frame rests on the table.
#pragma once

#include "taskgrasp/sim/mesh.hpp"

namespace taskgrasp::sim {

/// Box of size (sx, sy, sz) m, bottom face centred on the origin.
TriangleMesh make_box(const Eigen::Vector3d& size);
/// Box of size `size` centred on the origin (for obstacles, walls and the floor).
TriangleMesh make_centered_box(const Eigen::Vector3d& size);
/// Circular or elliptic frustum: bottom semi-axes (ax0, ay0) at z = 0, top (ax1, ay1) at z = h.
/// A top of zero gives a cone apex; equal radii give a (elliptic) cylinder. `segments` >= 3.
TriangleMesh make_frustum(double ax0, double ay0, double ax1, double ay1, double height,
                          int segments);
/// Cylinder of radius r (m) and height h (m) along z.
TriangleMesh make_cylinder(double radius, double height, int segments);
/// Cone of base radius r and height h, apex on +z.
TriangleMesh make_cone(double radius, double height, int segments);
/// Ellipsoid with semi-axes (a, b, c), its lowest point at the origin; a sphere when equal.
/// `subdivisions` of an icosahedron (0 gives 20 faces, each level 4x).
TriangleMesh make_ellipsoid(const Eigen::Vector3d& semi_axes, int subdivisions);
/// Sphere of radius r (m), lowest point at the origin.
TriangleMesh make_sphere(double radius, int subdivisions);
/// Pyramid with rectangular base (bx, by) at z = 0 and apex at height h.
TriangleMesh make_pyramid(double base_x, double base_y, double height);

}  // namespace taskgrasp::sim
