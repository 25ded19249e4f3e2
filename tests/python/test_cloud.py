"""PointCloud: validation, NumPy/Open3D conversions, PLY/PCD files (own round trips and
interchange with Open3D), typed errors, rigid transforms."""

from __future__ import annotations

import math

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.geometry import pose_from_xyz_rpy

from conftest import run_python


def _random_cloud(n: int = 257, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Points spread over several metres with full-precision float64 values, unit normals."""
    rng = np.random.default_rng(seed)
    points = rng.normal(scale=2.0, size=(n, 3)) + [1.0, -2.0, 0.5]
    normals = rng.normal(size=(n, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return points, normals


# -- construction and validation ------------------------------------------------------------

@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_from_numpy_dtypes(dtype):
    points, normals = _random_cloud(50)
    p, n = points.astype(dtype), normals.astype(dtype)
    c = tg.PointCloud.from_numpy(p, n)
    assert c.points.dtype == np.float64 and c.normals.dtype == np.float64
    assert c.points.shape == (50, 3) and len(c) == 50 and c.has_normals
    # float32 -> float64 is exact
    np.testing.assert_array_equal(c.points, p.astype(np.float64))
    np.testing.assert_array_equal(c.normals, n.astype(np.float64))


def test_without_normals():
    points, _ = _random_cloud(10)
    c = tg.PointCloud(points)
    assert not c.has_normals and c.normals is None
    np.testing.assert_array_equal(c.points, points)


@pytest.mark.parametrize("shape", [(10,), (10, 2), (10, 4), (3, 10), (2, 5, 3)])
def test_bad_point_shapes(shape):
    with pytest.raises(tg.InvalidInputError) as info:
        tg.PointCloud(np.zeros(shape))
    assert isinstance(info.value, ValueError)
    assert "(N, 3)" in str(info.value)


def test_non_numeric_points():
    with pytest.raises(tg.InvalidInputError):
        tg.PointCloud(np.array([["a", "b", "c"]]))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_points(bad):
    points, _ = _random_cloud(10)
    points[7, 1] = bad
    with pytest.raises(tg.InvalidInputError) as info:
        tg.PointCloud(points)
    assert isinstance(info.value, ValueError)
    assert "row 7" in str(info.value)


def test_non_finite_normals():
    points, normals = _random_cloud(10)
    normals[3] = (np.nan, 0.0, 0.0)
    with pytest.raises(tg.InvalidInputError):
        tg.PointCloud(points, normals)


@pytest.mark.parametrize("count", [9, 11, 1])
def test_normals_count_mismatch(count):
    points, _ = _random_cloud(10)
    normals = np.tile([0.0, 0.0, 1.0], (count, 1))
    with pytest.raises(tg.InvalidInputError) as info:
        tg.PointCloud(points, normals)
    assert isinstance(info.value, ValueError)


def test_empty_normals_for_nonempty_cloud_is_a_count_mismatch():
    """An explicit (0, 3) normals array for 10 points is one normal per point missing: it must
    be rejected, not silently turned into 'no normals'."""
    points, _ = _random_cloud(10)
    with pytest.raises(tg.InvalidInputError):
        tg.PointCloud(points, np.zeros((0, 3)))


@pytest.mark.parametrize("length", [0.0, 0.5, 1.1, 2.0])
def test_non_unit_normals(length):
    points, normals = _random_cloud(10)
    normals[4] *= length
    with pytest.raises(tg.InvalidInputError) as info:
        tg.PointCloud(points, normals)
    assert isinstance(info.value, ValueError)
    assert "normal 4" in str(info.value)


def test_select():
    points, normals = _random_cloud(20)
    c = tg.PointCloud(points, normals)
    s = c.select([3, 0, 19])
    np.testing.assert_array_equal(s.points, points[[3, 0, 19]])
    np.testing.assert_array_equal(s.normals, normals[[3, 0, 19]])
    mask = points[:, 0] > 1.0
    np.testing.assert_array_equal(c.select(mask).points, points[mask])


# -- Open3D ---------------------------------------------------------------------------------

def test_open3d_round_trip_exact():
    points, normals = _random_cloud(300)
    c = tg.PointCloud(points, normals)
    o = c.to_open3d()
    assert o.has_normals() and len(o.points) == 300
    np.testing.assert_array_equal(np.asarray(o.points), points)
    np.testing.assert_array_equal(np.asarray(o.normals), normals)
    back = tg.PointCloud.from_open3d(o)
    np.testing.assert_array_equal(back.points, points)
    np.testing.assert_array_equal(back.normals, normals)
    # without normals
    o2 = tg.PointCloud(points).to_open3d()
    assert not o2.has_normals()
    back2 = tg.PointCloud.from_open3d(o2)
    assert not back2.has_normals
    np.testing.assert_array_equal(back2.points, points)


def test_from_any_accepts_every_form():
    import open3d

    points, normals = _random_cloud(30)
    c = tg.PointCloud(points, normals)
    for form in (c, c.to_open3d(), (points, normals), c._core()):
        got = tg.PointCloud.from_any(form)
        np.testing.assert_array_equal(got.points, points)
        np.testing.assert_array_equal(got.normals, normals)
    np.testing.assert_array_equal(tg.PointCloud.from_any(points).points, points)
    assert isinstance(c.to_open3d(), open3d.geometry.PointCloud)


def test_to_open3d_of_a_cloud_read_from_file(tmp_path):
    """Clouds that come back from the C++ core (files, perception, sampling) hold read-only
    arrays; converting them to Open3D must still work."""
    points, normals = _random_cloud(40)
    tg.PointCloud(points, normals).write(tmp_path / "c.ply")
    o = tg.PointCloud.read(tmp_path / "c.ply").to_open3d()
    np.testing.assert_array_equal(np.asarray(o.points), points)
    np.testing.assert_array_equal(np.asarray(o.normals), normals)


def test_to_open3d_of_sampled_surface(box_scene):
    cloud, _ = box_scene.sample_surface(500, seed=0)
    o = cloud.to_open3d()
    np.testing.assert_array_equal(np.asarray(o.points), cloud.points)
    np.testing.assert_array_equal(np.asarray(o.normals), cloud.normals)


def test_to_open3d_of_scan_cloud_with_normals(box_scan):
    cloud = box_scan.cloud()
    o = cloud.to_open3d()
    assert len(o.points) == len(cloud) and o.has_normals()


def test_to_open3d_of_read_only_array():
    points, _ = _random_cloud(20)
    points.flags.writeable = False
    o = tg.PointCloud(points).to_open3d()
    np.testing.assert_array_equal(np.asarray(o.points), points)


# -- files ----------------------------------------------------------------------------------

@pytest.mark.parametrize("with_normals", [True, False], ids=["normals", "points_only"])
@pytest.mark.parametrize("binary", [True, False], ids=["binary", "ascii"])
@pytest.mark.parametrize("ext", ["ply", "pcd"])
def test_file_round_trip(tmp_path, ext, binary, with_normals):
    points, normals = _random_cloud(257)
    c = tg.PointCloud(points, normals if with_normals else None)
    path = tmp_path / "sub" / f"cloud.{ext}"  # the folder is created
    c.write(path, binary=binary)
    r = tg.PointCloud.read(path)
    assert len(r) == 257
    assert r.has_normals == with_normals
    # float64 files: the values come back to double precision
    np.testing.assert_allclose(r.points, points, rtol=0, atol=1e-12)
    if with_normals:
        np.testing.assert_allclose(r.normals, normals, rtol=0, atol=1e-12)


def test_empty_cloud_round_trip(tmp_path):
    c = tg.PointCloud(np.zeros((0, 3)))
    c.write(tmp_path / "e.ply")
    assert len(tg.PointCloud.read(tmp_path / "e.ply")) == 0


@pytest.mark.parametrize("binary", [True, False], ids=["binary", "ascii"])
def test_taskgrasp_ply_read_by_open3d(tmp_path, binary):
    import open3d

    points, normals = _random_cloud(123)
    tg.PointCloud(points, normals).write(tmp_path / "c.ply", binary=binary)
    o = open3d.io.read_point_cloud(str(tmp_path / "c.ply"))
    assert len(o.points) == 123
    assert o.has_normals()
    np.testing.assert_allclose(np.asarray(o.points), points, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.asarray(o.normals), normals, rtol=0, atol=1e-12)


@pytest.mark.parametrize("ascii_", [False, True], ids=["binary", "ascii"])
@pytest.mark.parametrize("ext", ["ply", "pcd"])
def test_open3d_file_read_by_taskgrasp(tmp_path, ext, ascii_):
    import open3d

    points, normals = _random_cloud(99)
    o = open3d.geometry.PointCloud(open3d.utility.Vector3dVector(points))
    o.normals = open3d.utility.Vector3dVector(normals)
    path = tmp_path / f"o3d.{ext}"
    assert open3d.io.write_point_cloud(str(path), o, write_ascii=ascii_)
    r = tg.PointCloud.read(path)
    assert len(r) == 99 and r.has_normals
    # Open3D writes PLY as double, PCD as float32, and ASCII with limited digits
    atol = 1e-12 if (ext == "ply" and not ascii_) else 1e-5
    np.testing.assert_allclose(r.points, points, rtol=0, atol=atol * 10)
    np.testing.assert_allclose(r.normals, normals, rtol=0, atol=atol * 10)


def _write_malformed(tmp_path, kind: str):
    good = tmp_path / "good"
    points, normals = _random_cloud(100)
    c = tg.PointCloud(points, normals)
    c.write(good.with_suffix(".ply"))
    c.write(good.with_suffix(".pcd"))
    ply = good.with_suffix(".ply").read_bytes()
    pcd = good.with_suffix(".pcd").read_bytes()
    rng = np.random.default_rng(1)
    garbage = rng.integers(0, 256, 600, dtype=np.uint8).tobytes()
    ply_header_end = ply.index(b"end_header\n") + len(b"end_header\n")
    pcd_data = pcd.index(b"DATA binary\n") + len(b"DATA binary\n")
    contents = {
        "garbage.ply": garbage,
        "text.ply": b"this is not a point cloud\n" * 20,
        "empty.ply": b"",
        "truncated_header.ply": ply[: ply_header_end // 2],
        "truncated_data.ply": ply[: ply_header_end + 100 * 48 // 2],
        "no_xyz.ply": b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float a\n"
                      b"property float b\nend_header\n1 2\n3 4\n",
        "garbage.pcd": garbage,
        "text.pcd": b"this is not a point cloud\n" * 20,
        "empty.pcd": b"",
        "truncated_header.pcd": pcd[:150],
        "truncated_data.pcd": pcd[: pcd_data + 100 * 48 // 2],
    }
    path = tmp_path / kind
    path.write_bytes(contents[kind])
    return path


_MALFORMED = ["garbage.ply", "text.ply", "empty.ply", "truncated_header.ply",
              "truncated_data.ply", "no_xyz.ply", "garbage.pcd", "text.pcd", "empty.pcd",
              "truncated_header.pcd", "truncated_data.pcd"]


@pytest.mark.parametrize("kind", _MALFORMED)
def test_malformed_file(tmp_path, kind):
    """Each read runs in a child interpreter so that a crash in a parser fails this test
    instead of killing the suite."""
    path = _write_malformed(tmp_path, kind)
    code = (
        "import taskgrasp as tg\n"
        f"try:\n    c = tg.PointCloud.read({str(path)!r})\n"
        "    print('READ', len(c))\n"
        "except tg.MalformedFileError as e:\n"
        "    print('MalformedFileError', isinstance(e, ValueError))\n"
        "except Exception as e:\n"
        "    print('OTHER', type(e).__name__, e)\n"
    )
    r = run_python(code)
    assert r.returncode == 0, f"reading {kind} crashed the interpreter (exit {r.returncode})"
    assert r.stdout.strip() == "MalformedFileError True", r.stdout


def test_missing_file(tmp_path):
    with pytest.raises(tg.FileIOError) as info:
        tg.PointCloud.read(tmp_path / "nothere.ply")
    assert isinstance(info.value, OSError)
    assert not isinstance(info.value, ValueError)


@pytest.mark.parametrize("name", ["c.xyz", "c.txt", "c"])
def test_unsupported_extension(tmp_path, name):
    path = tmp_path / name
    path.write_text("1 2 3\n")
    with pytest.raises(tg.InvalidInputError) as info:
        tg.PointCloud.read(path)
    assert ".ply" in str(info.value) and ".pcd" in str(info.value)
    with pytest.raises(tg.InvalidInputError):
        tg.PointCloud(np.zeros((2, 3))).write(tmp_path / ("w_" + name))


def test_write_where_a_file_blocks_the_folder(tmp_path):
    """The output folder cannot be created because a regular file has its name: a file that
    cannot be written is a FileIOError."""
    (tmp_path / "blocker").write_text("x")
    with pytest.raises(tg.FileIOError):
        tg.PointCloud(np.zeros((2, 3))).write(tmp_path / "blocker" / "c.ply")


def test_non_finite_values_in_file(tmp_path):
    path = tmp_path / "nan.ply"
    path.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                     b"property float y\nproperty float z\nend_header\n1 2 3\n4 5 nan\n")
    with pytest.raises(tg.InvalidInputError):
        tg.PointCloud.read(path)


# -- transforms -----------------------------------------------------------------------------

def test_transformed_known_answer():
    # Rz(90 deg) then translate by (1, 2, 3): x -> y, y -> -x
    T = pose_from_xyz_rpy([1.0, 2.0, 3.0], [0.0, 0.0, math.pi / 2])
    c = tg.PointCloud(np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [0, 0, 0]]),
                      np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [1.0, 0, 0]]))
    t = c.transformed(T)
    np.testing.assert_allclose(t.points, [[1, 3, 3], [0, 2, 3], [1, 2, 4], [1, 2, 3]], atol=1e-12)
    np.testing.assert_allclose(t.normals, [[0, 1, 0], [-1, 0, 0], [0, 0, 1], [0, 1, 0]], atol=1e-12)


def test_transformed_round_trip_and_matches_core():
    points, normals = _random_cloud(100)
    T = pose_from_xyz_rpy([0.3, -1.0, 2.0], [0.4, -0.7, 2.5])
    c = tg.PointCloud(points, normals)
    t = c.transformed(T)
    back = t.transformed(np.linalg.inv(T))
    np.testing.assert_allclose(back.points, points, atol=1e-12)
    np.testing.assert_allclose(back.normals, normals, atol=1e-12)
    core = c._core().transformed(T)
    np.testing.assert_allclose(np.asarray(core.points), t.points, atol=1e-12)
    np.testing.assert_allclose(np.asarray(core.normals), t.normals, atol=1e-12)
    # rigid: pairwise distances kept
    np.testing.assert_allclose(np.linalg.norm(t.points[1:] - t.points[:-1], axis=1),
                               np.linalg.norm(points[1:] - points[:-1], axis=1), atol=1e-12)


@pytest.mark.parametrize("T", [
    np.diag([2.0, 1.0, 1.0, 1.0]),                      # scale
    np.diag([-1.0, 1.0, 1.0, 1.0]),                     # reflection
    np.array([[1, 0.2, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]),  # shear
    np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0.5, 1.0]]),  # projective
    np.eye(3),
], ids=["scale", "reflection", "shear", "last_row", "3x3"])
def test_transformed_rejects_non_rigid(T):
    c = tg.PointCloud(np.zeros((3, 3)))
    with pytest.raises(tg.InvalidInputError):
        c.transformed(T)
