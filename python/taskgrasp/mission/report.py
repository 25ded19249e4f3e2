"""``report.html``: a self-contained page of one mission: the summary table, an interactive 3-D
view (the model, the grasps as hands, the base poses and the room map W; plotly with its
JavaScript embedded, :mod:`taskgrasp.viz3d`), then PNG pictures embedded as base64 (the room
map W, the NBV ranks of each scan, the model's growth, the grasps by type, the chosen grasp and
base pose with its correction, the lift), the timing table and the event log. Top views in W
(x, y, m); matplotlib Figures of their own, drawn off-screen (no screen, no pyplot state)."""

from __future__ import annotations

import base64
import html
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from taskgrasp.mission.result import MissionResult
from taskgrasp.viz import GRASP_COLORS
from taskgrasp.viz3d import Base, GraspView, figure_html, scene_figure

__all__ = ["write_report"]


def _figure(*grid: int, figsize: tuple[float, float], squeeze: bool = True):
    """(figure, axes) drawn off-screen: a matplotlib Figure of its own (no pyplot state, so a
    notebook's backend is left alone)."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(*grid, squeeze=squeeze)


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _footprint(ax, T: np.ndarray, poly: np.ndarray, **kw: Any) -> None:
    P = np.vstack([poly, poly[:1]])
    W = P @ T[:2, :2].T + T[:2, 3]
    ax.plot(W[:, 0], W[:, 1], **kw)


def _room(res: MissionResult, config: Any) -> str:

    fig, ax = _figure(figsize=(6, 6))
    if res.world is not None:
        occ = res.world.occupied_centers()
        keep = (occ[:, 2] > config.planning.floor_clearance) & (occ[:, 2] < config.planning.costmap.max_height)
        ax.scatter(occ[keep, 0], occ[keep, 1], s=4, c=occ[keep, 2], cmap="viridis", marker="s", label="occupied in W")
    poly = np.asarray(config.world_octree.footprint, float)
    bases = [e for e in res.events if e.get("kind") == "transition" and e.get("to") == "navigation"]
    for s in res.report.get("scans", []):
        _footprint(ax, np.asarray(s["T_W_B"]), poly, color="tab:blue", lw=1)
    for p in res.report.get("picks", []):
        _footprint(ax, np.asarray(p["T_W_B0"]), poly, color="tab:red", lw=1.5)
    for T in res.report.get("survey_stops", []):
        _footprint(ax, np.asarray(T), poly, color="tab:green", lw=1.5)
    _footprint(ax, np.eye(4), poly, color="k", lw=1.5)
    ax.set_title(f"W after the mission (survey stops green, modelling bases blue, grasping red; "
                 f"{len(bases)} drives)", fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return _png(fig)


def _ranks(res: MissionResult) -> str | None:

    scans = [s for s in res.report.get("scans", []) if s.get("ranks")]
    views = res.report.get("views_xy")
    if not scans or views is None:
        return None
    views = np.asarray(views)
    n = len(scans)
    fig, axes = _figure(1, n, figsize=(3.2 * n, 3.2), squeeze=False)
    for ax, s in zip(axes[0], scans):
        cr = np.asarray(s["ranks"])
        sc = ax.scatter(views[:, 0], views[:, 1], c=cr, s=8, cmap="hot_r")
        i = s["view"]
        ax.scatter([views[i, 0]], [views[i, 1]], marker="*", s=120, c="tab:blue")
        ax.set_title(f"view {i}: CR {s['cr']:.1f}")
        ax.set_aspect("equal")
        fig.colorbar(sc, ax=ax, shrink=0.7)
    return _png(fig)


def _growth(res: MissionResult) -> str | None:

    scans = res.report.get("scans", [])
    if not scans:
        return None
    n = len(scans)
    fig, axes = _figure(1, n + 1, figsize=(3.0 * (n + 1), 3.0), squeeze=False)
    ax = axes[0][0]
    if all(s["coverage"] is not None for s in scans):
        ax.plot(range(1, n + 1), [s["coverage"] for s in scans], "o-")
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("coverage of the true surface")
    else:  # a robot's mission: no truth to compare with; the model's size instead
        ax.plot(range(1, n + 1), [s["points"] for s in scans], "o-")
        ax.set_ylabel("model points")
    ax.set_xlabel("scans")
    for k, s in enumerate(scans):
        a = axes[0][k + 1]
        pts = np.asarray(s["model"] or np.zeros((0, 3)))
        if len(pts):
            a.scatter(pts[:, 0], pts[:, 1], s=1, c=pts[:, 2], cmap="viridis")
        a.set_title(f"model after scan {k + 1} ({s['points']} pts)")
        a.set_aspect("equal")
    return _png(fig)


def _grasps(res: MissionResult) -> str | None:


    plans = res.report.get("grasp_plans", [])
    if not plans:
        return None
    fig, (a1, a2) = _figure(1, 2, figsize=(9, 3.6))
    types = sorted({t for p in plans for t in p["counts"]})
    for t in types:
        a1.plot([p["scan"] for p in plans], [p["counts"].get(t, 0) for p in plans], "o-", label=t,
                color=GRASP_COLORS.get(t))
    a1.set_xlabel("scans")
    a1.set_ylabel("grasps found")
    a1.legend()
    last = plans[-1]
    pos = np.asarray(last["positions"]) if last["positions"] else np.zeros((0, 3))
    for t in types:
        m = np.array([x == t for x in last["types"]], bool)
        if len(pos) and m.any():
            a2.scatter(pos[m, 0], pos[m, 2], s=10, label=t, color=GRASP_COLORS.get(t))
    a2.set_xlabel("x (m)")
    a2.set_ylabel("z (m)")
    a2.set_title(f"grasp centres after scan {last['scan']} (side view)")
    return _png(fig)


def _pick(res: MissionResult, config: Any) -> str | None:

    picks = res.report.get("picks", [])
    if not picks:
        return None
    p = picks[-1]
    fig, (a1, a2) = _figure(1, 2, figsize=(10, 4.2))
    scans = res.report.get("scans", [])
    if scans and scans[-1]["model"]:
        pts = np.asarray(scans[-1]["model"])
        a1.scatter(pts[:, 0], pts[:, 1], s=1, c="0.6")
    poly = np.asarray(config.world_octree.footprint, float)
    _footprint(a1, np.asarray(p["T_W_B0"]), poly, color="tab:blue", lw=1.5, label="planned base B0")
    _footprint(a1, np.asarray(p["T_W_B1"]), poly, color="tab:green", lw=1.5, ls="--", label="corrected base B1")
    for key, col, lab in (("T_W_G0", "tab:blue", "planned G0"), ("T_W_G1", "tab:green", "corrected G1")):
        G = np.asarray(p[key])
        a1.quiver(G[0, 3] - 0.1 * G[0, 2], G[1, 3] - 0.1 * G[1, 2], G[0, 2], G[1, 2], color=col, scale=8,
                  label=lab)
    a1.set_aspect("equal")
    a1.legend(fontsize=7)
    a1.set_title(f"{p['type']} grasp: correction {p['l2_cm']:.1f} cm")
    a2.bar(["lift"], [p["lift_m"]], color="tab:green" if p["failure"] is None else "tab:red")
    a2.axhline(config.physics.trial.success_lift, color="k", ls="--", label="success lift")
    a2.set_ylabel("object rise (m)")
    a2.set_title("lift in MuJoCo: " + ("held" if p["failure"] is None else str(p["failure"])))
    a2.legend()
    return _png(fig)


def _view3d(res: MissionResult, config: Any) -> str | None:
    """The interactive 3-D view (an HTML fragment) of the last model, the grasps of the last plan
    in Pick's order, the base poses of the last Pick and the room map W; None when the mission
    has no model."""
    scans = res.report.get("scans", [])
    model = np.asarray(scans[-1]["model"]) if scans and scans[-1]["model"] else np.zeros((0, 3))
    plans = res.report.get("grasp_plans", [])
    grasps = plans[-1].get("best", []) if plans else []
    if not len(model) and not grasps:
        return None
    world = None
    if res.world is not None:
        occ = res.world.occupied_centers()
        world = occ[(occ[:, 2] > config.planning.floor_clearance) & (occ[:, 2] < config.planning.costmap.max_height)]
    bases = [Base("start pose", np.eye(4), "black")]
    executed = None
    picks = res.report.get("picks", [])
    if picks:
        p = picks[-1]
        bases += [Base("planned grasping base B0", p["T_W_B0"], "#1f77b4"),
                  Base("corrected base B1", p["T_W_B1"], "#2ca02c")]
        T_G1 = np.asarray(p["T_W_G1"], float)
        executed = GraspView(p["type"], T_G1, T_G1, f"executed {p['type']} grasp (corrected G1), lift "
                             f"{p['lift_m']:.3f} m" + ("" if p["failure"] is None else f", {p['failure']}"))
    fig = scene_figure(cloud_W=model, grasps=grasps, silhouettes=res.report.get("hand"), world_W=world,
                       bases=bases, footprint=config.world_octree.footprint, executed=executed,
                       title=f"{res.scene}, seed {res.seed}")
    return figure_html(fig)


def _fmt(v: Any, unit: str = "") -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.3f}{unit}" if abs(v) < 100 else f"{v:.1f}{unit}"
    return f"{v}{unit}"


def _summary_table(res: MissionResult) -> str:
    """The mission.json values (without the events) as a table, each with its unit."""
    rows = [("outcome", "lifted" if res.success else "failed"), ("end", res.end.value), ("reason", res.reason),
            ("task", res.task), ("grasp type", res.grasp_type), ("lift", _fmt(res.lift_m, " m")),
            ("NBV scans", res.nbv_scans), ("Pick attempts", res.pick_attempts),
            ("final pose reselected", _fmt(res.final_pose_reselected)),
            ("base-pose error compensated", _fmt(res.l2_error_compensated_cm, " cm")),
            ("collisions", res.collisions), ("drives that touched the scene", res.drive_contacts),
            ("total run (compute + simulated motion)", _fmt(res.total_run_s, " s")),
            ("motion execution", _fmt(res.motion_execution_s, " s")),
            ("planning (base + NBV + pick)", _fmt(res.planning_s, " s"))]
    cells = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(_fmt(v) if not isinstance(v, str) else v)}</td></tr>"
                    for k, v in rows)
    return f"<table class=\"summary\">{cells}</table>"


def write_report(res: MissionResult, path: str | Path, config: Any) -> None:
    """Writes the report of ``res`` to ``path`` (an .html file, self-contained: it opens with no
    network). ``config`` is the mission's configuration (footprint, lift threshold, map heights)."""
    pics = [("Room map (Clear Room, W)", _room(res, config)), ("NBV ranks per scan", _ranks(res)),
            ("Model growth", _growth(res)), ("Grasps by type", _grasps(res)),
            ("Chosen grasp and base pose; the lift", _pick(res, config))]
    rows = [("total run", res.total_run_s), ("motion execution", res.motion_execution_s),
            ("base planning", res.base_planning_s), ("NBV planning", res.nbv_planning_s),
            ("pick planning", res.pick_planning_s), ("grasp planning", res.timing.get("grasp_planning", 0.0)),
            ("other compute (perception, registration, mapping)", res.timing.get("other", 0.0)),
            ("simulator wall time (not in the run time)", res.timing.get("simulation_wall", 0.0))]
    timing = "".join(f"<tr><td>{html.escape(k)}</td><td>{v:.3f}</td></tr>" for k, v in rows)
    ev = []
    for e in res.events:
        rest = {k: v for k, v in e.items() if k not in ("t_s", "kind", "from", "to", "reason", "state", "what")}
        if e["kind"] == "transition":
            what = f"<b>{html.escape(e['from'])} &rarr; {html.escape(e['to'])}</b>: {html.escape(e['reason'])}"
        else:
            what = f"[{html.escape(e['state'])}] {html.escape(e['what'])} {html.escape(json.dumps(rest))}"
        ev.append(f"<tr><td>{e['t_s']:.2f}</td><td>{what}</td></tr>")
    body = [f"<h1>taskgrasp mission: {html.escape(res.scene)} (seed {res.seed})</h1>",
            f"<p><b>{'SUCCESS' if res.success else 'FAILED'}</b>: {html.escape(res.reason)}</p>",
            _summary_table(res)]
    view = _view3d(res, config)
    body.append("<h2>The scene in 3-D (drag to turn, scroll to zoom)</h2>"
                + (view if view is not None else "<p>Nothing to draw: the mission made no model.</p>"))
    for title, b64 in pics:
        if b64 is not None:
            body.append(f"<h2>{html.escape(title)}</h2><img src=\"data:image/png;base64,{b64}\"/>")
        else:
            # A stage the mission did not reach (or, for the NBV ranks, a grasp found on the
            # first scan): say so rather than leave the section out.
            body.append(f"<h2>{html.escape(title)}</h2>"
                        "<p>Nothing to draw: the mission has no record of this stage.</p>")
    body.append("<h2>Timing (s)</h2><table border=1 cellpadding=3>" + timing + "</table>")
    body.append("<h2>Event log</h2><table border=1 cellpadding=3><tr><th>t (s)</th><th>event</th></tr>"
                + "".join(ev) + "</table>")
    page = ("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>taskgrasp mission</title>"
            "<style>body{font-family:sans-serif;max-width:1200px;margin:auto}img{max-width:100%}"
            "td{font-size:13px}table.summary th{text-align:left;padding-right:1em;font-weight:normal;color:#444}"
            "table.summary td{font-weight:bold}</style></head><body>" + "".join(body) + "</body></html>")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(page)
