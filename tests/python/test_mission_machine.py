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


@pytest.mark.parametrize("failure, on, restarted", [
    (PickFailure.not_lifted, True, True),        # the object may lie elsewhere: model it again
    (PickFailure.not_lifted, False, False),      # mission.remodel_after_lift off
    (PickFailure.no_ranked_base, True, False),   # nothing touched the object: its model stands
    (PickFailure.laser_servoing, True, False),
])
def test_a_failed_lift_restarts_the_model(monkeypatch, failure, on, restarted):
    calls = []
    monkeypatch.setattr(machine, "pick", lambda ctx, reselected: PickOutcome(False, "r", failure))
    monkeypatch.setattr(machine, "fold_arm", lambda ctx, bucket: True)
    monkeypatch.setattr(machine, "restart_model", lambda ctx: calls.append(ctx))
    ctx = _ctx()
    ctx.config = ctx.config.replace(mission=ctx.config.mission.model_copy(update={"remodel_after_lift": on}))
    run = machine._Run(pick_enabled=True)
    machine._pick(ctx, run, _Bar())
    assert run.end is None and not run.pick_enabled
    assert calls == ([ctx] if restarted else [])


def test_the_restarted_model_is_empty_and_the_object_prior_holds_again(monkeypatch):
    import taskgrasp.mission.model_state as ms
    notes, seeds = [], iter(range(100, 200))
    fresh = SimpleNamespace(records=[])
    monkeypatch.setattr(ms, "new_modeller", lambda ctx, seed: (setattr(fresh, "seed", seed), fresh)[1])
    ctx = SimpleNamespace(modeller=SimpleNamespace(records=[1, 2, 3]), grasps=["g"], object_handled=True,
                          next_seed=lambda: next(seeds), log=SimpleNamespace(note=lambda what, **k: notes.append((what, k))))
    ms.restart_model(ctx)
    assert ctx.modeller is fresh and fresh.seed == 100 and ctx.grasps == [] and ctx.object_handled is False
    assert notes == [("model restarted", {"reason": "a lift failed: the object may have moved", "scans_before": 3})]
