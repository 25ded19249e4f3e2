"""Pictures of clouds and scenes (PNG, matplotlib's Agg backend: no screen needed; inside a
Jupyter kernel the kernel's own backend, so that notebooks show their plots inline), and the
hand silhouette the PNGs and the 3-D pages (:mod:`taskgrasp.viz3d`) draw grasps with."""

from __future__ import annotations

import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from taskgrasp import _core

__all__ = ["plot_scan_png", "plot_grasps_png", "plot_model_png", "plot_trials_png", "pyplot", "GRASP_COLORS",
           "grasp_colors", "hand_outline", "hand_lines_W", "DEFAULT_SILHOUETTE"]

# Thesis figures: lateral magenta, tripodal yellow, power red.
GRASP_COLORS = {"lateral": "#e377c2", "tripodal": "#e6c700", "power": "#d62728", "pinch": "#17becf",
                "fingertip": "#ff7f0e", "two_finger": "#2ca02c"}
_FALLBACK = ["#9467bd", "#8c564b", "#1f77b4", "#bcbd22"]

_K = _core.ElementKind
_KIND_COLORS = {_K.object: "#d62728", _K.table: "#8c564b", _K.floor: "#7f7f7f", _K.wall: "#bcbd22",
                _K.obstacle: "#1f77b4"}


def _in_ipython_kernel() -> bool:
    """True inside a Jupyter (IPython) kernel: one has been started in this process."""
    if "ipykernel" not in sys.modules:
        return False
    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None and hasattr(ipython, "get_ipython") else None
    return shell is not None and getattr(shell, "kernel", None) is not None


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend (no screen needed), except inside a Jupyter kernel,
    where the kernel's backend (inline plots) is kept. Imported on first use, on purpose: pyplot
    takes seconds to import, and only the picture-writing paths (``--png``, the experiments'
    plots) need it."""
    import matplotlib  # deferred on purpose (see the docstring)

    if not _in_ipython_kernel():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # deferred on purpose, after the backend is chosen

    return plt


def grasp_colors(types: Sequence[str]) -> dict[str, str]:
    """A colour per grasp type: the thesis's for its types, others from a fixed list."""
    return {t: GRASP_COLORS.get(t, _FALLBACK[i % len(_FALLBACK)]) for i, t in enumerate(types)}


#: A three-finger hand's silhouette (the SDH's tips, 12 cm body from 7 cm behind G) for grasps
#: of a type no gripper described (``GripperModel.silhouettes`` gives the real ones).
DEFAULT_SILHOUETTE = {"tips": np.array([[0.0, 0.055, 0.0], [-0.0476, -0.0275, 0.0], [0.0476, -0.0275, 0.0]]),
                      "palm_z": -0.07, "half_size": np.array([0.06, 0.06])}


def hand_outline(silhouette: Mapping[str, Any] | None = None) -> np.ndarray:
    """The open hand as polylines in the grasp frame G (m; +z the approach), rows separated by
    NaN rows: the body's face at ``palm_z`` (a rectangle of ``half_size``), the wrist behind it
    along -z, and a line from the face to each finger's open tip. ``silhouette`` is one value
    of ``GripperModel.silhouettes()`` (default :data:`DEFAULT_SILHOUETTE`)."""
    sil = DEFAULT_SILHOUETTE if silhouette is None else silhouette
    tips = np.asarray(sil["tips"], float).reshape(-1, 3)
    z = float(sil["palm_z"])
    hx, hy = (float(v) for v in np.asarray(sil["half_size"], float))
    gap = np.full((1, 3), np.nan)
    face = np.array([[hx, hy, z], [-hx, hy, z], [-hx, -hy, z], [hx, -hy, z], [hx, hy, z]])
    wrist = np.array([[0.0, 0.0, z], [0.0, 0.0, z - max(hx, hy)]])
    parts = [face, gap, wrist]
    for tip in tips:
        root = np.array([np.clip(tip[0], -hx, hx), np.clip(tip[1], -hy, hy), z])
        parts += [gap, np.stack([root, tip])]
    return np.vstack(parts)


def hand_lines_W(T_W_G: np.ndarray, outline_G: np.ndarray) -> np.ndarray:
    """``outline_G`` (n, 3; NaN rows kept as gaps) moved into W by the pose T_W_G (4, 4)."""
    T = np.asarray(T_W_G, float)
    return outline_G @ T[:3, :3].T + T[:3, 3]


def _subsample(n: int, limit: int, seed: int = 0) -> np.ndarray:
    if n <= limit:
        return np.arange(n)
    return np.sort(np.random.default_rng(seed).choice(n, size=limit, replace=False))


