"""Raw depth-camera clouds of every library object (issue 20): one simulated Kinect-like view at
0.6 - 1.0 m (organised 640 x 480 PCD, NaN, camera frame, no normals), planned with
``plan_cloud`` with and without symmetry completion, and four views merged (azimuths 90 deg
apart, in W); for each: whether planning succeeded, the grasp count, the top grasp's lift in
MuJoCo (``GraspTrial``) and how far its contacts lie from the true surface. Seeds draw each
object's view (azimuth, distance) and the sensor noise; every row also records what a failure
class needs (docs/raw_clouds.md "Failure classes"): the trial's failure, the top grasp's contact
distance to the true surface, the planner frame's error against the truth (tilt of its z, height
of its origin over the table, yaw of its x to the object's axes) and its contacts on completed
points. With ``--physics-check K`` each row also says which grasp comes first after
:func:`~taskgrasp.physics.check_raw_plan` (``taskgrasp plan --physics-check K``: the top K put to
MuJoCo on the hull of their object's planned points, completed ones included; those that lift it
first, then the unchecked, then the failed) and whether that one lifts the true object
(``checked_*``; the top grasp's trial when it stays first).

    python -m taskgrasp.experiments.raw_views --out docs/experiments/raw_views --seeds 0 1 --workers 2
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from taskgrasp.cloud import PointCloud
from taskgrasp.errors import InvalidInputError, TaskgraspError
from taskgrasp.experiments.dispatch import Task, add_cluster_arguments, cluster_from_args, run_tasks
from taskgrasp.experiments.output import experiment_parser, run_main, save_figure, write_results
from taskgrasp.grasp.plan_raw import plan_cloud
from taskgrasp.perception import estimate_normals
from taskgrasp.physics import GraspTrial, check_raw_plan
from taskgrasp.raw_cloud import RawCloud
from taskgrasp.sim import Scene, library_object_names
from taskgrasp.sim.depth_camera import depth_view
from taskgrasp.viz import pyplot

CONDITIONS = ("one view, completion", "one view, no completion", "four views")
ELEVATION_DEG = 35.0


def _views(seed: int) -> tuple[float, float]:
    """(azimuth deg, distance m) of an object's view: drawn, so no object gets a chosen side."""
    rng = np.random.default_rng(seed)
    return float(rng.uniform(0.0, 360.0)), float(rng.uniform(0.6, 1.0))


def _frame_error(scene: Scene, T_W_P: np.ndarray) -> dict[str, float]:
    """The planner frame P (in W) against the truth: the tilt (deg) of its z from W's up, the
    height (m) of its origin over the true table top, and the yaw (deg, folded into [0, 45]) of its
    x from the object's own x (the library objects' box faces and symmetry axes are along theirs)."""
    z = T_W_P[:3, 2]
    tilt = float(np.degrees(np.arccos(np.clip(z[2], -1.0, 1.0))))
    height = float(T_W_P[2, 3] - scene.table_height)
    xo = scene.objects[0].T_W_O[:3, 0]
    yaw = float(np.degrees(np.arctan2(T_W_P[1, 0], T_W_P[0, 0]) - np.arctan2(xo[1], xo[0]))) % 90.0
    return {"frame_tilt_deg": tilt, "frame_height_m": height, "frame_yaw_to_object_deg": min(yaw, 90.0 - yaw)}


