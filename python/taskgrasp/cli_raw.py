"""Raw sensor clouds on the command line (docs/raw_clouds.md): ``taskgrasp plan`` on a cloud as a
sensor wrote it (``plan_raw``, called by cli.py's plan command), and ``taskgrasp raw-scan``,
which writes such clouds from the simulator (a depth camera's organised PCD, a Velodyne's sparse
one) with the sensor's true pose beside them."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, Callable

import numpy as np

from taskgrasp.cli_common import SEED_HELP, seed_arg, write_json
from taskgrasp.config import Config, load_config
from taskgrasp.errors import InvalidInputError
from taskgrasp.grasp import GraspPlanner
from taskgrasp.grasp.plan_raw import RawPlan, plan_cloud
from taskgrasp.outputs import Outputs
from taskgrasp.raw_cloud import ObjectChoice, RawCloud, load_frame, parse_vector
from taskgrasp.sim import Scene
from taskgrasp.sim.depth_camera import depth_view, velodyne_cloud

__all__ = ["add_raw_plan_arguments", "wants_raw", "plan_raw", "add_raw_scan_parser"]


def add_raw_plan_arguments(p: argparse.ArgumentParser) -> None:
    """The plan command's options for raw clouds."""
    p.add_argument("--viewpoint", default=None, metavar="X,Y,Z",
                   help="sensor origin in the cloud's frame, m (default: the PCD VIEWPOINT, else the origin)")
    p.add_argument("--up", default=None, metavar="X,Y,Z",
                   help="gravity up in the cloud's frame (default: found from the supporting plane)")
    p.add_argument("--frame", type=Path, default=None, metavar="FILE",
                   help="4x4 transform T_F_C (JSON or text) into a frame F whose z is up")
    p.add_argument("--object", choices=[c.value for c in ObjectChoice], default=None,
                   help="which object cluster to plan for (default largest)")
    p.add_argument("--completion", choices=["symmetry", "none"], default=None,
                   help="one-view completion by a symmetry plane (default perception.raw_cloud.completion)")
    p.add_argument("--physics-check", type=int, default=None, metavar="K",
                   help="run the top K grasps in MuJoCo on the hull of their object's points and put those "
                        "that lift it first (docs/grasp.md \"Physics on the reconstruction\"; about 0.1 s a grasp)")
    p.add_argument("--raw", choices=["auto", "on", "off"], default="auto",
                   help="raw-cloud preprocessing: auto (when the cloud lacks normals, holds NaN, is organised, "
                        "a raw option is given, or its grids exceed the memory bound), on, off")


def wants_raw(args: argparse.Namespace, raw: RawCloud) -> bool:
    """Whether ``plan`` takes the raw path (``--raw`` rules; the grid-bound fallback is the caller's)."""
    if args.raw != "auto":
        return args.raw == "on"
    given = any(getattr(args, k) is not None for k in ("viewpoint", "up", "frame", "object", "completion",
                                                         "physics_check"))
    finite = bool(np.all(np.isfinite(raw.points)))
    return given or raw.normals is None or not finite or raw.height > 1


def plan_raw(args: argparse.Namespace, planner: GraspPlanner, config: Config, task: Any,
             picture: Callable[[Outputs, Path | None, Callable[[Path], None]], None]) -> int:
    """``taskgrasp plan`` on a raw cloud: grasps in the cloud's frame with the planner frame."""
    from taskgrasp.viz import plot_grasps_png  # deferred: matplotlib only for --png

    vp = None if args.viewpoint is None else parse_vector(args.viewpoint, "--viewpoint")
    up = None if args.up is None else parse_vector(args.up, "--up", unit=True)
    T_F_C = None if args.frame is None else load_frame(args.frame)
    if args.physics_check is not None and args.physics_check < 0:
        raise InvalidInputError(f"--physics-check must be >= 0, got {args.physics_check}")
    raw = RawCloud.read(args.cloud)
    result: RawPlan = plan_cloud(raw, planner, viewpoint=vp, up=up, T_F_C=T_F_C, object=args.object or "largest",
                                 completion=args.completion, types=args.types, task=task, config=config)
    if args.physics_check:
        from taskgrasp.physics import check_raw_plan  # deferred: MuJoCo only for --physics-check

        result = check_raw_plan(result, args.physics_check, config=config)
    checked = ("" if result.physics_check is None else
               f"; physics check: {sum(v is True for v in result.physics_check)} of "
               f"{sum(v is not None for v in result.physics_check)} lifted the hull, those first")
    prep = result.prepared
    st = prep.stats
    counts = ", ".join(f"{k} {v}" for k, v in result.counts.items())
    # The picture in the planner frame P (z up, table at 0): a camera frame's y-down view reads badly.
    pts_P = np.vstack([o.cloud.points for o in prep.objects])
    grasps_P = [g for p in result.plans for g in p.grasps]
    title = f"{Path(args.cloud).name}: {counts} (task {result.plans[0].task or 'none'}; planner frame P)"
    with Outputs() as out:
        result.to_json(out.stage(args.out))
        picture(out, args.png, lambda png: plot_grasps_png(png, pts_P, grasps_P, title,
                                                           silhouettes=planner.gripper.silhouettes()))
    total = sum(p.stats["timing_s"]["total"] for p in result.plans)
    print(f"plan {args.cloud}: raw cloud of {st['input_points']} points ({st['width']} x {st['height']}, "
          f"{st['dtype']}), {st['non_finite_dropped']} without a return dropped; normals {st['normals_source']}, "
          f"viewpoint {st['viewpoint_source']}; supporting plane of {st['plane_inliers']} points (up from "
          f"{st['up_source']}); {st['clusters']} object clusters, planned {len(prep.objects)} ({st['object_choice']}): "
          f"grasps: {counts}{checked}; {total:.3f} s planning -> {args.out} (grasps in the cloud's frame, "
          "T_cloud_planner beside them)")
    return 0


