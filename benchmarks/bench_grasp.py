"""Grasp-planner benchmark at the thesis settings (4.8.1, figure 4.11).

The complete tin can + drill model (``tin_can_drill`` scene, ~30k points sampled on the true
surfaces, as the thesis's 30,438-point model) in the thesis's 50 x 60 x 30 cm object box:

1. stage times for the three SDH types at bin/step pi/6 and pi/12, both correlation backends,
   1 and 2 threads (median of the repetitions), and whether both backends gave identical grasps;
2. time of one correlation against the total number of voxels for V_res 0.25 - 3.0 cm, both
   backends (figure 4.11).

Stage times come from the planner's own clock (C++ steady_clock), so Python adds nothing.
Writes benchmarks/results/bench_grasp.json, docs/grasp_benchmarks.md and two PNG charts.
Reports; never asserts a timing.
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
from tqdm import tqdm

import taskgrasp as tg

ROOT = Path(__file__).resolve().parent.parent
SEARCH_STAGES = ("stage1_histograms", "stage2a_correlation", "stage2b_verification")


def model_cloud(points: int) -> tuple[tg.PointCloud, float, list[float]]:
    scene = tg.Scene.preset("tin_can_drill")
    cloud, _ = scene.sample_surface(points, seed=0)
    lo, hi = cloud.points.min(axis=0), cloud.points.max(axis=0)
    return cloud, scene.table_height, [float(v) for v in (lo + hi) / 2]


def planner(center: list[float], **overrides) -> tg.GraspPlanner:
    # The thesis's settings: its object box, and hard histogram bins (no soft-bin tolerance).
    params = {"object_box": [0.5, 0.6, 0.3], "box_center": center, "max_memory_mib": 12000,
              "bin_tolerance_deg": 0.0}
    params.update(overrides)
    return tg.GraspPlanner("sdh", params)


def signature(plan: tg.GraspPlan) -> list[tuple]:
    return sorted((g.type, tuple(np.round(g.T_W_Gf, 9).ravel()), g.correlation) for g in plan.grasps)


def stage_runs(cloud, table, center, reps: int) -> list[dict]:
    rows = []
    combos = [(bin_deg, backend, threads, 0.0) for bin_deg in (30, 15) for backend in ("sparse", "fft")
              for threads in (1, 2)]
    # taskgrasp's default soft bins keep more orientations: timed too, sparse on 2 threads.
    combos += [(30, "sparse", 2, 5.0), (15, "sparse", 2, 5.0)]
    reference: dict[tuple, list] = {}
    for bin_deg, backend, threads, tolerance in tqdm(combos, desc="stage timings", unit="config"):
        p = planner(center, bin_deg=bin_deg, backend=backend, quality=False, bin_tolerance_deg=tolerance)
        timings = []
        for _ in range(reps):
            plan = p.plan(cloud, table=table, threads=threads)
            timings.append(plan.stats["timing_s"])
        med = {k: statistics.median(t[k] for t in timings) for k in timings[0]}
        med["search"] = statistics.median(sum(t[k] for k in SEARCH_STAGES) for t in timings)
        sig = signature(plan)
        identical = reference.setdefault((bin_deg, tolerance), sig) == sig
        rows.append({
            "bin_deg": bin_deg, "backend": backend, "threads": threads, "bin_tolerance_deg": tolerance,
            "timing_s": med,
            "orientations_searched": plan.stats["orientations_searched"],
            "orientations_kept": plan.stats["orientations_kept"],
            "correlations": plan.stats["correlations"], "grasps": dict(plan.counts),
            "identical_to_first_backend": identical,
            "grid_dims": plan.stats["grid_dims"], "fft_dims": plan.stats["fft_dims"],
        })
    return rows


def voxel_runs(cloud, table, center, reps: int) -> list[dict]:
    rows = []
    # One orientation per type keeps the run short; the time per correlation is what figure 4.11 shows.
    search = {"roll_deg": {"values": [0]}, "pitch_deg": {"values": [0]}, "yaw_deg": [0, 360]}
    resolutions = [0.0025, 0.005, 0.0075, 0.01, 0.015, 0.02, 0.025, 0.03]
    for res in tqdm(resolutions, desc="voxel sizes", unit="size"):
        for backend in ("fft", "sparse"):
            p = planner(center, voxel=res, backend=backend, search=search, quality=False)
            per_corr = []
            for _ in range(reps):
                plan = p.plan(cloud, types=["lateral"], table=table, threads=1)
                n = max(1, plan.stats["correlations"])
                per_corr.append(plan.stats["timing_s"]["stage2a_correlation"] / n)
            dims = plan.stats["grid_dims"]
            rows.append({"voxel_m": res, "backend": backend, "voxels": int(np.prod(dims)),
                         "fft_voxels": int(np.prod(plan.stats["fft_dims"])) if backend == "fft" else None,
                         "surface_voxels": plan.stats["surface_voxels"],
                         "correlations": plan.stats["correlations"],
                         "s_per_correlation": statistics.median(per_corr)})
    return rows


def quality_runs(cloud, table, center, reps: int) -> dict:
    """The whole plan at the defaults (pi/6, force closure on every contact set, epsilon for
    the best 20 in closure, the open-hand test) on 2 threads: its steps and its wall time
    (search + scoring + ranking, what `plan` waits for), medians of ``reps`` runs; and the
    same without epsilon."""
    out = {}
    for name, overrides in (("defaults", {}), ("no_epsilon", {"epsilon_limit": 0})):
        p = planner(center, **overrides)
        runs = []
        for _ in range(reps):
            t0 = time.perf_counter()
            plan = p.plan(cloud, table=table, threads=2)
            runs.append((time.perf_counter() - t0, plan.stats["timing_s"]))
        med = {k: statistics.median(t[k] for _, t in runs) for k in runs[0][1]}
        med["search"] = statistics.median(sum(t[k] for k in SEARCH_STAGES) for _, t in runs)
        out[name] = {"wall_s": statistics.median(w for w, _ in runs), "timing_s": med,
                     "evaluated": plan.stats["force_closure_evaluations"],
                     "contact_sets": plan.stats["contact_sets"], "grasps": len(plan.grasps),
                     "epsilon_limit": p.params.epsilon_limit}
    out["cone_edges"], out["patch_points"] = p.params.cone_edges, p.params.patch_points
    return out


def write_doc(result: dict, doc: Path, img_dir: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lines = [
        "# Grasp planner benchmarks",
        "",
        f"Measured {result['date']} on {result['machine']}, median of {result['repetitions']} runs. "
        "Regenerate with `make bench` (or `python benchmarks/bench_grasp.py`); raw JSON in "
        "`benchmarks/results/bench_grasp.json`.",
        "",
        f"Model: `tin_can_drill`, {result['points']} points sampled on the true surfaces (the "
        "thesis's complete model had 30,438), object box V_o 50 x 60 x 30 cm, V_res 1 cm, the three "
        "SDH types, table 4.1's search, force closure off (it is timed separately below), hard "
        "histogram bins as in the thesis (soft 0) unless the row says 5 deg, taskgrasp's default. "
        "*search* = stage 1 + stage 2a + stage 2b, the part the targets (pi/6 < 0.2 s, pi/12 < 1 s) refer to.",
        "",
        "| step | soft bins | backend | threads | orientations per type / kept (3 types) | stage 1 s | stage 2a s | stage 2b s | search s | L / T / P | same grasps as the first row of its step |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    seen: set = set()
    for r in result["stages"]:
        t = r["timing_s"]
        g = r["grasps"]
        key = (r["bin_deg"], r.get("bin_tolerance_deg", 0.0))
        same = "reference" if key not in seen else ("yes" if r["identical_to_first_backend"] else "NO")
        seen.add(key)
        lines.append(
            f"| pi/{180 // r['bin_deg']} | {r['bin_tolerance_deg']:g} deg | {r['backend']} | {r['threads']} | {r['orientations_searched']} / "
            f"{r['orientations_kept']} | {t['stage1_histograms']:.4f} | {t['stage2a_correlation']:.4f} | "
            f"{t['stage2b_verification']:.4f} | **{t['search']:.3f}** | {g.get('lateral', 0)} / "
            f"{g.get('tripodal', 0)} / {g.get('power', 0)} | {same} |")
    q = result["quality"]
    d, ne = q["defaults"], q["no_epsilon"]
    lines += [
        "",
        "## The whole plan: search, force closure, epsilon, the open-hand test",
        "",
        f"At the defaults on 2 threads ({d['grasps']} grasps, {d['contact_sets']} distinct contact sets, "
        f"{q['cone_edges']}-edge cones, {q['patch_points']}-point patches), median of {result['repetitions']} runs. "
        "Force closure is a linear programme per contact set (COIN-OR Clp), every set; epsilon is the 6-D "
        f"hull (Qhull) for the best {d['epsilon_limit']} sets in closure; the C++ micro-benchmarks "
        "`BM_ForceClosureLp` / `BM_ForceClosureHull` in `bench_grasp_planner` time one set of each.",
        "",
        "| run | search s | force closure + epsilon s | open-hand test s | task ranking s | plan wall time s |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, r in (("defaults", d), ("epsilon_limit 0", ne)):
        t = r["timing_s"]
        lines.append(f"| {name} | {t['search']:.3f} | {t['force_closure']:.3f} | {t['hand_check']:.3f} | "
                     f"{t['task_ranking']:.3f} | **{r['wall_s']:.3f}** |")
    lines += [
        "",
        "## Correlation time against grid size (figure 4.11)",
        "",
        "| V_res cm | voxels of V_o | FFT voxels (padded) | surface voxels | FFT ms / correlation | sparse ms / correlation |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    by_res: dict[float, dict] = {}
    for r in result["voxels"]:
        by_res.setdefault(r["voxel_m"], {})[r["backend"]] = r
    for res, d in sorted(by_res.items()):
        f, s = d["fft"], d["sparse"]
        lines.append(f"| {100 * res:g} | {f['voxels']:,} | {f['fft_voxels']:,} | {f['surface_voxels']:,} | "
                     f"{1000 * f['s_per_correlation']:.2f} | {1000 * s['s_per_correlation']:.3f} |")
    lines += [
        "",
        "![stage times](img/grasp_stage_times.png)",
        "",
        "![correlation time against voxels](img/grasp_fft_voxels.png)",
        "",
        "The FFT's time grows with the padded grid (roughly N log N, slope ~1 on the log-log plot, as",
        "the thesis found); the sparse backend's grows with the surface voxels times the contact voxels,",
        "which is why it wins on thin surface grids. `backend: auto` picks by an estimated time per",
        "correlation calibrated on these numbers (docs/grasp.md).",
        "",
    ]
    doc.write_text("\n".join(lines))

    img_dir.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    labels = [f"pi/{180 // r['bin_deg']} {r['backend']} {r['threads']}t"
              + (f" soft {r['bin_tolerance_deg']:g}" if r.get("bin_tolerance_deg") else "") for r in result["stages"]]
    y = np.arange(len(labels))
    # One bar per stage (a log axis cannot stack), from a floor of 0.1 ms.
    floor = 1e-4
    for k, (stage, color) in enumerate(zip(SEARCH_STAGES, ("#1f77b4", "#ff7f0e", "#2ca02c"))):
        vals = np.array([max(r["timing_s"][stage], floor) for r in result["stages"]])
        ax.barh(y + (k - 1) * 0.27, vals - floor, left=floor, height=0.25, color=color, label=stage)
    ax.set_yticks(y, labels)
    ax.set_xscale("log")
    ax.set_xlabel("seconds (log)")
    ax.set_title("grasp search stages, tin can + drill, V_res 1 cm")
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(img_dir / "grasp_stage_times.png")
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4), dpi=110)
    for backend, color in (("fft", "#d62728"), ("sparse", "#1f77b4")):
        rows = sorted((r for r in result["voxels"] if r["backend"] == backend), key=lambda r: r["voxels"])
        ax.loglog([r["voxels"] for r in rows], [1000 * r["s_per_correlation"] for r in rows], "o-",
                  color=color, label=backend)
    ax.set_xlabel("voxels in V_o")
    ax.set_ylabel("ms per correlation")
    ax.set_title("correlation time vs grid size (fig. 4.11)")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(img_dir / "grasp_fft_voxels.png")
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--points", type=int, default=30000)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "bench_grasp.json")
    args = parser.parse_args()
    cloud, table, center = model_cloud(args.points)
    result = {
        "date": f"{datetime.now(timezone.utc):%Y-%m-%d}",
        "machine": f"{platform.machine()}, {__import__('os').cpu_count()} CPUs",
        "repetitions": args.repetitions,
        "points": len(cloud),
        "stages": stage_runs(cloud, table, center, args.repetitions),
        "voxels": voxel_runs(cloud, table, center, args.repetitions),
    }
    result["quality"] = quality_runs(cloud, table, center, args.repetitions)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1))
    write_doc(result, ROOT / "docs" / "grasp_benchmarks.md", ROOT / "docs" / "img")
    print(f"wrote {args.out} and docs/grasp_benchmarks.md")


if __name__ == "__main__":
    main()
