"""The SDH's two-finger pinch (issue 18 item 1; docs/grasp.md "Two-finger pinch"): the two
rotating fingers turned to face each other close across the hand while the thumb stays open, so
that on a tilted approach both fingertips stand at one height. Known geometry: the preset tuna
can (d 8.6 cm, 3.4 cm tall) on its table; the failure case it answers is the fingertip type,
whose two side-by-side fingers stand 4.7 cm apart in height at pitch -45 deg."""

from __future__ import annotations

import math

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.config import default_config
from taskgrasp.grasp import GraspPlanner
from taskgrasp.grasp.gripper import GripperModel
from taskgrasp.grasp.pinch import pinch_axis, pinch_tilt
from taskgrasp.grasp.sdh_hand import T_P_G, hand_posture
from taskgrasp.mission.model_state import closing_tilt
from taskgrasp.physics import GraspTrial

UP = np.array([0.0, 0.0, 1.0])


def test_the_fingers_face_each_other_and_the_thumb_stays_open():
    hand = default_config().physics.hand
    p = hand_posture(hand, "two_finger")
    assert p.rotation == pytest.approx(math.pi / 2)
    assert p.still == ("thumb",) and p.finger_torque_scale == 1.0  # the pair pushes against itself
    assert p.closed["thumb"] == p.open["thumb"]
    for s in (0.0, 0.5, 1.0):
        assert p.at(s)["thumb"] == p.open["thumb"]
    for f in ("finger_a", "finger_b"):
        assert p.at(1.0)[f][0] > p.open[f][0] + 0.1  # the proximal joints flex inwards
    # The lateral hand, by contrast, closes its thumb.
    lat = hand_posture(hand, "lateral")
    assert lat.still == () and lat.at(1.0)["thumb"][0] > lat.open["thumb"][0] + 0.1


def test_its_closing_axis_is_g_x_the_fingers_line_the_lateral_one_g_y():
    sdh = GripperModel.named("sdh")
    assert np.allclose(np.abs(pinch_axis(sdh.type("two_finger"))), [1.0, 0.0, 0.0])
    assert np.allclose(np.abs(pinch_axis(sdh.type("lateral"))), [0.0, 1.0, 0.0])
    # In the palm frame P the two rotating fingers sit at +-P_y, which is -+G_x.
    hand = default_config().physics.hand
    G_x_in_P = T_P_G(hand)[:3, 0]
    assert np.allclose(np.abs(G_x_in_P), [0.0, 1.0, 0.0])
    assert abs(hand.finger_knuckle[1]) > 0.0


@pytest.fixture(scope="module")
def tuna_scene() -> tg.Scene:
    return tg.Scene.load("tuna_can")


@pytest.fixture(scope="module")
def tuna_plan(tuna_scene):
    """The mission's short-object planner on 3000 true surface points of the tuna can."""
    cfg = default_config()
    cloud, _ = tuna_scene.sample_surface(3000, seed=1)
    o = tuna_scene.objects[0]
    table = float(o.T_W_O[2, 3])
    planner = GraspPlanner("sdh", cfg.mission_grasp(short=True), cfg)
    plan = planner.plan(cloud, types=["fingertip", "two_finger"], task="handover", table=table)
    return plan, table, o


def test_a_flat_can_gets_level_two_finger_pinches_that_clear_the_table(tuna_plan):
    plan, table, _ = tuna_plan
    pinches = [g for g in plan.grasps if g.type == "two_finger"]
    assert pinches, plan.counts
    level = [g for g in pinches if closing_tilt(g) < math.radians(5.0)]
    assert level
    g = level[0]
    assert np.allclose(np.abs(g.closing_axis), [1.0, 0.0, 0.0])
    # The two contacts face each other across the can, at one height on its side.
    c = np.asarray(g.contacts)[:2]
    assert abs(c[0, 2] - c[1, 2]) < 0.01
    assert 0.06 < np.linalg.norm(c[0, :2] - c[1, :2]) < 0.11  # the can's 8.6 cm, within a voxel or so
    assert g.hand_dip_m == 0.0  # the open hand, swept along the approach, stays above the table


