"""Thesis table 4.3 in simulation: grasp-and-lift trials of planned grasps in MuJoCo.

For the tin can standing and lying, the box, the cone, the spray bottle, the drill and the
banana, each alone on the table: a partial model from four wrist-Hokuyo sweeps pi/4 apart
(azimuths 112.5 - 247.5 deg, centred on the robot's side of the object, exact sensor poses, as
``taskgrasp scan --views 4 --crop``), grasps planned with the thesis's integrated-experiment
settings (V_res 1.5 cm, roll [0, 2 pi), pitch 0, yaw 0 at pi/6; the banana also at pitch
-pi/2), and ten trials per object and grasp type: each picks one of that type's grasps at
random (as the thesis's robot did) and adds a pose error. Reports success/trials, pushes and the
feasible L / P / T counts beside the thesis's numbers. Then the success rate of the planner's
top grasp (default settings) on every library object.

    python -m taskgrasp.experiments.grasp_trials --out out/table_4_3
"""

from __future__ import annotations

import functools
import json
import time
from dataclasses import replace
from typing import Any

import numpy as np

import taskgrasp as tg
from taskgrasp.experiments.dispatch import Task, add_cluster_arguments, cluster_from_args, run_tasks
from taskgrasp.experiments.output import experiment_parser, run_main
from taskgrasp.errors import InvalidInputError
from taskgrasp.physics import GraspTrial, TrialResult, checked_first, reconstruction_lifts, wilson_interval
from taskgrasp.physics.batch import summary
from taskgrasp.sim import library_object_names

TYPES_LPT = ("lateral", "power", "tripodal")  # the thesis's column order "L / P / T"


#: Search of table 4.3 (bottom of table 4.1): V_res 1.5 cm, roll [0, 2 pi), one pitch, yaw 0, pi/6.
def thesis_params(pitch_deg: float) -> dict:
    return {
        "voxel": 0.015,
        "bin_deg": 30.0,
        "search": {
            "roll_deg": [0.0, 360.0],
            "pitch_deg": {"values": [pitch_deg]},
            "yaw_deg": {"values": [0.0]},
        },
    }


#: (scene, label, pitch deg, [(type, thesis successes, thesis trials)], thesis feasible L/P/T, thesis L2 error)
THESIS_ROWS = [
    ("tin_can", "vertical tin", 0.0, [("lateral", 10, 10), ("power", 10, 10)], (56, 6, 0), "12cm"),
    ("tin_can_lying", "horizontal tin (side on)", 0.0, [("tripodal", 10, 10)], (6, 0, 3), "9cm"),
    ("tin_can_end_on", "horizontal tin (end on)", 0.0, [("tripodal", 10, 10)], (6, 0, 3), "9cm"),
    ("box", "box", 0.0, [("lateral", 10, 10)], (84, 0, 0), "9cm"),
    ("cone", "cone", 0.0, [("lateral", 10, 10), ("power", 10, 10)], (280, 9, 0), "9cm"),
    ("spray_bottle", "spray bottle", 0.0, [("lateral", 10, 10)], (86, 0, 0), "5cm"),
    ("drill", "drill", 0.0, [("lateral", 10, 10)], (1, 0, 0), "9cm"),
    ("banana", "banana", 0.0, [], (0, 0, 0), "N/A"),
    ("banana", "banana", -90.0, [("lateral", 10, 10)], (5, 0, 0), "10cm"),
    (
        "banana",
        "banana, lateral frame 4 cm forward",
        -90.0,
        [("lateral", 10, 10)],
        (5, 0, 0),
        "10cm",
    ),
]

#: Rows planned with the thesis's fix for the banana (4.8.2): the lateral type's grasp frame
#: moved 4 cm forward to the fingertips, so that top-down grasps stop short of the table.
FORWARD_LATERAL = {"banana, lateral frame 4 cm forward": 0.04}


