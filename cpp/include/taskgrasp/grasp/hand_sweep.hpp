// Model points inside an open hand swept along its approach (the open-hand test of
// python/taskgrasp/grasp/hand_clearance.py; docs/grasp.md "The open hand").
//
// The hand is given as collision shapes in the grasp frame G: a palm box, a wrist cylinder and
// finger links as capsules. Swept from the pre-grasp G_p back along G's z by the approach depth
// to G_f, each shape covers exactly: the box and the cylinder (whose axes are G's) grow back
// along z by the depth; a capsule (segment a-b, radius r) swept along z meets a point q exactly
// when q's own segment forward along z, from q to q + depth z, comes within r of a-b.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "taskgrasp/core/types.hpp"

namespace taskgrasp::grasp {

/// An open hand in G (m).
struct SweptHand {
    Eigen::Vector3d palm_center = Eigen::Vector3d::Zero();
    Eigen::Vector3d palm_half = Eigen::Vector3d::Zero();  ///< half-extents of the palm box, along G's axes
    Eigen::Vector3d wrist_a = Eigen::Vector3d::Zero();    ///< the wrist cylinder's end centres, on a line along G_z
    Eigen::Vector3d wrist_b = Eigen::Vector3d::Zero();
    double wrist_radius = 0.0;
    std::vector<Eigen::Vector3d> link_a, link_b;          ///< the links' segment ends, one pair a link
    double link_radius = 0.0;
};

/// For each grasp k, the number of `points` (N x 3, W, m) inside `hand` at pose G_f =
/// `poses[k]` (T_W_G, rigid) swept back along G_z by `depths[k]` (m, >= 0: the distance G_p ->
/// G_f). Points on a shape's surface count as inside. Runs on `threads` threads (0: all);
/// the result does not depend on their number. Throws InvalidInput for a depth count other
/// than the pose count, a negative or non-finite depth, non-finite points, a non-rigid pose,
/// mismatched link ends, or a negative radius.
std::vector<int> points_in_swept_hand(const Points& points, const std::vector<Eigen::Matrix4d>& poses,
                                      const std::vector<double>& depths, const SweptHand& hand, int threads = 0);

}  // namespace taskgrasp::grasp
