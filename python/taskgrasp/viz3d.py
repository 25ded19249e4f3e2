"""Interactive 3-D views (plotly, WebGL) in self-contained HTML: plotly's JavaScript is embedded
in the page, so it opens with no network. One figure shows the model cloud, the grasps as the
open hand's silhouette at the pre-grasp G_p and the grasp G_f (coloured by type, the best
thicker, a slider to step through them one at a time), the base poses and the room map W
(occupied voxels, subsampled). Everything in W, in m.

plotly is imported inside the functions that build a figure: it takes a second to import and
only the pages (``--html``, ``report.html``) need it.
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from taskgrasp.errors import InvalidInputError
from taskgrasp.viz import grasp_colors, hand_lines_W, hand_outline

__all__ = ["Base", "GraspView", "scene_figure", "figure_html", "write_page"]

#: Room-map voxels drawn at most (a subsample keeps the page small and the browser fast).
MAX_VOXELS = 6000
#: Model points drawn at most.
MAX_POINTS = 30000


class GraspView:
    """A grasp as the page draws it: ``type``, the final and pre-grasp poses ``T_W_Gf`` /
    ``T_W_Gp`` (4, 4, W) and a line of text shown when it is selected."""

    def __init__(self, type: str, T_W_Gf: Any, T_W_Gp: Any, text: str = "") -> None:
        self.type = str(type)
        self.T_W_Gf = _pose(T_W_Gf, "T_W_Gf")
        self.T_W_Gp = _pose(T_W_Gp, "T_W_Gp")
        self.text = text

    @classmethod
    def of(cls, g: Any) -> "GraspView":
        """From a ``taskgrasp.grasp.Grasp`` (or anything with its fields, a grasps.json entry)."""
        get = g.get if isinstance(g, Mapping) else lambda k, d=None: getattr(g, k, d)
        eps, fc, tr = get("epsilon"), get("force_closure"), get("task_rank")
        text = f"{get('type')}: correlation {get('correlation')}" + (f", task rank {tr}" if tr is not None else "") \
            + (f", force closure {'yes' if fc else 'no'}" if fc is not None else "") \
            + (f", epsilon {eps:.3f}" if eps is not None else "")
        return cls(get("type"), get("T_W_Gf"), get("T_W_Gp"), text)


class Base:
    """A base pose to draw: its ``label``, T_W_B (4, 4, W) and colour; the footprint polygon is
    the figure's."""

    def __init__(self, label: str, T_W_B: Any, color: str) -> None:
        self.label, self.T_W_B, self.color = label, _pose(T_W_B, "T_W_B"), color


def _pose(T: Any, name: str) -> np.ndarray:
    a = np.asarray(T, float)
    if a.shape != (4, 4) or not np.all(np.isfinite(a)):
        raise InvalidInputError(f"{name} must be a finite (4, 4) pose, got shape {a.shape}")
    return a


def _points(a: Any, name: str) -> np.ndarray:
    p = np.asarray(a if a is not None else np.zeros((0, 3)), float).reshape(-1, 3)
    if not np.all(np.isfinite(p)):
        raise InvalidInputError(f"{name} holds NaN or infinite coordinates")
    return p


def _subsample(p: np.ndarray, limit: int) -> np.ndarray:
    if len(p) <= limit:
        return p
    return p[np.sort(np.random.default_rng(0).choice(len(p), size=limit, replace=False))]


def _box(points: list[np.ndarray], margin: float) -> tuple[np.ndarray, np.ndarray] | None:
    """The bounds (lo, hi) of all ``points`` grown by ``margin`` (m); None without a point."""
    p = np.vstack([np.zeros((0, 3))] + [np.asarray(q, float).reshape(-1, 3) for q in points])
    if not len(p):
        return None
    return p.min(axis=0) - margin, p.max(axis=0) + margin


def _view(box: tuple[np.ndarray, np.ndarray]) -> dict[str, Any]:
    """Scene axes showing exactly ``box`` at true scale."""
    lo, hi = box
    size = np.maximum(hi - lo, 1e-3)
    ratio = size / size.max()
    out: dict[str, Any] = {f"scene.{a}axis.range": [float(lo[i]), float(hi[i])] for i, a in enumerate("xyz")}
    out["scene.aspectmode"] = "manual"
    out["scene.aspectratio"] = {a: float(ratio[i]) for i, a in enumerate("xyz")}
    return out


