"""The Schunk SDH's kinematics, shared by the grasp ranking and the MuJoCo model: the palm frame,
the joint set-points of each grasp type, and the open hand's collision shapes.

Frames: P the palm frame (origin at the palm base, +z out of the palm towards the fingers; the
palm's face, where the knuckles sit, is at z = ``palm_size[2]``); the grasp frame G is
``grasp_offset`` (0.15 m) in front of the palm base along +z, with G's +y (the closing axis of
the lateral type, gripper YAML) along P's +x (from the thumb towards the fingers) and G's +z =
P's +z (approach). Each finger closes in its own plane: its proximal hinge turns the link from
+z towards the finger's closing direction d (horizontal in P, pointing at the hand axis),
positive angles flex inwards. Lengths in m, angles in rad. The values come from the
``physics.hand`` section: the simulated hand is built from the same numbers (DESIGN.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from taskgrasp.config.physics import Hand, HandType
from taskgrasp.errors import UnknownNameError

__all__ = ["FINGERS", "T_P_G", "HandPosture", "hand_posture", "OpenHand", "open_hand"]

#: The three fingers: the thumb and the two fingers that rotate on the shared axis.
FINGERS = ("thumb", "finger_a", "finger_b")


def T_P_G(hand: Hand) -> np.ndarray:
    """The grasp frame G in the palm frame P (4, 4): G_x = -P_y, G_y = P_x, G_z = P_z, origin
    ``grasp_offset`` in front of the palm base along P_z."""
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    T[2, 3] = hand.grasp_offset
    return T


def _knuckle_distance(hand: Hand, finger: str, rotation: float) -> float:
    """Distance (m) from a finger's knuckle to the hand axis along its closing direction."""
    if finger == "thumb":
        return -hand.thumb_knuckle[0]  # the thumb closes along +x
    kx, ky = hand.finger_knuckle[0], abs(hand.finger_knuckle[1])
    return kx * math.cos(rotation) + ky * math.sin(rotation)


def _knuckle_and_direction(hand: Hand, finger: str, rotation: float) -> tuple[np.ndarray, np.ndarray]:
    """A finger's knuckle and closing direction d in P: the thumb closes along +x; the rotating
    fingers (at +-y) along (-cos r, -+sin r, 0), turned towards the tripod by ``rotation``."""
    if finger == "thumb":
        return np.asarray(hand.thumb_knuckle, float), np.array([1.0, 0.0, 0.0])
    kx, ky, kz = hand.finger_knuckle
    side = 1.0 if finger == "finger_a" else -1.0
    return (np.array([kx, side * abs(ky), kz]),
            np.array([-math.cos(rotation), -side * math.sin(rotation), 0.0]))


@dataclass(frozen=True)
class HandPosture:
    """Joint set-points of one grasp type (rad): the finger rotation, and per finger
    (proximal, distal) when open and at the closing target. :meth:`at` interpolates the closing
    motion so that every finger's distal base keeps the same distance from the hand axis: all
    motors run at once and the fingers meet a centred object together; the fingers in
    ``still`` (the thumb of a ``fingers`` type) keep their open set-points."""

    rotation: float
    open: dict[str, tuple[float, float]]
    closed: dict[str, tuple[float, float]]
    knuckle_distance: dict[str, float]
    finger_torque_scale: float
    proximal_length: float
    open_reach: float
    close_reach: float
    still: tuple[str, ...] = ()

    def at(self, s: float) -> dict[str, tuple[float, float]]:
        """(proximal, distal) per finger at closing fraction s in [0, 1]."""
        s = min(1.0, max(0.0, s))
        reach = self.open_reach + s * (self.close_reach - self.open_reach)
        out = {}
        for f in FINGERS:
            if f in self.still:
                out[f] = self.open[f]
                continue
            q1 = _proximal_for_reach(self.proximal_length, self.knuckle_distance[f], reach)
            o2, c2 = self.open[f][1], self.closed[f][1]
            out[f] = (q1, o2 + s * (c2 - o2))
        return out


def _proximal_for_reach(proximal_length: float, a_k: float, reach: float) -> float:
    """Proximal angle that puts the distal base ``reach`` from the hand axis."""
    s = (a_k - reach) / proximal_length
    return math.asin(max(-1.0, min(1.0, s)))


