"""Base localisation against the room map W (issue 19; docs/localisation.md), through the C++
core (``registration/scan_to_map``): at a stop, the lidar returns the robot took from its
believed base pose are matched against W's occupied leaves on fixed structure (walls, table,
obstacles; the object being modelled is excluded), by a correlative x / y / yaw search and a
planar point-to-plane ICP; the result says whether it can be trusted. Frames: W; poses (4, 4)
T_W_B; m, rad."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.config import Config, Localisation as LocalisationSection, default_config
from taskgrasp.errors import InvalidInputError
from taskgrasp.geometry import as_pose

__all__ = ["LocalisationStatus", "Localisation", "BaseLocaliser", "LeafCentroids", "map_points", "planar_error",
           "error_record", "object_prior_sigma", "region_box"]


#: Whether a localisation can be trusted, and why not (the C++ enum): trusted, too_few_points
#: (too few scan or map points to match), poor_fit (too few scan points lie on the map),
#: degenerate (x, y or yaw barely constrained: one wall, a corridor), outside_window (the
#: correction left the search window).
LocalisationStatus = _core.LocalisationStatus


@dataclass(frozen=True)
class Localisation:
    """One localisation. ``T_W_B_believed`` the pose the scan was expressed from; ``T_W_B`` the
    estimate when trusted, else the believed pose; ``delta`` (dx, dy m, dyaw rad) the estimated
    correction of the base (reported whatever the status); ``coarse`` the same after the
    correlative search, ``coarse_score`` its mean likelihood in [0, 1]; ``rmse`` point-to-plane
    RMS of the inliers (m); ``inlier_fraction``; ``information`` the ascending eigenvalues of the
    per-inlier information in (x, y, yaw * 1 m), ``weakest`` the smallest one's direction;
    point counts, ICP ``iterations``, the ``lidars`` matched."""

    status: LocalisationStatus
    T_W_B_believed: np.ndarray
    T_W_B: np.ndarray
    delta: np.ndarray
    coarse: np.ndarray
    coarse_score: float
    rmse: float
    inlier_fraction: float
    information: np.ndarray
    weakest: np.ndarray
    source_points: int
    target_points: int
    inliers: int
    iterations: int
    lidars: tuple[str, ...] = ()

    @property
    def trusted(self) -> bool:
        return self.status is LocalisationStatus.trusted

    def sigma_at(self, distance_m: float) -> float:
        """A 1-sigma bound (m) of the planar error this localisation leaves at a point
        ``distance_m`` (m, >= 0) from the base origin: the inliers' point-to-plane RMS over the
        root of the information in the least pinned direction of (x, y, yaw x 1 m) (``inliers`` x
        the smallest ``information``), taken for the offset and, scaled by the distance, for the
        yaw. Infinite when not trusted or without information. Raises InvalidInputError for a
        negative or non-finite distance."""
        if not (math.isfinite(distance_m) and distance_m >= 0.0):
            raise InvalidInputError(f"sigma_at: distance must be finite and >= 0 m, got {distance_m!r}")
        total = self.inliers * float(self.information[0]) if len(self.information) else 0.0
        if not self.trusted or not total > 0.0:
            return math.inf
        return self.rmse / math.sqrt(total) * (1.0 + distance_m)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the status, the correction (m, deg), the trust figures."""
        return {"status": self.status.name, "lidars": list(self.lidars),
                "dx_m": round(float(self.delta[0]), 4), "dy_m": round(float(self.delta[1]), 4),
                "dyaw_deg": round(math.degrees(float(self.delta[2])), 3),
                "coarse_score": round(self.coarse_score, 3), "rmse_m": round(self.rmse, 4),
                "inlier_fraction": round(self.inlier_fraction, 3),
                "information": [round(float(v), 4) for v in self.information],
                "source_points": self.source_points, "target_points": self.target_points,
                "inliers": self.inliers, "iterations": self.iterations}


def planar_error(T_true: ArrayLike, T_est: ArrayLike) -> tuple[float, float]:
    """(m, rad) the distance between the two base origins in the floor plane and the absolute
    yaw difference of two (4, 4) T_W_B."""
    A, B = as_pose(T_true, "T_true"), as_pose(T_est, "T_est")
    d = float(np.hypot(*(A[:2, 3] - B[:2, 3])))
    ya, yb = math.atan2(A[1, 0], A[0, 0]), math.atan2(B[1, 0], B[0, 0])
    return d, abs(math.atan2(math.sin(ya - yb), math.cos(ya - yb)))


