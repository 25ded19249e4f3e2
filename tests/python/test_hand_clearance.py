"""The open SDH's shapes (grasp/sdh_hand.py) against MuJoCo's hand, and the open-hand test of
grasps (grasp/hand_clearance.py) on known geometry: a table, a box, a flat can, a lying
cylinder."""

from __future__ import annotations

from types import SimpleNamespace

import mujoco
import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.grasp.hand_clearance import hand_clearance
from taskgrasp.grasp.sdh_hand import FINGERS, T_P_G, hand_posture, open_hand
from taskgrasp.physics.model import build_model, quat_from_matrix

HAND = tg.default_config().physics.hand
TYPES = ("lateral", "tripodal", "power")


def _pose(R: np.ndarray, t) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    return T


def _grasp(kind: str, T_W_Gf: np.ndarray, depth: float = 0.10):
    T_W_Gp = T_W_Gf.copy()
    T_W_Gp[:3, 3] -= depth * T_W_Gf[:3, 2]
    return SimpleNamespace(type=kind, T_W_Gf=T_W_Gf, T_W_Gp=T_W_Gp)


def _side_on(height: float, closing_up: bool, x: float = 0.0) -> np.ndarray:
    """G at (x, 0, height), approaching along +x; the closing axis vertical or horizontal."""
    approach = np.array([1.0, 0.0, 0.0])
    closing = np.array([0.0, 0.0, 1.0]) if closing_up else np.array([0.0, 1.0, 0.0])
    R = np.column_stack([np.cross(closing, approach), closing, approach])
    return _pose(R, [x, 0.0, height])


@pytest.mark.parametrize("kind", TYPES)
def test_open_hand_matches_the_mujoco_hand(kind):
    """Every finger capsule, the palm box and the wrist where MuJoCo puts them at the open
    set-points, for a tilted grasp pose: the kinematics are the model's."""
    scene = tg.Scene.preset("box")
    m = build_model(scene, tg.default_config().physics)
    d = mujoco.MjData(m.model)
    rot = np.array([[0.0, -0.6, 0.8], [1.0, 0.0, 0.0], [0.0, 0.8, 0.6]])
    T_W_G = _pose(rot, [0.3, -0.2, 1.4])
    T_W_P = T_W_G @ np.linalg.inv(T_P_G(HAND))
    q = m.palm_qpos
    d.qpos[q:q + 3], d.qpos[q + 3:q + 7] = T_W_P[:3, 3], quat_from_matrix(T_W_P[:3, :3])
    posture = hand_posture(HAND, kind)
    joints = {"finger_a_rotation": posture.rotation, "finger_b_rotation": posture.rotation}
    for f in FINGERS:
        joints[f"{f}_proximal"], joints[f"{f}_distal"] = posture.open[f]
    for name, value in joints.items():
        d.qpos[m.model.jnt_qposadr[m.model.joint(name).id]] = value
    mujoco.mj_forward(m.model, d)
    hand = open_hand(HAND, kind)
    to_w = lambda p: p @ T_W_G[:3, :3].T + T_W_G[:3, 3]  # noqa: E731
    for i, (f, link) in enumerate((f, l) for f in FINGERS for l in ("proximal", "distal")):
        g = m.model.geom(f"{f}_{link}").id
        axis, half = d.geom_xmat[g].reshape(3, 3)[:, 2], m.model.geom_size[g][1]
        ends = np.array([d.geom_xpos[g] - half * axis, d.geom_xpos[g] + half * axis])
        ours = to_w(hand.links[i])
        if np.linalg.norm(ours[0] - ends[0]) > np.linalg.norm(ours[0] - ends[1]):
            ends = ends[::-1]  # MuJoCo's capsule axis may run either way along the link
        np.testing.assert_allclose(ours, ends, atol=1e-9, err_msg=f"{f}_{link}")
        assert m.model.geom_size[g][0] == pytest.approx(hand.link_radius)
    palm = m.model.geom("palm").id
    np.testing.assert_allclose(to_w(hand.palm_center), d.geom_xpos[palm], atol=1e-9)
    R_W_box = d.geom_xmat[palm].reshape(3, 3)
    np.testing.assert_allclose(np.abs(T_W_G[:3, :3] @ hand.palm_rotation), np.abs(R_W_box), atol=1e-9)
    np.testing.assert_allclose(hand.palm_half, m.model.geom_size[palm], atol=1e-12)
    wrist = m.model.geom("wrist").id
    np.testing.assert_allclose(to_w(hand.wrist_ends.mean(axis=0)), d.geom_xpos[wrist], atol=1e-9)


