"""Registration wrappers: GICP_3P / GICP_6P on noiseless simulated box scans with a known
offset, identity, non-convergence reported, transform similarity known answers, the scan
pipeline, merging, and the bad-input errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp import registration as R
from taskgrasp.geometry import view_pose_around
from taskgrasp.perception import crop_box


def _offset(pivot, axis, angle, t) -> np.ndarray:
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    Rm = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
    T = np.eye(4)
    T[:3, :3] = Rm
    T[:3, 3] = np.asarray(pivot) - Rm @ np.asarray(pivot) + np.asarray(t)
    return T


def _transform(cloud: tg.PointCloud, T: np.ndarray) -> tg.PointCloud:
    n = None if cloud.normals is None else cloud.normals @ T[:3, :3].T
    return tg.PointCloud(cloud.points @ T[:3, :3].T + T[:3, 3], n)


@pytest.fixture(scope="module")
def box_pair(box_scene_noiseless):
    scene = box_scene_noiseless
    obj = scene.objects[0]
    center = np.asarray(obj.T_W_O)[:3, 3] + [0, 0, obj.dimensions[2] / 2]
    crop_T = np.eye(4)
    crop_T[:3, 3] = center

    def prepared(az, seed):
        # Views around the box centre, as in tests/cpp/test_registration.cpp.
        scan = scene.scan(T_W_E=view_pose_around(center, az, 30.0, 1.2), seed=seed)
        cloud = crop_box(tg.PointCloud(scan.points_W), crop_T, [0.3, 0.3, 0.3])
        return R.prepare_scan(cloud, scan.origins_W[0]).cloud

    return prepared(180.0, 1), prepared(225.0, 2), center


@pytest.mark.parametrize("method", ["gicp3p", "gicp6p"])
def test_recovers_known_offset(box_pair, method):
    target, second, center = box_pair
    T_off = _offset(center, [0.3, -0.2, 1.0], math.radians(10), 0.05 * np.array([1, -1, 0.5]) / 1.5)
    r = R.register_scans(_transform(second, T_off), target, method=method)
    assert isinstance(r, R.RegistrationResult)
    assert r.converged, r.reason
    assert r.T_target_source.shape == (4, 4)
    E = r.T_target_source @ T_off
    err = np.linalg.norm(E[:3, :3] @ center + E[:3, 3] - center)
    assert err < 0.005
    angle = math.degrees(math.acos(np.clip((np.trace(E[:3, :3]) - 1) / 2, -1, 1)))
    assert angle < 1.5
    assert r.iterations > 1 and r.correspondences > 300 and r.fitness > 0
    ts = R.transform_similarity(r.T_target_source, np.linalg.inv(T_off))
    assert not R.registration_failed(ts)


@pytest.mark.parametrize("method", ["gicp3p", "gicp6p"])
def test_identity_and_initial_guess(box_pair, method):
    target, _, _ = box_pair
    r = R.register_scans(target, target, method=method)
    assert r.converged
    np.testing.assert_allclose(r.T_target_source, np.eye(4), atol=1e-6)
    # An exact initial guess is kept.
    T = _offset([1.3, 0, 0.8], [0, 0, 1], 0.1, [0.02, 0, 0])
    r2 = R.register_scans(_transform(target, np.linalg.inv(T)), target, method=method, initial=T)
    np.testing.assert_allclose(r2.T_target_source, T, atol=1e-5)


def test_prepared_target_is_reused_with_identical_results(box_pair):
    target, second, center = box_pair
    prepared = R.GicpTarget(target)
    assert len(prepared) == len(target) and prepared.has_normals
    for yaw in (4.0, -6.0):
        T_off = _offset(center, [0, 0, 1], math.radians(yaw), [0.02, -0.01, 0.0])
        src = _transform(second, T_off)
        a = R.register_scans(src, target)
        b = R.register_scans(src, prepared)
        assert a.iterations == b.iterations
        np.testing.assert_array_equal(a.T_target_source, b.T_target_source)
    # The build fixes the covariances and the 6D scale; other values are an error, not a
    # silent use of the old ones.
    with pytest.raises(tg.InvalidInputError):
        R.register_scans(second, prepared, params={"covariance_k": 10})
    with pytest.raises(tg.InvalidInputError):
        R.register_scans(second, R.GicpTarget(tg.PointCloud(target.points)), method="gicp6p")
    with pytest.raises(tg.InvalidInputError):
        R.GicpTarget(np.zeros((0, 3)))


def test_non_convergence_is_reported(box_pair):
    target, second, center = box_pair
    T_off = _offset(center, [0, 0, 1], math.radians(10), [0.05, 0, 0])
    r = R.register_scans(_transform(second, T_off), target, params={"max_iterations": 1})
    assert not r.converged
    assert r.iterations == 1
    assert "max_iterations" in r.reason


def test_transform_similarity_known_answers():
    I = np.eye(4)
    assert R.transform_similarity(I, I) == 0.0
    T = np.eye(4)
    T[:3, 3] = [0.03, 0.04, 0.0]
    assert R.transform_similarity(T, I) == pytest.approx(0.05, abs=1e-15)
    assert R.transform_similarity(T, I, [[1, 2, 3], [0, 0, 1]]) == pytest.approx(0.05, abs=1e-15)
    Rz = _offset([0, 0, 0], [0, 0, 1], math.radians(10), [0, 0, 0])
    assert R.transform_similarity(Rz, I) == pytest.approx(0.0, abs=1e-15)
    assert R.transform_similarity(Rz, I, [1, 0, 0]) == pytest.approx(2 * math.sin(math.radians(5)))
    assert not R.registration_failed(0.05)
    assert R.registration_failed(0.0501)


def test_prepare_and_merge(box_scene_noiseless):
    scan = box_scene_noiseless.scan(seed=3)
    prep = R.prepare_scan(scan.points_W, scan.origins_W)
    assert prep.cloud.normals is not None
    assert len(prep.cloud) == prep.after_voxel - prep.outliers_removed - prep.normals_dropped
    to_sensor = scan.origins_W[0] - prep.cloud.points
    assert np.all(np.einsum("ij,ij->i", prep.cloud.normals, to_sensor) >= 0)
    model = R.merge_into_model(None, prep.cloud)
    assert 0 < len(model) <= len(prep.cloud)
    again = R.merge_into_model(model, prep.cloud)
    assert len(again) <= len(model) + len(model) // 10


def test_bad_input(box_pair):
    target, second, _ = box_pair
    with pytest.raises(tg.InvalidInputError):
        R.register_scans(np.zeros((0, 3)), target)
    bad = second.points.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError):
        R.register_scans(bad, target, method="gicp3p")
    with pytest.raises(tg.InvalidInputError):  # GICP_6P needs normals
        R.register_scans(second.points, target)
    with pytest.raises(tg.UnknownNameError):
        R.register_scans(second, target, method="icp")
    with pytest.raises(tg.InvalidInputError):
        R.register_scans(second, target, initial=np.diag([1.1, 1, 1, 1]))
    with pytest.raises(tg.InvalidInputError):
        R.register_scans(second, target, params={"max_iterations": 0})
    with pytest.raises(tg.InvalidInputError):
        R.register_scans(second, target, params={"max_correspondence_distance": -1.0})
    with pytest.raises(tg.InvalidInputError):
        R.register_scans(second, target, params={"no_such_key": 1})
    with pytest.raises(tg.InvalidInputError):
        R.transform_similarity(np.diag([2.0, 1, 1, 1]), np.eye(4))
    with pytest.raises(tg.InvalidInputError):
        R.registration_failed(float("nan"))
    with pytest.raises(tg.InvalidInputError):
        R.prepare_scan(second.points, np.zeros((2, 3)))
    with pytest.raises(tg.InvalidInputError):
        R.merge_into_model(target, tg.PointCloud(second.points))


def test_config_section():
    cfg = tg.default_config().registration
    assert cfg.max_iterations == 200
    assert cfg.max_correspondence_distance == 0.125
    assert cfg.transformation_epsilon == 1e-10
    assert cfg.fitness_epsilon == 1e-3
    assert cfg.normal_scale == 1.0
    assert cfg.merge_leaf == 0.0065
    assert cfg.failure_ts == 0.05
    with pytest.raises(tg.InvalidInputError):
        tg.load_config(overrides={"registration": {"method": "icp"}})


def _planar(yaw_rad: float, x: float, y: float) -> np.ndarray:
    T = np.eye(4)
    T[:2, :2] = [[math.cos(yaw_rad), -math.sin(yaw_rad)], [math.sin(yaw_rad), math.cos(yaw_rad)]]
    T[:2, 3] = [x, y]
    return T


def test_planar_search_recovers_a_base_error_beyond_gicps_reach():
    # The drill's true surface (it is asymmetric), seen from a believed frame 25 cm and 7 deg
    # off, as a base that missed its goal would see it.
    scene = tg.Scene.preset("drill")
    truth, _ = scene.sample_surface(4000, seed=3)
    target = tg.PointCloud(truth.points, truth.normals)
    T_true = _planar(math.radians(7.0), 0.2, -0.15)
    source = tg.PointCloud(truth.points, truth.normals).transformed(np.linalg.inv(T_true))
    r = R.planar_search(source, target, max_offset=0.35)
    moved = source.points @ r.T_target_source[:3, :3].T + r.T_target_source[:3, 3]
    assert np.mean(np.linalg.norm(moved - truth.points, axis=1)) < 0.012
    assert abs(math.degrees(r.yaw) - 7.0) <= 1.01
    assert r.points == len(source) and r.score > 1.5 * r.points


def test_planar_search_bad_input():
    scene = tg.Scene.preset("box")
    truth, _ = scene.sample_surface(500, seed=1)
    cloud = tg.PointCloud(truth.points, truth.normals)
    with pytest.raises(tg.errors.InvalidInputError):
        R.planar_search(cloud, cloud, no_such_key=1.0)
    with pytest.raises(tg.errors.InvalidInputError):
        R.planar_search(tg.PointCloud(truth.points), cloud)  # no normals
    with pytest.raises(tg.errors.InvalidInputError):
        R.planar_search(cloud, tg.PointCloud(np.zeros((0, 3)), np.zeros((0, 3))))
    with pytest.raises(tg.errors.InvalidInputError):
        R.planar_search(cloud, cloud, offset_step=-0.01)
