"""The modelling loop on the simulated robot: coverage grows, the loop terminates, and the CLI
writes what it says."""

import json

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.cli import main
from taskgrasp.errors import InvalidInputError, UnknownNameError
from taskgrasp.modelling import ObjectModeller, ScanDrop


@pytest.fixture(scope="module")
def tin_can_run():
    m = ObjectModeller(tg.Scene.preset("tin_can"), seed=0)
    return m, m.run(max_views=10)


def test_the_tin_can_reaches_90_percent_and_terminates(tin_can_run):
    # Thesis 3.4.2: the loop ends when every CR is zero; the tin can is covered in a few views.
    m, res = tin_can_run
    assert res.terminated
    assert res.coverage >= 0.9
    assert res.views_to_90 is not None and res.views_to_90 <= len(res.views) <= 10
    cov = [v.coverage for v in res.views]
    assert all(b >= a - 1e-9 for a, b in zip(cov, cov[1:]))  # merging never loses coverage
    assert len({v.view for v in res.views}) == len(res.views)  # no view scanned twice
    assert res.views[0].cr == 0.0 and all(v.cr > 0 for v in res.views[1:])  # first view unranked


def test_with_registration_on_the_tin_can_still_reaches_90_percent_and_terminates():
    # Issue 4: omega 0.4, GICP_6P on. Without pose error the registrations must leave the model
    # as good as the believed poses make it, and each registration is scored against the ideal.
    # (The can turns freely about its axis, so TS may be large while the model is right: TS
    # judges the transform, coverage the model.)
    res = ObjectModeller(tg.Scene.preset("tin_can"), omega=0.4, registration="gicp6p", seed=0).run(max_views=10)
    assert res.terminated and res.coverage >= 0.9
    registered = [v for v in res.views if v.ts_cm is not None]
    assert len(registered) == len(res.views) - 1
    assert all(v.registration_failed == (v.ts_cm > 5.0) for v in registered)


def test_a_scan_without_a_table_registers_all_its_points():
    # A view that sees no horizontal plane (here: one vertical face of the box) is not an
    # error: the registration then uses the whole scan.
    m = ObjectModeller(tg.Scene.preset("box"), registration="gicp6p", seed=0)
    truth, _ = m.scene.sample_surface(2000, seed=2)
    n0 = truth.normals[np.argmax(np.abs(truth.normals[:, 0]))]
    face = truth.normals @ n0 > 0.99
    wall = tg.PointCloud(truth.points[face], truth.normals[face])
    assert len(wall) > 50
    assert m._table_plane(wall) is None
    assert len(m._above_table(wall, None)) == len(wall)


def test_registration_recovers_coverage_lost_to_base_pose_error():
    # 5 cm / 2 deg of base error per view: merging at the believed poses smears the can, the
    # correlative search plus GICP_3P puts the scans back (measured 0.62 -> 0.91 mean over these
    # seeds; docs/modelling.md).
    scene = tg.Scene.preset("tin_can")
    cov = {reg: np.mean([ObjectModeller(scene, registration=reg, pose_error=(0.05, 2.0), seed=s, localise=False)
                         .run(max_views=8).coverage for s in (0, 1)]) for reg in ("none", "gicp3p")}
    assert cov["gicp3p"] > cov["none"] + 0.15


def test_the_world_octree_blocks_views_without_a_line_of_sight():
    # W starts all obstacle; after the Velodyne turn from the start pose only part of the ring
    # has a free line of sight to the object box, and the first view is one of those. The wrist
    # scans then free more of W.
    m = ObjectModeller(tg.Scene.preset("tin_can"), seed=0)
    T_O, size = m.scene.object_region
    blocked = m.blocked_by_world(None)
    assert 0 < blocked.sum() < len(m.views)
    for i in np.flatnonzero(blocked)[:5]:
        assert m.world.ray_blocked_before_box(m.views[i][:3, 3], T_O[:3, 3], T_O, size)
    first = m.step()
    assert not blocked[first.view]
    m.step()
    assert m.blocked_by_world(None).sum() <= blocked.sum()
    without = ObjectModeller(tg.Scene.preset("tin_can"), seed=0, use_world=False)
    assert without.world is None and not without.blocked_by_world(None).any()


def test_the_same_seed_gives_the_same_run(tin_can_run):
    _, res = tin_can_run
    again = ObjectModeller(tg.Scene.preset("tin_can"), seed=0).run(max_views=10)
    assert [v.view for v in again.views] == [v.view for v in res.views]
    np.testing.assert_array_equal(again.model.points, res.model.points)


def test_pose_error_moves_the_true_sensor_pose_within_the_bounds():
    m = ObjectModeller(tg.Scene.preset("box"), pose_error=(0.05, 5.0), seed=3, localise=False)
    rec = m.step()
    d = rec.T_W_E_true[:3, 3] - rec.T_W_E[:3, 3]
    assert 0 < np.hypot(d[0], d[1]) <= 0.05 + 1e-12 and abs(d[2]) < 1e-12
    R = rec.T_W_E[:3, :3].T @ rec.T_W_E_true[:3, :3]
    assert np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))) <= 5.0 + 1e-9


def test_bad_input_is_typed():
    scene = tg.Scene.preset("box")
    with pytest.raises(InvalidInputError):
        ObjectModeller(scene, omega=1.5)
    with pytest.raises(UnknownNameError):
        ObjectModeller(scene, selector="best")
    with pytest.raises(UnknownNameError):
        ObjectModeller(scene, registration="icp")
    with pytest.raises(InvalidInputError):
        ObjectModeller(scene, pose_error=(-0.1, 0.0))
    with pytest.raises(InvalidInputError):
        ObjectModeller(scene).run(max_views=0)


