"""Which terms of a grasp, read from the partial model alone, predict its lift in MuJoCo (issue 18
item 2; docs/grasp.md "Level pinches").

For every library object and scan seed: the four-view partial model of table 4.3
(:func:`~taskgrasp.experiments.grasp_trials.partial_model`), the planner's grasps (default
settings but the order of the thesis, without the level-pinch rule this study led to; epsilon for
every contact set in closure), its top ``--top`` grasps and as many drawn at
random from the rest, each executed once in MuJoCo with a 0.5 cm / 2 deg pose error. Per grasp the
terms below; per term its AUC (the chance that a lifted grasp's value is above a failed one's:
0.5 says nothing, below 0.5 smaller values lift), over all trials and per pinch type without the
collisions; and the lift rate by the closing axis's tilt.

    python -m taskgrasp.experiments.lift_terms --out out/lift_terms --seeds 0 10 --workers 2

Frames: W; lengths m, angles deg.
"""

from __future__ import annotations

import functools
import json
from collections import Counter
from pathlib import Path
from typing import Any, Sequence

import numpy as np

import taskgrasp as tg
from taskgrasp.errors import FileIOError, InvalidInputError
from taskgrasp.experiments.dispatch import Task, add_cluster_arguments, cluster_from_args, run_tasks
from taskgrasp.experiments.grasp_trials import partial_model
from taskgrasp.experiments.output import experiment_parser, run_main, save_figure, write_results
from taskgrasp.grasp.pinch import pinch_axis, pinch_tilt
from taskgrasp.mission.pad_support import pads_supported
from taskgrasp.physics import GraspTrial
from taskgrasp.sim import library_object_names
from taskgrasp.viz import pyplot

#: term -> what it is (the Markdown's rows, in order).
TERMS = {
    "tilt_deg": "closing axis (G y) from the table plane",
    "dip_m": "open hand below the table (hand_dip_m)",
    "epsilon": "epsilon (Ferrari-Canny, torques about the model's centroid)",
    "closure": "force closure",
    "correlation": "correlation",
    "torque_arm_m": "the model centroid's distance from the closing axis",
    "normal_angle_deg": "largest angle between a contact normal (palm included) and the closing axis",
    "pads": "every SDH pad finds model points (pad_support)",
    "rank": "the planner's rank",
}
PINCHES = ("lateral", "fingertip")
TILT_BINS = ((0.0, 5.0), (5.0, 15.0), (15.0, 25.0), (25.0, 35.0), (35.0, 90.1))


def terms(g: tg.Grasp, points: np.ndarray, plane: np.ndarray | None, rank: int, finger_offset: float) -> dict:
    """The terms of grasp ``g`` (rank ``rank`` in its plan) on the model ``points`` (N, 3) above the
    table ``plane`` (n, d; W z = 0 without one)."""
    up = np.array([0.0, 0.0, 1.0]) if plane is None else np.asarray(plane[:3], float)
    d0 = 0.0 if plane is None else float(plane[3])
    obj = points[points @ up + d0 > 0.005]
    c = (obj if len(obj) else points).mean(axis=0)
    T = g.T_W_Gf
    y = T[:3, 1]
    r = c - T[:3, 3]
    cos = np.clip(np.abs(g.contact_normals @ y), 0.0, 1.0)
    return {
        "type": g.type, "rank": rank,
        "tilt_deg": float(np.degrees(pinch_tilt(T, np.array([0.0, 1.0, 0.0]), up))),
        "dip_m": g.hand_dip_m, "epsilon": g.epsilon,
        "closure": None if g.force_closure is None else float(g.force_closure),
        "correlation": float(g.correlation),
        "torque_arm_m": float(np.linalg.norm(r - (r @ y) * y)),
        "normal_angle_deg": float(np.degrees(np.arccos(cos.min()))) if len(cos) else None,
        "pads": float(pads_supported([g], points, finger_offset, 0.01, 3)[0]),
        "pinch": pinch_axis(tg.GripperModel.sdh().type(g.type)) is not None,
    }


@functools.lru_cache(maxsize=2)
def _trial(name: str) -> Any:
    return GraspTrial(tg.Scene.preset(name), "sdh")


def study_planner() -> tg.GraspPlanner:
    """The planner of the study: default settings but the thesis's order (no level-pinch rule:
    the study chose that rule) and epsilon for every contact set in closure. The later studies
    (unseen_hand, recon_check) plan their models again with it, to find the same grasps."""
    return tg.GraspPlanner("sdh", {"epsilon_limit": 1_000_000, "level_pinch_deg": None})


