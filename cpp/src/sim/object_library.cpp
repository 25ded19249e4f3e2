// The preset objects of DESIGN.md's object library, each a list of convex primitive parts in the
// object frame O (origin at the bottom centre of the bounding box, +z up, resting on z = 0).
//
// Dimensions (x by y by z, cm; the bounding box of the parts as built):
//   Given by the thesis:
//     tin_can          cylinder d 10.5, h 22.0                        10.5 x 10.5 x 22.0
//     drill            battery pack + slanted handle + horizontal     19.0 x  6.5 x 22.0
//                      motor body + chuck along +x (+ trigger)
//     softball         sphere d 9.7                                    9.7 x  9.7 x  9.7
//     baseball         sphere d 7.3                                    7.3 x  7.3 x  7.3
//   Choices of this project (the thesis shows them but gives no size):
//     box              9 x 6 x 15 cuboid                               9.0 x  6.0 x 15.0
//     cone             base d 11, h 20                                11.0 x 11.0 x 20.0
//     pyramid          square base 10 x 10, h 15                      10.0 x 10.0 x 15.0
//     spray_bottle     body d 9 h 16.5, shoulder, neck, trigger head   9.0 x  9.0 x 26.0
//                      with a nozzle along +x
//     banana           6 frustum segments along a horizontal arc of  ~17.9 x ~6.5 x ~3.8
//                      radius 11 cm over 100 deg (arc length 19.2),
//                      max thickness 3.8, lying on the table
//   Approximations of the YCB objects (real sizes, rounded):
//     orange           ellipsoid 7.3 x 7.3 x 6.9                       7.3 x  7.3 x  6.9
//     pear             ellipsoid bottom d 6.6 + narrower ellipsoid     6.6 x  6.6 x 10.0
//                      top + stem
//     tuna_can         cylinder d 8.5, h 3.3                           8.5 x  8.5 x  3.3
//     tomato_soup_can  cylinder d 6.6, h 10.1                          6.6 x  6.6 x 10.1
//     chips_can        cylinder d 7.5, h 25.0                          7.5 x  7.5 x 25.0
//     cracker_box      cuboid                                         16.0 x  6.0 x 21.0
//     sugar_box        cuboid                                          9.0 x  3.8 x 17.5
//     mustard_bottle   elliptic body 9.5 x 5.8 + shoulder + cap +      9.5 x  5.8 x 19.0
//                      nozzle
//     bleach_cleanser  elliptic body 10 x 6.8 + shoulder, neck, cap   10.0 x  6.8 x 25.0
//     window_cleaner   elliptic body 9 x 6 + shoulder, neck, trigger  11.0 x  6.0 x 27.0
//                      head with trigger and a nozzle along +x
// Parts may overlap or touch; each part alone is closed, convex and outward-facing.
#include "taskgrasp/sim/object_library.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/sim/primitives.hpp"

namespace taskgrasp::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Ring segments of round parts: 48 keeps the chord error of a 5 cm radius below 0.11 mm and,
// being divisible by 4, puts ring vertices on the +-x/+-y extremes (exact bounding boxes).
constexpr int kSegments = 48;
// Icosphere level of round parts: 1280 faces, edges of about 8 mm on a 10 cm sphere.
constexpr int kSphereLevel = 3;

using Parts = std::vector<TriangleMesh>;

double deg(double degrees) { return degrees * kPi / 180.0; }

Pose translation(double x, double y, double z) {
    Pose T = Pose::Identity();
    T.translation() = Eigen::Vector3d(x, y, z);
    return T;
}

