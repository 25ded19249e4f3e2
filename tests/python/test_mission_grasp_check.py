"""The mission's grasp check (mission.physics_check, Mission(grasp_check=)): the order it makes
on known flags, a check that passes everything changing nothing in a whole mission, the check's
inputs, the physics check's answer without a table or an object, and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from taskgrasp.config import load_config
from taskgrasp.errors import InvalidInputError
from taskgrasp.mission import Mission
from taskgrasp.mission.model_state import checked_order
from taskgrasp.physics import reconstruction_lifts
from taskgrasp.simulation import simulated_mission


def test_failed_grasps_go_last_and_leave_the_part_that_pauses_modelling():
    grasps = list("abcdefg")            # a, b, c may pause modelling (level 3)
    order, level = checked_order(grasps, 3, [True, False, True, True, False])
    assert order == ["a", "c", "d", "f", "g", "b", "e"] and level == 2
    # Every grasp passed, or none was checked: nothing moves.
    assert checked_order(grasps, 3, [True] * 7) == (grasps, 3)
    assert checked_order(grasps, 3, []) == (grasps, 3)
    # All the level ones failed: none pauses modelling.
    assert checked_order(grasps, 2, [False, False]) == (["c", "d", "e", "f", "g", "a", "b"], 0)


def test_a_check_that_passes_everything_changes_nothing():
    """The tin can at seed 0 with a check that passes every grasp is the mission without one,
    event for event; the check saw the model (N, 3 points in W), a table plane and at most
    physics_check grasps at a time."""
    seen = []

    def record(points, plane, grasps):
        seen.append((np.asarray(points).shape, None if plane is None else np.asarray(plane).shape, len(grasps)))
        return [True] * len(grasps)

    plain = simulated_mission("tin_can", seed=0).run()  # physics_check 0: no check
    cfg = load_config(overrides={"mission": {"physics_check": 4}})
    backend_run = simulated_mission("tin_can", cfg, seed=0)
    checked = Mission(backend_run.scene, backend_run.backend, backend_run.config, seed=0, robot=backend_run.robot,
                      grasp_check=record).run()
    assert seen and all(s[0][1] == 3 and s[0][0] > 0 and s[1] == (4,) and 1 <= s[2] <= 4 for s in seen)
    assert checked.to_dict()["end"] == plain.to_dict()["end"] and checked.pick_attempts == plain.pick_attempts
    strip = lambda r: [{k: v for k, v in e.items() if k not in ("t_s", "seconds")} for e in r.to_dict()["events"]]  # noqa: E731
    assert strip(checked) == strip(plain)


def test_the_physics_check_says_nothing_without_a_table_or_an_object():
    grasps = [object(), object()]
    assert reconstruction_lifts(np.zeros((10, 3)), None, grasps) == [True, True]
    table_only = np.column_stack([np.random.default_rng(0).uniform(1.1, 1.5, (300, 2)), np.full(300, 0.72)])
    assert reconstruction_lifts(table_only, np.array([0.0, 0.0, 1.0, -0.72]), grasps) == [True, True]
    assert reconstruction_lifts(table_only, np.array([0.0, 0.0, 1.0, -0.72]), []) == []


def test_a_grasp_check_must_be_callable():
    m = simulated_mission("tin_can", seed=0)
    with pytest.raises(InvalidInputError, match="callable"):
        Mission(m.scene, m.backend, m.config, robot=m.robot, grasp_check="mujoco")
