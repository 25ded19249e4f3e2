"""Scan registration (thesis 3.5, 3.7.2, appendix B) through the C++ core: the appendix-B scan
pipeline (``prepare_scan``: voxel filter, statistical outlier removal, normals facing the
sensor), GICP_3P / GICP_6P (``register_scans``), ``merge_into_model`` and the transform
similarity TS. Lengths in m (TS is in m here; the thesis and the experiment JSON report cm)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.cloud import PointCloud
from taskgrasp.config import Config, Registration, default_config
from taskgrasp.geometry import as_pose

__all__ = [
    "GicpTarget",
    "Trust",
    "TrustReason",
    "RegistrationQuality",
    "RegistrationResult",
    "PlanarSearchResult",
    "planar_search",
    "PreparedScan",
    "register_scans",
    "prepare_scan",
    "merge_into_model",
    "transform_similarity",
    "registration_failed",
    "METHODS",
]

METHODS = ("gicp6p", "gicp3p")


#: Whether a registration can be used without ground truth: trusted, untrusted (C++ ``Trust``).
Trust = _core.RegistrationTrust
#: The first trust check that failed, in this order (C++ ``TrustReason``): ok (trusted),
#: too_few_points (not attempted), not_converged, low_overlap (fewer than
#: ``trust.min_overlap`` of the source points are inliers), high_rmse (the inliers' RMS distance
#: exceeds ``trust.max_rmse``), degenerate (a direction of x / y / yaw is not pinned).
TrustReason = _core.RegistrationTrustReason


@dataclass(frozen=True)
class RegistrationQuality:
    """The quality report computed in C++ at the end of every registration, at its result.

    ``inlier_rmse`` (m) and ``overlap`` (share of source points, [0, 1]) over the ``inliers``:
    source points whose nearest target point is within ``registration.trust.inlier_distance``.
    ``information`` (3,): ascending eigenvalues of GICP's information about a motion
    (x, y, yaw x ``radius``) of the source, yaw about the target frame's vertical through the
    inliers' centroid, per inlier and relative to one pair whose normals agree (1: pinned as by
    a face square to the motion, ~0: free); ``weak_direction`` (3,) the unit eigenvector of the
    smallest, ``condition`` largest / smallest. ``trust`` and its ``reason``: see
    docs/registration.md, "Trust"."""

    inlier_rmse: float
    overlap: float
    inliers: int
    information: np.ndarray
    weak_direction: np.ndarray
    condition: float
    radius: float
    trust: Trust
    reason: TrustReason

    @property
    def trusted(self) -> bool:
        return self.trust is Trust.trusted

    @property
    def sigma_m(self) -> float:
        """A 1-sigma bound (m, at the inliers' scale) of the registration's planar error in its
        least pinned direction of (x, y, yaw x ``radius``): the inliers' RMS residual over the
        root of the information the inliers give that direction (``inliers`` x the smallest
        ``information``, in pairs whose normals agree along it). Infinite without inliers or
        information. A few dozen points on a small sphere: centimetres; a box's face: below a
        millimetre (docs/registration.md, "The localised prior")."""
        total = self.inliers * float(self.information[0]) if len(self.information) else 0.0
        if self.inliers == 0 or not total > 0.0:
            return math.inf
        return self.inlier_rmse / math.sqrt(total)

    def to_dict(self) -> dict[str, Any]:
        return {"inlier_rmse": self.inlier_rmse, "overlap": self.overlap, "inliers": self.inliers,
                "information": self.information.tolist(), "weak_direction": self.weak_direction.tolist(),
                "condition": self.condition, "radius": self.radius, "trust": self.trust.name,
                "reason": self.reason.name}

    @classmethod
    def _from_core(cls, q: Any) -> "RegistrationQuality":
        return cls(float(q.inlier_rmse), float(q.overlap), int(q.inliers), np.asarray(q.information),
                   np.asarray(q.weak_direction), float(q.condition), float(q.radius), q.trust, q.reason)


@dataclass(frozen=True)
class RegistrationResult:
    """Outcome of one registration; a registration that did not converge is a result too.

    ``T_target_source`` (4, 4) maps source coordinates into the target's frame; ``fitness`` is
    the mean squared xyz distance (m^2) of the ``correspondences`` at that pose; ``reason``
    names the criterion that stopped the iteration, or why it failed; ``quality`` the report
    at that pose (fit, overlap, conditioning, trust)."""

    T_target_source: np.ndarray
    converged: bool
    iterations: int
    fitness: float
    correspondences: int
    reason: str
    quality: RegistrationQuality


def _params(method: str, params: Registration | Mapping[str, Any] | None,
            threads: int | None) -> Any:
    cfg = default_config()
    reg = cfg.registration
    if isinstance(params, Registration):
        reg = params
    elif isinstance(params, Mapping):
        reg = reg.overridden(params, "registration")
    elif params is not None:
        raise _core.InvalidInputError("params must be a Registration section, a mapping or None")
    if method not in METHODS:
        raise _core.UnknownNameError(f"unknown registration method {method!r}; known: {', '.join(METHODS)}")
    return reg.to_core(method=method, threads=cfg.threads if threads is None else int(threads))


class GicpTarget:
    """A registration target prepared once: its xyz k-d tree, its 6D (x, y, z, s n) k-d tree
    when it has normals, and its plane covariances (C++ ``GicpTarget``). Pass it as the
    ``target`` of :func:`register_scans` to register many scans onto the same model without
    rebuilding them. ``cloud`` is in the target's own frame (m); ``params`` as in
    :func:`register_scans` (covariance_k, covariance_epsilon and normal_scale are fixed by the
    build: registering with other values raises InvalidInputError). Raises InvalidInputError
    for an empty or non-finite cloud or non-unit normals."""

    def __init__(self, cloud: Any, params: Registration | Mapping[str, Any] | None = None,
                 threads: int | None = None):
        self.cloud = PointCloud.from_any(cloud)
        self._target = _core.GicpTarget(self.cloud._core(), _params("gicp6p", params, threads))

    def __len__(self) -> int:
        return len(self._target)

    @property
    def has_normals(self) -> bool:
        """Whether the 6D index (GICP_6P) was built: the cloud has normals."""
        return bool(self._target.has_normals)


def register_scans(
    source: Any,
    target: Any,
    method: str = "gicp6p",
    initial: ArrayLike | None = None,
    params: Registration | Mapping[str, Any] | None = None,
    threads: int | None = None,
) -> RegistrationResult:
    """Register ``source`` onto ``target`` with GICP_6P (default) or GICP_3P.

    ``target`` is a cloud or a prepared :class:`GicpTarget` (its k-d trees and covariances are
    reused). ``initial`` is the starting T_target_source (4, 4; identity when None). ``params``
    is a Registration section or a mapping overriding keys of the ``registration`` config
    section. GICP_6P needs normals on both clouds (see ``prepare_scan``). Raises
    InvalidInputError for empty or non-finite clouds, missing normals, a non-rigid
    ``initial``, bad parameters, or parameters a GicpTarget was not built with."""
    p = _params(method, params, threads)
    T0 = np.eye(4) if initial is None else as_pose(initial, "initial")
    src = PointCloud.from_any(source)._core()
    if isinstance(target, GicpTarget):
        r = _core.register_scans_to(src, target._target, p, T0)
    else:
        r = _core.register_scans(src, PointCloud.from_any(target)._core(), p, T0)
    return RegistrationResult(
        np.asarray(r.T_target_source), bool(r.converged), int(r.iterations), float(r.fitness),
        int(r.correspondences), str(r.reason), RegistrationQuality._from_core(r.quality)
    )


@dataclass(frozen=True)
class PlanarSearchResult:
    """Best hypothesis of ``planar_search``: ``T_target_source`` (4, 4) is a yaw (rad) about
    the vertical through the source centroid followed by the horizontal ``offset`` (m);
    ``score`` of ``points`` source points matched there, out of ``hypotheses`` tried."""

    T_target_source: np.ndarray
    yaw: float
    offset: np.ndarray
    score: int
    points: int
    hypotheses: int


def planar_search(source: Any, target: Any, config: Config | None = None,
                  threads: int | None = None, **overrides: float) -> PlanarSearchResult:
    """Correlative search over x, y (m) and yaw (rad) about the vertical, z up in the clouds'
    frame, for the T_target_source that puts the most source points within
    ``registration.coarse.radius`` of a target point with a similar normal (same or
    neighbouring of 8 horizontal 45 deg sectors, up, down). GICP refines the result: a base
    that misses its goal by 15 cm / 5 deg moves the object further between two scans than
    GICP's correspondence distance. Both clouds need unit normals. ``overrides``: max_offset,
    offset_step, radius (m), max_yaw, yaw_step (rad). Raises InvalidInputError on bad input."""
    cfg = config or default_config()
    known = ("max_offset", "offset_step", "max_yaw", "yaw_step", "radius")
    for key in overrides:
        if key not in known:
            raise _core.InvalidInputError(f"unknown planar_search parameter '{key}'; known: {sorted(known)}")
    p = cfg.registration.coarse.to_core(threads=cfg.threads if threads is None else int(threads),
                                        **{k: float(v) for k, v in overrides.items()})
    r = _core.planar_search(PointCloud.from_any(source)._core(), PointCloud.from_any(target)._core(), p)
    return PlanarSearchResult(np.asarray(r.T_target_source), float(r.yaw), np.asarray(r.offset),
                              int(r.score), int(r.points), int(r.hypotheses))


@dataclass(frozen=True)
class PreparedScan:
    cloud: PointCloud       #: points with unit normals facing the sensor
    input: int              #: points in
    after_voxel: int        #: after the voxel filter
    outliers_removed: int   #: removed by statistical outlier removal
    normals_dropped: int    #: without a usable normal neighbourhood


def prepare_scan(
    scan: Any,
    viewpoints: ArrayLike,
    voxel_leaf: float | None = None,
    outlier_k: int | None = None,
    outlier_std: float | None = None,
    normals_k: int | None = None,
    threads: int | None = None,
    config: Config | None = None,
) -> PreparedScan:
    """Appendix-B pipeline: voxel filter (``perception.voxel_leaf``, 4 mm), statistical outlier
    removal (k 12, 2.0 std), normals (``perception.normals_k``) flipped towards the sensor.

    ``viewpoints``: one sensor origin (3,) or one per point (N, 3), in the scan's frame (m).
    Parameters not given come from ``config`` (default: the defaults)."""
    cfg = config or default_config()
    p = cfg.perception.to_core(voxel_leaf=voxel_leaf, outlier_k=outlier_k, outlier_std=outlier_std,
                               normals_k=normals_k, threads=cfg.threads if threads is None else int(threads))
    vp = np.atleast_2d(np.asarray(viewpoints, dtype=np.float64))
    if vp.ndim != 2 or vp.shape[1] != 3:
        raise _core.InvalidInputError(f"viewpoints: expected (3,) or (N, 3), got shape {np.shape(viewpoints)}")
    r = _core.prepare_scan(PointCloud.from_any(scan)._core(), vp, p)
    return PreparedScan(PointCloud._from_core(r.cloud), int(r.input), int(r.after_voxel),
                        int(r.outliers_removed), int(r.normals_dropped))


def merge_into_model(model: Any | None, registered_scan: Any, leaf_m: float | None = None,
                     config: Config | None = None) -> PointCloud:
    """The model plus ``registered_scan`` (already in the model's frame), downsampled with
    voxels of ``leaf_m`` (default ``registration.merge_leaf`` of ``config``, 6.5 mm). ``model``
    may be None or empty for the first scan."""
    leaf = (config or default_config()).registration.merge_leaf if leaf_m is None else float(leaf_m)
    core_model = _core.PointCloud(np.zeros((0, 3))) if model is None else PointCloud.from_any(model)._core()
    return PointCloud._from_core(
        _core.merge_into_model(core_model, PointCloud.from_any(registered_scan)._core(), leaf))


def transform_similarity(T_estimate: ArrayLike, T_ideal: ArrayLike, points: ArrayLike | None = None) -> float:
    """TS of thesis 3.7.2 in m: || T_estimate P_org - T_ideal P_org || with P_org the origin of
    W (the difference of the two translations). With ``points`` (N, 3), the mean of that
    distance over the points instead. The thesis averages TS over the scans of a run (the
    caller's sum) and reports it in cm."""
    pts = np.zeros((1, 3)) if points is None else np.atleast_2d(np.asarray(points, dtype=np.float64))
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise _core.InvalidInputError(f"points: expected (N, 3), got shape {np.shape(points)}")
    return float(_core.transform_similarity(as_pose(T_estimate, "T_estimate"), as_pose(T_ideal, "T_ideal"), pts))


def registration_failed(ts_m: float, threshold_m: float | None = None) -> bool:
    """TS > ``threshold_m`` (default ``registration.failure_ts``, 5 cm; thesis 3.7.2)."""
    thr = default_config().registration.failure_ts if threshold_m is None else float(threshold_m)
    return bool(_core.registration_failed(float(ts_m), thr))
