"""The ``taskgrasp`` command line. Every command that takes ``--scene`` accepts a preset name
or a scene YAML path. Errors are reported in one line on stderr with exit status 2."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from taskgrasp import _core
from taskgrasp.config import load_config

__all__ = ["main"]


def _parse_view(text: str) -> tuple[float, float, float]:
    try:
        az, el, dist = (float(v) for v in text.split(","))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(
            f"--view takes AZ_DEG,EL_DEG,DIST_M (three numbers), got {text!r}") from exc
    return az, el, dist


def _cmd_scenes(args: argparse.Namespace) -> int:
    from taskgrasp.sim import Scene, preset_names

    names = preset_names()
    if not args.json:
        print("\n".join(names))
        return 0
    config = load_config(args.config)
    print(json.dumps({"scenes": [Scene.preset(n, config).to_dict() for n in names]}, indent=2))
    return 0


def _cmd_scan(args: argparse.Namespace) -> int:
    from taskgrasp.sim import Scene

    config = load_config(args.config)
    scene = Scene.load(args.scene, config)
    view = args.view or config.scan_view
    scan = scene.scan(view=view, seed=args.seed)
    if len(scan) == 0:
        raise _core.InvalidInputError(f"the scan from view {view} saw nothing; choose another view")
    est = scan.estimate_normals()
    est.cloud.write(args.out)
    element_kind = {e.id: e.kind for e in scene.elements}
    kinds = [element_kind[i] for i in scan.element_ids]
    on_objects = sum(k == "object" for k in kinds)
    st = scan.stats
    print(f"scan {scene.name} view az={view[0]:g} el={view[1]:g} d={view[2]:g} m seed={args.seed}: "
          f"{st['rays']} rays, {st['returns']} returns ({on_objects} on objects), "
          f"{st['no_hit']} no hit, {st['grazing']} grazing, {st['out_of_range']} out of range, "
          f"{est.dropped} without normal; {len(est.cloud)} points with normals -> {args.out} "
          f"({scan.duration_s:.1f} s sweep)")
    if args.png:
        from taskgrasp.viz import plot_scan_png

        T_region, size = scene.object_region
        idx = est.kept_indices
        plot_scan_png(args.png, est.cloud.points, [kinds[i] for i in idx], T_region[:3, 3], size,
                      scan.sensor_poses[len(scan.sensor_poses) // 2, :3, 3], scene.name,
                      normals_W=est.cloud.normals)
        print(f"picture -> {args.png}")
    return 0


def _cmd_scene_export(args: argparse.Namespace) -> int:
    from taskgrasp.sim import Scene

    scene = Scene.load(args.scene, load_config(args.config))
    scene.export_meshes(args.out)
    print(f"scene {scene.name}: {len(scene.elements)} elements -> {args.out}")
    return 0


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
    p.add_argument("--out", required=True, type=Path, help="output .ply or .pcd (world frame, normals)")
    p.add_argument("--png", type=Path, default=None, help="also write a picture of the cloud")
    p.set_defaults(func=_cmd_scan)

    p = sub.add_parser("scene-export", help="write the scene's true meshes (world frame)")
    p.add_argument("--scene", required=True, help="preset name or scene YAML path")
    p.add_argument("--out", required=True, type=Path, help="output .ply, .obj or .stl")
    p.set_defaults(func=_cmd_scene_export)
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
