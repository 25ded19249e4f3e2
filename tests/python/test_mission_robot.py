"""A mission on a backend that is not the simulated robot: nothing of the mission may read a
scene (the room comes from the survey, the model from the backend's sweeps), which is what a
real robot's driver gets. The backend here wraps the simulated robot and hides everything a
real one would not know (the scene, where its sensor really was)."""

from __future__ import annotations

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.errors import InvalidInputError
from taskgrasp.mission import Mission
from taskgrasp.backend import RobotBackend
from taskgrasp.sim.robot import SimulatedRobot
from taskgrasp.modelling import ObjectModeller
from taskgrasp.robot import Robot

ERROR = (0.15, 5.0)
SEED = 0


class OpaqueRobot(RobotBackend):
    """Every call goes to a SimulatedRobot, but the mission sees only the RobotBackend
    interface, and the true sensor pose is unknown (None), as on hardware."""

    def __init__(self, sim: SimulatedRobot) -> None:
        self._sim = sim
        self.calls: dict[str, int] = {}

    def _count(self, name: str) -> None:
        self.calls[name] = self.calls.get(name, 0) + 1

    def base_pose(self):
        return self._sim.base_pose()

    def arm_configuration(self):
        return self._sim.arm_configuration()

    def move_base(self, waypoints, duration_s, grasping=False, short=False):
        self._count("move_base")
        return self._sim.move_base(waypoints, duration_s, grasping=grasping, short=short)

    def execute_arm(self, path, duration_s):
        self._count("execute_arm")
        return self._sim.execute_arm(path, duration_s)

    def eye_in_hand_scan(self, T_W_E):
        self._count("eye_in_hand_scan")
        return self._sim.eye_in_hand_scan(T_W_E)

    def velodyne_scan(self):
        self._count("velodyne_scan")
        return self._sim.velodyne_scan()

    def correct_base_pose(self, T_W_B):
        self._count("correct_base_pose")
        return self._sim.correct_base_pose(T_W_B)

    def true_sensor_pose(self, T_W_E):
        return None

    def grasp_and_lift(self, grasp_type, T_W_Gp, T_W_Gf, approach_path=None):
        self._count("grasp_and_lift")
        return self._sim.grasp_and_lift(grasp_type, T_W_Gp, T_W_Gf, approach_path=approach_path)


def _opaque(scene_name: str, seed: int):
    cfg = tg.default_config()
    scene = tg.Scene.preset(scene_name)
    cfg = cfg.replace(mission=cfg.mission.model_copy(update={"base_error": ERROR}))
    sim = SimulatedRobot(scene, Robot.load(config=cfg), cfg, seed=seed)
    return scene, OpaqueRobot(sim)


@pytest.fixture(scope="module")
def robot_run():
    scene, robot = _opaque("tin_can", SEED)
    res = Mission(None, base_error=ERROR, seed=SEED, backend=robot, object_region=scene.object_region).run()
    return res, robot


def test_mission_without_a_scene_lifts_the_tin_can(robot_run):
    res, robot = robot_run
    assert res.success, res.reason
    assert res.lift_m >= 0.09
    assert res.scene == "robot"
    # The room was mapped by the robot's own sensors: drives, arm sweeps and Velodyne turns.
    assert robot.calls["velodyne_scan"] >= 1 and robot.calls["eye_in_hand_scan"] >= 5
    mapped = [e for e in res.events if e.get("what") == "room mapped"]
    assert len(mapped) == 1 and mapped[0]["mode"] == "survey" and mapped[0]["views"] >= 5


def test_mission_without_a_scene_has_no_truth_figures(robot_run):
    res, _ = robot_run
    scans = [e for e in res.events if e.get("what") == "scan"]
    assert scans, "the model was built from the backend's sweeps"
    assert all(e["coverage"] is None and e["object_error_cm"] is None for e in scans)


def test_mission_without_a_scene_writes_its_report(robot_run, tmp_path):
    res, _ = robot_run
    from taskgrasp.mission.report import write_report

    path = tmp_path / "report.html"
    write_report(res, path, tg.default_config())
    html = path.read_text()
    assert "taskgrasp mission: robot" in html and html.count("<img") >= 3


def test_mission_without_a_scene_needs_a_backend_and_a_region():
    scene, robot = _opaque("tin_can", 0)
    with pytest.raises(InvalidInputError, match="backend"):
        Mission(None, object_region=scene.object_region)
    with pytest.raises(InvalidInputError, match="object_region"):
        Mission(None, backend=robot)
    with pytest.raises(InvalidInputError, match="object_region"):
        Mission(None, backend=robot, object_region=(np.eye(4), [0.5, 0.5]))
    with pytest.raises(InvalidInputError, match="object_region"):
        Mission(None, backend=robot, object_region=(np.eye(4), [0.5, -0.5, 0.3]))
    with pytest.raises(InvalidInputError, match="object_region"):
        Mission(None, backend=robot, object_region=np.eye(4))
    with pytest.raises(InvalidInputError, match="target needs the simulated scene"):
        Mission(None, backend=robot, object_region=scene.object_region, target="tin_can")


def test_tour_clear_room_needs_the_simulated_scene():
    scene, robot = _opaque("tin_can", 0)
    cfg = tg.load_config(overrides={"mission": {"clear_room": {"mode": "tour"}}})
    with pytest.raises(InvalidInputError, match="tour"):
        Mission(None, robot, cfg, object_region=scene.object_region)


def test_modeller_without_a_scene_integrates_the_callers_scans():
    scene = tg.Scene.preset("tin_can")
    T_O, size = scene.object_region
    m = ObjectModeller(None, region=(T_O, size), use_world=False)
    with_scene = ObjectModeller(scene, use_world=False)
    choice = m.next_view()
    T = m.views[choice[0]]
    scan = scene.scan(T_W_E=T, seed=5)
    rec = m.integrate_scan(choice, scan.points_W, scan.origins_W, T_W_B=np.eye(4))
    ref = with_scene.integrate_scan(choice, scan.points_W, scan.origins_W, T_W_B=np.eye(4))
    assert rec.coverage is None and ref.coverage is not None and ref.coverage > 0.2
    assert len(m.model) == len(with_scene.model) > 100
    np.testing.assert_allclose(m.model.points, with_scene.model.points)
    with pytest.raises(InvalidInputError, match="integrate_scan"):
        m.step()


def test_modeller_without_a_scene_bad_input():
    T_O = np.eye(4)
    with pytest.raises(InvalidInputError, match="region"):
        ObjectModeller(None, use_world=False)
    with pytest.raises(InvalidInputError, match="use_world"):
        ObjectModeller(None, region=(T_O, [0.5, 0.5, 0.3]))
    with pytest.raises(InvalidInputError, match="size"):
        ObjectModeller(None, region=(T_O, [0.5, 0.0, 0.3]), use_world=False)
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(InvalidInputError):
        ObjectModeller(None, region=(bad, [0.5, 0.5, 0.3]), use_world=False)
