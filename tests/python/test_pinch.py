"""The level-pinch rule (grasp/pinch.py, ``grasp.level_pinch_deg``; docs/grasp.md "Level
pinches"): which types are pinches, the closing axis's tilt on known poses, and the planner's
order on a softball (level pinches first within each open-hand class, nothing else
changed), with its bad settings."""

from __future__ import annotations

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.errors import InvalidInputError
from taskgrasp.grasp import GraspPlanner, GripperModel
from taskgrasp.grasp.pinch import pinch_axis, pinch_tilt
from taskgrasp.grasp.planner import hand_blocked

SDH = GripperModel.sdh()


def rot(axis: str, deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    R = {"x": [[1, 0, 0], [0, c, -s], [0, s, c]], "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],
         "z": [[c, -s, 0], [s, c, 0], [0, 0, 1]]}[axis]
    T = np.eye(4)
    T[:3, :3] = R
    return T


def test_the_two_finger_types_are_pinches_closing_along_g_y():
    for name in ("lateral", "fingertip"):
        a = pinch_axis(SDH.type(name))
        assert a is not None and np.allclose(np.abs(a), [0.0, 1.0, 0.0])
    # Four pads (power) or three fingers (tripodal): not a pinch.
    assert pinch_axis(SDH.type("power")) is None and pinch_axis(SDH.type("tripodal")) is None


def test_a_frame_offset_turns_the_axis_into_g():
    t = SDH.type("lateral")
    from dataclasses import replace
    turned = replace(t, frame_offset=rot("z", 90.0))  # T_g_G: G is g turned 90 deg about z
    a = pinch_axis(turned)
    # g's y is G's -x after the turn (R_g_G^T y).
    assert np.allclose(a, rot("z", 90.0)[:3, :3].T @ pinch_axis(t))
    assert abs(abs(a[0]) - 1.0) < 1e-12


@pytest.mark.parametrize("roll", [0.0, 10.0, 30.0, 60.0, 90.0])
def test_the_tilt_of_a_side_grasp_is_its_roll_about_the_approach(roll):
    # A side approach along W x (G z = W x), closing axis G y level at roll 0; rolled about the
    # approach, the axis leaves the horizontal by the roll.
    T = rot("y", 90.0) @ rot("z", roll)
    assert np.allclose(T[:3, 2], [1.0, 0.0, 0.0])
    tilt = pinch_tilt(T, np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 2.0]))
    assert tilt == pytest.approx(np.radians(roll), abs=1e-9)
    # Against a tilted table the same grasp is measured from that plane's normal instead.
    n = rot("x", 20.0)[:3, :3] @ np.array([0.0, 0.0, 1.0])
    expected = np.arcsin(abs(T[:3, :3] @ np.array([0.0, 1.0, 0.0]) @ n))
    assert pinch_tilt(T, np.array([0.0, 1.0, 0.0]), n) == pytest.approx(expected, abs=1e-12)


@pytest.fixture(scope="module")
def ball_plans():
    """A softball's true surface (a sphere: pinches at every roll pass the normal test, unlike on
    a vertical can's side), planned with and without the rule."""
    scene = tg.Scene.preset("softball")
    cloud, _ = scene.sample_surface(3000, seed=1)
    params = {"quality_limit": 40}
    on = GraspPlanner("sdh", {**params, "level_pinch_deg": 15.0}).plan(cloud, table=scene.table_height)
    off = GraspPlanner("sdh", {**params, "level_pinch_deg": None}).plan(cloud, table=scene.table_height)
    return on, off


def _tilted(g) -> bool:
    a = pinch_axis(SDH.type(g.type))
    return a is not None and pinch_tilt(g.T_W_Gf, a, np.array([0.0, 0.0, 1.0])) > np.radians(15.0) + 1e-9


def test_level_pinches_come_first_within_each_open_hand_class(ball_plans):
    on, off = ball_plans
    keys = [(hand_blocked(g, tg.default_config().grasp), _tilted(g)) for g in on.grasps]
    assert keys == sorted(keys)  # within a hand class, no tilted pinch before a level grasp
    # The ball has both kinds, so the rule is exercised.
    assert any(k[1] for k in keys) and not all(k[1] for k in keys)
    # Off: the thesis's order, in which some tilted pinch comes before a level grasp of its class.
    keys_off = [(hand_blocked(g, tg.default_config().grasp), _tilted(g)) for g in off.grasps]
    assert keys_off != sorted(keys_off)


def test_the_rule_only_reorders(ball_plans):
    on, off = ball_plans

    def sig(g):
        return (g.type, g.T_W_Gf.round(9).tobytes(), g.correlation, g.force_closure)
    assert sorted(map(sig, on.grasps)) == sorted(map(sig, off.grasps))
    assert on.counts == off.counts
    # Within the level (and within the tilted) grasps of a class, the thesis's order is kept.
    level_on = [sig(g) for g in on.grasps if not _tilted(g)]
    level_off = [sig(g) for g in off.grasps if not _tilted(g)]
    hand = {sig(g): hand_blocked(g, tg.default_config().grasp) for g in on.grasps}
    assert sorted(level_on, key=lambda s: hand[s]) == sorted(level_off, key=lambda s: hand[s])


@pytest.mark.parametrize("bad", [-1.0, 90.5, "level", True])
def test_bad_limits_are_typed_errors(bad):
    with pytest.raises(InvalidInputError, match="level_pinch_deg"):
        tg.load_config(overrides={"grasp": {"level_pinch_deg": bad}})