def error_record(T_true: ArrayLike, T_before: ArrayLike, T_after: ArrayLike) -> dict[str, float]:
    """The planar error (simulation: against the true base T_true) of the believed base before
    and after a localisation, JSON-ready: ``error_before_m`` / ``_deg``, ``error_after_m`` / ``_deg``."""
    d0, a0 = planar_error(T_true, T_before)
    d1, a1 = planar_error(T_true, T_after)
    return {"error_before_m": round(d0, 4), "error_before_deg": round(math.degrees(a0), 3),
            "error_after_m": round(d1, 4), "error_after_deg": round(math.degrees(a1), 3)}


def object_prior_sigma(loc: Localisation | None, T_W_O: ArrayLike, config: Config) -> float | None:
    """The localised prior for the modelling loop (``ObjectModeller.integrate_scan``'s
    ``prior_sigma``, m): :meth:`Localisation.sigma_at` at the object region's centre (T_W_O, W)
    seen from the localised base, or None when there is no trusted localisation, its bound is
    infinite or ``localisation.object_prior`` is off."""
    if loc is None or not loc.trusted or not config.localisation.object_prior:
        return None
    T = as_pose(T_W_O, "T_W_O")
    sigma = loc.sigma_at(float(np.hypot(*(T[:2, 3] - loc.T_W_B[:2, 3]))))
    return sigma if math.isfinite(sigma) else None


def map_points(world: Any, min_probability: float) -> np.ndarray:
    """(M, 3) centres (W, m) of the leaves of the world octree ``world``
    (:class:`taskgrasp.mapping.WorldOctree`) whose occupancy is at least ``min_probability``:
    with a threshold above W's initial occupancy, the leaves a return has hit (structure), not
    the ones merely unseen."""
    centres = world.occupied_centers()
    if len(centres) == 0:
        return np.zeros((0, 3))
    prob = np.fromiter((world.probability_at(c) for c in centres), float, len(centres))
    return centres[prob >= float(min_probability)]


