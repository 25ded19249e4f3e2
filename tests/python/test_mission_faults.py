"""Injected faults take the thesis's recovery path (2.5.3: abort, disable Pick, continue
modelling) and end in success or a clean, explained failure: never an exception or a hang."""

from __future__ import annotations

import numpy as np
import pytest

import taskgrasp as tg

from taskgrasp.mission import GripFailure, PickFailure
from taskgrasp.simulation import simulated_mission

#: fault -> what the log says when Pick gives up because of it, and its class (the first arm
#: trajectory after a grasping drive is the one to the correction-scan view).
RECOVERY = {
    "bad_registration": ("laser servoing failed", PickFailure.laser_servoing, None),
    "blocked_navigation": ("navigation blocked", PickFailure.navigation, None),
    "arm_abort": ("aborted", PickFailure.correction_view, None),
    "slipped_lift": ("did not lift the object (slipped); the hand put it down", PickFailure.not_lifted,
                     GripFailure.slipped),
}


@pytest.mark.parametrize("fault", sorted(RECOVERY))
def test_fault_takes_the_recovery_path(fault):
    m = simulated_mission("tin_can", base_error=(0.15, 5.0), seed=1, faults=[fault])
    res = m.run()
    words, failure, grip = RECOVERY[fault]
    back = _check_recovery(res, words)
    assert back["failure"] == failure and PickFailure(back["failure"]) is failure
    assert back["grip"] == grip
    assert m.backend.fired == [fault]


def test_a_corrected_grasp_out_of_reach_takes_the_recovery_path(monkeypatch):
    """The planner's side of loop 3 (no robot fault can make IK fail): the first corrected grasp
    has no plan from where the base stands and no short move is left."""
    import taskgrasp.mission.pick_state as pick_state

    real = pick_state._plan_corrected
    calls = [0]

    def unreachable_once(ctx, T_B, T_corr, grasps):
        calls[0] += 1
        if calls[0] == 1:
            return grasps[0], None, None, None, "IK of the corrected grasp fails (test double)"
        return real(ctx, T_B, T_corr, grasps)

    monkeypatch.setattr(pick_state, "_plan_corrected", unreachable_once)
    cfg = tg.load_config(overrides={"mission": {"correction_moves": 0}})
    res = simulated_mission("tin_can", cfg, base_error=(0.15, 5.0), seed=1).run()
    assert calls[0] >= 1
    assert _check_recovery(res, "unreachable after correction")["failure"] == PickFailure.unreachable_after_correction


def _check_recovery(res, consequence: str) -> dict:
    """The first transition out of Pick that names ``consequence``, after checking the recovery."""
    tr = [e for e in res.events if e["kind"] == "transition"]
    # The fault made a Pick attempt give up and modelling (or Pick with the remaining grasps)
    # go on: a transition back to model naming the fault's consequence.
    back = [t for t in tr if t["from"] == "pick" and t["to"] == "model" and consequence in t["reason"]]
    assert back, [t["reason"] for t in tr]
    assert "Pick disabled" in back[0]["reason"]
    after = tr[tr.index(back[0]) + 1:]
    assert after, "the mission must go on after the fault"
    assert tr[-1]["to"] == "end" and tr[-1]["reason"]
    if res.success:
        assert res.final_pose_reselected and res.collisions == 0
    else:
        assert res.reason and tr[-1]["reason"].startswith("mission failed: ")
    return back[0]


def test_a_slipped_lift_leaves_the_object_where_the_physics_put_it():
    m = simulated_mission("tin_can", base_error=(0.15, 5.0), seed=1, faults=["slipped_lift"])
    res = m.run()
    first = res.report["picks"][0]
    assert first["failure"] == "slipped" and first["lift_m"] < 0.09
    # The simulated scene now holds the can where MuJoCo left it after the put-back, and the
    # mission's next lift (from there) succeeded.
    start = tg.Scene.preset("tin_can").element("tin_can").T_W_O
    now = m.backend.scene.element("tin_can").T_W_O
    assert first["object_moved_m"] == pytest.approx(float(np.linalg.norm(now[:3, 3] - start[:3, 3])), abs=1e-9)
    assert res.success and res.collisions == 0 and res.pick_attempts >= 2


def test_a_sweep_without_returns_excludes_its_view_and_the_mission_goes_on(monkeypatch):
    from taskgrasp.backend import LidarScan

    import taskgrasp.mission.machine as machine

    m = simulated_mission("tin_can", base_error=(0.15, 5.0), seed=1)
    real = m.backend.eye_in_hand_scan
    calls = {"survey": 0, "model": 0}
    phase = ["survey"]

    def first_empty(T_W_E):
        calls[phase[0]] += 1
        scan = real(T_W_E)
        if calls[phase[0]] == 1:  # the first sweep of the survey and the first of the Model state
            return LidarScan(scan.lidar, scan.points_W[:0], scan.origins_W[:0], scan.duration_s)
        return scan

    def clear_room_then_model(ctx):
        real_clear_room(ctx)
        phase[0] = "model"

    real_clear_room = machine.clear_room
    m.backend.eye_in_hand_scan = first_empty
    monkeypatch.setattr(machine, "clear_room", clear_room_then_model)
    res = m.run()
    skipped = [e for e in res.events if e.get("what") == "world update" and e.get("rays") == 0]
    assert len(skipped) == 1 and skipped[0]["state"] == "clear_room" and not skipped[0]["inserted"]
    assert calls["survey"] >= 5 and calls["model"] >= 2
    empty = [e for e in res.events if e.get("what") == "scan empty"]
    assert len(empty) == 1 and "excluded" in empty[0]["reason"]
    scans = [e for e in res.events if e.get("what") == "scan"]
    assert scans and all(e["view"] != empty[0]["view"] for e in scans)
    tr = [e for e in res.events if e["kind"] == "transition"]
    assert tr[-1]["to"] == "end" and tr[-1]["reason"]
