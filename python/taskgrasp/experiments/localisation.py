"""Base localisation in missions (issue 19; docs/localisation.md): the planar base error at every
stop before and after the scan-to-map correction, pooled over the missions of the missions
experiment (:mod:`taskgrasp.experiments.missions`), and the missions' successes with
localisation on and off (the same objects and seeds, the second run with a configuration
overlay ``localisation: {enabled: false}``). Reads the two JSON files the missions experiment
wrote; writes ``localisation.json``, ``localisation.md`` and ``localisation.png``:

    python -m taskgrasp.experiments.missions --out /tmp/on --library \\
        --only tin_can,box,drill,mustard_bottle --seeds 3 --workers 1 --name loc_on
    python -m taskgrasp.experiments.missions --out /tmp/off --library \\
        --only tin_can,box,drill,mustard_bottle --seeds 3 --workers 1 --name loc_off --config off.yaml
    python -m taskgrasp.experiments.localisation --on /tmp/on/loc_on.json --off /tmp/off/loc_off.json \\
        --out docs/experiments

Errors in cm and deg; the median and 95th percentile are over stops (every localisation of every
mission), the trusted fraction over stops too.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from taskgrasp.errors import InvalidInputError
from taskgrasp.experiments.output import experiment_parser, run_main, save_figure, write_results
from taskgrasp.viz import pyplot

__all__ = ["compare", "markdown", "plot", "main"]

KEYS = ("before_m", "before_deg", "after_m", "after_deg")


def _stops(runs: list[dict[str, Any]]) -> dict[str, list[float]]:
    out: dict[str, list[float]] = {k: [] for k in KEYS}
    for r in runs:
        loc = r.get("localisation") or {}
        for k in KEYS:
            out[k] += list(loc.get("stops_" + k, []))
    return out


def _figures(stops: dict[str, list[float]]) -> dict[str, Any]:
    """Median and p95 per key (cm for lengths, deg for angles), the stop count."""
    out: dict[str, Any] = {"stops": len(stops["after_m"])}
    for k in KEYS:
        v = np.asarray(stops[k], float) * (100.0 if k.endswith("_m") else 1.0)
        name = k.replace("_m", "_cm")
        out[f"median_{name}"] = None if not len(v) else round(float(np.median(v)), 3)
        out[f"p95_{name}"] = None if not len(v) else round(float(np.percentile(v, 95)), 3)
    return out


def _row(scene: str, on: list[dict[str, Any]], off: list[dict[str, Any]]) -> dict[str, Any]:
    loc = [r.get("localisation") or {} for r in on]
    row = {"scene": scene, "missions": len(on), **_figures(_stops(on)),
           "trusted": int(sum(x.get("trusted", 0) for x in loc)),
           "localisations": int(sum(x.get("stops", 0) for x in loc))}
    for name, runs in (("on", on), ("off", off)):
        ok = [r for r in runs if r["success"]]
        row[f"successes_{name}"] = len(ok)
        row[f"first_attempt_{name}"] = sum(1 for r in ok if r["pick_attempts"] == 1)
        row[f"missions_{name}"] = len(runs)
        l2 = [r["l2_error_compensated_cm"] for r in ok if r.get("l2_error_compensated_cm") is not None]
        row[f"l2_cm_{name}"] = round(float(np.mean(l2)), 2) if l2 else None
    return row


def _runs(doc: dict[str, Any]) -> dict[str, list[dict[str, Any]]]:
    return {f"{r['scene']}" + (f" ({r['types']})" if r["types"] != "default" else ""): r["runs"] for r in doc["rows"]}


def compare(on: dict[str, Any], off: dict[str, Any]) -> dict[str, Any]:
    """The comparison of two missions-experiment results (their JSON documents), the first run
    with localisation, the second without; raises InvalidInputError when their rows or seeds
    differ."""
    a, b = _runs(on), _runs(off)
    if set(a) != set(b) or on.get("seeds") != off.get("seeds") or on.get("first_seed", 0) != off.get("first_seed", 0):
        raise InvalidInputError("the two runs must have the same rows and seeds")
    rows = [_row(s, a[s], b[s]) for s in a]
    allon = [r for s in a for r in a[s]]
    allb = [r for s in b for r in b[s]]
    return {"base_error": on["base_error"], "seeds": on["seeds"], "first_seed": on.get("first_seed", 0),
            "rows": rows, "total": _row("all", allon, allb), "stops": _stops(allon)}


def markdown(result: dict[str, Any]) -> str:
    m, deg = result["base_error"]
    lines = [
        "# Base localisation in missions",
        "",
        f"Every row: {result['seeds']} missions (seeds {result['first_seed']} - "
        f"{result['first_seed'] + result['seeds'] - 1}) with base error up to {m * 100:.0f} cm / {deg:.0f} deg "
        "after every move. Error: the planar distance of the base origin and the yaw between the true base "
        "pose and the believed one, at every stop where the mission localised (the Velodyne turn and the "
        "SICK scan against W), before and after the correction; median (p95) over the stops. Successes and "
        "first-attempt successes with localisation on and off (the same seeds), and the mean L2 "
        "compensated error of the successful ones (the base-pose correction Pick's object scan still "
        "had to make, thesis 3.6). Regenerate: "
        "`python -m taskgrasp.experiments.localisation` (docs/localisation.md).",
        "",
        "| object | stops | trusted | before (cm) | before (deg) | after (cm) | after (deg) | successes on / off "
        "| first attempt on / off | L2 compensated on / off (cm) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in result["rows"] + [result["total"]]:
        name = f"**{r['scene']}**" if r["scene"] == "all" else r["scene"]
        lines.append(
            f"| {name} | {r['stops']} | {r['trusted']} / {r['localisations']} "
            f"| {r['median_before_cm']} ({r['p95_before_cm']}) | {r['median_before_deg']} ({r['p95_before_deg']}) "
            f"| {r['median_after_cm']} ({r['p95_after_cm']}) | {r['median_after_deg']} ({r['p95_after_deg']}) "
            f"| {r['successes_on']} / {r['successes_off']} of {r['missions_on']} "
            f"| {r['first_attempt_on']} / {r['first_attempt_off']} | {r['l2_cm_on']} / {r['l2_cm_off']} |")
    return "\n".join(lines) + "\n"


def plot(result: dict[str, Any], path: Path) -> None:
    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    s = result["stops"]
    for key, label in (("before", "before"), ("after", "after")):
        v = np.sort(np.asarray(s[f"{key}_m"], float) * 100)
        if len(v):
            ax1.plot(v, np.arange(1, len(v) + 1) / len(v), label=f"{label} (median {np.median(v):.2f} cm)")
    ax1.set_xscale("symlog", linthresh=0.1)
    ax1.set_xlabel("base position error at a stop (cm)")
    ax1.set_ylabel("fraction of stops")
    ax1.axvline(2.0, color="grey", ls=":", label="target 2 cm")
    ax1.legend()
    rows = result["rows"]
    x = np.arange(len(rows))
    ax2.bar(x - 0.2, [r["successes_on"] for r in rows], 0.4, label="localisation on")
    ax2.bar(x + 0.2, [r["successes_off"] for r in rows], 0.4, label="off")
    ax2.set_xticks(x, [r["scene"] for r in rows], rotation=20)
    ax2.set_ylabel(f"successes of {result['seeds']}")
    ax2.legend()
    save_figure(fig, path, "Base localisation at every stop")


def main(argv: list[str] | None = None) -> None:
    parser = experiment_parser(__doc__)
    parser.add_argument("--on", type=Path, required=True, help="missions JSON with localisation")
    parser.add_argument("--off", type=Path, required=True, help="missions JSON without (same rows, seeds)")
    args = parser.parse_args(argv)
    result = compare(json.loads(args.on.read_text()), json.loads(args.off.read_text()))
    write_results(args.out, result, "localisation.json", markdown, "localisation.md", plot, "localisation.png")
    print(markdown(result))


if __name__ == "__main__":
    run_main(main)
