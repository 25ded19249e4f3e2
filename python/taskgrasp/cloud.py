"""``PointCloud``: points (N, 3) in m and optional unit normals (N, 3), in a frame the caller
names (W unless stated). Converts to and from NumPy arrays, Open3D clouds and PLY/PCD files."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.geometry import as_pose

if TYPE_CHECKING:  # open3d is imported lazily: it is large and not needed by every caller
    import open3d

__all__ = ["PointCloud"]


def _as_points(values: ArrayLike, what: str) -> np.ndarray:
    try:
        arr = np.asarray(values)
    except (TypeError, ValueError) as exc:
        raise _core.InvalidInputError(f"{what}: expected an (N, 3) array of numbers: {exc}") from exc
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise _core.InvalidInputError(f"{what}: expected an (N, 3) array, got shape {arr.shape}")
    # Real numbers only: complex values would lose their imaginary part silently, booleans are
    # no coordinates.
    if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
        raise _core.InvalidInputError(f"{what}: expected real numbers, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.float64)


@dataclass(frozen=True, eq=False)
class PointCloud:
    """Points (N, 3) float64 in m and optional unit normals (N, 3); validated on creation."""

    points: np.ndarray
    normals: np.ndarray | None = None

    def __post_init__(self) -> None:
        points = _as_points(self.points, "points")
        normals = None if self.normals is None else _as_points(self.normals, "normals")
        if normals is not None and normals.shape[0] != points.shape[0]:
            raise _core.InvalidInputError(
                f"{normals.shape[0]} normals for {points.shape[0]} points; one normal per point "
                "is required (or normals=None)")
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "normals", normals)
        # The C++ constructor checks finite values and one unit normal per point.
        self._core()

    # -- conversions ---------------------------------------------------------------------
    @classmethod
    def from_numpy(cls, points: ArrayLike, normals: ArrayLike | None = None) -> "PointCloud":
        """From (N, 3) arrays (float32 or float64)."""
        return cls(np.asarray(points), None if normals is None else np.asarray(normals))

    @classmethod
    def from_open3d(cls, cloud: "open3d.geometry.PointCloud") -> "PointCloud":
        """From an ``open3d.geometry.PointCloud`` (normals copied when it has them)."""
        points = np.asarray(cloud.points)
        normals = np.asarray(cloud.normals) if cloud.has_normals() else None
        return cls(points.reshape(-1, 3), None if normals is None else normals.reshape(-1, 3))

    @classmethod
    def from_any(cls, cloud: Any) -> "PointCloud":
        """Accepts a PointCloud, an Open3D cloud, an (N, 3) array or a (points, normals) pair."""
        if isinstance(cloud, PointCloud):
            return cloud
        if isinstance(cloud, _core.PointCloud):
            return cls._from_core(cloud)
        if hasattr(cloud, "points") and hasattr(cloud, "has_normals"):
            return cls.from_open3d(cloud)
        if isinstance(cloud, tuple) and len(cloud) == 2:
            return cls.from_numpy(cloud[0], cloud[1])
        return cls.from_numpy(cloud)

    def to_open3d(self) -> "open3d.geometry.PointCloud":
        """As an ``open3d.geometry.PointCloud``."""
        import open3d  # deferred on purpose: a slow import (seconds) that only Open3D users need

        # Open3D needs writeable arrays; views of the C++ results are read-only.
        out = open3d.geometry.PointCloud(open3d.utility.Vector3dVector(np.array(self.points)))
        if self.normals is not None:
            out.normals = open3d.utility.Vector3dVector(np.array(self.normals))
        return out

    def _core(self) -> _core.PointCloud:
        return _core.PointCloud(self.points, self.normals)

    @classmethod
    def _from_core(cls, c: _core.PointCloud) -> "PointCloud":
        normals = np.asarray(c.normals)
        return cls(np.asarray(c.points), normals if normals.shape[0] else None)

    # -- files ----------------------------------------------------------------------------
    @classmethod
    def read(cls, path: str | Path) -> "PointCloud":
        """Read a .ply or .pcd file (normals when present: nx/ny/nz or normal_x/y/z).

        Raises FileIOError when it cannot be read, MalformedFileError when it is not a cloud.
        """
        return cls._from_core(_core.read_point_cloud(str(path)))

    def write(self, path: str | Path, binary: bool = True) -> None:
        """Write to .ply (nx/ny/nz, float64) or .pcd (normal_x/y/z, float64)."""
        try:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _core.FileIOError(f"cannot create the folder of '{path}': {exc}") from exc
        _core.write_point_cloud(str(path), self._core(), binary)

    # -- queries --------------------------------------------------------------------------
    def __len__(self) -> int:
        return int(self.points.shape[0])

    @property
    def has_normals(self) -> bool:
        return self.normals is not None

    def transformed(self, T_A_B: ArrayLike) -> "PointCloud":
        """This cloud (in frame B) mapped into frame A by the rigid transform T_A_B."""
        return PointCloud._from_core(self._core().transformed(as_pose(T_A_B, "T_A_B")))

    def select(self, indices: ArrayLike) -> "PointCloud":
        """The rows ``indices`` (integers in [-N, N), or a boolean mask of length N)."""
        idx = np.asarray(indices)
        n = len(self)
        if idx.dtype == bool:
            if idx.shape != (n,):
                raise _core.InvalidInputError(f"select: a boolean mask needs shape ({n},), got {idx.shape}")
        elif idx.size == 0:
            idx = idx.astype(np.int64)
        elif not np.issubdtype(idx.dtype, np.integer) or idx.ndim != 1:
            raise _core.InvalidInputError(f"select: expected a 1-D array of integer indices or a mask, got "
                                          f"dtype {idx.dtype}, shape {idx.shape}")
        elif idx.min() < -n or idx.max() >= n:
            raise _core.InvalidInputError(f"select: indices must lie in [{-n}, {n}) for {n} points, got "
                                          f"{idx.min()} .. {idx.max()}")
        return PointCloud(self.points[idx], None if self.normals is None else self.normals[idx])

    def __repr__(self) -> str:
        return f"PointCloud({len(self)} points{', normals' if self.has_normals else ''})"
