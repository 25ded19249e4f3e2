"""The simulated mobile manipulator: a :class:`RobotBackend` on a simulated scene.

- Base: every move ends at its goal off by an error drawn from the seed (a planar offset
  uniform in a disc of ``mission.base_error[0]`` m and a yaw uniform in +-``base_error[1]``
  deg; a short move to a corrected base pose within ``sim_robot.correction_error``, the grasping
  tolerance of 3.7.1), among the poses where the base's body is clear of the true scene; the
  robot believes it reached the goal exactly. The error does not accumulate: each
  move's end is drawn about its goal in W (localisation against the map bounds it).
- Drives: every 5 cm / 3 deg of the planned motion (turn, drive straight, turn) the base's body
  and the folded arm are probed against the true scene (:class:`taskgrasp.sim.contact.
  BaseContactChecker`). With ``sim_robot.drive_contacts: fail`` a contact stops the base there
  and is reported as a collision; with ``count`` (the default) the drive goes on and the
  contact is reported (``BaseMove.contact``); ``off`` skips the probe. The localisation error
  along the way is left to the real base's local planner (see ``_drive_contact``); the end
  pose is drawn clear of the scene.
- Arm: follows the planned joint path exactly; every state (densified to
  ``sim_robot.path_step_deg``) is probed against the true scene (:mod:`taskgrasp.sim.contact`);
  a contact stops the arm there and is reported as a collision.
- Lidars: the scene's Hokuyo sweep, Velodyne turn and the base's SICK LMS100 scan
  (:mod:`taskgrasp.sim.sick`) from the true sensor pose, the returns expressed from the believed
  one (as a real robot's would be).
- Localisation: ``correct_base_pose`` makes the given pose the believed one; the true pose
  stays where the move left it, so what remains is the localisation's error (true minus
  estimate), seen in every later scan and motion until the next move.
- Gripper: approach, closing, lift and hold run in MuJoCo (:class:`taskgrasp.physics.
  GraspTrial`) at the true grasp poses; another object pushed more than
  ``sim_robot.others_push`` is a collision.

Faults (``sim_robot.faults``; each fires once, docs/mission.md): ``blocked_navigation`` the first
grasping navigation finds its goal blocked and does not move; ``bad_registration`` the first
scan after a grasping navigation is taken with a wrong wrist-encoder reading (its returns
rotated by ``sim_robot.bad_scan_yaw_deg`` about the base and shifted ``bad_scan_shift``), so it cannot be
registered; ``arm_abort`` the first arm trajectory after a grasping navigation stops half-way;
``slipped_lift`` the first lift is made with the fingers' torque limits at ``sim_robot.fault_grip_scale``,
so the object slips out.

After a failed lift that disturbed nothing else, the hand puts the object down, opens and
backs out to G_p (``GraspTrial.run(release=True)``), and the scene keeps the objects where the
physics left them (:meth:`taskgrasp.sim.Scene.move_objects`): later scans see the object where
it now lies, and the next trial starts from there.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from taskgrasp.backend import (ArmMove, ArmStatus, BaseMove, BaseStatus, GripFailure, GripResult, LidarScan,
                               RobotBackend)
from taskgrasp.config import Config, Fault
from taskgrasp.geometry import as_pose, perturb_planar
from taskgrasp.physics import GraspTrial
from taskgrasp.robot import Robot
from taskgrasp.sim.contact import ArmContactChecker, BaseContactChecker, densify_path
from taskgrasp.sim.lidar import velodyne_mast_pose
from taskgrasp.sim.sick import sick_scan

__all__ = ["SimulatedRobot", "planar_pose", "sweep_duration", "drive_samples"]


def _yaw(T: np.ndarray) -> float:
    return math.atan2(T[1, 0], T[0, 0])


def drive_samples(start: np.ndarray, waypoints: np.ndarray, step: float,
                  yaw_step: float) -> list[tuple[float, np.ndarray]]:
    """Poses (4, 4) of the base along a planned drive, as it moves: from ``start``, through the
    (K, 3) (x, y, yaw) waypoints, it turns in place to each segment's heading, drives the
    segment straight, and at the end turns to the last waypoint's yaw (the motion the
    navigation planner times). Samples are no more than ``step`` m / ``yaw_step`` rad apart
    (``sim_robot.drive_step`` / ``drive_yaw_step_deg``), each with its fraction of the way (a
    turn weighs ``step`` per ``yaw_step``)."""
    wp = np.asarray(waypoints, float).reshape(-1, 3)
    x, y, a = start[0, 3], start[1, 3], _yaw(start)
    pts = [(x, y, a)]

    def turn(to: float) -> None:
        nonlocal a
        da = math.atan2(math.sin(to - a), math.cos(to - a))
        n = int(math.ceil(abs(da) / yaw_step))
        pts.extend((x, y, a + k / n * da) for k in range(1, n + 1))
        a = a + da

    for tx, ty, _ in wp:
        d = math.hypot(tx - x, ty - y)
        if d < 1e-9:
            continue
        turn(math.atan2(ty - y, tx - x))
        n = int(math.ceil(d / step))
        pts.extend((x + k / n * (tx - x), y + k / n * (ty - y), a) for k in range(1, n + 1))
        x, y = tx, ty
    if len(wp):
        turn(wp[-1, 2])
    way = [0.0]
    for p, q in zip(pts[:-1], pts[1:]):
        way.append(way[-1] + max(math.hypot(q[0] - p[0], q[1] - p[1]), abs(q[2] - p[2]) * step / yaw_step))
    total = way[-1]
    return [(w / total if total > 0 else 1.0, planar_pose(*p)) for w, p in zip(way, pts)]


def _blend(E0: np.ndarray, E1: np.ndarray, f: float) -> np.ndarray:
    """The planar error f of the way from E0 to E1 (translation and yaw interpolated)."""
    a0, a1 = _yaw(E0), _yaw(E1)
    da = math.atan2(math.sin(a1 - a0), math.cos(a1 - a0))
    t = (1 - f) * E0[:2, 3] + f * E1[:2, 3]
    return planar_pose(t[0], t[1], a0 + f * da)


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
    :class:`taskgrasp.config.Fault` names (default ``sim_robot.faults``)."""

    def __init__(self, scene: Any, robot: Robot, config: Config, seed: int = 0,
                 base_error: tuple[float, float] | None = None, faults: tuple[str, ...] | None = None) -> None:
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
        self.sim = config.sim_robot
        self.faults = {Fault(f) for f in (self.sim.faults if faults is None else faults)}
        self.fired: list[Fault] = []
        self._after_grasp_nav = False
        self._contact = ArmContactChecker(scene, robot, self.sim.link_radius)
        self._base_contact = BaseContactChecker(scene, config.world_octree.footprint, self.sim.body_line_spacing)
        self._trial = None

    # -- state --------------------------------------------------------------------------------
    def base_pose(self) -> np.ndarray:
        return self._believed.copy()

    def true_base_pose(self) -> np.ndarray:
        """Ground truth (simulation only)."""
        return self._true.copy()

    def arm_configuration(self) -> np.ndarray:
        return self._q.copy()

    def correct_base_pose(self, T_W_B: np.ndarray) -> None:
        """The localised pose T_W_B (4, 4, W) becomes the believed one; the base does not move."""
        self._believed = as_pose(T_W_B, "T_W_B").copy()

    def _true_from_believed(self) -> np.ndarray:
        """T_Wtrue_Wbelieved: maps what the robot believes into the truth."""
        return self._true @ np.linalg.inv(self._believed)

    def _fire(self, fault: Fault) -> bool:
        if fault in self.faults and self._after_grasp_nav:
            self.faults.discard(fault)
            self.fired.append(fault)
            return True
        return False

    # -- base ---------------------------------------------------------------------------------
    def move_base(self, waypoints: np.ndarray, duration_s: float, grasping: bool = False,
                  short: bool = False) -> BaseMove:
        wp = np.asarray(waypoints, dtype=float).reshape(-1, 3)
        if grasping and Fault.blocked_navigation in self.faults:
            self.faults.discard(Fault.blocked_navigation)
            self.fired.append(Fault.blocked_navigation)
            return BaseMove(BaseStatus.blocked, self.base_pose(), 0.0, "an obstacle not in W blocks the goal (injected fault)")
        goal = planar_pose(*wp[-1])
        e_m, e_yaw = self.base_error
        if short:
            c_m, c_deg = self.sim.correction_error
            e_m, e_yaw = min(e_m, c_m), min(e_yaw, math.radians(c_deg))
        true = self._end_pose(goal, e_m, e_yaw)
        mode = self.sim.drive_contacts
        hit = None if mode == "off" else self._drive_contact(wp, true, goal)
        if hit is not None and mode == "fail":
            f, T_true, T_believed, where = hit
            self._true, self._believed = T_true, T_believed
            self._after_grasp_nav = bool(grasping)
            return BaseMove(BaseStatus.collision, T_believed.copy(), float(duration_s) * f,
                            f"the base touched {where} on its way", contact=where)
        self._true, self._believed = true, goal
        # Faults fire on the robot's first action after a grasping drive; a modelling drive in
        # between (Pick gave up before scanning) moves them to the next grasping drive.
        self._after_grasp_nav = bool(grasping)
        if hit is not None:  # mode "count": the drive went on
            return BaseMove(BaseStatus.arrived, goal.copy(), float(duration_s), f"the planned drive touched {hit[3]}",
                            contact=hit[3])
        return BaseMove(BaseStatus.arrived, goal.copy(), float(duration_s))

    def _end_pose(self, goal: np.ndarray, e_m: float, e_yaw: float) -> np.ndarray:
        """Where the base really stops when it believes it is at ``goal``: off by an error drawn
        uniformly in a disc of ``e_m`` m and +-``e_yaw`` rad. A real base cannot end inside an
        obstacle (its own lidar and bumpers stop it short), so a draw that puts the body into
        the true scene is drawn again; after ``sim_robot.end_draws`` such draws the error is halved until the
        body fits (at worst the goal itself)."""
        scale = 1.0
        while True:
            for _ in range(self.sim.end_draws):
                true = perturb_planar(goal, self._rng, scale * e_m, scale * e_yaw)
                if self._base_contact.contact(true) is None or scale < 1e-3:
                    return true
            scale *= 0.5

    def _drive_contact(self, waypoints: np.ndarray, true_goal: np.ndarray, goal: np.ndarray):
        """The first contact of the planned drive with the true scene: (fraction of the way,
        true pose, believed pose, element) or None.

        The plan is probed as planned, in the true scene: a drive whose own path touches the
        table is the planner's failure. The localisation error along the way is not: the true
        base is off the plan by an error that grows from the start's to the end's, and a real
        base's local planner keeps its body off what its own lidar sees there (this simulation
        has none), so the contact is looked for on the plan and the true pose at that point is
        reported with the error."""
        E0 = self._true_from_believed()
        E1 = true_goal @ np.linalg.inv(goal)
        for f, T_b in drive_samples(self._believed, waypoints, self.sim.drive_step, self.sim.drive_yaw_step):
            where = self._base_contact.contact(T_b) or self._contact.contact(T_b, self._q)
            if where is not None:
                return f, _blend(E0, E1, f) @ T_b, T_b, where
        return None

    # -- arm ----------------------------------------------------------------------------------
    def execute_arm(self, path: np.ndarray, duration_s: float) -> ArmMove:
        P = np.asarray(path, dtype=float).reshape(-1, 6)
        if len(P) == 0:
            return ArmMove(ArmStatus.done, self._q.copy(), 0.0)
        dense = densify_path(P, self.sim.path_step)
        stop = len(dense)
        status, msg = ArmStatus.done, ""
        if self._fire(Fault.arm_abort):
            stop = max(1, len(dense) // 2)
            status, msg = ArmStatus.aborted, "a joint did not reach its waypoint: trajectory aborted (injected fault)"
        hit = self._contact.path_contact(self._true, dense[:stop], self.sim.path_step)
        if hit is not None:
            k, where = hit
            self._q = dense[k].copy()
            return ArmMove(ArmStatus.collision, self._q.copy(), duration_s * k / max(1, len(dense) - 1), where,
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
        h = self.config.sensors.hokuyo
        duration = sweep_duration(h)
        out = self._believed_scan("eye_in_hand", scan.points_W, scan.origins_W, duration)
        if self._fire(Fault.bad_registration):
            c, s = math.cos(self.sim.bad_scan_yaw), math.sin(self.sim.bad_scan_yaw)
            R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
            B = self._believed
            shift = B[:3, 1] * self.sim.bad_scan_shift
            warp = lambda X: (X - B[:3, 3]) @ R.T + B[:3, 3] + shift  # noqa: E731
            out = LidarScan(out.lidar, warp(out.points_W), warp(out.origins_W), out.duration_s)
        return out

    def velodyne_scan(self) -> LidarScan:
        self._scans += 1
        T = velodyne_mast_pose(self._true, self.config.sensors.velodyne.mast_height)
        scan = self.scene.velodyne_scan(T, seed=self._seed + 50000 + self._scans)
        return self._believed_scan("velodyne", scan.points_W, scan.origins_W, self.config.mission.scan_turn_s)

    @property
    def has_base_laser(self) -> bool:
        return True

    def base_laser_scan(self) -> LidarScan:
        """One SICK LMS100 scan (``sensors.sick``) from the true base pose, expressed from the
        believed one."""
        self._scans += 1
        cfg = self.config.sensors.sick
        scan = sick_scan(self.scene, self._true, cfg, seed=self._seed + 50000 + self._scans)
        return self._believed_scan("sick", scan.points_W, scan.origins_W, scan.duration_s)

    # -- gripper ------------------------------------------------------------------------------
    def _grasp_trial(self, weak: bool = False):
        """The MuJoCo trial of the scene as it now is (rebuilt after objects moved); ``weak``:
        one with the fingers' torque limits at ``sim_robot.fault_grip_scale`` (the slipped_lift fault)."""
        if weak:
            h = self.config.physics.hand
            k = self.sim.fault_grip_scale
            hand = h.model_copy(update={"proximal_torque": h.proximal_torque * k, "distal_torque": h.distal_torque * k})
            physics = self.config.physics.model_copy(update={"hand": hand})
            return GraspTrial(self.scene, "sdh", self.config.replace(physics=physics))
        if self._trial is None:
            self._trial = GraspTrial(self.scene, "sdh", self.config)
        return self._trial

    def grasp_and_lift(self, grasp_type: str, T_W_Gp: np.ndarray, T_W_Gf: np.ndarray,
                       approach_path: np.ndarray | None = None) -> GripResult:
        """As :meth:`RobotBackend.grasp_and_lift`; ``approach_path`` (K, 6), the planned straight
        line's joint path, is probed for contacts of the arm (the hand itself is MuJoCo's)."""
        if approach_path is not None and len(approach_path) > 1:
            hit = self._contact.path_contact(self._true, approach_path, self.sim.path_step)
            if hit is not None:
                return GripResult(False, 0.0, "collided", True, 0.0, {"arm_contact": hit[1]})
        trial = self._grasp_trial(weak=self._fire(Fault.slipped_lift))
        Tt = self._true_from_believed()
        res = trial.run({"type": grasp_type, "T_W_Gp": Tt @ T_W_Gp, "T_W_Gf": Tt @ T_W_Gf},
                        seed=self._seed, release=True)
        others = res.others_push_m > self.sim.others_push
        collision = res.collided or others
        failure = GripFailure(res.failure_name) if res.failure is not None else (GripFailure.others_pushed if others else None)
        details = res.to_dict()
        if res.released:
            # The hand put the object down and backed out to G_p: the scene keeps the objects
            # where the physics left them, for the next scans and trials.
            before = self.scene.element(res.object).T_W_O[:3, 3]
            self.scene.move_objects({n: np.asarray(T) for n, T in res.object_poses_end.items()})
            self._trial = None
            details["object_moved_m"] = float(np.linalg.norm(self.scene.element(res.object).T_W_O[:3, 3] - before))
            if approach_path is not None and len(approach_path):
                self._q = np.asarray(approach_path[0], float).copy()
        elif approach_path is not None and len(approach_path):
            self._q = np.asarray(approach_path[-1], float).copy()
        return GripResult(bool(res.success and not others), float(res.lift_m), failure, bool(collision),
                          float(res.sim_time_s), details)
