"""What the states of one mission share: the robot and its backend, the world octree W, the
modeller, the grasp plan, what Pick has disabled, the clock and the log, and the records the
report draws. Poses (4, 4) in W; m, rad, s."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from taskgrasp.backend import RobotBackend, SceneTruth
from taskgrasp.config import Config, Task
from taskgrasp.grasp import Grasp, GraspPlanner
from taskgrasp.localisation import LeafCentroids, Localisation
from taskgrasp.mapping import WorldOctree
from taskgrasp.mission.log import EventLog, MissionClock
from taskgrasp.mission.short_object import ShortObjectPlanner
from taskgrasp.mission.table import TableTop, table_top
from taskgrasp.modelling import ObjectModeller
from taskgrasp.planning import ArmPlanner
from taskgrasp.robot import Robot

__all__ = ["MissionContext", "MissionAbort", "GraspCheck"]

#: A check of grasps on what the robot has seen: (model points (N, 3) W m, table plane (4,)
#: n . x + d = 0, the grasps) -> per grasp whether it passes (e.g.
#: :func:`taskgrasp.physics.reconstruction_lifts`, MuJoCo on the model's hull). The mission
#: cannot import physics (it talks to the robot through the backend only); the caller hands it in.
GraspCheck = Callable[[np.ndarray, np.ndarray, Sequence[Grasp]], Sequence[bool]]


class MissionAbort(Exception):
    """Ends the mission at once with an explained failure (a collision with the scene, a lift
    that failed after the hand touched the object): ``reason`` goes to the log; ``grip`` is the
    backend's :class:`~taskgrasp.backend.GripFailure` when a grasp-and-lift raised it."""

    def __init__(self, reason: str, collision: bool = False, grip: Any = None) -> None:
        super().__init__(reason)
        self.reason = reason
        self.collision = collision
        self.grip = grip


@dataclass
class MissionContext:
    """The state every mission state reads and changes (one per mission run)."""

    scene: SceneTruth | None                            #: the simulated scene's truth, None on a robot
    config: Config
    robot: Robot
    backend: RobotBackend
    planner: GraspPlanner
    task: Task
    grasp_types: tuple[str, ...]
    seed: int
    clock: MissionClock
    log: EventLog
    world: WorldOctree | None = None                    #: W, once Clear Room has mapped the room
    target: str | None = None                           #: name of the object of interest (None: any)
    object_region: tuple[np.ndarray, np.ndarray] | None = None  #: (T_W_O (4, 4), size (3,) m): the box O
    modeller: ObjectModeller | None = None
    grasps: list[Grasp] = field(default_factory=list)   #: current plan's usable grasps, Pick's order
    disabled_grasps: list[tuple[str, np.ndarray]] = field(default_factory=list)  #: (type, T_W_Gf) Pick gave up on
    disabled_bases: list[np.ndarray] = field(default_factory=list)   #: (x, y) of base poses Pick gave up on
    collisions: int = 0
    drive_contacts: int = 0                             #: drives the backend reported touching something
    calls: int = 0                                      #: planner calls so far (seeds)
    grasp_choice: ShortObjectPlanner | None = None      #: the planner and types per model height (plan_grasps)
    report: dict[str, Any] = field(default_factory=lambda: {"scans": [], "grasp_plans": [], "picks": []})
    _table: TableTop | None = None                      #: the table top, once found (table())
    arm_world: WorldOctree | None = None                #: W as the arm planner sees it (notch())
    _arm: dict[str | None, ArmPlanner] | None = None    #: ArmPlanner per hand (None: as the arm moves) on arm_world
    leaf_centroids: LeafCentroids | None = None         #: the returns' centroid per W leaf (localisation's map)
    localised: Localisation | None = None               #: the trusted localisation of this stop (None once the base moves)
    object_handled: bool = False                        #: a lift was tried: the object may lie elsewhere than its model says
    grasp_check: GraspCheck | None = None               #: Pick's grasps are put to it (mission.physics_check)

    def next_seed(self) -> int:
        """A fresh, deterministic seed for the next randomised planner call."""
        self.calls += 1
        return self.seed * 1000 + self.calls

    def grasp_disabled(self, g: Grasp) -> bool:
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

    def disable(self, grasp: Grasp | None, T_W_B: np.ndarray | None) -> None:
        if grasp is not None:
            self.disabled_grasps.append((grasp.type, grasp.T_W_Gf.copy()))
            self.grasps = [g for g in self.grasps if not self.grasp_disabled(g)]
        if T_W_B is not None:
            self.disabled_bases.append(T_W_B[:2, 3].copy())

    def notch(self) -> None:
        """Re-applies the notch filters of 2.7 after W was updated: the object box O and the
        volume above the base's footprint (at its believed pose) stay free, so that the gripper
        can reach into O and the robot's own body is no obstacle; and refreshes ``arm_world``,
        the arm planner's copy of W with the table layer freed (:meth:`table`)."""
        T_O, size = self.object_region
        self.world.free_box(T_O, size)
        self.world.free_footprint(self.backend.base_pose())
        self.arm_world = self.world
        self._arm = None
        t = self.table()
        if t is not None:
            # The arm planner's W: the table layer's leaves freed, the table box stands in for
            # them. Navigation and the base-pose tests keep them (the base must not drive under
            # the table top).
            self.arm_world = self.world.copy()
            edge = np.full(3, 0.9 * self.world.resolution)
            T = np.eye(4)
            for c in t.leaves:
                T[:3, 3] = c
                self.arm_world.free_box(T, edge)

    def table(self) -> TableTop | None:
        """The table top under O (:func:`taskgrasp.mission.table.table_top`) once the first
        scan gave its plane, found in W once and kept; None before, without a table, or with
        ``mission.table_obstacle`` off."""
        mc = self.config.mission
        if self._table is None and mc.table_obstacle and self.modeller is not None and self.world is not None:
            plane = self.modeller.table_plane
            if plane is not None:
                T_O, size = self.object_region
                self._table = table_top(self.world, plane, T_O, size, mc.table_reach, mc.table_thickness,
                                        mc.table_clearance, mc.table_margin,
                                        floor=self.config.planning.floor_clearance)
                self.log.note("table top", height_m=round(self._table.height, 4), leaves=len(self._table.leaves),
                              box_m=[round(float(v), 3) for v in self._table.size])
        return self._table

    def obstacle_boxes(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """The boxes (T_W_box, size) the arm planner avoids besides W: the table top
        (:meth:`table`), whose leaves :meth:`notch` frees in W. Empty before the first scan."""
        t = self.table()
        return [] if t is None else [(t.T_W_box, t.size)]

    def arm_planner(self, T_W_B: np.ndarray, hand: str | None = None) -> ArmPlanner:
        """An ArmPlanner at base pose T_W_B against ``arm_world`` and :meth:`obstacle_boxes`,
        with the hand open as while the arm moves, or (``hand`` a grasp type) pre-shaped for that
        type as at G_p and on the line to G_f: one planner per hand built per notch (when W
        changes) and moved to each base (:meth:`ArmPlanner.at`), so W is converted for collision
        checking once per hand, not per base."""
        if self._arm is None:
            self._arm = {}
        if hand not in self._arm:
            self._arm[hand] = ArmPlanner(self.robot, self.arm_world if self.arm_world is not None else self.world,
                                         boxes=self.obstacle_boxes(), hand=hand)
        return self._arm[hand].at(T_W_B)
