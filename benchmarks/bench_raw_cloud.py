"""Raw-cloud planning benchmark (issue 20): ``plan_cloud`` on a 640 x 480 organised depth-camera
cloud (float32, NaN, camera frame, no normals) as ``taskgrasp plan scan.pcd`` runs it: NaN drop,
downsampling, supporting plane, Euclidean clustering, normals of the object, symmetry
completion and the grasp planner (default settings). Five library objects, one view each at
0.8 m, median of the repetitions, on the given thread count (target: < 1 s on 2 threads).

Writes benchmarks/results/bench_raw_cloud.json; docs/raw_clouds.md quotes it. Reports; never
asserts a timing.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
from tqdm import tqdm

ROOT = Path(__file__).resolve().parent.parent
OBJECTS = ("tin_can", "box", "mustard_bottle", "cracker_box", "spray_bottle")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/bench_raw_cloud.json")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repetitions", type=int, default=3)
    args = parser.parse_args()
    os.environ["TASKGRASP_THREADS"] = str(args.threads)  # before the extension reads it

    from taskgrasp.config import load_config
    from taskgrasp.grasp import GraspPlanner
    from taskgrasp.grasp.completion import complete_by_symmetry
    from taskgrasp.raw_cloud import RawCloud, prepare
    from taskgrasp.sim import Scene
    from taskgrasp.sim.depth_camera import depth_view

    config = load_config(overrides={"threads": args.threads})
    planner = GraspPlanner(config=config)
    rows = []
    for name in tqdm(OBJECTS, desc="objects", unit="object"):
        view = depth_view(Scene.preset(name), view=(0.0, 35.0, 0.8), config=config)
        raw = RawCloud.from_any(view.points.astype(np.float32).reshape(view.height, view.width, 3))
        times: dict[str, list[float]] = {"prepare": [], "completion": [], "planner": [], "total": []}
        grasps = 0
        for _ in range(args.repetitions):
            t0 = time.perf_counter()
            prep = prepare(raw, config=config, threads=args.threads)
            t1 = time.perf_counter()
            comp = complete_by_symmetry(prep.objects[0].cloud, prep.to_P(prep.observed_C),
                                        prep.to_P(prep.viewpoint_C[None])[0], config)
            t2 = time.perf_counter()
            plan = planner.plan(comp.cloud, table=tuple(prep.plane_P), threads=args.threads)
            t3 = time.perf_counter()
            for k, v in zip(times, (t1 - t0, t2 - t1, t3 - t2, t3 - t0)):
                times[k].append(v)
            grasps = len(plan.grasps)
        rows.append({"object": name, "points": len(raw), "valid": int(view.valid.sum()),
                     "object_points": prep.objects[0].points, "grasps": grasps,
                     "median_s": {k: statistics.median(v) for k, v in times.items()}})
        print(f"{name}: " + ", ".join(f"{k} {statistics.median(v):.3f} s" for k, v in times.items()))
    result = {"benchmark": "raw_cloud_640x480", "threads": args.threads, "repetitions": args.repetitions,
              "date": f"{datetime.now(timezone.utc):%Y-%m-%d}", "machine": platform.machine(),
              "cpus": os.cpu_count(), "rows": rows,
              "median_total_s": statistics.median(r["median_s"]["total"] for r in rows),
              "max_total_s": max(r["median_s"]["total"] for r in rows)}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1))
    print(f"median total {result['median_total_s']:.3f} s, max {result['max_total_s']:.3f} s -> {args.out}")


if __name__ == "__main__":
    main()