// Part frame whose +z axis is the world +x axis (for horizontal bodies built along z).
Pose along_x(double x, double y, double z) {
    Pose T = translation(x, y, z);
    T.linear() = Eigen::AngleAxisd(kPi / 2.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    return T;
}

// Rotation taking +z onto the unit vector d (shortest arc). Written out instead of
// Quaterniond::FromTwoVectors, whose SVD branch for opposite vectors trips GCC 12's
// maybe-uninitialized warning inside Eigen.
Eigen::Matrix3d rotation_z_to(const Eigen::Vector3d& d) {
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d axis = z.cross(d);
    const double s = axis.norm();
    if (s < 1e-12) {
        // d is +z or -z: identity, or a half turn about x.
        return d.z() > 0.0 ? Eigen::Matrix3d::Identity()
                           : Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    }
    return Eigen::AngleAxisd(std::atan2(s, z.dot(d)), axis / s).toRotationMatrix();
}

TriangleMesh elliptic_cylinder(double ax, double ay, double height) {
    return make_frustum(ax, ay, ax, ay, height, kSegments);
}

// Elliptic frustum whose top ellipse is the bottom one scaled by `ratio`: proportional ellipses
// keep every side quad planar, so the part is exactly convex.
TriangleMesh tapered(double ax, double ay, double ratio, double height) {
    return make_frustum(ax, ay, ratio * ax, ratio * ay, height, kSegments);
}

Parts tin_can() { return {make_cylinder(0.0525, 0.22, kSegments)}; }

Parts box() { return {make_box({0.09, 0.06, 0.15})}; }

Parts cone() { return {make_cone(0.055, 0.20, kSegments)}; }

Parts pyramid() { return {make_pyramid(0.10, 0.10, 0.15)}; }

Parts spray_bottle() {
    // Round body, conical shoulder, neck, and a trigger-sprayer head whose nozzle points along
    // +x; the head stays inside the body's footprint so the bottle is 9 cm across.
    return {
        make_cylinder(0.045, 0.165, kSegments),
        make_frustum(0.045, 0.045, 0.016, 0.016, 0.03, kSegments).transformed(
            translation(0.0, 0.0, 0.165)),
        make_cylinder(0.014, 0.02, kSegments).transformed(translation(0.0, 0.0, 0.195)),
        make_box({0.055, 0.03, 0.045}).transformed(translation(0.0075, 0.0, 0.215)),
        make_cylinder(0.006, 0.01, kSegments).transformed(along_x(0.035, 0.0, 0.245)),
    };
}

Parts drill() {
    // Pistol drill with the chuck along +x: battery pack on the table, a grip slanted 15 deg
    // (bottom towards the back), a horizontal motor body on top and the chuck in front. The
    // battery pack sets the width (6.5 cm), motor + chuck the length (19 cm) and the top of the
    // motor body the height (22 cm).
    constexpr double kMotorRadius = 0.0275;
    constexpr double kAxisZ = 0.22 - kMotorRadius;
    Pose grip = translation(-0.015, 0.0, 0.11);
    grip.linear() = Eigen::AngleAxisd(deg(15.0), Eigen::Vector3d::UnitY()).toRotationMatrix();
    return {
        make_box({0.115, 0.065, 0.055}).transformed(translation(-0.015, 0.0, 0.0)),
        make_centered_box({0.045, 0.038, 0.13}).transformed(grip),
        make_cylinder(kMotorRadius, 0.135, kSegments).transformed(along_x(-0.075, 0.0, kAxisZ)),
        make_frustum(0.019, 0.019, 0.012, 0.012, 0.055, kSegments)
            .transformed(along_x(0.06, 0.0, kAxisZ)),
        make_centered_box({0.012, 0.014, 0.035}).transformed(translation(0.024, 0.0, 0.15)),
    };
}

Parts banana() {
    // Six frustums along a horizontal arc (radius 11 cm, 100 deg, arc length 19.2 cm), lying on
    // the table: each node's axis height equals its radius, so every segment rests on z = 0 and
    // the thinner ends are slanted down to the table. Where the arc bends, each segment is
    // lengthened by r tan(bend / 2) so that neighbours overlap instead of leaving a wedge gap on
    // the outside of the bend.
    constexpr int kNodes = 7;
    constexpr double kArcRadius = 0.11;
    const double arc = deg(100.0);
    const double radius[kNodes] = {0.006, 0.014, 0.018, 0.019, 0.018, 0.015, 0.009};
    std::vector<Eigen::Vector3d> node(kNodes);
    for (int i = 0; i < kNodes; ++i) {
        const double phi = -0.5 * arc + arc * i / (kNodes - 1);
        node[static_cast<std::size_t>(i)] = {kArcRadius * std::sin(phi),
                                             kArcRadius * (1.0 - std::cos(phi)), radius[i]};
    }
    auto direction = [&](int i) {
        return (node[static_cast<std::size_t>(i + 1)] - node[static_cast<std::size_t>(i)])
            .normalized();
    };
    // Extension at node i (0 at the two ends).
    auto extension = [&](int i) {
        if (i == 0 || i == kNodes - 1) return 0.0;
        const double cos_bend = std::clamp(direction(i - 1).dot(direction(i)), -1.0, 1.0);
        return radius[i] * std::tan(0.5 * std::acos(cos_bend));
    };
    Parts parts;
    for (int i = 0; i + 1 < kNodes; ++i) {
        const Eigen::Vector3d d = direction(i);
        const double e0 = extension(i), e1 = extension(i + 1);
        const double length =
            (node[static_cast<std::size_t>(i + 1)] - node[static_cast<std::size_t>(i)]).norm();
        Pose T = Pose::Identity();
        T.linear() = rotation_z_to(d);
        T.translation() = node[static_cast<std::size_t>(i)] - e0 * d;
        parts.push_back(make_frustum(radius[i], radius[i], radius[i + 1], radius[i + 1],
                                     length + e0 + e1, kSegments)
                            .transformed(T));
    }
    return parts;
}

Parts softball() { return {make_sphere(0.0485, kSphereLevel)}; }

Parts baseball() { return {make_sphere(0.0365, kSphereLevel)}; }

Parts orange() { return {make_ellipsoid({0.0365, 0.0365, 0.0345}, kSphereLevel)}; }

Parts pear() {
    // Round bottom (d 6.6 cm), a narrower upper bulb overlapping it, and a short stem: 10 cm.
    return {
        make_ellipsoid({0.033, 0.033, 0.034}, kSphereLevel),
        make_ellipsoid({0.0215, 0.0215, 0.031}, kSphereLevel)
            .transformed(translation(0.0, 0.0, 0.03)),
        make_cylinder(0.0035, 0.012, kSegments).transformed(translation(0.0, 0.0, 0.088)),
    };
}

Parts tuna_can() { return {make_cylinder(0.0425, 0.033, kSegments)}; }

Parts tomato_soup_can() { return {make_cylinder(0.033, 0.101, kSegments)}; }

Parts chips_can() { return {make_cylinder(0.0375, 0.25, kSegments)}; }

Parts cracker_box() { return {make_box({0.16, 0.06, 0.21})}; }

Parts sugar_box() { return {make_box({0.09, 0.038, 0.175})}; }

Parts mustard_bottle() {
    // Elliptic body, tapered shoulder, cap and conical nozzle.
    return {
        elliptic_cylinder(0.0475, 0.029, 0.145),
        tapered(0.0475, 0.029, 0.42, 0.02).transformed(translation(0.0, 0.0, 0.145)),
        make_cylinder(0.0115, 0.012, kSegments).transformed(translation(0.0, 0.0, 0.165)),
        make_frustum(0.0095, 0.0095, 0.004, 0.004, 0.013, kSegments)
            .transformed(translation(0.0, 0.0, 0.177)),
    };
}

Parts bleach_cleanser() {
    // Elliptic body, tapered shoulder, neck and a wider cap.
    return {
        elliptic_cylinder(0.05, 0.034, 0.18),
        tapered(0.05, 0.034, 0.46, 0.03).transformed(translation(0.0, 0.0, 0.18)),
        make_cylinder(0.015, 0.015, kSegments).transformed(translation(0.0, 0.0, 0.21)),
        make_cylinder(0.017, 0.025, kSegments).transformed(translation(0.0, 0.0, 0.225)),
    };
}

Parts window_cleaner() {
    // Elliptic body, shoulder and neck under a trigger-sprayer head: the head reaches forward
    // (+x) past the body with its nozzle, and the trigger hangs below the front of the head.
    return {
        elliptic_cylinder(0.045, 0.03, 0.175),
        tapered(0.045, 0.03, 0.4333, 0.025).transformed(translation(0.0, 0.0, 0.175)),
        make_cylinder(0.014, 0.02, kSegments).transformed(translation(0.0, 0.0, 0.2)),
        make_box({0.07, 0.03, 0.05}).transformed(translation(0.01, 0.0, 0.22)),
        make_frustum(0.008, 0.008, 0.006, 0.006, 0.02, kSegments)
            .transformed(along_x(0.045, 0.0, 0.245)),
        make_box({0.012, 0.015, 0.03}).transformed(translation(0.036, 0.0, 0.19)),
    };
}

using Builder = Parts (*)();

const std::vector<std::pair<std::string, Builder>>& registry() {
    static const std::vector<std::pair<std::string, Builder>> table = {
        {"tin_can", tin_can},
        {"box", box},
        {"cone", cone},
        {"pyramid", pyramid},
        {"spray_bottle", spray_bottle},
        {"drill", drill},
        {"banana", banana},
        {"softball", softball},
        {"baseball", baseball},
        {"orange", orange},
        {"pear", pear},
        {"tuna_can", tuna_can},
        {"tomato_soup_can", tomato_soup_can},
        {"chips_can", chips_can},
        {"cracker_box", cracker_box},
        {"sugar_box", sugar_box},
        {"mustard_bottle", mustard_bottle},
        {"bleach_cleanser", bleach_cleanser},
        {"window_cleaner", window_cleaner},
    };
    return table;
}

// Moves the parts so that their joint bounding box is centred on x = y = 0 with its bottom on
// z = 0, and records the box extent: the dimensions are measured, never typed in twice.
ObjectModel finish(const std::string& name, Parts parts) {
    const auto [lo, hi] = merge_meshes(parts).bounds();
    const Eigen::Vector3d shift(-0.5 * (lo.x() + hi.x()), -0.5 * (lo.y() + hi.y()), -lo.z());
    ObjectModel model;
    model.name = name;
    model.parts.reserve(parts.size());
    for (TriangleMesh& part : parts) {
        part.vertices.rowwise() += shift.transpose();
        model.parts.push_back(std::move(part));
    }
    const auto [lo_o, hi_o] = merge_meshes(model.parts).bounds();
    model.dimensions = hi_o - lo_o;
    return model;
}

}  // namespace

const std::vector<std::string>& library_object_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> out;
        for (const auto& entry : registry()) out.push_back(entry.first);
        return out;
    }();
    return names;
}

ObjectModel make_library_object(const std::string& name) {
    for (const auto& [known, build] : registry()) {
        if (known == name) return finish(name, build());
    }
    std::string known_names;
    for (const std::string& n : library_object_names()) {
        known_names += (known_names.empty() ? "" : ", ") + n;
    }
    throw UnknownName("make_library_object: unknown object '" + name +
                      "'; known objects: " + known_names);
}

}  // namespace taskgrasp::sim
