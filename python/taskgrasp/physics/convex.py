"""Convex pieces of each scene object for MuJoCo's collision detection, in the object's
frame O (m). MuJoCo collides a mesh through its convex hull, so a concave object must be given
as convex pieces: a library object already is (its parts are convex primitives), a user's
mesh uses the convex decomposition given with it in the scene (``convex_parts``), and
otherwise one computed by CoACD (``physics.coacd``)."""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from taskgrasp import _core
from taskgrasp.config.physics import Coacd
from taskgrasp.errors import DecompositionError
from taskgrasp.physics import _coacd_worker

__all__ = ["ConvexPiece", "coacd_pieces", "convex_pieces"]

#: Pieces thinner than this (m^3) cannot carry mass or a contact normal.
MIN_VOLUME = 1e-9


@dataclass(frozen=True)
class ConvexPiece:
    """A convex piece: ``vertices`` (n, 3) in O (m), ``faces`` (m, 3) vertex indices."""

    vertices: np.ndarray
    faces: np.ndarray


def _hull_volume(vertices: np.ndarray) -> float:
    if len(vertices) < 4:
        return 0.0
    try:
        return float(ConvexHull(vertices).volume)
    except (QhullError, ValueError):
        return 0.0  # coplanar or collinear: no volume


def _checked(vertices: np.ndarray, faces: np.ndarray, what: str) -> ConvexPiece:
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if not np.all(np.isfinite(v)):
        raise DecompositionError(f"{what}: non-finite vertices")
    if _hull_volume(v) < MIN_VOLUME:
        raise DecompositionError(
            f"{what}: the piece has no volume (fewer than 4 vertices off one "
            f"plane); convex pieces must be solid"
        )
    return ConvexPiece(v, f)


def coacd_pieces(
    vertices: np.ndarray, faces: np.ndarray, cfg: Coacd, what: str
) -> list[ConvexPiece]:
    """CoACD's convex decomposition of a closed mesh, run in a child process (a crash of the
    native library becomes a DecompositionError). Raises DecompositionError for a mesh with no
    volume, when CoACD fails or crashes, or when it returns no solid piece."""
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int32).reshape(-1, 3)
    if len(f) < 4 or not np.all(np.isfinite(v)) or _hull_volume(v) < MIN_VOLUME:
        raise DecompositionError(
            f"{what}: the mesh cannot be split into convex pieces: it encloses "
            f"no volume ({len(v)} vertices, {len(f)} triangles); give a closed "
            f"solid mesh or its convex parts (convex_parts in the scene)"
        )
    options = {
        "threshold": cfg.threshold,
        "max_convex_hull": cfg.max_convex_hull,
        "preprocess_resolution": cfg.preprocess_resolution,
        "mcts_iterations": cfg.mcts_iterations,
        "mcts_nodes": cfg.mcts_nodes,
        "seed": cfg.seed,
    }
    # spawn, not fork: the parent may hold MuJoCo's and OpenMP's threads.
    context = multiprocessing.get_context("spawn")
    try:
        with ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
            parts = pool.submit(_coacd_worker.run, v, f, options).result()
    except BrokenProcessPool as exc:
        raise DecompositionError(
            f"{what}: CoACD crashed on the mesh; give its convex parts (convex_parts in the scene)"
        ) from exc
    except Exception as exc:  # CoACD raises plain RuntimeErrors
        raise DecompositionError(f"{what}: CoACD could not split the mesh: {exc}") from exc
    pieces = []
    for pv, pf in parts:
        pv = np.asarray(pv, dtype=np.float64)
        if _hull_volume(pv) >= MIN_VOLUME:
            pieces.append(ConvexPiece(pv, np.asarray(pf, dtype=np.int64)))
    if not pieces:
        raise DecompositionError(f"{what}: CoACD returned no solid convex piece")
    return pieces


def convex_pieces(scene, name: str, cfg: Coacd) -> list[ConvexPiece]:
    """Convex pieces of the scene element ``name`` in its frame O. ``scene`` is a
    taskgrasp Scene. Raises UnknownNameError (no such element) or DecompositionError."""
    element = scene.core.element_by_name(name)
    if name in scene.convex_parts:
        return [
            _checked(
                np.asarray(p.vertices), np.asarray(p.triangles), f"object '{name}' convex part {i}"
            )
            for i, p in enumerate(scene.convex_parts[name])
        ]
    if element.source in _core.library_object_names():
        return [
            _checked(np.asarray(p.vertices), np.asarray(p.triangles), f"object '{name}' part {i}")
            for i, p in enumerate(element.parts)
        ]
    merged = _core.merge_meshes(list(element.parts))
    v, f = _closed(np.asarray(merged.vertices), np.asarray(merged.triangles), f"object '{name}'")
    return coacd_pieces(v, f, cfg, f"object '{name}'")


def _closed(vertices: np.ndarray, faces: np.ndarray, what: str) -> tuple[np.ndarray, np.ndarray]:
    """The mesh with coincident vertices welded (files that repeat a vertex per face are closed
    all the same), if it is then closed; else DecompositionError. CoACD on an open mesh has
    no inside to split and can run for minutes, and MuJoCo's hull of it is not the object."""
    scale = max(float(np.ptp(vertices, axis=0).max()), 1e-9)
    key = np.round(vertices / (scale * 1e-7)).astype(np.int64)  # 0.1 ppm of the size: coincident
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    welded_v, welded_f = vertices[first], inverse.reshape(-1)[faces]
    welded_f = welded_f[(welded_f[:, 0] != welded_f[:, 1]) & (welded_f[:, 1] != welded_f[:, 2])
                        & (welded_f[:, 0] != welded_f[:, 2])]
    # Closed: every edge borders an even number of triangles (two for a manifold; four where two
    # closed parts that overlap share an edge, as in a union of boxes). An edge of one is a hole.
    edges = np.sort(np.concatenate([welded_f[:, [0, 1]], welded_f[:, [1, 2]], welded_f[:, [2, 0]]]), axis=1)
    _, uses = np.unique(edges, axis=0, return_counts=True)
    if len(welded_f) == 0 or np.any(uses % 2):
        raise DecompositionError(
            f"{what}: the mesh is not watertight (it has open edges), so it has no inside to simulate; "
            "close it, or give its convex parts (convex_parts in the scene)"
        )
    return welded_v, welded_f
