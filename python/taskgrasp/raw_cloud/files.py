"""Raw clouds as their files hold them (raw_cloud/__init__.py says the whole pipeline): the
:class:`RawCloud` value, the command line's vector and frame arguments, and the names of where a
viewpoint, an up or normals came from. Frames: C, the cloud's file frame; lengths in m."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.cloud import PointCloud
from taskgrasp.errors import InvalidInputError, MalformedFileError
from taskgrasp.files import load_json, read_text
from taskgrasp.geometry import as_pose
from taskgrasp.names import NameEnum

__all__ = ["RawCloud", "ObjectChoice", "Source", "parse_vector", "load_frame", "load_cloud_pose", "as_vector", "rotation_wxyz"]


class ObjectChoice(NameEnum):
    """Which object clusters are planned for."""
    largest = "largest"   #: the cluster with the most points
    nearest = "nearest"   #: the cluster whose centroid is nearest the viewpoint
    all = "all"           #: every cluster, one plan each


class Source(NameEnum):
    """Where a viewpoint, up direction or normals came from."""
    given = "given"            #: by the caller (--viewpoint, --up, --frame)
    file = "file"              #: the file (PCD VIEWPOINT, normal fields)
    sensor_origin = "sensor_origin"  #: C's origin (the cloud is in the sensor frame)
    camera = "camera"          #: guessed: -y of the viewpoint (camera convention)
    z_up = "z_up"              #: guessed: +z of the viewpoint (lidar, z-up map)
    estimated = "estimated"    #: PCA normals towards the viewpoint


@dataclass(frozen=True, eq=False)
class RawCloud:
    """A cloud as its file holds it: ``points`` (N, 3) float64 m in the file's frame C, NaN
    kept; ``normals`` (N, 3) or None; ``width`` x ``height`` (height 1: unorganised);
    ``viewpoint`` the sensor origin (3,) in C and ``orientation`` (w, x, y, z), None when the
    file does not say; ``dtype`` of the coordinates in the file."""

    points: np.ndarray
    normals: np.ndarray | None = None
    width: int = 0
    height: int = 1
    viewpoint: np.ndarray | None = None
    orientation: np.ndarray | None = None
    dtype: str = "float64"

    @classmethod
    def read(cls, path: str | Path) -> "RawCloud":
        """A .ply or .pcd file as written (NaN kept, organised kept, PCD VIEWPOINT read).
        Raises FileIOError, MalformedFileError, ResourceLimitError as PointCloud.read."""
        r = _core.read_raw_point_cloud(str(path))
        normals = np.asarray(r.normals)
        has_vp = bool(r.has_viewpoint)
        return cls(np.asarray(r.points), normals if normals.shape[0] else None, int(r.width), int(r.height),
                   np.asarray(r.viewpoint_origin, float) if has_vp else None,
                   np.asarray(r.viewpoint_orientation, float) if has_vp else None, str(r.xyz_type))

    @classmethod
    def from_any(cls, cloud: Any, viewpoint: ArrayLike | None = None) -> "RawCloud":
        """A RawCloud, a PointCloud, an (N, 3) array (float32 or float64, NaN allowed), an
        (H, W, 3) organised array, or a (points, normals) pair; ``viewpoint`` (3,) in C."""
        if isinstance(cloud, RawCloud):
            return cloud
        if isinstance(cloud, PointCloud):
            return cls(cloud.points, cloud.normals, len(cloud), 1, as_vector(viewpoint, "viewpoint"))
        normals = None
        if isinstance(cloud, tuple) and len(cloud) == 2:
            cloud, normals = cloud
        arr = np.asarray(cloud)
        if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
            raise InvalidInputError(f"raw cloud: expected real numbers, got dtype {arr.dtype}")
        width, height = (arr.shape[1], arr.shape[0]) if arr.ndim == 3 else (arr.shape[0] if arr.ndim == 2 else 0, 1)
        pts = arr.reshape(-1, 3) if arr.ndim == 3 and arr.shape[2] == 3 else arr
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise InvalidInputError(f"raw cloud: expected (N, 3) or (H, W, 3) points, got shape {arr.shape}")
        nrm = None if normals is None else np.asarray(normals, dtype=np.float64).reshape(-1, 3)
        if nrm is not None and nrm.shape != pts.shape:
            raise InvalidInputError(f"raw cloud: {nrm.shape[0]} normals for {pts.shape[0]} points")
        return cls(np.asarray(pts, dtype=np.float64), nrm, width, height, as_vector(viewpoint, "viewpoint"),
                   None, str(arr.dtype))

    def __len__(self) -> int:
        return int(self.points.shape[0])


def as_vector(value: ArrayLike | None, what: str) -> np.ndarray | None:
    """``value`` as a finite (3,) array (None stays None); InvalidInputError otherwise."""
    if value is None:
        return None
    try:
        v = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{what} must be three numbers (x, y, z), got {value!r}") from exc
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise InvalidInputError(f"{what} must be three finite numbers (x, y, z), got {value!r}")
    return v


def parse_vector(text: str, what: str, unit: bool = False) -> np.ndarray:
    """``"X,Y,Z"`` as a (3,) array (the command line's --viewpoint, --up); ``unit``: normalised
    and non-zero. Raises InvalidInputError naming ``what`` and the text."""
    parts = [p.strip() for p in str(text).split(",")]
    try:
        v = np.array([float(p) for p in parts])
    except ValueError:
        raise InvalidInputError(f"{what} takes X,Y,Z (three numbers), got {text!r}") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise InvalidInputError(f"{what} takes X,Y,Z (three finite numbers), got {text!r}")
    if unit:
        n = np.linalg.norm(v)
        if n < 1e-9:
            raise InvalidInputError(f"{what} must be a non-zero direction, got {text!r}")
        v = v / n
    return v


def load_frame(path: str | Path) -> np.ndarray:
    """A 4x4 rigid transform T_F_C from a file: JSON (a 4x4 list, or an object with key ``T``,
    ``T_W_C`` or ``T_F_C``) or whitespace-separated text (4 rows of 4 numbers). Raises FileIOError,
    MalformedFileError or InvalidInputError (not rigid)."""
    p = Path(path)
    if p.suffix.lower() == ".json":
        doc = load_json(p, "frame file")
        if isinstance(doc, dict):
            keys = [k for k in ("T", "T_F_C", "T_W_C") if k in doc]
            if not keys:
                raise MalformedFileError(f"frame file '{p}' must hold a 4x4 list or a key T, T_F_C or T_W_C")
            doc = doc[keys[0]]
        return as_pose(doc, f"frame file '{p}'")
    text = read_text(p, "frame file")
    try:
        rows = [[float(v) for v in line.replace(",", " ").split()] for line in text.splitlines() if line.strip()
                and not line.lstrip().startswith("#")]
        T = np.array(rows, dtype=float)
    except ValueError:
        raise MalformedFileError(f"frame file '{p}' must hold 4 rows of 4 numbers (or JSON)") from None
    if T.shape != (4, 4):
        raise MalformedFileError(f"frame file '{p}' must hold 4 rows of 4 numbers, got shape {T.shape}")
    return as_pose(T, f"frame file '{p}'")


def load_cloud_pose(text: str | Path) -> np.ndarray:
    """T_W_C (4, 4), the pose in W of a cloud that grasps were planned on: ``"world"`` (the cloud
    was written in W: identity), the JSON ``raw-scan --pose-out`` writes (``T_W_S`` and ``frame``:
    T_W_S for a sensor-frame cloud, identity for a world-frame one), or what :func:`load_frame`
    reads (a 4x4 T_W_C). Raises as :func:`load_frame`."""
    if str(text) == "world":
        return np.eye(4)
    p = Path(text)
    if p.suffix.lower() == ".json":
        doc = load_json(p, "cloud pose file")
        if isinstance(doc, dict) and "T_W_S" in doc:
            frame = doc.get("frame", "sensor")
            if frame not in ("sensor", "world"):
                raise MalformedFileError(f"cloud pose file '{p}': frame must be 'sensor' or 'world', got {frame!r}")
            T = as_pose(doc["T_W_S"], f"cloud pose file '{p}': T_W_S")
            return T if frame == "sensor" else np.eye(4)
    return load_frame(p)


def rotation_wxyz(q: np.ndarray) -> np.ndarray:
    """The rotation matrix of a quaternion (w, x, y, z), normalised first."""
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


