"""Grasps on a raw sensor cloud: :func:`plan_cloud` prepares it (taskgrasp.raw_cloud: NaN
dropped, normals towards the viewpoint, the supporting plane, object clusters, the gravity
frame P), runs :class:`GraspPlanner` on each chosen cluster in P and returns the grasps in the
cloud's own frame C, with T_C_P beside them (docs/raw_clouds.md)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Iterable

import json

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp.cloud import PointCloud
from taskgrasp.config import Config
from taskgrasp.errors import InvalidInputError
from taskgrasp.grasp.completion import Completion, complete_by_symmetry, completed_contacts
from taskgrasp.grasp.planner import Grasp, GraspPlan, GraspPlanner, table_band_top
from taskgrasp.perception import estimate_normals
from taskgrasp.raw_cloud import Prepared, frame_doc, prepare

__all__ = ["RawPlan", "plan_cloud", "grasp_to_frame", "low_cut"]


def grasp_to_frame(g: Grasp, T_C_P: np.ndarray) -> Grasp:
    """``g`` (poses, contacts and normals in P) expressed in C by T_C_P."""
    R, t = T_C_P[:3, :3], T_C_P[:3, 3]
    contacts = np.asarray(g.contacts).reshape(-1, 3)
    normals = np.asarray(g.contact_normals).reshape(-1, 3)
    return replace(g, T_W_Gf=T_C_P @ g.T_W_Gf, T_W_Gp=T_C_P @ g.T_W_Gp, contacts=contacts @ R.T + t,
                   contact_normals=normals @ R.T)


def low_cut(prep: Prepared, k: int, config: Config, threads: int | None = None) -> tuple[PointCloud, float] | None:
    """Object ``k`` of ``prep`` cut at the table's measured noise band instead of the RANSAC band
    (docs/raw_clouds.md, pipeline step 8): the observed points over its footprint (within
    ``cluster_tolerance`` of its cluster's points, horizontally) higher than
    :func:`table_band_top` of the plane's inliers' heights, with the file's normals or normals
    estimated towards the viewpoint; in P (m), and the cut's height (m). None when the noise band
    reaches the RANSAC band (the cut would keep nothing more)."""
    from scipy.spatial import cKDTree  # deferred: SciPy's import costs ~0.2 s

    thr = config.perception.table.distance_threshold
    rc = config.perception.raw_cloud
    pts_P = prep.to_P(prep.observed_C)
    h = pts_P[:, 2]
    top = table_band_top(h[np.abs(h) <= thr], thr)
    if top >= thr:
        return None
    obj = pts_P[prep.clusters[k]]
    near, _ = cKDTree(obj[:, :2]).query(pts_P[:, :2], distance_upper_bound=rc.cluster_tolerance)
    sel = np.flatnonzero(np.isfinite(near) & (h > top) & (h <= max(obj[:, 2].max(), top)))
    if len(sel) <= len(obj):
        return None
    R = prep.T_C_P[:3, :3]
    if prep.observed_normals_C is not None:
        cloud = PointCloud(pts_P[sel], prep.observed_normals_C[sel] @ R)
    else:
        cloud = estimate_normals(PointCloud(pts_P[sel]), prep.to_P(prep.viewpoint_C[None])[0], threads=threads).cloud
    return cloud, top


@dataclass(frozen=True, eq=False)
class RawPlan:
    """Grasps planned on a raw cloud: ``grasps`` in the cloud's frame C (``T_W_Gf`` names the
    planner's key; W here is C), best first; ``objects`` the object index of each grasp (into
    ``prepared.objects``); ``plans`` the planner's result per object, in P; ``prepared`` the
    preprocessing (T_C_P, plane, stats); ``completed_contacts`` per grasp how many of its contacts
    lie on points added by completion (0 without), ``completions`` per object (None: off),
    ``table_cuts`` per object the height (m, P) above the plane where its points began (the RANSAC
    band, or the table's noise band when that left no grasp); ``physics_check`` per grasp, when a
    check ran (:func:`taskgrasp.physics.reconstruction.check_raw_plan`), whether it lifted the
    object's hull in MuJoCo (None: not checked)."""

    grasps: list[Grasp]
    objects: list[int]
    plans: list[GraspPlan]
    prepared: Prepared
    completed_contacts: list[int]
    completions: list[Completion | None]
    table_cuts: list[float]
    physics_check: list[bool | None] | None = None

    @property
    def T_C_P(self) -> np.ndarray:
        return self.prepared.T_C_P

    @property
    def counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for p in self.plans:
            for k, v in p.counts.items():
                out[k] = out.get(k, 0) + v
        return out

    def to_dict(self) -> dict[str, Any]:
        """The grasps file (grasps_file.py): the planner's keys, grasps in C, and the additive
        ``frame`` record (T_cloud_planner, plane, viewpoint, preprocessing) and ``objects``."""
        first = self.plans[0]
        grasps = []
        checks = self.physics_check or [None] * len(self.grasps)
        for g, k, c, ok in zip(self.grasps, self.objects, self.completed_contacts, checks):
            d = g.to_dict()
            d["object"] = int(k)
            d["completed_contacts"] = int(c)
            if self.physics_check is not None:
                d["physics_check"] = ok
            grasps.append(d)
        return {
            "task": first.task,
            "grasps": grasps,
            "counts": self.counts,
            "stats": [p.stats for p in self.plans],
            "table_plane": [float(v) for v in self.prepared.plane_C],
            "table_source": "raw_cloud",
            "frame": frame_doc(self.prepared),
            "objects": [{"centroid_cloud": [float(v) for v in o.centroid_C], "size": [float(v) for v in o.size],
                         "points": o.points, "table_cut_m": float(cut),
                         "completion": None if c is None else {
                             "method": "symmetry", "added_points": int(c.completed.sum()),
                             "plane_planner": [float(v) for v in c.plane], "violations": c.violations,
                             "hypotheses": c.hypotheses}}
                        for o, c, cut in zip(self.prepared.objects, self.completions, self.table_cuts)],
        }

    def to_json(self, path: str | Path) -> None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(self.to_dict(), indent=1))


