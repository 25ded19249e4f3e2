"""Clouds as sensors write them, made ready for the grasp planner (docs/raw_clouds.md).

A raw cloud is in the frame C of its file (a camera's: z forward, y down; a lidar's; a map's),
organised or not, may hold NaN (no return), may lack normals. :func:`prepare` turns it into
what the planner expects: object clusters with outward normals in a planner frame P whose z is
up (the supporting plane's normal) and whose origin lies on that plane (table at z = 0), and
``T_C_P``, which maps P back into C (grasps are returned in C).

The steps, each a rule for an unknown sensor and scene (docs/raw_clouds.md gives the reasons):
1. drop the non-finite points (counted);
2. the viewpoint (the sensor origin, C): given, the PCD ``VIEWPOINT``, else C's origin;
3. downsample (``perception.raw_cloud.leaf``);
4. the supporting plane (support.py): RANSAC planes around an up direction, given (``up``, or
   the z of a ``T_F_C`` frame) or guessed from the viewpoint's orientation (-y: the camera
   convention; +z: a lidar's, a z-up map's); a plane counts when the sensor saw its top, it is
   one connected piece, parallel to the best-supported plane, and holds objects; the highest
   such (a table above the floor);
5. objects: Euclidean clusters (PCL) of the points above the plane's band that rest on it, stand
   within it, are at most half its size, fit an object's and are sampled as a surface at the
   planner's voxel (support.surface_spacing: a sparse lidar's fragments are not);
6. normals of the chosen clusters, estimated towards the viewpoint unless the file gave them;
   the planner frame P (z up, origin on the plane under the objects, x away from the sensor).

Modules: files.py (the file's content, argument parsing), support.py (plane and clusters), this
one (the steps in order, :class:`Prepared`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.cloud import PointCloud
from taskgrasp.config import Config, default_config
from taskgrasp.errors import InvalidInputError, NoObjectError, NoPlaneError
from taskgrasp.geometry import as_pose
from taskgrasp.perception import estimate_normals, voxel_downsample
from taskgrasp.raw_cloud.files import (ObjectChoice, RawCloud, Source, as_vector, load_cloud_pose, load_frame,
                                       parse_vector, rotation_wxyz)
from taskgrasp.raw_cloud.support import find_support

__all__ = ["RawCloud", "Prepared", "ObjectCluster", "ObjectChoice", "Source", "prepare", "parse_vector",
           "load_frame", "load_cloud_pose", "frame_doc"]


@dataclass(frozen=True, eq=False)
class ObjectCluster:
    """One object above the plane: ``cloud`` its points with outward normals in P, ``centroid_C``
    (3,) m in C, ``size`` (3,) m its extent in P, ``points`` before normal estimation."""

    cloud: PointCloud
    centroid_C: np.ndarray
    size: np.ndarray
    points: int


@dataclass(frozen=True, eq=False)
class Prepared:
    """The planner's input made from a raw cloud: ``objects`` chosen clusters (in P, best
    first by the choice), ``T_C_P`` (4, 4) the planner frame P in the cloud frame C (z up, origin
    on the plane, x away from the sensor), ``plane_C`` the supporting plane n.p + d = 0 in C (n up),
    ``viewpoint_C``, ``up_C``, ``observed_C`` (M, 3) every downsampled finite point (what the
    sensor saw: free space for completion), ``observed_normals_C`` their normals when the file
    gave them (else None), ``clusters`` per object its indices into ``observed_C``, and ``stats``
    (counts and sources, JSON-ready)."""

    objects: list[ObjectCluster]
    T_C_P: np.ndarray
    plane_C: np.ndarray
    viewpoint_C: np.ndarray
    up_C: np.ndarray
    observed_C: np.ndarray
    observed_normals_C: np.ndarray | None = None
    clusters: list[np.ndarray] = field(default_factory=list)
    stats: dict[str, Any] = field(default_factory=dict)

    def to_P(self, points_C: np.ndarray) -> np.ndarray:
        """Points (N, 3) of C in P."""
        R, t = self.T_C_P[:3, :3], self.T_C_P[:3, 3]
        return (np.asarray(points_C, float) - t) @ R

    @property
    def plane_P(self) -> np.ndarray:
        """The supporting plane in P: z = 0."""
        return np.array([0.0, 0.0, 1.0, 0.0])


def _up_guesses(raw: RawCloud, up: np.ndarray | None, T_F_C: np.ndarray | None) -> list[tuple[np.ndarray, Source]]:
    if T_F_C is not None:
        return [(T_F_C[:3, :3].T @ np.array([0.0, 0.0, 1.0]), Source.given)]
    if up is not None:
        return [(up, Source.given)]
    R = rotation_wxyz(raw.orientation) if raw.orientation is not None else np.eye(3)
    return [(-R[:, 1], Source.camera), (R[:, 2], Source.z_up)]


def _planner_frame(plane: np.ndarray, origin_C: np.ndarray, viewpoint: np.ndarray) -> np.ndarray:
    """T_C_P: z the plane's normal, origin the foot of ``origin_C`` on the plane, x from the
    viewpoint's foot towards it (the sensor looks along +x, as the robot does in W)."""
    n = plane[:3]
    o = origin_C - (origin_C @ n + plane[3]) * n
    v = viewpoint - (viewpoint @ n + plane[3]) * n
    x = o - v
    if np.linalg.norm(x) < 1e-6:  # sensor straight above: any horizontal axis
        x = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    x = x - (x @ n) * n
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(n, x), n, o
    return T


