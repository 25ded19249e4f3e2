"""Simulated lidar scans: the wrist Hokuyo sweep and the mast Velodyne turn, as typed results."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskgrasp import _core
from taskgrasp.cloud import PointCloud
from taskgrasp.config import default_config
from taskgrasp.config.sections import Hokuyo, Velodyne
from taskgrasp.perception import NormalResult, estimate_normals

__all__ = ["Scan", "hokuyo_params", "velodyne_params", "velodyne_mast_pose", "MAST_OFFSET_B"]

#: Where the Velodyne's mast stands in the base frame B (m, x y): behind the arm, on the base's back.
MAST_OFFSET_B = np.array([-0.40, 0.0])


def hokuyo_params(cfg: Hokuyo | None = None) -> _core.HokuyoParams:
    """C++ parameters of the Hokuyo (``sensors.hokuyo``; defaults.yaml when None)."""
    return (cfg or default_config().sensors.hokuyo).to_core()


def velodyne_params(cfg: Velodyne | None = None) -> _core.VelodyneParams:
    """C++ parameters of the Velodyne (``sensors.velodyne``; defaults.yaml when None)."""
    return (cfg or default_config().sensors.velodyne).to_core()


def velodyne_mast_pose(T_W_B: np.ndarray, mast_height: float) -> np.ndarray:
    """T_W_V (4, 4) of the Velodyne on its mast: the base pose T_W_B (4, 4, W) moved by
    :data:`MAST_OFFSET_B` in B, at ``mast_height`` m above the floor (``sensors.velodyne``)."""
    T = np.array(T_W_B, dtype=float)
    T[:3, 3] += T[:3, :3] @ np.array([MAST_OFFSET_B[0], MAST_OFFSET_B[1], 0.0])
    T[2, 3] = float(mast_height)
    return T


@dataclass(frozen=True, eq=False)
class Scan:
    """One lidar scan. Every return keeps the sensor pose (line) it was measured from.

    Attributes: ``sensor_poses`` (L, 4, 4) T_W_E per line; ``points_E`` (N, 3) m, each in the
    frame of its line; ``points_W`` (N, 3) the same returns in W; ``origins_W`` (N, 3) the
    sensor origin of each return in W; ``line``, ``beam`` (N,); ``element_ids`` (N,) scene
    element hit (ground truth); ``true_normals_W`` (N, 3); ``stats`` ray counts (rays, returns,
    no_hit, out_of_range, grazing); ``duration_s`` the sensor time of the scan.
    """

    sensor_poses: np.ndarray
    points_E: np.ndarray
    points_W: np.ndarray
    origins_W: np.ndarray
    line: np.ndarray
    beam: np.ndarray
    element_ids: np.ndarray
    true_normals_W: np.ndarray
    stats: dict[str, int]
    duration_s: float

    @classmethod
    def _from_core(cls, s: _core.Scan) -> "Scan":
        st = s.stats
        return cls(
            sensor_poses=np.asarray(s.sensor_poses, dtype=np.float64).reshape(-1, 4, 4),
            points_E=np.asarray(s.points_E),
            points_W=np.asarray(s.points_W()),
            origins_W=np.asarray(s.origins_W()),
            line=np.asarray(s.line, dtype=np.int64),
            beam=np.asarray(s.beam, dtype=np.int64),
            element_ids=np.asarray(s.element_id, dtype=np.int64),
            true_normals_W=np.asarray(s.true_normals_W),
            stats={k: int(getattr(st, k)) for k in ("rays", "returns", "no_hit", "out_of_range", "grazing")},
            duration_s=float(s.duration_s),
        )

    def __len__(self) -> int:
        return int(self.points_E.shape[0])

    def estimate_normals(self, k: int | None = None) -> NormalResult:
        """Normals from the scan (k neighbours, default ``perception.normals_k``), each oriented
        towards the sensor origin of its return; the result says which returns kept a normal
        and how many were dropped (degenerate neighbourhood)."""
        return estimate_normals(PointCloud(self.points_W), self.origins_W, k=k)

    def cloud(self, normals: bool = True, k: int | None = None) -> PointCloud:
        """The scan as a cloud in W; with ``normals``, those of :meth:`estimate_normals` (the
        returns that got none are left out)."""
        if not normals or len(self) == 0:
            return PointCloud(self.points_W)
        return self.estimate_normals(k).cloud
