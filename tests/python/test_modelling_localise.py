"""Base localisation in the modelling-only loop (ObjectModeller localise; docs/modelling.md):
every stop is localised against W from the robot's scans, a scan from a localised base keeps
its pose unless a registration within the localisation's window refines it, and the model is
more accurate than with odometry alone."""

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.errors import InvalidInputError
from taskgrasp.modelling import ObjectModeller, PoseSource, ScanDrop
from taskgrasp.modelling_localise import base_below_view


@pytest.fixture(scope="module")
def runs():
    scene = tg.Scene.preset("tin_can")
    out = {}
    for loc in (True, False):
        m = ObjectModeller(scene, registration="gicp6p", pose_error=(0.15, 5.0), seed=0, localise=loc)
        out[loc] = (m, m.run(max_views=10))
    return out


def test_every_stop_is_localised_within_2_cm_and_1_deg(runs):
    m, res = runs[True]
    assert m.localises
    locs = [v.localisation for v in res.views]
    assert all(loc is not None and loc["status"] == "trusted" for loc in locs)
    assert all(loc["error_after_m"] < 0.02 and loc["error_after_deg"] < 1.0 for loc in locs)
    assert np.median([loc["error_before_m"] for loc in locs]) > 5 * np.median([loc["error_after_m"] for loc in locs])
    # The sensor really stands where the localised belief puts it, up to the localisation's error.
    for v in res.views:
        assert np.linalg.norm(v.T_W_E_true[:3, 3] - v.T_W_E[:3, 3]) < 0.02


def test_scans_from_a_localised_base_stay_near_their_true_pose(runs):
    _, res = runs[True]
    merged = [v for v in res.views if v.object_error_cm is not None and not v.rejected]
    assert merged and all(v.object_error_cm < 1.0 for v in merged)
    assert all(v.pose_source is PoseSource.localised or v.object_error_cm < 1.0 for v in merged)
    assert all(v.prior_sigma_m is not None and 0 < v.prior_sigma_m < 0.01 for v in res.views[1:])
    assert not any(v.registration_failed for v in merged)


def test_localisation_makes_the_model_more_accurate_than_odometry(runs):
    on, off = runs[True][1], runs[False][1]
    assert runs[False][0].localises is False and all(v.localisation is None for v in off.views)
    assert on.accuracy.p95_m < off.accuracy.p95_m and on.coverage >= off.coverage
    assert on.coverage >= 0.9 and on.accuracy.p95_m < 0.02


def test_localisation_is_on_by_default_only_with_w_and_a_base_error():
    scene = tg.Scene.preset("box")
    assert ObjectModeller(scene, pose_error=(0.15, 5.0)).localises
    assert not ObjectModeller(scene).localises                        # no simulated base error
    assert not ObjectModeller(scene, pose_error=(0.15, 5.0), use_world=False).localises
    cfg = tg.load_config(overrides={"localisation": {"enabled": False}})
    assert not ObjectModeller(scene, cfg, pose_error=(0.15, 5.0)).localises
    with pytest.raises(InvalidInputError, match="use_world"):
        ObjectModeller(scene, pose_error=(0.15, 5.0), use_world=False, localise=True)


def test_the_base_stands_below_the_view_facing_the_object():
    T = np.eye(4)
    T[:3, 3] = [0.2, 1.0, 1.2]
    B = base_below_view(T, np.array([1.3, 0.0, 0.9]))
    assert np.allclose(B[:3, 3], [0.2, 1.0, 0.0])
    heading = B[:2, 0]
    want = np.array([1.1, -1.0]) / np.hypot(1.1, 1.0)
    assert np.allclose(heading, want) and np.allclose(B[:3, 2], [0, 0, 1])


def test_a_correction_scan_that_cannot_be_trusted_is_refused():
    # align_scan (the Pick state's laser servoing) applies the loop's verdict after its retry: a
    # re-scan of the object registers and may be used; a "scan" of scattered points in O cannot
    # be trusted and is refused with a ScanDrop.
    m = ObjectModeller(tg.Scene.preset("box"), registration="gicp6p", seed=0)
    m.step()
    m.step()
    scan = m.scene.scan(T_W_E=m.views[m.next_view()[0]], seed=77)
    good = m.align_scan(scan.points_W, scan.origins_W, 0.1, np.radians(5))
    assert good.refused is None and good.result.quality.trusted
    assert np.linalg.norm(good.result.T_target_source[:3, 3]) < 0.05
    T_O, size = m.region
    rng = np.random.default_rng(1)
    junk = T_O[:3, 3] + rng.uniform(-0.3, 0.3, (3000, 3)) * np.asarray(size) / 0.7
    junk[:, 2] = np.maximum(junk[:, 2], m.scene.table_height + 0.05)
    bad = m.align_scan(junk, np.tile(T_O[:3, 3] + [-1.2, 0, 0.4], (len(junk), 1)), 0.1, np.radians(5))
    assert isinstance(bad.refused, ScanDrop) and bad.retried
    assert not bad.result.quality.trusted
