"""The planner frame's yaw about the plane normal (raw_cloud/__init__.py, step 6).

The grasp planner searches hand orientations on a grid of ``grasp.bin_deg`` steps about the
axes of the frame it is given (roll, pitch, yaw). An object standing square to that frame (a
box's faces along x and y) has its face-normal approaches on the grid; one turned by half a step
(15 deg at 30 deg bins) has none, and its best grasps close at up to 15 deg to the faces and
slip. A lidar model in W is square by chance (the library objects stand square to W); a raw
cloud's frame is not (its x comes from where the sensor stood). So P is turned about its z onto
the objects' face directions: the dominant azimuth, modulo 90 deg, of the side normals.

Rule: with phi the azimuth of each normal's horizontal part h (in P), the mean resultant
c = sum |h|^2 exp(4 i phi) / sum |h|^2 (4 phi: faces 90 deg apart count as one direction; |h|^2:
a near-horizontal normal, a side, counts most). |c| is 1 for faces at right angles and near 0
for a round object (its normals spread evenly over the seen arc). When |c| >= ``min_strength``,
P turns by arg(c) / 4, folded into [-45, 45) deg so that x still points away from the sensor
within 45 deg; otherwise P keeps its x. Normals (N, 3) in P, angles in rad."""

from __future__ import annotations

import numpy as np

__all__ = ["face_yaw", "rotation_about_z"]


def face_yaw(normals_P: np.ndarray, min_strength: float) -> tuple[float, float]:
    """(yaw, |c|): the turn (rad, in [-pi/4, pi/4)) about P's z that puts its x along the
    dominant face direction of ``normals_P`` (N, 3) (module docstring), 0 when |c| <
    ``min_strength`` (in [0, 1]) or no normal has a horizontal part; and |c|."""
    n = np.asarray(normals_P, float).reshape(-1, 3)
    w = n[:, 0] ** 2 + n[:, 1] ** 2
    if len(n) == 0 or float(w.sum()) < 1e-9:
        return 0.0, 0.0
    phi = np.arctan2(n[:, 1], n[:, 0])
    c = complex(np.sum(w * np.exp(4j * phi)) / w.sum())
    strength = abs(c)
    if strength < min_strength:
        return 0.0, float(strength)
    yaw = np.angle(c) / 4.0  # in (-pi/4, pi/4]
    if yaw >= np.pi / 4:
        yaw -= np.pi / 2
    return float(yaw), float(strength)


def rotation_about_z(yaw: float) -> np.ndarray:
    """(4, 4): the rotation by ``yaw`` (rad) about z."""
    c, s = np.cos(yaw), np.sin(yaw)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T
