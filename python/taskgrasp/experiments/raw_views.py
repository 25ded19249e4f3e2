"""Raw depth-camera clouds of every library object (issue 20): one simulated Kinect-like view at
0.6 - 1.0 m (organised 640 x 480 PCD, NaN, camera frame, no normals), planned with
``plan_cloud`` with and without symmetry completion, and four views merged (azimuths 90 deg
apart, in W); for each: whether planning succeeded, the grasp count, the top grasp's lift in
MuJoCo (``GraspTrial``) and how far its contacts lie from the true surface.

    python -m taskgrasp.experiments.raw_views --out docs/experiments/raw_views
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree
from tqdm import tqdm

from taskgrasp.cloud import PointCloud
from taskgrasp.errors import TaskgraspError
from taskgrasp.experiments.output import experiment_parser, run_main, save_figure, write_results
from taskgrasp.grasp.plan_raw import plan_cloud
from taskgrasp.perception import estimate_normals
from taskgrasp.physics import GraspTrial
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


def _run_condition(scene: Scene, condition: str, az: float, dist: float, seed: int, trial: GraspTrial,
                   truth: cKDTree) -> dict[str, Any]:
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
    row.update({"planned": True, "grasps": len(result.grasps), "time_s": time.perf_counter() - t0})
    if not result.grasps:
        row["lifted"] = False
        return row
    top = result.grasps[0]
    T_W_Gf, T_W_Gp = T_W_cloud @ top.T_W_Gf, T_W_cloud @ top.T_W_Gp
    contacts_W = top.contacts @ T_W_cloud[:3, :3].T + T_W_cloud[:3, 3]
    d, _ = truth.query(contacts_W)
    r = trial.run({"type": top.type, "T_W_Gf": T_W_Gf, "T_W_Gp": T_W_Gp}, seed=seed)
    row.update({"top_type": top.type, "lifted": bool(r.success), "failure": r.failure_name,
                "contact_to_surface_max_m": float(d.max()), "top_completed_contacts": result.completed_contacts[0]})
    return row


def run(seed: int = 0, objects: list[str] | None = None) -> dict[str, Any]:
    names = objects or library_object_names()
    rows = []
    for k, name in enumerate(tqdm(names, desc="objects", unit="object")):
        scene = Scene.preset(name)
        az, dist = _views(seed + k)
        trial = GraspTrial(scene, "sdh")
        truth_pts, _ = scene.sample_surface(100_000, seed=seed, names=[o.name for o in scene.objects])
        truth = cKDTree(truth_pts.points)
        for condition in CONDITIONS:
            row = _run_condition(scene, condition, az, dist, seed + k, trial, truth)
            row.update({"object": name, "azimuth_deg": az, "distance_m": dist})
            rows.append(row)
    summary = {}
    for c in CONDITIONS:
        rs = [r for r in rows if r["condition"] == c]
        summary[c] = {"objects": len(rs), "planned": sum(r["planned"] for r in rs),
                      "with_grasps": sum(r["grasps"] > 0 for r in rs), "lifted": sum(r["lifted"] for r in rs)}
    return {"seed": seed, "elevation_deg": ELEVATION_DEG, "rows": rows, "summary": summary}


def markdown(res: dict[str, Any]) -> str:
    lines = ["# Raw depth-camera clouds: one view (with / without completion) and four views", "",
             f"Elevation {res['elevation_deg']:g} deg, azimuth and distance (0.6 - 1.0 m) drawn per object "
             f"(seed {res['seed']}). Columns per condition: grasps / top grasp lifted.", "",
             "| object | az deg | dist m | " + " | ".join(CONDITIONS) + " |",
             "| --- | --- | --- | " + " | ".join("---" for _ in CONDITIONS) + " |"]
    by_obj: dict[str, list] = {}
    for r in res["rows"]:
        by_obj.setdefault(r["object"], []).append(r)
    for name, rs in by_obj.items():
        cells = []
        for c in CONDITIONS:
            r = next(x for x in rs if x["condition"] == c)
            cells.append("error" if not r["planned"] else f"{r['grasps']} / {'yes' if r['lifted'] else 'no'}")
        lines.append(f"| {name} | {rs[0]['azimuth_deg']:.0f} | {rs[0]['distance_m']:.2f} | " + " | ".join(cells) + " |")
    lines += ["", "| condition | planned (exit 0) | with grasps | top grasp lifted |", "| --- | --- | --- | --- |"]
    for c, s in res["summary"].items():
        lines.append(f"| {c} | {s['planned']}/{s['objects']} | {s['with_grasps']}/{s['objects']} | "
                     f"{s['lifted']}/{s['objects']} |")
    return "\n".join(lines) + "\n"


def plot(res: dict[str, Any], path: Path) -> None:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.5))
    keys = ("planned", "with_grasps", "lifted")
    x = np.arange(len(CONDITIONS))
    for i, k in enumerate(keys):
        ax.bar(x + (i - 1) * 0.27, [res["summary"][c][k] for c in CONDITIONS], 0.27, label=k.replace("_", " "))
    ax.set_xticks(x, CONDITIONS)
    ax.set_ylabel("objects")
    ax.legend()
    save_figure(fig, path, f"raw depth views, {len(res['rows']) // len(CONDITIONS)} library objects")


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--objects", nargs="*", default=None)
    args = parser.parse_args(argv)
    res = run(args.seed, args.objects)
    write_results(args.out, res, "raw_views.json", markdown, "raw_views.md", plot, "raw_views.png")
    print(markdown(res))


if __name__ == "__main__":
    run_main(main)
