"""GICP side by side on the same scan pairs: taskgrasp GICP_3P / GICP_6P, PCL's GICP (through
bench_registration), Open3D's GICP and small_gicp (issue 19, docs/registration.md).

Pairs: two simulated wrist-Hokuyo sweeps of a library object on the table (azimuth 180 and
225 deg, elevation 30 deg, 1.2 m, the simulator's 1 cm range noise), cropped to a 1 m cube
around the object and prepared by the appendix-B pipeline (~10k points each); the second scan
is moved by a known offset about the object's centre (5 cm / 10 deg and 2 cm / 3 deg, axis
tilted out of the vertical). Every method gets the prepared points (its own covariances and
k-d trees are built inside the timed call: that is what one registration of a new scan costs),
the identity as initial guess, 12.5 cm correspondence distance and at most 200 iterations; the
other stopping rules are each library's own (taskgrasp: appendix B). Accuracy is the error of
the estimate at the object's centre (mm) and its rotation error (deg) against the known offset.

Each thread count runs in its own process (OMP_NUM_THREADS / TASKGRASP_THREADS set before
Open3D loads). Writes benchmarks/results/bench_registration_peers.json and the table in
docs/registration.md's format to stdout. Needs the ``bench`` extra (``pip install -e .[bench]``:
small-gicp, open3d); a missing peer is reported as skipped. Reports; never asserts a timing.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OBJECTS = ("box", "tin_can", "drill", "cracker_box", "mustard_bottle")
OFFSETS = ((0.05, 10.0), (0.02, 3.0))   # (m, deg) about the object's centre
D_MAX, MAX_ITERATIONS = 0.125, 200


def make_pairs(objects=OBJECTS, offsets=OFFSETS) -> list[dict]:
    """The scan pairs (numpy arrays), the ideal T_target_source and the object centre (W, m)."""
    import taskgrasp as tg
    from taskgrasp.registration import prepare_scan

    pairs = []
    for name in objects:
        scene = tg.Scene.preset(name)
        o = scene.objects[0]
        centre = o.T_W_O[:3, 3] + o.T_W_O[:3, :3] @ np.array([0.0, 0.0, o.dimensions[2] / 2])
        scans = []
        for az, seed in ((180.0, 1), (225.0, 2)):
            T_W_E = tg.geometry.view_pose_around(centre, az, 30.0, 1.2)
            pts = scene.scan(T_W_E=T_W_E, seed=seed).points_W
            pts = pts[np.all(np.abs(pts - centre) <= 0.5, axis=1)]
            scans.append(prepare_scan(tg.PointCloud(pts), T_W_E[:3, 3]).cloud)
        for off, deg in offsets:
            axis = np.array([0.3, -0.2, 1.0]) / np.linalg.norm([0.3, -0.2, 1.0])
            a = np.radians(deg)
            K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            R = np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K
            T = np.eye(4)
            T[:3, :3] = R
            T[:3, 3] = centre - R @ centre + off * np.array([1.0, -1.0, 0.5]) / 1.5
            src = scans[1].transformed(T)
            pairs.append({"name": f"{name} {100 * off:.0f}cm/{deg:.0f}deg", "source": src, "target": scans[0],
                          "T_off": T, "centre": centre})
    return pairs


def errors(T_est: np.ndarray, pair: dict) -> tuple[float, float]:
    E = T_est @ pair["T_off"]
    c = pair["centre"]
    err = float(np.linalg.norm(E[:3, :3] @ c + E[:3, 3] - c))
    rot = float(np.degrees(np.arccos(np.clip((np.trace(E[:3, :3]) - 1) / 2, -1.0, 1.0))))
    return 1e3 * err, rot


def _timed(fn, reps: int):
    times, out = [], None
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times), out


def run_methods(pairs: list[dict], threads: int, reps: int) -> list[dict]:
    from taskgrasp import registration
    from taskgrasp.registration import register_scans

    GicpTarget = getattr(registration, "GicpTarget", None)  # None on builds before issue 19

    try:
        import small_gicp
    except ImportError:
        small_gicp = None
    try:
        import open3d as o3d
    except ImportError:
        o3d = None
    rows = []
    params = {"max_correspondence_distance": D_MAX, "max_iterations": MAX_ITERATIONS}
    for pair in pairs:
        src, tgt = pair["source"], pair["target"]

        def add(method, ms, T, iterations=None, note=""):
            err, rot = errors(T, pair)
            rows.append({"pair": pair["name"], "method": method, "threads": threads, "ms": ms, "err_mm": err,
                         "rot_deg": rot, "iterations": iterations, "points": [len(src), len(tgt)], "note": note})

        for method in ("gicp3p", "gicp6p"):
            ms, r = _timed(lambda m=method: register_scans(src, tgt, m, params=params, threads=threads), reps)
            add(f"taskgrasp {method}", ms, r.T_target_source, r.iterations)
        # The modelling loop's case: the model M is the target of every new scan, built once.
        if GicpTarget is not None:
            prepared = GicpTarget(tgt, params=params, threads=threads)
            ms, r = _timed(lambda: register_scans(src, prepared, "gicp6p", params=params, threads=threads), reps)
            add("taskgrasp gicp6p, target prepared", ms, r.T_target_source, r.iterations)
            # The faster variant: Mahalanobis matrices fixed per correspondence search (as PCL).
            fast = dict(params, mahalanobis_per_step=False)
            ms, r = _timed(lambda: register_scans(src, prepared, "gicp6p", params=fast, threads=threads), reps)
            add("taskgrasp gicp6p, target prepared, weights per search", ms, r.T_target_source, r.iterations)
        if small_gicp is not None:
            def sg():
                s = small_gicp.PointCloud(src.points)
                t = small_gicp.PointCloud(tgt.points)
                small_gicp.estimate_covariances(s, num_neighbors=20, num_threads=threads)
                small_gicp.estimate_covariances(t, num_neighbors=20, num_threads=threads)
                tree = small_gicp.KdTree(t, num_threads=threads)
                return small_gicp.align(t, s, tree, np.eye(4), registration_type="GICP",
                                        max_correspondence_distance=D_MAX, num_threads=threads,
                                        max_iterations=MAX_ITERATIONS)
            ms, r = _timed(sg, reps)
            add("small_gicp", ms, np.asarray(r.T_target_source), int(r.iterations))
        if o3d is not None:
            def o3d_gicp():
                s, t = src.to_open3d(), tgt.to_open3d()
                return o3d.pipelines.registration.registration_generalized_icp(
                    s, t, D_MAX, np.eye(4),
                    o3d.pipelines.registration.TransformationEstimationForGeneralizedICP(),
                    o3d.pipelines.registration.ICPConvergenceCriteria(max_iteration=MAX_ITERATIONS))
            ms, r = _timed(o3d_gicp, reps)
            add("open3d gicp", ms, np.asarray(r.transformation))
    return rows


def run_pcl(pairs: list[dict], threads: int, build: Path) -> list[dict]:
    """PCL's GICP through bench_registration on the same pairs (written as PCD files)."""
    program = build / "bench_registration"
    if not program.exists():
        return []
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        lines = []
        for k, pair in enumerate(pairs):
            pair["source"].write(Path(tmp) / f"s{k}.pcd")
            pair["target"].write(Path(tmp) / f"t{k}.pcd")
            lines.append(f"{k} {Path(tmp) / f's{k}.pcd'} {Path(tmp) / f't{k}.pcd'}")
        (Path(tmp) / "pairs.txt").write_text("\n".join(lines) + "\n")
        env = dict(os.environ, TASKGRASP_BENCH_PAIRS=str(Path(tmp) / "pairs.txt"), OMP_NUM_THREADS=str(threads),
                   TASKGRASP_THREADS=str(threads))
        out = subprocess.run([str(program), "--benchmark_filter=BM_PclGicpOnPair", "--benchmark_format=json"],
                             env=env, check=True, capture_output=True, text=True).stdout
    for b in json.loads(out)["benchmarks"]:
        k = int(b["name"].split("/")[1])
        T = np.array([b[f"T{i}"] for i in range(16)]).reshape(4, 4)
        err, rot = errors(T, pairs[k])
        rows.append({"pair": pairs[k]["name"], "method": "pcl gicp", "threads": threads, "ms": b["real_time"],
                     "err_mm": err, "rot_deg": rot, "iterations": int(b["iterations_done"]),
                     "points": [len(pairs[k]["source"]), len(pairs[k]["target"])], "note": ""})
    return rows