def _lines_trace(go: Any, lines: np.ndarray, name: str, color: str, width: float, dash: str = "solid",
                 legend: bool = True, text: str = "", group: str | None = None) -> Any:
    return go.Scatter3d(x=lines[:, 0], y=lines[:, 1], z=lines[:, 2], mode="lines", name=name,
                        line={"color": color, "width": width, "dash": dash}, showlegend=legend,
                        legendgroup=group, hoverinfo="text+name", text=text)


def scene_figure(*, cloud_W: Any = None, grasps: Sequence[Any] = (),
                 silhouettes: Mapping[str, Mapping[str, Any]] | None = None, world_W: Any = None,
                 bases: Sequence[Base] = (), footprint: Any = None, executed: GraspView | None = None,
                 top: int = 20, title: str = "") -> Any:
    """A plotly Figure of the scene, in W (m).

    ``cloud_W`` (n, 3) the model; ``grasps`` best first (``GraspView`` s, or ``Grasp`` objects /
    grasps.json entries): the best ``top`` drawn as hands at G_f (solid) and G_p (dotted) with
    the approach between them, the best thickest, the rest of them as dots at G_f;
    ``silhouettes`` the gripper's (``GripperModel.silhouettes()``); ``world_W`` (m, 3) occupied
    voxel centres of the room map W; ``bases`` base poses drawn as ``footprint`` (k, 2, in B)
    with their heading; ``executed`` a grasp drawn black (the one the robot ran). A slider
    steps through the ``top`` grasps one at a time, from the best ("all" shows them together); buttons switch
    between a close-up of the object, the grasping area (object and bases) and the whole room.
    Raises InvalidInputError for NaN points, a malformed pose or ``top`` < 1."""
    import plotly.graph_objects as go  # deferred: see the module docstring

    if isinstance(top, bool) or not isinstance(top, int) or top < 1:
        raise InvalidInputError(f"top must be an integer >= 1, got {top!r}")
    cloud = _points(cloud_W, "cloud_W")
    world = _points(world_W, "world_W")
    views = [g if isinstance(g, GraspView) else GraspView.of(g) for g in grasps]
    types = list(dict.fromkeys(g.type for g in views + ([executed] if executed else [])))
    colors = grasp_colors(types)
    shapes = {t: hand_outline((silhouettes or {}).get(t)) for t in types}
    fig = go.Figure()
    fixed: list[bool] = []  # per trace: True = always visible, False = one of the slider's grasps

    def add(trace: Any, always: bool = True) -> None:
        fig.add_trace(trace)
        fixed.append(always)

    if len(world):
        shown = _subsample(world, MAX_VOXELS)
        add(go.Scatter3d(x=shown[:, 0], y=shown[:, 1], z=shown[:, 2], mode="markers",
                         name=f"room map W ({len(shown)} of {len(world)} occupied voxels)",
                         marker={"size": 2.5, "symbol": "square", "color": shown[:, 2], "colorscale": "Blues",
                                 "opacity": 0.35}, hoverinfo="skip"))
    if len(cloud):
        shown = _subsample(cloud, MAX_POINTS)
        add(go.Scatter3d(x=shown[:, 0], y=shown[:, 1], z=shown[:, 2], mode="markers",
                         name=f"model ({len(cloud)} points)",
                         marker={"size": 1.6, "color": shown[:, 2], "colorscale": [[0, "#c8c8c8"], [1, "#303030"]],
                                 "opacity": 0.9},
                         hoverinfo="skip"))
    poly = None if footprint is None else np.asarray(footprint, float).reshape(-1, 2)
    for b in bases:
        T = b.T_W_B
        parts = []
        if poly is not None:
            P = np.vstack([poly, poly[:1]])
            parts.append(np.column_stack([P @ T[:2, :2].T + T[:2, 3], np.full(len(P), 0.02)]))
        head = np.array([T[:3, 3], T[:3, 3] + 0.4 * T[:3, 0]])
        head[:, 2] = 0.02
        parts += [np.full((1, 3), np.nan), head]
        add(_lines_trace(go, np.vstack(parts), b.label, b.color, 4))
    rest = views[top:]
    for t in types:
        ends = np.array([g.T_W_Gf[:3, 3] for g in rest if g.type == t]).reshape(-1, 3)
        if len(ends):
            add(go.Scatter3d(x=ends[:, 0], y=ends[:, 1], z=ends[:, 2], mode="markers",
                             name=f"other {t} grasps ({len(ends)}, at G_f)",
                             marker={"size": 2, "color": colors[t]}, hoverinfo="name"))
    if executed is not None:
        add(_lines_trace(go, hand_lines_W(executed.T_W_Gf, shapes[executed.type]),
                         f"executed {executed.type} grasp", "black", 7, text=executed.text))
    best = views[:top]
    first_grasp = len(fixed)
    listed: set[str] = set()  # one legend entry per type (and the best's own); a click hides the type
    for k, g in enumerate(best):
        width = 7 if k == 0 else 2.5
        group = "best" if k == 0 else g.type
        legend = group not in listed
        listed.add(group)
        label = (f"#1 {g.type} (best): G_f solid, G_p dotted" if k == 0
                 else f"{g.type} hands among the best {len(best)}")
        gap = np.full((1, 3), np.nan)
        line = np.vstack([hand_lines_W(g.T_W_Gf, shapes[g.type]), gap,
                          np.stack([g.T_W_Gp[:3, 3], g.T_W_Gf[:3, 3]])])
        add(_lines_trace(go, line, label, colors[g.type], width, legend=legend, text=f"#{k + 1} {g.text}",
                         group=group), always=False)
        add(_lines_trace(go, hand_lines_W(g.T_W_Gp, shapes[g.type]), label, colors[g.type],
                         max(width / 2, 1.5), dash="dot", legend=False, text=f"#{k + 1} pre-grasp", group=group),
            always=False)
    steps = [{"label": "all", "method": "update",
              "args": [{"visible": [True] * len(fixed)}, {"title.text": f"{title}: the best {len(best)} grasps"}]}]
    for k, g in enumerate(best):
        vis = [True if f else (i - first_grasp) // 2 == k for i, f in enumerate(fixed)]
        steps.append({"label": str(k + 1), "method": "update",
                      "args": [{"visible": vis}, {"title.text": f"{title}: grasp #{k + 1}, {g.text}"}]})
    close = _box([np.vstack([g.T_W_Gf[:3, 3], g.T_W_Gp[:3, 3]]) for g in best] or [cloud], 0.08)
    area = _box([cloud] + [b.T_W_B[:3, 3][None] for b in bases], 0.6)
    room = _box([cloud, world] + [b.T_W_B[:3, 3][None] for b in bases], 0.1)
    buttons = [{"label": name, "method": "relayout", "args": [_view(box)]}
               for name, box in (("object", close), ("grasping area", area), ("room", room)) if box is not None]
    # The page opens on the best grasp alone (step "1"); "all" shows the best ``top`` together.
    for i, v in enumerate(steps[1]["args"][0]["visible"] if best else []):
        fig.data[i].visible = v
    layout: dict[str, Any] = {
        "title": {"text": steps[1]["args"][1]["title.text"] if best else title, "font": {"size": 14}},
        "margin": {"l": 0, "r": 0, "t": 40, "b": 0}, "height": 720,
        "legend": {"x": 0.0, "y": 0.98, "bgcolor": "rgba(255,255,255,0.7)", "font": {"size": 11}},
        "scene": {"xaxis": {"title": {"text": "x_W (m)"}}, "yaxis": {"title": {"text": "y_W (m)"}},
                  "zaxis": {"title": {"text": "z_W (m)"}},
                  "camera": {"eye": {"x": -1.3, "y": -1.3, "z": 0.9}}},
    }
    if best:
        layout["sliders"] = [{"active": 1, "steps": steps, "currentvalue": {"prefix": "grasp: "},
                              "pad": {"t": 10}, "x": 0.05, "len": 0.9}]
    if buttons:
        layout["updatemenus"] = [{"type": "buttons", "direction": "right", "buttons": buttons,
                                  "x": 1.0, "xanchor": "right", "y": 1.0, "yanchor": "top",
                                  "showactive": True}]
    fig.update_layout(**layout)
    if close is not None:
        fig.update_layout(**_view(close))
    return fig


def figure_html(fig: Any, div_id: str = "view3d") -> str:
    """The figure as an HTML fragment (a div and its script) with plotly's JavaScript embedded:
    no network needed to show it."""
    return fig.to_html(full_html=False, include_plotlyjs=True, div_id=div_id,
                       config={"displaylogo": False, "responsive": True})


def write_page(path: str | Path, fig: Any, title: str, intro_html: str = "") -> None:
    """Writes a self-contained page at ``path``: ``title``, ``intro_html`` and the figure."""
    page = ("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>" + html.escape(title) + "</title>"
            "<style>body{font-family:sans-serif;max-width:1300px;margin:auto}</style></head><body>"
            f"<h1>{html.escape(title)}</h1>{intro_html}" + figure_html(fig) + "</body></html>")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(page)
