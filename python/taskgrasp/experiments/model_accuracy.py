"""Model accuracy under base-pose error (issue 19's `taskgrasp model` target): the model's distance
to the true surface and its coverage after the modelling loop, with and without base
localisation, and with exact poses (the sensor's floor).

Every run is ``ObjectModeller`` on one library object and seed at ``--pose-error`` (default
15 cm / 5 deg), ``--registration`` (default GICP_6P), at most ``--max-views`` views, in three
variants: ``localised`` (the base localised against W at every view, as the mission does:
docs/modelling.md), ``odometry`` (no localisation: the registration alone against the base
error) and ``exact`` (no pose error and no registration: what the 1 cm range noise and the merge
leave, the floor no registration can beat). Per run: the p95 / median distance (cm) of the
model's object points to the true mesh, the coverage, and the registrations flagged failed (TS
against the truth > 5 cm), retried, dropped (not merged) and kept at the localised pose.
Writes ``model_accuracy.json``, ``.md`` and ``.png`` to ``--out``.

    python -m taskgrasp.experiments.model_accuracy --out docs/experiments --seeds 5 --workers 2
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np

import taskgrasp as tg
from taskgrasp.experiments.dispatch import Task, add_cluster_arguments, cluster_from_args, run_tasks
from taskgrasp.experiments.output import experiment_parser, run_main, save_figure, write_results
from taskgrasp.modelling import ObjectModeller, PoseSource
from taskgrasp.viz import pyplot

#: The issue's two objects first, then four others of the library.
OBJECTS = ("tin_can", "drill", "box", "cone", "mustard_bottle", "tomato_soup_can")
VARIANTS = ("localised", "odometry", "exact")
TARGET_P95_CM, TARGET_COVERAGE = 1.5, 0.9


@functools.lru_cache(maxsize=8)
def _scene(name: str) -> tg.Scene:
    """The preset, built once per process (a worker runs many tasks on the same objects)."""
    return tg.Scene.preset(name)


def one_run(scene: str, variant: str, seed: int, max_views: int, registration: str,
            pose_error: tuple[float, float]) -> dict:
    """One task: the loop on preset ``scene`` in ``variant`` (VARIANTS) with ``seed``."""
    if variant == "exact":
        m = ObjectModeller(_scene(scene), registration="none", pose_error=(0.0, 0.0), seed=seed, localise=False)
    else:
        m = ObjectModeller(_scene(scene), registration=registration, pose_error=pose_error, seed=seed,
                           localise=variant == "localised")
    r = m.run(max_views=max_views)
    acc = r.accuracy
    locs = [v.localisation for v in r.views if v.localisation is not None]
    return {"seed": seed, "views": len(r.views), "coverage": r.coverage,
            "p95_cm": None if acc.p95_m is None else 100 * acc.p95_m,
            "median_cm": None if acc.median_m is None else 100 * acc.median_m, "points": acc.points,
            **r.registration_counts(), "prior_kept": sum(v.pose_source is PoseSource.localised for v in r.views),
            "localisation_trusted": sum(loc["status"] == "trusted" for loc in locs),
            "localisation_error_after_cm": [100 * loc["error_after_m"] for loc in locs]}


def summarise(runs: list[dict]) -> dict:
    p95 = [r["p95_cm"] for r in runs if r["p95_cm"] is not None]
    cov = [r["coverage"] for r in runs]
    after = [e for r in runs for e in r["localisation_error_after_cm"]]
    return {"runs": len(runs), "p95_cm_mean": float(np.mean(p95)) if p95 else None,
            "p95_cm_max": float(np.max(p95)) if p95 else None,
            "median_cm_mean": float(np.mean([r["median_cm"] for r in runs if r["median_cm"] is not None] or [np.nan])),
            "coverage_mean": float(np.mean(cov)), "coverage_min": float(np.min(cov)),
            "meets_target": sum(r["p95_cm"] is not None and r["p95_cm"] < TARGET_P95_CM
                                and r["coverage"] >= TARGET_COVERAGE for r in runs),
            **{k: int(sum(r[k] for r in runs)) for k in ("registrations", "failed", "retried", "dropped", "prior_kept")},
            "localisation_error_after_cm_median": float(np.median(after)) if after else None}


def run(objects: tuple[str, ...], seeds: int, max_views: int, registration: str,
        pose_error: tuple[float, float], client: Any = None) -> dict:
    """Every object, variant and seed (0 .. ``seeds`` - 1), one task per run, here or on Dask."""
    jobs = [(o, v, s) for o in objects for v in VARIANTS for s in range(seeds)]
    tasks = [Task(j, one_run, (*j, max_views, registration, pose_error)) for j in jobs]
    cells: dict[str, dict[str, dict]] = {}
    for (o, v, _), r in zip(jobs, run_tasks(tasks, client, desc="model accuracy", unit="run")):
        cells.setdefault(o, {}).setdefault(v, {"runs": []})["runs"].append(r)
    for by_v in cells.values():
        for cell in by_v.values():
            cell["summary"] = summarise(cell["runs"])
    return {"objects": list(objects), "seeds": seeds, "max_views": max_views, "registration": registration,
            "pose_error": {"max_offset_m": pose_error[0], "max_yaw_deg": pose_error[1]},
            "target": {"p95_cm": TARGET_P95_CM, "coverage": TARGET_COVERAGE}, "cells": cells}


def _f(v: float | None, fmt: str = ".2f") -> str:
    return "-" if v is None or v != v else format(v, fmt)


def markdown(result: dict) -> str:
    pe, n = result["pose_error"], result["seeds"]
    lines = [
        "# Model accuracy: distance to the true surface and coverage",
        "",
        f"Seeds 0 - {n - 1} per object and variant, at most {result['max_views']} views, registration "
        f"`{result['registration']}`, base-pose error {100 * pe['max_offset_m']:.0f} cm / {pe['max_yaw_deg']:.0f} deg "
        "(the `exact` rows: none, and no registration). p95 / median: the exact distance of the model's object "
        "points (inside O, 2 cm above its table plane) to the true mesh, mapped into the model's frame; mean "
        "over the runs (worst run in brackets). Target (issue 19): p95 < "
        f"{TARGET_P95_CM} cm and coverage >= {TARGET_COVERAGE}. Registrations: failed (TS > 5 cm against the "
        "truth, of the pose used) / dropped (not merged) / kept at the localised pose, summed over the runs. "
        "Regenerate with `python -m taskgrasp.experiments.model_accuracy --out DIR`.",
        "",
        "| object | variant | p95 cm | median cm | coverage mean (min) | runs on target | registrations | "
        "failed | dropped | kept at prior | localisation after, median cm |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for o, by_v in result["cells"].items():
        for v, cell in by_v.items():
            s = cell["summary"]
            lines.append(f"| {o} | {v} | {_f(s['p95_cm_mean'])} ({_f(s['p95_cm_max'])}) | {_f(s['median_cm_mean'])} | "
                         f"{s['coverage_mean']:.3f} ({s['coverage_min']:.3f}) | {s['meets_target']}/{s['runs']} | "
                         f"{s['registrations']} | {s['failed']} | {s['dropped']} | {s['prior_kept']} | "
                         f"{_f(s['localisation_error_after_cm_median'], '.3f')} |")
    lines.append("")
    return "\n".join(lines)


def plot(result: dict, path: Path) -> None:
    plt = pyplot()
    objects = result["objects"]
    colors = {"localised": "tab:green", "odometry": "tab:red", "exact": "tab:gray"}
    fig, (ax_d, ax_c) = plt.subplots(1, 2, figsize=(13, 4.5), dpi=100)
    width = 0.8 / len(VARIANTS)
    for k, v in enumerate(VARIANTS):
        x = np.arange(len(objects)) + (k - (len(VARIANTS) - 1) / 2) * width
        for i, o in enumerate(objects):
            runs = result["cells"][o][v]["runs"]
            p95 = [r["p95_cm"] for r in runs if r["p95_cm"] is not None]
            cov = [r["coverage"] for r in runs]
            label = v if i == 0 else None
            ax_d.scatter(np.full(len(p95), x[i]), p95, color=colors[v], s=14, label=label)
            ax_d.hlines(np.mean(p95), x[i] - width / 2, x[i] + width / 2, color=colors[v])
            ax_c.scatter(np.full(len(cov), x[i]), cov, color=colors[v], s=14, label=label)
            ax_c.hlines(np.mean(cov), x[i] - width / 2, x[i] + width / 2, color=colors[v])
    ax_d.axhline(TARGET_P95_CM, color="k", lw=0.8, ls=":")
    ax_c.axhline(TARGET_COVERAGE, color="k", lw=0.8, ls=":")
    for ax, label in ((ax_d, "model p95 distance to the true surface (cm)"), (ax_c, "coverage")):
        ax.set_xticks(np.arange(len(objects)))
        ax.set_xticklabels(objects, rotation=20)
        ax.set_ylabel(label)
    ax_d.legend(fontsize=8)
    pe = result["pose_error"]
    save_figure(fig, path, f"taskgrasp model at {100 * pe['max_offset_m']:.0f} cm / {pe['max_yaw_deg']:.0f} deg, "
                f"{result['registration']}, {result['seeds']} seeds (dots: runs; bars: mean; dotted: target)")


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--objects", default=",".join(OBJECTS))
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--max-views", type=int, default=10)
    parser.add_argument("--registration", default="gicp6p", choices=("none", "gicp3p", "gicp6p"))
    parser.add_argument("--pose-error", default="0.15,5", help="max offset m, max yaw deg")
    add_cluster_arguments(parser)
    args = parser.parse_args(argv)
    err = tuple(float(v) for v in args.pose_error.split(","))
    with cluster_from_args(args) as client:
        result = run(tuple(args.objects.split(",")), args.seeds, args.max_views, args.registration,
                     (err[0], err[1]), client)
    write_results(args.out, result, "model_accuracy.json", markdown, "model_accuracy.md", plot, "model_accuracy.png")


if __name__ == "__main__":
    run_main(main)
