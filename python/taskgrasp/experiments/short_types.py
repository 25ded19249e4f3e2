"""Which grasp type lifts short objects? (issue 18 item 1; docs/mission.md, 2026-12-25).

Each short library object's four-view partial model (scan seeds 0 and 10, as table 4.3 builds
it) is planned with the mission's short-object planner (``mission.grasp`` plus the short pitch)
for the lateral, power, fingertip and two_finger types; the first ``--top`` grasps of each type
(the planner's order) are run once each in MuJoCo with a 5 mm / 2 deg pose error. Reach is not
tested: this compares how the types hold, not where the arm gets to.

    python -m taskgrasp.experiments.short_types --out out/short_types

Frames: W; heights in m above the segmented table plane.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

import taskgrasp as tg
from taskgrasp.config import default_config
from taskgrasp.experiments.dispatch import Task, add_cluster_arguments, cluster_from_args, run_tasks
from taskgrasp.experiments.grasp_trials import partial_model
from taskgrasp.experiments.output import experiment_parser, run_main, save_figure, write_results
from taskgrasp.mission.short_object import model_height
from taskgrasp.physics import GraspTrial
from taskgrasp.viz import GRASP_COLORS, pyplot

#: The library objects the library missions planned with the short-object rule (a model lower
#: than the SDH's palm, 11 cm) in some of their scans; the study's four-view models of the
#: tomato-soup can measure 11.2 cm, so it is here as the tall end of the range.
SHORT_OBJECTS = ("tuna_can", "banana", "baseball", "orange", "pear", "softball", "tomato_soup_can")
TYPES = ("lateral", "power", "fingertip", "two_finger")
SEEDS = (0, 10)
POSE_ERROR = (0.005, 2.0)  # m, deg


def model_trials(name: str, seed: int, top: int) -> list[dict]:
    """One task: object ``name``'s model at scan seed ``seed``, planned for :data:`TYPES`; the
    first ``top`` grasps of each type run once each (trial seed ``seed + k``)."""
    cfg = default_config()
    scene = tg.Scene.preset(name)
    cloud = partial_model(scene, seed=seed)
    planner = tg.GraspPlanner("sdh", cfg.mission_grasp(short=True), cfg)
    plan = planner.plan(cloud, types=list(TYPES), table="auto", task="handover")
    height = model_height(cloud.points, plan.table.plane) if plan.table is not None else None
    trial = GraspTrial(scene, "sdh")
    rows = []
    for t in TYPES:
        for k, g in enumerate([g for g in plan.grasps if g.type == t][:top]):
            r = trial.run(g, seed=seed + k, pose_error=POSE_ERROR)
            rows.append({"object": name, "seed": seed, "type": t, "rank": k, "success": bool(r.success),
                         "failure": r.failure_name, "height": height, "planned": int(plan.counts.get(t, 0))})
    if not rows:  # no grasp of any type: the model still counts
        rows.append({"object": name, "seed": seed, "type": None, "rank": None, "success": False,
                     "failure": "no grasp", "height": height, "planned": 0})
    return rows


def summarise(rows: Sequence[dict], objects: Sequence[str]) -> dict:
    """Trials and lifts per object and type, and per type over all objects."""
    def tally(sel: list[dict]) -> dict:
        fails: dict[str, int] = {}
        for r in sel:
            if not r["success"]:
                fails[r["failure"]] = fails.get(r["failure"], 0) + 1
        return {"trials": len(sel), "lifted": sum(r["success"] for r in sel), "failures": fails}
    trials = [r for r in rows if r["type"] is not None]
    return {
        "per_object": {o: {t: tally([r for r in trials if r["object"] == o and r["type"] == t]) for t in TYPES}
                       for o in objects},
        "per_type": {t: tally([r for r in trials if r["type"] == t]) for t in TYPES},
        # One height per model (object, scan seed): every row of a model carries it.
        "heights": {o: list({r["seed"]: r["height"] for r in rows if r["object"] == o}.values()) for o in objects},
    }


def run(objects: Sequence[str], top: int, client: Any = None) -> dict:
    found = run_tasks([Task((o, s), model_trials, (o, s, top)) for o in objects for s in SEEDS], client,
                      desc="models", unit="model")
    rows = [r for rs in found for r in rs]
    return {"objects": list(objects), "seeds": list(SEEDS), "top": top, "pose_error": list(POSE_ERROR),
            "rows": rows, "summary": summarise(rows, objects)}


def _cell(v: dict) -> str:
    return f"{v['lifted']}/{v['trials']}" if v["trials"] else "-"


def markdown(res: dict) -> str:
    s = res["summary"]
    lines = ["# Which grasp type lifts short objects (issue 18 item 1)", "",
             f"Four-view partial models (scan seeds {', '.join(map(str, res['seeds']))}), the mission's short-object "
             f"planner, the first {res['top']} grasps of each type run once each in MuJoCo with "
             f"{1000 * res['pose_error'][0]:.0f} mm / {res['pose_error'][1]:g} deg of pose error; reach not tested. "
             "Lifted / trials (-: the type had no grasp). Regenerate with "
             "`python -m taskgrasp.experiments.short_types --out DIR`.", "",
             "| object | model height (cm) | " + " | ".join(TYPES) + " |",
             "| --- | --- | " + " | ".join("---" for _ in TYPES) + " |"]
    for o in res["objects"]:
        hs = [h for h in s["heights"][o] if h is not None]
        h = " / ".join(f"{100 * v:.1f}" for v in hs) or "-"
        lines.append(f"| {o} | {h} | " + " | ".join(_cell(s["per_object"][o][t]) for t in TYPES) + " |")
    lines.append("| all | | " + " | ".join(f"**{_cell(s['per_type'][t])}**" for t in TYPES) + " |")
    lines += ["", "Failures per type: " + "; ".join(
        f"{t} " + (", ".join(f"{k} {v}" for k, v in sorted(s["per_type"][t]["failures"].items())) or "none")
        for t in TYPES) + ".", ""]
    return "\n".join(lines)


def plot(res: dict, path) -> None:
    plt = pyplot()
    s = res["summary"]
    objs = res["objects"]
    fig, ax = plt.subplots(figsize=(8, 4))
    x = np.arange(len(objs))
    w = 0.8 / len(TYPES)
    for i, t in enumerate(TYPES):
        vals = [s["per_object"][o][t]["lifted"] / s["per_object"][o][t]["trials"]
                if s["per_object"][o][t]["trials"] else np.nan for o in objs]
        ax.bar(x + (i - (len(TYPES) - 1) / 2) * w, vals, w, label=t, color=GRASP_COLORS.get(t))
    ax.set_xticks(x, objs, rotation=20)
    ax.set_ylabel("share of trials lifted")
    ax.set_ylim(0, 1.3)  # room above the bars for the legend
    ax.legend(fontsize=8, ncol=4, loc="upper center")
    save_figure(fig, path, f"short objects: top {res['top']} grasps of each type, one MuJoCo trial each")


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--objects", default=",".join(SHORT_OBJECTS), help="comma-separated library objects")
    parser.add_argument("--top", type=int, default=6, help="grasps of each type run per model (>= 1)")
    add_cluster_arguments(parser)
    args = parser.parse_args(argv)
    if args.top < 1:
        parser.error("--top must be >= 1")
    objects = [o.strip() for o in args.objects.split(",") if o.strip()]
    for o in objects:
        tg.Scene.preset(o)  # UnknownNameError before any work
    with cluster_from_args(args) as client:
        res = run(objects, args.top, client)
    write_results(args.out, res, "short_types.json", markdown, "short_types.md", plot, "short_types.png")


if __name__ == "__main__":
    run_main(main)
