"""Shape completion from one view by a symmetry plane (Bohg et al. 2011, "Mind the gap - robotic
grasping under incomplete observation", ICRA): most household objects are mirror-symmetric about
a plane perpendicular to the surface they stand on, so the hidden back of a one-sided cloud is
guessed as the mirror image of its front. The plane is the hypothesis whose mirrored points
least contradict what the sensor saw: a mirrored point nearer to the sensor than the surface
observed along its ray lies in space the sensor saw through (free space), and one below the
supporting plane lies inside the table, one along a ray that returned nothing was seen through.
A mirrored point behind the observed surface along its ray is what a hidden back looks like.
Each hypothesis is scored by the share of contradicting points minus the share of hidden ones;
the lowest (then the one nearest the observed centroid) is kept.

Frames: everything is in the planner frame P (z up, supporting plane z = 0, raw_cloud.py), m."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from taskgrasp import _core
from taskgrasp.cloud import PointCloud
from taskgrasp.config import Config, default_config
from taskgrasp.inputs import as_threads

__all__ = ["Completion", "complete_by_symmetry", "completed_contacts"]


@dataclass(frozen=True, eq=False)
class Completion:
    """``cloud`` the observed points then the added mirrored ones (normals mirrored too);
    ``completed`` (N,) True for the added points; ``plane`` (4,) the symmetry plane m.p = d as
    (m_x, m_y, 0, d) in P; ``violations`` the share of mirrored points in free space or below
    the table for that plane; ``hypotheses`` how many planes were scored."""

    cloud: PointCloud
    completed: np.ndarray
    plane: np.ndarray
    violations: float
    hypotheses: int


def _bin_keys(points: np.ndarray, viewpoint: np.ndarray, bin_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """(azimuth, elevation) bin key and range (m) of each point seen from ``viewpoint``."""
    d = points - viewpoint
    r = np.linalg.norm(d, axis=1)
    az = np.arctan2(d[:, 1], d[:, 0])
    el = np.arcsin(np.clip(d[:, 2] / np.maximum(r, 1e-12), -1, 1))
    return np.floor(az / bin_rad).astype(np.int64) * 100_000 + np.floor(el / bin_rad).astype(np.int64), r


def _range_image(points: np.ndarray, viewpoint: np.ndarray, bin_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """Nearest observed range per (azimuth, elevation) bin seen from ``viewpoint``: the sorted
    bin keys and their ranges (a lookup is a binary search)."""
    keys, r = _bin_keys(points, viewpoint, bin_rad)
    order = np.lexsort((r, keys))
    keys, r = keys[order], r[order]
    first = np.ones(len(keys), bool)
    first[1:] = keys[1:] != keys[:-1]
    return keys[first], r[first]


def _score(mirrored: np.ndarray, viewpoint: np.ndarray, image: tuple[np.ndarray, np.ndarray], bin_rad: float,
           tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Per mirrored point: whether it contradicts the view, whether it is hidden behind observed
    surface.
    Contradicting: nearer than the surface seen along its ray (free space), along a ray that
    returned nothing (the sensor saw through it), or below the table."""
    keys, r = _bin_keys(mirrored, viewpoint, bin_rad)
    image_keys, image_r = image
    at = np.minimum(np.searchsorted(image_keys, keys), len(image_keys) - 1)
    seen = np.where(image_keys[at] == keys, image_r[at], -np.inf)
    bad = (r < seen - tol) | ~np.isfinite(seen) | (mirrored[:, 2] < -tol)
    hidden = np.isfinite(seen) & (r > seen + tol) & ~bad
    return bad, hidden


def _score_angles(X: np.ndarray, centre: np.ndarray, offsets: np.ndarray, angles: np.ndarray, vp: np.ndarray,
                  image: tuple[np.ndarray, np.ndarray], bin_rad: float, tol: float) -> list[tuple[float, float, Any]]:
    """For each plane normal angle of ``angles`` (rad about z), its best offset as
    (contradicted - hidden share rounded to 1e-6, |offset|, (normal, d, contradicted share))."""
    out = []
    n = len(X)
    for th in angles:
        m = np.array([np.cos(th), np.sin(th), 0.0])
        ds = m @ centre + offsets
        # Every offset of this orientation at once: (offsets * N, 3) mirrored points.
        Xm = (X[None] - 2.0 * ((X @ m)[None] - ds[:, None])[:, :, None] * m).reshape(-1, 3)
        bad, hidden = _score(Xm, vp, image, bin_rad, tol)
        best = (np.inf, np.inf, None)
        for j, s in enumerate(offsets):
            b, h = bad[j * n:(j + 1) * n].mean(), hidden[j * n:(j + 1) * n].mean()
            # The plane that explains the most hidden surface at the least contradiction; a
            # plane that maps the seen side onto itself (it contains the line of sight) scores 0.
            key = (round(float(b - h), 6), abs(float(s)))
            if key < best[:2]:
                best = (key[0], key[1], (m, ds[j], float(b)))
        out.append(best)
    return out


