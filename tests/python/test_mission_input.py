"""Bad input to the mission gives typed errors before anything moves (issue 7), the mission's
building blocks (clock, log, contact probe, simulated base error), and the CLI's errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.config import load_config
from taskgrasp.errors import InvalidInputError, UnknownNameError
from taskgrasp.mission import JSON_KEYS, BaseStatus, Mission, RobotBackend
from taskgrasp.mission.clear_room import tour_length
from taskgrasp.sim.contact import ArmContactChecker, densify_path
from taskgrasp.mission.log import EventLog, MissionClock
from taskgrasp.sim.robot import SimulatedRobot, planar_pose
from taskgrasp.simulation import simulated_mission
from taskgrasp.robot import Robot


class SpyBackend(RobotBackend):
    """Records every call; a mission built with bad input must never call it."""

    def __init__(self) -> None:
        self.calls: list[str] = []

    def _rec(self, name: str):
        self.calls.append(name)
        raise AssertionError(f"backend.{name} called")

    def base_pose(self):
        return self._rec("base_pose")

    def arm_configuration(self):
        return self._rec("arm_configuration")

    def move_base(self, waypoints, duration_s, grasping=False):
        return self._rec("move_base")

    def execute_arm(self, path, duration_s):
        return self._rec("execute_arm")

    def eye_in_hand_scan(self, T_W_E):
        return self._rec("eye_in_hand_scan")

    def velodyne_scan(self):
        return self._rec("velodyne_scan")

    def correct_base_pose(self, T_W_B):
        return self._rec("correct_base_pose")

    def true_sensor_pose(self, T_W_E):
        return self._rec("true_sensor_pose")

    def grasp_and_lift(self, grasp_type, T_W_Gp, T_W_Gf, approach_path=None):
        return self._rec("grasp_and_lift")


@pytest.mark.parametrize("kwargs, error", [
    ({"scene": "tin_can", "task": "juggle"}, UnknownNameError),
    ({"scene": "tin_can", "grasp_types": ["hook"]}, UnknownNameError),
    ({"scene": "tin_can", "base_error": (-0.1, 5.0)}, InvalidInputError),
    ({"scene": "tin_can", "base_error": (float("nan"), 5.0)}, InvalidInputError),
    ({"scene": "tin_can", "seed": -1}, InvalidInputError),
    ({"scene": "tin_can_drill", "target": "banana"}, UnknownNameError),
])
def test_bad_input_raises_typed_errors_before_anything_moves(kwargs, error):
    spy = SpyBackend()
    kwargs = dict(kwargs)
    scene = tg.Scene.preset(kwargs.pop("scene"))
    with pytest.raises(error):
        Mission(scene, spy, **kwargs)
    assert spy.calls == []


@pytest.mark.parametrize("kwargs, error", [
    ({"scene": "no_such_scene"}, UnknownNameError),
    ({"scene": "tin_can", "faults": ["meteor"]}, UnknownNameError),
    ({"scene": "tin_can", "base_error": (0.1,)}, InvalidInputError),
    ({"scene": "tin_can", "seed": 1.5}, InvalidInputError),
])
def test_bad_input_of_the_simulated_mission_is_typed(kwargs, error):
    with pytest.raises(error):
        simulated_mission(**kwargs)


def test_a_mission_needs_a_backend():
    with pytest.raises(InvalidInputError, match="needs backend"):
        Mission(tg.Scene.preset("tin_can"))


@pytest.mark.parametrize("override, error", [
    ({"mission": {"max_views": "six"}}, InvalidInputError),
    ({"mission": {"max_views": 0}}, InvalidInputError),
    ({"mission": {"task": "juggle"}}, UnknownNameError),
    ({"mission": {"registration": "icp"}}, UnknownNameError),
    ({"mission": {"base_error": [0.1]}}, InvalidInputError),
    ({"mission": {"rescan_min_overlap": 1.5}}, InvalidInputError),
    ({"sim_robot": {"faults": ["meteor"]}}, UnknownNameError),
    ({"mission": {"faults": []}}, InvalidInputError),          # faults are the simulated robot's
    ({"mission": {"no_such_key": 1}}, InvalidInputError),
    ({"mission": {"closure_last": "yes"}}, InvalidInputError),
    ({"mission": {"pad_types": "lateral"}}, InvalidInputError),
    ({"mission": {"pad_radius": -0.01}}, InvalidInputError),
    ({"mission": {"pad_min_points": -1}}, InvalidInputError),
    ({"mission": {"pad_min_points": 2.5}}, InvalidInputError),
])
def test_malformed_mission_config_is_a_typed_error(override, error):
    with pytest.raises(error):
        load_config(overrides=override)


def test_malformed_config_file_is_a_typed_error(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("mission: [1, 2\n")
    with pytest.raises(tg.errors.MalformedFileError):
        load_config(p)


def test_cli_bad_scene_exits_2_and_writes_nothing(tmp_path, capsys):
    from taskgrasp.cli import main

    out = tmp_path / "m"
    assert main(["mission", "--scene", "no_such_scene", "--out", str(out)]) == 2
    assert "unknown scene" in capsys.readouterr().err
    assert not out.exists()


def test_cli_bad_task_exits_2(tmp_path, capsys):
    from taskgrasp.cli import main

    assert main(["mission", "--scene", "tin_can", "--task", "juggle", "--out", str(tmp_path / "m")]) == 2
    assert "unknown task" in capsys.readouterr().err


def test_json_keys_are_exactly_the_issues():
    assert set(JSON_KEYS) == {"success", "end", "lift_m", "grasp_type", "task", "nbv_scans", "final_pose_reselected",
                              "total_run_s", "motion_execution_s", "base_planning_s", "nbv_planning_s",
                              "pick_planning_s", "l2_error_compensated_cm", "collisions", "localisation", "events"}


def test_clock_books_buckets_and_motion():
    clock = MissionClock()
    with clock.measure("nbv_planning"):
        sum(range(10000))
    clock.add_motion(12.5)
    clock.add_motion(-3.0)  # never negative
    assert clock.compute["nbv_planning"] > 0
    assert clock.motion_s == 12.5
    assert clock.now() == pytest.approx(clock.compute_s + 12.5)
    with pytest.raises(KeyError):
        with clock.measure("lunch"):
            pass


def test_log_records_transitions_in_order():
    log = EventLog(MissionClock())
    log.transition("clear_room", "start")
    log.note("room mapped", positions=3)
    log.transition("model", "room cleared")
    kinds = [(e["kind"], e.get("to"), e.get("what")) for e in log.events]
    assert kinds == [("transition", "clear_room", None), ("event", None, "room mapped"), ("transition", "model", None)]
    assert log.events[1]["state"] == "clear_room" and log.events[2]["from"] == "clear_room"
    assert all(a["t_s"] <= b["t_s"] for a, b in zip(log.events, log.events[1:]))


def test_tour_length_of_a_square():
    pts = [np.array([1.0, 0.0]), np.array([1.0, 1.0]), np.array([0.0, 1.0])]
    assert tour_length(pts, np.zeros(2)) == pytest.approx(4.0)


def test_densify_path_bounds_the_joint_step():
    P = np.array([np.zeros(6), np.r_[1.0, 0, 0, 0, 0, -0.5]])
    D = densify_path(P, math.radians(2.0))
    assert np.allclose(D[0], P[0]) and np.allclose(D[-1], P[-1])
    assert np.max(np.abs(np.diff(D, axis=0))) <= math.radians(2.0) + 1e-12


@pytest.fixture(scope="module")
def tin_can():
    return tg.Scene.preset("tin_can")


def test_contact_probe_sees_the_table_and_not_free_space(tin_can):
    robot = Robot.load()
    probe = ArmContactChecker(tin_can, robot, 0.05)
    home = np.asarray(robot.config.robot.home)
    assert probe.contact(np.eye(4), home) is None  # folded at the start, nothing near
    # The base pushed into the table (its centre 0.45 m from the table's edge): the folded arm,
    # 0.3 m ahead of B at deck height and above, meets the table top.
    inside = planar_pose(1.3, 0.0, 0.0)
    assert probe.contact(inside, home) is not None


def test_simulated_base_error_is_bounded_seeded_and_unknown_to_the_robot(tin_can):
    cfg = load_config()
    robot = Robot.load(config=cfg)
    errs = []
    for seed in (0, 1):
        sim = SimulatedRobot(tin_can, robot, cfg, seed=seed, base_error=(0.15, 5.0))
        goal = np.array([[0.0, 0.0, 0.0], [0.5, 0.2, 0.3]])
        res = sim.move_base(goal, 2.0)
        assert res.arrived and np.allclose(sim.base_pose(), planar_pose(0.5, 0.2, 0.3))
        T = sim.true_base_pose()
        off = np.hypot(*(T[:2, 3] - [0.5, 0.2]))
        yaw = math.atan2(T[1, 0], T[0, 0]) - 0.3
        assert off <= 0.15 + 1e-12 and abs(yaw) <= math.radians(5.0) + 1e-12
        errs.append((off, yaw))
    assert errs[0] != errs[1]
    again = SimulatedRobot(tin_can, robot, cfg, seed=0, base_error=(0.15, 5.0))
    again.move_base(np.array([[0.5, 0.2, 0.3]]), 2.0)
    assert np.hypot(*(again.true_base_pose()[:2, 3] - [0.5, 0.2])) == pytest.approx(errs[0][0])


def test_blocked_navigation_fault_does_not_move_the_base(tin_can):
    cfg = load_config()
    sim = SimulatedRobot(tin_can, Robot.load(config=cfg), cfg, seed=0, faults=("blocked_navigation",))
    res = sim.move_base(np.array([[0.5, 0.0, 0.0]]), 1.0, grasping=True)
    assert res.status is BaseStatus.blocked and np.allclose(sim.true_base_pose(), np.eye(4))
    assert sim.move_base(np.array([[0.5, 0.0, 0.0]]), 1.0, grasping=True).arrived  # fires once
