"""The ``taskgrasp`` command line. Every command that takes ``--scene`` accepts a preset name
or a scene YAML path. Errors are reported in one line on stderr with exit status 2."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from taskgrasp import _core
from taskgrasp.cli_common import write_json
from taskgrasp.cli_lidar import add_lidar_parser
from taskgrasp.cloud import PointCloud
from taskgrasp.config import load_config
from taskgrasp.grasp import GraspPlanner
from taskgrasp.grasp.grasps_file import load_grasps
from taskgrasp.mission.report import write_report
from taskgrasp.modelling import ObjectModeller
from taskgrasp.physics import GraspTrial
from taskgrasp.physics.batch import run_trials, top_grasps
from taskgrasp.planning import reach
from taskgrasp.sim import Scene, preset_names
from taskgrasp.simulation import simulated_mission
from taskgrasp.viz import plot_grasps_png, plot_model_png, plot_scan_png, plot_trials_png
from taskgrasp.viz3d import scene_figure, write_page

__all__ = ["main"]


def _parse_view(text: str) -> tuple[float, float, float]:
    try:
        az, el, dist = (float(v) for v in text.split(","))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(
            f"--view takes AZ_DEG,EL_DEG,DIST_M (three numbers), got {text!r}") from exc
    return az, el, dist


def _picture(png: Path | None, draw: Callable[[Path], None]) -> None:
    """Draws the command's picture (or page) at ``png`` when one was asked for, and says where it went."""
    if png:
        draw(png)
        print(f"picture -> {png}")


def _cmd_scenes(args: argparse.Namespace) -> int:
    names = preset_names()
    if not args.json:
        print("\n".join(names))
        return 0
    config = load_config(args.config)
    print(json.dumps({"scenes": [Scene.preset(n, config).to_dict() for n in names]}, indent=2))
    return 0


def _in_region(scene, points: np.ndarray) -> np.ndarray:
    """Indices of the points inside the scene's object region O."""
    T_region, size = scene.object_region
    rel = (points - T_region[:3, 3]) @ T_region[:3, :3]
    return np.flatnonzero(np.all(np.abs(rel) <= np.asarray(size) / 2, axis=1))


