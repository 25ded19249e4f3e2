"""Run every benchmark program (benchmarks/bench_* built by CMake), write its JSON under
benchmarks/results/, and summarise the results in docs/benchmarks.md with a PNG chart.
Benchmarks report; they never assert timings."""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path

from tqdm import tqdm

ROOT = Path(__file__).resolve().parent.parent


def run(build_dir: Path, out_dir: Path, repetitions: int, only: str | None = None) -> list[Path]:
    programs = sorted(p for p in build_dir.glob("bench_*") if p.is_file() and p.stat().st_mode & 0o111)
    if only is not None:
        programs = [p for p in programs if p.name == only]
    if not programs:
        sys.exit(f"no benchmark programs in {build_dir}; run `make build` first")
    out_dir.mkdir(parents=True, exist_ok=True)
    results = []
    for program in tqdm(programs, desc="benchmarks", unit="program"):
        out = out_dir / f"{program.name}.json"
        subprocess.run([str(program), f"--benchmark_out={out}", "--benchmark_out_format=json",
                        f"--benchmark_repetitions={repetitions}", "--benchmark_report_aggregates_only=true"],
                       check=True, stdout=subprocess.DEVNULL)
        results.append(out)
    return results


def summarise(results: list[Path], doc: Path, chart: Path) -> None:
    rows = []
    for path in results:
        data = json.loads(path.read_text())
        for b in data["benchmarks"]:
            if b.get("aggregate_name") not in ("median", None):
                continue
            rate = {k: v for k, v in b.items() if k.endswith("_per_s")}
            rows.append((path.stem, b["run_name"], b["real_time"], b["time_unit"], rate,
                         b.get("threads", 1)))
    context = json.loads(results[0].read_text())["context"]
    lines = [
        "# Benchmarks",
        "",
        f"Measured {datetime.now(timezone.utc):%Y-%m-%d} on {context.get('num_cpus')} CPUs at "
        f"{context.get('mhz_per_cpu')} MHz ({platform.machine()}), median of the repetitions. "
        "Regenerate with `make bench`; raw JSON in `benchmarks/results/`.",
        "",
        "| program | benchmark | time | rate |",
        "| --- | --- | --- | --- |",
    ]
    for prog, name, t, unit, rate, _ in rows:
        rate_text = ", ".join(f"{k.replace('_per_s', '')}/s = {v:,.0f}" for k, v in rate.items())
        lines.append(f"| {prog} | {name} | {t:.2f} {unit} | {rate_text} |")
    lines += [
        "",
        f"![throughput]({chart.relative_to(doc.parent).as_posix()})",
        "",
        "Notes:",
        "- `bench_raycaster` casts the 109,802 rays of one default Hokuyo sweep (161 lines x 682",
        "  beams, tin-can scene with room and table) through Embree, with the double-precision",
        "  distance refinement; `BM_HokuyoSweep` adds the beam generation, noise and the return",
        "  classification, whose serial part limits the gain from the second thread. The real",
        "  sensor needs 16.1 s for that sweep (10 lines/s), so simulation is ~1000x real time.",
        "- `bench_grasp_planner` times the grasp search (stages 1, 2a, 2b; manual time from the",
        "  planner's own clock) on the complete tin can + drill model at V_res 1 cm, pi/6 and pi/12,",
        "  both correlation backends (args: pi_over, fft, threads); `benchmarks/bench_grasp.py`",
        "  breaks it down per stage and sweeps the voxel size: docs/grasp_benchmarks.md.",
        "- `bench_object_map` inserts one full wrist sweep of the tin-can scene (109,802 rays, about",
        "  17k of them through the box) into the object map M (0.70 x 0.70 x 0.50 m at 0.8 cm;",
        "  target under 50 ms) and ranks the 300 NBV candidates on it (target under 0.2 s).",
        "- `bench_planning` times IK solves on random reachable goals of the grasp frame (0.5 cm /",
        "  1 deg, up to 30 attempts), RRT-Connect from the folded home to four goal poses in a",
        "  cluttered room (table, shelf, cabinet, pillar; IK goal + RRT-Connect + shortcutting +",
        "  fine re-check; `rrt_connect_ms` is RRT-Connect alone), and the grasp base-pose ranking",
        "  of 30 base poses x 20 grasps x 50 reservoir clones, by IK alone and checked (an ArmChecker",
        "  per base against that room's W and a table box, built inside the timing, one moved to each",
        "  base as the mission does; `grasps_reached` counts the base-grasp pairs left) (args:",
        "  threads); docs/robot_planning.md.",
        "- `bench_registration` runs GICP_3P, GICP_6P and PCL's GICP on two ~10k-point box scans",
        "  (5 cm / 10 deg apart; arg: range noise in mm; target under 100 ms), and the modelling",
        "  loop's registration on the box's points above the table with a (0.20, -0.10) m / 8 deg",
        "  base error: the planar x / y / yaw search, the search then planar GICP_6P, and GICP_6P",
        "  from the odometry (which does not converge); docs/registration.md has quiet-machine figures.",
        "- Debian's Google Benchmark library reports that it was itself built as DEBUG; that",
        "  affects only its own timing loop, not the code measured (built Release, -O3).",
        "- Timings on this shared 2-core machine vary by about 10 % between quiet runs, and by",
        "  up to 4x when another job runs (the 2026-12-14 bench_registration rows: load 2 - 4).",
        "",
    ]
    doc.write_text("\n".join(lines))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rated = [(name, v / 1e6) for _, name, _, _, rate, _ in rows for v in rate.values()]
    fig, ax = plt.subplots(figsize=(8, 3.5), dpi=110)
    ax.barh([n for n, _ in rated], [v for _, v in rated], color="#1f77b4")
    ax.set_xlabel("million per second (rays or points)")
    ax.set_title("ray caster, lidar and object-map throughput")
    fig.tight_layout()
    chart.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(chart)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--build-dir", type=Path, default=ROOT / "build" / "cmake")
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--only", default=None, metavar="PROGRAM",
                        help="re-run this benchmark program only (e.g. bench_registration); the summary "
                             "then uses the other programs' existing results")
    args = parser.parse_args()
    run(args.build_dir, args.out, args.repetitions, args.only)
    # C++ benchmark results only: the Python benchmarks write their own JSON next to them.
    results = sorted(p for p in args.out.glob("bench_*.json")
                     if (args.build_dir / p.stem).is_file())
    summarise(results, ROOT / "docs" / "benchmarks.md", ROOT / "docs" / "img" / "benchmarks.png")
    print(f"wrote {len(results)} result files to {args.out} and docs/benchmarks.md")


if __name__ == "__main__":
    main()
