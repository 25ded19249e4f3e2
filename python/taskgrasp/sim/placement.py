"""Where a scene's elements may be: the checks a scene passes before anything scans it or
simulates it, so that a careless YAML file (an object off the table, out of the room, under the
floor, inside another object or an obstacle, a table larger than the room) is refused in one line
instead of scanning an empty table or exploding in the physics engine.

The rules (docs/scenes.md):
- every object, obstacle and the table lie inside the room: within its walls in x, y and
  between the floor and the top of the walls (1 mm tolerance);
- an object placed without ``z`` rests on the table: the centre of its footprint is over the
  table top;
- no two of the objects, obstacles and the table interpenetrate by more than ``DEPTH``: points
  sampled on one element's surface may not lie deeper than that inside another's convex parts
  (for a user's non-convex mesh without ``convex_parts``, inside its convex hull: an object
  nested in another's concavity is refused too, give convex parts to allow it);
- an object is at least ``MIN_OBJECT`` across; at most ``MAX_ELEMENTS`` objects and obstacles.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from taskgrasp import _core

__all__ = ["check_placement", "DEPTH", "MIN_OBJECT", "MAX_ELEMENTS"]

#: Interpenetration allowed between elements: resting contact and the ray caster's rounding.
DEPTH = 0.003
#: Smaller than this across is a unit mistake (a mesh in mm scaled twice), not an object: the
#: Hokuyo's range noise is 1 cm.
MIN_OBJECT = 0.005
#: Objects and obstacles a scene may hold (each pair is checked for overlap).
MAX_ELEMENTS = 100
_TOL = 0.001
_SAMPLES = 1500


def _parts_W(e: _core.SceneElement) -> list[np.ndarray]:
    T = np.asarray(e.T_W_O)
    return [np.asarray(p.vertices) @ T[:3, :3].T + T[:3, 3] for p in e.parts]


def _bounds(parts: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    allv = np.vstack(parts)
    return allv.min(axis=0), allv.max(axis=0)


def _hull_planes(parts: list[np.ndarray]) -> list[np.ndarray]:
    planes = []
    for v in parts:
        try:
            planes.append(ConvexHull(v).equations)  # rows (n, d): n.p + d <= 0 inside
        except (QhullError, ValueError):
            continue  # a flat part encloses no volume: nothing can be inside it
    return planes


def _depth_inside(points: np.ndarray, planes: list[np.ndarray]) -> np.ndarray:
    """How deep each point lies inside the union of the convex parts (<= 0: outside)."""
    depth = np.zeros(len(points))
    for eq in planes:
        signed = points @ eq[:, :3].T + eq[:, 3]  # <= 0 inside each face's half-space
        depth = np.maximum(depth, -signed.max(axis=1))
    return depth


def _bad(name: str, msg: str) -> _core.InvalidInputError:
    return _core.InvalidInputError(f"scene element '{name}': {msg}")


def _check_room(e: _core.SceneElement, lo: np.ndarray, hi: np.ndarray, room: Mapping[str, Any]) -> None:
    c, size = np.asarray(room["center_xy"], float), np.asarray(room["size"], float)
    inner_lo = np.array([*(c - size / 2), 0.0]) - _TOL
    inner_hi = np.array([*(c + size / 2), float(room["wall_height"])]) + _TOL
    if lo[2] < inner_lo[2]:
        raise _bad(e.name, f"reaches {-lo[2]:.3g} m under the floor (z = 0); it must stand on or above it")
    if np.any(lo < inner_lo) or np.any(hi > inner_hi):
        raise _bad(e.name, f"spans {np.round(lo, 3).tolist()} .. {np.round(hi, 3).tolist()} m, outside the room "
                           f"{np.round(inner_lo + _TOL, 3).tolist()} .. {np.round(inner_hi - _TOL, 3).tolist()} m")


def _over_table(xy: np.ndarray, table: Mapping[str, Any]) -> bool:
    c = np.asarray(table["center_xy"], float)
    yaw = np.radians(float(table["yaw_deg"]))
    R = np.array([[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]])
    local = R @ (xy - c)
    return bool(np.all(np.abs(local) <= np.asarray(table["size"], float) / 2 + _TOL))


def check_placement(scene: _core.Scene, room: Mapping[str, Any] | None, table: Mapping[str, Any] | None,
                    resting: set[str]) -> None:
    """Raises InvalidInputError naming the element and the rule it breaks (module docstring).
    ``room`` / ``table``: their specs (None: the scene has none); ``resting``: the objects
    placed on the table (no ``z``)."""
    kinds = (_core.ElementKind.object, _core.ElementKind.obstacle, _core.ElementKind.table)
    elements = [e for e in scene.elements if e.kind in kinds]
    movable = [e for e in elements if e.kind is not _core.ElementKind.table]
    if len(movable) > MAX_ELEMENTS:
        raise _core.ResourceLimitError(f"a scene holds at most {MAX_ELEMENTS} objects and obstacles, got {len(movable)}")
    parts = {e.id: _parts_W(e) for e in elements}
    bounds = {e.id: _bounds(parts[e.id]) for e in elements}
    for e in elements:
        lo, hi = bounds[e.id]
        if e.kind is _core.ElementKind.object and float(np.max(hi - lo)) < MIN_OBJECT:
            raise _bad(e.name, f"is {float(np.max(hi - lo)):.3g} m across; an object is at least {MIN_OBJECT} m "
                               "(check the mesh's units and scale)")
        if room is not None:
            _check_room(e, lo, hi, room)
        if e.name in resting and table is not None and not _over_table((lo[:2] + hi[:2]) / 2, table):
            raise _bad(e.name, f"stands at xy {np.round((lo[:2] + hi[:2]) / 2, 3).tolist()}, off the table "
                               f"(centre {list(table['center_xy'])}, size {list(table['size'])}); give 'z' to place "
                               "it elsewhere")
    _check_overlaps(scene, elements, parts, bounds)


def _check_overlaps(scene: _core.Scene, elements: list, parts: dict, bounds: dict) -> None:
    samples: dict[int, np.ndarray] = {}
    planes: dict[int, list[np.ndarray]] = {}
    for i, a in enumerate(elements):
        for b in elements[i + 1:]:
            (alo, ahi), (blo, bhi) = bounds[a.id], bounds[b.id]
            if np.any(alo > bhi - DEPTH) or np.any(blo > ahi - DEPTH):
                continue  # boxes apart: no overlap possible
            if a.kind is _core.ElementKind.table and b.kind is _core.ElementKind.table:
                continue
            for x, y in ((a, b), (b, a)):
                if x.id not in samples:
                    cloud, _ = scene.sample_surface(_SAMPLES, 0, [x.id])
                    samples[x.id] = np.asarray(cloud.points)
                if y.id not in planes:
                    planes[y.id] = _hull_planes(parts[y.id])
                inside = _depth_inside(samples[x.id], planes[y.id]) > DEPTH
                if inside.sum() >= max(3, 0.002 * len(inside)):
                    raise _core.InvalidInputError(
                        f"scene elements '{a.name}' ({a.kind.name}) and '{b.name}' ({b.kind.name}) overlap: "
                        f"{int(inside.sum())} of {len(inside)} surface points of '{x.name}' lie inside "
                        f"'{y.name}'; move one of them")