def complete_by_symmetry(obj: PointCloud, scene_P: np.ndarray, viewpoint_P: np.ndarray,
                         config: Config | None = None, threads: int | None = None) -> Completion:
    """The object ``obj`` (points with outward normals in P) completed by its best vertical
    symmetry plane. ``scene_P`` (M, 3) every observed point in P (the table and background too:
    they say where space is free); ``viewpoint_P`` (3,) the sensor origin in P. Hypotheses:
    plane normals every ``symmetry_step`` in [0, 180) deg about z, offsets from the observed
    centroid along the normal in ``symmetry_offsets`` (m) at ``symmetry_offset_step``, scored on
    ``threads`` threads (None or 0: TASKGRASP_THREADS or every hardware thread; NumPy's loops
    release the GIL), the same plane for any count."""
    cfg = (config or default_config()).perception.raw_cloud
    X, N = obj.points, obj.normals
    vp = np.asarray(viewpoint_P, float)
    centre = X.mean(axis=0)
    ranges = np.linalg.norm(X - vp, axis=1)
    # Bins about two leaves wide at the object's range: finer bins would leave gaps between the
    # downsampled observations that count as unseen, coarser ones blur the silhouette.
    bin_rad = 2.0 * cfg.leaf / float(np.median(ranges))
    lo, hi = cfg.symmetry_offsets
    offsets = np.arange(lo, hi + 1e-9, cfg.symmetry_offset_step)
    # Only the observed points within the cone from the viewpoint that every mirrored point can
    # fall in (the object's radius plus twice the largest offset, about its centroid) matter;
    # the rest of a 640 x 480 view is most of the range image's cost.
    scene = np.asarray(scene_P, float)
    axis = centre - vp
    dist = float(np.linalg.norm(axis))
    reach = float(np.max(np.linalg.norm(X - centre, axis=1))) + 2.0 * max(abs(lo), abs(hi)) + cfg.leaf
    cos_cone = np.cos(np.arctan2(reach, max(dist - reach, 1e-6)))
    rel = scene - vp
    inside = rel @ (axis / dist) >= cos_cone * np.linalg.norm(rel, axis=1)
    image = _range_image(scene[inside], vp, bin_rad)
    angles = np.arange(0.0, np.pi - 1e-9, cfg.symmetry_step)
    workers = min(len(angles), _core.resolve_threads(as_threads(0 if threads is None else threads)))
    chunks = [angles[k::workers] for k in range(workers)]
    score = partial(_score_angles, X, centre, offsets, vp=vp, image=image, bin_rad=bin_rad,
                    tol=cfg.free_space_tolerance)
    if workers > 1:
        with ThreadPoolExecutor(workers) as pool:
            parts = list(pool.map(score, chunks))
    else:
        parts = [score(angles)]
        chunks = [angles]
    # Back in angle order, then the first strict minimum: the plane a single thread keeps.
    per_angle = sorted((float(th), r) for chunk, part in zip(chunks, parts) for th, r in zip(chunk, part))
    best = (np.inf, np.inf, None)
    for _, r in per_angle:
        if r[:2] < best[:2]:
            best = r
    m, d, violations = best[2]
    Xm = X - 2.0 * (X @ m - d)[:, None] * m
    Nm = N - 2.0 * (N @ m)[:, None] * m
    # Mirrored points that fall on observed ones add nothing: only the new ones are kept.
    from scipy.spatial import cKDTree  # deferred: SciPy's import costs ~0.2 s

    dist, _ = cKDTree(X).query(Xm)
    new = dist > cfg.leaf
    pts = np.vstack([X, Xm[new]])
    nrm = np.vstack([N, Nm[new]])
    completed = np.r_[np.zeros(len(X), bool), np.ones(int(new.sum()), bool)]
    return Completion(PointCloud(pts, nrm), completed, np.array([m[0], m[1], 0.0, d]), float(violations),
                      len(angles) * len(offsets))


def completed_contacts(contacts: np.ndarray, completion: Completion) -> int:
    """How many of a grasp's contacts (k, 3), P) lie on completed points: the nearest point of
    the completed cloud to the contact is a mirrored one."""
    from scipy.spatial import cKDTree

    c = np.asarray(contacts, float).reshape(-1, 3)
    if len(c) == 0:
        return 0
    _, idx = cKDTree(completion.cloud.points).query(c)
    return int(np.sum(completion.completed[idx]))
