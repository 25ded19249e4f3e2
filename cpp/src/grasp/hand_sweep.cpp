// Model points inside an open hand swept along its approach; see hand_sweep.hpp.
//
// This was NumPy (K x N arrays of every grasp against every point, eight passes over them):
// 4.9 s for the 4,638 grasps and ~3,000 cells of the tin can + drill model. Here each grasp
// transforms each point once and rejects it against the swept hand's bounding box before any
// exact test (docs/grasp_benchmarks.md has the time).
#include "taskgrasp/grasp/hand_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/pose.hpp"
#include "taskgrasp/core/threads.hpp"

namespace taskgrasp::grasp {
namespace {

void validate(const Points& points, const std::vector<Eigen::Matrix4d>& poses, const std::vector<double>& depths,
              const SweptHand& hand) {
    const auto require = [](bool ok, const std::string& message) {
        if (!ok) throw InvalidInput("points_in_swept_hand: " + message);
    };
    require(depths.size() == poses.size(), std::to_string(depths.size()) + " depths for " +
                                               std::to_string(poses.size()) + " poses; give one depth a pose");
    for (std::size_t k = 0; k < depths.size(); ++k) {
        require(std::isfinite(depths[k]) && depths[k] >= 0.0,
                "depth " + std::to_string(k) + " = " + std::to_string(depths[k]) + "; depths must be finite and >= 0 (m)");
        pose_from_matrix(poses[k], "points_in_swept_hand pose " + std::to_string(k));
    }
    require_finite(points, "points_in_swept_hand points");
    require(hand.link_a.size() == hand.link_b.size(), "the links need as many first ends as second ends");
    require(std::isfinite(hand.link_radius) && hand.link_radius >= 0.0 && std::isfinite(hand.wrist_radius) &&
                hand.wrist_radius >= 0.0 && (hand.palm_half.array() >= 0.0).all(),
            "radii and the palm's half-extents must be finite and >= 0 (m)");
}

// Squared distance between segments p0-p1 and a-b (Ericson, Real-Time Collision Detection
// 5.1.9, degenerate segments handled).
double segment_distance2(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
    constexpr double eps = 1e-18;
    const Eigen::Vector3d d1 = p1 - p0, d2 = b - a, r = p0 - a;
    const double aa = d1.squaredNorm(), ee = d2.squaredNorm(), f = d2.dot(r);
    double s = 0.0, t = 0.0;
    if (aa <= eps && ee <= eps) return r.squaredNorm();
    if (aa <= eps) {
        t = std::clamp(f / ee, 0.0, 1.0);
    } else {
        const double c = d1.dot(r);
        if (ee <= eps) {
            s = std::clamp(-c / aa, 0.0, 1.0);
        } else {
            const double bb = d1.dot(d2), denom = aa * ee - bb * bb;
            s = denom > eps ? std::clamp((bb * f - c * ee) / denom, 0.0, 1.0) : 0.0;
            t = (bb * s + f) / ee;
            if (t < 0.0) {
                t = 0.0;
                s = std::clamp(-c / aa, 0.0, 1.0);
            } else if (t > 1.0) {
                t = 1.0;
                s = std::clamp((bb - c) / aa, 0.0, 1.0);
            }
        }
    }
    return ((p0 + s * d1) - (a + t * d2)).squaredNorm();
}

// Bounds (in G) of the hand at G_f, before the sweep back along z.
struct Bounds {
    Eigen::Vector3d lo, hi;
};

Bounds hand_bounds(const SweptHand& h) {
    Bounds b{h.palm_center - h.palm_half, h.palm_center + h.palm_half};
    const Eigen::Vector3d wr(h.wrist_radius, h.wrist_radius, 0.0);
    b.lo = b.lo.cwiseMin(h.wrist_a.cwiseMin(h.wrist_b) - wr);
    b.hi = b.hi.cwiseMax(h.wrist_a.cwiseMax(h.wrist_b) + wr);
    const Eigen::Vector3d lr = Eigen::Vector3d::Constant(h.link_radius);
    for (std::size_t i = 0; i < h.link_a.size(); ++i) {
        b.lo = b.lo.cwiseMin(h.link_a[i].cwiseMin(h.link_b[i]) - lr);
        b.hi = b.hi.cwiseMax(h.link_a[i].cwiseMax(h.link_b[i]) + lr);
    }
    return b;
}

// Whether q (in G) lies inside the hand swept back along z by `depth`.
bool inside(const SweptHand& h, const Eigen::Vector3d& q, double depth) {
    const Eigen::Vector3d dp = (q - h.palm_center).cwiseAbs();
    if (dp.x() <= h.palm_half.x() && dp.y() <= h.palm_half.y() && q.z() >= h.palm_center.z() - h.palm_half.z() - depth &&
        q.z() <= h.palm_center.z() + h.palm_half.z())
        return true;
    const double wx = q.x() - h.wrist_a.x(), wy = q.y() - h.wrist_a.y();
    if (wx * wx + wy * wy <= h.wrist_radius * h.wrist_radius &&
        q.z() >= std::min(h.wrist_a.z(), h.wrist_b.z()) - depth && q.z() <= std::max(h.wrist_a.z(), h.wrist_b.z()))
        return true;
    const double r = h.link_radius, r2 = r * r;
    const Eigen::Vector3d q1 = q + Eigen::Vector3d(0.0, 0.0, depth);
    for (std::size_t i = 0; i < h.link_a.size(); ++i) {
        const Eigen::Vector3d& a = h.link_a[i];
        const Eigen::Vector3d& b = h.link_b[i];
        const Eigen::Vector3d lo = a.cwiseMin(b).array() - r, hi = a.cwiseMax(b).array() + r;
        if (q.x() < lo.x() || q.x() > hi.x() || q.y() < lo.y() || q.y() > hi.y() || q.z() < lo.z() - depth ||
            q.z() > hi.z())
            continue;
        if (segment_distance2(q, q1, a, b) <= r2) return true;
    }
    return false;
}

}  // namespace

std::vector<int> points_in_swept_hand(const Points& points, const std::vector<Eigen::Matrix4d>& poses,
                                      const std::vector<double>& depths, const SweptHand& hand, int threads) {
    validate(points, poses, depths, hand);
    const Bounds box = hand_bounds(hand);
    const Eigen::Index n = points.rows();
    std::vector<int> counts(poses.size(), 0);
#pragma omp parallel for schedule(dynamic, 8) num_threads(resolve_threads(threads))
    for (std::size_t k = 0; k < poses.size(); ++k) {
        const Eigen::Matrix3d Rt = poses[k].topLeftCorner<3, 3>().transpose();
        const Eigen::Vector3d t = poses[k].topRightCorner<3, 1>();
        const double d = depths[k];
        int count = 0;
        for (Eigen::Index i = 0; i < n; ++i) {
            const Eigen::Vector3d q = Rt * (points.row(i).transpose() - t);
            if (q.x() < box.lo.x() || q.x() > box.hi.x() || q.y() < box.lo.y() || q.y() > box.hi.y() ||
                q.z() < box.lo.z() - d || q.z() > box.hi.z())
                continue;
            count += inside(hand, q, d);
        }
        counts[k] = count;
    }
    return counts;
}

}  // namespace taskgrasp::grasp
