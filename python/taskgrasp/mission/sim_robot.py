"""The simulated mobile manipulator: a :class:`RobotBackend` on a simulated scene.

- Base: every move ends at its goal off by an error drawn from the seed (a planar offset
  uniform in a disc of ``mission.base_error[0]`` m and a yaw uniform in +-``base_error[1]``
  deg; a short move to a corrected base pose within ``mission.correction_error``, the grasping
  tolerance of 3.7.1); the robot believes it reached the goal exactly. The error does not accumulate: each
  move's end is drawn about its goal in W (localisation against the map bounds it).
- Arm: follows the planned joint path exactly; every state (densified to
  ``mission.path_step``) is probed against the true scene (:mod:`taskgrasp.mission.contact`);
  a contact stops the arm there and is reported as a collision.
- Lidars: the scene's Hokuyo sweep and Velodyne turn from the true sensor pose, the returns
  expressed from the believed one (as a real robot's would be).
- Gripper: approach, closing, lift and hold run in MuJoCo (:class:`taskgrasp.physics.
  GraspTrial`) at the true grasp poses; another object pushed more than
  ``mission.others_push`` is a collision.

Faults (``mission.faults``; each fires once, docs/mission.md): ``blocked_navigation`` the first
grasping navigation finds its goal blocked and does not move; ``bad_registration`` the first
scan after a grasping navigation is taken with a wrong wrist-encoder reading (its returns
rotated by ``BAD_SCAN_YAW`` about the base and shifted ``BAD_SCAN_SHIFT``), so it cannot be
registered; ``arm_abort`` the first arm trajectory after a grasping navigation stops half-way.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from taskgrasp.config import Config
from taskgrasp.mission.backend import ArmMove, BaseMove, GripResult, LidarScan, RobotBackend
from taskgrasp.mission.contact import ArmContactChecker, densify_path
from taskgrasp.robot import Robot

__all__ = ["SimulatedRobot", "planar_pose", "sweep_duration", "BAD_SCAN_YAW", "BAD_SCAN_SHIFT"]

#: The bad_registration fault: the wrist encoder reads this much yaw (rad) ...
BAD_SCAN_YAW = math.radians(30.0)
#: ... and the scan is shifted this far (m, along the base's y axis).
BAD_SCAN_SHIFT = 0.25


def sweep_duration(hokuyo: Any) -> float:
    """Seconds of one wrist sweep: its scan lines (``sweep / sweep_step + 1``) at the lidar's
    scan rate."""
    return (round(hokuyo.sweep / hokuyo.sweep_step) + 1) / hokuyo.scan_rate_hz


def planar_pose(x: float, y: float, yaw: float) -> np.ndarray:
    """T_W_B (4, 4) of a base at (x, y) m with heading yaw rad."""
    T = np.eye(4)
    c, s = math.cos(yaw), math.sin(yaw)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:2, 3] = [x, y]
    return T


class SimulatedRobot(RobotBackend):
    """The simulated robot in ``scene``, starting at W's origin with the arm at home.
    ``seed`` draws every base error and sensor noise; ``faults`` a subset of
    :data:`taskgrasp.config.mission.FAULTS`."""

    def __init__(self, scene: Any, robot: Robot, config: Config, seed: int = 0,
                 base_error: tuple[float, float] | None = None, faults: tuple[str, ...] = ()) -> None:
        self.scene = scene
        self.robot = robot
        self.config = config
        mc = config.mission
        err = mc.base_error if base_error is None else base_error
        self.base_error = (float(err[0]), math.radians(float(err[1])))
        self._rng = np.random.default_rng(int(seed) + 7919)
        self._seed = int(seed)
        self._scans = 0
        self._true = np.eye(4)
        self._believed = np.eye(4)
        self._q = np.asarray(config.robot.home, dtype=float)
        self.faults = set(faults)
        self.fired: list[str] = []
        self._after_grasp_nav = False
        self._contact = ArmContactChecker(scene, robot, mc.link_radius)
        self._trial = None

    # -- state --------------------------------------------------------------------------------
    def base_pose(self) -> np.ndarray:
        return self._believed.copy()

    def true_base_pose(self) -> np.ndarray:
        """Ground truth (simulation only)."""
        return self._true.copy()

    def arm_configuration(self) -> np.ndarray:
        return self._q.copy()

    def _true_from_believed(self) -> np.ndarray:
        """T_Wtrue_Wbelieved: maps what the robot believes into the truth."""
        return self._true @ np.linalg.inv(self._believed)

    def _fire(self, fault: str) -> bool:
        if fault in self.faults and self._after_grasp_nav:
            self.faults.discard(fault)
            self.fired.append(fault)
            return True
        return False

    # -- base ---------------------------------------------------------------------------------
    def move_base(self, waypoints: np.ndarray, duration_s: float, grasping: bool = False,
                  short: bool = False) -> BaseMove:
        wp = np.asarray(waypoints, dtype=float).reshape(-1, 3)
        if grasping and "blocked_navigation" in self.faults:
            self.faults.discard("blocked_navigation")
            self.fired.append("blocked_navigation")
            return BaseMove("blocked", self.base_pose(), 0.0, "an obstacle not in W blocks the goal (injected fault)")
        goal = planar_pose(*wp[-1])
        e_m, e_yaw = self.base_error
        if short:
            c_m, c_deg = self.config.mission.correction_error
            e_m, e_yaw = min(e_m, c_m), min(e_yaw, math.radians(c_deg))
        r = e_m * math.sqrt(self._rng.uniform())
        a = self._rng.uniform(0.0, 2.0 * math.pi)
        dyaw = self._rng.uniform(-e_yaw, e_yaw) if e_yaw > 0 else 0.0
        true = goal.copy()
        c, s = math.cos(dyaw), math.sin(dyaw)
        true[:3, :3] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ goal[:3, :3]
        true[:2, 3] = goal[:2, 3] + r * np.array([math.cos(a), math.sin(a)])
        self._true, self._believed = true, goal
        # Faults fire on the robot's first action after a grasping drive; a modelling drive in
        # between (Pick gave up before scanning) moves them to the next grasping drive.
        self._after_grasp_nav = bool(grasping)
        return BaseMove("arrived", goal.copy(), float(duration_s))

    # -- arm ----------------------------------------------------------------------------------
    def execute_arm(self, path: np.ndarray, duration_s: float) -> ArmMove:
        P = np.asarray(path, dtype=float).reshape(-1, 6)
        if len(P) == 0:
            return ArmMove("done", self._q.copy(), 0.0)
        dense = densify_path(P, self.config.mission.path_step)
        stop = len(dense)
        status, msg = "done", ""
        if self._fire("arm_abort"):
            stop = max(1, len(dense) // 2)
            status, msg = "aborted", "a joint did not reach its waypoint: trajectory aborted (injected fault)"
        hit = self._contact.path_contact(self._true, dense[:stop], self.config.mission.path_step)
        if hit is not None:
            k, where = hit
            self._q = dense[k].copy()
            return ArmMove("collision", self._q.copy(), duration_s * k / max(1, len(dense) - 1), where,
                           f"the arm touched {where}")
        self._q = dense[stop - 1].copy()
        return ArmMove(status, self._q.copy(), duration_s * (stop - 1) / max(1, len(dense) - 1), None, msg)

    # -- lidars -------------------------------------------------------------------------------
    def true_sensor_pose(self, T_W_E: np.ndarray) -> np.ndarray:
        return self._true_from_believed() @ np.asarray(T_W_E, float)

    def _believed_scan(self, lidar: str, pts: np.ndarray, origins: np.ndarray, duration: float) -> LidarScan:
        Tinv = np.linalg.inv(self._true_from_believed())
        p = pts @ Tinv[:3, :3].T + Tinv[:3, 3]
        o = origins @ Tinv[:3, :3].T + Tinv[:3, 3]
        return LidarScan(lidar, p, o, duration)

    def eye_in_hand_scan(self, T_W_E: np.ndarray) -> LidarScan:
        self._scans += 1
        scan = self.scene.scan(T_W_E=self.true_sensor_pose(T_W_E), seed=self._seed + 50000 + self._scans)
        h = self.config.hokuyo
        duration = sweep_duration(h)
        out = self._believed_scan("eye_in_hand", scan.points_W, scan.origins_W, duration)
        if self._fire("bad_registration"):
            c, s = math.cos(BAD_SCAN_YAW), math.sin(BAD_SCAN_YAW)
            R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
            B = self._believed
            shift = B[:3, 1] * BAD_SCAN_SHIFT
            warp = lambda X: (X - B[:3, 3]) @ R.T + B[:3, 3] + shift  # noqa: E731
            out = LidarScan(out.lidar, warp(out.points_W), warp(out.origins_W), out.duration_s)
        return out

    def velodyne_scan(self) -> LidarScan:
        self._scans += 1
        T = self._true.copy()
        T[:3, 3] += T[:3, :3] @ np.array([-0.40, 0.0, 0.0])
        T[2, 3] = self.config.velodyne.mast_height
        scan = self.scene.velodyne_scan(T, seed=self._seed + 50000 + self._scans)
        return self._believed_scan("velodyne", scan.points_W, scan.origins_W, self.config.mission.scan_turn_s)

    # -- gripper ------------------------------------------------------------------------------
    def grasp_and_lift(self, grasp_type: str, T_W_Gp: np.ndarray, T_W_Gf: np.ndarray,
                       approach_path: np.ndarray | None = None) -> GripResult:
        """As :meth:`RobotBackend.grasp_and_lift`; ``approach_path`` (K, 6), the planned straight
        line's joint path, is probed for contacts of the arm (the hand itself is MuJoCo's)."""
        if approach_path is not None and len(approach_path) > 1:
            hit = self._contact.path_contact(self._true, approach_path, self.config.mission.path_step)
            if hit is not None:
                return GripResult(False, 0.0, "collided", True, 0.0, {"arm_contact": hit[1]})
        if self._trial is None:
            from taskgrasp.physics import GraspTrial

            self._trial = GraspTrial(self.scene, "sdh", self.config)
        Tt = self._true_from_believed()
        res = self._trial.run({"type": grasp_type, "T_W_Gp": Tt @ T_W_Gp, "T_W_Gf": Tt @ T_W_Gf},
                              seed=self._seed)
        if approach_path is not None and len(approach_path):
            self._q = np.asarray(approach_path[-1], float).copy()
        others = res.others_push_m > self.config.mission.others_push
        collision = res.failure == "collided" or others
        failure = res.failure if res.failure is not None else ("others_pushed" if others else None)
        details = res.to_dict()
        return GripResult(bool(res.success and not others), float(res.lift_m), failure, bool(collision),
                          float(res.sim_time_s), details)
