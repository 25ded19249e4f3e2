"""Whether every pad of the real hand lands on the observed surface (``mission.pad_types``,
``pad_radius``, ``pad_min_points``).

The thesis's lateral type is one opposed pair of contacts at the grasp centre G. The SDH closes
its thumb against two fingers side by side, ``physics.hand.finger_knuckle[1]`` (3.3 cm) either
side of G along G's x. At the object's top or an edge one of the two can be off the object: the
grasp planner's contact voxels (1.5 cm) do not see it, and in MuJoCo those lifts slipped (the
tin can 2.8 cm below its top, a box 3 mm below its top; docs/mission.md). This test looks at the
model's points themselves: for each pad, the points on its side of G (along the closing axis
G_y, within the hand's opening) whose offsets along G's x and z are within ``radius`` of the
pad's line. Frames: grasps and points in W (the model's frame), m."""

from __future__ import annotations

from typing import Sequence

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["pad_lines", "pads_supported"]


def pad_lines(finger_offset: float) -> tuple[tuple[float, float], ...]:
    """(x in G, side along G_y) of the thumb and the two fingers of a hand whose fingers stand
    ``finger_offset`` m either side of the thumb's line: the thumb at x 0 closing from -y, the
    fingers at x +-offset closing from +y (G_y points from the thumb to the fingers)."""
    return ((0.0, -1.0), (float(finger_offset), 1.0), (-float(finger_offset), 1.0))


def pads_supported(grasps: Sequence, points: np.ndarray, finger_offset: float, radius: float,
                   min_points: int, opening: float = 0.08) -> list[bool]:
    """For each grasp (``T_W_Gf``), whether every pad of :func:`pad_lines` has at least
    ``min_points`` of ``points`` (N, 3) within ``radius`` of its line (|x - x_pad|, |z| <
    radius) on its side of G, no farther than ``opening`` from G along the closing axis.
    ``min_points`` 0 accepts every grasp."""
    if min_points <= 0 or not len(grasps):
        return [True] * len(grasps)
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    if not len(P):
        return [False] * len(grasps)
    tree = cKDTree(P)
    reach = float(np.hypot(np.hypot(abs(finger_offset) + radius, radius), opening))
    lines = pad_lines(finger_offset)
    out = []
    for g in grasps:
        T = np.asarray(g.T_W_Gf, dtype=float)
        near = tree.query_ball_point(T[:3, 3], reach)
        q = (P[near] - T[:3, 3]) @ T[:3, :3]  # the points in G
        ok = True
        for x, side in lines:
            on = ((np.abs(q[:, 0] - x) < radius) & (np.abs(q[:, 2]) < radius) & (side * q[:, 1] > 0.0)
                  & (np.abs(q[:, 1]) <= opening))
            if int(np.count_nonzero(on)) < min_points:
                ok = False
                break
        out.append(ok)
    return out
