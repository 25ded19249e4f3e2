// The preset objects of DESIGN.md's object library, built from convex primitive parts with their
// true dimensions. Every part is a closed convex mesh (physics uses them as convex pieces).
#pragma once

#include <string>
#include <vector>

#include "taskgrasp/sim/mesh.hpp"

namespace taskgrasp::sim {

/// One library object in its own frame O: origin at the centre of the bottom of its bounding
/// box, +z up, standing upright on the plane z = 0.
struct ObjectModel {
    std::string name;
    std::vector<TriangleMesh> parts;  ///< convex, watertight, outward-facing parts (frame O)
    Eigen::Vector3d dimensions;       ///< bounding-box extent along x, y, z of O (m)
};

/// Names of every library object, in a stable order.
const std::vector<std::string>& library_object_names();

/// The library object `name`. Throws UnknownName listing the known names.
ObjectModel make_library_object(const std::string& name);

}  // namespace taskgrasp::sim
