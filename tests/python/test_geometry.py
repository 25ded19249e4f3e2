"""Poses and view frames (thesis 3.3): x towards the target, y = x cross z_W, z = x cross y."""

from __future__ import annotations

import math

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.geometry import as_pose, pose_from_xyz_rpy, view_frame, view_pose_around


def _check_rigid(T):
    R = T[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_array_equal(T[3], [0, 0, 0, 1])


@pytest.mark.parametrize("eye,target", [
    ([0, 0, 0], [1, 0, 0]),
    ([0.26, 0.0, 1.57], [1.3, 0.0, 0.97]),
    ([2.0, -1.0, 0.3], [-0.5, 0.7, 1.9]),
    ([1.0, 1.0, 1.0], [1.0, 2.0, 0.0]),
])
def test_view_frame_thesis_3_3(eye, target):
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    T = view_frame(eye, target)
    assert T.shape == (4, 4)
    _check_rigid(T)
    x, y, z = T[:3, 0], T[:3, 1], T[:3, 2]
    d = (target - eye) / np.linalg.norm(target - eye)
    np.testing.assert_allclose(x, d, atol=1e-12)
    yy = np.cross(x, [0.0, 0.0, 1.0])
    np.testing.assert_allclose(y, yy / np.linalg.norm(yy), atol=1e-12)
    np.testing.assert_allclose(z, np.cross(x, y), atol=1e-12)
    np.testing.assert_allclose(T[:3, 3], eye, atol=0)
    assert abs(y[2]) < 1e-12  # y is horizontal


def test_view_frame_known_answer():
    # looking along +x_W: y = x cross z = -y_W, z = x cross y = -z_W
    np.testing.assert_allclose(view_frame([0, 0, 0], [3, 0, 0]), np.diag([1.0, -1.0, -1.0, 1.0]),
                               atol=1e-15)


@pytest.mark.parametrize("eye,target", [([0, 0, 0], [0, 0, 1]), ([1, 1, 1], [1, 1, -2]),
                                        ([1, 2, 3], [1, 2, 3])], ids=["up", "down", "same"])
def test_view_frame_undefined(eye, target):
    with pytest.raises(tg.InvalidInputError):
        view_frame(eye, target)


def test_view_frame_non_finite():
    with pytest.raises(tg.InvalidInputError):
        view_frame([np.nan, 0, 0], [1, 0, 0])


def test_view_pose_around_known_answer():
    center = np.array([1.3, 0.0, 0.97])
    T = view_pose_around(center, 180.0, 30.0, 1.2)
    c30, s30 = math.cos(math.radians(30)), 0.5
    eye = center + [-1.2 * c30, 0.0, 1.2 * s30]
    np.testing.assert_allclose(T[:3, 3], eye, atol=1e-12)
    np.testing.assert_allclose(T[:3, 3], [1.3 - 1.0392304845413265, 0.0, 1.57], atol=1e-12)
    np.testing.assert_allclose(T[:3, 0], [c30, 0.0, -s30], atol=1e-12)   # towards the centre
    np.testing.assert_allclose(T[:3, 1], [0.0, -1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(T[:3, 2], [-s30, 0.0, -c30], atol=1e-12)
    _check_rigid(T)


@pytest.mark.parametrize("az,el,dist", [(0, 0, 1), (90, 20, 1.3), (-45, -10, 2.0), (270, 60, 0.5)])
def test_view_pose_around_geometry(az, el, dist):
    center = np.array([0.5, -0.2, 1.0])
    T = view_pose_around(center, az, el, dist)
    offset = T[:3, 3] - center
    assert np.linalg.norm(offset) == pytest.approx(dist, abs=1e-12)
    assert math.degrees(math.asin(offset[2] / dist)) == pytest.approx(el, abs=1e-9)
    if abs(el) < 89:
        assert math.degrees(math.atan2(offset[1], offset[0])) % 360 == pytest.approx(az % 360, abs=1e-9)
    np.testing.assert_allclose(T[:3, 0], -offset / dist, atol=1e-12)
    _check_rigid(T)


@pytest.mark.parametrize("az,el,dist", [(0, 90, 1), (0, -90, 1), (0, 95, 1), (0, 10, 0),
                                        (0, 10, -1), (np.nan, 10, 1), (0, 10, np.inf)])
def test_view_pose_around_rejects(az, el, dist):
    with pytest.raises(tg.InvalidInputError):
        view_pose_around([0, 0, 0], az, el, dist)


def test_pose_from_xyz_rpy_matches_axis_rotations():
    r, p, y = 0.3, -0.6, 2.1
    def Rx(a): return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    def Ry(a): return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    def Rz(a): return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    T = pose_from_xyz_rpy([1, 2, 3], [r, p, y])
    np.testing.assert_allclose(T[:3, :3], Rz(y) @ Ry(p) @ Rx(r), atol=1e-12)
    np.testing.assert_array_equal(T[:3, 3], [1, 2, 3])


def test_as_pose_accepts_rigid():
    T = pose_from_xyz_rpy([0.1, -0.2, 0.3], [0.5, 0.2, -1.0])
    out = as_pose(T)
    assert out.dtype == np.float64 and out.shape == (4, 4)
    np.testing.assert_array_equal(out, T)
    np.testing.assert_array_equal(as_pose(np.eye(4).tolist()), np.eye(4))


def _with(T, i, j, v):
    T = T.copy()
    T[i, j] = v
    return T


_RIGID = pose_from_xyz_rpy([0.1, -0.2, 0.3], [0.5, 0.2, -1.0])


@pytest.mark.parametrize("T", [
    np.array([[1, 0.3, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]),
    np.diag([1.0, 1.0, 1.01, 1.0]),
    np.diag([0.5, 0.5, 0.5, 1.0]),
    np.diag([1.0, -1.0, 1.0, 1.0]),
    _with(np.eye(4), 3, 0, 0.1),
    np.diag([1.0, 1.0, 1.0, 2.0]),
    _with(_RIGID, 1, 3, np.nan),
    _with(_RIGID, 0, 0, np.inf),
    np.eye(3),
    np.eye(4)[:3],
    np.zeros((4, 4, 1)),
    np.zeros(16),
], ids=["shear", "scale_z", "uniform_scale", "reflection", "last_row", "last_row_w", "nan",
        "inf", "3x3", "3x4", "4x4x1", "flat16"])
def test_as_pose_rejects(T):
    with pytest.raises(tg.InvalidInputError) as info:
        as_pose(T, "T_test")
    assert isinstance(info.value, ValueError)
    assert "T_test" in str(info.value)


def test_as_pose_rejects_non_numeric_with_typed_error():
    with pytest.raises(tg.InvalidInputError):
        as_pose([["a", "b", "c", "d"]] * 4)


def test_as_box_checks_pose_and_size():
    from taskgrasp.geometry import as_box

    T, size = as_box((np.eye(4), [0.5, 0.6, 0.3]), "O")
    np.testing.assert_allclose(T, np.eye(4))
    np.testing.assert_allclose(size, [0.5, 0.6, 0.3])
    bad_rot = np.eye(4)
    bad_rot[0, 0] = 2.0
    for box, match in ((np.eye(4), "O must be"), ((np.eye(4), [0.5, 0.5]), "O size"),
                       ((np.eye(4), [0.5, 0.0, 0.3]), "O size"), ((np.eye(4), [0.5, np.nan, 0.3]), "O size"),
                       ((np.eye(4), "big"), "O size"), ((bad_rot, [0.5, 0.5, 0.5]), "O pose")):
        with pytest.raises(tg.InvalidInputError, match=match):
            as_box(box, "O")


def test_perturb_planar_stays_in_its_bounds_and_turns_about_the_origin():
    import math

    from taskgrasp.geometry import perturb_planar

    T = tg.geometry.pose_from_xyz_rpy([1.0, -0.5, 0.8], [0.2, -0.1, 0.7])
    rng = np.random.default_rng(3)
    for _ in range(200):
        P = perturb_planar(T, rng, 0.15, math.radians(5.0))
        assert np.hypot(*(P[:2, 3] - T[:2, 3])) <= 0.15 + 1e-12 and P[2, 3] == T[2, 3]
        R = P[:3, :3] @ T[:3, :3].T          # a pure turn about the vertical
        np.testing.assert_allclose(R[2], [0, 0, 1], atol=1e-12)
        assert abs(math.atan2(R[1, 0], R[0, 0])) <= math.radians(5.0) + 1e-12
    # The draws, in order: the offset's radius (sqrt of a uniform), its direction, the yaw.
    u = np.random.default_rng(7).uniform(size=3)
    P = perturb_planar(np.eye(4), np.random.default_rng(7), 0.2, 0.1)
    r, a, yaw = 0.2 * math.sqrt(u[0]), 2 * math.pi * u[1], -0.1 + 0.2 * u[2]
    np.testing.assert_allclose(P[:2, 3], [r * math.cos(a), r * math.sin(a)], atol=1e-12)
    assert math.atan2(P[1, 0], P[0, 0]) == pytest.approx(yaw)
    np.testing.assert_allclose(perturb_planar(T, np.random.default_rng(0), 0.0, 0.0), T)
