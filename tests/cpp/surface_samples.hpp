// Test clouds sampled on simple surfaces with exact normals, shared by the registration tests.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "taskgrasp/core/point_cloud.hpp"
#include "taskgrasp/core/random.hpp"

namespace taskgrasp::testing_clouds {

// Points sampled uniformly on the six faces of an axis-aligned box [0, size] with outward
// normals (about `per_m2` points per square metre). `faces` selects faces by bit 2 * axis + side
// (side 1 = the face at size[axis]).
inline PointCloud box_surface(const Eigen::Vector3d& size, double per_m2, std::uint64_t seed, int faces = 0x3f) {
    std::vector<Eigen::Vector3d> pts, nrm;
    std::uint64_t draw = 0;
    for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const int count = static_cast<int>(per_m2 * size[u] * size[v]);
        for (int side = 0; side < 2; ++side) {
            if (!(faces & (1 << (2 * axis + side)))) continue;
            for (int k = 0; k < count; ++k) {
                Eigen::Vector3d p, n = Eigen::Vector3d::Zero();
                p[axis] = side * size[axis];
                p[u] = size[u] * uniform01(seed, draw++);
                p[v] = size[v] * uniform01(seed, draw++);
                n[axis] = side ? 1.0 : -1.0;
                pts.push_back(p);
                nrm.push_back(n);
            }
        }
    }
    PointCloud c;
    c.points.resize(static_cast<Eigen::Index>(pts.size()), 3);
    c.normals.resize(c.points.rows(), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        c.points.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
        c.normals.row(static_cast<Eigen::Index>(i)) = nrm[i].transpose();
    }
    return c;
}

}  // namespace taskgrasp::testing_clouds
