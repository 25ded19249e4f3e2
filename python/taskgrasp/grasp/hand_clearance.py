"""Whether the real, open hand fits where a grasp puts it: the SDH's palm, wrist and six finger
links at the open set-points (:func:`taskgrasp.grasp.sdh_hand.open_hand`), swept along the
straight approach G_p -> G_f, against the model's points and the table plane.

The grasp planner's gripper model (chapter 4) sees the fingers only as contact vectors with
1.5 cm of free space behind each and the wrist as a 12 cm box; the open SDH spreads its
fingertips 8 cm from the hand axis along the closing axis and 5.4 - 6.9 cm past G. On short
objects and tilted approaches those links reach into the table or through the object before the
hand closes (the top grasp of 5 of 19 library objects collided in MuJoCo,
docs/experiments/table_4_3.md; docs/grasp.md "The open hand"). The test is exact
for the swept shapes (no sampling along the approach): a capsule swept along G_z meets a point
when the point's own segment along G_z comes within the radius of the link's segment; the palm
box and the wrist cylinder, whose axes are G's, grow along G_z by the approach distance.
Frames: grasps, points and the table plane in W; m."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from taskgrasp.grasp.sdh_hand import OpenHand

__all__ = ["HandClearance", "hand_clearance"]


@dataclass(frozen=True)
class HandClearance:
    """One grasp's open-hand test: ``table_m`` the lowest point of the hand over the approach
    above the table plane (m, negative: below it; inf without a table); ``dip_m`` how far it
    comes closer to the table than the margin (m, 0: not); ``points`` the model points inside
    the swept hand; ``clear``: no dip and at most the allowed points."""

    table_m: float
    dip_m: float
    points: int
    clear: bool


def hand_clearance(grasps: Sequence, points: np.ndarray, hands: Mapping[str, OpenHand],
                   table_plane: np.ndarray | None = None, table_margin: float = 0.0,
                   max_points: int = 0, chunk: int = 64) -> list[HandClearance | None]:
    """For each grasp (``type``, ``T_W_Gf``, ``T_W_Gp`` in W, same rotation), the open hand of
    its type (``hands``; None for a type it lacks) swept from G_p to G_f: clear when its lowest
    point stays ``table_margin`` (m) above ``table_plane`` (n_x, n_y, n_z, d with n . x + d = 0,
    n up; None: no table) and at most ``max_points`` of ``points`` (N, 3) lie inside it. Give
    the points at the planner's resolution (one a voxel) so that the count does not depend on
    the sensor's density. Grasps are tested ``chunk`` at a time, vectorised over the points."""
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    plane = None if table_plane is None else np.asarray(table_plane, dtype=float)
    out: list[HandClearance | None] = [None] * len(grasps)
    by_type: dict[str, list[int]] = {}
    for i, g in enumerate(grasps):
        if g.type in hands:
            by_type.setdefault(g.type, []).append(i)
    for kind, idx in by_type.items():
        hand = hands[kind]
        for start in range(0, len(idx), chunk):
            part = idx[start:start + chunk]
            T_f = np.stack([np.asarray(grasps[i].T_W_Gf, dtype=float) for i in part])
            depth = np.linalg.norm(T_f[:, :3, 3] - np.stack([np.asarray(grasps[i].T_W_Gp, float)[:3, 3]
                                                             for i in part]), axis=1)
            inside = _count_inside(hand, P, T_f, depth) if len(P) else np.zeros(len(part), int)
            for k, i in enumerate(part):
                T_p = np.asarray(grasps[i].T_W_Gp, dtype=float)
                table = np.inf if plane is None else min(_lowest(hand, T, plane) for T in (T_f[k], T_p))
                dip = max(0.0, table_margin - float(table))
                out[i] = HandClearance(float(table), dip, int(inside[k]), bool(dip == 0.0 and inside[k] <= max_points))
    return out


