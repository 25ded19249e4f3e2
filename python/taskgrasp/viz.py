"""Pictures of clouds and scenes (PNG, matplotlib's Agg backend: no screen needed)."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

__all__ = ["plot_scan_png"]

_KIND_COLORS = {"object": "#d62728", "table": "#8c564b", "floor": "#7f7f7f", "wall": "#bcbd22",
                "obstacle": "#1f77b4"}


def _subsample(n: int, limit: int, seed: int = 0) -> np.ndarray:
    if n <= limit:
        return np.arange(n)
    return np.sort(np.random.default_rng(seed).choice(n, size=limit, replace=False))


def plot_scan_png(path: str | Path, points_W: np.ndarray, kinds: Sequence[str],
                  region_center: np.ndarray, region_size: np.ndarray, sensor_W: np.ndarray,
                  title: str, normals_W: np.ndarray | None = None, max_points: int = 40000) -> None:
    """Two panels: the whole scan coloured by the kind of element hit (with the sensor), and a
    close-up of the object region coloured by height, with a few normals as strokes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinds_arr = np.asarray(kinds)
    fig = plt.figure(figsize=(13, 6), dpi=110)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    idx = _subsample(len(points_W), max_points)
    for kind, color in _KIND_COLORS.items():
        sel = idx[kinds_arr[idx] == kind]
        if len(sel):
            ax.scatter(*points_W[sel].T, s=0.3, c=color, label=f"{kind} ({np.sum(kinds_arr == kind)})")
    ax.scatter(*sensor_W.reshape(1, 3).T, s=4, c="k", marker="^", label="sensor")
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
