"""The registration quality report through the Python API (issue 19): typed enums, known
answers (a box pair trusted; one wall degenerate along itself), thread-count independence, the
config's trust section validated, and bad inputs as typed errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp import registration as R
from taskgrasp.config import load_config


def _face_samples(n: int, seed: int, faces: tuple[str, ...]) -> tg.PointCloud:
    """Points with exact normals on faces of the box [0, 0.1] x [0, 0.08] x [0, 0.15] m:
    'x0' (x = 0, normal -x), 'y0' (y = 0, normal -y), 'top' (z = 0.15, normal +z)."""
    rng = np.random.default_rng(seed)
    pts, nrm = [], []
    for f in faces:
        u, v = rng.random(n), rng.random(n)
        if f == "x0":
            p, nn = np.c_[np.zeros(n), 0.08 * u, 0.15 * v], [-1.0, 0.0, 0.0]
        elif f == "y0":
            p, nn = np.c_[0.1 * u, np.zeros(n), 0.15 * v], [0.0, -1.0, 0.0]
        else:
            p, nn = np.c_[0.1 * u, 0.08 * v, np.full(n, 0.15)], [0.0, 0.0, 1.0]
        pts.append(p)
        nrm.append(np.tile(nn, (n, 1)))
    return tg.PointCloud(np.vstack(pts), np.vstack(nrm))


def _yaw(deg: float, dx: float, dy: float, pivot=(0.05, 0.04, 0.075)) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    T = np.eye(4)
    T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T[:3, 3] = np.asarray(pivot) - T[:3, :3] @ pivot + [dx, dy, 0.0]
    return T


@pytest.mark.parametrize("method", ["gicp3p", "gicp6p"])
def test_box_pair_is_trusted_and_report_is_typed(method):
    target = _face_samples(1500, 1, ("x0", "y0", "top"))
    T = _yaw(2.0, 0.008, -0.005)
    source = _face_samples(1500, 2, ("x0", "y0", "top")).transformed(T)
    r = R.register_scans(source, target, method=method, params={"min_points": 10})
    q = r.quality
    assert isinstance(q, R.RegistrationQuality)
    assert q.trust is R.Trust.trusted and q.reason is R.TrustReason.ok and q.trusted
    assert q.overlap > 0.9 and q.inlier_rmse < 0.005 and q.condition < 10
    E = r.T_target_source @ T
    assert np.linalg.norm(E[:3, 3]) < 0.002
    d = q.to_dict()
    assert d["trust"] == "trusted" and d["reason"] == "ok" and len(d["weak_direction"]) == 3


def test_single_wall_is_degenerate_along_it():
    wall = _face_samples(2000, 3, ("x0",))
    other = _face_samples(2000, 4, ("x0",)).transformed(_yaw(1.0, 0.01, 0.0))
    q = R.register_scans(other, wall, params={"min_points": 10}).quality
    assert q.trust is R.Trust.untrusted and q.reason is R.TrustReason.degenerate
    assert abs(q.weak_direction[1]) > 0.95  # sliding along y, in the wall
    assert q.condition > 100


def test_report_does_not_depend_on_the_thread_count():
    target = _face_samples(1500, 1, ("x0", "y0", "top"))
    source = _face_samples(1500, 2, ("x0", "y0")).transformed(_yaw(3.0, 0.01, 0.0))
    a = R.register_scans(source, target, params={"min_points": 10}, threads=1)
    for threads in (2, 3):
        b = R.register_scans(source, target, params={"min_points": 10}, threads=threads)
        np.testing.assert_array_equal(a.T_target_source, b.T_target_source)
        assert a.quality.to_dict() == b.quality.to_dict()


def test_trust_thresholds_are_config_keys_and_validated():
    # The source's top has no partner in the target: an overlap of about two thirds, trusted by
    # default (min_overlap 0.3), untrusted when the key asks for 0.99.
    target = _face_samples(1500, 1, ("x0", "y0"))
    source = _face_samples(1500, 2, ("x0", "y0", "top")).transformed(_yaw(1.0, 0.005, 0.0))
    q = R.register_scans(source, target, params={"min_points": 10}).quality
    assert q.reason is R.TrustReason.ok and 0.6 < q.overlap < 0.85  # 2/3 plus the strips along the edges
    cfg = load_config(overrides={"registration": {"trust": {"min_overlap": 0.99}}})
    q = R.register_scans(source, target, params=cfg.registration.overridden({"min_points": 10}, "t")).quality
    assert q.reason is R.TrustReason.low_overlap
    for bad in ({"min_overlap": 1.5}, {"max_condition": 0.5}, {"inlier_distance": 0.0}, {"max_rmse": -1.0},
                {"bogus": 1.0}):
        with pytest.raises(tg.InvalidInputError):
            load_config(overrides={"registration": {"trust": bad}})
    with pytest.raises(tg.InvalidInputError):
        load_config(overrides={"registration": {"retry_distance_factor": 0.5}})


def test_bad_inputs_are_typed_errors():
    good = _face_samples(500, 5, ("x0", "y0", "top"))
    with pytest.raises(tg.InvalidInputError):
        R.register_scans(np.zeros((0, 3)), good)
    with pytest.raises(tg.InvalidInputError):
        R.register_scans(good, tg.PointCloud(np.zeros((0, 3))))
    nan = good.points.copy()
    nan[3, 1] = np.nan
    with pytest.raises(tg.InvalidInputError):
        R.register_scans(tg.PointCloud(nan, good.normals), good)
    with pytest.raises(tg.InvalidInputError):  # normals of the wrong count
        R.register_scans(tg.PointCloud(good.points, good.normals[:-1]), good)
    with pytest.raises(tg.InvalidInputError):  # GICP_6P without normals on the target
        R.register_scans(good, tg.PointCloud(good.points), method="gicp6p")
    with pytest.raises(tg.InvalidInputError):
        R.GicpTarget(tg.PointCloud(np.full((10, 3), np.nan)))
