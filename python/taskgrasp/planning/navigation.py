"""Base navigation (thesis 2.5.4, 3.7.1, appendix B): a 2D costmap of the world octree W
(obstacles from the floor to 2.0 m, unknown space lethal, 0.385 m inflation) and an A* planner
for the differential-drive base, timed by the speed limits of 3.7.1 (the slower grasping limits
with ``grasping=True``). With ``planning.navigation.footprint`` the planner keeps the whole
footprint off the obstacles W has seen (navigation.hpp). Poses are planar (x, y, yaw) in W, or (4, 4) T_W_B; m, rad, s."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.config import Config, default_config
from taskgrasp.errors import InvalidInputError

__all__ = ["Navigator", "NavResult", "NavStatus"]

#: How a base plan ended (enum.Enum bound from C++; ``.name`` is the spelling in JSON).
NavStatus = _core.NavStatus


@dataclass(frozen=True)
class NavResult:
    """``status`` a :class:`NavStatus` (solved, start_blocked, goal_blocked or no_path);
    ``waypoints`` (K, 3) (x, y, yaw) from the start to the goal; ``length`` (m) driven,
    ``rotation`` (rad) turned in place, ``duration`` (s) at the speed limits; A* cells expanded;
    ``escaped``: the start lay on an inflated cell and the first move leaves it straight to the
    nearest free cell (``planning.navigation.start_escape``)."""

    status: NavStatus
    waypoints: np.ndarray
    length: float
    rotation: float
    duration: float
    expanded: int
    message: str
    escaped: bool = False

    @property
    def success(self) -> bool:
        return self.status is NavStatus.solved


def _planar(p: ArrayLike, what: str) -> np.ndarray:
    a = np.asarray(p, dtype=float)
    if a.shape == (4, 4):
        return np.array([a[0, 3], a[1, 3], np.arctan2(a[1, 0], a[0, 0])])
    if a.shape != (3,):
        raise InvalidInputError(f"{what}: expected (x, y, yaw) or a (4, 4) T_W_B, got shape {a.shape}")
    return a


class Navigator:
    """Costmap of ``world`` (a :class:`taskgrasp.mapping.WorldOctree`) and base planning on it
    (``planning.costmap``, ``planning.navigation``)."""

    def __init__(self, world: Any, config: Config | None = None) -> None:
        self.config = config or default_config()
        pm = self.config.planning
        # Obstacles start above the floor's leaf (planning.floor_clearance).
        p = pm.costmap.to_core(min_height=pm.floor_clearance)
        self.costmap = _core.Costmap.from_world(getattr(world, "_core", world), p)
        #: The base's footprint polygon (B frame, m), as the costmap checks and the planner take it.
        self.footprint = [np.asarray(v, float) for v in self.config.world_octree.footprint]

    def grid(self) -> np.ndarray:
        """(H, W) cell states: 0 free, 1 inflated, 2 obstacle; cell (0, 0) at ``costmap.origin``."""
        return np.asarray(self.costmap.grid())

    def footprint_free(self, pose: ArrayLike) -> bool:
        """No obstacle cell (seen or unknown) under the footprint polygon at the pose."""
        x, y, yaw = _planar(pose, "pose")
        return bool(self.costmap.footprint_free(self.footprint, float(x), float(y), float(yaw)))

    def footprint_clear(self, pose: ArrayLike) -> bool:
        """No cell with a seen obstacle (a W leaf hit at least once) under the footprint polygon
        at the pose; unknown cells do not count (what the footprint-aware planner keeps)."""
        x, y, yaw = _planar(pose, "pose")
        return bool(self.costmap.footprint_clear(self.footprint, float(x), float(y), float(yaw)))

    def plan(self, start: ArrayLike, goal: ArrayLike, grasping: bool = False) -> NavResult:
        """Path from start to goal ((x, y, yaw) or T_W_B); ``grasping`` uses the slower limits."""
        pm = self.config.planning
        p = _core.NavParams()
        p.max_speed = pm.navigation.grasp_max_speed if grasping else pm.navigation.max_speed
        p.max_turn_rate = pm.navigation.grasp_max_turn_rate if grasping else pm.navigation.max_turn_rate
        if pm.navigation.footprint:
            p.footprint = self.footprint
            p.clearance_cost = pm.navigation.clearance_cost
            p.approach = pm.navigation.approach
        p.start_escape = pm.navigation.start_escape
        r = _core.plan_base(self.costmap, _planar(start, "start"), _planar(goal, "goal"), p)
        wp = np.asarray(r.waypoints, dtype=float).reshape(-1, 3) if len(r.waypoints) else np.zeros((0, 3))
        return NavResult(r.status, wp, float(r.length), float(r.rotation), float(r.duration), int(r.expanded),
                         str(r.message), bool(r.escaped))