def plan_cloud(cloud: Any, planner: GraspPlanner | None = None, *, viewpoint: ArrayLike | None = None,
               up: ArrayLike | None = None, T_F_C: ArrayLike | None = None, object: str = "largest",
               completion: str | None = None, types: Iterable[str] | str | None = None, task: str | None = "config",
               config: Config | None = None, seed: int = 0, threads: int | None = None) -> RawPlan:
    """Grasps on a raw cloud in its frame C (m). ``cloud``, ``viewpoint``, ``up``, ``T_F_C``,
    ``object`` as :func:`taskgrasp.raw_cloud.prepare`; ``completion`` "symmetry" or "none"
    (default ``perception.raw_cloud.completion``): each object is first completed by its
    symmetry plane (grasp/completion.py) and grasps with contacts on completed points go after
    those without; ``planner`` (default: the config's); ``types``, ``task``, ``threads`` as
    :meth:`GraspPlanner.plan`. The planner sees each chosen object cluster alone (with the
    plane z = 0 of P as its table), so a whole-room scan costs the grids of its objects, not of
    the room. Grasps are sorted by object (in the choice's order), each object's best first.
    Raises as ``prepare`` and ``GraspPlanner.plan``; InvalidInputError for another completion."""
    planner = planner or GraspPlanner(config=config)
    cfg = config or planner._config
    method = cfg.perception.raw_cloud.completion if completion is None else completion
    if method not in ("symmetry", "none"):
        raise InvalidInputError(f"completion must be 'symmetry' or 'none', got {completion!r}")
    prep = prepare(cloud, viewpoint=viewpoint, up=up, T_F_C=T_F_C, object=object, config=cfg, seed=seed,
                   threads=threads)
    observed_P = prep.to_P(prep.observed_C)
    vp_P = prep.to_P(prep.viewpoint_C[None])[0]
    grasps, objects, plans, marks, completions = [], [], [], [], []
    cuts = []
    for k, obj in enumerate(prep.objects):
        comp = complete_by_symmetry(obj.cloud, observed_P, vp_P, cfg, threads) if method == "symmetry" else None
        plan = planner.plan(obj.cloud if comp is None else comp.cloud, types=types, task=task,
                            table=tuple(prep.plane_P), threads=threads)
        cut = cfg.perception.table.distance_threshold
        low = None if plan.grasps else low_cut(prep, k, cfg, threads)
        if low is not None:
            # Nothing above the RANSAC band: the object may be short enough that the band held
            # most of it (a 3.3 cm tuna can). Cut at the table's measured noise instead, only
            # then, as GraspPlanner.plan does for table "auto" (docs/grasp.md "The table cut").
            cloud_low, cut = low
            comp = complete_by_symmetry(cloud_low, observed_P, vp_P, cfg, threads) if method == "symmetry" else None
            plan = planner.plan(cloud_low if comp is None else comp.cloud, types=types, task=task,
                                table=tuple(prep.plane_P), threads=threads, table_cut=cut)
        completions.append(comp)
        cuts.append(cut)
        plans.append(plan)
        on_completed = [0 if comp is None else completed_contacts(g.contacts, comp) for g in plan.grasps]
        # Contacts on guessed (mirrored) surface are less sure than on measured surface: such
        # grasps go after the others, the planner's order kept within each group (stable sort).
        order = sorted(range(len(plan.grasps)), key=lambda i: on_completed[i])
        grasps += [grasp_to_frame(plan.grasps[i], prep.T_C_P) for i in order]
        marks += [on_completed[i] for i in order]
        objects += [k] * len(plan.grasps)
    return RawPlan(grasps, objects, plans, prep, marks, completions, cuts)
