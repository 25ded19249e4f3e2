"""The ``taskgrasp`` command line. Every command that takes ``--scene`` accepts a preset name
or a scene YAML path. Errors are reported in one line on stderr with exit status 2."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from taskgrasp import _core
from taskgrasp.cli_common import (SEED_HELP, OneLineParser, count_arg, error_pair_arg, finite_arg, names_arg,
                                  html_arg, png_arg, seed_arg, write_json)
from taskgrasp.cli_lidar import add_lidar_parser
from taskgrasp.cli_raw import add_raw_plan_arguments, add_raw_scan_parser, plan_raw, wants_raw
from taskgrasp.cloud import PointCloud
from taskgrasp.raw_cloud import RawCloud, load_cloud_pose
from taskgrasp.config import load_config
from taskgrasp.grasp import GraspPlanner
from taskgrasp.grasp.grasps_file import check_types, load_grasps_in_world
from taskgrasp.grasp.gripper import GripperModel
from taskgrasp.inputs import SEED_MAX
from taskgrasp.mission.report import write_report
from taskgrasp.modelling import ObjectModeller
from taskgrasp.outputs import Outputs, check_output_dir, check_output_path
from taskgrasp.physics import GraspTrial
from taskgrasp.physics.batch import run_trials, top_grasps
from taskgrasp.planning import reach
from taskgrasp.sim import Scene, preset_names
from taskgrasp.simulation import simulated_mission
from taskgrasp.viz import plot_grasps_png, plot_model_png, plot_scan_png, plot_trials_png
from taskgrasp.viz3d import scene_figure, write_page

__all__ = ["main"]


#: Bounds of the command line's counts, each a rule rather than a tuned number: what a run can
#: use, with the reason (docs/security.md).
MAX_VIEWS = 64             # scan --views: 8 azimuths 45 deg apart, 8 seeds each
MAX_BASE_SAMPLES = 100_000  # reach --samples: the annulus holds ~10^4 distinct 5 cm / 5 deg poses
MAX_RESERVOIR = 10_000     # reach --reservoir: clones of a 10 cm box at 1 cm spacing
MAX_MODEL_VIEWS = 1000     # model --max-views: more than the NBV candidates of any config
MAX_TOP = 100_000          # trial --top: more than any grasps file holds (grasps_file.MAX_GRASPS)
#: A pose error (trial --pose-error, model --pose-error, mission --base-error): beyond 1 m the
#: gripper or base is nowhere near where it was planned, beyond 180 deg a rotation repeats.
MAX_ERROR_M, MAX_ERROR_DEG = 1.0, 180.0


def _parse_view(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"--view takes AZ_DEG,EL_DEG,DIST_M (three numbers), got {text!r}")
    az = finite_arg("--view AZ_DEG", -3600.0, 3600.0)(parts[0])
    el = finite_arg("--view EL_DEG", -90.0, 90.0)(parts[1])
    dist = finite_arg("--view DIST_M", 0.05, 10.0)(parts[2])  # the Hokuyo sees 0.02 - 5.6 m
    return az, el, dist


def _picture(out: Outputs, png: Path | None, draw: Callable[[Path], None], suffix: str = ".png") -> None:
    """Draws the command's picture (or page: ``suffix`` .html) at ``png``, staged with the other
    outputs, when one was asked for, and says where it goes."""
    if png:
        draw(out.stage(png, (suffix,)))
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
    T_region, size = scene.object_region
    with Outputs() as out:
        merged.write(out.stage(args.out, (".ply", ".pcd")))
        _picture(out, args.png, lambda png: plot_scan_png(png, merged.points, kinds, T_region[:3, 3], size,
                                                          np.array(sensors), scene.name, normals_W=merged.normals))
    print("\n".join(lines))
    if args.views > 1:
        print(f"scan {scene.name}: {args.views} views merged, {len(merged)} points with normals"
              f"{' in the object region' if args.crop else ''} -> {args.out}")
    return 0


def _cmd_scene_export(args: argparse.Namespace) -> int:
    scene = Scene.load(args.scene, load_config(args.config))
    with Outputs() as out:
        scene.export_meshes(out.stage(args.out, (".ply", ".obj", ".stl")))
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
    task: object = "config" if args.task is None else (None if args.task == "none" else args.task)
    raw = RawCloud.read(args.cloud)
    if wants_raw(args, raw):  # a cloud as a sensor wrote it (docs/raw_clouds.md)
        return plan_raw(args, planner, config, task, _picture)
    cloud = PointCloud(raw.points, raw.normals)
    table: object = "config"
    if args.table is not None:
        table = None if args.table == "none" else ("auto" if args.table == "auto" else _parse_float(args.table, "--table"))
    try:
        plan = planner.plan(cloud, types=args.types, task=task, table=table)
    except _core.ResourceLimitError as exc:
        if args.raw != "auto":
            raise
        # A scene, not an object (a whole room): planned per object cluster instead.
        print(f"plan {args.cloud}: {' '.join(str(exc).split())}; planning the object clusters instead")
        return plan_raw(args, planner, config, task, _picture)
    st = plan.stats
    counts = ", ".join(f"{k} {v}" for k, v in plan.counts.items())
    title = f"{Path(args.cloud).name}: {counts} (task {plan.task or 'none'})"
    silhouettes = planner.gripper.silhouettes()
    with Outputs() as out:
        plan.to_json(out.stage(args.out))
        _picture(out, args.png, lambda png: plot_grasps_png(png, cloud.points, plan.grasps, title,
                                                            silhouettes=silhouettes))
        _picture(out, args.html, lambda page: write_page(page, scene_figure(
            cloud_W=cloud.points, grasps=plan.grasps, silhouettes=silhouettes, top=args.html_top,
            title=Path(args.cloud).name), f"taskgrasp plan: {title}"), ".html")
    print(f"plan {args.cloud}: {len(cloud)} points, gripper {planner.gripper.name}, voxel {st['voxel']:g} m, "
          f"bins {st['bin_deg']:g} deg, backend {st['backend']}: {st['orientations_searched']} orientations "
          f"searched per type, {st['orientations_kept']} kept, {st['correlations']} correlations; "
          f"grasps: {counts}; table {plan.table.source}; {st['timing_s']['total']:.3f} s -> {args.out}")
    return 0


def _cmd_model(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    scene = Scene.load(args.scene, config)
    modeller = ObjectModeller(scene, config, omega=args.omega, selector=args.selector,
                              registration=args.registration, pose_error=args.pose_error, seed=args.seed,
                              localise={"auto": None, "on": True, "off": False}[args.localisation])
    result = modeller.run(max_views=args.max_views, progress=_progress())
    doc = result.to_dict()
    doc.update({"scene": scene.name, "omega": modeller.omega, "selector": modeller.selector,
                "registration": modeller.registration, "seed": args.seed, "localised": modeller.localises,
                "pose_error": {"max_m": args.pose_error[0], "max_deg": args.pose_error[1]}})
    with Outputs() as out:
        if result.model is not None:
            result.model.write(out.stage(args.out / "model.ply"))
        write_json(out.stage(args.out / "model.json"), doc)
        _picture(out, args.png, lambda png: plot_model_png(
            png, modeller, f"{scene.name}: {len(result.views)} views, coverage {result.coverage:.2f}"))
    acc, regs = result.accuracy, result.registration_counts()
    dist = "n/a" if acc is None or acc.p95_m is None else f"{100 * acc.p95_m:.2f} cm (median {100 * acc.median_m:.2f})"
    print(f"model {scene.name}: {len(result.views)} views, coverage {result.coverage:.3f}, distance to the true "
          f"surface p95 {dist}, registrations {regs['registrations']} (failed {regs['failed']}, dropped "
          f"{regs['dropped']}), localised {'yes' if modeller.localises else 'no'}, terminated {result.terminated}, "
          f"views to 90 % {result.views_to_90}, to 95 % {result.views_to_95} -> {args.out}/model.ply, model.json")
    return 0


def _cmd_mission(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    types = None
    if args.grasp_types is not None:
        types = [t for part in args.grasp_types for t in part]
    mission = simulated_mission(args.scene, config, task=args.task, grasp_types=types, base_error=args.base_error,
                                seed=args.seed, target=args.object)
    result = mission.run(progress=_progress())
    with Outputs() as out:
        result.write_json(out.stage(args.out / "mission.json"))
        write_report(result, out.stage(args.out / "report.html"), mission.config)
    print(f"mission {mission.scene.name} (seed {args.seed}): {'success' if result.success else 'FAILED'}: "
          f"{result.reason}; {result.nbv_scans} NBV scans, grasp {result.grasp_type}, lift {result.lift_m:.3f} m, "
          f"run {result.total_run_s:.0f} s (motion {result.motion_execution_s:.0f} s, planning "
          f"{result.planning_s:.2f} s) -> {args.out}/mission.json, {args.out}/report.html")
    return 0 if result.success else 1


def _cloud_pose(args: argparse.Namespace) -> Any:
    """T_W_C of ``--cloud-pose`` (None when not given): grasps planned on a raw cloud are in its frame."""
    return None if args.cloud_pose is None else load_cloud_pose(args.cloud_pose)


_CLOUD_POSE_HELP = ("pose in W of the cloud the grasps were planned on (grasps file with a 'frame' record): "
                    "'world' (a cloud in W), raw-scan's --pose-out JSON, or a 4x4 T_W_C (JSON or text)")


def _cmd_trial(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    scene = Scene.load(args.scene, config)
    # nothing to try: an error, as in reach; grasps planned on a raw cloud mapped into W
    grasps = load_grasps_in_world(args.grasps, _cloud_pose(args), allow_empty=False)
    trial = GraspTrial(scene, args.gripper or config.grasp.gripper, config)
    check_types(grasps, trial.gripper.type_names, trial.gripper.name, f"grasps file '{args.grasps}'")
    if args.seed + min(len(grasps), args.top or len(grasps)) - 1 > SEED_MAX:
        raise _core.InvalidInputError(f"--seed {args.seed}: the trials' seeds SEED + k would pass {SEED_MAX}")
    chosen = top_grasps(grasps, args.top)
    for index, g in chosen:  # every chosen grasp before the first trial: no error after minutes of trials
        try:
            trial.check(g)
        except _core.InvalidInputError as exc:
            raise type(exc)(f"grasps file '{args.grasps}': grasps[{index}]: {exc}") from None
    out = run_trials(trial, chosen, seed=args.seed, pose_error=args.pose_error, progress=_progress(),
                     target=args.object)
    out.update({"scene": scene.name, "grasps_file": str(args.grasps), "grasps_in_file": len(grasps),
                "top": args.top, "seed": args.seed,
                "pose_error": {"position_m": args.pose_error[0], "orientation_deg": args.pose_error[1]}})
    with Outputs() as outputs:
        write_json(outputs.stage(args.out), out)
        _picture(outputs, args.png, lambda png: plot_trials_png(
            png, out, f"{scene.name}: {out['summary']['successes']}/{out['summary']['trials']} lifted"))
    s = out["summary"]
    lo, hi = s["wilson_95"]
    rate = "n/a" if s["success_rate"] is None else f"{s['success_rate']:.2f}"
    fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items() if v) or "none"
    print(f"trial {scene.name}: {s['successes']}/{s['trials']} lifted (rate {rate}, Wilson 95 % "
          f"[{lo:.2f}, {hi:.2f}]), {s['pushed']} pushed; failures: {fails} -> {args.out}")
    return 0


def _cmd_reach(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    scene = Scene.load(args.scene, config)
    # an empty list is an error here: nothing to reach; grasps planned on a raw cloud mapped into W
    grasps = load_grasps_in_world(args.grasps, _cloud_pose(args), allow_empty=False)
    gripper = GripperModel.named(config.grasp.gripper)
    check_types(grasps, gripper.type_names, gripper.name, f"grasps file '{args.grasps}'")
    report = reach.reach_report(scene, grasps, reservoir=args.reservoir, seed=args.seed, samples=args.samples,
                                config=config)
    with Outputs() as out:
        write_json(out.stage(args.out), report)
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
    parser = OneLineParser(prog="taskgrasp", description=__doc__.split("\n")[0])
    parser.add_argument("--config", type=Path, default=None,
                        help="YAML file overlaid on defaults.yaml")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("scenes", help="list the preset scenes")
    p.add_argument("--json", action="store_true",
                   help="print each scene's objects (name, kind, T_W_O, dimensions) and table plane")
    p.set_defaults(func=_cmd_scenes)

    p = sub.add_parser("scan", help="one wrist-Hokuyo sweep of a scene, written as a PLY/PCD cloud")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path")
    p.add_argument("--seed", type=seed_arg, default=0, help="noise " + SEED_HELP)
    p.add_argument("--view", type=_parse_view, default=None, metavar="AZ_DEG,EL_DEG,DIST_M",
                   help="viewpoint around the object region (default: scan.view of the config)")
    p.add_argument("--views", type=count_arg(1, MAX_VIEWS, "--views", "8 azimuths x 8 seeds"), default=1, metavar="N",
                   help="merge N sweeps, the view's azimuth stepping 45 deg each (exact poses)")
    p.add_argument("--crop", action="store_true",
                   help="write only the points in the object region O (objects and the table top around them)")
    p.add_argument("--out", required=True, type=Path, help="output .ply or .pcd (world frame, normals)")
    p.add_argument("--png", type=png_arg, default=None, help="also write a picture of the cloud")
    p.set_defaults(func=_cmd_scan)

    p = sub.add_parser("scene-export", help="write the scene's true meshes (world frame)")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path")
    p.add_argument("--out", required=True, type=Path, help="output .ply, .obj or .stl")
    p.set_defaults(func=_cmd_scene_export)

    p = sub.add_parser("plan", help="grasp poses for every grasp type on a point cloud (chapter 4)")
    p.add_argument("cloud", type=Path, help="input .ply or .pcd: a model with normals in W, or a raw sensor cloud "
                                            "(docs/raw_clouds.md)")
    p.add_argument("--gripper", default=None, help="sdh, parallel or a gripper YAML file (default grasp.gripper)")
    p.add_argument("--types", type=names_arg("--types"), default=None,
                   help="comma-separated grasp types (default: all of the gripper's but its on_request ones, "
                        "e.g. the SDH's two_finger)")
    p.add_argument("--task", choices=["handover", "secure", "none"], default=None,
                   help="rank the grasps for this task (4.6.6); default grasp.task")
    p.add_argument("--voxel", type=finite_arg("--voxel", 1e-4, 1.0), default=None, metavar="M", help="voxel size V_res in m")
    p.add_argument("--bin-deg", type=finite_arg("--bin-deg", 1e-3, 90.0), default=None, metavar="D",
                   help="histogram bin and orientation step in degrees (must divide 180)")
    p.add_argument("--backend", choices=["auto", "fft", "sparse"], default=None,
                   help="correlation backend (same candidates either way)")
    p.add_argument("--table", default=None, metavar="auto|none|HEIGHT_M",
                   help="table plane: segmented from the cloud, none, or a height (default grasp.table)")
    p.add_argument("--out", required=True, type=Path, help="output grasps.json")
    p.add_argument("--png", type=png_arg, default=None, help="also write a picture of the grasps")
    p.add_argument("--html", type=html_arg, default=None,
                   help="also write an interactive 3-D page of the cloud and the grasps (self-contained)")
    p.add_argument("--html-top", type=int, default=20, metavar="K",
                   help="grasps drawn as hands on the page (the rest as dots; default 20)")
    add_raw_plan_arguments(p)
    p.set_defaults(func=_cmd_plan)

    p = sub.add_parser("model", help="model the objects with the next-best-view loop (chapter 3)")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path")
    p.add_argument("--omega", type=float, default=None, help="desired frontier share (default nbv.omega)")
    p.add_argument("--selector", choices=["cr", "random", "frontier"], default=None,
                   help="next-view rule: composite rank, or a baseline")
    p.add_argument("--registration", choices=["gicp6p", "gicp3p", "none"], default="gicp6p",
                   help="scan registration (3.5); none merges scans at the believed poses")
    p.add_argument("--pose-error", type=error_pair_arg("--pose-error", MAX_ERROR_M, MAX_ERROR_DEG),
                   default=(0.0, 0.0), metavar="M,DEG",
                   help="simulated base-pose error: max offset (m) and yaw (deg)")
    p.add_argument("--max-views", type=count_arg(1, MAX_MODEL_VIEWS, "--max-views"), default=10, help="stop after this many scans")
    p.add_argument("--localisation", choices=["auto", "on", "off"], default="auto",
                   help="localise the base against the room map W at every view, as the mission does (auto: "
                        "when localisation.enabled and there is a pose error)")
    p.add_argument("--seed", type=seed_arg, default=0, help=SEED_HELP)
    p.add_argument("--out", required=True, type=Path, help="output directory (model.ply, model.json)")
    p.add_argument("--png", type=png_arg, default=None, help="also write the views (coloured by rank) and the model")
    p.set_defaults(func=_cmd_model)

    p = sub.add_parser("reach", help="rank grasping base poses for planned grasps (2.9.2, 3.6.1)")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path")
    p.add_argument("--grasps", required=True, type=Path, help="grasps.json from taskgrasp plan")
    p.add_argument("--reservoir", type=count_arg(0, MAX_RESERVOIR, "--reservoir"), default=None, metavar="N",
                   help="pre-grasp clones kept by reservoir sampling (default planning.reservoir.keep; 0: off)")
    p.add_argument("--samples", type=count_arg(1, MAX_BASE_SAMPLES, "--samples"), default=None, metavar="N",
                   help="base poses sampled in the annulus (default planning.grasp_base.samples)")
    p.add_argument("--seed", type=seed_arg, default=0, help=SEED_HELP)
    p.add_argument("--cloud-pose", default=None, metavar="FILE|world", help=_CLOUD_POSE_HELP)
    p.add_argument("--out", required=True, type=Path, help="output reach.json")
    p.set_defaults(func=_cmd_reach)

    p = sub.add_parser("mission", help="the autonomous mission in simulation: map, model, pick, lift (chapter 2)")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path")
    p.add_argument("--task", default=None, help="handover or secure (default mission.task)")
    p.add_argument("--grasp-types", nargs="+", type=names_arg("--grasp-types"), default=None, metavar="TYPE",
                   help="grasp types the mission may use (names or a comma-separated list; default all)")
    p.add_argument("--base-error", type=error_pair_arg("--base-error", MAX_ERROR_M, MAX_ERROR_DEG), default=None, metavar="M,DEG",
                   help="bound of the base's error after every move (default mission.base_error)")
    p.add_argument("--seed", type=seed_arg, default=0, help=SEED_HELP)
    p.add_argument("--object", default=None, help="the object of interest (default: any object in the region O)")
    p.add_argument("--out", required=True, type=Path, help="output directory (mission.json, report.html)")
    p.set_defaults(func=_cmd_mission)

    p = sub.add_parser("trial", help="physics trials of planned grasps in MuJoCo: close, lift 10 cm, hold 2 s")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path (the scene the grasps were planned in)")
    p.add_argument("--grasps", required=True, type=Path, help="grasps.json written by taskgrasp plan")
    p.add_argument("--top", type=count_arg(1, MAX_TOP, "--top"), default=None, metavar="K",
                   help="run the best K grasps (by task rank when the grasps have one; default all)")
    p.add_argument("--pose-error", type=error_pair_arg("--pose-error", MAX_ERROR_M, MAX_ERROR_DEG),
                   default=(0.0, 0.0), metavar="M,DEG",
                   help="add a grasp-pose error: this offset (m) in a random direction and rotation (deg)")
    p.add_argument("--seed", type=seed_arg, default=0, help="seed of the k-th trial is SEED + k; " + SEED_HELP)
    p.add_argument("--object", default=None, help="the object to grasp (default: nearest each grasp centre)")
    p.add_argument("--gripper", default=None, help="gripper of the grasps (default grasp.gripper)")
    p.add_argument("--cloud-pose", default=None, metavar="FILE|world", help=_CLOUD_POSE_HELP)
    p.add_argument("--out", required=True, type=Path, help="output trials.json")
    p.add_argument("--png", type=png_arg, default=None, help="also write a summary plot")
    p.set_defaults(func=_cmd_trial)

    add_lidar_parser(sub)
    add_raw_scan_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        _check_outputs(args)
        return int(args.func(args))
    except _core.TaskgraspError as exc:
        return _error(args.command, str(exc))
    # The last line of the boundary: a file operation or an allocation that no reader above
    # turned into a typed error still ends in one line and status 2, not a traceback.
    except OSError as exc:
        return _error(args.command, f"{exc.strerror or exc}" + (f": '{exc.filename}'" if exc.filename else ""))
    except MemoryError:
        return _error(args.command, "out of memory: the input asks for more than this machine has")
    except RecursionError:
        return _error(args.command, "the input is nested too deeply")


def _progress() -> bool:
    """Progress bars only on a terminal: in a log or a pipe they are lines before the result
    (or before the one error line)."""
    return sys.stderr.isatty()


def _check_outputs(args: argparse.Namespace) -> None:
    """Before any work: each output can be written (a folder for model and mission, a file
    otherwise); the writes themselves are staged and renamed at the end (Outputs)."""
    out = getattr(args, "out", None)
    if out is not None and args.command in ("model", "mission"):
        check_output_dir(out, create=False)
    elif out is not None:
        check_output_path(out, create=False)
    if getattr(args, "png", None) is not None:
        check_output_path(args.png, create=False)


def _error(command: str, message: str) -> int:
    print(f"taskgrasp {command}: error: {' '.join(message.split())}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
