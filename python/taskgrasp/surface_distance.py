"""Exact distance from points to a triangle mesh (the true surface of the simulated objects), for
the model-accuracy figures of the modelling loop (docs/modelling.md, "Model accuracy").

Why exact and not a dense sample: the distance to the nearest of N surface samples is inflated by
up to the sampling spacing (about 1 mm at 100k samples on a can), which a figure meant to say
"within 1.5 cm" should not carry. The mesh is what the simulator's rays hit, so the distance to it
is the distance to the truth.

How: Open3D's closest-point query (``RaycastingScene``, Embree's BVH, float32) finds each point's
nearest triangle, and the float64 point-triangle distance (Ericson) to that triangle is the
result. Where float32 cannot tell two triangles apart (their distances within its rounding) it
may name either, which changes the distance by less than a micrometre. 8000 points 1 cm around the
tin can's 192 / the drill's 420 / the mustard bottle's 768 triangles: 15 / 12 / 17 ms, against
0.86 / 1.31 / 2.49 s for the all-pairs float64 distance this replaced, with distances equal to it
within 0.43 / 0.001 / 0.002 um.
Units: m; points and vertices in one frame (the caller's)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp.errors import InvalidInputError

__all__ = ["point_mesh_distance"]


def _closest_on_triangles(p: np.ndarray, A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """Squared distances from points ``p`` to triangles (A, B, C), all (..., 3) and broadcast
    against each other (shape: the broadcast one without its last axis), by the Voronoi regions of
    the triangle (Ericson, Real-Time Collision Detection, 5.1.5), vectorised."""
    ab, ac = B - A, C - A
    ap, bp, cp = p - A, p - B, p - C
    d1, d2 = (ab * ap).sum(-1), (ac * ap).sum(-1)
    d3, d4 = (ab * bp).sum(-1), (ac * bp).sum(-1)
    d5, d6 = (ab * cp).sum(-1), (ac * cp).sum(-1)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    # Default: the face interior (barycentric v, w).
    denom = va + vb + vc
    denom = np.where(np.abs(denom) > 1e-300, denom, 1.0)
    v, w = vb / denom, vc / denom
    with np.errstate(divide="ignore", invalid="ignore"):
        # Edge AB, AC and BC regions (the parameters along each edge).
        t_ab = np.where(d1 - d3 != 0, d1 / (d1 - d3), 0.0)
        t_ac = np.where(d2 - d6 != 0, d2 / (d2 - d6), 0.0)
        t_bc = np.where((d4 - d3) + (d5 - d6) != 0, (d4 - d3) / ((d4 - d3) + (d5 - d6)), 0.0)
    regions = [
        ((d1 <= 0) & (d2 <= 0), 0.0, 0.0),                                 # vertex A
        ((d3 >= 0) & (d4 <= d3), 1.0, 0.0),                                 # vertex B
        ((d6 >= 0) & (d5 <= d6), 0.0, 1.0),                                 # vertex C
        ((vc <= 0) & (d1 >= 0) & (d3 <= 0), t_ab, 0.0),                     # edge AB
        ((vb <= 0) & (d2 >= 0) & (d6 <= 0), 0.0, t_ac),                     # edge AC
        ((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0), 1.0 - t_bc, t_bc),    # edge BC
    ]
    done = np.zeros(v.shape, bool)
    for mask, rv, rw in regions:
        m = mask & ~done
        v = np.where(m, rv, v)
        w = np.where(m, rw, w)
        done |= m
    q = A + v[..., None] * ab + w[..., None] * ac
    r = p - q
    return (r * r).sum(-1)


def point_mesh_distance(points: ArrayLike, vertices: ArrayLike, triangles: ArrayLike) -> np.ndarray:
    """(N,) the exact distance (m) from each of ``points`` (N, 3) to the nearest point of the
    triangle mesh (``vertices`` (V, 3), ``triangles`` (T, 3) vertex indices), all in one frame.
    Raises InvalidInputError for wrong shapes, non-finite values, an index out of range or an
    empty mesh."""
    P = np.asarray(points, dtype=np.float64)
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(triangles)
    if P.ndim != 2 or P.shape[1] != 3 or V.ndim != 2 or V.shape[1] != 3 or F.ndim != 2 or F.shape[1] != 3:
        raise InvalidInputError(f"point_mesh_distance: points (N, 3), vertices (V, 3) and triangles (T, 3) expected, "
                                f"got {P.shape}, {V.shape}, {F.shape}")
    if len(F) == 0 or len(V) == 0:
        raise InvalidInputError("point_mesh_distance: the mesh has no triangle")
    if not (np.isfinite(P).all() and np.isfinite(V).all()):
        raise InvalidInputError("point_mesh_distance: points and vertices must be finite")
    if not np.issubdtype(F.dtype, np.integer) or F.min() < 0 or F.max() >= len(V):
        raise InvalidInputError(f"point_mesh_distance: triangle indices must be integers in 0 .. {len(V) - 1}")
    if len(P) == 0:
        return np.zeros(0)
    tri = F[_nearest_triangles(P, V, F)]  # (N, 3)
    return np.sqrt(_closest_on_triangles(P, V[tri[:, 0]], V[tri[:, 1]], V[tri[:, 2]]))


def _nearest_triangles(P: np.ndarray, V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(N,) index of each point's nearest triangle by Open3D's BVH (float32, centred on the mesh so
    that W coordinates keep sub-micrometre steps)."""
    import open3d as o3d  # deferred on purpose: a slow import (seconds) that only this figure needs

    c = V.mean(axis=0)
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor((V - c).astype(np.float32)), o3d.core.Tensor(F.astype(np.uint32)))
    hits = scene.compute_closest_points(o3d.core.Tensor((P - c).astype(np.float32)))
    return hits["primitive_ids"].numpy().astype(np.int64)