def gripper_for(label: str) -> tg.GripperModel:
    """The SDH, with the lateral type's frame moved forward for the rows that ask for it: the
    contacts lie ``shift`` m in front of the robot's grasp frame G (T_g_G = translation -shift
    along the approach)."""
    sdh = tg.GripperModel.sdh()
    shift = FORWARD_LATERAL.get(label)
    if shift is None:
        return sdh
    offset = np.eye(4)
    offset[2, 3] = -shift
    types = dict(sdh.types)
    types["lateral"] = replace(types["lateral"], frame_offset=offset)
    return tg.GripperModel(sdh.name, types)


#: Scenes of this experiment that are not presets: the lying tin can turned end-on to the robot
#: (its axis along x, pointing at the robot), the pose in which a yaw-0 approach meets its end
#: face, as the thesis's tripodal grasps on the horizontal tin imply.
EXTRA_SCENES = {
    "tin_can_end_on": {
        "name": "tin_can_end_on",
        "objects": [{"library": "tin_can", "rpy_deg": [90, 0, 90]}],
    }
}


def make_scene(name: str) -> tg.Scene:
    if name in EXTRA_SCENES:
        return tg.Scene.from_spec(EXTRA_SCENES[name])
    return tg.Scene.preset(name)


def partial_model(scene: tg.Scene, views: int = 4, seed: int = 0, object_map: Any = None) -> tg.PointCloud:
    """Four sweeps pi/4 apart around the robot's side (azimuth 180 deg), merged at their exact
    poses and cropped to the object region; each sweep also goes into ``object_map`` (an
    :class:`~taskgrasp.mapping.ObjectMap` of the scene, when given), whose unseen cells are then
    those of the model."""
    az0, el, dist = scene._config.scan.view
    pts, nrm = [], []
    T_region, size = scene.object_region
    for k in range(views):
        az = az0 + 45.0 * (k - (views - 1) / 2)
        scan = scene.scan(view=(az, el, dist), seed=seed + k)
        if object_map is not None:
            object_map.insert_scan(scan)
        cloud = scan.cloud()
        rel = (cloud.points - T_region[:3, 3]) @ T_region[:3, :3]
        keep = np.all(np.abs(rel) <= np.asarray(size) / 2, axis=1)
        pts.append(cloud.points[keep])
        nrm.append(cloud.normals[keep])
    return tg.PointCloud(np.vstack(pts), np.vstack(nrm))


@functools.lru_cache(maxsize=4)
def _scene_and_trial(scene_name: str) -> tuple[tg.Scene, GraspTrial]:
    """The scene and its MuJoCo trial, built once per process (the hand's and objects' convex
    decomposition takes seconds; every trial on a scene reuses it)."""
    scene = make_scene(scene_name)
    return scene, GraspTrial(scene, "sdh")


def plan_row(scene_name: str, label: str, pitch: float, thesis_types: tuple[str, ...], trials_per_type: int,
             seed: int) -> dict:
    """One task: a row's four-view partial model (seed ``seed``), its grasps at the thesis's
    settings (pitch ``pitch_deg``), and the grasps its trials will run: per grasp type, drawn at
    random from that type's grasps (generator seeded with ``seed``, drawn in type order as the
    table's trials are numbered)."""
    scene = make_scene(scene_name)
    cloud = partial_model(scene, seed=seed)
    plan = tg.GraspPlanner(gripper_for(label), thesis_params(pitch)).plan(cloud, table="auto", task=None)
    feasible = {t: plan.counts.get(t, 0) for t in TYPES_LPT}
    rng = np.random.default_rng(seed)
    chosen = {}
    for t in [t for t in TYPES_LPT if feasible[t] > 0 or t in thesis_types]:
        grasps = plan.of_type(t)
        chosen[t] = [grasps[int(rng.integers(len(grasps)))] for _ in range(trials_per_type if grasps else 0)]
    return {"points": len(cloud), "feasible": feasible, "chosen": chosen}


def one_trial(scene_name: str, grasp: tg.Grasp, seed: int, pose_error: tuple[float, float]) -> TrialResult:
    """One task: the MuJoCo grasp-and-lift trial of ``grasp`` (poses in W) in ``scene_name``
    with seed ``seed`` and the pose error (m, deg) in a random direction."""
    return _scene_and_trial(scene_name)[1].run(grasp, seed=seed, pose_error=pose_error)