def trials_by_model(trials: Sequence[dict]) -> list[tuple[tuple[str, int], list[dict]]]:
    """The trial rows grouped by their model, (object, scan seed), in sorted order."""
    groups: dict[tuple[str, int], list[dict]] = {}
    for r in trials:
        groups.setdefault((r["object"], int(r["seed"])), []).append(r)
    return sorted(groups.items())


def object_trials(name: str, seed: int, top: int) -> list[dict]:
    """One task: object ``name``'s model (scan seed ``seed``), its top ``top`` grasps and ``top``
    more drawn at random from the rest (generator ``seed``), each with its terms and its trial."""
    cloud = partial_model(tg.Scene.preset(name), seed=seed)
    plan = study_planner().plan(cloud, table="auto", task=None)
    gs = plan.grasps
    picked = list(range(min(top, len(gs))))
    rest = list(range(len(picked), len(gs)))
    if rest:
        rng = np.random.default_rng(seed)
        picked += sorted(int(i) for i in rng.choice(rest, size=min(top, len(rest)), replace=False))
    offset = float(tg.default_config().physics.hand.finger_knuckle[1])
    out = []
    for i in picked:
        row = terms(gs[i], cloud.points, plan.table.plane, i, offset)
        res = _trial(name).run(gs[i], seed=seed + i, pose_error=(0.005, 2.0))
        row.update(object=name, seed=seed, success=bool(res.success), failure=res.failure_name)
        out.append(row)
    return out


def read_trials(path: Path) -> list[dict]:
    """The trial rows of a lift_terms result file (lift_terms.json), which the later studies
    (unseen_hand, recon_check) re-examine; FileIOError or InvalidInputError saying why not."""
    try:
        return list(json.loads(Path(path).read_text())["rows"])
    except OSError as exc:
        raise FileIOError(f"cannot read {path}: {exc}") from exc
    except (ValueError, KeyError, TypeError) as exc:
        raise InvalidInputError(f"{path} is not a lift_terms result (no 'rows'): {exc}") from exc


def trial_grasp(grasps: Sequence[tg.Grasp], row: dict) -> tg.Grasp:
    """The grasp of trial ``row`` in ``grasps``, the plan of its model made again as
    :func:`object_trials` makes it (its rank; its correlation checked). InvalidInputError when
    it is not there: the planner changed since the trials ran."""
    g = grasps[row["rank"]] if row["rank"] < len(grasps) else None
    if g is None or abs(g.correlation - row["correlation"]) > 1e-6:
        raise InvalidInputError(f"{row['object']} seed {row['seed']}: grasp {row['rank']} is not the one of the "
                                "trials (the planner changed since lift_terms ran: run lift_terms again)")
    return g


def auc(values: Sequence[float | None], lifted: Sequence[bool]) -> float | None:
    """P(a lifted trial's value > a failed one's), ties half (the Mann-Whitney U over the pairs);
    None without a finite value on both sides."""
    x = np.array([np.nan if v is None else float(v) for v in values])
    y = np.asarray(lifted, bool)
    ok = np.isfinite(x)
    pos, neg = x[ok & y], x[ok & ~y]
    if not len(pos) or not len(neg):
        return None
    diff = pos[:, None] - neg[None, :]
    return float((np.count_nonzero(diff > 0) + 0.5 * np.count_nonzero(diff == 0)) / diff.size)


def summarise(rows: list[dict]) -> dict:
    """AUC per term (all trials; per pinch type without collisions) and lifts per tilt bin."""
    def aucs(sel: list[dict]) -> dict:
        return {t: auc([r[t] for r in sel], [r["success"] for r in sel]) for t in TERMS}
    by_tilt = {}
    for kind, sel in (("pinch", [r for r in rows if r["pinch"]]), ("other", [r for r in rows if not r["pinch"]])):
        by_tilt[kind] = [{"bin_deg": list(b), "trials": len(inb), "lifted": sum(r["success"] for r in inb)}
                         for b in TILT_BINS for inb in [[r for r in sel if b[0] <= r["tilt_deg"] < b[1]]]]
    return {
        "trials": len(rows), "lifted": sum(r["success"] for r in rows),
        "failures": dict(Counter(r["failure"] for r in rows if not r["success"])),
        "auc_all": aucs(rows),
        "auc_by_type": {t: aucs([r for r in rows if r["type"] == t and r["failure"] != "collided"]) for t in PINCHES},
        "by_tilt": by_tilt,
    }


