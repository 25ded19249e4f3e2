"""Thesis table 4.2 in simulation: lateral / tripodal / power grasp counts for every object of
the library at the table's three settings (V_res 1 cm at pi/6, 1 cm at pi/12, 0.75 cm at pi/6).

Each object stands alone on the table; its complete model is ``--points`` points sampled on the
true surfaces with their true normals (the thesis used complete YCB models), and the planner
runs with the SDH types, table 4.1's search and the table filter. Writes ``counts.json``,
``table_4_2.md`` (ours beside the thesis's numbers) and ``table_4_2.png`` to ``--out``.

    python -m taskgrasp.experiments.grasp_counts --out out/table_4_2
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

import taskgrasp as tg
from taskgrasp.experiments.dispatch import Task, add_cluster_arguments, cluster_from_args, run_tasks
from taskgrasp.experiments.output import experiment_parser, run_main, save_figure, write_results
from taskgrasp.sim import preset_names
from taskgrasp.viz import GRASP_COLORS, pyplot

SETTINGS = [  # (label, voxel m, bin deg), the columns of table 4.2
    ("V 1 cm, pi/6", 0.01, 30.0),
    ("V 1 cm, pi/12", 0.01, 15.0),
    ("V 0.75 cm, pi/6", 0.0075, 30.0),
]
TYPES = ("lateral", "tripodal", "power")

# Table 4.2 of the thesis (YCB models): L / T / P per setting.
THESIS = {
    "cracker_box": [(5, 3, 0), (9, 3, 0), (67, 43, 0)],
    "sugar_box": [(7, 0, 0), (25, 0, 0), (66, 7, 0)],
    "chips_can": [(15, 27, 4), (40, 43, 7), (152, 36, 111)],
    "tomato_soup_can": [(2, 40, 0), (11, 40, 0), (13, 78, 0)],
    "tuna_can": [(0, 0, 0), (0, 0, 0), (0, 13, 0)],
    "softball": [(0, 133, 0), (0, 139, 0), (2, 292, 0)],
    "baseball": [(0, 42, 0), (0, 43, 0), (1, 202, 0)],
    "mustard_bottle": [(22, 1, 0), (64, 0, 0), (104, 150, 8)],
    "bleach_cleanser": [(12, 41, 2), (58, 15, 3), (152, 88, 57)],
    "window_cleaner": [(1, 15, 0), (7, 0, 0), (6, 4, 0)],
    "orange": [(0, 1, 0), (0, 4, 0), (0, 392, 0)],
    "pear": [(0, 11, 0), (0, 3, 0), (16, 37, 0)],
    "banana": [(1, 0, 0), (1, 0, 0), (14, 11, 0)],
}


def library_objects() -> list[str]:
    scenes = {"cluttered_room", "tin_can_drill", "tin_can_lying"}
    return [n for n in preset_names() if n not in scenes]


def one_count(name: str, points: int, seed: int, label: str, voxel: float, bin_deg: float) -> dict:
    """One task: the grasps of every SDH type on object ``name``'s complete model (``points``
    samples of its true surface, seed ``seed``) at one setting (``voxel`` m, ``bin_deg`` deg)."""
    scene = tg.Scene.preset(name)
    cloud, _ = scene.sample_surface(points, seed=seed)
    planner = tg.GraspPlanner("sdh", {"voxel": voxel, "bin_deg": bin_deg, "quality": False})
    plan = planner.plan(cloud, table=scene.table_height, task=None)
    return {
        "setting": label, "voxel_m": voxel, "bin_deg": bin_deg,
        "counts": {t: plan.counts.get(t, 0) for t in TYPES},
        "orientations_kept": plan.stats["orientations_kept"],
        "search_s": sum(plan.stats["timing_s"][k] for k in
                        ("stage1_histograms", "stage2a_correlation", "stage2b_verification")),
    }


def run(objects: list[str], points: int, seed: int, client: Any = None) -> dict:
    """Table 4.2 for ``objects`` (preset names): one task per object and setting, in this
    process (``client`` None) or on the Dask cluster of ``client``, the same counts either way."""
    tasks = [Task((name, label), one_count, (name, points, seed, label, voxel, bin_deg))
             for name in objects for label, voxel, bin_deg in SETTINGS]
    cells = run_tasks(tasks, client, desc="table 4.2", unit="plan")
    n = len(SETTINGS)
    rows = {name: cells[k * n:(k + 1) * n] for k, name in enumerate(objects)}
    return {"points": points, "seed": seed, "settings": [s[0] for s in SETTINGS], "objects": rows}


def markdown(result: dict) -> str:
    head = " | ".join(f"{s} ours" for s in result["settings"])
    thesis_head = " | ".join(f"{s} thesis" for s in result["settings"])
    lines = [
        "# Table 4.2 in simulation: grasp counts L / T / P",
        "",
        f"Complete models: {result['points']} points on the true surfaces with true normals, SDH "
        "types, table 4.1's search, table filter, neighbour suppression on. Thesis numbers are for "
        "the YCB models (its table 4.2); objects it did not list show a dash. Regenerate with "
        "`python -m taskgrasp.experiments.grasp_counts --out DIR`.",
        "",
        f"| object | {head} | {thesis_head} |",
        "| --- | " + " | ".join(["---"] * (2 * len(result["settings"]))) + " |",
    ]
    for name, rows in result["objects"].items():
        ours = [" / ".join(str(r["counts"][t]) for t in TYPES) for r in rows]
        theirs = [" / ".join(map(str, v)) for v in THESIS[name]] if name in THESIS else ["-"] * len(rows)
        lines.append(f"| {name} | " + " | ".join(ours) + " | " + " | ".join(theirs) + " |")
    lines.append("")
    return "\n".join(lines)


def plot(result: dict, path: Path) -> None:
    plt = pyplot()
    names = list(result["objects"])
    fig, axes = plt.subplots(1, len(result["settings"]), figsize=(15, 5), dpi=100, sharey=True)
    for k, ax in enumerate(np.atleast_1d(axes)):
        left = np.zeros(len(names))
        for t in TYPES:
            vals = np.array([result["objects"][n][k]["counts"][t] for n in names], float)
            ax.barh(names, vals, left=left, color=GRASP_COLORS[t], label=t)
            left += vals
        ax.set_title(result["settings"][k])
        ax.set_xlabel("grasps")
    np.atleast_1d(axes)[0].legend(fontsize=8)
    save_figure(fig, path, "grasp counts per type (table 4.2 in simulation)")


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--points", type=int, default=20000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--objects", default=None, help="comma-separated subset of the library")
    add_cluster_arguments(parser)
    args = parser.parse_args(argv)
    objects = args.objects.split(",") if args.objects else library_objects()
    with cluster_from_args(args) as client:
        result = run(objects, args.points, args.seed, client)
    write_results(args.out, result, "counts.json", markdown, "table_4_2.md", plot, "table_4_2.png")


if __name__ == "__main__":
    run_main(main)
