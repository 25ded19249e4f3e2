"""How far a pinch's closing axis leaves the horizontal (docs/grasp.md "Level pinches").

A pinch is a grasp type with exactly two fingers (one opposed pair, as the SDH's lateral and
fingertip types): it holds the object by the friction at two pads. In MuJoCo, pinches whose
closing axis was tilted 25 - 35 deg from the table plane lifted 64 of 172 times, level ones
(< 5 deg) 90 of 116 (19 library objects, two four-view models each; docs/grasp.md). Power and
tripodal grasps, which hold with more contacts, showed no such effect (power: 19 of 21 tilted
ones lifted). Frames: grasp poses in W; the axis in the type's frame g; up in W; angles in rad.
"""

from __future__ import annotations

import numpy as np

from taskgrasp.grasp.gripper import GraspType

__all__ = ["pinch_axis", "pinch_tilt"]


def pinch_axis(grasp_type: GraspType) -> np.ndarray | None:
    """The unit closing axis of a two-finger type in the robot's grasp frame G (from the first
    finger's start to the second's, turned by the type's ``frame_offset``); None for a type with
    another number of fingers."""
    if len(grasp_type.fingers) != 2:
        return None
    a, b = (np.asarray(f.start, float) for f in grasp_type.fingers)
    d = b - a
    n = float(np.linalg.norm(d))
    if n == 0.0:
        return None
    # T_W_G = T_W_g T_g_G, so a direction v_g in g is R_g_G^T v_g in G.
    return np.asarray(grasp_type.frame_offset, float)[:3, :3].T @ (d / n)


def pinch_tilt(T_W_G: np.ndarray, axis_G: np.ndarray, up: np.ndarray) -> float:
    """Angle (rad, 0 .. pi/2) between the closing axis ``axis_G`` (unit, in G) of a grasp at
    ``T_W_G`` and the plane whose normal is ``up`` (W, any length > 0)."""
    u = np.asarray(up, float)
    u = u / np.linalg.norm(u)
    a = np.asarray(T_W_G, float)[:3, :3] @ np.asarray(axis_G, float)
    return float(np.arcsin(min(1.0, abs(float(a @ u)))))
