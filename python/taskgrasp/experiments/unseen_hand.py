"""Does unseen space in the open hand's path predict the lift? (issue 18 item 2; docs/grasp.md
"Unseen space").

The trials of :mod:`taskgrasp.experiments.lift_terms` (its JSON: object, scan seed, the grasp's
rank and correlation, the MuJoCo outcome) come back without re-running MuJoCo: each model is
rebuilt exactly (same scans, same seeds) while its scans also go into the scene's object map M,
planned again with M's unknown and frontier cells given as ``unknown``, and each trial's grasp
(same rank, its correlation checked) gets ``hand_unknown``, the never-observed cells its open hand
meets. Per count bin: trials, lifts, collisions (collided or knocked over); and the trials whose
hand meets more unseen cells than ``grasp.hand_max_points`` but no more model points, which the
rule of :func:`~taskgrasp.grasp.planner.hand_blocked` newly blocks.

    python -m taskgrasp.experiments.unseen_hand --out out/unseen_hand \
        --trials docs/experiments/lift_terms/lift_terms.json

Frames: W; counts are cells of ``grasp.voxel``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

import taskgrasp as tg
from taskgrasp.experiments.dispatch import Task, add_cluster_arguments, cluster_from_args, run_tasks
from taskgrasp.experiments.grasp_trials import partial_model
from taskgrasp.experiments.lift_terms import auc, read_trials, study_planner, trial_grasp, trials_by_model
from taskgrasp.experiments.output import experiment_parser, run_main, save_figure, write_results
from taskgrasp.mapping import ObjectMap
from taskgrasp.viz import pyplot

#: hand_unknown bins (lower bound inclusive, upper exclusive), cells.
BINS = ((0, 1), (1, 3), (3, 5), (5, 9), (9, 10**9))
COLLISIONS = ("collided", "knocked_over")


def model_counts(name: str, seed: int, trials: list[dict]) -> list[dict]:
    """One task: object ``name``'s four-view model at scan seed ``seed`` with its object map,
    planned as lift_terms plans it but with the map's unseen cells; ``trials`` (that model's rows
    of lift_terms) each with ``hand_unknown`` and ``hand_points`` of its grasp. Raises
    InvalidInputError when a trial's grasp is not the one lift_terms ran (another planner)."""
    scene = tg.Scene.preset(name)
    M = ObjectMap.for_scene(scene)
    cloud = partial_model(scene, seed=seed, object_map=M)
    unseen = np.vstack([M.points("unknown"), M.points("frontier")])
    planner = study_planner()
    # Ranks are those of the plan without unseen space (as lift_terms ran it); the unseen cells
    # reorder the plan, so each grasp's count is found by its pose in the second plan.
    ranked = planner.plan(cloud, table="auto", task=None).grasps
    counted = {_key(g): g.hand_unknown for g in planner.plan(cloud, table="auto", task=None, unknown=unseen).grasps}
    out = []
    for r in trials:
        g = trial_grasp(ranked, r)
        out.append(dict(r, hand_unknown=counted[_key(g)], hand_points=g.hand_points, unseen_cells=len(unseen)))
    return out


def _key(g: tg.Grasp) -> tuple:
    """A grasp's identity within one model's plans: its type and its approach (G_f and G_p; the
    same search gives the same poses to the bit, the 1e-9 m rounding only guards against -0.0)."""
    return (g.type, tuple(np.round(np.asarray(g.T_W_Gf, float).ravel(), 9) + 0.0),
            tuple(np.round(np.asarray(g.T_W_Gp, float).ravel(), 9) + 0.0))


def summarise(rows: list[dict], max_points: int) -> dict:
    """Per hand_unknown bin the trials, lifts and collisions; the AUCs; the newly blocked trials."""
    def tally(sel: list[dict]) -> dict:
        return {"trials": len(sel), "lifted": sum(r["success"] for r in sel),
                "collided": sum(r["failure"] in COLLISIONS for r in sel)}
    new = [r for r in rows if r["hand_unknown"] > max_points and (r["hand_points"] or 0) <= max_points]
    return {
        "trials": len(rows), "lifted": sum(r["success"] for r in rows), "max_points": max_points,
        "bins": [dict(tally([r for r in rows if a <= r["hand_unknown"] < b]), bin=[a, b]) for a, b in BINS],
        "auc_lifted": auc([r["hand_unknown"] for r in rows], [r["success"] for r in rows]),
        "auc_no_collision": auc([r["hand_unknown"] for r in rows], [r["failure"] not in COLLISIONS for r in rows]),
        "blocked_by_unseen": tally([r for r in rows if r["hand_unknown"] > max_points]),
        "blocked_by_points": tally([r for r in rows if (r["hand_points"] or 0) > max_points]),
        "newly_blocked": dict(tally(new), rows=[{k: r[k] for k in ("object", "seed", "rank", "type", "hand_unknown",
                                                                    "hand_points", "failure")} for r in new]),
        "top_grasps_newly_blocked": sum(1 for r in new if r["rank"] == 0),
        "models": len({(r["object"], r["seed"]) for r in rows}),
    }