def test_the_fingertip_types_side_by_side_fingers_stand_apart_in_height(tuna_plan):
    """Why the new type: at the short pitch (-45 deg) the fingertip type's closing axis (G_y) is
    level, so its two fingers, 3.3 cm either side of G along G_x, stand 2 x 3.3 sin 45 = 4.7 cm
    apart in height and the lower one reaches the table."""
    plan, _, _ = tuna_plan
    tips = [g for g in plan.grasps if g.type == "fingertip"]
    assert tips, plan.counts
    steep = [g for g in tips if -g.T_W_Gf[2, 2] > math.sin(math.radians(40))]
    assert steep
    for g in steep:
        assert pinch_tilt(g.T_W_Gf, np.array([1.0, 0.0, 0.0]), UP) > math.radians(40)


def test_the_top_two_finger_pinch_lifts_the_tuna_can_in_mujoco_with_the_thumb_open(tuna_scene, tuna_plan):
    plan, _, _ = tuna_plan
    g = next(g for g in plan.grasps if g.type == "two_finger" and closing_tilt(g) < math.radians(5.0))
    r = GraspTrial(tuna_scene, "sdh").run(g, seed=0)
    assert r.success, r.failure
    assert r.lift_m >= 0.09
    assert r.contacts["finger_a"] > 0 and r.contacts["finger_b"] > 0
    assert r.contacts["thumb"] == 0  # the thumb stayed open: the pair alone held it


def test_the_planner_takes_a_table_plane_as_an_array(tuna_scene):
    cfg = default_config()
    cloud, _ = tuna_scene.sample_surface(1500, seed=2)
    table = float(tuna_scene.objects[0].T_W_O[2, 3])
    planner = GraspPlanner("sdh", cfg.mission_grasp(short=True), cfg)
    plane = np.array([0.0, 0.0, 1.0, -table])
    a = planner.plan(cloud, types=["two_finger"], task="handover", table=plane)
    b = planner.plan(cloud, types=["two_finger"], task="handover", table=tuple(plane))
    assert a.counts == b.counts and len(a.grasps) > 0
    assert all(np.allclose(x.T_W_Gf, y.T_W_Gf) for x, y in zip(a.grasps, b.grasps))


def test_two_finger_is_planned_on_request_only():
    """As the top grasp of "every type" the pinch lifted 15 of 19 library objects against 17
    without it (docs/grasp.md): a plan of every type leaves it out, a plan that names it has it."""
    sdh = GripperModel.named("sdh")
    assert sdh.type("two_finger").on_request and not sdh.type("lateral").on_request
    assert "two_finger" in sdh.type_names and "two_finger" not in sdh.default_type_names
    assert sdh.default_type_names == ["lateral", "tripodal", "power", "fingertip"]
    scene = tg.Scene.load("tuna_can")
    cloud, _ = scene.sample_surface(1500, seed=2)
    table = float(scene.objects[0].T_W_O[2, 3])
    cfg = default_config()
    planner = GraspPlanner("sdh", cfg.mission_grasp(short=True), cfg)
    assert "two_finger" not in planner.plan(cloud, task=None, table=table).counts
    assert planner.plan(cloud, types=["two_finger"], task=None, table=table).counts["two_finger"] > 0
    # The flag round-trips through a gripper dict and is checked.
    again = GripperModel.from_dict({"name": "sdh2", "types": {n: t.to_dict() for n, t in sdh.types.items()}})
    assert again.default_type_names == sdh.default_type_names
    from taskgrasp.errors import InvalidInputError
    bad = {"name": "g", "types": {"p": dict(sdh.type("two_finger").to_dict(), on_request="yes")}}
    with pytest.raises(InvalidInputError, match="on_request"):
        GripperModel.from_dict(bad)