def prepare(cloud: Any, viewpoint: ArrayLike | None = None, up: ArrayLike | None = None,
            T_F_C: ArrayLike | None = None, object: str | ObjectChoice = ObjectChoice.largest,
            config: Config | None = None, seed: int = 0, threads: int | None = None) -> Prepared:
    """The planner's input from a raw cloud (module docstring). ``cloud``: a :class:`RawCloud`
    or what :meth:`RawCloud.from_any` takes, in frame C (m). ``viewpoint`` (3,) the sensor origin
    in C; ``up`` (3,) gravity up in C; ``T_F_C`` (4, 4) a transform into a frame F whose z is up
    (up = its z, in C). ``object``: largest, nearest or all.

    Raises InvalidInputError for an empty or all-NaN cloud and bad arguments, UnknownNameError
    for another ``object``, NoPlaneError when no supporting plane is found, NoObjectError when
    the plane holds no object."""
    cfg = config or default_config()
    rc = cfg.perception.raw_cloud
    try:
        choice = ObjectChoice(object)
    except ValueError:
        raise _core.UnknownNameError(f"object must be one of {', '.join(c.value for c in ObjectChoice)}, "
                                     f"got {object!r}") from None
    vp_given = as_vector(viewpoint, "viewpoint")
    raw = RawCloud.from_any(cloud, vp_given)
    up_v = as_vector(up, "up")
    if up_v is not None:
        if np.linalg.norm(up_v) < 1e-9:
            raise InvalidInputError("up must be a non-zero direction")
        up_v = up_v / np.linalg.norm(up_v)
    T_fc = None if T_F_C is None else as_pose(T_F_C, "T_F_C")
    if len(raw) == 0:
        raise InvalidInputError("the cloud is empty: no points to plan on")
    finite = np.all(np.isfinite(raw.points), axis=1)
    if raw.normals is not None:
        nn = np.linalg.norm(raw.normals, axis=1)
        normals_ok = bool(np.all(np.isfinite(raw.normals[finite])) and np.all(np.abs(nn[finite] - 1) < 1e-3))
    else:
        normals_ok = False
    if not np.any(finite):
        raise InvalidInputError(f"all {len(raw)} points of the cloud are NaN or infinite (no return): nothing to plan on")
    if vp_given is not None:
        vp, vp_source = vp_given, Source.given
    elif raw.viewpoint is not None:
        vp, vp_source = raw.viewpoint, Source.file
    else:
        vp, vp_source = np.zeros(3), Source.sensor_origin
    pts = raw.points[finite]
    full = PointCloud(pts, raw.normals[finite] if normals_ok else None)
    ds = voxel_downsample(full, rc.leaf)
    normals = ds.normals if normals_ok else None
    if normals is not None:  # averaged normals: renormalise (a voxel of opposed normals has none)
        nl = np.linalg.norm(normals, axis=1)
        keep = nl > 1e-3
        ds = ds.select(np.flatnonzero(keep))
        normals = ds.normals / nl[keep, None]
        ds = PointCloud(ds.points, normals)
    guesses = _up_guesses(raw, up_v, T_fc)
    best, found = find_support(ds.points, normals, vp, guesses, cfg, seed)
    stats: dict[str, Any] = {
        "input_points": len(raw), "width": raw.width, "height": raw.height, "dtype": raw.dtype,
        "non_finite_dropped": int(np.sum(~finite)), "downsampled": len(ds), "leaf": rc.leaf,
        "viewpoint_source": vp_source.value, "normals_source": (Source.file if normals_ok else Source.estimated).value,
        "planes": [{"plane": [float(v) for v in c.plane], "inliers": len(c.inliers), "above": c.above,
                    "objects": len(c.clusters), "up_source": c.guess.value} for c in found],
    }
    if best is None:
        if not found:
            tilt = cfg.perception.table.max_tilt if guesses[0][1] is Source.given else rc.up_tolerance
            said = ", ".join(f"{s.value} ({', '.join(f'{v:.2f}' for v in u)})" for u, s in guesses)
            raise NoPlaneError(
                f"no supporting plane in the cloud: no plane of >= {rc.min_plane_points} points (at a "
                f"{rc.plane_leaf * 1000:g} mm leaf) within {np.degrees(tilt):g} deg of up [{said}] "
                f"whose top the sensor saw, among {len(ds)} points; give the up direction (--up X,Y,Z or "
                "--frame T) if the sensor is rolled or pitched more than that"
                + ("" if normals_ok else "; a cloud of an object alone (no table) needs outward normals "
                   "(a model: the planner then takes it as it is)"))
        total_above = max(c.above for c in found)
        raise NoObjectError(
            f"the cloud holds a supporting plane ({max(len(c.inliers) for c in found)} points) but no object on it: "
            f"{total_above} points above its {cfg.perception.table.distance_threshold:g} m band, no cluster of "
            f">= {rc.min_cluster_points} points that rests on it, stands within it, is at most half its size, "
            f"fits {rc.max_object_width:g} x {rc.max_object_width:g} x {rc.max_object_height:g} m and is sampled "
            f"as densely as the planner's {cfg.grasp.voxel:g} m voxels"
            + ("" if normals_ok else "; if the cloud is an object alone (no table), give it outward normals "
               "(a model: the planner then takes it as it is)"))
    plane = best.plane
    clusters = best.clusters
    centroids = [ds.points[c].mean(axis=0) for c in clusters]
    if choice is ObjectChoice.nearest:
        order = np.argsort([np.linalg.norm(c - vp) for c in centroids], kind="stable")
    else:
        order = np.arange(len(clusters))  # by decreasing size already
    chosen = order[:1] if choice is not ObjectChoice.all else order
    origin_C = np.vstack([ds.points[clusters[i]] for i in chosen]).mean(axis=0)
    T_C_P = _planner_frame(plane, origin_C, vp)
    subs = []
    for i in chosen:
        sub = ds.select(clusters[i])
        if normals is None:
            sub = estimate_normals(sub, vp, threads=threads).cloud
        if len(sub):
            subs.append((i, sub))
    if not subs:
        raise NoObjectError("the object clusters got no normals (every neighbourhood degenerate)")
    T_P_C = np.linalg.inv(T_C_P)
    objects, kept = [], []
    for i, sub in subs:
        kept.append(clusters[i])
        in_P = sub.transformed(T_P_C)
        objects.append(ObjectCluster(in_P, centroids[i], in_P.points.max(axis=0) - in_P.points.min(axis=0),
                                     len(clusters[i])))
    stats.update({"plane_inliers": len(best.inliers), "up_source": best.guess.value,
                  "clusters": len(clusters), "object_choice": choice.value,
                  "cluster_points": [len(c) for c in clusters]})
    return Prepared(objects, T_C_P, plane, vp, plane[:3].copy(), ds.points, normals, kept, stats)


def frame_doc(prep: Prepared) -> dict[str, Any]:
    """The frame record written beside grasps planned on a raw cloud (grasps_file.py)."""
    return {
        "grasps_in": "cloud",
        "T_cloud_planner": prep.T_C_P.tolist(),
        "plane_cloud": [float(v) for v in prep.plane_C],
        "viewpoint_cloud": [float(v) for v in prep.viewpoint_C],
        "up_cloud": [float(v) for v in prep.up_C],
        "preprocessing": prep.stats,
    }