def test_model_cli_writes_the_model_and_its_record(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["model", "--scene", "box", "--max-views", "6", "--seed", "1", "--out", str(out),
                 "--png", str(out / "m.png")])
    assert code == 0
    doc = json.loads((out / "model.json").read_text())
    for key in ("views", "coverage", "terminated", "views_to_90", "views_to_95"):
        assert key in doc
    for v in doc["views"]:
        for key in ("T_W_E", "cr", "occupied", "frontier", "coverage", "ts_cm", "registration_failed", "timing_s"):
            assert key in v
    assert tg.PointCloud.read(out / "model.ply").has_normals
    assert (out / "m.png").read_bytes()[:4] == b"\x89PNG"
    assert main(["model", "--scene", "box", "--omega", "2", "--out", str(out)]) == 2


def _misaligned_second_scan(max_free_share: float):
    """Two scans of the tin can; the second taken 12 cm and 8 deg off its believed pose with
    the correlative search off and a 5 mm correspondence gate, so GICP cannot undo it."""
    from taskgrasp.config import load_config

    cfg = load_config(overrides={"registration": {"max_free_share": max_free_share, "coarse": {"enabled": False},
                                                  "max_correspondence_distance": 0.005}})
    m = ObjectModeller(tg.Scene.preset("tin_can"), cfg, registration="gicp3p", seed=0)
    first = m.step()
    n_model, counts = len(m.model), m.map.counts()
    index, rank = m.next_view()
    T = m.views[index].copy()
    c, s = np.cos(np.radians(8.0)), np.sin(np.radians(8.0))
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    T[:3, :3] = R @ T[:3, :3]
    T[:3, 3] += np.array([0.12, 0.0, 0.0])
    second = m.step(choice=(index, rank), T_W_E_true=T)
    return first, second, n_model, counts, m


def test_a_scan_that_contradicts_the_map_is_not_merged():
    first, second, n_model, counts, m = _misaligned_second_scan(0.035)
    assert first.free_share is None and not first.rejected
    assert second.free_share > 0.035 and second.rejected
    assert second.object_error_cm > 5.0   # the ground truth agrees: the alignment is wrong
    assert len(m.model) == n_model and m.map.counts() == counts
    assert second.dropped is not None and second.retried
    # With the free-space check off the scan is still not merged: its own quality report says
    # the registration failed (a 5 mm gate: GICP does not converge, nor does the retry from the
    # believed pose), and the drop reason says so.
    _, again, n_model, counts, m = _misaligned_second_scan(1.0)
    assert again.free_share == pytest.approx(second.free_share)
    assert again.rejected and again.retried
    assert again.dropped in (ScanDrop.not_converged, ScanDrop.low_overlap, ScanDrop.high_rmse)
    assert again.dropped.value == again.quality.reason.name
    assert len(m.model) == n_model and m.map.counts() == counts
    assert again.to_dict()["dropped"] == str(again.dropped)


def _believed_scan(m: ObjectModeller, index: int, T_true: np.ndarray):
    """The scan step() would take from view ``index`` with the sensor really at T_true, in W as
    the robot believes it (what a RobotBackend returns)."""
    scan = m.scene.scan(T_W_E=T_true, seed=m.seed + 1000 + len(m.records))
    B = m.views[index] @ np.linalg.inv(T_true)
    return scan.points_W @ B[:3, :3].T + B[:3, 3], scan.origins_W @ B[:3, :3].T + B[:3, 3]


def test_a_scan_from_the_robot_is_merged_as_step_merges_its_own():
    scene = tg.Scene.preset("tin_can")
    own, given, blind = (ObjectModeller(scene, registration="gicp3p", seed=0) for _ in range(3))
    for k in range(2):
        index, rank = own.next_view()
        assert given.next_view()[0] == index and blind.next_view()[0] == index
        T = own.views[index].copy()
        T[:3, 3] += (0.01 * k, -0.005 * k, 0.0)  # a small pose error on the second scan
        pts, origins = _believed_scan(given, index, T)
        a = own.step(choice=(index, rank), T_W_E_true=T)
        b = given.integrate_scan((index, rank), pts, origins, T_W_E_true=T)
        c = blind.integrate_scan((index, rank), pts, origins)
        assert a.points == b.points == c.points and a.coverage == b.coverage == c.coverage
        assert b.object_error_cm == a.object_error_cm
        assert c.T_W_E_true is None and c.object_error_cm is None and c.ts_cm is None
        assert c.to_dict()["T_W_E_true"] is None
    np.testing.assert_allclose(given.model.points, own.model.points)
    np.testing.assert_allclose(blind.model.points, own.model.points)
    assert blind.map.counts() == own.map.counts()


def test_a_bad_scan_from_the_robot_is_refused_and_changes_nothing():
    m = ObjectModeller(tg.Scene.preset("tin_can"), seed=0)
    index, rank = m.next_view()
    pts, origins = _believed_scan(m, index, m.views[index])
    counts = m.map.counts()
    nan = pts.copy()
    nan[0, 0] = np.nan
    for bad in [((index, rank), pts, origins[:-1]), ((index, rank), pts[:, :2], origins[:, :2]),
                ((index, rank), pts[:0], origins[:0]), ((index, rank), nan, origins),
                ((len(m.views), rank), pts, origins), ((-1, rank), pts, origins), ((True, rank), pts, origins)]:
        with pytest.raises(InvalidInputError):
            m.integrate_scan(*bad)
    assert m.records == [] and m.model is None and m.map.counts() == counts
