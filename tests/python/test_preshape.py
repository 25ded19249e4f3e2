"""The hand the arm planner checks at G_p and on the line to G_f is the hand the MuJoCo trial
opens there (Robot.preshape, ArmPlanner(hand=)), and grasps of different pre-shapes are ranked
each in its own hand (mission/preshape_rank.py)."""

from types import SimpleNamespace

import numpy as np
import pytest

from taskgrasp.config import load_config
from taskgrasp.errors import InvalidInputError, UnknownNameError
from taskgrasp.grasp.sdh_hand import open_hand
from taskgrasp.mission import preshape_rank
from taskgrasp.planning import ArmPlanner, RankedBase, StateCheck
from taskgrasp.robot import Robot

#: The URDF links of each physics finger, in open_hand's link order (thumb, finger_a, finger_b).
DISTAL = ("sdh_thumb_distal", "sdh_finger_1_distal", "sdh_finger_2_distal")


@pytest.fixture(scope="module")
def robot() -> Robot:
    return Robot.load()


@pytest.mark.parametrize("grasp_type", ["lateral", "tripodal", "power", "fingertip", "two_finger"])
def test_the_urdf_hand_in_a_preshape_is_the_hand_the_physics_opens(robot, grasp_type):
    # Each distal link's base and tip in the grasp frame G, from the URDF at the pre-shape and
    # from physics.hand's kinematics: a wrong joint map, sign, or a G turned about the approach
    # (the thumb on the wrong side) moves them by centimetres.
    poses = robot.link_poses(robot.configuration(hand=grasp_type))
    T_G_B = np.linalg.inv(poses["grasp_frame"])
    hand = open_hand(robot.config.physics.hand, grasp_type)
    length = robot.config.physics.hand.distal_length
    for k, link in enumerate(DISTAL):
        T = T_G_B @ poses[link]
        base, tip = T[:3, 3], (T @ np.array([0.0, 0.0, length, 1.0]))[:3]
        np.testing.assert_allclose(base, hand.links[2 * k + 1, 0], atol=1e-4)
        np.testing.assert_allclose(tip, hand.links[2 * k + 1, 1], atol=1e-4)


def test_the_preshape_changes_only_the_hand(robot):
    moving, shaped = robot.configuration(), robot.configuration(hand="lateral")
    arm = list(robot.arm_indices)
    np.testing.assert_array_equal(moving[arm], shaped[arm])
    changed = {robot.joint_names[i] for i in np.flatnonzero(np.abs(moving - shaped) > 1e-9)}
    assert changed and all(name.startswith("sdh_") for name in changed)


def test_an_unknown_grasp_type_has_no_preshape(robot):
    with pytest.raises(UnknownNameError, match="no posture"):
        robot.configuration(hand="suction")
    with pytest.raises(UnknownNameError):
        ArmPlanner(robot, hand="suction")


def test_a_hand_joint_map_with_a_wrong_finger_is_refused():
    with pytest.raises(InvalidInputError, match="hand_joints"):  # a finger needs (proximal, distal)
        load_config(overrides={"robot": {"hand_joints": {"thumb": ["sdh_thumb_proximal_joint"]}}})
    with pytest.raises(InvalidInputError, match="hand_joints"):  # a fourth finger the physics lacks
        load_config(overrides={"robot": {"hand_joints": {"pinky": ["a", "b"]}}})


def test_the_planner_checks_the_hand_it_is_given(robot):
    # A slab across the approach 7.1 - 7.6 cm past G: the hand as it moves (proximal links at
    # -20 deg, fingertips about 7.5 cm past G) reaches into it, the lateral pre-shape (fingers
    # splayed to 8 cm from the axis, fingertips at most 6.9 cm past G) stays short of it.
    q = robot.arm_values(robot.configuration())
    T_W_G = robot.fk(q)
    T_box = T_W_G.copy()
    T_box[:3, 3] = T_W_G[:3, :3] @ np.array([0.0, 0.0, 0.0735]) + T_W_G[:3, 3]
    boxes = [(T_box, np.array([0.4, 0.4, 0.005]))]
    assert ArmPlanner(robot, boxes=boxes).check(q) is StateCheck.obstacle_collision
    assert ArmPlanner(robot, boxes=boxes, hand="lateral").check(q) is StateCheck.valid
    assert ArmPlanner(robot, boxes=boxes, hand="lateral").at(np.eye(4)).check(q) is StateCheck.valid


def _ctx(robot, calls):
    return SimpleNamespace(robot=robot, config=SimpleNamespace(mission=SimpleNamespace(rank_collision_free=False)),
                           arm_planner=lambda T, hand=None: calls.append(hand))


def test_grasps_of_two_preshapes_are_ranked_each_in_its_own_hand_and_summed(robot, monkeypatch):
    # lateral and tripodal differ (finger rotation 0 / 60 deg); lateral and power share one.
    grasps = [SimpleNamespace(type=t) for t in ("lateral", "tripodal", "power", "tripodal")]
    bases = [np.eye(4) * 1.0 for _ in range(3)]
    seen = []

    def rank(robot_, bases_, part, reservoir, seed, config, planners):
        seen.append([g.type for g in part])
        if part[0].type == "lateral":  # base 1 reaches both (part indices 0, 1), base 2 none
            return [RankedBase(1, bases_[1], 2, (0, 1), 5, (3, 2)), RankedBase(0, bases_[0], 1, (1,), 1, (1,)),
                    RankedBase(2, bases_[2], 0, (), 0, ())]
        return [RankedBase(2, bases_[2], 2, (0, 1), 4, (2, 2)), RankedBase(0, bases_[0], 1, (0,), 4, (4,)),
                RankedBase(1, bases_[1], 0, (), 0, ())]

    monkeypatch.setattr(preshape_rank, "rank_grasp_base_poses", rank)
    out = preshape_rank.rank_in_preshape(_ctx(robot, []), bases, grasps, sampler=object(), seed=3)
    assert seen == [["lateral", "power"], ["tripodal", "tripodal"]]
    by_sample = {r.sample: r for r in out}
    # reachable indexes the whole list: lateral part (0 -> 0, 1 -> 2), tripodal part (0 -> 1, 1 -> 3).
    assert by_sample[0].reachable == (1, 2) and by_sample[0].rank == 2 and by_sample[0].reservoir_rank == 5
    assert by_sample[0].clones_reaching == (4, 1)
    assert by_sample[1].reachable == (0, 2) and by_sample[1].clones_reaching == (3, 2)
    assert by_sample[2].reachable == (1, 3) and by_sample[2].rank == 2
    # Best first by the summed reservoir rank (5, 5, 4), ties in base order.
    assert [r.sample for r in out] == [0, 1, 2]


def test_with_collision_checks_each_part_gets_planners_in_its_own_hand(robot, monkeypatch):
    grasps = [SimpleNamespace(type=t) for t in ("power", "tripodal")]
    calls = []
    ctx = _ctx(robot, calls)
    ctx.config.mission.rank_collision_free = True
    monkeypatch.setattr(preshape_rank, "rank_grasp_base_poses",
                        lambda *a, **k: [RankedBase(i, b, 0, ()) for i, b in enumerate(a[1])])
    out = preshape_rank.rank_in_preshape(ctx, [np.eye(4), np.eye(4)], grasps, sampler=None, seed=0)
    assert calls == ["power", "power", "tripodal", "tripodal"] and len(out) == 2