def run_table(trials_per_type: int, pose_error: tuple[float, float], seed: int, client: Any = None) -> list[dict]:
    """Table 4.3: one task per row's planning, then one task per trial (the k-th trial of a row
    and type with seed ``seed`` + k), in this process (``client`` None) or on the Dask cluster of
    ``client``, the same results either way."""
    plans = run_tasks([Task((k,), plan_row, (scene, label, pitch, tuple(t for t, _, _ in th), trials_per_type, seed))
                       for k, (scene, label, pitch, th, _, _) in enumerate(THESIS_ROWS)],
                      client, desc="table 4.3 planning", unit="row")
    jobs = [(k, t, i) for k, p in enumerate(plans) for t, gs in p["chosen"].items() for i in range(len(gs))]
    trials = run_tasks([Task((k, t, i), one_trial, (THESIS_ROWS[k][0], plans[k]["chosen"][t][i], seed + i, pose_error))
                        for k, t, i in jobs], client, desc="table 4.3 trials", unit="trial")
    results: dict[tuple[int, str], list[TrialResult]] = {}
    for (k, t, _), r in zip(jobs, trials):
        results.setdefault((k, t), []).append(r)
    rows = []
    for k, (scene_name, label, pitch, thesis_types, thesis_feasible, l2) in enumerate(THESIS_ROWS):
        thesis_by_type = {t: (s, n) for t, s, n in thesis_types}
        per_type = {}
        for t in plans[k]["chosen"]:
            rs = results.get((k, t), [])
            per_type[t] = {**summary(rs), "thesis": thesis_by_type.get(t), "lift_m": [r.lift_m for r in rs],
                           "failure_list": [r.failure_name for r in rs]}
        rows.append({"scene": scene_name, "label": label, "pitch_deg": pitch, "points": plans[k]["points"],
                     "feasible": plans[k]["feasible"], "thesis_feasible": dict(zip(TYPES_LPT, thesis_feasible)),
                     "thesis_l2_error": l2, "types": per_type})
    return rows


def library_objects() -> list[str]:
    return library_object_names()


def top_grasp(name: str, seed: int, physics_check: int = 0) -> dict:
    """One task: the planner's best grasp (default settings) on object ``name``'s four-view
    partial model, executed once in MuJoCo without pose error. ``physics_check`` K > 0: also the
    grasp first after the reconstruction check of the top K (docs/grasp.md "Physics on the
    reconstruction": those that lift the model's hull first, then the unchecked, then the failed),
    executed the same way (``checked_*``)."""
    scene = tg.Scene.preset(name)
    cloud = partial_model(scene, seed=seed)
    plan = tg.GraspPlanner("sdh").plan(cloud, table="auto", task=None)
    if not plan.grasps:
        return {"grasps": 0, "success": False, "failure": "no grasp", "type": None}
    trial = GraspTrial(scene, "sdh")
    r = trial.run(plan.grasps[0], seed=seed)
    out = {"grasps": len(plan.grasps), "type": r.grasp_type, "success": r.success, "lift_m": r.lift_m,
           "pushed": r.pushed, "failure": r.failure_name, "mass_kg": r.mass_kg, "contacts": r.contacts}
    if physics_check > 0:
        k = min(physics_check, len(plan.grasps))
        passed: list[bool | None] = list(reconstruction_lifts(cloud.points, plan.table.plane, plan.grasps[:k],
                                                              seed=seed))
        first = checked_first(passed + [None] * (len(plan.grasps) - k))[0]
        rc = r if first == 0 else trial.run(plan.grasps[first], seed=seed)
        out.update(checked_rank=first, checked_passed=sum(v is True for v in passed), checked_success=rc.success,
                   checked_failure=rc.failure_name, checked_type=rc.grasp_type)
    return out


