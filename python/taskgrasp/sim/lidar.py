"""Simulated lidar scans: the wrist Hokuyo sweep and the mast Velodyne turn, as typed results."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskgrasp import _core
from taskgrasp.cloud import PointCloud
from taskgrasp.config import HokuyoConfig, RangeConfig, VelodyneConfig, default_config

__all__ = ["Scan", "hokuyo_params", "velodyne_params"]


def _range(cfg: RangeConfig) -> _core.RangeModel:
    r = _core.RangeModel()
    r.min_range, r.max_range = cfg.min_range, cfg.max_range
    r.range_sigma, r.max_incidence = cfg.range_sigma, cfg.max_incidence
    return r


def hokuyo_params(cfg: HokuyoConfig | None = None) -> _core.HokuyoParams:
    """C++ parameters of the Hokuyo from the typed config (defaults.yaml when None)."""
    cfg = cfg or default_config().hokuyo
    p = _core.HokuyoParams()
    p.beams, p.fov, p.sweep, p.sweep_step = cfg.beams, cfg.fov, cfg.sweep, cfg.sweep_step
    p.scan_rate_hz = cfg.scan_rate_hz
    p.range = _range(cfg.range)
    return p


def velodyne_params(cfg: VelodyneConfig | None = None) -> _core.VelodyneParams:
    """C++ parameters of the Velodyne from the typed config (defaults.yaml when None)."""
    cfg = cfg or default_config().velodyne
    p = _core.VelodyneParams()
    p.lasers, p.azimuth_steps = cfg.lasers, cfg.azimuth_steps
    p.min_elevation, p.max_elevation = cfg.min_elevation, cfg.max_elevation
    p.range = _range(cfg.range)
    return p


@dataclass(frozen=True, eq=False)
class Scan:
    """One lidar scan. Every return keeps the sensor pose (line) it was measured from.

    Attributes: ``sensor_poses`` (L, 4, 4) T_W_E per line; ``points_E`` (N, 3) m, each in the
    frame of its line; ``line``, ``beam`` (N,); ``element_ids`` (N,) scene element hit (ground
    truth); ``true_normals_W`` (N, 3); ``stats`` ray counts (rays, returns, no_hit,
    out_of_range, grazing); ``duration_s`` the sensor time of the scan.
    """

    sensor_poses: np.ndarray
    points_E: np.ndarray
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
            line=np.asarray(s.line, dtype=np.int64),
            beam=np.asarray(s.beam, dtype=np.int64),
            element_ids=np.asarray(s.element_id, dtype=np.int64),
            true_normals_W=np.asarray(s.true_normals_W),
            stats={k: int(getattr(st, k)) for k in ("rays", "returns", "no_hit", "out_of_range", "grazing")},
            duration_s=float(s.duration_s),
        )

    def __len__(self) -> int:
        return int(self.points_E.shape[0])

    @property
    def points_W(self) -> np.ndarray:
        """Returns in W (m): each point mapped by the pose of its line."""
        R = self.sensor_poses[self.line, :3, :3]
        t = self.sensor_poses[self.line, :3, 3]
        return np.einsum("nij,nj->ni", R, self.points_E) + t

    @property
    def origins_W(self) -> np.ndarray:
        """Sensor origin in W of every return (m)."""
        return self.sensor_poses[self.line, :3, 3]

    def cloud(self, normals: bool = True, k: int | None = None) -> PointCloud:
        """The scan as a cloud in W; with ``normals``, estimated from the scan (k neighbours)
        and oriented towards the sensor origin of each return. Points whose neighbourhood is
        degenerate get no normal and are left out; call ``perception.estimate_normals``
        directly to get their count."""
        cloud = PointCloud(self.points_W)
        if not normals or len(cloud) == 0:
            return cloud
        from taskgrasp.perception import estimate_normals

        return estimate_normals(cloud, self.origins_W, k=k).cloud

    def select(self, mask: np.ndarray) -> "Scan":
        """The returns where ``mask`` is true (all lines kept)."""
        return Scan(self.sensor_poses, self.points_E[mask], self.line[mask], self.beam[mask],
                    self.element_ids[mask], self.true_normals_W[mask], dict(self.stats),
                    self.duration_s)
