"""What the states of one mission share: the robot and its backend, the world octree W, the
modeller, the grasp plan, what Pick has disabled, the clock and the log, and the records the
report draws. Poses (4, 4) in W; m, rad, s."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from taskgrasp.config import Config
from taskgrasp.mission.backend import RobotBackend
from taskgrasp.mission.log import EventLog, MissionClock
from taskgrasp.robot import Robot

__all__ = ["MissionContext", "MissionAbort"]


class MissionAbort(Exception):
    """Ends the mission at once with an explained failure (a collision with the scene, a lift
    that failed after the hand touched the object): ``reason`` goes to the log."""

    def __init__(self, reason: str, collision: bool = False) -> None:
        super().__init__(reason)
        self.reason = reason
        self.collision = collision


@dataclass
class MissionContext:
    scene: Any
    config: Config
    robot: Robot
    backend: RobotBackend
    planner: Any
    task: str
    grasp_types: tuple[str, ...]
    seed: int
    clock: MissionClock
    log: EventLog
    world: Any = None
    target: str | None = None                           #: name of the object of interest (None: any)
    modeller: Any = None
    grasps: list = field(default_factory=list)          #: current plan's usable grasps, task order
    disabled_grasps: list = field(default_factory=list)  #: (type, T_W_Gf) Pick gave up on
    disabled_bases: list = field(default_factory=list)   #: (x, y) of base poses Pick gave up on
    collisions: int = 0
    calls: int = 0                                      #: planner calls so far (seeds)
    report: dict = field(default_factory=lambda: {"scans": [], "grasp_plans": [], "picks": []})

    def next_seed(self) -> int:
        """A fresh, deterministic seed for the next randomised planner call."""
        self.calls += 1
        return self.seed * 1000 + self.calls

    def grasp_disabled(self, g: Any) -> bool:
        """Whether grasp ``g`` lies within ``mission.disable_distance`` / ``disable_angle`` of a
        disabled grasp of its type."""
        mc = self.config.mission
        for t, T in self.disabled_grasps:
            if t != g.type:
                continue
            if np.linalg.norm(T[:3, 3] - g.T_W_Gf[:3, 3]) > mc.disable_distance:
                continue
            c = float(np.clip((np.trace(T[:3, :3].T @ g.T_W_Gf[:3, :3]) - 1) / 2, -1, 1))
            if math.acos(c) <= mc.disable_angle:
                return True
        return False

    def base_disabled(self, T_W_B: np.ndarray) -> bool:
        d = self.config.mission.base_disable_distance
        return any(np.hypot(*(T_W_B[:2, 3] - p)) <= d for p in self.disabled_bases)

    def disable(self, grasp: Any | None, T_W_B: np.ndarray | None) -> None:
        if grasp is not None:
            self.disabled_grasps.append((grasp.type, grasp.T_W_Gf.copy()))
            self.grasps = [g for g in self.grasps if not self.grasp_disabled(g)]
        if T_W_B is not None:
            self.disabled_bases.append(T_W_B[:2, 3].copy())

    def notch(self) -> None:
        """Re-applies the notch filters of 2.7 after W was updated: the object box O and the
        volume above the base's footprint (at its believed pose) stay free, so that the gripper
        can reach into O and the robot's own body is no obstacle."""
        T_O, size = self.scene.object_region
        self.world.free_box(T_O, size)
        self.world.free_footprint(self.backend.base_pose())
