"""Pick's helpers (3.6, figure 2.5): the re-plan after the correction scan (the corrected grasp
first, then the base's other reachable grasps in task order, each corrected by T_corr), the
level-first grasp order, the search around a blocked B_1 and the correction scan's views."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.robot import Robot

import taskgrasp.mission.pick_state as ps
from taskgrasp.planning import StateCheck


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

    def plan(ctx, T_W_B, q, Gp, Gf, grasp_type):
        tried.append((Gp, Gf))
        assert grasp_type == "lateral"  # the line is checked in the grasp's own pre-shape
        if len(tried) == 1:
            return None, "no arm plan to G_p (goal_invalid: world_collision)", StateCheck.world_collision
        return ("to_pre", "line"), "", None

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
    monkeypatch.setattr(ps, "_plan_grasp", lambda *a: (None, next(reasons), None))
    g, G1p, G1f, planned, why = ps._plan_corrected(_ctx(), np.eye(4), _t_corr(), [_grasp(1.0), _grasp(1.1)])
    assert g is None and planned is None and G1f is None
    assert why == "no arm plan to G_p (goal_invalid: obstacle_collision)"


def _rolled(roll_deg: float, tag: int, closure: bool | None = True) -> SimpleNamespace:
    """A horizontal side grasp (approach +x) rolled about its approach: G's y leaves the
    horizontal by roll_deg; ``closure`` the planner's force-closure verdict."""
    r = np.radians(roll_deg)
    Gf = np.eye(4)
    Gf[:3, 2] = (1.0, 0.0, 0.0)
    Gf[:3, 1] = (0.0, np.cos(r), np.sin(r))
    Gf[:3, 0] = np.cross(Gf[:3, 1], Gf[:3, 2])
    return SimpleNamespace(type="lateral", T_W_Gf=Gf, T_W_Gp=Gf.copy(), tag=tag, force_closure=closure)


def test_level_closing_axes_go_first_and_keep_their_order():
    from taskgrasp.mission.model_state import closing_tilt, pick_order

    grasps = [_rolled(30, 0), _rolled(0, 1), _rolled(-30, 2), _rolled(180, 3), _rolled(10, 4), _rolled(90, 5)]
    assert [round(np.degrees(closing_tilt(g)), 6) for g in grasps] == [30, 0, 30, 0, 10, 90]
    assert [g.tag for g in pick_order(grasps, np.radians(15))] == [1, 3, 4, 0, 2, 5]
    assert [g.tag for g in pick_order(grasps, np.radians(90))] == [0, 1, 2, 3, 4, 5]
    assert [g.tag for g in pick_order(grasps, 0.0)] == [1, 3, 0, 2, 4, 5]


def test_with_pinches_only_tilted_power_grasps_are_not_held_back():
    from types import SimpleNamespace as NS

    import taskgrasp as tg
    from taskgrasp.grasp import GripperModel
    from taskgrasp.mission.model_state import deferred, level_limit, pick_order

    grasps = [_rolled(30, 0), _rolled(0, 1), _rolled(30, 2), _rolled(0, 3)]
    grasps[2].type = "power"  # tilted, but not a pinch
    planner = NS(gripper=GripperModel.sdh())
    for types, order in (("all", [1, 3, 0, 2]), ("pinches", [1, 2, 3, 0])):
        cfg = tg.load_config(overrides={"mission": {"level_closing_types": types}})
        limit = level_limit(NS(config=cfg), planner)
        assert [g.tag for g in pick_order(grasps, limit)] == order
        assert deferred(grasps[2], limit(grasps[2]), False).tilted is (types == "all")
        assert deferred(grasps[0], limit(grasps[0]), False).tilted  # a tilted lateral waits either way
    with pytest.raises(tg.InvalidInputError, match="level_closing_types"):
        tg.load_config(overrides={"mission": {"level_closing_types": "power"}})


