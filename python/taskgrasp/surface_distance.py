"""Exact distance from points to a triangle mesh (the true surface of the simulated objects), for
the model-accuracy figures of the modelling loop (docs/modelling.md, "Model accuracy").

Why exact and not a dense sample: the distance to the nearest of N surface samples is inflated by
up to the sampling spacing (about 1 mm at 100k samples on a can), which a figure meant to say
"within 1.5 cm" should not carry. The mesh is what the simulator's rays hit, so the distance to it
is the distance to the truth. Units: m; points and vertices in one frame (the caller's)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp.errors import InvalidInputError

__all__ = ["point_mesh_distance"]

#: Point-triangle pairs evaluated at once (memory ~ 40 float64 arrays of this size).
_CHUNK_PAIRS = 1 << 20


def _closest_on_triangles(P: np.ndarray, A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """(n, t) squared distances from n points P to t triangles (A, B, C), by the Voronoi regions
    of the triangle (Ericson, Real-Time Collision Detection, 5.1.5), vectorised."""
    p = P[:, None, :]
    ab, ac = (B - A)[None], (C - A)[None]
    ap, bp, cp = p - A[None], p - B[None], p - C[None]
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
    q = A[None] + v[..., None] * ab + w[..., None] * ac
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
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    out = np.empty(len(P))
    step = max(1, _CHUNK_PAIRS // len(F))
    for i in range(0, len(P), step):
        out[i:i + step] = np.sqrt(_closest_on_triangles(P[i:i + step], A, B, C).min(axis=1))
    return out
