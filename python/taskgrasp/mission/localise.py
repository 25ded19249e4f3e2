"""Base localisation at a stop (issue 19; docs/localisation.md): the Velodyne turn the
Navigation state takes when the base stands still, with the base laser's scan when the backend
has one, is matched against W before the turn is inserted into W; a trusted estimate becomes the
believed base pose (``RobotBackend.correct_base_pose``) and the turn is re-expressed from it.
Per stop the result is logged (event "localisation") and kept in ``ctx.report["localisation"]``;
with a backend that knows the truth (:class:`~taskgrasp.backend.GroundTruth`) the planar error
before and after. Poses (4, 4) T_W_B in W; m, deg in the records."""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np

from taskgrasp.backend import GroundTruth, LidarScan
from taskgrasp.localisation import BaseLocaliser, error_record, region_box
from taskgrasp.mission.context import MissionContext

__all__ = ["localise_stop", "summarise_localisation"]


def _true_base(ctx: MissionContext, T_W_B: np.ndarray) -> np.ndarray | None:
    """The true base pose, when the backend knows it: GroundTruth maps a believed sensor pose to
    the true one, and the base frame is such a pose."""
    if not isinstance(ctx.backend, GroundTruth):
        return None
    T = ctx.backend.true_sensor_pose(T_W_B)
    return None if T is None else np.asarray(T, float)


def _moved(scan: LidarScan, C: np.ndarray) -> LidarScan:
    """The scan re-expressed through the correction C (T_W_W, (4, 4))."""
    R, t = C[:3, :3], C[:3, 3]
    return LidarScan(scan.lidar, scan.points_W @ R.T + t, scan.origins_W @ R.T + t, scan.duration_s)


def _exclusion(ctx: MissionContext) -> list[tuple[np.ndarray, np.ndarray]]:
    """The box O (the object being modelled: it changes as the robot handles it) as an
    axis-aligned box in W, grown by one W leaf."""
    if ctx.object_region is None:
        return []
    T_O, size = ctx.object_region
    return [region_box(T_O, size, ctx.world.resolution if ctx.world is not None else 0.0)]


def localise_stop(ctx: MissionContext, turn: LidarScan) -> LidarScan:
    """Localises the base standing still after a drive, with ``turn`` (its Velodyne turn) and the
    base laser's scan, against W (``localisation`` config section). A trusted result corrects
    the backend's believed pose; the turn is returned re-expressed from the pose the robot now
    believes (unchanged when localisation is off, W has no structure yet or the result is not
    trusted). A trusted result is kept as ``ctx.localised`` until the base moves."""
    lc = ctx.config.localisation
    if not lc.enabled or ctx.world is None:
        return turn
    scans = [turn] if "velodyne" in lc.lidars else []
    if "sick" in lc.lidars and ctx.backend.has_base_laser:
        with ctx.clock.measure("simulation"):
            scans.append(ctx.backend.base_laser_scan())  # taken while the Velodyne turns
    scans = [s for s in scans if len(s.points_W)]
    T_b = ctx.backend.base_pose()
    record: dict[str, Any] = {"stop": len(ctx.report.setdefault("localisation", []))}
    with ctx.clock.measure("other"):
        loc = BaseLocaliser(ctx.config)
        # W's leaves at the centroid of their returns. W built outside the mission's inserts (the
        # simulation-only room tour) has none for most of its leaves, and leaf centres are half a
        # leaf (5 cm) off the walls: no better than the base error, so no localisation then
        # (docs/localisation.md).
        if ctx.config.mission.clear_room.mode == "tour" or ctx.leaf_centroids is None:
            ctx.log.note("localisation", status="skipped", reason="W holds no returns (the room tour built it)")
            return turn
        world_pts = loc.map_points(ctx.world, ctx.leaf_centroids)
        if not scans or len(world_pts) == 0:
            ctx.log.note("localisation", status="skipped",
                         reason="no returns" if not scans else "W has no structure yet")
            return turn
        pts = np.concatenate([s.points_W for s in scans])
        res = loc.localise(pts, world_pts, T_b, _exclusion(ctx), lidars=tuple(s.lidar for s in scans))
    record.update(res.to_dict())
    T_true = _true_base(ctx, T_b)
    if T_true is not None:
        record.update(error_record(T_true, T_b, res.T_W_B))
    ctx.report["localisation"].append(record)
    ctx.log.note("localisation", **record)
    if not res.trusted:
        return turn
    ctx.localised = res
    ctx.backend.correct_base_pose(res.T_W_B)
    return _moved(turn, res.T_W_B @ np.linalg.inv(T_b))


def summarise_localisation(records: list[dict[str, Any]]) -> dict[str, Any]:
    """The mission's figures over its stops: counts by status and, where the truth was known,
    the median and 95th percentile of the planar error before and after (m, deg)."""
    out: dict[str, Any] = {"stops": len(records), "trusted": sum(r["status"] == "trusted" for r in records)}
    out["statuses"] = dict(sorted(Counter(r["status"] for r in records).items()))
    for key in ("error_before_m", "error_before_deg", "error_after_m", "error_after_deg"):
        v = [r[key] for r in records if key in r]
        if v:
            out[key.replace("error_", "median_")] = round(float(np.median(v)), 4)
            out[key.replace("error_", "p95_")] = round(float(np.percentile(v, 95)), 4)
            out[key.replace("error_", "stops_")] = v  # per stop, for figures pooled over missions
    return out
