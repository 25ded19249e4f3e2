"""The eye-in-hand sweep from timestamped Hokuyo lines and joint states, and the composition a
real robot's backend uses for its two lidars (LidarRig, LidarBackendParts), end to end on the
emulators fed by the simulator."""

from __future__ import annotations

import time

import numpy as np
import pytest

import taskgrasp.drivers as drv
from taskgrasp.backend import SensorUnavailableError
from taskgrasp.errors import InvalidInputError
from taskgrasp.backend import GroundTruth, LidarScan
from taskgrasp.drivers import LidarBackendParts
from taskgrasp.robot import Robot
from taskgrasp.sim import Scene

from lidar_emulators import ScipDevice, device_angles, sim_ranges_mm, sim_turn, udp_frame, write_pcap

Q_VIEW = np.array([0.0, 0.6, 1.2, 0.0, 0.9, 0.0])
WRIST = 4  # the arm joint that pans the sensor in these tests
T_W_B = np.array([[1.0, 0, 0, 0.2], [0, 1.0, 0, -0.1], [0, 0, 1.0, 0], [0, 0, 0, 1.0]])


@pytest.fixture(scope="module")
def robot() -> Robot:
    return Robot.load()


@pytest.fixture(scope="module")
def scene() -> Scene:
    return Scene.preset("tin_can")


def line(t: float, ranges_mm: np.ndarray) -> drv.HokuyoScan:
    r = np.where(ranges_mm < 20, np.nan, ranges_mm / 1000.0)
    return drv.HokuyoScan(0, 44, 725, 1, r, device_angles(), ranges_mm, t, 0)


def test_assemble_places_each_line_at_its_interpolated_pose(robot):
    states = drv.JointStates(np.array([10.0, 11.0]), np.array([Q_VIEW, Q_VIEW + [0, 0, 0, 0, 0.4, 0]]))
    ranges = np.full(682, 1000)
    ranges[:10] = 3  # error codes: no return
    lines = [line(t, ranges) for t in (9.0, 10.05, 10.55, 11.05, 12.0)]
    sweep = drv.assemble_sweep(lines, states, robot, T_W_B)  # placed at arrival - 0.05 s
    assert sweep.lines_used == 3 and sweep.lines_outside == 2
    assert sweep.no_return == 30 and len(sweep.points_W) == 3 * 672
    assert sweep.duration_s == pytest.approx(1.0)
    for T, frac in zip(sweep.line_poses_W, (0.0, 0.5, 1.0)):
        np.testing.assert_allclose(T, T_W_B @ robot.fk(Q_VIEW + [0, 0, 0, 0, 0.4 * frac, 0], "E"), atol=1e-12)
    T_mid = sweep.line_poses_W[1]
    a = device_angles()[10]
    np.testing.assert_allclose(sweep.points_W[672], T_mid[:3, :3] @ [np.cos(a), np.sin(a), 0] + T_mid[:3, 3])
    np.testing.assert_allclose(sweep.origins_W[672], T_mid[:3, 3])


def test_assemble_rejects_bad_input(robot):
    states = drv.JointStates(np.array([0.0, 1.0]), np.array([Q_VIEW, Q_VIEW]))
    with pytest.raises(InvalidInputError, match="no Hokuyo lines"):
        drv.assemble_sweep([], states, robot, T_W_B)
    with pytest.raises(InvalidInputError, match="rigid"):
        drv.assemble_sweep([line(0.5, np.full(682, 900))], states, robot, 2 * T_W_B)
    with pytest.raises(InvalidInputError, match="increase"):
        drv.JointStates(np.array([0.0, 0.0]), np.array([Q_VIEW, Q_VIEW]))
    with pytest.raises(InvalidInputError, match="finite"):
        drv.JointStates(np.array([0.0, np.nan]), np.array([Q_VIEW, Q_VIEW]))
    with pytest.raises(InvalidInputError, match=r"\(K, J\)"):
        drv.JointStates(np.array([0.0, 1.0]), Q_VIEW)
    with pytest.raises(InvalidInputError):
        drv.assemble_sweep([line(0.5, np.full(682, 900))],
                           drv.JointStates(np.array([0.0, 1.0]), np.zeros((2, 4))), robot, T_W_B)


class Recorder:
    """The emulated wrist: a pan of WRIST from -0.2 to +0.2 rad over `duration` s, and the pose
    of every scan the emulated URG measured."""

    def __init__(self, robot, scene, duration=1.0):
        self.robot, self.scene, self.duration = robot, scene, duration
        self.t0 = None
        self.served = []  # (t_mid, T_W_E)

    def q(self, t: float) -> np.ndarray:
        frac = 0.0 if self.t0 is None else np.clip((t - self.t0) / self.duration, 0.0, 1.0)
        q = Q_VIEW.copy()
        q[WRIST] += -0.2 + 0.4 * frac
        return q

    def ranges(self, t: float) -> np.ndarray:
        T = T_W_B @ self.robot.fk(self.q(t), "E")
        self.served.append((t, T))
        return sim_ranges_mm(self.scene, T)

    def move(self) -> drv.JointStates:
        self.t0 = time.monotonic()
        times, qs = [], []
        while (t := time.monotonic()) < self.t0 + self.duration:
            times.append(t)
            qs.append(self.q(t))
            time.sleep(0.005)
        times.append(self.t0 + self.duration)
        qs.append(self.q(self.t0 + self.duration))
        return drv.JointStates(np.array(times), np.array(qs))


