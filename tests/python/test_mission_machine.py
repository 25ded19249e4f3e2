"""The state machine's own bookkeeping (figure 2.3): how one Model or Pick pass moves the run on,
and how the mission's end is named, on fakes of the states (no robot, no simulation)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

import taskgrasp.mission.machine as machine
from taskgrasp.config import default_config
from taskgrasp.mission import MissionEnd
from taskgrasp.mission.model_state import ModelStep
from taskgrasp.mission.pick_failure import PickFailure
from taskgrasp.mission.pick_state import PickOutcome


class _Bar:
    def update(self, n):
        pass

    def set_postfix(self, **kw):
        pass


def _ctx():
    log = SimpleNamespace(transition=lambda *a, **k: None, note=lambda *a, **k: None)
    return SimpleNamespace(config=default_config(), grasps=[], log=log,
                           modeller=SimpleNamespace(records=[1]))


@pytest.mark.parametrize("step, grasps, pick_enabled, end", [
    (ModelStep.scanned, 2, True, None),                          # a level grasp pauses modelling
    (ModelStep.scanned, 0, False, None),                         # model on
    (ModelStep.empty, 5, False, None),                           # nothing planned on an empty sweep
    (ModelStep.budget, 3, True, None),                           # Pick gets what is left
    (ModelStep.budget, 0, False, MissionEnd.no_grasp_views_spent),
    (ModelStep.terminated, 0, False, MissionEnd.no_grasp_modelling_ended),
])
def test_a_model_pass(monkeypatch, step, grasps, pick_enabled, end):
    monkeypatch.setattr(machine, "model_step", lambda ctx: step)
    monkeypatch.setattr(machine, "plan_grasps", lambda ctx, level_only=False: grasps)
    run = machine._Run()
    machine._model(_ctx(), run, _Bar())
    assert run.pick_enabled is pick_enabled and run.end is end
    assert (run.reason != "") is (end is not None)


@pytest.mark.parametrize("success, attempts_before, end, enabled_after", [
    (True, 0, MissionEnd.lifted, True),
    (False, 0, None, False),                                  # loop 2: modelling goes on
])
def test_a_pick_pass(monkeypatch, success, attempts_before, end, enabled_after):
    failure = None if success else PickFailure.no_ranked_base
    monkeypatch.setattr(machine, "pick", lambda ctx, reselected: PickOutcome(success, "r", failure))
    monkeypatch.setattr(machine, "fold_arm", lambda ctx, bucket: True)
    run = machine._Run(pick_enabled=True, attempts=attempts_before)
    machine._pick(_ctx(), run, _Bar())
    assert run.attempts == attempts_before + 1 and run.end is end and run.pick_enabled is enabled_after


def test_pick_attempts_spent_end_the_mission(monkeypatch):
    monkeypatch.setattr(machine, "pick", lambda ctx, reselected: pytest.fail("no attempt is left"))
    n = default_config().mission.max_pick_attempts
    run = machine._Run(pick_enabled=True, attempts=n)
    machine._pick(_ctx(), run, _Bar())
    assert run.end is MissionEnd.pick_attempts_spent and str(n) in run.reason
