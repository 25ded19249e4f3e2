"""Pick's re-plan after the correction scan (3.6, loop 3): the corrected grasp first, then the
base's other reachable grasps in task order, each corrected by T_corr."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

import taskgrasp.mission.pick_state as ps


def _grasp(x: float) -> SimpleNamespace:
    Gf = np.eye(4)
    Gf[:3, 3] = (x, 0.0, 0.8)
    Gp = Gf.copy()
    Gp[0, 3] -= 0.1
    return SimpleNamespace(type="lateral", T_W_Gp=Gp, T_W_Gf=Gf)


def _t_corr() -> np.ndarray:
    c, s = np.cos(0.05), np.sin(0.05)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = (0.04, -0.03, 0.0)
    return T


def _ctx() -> SimpleNamespace:
    return SimpleNamespace(backend=SimpleNamespace(arm_configuration=lambda: np.zeros(6)))


def test_the_next_grasp_is_tried_corrected_when_the_planned_one_has_no_plan(monkeypatch):
    grasps = [_grasp(1.0), _grasp(1.1), _grasp(1.2)]
    tried = []

    def plan(ctx, T_W_B, q, Gp, Gf):
        tried.append((Gp, Gf))
        if len(tried) == 1:
            return None, "no arm plan to G_p (goal_invalid: world_collision)"
        return ("to_pre", "line"), ""

    monkeypatch.setattr(ps, "_plan_grasp", plan)
    T = _t_corr()
    g, G1p, G1f, planned, why = ps._plan_corrected(_ctx(), np.eye(4), T, grasps)
    assert g is grasps[1] and planned == ("to_pre", "line") and why == ""
    assert len(tried) == 2  # the third is not planned once the second has a plan
    np.testing.assert_allclose(tried[0][1], T @ grasps[0].T_W_Gf)
    np.testing.assert_allclose(G1p, T @ grasps[1].T_W_Gp)
    np.testing.assert_allclose(G1f, T @ grasps[1].T_W_Gf)


def test_without_any_plan_the_first_reason_is_kept(monkeypatch):
    reasons = iter(["no arm plan to G_p (goal_invalid: obstacle_collision)", "no straight line G_p -> G_f (x)"])
    monkeypatch.setattr(ps, "_plan_grasp", lambda *a: (None, next(reasons)))
    g, G1p, G1f, planned, why = ps._plan_corrected(_ctx(), np.eye(4), _t_corr(), [_grasp(1.0), _grasp(1.1)])
    assert g is None and planned is None and G1f is None
    assert why == "no arm plan to G_p (goal_invalid: obstacle_collision)"


def _rolled(roll_deg: float, tag: int) -> SimpleNamespace:
    """A horizontal side grasp (approach +x) rolled about its approach: G's y leaves the
    horizontal by roll_deg."""
    r = np.radians(roll_deg)
    Gf = np.eye(4)
    Gf[:3, 2] = (1.0, 0.0, 0.0)
    Gf[:3, 1] = (0.0, np.cos(r), np.sin(r))
    Gf[:3, 0] = np.cross(Gf[:3, 1], Gf[:3, 2])
    return SimpleNamespace(type="lateral", T_W_Gf=Gf, T_W_Gp=Gf.copy(), tag=tag)


def test_level_closing_axes_go_first_and_keep_their_order():
    from taskgrasp.mission.model_state import closing_tilt, level_first

    grasps = [_rolled(30, 0), _rolled(0, 1), _rolled(-30, 2), _rolled(180, 3), _rolled(10, 4), _rolled(90, 5)]
    assert [round(np.degrees(closing_tilt(g)), 6) for g in grasps] == [30, 0, 30, 0, 10, 90]
    assert [g.tag for g in level_first(grasps, np.radians(15))] == [1, 3, 4, 0, 2, 5]
    assert [g.tag for g in level_first(grasps, np.radians(90))] == [0, 1, 2, 3, 4, 5]
    assert [g.tag for g in level_first(grasps, 0.0)] == [1, 3, 0, 2, 4, 5]
