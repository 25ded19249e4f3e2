"""What the modelling loop (:mod:`taskgrasp.modelling`) reports: a view's record, the loop's
result, the model's accuracy against the truth, a scan aligned without merging, and why a scan
was dropped. Frames: the model's (the first scan's believed W); m, s."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from taskgrasp.cloud import PointCloud
from taskgrasp.names import NameEnum
from taskgrasp.registration import RegistrationResult

__all__ = ["ScanDrop", "PoseSource", "REGISTRATIONS", "ViewRecord", "AlignedScan", "ModelAccuracy", "ModellingResult",
           "object_mesh"]

class ScanDrop(NameEnum):
    """Why a registered scan was not merged into the model and M (after its retry)."""

    too_few_points = "too_few_points"  #: too few points to register (``registration.min_points``)
    not_converged = "not_converged"    #: GICP stopped without meeting its epsilons
    low_overlap = "low_overlap"        #: too few inliers (``registration.trust.min_overlap``)
    high_rmse = "high_rmse"            #: the inliers fit badly (``registration.trust.max_rmse``)
    degenerate = "degenerate"          #: a direction of x / y / yaw is free, and ``merge_degenerate`` is off
    free_space = "free_space"          #: the registered points land in M's free space (``max_free_share``)

class PoseSource(NameEnum):
    """Which estimate of the scan's pose merged it (docs/registration.md, "The localised prior")."""

    registration = "registration"  #: the object registration's (GICP onto the model)
    localised = "localised"        #: the localised base pose, as believed: the registration was
    #: untrusted or less informed (``RegistrationQuality.sigma_m``) than the localisation


#: Registration methods of the modelling loop; "none" merges scans at their believed poses.
REGISTRATIONS = ("none", "gicp6p", "gicp3p")


@dataclass(frozen=True)
class ViewRecord:
    """One scan of the loop. ``T_W_E`` is the commanded (believed) sensor pose, ``T_W_E_true``
    where the sensor really was (None for a scan from a robot, which does not know it; the
    truth-based ``ts_cm`` and ``object_error_cm`` are None then too); ``cr``, ``occupied``,
    ``frontier`` the chosen view's rank and counts (0 for the first, unranked view);
    ``coverage`` the model's coverage after this scan (None without a simulated scene); ``ts_cm`` the transform similarity of
    the registration against the ideal (None without registration), taken at the origin of W
    as in the thesis; ``object_error_cm`` the same difference averaged over the object's true
    surface, which a rotation about a distant W origin does not inflate; ``timing_s`` the
    seconds of each step; ``free_share`` the share of the registered points that land where the
    object map M held free space (the robot's own check, :meth:`ObjectMap.free_share`), and
    ``rejected`` whether the scan was not merged into the model or M: ``dropped`` says why (a
    :class:`ScanDrop`; None when merged). ``quality`` is the report of the registration used
    (None without registration) and ``retried`` whether the first one was untrusted and GICP ran
    again from the believed pose with a wider correspondence distance (docs/registration.md).
    ``pose_source`` which estimate placed the merged (or dropped) scan (:class:`PoseSource`; the
    TS and object error are those of the pose used), ``prior_sigma_m`` the believed pose's
    1-sigma bound the caller gave (m; None: unknown). ``localisation`` the base localisation at
    this view's stop in the loop's own localisation (None otherwise): its figures and, from the
    simulation, the planar error before / after."""

    index: int
    view: int
    T_W_E: np.ndarray
    T_W_E_true: np.ndarray | None
    cr: float
    occupied: int
    frontier: int
    points: int
    coverage: float | None
    ts_cm: float | None
    object_error_cm: float | None
    registration_failed: bool
    map_counts: dict[str, int]
    timing_s: dict[str, float]
    free_share: float | None = None
    rejected: bool = False
    dropped: ScanDrop | None = None
    quality: Any = None
    retried: bool = False
    pose_source: PoseSource = PoseSource.registration
    prior_sigma_m: float | None = None
    localisation: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "index": self.index, "view": self.view, "T_W_E": self.T_W_E.tolist(),
            "T_W_E_true": None if self.T_W_E_true is None else self.T_W_E_true.tolist(),
            "cr": self.cr, "occupied": self.occupied,
            "frontier": self.frontier, "points": self.points, "coverage": self.coverage,
            "ts_cm": self.ts_cm, "object_error_cm": self.object_error_cm,
            "registration_failed": self.registration_failed,
            "free_share": self.free_share, "rejected": self.rejected,
            "dropped": None if self.dropped is None else str(self.dropped), "retried": self.retried,
            "quality": None if self.quality is None else self.quality.to_dict(),
            "pose_source": str(self.pose_source), "prior_sigma_m": self.prior_sigma_m,
            "localisation": self.localisation,
            "map_counts": self.map_counts, "timing_s": self.timing_s,
        }


