"""``GraspPlanner``: grasp poses for every grasp type of a gripper on a (partial) point cloud.

The algorithm is the C++ core's (thesis chapter 4): stage 1 matches surface-normal histograms
to pick gripper orientations, stage 2a cross-correlates voxel grids (FFT or the exact sparse
backend) to place them, stage 2b verifies every contact's normal, then grasps whose boxes pass
below the table are dropped, each grasp gets a force-closure test (appendix A) and the task
ranks of 4.6.6. All poses are in W (the cloud's frame), lengths in m, angles in rad.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from taskgrasp import _core
from taskgrasp.cloud import PointCloud
from taskgrasp.config import Config, Grasp as GraspSection, Task, default_config
from taskgrasp.errors import InvalidInputError, TaskgraspError, UnknownNameError
from taskgrasp.geometry import as_pose
from taskgrasp.grasp.gripper import GripperModel
from taskgrasp.grasp.hand_clearance import hand_clearance
from taskgrasp.grasp.pinch import pinch_axis, pinch_tilt
from taskgrasp.grasp.sdh_hand import open_hand
from taskgrasp.inputs import as_threads
from taskgrasp.perception import segment_table_plane, voxel_downsample

__all__ = ["Grasp", "GraspPlan", "GraspPlanner", "TASKS", "TablePlaneUsed", "hand_blocked"]

#: the tasks a plan can be ranked for (4.6.6): the names of taskgrasp.config.Task
TASKS = tuple(t.value for t in Task)


@dataclass(frozen=True)
class Grasp:
    """One grasp of one type. Poses are (4, 4) arrays in W: ``T_W_Gf`` the final grasp pose,
    ``T_W_Gp`` the pre-grasp (back along the approach by the type's approach distance).

    ``correlation`` is the stage-2a value, ``rank`` the stage-1 histogram rank of its
    orientation, ``handover_rank`` / ``secure_rank`` the 4.6.6 counts of non-overlapping /
    overlapping collision boxes with every other grasp, ``task_rank`` the one of the planned
    task (None without a task). ``force_closure`` (appendix A) is None for grasps
    beyond ``grasp.quality_limit`` that were not tested; ``epsilon`` (its units: a unit normal
    force, torques over the object's reach) is 0 out of closure and None in closure beyond the
    first ``grasp.epsilon_limit`` sets in closure. ``contacts`` / ``contact_normals`` (k, 3) are the touched object
    points and their outward normals, fingers first, then the palm contact. The open-hand test
    (grasp/hand_clearance.py; None when not run: ``grasp.hand_check`` off, another gripper):
    ``hand_dip_m`` how far the open SDH swept along the approach comes below ``grasp.hand_table_margin`` (m, 0:
    not), ``hand_points`` the model points it meets, ``hand_unknown`` the never-observed cells it
    meets (None when the plan was given no ``unknown`` space). ``closing_axis`` is the unit
    closing axis in G of a two-finger type (:func:`~taskgrasp.grasp.pinch.pinch_axis`; the SDH's
    lateral and fingertip: G's y, its two_finger: G's x), None for the other types."""

    type: str
    T_W_Gf: np.ndarray
    T_W_Gp: np.ndarray
    correlation: int
    rank: float
    handover_rank: int
    secure_rank: int
    task_rank: int | None
    force_closure: bool | None
    epsilon: float | None
    contacts: np.ndarray
    contact_normals: np.ndarray
    angles: tuple[float, float, float]
    hand_dip_m: float | None = None
    hand_points: int | None = None
    hand_unknown: int | None = None
    closing_axis: np.ndarray | None = None

    @property
    def position(self) -> np.ndarray:
        """Final grasp position in W (m)."""
        return self.T_W_Gf[:3, 3].copy()

    @property
    def approach(self) -> np.ndarray:
        """Unit approach direction in W (from the pre-grasp to the final grasp)."""
        d = self.T_W_Gf[:3, 3] - self.T_W_Gp[:3, 3]
        n = np.linalg.norm(d)
        return d / n if n > 0 else self.T_W_Gf[:3, 2].copy()

    def to_dict(self) -> dict[str, Any]:
        return {
            "type": self.type,
            "T_W_Gf": np.asarray(self.T_W_Gf).tolist(),
            "T_W_Gp": np.asarray(self.T_W_Gp).tolist(),
            "correlation": int(self.correlation),
            "rank": float(self.rank),
            "task_rank": self.task_rank,
            "handover_rank": int(self.handover_rank),
            "secure_rank": int(self.secure_rank),
            "force_closure": None if self.force_closure is None else bool(self.force_closure),
            "epsilon": None if self.epsilon is None else float(self.epsilon),
            "contacts": np.asarray(self.contacts).tolist(),
            "contact_normals": np.asarray(self.contact_normals).tolist(),
            "angles_rad": [float(a) for a in self.angles],
            "hand_dip_m": self.hand_dip_m,
            "hand_points": self.hand_points,
            "hand_unknown": self.hand_unknown,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Grasp":
        try:
            return cls(
                type=str(d["type"]),
                T_W_Gf=as_pose(d["T_W_Gf"], "T_W_Gf"),
                T_W_Gp=as_pose(d["T_W_Gp"], "T_W_Gp"),
                correlation=int(d.get("correlation", 0)),
                rank=float(d.get("rank", 0.0)),
                handover_rank=int(d.get("handover_rank", 0)),
                secure_rank=int(d.get("secure_rank", 0)),
                task_rank=None if d.get("task_rank") is None else int(d["task_rank"]),
                force_closure=None if d.get("force_closure") is None else bool(d["force_closure"]),
                epsilon=None if d.get("epsilon") is None else float(d["epsilon"]),
                contacts=np.asarray(d.get("contacts", np.zeros((0, 3))), float).reshape(-1, 3),
                contact_normals=np.asarray(d.get("contact_normals", np.zeros((0, 3))), float).reshape(-1, 3),
                angles=tuple(float(a) for a in d.get("angles_rad", (0.0, 0.0, 0.0))),  # type: ignore[arg-type]
                hand_dip_m=None if d.get("hand_dip_m") is None else float(d["hand_dip_m"]),
                hand_points=None if d.get("hand_points") is None else int(d["hand_points"]),
                hand_unknown=None if d.get("hand_unknown") is None else int(d["hand_unknown"]),
            )
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, TaskgraspError):
                raise
            raise InvalidInputError(f"grasp entry is missing or mistyped: {exc}") from exc


@dataclass(frozen=True)
class TablePlaneUsed:
    """The table plane n.p + d = 0 the planner filtered against, and where it came from
    ("segmented", "given"); None fields when there was none."""

    plane: np.ndarray | None
    source: str
    removed_points: int = 0


@dataclass(frozen=True)
class GraspPlan:
    """Result of ``GraspPlanner.plan``: grasps best first (by task rank when a task was given,
    then force closure, correlation per contact and stage-1 rank), counts per type and the
    planner's statistics."""

    grasps: list[Grasp]
    counts: dict[str, int]
    stats: dict[str, Any]
    task: str | None
    table: TablePlaneUsed

    def of_type(self, grasp_type: str) -> list[Grasp]:
        return [g for g in self.grasps if g.type == grasp_type]

    def best(self, grasp_type: str | None = None) -> Grasp | None:
        gs = self.grasps if grasp_type is None else self.of_type(grasp_type)
        return gs[0] if gs else None

    def to_dict(self) -> dict[str, Any]:
        return {
            "task": self.task,
            "grasps": [g.to_dict() for g in self.grasps],
            "counts": dict(self.counts),
            "stats": self.stats,
            "table_plane": None if self.table.plane is None else [float(v) for v in self.table.plane],
            "table_source": self.table.source,
        }

    def to_json(self, path: str | Path) -> None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(self.to_dict(), indent=1))


def _stats_dict(st: Any, types: Sequence[str]) -> dict[str, Any]:
    return {
        "orientations_searched": int(st.orientations_searched),
        "duplicate_orientations": int(st.duplicate_orientations),
        "orientations_kept": int(st.orientations_kept),
        "correlations": int(st.correlations),
        "backend": st.backend,
        "threads": int(st.threads),
        "contact_sets": int(st.contact_sets),
        "force_closure_evaluations": int(st.quality_evaluations),
        "points": int(st.points),
        "points_outside_box": int(st.points_outside_box),
        "surface_voxels": int(st.surface_voxels),
        "histogram_normals": int(st.histogram_normals),
        "grid_dims": [int(v) for v in st.grid_dims],
        "grid_min": [float(v) for v in st.grid_min],
        "fft_dims": [int(v) for v in st.fft_dims],
        "timing_s": {
            "stage1_histograms": st.histogram_s,
            "stage2a_correlation": st.correlation_s,
            "stage2b_verification": st.verification_s,
            "force_closure": st.quality_s,
            "task_ranking": st.ranking_s,
            "total": st.total_s,
        },
        "per_type": {
            t.type: {
                "orientations_kept": int(t.orientations_kept),
                "candidates": int(t.candidates),
                "rejected_missing_contact": int(t.rejected_missing_contact),
                "rejected_normals": int(t.rejected_normals),
                "rejected_table": int(t.rejected_table),
                "suppressed_neighbours": int(t.suppressed),
                "grasps": int(t.grasps),
            }
            for t in st.types
        },
        "types": list(types),
    }


def _unknown_points(unknown: Any) -> np.ndarray | None:
    """``unknown`` as an (M, 3) float array of finite W points, or None; InvalidInputError when
    it is not one (the plan's other inputs are checked before any work, and so is this)."""
    if unknown is None:
        return None
    try:
        U = np.asarray(unknown, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"unknown must be an (M, 3) array of points (W, m): {exc}") from exc
    if U.size == 0:
        return np.zeros((0, 3))
    if U.ndim != 2 or U.shape[1] != 3:
        raise InvalidInputError(f"unknown must be an (M, 3) array of points (W, m), got shape {U.shape}")
    if not np.all(np.isfinite(U)):
        raise InvalidInputError("unknown holds NaN or infinite coordinates")
    return U


def hand_blocked(g: Grasp, params: GraspSection) -> tuple[int, bool]:
    """How a grasp's open hand is in the way, as a sort key (0, False: clear or untested): the
    voxels (``grasp.voxel``, the model's resolution) that it goes below the table, then whether
    it meets more than ``grasp.hand_max_points`` model points or as many never-observed cells
    (``hand_unknown``: the thesis treats unseen space as obstacle, 2.5.1, 2.7). A finger that touches
    the table yields on its servo, so a shallower dip goes before a deeper one rather than being
    ruled out (docs/grasp.md "The open hand", "Unseen space")."""
    if g.hand_dip_m is None:
        return 0, False
    limit = params.hand_max_points
    return int(g.hand_dip_m / params.voxel), (g.hand_points or 0) > limit or (g.hand_unknown or 0) > limit


def tilted_pinch(limit_deg: float | None, plane: np.ndarray | None) -> Callable[[Grasp], bool]:
    """A sort key: whether a grasp is a pinch (its ``closing_axis`` is set: a two-finger type,
    grasp/pinch.py) whose closing axis leaves the table ``plane`` (n, d; W z when None) by more
    than ``limit_deg``; always False with ``limit_deg`` None. Why: tilted pinches slipped in
    MuJoCo more than half the time, level ones a fifth of it (docs/grasp.md "Level pinches")."""
    if limit_deg is None:
        return lambda g: False
    up = np.array([0.0, 0.0, 1.0]) if plane is None else np.asarray(plane[:3], float)
    limit = np.radians(float(limit_deg)) + 1e-9
    return lambda g: g.closing_axis is not None and pinch_tilt(g.T_W_Gf, g.closing_axis, up) > limit


#: How many robust standard deviations of the table's own points above their median height the
#: object points begin when the RANSAC band left no grasp (docs/grasp.md "The table cut"): at 4,
#: a Gaussian table leaves 3 in 100,000 of its points above the cut.
TABLE_BAND_SIGMAS = 4.0


def table_band_top(inlier_dist: np.ndarray, ransac_band: float) -> float:
    """Height (m) above the fitted table plane where the objects begin, measured on the table:
    median + TABLE_BAND_SIGMAS robust sigmas (1.4826 MAD) of the plane's inliers' signed
    distances ``inlier_dist`` (m), never above ``ransac_band`` (the RANSAC inlier distance)."""
    r = np.asarray(inlier_dist, dtype=float)
    if len(r) == 0:
        return float(ransac_band)
    med = float(np.median(r))
    sigma = 1.4826 * float(np.median(np.abs(r - med)))
    return float(min(ransac_band, med + TABLE_BAND_SIGMAS * sigma))


class GraspPlanner:
    """Plans grasps for a gripper. ``params`` is a ``grasp`` section (``taskgrasp.config.Grasp``)
    or a mapping of overrides of the ``grasp`` section of defaults.yaml (e.g.
    ``{"voxel": 0.015, "bin_deg": 15}``; nested ones such as ``search`` merge key by key)."""

    def __init__(
        self,
        gripper: GripperModel | str | None = None,
        params: GraspSection | Mapping[str, Any] | None = None,
        config: Config | None = None,
    ):
        cfg = config or default_config()
        if params is None:
            self.params = cfg.grasp
        elif isinstance(params, GraspSection):
            self.params = params
        elif isinstance(params, Mapping):
            self.params = cfg.grasp.overridden(params, "grasp")
        else:
            raise InvalidInputError("params must be a grasp section, a mapping or None")
        if gripper is None:
            gripper = self.params.gripper
        self.gripper = gripper if isinstance(gripper, GripperModel) else GripperModel.named(gripper)
        self._config = cfg
        self._core_gripper = self.gripper._core()
        self._core_gripper.validate()

    def _core_params(self, threads: int | None, cloud: PointCloud) -> Any:
        p = self.params
        cp = p.to_core(threads=self._config.threads if threads is None else as_threads(threads))
        search = _core.OrientationSearch()
        search.roll, search.pitch, search.yaw = list(p.roll), list(p.pitch), list(p.yaw)
        cp.search = search
        if p.object_box != "auto":
            cp.box_size = np.asarray(p.object_box, float)
            # box_center auto: the centre of the object points' bounds.
            center = (cloud.points.min(axis=0) + cloud.points.max(axis=0)) / 2
            cp.box_center = np.asarray(p.box_center, float) if p.box_center != "auto" else center
        return cp

    def _search(self, objects: PointCloud, used: TablePlaneUsed, names: list[str], threads: int | None):
        """The core's grasp search on ``objects`` against the table plane ``used`` (if any)."""
        cp = self._core_params(threads, objects)
        if used.plane is not None:
            cp.has_table = True
            cp.table_plane = np.asarray(used.plane, float)
            cp.table_tolerance = self.params.table_tolerance
        return _core.plan_grasps(objects._core(), self._core_gripper, names, cp)

    def _table(self, cloud: PointCloud, table: Any, band: str = "ransac",
               cut: float | None = None) -> tuple[PointCloud, TablePlaneUsed]:
        """The object points and the table plane to filter against. A segmented table's points
        are those within its RANSAC inlier band (``band`` "ransac") or, with "noise", below
        :func:`table_band_top`: the top of its measured noise band. A given table's are those
        up to ``cut`` (m) above it (default ``perception.table.distance_threshold``)."""
        if table is None or (isinstance(table, str) and table == "none"):
            return cloud, TablePlaneUsed(None, "none")
        if isinstance(table, str):
            if table != "auto":
                raise InvalidInputError(f"table must be 'auto', None, a height (m) or a plane (4,), got {table!r}")
            try:
                seg = segment_table_plane(cloud)
            except InvalidInputError:
                raise  # a bad cloud is the caller's error
            except TaskgraspError:
                return cloud, TablePlaneUsed(None, "none")  # no horizontal plane: no table
            n, d = seg.plane[:3], seg.plane[3]
            dist = cloud.points @ n + d
            thr = self._config.perception.table.distance_threshold
            below = int(np.sum(dist < -thr))
            # A table supports the objects: almost nothing lies below it. A plane that does not
            # (the top of a can in a cloud without table points) is not the table.
            off_plane = max(1, len(dist) - len(seg.inliers))
            if below > 0.02 * off_plane or len(seg.above.points) == 0:
                return cloud, TablePlaneUsed(None, "none")
            if band == "noise":
                keep = dist > table_band_top(dist[seg.inliers], thr)
                return cloud.select(keep), TablePlaneUsed(np.asarray(seg.plane, float), "segmented",
                                                          int(len(keep) - keep.sum()))
            return seg.above, TablePlaneUsed(np.asarray(seg.plane, float), "segmented",
                                             len(cloud.points) - len(seg.above.points))
        arr = np.asarray(table, dtype=float).reshape(-1)
        if arr.shape == (1,):
            plane = np.array([0.0, 0.0, 1.0, -float(arr[0])])
        elif arr.shape == (4,):
            nrm = np.linalg.norm(arr[:3])
            if not np.all(np.isfinite(arr)) or nrm < 1e-9:
                raise InvalidInputError("table plane must be four finite numbers (n_x, n_y, n_z, d), n != 0")
            plane = arr / nrm
            if plane[2] < 0:
                plane = -plane
        else:
            raise InvalidInputError(f"table must be 'auto', None, a height (m) or a plane (4,), got shape {arr.shape}")
        if not np.all(np.isfinite(plane)):
            raise InvalidInputError("table height must be finite")
        dist = cloud.points @ plane[:3] + plane[3]
        keep = dist > (self._config.perception.table.distance_threshold if cut is None else cut)
        if not np.any(keep):
            raise InvalidInputError("no point of the cloud lies above the given table")
        return cloud.select(np.flatnonzero(keep)), TablePlaneUsed(plane, "given", int(np.sum(~keep)))

    def plan(
        self,
        cloud: Any,
        types: Iterable[str] | str | None = None,
        task: str | None = "config",
        table: Any = "config",
        threads: int | None = None,
        table_cut: float | None = None,
        unknown: Any = None,
    ) -> GraspPlan:
        """Grasps on ``cloud`` (a PointCloud, Open3D cloud, or (points, normals) arrays in W,
        normals required and unit, pointing out of the objects).

        ``types``: names (or a comma-separated string) of the gripper's grasp types; default
        the ``grasp.types`` setting, or all but the gripper's ``on_request`` types. ``task``:
        "handover", "secure" or None (default ``grasp.task``). ``table``: "auto" (segment it from the cloud and drop its points),
        None, a table height (m) or a plane (n_x, n_y, n_z, d); default ``grasp.table``.
        ``table_cut`` (m, >= 0): with a given table, the height above it where the object
        points begin (default ``perception.table.distance_threshold``; a caller that measured
        the table's noise band gives its top, e.g. :func:`table_band_top`).
        ``unknown`` ((M, 3) array, W, m; optional): centres of the space around the object that
        no scan has observed (e.g. an :class:`~taskgrasp.mapping.ObjectMap`'s unknown and frontier
        cells); the open-hand test counts them as ``hand_unknown`` (docs/grasp.md "Unseen
        space"). Raises InvalidInputError for a cloud without normals, NaNs, an empty cloud, a bad
        ``unknown`` array or a bad option; UnknownNameError for an unknown grasp type or task; ResourceLimitError when
        the voxel grids would exceed ``grasp.max_memory_mib``."""
        pc = PointCloud.from_any(cloud)
        if pc.normals is None:
            raise InvalidInputError("the cloud has no normals; the grasp planner needs outward unit "
                                    "normals (estimate them with taskgrasp.perception.estimate_normals)")
        if task == "config":
            task = self.params.task_name
        if task is not None and task not in TASKS:
            raise UnknownNameError(f"unknown task '{task}' (known: {', '.join(TASKS)}, or None)")
        if isinstance(types, str):
            types = [t.strip() for t in types.split(",")]
        names = list(types) if types is not None else list(self.params.types)
        if types is not None and (not names or not all(isinstance(n, str) and n for n in names)):
            # An empty selection would plan every type: refused, not taken as "all".
            raise InvalidInputError(f"types must name at least one grasp type, none empty, got {types!r}; "
                                    "give None for every type of the gripper")
        if not names:
            names = self.gripper.default_type_names
        for n in names:
            self.gripper.type(n)  # UnknownNameError before any work
        if isinstance(table, str) and table == "config":  # an array plane must not meet ==
            table = self.params.table_height
        if table_cut is not None and not (isinstance(table_cut, (int, float)) and not isinstance(table_cut, bool)
                                          and math.isfinite(table_cut) and table_cut >= 0):
            raise InvalidInputError(f"table_cut must be a finite height >= 0 m or None, got {table_cut!r}")
        unseen = _unknown_points(unknown)
        objects, used = self._table(pc, table, cut=table_cut)
        result = self._search(objects, used, names, threads)
        if not result.grasps and used.source == "segmented":
            # Nothing found above the RANSAC band: the object may be short enough that the band
            # held most of it (a 3.4 cm tuna can kept 6 mm). Cut at the table's measured noise
            # instead. Only then: as the first cut on every object it lost 7 of 15 lifts
            # (docs/grasp.md "The table cut").
            low = self._table(pc, table, band="noise")
            if low[1].source == "segmented" and len(low[0]) > len(objects):
                objects, used = low
                result = self._search(objects, used, names, threads)

        n = len(result.grasps)
        axes = {name: pinch_axis(self.gripper.type(name)) for name in names}
        grasps = []
        for g in result.grasps:
            secure = int(g.overlaps)
            handover = 2 * (n - 1) - secure
            grasps.append(Grasp(
                type=g.type,
                T_W_Gf=np.asarray(g.T_W_Gf),
                T_W_Gp=np.asarray(g.T_W_Gp),
                correlation=int(g.correlation),
                rank=float(g.rank),
                handover_rank=handover,
                secure_rank=secure,
                task_rank=None if task is None else (handover if task == "handover" else secure),
                force_closure=bool(g.force_closure) if g.quality_evaluated else None,
                epsilon=float(g.epsilon) if g.epsilon_evaluated else None,
                contacts=np.asarray(g.contacts),
                contact_normals=np.asarray(g.contact_normals),
                angles=tuple(float(a) for a in g.angles),  # type: ignore[arg-type]
                closing_axis=axes[g.type],
            ))
        t0 = time.perf_counter()
        grasps = self._hand_checked(grasps, objects, used, unseen)
        hand_s = time.perf_counter() - t0
        # Best first: the open hand's fit (hand_blocked), level pinches before tilted ones
        # (tilted_pinch), task rank, then force closure (in
        # closure, not evaluated, not in closure), then the correlation per contact (types with
        # more contacts reach higher values), then the stage-1 rank; the sort is stable, so ties
        # keep the planner's order.
        per_contact = {n: self.gripper.type(n).contact_count for n in names}
        closure = {True: 0, None: 1, False: 2}
        tilted = tilted_pinch(self.params.level_pinch_deg, used.plane)
        grasps.sort(key=lambda g: (hand_blocked(g, self.params), tilted(g), -(g.task_rank or 0),
                                   closure[g.force_closure], -g.correlation / per_contact[g.type], -g.rank))
        counts = {name: 0 for name in names}
        for g in grasps:
            counts[g.type] += 1
        stats = _stats_dict(result.stats, names)
        stats["timing_s"]["hand_check"] = hand_s  # s, the open-hand test (Python, after the core's total)
        stats["voxel"] = self.params.voxel
        stats["bin_deg"] = self.params.bin_deg
        return GraspPlan(grasps, counts, stats, task, used)

    def _hand_checked(self, grasps: list[Grasp], objects: PointCloud, used: TablePlaneUsed,
                      unknown: np.ndarray | None = None) -> list[Grasp]:
        """``grasps`` with the open-hand test's ``hand_dip_m`` and ``hand_points`` (and ``hand_unknown``
        when ``unknown`` space is given), for the SDH (the hand whose kinematics ``physics.hand``
        gives) and ``grasp.hand_check`` on; as they are otherwise."""
        hand = self._config.physics.hand
        if not self.params.hand_check or self.gripper.name != "sdh" or not grasps:
            return grasps
        hands = {t: open_hand(hand, t) for t in {g.type for g in grasps} if t in hand.types}
        # One point a voxel of the planner's grid: the count does not depend on the sensor's density.
        cells = voxel_downsample(objects, self.params.voxel).points
        unseen = None if unknown is None else self._unseen_cells(unknown, used)
        tests = hand_clearance(grasps, cells, hands, used.plane, self.params.hand_table_margin,
                               self.params.hand_max_points, unknown=unseen)
        return [g if t is None else replace(g, hand_dip_m=t.dip_m, hand_points=t.points,
                                            hand_unknown=None if unseen is None else t.unknown)
                for g, t in zip(grasps, tests)]

    def _unseen_cells(self, unknown: np.ndarray, used: TablePlaneUsed) -> np.ndarray:
        """The unseen space the open hand is tested against: one point a planner voxel (as the
        model's points), above the table's noise band (``perception.table.distance_threshold``;
        under the top, the table test decides, and the table hides what is below it)."""
        if len(unknown) == 0:
            return unknown
        if used.plane is not None:
            n = used.plane[:3] / np.linalg.norm(used.plane[:3])
            height = unknown @ n + used.plane[3] / np.linalg.norm(used.plane[:3])
            unknown = unknown[height > self._config.perception.table.distance_threshold]
        return voxel_downsample(PointCloud(unknown), self.params.voxel).points if len(unknown) else unknown

    def with_params(self, **overrides: Any) -> "GraspPlanner":
        """This planner with some ``grasp`` parameters changed (names as in defaults.yaml, e.g.
        ``voxel=0.015, bin_deg=15``) on top of its own; the gripper is kept."""
        return GraspPlanner(self.gripper, self.params.overridden(overrides, "grasp"), self._config)