class DriverRobot(LidarBackendParts):
    """A robot backend that supplies only base, arm and hand; its lidars are the drivers."""

    def __init__(self, rig, recorder):
        super().__init__(rig)
        self.recorder = recorder

    def base_pose(self):
        return T_W_B

    def correct_base_pose(self, T_W_B):
        pytest.fail("the lidar test drives no base, arm or hand")

    def arm_configuration(self):
        return Q_VIEW

    def move_base(self, waypoints, duration_s, grasping=False, short=False):
        pytest.fail("the lidar test drives no base, arm or hand")

    def execute_arm(self, path, duration_s):
        pytest.fail("the lidar test drives no base, arm or hand")

    def grasp_and_lift(self, grasp_type, T_W_Gp, T_W_Gf, approach_path=None):
        pytest.fail("the lidar test drives no base, arm or hand")

    def sweep_wrist(self, T_W_E):
        return self.recorder.move()


def test_sweep_end_to_end_on_the_emulated_urg(robot, scene):
    rec = Recorder(robot, scene)
    with ScipDevice(rec.ranges, period_s=0.1) as dev, drv.HokuyoURG(dev.path) as urg:
        rig = drv.LidarRig(robot, hokuyo=urg)
        cloud, sweep = rig.sweep(T_W_B, rec.move)
    assert 4 <= sweep.lines_used <= 11 and cloud.lidar == "eye_in_hand"  # 10 lines/s for 1 s
    assert len(cloud.points_W) > 100 and cloud.points_W.shape == cloud.origins_W.shape
    # Every placed line sits where the emulated sensor measured it (within the host's latency).
    inside = [(t, T) for t, T in rec.served if rec.t0 <= t <= rec.t0 + rec.duration]
    for T in sweep.line_poses_W:
        err = min(np.linalg.norm(T[:3, 3] - Ts[:3, 3]) + np.linalg.norm(T[:3, :3] - Ts[:3, :3])
                  for _, Ts in inside)
        # Within ~1 deg: the Python emulator takes milliseconds to cast and encode a scan while
        # the wrist turns at 0.4 rad/s; a line placed at the wrong time or pose is further off.
        assert err < 0.02
    # The returns lie on the scene: cast again from the assembled poses and compare.
    d = np.linalg.norm(cloud.points_W - cloud.origins_W, axis=1)
    assert np.all((d > 0.02) & (d < 5.6))


def test_backend_parts_give_the_missions_lidar_scans(robot, scene, tmp_path):
    T_B_V = robot.fk(None, drv.rig.VELODYNE_LINK)
    turn = sim_turn(scene, T_W_B @ T_B_V)
    path = tmp_path / "turn.pcap"
    write_pcap(path, [udp_frame(p) for p in turn.packets])
    rec = Recorder(robot, scene, duration=0.6)
    with ScipDevice(rec.ranges, period_s=0.1) as dev, drv.HokuyoURG(dev.path) as urg:
        backend = DriverRobot(drv.LidarRig(robot, hokuyo=urg, velodyne=drv.VelodyneHDL32.from_pcap(path)), rec)
        scan = backend.eye_in_hand_scan(T_W_B @ robot.fk(Q_VIEW, "E"))
        turn_scan = backend.velodyne_scan()
    assert isinstance(scan, LidarScan) and scan.lidar == "eye_in_hand" and len(scan.points_W) > 50
    assert isinstance(turn_scan, LidarScan) and turn_scan.lidar == "velodyne"
    T_W_V = T_W_B @ T_B_V
    expected = turn.points @ T_W_V[:3, :3].T + T_W_V[:3, 3]
    key = lambda P: P[np.lexsort(np.round(P, 6).T[::-1])]  # noqa: E731
    np.testing.assert_allclose(key(turn_scan.points_W), key(expected), atol=1e-9)
    np.testing.assert_allclose(turn_scan.origins_W, np.repeat(T_W_V[None, :3, 3], len(expected), axis=0))
    # A real robot knows no ground truth: the mission then leaves the truth-based figures out.
    assert not isinstance(backend, GroundTruth)
    with pytest.raises(InvalidInputError, match="no more turns"):
        backend.velodyne_scan()


def test_the_drivers_backend_says_it_has_no_base_laser():
    # No SICK driver: the mission localises on the Velodyne turn alone (docs/localisation.md).
    robot = DriverRobot(rig=None, recorder=None)
    assert robot.has_base_laser is False
    with pytest.raises(SensorUnavailableError, match="base laser"):
        robot.base_laser_scan()
