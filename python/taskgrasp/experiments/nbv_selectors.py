"""Next-best-view selectors compared (thesis 3.4): the composite rank CR against a random next
view and the maximum frontier count (pure information gain), by the views each needs to cover
90 % and 95 % of an object's observable surface.

Every run is the modelling loop (``ObjectModeller``) on one library object with one seed; by
default without pose error and without registration, so that the views alone decide (with
``--pose-error`` and ``--registration`` the same comparison under base-pose error). CR stops at
its own termination rule; the baselines have none and run to ``--max-views``. A run that never
reaches a threshold counts as not reaching it (its views-to-threshold is left out of the mean
and counted in 'reached'). Writes ``nbv_selectors.json``, ``nbv_selectors.md`` and
``nbv_selectors.png`` to ``--out``.

    python -m taskgrasp.experiments.nbv_selectors --out out/nbv_selectors --seeds 10
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np

import taskgrasp as tg
from taskgrasp.experiments.dispatch import Task, add_cluster_arguments, cluster_from_args, run_tasks
from taskgrasp.experiments.output import experiment_parser, run_main, save_figure, write_results
from taskgrasp.modelling import ObjectModeller
from taskgrasp.viz import pyplot

SELECTORS = ("cr", "random", "frontier")
OBJECTS = ("tin_can", "box", "drill", "spray_bottle", "banana")


@functools.lru_cache(maxsize=8)
def _scene(name: str) -> tg.Scene:
    """The preset, built once per process: a worker runs many tasks on the same few objects."""
    return tg.Scene.preset(name)


def one_run(scene: str, selector: str, seed: int, max_views: int, omega: float | None,
            registration: str, pose_error: tuple[float, float]) -> dict:
    """One task: the modelling loop on preset ``scene`` with one selector and seed; its views,
    coverage after each and the views to 90 % / 95 %. ``pose_error`` (m, deg) bounds the base's
    error at every view."""
    modeller = ObjectModeller(_scene(scene), omega=omega, selector=selector, registration=registration,
                              pose_error=pose_error, seed=seed, localise=False)  # as documented (odometry)
    result = modeller.run(max_views=max_views)
    return {"seed": seed, "views": len(result.views), "coverage": [v.coverage for v in result.views],
            "views_to_90": result.views_to_90, "views_to_95": result.views_to_95,
            "terminated": result.terminated}


def summarise(runs: list[dict]) -> dict:
    out: dict = {"runs": len(runs)}
    for key in ("views_to_90", "views_to_95"):
        reached = [r[key] for r in runs if r[key] is not None]
        out[key] = {"mean": float(np.mean(reached)) if reached else None,
                    "median": float(np.median(reached)) if reached else None,
                    "reached": len(reached)}
    out["final_coverage"] = float(np.mean([r["coverage"][-1] for r in runs]))
    out["views"] = float(np.mean([r["views"] for r in runs]))
    out["terminated"] = int(sum(r["terminated"] for r in runs))
    return out


def run(objects: tuple[str, ...], seeds: int, max_views: int, omega: float | None,
        registration: str, pose_error: tuple[float, float], client: Any = None) -> dict:
    """Every object, selector and seed (seeds 0 .. ``seeds`` - 1), one task per modelling run, in
    this process (``client`` None) or on the Dask cluster of ``client``, the same runs either way."""
    jobs = [(o, sel, s) for o in objects for sel in SELECTORS for s in range(seeds)]
    tasks = [Task((o, sel, s), one_run, (o, sel, s, max_views, omega, registration, pose_error))
             for o, sel, s in jobs]
    runs: dict[tuple[str, str], list[dict]] = {}
    for (o, sel, _), r in zip(jobs, run_tasks(tasks, client, desc="NBV selectors", unit="run")):
        runs.setdefault((o, sel), []).append(r)
    cells: dict[str, dict] = {}
    for (o, sel), rs in runs.items():
        cells.setdefault(o, {})[sel] = {"summary": summarise(rs), "runs": rs}
    return {"objects": list(objects), "seeds": seeds, "max_views": max_views,
            "omega": omega if omega is not None else tg.default_config().nbv.omega,
            "registration": registration,
            "pose_error": {"max_offset_m": pose_error[0], "max_yaw_deg": pose_error[1]}, "cells": cells}


def _views(s: dict, seeds: int) -> str:
    if s["mean"] is None:
        return f"never (0/{seeds})"
    return f"{s['mean']:.2f} ({s['reached']}/{seeds})"


def markdown(result: dict) -> str:
    pe = result["pose_error"]
    lines = [
        "# Next-best-view selectors: views to 90 % / 95 % coverage",
        "",
        f"{result['seeds']} seeds per object and selector, at most {result['max_views']} views, omega "
        f"{result['omega']}, registration `{result['registration']}`, base-pose error "
        f"{pe['max_offset_m'] * 100:.0f} cm / {pe['max_yaw_deg']:.0f} deg. Coverage: the fraction of "
        "5,000 samples of the observable true surface within 1 cm of a model point. 'views to 90 %' "
        "is the mean over the runs that got there (how many did in brackets). CR stops by its "
        "termination rule (all ranks zero); the baselines run to the view limit. Regenerate with "
        "`python -m taskgrasp.experiments.nbv_selectors --out DIR`.",
        "",
        "| object | selector | views to 90 % | views to 95 % | final coverage | views taken | terminated |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    n = result["seeds"]
    for o, by_sel in result["cells"].items():
        for sel, cell in by_sel.items():
            s = cell["summary"]
            lines.append(f"| {o} | {sel} | {_views(s['views_to_90'], n)} | {_views(s['views_to_95'], n)} | "
                         f"{s['final_coverage']:.3f} | {s['views']:.1f} | {s['terminated']}/{n} |")
    lines.append("")
    return "\n".join(lines)


def plot(result: dict, path: Path) -> None:
    plt = pyplot()

    objects = result["objects"]
    colors = {"cr": "tab:red", "random": "tab:gray", "frontier": "tab:blue"}
    fig, axes = plt.subplots(1, len(objects), figsize=(4 * len(objects), 4), dpi=100, sharey=True)
    for ax, o in zip(np.atleast_1d(axes), objects):
        for sel in SELECTORS:
            runs = result["cells"][o][sel]["runs"]
            m = max(len(r["coverage"]) for r in runs)
            # A run that stopped early keeps its last coverage.
            cov = np.array([r["coverage"] + [r["coverage"][-1]] * (m - len(r["coverage"])) for r in runs])
            x = np.arange(1, m + 1)
            ax.plot(x, cov.mean(axis=0), "o-", color=colors[sel], label=sel)
            ax.fill_between(x, cov.min(axis=0), cov.max(axis=0), color=colors[sel], alpha=0.12)
        ax.axhline(0.9, color="k", lw=0.6, ls=":")
        ax.axhline(0.95, color="k", lw=0.6, ls=":")
        ax.set_title(o)
        ax.set_xlabel("views")
    np.atleast_1d(axes)[0].set_ylabel("coverage (mean, min-max band)")
    np.atleast_1d(axes)[0].legend(fontsize=8)
    save_figure(fig, path)


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--objects", default=",".join(OBJECTS))
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--max-views", type=int, default=10)
    parser.add_argument("--omega", type=float, default=None)
    parser.add_argument("--registration", default="none", choices=("none", "gicp3p", "gicp6p"))
    parser.add_argument("--pose-error", default="0,0", help="max offset m, max yaw deg")
    add_cluster_arguments(parser)
    args = parser.parse_args(argv)
    err = tuple(float(v) for v in args.pose_error.split(","))
    with cluster_from_args(args) as client:
        result = run(tuple(args.objects.split(",")), args.seeds, args.max_views, args.omega,
                     args.registration, (err[0], err[1]), client)
    write_results(args.out, result, "nbv_selectors.json", markdown, "nbv_selectors.md", plot, "nbv_selectors.png")


if __name__ == "__main__":
    run_main(main)
