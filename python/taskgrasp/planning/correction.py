"""Pose correction (thesis 3.6, figure 3.7): from the GICP transform ``T_corr`` (W) that maps the
planned object model onto the re-scanned object, the corrected grasp T_W_G1 = T_corr T_W_G0 and
the corrected base B_1 that keeps the planned arm configuration (T_B1_G1 = T_B0_G0):
R_W_B1 = R_corr R_W_B0 and p_W_B1 = p_W_G1 - R_corr (p_W_G0 - p_W_B0). Poses (4, 4), m."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.geometry import as_pose

__all__ = ["correct_grasp_pose", "correct_base_pose"]


def correct_grasp_pose(T_corr: ArrayLike, T_W_G0: ArrayLike) -> np.ndarray:
    """T_W_G1 = T_corr T_W_G0."""
    return np.asarray(_core.correct_grasp_pose(as_pose(T_corr, "T_corr"), as_pose(T_W_G0, "T_W_G0")))


def correct_base_pose(T_corr: ArrayLike, T_W_B0: ArrayLike, T_W_G0: ArrayLike, planar: bool = True) -> np.ndarray:
    """T_W_B1 by the equations of 3.6; ``planar`` keeps only what a planar base can do (the yaw
    and the floor-plane position; exact when T_corr is planar)."""
    return np.asarray(_core.correct_base_pose(as_pose(T_corr, "T_corr"), as_pose(T_W_B0, "T_W_B0"),
                                              as_pose(T_W_G0, "T_W_G0"), bool(planar)))
