"""Poses and frames. A transform that maps frame B coordinates into W is named ``T_W_B`` and
is a (4, 4) float64 array; lengths in m, angles in rad unless a name ends in ``_deg``."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core

__all__ = ["as_pose", "as_box", "perturb_planar", "view_frame", "view_pose_around", "pose_from_xyz_rpy"]


def as_pose(T: ArrayLike, what: str = "pose") -> np.ndarray:
    """``T`` as a (4, 4) float64 array after checking it is a rigid transform.

    Raises InvalidInputError (a ValueError) for a wrong shape, non-finite entries, a last row
    other than (0, 0, 0, 1) or a rotation block that is not orthonormal with det +1.
    """
    try:
        arr = np.asarray(T, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise _core.InvalidInputError(f"{what}: expected a (4, 4) array of numbers: {exc}") from exc
    if arr.shape != (4, 4):
        raise _core.InvalidInputError(f"{what}: expected a (4, 4) array, got shape {arr.shape}")
    return np.asarray(_core.pose_from_matrix(arr, what))


def as_box(box, what: str = "box") -> tuple[np.ndarray, np.ndarray]:
    """``box`` = (T_W_B (4, 4) at its centre, size (3,) m) checked: a rigid transform and three
    finite lengths > 0. Raises InvalidInputError otherwise."""
    try:
        T, size = box
    except (TypeError, ValueError):
        raise _core.InvalidInputError(f"{what} must be (T_W_B (4, 4), size (3,) m), got {box!r}") from None
    T = as_pose(T, f"{what} pose")
    try:
        size = np.asarray(size, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise _core.InvalidInputError(f"{what} size must be 3 lengths in m: {exc}") from exc
    if size.shape != (3,) or not np.all(np.isfinite(size)) or np.any(size <= 0):
        raise _core.InvalidInputError(f"{what} size must be 3 lengths > 0 m, got {size.tolist()}")
    return T, size


def perturb_planar(T: ArrayLike, rng: np.random.Generator, radius: float, max_yaw: float) -> np.ndarray:
    """``T`` (4, 4, W) moved by an offset uniform in a disc of ``radius`` m in W's x-y plane and
    turned by a yaw uniform in +-``max_yaw`` rad about the vertical through its origin: the
    base-pose error model of 3.7.1. Draws, in this order, the offset's radius, its direction
    and the yaw from ``rng``."""
    out = np.array(T, dtype=float)
    r = radius * math.sqrt(rng.uniform())
    a = rng.uniform(0.0, 2.0 * math.pi)
    yaw = rng.uniform(-max_yaw, max_yaw) if max_yaw > 0 else 0.0
    c, s = math.cos(yaw), math.sin(yaw)
    out[:3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ out[:3, :3]
    out[:2, 3] += r * np.array([math.cos(a), math.sin(a)])
    return out


def pose_from_xyz_rpy(xyz: ArrayLike, rpy: ArrayLike) -> np.ndarray:
    """T from a translation (m) and roll, pitch, yaw (rad): R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return np.asarray(_core.pose_from_xyz_rpy(np.asarray(xyz, dtype=float).reshape(3),
                                              np.asarray(rpy, dtype=float).reshape(3)))


def view_frame(eye_W: ArrayLike, target_W: ArrayLike) -> np.ndarray:
    """Sensor frame T_W_E of thesis 3.3 at ``eye_W`` looking at ``target_W`` (both W, m):
    x towards the target, y = x cross z_W, z = x cross y."""
    return np.asarray(_core.view_frame(np.asarray(eye_W, float), np.asarray(target_W, float)))


def view_pose_around(
    center_W: ArrayLike, azimuth_deg: float, elevation_deg: float, distance_m: float
) -> np.ndarray:
    """T_W_E of a sensor at (azimuth, elevation, distance) from ``center_W`` looking at it.

    Azimuth is measured in W about +z from +x; elevation upwards from the horizontal plane.
    Raises InvalidInputError for a non-positive distance or |elevation| >= 90 deg.
    """
    try:
        az, el, dist = float(azimuth_deg), float(elevation_deg), float(distance_m)
    except (TypeError, ValueError) as exc:
        raise _core.InvalidInputError(
            f"view (azimuth, elevation, distance) must be numbers: {exc}") from exc
    return np.asarray(_core.view_pose_around(np.asarray(center_W, dtype=float).reshape(3),
                                             math.radians(az), math.radians(el), dist))