def test_grasps_out_of_force_closure_go_last_when_asked():
    from taskgrasp.mission.model_state import deferred, pick_order

    grasps = [_rolled(0, 0, False), _rolled(30, 1, True), _rolled(0, 2, None), _rolled(30, 3, False),
              _rolled(0, 4, True)]
    # In (or not evaluated for) closure first, level before tilted in each part.
    assert [g.tag for g in pick_order(grasps, np.radians(15), closure_last=True)] == [2, 4, 1, 0, 3]
    assert [g.tag for g in pick_order(grasps, np.radians(15), closure_last=False)] == [0, 2, 4, 1, 3]
    # Only level grasps not found out of closure may pause modelling.
    assert [not any(deferred(g, np.radians(15), True)) for g in grasps] == [False, False, True, False, True]


def test_grasps_whose_pads_miss_the_surface_go_first_to_the_back():
    from taskgrasp.mission.model_state import deferred, pick_order

    grasps = [_rolled(0, 0), _rolled(30, 1), _rolled(0, 2), _rolled(0, 3, False)]
    supported = [False, True, True, True]
    assert [g.tag for g in pick_order(grasps, np.radians(15), True, supported)] == [2, 1, 3, 0]
    assert [g.tag for g in pick_order(grasps, np.radians(15), False, supported)] == [2, 3, 1, 0]
    assert deferred(grasps[0], np.radians(15), False, supported=False) == (True, False, False)


def test_within_each_deferral_grasps_whose_open_hand_fits_go_first_shallowest_dip_first():
    """The open-hand test orders the grasps of one deferral class: a 1-voxel table dip before
    a 3-voxel one, a dip alone before the same dip meeting model points; a clear grasp with its
    pads off still waits behind every supported one, and a blocked grasp may still pause
    modelling (only the deferrals decide that)."""
    from taskgrasp.mission.model_state import deferred, pick_order

    grasps = [_rolled(0, 0), _rolled(0, 1), _rolled(0, 2), _rolled(0, 3), _rolled(0, 4)]
    hands = [(3, False), (1, True), (1, False), (0, False), (0, False)]
    supported = [True, True, True, True, False]
    assert [g.tag for g in pick_order(grasps, np.radians(15), False, supported, hands)] == [3, 2, 1, 0, 4]
    assert [not any(deferred(g, np.radians(15), False, ok)) for g, ok in zip(grasps, supported)] == [
        True, True, True, True, False]


def _search_ctx(search: float) -> SimpleNamespace:
    seeds = iter(range(100, 200))
    return SimpleNamespace(
        world=None, robot=None,
        config=SimpleNamespace(mission=SimpleNamespace(correction_search=search, base_error=(0.15, 5.0),
                                                      correction_samples=40)),
        next_seed=lambda: next(seeds), log=SimpleNamespace(note=lambda *a, **k: None),
        arm_planner=lambda T: T)


def test_a_free_corrected_base_pose_is_kept(monkeypatch):
    monkeypatch.setattr(ps, "base_pose_free", lambda world, T, cfg: True)
    B1 = np.eye(4)
    B1[:2, 3] = (1.0, -0.5)
    assert ps._corrected_base(_search_ctx(0.25), B1, _t_corr(), [_grasp(1.0)]) is B1


def test_a_blocked_corrected_base_pose_is_replaced_by_the_best_free_one_nearby(monkeypatch):
    B1 = np.eye(4)
    B1[:2, 3] = (1.0, -0.5)
    # Free only on B_1's +x side; of the free poses, those with y > B_1's reach two corrected
    # grasps, the rest one.
    monkeypatch.setattr(ps, "base_pose_free", lambda world, T, cfg: T[0, 3] > 1.0 + 1e-9)
    seen = {}

    def rank(ctx, poses, grasps, reservoir, seed):
        seen["poses"], seen["grasps"], seen["reservoir"] = poses, grasps, reservoir
        return [SimpleNamespace(T_W_B=T, rank=2 if T[1, 3] > -0.5 else 1) for T in poses]

    monkeypatch.setattr(ps, "rank_in_preshape", rank)
    T = _t_corr()
    g = _grasp(1.2)
    goal = ps._corrected_base(_search_ctx(0.25), B1, T, [g])
    poses = seen["poses"]
    assert poses and all(P[0, 3] > 1.0 for P in poses) and seen["reservoir"] is None
    assert seen["grasps"][0].type == g.type  # ranked in the corrected grasp's own pre-shape
    for P in poses:  # within the search radius and the base error's yaw of B_1
        assert np.hypot(*(P[:2, 3] - B1[:2, 3])) <= 0.25 + 1e-9
        assert abs(np.degrees(np.arctan2(P[1, 0], P[0, 0]))) <= 5.0 + 1e-9
    np.testing.assert_allclose(seen["grasps"][0].T_W_Gf, T @ g.T_W_Gf)
    best = [P for P in poses if P[1, 3] > -0.5]
    nearest = min(best, key=lambda P: np.hypot(*(P[:2, 3] - B1[:2, 3])))
    assert goal is nearest
    # Nothing reaches: no goal; no search radius: no goal.
    monkeypatch.setattr(ps, "rank_in_preshape",
                        lambda *a, **k: [SimpleNamespace(T_W_B=P, rank=0) for P in a[1]])
    assert ps._corrected_base(_search_ctx(0.25), B1, T, [g]) is None
    assert ps._corrected_base(_search_ctx(0.0), B1, T, [g]) is None