def test_fingertips_spread_open_reach_and_pass_g():
    """The open lateral SDH: every distal link ``open_reach`` from the axis along the closing
    axis G_y (the thumb at -y, the fingers at +y), 5 - 7 cm past G (the fingers' knuckles
    sit nearer the axis, so their proximal links lean out further)."""
    hand = open_hand(HAND, "lateral")
    tips = hand.links[1::2, 1]
    np.testing.assert_allclose(tips[:, 1], [-HAND.open_reach, HAND.open_reach, HAND.open_reach], atol=1e-9)
    assert tips[1, 2] == pytest.approx(tips[2, 2]) and 0.05 < tips[1, 2] < tips[0, 2] < 0.07


PLANE = np.array([0.0, 0.0, 1.0, 0.0])   # the table top at z = 0
HANDS = {t: open_hand(HAND, t) for t in TYPES}


def test_a_vertical_closing_axis_low_on_the_table_puts_a_finger_into_it():
    """A side-on lateral grasp 5 cm above the table: with the closing axis vertical the lower
    finger (8 cm from the axis, 1 cm thick) is 4 cm into the table; horizontal, the hand's
    lowest point is the palm's edge, 0.5 cm below; at 12 cm both clear."""
    low_up, low_flat, high_flat = (hand_clearance([_grasp("lateral", _side_on(h, up))], np.empty((0, 3)), HANDS,
                                                  PLANE)[0] for h, up in ((0.05, True), (0.05, False), (0.12, False)))
    assert low_up.table_m == pytest.approx(0.05 - HAND.open_reach - HAND.link_radius, abs=1e-9)
    assert not low_up.clear
    assert low_flat.table_m == pytest.approx(0.05 - HAND.palm_size[1] / 2, abs=1e-9) and not low_flat.clear
    assert high_flat.clear and high_flat.table_m > 0
    # No table: only the points count.
    assert hand_clearance([_grasp("lateral", _side_on(0.05, True))], np.empty((0, 3)), HANDS)[0].clear