def run_top_grasps(seed: int, client: Any = None, objects: list[str] | None = None, physics_check: int = 0) -> dict:
    """The top grasp of every library object (or of ``objects``), one task per object
    (``physics_check`` as in :func:`top_grasp`)."""
    names = library_objects() if objects is None else list(objects)
    found = run_tasks([Task((n,), top_grasp, (n, seed, physics_check)) for n in names], client,
                      desc="top grasp per object", unit="object")
    rows = dict(zip(names, found))
    n, s = len(rows), sum(r["success"] for r in rows.values())
    lo, hi = wilson_interval(s, n)
    out = {
        "objects": rows,
        "successes": s,
        "trials": n,
        "success_rate": s / n,
        "wilson_95": [lo, hi],
    }
    if physics_check > 0:
        out["physics_check"] = physics_check
        out["checked_successes"] = sum(bool(r.get("checked_success")) for r in rows.values())
    return out


def _cell(t: dict | None) -> str:
    return "-" if t is None else f"({t['successes']})/{t['trials']}"


def markdown(result: dict) -> str:
    pe = result["pose_error"]
    lines = [
        "# Table 4.3 in simulation: grasp-and-lift trials",
        "",
        "Partial models from four wrist-Hokuyo sweeps pi/4 apart around the robot's side (azimuths "
        "112.5 - 247.5 deg, elevation 30 deg, 1.2 m; exact sensor poses), SDH grasps planned at the "
        "thesis's settings (V_res 1.5 cm, roll [0, 2pi), pitch 0 (banana also -pi/2), yaw 0, pi/6; "
        "taskgrasp's 5 deg soft bins), then per object and grasp type "
        f"{result['trials_per_type']} MuJoCo trials, each on a grasp drawn at random from that type's "
        f"grasps, with a pose error of {pe[0] * 100:g} cm and {pe[1]:g} deg in random directions "
        "(docs/physics.md). The last banana row moves the lateral type's grasp frame 4 cm "
        "forward to the fingertips, the thesis's own fix for top-down grasps whose fingers hit the table. "
        "Success: lifted >= 9 cm and still in the hand after the 2 s hold. "
        "Push / bump: the object moved > 1 cm or tilted > 10 deg before the lift. Thesis: real "
        "objects, its table 4.3. Regenerate with `python -m taskgrasp.experiments.grasp_trials "
        "--out DIR`" + f" ({result['elapsed_s']:.0f} s).",
        "",
        "| object | pitch | grasp type | ours (success)/trials | pushes | failures | feasible L / P / T ours "
        "| thesis (success)/trials | thesis feasible L / P / T |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    if not result["table"]:  # --skip-table: the top-grasp run alone
        lines = ["# Table 4.3 in simulation: the planner's top grasp on every library object", "",
                 "The rows' trials were skipped (`--skip-table`); partial models as table_4_3.md describes.", ""]
    else:
        for row in result["table"]:
            feas = " / ".join(str(row["feasible"][t]) for t in TYPES_LPT)
            thesis_feas = " / ".join(str(row["thesis_feasible"][t]) for t in TYPES_LPT)
            if not row["types"]:
                lines.append(
                    f"| {row['label']} | {row['pitch_deg']:g} | none | (0)/0 | - | - | {feas} | (0)/0 | {thesis_feas} |"
                )
            for t, v in row["types"].items():
                fails = ", ".join(f"{k} {n}" for k, n in v["failures"].items() if n) or "-"
                th = v["thesis"]
                thesis_cell = "-" if th is None else f"({th[0]})/{th[1]}"
                lines.append(
                    f"| {row['label']} | {row['pitch_deg']:g} | {t} | {_cell(v)} | {v['pushed']} | {fails} | "
                    f"{feas} | {thesis_cell} | {thesis_feas} |"
                )
        tot_s = sum(v["successes"] for row in result["table"] for v in row["types"].values())
        tot_n = sum(v["trials"] for row in result["table"] for v in row["types"].values())
        lo, hi = wilson_interval(tot_s, tot_n)
        th = [v for row in result["table"] for v in row["types"].values() if v["thesis"] is not None]
        th_s, th_n = sum(v["successes"] for v in th), sum(v["trials"] for v in th)
        tlo, thi = wilson_interval(th_s, th_n)
        lines += [
            "",
            f"All rows: {tot_s}/{tot_n} lifted (Wilson 95 % [{lo:.2f}, {hi:.2f}]). The rows the thesis "
            f"ran (object and grasp type as in its table): {th_s}/{th_n} (Wilson 95 % [{tlo:.2f}, {thi:.2f}]); "
            "the thesis: 90/90 on the real robot.",
            "",
        ]
    top = result.get("top_grasp")
    if top:
        lines += [
            "## The planner's top grasp on every library object",
            "",
            "Same four-view partial model, the planner's default settings (1 cm voxels, the full "
            "orientation search, no task), its best grasp executed once without pose error.",
            "",
            f"Success rate {top['successes']}/{top['trials']} = {top['success_rate']:.2f} "
            f"(Wilson 95 % [{top['wilson_95'][0]:.2f}, {top['wilson_95'][1]:.2f}]).",
            "",
            "| object | grasps | top grasp type | lifted | lift (cm) | pushed | failure | mass (kg) |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for name, r in top["objects"].items():
            if r["type"] is None:
                lines.append(f"| {name} | 0 | - | no | - | - | no grasp | - |")
                continue
            lines.append(
                f"| {name} | {r['grasps']} | {r['type']} | {'yes' if r['success'] else 'no'} | "
                f"{r['lift_m'] * 100:.1f} | {'yes' if r['pushed'] else 'no'} | {r['failure'] or '-'} | "
                f"{r['mass_kg']:.2f} |"
            )
        lines.append("")
        if top.get("physics_check"):
            k = top["physics_check"]
            lines += [f"With the physics check of the top {k} (docs/grasp.md \"Physics on the reconstruction\": "
                      "those that lift the model's hull in MuJoCo first): the first grasp lifted "
                      f"{top['checked_successes']}/{top['trials']} (the top grasp {top['successes']}/{top['trials']}).",
                      "", "| object | grasps lifting the hull | first grasp's rank | lifted | failure |",
                      "| --- | --- | --- | --- | --- |"]
            for name, r in top["objects"].items():
                if "checked_rank" in r:
                    lines.append(f"| {name} | {r['checked_passed']} / {min(k, r['grasps'])} | {r['checked_rank']} | "
                                 f"{'yes' if r['checked_success'] else 'no'} | {r['checked_failure'] or '-'} |")
            lines.append("")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--trials", type=int, default=10, help="trials per object and grasp type")
    parser.add_argument("--pose-error", default="0.005,2", metavar="M,DEG")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--skip-top", action="store_true", help="skip the top-grasp run over the library"
    )
    parser.add_argument("--skip-table", action="store_true", help="skip the trials of the table's rows")
    parser.add_argument("--physics-check", type=int, default=0, metavar="K",
                        help="top-grasp run: also the first grasp after the reconstruction check of the top K")
    parser.add_argument(
        "--markdown-only",
        action="store_true",
        help="rewrite table_4_3.md from the table_4_3.json in --out without running anything",
    )
    add_cluster_arguments(parser)
    args = parser.parse_args(argv)
    if args.markdown_only:
        result = json.loads((args.out / "table_4_3.json").read_text())
        (args.out / "table_4_3.md").write_text(markdown(result))
        print(f"wrote {args.out}/table_4_3.md")
        return
    if args.physics_check < 0:
        raise InvalidInputError(f"--physics-check must be >= 0, got {args.physics_check}")
    m, deg = (float(v) for v in args.pose_error.split(","))
    t0 = time.perf_counter()
    with cluster_from_args(args) as client:
        result = {
            "trials_per_type": args.trials,
            "pose_error": [m, deg],
            "seed": args.seed,
            "table": [] if args.skip_table else run_table(args.trials, (m, deg), args.seed, client),
        }
        if not args.skip_top:
            result["top_grasp"] = run_top_grasps(args.seed, client, physics_check=args.physics_check)
    result["elapsed_s"] = time.perf_counter() - t0
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "table_4_3.json").write_text(json.dumps(result, indent=1))
    (args.out / "table_4_3.md").write_text(markdown(result))
    print(f"wrote {args.out}/table_4_3.json, table_4_3.md")


if __name__ == "__main__":
    run_main(main)
