"""The simulated SICK LMS100 on the base front (DESIGN.md; ``sensors.sick``): one horizontal
2-D scan, its beams every ``resolution_deg`` over ``fov_deg`` about the sensor's +x, cast with
the scene's Embree ray caster (:func:`taskgrasp._core.simulate_scan`, the same range model as
the other lidars). Frames: S the sensor (x forward, z up), mounted at ``mount`` (B, m) with
``mount_yaw_deg``; poses (4, 4)."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.config import Sick
from taskgrasp.geometry import as_pose
from taskgrasp.sim.lidar import Scan

__all__ = ["sick_directions", "sick_mount", "sick_range_model", "sick_scan"]


def sick_directions(cfg: Sick) -> np.ndarray:
    """(K, 3) unit beam directions in S, ordered by angle from -fov/2 to +fov/2 about +x."""
    n = int(math.floor(cfg.fov_deg / cfg.resolution_deg + 1e-9)) + 1
    a = np.radians(-cfg.fov_deg / 2 + cfg.resolution_deg * np.arange(n))
    return np.column_stack([np.cos(a), np.sin(a), np.zeros(n)])


def sick_mount(cfg: Sick) -> np.ndarray:
    """T_B_S (4, 4): the sensor in the base frame."""
    T = np.eye(4)
    c, s = math.cos(cfg.mount_yaw), math.sin(cfg.mount_yaw)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = cfg.mount
    return T


def sick_range_model(cfg: Sick) -> Any:
    """The C++ RangeModel of the SICK (m, rad)."""
    r = _core.RangeModel()
    r.min_range, r.max_range = cfg.min_range, cfg.max_range
    r.range_sigma, r.max_incidence = cfg.range_sigma, cfg.max_incidence
    return r


def sick_scan(scene: Any, T_W_B: ArrayLike, cfg: Sick, seed: int = 0, threads: int = 0) -> Scan:
    """One SICK scan of ``scene`` (:class:`taskgrasp.sim.Scene`) from the base at T_W_B (4, 4, W):
    one line, a return per beam that hits within the range window (noise drawn from ``seed``)."""
    T_W_S = as_pose(T_W_B, "T_W_B") @ sick_mount(cfg)
    core = _core.simulate_scan(scene.ray_caster, [T_W_S], sick_directions(cfg), sick_range_model(cfg),
                               int(seed), int(threads))
    return dataclasses.replace(Scan._from_core(core), duration_s=1.0 / cfg.scan_rate_hz)
