"""Which map and which lidars the base localisation should use (issue 19; docs/localisation.md):
outside a mission, the simulated robot starts at W's origin, takes a Velodyne turn into W, then
drives to ``--stops`` random goals in the room (each ending off by the base error) and at each
localises with every combination of the map (W's leaf centres, or the returns' centroid per W
leaf) and the scans (the Velodyne turn, the SICK scan, both), against the same W. The turn is
then inserted into W from the pose the default (centroids, both) estimated, as the mission does.
Writes ``localisation_maps.json``, ``.md`` and ``.png``:

    python -m taskgrasp.experiments.localisation_maps --out docs/experiments \\
        --scenes tin_can,cluttered_room --seeds 2 --stops 8

Errors: planar distance (cm) and yaw (deg) between the true base pose and the estimate (the
believed pose when untrusted), median and p95 over the stops.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from taskgrasp.config import default_config
from taskgrasp.experiments.output import experiment_parser, run_main, save_figure, write_results
from taskgrasp.localisation import BaseLocaliser, LeafCentroids, planar_error, region_box
from taskgrasp.mapping import WorldOctree, lidar_gate
from taskgrasp.robot import Robot
from taskgrasp.sim import Scene
from taskgrasp.sim.contact import BaseContactChecker
from taskgrasp.sim.robot import SimulatedRobot, planar_pose
from taskgrasp.viz import pyplot

__all__ = ["VARIANTS", "run", "markdown", "plot", "main"]

#: (map, scans) combinations compared; the first is the mission's default
VARIANTS = [("centroids", "both"), ("centroids", "velodyne"), ("centroids", "sick"), ("leaf centres", "both")]


def _stops(scene_name: str, seed: int, stops: int, bar: Any) -> list[dict[str, Any]]:
    cfg = default_config()
    scene = Scene.load(scene_name, cfg)
    sim = SimulatedRobot(scene, Robot.load(config=cfg), cfg, seed=seed, base_error=(0.15, 5.0))
    world = WorldOctree.from_config(cfg)
    cents = LeafCentroids(world.resolution)
    gate = lidar_gate(True, False)
    loc = BaseLocaliser(cfg)
    exclude = [region_box(*scene.object_region, world.resolution)]
    lo, hi = np.asarray(world.room[0]) + 1.0, np.asarray(world.room[1]) - 1.0
    body = BaseContactChecker(scene, cfg.world_octree.footprint, cfg.sim_robot.body_line_spacing)
    centre, half = exclude[0][0] / 2 + exclude[0][1] / 2, float(np.max(exclude[0][1] - exclude[0][0]))

    def insert(scan: Any) -> None:
        world.insert_scan(scan.origins_W, scan.points_W, ignore_boxes=[world.base_box(sim.base_pose())],
                          lidar=scan.lidar, gate=gate)
        cents.add(scan.points_W)

    insert(sim.velodyne_scan())
    rng = np.random.default_rng(seed)
    out = []
    for k in range(stops):
        while True:  # a goal where the base's body is clear of the scene, away from the object
            goal = [rng.uniform(lo[0], hi[0]), rng.uniform(lo[1], hi[1]), rng.uniform(-math.pi, math.pi)]
            if (np.hypot(goal[0] - centre[0], goal[1] - centre[1]) > 1.0 + 0.5 * half
                    and body.contact(planar_pose(*goal)) is None):
                break
        sim.move_base(np.array([goal]), 1.0)
        turn, sick = sim.velodyne_scan(), sim.base_laser_scan()
        T_b, T_true = sim.base_pose(), sim.true_base_pose()
        d0, a0 = planar_error(T_true, T_b)
        rec: dict[str, Any] = {"scene": scene_name, "seed": seed, "stop": k, "before_cm": 100 * d0,
                               "before_deg": math.degrees(a0)}
        maps = {"centroids": loc.map_points(world, cents), "leaf centres": loc.map_points(world)}
        scans = {"both": np.concatenate([turn.points_W, sick.points_W]), "velodyne": turn.points_W,
                 "sick": sick.points_W}
        best = None
        for m, s in VARIANTS:
            if len(scans[s]) == 0:  # no returns (the SICK faced something closer than its range)
                rec[f"{m} / {s}"] = {"status": "no returns", "cm": 100 * d0, "deg": math.degrees(a0)}
                continue
            r = loc.localise(scans[s], maps[m], T_b, exclude)
            d, a = planar_error(T_true, r.T_W_B)
            rec[f"{m} / {s}"] = {"status": r.status.name, "cm": 100 * d, "deg": math.degrees(a)}
            best = r if best is None else best
        if best is not None and best.trusted:
            C = best.T_W_B @ np.linalg.inv(T_b)
            sim.correct_base_pose(best.T_W_B)
            turn = type(turn)(turn.lidar, turn.points_W @ C[:3, :3].T + C[:3, 3],
                              turn.origins_W @ C[:3, :3].T + C[:3, 3], turn.duration_s)
        insert(turn)
        out.append(rec)
        bar.update(1)
    return out


def run(scenes: list[str], seeds: int, stops: int) -> dict[str, Any]:
    """Every stop's errors per variant; the figures per variant."""
    with tqdm(total=len(scenes) * seeds * stops, desc="stops", unit="stop") as bar:
        recs = [r for s in scenes for seed in range(seeds) for r in _stops(s, seed, stops, bar)]
    figures = {}
    for key in ["before"] + [f"{m} / {s}" for m, s in VARIANTS]:
        cm = [r["before_cm"] if key == "before" else r[key]["cm"] for r in recs]
        deg = [r["before_deg"] if key == "before" else r[key]["deg"] for r in recs]
        trusted = len(recs) if key == "before" else sum(r[key]["status"] == "trusted" for r in recs)
        figures[key] = {"median_cm": float(np.median(cm)), "p95_cm": float(np.percentile(cm, 95)),
                        "median_deg": float(np.median(deg)), "p95_deg": float(np.percentile(deg, 95)),
                        "trusted": int(trusted)}
    return {"scenes": scenes, "seeds": seeds, "stops": stops, "figures": figures, "records": recs}