def _count_inside(hand: OpenHand, P: np.ndarray, T: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """Points of P inside each grasp's swept hand (grasps T (K, 4, 4), approach depths (K,))."""
    q = (P[None, :, :] - T[:, None, :3, 3]) @ T[:, :3, :3]  # (K, M, 3) in G
    d = depth[:, None]
    hit = np.zeros(q.shape[:2], dtype=bool)
    # The palm box and the wrist cylinder have G's axes: sweeping grows them back along z.
    c, half = hand.palm_center, np.abs(hand.palm_rotation) @ hand.palm_half  # the box in G
    z = q[..., 2]
    hit |= (np.all(np.abs(q[..., :2] - c[:2]) <= half[:2], axis=-1) & (z >= c[2] - half[2] - d) & (z <= c[2] + half[2]))
    w0, w1 = hand.wrist_ends
    radial = np.hypot(q[..., 0] - w0[0], q[..., 1] - w0[1])
    hit |= (radial <= hand.wrist_radius) & (z >= min(w0[2], w1[2]) - d) & (z <= max(w0[2], w1[2]))
    # A link (segment a-b) swept back along z meets q when q's segment forward along z, from q
    # to q + depth z, comes within the link's radius of a-b. Only points in the link's swept
    # bounding box are measured.
    r = hand.link_radius
    for a, b in hand.links:
        lo, hi = np.minimum(a, b) - r, np.maximum(a, b) + r
        box = np.all((q[..., :2] >= lo[:2]) & (q[..., :2] <= hi[:2]), axis=-1) & (z >= lo[2] - d) & (z <= hi[2])
        box &= ~hit
        k, m = np.nonzero(box)
        if len(k):
            p0 = q[k, m]
            p1 = p0 + np.column_stack([np.zeros(len(k)), np.zeros(len(k)), depth[k]])
            hit[k, m] = _segment_distance(p0, p1, a, b) <= r
    return hit.sum(axis=1)


def _lowest(hand: OpenHand, T: np.ndarray, plane: np.ndarray) -> float:
    """Lowest signed height (m) of the hand at pose T (G in W) above ``plane``."""
    n, d = plane[:3] / np.linalg.norm(plane[:3]), plane[3] / np.linalg.norm(plane[:3])
    R, t = T[:3, :3], T[:3, 3]
    up = R.T @ n  # the plane's normal in G
    h = lambda p: p @ up + (t @ n + d)  # noqa: E731 - height above the plane of points in G
    links = float(h(hand.links.reshape(-1, 3)).min()) - hand.link_radius
    palm = float(h(hand.palm_center)) - float(np.abs(hand.palm_rotation.T @ up) @ hand.palm_half)
    axis = hand.wrist_ends[1] - hand.wrist_ends[0]
    a = float(abs(axis @ up) / np.linalg.norm(axis))
    wrist = float(h(hand.wrist_ends.mean(axis=0))) - a * np.linalg.norm(axis) / 2 - hand.wrist_radius * np.sqrt(
        max(0.0, 1.0 - a * a))
    return min(links, palm, wrist)


def _segment_distance(p0: np.ndarray, p1: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (M,) between segments p0[i]-p1[i] and a-b (Ericson, Real-Time Collision
    Detection 5.1.9, vectorised over i; degenerate segments handled)."""
    d1, d2 = p1 - p0, b - a
    r = p0 - a
    aa, ee = np.einsum("ij,ij->i", d1, d1), float(d2 @ d2)
    f = r @ d2
    eps = 1e-18
    if ee <= eps:  # the link is a point
        s = np.where(aa > eps, np.clip(-np.einsum("ij,ij->i", d1, r) / np.maximum(aa, eps), 0, 1), 0.0)
        return np.linalg.norm(p0 + s[:, None] * d1 - a, axis=1)
    c = np.einsum("ij,ij->i", d1, r)
    bb = d1 @ d2
    denom = aa * ee - bb * bb
    s = np.where(denom > eps, np.clip((bb * f - c * ee) / np.where(denom > eps, denom, 1.0), 0, 1), 0.0)
    s = np.where(aa > eps, s, 0.0)
    t = (bb * s + f) / ee
    t_c = np.clip(t, 0, 1)
    s = np.where(t < 0, np.where(aa > eps, np.clip(-c / np.maximum(aa, eps), 0, 1), 0.0), s)
    s = np.where(t > 1, np.where(aa > eps, np.clip((bb - c) / np.maximum(aa, eps), 0, 1), 0.0), s)
    return np.linalg.norm(p0 + s[:, None] * d1 - (a + t_c[:, None] * d2), axis=1)