def _parse_view(text: str) -> tuple[float, float, float]:
    try:
        az, el, dist = (float(v) for v in text.split(","))
    except ValueError:
        raise InvalidInputError(f"--view takes AZ_DEG,EL_DEG,DIST_M (three numbers), got {text!r}") from None
    if not (np.isfinite([az, el, dist]).all() and -90 < el < 90 and 0.05 <= dist <= 10):
        raise InvalidInputError(f"--view: elevation in (-90, 90) deg, distance in [0.05, 10] m, got {text!r}")
    return az, el, dist


def _cmd_raw_scan(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    scene = Scene.load(args.scene, config)
    if args.out.suffix.lower() != ".pcd":
        raise InvalidInputError(f"raw-scan writes a .pcd (organised, NaN kept), got {args.out}")
    if args.sensor == "depth":
        view = _parse_view(args.view)
        cloud = depth_view(scene, view=view, seed=args.seed, config=config)
        what = f"depth camera {cloud.width} x {cloud.height} at az={view[0]:g} el={view[1]:g} d={view[2]:g} m"
    else:
        T = np.eye(4)
        T[:3, 3] = [0.0, 0.0, config.sensors.velodyne.mast_height]  # the mast at the robot's start pose
        cloud = velodyne_cloud(scene, T, seed=args.seed)
        what = f"Velodyne turn from the mast at (0, 0, {config.sensors.velodyne.mast_height:g}) m"
    with Outputs() as out:
        cloud.write_pcd(out.stage(args.out, (".pcd",)), frame=args.frame, float32=not args.float64)
        if args.pose_out is not None:
            doc = {"T_W_S": cloud.T_W_S.tolist(), "frame": args.frame, "scene": scene.name,
                   "width": cloud.width, "height": cloud.height}
            if hasattr(cloud, "K") and cloud.K is not None:
                doc["K"] = cloud.K.tolist()
            write_json(out.stage(args.pose_out, (".json",)), doc)
    valid = int(cloud.valid.sum())
    print(f"raw-scan {scene.name}: {what}: {valid} returns, {len(cloud.points) - valid} without (NaN), "
          f"{args.frame} frame -> {args.out}")
    return 0


def add_raw_scan_parser(sub: argparse._SubParsersAction) -> None:
    """Adds ``raw-scan`` to the CLI's subcommands."""
    p = sub.add_parser("raw-scan", help="a simulated sensor's cloud as it writes it: organised depth-camera or "
                                        "sparse Velodyne PCD, NaN for no return, no normals")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path")
    p.add_argument("--sensor", choices=["depth", "velodyne"], default="depth",
                   help="depth camera (sensors.depth_camera) or the mast Velodyne")
    p.add_argument("--view", default="0,35,0.8", metavar="AZ_DEG,EL_DEG,DIST_M",
                   help="depth camera: position around the object region, looking at it (default 0,35,0.8)")
    p.add_argument("--frame", choices=["sensor", "world"], default="sensor",
                   help="points in the sensor frame (camera: z forward, y down) or in W, VIEWPOINT the sensor pose")
    p.add_argument("--float64", action="store_true", help="write float64 coordinates (default float32)")
    p.add_argument("--seed", type=seed_arg, default=0, help="noise " + SEED_HELP)
    p.add_argument("--out", required=True, type=Path, help="output .pcd")
    p.add_argument("--pose-out", type=Path, default=None, help="also write the sensor's true pose T_W_S (JSON)")
    p.set_defaults(func=_cmd_raw_scan)