def plot_scan_png(path: str | Path, points_W: np.ndarray, kinds: Sequence[_core.ElementKind],
                  region_center: np.ndarray, region_size: np.ndarray, sensor_W: np.ndarray,
                  title: str, normals_W: np.ndarray | None = None, max_points: int = 40000) -> None:
    """Two panels: the whole scan coloured by the kind of element hit (with the sensor), and a
    close-up of the object region coloured by height, with a few normals as strokes."""
    plt = pyplot()

    kinds_arr = np.asarray(kinds, dtype=object)  # ElementKind members; == compares them one by one
    fig = plt.figure(figsize=(13, 6), dpi=110)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    idx = _subsample(len(points_W), max_points)
    for kind, color in _KIND_COLORS.items():
        sel = idx[kinds_arr[idx] == kind]
        if len(sel):
            ax.scatter(*points_W[sel].T, s=0.3, c=color, label=f"{kind.name} ({np.sum(kinds_arr == kind)})")
    ax.scatter(*np.asarray(sensor_W).reshape(-1, 3).T, s=4, c="k", marker="^", label="sensor")
    ax.set_title(f"{title}: whole scan")
    ax.set_xlabel("x_W [m]")
    ax.set_ylabel("y_W [m]")
    ax.set_zlabel("z_W [m]")
    ax.legend(loc="upper left", fontsize=7, markerscale=8)

    ax2 = fig.add_subplot(1, 2, 2, projection="3d")
    lo, hi = region_center - 0.5 * region_size, region_center + 0.5 * region_size
    inside = np.all((points_W >= lo) & (points_W <= hi), axis=1)
    pts = points_W[inside]
    if len(pts):
        sub = _subsample(len(pts), max_points)
        ax2.scatter(*pts[sub].T, s=1.0, c=pts[sub, 2], cmap="viridis")
        if normals_W is not None:
            nrm = normals_W[inside]
            few = sub[:: max(1, len(sub) // 150)]
            for p, n in zip(pts[few], nrm[few]):
                seg = np.stack([p, p + 0.02 * n])
                ax2.plot(*seg.T, c="#ff7f0e", lw=0.6)
        ax2.set_box_aspect(np.maximum(np.ptp(pts, axis=0), 1e-3))
    ax2.set_title(f"object region ({inside.sum()} points, normals in orange)")
    ax2.set_xlabel("x_W [m]")
    ax2.set_ylabel("y_W [m]")
    ax2.set_zlabel("z_W [m]")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def plot_grasps_png(path: str | Path, points_W: np.ndarray, grasps: Sequence, title: str,
                    max_points: int = 30000, silhouettes: Mapping[str, Mapping[str, Any]] | None = None,
                    outlines: int = 2) -> None:
    """The cloud (grey) and the grasps, coloured by type (thesis colours): the best ``outlines``
    of each type as the open hand's silhouette at the final grasp pose G_f with a thin line back
    to the pre-grasp G_p, every other grasp as a dot at its G_f. ``grasps`` are
    ``taskgrasp.grasp.Grasp`` objects (poses in W), best first; ``silhouettes`` are
    ``GripperModel.silhouettes()`` (default: a three-finger hand for every type)."""
    plt = pyplot()

    fig = plt.figure(figsize=(12, 6), dpi=110)
    views = [(25, -60), (80, -90)]
    types = list(dict.fromkeys(g.type for g in grasps))
    colors = grasp_colors(types)
    shapes = {t: hand_outline((silhouettes or {}).get(t)) for t in types}
    drawn: dict[str, int] = {}
    best, rest = [], []
    for g in grasps:
        (best if drawn.get(g.type, 0) < outlines else rest).append(g)
        drawn[g.type] = drawn.get(g.type, 0) + 1
    hands = [(g, hand_lines_W(g.T_W_Gf, shapes[g.type])) for g in best]
    # Focus on the grasps: the points within 5 cm of the hands and grasp centres (a cropped
    # scan also holds the table top around the objects).
    focus = points_W
    if len(grasps):
        marks = np.vstack([h for _, h in hands] + [np.array([g.T_W_Gf[:3, 3] for g in grasps])])
        marks = marks[np.all(np.isfinite(marks), axis=1)]
        lo, hi = marks.min(axis=0) - 0.05, marks.max(axis=0) + 0.05
        focus = points_W[np.all((points_W >= lo) & (points_W <= hi), axis=1)]
    for panel, (elev, azim) in enumerate(views):
        ax = fig.add_subplot(1, 2, panel + 1, projection="3d")
        pts = focus[_subsample(len(focus), max_points)]
        ax.scatter(*pts.T, s=0.5, c=pts[:, 2], cmap="Greys", alpha=0.4)
        for t in types:
            ends = np.array([g.T_W_Gf[:3, 3] for g in rest if g.type == t]).reshape(-1, 3)
            if len(ends):
                ax.scatter(*ends.T, s=3, c=colors[t], alpha=0.6, depthshade=False)
        seen: set[str] = set()
        for g, lines in hands:
            first = g.type not in seen  # the best of its type: drawn thicker
            seen.add(g.type)
            ax.plot(*lines.T, c=colors[g.type], lw=2.4 if first else 1.2)
            seg = np.stack([g.T_W_Gp[:3, 3], g.T_W_Gf[:3, 3]])
            ax.plot(*seg.T, c=colors[g.type], lw=0.8, ls=":")
        allp = np.vstack([pts] + [h[np.all(np.isfinite(h), axis=1)] for _, h in hands])
        if len(allp):
            ax.set_box_aspect(np.maximum(np.ptp(allp, axis=0), 1e-3))
        ax.view_init(elev=elev, azim=azim)
        ax.set_xlabel("x_W [m]")
        ax.set_ylabel("y_W [m]")
        ax.set_zlabel("z_W [m]")
        if panel == 0:
            counts = {t: sum(1 for g in grasps if g.type == t) for t in types}
            handles = [plt.Line2D([], [], c=colors[t], lw=2, label=f"{t} ({counts[t]})") for t in types]
            ax.legend(handles=handles, loc="upper left", fontsize=8)
    fig.suptitle(f"{title}\n(best {outlines} of each type as the open hand at G_f, dotted back to G_p; "
                 "the others as dots at G_f)", fontsize=10)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def plot_model_png(path: str | Path, modeller, title: str, arrow_length: float = 0.12) -> None:
    """The candidate views as arrows coloured by their last composite rank (warm = high, black =
    zero, as in thesis figures 3.9 - 3.10), the scanned views numbered, and the model cloud."""
    plt = pyplot()

    fig = plt.figure(figsize=(12, 6), dpi=110)
    ranks = modeller.last_ranks
    cr = np.array([r.cr for r in ranks]) if ranks else np.zeros(len(modeller.views))
    cmap = plt.get_cmap("autumn_r")
    for panel, (elev, azim) in enumerate([(35, -60), (89, -90)]):
        ax = fig.add_subplot(1, 2, panel + 1, projection="3d")
        for T, c in zip(modeller.views, cr):
            start = T[:3, 3]
            end = start + arrow_length * T[:3, 0]
            ax.plot(*np.stack([start, end]).T, c="k" if c <= 0 else cmap(c), lw=0.8)
        for rec in modeller.records:
            p = rec.T_W_E[:3, 3]
            ax.scatter(*p.reshape(3, 1), s=25, c="#1f77b4")
            ax.text(*p, str(rec.index + 1), fontsize=8)
        if modeller.model is not None and len(modeller.model):
            pts = modeller.model.points[_subsample(len(modeller.model), 20000)]
            ax.scatter(*pts.T, s=0.5, c=pts[:, 2], cmap="viridis")
        ax.view_init(elev=elev, azim=azim)
        ax.set_xlabel("x_W [m]")
        ax.set_ylabel("y_W [m]")
        ax.set_zlabel("z_W [m]")
    fig.suptitle(title + " (views: warm = high rank, black = zero; blue = scanned)")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def plot_trials_png(path: str | Path, trials: dict, title: str) -> None:
    """Summary of ``taskgrasp trial``: the lift of every trial (bars coloured by grasp type,
    hatched when it failed, with the failure reason) against the success threshold, and the
    counts of successes, pushes and each failure reason."""
    plt = pyplot()

    rows = trials["trials"]
    s = trials["summary"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.5), dpi=100, gridspec_kw={"width_ratios": [3, 1]})
    xs = np.arange(len(rows))
    for x, r in zip(xs, rows):
        color = GRASP_COLORS.get(r["type"], _FALLBACK[0])
        ax.bar(x, r["lift_m"] * 100, color=color, hatch=None if r["success"] else "//",
               edgecolor="black" if r["pushed"] else color)
        if r["failure"]:
            ax.text(x, max(r["lift_m"] * 100, 0) + 0.3, r["failure"], rotation=90, ha="center", va="bottom", fontsize=7)
    ax.axhline(9.0, color="gray", ls="--", lw=1, label="success: lifted 9 cm")
    ax.set_ylim(bottom=max(ax.get_ylim()[0], -15.0))  # a fall to the floor would flatten the rest
    ax.set_xticks(xs, [str(r["index"]) for r in rows], fontsize=7)
    ax.set_xlabel("grasp index (black edge: pushed)")
    ax.set_ylabel("object lift (cm)")
    ax.legend(fontsize=8, loc="lower right")
    labels = ["lifted", "pushed"] + list(s["failures"])
    values = [s["successes"], s["pushed"]] + list(s["failures"].values())
    bx.barh(labels, values, color=["#2ca02c", "#7f7f7f"] + ["#d62728"] * len(s["failures"]))
    lo, hi = s["wilson_95"]
    bx.set_title(f"{s['successes']}/{s['trials']}, Wilson 95 % [{lo:.2f}, {hi:.2f}]", fontsize=9)
    fig.suptitle(title)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
