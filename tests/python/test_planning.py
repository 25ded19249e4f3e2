"""taskgrasp.planning from Python: arm planner against W, base samplers and ranking with
reservoir sampling, navigation, pose correction, the reach CLI, typed errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp import cli
from taskgrasp import planning as P
from taskgrasp.planning import NavStatus, PlanStatus, StateCheck
from taskgrasp.mapping import WorldOctree
from taskgrasp.robot import Robot


@pytest.fixture(scope="module")
def robot() -> Robot:
    return Robot.load()


def _room(keep_box=None) -> WorldOctree:
    """Room -1.5..3 x -2..2 m, freed above the floor except the x-range slab of keep_box."""
    w = WorldOctree([-1.5, -2.0, -0.1], [3.0, 2.0, 2.5])
    T = np.eye(4)
    if keep_box is None:
        T[:3, 3] = [0.75, 0.0, 1.2]
        w.free_box(T, [4.46, 3.96, 2.36])
        return w
    (x0, x1) = keep_box
    for a, b in ((-1.5, x0), (x1, 3.0)):
        T[:3, 3] = [(a + b) / 2, 0.0, 1.2]
        w.free_box(T, [b - a - 0.04, 3.96, 2.36])
    return w


def _side_grasps(n: int, obj=(1.3, 0.0, 0.85)) -> list[tuple[np.ndarray, np.ndarray]]:
    out = []
    for az in np.linspace(np.pi - 0.5, np.pi + 0.5, n):
        d = -np.array([np.cos(az), np.sin(az), 0.0])
        R = np.eye(3)
        R[:, 2] = d
        R[:, 1] = [0, 0, 1]
        R[:, 0] = np.cross(R[:, 1], R[:, 2])
        Gf = np.eye(4)
        Gf[:3, :3] = R
        Gf[:3, 3] = obj
        Gp = Gf.copy()
        Gp[:3, 3] -= 0.10 * d
        out.append((Gp, Gf))
    return out


def test_arm_planner_goal_in_obstacle_fails_and_free_plan_is_checked(robot):
    # A wall slab x 0.55 .. 0.75 across the room (never observed).
    w = _room((0.55, 0.75))
    planner = P.ArmPlanner(robot, w)
    right = np.array([-1.4, 1.2, 0.6, 0, 0.5, 0])
    left = np.array([1.4, 1.2, 0.6, 0, 0.5, 0])
    assert planner.check(right) is StateCheck.valid
    assert planner.check([0, 1.2, 0.6, 0, 0.5, 0]) is StateCheck.world_collision
    res = planner.plan(right, [0, 1.2, 0.6, 0, 0.5, 0])
    assert res.status is PlanStatus.goal_invalid and res.goal_check is StateCheck.world_collision
    assert len(res.path) == 0
    res = planner.plan(right, left, seed=1, time_limit=20.0)
    assert res.success, res.message
    state, n = planner.check_path(res.path, 0.003)
    assert state is StateCheck.valid and n > len(res.path)
    with pytest.raises(tg.InvalidInputError):
        planner.plan(right, [np.nan] * 6)


def test_cartesian_line(robot):
    q = robot.configuration(np.array([0.2, 0.6, 1.4, 0, 0.8, 0]))
    T0 = robot.fk(q, "G")
    T1 = T0.copy()
    T1[:3, 3] += 0.1 * T0[:3, 2]
    line = P.cartesian_path(robot, q, T1)
    assert line.success and len(line.waypoints) == 11
    np.testing.assert_allclose(robot.fk(line.q[-1], "G")[:3, 3], T1[:3, 3], atol=0.005)


def test_line_to_pose_is_checked_against_the_obstacle_boxes(robot):
    q = np.array([0.2, 0.6, 1.4, 0, 0.8, 0])
    T_W_B = np.eye(4)
    T_W_B[:3, 3] = (0.5, -0.3, 0.0)
    T0 = T_W_B @ robot.fk(robot.configuration(q), "G")
    T1 = T0.copy()
    T1[:3, 3] += 0.1 * T0[:3, 2]
    free = P.ArmPlanner(robot, T_W_B=T_W_B).line_to_pose(q, T1)
    assert free.success and len(free.waypoints) == 11
    np.testing.assert_allclose((T_W_B @ robot.fk(free.q[-1], "G"))[:3, 3], T1[:3, 3], atol=0.005)
    # A 2 cm slab across the approach 5 - 7 cm past the line's end, where the open fingers
    # (about 7 cm past G) end up: the start, 15 cm short of it, is free, the end is not.
    box = T1.copy()
    box[:3, 3] = T1[:3, 3] + 0.06 * T0[:3, 2]
    blocked = P.ArmPlanner(robot, T_W_B=T_W_B, boxes=[(box, (0.4, 0.4, 0.02))])
    assert blocked.check(q) is StateCheck.valid
    hit = blocked.line_to_pose(q, T1)
    assert not hit.success and hit.check is StateCheck.obstacle_collision and "obstacle_collision" in hit.message
    assert 1 <= hit.failed_waypoint <= 10


def test_grasp_base_ranking_and_reservoir(robot):
    grasps = _side_grasps(6)
    bases, st = P.sample_grasp_base_poses([1.3, 0, 0.85], seed=2)
    assert st.kept == len(bases) == st.sampled
    plain = P.rank_grasp_base_poses(robot, bases, grasps, seed=1)
    assert all(b.reservoir_rank is None for b in plain)
    assert [b.rank for b in plain] == sorted((b.rank for b in plain), reverse=True)
    assert plain[0].rank > 0
    for g in plain[0].reachable:
        assert P.grasp_reachable(robot, plain[0].T_W_B, *grasps[g], seed=123)
    sampler = P.ReservoirSampler(seed=4)
    assert sampler.grid.shape == (147, 3) and sampler.clones.shape == (50, 3)
    res = P.rank_grasp_base_poses(robot, bases, grasps, reservoir=sampler, seed=1)
    assert [b.reservoir_rank for b in res] == sorted((b.reservoir_rank for b in res), reverse=True)
    assert all(b.reservoir_rank == sum(b.clones_reaching) for b in res)
    with pytest.raises(tg.InvalidInputError):
        P.rank_grasp_base_poses(robot, bases, [], seed=1)


def test_a_planner_moved_to_another_base_checks_as_one_built_there(robot):
    w = _room((0.55, 0.75))
    box = np.eye(4)
    box[:3, 3] = (0.2, 0.8, 0.9)
    here = P.ArmPlanner(robot, w, boxes=[(box, (0.2, 0.2, 0.2))])
    T = np.eye(4)
    T[:3, 3] = (-0.4, 0.3, 0.0)
    moved, built = here.at(T), P.ArmPlanner(robot, w, T, boxes=[(box, (0.2, 0.2, 0.2))])
    np.testing.assert_allclose(moved.T_W_B, T)
    np.testing.assert_allclose(here.T_W_B, np.eye(4))
    rng = np.random.default_rng(3)
    qs = rng.uniform(-2.5, 2.5, size=(200, 6))
    got = [moved.check(q) for q in qs]
    assert got == [built.check(q) for q in qs]
    assert got != [here.check(q) for q in qs] and {StateCheck.valid, StateCheck.world_collision} <= set(got)
    with pytest.raises(tg.InvalidInputError):
        here.at(np.ones((4, 4)))


def test_checked_ranking_drops_grasps_whose_states_meet_an_obstacle(robot):
    grasps = _side_grasps(6)
    bases, _ = P.sample_grasp_base_poses([1.3, 0, 0.85], seed=2)
    plain = P.rank_grasp_base_poses(robot, bases, grasps, seed=1)
    assert plain[0].rank > 0

    def planners(boxes):
        return [P.ArmPlanner(robot, T_W_B=b, boxes=boxes) for b in bases]

    # Checked, a base reaches a subset of what IK alone reaches (self-collision now counts too);
    # a box far from the arm changes nothing.
    free = P.rank_grasp_base_poses(robot, bases, grasps, seed=1, planners=planners([]))
    by_sample = {b.sample: set(b.reachable) for b in plain}
    assert all(set(b.reachable) <= by_sample[b.sample] for b in free) and free[0].rank > 0
    far = np.eye(4)
    far[:3, 3] = (-1.0, 1.5, 0.3)
    same = P.rank_grasp_base_poses(robot, bases, grasps, seed=1, planners=planners([(far, (0.1, 0.1, 0.1))]))
    assert [(b.sample, b.reachable) for b in same] == [(b.sample, b.reachable) for b in free]
    # A box where every grasp closes the hand: no grasp is reached along valid states.
    at_object = np.eye(4)
    at_object[:3, 3] = (1.3, 0.0, 0.85)
    blocked = P.rank_grasp_base_poses(robot, bases, grasps, seed=1, planners=planners([(at_object, (0.1, 0.1, 0.1))]))
    assert all(b.rank == 0 and b.reachable == () for b in blocked)
    with pytest.raises(tg.InvalidInputError, match="one per base pose"):
        P.rank_grasp_base_poses(robot, bases, grasps, seed=1, planners=planners([])[:-1])
    with pytest.raises(tg.InvalidInputError, match="another base pose"):
        P.rank_grasp_base_poses(robot, bases, grasps, seed=1, planners=planners([])[::-1])


def test_modelling_base_poses_reach_their_views(robot):
    w = _room()
    box = np.array([1.3, 0.0, 0.8])
    views = [tg.geometry.view_pose_around(box, az, 20.0, 1.2) for az in (170.0, 190.0)]  # deg
    poses, st = P.modelling_base_poses(robot, views, box, world=w, seed=3)
    assert poses and st.kept == len(poses)
    for b in poses:
        E = b.T_W_B @ robot.fk(b.q, "E")
        assert np.linalg.norm(E[:3, 3] - views[b.view][:3, 3]) <= 0.005
        assert P.base_pose_free(w, b.T_W_B)


def test_navigator_and_pose_correction():
    w = _room((1.4, 1.8))  # a wall slab across the whole room: no way through
    nav = P.Navigator(w)
    assert nav.plan([0.5, 0, 0], [1.0, 0.5, 0]).success
    blocked = nav.plan([0.5, 0, 0], [2.5, 0, 0])
    assert blocked.status is NavStatus.no_path
    free = P.Navigator(_room())
    r = free.plan([0.0, 0.0, 0.0], [2.0, 1.0, np.pi / 2])
    # In free space: straight to the point 0.5 m behind the goal, then along its heading onto it.
    assert r.success and r.length == pytest.approx(np.hypot(2.0, 0.5) + 0.5, abs=1e-6)
    from taskgrasp.config import load_config

    centre = P.Navigator(_room(), load_config(overrides={"planning": {"navigation": {"footprint": False}}}))
    assert centre.plan([0.0, 0.0, 0.0], [2.0, 1.0, np.pi / 2]).length == pytest.approx(np.hypot(2.0, 1.0), abs=1e-6)
    slow = free.plan([0.0, 0.0, 0.0], [2.0, 1.0, np.pi / 2], grasping=True)
    assert slow.duration > 4 * r.duration
    # Pose correction undoes a planar base error.
    B0 = tg.geometry.pose_from_xyz_rpy([0.4, -0.3, 0.0], [0, 0, 0.2])
    T_BG = tg.geometry.pose_from_xyz_rpy([0.8, 0.1, 0.9], [0.3, 1.2, -0.4])
    G0 = B0 @ T_BG
    delta = tg.geometry.pose_from_xyz_rpy([0.12, -0.07, 0.0], [0, 0, 0.08])
    T_corr = B0 @ np.linalg.inv(delta) @ np.linalg.inv(B0)
    G1 = P.correct_grasp_pose(T_corr, G0)
    B1 = P.correct_base_pose(T_corr, B0, G0)
    np.testing.assert_allclose(np.linalg.inv(B1) @ G1, T_BG, atol=1e-12)
    np.testing.assert_allclose((B0 @ delta) @ (np.linalg.inv(B0) @ B1), B0, atol=1e-12)


def test_reach_cli(tmp_path):
    grasps = [{"T_W_Gp": gp.tolist(), "T_W_Gf": gf.tolist(), "type": "lateral"} for gp, gf in _side_grasps(4)]
    src = tmp_path / "grasps.json"
    src.write_text(json.dumps({"grasps": grasps}))
    out = tmp_path / "reach.json"
    rc = cli.main(["reach", "--scene", "tin_can", "--grasps", str(src), "--reservoir", "20", "--samples", "12",
                      "--out", str(out)])
    doc = json.loads(out.read_text())
    assert doc["grasps"] == 4 and "timing_s" in doc and doc["sampling"]["sampled"] == 12
    assert (rc == 0) == bool(doc["base_poses"])
    for b in doc["base_poses"]:
        assert np.asarray(b["T_W_B"]).shape == (4, 4)
        assert b["rank"] == len(b["reachable_grasps"]) and b["reservoir_rank"] is not None
    empty = tmp_path / "empty.json"
    empty.write_text(json.dumps({"grasps": []}))
    assert cli.main(["reach", "--scene", "tin_can", "--grasps", str(empty), "--out", str(out)]) == 2


def test_navigator_plans_the_footprint_and_drives_straight_into_the_goal():
    import math

    from taskgrasp.config import load_config
    from taskgrasp.mapping import WorldOctree
    from taskgrasp.planning import Navigator

    cfg = load_config()
    w = WorldOctree.from_config(cfg)
    lo, hi = w.room
    T = np.eye(4)
    T[:3, 3] = (lo + hi) / 2
    w.free_box(T, hi - lo - 0.04)
    # A pillar the lidar hit (x 1.4 - 1.8, y -1.0 - 0.6, up to 2 m): seen, not merely unknown.
    ends = np.array([[x, y, z] for x in np.arange(1.45, 1.8, 0.1) for y in np.arange(-0.95, 0.6, 0.1)
                     for z in np.arange(0.15, 2.0, 0.1)])
    for _ in range(3):  # freed first, so it takes a few hits to be occupied again
        w.insert_scan(np.tile([0.5, -0.2, 1.0], (len(ends), 1)), ends)
    start, goal = (0.5, -0.2, 0.0), (2.35, -0.2, math.pi)
    nav = Navigator(w, cfg)
    body = nav.plan(start, goal)
    centre = Navigator(w, load_config(overrides={"planning": {"navigation": {"footprint": False}}})).plan(start, goal)
    assert body.success and centre.success
    pre, end = body.waypoints[-2], body.waypoints[-1]
    assert np.hypot(*(end[:2] - pre[:2])) == pytest.approx(cfg.planning.navigation.approach)
    assert math.cos(pre[2] - math.pi) == pytest.approx(1.0)       # arrives along the goal's heading
    assert not nav.footprint_clear((1.6, -0.2, 0.0)) and nav.footprint_clear((0.9, -0.2, 0.0))
    # The centre-only plan has no such approach: it turns in place at the goal.
    last = centre.waypoints[-1][:2] - centre.waypoints[-2][:2]
    assert abs(math.cos(math.atan2(last[1], last[0]) - math.pi) - 1.0) > 1e-6
    # A believed start 5 cm inside the pillar's inflation band: the footprint, longer than the
    # band is wide, already lies over the seen pillar, so no escape is taken.
    inside = (1.4 - cfg.planning.costmap.inflation_radius + 0.05, -0.2, 0.0)
    assert nav.plan(inside, (0.0, 1.0, 0.0)).status.name == "start_blocked"
    assert not nav.plan(start, goal).escaped


def test_a_start_inside_the_inflation_band_leaves_it_straight():
    """planning.navigation.start_escape: a believed start 10 cm inside the band that W's unseen
    slab (x 1.4 - 1.8 m) inflates first moves straight to the nearest free cell; off, it is
    start_blocked."""
    from taskgrasp.config import load_config

    cfg = load_config()
    w = _room((1.4, 1.8))
    inside = (1.4 - cfg.planning.costmap.inflation_radius + 0.10, 0.0, 0.0)
    out = P.Navigator(w, cfg).plan(inside, (0.0, 1.0, 0.0))
    assert out.success and out.escaped
    step = np.hypot(*(out.waypoints[1][:2] - np.asarray(inside[:2])))
    assert 0.10 - 0.03 <= step <= cfg.planning.navigation.start_escape
    off = P.Navigator(w, load_config(overrides={"planning": {"navigation": {"start_escape": 0.0}}}))
    assert off.plan(inside, (0.0, 1.0, 0.0)).status is NavStatus.start_blocked
    with pytest.raises(tg.InvalidInputError, match="start_escape"):
        load_config(overrides={"planning": {"navigation": {"start_escape": -0.1}}})