@dataclass(frozen=True)
class AlignedScan:
    """A scan registered against the model without being merged (:meth:`ObjectModeller.align_scan`):
    ``result`` (T_target_source maps the scan's frame onto the model's), the scan's points used
    (``source``, scan frame) and the model's (``target``), whether the first registration was not
    usable and GICP ran again (``retried``), and ``refused``: why the result must not be used
    (a :class:`ScanDrop` by the loop's rule, None when it may)."""

    result: RegistrationResult
    source: PointCloud
    target: PointCloud
    retried: bool
    refused: ScanDrop | None


@dataclass(frozen=True)
class ModelAccuracy:
    """How far the model's object points lie from the true surface (simulation only): the
    exact point-to-mesh distance (m) of each model point inside O and more than
    ``perception.table.distance_threshold`` above the model's table plane to the nearest true
    object surface, mapped into the model's frame (:meth:`ObjectModeller.accuracy`). ``points``
    counted; ``median_m``, ``p95_m``, ``mean_m``, ``max_m`` (None without points)."""

    points: int
    median_m: float | None
    p95_m: float | None
    mean_m: float | None
    max_m: float | None

    @classmethod
    def of(cls, d: np.ndarray) -> "ModelAccuracy":
        if len(d) == 0:
            return cls(0, None, None, None, None)
        return cls(int(len(d)), float(np.median(d)), float(np.percentile(d, 95)), float(d.mean()), float(d.max()))

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclass
class ModellingResult:
    """Every view, the final coverage, whether the loop terminated (all CR zero), the views
    needed to reach 90 % / 95 % coverage (None if never) and the model's accuracy (None
    without a simulated scene)."""

    views: list[ViewRecord]
    coverage: float
    terminated: bool
    views_to_90: int | None
    views_to_95: int | None
    model: PointCloud | None = field(repr=False, default=None)
    accuracy: ModelAccuracy | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"views": [v.to_dict() for v in self.views], "coverage": self.coverage,
                "terminated": self.terminated, "views_to_90": self.views_to_90,
                "views_to_95": self.views_to_95,
                "accuracy": None if self.accuracy is None else self.accuracy.to_dict(),
                "registrations": self.registration_counts()}

    def registration_counts(self) -> dict[str, int]:
        """Registrations, those flagged failed (TS against the truth > ``registration.failure_ts``),
        those retried and the scans dropped (not merged)."""
        reg = [v for v in self.views if v.quality is not None]
        return {"registrations": len(reg), "failed": sum(v.registration_failed for v in reg),
                "retried": sum(v.retried for v in reg), "dropped": sum(v.rejected for v in reg)}


def object_mesh(scene: Any) -> tuple[np.ndarray, np.ndarray] | None:
    """(vertices (V, 3) W m, triangles (T, 3)) of the scene's objects' true meshes (None when the
    scene has no mesh access or no object)."""
    merged = getattr(getattr(scene, "core", None), "merged_mesh_W", None)
    if merged is None:
        return None
    mesh, element_of = merged()
    ids = set(int(i) for i in scene.core.object_ids())
    F = np.asarray(mesh.triangles, dtype=np.int64)
    F = F[np.isin(np.asarray(element_of), list(ids))]
    if len(F) == 0:
        return None
    return np.asarray(mesh.vertices, dtype=float), F
