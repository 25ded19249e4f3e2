"""The table top the object stands on, for the arm planner (thesis 2.7, 2.10; docs/mission.md).

W's leaves (10 cm) cannot say where the table top is: the leaf that holds it is occupied up to
its upper face, up to 8 cm above the real surface (at 0.72 m, the leaf 0.70 - 0.80 m). The hand,
whose palm discs reach 9 - 10.5 cm from the approach axis, then cannot come low enough for
side grasps on objects shorter than about 20 cm. The plane segmented from the first scan says
where the top is to a few millimetres. :func:`table_top` finds the leaves of W's table layer that
belong to the table (the occupied leaves of that layer connected to the object box O, within
``reach`` of it) and the box that replaces them in the arm planner: their bounding rectangle in
O's frame, from ``thickness`` below the plane to ``clearance`` above it. The mission frees those
leaves in W (with the notch filter of O) and plans against the box instead.

Limits: an object on the table outside O lower than the table leaf's upper face (8 cm here)
is freed with the leaves; the rectangle is the table's bounding box seen in W, so a round or
L-shaped table is over-approximated. Frames: W; m."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskgrasp.errors import InvalidInputError

__all__ = ["TableTop", "table_top"]


@dataclass(frozen=True)
class TableTop:
    """``height``: the plane's height (W z, m) at O's centre; ``leaves`` (K, 3) centres of W's
    table-layer leaves the box replaces; ``T_W_box`` / ``size`` the box (centre frame, edges m)."""

    height: float
    leaves: np.ndarray
    T_W_box: np.ndarray
    size: np.ndarray


def _plane_height(plane: np.ndarray, xy: np.ndarray) -> float:
    n, d = plane[:3], float(plane[3])
    if abs(n[2]) < 0.5:
        raise InvalidInputError(f"the table plane {plane.tolist()} is not horizontal enough")
    return float(-(n[0] * xy[0] + n[1] * xy[1] + d) / n[2])


def table_top(world, plane: np.ndarray, T_W_O: np.ndarray, size_O: np.ndarray, reach: float,
              thickness: float, clearance: float, margin: float = 0.0, floor: float = -np.inf) -> TableTop:
    """The table under the object box O (``T_W_O``, edges ``size_O``) in W (a
    :class:`taskgrasp.mapping.WorldOctree`) given its ``plane`` (n, d; W) from perception.
    Leaves are searched within ``reach`` (m) of O's footprint; the box spans the found leaves
    and O's footprint grown by ``margin`` on every side, from ``thickness`` below the plane's
    height at O's centre to ``clearance`` above it, but not below ``floor`` (W z, m: a thick
    setting makes a solid table). Raises InvalidInputError for a tilted plane or bad sizes."""
    if not (thickness > 0 and clearance >= 0 and reach >= 0 and margin >= 0):
        raise InvalidInputError(f"table box: thickness > 0, clearance, reach, margin >= 0 (m), got "
                                f"{thickness!r}, {clearance!r}, {reach!r}, {margin!r}")
    T_O = np.asarray(T_W_O, float)
    half = np.asarray(size_O, float)[:2] / 2
    z = _plane_height(np.asarray(plane, float), T_O[:2, 3])
    res = world.resolution
    occ = np.asarray(world.occupied_centers(), float).reshape(-1, 3)
    layer = occ[np.abs(occ[:, 2] - z) < res / 2] if len(occ) else occ
    # Flood fill over W's grid (keys from the leaf centres, which sit mid-leaf, so flooring is
    # exact) from the leaves under O's footprint, within the reach of it.
    rel = (layer - T_O[:3, 3]) @ T_O[:3, :3]
    near = np.all(np.abs(rel[:, :2]) <= half + reach, axis=1)
    layer, rel = layer[near], rel[near]
    cells = np.floor(layer[:, :2] / res).astype(int)
    keys = {(int(k[0]), int(k[1])): i for i, k in enumerate(cells)}
    # O itself is notched free in W: the seeds are the leaves of the first ring around it.
    seeds = [i for i, r in enumerate(rel) if np.all(np.abs(r[:2]) <= half + 1.01 * res)]
    seen = set(seeds)
    todo = list(seeds)
    while todo:
        i = todo.pop()
        cx, cy = cells[i]
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                j = keys.get((int(cx + dx), int(cy + dy)))
                if j is not None and j not in seen:
                    seen.add(j)
                    todo.append(j)
    idx = np.array(sorted(seen), int)
    leaves = layer[idx] if len(idx) else np.zeros((0, 3))
    lo, hi = -half, half
    if len(idx):
        lo = np.minimum(lo, rel[idx, :2].min(axis=0) - res / 2)
        hi = np.maximum(hi, rel[idx, :2].max(axis=0) + res / 2)
    lo, hi = lo - margin, hi + margin
    top = z + clearance
    c = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2])
    T = T_O.copy()
    T[:3, 3] = T_O[:3, 3] + T_O[:3, :2] @ c
    depth = max(min(thickness, top - floor), 1e-3)
    T[2, 3] = top - depth / 2
    return TableTop(z, leaves, T, np.array([hi[0] - lo[0], hi[1] - lo[1], depth]))