def _run_condition(scene: Scene, condition: str, az: float, dist: float, seed: int, trial: GraspTrial,
                   truth: cKDTree, physics_check: int = 0) -> dict[str, Any]:
    t0 = time.perf_counter()
    if condition == "four views":
        images = [depth_view(scene, view=(az + 90.0 * k, ELEVATION_DEG, dist), seed=seed + k) for k in range(4)]
        # Merged in W (exact poses), each view's normals oriented towards its own camera first
        # (one viewpoint cannot orient the normals of four).
        ests = [estimate_normals(PointCloud(im.points_W()[im.valid]), im.T_W_S[:3, 3]).cloud for im in images]
        cloud = RawCloud.from_any((np.vstack([e.points for e in ests]), np.vstack([e.normals for e in ests])),
                                  viewpoint=images[0].T_W_S[:3, 3])
        T_W_cloud = np.eye(4)
        kwargs: dict[str, Any] = {"up": (0.0, 0.0, 1.0), "completion": "none"}
    else:
        im = depth_view(scene, view=(az, ELEVATION_DEG, dist), seed=seed)
        cloud = RawCloud.from_any(im.points.astype(np.float32).reshape(im.height, im.width, 3))
        T_W_cloud = im.T_W_S
        kwargs = {"completion": "symmetry" if condition == CONDITIONS[0] else "none"}
    row: dict[str, Any] = {"condition": condition}
    try:
        result = plan_cloud(cloud, seed=seed, **kwargs)
    except TaskgraspError as exc:
        row.update({"planned": False, "error": f"{type(exc).__name__}: {exc}", "grasps": 0, "lifted": False})
        return row
    row.update({"planned": True, "grasps": len(result.grasps), "time_s": time.perf_counter() - t0,
                "object_points": int(result.prepared.objects[0].points),
                **_frame_error(scene, T_W_cloud @ result.T_C_P)})
    if not result.grasps:
        row["lifted"] = False
        return row
    top = result.grasps[0]
    T_W_Gf, T_W_Gp = T_W_cloud @ top.T_W_Gf, T_W_cloud @ top.T_W_Gp
    contacts_W = top.contacts @ T_W_cloud[:3, :3].T + T_W_cloud[:3, 3]
    d, _ = truth.query(contacts_W)
    r = trial.run({"type": top.type, "T_W_Gf": T_W_Gf, "T_W_Gp": T_W_Gp}, seed=seed)
    row.update({"top_type": top.type, "lifted": bool(r.success), "failure": r.failure_name, "pushed": bool(r.pushed),
                "lift_m": float(r.lift_m), "contact_to_surface_max_m": float(d.max()),
                "top_completed_contacts": result.completed_contacts[0]})
    if physics_check > 0:
        checked = check_raw_plan(result, physics_check, seed=seed)
        pick = next(i for i, g in enumerate(result.grasps) if g is checked.grasps[0])
        row.update({"checked_rank": pick, "checked_passed": sum(v is True for v in checked.physics_check)})
        if pick == 0:
            row.update({"checked_lifted": row["lifted"], "checked_failure": row["failure"]})
        else:
            g = checked.grasps[0]
            rc = trial.run({"type": g.type, "T_W_Gf": T_W_cloud @ g.T_W_Gf, "T_W_Gp": T_W_cloud @ g.T_W_Gp}, seed=seed)
            row.update({"checked_lifted": bool(rc.success), "checked_failure": rc.failure_name})
    return row


