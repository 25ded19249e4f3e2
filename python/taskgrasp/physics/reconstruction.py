"""MuJoCo on what a model shows (issue 18 item 2's optional check; docs/grasp.md "Physics on the
reconstruction"): the partial model's hull closed at its table plane, on a table at that plane,
in a scene a :class:`~taskgrasp.physics.GraspTrial` runs grasps on. Nothing of a true scene is
needed: a robot can run it on an unknown object. :class:`ReconstructionCheck` says which of a
plan's grasps lift there.

Frames: W; lengths m."""

from __future__ import annotations

import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from taskgrasp import _core
from taskgrasp.cloud import PointCloud
from taskgrasp.config import Config, default_config
from taskgrasp.errors import InvalidInputError
from taskgrasp.grasp.check_order import checked_first
from taskgrasp.physics.trial import GraspTrial, TrialResult
from taskgrasp.sim.scene import Scene

__all__ = ["hull_mesh", "reconstruction_scene", "ReconstructionCheck", "reconstruction_lifts", "check_raw_plan",
           "checked_first"]


def hull_mesh(points: np.ndarray, plane: np.ndarray, config: Config | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3), faces (F, 3) outward) of the convex hull of the object in ``points``
    (N, 3, W) and its projection onto ``plane`` (n, d; n up). The object: the largest Euclidean
    cluster (``perception.raw_cloud.cluster_tolerance``) of the points above the table's noise
    band (``perception.table.distance_threshold``: a 1 cm-noise lidar's table points scatter
    above a thinner one and would make a slab of the hull). Raises InvalidInputError for fewer
    than 4 object points or a flat set (no volume)."""
    cfg = config or default_config()
    n = np.asarray(plane[:3], float)
    scale = np.linalg.norm(n)
    n, d = n / scale, float(plane[3]) / scale
    obj = points[points @ n + d > cfg.perception.table.distance_threshold]
    if len(obj) >= 4:
        labels = np.asarray(_core.euclidean_cluster_labels(PointCloud(obj)._core(),
                                                           cfg.perception.raw_cloud.cluster_tolerance))
        obj = obj[labels == 0]  # labels are by decreasing size
    if len(obj) < 4:
        raise InvalidInputError(f"{len(obj)} model points above the table: no object to reconstruct")
    base = obj - np.outer(obj @ n + d, n)
    both = np.vstack([obj, base])
    try:
        hull = ConvexHull(both)
    except QhullError as exc:  # a flat or degenerate set
        raise InvalidInputError(f"the model points span no volume: {exc}") from exc
    used = np.unique(hull.simplices)
    remap = -np.ones(len(both), int)
    remap[used] = np.arange(len(used))
    V = both[used]
    F = remap[hull.simplices]
    centre = V.mean(axis=0)
    # Qhull's facets are not consistently wound: turn each to face away from the centre.
    normals = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    inward = np.einsum("ij,ij->i", normals, V[F[:, 0]] - centre) < 0
    F[inward] = F[inward][:, ::-1]
    return V, F


def _write_ply(path: Path, V: np.ndarray, F: np.ndarray) -> None:
    lines = ["ply", "format ascii 1.0", f"element vertex {len(V)}", "property float x", "property float y",
             "property float z", f"element face {len(F)}", "property list uchar int vertex_indices", "end_header"]
    lines += [f"{x:.7f} {y:.7f} {z:.7f}" for x, y, z in V]
    lines += [f"3 {a} {b} {c}" for a, b, c in F]
    path.write_text("\n".join(lines) + "\n")


def reconstruction_scene(points: np.ndarray, plane: np.ndarray, folder: Path,
                         config: Config | None = None) -> Scene:
    """A scene of what the model shows: a table whose top is ``plane`` (n, d, W; taken level,
    n within a few degrees of W z, as a robot's W table is), centred under the object, of the
    configuration's table size (``scene.table``; only its top matters for a grasp), and on it
    the hull of the object in ``points`` (W, :func:`hull_mesh`) where the model is (its file
    written into ``folder``). Raises InvalidInputError for a plane far from level."""
    cfg = config or default_config()
    n = np.asarray(plane[:3], float) / np.linalg.norm(plane[:3])
    if n[2] < np.cos(np.radians(5.0)):
        raise InvalidInputError(f"the table plane's normal {n.round(3).tolist()} is not within 5 deg of W z")
    V, F = hull_mesh(points, plane, cfg)
    xy = V[:, :2].mean(axis=0)
    top = float(-(plane[3] / np.linalg.norm(plane[:3]) + n[:2] @ xy) / n[2])  # the plane's height under the object
    local = V - [xy[0], xy[1], V[:, 2].min()]
    path = folder / "reconstruction.ply"
    _write_ply(path, local, F)
    table = cfg.scene.table
    spec = {"name": "reconstruction",
            "table": {"center_xy": [float(xy[0]), float(xy[1])], "size": list(table.size), "height": top,
                      "yaw_deg": 0.0},
            "objects": [{"name": "reconstruction", "mesh": path.name, "xy": [float(xy[0]), float(xy[1])],
                         "convex_parts": [path.name]}]}
    return Scene.from_spec(spec, cfg, base_dir=folder)


class ReconstructionCheck:
    """Grasp trials on the hull of the model ``points`` (N, 3, W) standing on ``plane`` (n, d;
    the table the planner used), built once (about 0.1 - 0.7 s); each :meth:`run` about 0.1 s
    (docs/grasp.md "Physics on the reconstruction"). Raises as :func:`reconstruction_scene`."""

    def __init__(self, points: np.ndarray, plane: np.ndarray, gripper: str = "sdh",
                 config: Config | None = None) -> None:
        self.config = config or default_config()
        with tempfile.TemporaryDirectory() as tmp:  # the scene keeps the mesh, not the file
            self.trial = GraspTrial(reconstruction_scene(points, plane, Path(tmp), self.config), gripper, self.config)

    @property
    def mass_kg(self) -> float:
        """The hull's mass in MuJoCo (``physics.density`` times its volume)."""
        return float(self.trial.physics.object_mass["reconstruction"])

    def run(self, grasp, seed: int = 0, pose_error: Sequence[float] | None = (0.005, 2.0)) -> TrialResult:
        """One trial of ``grasp`` on the hull (as :meth:`GraspTrial.run`)."""
        return self.trial.run(grasp, seed=seed, pose_error=pose_error)

    def lifts(self, grasps: Sequence, seed: int = 0, pose_error: Sequence[float] | None = (0.005, 2.0)) -> list[bool]:
        """For each grasp, whether it lifts the hull (trial ``k`` seeded ``seed + k``)."""
        return [bool(self.run(g, seed + k, pose_error).success) for k, g in enumerate(grasps)]


def reconstruction_lifts(points: np.ndarray, plane: np.ndarray | None, grasps: Sequence,
                         config: Config | None = None, seed: int = 0) -> list[bool]:
    """Whether each grasp lifts the hull of the model ``points`` (N, 3, W) on ``plane`` (n, d):
    a mission's ``grasp_check`` (:class:`ReconstructionCheck`, built for this call; trial ``k``
    seeded ``seed + k``, with the study's pose error, 0.5 cm / 2 deg). A model
    without a table plane or with no object to reconstruct passes every grasp (the check has
    nothing to say, and saying no would hold back every grasp)."""
    if plane is None or not len(grasps):
        return [True] * len(grasps)
    try:
        check = ReconstructionCheck(points, plane, config=config)
    except InvalidInputError:
        return [True] * len(grasps)
    return check.lifts(grasps, seed=seed)


def check_raw_plan(result: Any, top_k: int, config: Config | None = None, seed: int = 0) -> Any:
    """A raw-cloud plan (:class:`~taskgrasp.grasp.plan_raw.RawPlan`) with its first ``top_k``
    grasps put to MuJoCo on the hull of their object's planned points (the completed cloud when
    completion ran): those that lift it first, in their order, then the unchecked ones, then
    those that fail; ``physics_check`` says which. The scene is the planner frame P (z up, the
    plane at 0) raised to the configuration's table height (MuJoCo's floor is at 0). Grasps
    stay in the cloud's frame. Objects with nothing to reconstruct pass their grasps."""
    cfg = config or default_config()
    if not (isinstance(top_k, int) and not isinstance(top_k, bool) and top_k >= 0):
        raise InvalidInputError(f"top_k must be an integer >= 0, got {top_k!r}")
    n = min(top_k, len(result.grasps))
    if n == 0:
        return result
    lift = np.eye(4)
    lift[2, 3] = float(cfg.scene.table.height)
    T_Q_C = lift @ np.linalg.inv(result.T_C_P)  # the cloud's frame C into the raised P
    plane = np.array([0.0, 0.0, 1.0, -lift[2, 3]])
    checks: dict[int, ReconstructionCheck | None] = {}
    passed: list[bool | None] = []
    for i, (g, k) in enumerate(zip(result.grasps[:n], result.objects[:n])):
        if k not in checks:
            comp = result.completions[k]
            pts = (comp.cloud if comp is not None else result.prepared.objects[k].cloud).points + lift[:3, 3]
            try:
                checks[k] = ReconstructionCheck(pts, plane, config=cfg)
            except InvalidInputError:
                checks[k] = None
        check = checks[k]
        passed.append(True if check is None else bool(check.run(
            {"type": g.type, "T_W_Gf": T_Q_C @ g.T_W_Gf, "T_W_Gp": T_Q_C @ g.T_W_Gp}, seed=seed + i).success))
    flags: list[bool | None] = passed + [None] * (len(result.grasps) - n)
    order = checked_first(flags)
    return replace(result, grasps=[result.grasps[i] for i in order], objects=[result.objects[i] for i in order],
                   completed_contacts=[result.completed_contacts[i] for i in order],
                   physics_check=[flags[i] for i in order])