def run(trials: Sequence[dict], client: Any = None) -> dict:
    """hand_unknown for every trial of lift_terms' ``trials`` (its ``rows``), and the summary."""
    found = run_tasks([Task(k, model_counts, (k[0], k[1], rs)) for k, rs in trials_by_model(trials)], client,
                      desc="models", unit="model")
    rows = [r for rs in found for r in rs]
    return {"rows": rows, "summary": summarise(rows, tg.default_config().grasp.hand_max_points)}


def _bin(b: list[int]) -> str:
    return f"{b[0]}" if b[1] - b[0] == 1 else (f">= {b[0]}" if b[1] > 10**8 else f"{b[0]} - {b[1] - 1}")


def markdown(res: dict) -> str:
    s = res["summary"]
    n = s["newly_blocked"]
    lines = ["# Unseen space in the open hand's path (issue 18 item 2)", "",
             f"The {s['trials']} MuJoCo trials of lift_terms ({s['models']} four-view models, {s['lifted']} lifted), "
             "each grasp's open hand tested against the model's object map: `hand_unknown` counts the "
             "never-observed cells (unknown and frontier, one a planner voxel, above the table) it meets. "
             f"AUC against the lift {s['auc_lifted']:.2f}, against no collision {s['auc_no_collision']:.2f} "
             "(0.5: no information; most grasps meet none). Regenerate with `python -m "
             "taskgrasp.experiments.unseen_hand --out DIR --trials docs/experiments/lift_terms/lift_terms.json`.", "",
             "| unseen cells met | trials | lifted | collided or knocked over |", "| --- | --- | --- | --- |"]
    for b in s["bins"]:
        lines.append(f"| {_bin(b['bin'])} | {b['trials']} | {b['lifted']} | {b['collided']} |")
    u, p = s["blocked_by_unseen"], s["blocked_by_points"]
    lines += ["", f"More than `hand_max_points` ({s['max_points']}) unseen cells: {u['trials']} trials, {u['lifted']} "
              f"lifted, {u['collided']} collided; more than that many model points: {p['trials']} trials, {p['lifted']} "
              f"lifted, {p['collided']} collided. Blocked by unseen cells alone (the rule's new cases): {n['trials']} "
              f"trials, {n['lifted']} lifted; {s['top_grasps_newly_blocked']} of them a model's top grasp.", ""]
    if n["rows"]:
        lines += ["| object | seed | rank | type | unseen cells | model points | failure |",
                  "| --- | --- | --- | --- | --- | --- | --- |"]
        lines += [f"| {r['object']} | {r['seed']} | {r['rank']} | {r['type']} | {r['hand_unknown']} | "
                  f"{r['hand_points']} | {r['failure'] or 'lifted'} |" for r in n["rows"]]
        lines.append("")
    return "\n".join(lines)


def plot(res: dict, path: Path) -> None:
    plt = pyplot()
    s = res["summary"]
    fig, ax = plt.subplots(figsize=(6.5, 4))
    x = np.arange(len(s["bins"]))
    for off, key, label in ((-0.2, "lifted", "lifted"), (0.2, "collided", "collided or knocked over")):
        ax.bar(x + off, [b[key] / b["trials"] if b["trials"] else np.nan for b in s["bins"]], 0.4, label=label)
    ax.set_xticks(x, [f"{_bin(b['bin'])}\n({b['trials']} trials)" for b in s["bins"]])
    ax.set_xlabel("never-observed cells inside the swept open hand")
    ax.set_ylabel("share of trials")
    ax.set_ylim(0, 1.1)
    ax.legend(fontsize=8, loc="upper center", ncol=2)
    save_figure(fig, path, f"unseen space in the hand's path: {s['trials']} MuJoCo trials")


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--trials", type=Path, required=True, help="lift_terms.json (its rows are the trials)")
    add_cluster_arguments(parser)
    args = parser.parse_args(argv)
    trials = read_trials(args.trials)
    with cluster_from_args(args) as client:
        res = run(trials, client)
    write_results(args.out, res, "unseen_hand.json", markdown, "unseen_hand.md", plot, "unseen_hand.png")


if __name__ == "__main__":
    run_main(main)