def worker(args) -> None:
    pairs = make_pairs(args.objects)
    threads = args.threads[0]
    rows = run_methods(pairs, threads, args.reps)
    rows += run_pcl(pairs, threads, Path(args.build))
    json.dump(rows, sys.stdout)


def table(rows: list[dict]) -> str:
    ref = {(r["pair"], r["threads"]): r["ms"] for r in rows if r["method"] == "small_gicp"}
    lines = ["| pair | method | threads | time (ms) | x small_gicp | err at centre (mm) | rot err (deg) | iterations |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        s = ref.get((r["pair"], r["threads"]))
        ratio = f"{r['ms'] / s:.2f}" if s else "-"
        it = "-" if r["iterations"] is None else str(r["iterations"])
        lines.append(f"| {r['pair']} | {r['method']} | {r['threads']} | {r['ms']:.1f} | {ratio} | {r['err_mm']:.1f} | "
                     f"{r['rot_deg']:.2f} | {it} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--reps", type=int, default=3, help="timed repetitions per method (median)")
    ap.add_argument("--objects", nargs="+", default=list(OBJECTS))
    ap.add_argument("--build", default=str(ROOT / "build" / "cmake"), help="where bench_registration is")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "bench_registration_peers.json"))
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(args)
        return
    from tqdm import tqdm

    rows = []
    for threads in tqdm(args.threads, desc="thread counts", unit="run"):
        env = dict(os.environ, OMP_NUM_THREADS=str(threads), TASKGRASP_THREADS=str(threads))
        cmd = [sys.executable, __file__, "--worker", "--threads", str(threads), "--reps", str(args.reps),
               "--build", args.build, "--objects", *args.objects]
        rows += json.loads(subprocess.run(cmd, env=env, check=True, capture_output=True, text=True).stdout)
    order = {m: i for i, m in enumerate(["taskgrasp gicp6p", "taskgrasp gicp6p, target prepared",
                                         "taskgrasp gicp6p, target prepared, weights per search", "taskgrasp gicp3p",
                                         "small_gicp", "open3d gicp", "pcl gicp"])}
    rows.sort(key=lambda r: (r["threads"], r["pair"], order.get(r["method"], 99)))
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps({
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"), "machine": platform.machine(),
        "cpus": os.cpu_count(), "load_avg": os.getloadavg(), "d_max": D_MAX, "max_iterations": MAX_ITERATIONS,
        "rows": rows}, indent=1))
    print(table(rows))


if __name__ == "__main__":
    main()