def region_box(T_W_O: ArrayLike, size: ArrayLike, pad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The axis-aligned box (min, max; W, m) around the oriented box of pose T_W_O (4, 4) and
    edge lengths ``size`` (3,) m, grown by ``pad`` m on every side."""
    T = as_pose(T_W_O, "T_W_O")
    half = 0.5 * np.asarray(size, float).reshape(3)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    pts = corners @ T[:3, :3].T + T[:3, 3]
    return pts.min(axis=0) - pad, pts.max(axis=0) + pad


class LeafCentroids:
    """The centroid of the returns that fell in each leaf of W (leaf edge ``resolution`` m, W's
    grid: leaf index floor(p / resolution)). W keeps only a leaf's occupancy, and a leaf centre
    is up to half a leaf (5 cm) off the surface it holds: a wall on a leaf boundary is two
    layers of centres 10 cm apart, and matching against them biases the pose by half a leaf.
    The returns' centroid in each leaf (as NDT keeps a cell's mean) lies on the surface."""

    _BITS = 21  # per axis: +-2^20 leaves (+-105 km at 10 cm)

    def __init__(self, resolution: float) -> None:
        if not (math.isfinite(resolution) and resolution > 0):
            raise InvalidInputError(f"resolution must be finite and > 0 m, got {resolution!r}")
        self.resolution = float(resolution)
        self._keys = np.zeros(0, np.int64)
        self._sums = np.zeros((0, 3))
        self._counts = np.zeros(0, np.int64)

    def __len__(self) -> int:
        return int(len(self._keys))

    def _key(self, P: np.ndarray) -> np.ndarray:
        off = 1 << (self._BITS - 1)
        k = np.floor(P / self.resolution).astype(np.int64) + off
        if len(k) and (k.min() < 0 or k.max() >= (1 << self._BITS)):
            raise InvalidInputError("a return lies beyond +-2^20 leaves of W's origin")
        return (k[:, 0] << (2 * self._BITS)) | (k[:, 1] << self._BITS) | k[:, 2]

    def add(self, points_W: ArrayLike) -> None:
        """Adds returns (N, 3) (W, m; finite)."""
        P = _points(points_W, "points_W")
        if not np.isfinite(P).all():
            raise InvalidInputError("points_W must be finite")
        if len(P) == 0:
            return
        keys = np.concatenate([self._keys, self._key(P)])
        uniq, inv = np.unique(keys, return_inverse=True)
        sums = np.zeros((len(uniq), 3))
        counts = np.zeros(len(uniq), np.int64)
        np.add.at(sums, inv, np.concatenate([self._sums, P]))
        np.add.at(counts, inv, np.concatenate([self._counts, np.ones(len(P), np.int64)]))
        self._keys, self._sums, self._counts = uniq, sums, counts

    def centroids(self) -> np.ndarray:
        """(K, 3) the centroid (W, m) of every leaf that has returns."""
        return self._sums / np.maximum(self._counts, 1)[:, None]

    def points(self, world: Any, min_probability: float) -> np.ndarray:
        """(M, 3) the centroids of the leaves the world octree ``world`` now holds occupied at
        ``min_probability`` or more (a leaf freed since its returns came, e.g. by an object that
        moved, drops out)."""
        C = self.centroids()
        if len(C) == 0:
            return C
        prob = np.fromiter((world.probability_at(c) for c in C), float, len(C))
        return C[prob >= float(min_probability)]


def _points(a: ArrayLike, what: str) -> np.ndarray:
    P = np.asarray(a, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 3:
        raise InvalidInputError(f"{what} must be (N, 3) points in W (m), got shape {P.shape}")
    return np.ascontiguousarray(P)


def _boxes(exclude: Sequence[tuple[ArrayLike, ArrayLike]]) -> np.ndarray:
    rows = []
    for lo, hi in exclude:
        lo, hi = np.asarray(lo, float).ravel(), np.asarray(hi, float).ravel()
        if lo.shape != (3,) or hi.shape != (3,):
            raise InvalidInputError("an exclusion box is (min xyz, max xyz) in W (m)")
        rows.append(np.concatenate([lo, hi]))
    return np.asarray(rows, float).reshape(-1, 6)


class BaseLocaliser:
    """Scan-to-map localisation of the base with the ``localisation`` section of ``config``
    (defaults.yaml when None)."""

    def __init__(self, config: Config | None = None, section: LocalisationSection | None = None) -> None:
        self.config = config or default_config()
        self.section = section or self.config.localisation
        self._params = self.section.to_core(threads=self.config.threads)

    def map_points(self, world: Any, centroids: LeafCentroids | None = None) -> np.ndarray:
        """W's structure (leaves at ``localisation.map_min_probability`` or more): the returns'
        centroid in each (``centroids``, see :class:`LeafCentroids`), or the leaf centres when None."""
        if centroids is not None:
            return centroids.points(world, self.section.map_min_probability)
        return map_points(world, self.section.map_min_probability)

    def localise(self, scan_W: ArrayLike, map_W: ArrayLike, T_W_B: ArrayLike,
                 exclude: Sequence[tuple[ArrayLike, ArrayLike]] = (), lidars: tuple[str, ...] = ()) -> Localisation:
        """Localises the base: ``scan_W`` (N, 3) the returns (W, m) as expressed from the believed
        ``T_W_B`` (4, 4), ``map_W`` (M, 3) the map's structure points (W, m; e.g.
        :meth:`map_points`), ``exclude`` (min, max) axis-aligned boxes in W whose points are left
        out (the object region). Raises InvalidInputError for an empty scan or map, non-finite
        points, a non-rigid or non-finite pose or a bad box."""
        scan, world = _points(scan_W, "scan_W"), _points(map_W, "map_W")
        T = as_pose(T_W_B, "T_W_B")
        r = _core.localise_scan(scan, world, T, _boxes(exclude), self._params)
        return Localisation(
            status=r.status, T_W_B_believed=T.copy(), T_W_B=np.asarray(r.T_W_B),
            delta=np.asarray(r.delta, float), coarse=np.asarray(r.coarse, float), coarse_score=float(r.coarse_score),
            rmse=float(r.rmse), inlier_fraction=float(r.inlier_fraction), information=np.asarray(r.information, float),
            weakest=np.asarray(r.weakest, float), source_points=int(r.source_points),
            target_points=int(r.target_points), inliers=int(r.inliers), iterations=int(r.iterations),
            lidars=tuple(lidars))
