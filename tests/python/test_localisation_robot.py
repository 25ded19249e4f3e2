"""The base laser and the pose correction on the backends (issue 19): the simulated SICK LMS100,
SimulatedRobot.correct_base_pose, the drivers' backend without a base laser, and a mission in
simulation whose base error shrinks at every stop once localised against W."""

from __future__ import annotations

import math

import numpy as np
import pytest

from taskgrasp.config import default_config
from taskgrasp.errors import InvalidInputError
from taskgrasp.localisation import planar_error
from taskgrasp.robot import Robot
from taskgrasp.sim import Scene
from taskgrasp.sim.robot import SimulatedRobot, planar_pose
from taskgrasp.sim.sick import sick_directions, sick_mount, sick_scan
from taskgrasp.simulation import simulated_mission


@pytest.fixture(scope="module")
def sim():
    cfg = default_config()
    scene = Scene.load("tin_can", cfg)
    return SimulatedRobot(scene, Robot.load(config=cfg), cfg, seed=3, base_error=(0.15, 5.0))


def test_sick_beams_and_plane():
    cfg = default_config().sensors.sick
    d = sick_directions(cfg)
    assert d.shape == (541, 3)                       # 270 deg at 0.5 deg, both ends
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0)
    assert np.all(d[:, 2] == 0.0)
    assert math.isclose(math.degrees(math.atan2(d[0, 1], d[0, 0])), -135.0)
    assert math.isclose(math.degrees(math.atan2(d[-1, 1], d[-1, 0])), 135.0)
    np.testing.assert_allclose(sick_mount(cfg)[:3, 3], cfg.mount)


def test_sick_scan_sees_the_room_in_its_plane():
    cfg = default_config()
    scene = Scene.load("tin_can", cfg)
    T = planar_pose(-0.5, 0.4, 0.3)
    s = sick_scan(scene, T, cfg.sensors.sick, seed=1)
    assert s.stats["rays"] == 541 and len(s) > 400
    # every return in the scan plane at the mount height, within range, inside the room
    np.testing.assert_allclose(s.points_W[:, 2], cfg.sensors.sick.mount[2], atol=1e-9)
    r = np.linalg.norm(s.points_W - s.origins_W, axis=1)
    assert r.min() >= cfg.sensors.sick.min_range and r.max() <= cfg.sensors.sick.max_range
    assert np.all(np.abs(s.points_W[:, 1]) <= 3.0 + 0.05) and np.all(s.points_W[:, 0] <= 4.05)
    np.testing.assert_allclose(s.origins_W[0], (T @ sick_mount(cfg.sensors.sick))[:3, 3])


def test_correct_base_pose_makes_the_estimate_the_belief(sim):
    goal = planar_pose(-0.3, 0.5, 1.0)
    sim.move_base(np.array([[-0.3, 0.5, 1.0]]), 1.0)
    assert sim.has_base_laser
    before = sim.base_laser_scan()
    assert before.lidar == "sick" and len(before.points_W)
    T_true = sim.true_base_pose()
    np.testing.assert_allclose(sim.base_pose(), goal)
    sim.correct_base_pose(T_true)
    np.testing.assert_allclose(sim.base_pose(), T_true)
    # the base did not move, and what the robot believes is now the truth
    np.testing.assert_allclose(sim.true_base_pose(), T_true)
    np.testing.assert_allclose(sim.true_sensor_pose(sim.base_pose()), T_true, atol=1e-12)
    after = sim.base_laser_scan()
    truth = sick_scan(sim.scene, T_true, sim.config.sensors.sick, seed=0)
    # the corrected scan's returns lie where the true scan's do (within the range noise)
    assert abs(np.median(np.linalg.norm(after.points_W - after.origins_W, axis=1))
               - np.median(np.linalg.norm(truth.points_W - truth.origins_W, axis=1))) < 0.05
    np.testing.assert_allclose(after.origins_W[0], truth.origins_W[0], atol=1e-12)
    with pytest.raises(InvalidInputError):
        sim.correct_base_pose(np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(InvalidInputError):
        sim.correct_base_pose(np.full((4, 4), np.nan))


@pytest.fixture(scope="module")
def mission_run():
    return simulated_mission("tin_can", base_error=(0.15, 5.0), seed=1).run()


def test_mission_localises_every_stop_and_the_error_shrinks(mission_run):
    res = mission_run
    recs = res.report["localisation"]
    assert len(recs) >= 2
    trusted = [r for r in recs if r["status"] == "trusted"]
    assert len(trusted) >= len(recs) - 1
    for r in trusted:
        # each stop's error with the estimate is within the thesis's target, and not worse than
        # the drive left it (up to the estimate's own few mm)
        assert r["error_after_m"] < 0.02 and r["error_after_deg"] < 1.0, r
        assert r["error_after_m"] <= r["error_before_m"] + 0.005, r
    assert np.median([r["error_before_m"] for r in trusted]) > 3 * np.median([r["error_after_m"] for r in trusted])
    summary = res.to_dict()["localisation"]
    assert summary["stops"] == len(recs) and summary["trusted"] == len(trusted)
    assert summary["median_after_m"] < 0.02 and summary["median_after_deg"] < 1.0


def test_localisation_comes_before_the_turn_enters_w(mission_run):
    """At every stop the localisation event precedes that turn's world update."""
    ev = [e.get("what") for e in mission_run.events if e.get("kind") == "event"]
    for i, what in enumerate(ev):
        if what == "localisation":
            assert ev[i + 1] == "world update"


def _missions_doc(success: bool, after: list[float]) -> dict:
    run = {"success": success, "pick_attempts": 1, "localisation": {
        "stops": len(after), "trusted": len(after), "stops_before_m": [0.1] * len(after),
        "stops_before_deg": [3.0] * len(after),
        "stops_after_m": after, "stops_after_deg": [0.01] * len(after)}}
    return {"base_error": [0.15, 5.0], "seeds": 1, "first_seed": 0,
            "rows": [{"scene": "box", "types": "default", "runs": [run]}]}


def test_the_localisation_experiment_pools_stops_and_compares_successes(tmp_path):
    from taskgrasp.experiments.localisation import compare, markdown, plot

    res = compare(_missions_doc(True, [0.001, 0.003, 0.002]), _missions_doc(False, []))
    row = res["total"]
    assert row["stops"] == 3 and row["median_after_cm"] == 0.2 and row["median_before_cm"] == 10.0
    assert (row["successes_on"], row["successes_off"]) == (1, 0)
    assert "| box | 3 | 3 / 3 |" in markdown(res)
    plot(res, tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 0
    other = _missions_doc(True, [])
    other["rows"][0]["scene"] = "cone"
    with pytest.raises(InvalidInputError, match="same rows"):
        compare(_missions_doc(True, [0.001]), other)


def test_no_localisation_against_a_map_the_room_tour_built():
    """The simulation-only room tour fills W without the returns' centroids; leaf centres alone
    are half a leaf off, so the mission does not localise against them (docs/localisation.md)."""
    cfg = default_config()
    cr = cfg.mission.clear_room.model_copy(update={"mode": "tour"})
    cfg = cfg.replace(mission=cfg.mission.model_copy(update={"clear_room": cr}))
    res = simulated_mission("box", cfg, seed=0).run()
    notes = [e for e in res.events if e.get("what") == "localisation"]
    assert notes and all(e["status"] == "skipped" for e in notes)
    assert res.localisation["stops"] == 0
