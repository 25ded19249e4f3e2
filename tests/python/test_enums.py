"""The C++ enums cross to Python as real enums (enum.Enum subclasses, compared by member), each
value spelt once: the C++ name table gives both the Python member's name and the word in the C++
messages, and the JSON outputs write that name."""

from __future__ import annotations

import enum
import json
import pickle
import re

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp import _core
from taskgrasp.mapping import LidarGateRow, WorldCell, lidar_gate
from taskgrasp.mapping.object_map import CELL_STATES
from taskgrasp.planning import ArmPlanner, NavStatus, PlanStatus, StateCheck
from taskgrasp.robot import IkStatus, Robot
from taskgrasp.sim import ElementKind

#: Every enum the extension binds, with its members in C++ order.
BOUND = {
    "StateCheck": ["valid", "joint_limits", "self_collision", "world_collision", "outside_room",
                   "obstacle_collision"],
    "PlanStatus": ["solved", "start_invalid", "goal_invalid", "goal_unreachable", "no_plan",
                   "recheck_failed"],
    "NavStatus": ["solved", "start_blocked", "goal_blocked", "no_path"],
    "CostCell": ["free", "inflated", "obstacle"],
    "IkStatus": ["solved", "attempts", "time_budget", "out_of_reach"],
    "ElementKind": ["object", "table", "floor", "wall", "obstacle"],
    "WorldCell": ["unknown", "free", "occupied"],
    "WorldSelfFilter": ["drop_ray", "free_only"],
    "Lidar": ["velodyne", "eye_in_hand"],
    "LidarGateRow": ["navigation", "not_possible", "navigation_ended", "moving_arm", "scanning"],
    "CellState": ["unknown", "free", "occupied", "frontier"],
    "RegistrationMethod": ["gicp3p", "gicp6p"],
    "RegistrationGate": ["xyz", "feature"],
    "RegistrationTrust": ["trusted", "untrusted"],
    "RegistrationTrustReason": ["ok", "too_few_points", "not_converged", "low_overlap", "high_rmse", "degenerate"],
    "BackendChoice": ["auto", "fft", "sparse"],
    "ZeroReason": ["none", "blocked", "no_information", "below_threshold"],
    "LocalisationStatus": ["trusted", "too_few_points", "poor_fit", "degenerate", "outside_window"],
}


@pytest.mark.parametrize("name", sorted(BOUND))
def test_bound_enums_are_python_enums_named_by_the_cpp_table(name):
    E = getattr(_core, name)
    assert isinstance(E, type) and issubclass(E, enum.Enum)
    assert [m.name for m in E] == BOUND[name]
    assert [m.value for m in E] == list(range(len(BOUND[name])))
    for m in E:
        assert re.fullmatch(r"[a-z][a-z0-9_]*", m.name)
        assert E[m.name] is m
        assert m != m.name  # a member is not its name: comparing with a string is always False
        assert pickle.loads(pickle.dumps(m)) is m  # results travel to worker processes


def test_every_enum_of_the_extension_is_listed():
    bound = {n for n, v in vars(_core).items() if isinstance(v, type) and issubclass(v, enum.Enum)}
    assert bound == set(BOUND)


def test_the_wrappers_export_the_bound_enums():
    assert (PlanStatus, StateCheck, NavStatus) == (_core.PlanStatus, _core.StateCheck, _core.NavStatus)
    assert (IkStatus, ElementKind) == (_core.IkStatus, _core.ElementKind)
    assert (WorldCell, LidarGateRow) == (_core.WorldCell, _core.LidarGateRow)
    assert CELL_STATES == {"unknown": 0, "free": 1, "occupied": 2, "frontier": 3}


@pytest.fixture(scope="module")
def robot() -> Robot:
    return Robot.load()


def _walled_room():
    """Room -1.5..3 x -2..2 m, freed above the floor except a slab x 0.55 .. 0.75 m."""
    w = tg.mapping.WorldOctree([-1.5, -2.0, -0.1], [3.0, 2.0, 2.5])
    T = np.eye(4)
    for a, b in ((-1.5, 0.55), (0.75, 3.0)):
        T[:3, 3] = [(a + b) / 2, 0.0, 1.2]
        w.free_box(T, [b - a - 0.04, 3.96, 2.36])
    return w


def test_cpp_messages_spell_reasons_as_the_binding_does(robot):
    planner = ArmPlanner(robot, _walled_room())
    res = planner.plan([-1.4, 1.2, 0.6, 0, 0.5, 0], [0, 1.2, 0.6, 0, 0.5, 0])
    assert res.status is PlanStatus.goal_invalid and res.goal_check is StateCheck.world_collision
    assert res.message == f"goal configuration invalid: {StateCheck.world_collision.name}"
    start = planner.plan([0, 1.2, 0.6, 0, 0.5, 0], [-1.4, 1.2, 0.6, 0, 0.5, 0])
    assert start.status is PlanStatus.start_invalid
    assert start.message.endswith(start.start_check.name)
    with pytest.raises(tg.UnknownNameError, match=", ".join(m.name for m in _core.RegistrationMethod)):
        _core.registration_method_from_string("gicp")
    with pytest.raises(tg.UnknownNameError, match="fft, sparse"):
        _core.correlation_candidates(np.zeros((2, 2, 2), np.int32), np.zeros((1, 3), np.int32),
                                     np.ones(1, np.int32), 0, "fast")


def test_lidar_gate_rows_are_members_and_log_their_names():
    g = lidar_gate(True, False)
    assert g.row is LidarGateRow.navigation_ended and g.comment == "navigation_ended"
    assert not lidar_gate(False, True).possible
    assert lidar_gate(False, True).row is LidarGateRow.not_possible


def test_json_outputs_write_the_member_names():
    scene = tg.Scene.preset("tin_can")
    doc = json.loads(scene.to_json())
    assert [o["kind"] for o in doc["objects"]] == ["object"]
    assert scene.element("table").kind is ElementKind.table
    assert scene.element("table").to_dict()["kind"] == "table"