def test_the_correction_views_look_at_the_object_from_the_robots_side_first():
    c = np.array([1.3, 0.0, 0.85])
    views = [np.eye(4) for _ in range(20)]
    for k, V in enumerate(views):
        V[:3, 3] = (1.3 + 1.2 * np.cos(0.3 * k), 1.2 * np.sin(0.3 * k), 1.1)
    modeller = SimpleNamespace(views=views, object_estimate=lambda: c)
    T_W_B = np.eye(4)
    T_W_B[:2, 3] = (0.5, 0.2)  # the base on the object's -x side
    cfg = tg.default_config()
    mc = cfg.mission
    robot = Robot.load(config=cfg)
    out = ps._rescan_views(SimpleNamespace(modeller=modeller, config=cfg, robot=robot), T_W_B)
    n = len(mc.rescan_distances) * len(mc.rescan_elevations_deg)
    assert len(out) == n + mc.rescan_views
    A = T_W_B @ np.array([0.10, 0.0, 0.0, 1.0])
    side = (A[:2] - c[:2]) / np.linalg.norm(A[:2] - c[:2])
    for k, T in enumerate(out[:n]):
        to_c = c - T[:3, 3]
        d = np.linalg.norm(to_c)
        assert d == pytest.approx(mc.rescan_distances[k // len(mc.rescan_elevations_deg)], abs=1e-9)
        np.testing.assert_allclose(T[:3, 0], to_c / d, atol=1e-9)  # E's x: the look direction
        assert np.dot(T[:2, 3] - c[:2], side) > 0.99 * np.linalg.norm(T[:2, 3] - c[:2])
    # Then the NBV candidates, nearest to A first.
    dist = [np.hypot(*(V[:2, 3] - A[:2])) for V in out[n:]]
    assert dist == sorted(dist) and all(any(V is W for W in views) for V in out[n:])
    # Without a model there is nothing to look at: the NBV candidates alone.
    blind = SimpleNamespace(modeller=SimpleNamespace(views=views, object_estimate=lambda: None), config=cfg, robot=robot)
    assert len(ps._rescan_views(blind, T_W_B)) == mc.rescan_views


def test_a_base_tries_bare_two_finger_pinches_after_the_other_types():
    """at_base_order: Pick's order, but grasps of a type with two contacts and no palm (the SDH's
    two_finger) after the others a base reaches; alone, they are still tried."""
    from taskgrasp.grasp.gripper import GripperModel

    ctx = SimpleNamespace(planner=SimpleNamespace(gripper=GripperModel.named("sdh")))
    types = ["two_finger", "fingertip", "two_finger", "lateral", "power"]
    grasps = [SimpleNamespace(type=t) for t in types]
    assert ps.at_base_order(ctx, grasps, (0, 1, 2, 3, 4)) == [1, 3, 4, 0, 2]
    assert ps.at_base_order(ctx, grasps, (2, 0)) == [0, 2]       # only pinches: Pick's order
    assert ps.at_base_order(ctx, grasps, (4, 1)) == [1, 4]       # no pinch: Pick's order
    assert ps.at_base_order(ctx, grasps, ()) == []
