"""Clouds as sensors write them, made ready for the grasp planner (docs/raw_clouds.md).

A raw cloud is in the frame C of its file (a camera's: z forward, y down; a lidar's; a map's),
organised or not, may hold NaN (no return), may lack normals. :func:`prepare` turns it into
what the planner expects: object clusters with outward normals in a planner frame P whose z is
up (the supporting plane's normal) and whose origin lies on that plane (table at z = 0), and
``T_C_P``, which maps P back into C (grasps are returned in C).

The steps, each a rule for an unknown sensor and scene:
1. drop the non-finite points (counted);
2. the viewpoint (the sensor origin, C): given, the PCD ``VIEWPOINT``, else C's origin;
3. downsample (``perception.raw_cloud.leaf``);
4. the supporting plane: RANSAC planes (``segment_table_plane``) within ``up_tolerance`` of an up
   direction: given (``up``, or the z of a ``T_F_C`` frame), else guessed from the viewpoint's
   orientation: -y (the camera convention) and +z (a lidar's, a z-up map's). A plane counts
   only when its visible side faces up (the sensor saw its top: normals, or the viewpoint, on
   the up side); of the planes with objects on it the highest (a table above the floor), and
   between guesses the one with more inliers;
5. objects: Euclidean clusters (PCL) of the points above the plane, kept when they rest on it
   (lowest point within ``rest_tolerance``), lie over it and fit an object's size;
6. normals of the chosen clusters, estimated (k neighbours) towards the viewpoint unless the
   file gave finite ones.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.cloud import PointCloud
from taskgrasp.config import Config, default_config
from taskgrasp.errors import InvalidInputError, MalformedFileError, NoObjectError, NoPlaneError, TaskgraspError
from taskgrasp.files import load_json, read_text
from taskgrasp.geometry import as_pose
from taskgrasp.names import NameEnum
from taskgrasp.perception import estimate_normals, segment_table_plane, voxel_downsample

__all__ = ["RawCloud", "Prepared", "ObjectCluster", "ObjectChoice", "Source", "prepare", "parse_vector",
           "load_frame", "frame_doc"]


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
            return cls(cloud.points, cloud.normals, len(cloud), 1, _vector(viewpoint, "viewpoint"))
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
        return cls(np.asarray(pts, dtype=np.float64), nrm, width, height, _vector(viewpoint, "viewpoint"),
                   None, str(arr.dtype))

    def __len__(self) -> int:
        return int(self.points.shape[0])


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
    sensor saw: free space for completion) and ``stats`` (counts and sources, JSON-ready)."""

    objects: list[ObjectCluster]
    T_C_P: np.ndarray
    plane_C: np.ndarray
    viewpoint_C: np.ndarray
    up_C: np.ndarray
    observed_C: np.ndarray
    stats: dict[str, Any] = field(default_factory=dict)

    def to_P(self, points_C: np.ndarray) -> np.ndarray:
        """Points (N, 3) of C in P."""
        R, t = self.T_C_P[:3, :3], self.T_C_P[:3, 3]
        return (np.asarray(points_C, float) - t) @ R

    @property
    def plane_P(self) -> np.ndarray:
        """The supporting plane in P: z = 0."""
        return np.array([0.0, 0.0, 1.0, 0.0])


def _vector(value: ArrayLike | None, what: str) -> np.ndarray | None:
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


def _rotation_wxyz(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@dataclass
class _PlaneCandidate:
    plane: np.ndarray          # (4,) n up
    inliers: np.ndarray        # indices into the downsampled cloud
    clusters: list[np.ndarray]  # indices of the kept object clusters
    above: int                 # points above the plane's band
    guess: Source


def _up_guesses(raw: RawCloud, up: np.ndarray | None, T_F_C: np.ndarray | None) -> list[tuple[np.ndarray, Source]]:
    if T_F_C is not None:
        return [(T_F_C[:3, :3].T @ np.array([0.0, 0.0, 1.0]), Source.given)]
    if up is not None:
        return [(up, Source.given)]
    R = _rotation_wxyz(raw.orientation) if raw.orientation is not None else np.eye(3)
    return [(-R[:, 1], Source.camera), (R[:, 2], Source.z_up)]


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
        out.append(idx)
    return out, int(len(band))


def _refit(points: np.ndarray, plane: np.ndarray, thr: float) -> tuple[np.ndarray, np.ndarray]:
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


def _find_support(points: np.ndarray, normals: np.ndarray | None, viewpoint: np.ndarray,
                  guesses: list[tuple[np.ndarray, Source]], cfg: Config, seed: int
                  ) -> tuple[_PlaneCandidate | None, list[_PlaneCandidate]]:
    """The supporting plane with objects (None when none has any), and every plane found.
    RANSAC runs on a coarser copy (``plane_leaf``: a plane needs no 4 mm detail, and RANSAC's cost
    grows with the points); inliers and objects are then taken from the fine points."""
    rc = cfg.perception.raw_cloud
    thr = cfg.perception.table.distance_threshold
    coarse_cloud = voxel_downsample(PointCloud(points, normals), rc.plane_leaf)
    coarse, coarse_n = coarse_cloud.points, coarse_cloud.normals
    found: list[_PlaneCandidate] = []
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
            plane, cin = _refit(coarse, np.asarray(seg.plane, float), thr)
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
            plane, _ = _refit(points[over], plane, thr)
            plane, _ = _refit(points[over], plane, thr / 2)
            inl = over[np.abs(points[over] @ plane[:3] + plane[3]) <= thr]
            if len(inl) < 3:
                continue
            clusters, above = _clusters_on(points, plane, inl, cfg)
            found.append(_PlaneCandidate(plane, inl, clusters, above, source))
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
    best_per_guess: dict[Source, _PlaneCandidate] = {}
    for c in with_objects:
        cur = best_per_guess.get(c.guess)
        if cur is None or -c.plane[3] > -cur.plane[3]:
            best_per_guess[c.guess] = c
    return max(best_per_guess.values(), key=lambda c: len(c.inliers)), found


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
    vp_given = _vector(viewpoint, "viewpoint")
    raw = RawCloud.from_any(cloud, vp_given)
    up_v = _vector(up, "up")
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
    best, found = _find_support(ds.points, normals, vp, guesses, cfg, seed)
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
            f">= {rc.min_cluster_points} points that rests on it, stands within it, is at most half its size and "
            f"fits {rc.max_object_width:g} x {rc.max_object_width:g} x {rc.max_object_height:g} m"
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
    T_P_C = np.linalg.inv(T_C_P)
    objects = []
    for i in chosen:
        sub = ds.select(clusters[i])
        if normals is None:
            est = estimate_normals(sub, vp, threads=threads)
            sub = est.cloud
        if len(sub) == 0:
            continue
        in_P = sub.transformed(T_P_C)
        objects.append(ObjectCluster(in_P, centroids[i], in_P.points.max(axis=0) - in_P.points.min(axis=0),
                                     len(clusters[i])))
    if not objects:
        raise NoObjectError("the object clusters got no normals (every neighbourhood degenerate)")
    stats.update({"plane_inliers": len(best.inliers), "up_source": best.guess.value,
                  "clusters": len(clusters), "object_choice": choice.value,
                  "cluster_points": [len(c) for c in clusters]})
    return Prepared(objects, T_C_P, plane, vp, plane[:3].copy(), ds.points, stats)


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