def hand_posture(hand: Hand, grasp_type: str) -> HandPosture:
    """Set-points for ``grasp_type``. Open: each proximal link splays out until its distal
    base lies ``open_reach`` from the hand axis, the distal link turned ``distal_splay`` outwards
    from the approach direction (default 0: parallel to it). Closing target:
    the proximal angle that would put the distal base ``close_reach`` from the axis (past it:
    the servos squeeze with their torque limit); the distal joints keep their angle (lateral,
    tripodal) or close ``power_distal_close`` further (power). UnknownNameError for a type the
    hand section does not shape."""
    if grasp_type not in hand.types:
        raise UnknownNameError(
            f"the SDH has no posture for grasp type '{grasp_type}' (physics.hand.types: {', '.join(hand.types)})")
    t: HandType = hand.types[grasp_type]
    open_, closed, a = {}, {}, {}
    for f in FINGERS:
        a[f] = a_k = _knuckle_distance(hand, f, t.rotation)
        q1 = _proximal_for_reach(hand.proximal_length, a_k, hand.open_reach)
        q2 = -q1 - hand.distal_splay
        q1c = _proximal_for_reach(hand.proximal_length, a_k, hand.close_reach)
        q2c = q2 + hand.power_distal_close if t.close_distal else q2
        open_[f], closed[f] = (q1, q2), ((q1c, q2c) if f != "thumb" or t.thumb_closes else (q1, q2))
    # Balanced grip: the two rotating fingers push along (-cos r, -+sin r), the thumb along +x;
    # with each finger at 1 / (2 cos r) of the thumb's torque the forces along x cancel (at the
    # tripod, r = pi/3, all three are equal). Equal torques at r = 0 let the two fingers
    # back-drive the thumb and shove the object out of the hand.
    # Without the thumb (``fingers``) the two fingers push against each other: equal torques.
    scale = (min(1.0, 1.0 / (2.0 * math.cos(t.rotation))) if t.thumb_closes and math.cos(t.rotation) > 1e-9
             else 1.0)
    return HandPosture(t.rotation, open_, closed, a, scale, hand.proximal_length, hand.open_reach, hand.close_reach,
                       () if t.thumb_closes else ("thumb",))


@dataclass(frozen=True)
class OpenHand:
    """The open hand of one grasp type as collision shapes in the grasp frame G (m): the palm
    box (centre, rotation G <- box, half-extents), the wrist cylinder (two end centres, radius)
    and the six finger links as capsules (segment ends ``(6, 2, 3)``, one radius)."""

    palm_center: np.ndarray
    palm_rotation: np.ndarray
    palm_half: np.ndarray
    wrist_ends: np.ndarray
    wrist_radius: float
    links: np.ndarray
    link_radius: float


def open_hand(hand: Hand, grasp_type: str) -> OpenHand:
    """The SDH at the open set-points of ``grasp_type`` (:func:`hand_posture`), in G: the
    shapes the MuJoCo hand is built of (physics/hand.py), placed by the same kinematics."""
    posture = hand_posture(hand, grasp_type)
    T_G_P = np.linalg.inv(T_P_G(hand))
    R, t = T_G_P[:3, :3], T_G_P[:3, 3]
    z = np.array([0.0, 0.0, 1.0])
    links = []
    for f in FINGERS:
        knuckle, d = _knuckle_and_direction(hand, f, posture.rotation)
        q1, q2 = posture.open[f]
        mid = knuckle + hand.proximal_length * (math.sin(q1) * d + math.cos(q1) * z)
        tip = mid + hand.distal_length * (math.sin(q1 + q2) * d + math.cos(q1 + q2) * z)
        links += [(knuckle, mid), (mid, tip)]
    ends = np.asarray(links) @ R.T + t
    px, py, pz = hand.palm_size
    wrist = np.array([[0.0, 0.0, -hand.wrist_length], [0.0, 0.0, 0.0]]) @ R.T + t
    return OpenHand(R @ np.array([0.0, 0.0, pz / 2]) + t, R, np.array([px, py, pz]) / 2, wrist,
                    hand.wrist_radius, ends, hand.link_radius)
