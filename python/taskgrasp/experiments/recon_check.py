"""Does a MuJoCo trial on the partial model's own reconstruction predict the lift? (issue 18
item 2, the optional check; docs/grasp.md "Physics on the reconstruction").

The robot cannot simulate the true object, but it can simulate what it has seen. For every
model of :mod:`taskgrasp.experiments.lift_terms` (its JSON: object, scan seed, each trial's rank,
correlation and true MuJoCo outcome) the four-view model is rebuilt exactly, and a mesh is made
from it alone: the convex hull of the object's points above the table together with their
projection onto the table plane (the unseen underside rests on the table). A scene of that mesh
on a table at the model's plane (density ``physics.density``, the simulator's friction) runs each trial's grasp
with the trial's own seed and pose error. Per trial: the true outcome and the reconstruction's.
Per model: the true outcome of its top grasp, and of the first of its top ``--top`` grasps that
lifts on the reconstruction (the check's pick; the top grasp when none does). What it costs:
the seconds per model (hull, MuJoCo model, trials).

    python -m taskgrasp.experiments.recon_check --out out/recon_check \\
        --trials docs/experiments/lift_terms/lift_terms.json --workers 2

Frames: W; lengths m. Nothing of the true scene is used: the table is the model's plane, the
object the model's hull.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np

import taskgrasp as tg
from taskgrasp.errors import InvalidInputError
from taskgrasp.experiments.dispatch import Task, add_cluster_arguments, cluster_from_args, run_tasks
from taskgrasp.experiments.grasp_trials import partial_model
from taskgrasp.experiments.lift_terms import auc, read_trials, study_planner, trial_grasp, trials_by_model
from taskgrasp.experiments.output import experiment_parser, run_main, save_figure, write_results
from taskgrasp.physics.reconstruction import ReconstructionCheck
from taskgrasp.viz import pyplot

def model_check(name: str, seed: int, trials: list[dict]) -> dict:
    """One task: object ``name``'s model at scan seed ``seed`` (planned as lift_terms plans it),
    its reconstruction, and every trial of ``trials`` (that model's lift_terms rows) run on it.
    Raises InvalidInputError when a trial's grasp is not the one lift_terms ran."""
    t0 = time.perf_counter()
    cloud = partial_model(tg.Scene.preset(name), seed=seed)
    plan = study_planner().plan(cloud, table="auto", task=None)
    t_plan = time.perf_counter() - t0
    t1 = time.perf_counter()
    check = ReconstructionCheck(cloud.points, plan.table.plane)
    t_build = time.perf_counter() - t1
    rows = []
    t2 = time.perf_counter()
    for r in trials:
        res = check.run(trial_grasp(plan.grasps, r), seed=seed + r["rank"], pose_error=(0.005, 2.0))
        rows.append({"object": name, "seed": seed, "rank": r["rank"], "type": r["type"],
                     "true_success": bool(r["success"]), "true_failure": r["failure"],
                     "recon_success": bool(res.success), "recon_failure": res.failure_name})
    t_trials = time.perf_counter() - t2
    return {"object": name, "seed": seed, "rows": rows, "mass_kg": check.mass_kg,
            "seconds": {"plan": t_plan, "build": t_build, "trials": t_trials, "per_trial": t_trials / max(1, len(rows))}}


def summarise(models: list[dict], top: int) -> dict:
    """The agreement of the reconstruction's outcome with the true one, and the top-grasp lifts
    with and without the check (first of the top ``top`` that lifts on the reconstruction)."""
    rows = [r for m in models for r in m["rows"]]
    both = {(a, b): sum(1 for r in rows if r["true_success"] is a and r["recon_success"] is b)
            for a in (True, False) for b in (True, False)}
    plain = checked = fallback = 0
    for m in models:
        ranked = sorted((r for r in m["rows"] if r["rank"] < top), key=lambda r: r["rank"])
        if not ranked or ranked[0]["rank"] != 0:
            continue
        plain += ranked[0]["true_success"]
        pick = next((r for r in ranked if r["recon_success"]), None)
        fallback += pick is None
        checked += (pick or ranked[0])["true_success"]
    secs = [m["seconds"] for m in models]
    classes = sorted({r["true_failure"] for r in rows if not r["true_success"]}, key=str)
    caught = {c: {"trials": sum(1 for r in rows if r["true_failure"] == c and not r["true_success"]),
                  "recon_failed": sum(1 for r in rows if r["true_failure"] == c and not r["true_success"]
                                      and not r["recon_success"])} for c in classes}
    return {
        "caught_by_class": caught,
        "models": len(models), "trials": len(rows), "top": top,
        "true_lifted": sum(r["true_success"] for r in rows), "recon_lifted": sum(r["recon_success"] for r in rows),
        "agreement": {f"true_{'lift' if a else 'fail'}_recon_{'lift' if b else 'fail'}": v for (a, b), v in both.items()},
        "lift_rate_when_recon_lifts": both[(True, True)] / max(1, both[(True, True)] + both[(False, True)]),
        "lift_rate_when_recon_fails": both[(True, False)] / max(1, both[(True, False)] + both[(False, False)]),
        "auc": auc([float(r["recon_success"]) for r in rows], [r["true_success"] for r in rows]),
        "top_grasp_lifted": plain, "checked_pick_lifted": checked, "no_top_grasp_lifts_on_recon": fallback,
        "seconds_mean": {k: float(np.mean([s[k] for s in secs])) for k in secs[0]} if secs else {},
    }


def run(trials: Sequence[dict], top: int = 6, client: Any = None) -> dict:
    models = run_tasks([Task(k, model_check, (k[0], k[1], rs)) for k, rs in trials_by_model(trials)], client,
                       desc="models", unit="model")
    return {"models": models, "summary": summarise(models, top)}


def markdown(res: dict) -> str:
    s = res["summary"]
    a = s["agreement"]
    sec = s["seconds_mean"]
    lines = ["# MuJoCo on the partial model's reconstruction (issue 18 item 2, optional check)", "",
             f"{s['trials']} grasps of lift_terms on {s['models']} four-view models, each run in MuJoCo on the "
             "convex hull of its model's points closed at the table (the model alone), with the trial's seed and "
             f"pose error; their true outcomes are lift_terms'. Regenerate with `python -m "
             "taskgrasp.experiments.recon_check --out DIR --trials docs/experiments/lift_terms/lift_terms.json`.", "",
             "| | lifts on the reconstruction | fails on it |", "| --- | --- | --- |",
             f"| lifts (true object) | {a['true_lift_recon_lift']} | {a['true_lift_recon_fail']} |",
             f"| fails (true object) | {a['true_fail_recon_lift']} | {a['true_fail_recon_fail']} |", "",
             f"True lift rate when the reconstruction lifts: {100 * s['lift_rate_when_recon_lifts']:.0f} %; when it "
             f"fails: {100 * s['lift_rate_when_recon_fails']:.0f} % (AUC {s['auc']:.2f}).", "",
             "True failures the reconstruction also fails on, by class: "
             + ", ".join(f"{c} {v['recon_failed']} / {v['trials']}" for c, v in s.get("caught_by_class", {}).items())
             + ".", "",
             f"Top grasp per model: {s['top_grasp_lifted']} / {s['models']} lifted; the first of the top {s['top']} "
             f"that lifts on the reconstruction (the top grasp when none does, {s['no_top_grasp_lifts_on_recon']} "
             f"models): {s['checked_pick_lifted']} / {s['models']}.", "",
             f"Cost per model (mean, s): plan {sec.get('plan', 0):.2f}, hull and MuJoCo model "
             f"{sec.get('build', 0):.2f}, one trial {sec.get('per_trial', 0):.2f}.", ""]
    return "\n".join(lines)


def plot(res: dict, path: Path) -> None:
    plt = pyplot()
    s = res["summary"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    rates = [s["lift_rate_when_recon_lifts"], s["lift_rate_when_recon_fails"]]
    ax.bar(["lifts on the\nreconstruction", "fails on it"], rates, color=["tab:green", "tab:red"])
    ax.set_ylabel("true lift rate")
    ax.set_ylim(0, 1)
    bx.bar(["top grasp", f"first of top {s['top']}\nlifting on the\nreconstruction"],
           [s["top_grasp_lifted"], s["checked_pick_lifted"]], color=["tab:gray", "tab:blue"])
    bx.set_ylabel(f"models lifted (of {s['models']})")
    bx.set_ylim(0, s["models"])
    save_figure(fig, path, f"MuJoCo on the partial model's hull: {s['trials']} grasps, {s['models']} models")


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--trials", type=Path, required=True, help="lift_terms.json (its rows are the trials)")
    parser.add_argument("--top", type=int, default=6, help="how many top grasps the check may choose from")
    add_cluster_arguments(parser)
    args = parser.parse_args(argv)
    if args.top < 1:
        raise InvalidInputError(f"--top must be >= 1, got {args.top}")
    trials = read_trials(args.trials)
    with cluster_from_args(args) as client:
        res = run(trials, args.top, client)
    write_results(args.out, res, "recon_check.json", markdown, "recon_check.md", plot, "recon_check.png")


if __name__ == "__main__":
    run_main(main)
