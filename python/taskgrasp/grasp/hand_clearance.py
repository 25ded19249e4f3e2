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

from taskgrasp import _core
from taskgrasp.grasp.sdh_hand import OpenHand

__all__ = ["HandClearance", "hand_clearance"]


@dataclass(frozen=True)
class HandClearance:
    """One grasp's open-hand test: ``table_m`` the lowest point of the hand over the approach
    above the table plane (m, negative: below it; inf without a table); ``dip_m`` how far it
    comes closer to the table than the margin (m, 0: not); ``points`` the model points inside
    the swept hand; ``unknown`` the never-observed cells inside it (0 when none were given);
    ``clear``: no dip and at most the allowed points, and at most as many unknown cells."""

    table_m: float
    dip_m: float
    points: int
    clear: bool
    unknown: int = 0


def hand_clearance(grasps: Sequence, points: np.ndarray, hands: Mapping[str, OpenHand],
                   table_plane: np.ndarray | None = None, table_margin: float = 0.0,
                   max_points: int = 0, chunk: int = 1024,
                   unknown: np.ndarray | None = None) -> list[HandClearance | None]:
    """For each grasp (``type``, ``T_W_Gf``, ``T_W_Gp`` in W, same rotation), the open hand of
    its type (``hands``; None for a type it lacks) swept from G_p to G_f: clear when its lowest
    point stays ``table_margin`` (m) above ``table_plane`` (n_x, n_y, n_z, d with n . x + d = 0,
    n up; None: no table) and at most ``max_points`` of ``points`` (N, 3) lie inside it. Give
    the points at the planner's resolution (one a voxel) so that the count does not depend on
    the sensor's density. ``unknown`` (M, 3): centres of space never observed (the object map's
    unknown and frontier cells, at the same resolution), counted the same way: the thesis
    treats unseen space as obstacle (2.5.1, 2.7), and an unseen part of the object can be where the
    open hand passes. Grasps are tested ``chunk`` at a time."""
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    U = np.zeros((0, 3)) if unknown is None else np.asarray(unknown, dtype=float).reshape(-1, 3)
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
            T_p = np.stack([np.asarray(grasps[i].T_W_Gp, dtype=float) for i in part])
            depth = np.linalg.norm(T_f[:, :3, 3] - T_p[:, :3, 3], axis=1)
            inside = _count_inside(hand, P, T_f, depth) if len(P) else np.zeros(len(part), int)
            unseen = _count_inside(hand, U, T_f, depth) if len(U) else np.zeros(len(part), int)
            table = (np.full(len(part), np.inf) if plane is None
                     else np.minimum(_lowest(hand, T_f, plane), _lowest(hand, T_p, plane)))
            for k, i in enumerate(part):
                dip = max(0.0, table_margin - float(table[k]))
                out[i] = HandClearance(float(table[k]), dip, int(inside[k]),
                                       bool(dip == 0.0 and inside[k] <= max_points and unseen[k] <= max_points),
                                       int(unseen[k]))
    return out


def _count_inside(hand: OpenHand, P: np.ndarray, T: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """Points of P inside each grasp's swept hand (grasps T (K, 4, 4), approach depths (K,)),
    by the C++ core (grasp/hand_sweep.hpp: the same shapes and exact sweep)."""
    return np.asarray(_core.points_in_swept_hand(P, list(T), list(map(float, depth)), _swept(hand)), dtype=int)


def _swept(hand: OpenHand) -> "_core.SweptHand":
    s = _core.SweptHand()
    # The palm box has G's axes once bounded: the rotated box's extent along them.
    s.palm_center, s.palm_half = hand.palm_center, np.abs(hand.palm_rotation) @ hand.palm_half
    s.wrist_a, s.wrist_b = hand.wrist_ends[0], hand.wrist_ends[1]
    s.wrist_radius = float(hand.wrist_radius)
    s.link_a, s.link_b = [a for a, _ in hand.links], [b for _, b in hand.links]
    s.link_radius = float(hand.link_radius)
    return s


def _lowest(hand: OpenHand, T: np.ndarray, plane: np.ndarray) -> np.ndarray:
    """Lowest signed height (m) of the hand above ``plane`` at each pose T (K, 4, 4), G in W."""
    n, d = plane[:3] / np.linalg.norm(plane[:3]), plane[3] / np.linalg.norm(plane[:3])
    R, t = T[:, :3, :3], T[:, :3, 3]
    up = np.einsum("kji,j->ki", R, n)  # the plane's normal in each G: R^T n
    base = t @ n + d                   # height of each G's origin
    links = (hand.links.reshape(-1, 3) @ up.T).min(axis=0) + base - hand.link_radius
    palm = up @ hand.palm_center + base - np.abs(up @ hand.palm_rotation) @ hand.palm_half
    axis = hand.wrist_ends[1] - hand.wrist_ends[0]
    length = float(np.linalg.norm(axis))
    a = np.abs(up @ axis) / length
    wrist = (up @ hand.wrist_ends.mean(axis=0) + base - a * length / 2
             - hand.wrist_radius * np.sqrt(np.maximum(0.0, 1.0 - a * a)))
    return np.minimum(np.minimum(links, palm), wrist)
