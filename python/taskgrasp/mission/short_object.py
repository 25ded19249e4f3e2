"""Grasps for short objects (issue 18 item 1; docs/mission.md "Short objects"). The mission's
side approaches (pitch 0 to -30 deg) centre the hand on the grasp point; the SDH's palm is
``mission.short_height`` (default ``palm``: the palm's width, 11 cm) wide, so on a model whose top is lower than that above the
table, a side approach centred on it puts the palm's lower edge below the table top, and no
lateral or power grasp stays clear. Such a model is planned with the extra types
``mission.short_grasp_types`` (the fingertip grasp: the lateral's hand holding with the
fingertips, G 4 cm behind the contacts) and the steeper pitches ``mission.short_pitch_deg``.
The rule reads only the model and its table plane, so it applies to any unknown object.
Lengths in m, the model and the plane in the model frame (W in the mission).
"""

from __future__ import annotations

import numpy as np

from taskgrasp.config import Config
from taskgrasp.grasp import GraspPlanner

__all__ = ["model_height", "short_height", "is_short", "ShortObjectPlanner"]


def model_height(points: np.ndarray, plane: np.ndarray | None) -> float | None:
    """Height (m) of the highest of ``points`` (N, 3) above ``plane`` (n, d) with n . p + d = 0
    and unit n pointing up; None without a plane or points."""
    if plane is None or len(points) == 0:
        return None
    n, d = np.asarray(plane[:3], float), float(plane[3])
    return float(np.max(np.asarray(points, float) @ n + d))


def short_height(config: Config) -> float:
    """The bound (m): ``mission.short_height``, or for ``palm`` the hand's palm width, the larger
    of ``physics.hand.palm_size``'s x and y (the SDH's: 11 cm)."""
    h = config.mission.short_height
    return float(max(config.physics.hand.palm_size[:2])) if h == "palm" else float(h)


def is_short(points: np.ndarray, plane: np.ndarray | None, config: Config) -> bool:
    """Whether the model (``points``, the table ``plane``) is lower than :func:`short_height`;
    False when there is no table plane to measure from."""
    h = model_height(points, plane)
    return h is not None and h < short_height(config)


class ShortObjectPlanner:
    """The mission's grasp types and planner for a model: the planner given (``planner``, the
    mission's grasp section) and ``types`` for a tall model; for a short one a planner with
    ``mission.short_pitch_deg`` added (built once) and ``mission.short_grasp_types`` added after
    the mission's own types (:class:`~taskgrasp.mission.machine.Mission` checks that the gripper
    has them)."""

    def __init__(self, planner: GraspPlanner, types: tuple[str, ...], config: Config) -> None:
        self.planner, self.types, self.config = planner, tuple(types), config
        self._short: GraspPlanner | None = None

    def for_model(self, points: np.ndarray, plane: np.ndarray | None) -> tuple[GraspPlanner, tuple[str, ...], bool]:
        """(planner, grasp types, short) for the model ``points`` (N, 3) on ``plane``."""
        if not is_short(points, plane, self.config):
            return self.planner, self.types, False
        if self._short is None:
            self._short = GraspPlanner(self.planner.gripper, self.config.mission_grasp(short=True), self.config)
        extra = tuple(t for t in self.config.mission.short_grasp_types if t not in self.types)
        return self._short, self.types + extra, True
