"""Thesis tables 4.4 and 4.5 in simulation: complete autonomous missions (4.8.2, experiment 7).

Table 4.4: the tin can, the box and the cone, any grasp type the mission allows; table 4.5: the
cone with the power grasp only. Every row is ``--seeds`` missions (seeds 0 .. N-1) with the base
error of the thesis's experiments (up to 15 cm and 5 deg after every move). Reports per object
the successes, NBV scans, final-pose reselections, every timing column (mean, min - max over
the successful missions; planning over all), the compensated L2 error and the failure reasons,
beside the thesis's numbers, and the successes on the first Pick attempt. Writes
``tables_4_4_4_5.json``, ``tables_4_4_4_5.md`` and ``tables_4_4_4_5.png`` (successes and
failure kinds per row, planning compute per mission). ``--library`` adds a row for every other
library object (the whole library with the thesis's rows; ``--only`` still picks rows, and
``--name`` names the files):

    python -m taskgrasp.experiments.missions --out docs/experiments --library --seeds 10 \
        --workers 2 --name missions_library

    python -m taskgrasp.experiments.missions --out docs/experiments --seeds 10

On two worker processes (a local Dask cluster; ``--scheduler tcp://host:8786`` for a running
cluster instead), with the same results as one:

    python -m taskgrasp.experiments.missions --out docs/experiments --seeds 10 --workers 2

Or as two separate runs whose halves are merged into one table:

    python -m taskgrasp.experiments.missions --out /tmp/a --seeds 10
    python -m taskgrasp.experiments.missions --out /tmp/b --seeds 10 --first-seed 10
    python -m taskgrasp.experiments.missions --out docs/experiments \
        --merge /tmp/a/tables_4_4_4_5.json /tmp/b/tables_4_4_4_5.json
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from pathlib import Path
from collections.abc import Sequence
from typing import Any

import numpy as np

from taskgrasp.config import default_config, load_config
from taskgrasp.errors import InvalidInputError
from taskgrasp.mission.pick_failure import LIFT_TRIED
from taskgrasp.experiments.dispatch import Task, add_cluster_arguments, cluster_from_args, run_tasks
from taskgrasp.experiments.output import experiment_parser, run_main, save_figure, write_results
from taskgrasp.sim import library_object_names
from taskgrasp.simulation import simulated_mission
from taskgrasp.viz import pyplot

#: (table, object, grasp types or None for the mission's default, thesis rows: scans,
#: reselected, total, motion, base, nbv, pick, L2 cm)
THESIS = {
    ("4.4", "tin_can"): [(2, "No", 810, 613, 0.002, 11.496, 169.324, 15.4)],
    ("4.4", "box"): [(3, "No", 950, 733, 0.002, 14.360, 192.532, 9.6)],
    ("4.4", "cone"): [(3, "No", 993, 813, 0.001, 36.842, 135.298, 7.6)],
    ("4.5", "cone"): [(3, "Yes", 915, 807, 0.002, 53.449, 43.408, 10.6), (3, "No", 1124, 911, 0.001, 35.036, 170.96, 6.3),
                      (4, "Yes", 1181, 1040, 0.001, 57.517, 71.790, 11.1)],
}
ROWS = [("4.4", "tin_can", None), ("4.4", "box", None), ("4.4", "cone", None), ("4.5", "cone", ("power",))]


def library_rows() -> list[tuple[str, str, None]]:
    """A row (table "library", default grasp types) for every library object that :data:`ROWS`
    does not already run with the default types: with ROWS, the whole library."""
    done = {scene for _, scene, types in ROWS if types is None}
    return [("library", name, None) for name in library_object_names() if name not in done]
COLUMNS = ("total_run_s", "motion_execution_s", "base_planning_s", "nbv_planning_s", "pick_planning_s")


def pick_failures(events: Sequence[dict[str, Any]]) -> list[str]:
    """The failed Pick attempts of a mission's ``events``, in order, each as its class: the
    :class:`~taskgrasp.mission.PickFailure` of the transition out of Pick, with the backend's
    :class:`~taskgrasp.backend.GripFailure` in brackets for a lift that failed
    ("not_lifted (slipped)", "no_ranked_base", "collision (others_pushed)", ...)."""
    out = []
    for e in events:
        if e.get("kind") != "transition" or e.get("from") != "pick" or not e.get("failure"):
            continue  # not a Pick that failed (a drive, the lift itself)
        grip = e.get("grip")
        out.append(f"{e['failure']} ({grip})" if grip else str(e["failure"]))
    return out


#: The classes tables written before :class:`~taskgrasp.mission.PickFailure` used for a lift
#: tried (their ``pick_failures`` are the transition reasons' words).
_WORDS_LIFT_TRIED = ("did not lift", "the hand disturbed the scene")


def lifts_tried(run: dict[str, Any]) -> int | None:
    """How many times a mission's hand went to the object and closed: its failed lifts (and
    collisions) plus the lift itself; None for a run without ``pick_failures``."""
    if "pick_failures" not in run:
        return None
    tried = tuple(str(f) for f in LIFT_TRIED) + _WORDS_LIFT_TRIED
    return sum(1 for f in run["pick_failures"] if f.startswith(tried)) + int(bool(run["success"]))


def one_mission(scene: str, types: tuple[str, ...] | None, seed: int, base_error: tuple[float, float],
                config: Any = None) -> dict[str, Any]:
    """One mission (one task of the sweep): the mission.json keys (without the events), the
    reason, the Pick attempts, the grasp-planning, Clear Room planning and other compute (s), and
    the wall time (s)."""
    t0 = time.perf_counter()
    res = simulated_mission(scene, config, grasp_types=types, base_error=base_error, seed=seed).run()
    d = {k: v for k, v in res.to_dict().items() if k != "events"}
    d.update({"seed": seed, "reason": res.reason, "pick_attempts": res.pick_attempts,
              "planning_s": res.planning_s, "grasp_planning_s": res.timing["grasp_planning"],
              "other_compute_s": res.timing["other"],
              "clear_room_planning_s": res.timing["clear_room_planning"], "drive_contacts": res.drive_contacts,
              "pick_failures": pick_failures(res.events), "wall_s": time.perf_counter() - t0})
    return d


def run_missions(rows: Sequence[tuple[str, str, tuple[str, ...] | None]] = ROWS, seeds: int = 10,
                 base_error: tuple[float, float] | None = None, config: Any = None, first_seed: int = 0,
                 client: Any = None, progress: bool = True) -> list[dict[str, Any]]:
    """The missions of ``rows`` ((table, scene, grasp types or None), as :data:`ROWS`), seeds
    ``first_seed`` .. ``first_seed + seeds - 1`` each, one task per mission: in this process
    (``client`` None) or on the Dask cluster of ``client``; the same results either way
    (:mod:`taskgrasp.experiments.dispatch`). ``base_error`` (m, deg; default
    ``mission.base_error``) bounds the base's error after every move. Returns one dict per row
    (``table``, ``scene``, ``types``, ``summary``, ``runs``: per mission :func:`one_mission`'s
    keys), in the order of ``rows``. Raises InvalidInputError for ``seeds`` < 1 or
    ``first_seed`` < 0."""
    for name, v, low in (("seeds", seeds, 1), ("first_seed", first_seed, 0)):
        if isinstance(v, bool) or not isinstance(v, int) or v < low:
            raise InvalidInputError(f"{name} must be an integer >= {low}, got {v!r}")
    config = config or default_config()
    err = tuple(config.mission.base_error if base_error is None else base_error)
    tasks = [Task((scene, ",".join(types or ()), seed), one_mission, (scene, types, seed, err, config))
             for _, scene, types in rows for seed in range(first_seed, first_seed + seeds)]
    runs = run_tasks(tasks, client, desc="missions", unit="mission", progress=progress)
    out = []
    for k, (table, scene, types) in enumerate(rows):
        row_runs = runs[k * seeds:(k + 1) * seeds]
        out.append({"table": table, "scene": scene, "types": ", ".join(types) if types else "default",
                    "summary": summarise(row_runs), "runs": row_runs})
    return out


def summarise(runs: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in runs if r["success"]]

    def stat(key: str, rows: list[dict[str, Any]]) -> dict[str, float] | None:
        v = [r[key] for r in rows if r[key] is not None]
        return None if not v else {"mean": float(np.mean(v)), "min": float(np.min(v)), "max": float(np.max(v))}

    return {
        "missions": len(runs), "successes": len(ok),
        "first_attempt": sum(1 for r in ok if r["pick_attempts"] == 1),
        # Lifted by the first grasp the hand closed on (Pick attempts that found no plan do not
        # count); None for older tables without pick_failures.
        "first_lift": (sum(1 for r in ok if lifts_tried(r) == 1)
                       if all("pick_failures" in r for r in runs) else None),
        "pick_attempts": stat("pick_attempts", ok),
        "nbv_scans": stat("nbv_scans", ok), "reselected": sum(bool(r["final_pose_reselected"]) for r in ok),
        **{c: stat(c, ok) for c in COLUMNS},
        "planning_s_all": stat("planning_s", runs), "grasp_planning_s_all": stat("grasp_planning_s", runs),
        # Older tables have no Clear Room column (the tour did no planning).
        "clear_room_planning_s_all": (stat("clear_room_planning_s", runs)
                                      if all("clear_room_planning_s" in r for r in runs) else None),
        "l2_error_compensated_cm": stat("l2_error_compensated_cm", ok),
        "grasp_types": dict(Counter(r["grasp_type"] for r in ok)),
        "failures": dict(Counter(r["reason"] for r in runs if not r["success"])),
        # Why the first Pick attempt failed, where it did (older tables: not recorded).
        "first_failures": (dict(Counter(r["pick_failures"][0] for r in runs if r["pick_failures"]))
                           if all("pick_failures" in r for r in runs) else None),
        "collisions": int(sum(r["collisions"] for r in runs)),
        # Missions with a planned drive that touched the true scene (older tables: not probed).
        "drive_contact_missions": (int(sum(r["drive_contacts"] > 0 for r in runs))
                                   if all("drive_contacts" in r for r in runs) else None),
    }


def _fmt(s: dict[str, float] | None, digits: int = 1) -> str:
    if s is None:
        return "-"
    return f"{s['mean']:.{digits}f} ({s['min']:.{digits}f} - {s['max']:.{digits}f})"


def markdown(result: dict[str, Any]) -> str:
    m, deg = result["base_error"]
    first = result.get("first_seed", 0)
    library = any(r["table"] == "library" for r in result["rows"])
    lines = [
        "# Missions in simulation: " + ("library objects" if library else "tables 4.4 and 4.5, autonomous missions"),
        "",
        f"Every row: {result['seeds']} missions (seeds {first} - {first + result['seeds'] - 1}) of `taskgrasp mission` on the "
        f"simulated robot, base error up to {m * 100:.0f} cm / {deg:.0f} deg after every move, the defaults of "
        "the `mission:` section (docs/mission.md). Timing columns: mean (min - max) over the successful "
        "missions, in s; motion is simulated time (base, arm, wrist sweeps, MuJoCo's grasp and lift), planning "
        "is compute on this machine (2 shared cores). `planning (all)`: base + NBV + pick planning over every "
        "mission (target < 10 s); `Clear Room planning (all)`: the survey's IK, arm plans and exploration stops, "
        "over every mission; `drive contacts`: missions with a planned drive that touched the true scene (counted, "
        "not failed: `sim_robot.drive_contacts`). Thesis: the real robot, one mission per row. Regenerate with "
        f"`python -m taskgrasp.experiments.missions --out docs/experiments --seeds {result['seeds']}"
        + (f" --first-seed {first}" if first else "")
        + (" --library --only " + ",".join(r["scene"] for r in result["rows"]) if library else "")
        + (f" --name {result['name']}" if result.get("name", "tables_4_4_4_5") != "tables_4_4_4_5" else "") + "` "
        f"({result['elapsed_s']:.0f} s)." + (f" Configuration overlay: `{result['config']}`." if result.get("config")
                                             else ""),
        "",
        "| table | object | grasp types | successes | first attempt | first lift | Pick attempts | NBV scans | reselected "
        "| total run | motion | base planning "
        "| NBV planning | pick planning | planning (all) | Clear Room planning (all) | L2 compensated (cm) "
        "| grasps used | failures | first attempt failed | drive contacts |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
        "| --- | --- | --- |",
    ]
    for row in result["rows"]:
        s = row["summary"]
        fails = "; ".join(f"{k} ({v})" for k, v in s["failures"].items()) or "-"
        used = ", ".join(f"{k} {v}" for k, v in s["grasp_types"].items()) or "-"
        firsts = ("-" if s.get("first_failures") is None
                  else "; ".join(f"{k} ({v})" for k, v in s["first_failures"].items()) or "none")
        lines.append(
            f"| {row['table']} | {row['scene']} | {row['types']} | {s['successes']}/{s['missions']} | "
            f"{s.get('first_attempt', '-')} | {'-' if s.get('first_lift') is None else s['first_lift']} | "
            f"{_fmt(s.get('pick_attempts'))} | {_fmt(s['nbv_scans'])} | "
            f"{s['reselected']} | {_fmt(s['total_run_s'], 0)} | "
            f"{_fmt(s['motion_execution_s'], 0)} | {_fmt(s['base_planning_s'], 3)} | {_fmt(s['nbv_planning_s'], 2)} | "
            f"{_fmt(s['pick_planning_s'], 2)} | {_fmt(s['planning_s_all'], 2)} | "
            f"{_fmt(s.get('clear_room_planning_s_all'), 2)} | {_fmt(s['l2_error_compensated_cm'])} | {used} | {fails} | "
            f"{firsts} | "
            f"{'-' if s.get('drive_contact_missions') is None else s['drive_contact_missions']} |")
    lines += ["", "Thesis (real robot):", "",
              "| table | object | NBV scans | reselected | total run | motion | base planning | NBV planning | "
              "pick planning | L2 compensated (cm) |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for (table, obj), rows in THESIS.items():
        for r in rows:
            lines.append(f"| {table} | {obj} | {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]} | {r[5]} | {r[6]} | {r[7]} |")
    return "\n".join(lines) + "\n"


def merge(parts: list[dict[str, Any]]) -> dict[str, Any]:
    """One table from runs of consecutive seed ranges (``--first-seed``) with the same rows and
    base error: the runs joined row by row and summarised again. Raises InvalidInputError for
    fewer than two parts, other rows or base errors, or seed ranges that do not follow on."""
    if len(parts) < 2:
        raise InvalidInputError("merge: give at least two tables")
    parts = sorted(parts, key=lambda p: p.get("first_seed", 0))
    first = parts[0]
    rows = [(r["table"], r["scene"], r["types"]) for r in first["rows"]]
    nxt = first.get("first_seed", 0)
    for p in parts:
        if p.get("first_seed", 0) != nxt:
            raise InvalidInputError(f"merge: seeds do not follow on: a table starts at {p.get('first_seed', 0)}, "
                                    f"expected {nxt}")
        nxt += p["seeds"]
        if [(r["table"], r["scene"], r["types"]) for r in p["rows"]] != rows:
            raise InvalidInputError("merge: the tables have different rows")
        if list(p["base_error"]) != list(first["base_error"]):
            raise InvalidInputError(f"merge: base errors differ ({p['base_error']} and {first['base_error']})")
    out: dict[str, Any] = {"seeds": nxt - first.get("first_seed", 0), "first_seed": first.get("first_seed", 0),
                           "base_error": list(first["base_error"]), "config": first.get("config"),
                           "elapsed_s": sum(p.get("elapsed_s", 0.0) for p in parts), "rows": []}
    for k, (table, scene, types) in enumerate(rows):
        runs = [run for p in parts for run in p["rows"][k]["runs"]]
        out["rows"].append({"table": table, "scene": scene, "types": types, "summary": summarise(runs), "runs": runs})
    return out


def failure_kind(run: dict[str, Any]) -> str:
    """A short name for how a failed mission ``run`` (a row's record) ended: "collision" (the
    mission counted one), "Pick attempts spent" (``mission.max_pick_attempts`` failed attempts,
    failed lifts among them), the lift's outcome in MuJoCo (slipped, knocked_over, ...: tables
    from before a failed lift went back to modelling), "no grasp" or "other"."""
    reason = run["reason"]
    if run.get("collisions", 0) > 0:
        return "collision"
    end = run.get("end")  # tables from before the mission wrote its end as a name: the reason's text
    if end == "pick_attempts_spent" or (end is None and "Pick attempts failed" in reason):
        return "Pick attempts spent"
    if end in ("no_grasp_views_spent", "no_grasp_modelling_ended"):
        return "no grasp"
    if "did not lift" in reason and "(" in reason:
        return reason.rsplit("(", 1)[1].rstrip(")")
    return "no grasp" if "no usable grasp" in reason else "other"


def plot(result: dict[str, Any], path: Path) -> None:
    """PNG: per row, the successes and the failures by kind (stacked bars), and every mission's
    planning compute (base + NBV + pick, s) against the 10 s target."""
    plt = pyplot()

    rows = result["rows"]
    labels = [f"{r['table']} {r['scene']}" + ("" if r["types"] == "default" else f" ({r['types']})") for r in rows]
    kinds = sorted({failure_kind(x) for r in rows for x in r["runs"] if not x["success"]})
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5), dpi=100)
    y = np.arange(len(rows))
    left = np.array([sum(x["success"] for x in r["runs"]) for r in rows], float)
    a.barh(y, left, color="tab:green", label="lifted")
    for k, color in zip(kinds, plt.cm.Set2.colors):
        n = np.array([sum(1 for x in r["runs"] if not x["success"] and failure_kind(x) == k) for r in rows],
                     float)
        a.barh(y, n, left=left, color=color, label=k)
        left += n
    a.set_yticks(y, labels)
    a.invert_yaxis()
    a.set_xlabel("missions")
    a.set_title(f"outcomes, seeds {result.get('first_seed', 0)} - {result.get('first_seed', 0) + result['seeds'] - 1}")
    a.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=4)
    for i, r in enumerate(rows):
        t = np.array([x["planning_s"] for x in r["runs"]], float)
        b.scatter(t, np.full(len(t), i) + np.linspace(-0.2, 0.2, len(t)), s=12,
                  c=["tab:green" if x["success"] else "tab:red" for x in r["runs"]])
    b.axvline(10.0, color="k", ls="--", lw=1, label="target 10 s")
    b.set_yticks(y, labels)
    b.invert_yaxis()
    b.set_xlabel("planning compute a mission, s (green lifted, red failed)")
    b.set_title("base + NBV + pick planning")
    b.legend(fontsize=8)
    what = "missions" if any(r["table"] == "library" for r in rows) else "tables 4.4 / 4.5"
    save_figure(fig, path, f"{what} in simulation, base error {result['base_error'][0]:g} m / "
                 f"{result['base_error'][1]:g} deg")


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0, help="seeds first .. first + seeds - 1")
    parser.add_argument("--base-error", default=None, metavar="M,DEG",
                        help="default: mission.base_error")
    parser.add_argument("--only", default=None, help="comma-separated objects to run (default all rows)")
    parser.add_argument("--library", action="store_true",
                        help="rows for every library object besides the thesis's (default types)")
    parser.add_argument("--config", type=Path, default=None, help="a YAML file overlaid on defaults.yaml")
    parser.add_argument("--name", default="tables_4_4_4_5", help="base name of the JSON and Markdown files")
    parser.add_argument("--merge", type=Path, nargs="+", default=None, metavar="JSON",
                        help="merge these tables (consecutive seed ranges) into --out instead of running")
    add_cluster_arguments(parser)
    args = parser.parse_args(argv)
    if args.merge is not None:
        result = merge([json.loads(p.read_text()) for p in args.merge])
    else:
        with cluster_from_args(args) as client:
            result = run_table(args, client)
    result["name"] = args.name  # the regenerate command in the Markdown names the files
    write_results(args.out, result, f"{args.name}.json", markdown, f"{args.name}.md", plot, f"{args.name}.png")


def run_table(args: argparse.Namespace, client: Any = None) -> dict[str, Any]:
    """The missions of every row asked for (``--only``), seeds ``--first-seed`` on."""
    config = load_config(args.config)
    err = config.mission.base_error if args.base_error is None else tuple(
        float(v) for v in args.base_error.split(","))
    rows = [r for r in ROWS + (library_rows() if args.library else [])
            if args.only is None or r[1] in args.only.split(",")]
    t0 = time.perf_counter()
    result: dict[str, Any] = {"seeds": args.seeds, "first_seed": args.first_seed, "base_error": list(err),
                              "config": None if args.config is None else str(args.config)}
    result["rows"] = run_missions(rows, args.seeds, err, config, args.first_seed, client)
    result["elapsed_s"] = time.perf_counter() - t0
    return result


if __name__ == "__main__":
    run_main(main)