def _cylinder(radius: float, length: float, axis: int, center, n: int = 4000, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = rng.uniform(0, 2 * np.pi, n)
    h = rng.uniform(-length / 2, length / 2, n)
    local = np.column_stack([radius * np.cos(a), radius * np.sin(a), h])
    order = {2: [0, 1, 2], 1: [0, 2, 1], 0: [2, 1, 0]}[axis]
    return local[:, order] + np.asarray(center, float)


def test_a_lying_cylinder_between_open_fingers_is_clear_and_a_long_one_is_not():
    """A can lying along y, grasped side-on from -x with the closing axis along y: the open
    fingers straddle a 7 cm can; a 30 cm one runs through them."""
    short = _cylinder(0.033, 0.07, axis=1, center=[0.0, 0.0, 0.2])
    long_ = _cylinder(0.033, 0.30, axis=1, center=[0.0, 0.0, 0.2])
    g = _grasp("lateral", _side_on(0.2, closing_up=False, x=0.0))
    ok, blocked = (hand_clearance([g], pts, HANDS, PLANE)[0] for pts in (short, long_))
    assert ok.clear and ok.points == 0
    assert not blocked.clear and blocked.points > 100


def test_the_approach_sweep_counts_points_the_hand_passes_through():
    """Points 5 cm behind the palm's back at G_f, beside the wrist (4.7 cm off the axis, inside
    the palm's 5.5 cm): the palm passes through them on a 10 cm or 30 cm approach, not on a 1 cm
    one, and the hand at G_f alone does not hold them."""
    T = _side_on(0.2, closing_up=False)
    local = np.random.default_rng(1).uniform(-0.003, 0.003, (50, 3)) + [0.047, 0.0, -0.20]
    pts = local @ T[:3, :3].T + T[:3, 3]
    swept = [hand_clearance([_grasp("lateral", T, depth=d)], pts, HANDS)[0] for d in (0.0, 0.01, 0.10, 0.30)]
    assert [s.points for s in swept][:2] == [0, 0] and swept[0].clear and swept[1].clear
    assert swept[2].points == 50 and swept[3].points == 50 and not swept[2].clear


def test_a_flat_can_from_above_needs_the_fingers_clear_of_the_table():
    """A tuna can (8.6 x 3.4 cm) on the table, grasped top-down at its centre: the open
    fingertips pass G by 7 cm and reach 5.3 cm into the table; raised 6 cm they clear it."""
    R = np.diag([1.0, -1.0, -1.0])  # approach straight down
    can = _cylinder(0.043, 0.034, axis=2, center=[0.0, 0.0, 0.017])
    low = hand_clearance([_grasp("lateral", _pose(R, [0, 0, 0.017]))], can, HANDS, PLANE)[0]
    high = hand_clearance([_grasp("lateral", _pose(R, [0, 0, 0.017 + 0.08]))], can, HANDS, PLANE)[0]
    assert not low.clear and low.table_m < -0.05
    assert high.table_m > 0


def test_a_type_without_a_hand_is_not_judged():
    g = _grasp("hook", _side_on(0.2, False))
    assert hand_clearance([g], np.empty((0, 3)), HANDS, PLANE) == [None]


def test_results_are_per_grasp_in_order():
    """The result is per grasp, in order, whatever the other grasps are."""
    gs = [_grasp("lateral", _side_on(h, True)) for h in (0.05, 0.20, 0.05)]
    r = hand_clearance(gs, np.empty((0, 3)), HANDS, PLANE)
    assert [x.clear for x in r] == [False, True, False]


def _inside_static(hand, q: np.ndarray) -> np.ndarray:
    """Points q (M, 3, in G) inside the open hand standing still: box, cylinder, capsules."""
    half = np.abs(hand.palm_rotation) @ hand.palm_half
    hit = np.all(np.abs(q - hand.palm_center) <= half, axis=1)
    w0, w1 = hand.wrist_ends
    hit |= ((np.hypot(q[:, 0] - w0[0], q[:, 1] - w0[1]) <= hand.wrist_radius)
            & (q[:, 2] >= min(w0[2], w1[2])) & (q[:, 2] <= max(w0[2], w1[2])))
    for a, b in hand.links:
        ab = b - a
        s = np.clip((q - a) @ ab / (ab @ ab), 0.0, 1.0)
        hit |= np.linalg.norm(q - (a + s[:, None] * ab), axis=1) <= hand.link_radius
    return hit


@pytest.mark.parametrize("kind", TYPES)
def test_the_exact_sweep_matches_the_hand_sampled_along_the_approach(kind):
    # An independent answer: the hand stood at 200 steps along the approach. Every point the
    # samples catch is inside the exact sweep, and the sweep adds only points between samples.
    rng = np.random.default_rng(3)
    hand = HANDS[kind]
    points = rng.uniform([-0.15, -0.15, -0.05], [0.15, 0.15, 0.45], size=(2000, 3))
    grasps, sampled = [], []
    for k in range(8):
        R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        R *= np.sign(np.linalg.det(R))
        T = _pose(R, rng.uniform(-0.05, 0.05, 3) + [0, 0, 0.2])
        depth = float(rng.uniform(0.0, 0.12))
        grasps.append(_grasp(kind, T, depth))
        q = (points - T[:3, 3]) @ T[:3, :3]  # in G_f
        caught = np.zeros(len(points), bool)
        for s in np.linspace(0.0, 1.0, 200):
            caught |= _inside_static(hand, q + [0.0, 0.0, s * depth])
        sampled.append(int(caught.sum()))
    exact = [r.points for r in hand_clearance(grasps, points, HANDS, None)]
    assert sum(sampled) > 300  # the points do meet the hands
    for e, s in zip(exact, sampled):
        assert s <= e <= s + max(2, 0.03 * s)


def test_the_swept_hand_count_refuses_bad_input():
    from taskgrasp import _core
    from taskgrasp.errors import InvalidInputError
    from taskgrasp.grasp.hand_clearance import _swept

    hand = _swept(HANDS["lateral"])
    P, T = np.zeros((4, 3)), [np.eye(4)]
    assert _core.points_in_swept_hand(P, T, [0.1], hand) == [4 * int(_inside_static(HANDS["lateral"], P[:1])[0])]
    with pytest.raises(InvalidInputError, match="depths for"):
        _core.points_in_swept_hand(P, T, [0.1, 0.2], hand)
    with pytest.raises(InvalidInputError, match="finite and >= 0"):
        _core.points_in_swept_hand(P, T, [-0.1], hand)
    with pytest.raises(InvalidInputError, match="pose 0"):
        _core.points_in_swept_hand(P, [2 * np.eye(4)], [0.1], hand)
    with pytest.raises(InvalidInputError, match="points"):
        _core.points_in_swept_hand(np.full((2, 3), np.nan), T, [0.1], hand)


def test_unseen_space_in_the_hands_path_counts_like_model_points():
    """The long lying can of the test above, seen only as its middle 7 cm: its unseen ends,
    given as unknown space, are where the open fingers pass, so the grasp is not clear; they
    count exactly as the same points given as model points do, and unseen space away from the
    hand counts nothing."""
    seen = _cylinder(0.033, 0.07, axis=1, center=[0.0, 0.0, 0.2])
    whole = _cylinder(0.033, 0.30, axis=1, center=[0.0, 0.0, 0.2])
    unseen = whole[np.abs(whole[:, 1]) > 0.035]
    g = _grasp("lateral", _side_on(0.2, closing_up=False, x=0.0))
    with_unknown = hand_clearance([g], seen, HANDS, PLANE, unknown=unseen)[0]
    as_points = hand_clearance([g], unseen, HANDS, PLANE)[0]
    assert with_unknown.points == 0 and with_unknown.unknown == as_points.points > 100
    assert not with_unknown.clear
    far = unseen + [0.5, 0.0, 0.0]
    r = hand_clearance([g], seen, HANDS, PLANE, unknown=far)[0]
    assert r.clear and r.unknown == 0
    # No unknown space given: the count is 0 and the verdict is the points' alone.
    assert hand_clearance([g], seen, HANDS, PLANE)[0].unknown == 0
