"""The supporting plane and the objects on it (raw_cloud/__init__.py, steps 3 - 4): RANSAC
planes on a coarse copy, refitted on the fine points, and the Euclidean clusters that rest on
them. Points in the cloud's frame C, m."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskgrasp import _core
from taskgrasp.cloud import PointCloud
from taskgrasp.config import Config
from taskgrasp.errors import InvalidInputError, TaskgraspError
from taskgrasp.perception import segment_table_plane, voxel_downsample
from taskgrasp.raw_cloud.files import Source

__all__ = ["PlaneCandidate", "find_support", "refit_plane", "surface_spacing"]


@dataclass
class PlaneCandidate:
    """A plane found: (4,) with n up, its fine inliers, its object clusters (index arrays into
    the fine points), the points above its band and the up guess it was found around."""
    plane: np.ndarray          # (4,) n up
    inliers: np.ndarray        # indices into the downsampled cloud
    clusters: list[np.ndarray]  # indices of the kept object clusters
    above: int                 # points above the plane's band
    guess: Source


def _plane_axes(n: np.ndarray) -> np.ndarray:
    """(3, 2): two orthonormal axes of the plane with normal ``n`` (columns)."""
    a = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    return np.column_stack([a, np.cross(n, a)])


def _clusters_on(points: np.ndarray, plane: np.ndarray, inliers: np.ndarray, cfg: Config) -> tuple[list[np.ndarray], int]:
    """Indices of the object clusters resting on ``plane`` (rules of the module docstring), and
    how many points lie above its band."""
    rc = cfg.perception.raw_cloud
    n, d = plane[:3], plane[3]
    h = points @ n + d
    # The band the plane's own noise fills: three robust sigmas of its inliers' residuals, or
    # the table segmentation's threshold, whichever is wider (a 1 cm-noise lidar's table
    # leaves sheets of points just above a 2 cm band that would cluster into "objects").
    sigma = 1.4826 * float(np.median(np.abs(h[inliers] - np.median(h[inliers]))))
    thr = max(cfg.perception.table.distance_threshold, 3.0 * sigma)
    # Plane coordinates: two axes in the plane; the inliers' extent bounds where objects stand
    # (points beside it are not clustered at all: a whole room above a floor costs seconds).
    axes = _plane_axes(n)
    uv_in = points[inliers] @ axes
    lo, hi = np.percentile(uv_in, 1, axis=0), np.percentile(uv_in, 99, axis=0)
    band = np.flatnonzero((h > thr) & (h <= rc.max_object_height))
    uv_band = points[band] @ axes
    margin = rc.max_object_width / 2  # an object standing at the edge reaches this far beyond it
    above = band[np.all((uv_band >= lo - margin) & (uv_band <= hi + margin), axis=1)]
    if len(above) < rc.min_cluster_points:
        return [], int(len(band))
    labels = np.asarray(_core.euclidean_cluster_labels(PointCloud(points[above])._core(), rc.cluster_tolerance))
    out = []
    for lab in range(int(labels.max()) + 1 if len(labels) else 0):
        idx = above[labels == lab]
        if len(idx) < rc.min_cluster_points:
            break  # labels are by decreasing size
        if h[idx].min() > thr + rc.rest_tolerance:
            continue  # floats above the plane: not standing on it (a shelf above, a lamp)
        uv = points[idx] @ axes
        centre = uv.mean(axis=0)
        if np.any(centre < lo) or np.any(centre > hi):
            continue  # beside the plane (a wall behind the table, a chair next to it)
        extent = uv.max(axis=0) - uv.min(axis=0)
        if np.max(extent) > rc.max_object_width:
            continue  # furniture, not an object
        if 2.0 * np.max(extent) > np.max(hi - lo):
            continue  # a support is larger than what stands on it (not a strip of an object's own side)
        if surface_spacing(points[idx]) > cfg.grasp.voxel:
            continue  # sampled more sparsely than the planner's voxels: holes in its grids, not a surface
        out.append(idx)
    return out, int(len(band))


def surface_spacing(points: np.ndarray) -> float:
    """The median distance (m) from a point of ``points`` (N, 3) to its second-nearest neighbour:
    how densely the cluster samples its surface.

    A cluster is an object the planner can use when this is at most its voxel (``grasp.voxel``):
    the planner's contacts and normals come from the points in and next to a voxel, and a point
    whose second neighbour lies farther than a voxel leaves the voxels around it empty (the grids
    see holes, not a surface). Measured (docs/raw_clouds.md): depth-camera objects 3.6 mm at 1 m,
    8 mm at 2.5 m; the Velodyne fragments on the preset furniture 1.5 - 1.6 cm (rings a few cm
    apart, 1 cm between the points of a ring). inf for fewer than 3 points."""
    from scipy.spatial import cKDTree  # deferred: SciPy's import costs ~0.2 s

    X = np.asarray(points, float).reshape(-1, 3)
    if len(X) < 3:
        return float("inf")
    d, _ = cKDTree(X).query(X, k=3)
    return float(np.median(d[:, 2]))


def refit_plane(points: np.ndarray, plane: np.ndarray, thr: float) -> tuple[np.ndarray, np.ndarray]:
    """``plane`` refitted by least squares to the points within ``thr`` of it (three times: RANSAC's
    three-point fit's tilt would leave the far side of a large table outside the band), n kept
    on the same side; and those points' indices."""
    for _ in range(3):
        inl = np.flatnonzero(np.abs(points @ plane[:3] + plane[3]) <= thr)
        if len(inl) < 3:
            return plane, inl
        sel = points[inl]
        c = sel.mean(axis=0)
        # The smallest-eigenvalue direction of the 3 x 3 scatter: the SVD of the (N, 3) points
        # gives the same axis at ten times the cost.
        n = np.linalg.eigh(np.cov(sel, rowvar=False))[1][:, 0]
        n = n if n @ plane[:3] >= 0 else -n
        plane = np.append(n, -n @ c)
    return plane, np.flatnonzero(np.abs(points @ plane[:3] + plane[3]) <= thr)


def find_support(points: np.ndarray, normals: np.ndarray | None, viewpoint: np.ndarray,
                  guesses: list[tuple[np.ndarray, Source]], cfg: Config, seed: int
                  ) -> tuple[PlaneCandidate | None, list[PlaneCandidate]]:
    """The supporting plane with objects (None when none has any), and every plane found.
    RANSAC runs on a coarser copy (``plane_leaf``: a plane needs no 4 mm detail, and RANSAC's cost
    grows with the points); inliers and objects are then taken from the fine points."""
    rc = cfg.perception.raw_cloud
    thr = cfg.perception.table.distance_threshold
    coarse_cloud = voxel_downsample(PointCloud(points, normals), rc.plane_leaf)
    coarse, coarse_n = coarse_cloud.points, coarse_cloud.normals
    found: list[PlaneCandidate] = []
    rng = np.random.default_rng(seed)
    for up, source in guesses:
        remaining = np.arange(len(coarse))
        for _ in range(rc.max_planes):
            if len(remaining) < rc.min_plane_points:
                break
            try:
                # A given up is known to the table segmentation's tilt; a guessed one to the
                # wider up_tolerance (how far a camera may be pitched or rolled).
                tilt = cfg.perception.table.max_tilt if source is Source.given else rc.up_tolerance
                # RANSAC scores its hypotheses on a random subset (an unbiased estimate of each
                # plane's support; a weak plane among 30k points took 0.47 s, PCL iterating fully).
                sample = remaining if len(remaining) <= rc.ransac_points else \
                    rng.choice(remaining, rc.ransac_points, replace=False)
                seg = segment_table_plane(PointCloud(coarse[sample]), up=up, max_tilt=tilt, seed=seed)
            except InvalidInputError:
                raise
            except TaskgraspError:
                break  # no plane within the tolerance
            plane, cin = refit_plane(coarse, np.asarray(seg.plane, float), thr)
            if len(cin) < rc.min_plane_points:
                break
            # The next plane is searched among the points off this one's slab (three bands: a
            # far wall's depth noise exceeds one band and would come back as parallel slabs).
            off = np.abs(coarse[remaining] @ plane[:3] + plane[3]) > 3 * thr
            remaining = remaining[off]
            # The sensor saw the plane's top: its normals (given or towards the viewpoint) on
            # the up side. A plane seen from below is a ceiling or the wrong sign of the guess.
            facing = coarse_n[cin] @ plane[:3] if coarse_n is not None else (viewpoint - coarse[cin]) @ plane[:3]
            if len(cin) == 0 or np.mean(facing) <= 0:
                continue
            # A supporting surface is one connected piece: the band of a plane through a lid
            # or a shelf edge also cuts through the far room, in scattered bits.
            lab = np.asarray(_core.euclidean_cluster_labels(PointCloud(coarse[cin])._core(), 1.5 * rc.plane_leaf))
            piece = coarse[cin[lab == 0]]
            if len(piece) < rc.min_plane_points:
                continue
            axes = _plane_axes(plane[:3])
            lo, hi = (piece @ axes).min(axis=0) - rc.plane_leaf, (piece @ axes).max(axis=0) + rc.plane_leaf
            uv = points @ axes
            over = np.flatnonzero(np.all((uv >= lo) & (uv <= hi), axis=1))
            # On the fine points over that piece, in a band narrowing to half: voxel centroids sit
            # up to a leaf off the surface, and a table's front face and the objects' feet inside
            # the full band tilt the fit (1.5 deg, 1.7 cm, measured on a depth view of the tin can).
            plane, _ = refit_plane(points[over], plane, thr)
            plane, _ = refit_plane(points[over], plane, thr / 2)
            inl = over[np.abs(points[over] @ plane[:3] + plane[3]) <= thr]
            if len(inl) < 3:
                continue
            clusters, above = _clusters_on(points, plane, inl, cfg)
            found.append(PlaneCandidate(plane, inl, clusters, above, source))
    # Supporting surfaces share gravity: per guess, the planes parallel (within the table
    # segmentation's tilt) to its best-supported plane, the floor or the table that fills the
    # view; a tilted plane through a wall's top edge with a fragment on it is none.
    level = []
    for guess in {c.guess for c in found}:
        mine = [c for c in found if c.guess is guess]
        ref = max(mine, key=lambda c: len(c.inliers)).plane[:3]
        level += [c for c in mine if c.plane[:3] @ ref >= np.cos(cfg.perception.table.max_tilt)]
    with_objects = [c for c in level if c.clusters]
    if not with_objects:
        return None, found
    # Per guess the highest plane with objects (heights along that guess's up are comparable: a
    # table above the floor); between guesses the better supported one (more inliers).
    best_per_guess: dict[Source, PlaneCandidate] = {}
    for c in with_objects:
        cur = best_per_guess.get(c.guess)
        if cur is None or -c.plane[3] > -cur.plane[3]:
            best_per_guess[c.guess] = c
    return max(best_per_guess.values(), key=lambda c: len(c.inliers)), found


