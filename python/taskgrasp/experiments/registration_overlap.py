"""Thesis table 3.1 in simulation: registration by overlap weight omega, GICP_3P against GICP_6P.

For every omega in 0.3 .. 0.7 and both methods, the modelling loop (``ObjectModeller``) takes
five scans of one object with the composite-rank selector under the simulated base-pose error
(default 15 cm / 5 deg, DESIGN.md), registering each scan to the model. Per run: the mean
transform similarity TS over the registered scans (thesis 3.7.2, at the origin of W, cm), the
scans whose TS exceeded 5 cm (registration failures), the mean error over the object's surface
and the final coverage. Per cell: the mean TS, the fraction of runs with a failure, the first
failing scan (median), the mean object error and the mean coverage. Writes ``table_3_1.json``,
``table_3_1.md`` (beside the thesis's numbers) and ``table_3_1.png`` to ``--out``.

    python -m taskgrasp.experiments.registration_overlap --out out/table_3_1 --seeds 20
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

OMEGAS = (0.3, 0.4, 0.5, 0.6, 0.7)
METHODS = ("gicp3p", "gicp6p")

# Table 3.1 of the thesis (one real-robot run per omega): first failing scan (None: no
# failure) and the average TS in cm, for GICP_3P and GICP_6P.
THESIS = {
    0.3: {"gicp3p": (None, 3.86), "gicp6p": (None, 0.78)},
    0.4: {"gicp3p": (3, 3.73), "gicp6p": (None, 1.88)},
    0.5: {"gicp3p": (2, 20.06), "gicp6p": (4, 3.02)},
    0.6: {"gicp3p": (2, 8.96), "gicp6p": (4, 6.20)},
    0.7: {"gicp3p": (2, 8.67), "gicp6p": (4, 4.69)},
}


@functools.lru_cache(maxsize=4)
def _setup(scene_name: str, range_sigma: float | None, config_path: str | None = None
           ) -> tuple[tg.Scene, tg.Config | None]:
    """The scene and its configuration (the YAML at ``config_path`` overlaid on the defaults;
    ``range_sigma`` m overrides the Hokuyo's range noise), built once per process: every task of
    a sweep models the same scene."""
    config = None
    if range_sigma is not None or config_path is not None:
        over = {} if range_sigma is None else {"sensors": {"hokuyo": {"range_sigma": float(range_sigma)}}}
        config = tg.load_config(config_path, overrides=over)
    return tg.Scene.preset(scene_name, config), config


def one_run(scene_name: str, omega: float, method: str, seed: int, scans: int,
            pose_error: tuple[float, float], range_sigma: float | None = None, localise: bool = False,
            config_path: str | None = None) -> dict:
    """One task: five (``scans``) views of the loop on preset ``scene_name``; TS (cm), failures
    and errors of its registrations, the coverage and each registration's time (s). ``localise``:
    the base is localised against W at every view before the object registration (issue 19 item
    1; off: odometry only, the thesis's table); ``config_path`` a YAML file overlaid on the defaults."""
    scene, config = _setup(scene_name, range_sigma, config_path)
    modeller = ObjectModeller(scene, config=config, omega=omega, selector="cr", registration=method,
                              pose_error=pose_error, seed=seed, localise=localise)
    result = modeller.run(max_views=scans)
    registered = [v for v in result.views if v.ts_cm is not None]
    return {
        "seed": seed,
        "scans": len(result.views),
        "ts_cm": [v.ts_cm for v in registered],
        "object_error_cm": [v.object_error_cm for v in registered],
        "failed_scans": [v.index + 1 for v in registered if v.registration_failed],
        # The loop's own verdict (no ground truth): scans it dropped, and failures it merged
        # anyway, the ones that corrupt the model.
        "dropped": [str(v.dropped) for v in registered if v.dropped is not None],
        "failed_merged": [v.index + 1 for v in registered if v.registration_failed and not v.rejected],
        "retried": sum(bool(v.retried) for v in registered),
        "coverage": result.coverage,
        "register_s": [v.timing_s["register"] for v in registered],
    }


def summarise(runs: list[dict]) -> dict:
    ts = [np.mean(r["ts_cm"]) for r in runs if r["ts_cm"]]
    obj = [np.mean(r["object_error_cm"]) for r in runs if r["object_error_cm"]]
    first = [min(r["failed_scans"]) for r in runs if r["failed_scans"]]
    reg_s = [s for r in runs for s in r["register_s"]]
    return {
        "runs": len(runs),
        "mean_ts_cm": float(np.mean(ts)) if ts else None,
        "median_ts_cm": float(np.median(ts)) if ts else None,
        "failure_rate": float(np.mean([bool(r["failed_scans"]) for r in runs])),
        "failed_registrations": int(sum(len(r["failed_scans"]) for r in runs)),
        "registrations": int(sum(len(r["ts_cm"]) for r in runs)),
        "dropped": int(sum(len(r.get("dropped", [])) for r in runs)),
        "failed_merged": int(sum(len(r.get("failed_merged", [])) for r in runs)),
        "retried": int(sum(r.get("retried", 0) for r in runs)),
        "median_first_failure_scan": float(np.median(first)) if first else None,
        "mean_object_error_cm": float(np.mean(obj)) if obj else None,
        "mean_coverage": float(np.mean([r["coverage"] for r in runs])),
        "median_register_s": float(np.median(reg_s)) if reg_s else None,
    }


def run(scene_name: str, seeds: int, scans: int, pose_error: tuple[float, float],
        omegas: tuple[float, ...] = OMEGAS, methods: tuple[str, ...] = METHODS,
        range_sigma: float | None = None, client: Any = None, localise: bool = False,
        config_path: str | None = None) -> dict:
    """Every cell of the table; ``range_sigma`` (m) overrides the Hokuyo's range noise;
    ``localise`` and ``config_path`` as in :func:`one_run`. One task
    per run, in this process (``client`` None) or on the Dask cluster of ``client``, the same
    runs either way."""
    jobs = [(w, m, s) for w in omegas for m in methods for s in range(seeds)]
    tasks = [Task((w, m, s), one_run, (scene_name, w, m, s, scans, pose_error, range_sigma, localise, config_path))
             for w, m, s in jobs]
    runs: dict[tuple[float, str], list[dict]] = {}
    for (w, m, _), r in zip(jobs, run_tasks(tasks, client, desc="table 3.1", unit="run")):
        runs.setdefault((w, m), []).append(r)
    cells: dict[str, dict] = {}
    for (w, m), rs in runs.items():
        cells.setdefault(f"{w:.1f}", {})[m] = {"summary": summarise(rs), "runs": rs}
    config = _setup(scene_name, range_sigma, config_path)[1] or tg.default_config()
    return {"scene": scene_name, "seeds": seeds, "scans": scans, "range_sigma_m": config.sensors.hokuyo.range_sigma,
            "localise": bool(localise), "object_prior": bool(config.localisation.object_prior), "config": config_path,
            "pose_error": {"max_offset_m": pose_error[0], "max_yaw_deg": pose_error[1]}, "cells": cells}


def _fmt(v: float | None, digits: int = 2) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def markdown(result: dict) -> str:
    pe = result["pose_error"]
    lines = [
        "# Table 3.1 in simulation: registration by overlap weight",
        "",
        f"Scene `{result['scene']}`, {result['scans']} scans per run with the composite-rank "
        f"selector, base-pose error up to {pe['max_offset_m'] * 100:.0f} cm / {pe['max_yaw_deg']:.0f} deg "
        f"drawn anew for every view, Hokuyo range noise {result.get('range_sigma_m', 0.01) * 100:.1f} cm, "
        + (("the base localised against W at every view (issue 19 item 1)"
            + (", a scan kept at its localised pose when that is better informed than the object "
               "registration (`localisation.object_prior`), " if result.get("object_prior", True)
               else ", every scan registered from its localised pose (`localisation.object_prior` off), "))
           if result.get("localise") else "odometry only (no base localisation, as in the thesis), ") +
        f"{result['seeds']} seeds per cell. TS is the thesis's (3.7.2): "
        "the distance between the estimated and the ideal transform applied to the origin of W, "
        "averaged over a run's registrations, then over runs; a registration fails when its TS "
        "exceeds 5 cm. 'failed runs' is the fraction of runs with at least one failure; 'first "
        "fail' the median scan number of the first failure. The object error is the same "
        "difference averaged over the object's true surface. Thesis: one real-robot run per "
        "omega, its first failing scan (N/A: none) and average TS. 'dropped' counts the scans "
        "the loop did not merge (an untrusted registration after its retry, or points in M's free "
        "space), 'failed & merged' the failed registrations it merged anyway. Regenerate with "
        "`python -m taskgrasp.experiments.registration_overlap --out DIR`.",
        "",
        "| omega | method | mean TS (cm) | median TS (cm) | failed runs | failed / registrations "
        "| first fail (scan) | object error (cm) | coverage | dropped | failed & merged | thesis first fail "
        "| thesis TS (cm) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for w, by_method in result["cells"].items():
        for m, cell in by_method.items():
            s = cell["summary"]
            th = THESIS.get(float(w), {}).get(m, (None, None))
            lines.append(
                f"| {w} | {m} | {_fmt(s['mean_ts_cm'])} | {_fmt(s['median_ts_cm'])} | "
                f"{s['failure_rate'] * 100:.0f} % | {s['failed_registrations']} / {s['registrations']} | "
                f"{_fmt(s['median_first_failure_scan'], 1)} | {_fmt(s['mean_object_error_cm'])} | "
                f"{s['mean_coverage']:.3f} | {s['dropped']} | {s['failed_merged']} | "
                f"{'N/A' if th[0] is None else th[0]} | {_fmt(th[1])} |")
    lines.append("")
    return "\n".join(lines)


def plot(result: dict, path: Path) -> None:
    plt = pyplot()

    omegas = [float(w) for w in result["cells"]]
    fig, axes = plt.subplots(1, 4, figsize=(19, 4.5), dpi=100)
    for m, color in (("gicp3p", "tab:red"), ("gicp6p", "tab:green")):
        cells = [result["cells"][f"{w:.1f}"].get(m) for w in omegas]

        def column(key: str, scale: float = 1.0) -> list[float]:
            return [c["summary"][key] * scale if c and c["summary"][key] is not None else np.nan for c in cells]

        axes[0].plot(omegas, column("mean_ts_cm"), "o-", color=color, label=f"{m} (sim)")
        axes[0].plot(omegas, [THESIS[w][m][1] for w in omegas], "x--", color=color, alpha=0.6,
                     label=f"{m} (thesis)")
        axes[1].plot(omegas, column("mean_object_error_cm"), "o-", color=color, label=m)
        axes[2].plot(omegas, column("failure_rate", 100.0), "o-", color=color, label=m)
        axes[3].plot(omegas, column("mean_coverage"), "o-", color=color, label=m)
    axes[0].set_ylabel("mean TS at the W origin (cm)")
    axes[1].set_ylabel("mean error over the object's surface (cm)")
    axes[2].set_ylabel("runs with a failed registration (%)")
    axes[2].set_ylim(0, 105)
    axes[3].set_ylabel("coverage after the scans")
    axes[3].set_ylim(0, 1)
    for ax in axes:
        ax.set_xlabel("omega")
        ax.legend(fontsize=8)
    pe = result["pose_error"]
    save_figure(fig, path, f"table 3.1 in simulation ({result['scene']}, {result['seeds']} seeds, base error "
                 f"{pe['max_offset_m'] * 100:.0f} cm / {pe['max_yaw_deg']:.0f} deg)")


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--scene", default="drill")
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--scans", type=int, default=5)
    parser.add_argument("--pose-error", default="0.15,5", help="max offset m, max yaw deg")
    parser.add_argument("--omegas", default=",".join(map(str, OMEGAS)))
    parser.add_argument("--range-sigma", type=float, default=None,
                        help="Hokuyo range noise in m (default: the config's, 0.01)")
    parser.add_argument("--localise", action="store_true",
                        help="localise the base against W at every view before registering (default: odometry only)")
    parser.add_argument("--config", default=None, help="a YAML file overlaid on defaults.yaml")
    add_cluster_arguments(parser)
    args = parser.parse_args(argv)
    err = tuple(float(v) for v in args.pose_error.split(","))
    with cluster_from_args(args) as client:
        result = run(args.scene, args.seeds, args.scans, (err[0], err[1]),
                     tuple(float(w) for w in args.omegas.split(",")), range_sigma=args.range_sigma, client=client,
                     localise=args.localise, config_path=args.config)
    write_results(args.out, result, "table_3_1.json", markdown, "table_3_1.md", plot, "table_3_1.png")


if __name__ == "__main__":
    run_main(main)
