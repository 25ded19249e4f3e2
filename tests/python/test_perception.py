"""Perception wrappers: voxel downsampling, statistical outlier removal, oriented normals,
box crop and RANSAC table segmentation, on synthetic clouds with known answers and on scans
with the simulator's ground truth."""

from __future__ import annotations

import math

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp import perception as P

from conftest import box_bounds_O, to_frame

TABLE_Z = 0.72


def _plane(n: int, size=(1.0, 0.5), z: float = 0.0, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.c_[rng.uniform(0, size[0], n), rng.uniform(0, size[1], n), np.full(n, z)]


# -- voxel_downsample -------------------------------------------------------------------------

@pytest.mark.parametrize("leaf", [0.01, 0.02, 0.05])
def test_voxel_downsample_dense_plane(leaf):
    pts = _plane(200000)
    out = P.voxel_downsample(pts, leaf)
    expected = 1.0 * 0.5 / leaf**2
    assert len(out) == pytest.approx(expected, rel=0.05)
    assert np.all(out.points >= pts.min(0) - 1e-12) and np.all(out.points <= pts.max(0) + 1e-12)
    assert np.all(out.points[:, 2] == 0.0)
    # one point per occupied voxel: no two outputs share a voxel
    keys = np.floor(out.points[:, :2] / leaf).astype(np.int64)
    assert len(np.unique(keys, axis=0)) == len(out)


def test_voxel_downsample_centroids_and_normals():
    # two clusters in two voxels: the output is their centroids, normals averaged (unit)
    a = np.array([[0.01, 0.01, 0.01], [0.03, 0.01, 0.01], [0.02, 0.04, 0.01]])
    b = a + [0.5, 0.0, 0.0]
    n = np.tile([0.0, 0.0, 1.0], (6, 1))
    n[1] = [0.0, 1.0, 0.0]
    out = P.voxel_downsample(tg.PointCloud(np.vstack([a, b]), n), 0.1)
    assert len(out) == 2 and out.has_normals
    order = np.argsort(out.points[:, 0])
    np.testing.assert_allclose(out.points[order], [a.mean(0), b.mean(0)], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(out.normals, axis=1), 1.0, atol=1e-9)
    avg = np.array([0.0, 1.0, 2.0]) / math.sqrt(5.0)
    np.testing.assert_allclose(out.normals[order[0]], avg, atol=1e-9)
    np.testing.assert_allclose(out.normals[order[1]], [0, 0, 1], atol=1e-9)


def test_voxel_downsample_default_leaf():
    pts = _plane(200000)
    leaf = tg.default_config().perception.voxel_leaf
    assert len(P.voxel_downsample(pts)) == len(P.voxel_downsample(pts, leaf))


@pytest.mark.parametrize("leaf", [0.0, -0.01, float("nan"), float("inf")])
def test_voxel_downsample_bad_leaf(leaf):
    with pytest.raises(tg.InvalidInputError):
        P.voxel_downsample(_plane(100), leaf)


def test_voxel_downsample_too_many_voxels():
    with pytest.raises(tg.ResourceLimitError) as info:
        P.voxel_downsample(_plane(100, size=(100.0, 100.0)), 1e-6)
    assert isinstance(info.value, ValueError)


# -- outliers -----------------------------------------------------------------------------------

def test_remove_statistical_outliers():
    plane = _plane(5000, size=(1.0, 1.0))
    rng = np.random.default_rng(1)
    far = rng.normal(size=(25, 3))
    far = 0.5 + 3.0 * far / np.linalg.norm(far, axis=1, keepdims=True)
    cloud = np.vstack([plane, far])
    r = P.remove_statistical_outliers(cloud)
    kept = set(r.kept_indices.tolist())
    assert not kept & set(range(5000, 5025))           # every injected outlier removed
    assert len(kept & set(range(5000))) >= 0.98 * 5000  # the plane's points stay
    assert r.removed == len(cloud) - len(r.cloud)
    assert np.all(np.diff(r.kept_indices) > 0)           # input order
    np.testing.assert_array_equal(r.cloud.points, cloud[r.kept_indices])


def test_remove_statistical_outliers_bad_parameters():
    with pytest.raises(tg.InvalidInputError):
        P.remove_statistical_outliers(_plane(100), k=0)
    with pytest.raises(tg.InvalidInputError):
        P.remove_statistical_outliers(_plane(100), std=-1.0)


# -- normals -------------------------------------------------------------------------------------

def test_normals_of_plane_face_viewpoint_above():
    plane = _plane(3000, size=(1.0, 1.0), z=0.3)
    up = P.estimate_normals(plane, [0.5, 0.5, 2.0])
    assert up.dropped == 0 and len(up.cloud) == 3000
    np.testing.assert_allclose(up.cloud.normals, np.tile([0, 0, 1.0], (3000, 1)), atol=1e-9)
    down = P.estimate_normals(plane, [0.5, 0.5, -2.0])
    np.testing.assert_allclose(down.cloud.normals, np.tile([0, 0, -1.0], (3000, 1)), atol=1e-9)
    np.testing.assert_array_equal(up.kept_indices, np.arange(3000))


def test_normals_of_sphere_point_outward():
    rng = np.random.default_rng(2)
    u = rng.normal(size=(4000, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    center, radius = np.array([1.0, 2.0, 3.0]), 0.1
    pts = center + radius * u
    res = P.estimate_normals(pts, pts + 0.5 * u)  # one viewpoint per point, outside
    assert res.dropped == 0
    cos = np.einsum("ij,ij->i", res.cloud.normals, u[res.kept_indices])
    assert cos.min() > 0.99
    # a single viewpoint far above: every normal turns towards it
    res = P.estimate_normals(pts, [1.0, 2.0, 10.0])
    v = np.array([1.0, 2.0, 10.0]) - res.cloud.points
    assert np.all(np.einsum("ij,ij->i", res.cloud.normals, v) > 0)


def test_normals_degenerate_neighbourhood_is_counted():
    # a line of points has no plane: its normals are undefined and must be counted as dropped
    line = np.c_[np.linspace(0, 1, 50), np.zeros(50), np.zeros(50)]
    plane = _plane(500, size=(1.0, 1.0), z=5.0)
    res = P.estimate_normals(np.vstack([line, plane]), [0.5, 0.5, 10.0], k=8)
    assert res.dropped + len(res.cloud) == 550
    assert res.dropped == 50
    np.testing.assert_array_equal(res.kept_indices, np.arange(50, 550))
    # coincident points: no normal for any of them, all counted
    same = P.estimate_normals(np.tile([[1.0, 2.0, 3.0]], (20, 1)), [0, 0, 0], k=8)
    assert same.dropped == 20 and len(same.cloud) == 0


@pytest.mark.parametrize("kwargs", [dict(viewpoints=np.zeros((3, 3))), dict(viewpoints=[0, 0, 1], k=2),
                                    dict(viewpoints=[np.nan, 0, 1])],
                         ids=["viewpoint_count", "k2", "nan_viewpoint"])
def test_normals_bad_input(kwargs):
    with pytest.raises(tg.InvalidInputError):
        P.estimate_normals(_plane(100), **kwargs)


# -- crop box ------------------------------------------------------------------------------------

def test_crop_box_known_answer():
    from taskgrasp.geometry import pose_from_xyz_rpy

    rng = np.random.default_rng(3)
    pts = rng.uniform(-1, 1, (20000, 3))
    T = pose_from_xyz_rpy([0.1, 0.2, 0.0], [0.0, 0.0, math.radians(30)])
    size = np.array([0.4, 0.2, 0.6])
    out = P.crop_box(pts, T, size)
    local = to_frame(T, pts)
    inside = np.all(np.abs(local) <= size / 2, axis=1)
    assert len(out) == inside.sum() > 100
    np.testing.assert_array_equal(np.sort(out.points, axis=0), np.sort(pts[inside], axis=0))


# -- table plane ---------------------------------------------------------------------------------

def _cropped_tin_can_scan(scene, scan):
    """The scan inside the object region, expanded 0.2 m downwards to include the table top,
    with the element id of each kept point."""
    T, size = scene.object_region
    T2 = T.copy()
    T2[2, 3] -= 0.1
    size2 = size + [0.0, 0.0, 0.2]
    crop = P.crop_box(tg.PointCloud(scan.points_W), T2, size2)
    inside = np.all(np.abs(to_frame(T2, scan.points_W)) <= size2 / 2, axis=1)
    np.testing.assert_array_equal(crop.points, scan.points_W[inside])
    return crop, scan.element_ids[inside]


def _table_z_error(plane, xy):
    z = -(plane[3] + xy @ plane[:2]) / plane[2]
    return np.abs(z - TABLE_Z)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_segment_table_plane_height(tin_can_scene, seed):
    scan = tin_can_scene.scan(seed=10 + seed)
    crop, ids = _cropped_tin_can_scan(tin_can_scene, scan)
    r = P.segment_table_plane(crop, seed=seed)
    (o,) = tin_can_scene.objects
    assert r.normal[2] > math.cos(math.radians(15))
    np.testing.assert_allclose(np.linalg.norm(r.normal), 1.0, atol=1e-12)
    # the plane is the table top at the object
    assert _table_z_error(r.plane, o.T_W_O[:2, 3])[()] < 0.005
    assert r.height == pytest.approx(-r.plane[3])
    table_id = tin_can_scene.element("table").id
    assert np.mean(ids[r.inliers] == table_id) > 0.99


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_segment_table_plane_fits_the_whole_table_area(tin_can_scene, seed):
    """~5800 table points with ~7 mm vertical noise: their least-squares plane is level to
    < 0.1 deg and within 0.6 mm of the true table everywhere (checked here on the same points).
    The refined RANSAC plane must be about as good: level to 0.2 deg, within 3 mm over the
    whole cropped table area, not only at the object."""
    scan = tin_can_scene.scan(seed=10 + seed)
    crop, ids = _cropped_tin_can_scan(tin_can_scene, scan)
    table = crop.points[ids == tin_can_scene.element("table").id]
    A = np.c_[table[:, :2], np.ones(len(table))]
    coef, *_ = np.linalg.lstsq(A, table[:, 2], rcond=None)
    assert math.degrees(math.atan(math.hypot(coef[0], coef[1]))) < 0.1   # the reference fit
    assert np.abs(A @ coef - TABLE_Z).max() < 0.001
    r = P.segment_table_plane(crop, seed=seed)
    assert math.degrees(math.acos(r.normal[2])) < 0.2
    assert _table_z_error(r.plane, table[:, :2]).max() < 0.003


def test_segment_table_plane_above_is_the_object(tin_can_scene):
    scan = tin_can_scene.scan(seed=11)
    crop, ids = _cropped_tin_can_scan(tin_can_scene, scan)
    r = P.segment_table_plane(crop)
    (o,) = tin_can_scene.objects
    assert len(r.above) == len(r.above_indices) > 100
    np.testing.assert_array_equal(r.above.points, crop.points[r.above_indices])
    on_can = ids[r.above_indices] == o.id
    assert on_can.mean() > 0.95, f"only {on_can.mean():.0%} of the points above the plane are on the can"
    assert on_can.sum() > 0.9 * (ids == o.id).sum()  # and most of the can is above


def test_segment_table_plane_noiseless(tin_can_scene_noiseless):
    scene = tin_can_scene_noiseless
    crop, ids = _cropped_tin_can_scan(scene, scene.scan(seed=0))
    r = P.segment_table_plane(crop)
    np.testing.assert_allclose(r.plane, [0, 0, 1, -TABLE_Z], atol=1e-4)
    (o,) = scene.objects
    assert np.all(ids[r.above_indices] == o.id)
    assert np.all(ids[r.inliers] == scene.element("table").id) or \
        np.mean(ids[r.inliers] == scene.element("table").id) > 0.99
    # no point is both, and the rest are neither
    assert not set(r.inliers.tolist()) & set(r.above_indices.tolist())


def test_segment_table_plane_rejects_a_wall():
    # only a vertical plane: no plane within max_tilt of up
    rng = np.random.default_rng(4)
    wall = np.c_[np.zeros(500), rng.uniform(0, 1, 500), rng.uniform(0, 1, 500)]
    with pytest.raises(tg.TaskgraspError):
        P.segment_table_plane(wall)


@pytest.mark.parametrize("fn", [
    lambda c: P.voxel_downsample(c, 0.01),
    lambda c: P.remove_statistical_outliers(c),
    lambda c: P.estimate_normals(c, [0, 0, 1]),
    lambda c: P.segment_table_plane(c),
], ids=["voxel_downsample", "remove_statistical_outliers", "estimate_normals", "segment_table_plane"])
def test_empty_cloud(fn):
    with pytest.raises(tg.InvalidInputError) as info:
        fn(np.zeros((0, 3)))
    assert "empty" in str(info.value)


def test_crop_box_bad_size():
    with pytest.raises(tg.InvalidInputError):
        P.crop_box(_plane(10), np.eye(4), [-1.0, 1.0, 1.0])
    with pytest.raises(tg.InvalidInputError):
        P.crop_box(_plane(10), np.diag([2.0, 1, 1, 1]), [1.0, 1.0, 1.0])
