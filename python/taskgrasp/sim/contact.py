"""Contact of the simulated robot with the true scene (the collisions the mission counts).

The arm is approximated by capsules around its kinematic chain (shoulder, elbow, wrist, flange,
the SDH's knuckles), ``sim_robot.link_radius`` thick; each capsule is probed by five rays along
it (its axis and four lines on its surface) cast into the scene's true geometry (Embree). A ray
that meets a surface within the segment is a contact. The fingers in front of the knuckles are
left to MuJoCo (the physics trial judges the hand at G_p and on its approach). Frames: base
poses ``T_W_B`` in W (true ones: this is the simulator's ground truth); arm values rad.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from taskgrasp import _core
from taskgrasp.robot import Robot
from taskgrasp.sim.lidar import MAST_OFFSET_B

__all__ = ["ArmContactChecker", "BaseContactChecker", "densify_path"]

#: Points of the chain, (link, offset in the link frame m): shoulder, elbow, wrist, flange,
#: knuckles (the palm's face, 0.0745 m in front of the flange).
CHAIN = (("arm_link_2", (0.0, 0.0, 0.0)), ("arm_link_3", (0.0, 0.0, 0.0)), ("arm_link_5", (0.0, 0.0, 0.0)),
         ("arm_flange", (0.0, 0.0, 0.0)), ("sdh_palm", (0.0, 0.0, 0.0745)))


def densify_path(path: np.ndarray, step: float) -> np.ndarray:
    """(K, 6) joint path with states inserted so that no joint moves more than ``step`` rad
    between consecutive states (the first and last states kept)."""
    P = np.asarray(path, dtype=float)
    if len(P) < 2:
        return P
    out = [P[0]]
    for a, b in zip(P[:-1], P[1:]):
        n = max(1, int(math.ceil(np.max(np.abs(b - a)) / step)))
        for k in range(1, n + 1):
            out.append(a + (b - a) * (k / n))
    return np.asarray(out)


def first_contact(scene: Any, names: dict[int, str], origins: np.ndarray, dirs: np.ndarray, lengths: np.ndarray,
                  skip: frozenset[int] = frozenset()) -> str | None:
    """The name of the first scene element (in ray order, ``skip`` ids left out) that one of the
    segments ``origins`` + t ``dirs`` (unit), 0 <= t <= ``lengths``, meets; None when none does."""
    hits = scene.ray_caster.cast(origins, dirs, 0.0, float(lengths.max()), 1)
    dist = np.asarray(hits.distance)
    ids = np.asarray(hits.element_id)
    for k in np.flatnonzero(dist <= lengths):
        if int(ids[k]) not in skip:
            return names.get(int(ids[k]), f"element {int(ids[k])}")
    return None


class ArmContactChecker:
    """Probes the arm's capsules against ``scene`` (a :class:`taskgrasp.sim.Scene`)."""

    def __init__(self, scene: Any, robot: Robot, link_radius: float) -> None:
        self.scene = scene
        self.robot = robot
        self.radius = float(link_radius)
        self._names = {e.id: e.name for e in scene.elements}

    def _chain_W(self, T_W_B: np.ndarray, q_arm: np.ndarray) -> np.ndarray:
        poses = self.robot.link_poses(np.asarray(q_arm, float))
        pts = []
        for link, off in CHAIN:
            T = T_W_B @ poses[link]
            pts.append(T[:3, :3] @ np.asarray(off) + T[:3, 3])
        return np.asarray(pts)

    def contact(self, T_W_B: np.ndarray, q_arm: np.ndarray) -> str | None:
        """The name of the scene element a capsule of the arm touches at ``q_arm`` with the base
        at ``T_W_B`` (true, W), or None."""
        pts = self._chain_W(T_W_B, q_arm)
        origins, dirs, lengths = [], [], []
        for a, b in zip(pts[:-1], pts[1:]):
            d = b - a
            n = float(np.linalg.norm(d))
            if n < 1e-9:
                continue
            u = d / n
            helper = np.array([0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
            e1 = np.cross(u, helper)
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(u, e1)
            for off in (np.zeros(3), e1, -e1, e2, -e2):
                origins.append(a + self.radius * off)
                dirs.append(u)
                lengths.append(n)
        if not origins:
            return None
        return first_contact(self.scene, self._names, np.asarray(origins), np.asarray(dirs), np.asarray(lengths))

    def path_contact(self, T_W_B: np.ndarray, path: np.ndarray, step: float) -> tuple[int, str] | None:
        """The first state (index into the densified path) and element of a contact along the
        (K, 6) ``path``, densified to ``step`` rad, or None."""
        dense = densify_path(path, step)
        for k, q in enumerate(dense):
            where = self.contact(T_W_B, q)
            if where is not None:
                return k, where
        return None


#: Heights (m above the floor) of the lines probed around the base's footprint: the PowerBot's
#: body, the URDF's base_link collision box (0.02 - 0.49 m).
BODY_HEIGHTS = (0.05, 0.15, 0.25, 0.35, 0.45)
#: The Velodyne mast (URDF mast_link): its axis in B (x, y), from and to heights (m), radius (m).
MAST = (tuple(float(v) for v in MAST_OFFSET_B), 0.48, 1.80, 0.04)  # the axis where the Velodyne stands



def _chords(polygon: np.ndarray, y: float) -> list[tuple[float, float]]:
    """The x intervals where the line at ``y`` lies inside the (simple) ``polygon``."""
    xs = []
    n = len(polygon)
    for i in range(n):
        (x0, y0), (x1, y1) = polygon[i], polygon[(i + 1) % n]
        if (y0 > y) != (y1 > y):
            xs.append(x0 + (y - y0) * (x1 - x0) / (y1 - y0))
    xs.sort()
    return list(zip(xs[0::2], xs[1::2]))


class BaseContactChecker:
    """Probes the base's body against ``scene``: at each of BODY_HEIGHTS, rays along every
    edge of the footprint polygon (B frame, m) and along lines across it every
    ``line_spacing`` m (``sim_robot.body_line_spacing``: thinner than a table leg, so a leg
    inside the body is met too, not only one that crosses its edge); and five lines along the
    mast. The floor is left out. The folded arm is the ArmContactChecker's."""

    def __init__(self, scene: Any, footprint: Any, line_spacing: float) -> None:
        self.scene = scene
        self.footprint = np.asarray(footprint, float).reshape(-1, 2)
        self._names = {e.id: e.name for e in scene.elements}
        self._floor = frozenset(e.id for e in scene.elements if e.kind is _core.ElementKind.floor)
        segs = []
        n = len(self.footprint)
        lo, hi = self.footprint[:, 1].min(), self.footprint[:, 1].max()
        ys = np.arange(lo + line_spacing / 2, hi, line_spacing)
        for z in BODY_HEIGHTS:
            for i in range(n):
                a, b = self.footprint[i], self.footprint[(i + 1) % n]
                segs.append(((a[0], a[1], z), (b[0], b[1], z)))
            for y in ys:
                for x0, x1 in _chords(self.footprint, float(y)):
                    segs.append(((x0, y, z), (x1, y, z)))
        (mx, my), z0, z1, r = MAST
        for dx, dy in ((0, 0), (r, 0), (-r, 0), (0, r), (0, -r)):
            segs.append(((mx + dx, my + dy, z0), (mx + dx, my + dy, z1)))
        self._a = np.array([s[0] for s in segs], float)
        self._b = np.array([s[1] for s in segs], float)

    def contact(self, T_W_B: np.ndarray) -> str | None:
        """The scene element (not the floor) the body touches with the base at ``T_W_B`` (true,
        W), or None."""
        R, t = T_W_B[:3, :3], T_W_B[:3, 3]
        a = self._a @ R.T + t
        d = (self._b - self._a) @ R.T
        lengths = np.linalg.norm(d, axis=1)
        return first_contact(self.scene, self._names, a, d / lengths[:, None], lengths, self._floor)