def _cmd_scan(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    scene = Scene.load(args.scene, config)
    view = args.view or config.scan.view
    if args.views < 1:
        raise _core.InvalidInputError(f"--views must be >= 1, got {args.views}")
    element_kind = {e.id: e.kind for e in scene.elements}
    clouds, kinds, sensors, lines = [], [], [], []
    for k in range(args.views):
        # Further views step 45 deg around the object (thesis 4.8.1, experiment 4), each with
        # its own noise seed; the sensor poses are exact, so the views merge without registration.
        v = (view[0] + 45.0 * k, view[1], view[2])
        scan = scene.scan(view=v, seed=args.seed + k)
        if len(scan) == 0:
            raise _core.InvalidInputError(f"the scan from view {v} saw nothing; choose another view")
        est = scan.estimate_normals()
        scan_kinds = [element_kind[i] for i in scan.element_ids]
        cloud = est.cloud
        kept_kinds = [scan_kinds[i] for i in est.kept_indices]
        if args.crop:
            inside = _in_region(scene, cloud.points)
            cloud = cloud.select(inside)
            kept_kinds = [kept_kinds[i] for i in inside]
        clouds.append(cloud)
        kinds += kept_kinds
        sensors.append(scan.sensor_poses[len(scan.sensor_poses) // 2, :3, 3])
        st = scan.stats
        lines.append(f"scan {scene.name} view az={v[0]:g} el={v[1]:g} d={v[2]:g} m seed={args.seed + k}: "
                     f"{st['rays']} rays, {st['returns']} returns "
                     f"({scan_kinds.count(_core.ElementKind.object)} on objects), {st['no_hit']} no hit, "
                     f"{st['grazing']} grazing, {st['out_of_range']} out of range, {est.dropped} without "
                     f"normal; {len(cloud)} points with normals -> {args.out} ({scan.duration_s:.1f} s sweep)")
    merged = PointCloud(np.vstack([c.points for c in clouds]), np.vstack([c.normals for c in clouds]))
    if len(merged) == 0:
        raise _core.InvalidInputError("no point of the scan lies in the object region; choose another view")
    merged.write(args.out)
    print("\n".join(lines))
    if args.views > 1:
        print(f"scan {scene.name}: {args.views} views merged, {len(merged)} points with normals"
              f"{' in the object region' if args.crop else ''} -> {args.out}")
    T_region, size = scene.object_region
    _picture(args.png, lambda png: plot_scan_png(png, merged.points, kinds, T_region[:3, 3], size, np.array(sensors),
                                                 scene.name, normals_W=merged.normals))
    return 0


def _cmd_scene_export(args: argparse.Namespace) -> int:
    scene = Scene.load(args.scene, load_config(args.config))
    scene.export_meshes(args.out)
    print(f"scene {scene.name}: {len(scene.elements)} elements -> {args.out}")
    return 0


def _cmd_plan(args: argparse.Namespace) -> int:
    if args.html_top < 1:  # before the planning, which takes seconds
        raise _core.InvalidInputError(f"--html-top must be >= 1 (grasps drawn as hands), got {args.html_top}")
    config = load_config(args.config)
    overrides: dict = {}
    if args.voxel is not None:
        overrides["voxel"] = args.voxel
    if args.bin_deg is not None:
        overrides["bin_deg"] = args.bin_deg
    if args.backend is not None:
        overrides["backend"] = args.backend
    if args.gripper is not None:
        overrides["gripper"] = args.gripper
    planner = GraspPlanner(None, overrides, config)
    cloud = PointCloud.read(args.cloud)
    table: object = "config"
    if args.table is not None:
        table = None if args.table == "none" else ("auto" if args.table == "auto" else _parse_float(args.table, "--table"))
    task: object = "config" if args.task is None else (None if args.task == "none" else args.task)
    plan = planner.plan(cloud, types=args.types, task=task, table=table)
    plan.to_json(args.out)
    st = plan.stats
    counts = ", ".join(f"{k} {v}" for k, v in plan.counts.items())
    print(f"plan {args.cloud}: {len(cloud)} points, gripper {planner.gripper.name}, voxel {st['voxel']:g} m, "
          f"bins {st['bin_deg']:g} deg, backend {st['backend']}: {st['orientations_searched']} orientations "
          f"searched per type, {st['orientations_kept']} kept, {st['correlations']} correlations; "
          f"grasps: {counts}; table {plan.table.source}; {st['timing_s']['total']:.3f} s -> {args.out}")
    title = f"{Path(args.cloud).name}: {counts} (task {plan.task or 'none'})"
    silhouettes = planner.gripper.silhouettes()
    _picture(args.png, lambda png: plot_grasps_png(png, cloud.points, plan.grasps, title, silhouettes=silhouettes))
    _picture(args.html, lambda page: write_page(page, scene_figure(
        cloud_W=cloud.points, grasps=plan.grasps, silhouettes=silhouettes, top=args.html_top,
        title=Path(args.cloud).name), f"taskgrasp plan: {title}"))
    return 0


def _parse_pose_error(text: str) -> tuple[float, float]:
    try:
        m, deg = (float(v) for v in text.split(","))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"--pose-error takes M,DEG (two numbers), got {text!r}") from exc
    return m, deg


def _cmd_model(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    scene = Scene.load(args.scene, config)
    modeller = ObjectModeller(scene, config, omega=args.omega, selector=args.selector,
                              registration=args.registration, pose_error=args.pose_error, seed=args.seed)
    result = modeller.run(max_views=args.max_views, progress=True)
    args.out.mkdir(parents=True, exist_ok=True)
    if result.model is not None:
        result.model.write(args.out / "model.ply")
    doc = result.to_dict()
    doc.update({"scene": scene.name, "omega": modeller.omega, "selector": modeller.selector,
                "registration": modeller.registration, "seed": args.seed,
                "pose_error": {"max_m": args.pose_error[0], "max_deg": args.pose_error[1]}})
    write_json(args.out / "model.json", doc)
    print(f"model {scene.name}: {len(result.views)} views, coverage {result.coverage:.3f}, "
          f"terminated {result.terminated}, views to 90 % {result.views_to_90}, to 95 % {result.views_to_95} "
          f"-> {args.out}/model.ply, model.json")
    _picture(args.png, lambda png: plot_model_png(
        png, modeller, f"{scene.name}: {len(result.views)} views, coverage {result.coverage:.2f}"))
    return 0


def _cmd_mission(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    types = None
    if args.grasp_types is not None:
        types = [t.strip() for part in args.grasp_types for t in part.split(",") if t.strip()]
    mission = simulated_mission(args.scene, config, task=args.task, grasp_types=types, base_error=args.base_error,
                                seed=args.seed, target=args.object)
    result = mission.run(progress=True)
    args.out.mkdir(parents=True, exist_ok=True)
    result.write_json(args.out / "mission.json")
    write_report(result, args.out / "report.html", mission.config)
    print(f"mission {mission.scene.name} (seed {args.seed}): {'success' if result.success else 'FAILED'}: "
          f"{result.reason}; {result.nbv_scans} NBV scans, grasp {result.grasp_type}, lift {result.lift_m:.3f} m, "
          f"run {result.total_run_s:.0f} s (motion {result.motion_execution_s:.0f} s, planning "
          f"{result.planning_s:.2f} s) -> {args.out}/mission.json, {args.out}/report.html")
    return 0 if result.success else 1


def _cmd_trial(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    scene = Scene.load(args.scene, config)
    grasps = load_grasps(args.grasps)
    chosen = top_grasps(grasps, args.top)
    trial = GraspTrial(scene, args.gripper or config.grasp.gripper, config)
    out = run_trials(trial, chosen, seed=args.seed, pose_error=args.pose_error, progress=True,
                     target=args.object)
    out.update({"scene": scene.name, "grasps_file": str(args.grasps), "grasps_in_file": len(grasps),
                "top": args.top, "seed": args.seed,
                "pose_error": {"position_m": args.pose_error[0], "orientation_deg": args.pose_error[1]}})
    write_json(args.out, out)
    s = out["summary"]
    lo, hi = s["wilson_95"]
    rate = "n/a" if s["success_rate"] is None else f"{s['success_rate']:.2f}"
    fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items() if v) or "none"
    print(f"trial {scene.name}: {s['successes']}/{s['trials']} lifted (rate {rate}, Wilson 95 % "
          f"[{lo:.2f}, {hi:.2f}]), {s['pushed']} pushed; failures: {fails} -> {args.out}")
    _picture(args.png, lambda png: plot_trials_png(png, out, f"{scene.name}: {s['successes']}/{s['trials']} lifted"))
    return 0


def _cmd_reach(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    scene = Scene.load(args.scene, config)
    grasps = reach.load_grasps(args.grasps)  # an empty list is an error here: nothing to reach
    report = reach.reach_report(scene, grasps, reservoir=args.reservoir, seed=args.seed, samples=args.samples,
                                config=config)
    write_json(args.out, report)
    best = report["base_poses"][0] if report["base_poses"] else None
    t = report["timing_s"]
    if best is None:
        print(f"reach {scene.name}: {report['grasps']} grasps, no free base pose of "
              f"{report['sampling']['sampled']} sampled -> {args.out}")
        return 1
    xy = best["T_W_B"][0][3], best["T_W_B"][1][3]
    print(f"reach {scene.name}: {report['grasps']} grasps, {report['sampling']['kept']} free base poses of "
          f"{report['sampling']['sampled']}; best at ({xy[0]:.2f}, {xy[1]:.2f}) reaches {best['rank']} grasps"
          + (f", {best['reservoir_rank']} clones" if best["reservoir_rank"] is not None else "")
          + f"; ranking {t['rank']:.2f} s, total {t['total']:.2f} s -> {args.out}")
    return 0


def _parse_float(text: str, what: str) -> float:
    try:
        return float(text)
    except ValueError as exc:
        raise _core.InvalidInputError(f"{what} takes auto, none or a height in m, got {text!r}") from exc


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="taskgrasp", description=__doc__.split("\n")[0])
    parser.add_argument("--config", type=Path, default=None,
                        help="YAML file overlaid on defaults.yaml")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("scenes", help="list the preset scenes")
    p.add_argument("--json", action="store_true",
                   help="print each scene's objects (name, kind, T_W_O, dimensions) and table plane")
    p.set_defaults(func=_cmd_scenes)

    p = sub.add_parser("scan", help="one wrist-Hokuyo sweep of a scene, written as a PLY/PCD cloud")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path")
    p.add_argument("--seed", type=int, default=0, help="noise seed (same seed, same scan)")
    p.add_argument("--view", type=_parse_view, default=None, metavar="AZ_DEG,EL_DEG,DIST_M",
                   help="viewpoint around the object region (default: scan.view of the config)")
    p.add_argument("--views", type=int, default=1, metavar="N",
                   help="merge N sweeps, the view's azimuth stepping 45 deg each (exact poses)")
    p.add_argument("--crop", action="store_true",
                   help="write only the points in the object region O (objects and the table top around them)")
    p.add_argument("--out", required=True, type=Path, help="output .ply or .pcd (world frame, normals)")
    p.add_argument("--png", type=Path, default=None, help="also write a picture of the cloud")
    p.set_defaults(func=_cmd_scan)

    p = sub.add_parser("scene-export", help="write the scene's true meshes (world frame)")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path")
    p.add_argument("--out", required=True, type=Path, help="output .ply, .obj or .stl")
    p.set_defaults(func=_cmd_scene_export)

    p = sub.add_parser("plan", help="grasp poses for every grasp type on a point cloud (chapter 4)")
    p.add_argument("cloud", type=Path, help="input .ply or .pcd with normals, world frame")
    p.add_argument("--gripper", default=None, help="sdh, parallel or a gripper YAML file (default grasp.gripper)")
    p.add_argument("--types", default=None, help="comma-separated grasp types (default: all of the gripper's)")
    p.add_argument("--task", choices=["handover", "secure", "none"], default=None,
                   help="rank the grasps for this task (4.6.6); default grasp.task")
    p.add_argument("--voxel", type=float, default=None, metavar="M", help="voxel size V_res in m")
    p.add_argument("--bin-deg", type=float, default=None, metavar="D",
                   help="histogram bin and orientation step in degrees (must divide 180)")
    p.add_argument("--backend", choices=["auto", "fft", "sparse"], default=None,
                   help="correlation backend (same candidates either way)")
    p.add_argument("--table", default=None, metavar="auto|none|HEIGHT_M",
                   help="table plane: segmented from the cloud, none, or a height (default grasp.table)")
    p.add_argument("--out", required=True, type=Path, help="output grasps.json")
    p.add_argument("--png", type=Path, default=None, help="also write a picture of the grasps")
    p.add_argument("--html", type=Path, default=None,
                   help="also write an interactive 3-D page of the cloud and the grasps (self-contained)")
    p.add_argument("--html-top", type=int, default=20, metavar="K",
                   help="grasps drawn as hands on the page (the rest as dots; default 20)")
    p.set_defaults(func=_cmd_plan)

    p = sub.add_parser("model", help="model the objects with the next-best-view loop (chapter 3)")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path")
    p.add_argument("--omega", type=float, default=None, help="desired frontier share (default nbv.omega)")
    p.add_argument("--selector", choices=["cr", "random", "frontier"], default=None,
                   help="next-view rule: composite rank, or a baseline")
    p.add_argument("--registration", choices=["gicp6p", "gicp3p", "none"], default="gicp6p",
                   help="scan registration (3.5); none merges scans at the believed poses")
    p.add_argument("--pose-error", type=_parse_pose_error, default=(0.0, 0.0), metavar="M,DEG",
                   help="simulated base-pose error: max offset (m) and yaw (deg)")
    p.add_argument("--max-views", type=int, default=10, help="stop after this many scans")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, type=Path, help="output directory (model.ply, model.json)")
    p.add_argument("--png", type=Path, default=None, help="also write the views (coloured by rank) and the model")
    p.set_defaults(func=_cmd_model)

    p = sub.add_parser("reach", help="rank grasping base poses for planned grasps (2.9.2, 3.6.1)")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path")
    p.add_argument("--grasps", required=True, type=Path, help="grasps.json from taskgrasp plan")
    p.add_argument("--reservoir", type=int, default=None, metavar="N",
                   help="pre-grasp clones kept by reservoir sampling (default planning.reservoir.keep; 0: off)")
    p.add_argument("--samples", type=int, default=None, metavar="N",
                   help="base poses sampled in the annulus (default planning.grasp_base.samples)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, type=Path, help="output reach.json")
    p.set_defaults(func=_cmd_reach)

    p = sub.add_parser("mission", help="the autonomous mission in simulation: map, model, pick, lift (chapter 2)")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path")
    p.add_argument("--task", default=None, help="handover or secure (default mission.task)")
    p.add_argument("--grasp-types", nargs="+", default=None, metavar="TYPE",
                   help="grasp types the mission may use (names or a comma-separated list; default all)")
    p.add_argument("--base-error", type=_parse_pose_error, default=None, metavar="M,DEG",
                   help="bound of the base's error after every move (default mission.base_error)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--object", default=None, help="the object of interest (default: any object in the region O)")
    p.add_argument("--out", required=True, type=Path, help="output directory (mission.json, report.html)")
    p.set_defaults(func=_cmd_mission)

    p = sub.add_parser("trial", help="physics trials of planned grasps in MuJoCo: close, lift 10 cm, hold 2 s")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path (the scene the grasps were planned in)")
    p.add_argument("--grasps", required=True, type=Path, help="grasps.json written by taskgrasp plan")
    p.add_argument("--top", type=int, default=None, metavar="K",
                   help="run the best K grasps (by task rank when the grasps have one; default all)")
    p.add_argument("--pose-error", type=_parse_pose_error, default=(0.0, 0.0), metavar="M,DEG",
                   help="add a grasp-pose error: this offset (m) in a random direction and rotation (deg)")
    p.add_argument("--seed", type=int, default=0, help="seed of the k-th trial is SEED + k")
    p.add_argument("--object", default=None, help="the object to grasp (default: nearest each grasp centre)")
    p.add_argument("--gripper", default=None, help="gripper of the grasps (default grasp.gripper)")
    p.add_argument("--out", required=True, type=Path, help="output trials.json")
    p.add_argument("--png", type=Path, default=None, help="also write a summary plot")
    p.set_defaults(func=_cmd_trial)

    add_lidar_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except _core.TaskgraspError as exc:
        print(f"taskgrasp {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
