"""Poses and frames. A transform that maps frame B coordinates into W is named ``T_W_B`` and
is a (4, 4) float64 array; lengths in m, angles in rad unless a name ends in ``_deg``."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core

__all__ = ["as_pose", "view_frame", "view_pose_around", "pose_from_xyz_rpy"]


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