def markdown(result: dict[str, Any]) -> str:
    n = len(result["records"])
    lines = ["# Base localisation: map and scans", "",
             f"{n} stops ({', '.join(result['scenes'])}; seeds 0 - {result['seeds'] - 1}, {result['stops']} random "
             "goals each, base error up to 15 cm / 5 deg). Error between the true base pose and the estimate "
             "(the believed pose when not trusted): median (p95). Regenerate: `python -m "
             "taskgrasp.experiments.localisation_maps` (docs/localisation.md).", "",
             "| map / scans | trusted | position (cm) | yaw (deg) |", "| --- | --- | --- | --- |"]
    for key, f in result["figures"].items():
        name = "before localisation" if key == "before" else key
        trusted = "-" if key == "before" else f"{f['trusted']} / {n}"
        lines.append(f"| {name} | {trusted} | {f['median_cm']:.2f} ({f['p95_cm']:.2f}) "
                     f"| {f['median_deg']:.3f} ({f['p95_deg']:.3f}) |")
    return "\n".join(lines) + "\n"


def plot(result: dict[str, Any], path: Path) -> None:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    for key in result["figures"]:
        v = np.sort([r["before_cm"] if key == "before" else r[key]["cm"] for r in result["records"]])
        ax.plot(v, np.arange(1, len(v) + 1) / len(v), label="before" if key == "before" else key)
    ax.set_xscale("log")
    ax.set_xlabel("base position error at a stop (cm)")
    ax.set_ylabel("fraction of stops")
    ax.axvline(2.0, color="grey", ls=":")
    ax.legend(fontsize=8)
    save_figure(fig, path, "Localisation: map and scans")


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--scenes", default="tin_can,cluttered_room", help="comma-separated scenes")
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--stops", type=int, default=8)
    args = parser.parse_args(argv)
    result = run(args.scenes.split(","), args.seeds, args.stops)
    write_results(args.out, result, "localisation_maps.json", markdown, "localisation_maps.md", plot,
                  "localisation_maps.png")
    print(markdown(result))


if __name__ == "__main__":
    run_main(main)
