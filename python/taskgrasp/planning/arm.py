"""Arm motion at a fixed base pose (thesis 2.10, 3.3, 3.6, 3.7.1): RRT-Connect in joint space
against the world octree W (unknown space an obstacle) with self-collision, a fine re-check of
the simplified path, and the Cartesian straight line G_p -> G_f with IK continuity.

Frames: the base pose is ``T_W_B``; tip goals for :meth:`ArmPlanner.plan_to_pose` are in W;
Cartesian goals in B. Arm configurations are the arm joints' values (rad), in the order of
``robot.arm_joints``.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.config import Config
from taskgrasp.config.sections import Planning
from taskgrasp.errors import InvalidInputError
from taskgrasp.geometry import as_pose
from taskgrasp.robot import Robot

__all__ = ["ArmPlanner", "ArmPlanResult", "CartesianResult", "PlanStatus", "StateCheck", "cartesian_path",
           "arm_plan_params", "cartesian_params"]

#: Why an arm plan ended (enum.Enum bound from C++; ``.name`` is the spelling in messages and JSON).
PlanStatus = _core.PlanStatus
#: Why an arm configuration is (in)valid (enum.Enum bound from C++).
StateCheck = _core.StateCheck


def arm_plan_params(cfg: Planning, time_limit: float | None = None) -> _core.ArmPlanParams:
    """The C++ RRT-Connect parameters of ``planning.arm`` (``time_limit`` s overrides its own)."""
    return cfg.arm.to_core() if time_limit is None else cfg.arm.to_core(time_limit=float(time_limit))


def cartesian_params(cfg: Planning) -> _core.CartesianParams:
    """The C++ straight-line parameters of ``planning.cartesian``."""
    return cfg.cartesian.to_core()


@dataclass(frozen=True)
class ArmPlanResult:
    """``status`` a :class:`PlanStatus` (solved, start_invalid, goal_invalid, goal_unreachable,
    no_plan or recheck_failed); ``path`` (K, 6) arm waypoints (rad), start first; why start / goal
    are invalid, each a :class:`StateCheck` (valid, joint_limits, self_collision, world_collision,
    outside_room, obstacle_collision); times (s); the fine re-check's state count and resolution
    (m); joint-space length (rad); duration at the joints' velocity limits (s); ``message`` what
    failed."""

    status: PlanStatus
    path: np.ndarray
    start_check: StateCheck
    goal_check: StateCheck
    planning_seconds: float
    simplify_seconds: float
    total_seconds: float
    fine_states_checked: int
    fine_resolution: float
    joint_path_length: float
    duration: float
    message: str

    @property
    def success(self) -> bool:
        return self.status is PlanStatus.solved

    @classmethod
    def _from_core(cls, p: Any) -> "ArmPlanResult":
        path = np.asarray(p.path, dtype=float).reshape(-1, 6) if len(p.path) else np.zeros((0, 6))
        return cls(p.status, path, p.start_check, p.goal_check, float(p.planning_seconds),
                   float(p.simplify_seconds), float(p.total_seconds), int(p.fine_states_checked),
                   float(p.fine_resolution), float(p.joint_path_length), float(p.duration), str(p.message))


@dataclass(frozen=True)
class CartesianResult:
    """The straight line: ``waypoints`` (K, 4, 4) T_B_tip, ``q`` the full configurations of the
    reached ones, ``failed_waypoint`` (-1 on success); ``check`` the :class:`StateCheck` of the
    first invalid segment when :meth:`ArmPlanner.line_to_pose` re-checked the line and it
    collides, None otherwise (not re-checked, free, or failed in IK)."""

    success: bool
    waypoints: np.ndarray
    q: np.ndarray
    failed_waypoint: int
    message: str
    check: StateCheck | None = None


def _box_size(size: ArrayLike) -> np.ndarray:
    # The shape only: the C++ checker refuses lengths that are not finite and > 0 itself.
    s = np.asarray(size, dtype=float)
    if s.shape != (3,):
        raise InvalidInputError(f"an obstacle box's size must be 3 edge lengths (m), got {size!r}")
    return s


class ArmPlanner:
    """Plans the arm of ``robot`` at base pose ``T_W_B`` against ``world`` (a
    :class:`taskgrasp.mapping.WorldOctree`; None: self-collision and joint limits only) and the
    obstacle ``boxes``, each (T_W_box centre frame in W, edge lengths (3,) m): surfaces known more
    finely than W's leaves, such as the perceived table top under the notched object box. The
    hand is held open as while the arm moves (``robot.hand_open_deg``), or with ``hand`` a grasp
    type, pre-shaped for it (:meth:`Robot.preshape`: how it stands at G_p and on the line to
    G_f). Raises InvalidInputError for a malformed box, UnknownNameError for an unknown type."""

    def __init__(self, robot: Robot, world: Any | None = None, T_W_B: ArrayLike | None = None,
                 config: Config | None = None, boxes: Sequence[tuple[ArrayLike, ArrayLike]] = (),
                 hand: str | None = None) -> None:
        self.robot = robot
        self.config = config or robot.config
        self.hand = hand
        self.T_W_B = as_pose(np.eye(4) if T_W_B is None else T_W_B, "T_W_B")
        core_world = None if world is None else getattr(world, "_core", world)
        self._checker = _core.ArmChecker(robot.collision, list(robot.arm_indices), robot.configuration(hand=hand),
                                         self.T_W_B, core_world)
        for T_box, size in boxes:
            self._checker.add_box(as_pose(T_box, "T_W_box"), _box_size(size))

    @property
    def checker(self) -> _core.ArmChecker:
        return self._checker

    def at(self, T_W_B: ArrayLike) -> "ArmPlanner":
        """This planner (robot, W, obstacle boxes, configuration) at base pose ``T_W_B`` (W).
        It shares W's collision tree instead of converting W again, which is what a new
        ArmPlanner costs: about 1.7 ms on a mission's W. Raises InvalidInputError for a
        non-rigid pose."""
        other = copy.copy(self)  # every attribute shared, then the two that depend on the base
        other.T_W_B = as_pose(T_W_B, "T_W_B")
        other._checker = self._checker.at_base(other.T_W_B)
        return other

    def check(self, q_arm: ArrayLike) -> StateCheck:
        """valid, joint_limits, self_collision, world_collision, outside_room or
        obstacle_collision."""
        return self._checker.check(np.asarray(q_arm, dtype=float))

    def check_path(self, path: ArrayLike, resolution: float) -> tuple[StateCheck, int]:
        """Re-checks every segment of a (K, 6) path so that no point of the arm moves more than
        ``resolution`` (m) between checked states; (first failure or valid, states checked)."""
        P = np.asarray(path, dtype=float)
        total = 0
        for a, b in zip(P[:-1], P[1:]):
            state, n = self._checker.check_segment(a, b, float(resolution))
            total += int(n)
            if state is not StateCheck.valid:
                return state, total
        return StateCheck.valid, total

    def fine_resolution(self) -> float:
        """m between re-checked states: ``planning.arm.fine_resolution``, or half the smallest
        collision shape when it is 0 (the rule of the planner's own fine re-check)."""
        return self.config.planning.arm.fine_resolution or self._checker.smallest_extent / 2

    def line_to_pose(self, q_start: ArrayLike, T_W_tip: ArrayLike, tip: str = "G") -> CartesianResult:
        """The straight line from the tip pose at q_start (arm values or full configuration)
        to T_W_tip (W): :func:`cartesian_path`, then every segment re-checked against W and the
        boxes at :meth:`fine_resolution`. A line that collides fails with ``failed_waypoint``
        the end of its first invalid segment and the check in ``message``."""
        T_B = np.linalg.inv(self.T_W_B) @ as_pose(T_W_tip, "T_W_tip")
        line = cartesian_path(self.robot, q_start, T_B, tip, self.config)
        if not line.success:
            return line
        arm = np.asarray([self.robot.arm_values(q) for q in line.q])
        fine = self.fine_resolution()
        for k in range(1, len(arm)):
            state, _ = self._checker.check_segment(arm[k - 1], arm[k], fine)
            if state is not StateCheck.valid:
                return replace(line, success=False, failed_waypoint=k, message=f"in collision ({state.name})",
                               check=state)
        return line

    def plan(self, q_start: ArrayLike, q_goal: ArrayLike, seed: int = 0,
             time_limit: float | None = None) -> ArmPlanResult:
        """RRT-Connect from q_start to q_goal (arm values, rad) within ``planning.arm.time_limit``
        s (or ``time_limit``)."""
        p = _core.plan_arm(self._checker, np.asarray(q_start, float), np.asarray(q_goal, float),
                           arm_plan_params(self.config.planning, time_limit), int(seed))
        return ArmPlanResult._from_core(p)

    def plan_to_pose(self, T_W_tip: ArrayLike, q_start: ArrayLike | None = None, tip: str = "G", seed: int = 0,
                     time_limit: float | None = None) -> ArmPlanResult:
        """RRT-Connect to a tip pose in W (IK picks a collision-free goal configuration);
        q_start defaults to the home configuration."""
        start = self.robot.arm_values(self.robot.configuration()) if q_start is None else np.asarray(q_start, float)
        p = _core.plan_arm_to_pose(self._checker, self.robot.ik_solver(tip), start, as_pose(T_W_tip, "T_W_tip"),
                                   arm_plan_params(self.config.planning, time_limit), int(seed))
        return ArmPlanResult._from_core(p)


def cartesian_path(robot: Robot, q_start: ArrayLike, T_B_to: ArrayLike, tip: str = "G",
                   config: Config | None = None) -> CartesianResult:
    """The straight line from the tip pose at q_start (full configuration or arm values) to
    T_B_to (B), waypoint by waypoint with IK continuity (``planning.cartesian``)."""
    cfg = (config or robot.config).planning
    q0 = robot._q(q_start)
    r = _core.cartesian_path(robot.ik_solver(tip), q0, as_pose(T_B_to, "T_B_to"), cartesian_params(cfg))
    q = np.asarray(r.q, dtype=float).reshape(-1, robot.dof) if len(r.q) else np.zeros((0, robot.dof))
    return CartesianResult(bool(r.success), np.asarray(r.waypoints, dtype=float).reshape(-1, 4, 4), q,
                           int(r.failed_waypoint), str(r.message))