def run(seeds: Sequence[int], top: int, objects: Sequence[str] | None = None, client: Any = None) -> dict:
    names = list(objects or library_object_names())
    found = run_tasks([Task((n, s), object_trials, (n, s, top)) for n in names for s in seeds], client,
                      desc="objects x seeds", unit="model")
    rows = [r for rs in found for r in rs]
    return {"seeds": list(seeds), "top": top, "objects": names, "rows": rows, "summary": summarise(rows)}


def _f(v: float | None) -> str:
    return "-" if v is None else f"{v:.2f}"


def markdown(res: dict) -> str:
    s = res["summary"]
    lines = ["# Which grasp terms predict the lift (issue 18 item 2)", "",
             f"{s['trials']} MuJoCo trials on four-view models of {len(res['objects'])} library objects "
             f"(scan seeds {', '.join(map(str, res['seeds']))}; the top {res['top']} grasps and {res['top']} at "
             f"random per model), {s['lifted']} lifted. AUC: the chance that a lifted grasp's value is above a "
             f"failed one's (0.5: no information; below 0.5: smaller values lift). Regenerate with "
             f"`python -m taskgrasp.experiments.lift_terms --out DIR --seeds {' '.join(map(str, res['seeds']))}`.", "",
             "| term | all trials | " + " | ".join(f"{t} (no collisions)" for t in PINCHES) + " |",
             "| --- | --- | " + " | ".join("---" for _ in PINCHES) + " |"]
    for t, what in TERMS.items():
        lines.append(f"| {what} | {_f(s['auc_all'][t])} | "
                     + " | ".join(_f(s["auc_by_type"][p][t]) for p in PINCHES) + " |")
    lines += ["", "Lifts by the closing axis's tilt from the table plane:", "",
              "| tilt (deg) | pinches (lateral, fingertip) | other types |", "| --- | --- | --- |"]
    for a, b in zip(s["by_tilt"]["pinch"], s["by_tilt"]["other"]):
        lines.append(f"| {a['bin_deg'][0]:g} - {a['bin_deg'][1]:g} | {a['lifted']} / {a['trials']} | "
                     f"{b['lifted']} / {b['trials']} |")
    lines += ["", "Failures: " + ", ".join(f"{k} {v}" for k, v in sorted(s["failures"].items(), key=str)), ""]
    return "\n".join(lines)


def plot(res: dict, path) -> None:
    plt = pyplot()
    s = res["summary"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    labels = [f"{b[0]:g}-{b[1]:g}" for b in TILT_BINS]
    x = np.arange(len(TILT_BINS))
    for k, (kind, off) in enumerate((("pinch", -0.2), ("other", 0.2))):
        rate = [d["lifted"] / d["trials"] if d["trials"] else np.nan for d in s["by_tilt"][kind]]
        ax.bar(x + off, rate, 0.4, label=f"{kind}es" if kind == "pinch" else "power, tripodal")
        for xi, d in zip(x + off, s["by_tilt"][kind]):
            if d["trials"]:
                ax.text(xi, 0.02, str(d["trials"]), ha="center", fontsize=7, color="white")
    ax.set_xticks(x, labels)
    ax.set_xlabel("closing axis tilt from the table plane (deg)")
    ax.set_ylabel("lift rate (bar label: trials)")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=8)
    names = list(TERMS)
    y = np.arange(len(names))
    vals = [np.nan if s["auc_all"][t] is None else s["auc_all"][t] for t in names]
    bx.barh(y, np.asarray(vals) - 0.5, left=0.5)
    bx.axvline(0.5, color="k", lw=0.8)
    bx.set_yticks(y, names, fontsize=8)
    bx.set_xlim(0.2, 0.8)
    bx.set_xlabel("AUC over all trials (0.5: no information)")
    save_figure(fig, path, f"what predicts the lift: {s['trials']} trials, {s['lifted']} lifted")


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 10], help="scan seeds of the models")
    parser.add_argument("--top", type=int, default=6, help="top grasps per model (and as many at random)")
    parser.add_argument("--objects", nargs="*", default=None)
    add_cluster_arguments(parser)
    args = parser.parse_args(argv)
    if args.top < 1:
        raise InvalidInputError(f"--top must be >= 1, got {args.top}")
    with cluster_from_args(args) as client:
        res = run(args.seeds, args.top, args.objects, client)
    write_results(args.out, res, "lift_terms.json", markdown, "lift_terms.md", plot, "lift_terms.png")


if __name__ == "__main__":
    run_main(main)
