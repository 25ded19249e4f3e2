"""Base localisation in the modelling-only loop (``ObjectModeller(..., localise=...)``,
``taskgrasp model``; docs/modelling.md "Localisation in the modelling loop").

The mission localises its base at every stop against the room map W (mission/localise.py); the
modelling loop on its own had no base and registered against the whole base error. Here each view
gets the base the mission would stand on (below the sensor, facing the object: the loop has no
base planner), the simulated base reaches it off by the view's error, and at the stop:

1. the simulator takes the Velodyne turn (mast on the base) and the SICK LMS100 scan from the
   true base, expressed from the believed one (:meth:`ViewLocaliser.stop_scans`; what a robot's
   lidars deliver);
2. the robot matches them against W's structure (the returns' centroid per W leaf, the object's
   box O left out) with the mission's :class:`~taskgrasp.localisation.BaseLocaliser`; a trusted
   result becomes the believed base (:meth:`ViewLocaliser.localise`); it sees only the scans and W;
3. the turn, re-expressed from that belief, goes into W (as the mission's Navigation state does).

Frames: W; poses (4, 4) T_W_B; m, rad."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from taskgrasp.backend import LidarScan
from taskgrasp.config import Config
from taskgrasp.localisation import BaseLocaliser, LeafCentroids, Localisation, error_record, region_box
from taskgrasp.sim.lidar import velodyne_mast_pose
from taskgrasp.sim.sick import sick_scan

__all__ = ["ViewLocaliser", "base_below_view", "localisation_record"]


def base_below_view(T_W_E: np.ndarray, target_W: np.ndarray) -> np.ndarray:
    """T_W_B (4, 4) of the base standing on the floor below the sensor pose T_W_E (W), its x axis
    towards ``target_W`` (3,) (the object region's centre): where the loop's view stands on the
    floor, as the mission's modelling bases face the object (2.9.1)."""
    x, y = float(T_W_E[0, 3]), float(T_W_E[1, 3])
    yaw = math.atan2(float(target_W[1]) - y, float(target_W[0]) - x)
    T = np.eye(4)
    c, s = math.cos(yaw), math.sin(yaw)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:2, 3] = x, y
    return T


def _believed(scan_points: np.ndarray, scan_origins: np.ndarray, B_true: np.ndarray, B_believed: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """Returns (points, origins) measured from the true base, expressed from the believed one."""
    M = B_believed @ np.linalg.inv(B_true)
    return scan_points @ M[:3, :3].T + M[:3, 3], scan_origins @ M[:3, :3].T + M[:3, 3]


class ViewLocaliser:
    """The stop-by-stop localisation of the modelling loop against its world octree ``world``
    (a :class:`~taskgrasp.mapping.WorldOctree`), for the object region ``region`` = (T_W_O, size)
    that is left out of the match. Every return inserted into W must also be passed to
    :meth:`add_returns` (the map is the returns' centroid in each occupied leaf)."""

    def __init__(self, scene: Any, world: Any, region: tuple[np.ndarray, np.ndarray], config: Config, seed: int):
        self.scene, self.world, self.config, self.seed = scene, world, config, int(seed)
        self.localiser = BaseLocaliser(config)
        self.centroids = LeafCentroids(world.resolution)
        self.exclude = [region_box(region[0], region[1], world.resolution)]
        self._stops = 0

    def add_returns(self, points_W: np.ndarray) -> None:
        """Returns (N, 3) (W as believed, m) that were inserted into W."""
        self.centroids.add(points_W)

    def stop_scans(self, B_true: np.ndarray, B_believed: np.ndarray) -> list[LidarScan]:
        """Simulator side: the lidars of ``localisation.lidars`` (the Velodyne turn from the mast,
        the SICK scan) taken from the true base ``B_true`` and expressed from ``B_believed``."""
        lc, sensors = self.config.localisation, self.config.sensors
        seed = self.seed + 70000 + 2 * self._stops
        self._stops += 1
        out = []
        if "velodyne" in lc.lidars:
            v = self.scene.velodyne_scan(velodyne_mast_pose(B_true, sensors.velodyne.mast_height), seed=seed)
            out.append(LidarScan("velodyne", *_believed(v.points_W, v.origins_W, B_true, B_believed),
                                 self.config.mission.scan_turn_s))
        if "sick" in lc.lidars:
            s = sick_scan(self.scene, B_true, sensors.sick, seed=seed + 1)
            out.append(LidarScan("sick", *_believed(s.points_W, s.origins_W, B_true, B_believed), s.duration_s))
        return [s for s in out if len(s.points_W)]

    def localise(self, scans: list[LidarScan], B_believed: np.ndarray) -> Localisation | None:
        """Robot side: the scans matched against W's structure from the believed base
        ``B_believed``; None when there is nothing to match (no returns, W without structure)."""
        world_pts = self.localiser.map_points(self.world, self.centroids)
        if not scans or len(world_pts) == 0:
            return None
        pts = np.concatenate([s.points_W for s in scans])
        return self.localiser.localise(pts, world_pts, B_believed, self.exclude, lidars=tuple(s.lidar for s in scans))


def localisation_record(loc: Localisation | None, B_true: np.ndarray, B_believed: np.ndarray) -> dict[str, Any]:
    """JSON-ready record of one stop: the localisation's figures (``status`` "skipped" when
    nothing was matched) and, from the simulation's truth, the planar error before and after
    (m, deg; for the report only: the loop never reads it)."""
    out: dict[str, Any] = {"status": "skipped"} if loc is None else loc.to_dict()
    # Localisation.T_W_B is the believed pose when not trusted: "after" is what the robot believes.
    out.update(error_record(B_true, B_believed, B_believed if loc is None else loc.T_W_B))
    return out