def one_object(name: str, seed: int, physics_check: int = 0) -> list[dict[str, Any]]:
    """The three conditions' rows of library object ``name`` for ``seed`` (a task: module level);
    ``physics_check`` K > 0 adds the reconstruction check's pick among the top K."""
    scene = Scene.preset(name)
    k = library_object_names().index(name)
    az, dist = _views(seed * 1000 + k)
    trial = GraspTrial(scene, "sdh")
    truth_pts, _ = scene.sample_surface(100_000, seed=seed, names=[o.name for o in scene.objects])
    truth = cKDTree(truth_pts.points)
    rows = []
    for condition in CONDITIONS:
        row = _run_condition(scene, condition, az, dist, seed * 1000 + k, trial, truth, physics_check)
        row.update({"object": name, "seed": seed, "azimuth_deg": az, "distance_m": dist})
        rows.append(row)
    return rows


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per condition: trials, planned, with grasps, lifted, and the failed trials by class."""
    summary = {}
    for c in CONDITIONS:
        rs = [r for r in rows if r["condition"] == c]
        fails: dict[str, int] = {}
        for r in rs:
            if not r["lifted"]:
                key = "error" if not r["planned"] else ("no grasp" if r["grasps"] == 0 else r.get("failure") or "?")
                fails[key] = fails.get(key, 0) + 1
        summary[c] = {"objects": len(rs), "planned": sum(r["planned"] for r in rs),
                      "with_grasps": sum(r["grasps"] > 0 for r in rs), "lifted": sum(r["lifted"] for r in rs),
                      "failures": dict(sorted(fails.items()))}
        if any("checked_lifted" in r for r in rs):
            summary[c]["checked_lifted"] = sum(bool(r.get("checked_lifted")) for r in rs)
            summary[c]["checked_other_pick"] = sum(r.get("checked_rank", 0) != 0 for r in rs if r["grasps"])
    return summary


def run(seeds: list[int] | None = None, objects: list[str] | None = None, client: Any = None,
        physics_check: int = 0) -> dict[str, Any]:
    names = objects or library_object_names()
    seeds = [0] if seeds is None else seeds
    tasks = [Task((name, s), one_object, (name, s, physics_check)) for s in seeds for name in names]
    rows = [r for rs in run_tasks(tasks, client, desc="objects x seeds", unit="object") for r in rs]
    return {"seeds": seeds, "elevation_deg": ELEVATION_DEG, "physics_check": physics_check, "rows": rows,
            "summary": summarise(rows)}


def markdown(res: dict[str, Any]) -> str:
    lines = ["# Raw depth-camera clouds: one view (with / without completion) and four views", "",
             f"Elevation {res['elevation_deg']:g} deg, azimuth and distance (0.6 - 1.0 m) drawn per object "
             f"(seeds {', '.join(str(s) for s in res['seeds'])}). Columns per condition: grasps / top grasp "
             "lifted or its failure (no grasp: none found).", "",
             "| object | seed | az deg | dist m | " + " | ".join(CONDITIONS) + " |",
             "| --- | --- | --- | --- | " + " | ".join("---" for _ in CONDITIONS) + " |"]
    by_obj: dict[tuple, list] = {}
    for r in res["rows"]:
        by_obj.setdefault((r["object"], r["seed"]), []).append(r)
    for (name, seed), rs in by_obj.items():
        cells = []
        for c in CONDITIONS:
            r = next(x for x in rs if x["condition"] == c)
            cells.append("error" if not r["planned"] else
                         f"{r['grasps']} / {'yes' if r['lifted'] else (r.get('failure') or 'no')}")
        lines.append(f"| {name} | {seed} | {rs[0]['azimuth_deg']:.0f} | {rs[0]['distance_m']:.2f} | "
                     + " | ".join(cells) + " |")
    lines += ["", "| condition | planned (exit 0) | with grasps | top grasp lifted | failed trials by class |",
              "| --- | --- | --- | --- | --- |"]
    for c, s in res["summary"].items():
        fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "-"
        lines.append(f"| {c} | {s['planned']}/{s['objects']} | {s['with_grasps']}/{s['objects']} | "
                     f"{s['lifted']}/{s['objects']} | {fails} |")
    if any("checked_lifted" in s for s in res["summary"].values()):
        lines += ["", f"With the physics check (`taskgrasp plan --physics-check {res.get('physics_check')}`: the top "
                  f"{res.get('physics_check')} grasps run in MuJoCo on the hull of their object's planned points, "
                  "those that lift it first; docs/grasp.md \"Physics on the reconstruction\"):", "",
                  "| condition | top grasp lifted | the check's pick lifted | rows where it picked another grasp |",
                  "| --- | --- | --- | --- |"]
        for c, s in res["summary"].items():
            lines.append(f"| {c} | {s['lifted']}/{s['objects']} | {s.get('checked_lifted', 0)}/{s['objects']} | "
                         f"{s.get('checked_other_pick', 0)} |")
    return "\n".join(lines) + "\n"


def plot(res: dict[str, Any], path: Path) -> None:
    plt = pyplot()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 3.8))
    checked = any("checked_lifted" in res["summary"][c] for c in CONDITIONS)
    keys = ("planned", "with_grasps", "lifted") + (("checked_lifted",) if checked else ())
    x = np.arange(len(CONDITIONS))
    labels = [c.replace(", ", ",\n") for c in CONDITIONS]
    w = 0.8 / len(keys)
    names = {"checked_lifted": f"lifted, physics check (top {res.get('physics_check')})"}
    for i, k in enumerate(keys):
        ax.bar(x + (i - (len(keys) - 1) / 2) * w, [res["summary"][c].get(k, 0) for c in CONDITIONS], w,
               label=names.get(k, k.replace("_", " ")))
    ax.set_xticks(x, labels)
    ax.set_ylabel("trials")
    ax.set_ylim(0, res["summary"][CONDITIONS[0]]["objects"] * (1.5 if checked else 1.15))
    ax.legend(fontsize=8)
    # The failed trials by class, stacked per condition.
    classes = sorted({k for c in CONDITIONS for k in res["summary"][c]["failures"]})
    bottom = np.zeros(len(CONDITIONS))
    for k in classes:
        v = np.array([res["summary"][c]["failures"].get(k, 0) for c in CONDITIONS], float)
        bx.bar(x, v, 0.5, bottom=bottom, label=k)
        bottom += v
    bx.set_xticks(x, labels)
    bx.set_ylabel("failed trials")
    bx.set_title("failures of the top grasp, by class", fontsize=10)
    bx.legend(fontsize=8)
    save_figure(fig, path, f"raw depth views: {len(res['rows']) // len(CONDITIONS)} trials "
                           f"(library objects x seeds {', '.join(str(s) for s in res['seeds'])})")


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0], help="seeds (each draws every object's view)")
    parser.add_argument("--objects", nargs="*", default=None)
    parser.add_argument("--physics-check", type=int, default=0, metavar="K",
                        help="also pick the first of the top K grasps that lifts on the model's hull (0: off)")
    add_cluster_arguments(parser)
    args = parser.parse_args(argv)
    if args.physics_check < 0:
        raise InvalidInputError(f"--physics-check must be >= 0, got {args.physics_check}")
    with cluster_from_args(args) as client:
        res = run(args.seeds, args.objects, client, args.physics_check)
    write_results(args.out, res, "raw_views.json", markdown, "raw_views.md", plot, "raw_views.png")
    print(markdown(res))


if __name__ == "__main__":
    run_main(main)
