"""Physics-trial benchmark: trials per second in MuJoCo (issue 6).

For a few scenes (one convex piece, a 96-vertex cylinder, multi-piece composites, a two-object
scene) and grasp types, times ``GraspTrial.run`` on a side grasp at the object's centre
(approach along +x from the robot, closing along y) with a 5 mm / 2 deg pose error drawn per
seed; reports the wall time per trial, trials/s, simulated seconds per wall second (the
real-time factor) and MuJoCo steps/s, plus the model build time. One trial runs on one core
(MuJoCo's step is serial); independent trials scale across processes.

Writes benchmarks/results/bench_physics.json and docs/physics_benchmarks.md. Reports; never
asserts a timing.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import taskgrasp as tg
from taskgrasp.physics import GraspTrial
from tqdm import tqdm

ROOT = Path(__file__).resolve().parent.parent
CASES = [  # (scene, object, grasp type)
    ("box", "box", "lateral"),
    ("tin_can", "tin_can", "lateral"),
    ("tin_can", "tin_can", "power"),
    ("spray_bottle", "spray_bottle", "lateral"),
    ("drill", "drill", "lateral"),
    ("tin_can_drill", "tin_can", "tripodal"),
]


def side_grasp(scene: tg.Scene, name: str, grasp_type: str) -> dict:
    o = scene.element(name)
    center = o.T_W_O[:3, 3] + o.T_W_O[:3, :3] @ np.array([0.0, 0.0, o.dimensions[2] / 2])
    z, y = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = np.cross(y, z), y, z, center
    Tp = T.copy()
    Tp[:3, 3] -= 0.10 * z
    return {"type": grasp_type, "T_W_Gf": T, "T_W_Gp": Tp}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/bench_physics.json")
    parser.add_argument("--doc", type=Path, default=ROOT / "docs/physics_benchmarks.md")
    parser.add_argument("--trials", type=int, default=10, help="trials per case (seeds 0..N-1)")
    args = parser.parse_args(argv)
    cfg = tg.default_config().physics
    GraspTrial(tg.Scene.preset("box"), "sdh")  # warm-up: MuJoCo's first compile is slower
    rows = []
    for scene_name, obj, grasp_type in tqdm(CASES, desc="physics cases", unit="case"):
        scene = tg.Scene.preset(scene_name)
        t0 = time.perf_counter()
        trial = GraspTrial(scene, "sdh")
        build_s = time.perf_counter() - t0
        grasp = side_grasp(scene, obj, grasp_type)
        walls, sims, successes = [], [], 0
        for seed in range(args.trials):
            t0 = time.perf_counter()
            r = trial.run(grasp, seed=seed, pose_error=(0.005, 2.0), target=obj)
            walls.append(time.perf_counter() - t0)
            sims.append(r.sim_time_s)
            successes += r.success
        wall = statistics.median(walls)
        rows.append(
            {
                "scene": scene_name,
                "object": obj,
                "type": grasp_type,
                "geoms": int(trial.physics.model.ngeom),
                "mesh_vertices": int(trial.physics.model.nmeshvert),
                "build_s": build_s,
                "trials": args.trials,
                "successes": successes,
                "median_trial_s": wall,
                "trials_per_s": 1.0 / wall,
                "realtime_factor": statistics.median(s / w for s, w in zip(sims, walls)),
                "steps_per_s": statistics.median(s / cfg.timestep / w for s, w in zip(sims, walls)),
            }
        )
    machine = {
        "cpus": __import__("os").cpu_count(),
        "machine": platform.machine(),
        "python": platform.python_version(),
        "mujoco": __import__("mujoco").__version__,
    }
    doc = {
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "machine": machine,
        "timestep_s": cfg.timestep,
        "pose_error": [0.005, 2.0],
        "cases": rows,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(doc, indent=1))
    lines = [
        "# Physics-trial benchmark",
        "",
        f"Measured {doc['date'][:10]} on {machine['cpus']} CPUs ({machine['machine']}), MuJoCo "
        f"{machine['mujoco']}, timestep {cfg.timestep * 1000:g} ms, one trial = settle, approach, close, lift "
        "10 cm, hold 2 s (5.8 s simulated). Median of "
        f"{args.trials} trials per case (5 mm / 2 deg pose error, seeds 0..{args.trials - 1}); one core per "
        "trial. Regenerate with `make bench` (or `python benchmarks/bench_physics.py`); raw JSON in "
        "`benchmarks/results/bench_physics.json`. Reports only; nothing asserts a timing.",
        "",
        "| scene | object | type | geoms | mesh vertices | build (s) | trial (s) | trials/s | real-time factor | steps/s | lifted |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(
            f"| {r['scene']} | {r['object']} | {r['type']} | {r['geoms']} | {r['mesh_vertices']} | "
            f"{r['build_s']:.2f} | {r['median_trial_s']:.3f} | {r['trials_per_s']:.1f} | "
            f"{r['realtime_factor']:.0f}x | {r['steps_per_s']:,.0f} | {r['successes']}/{r['trials']} |"
        )
    lines.append("")
    args.doc.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
