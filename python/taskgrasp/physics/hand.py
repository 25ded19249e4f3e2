"""The simulated Schunk SDH as MJCF: palm, thumb and two fingers on a shared rotation axis,
each finger a proximal and a distal capsule link on hinges, every joint driven by a position
servo with the SDH's torque limits (DESIGN.md "The simulated robot"). The frames and the
kinematics (the palm frame P, the grasp frame G, the set-points of each grasp type) are in
:mod:`taskgrasp.grasp.sdh_hand`, shared with the open-hand test of the grasp ranking. Lengths
in m, angles in rad.
"""

from __future__ import annotations

from taskgrasp.config.physics import Hand
# The kinematics (palm frame, set-points) are the grasp ranking's too: one copy, in grasp/.
from taskgrasp.grasp.sdh_hand import FINGERS, T_P_G, HandPosture, hand_posture

__all__ = ["FINGERS", "T_P_G", "HandPosture", "actuator_names", "hand_mjcf", "hand_posture"]


def actuator_names() -> list[str]:
    """Actuators in control order: the finger rotation, then (proximal, distal) per finger."""
    return ["finger_rotation"] + [f"{f}_{j}" for f in FINGERS for j in ("proximal", "distal")]


def _v(x) -> str:
    return " ".join(f"{float(v):.9g}" for v in x)


def _finger_links(hand: Hand, name: str, link_mass: tuple[float, float], indent: str) -> str:
    r, l1, l2 = hand.link_radius, hand.proximal_length, hand.distal_length
    return (
        f'{indent}<body name="{name}_proximal" gravcomp="1">\n'
        f'{indent}  <joint name="{name}_proximal" type="hinge" axis="0 1 0" range="-1.5708 1.5708"/>\n'
        f'{indent}  <geom name="{name}_proximal" class="hand" type="capsule" fromto="0 0 0 0 0 {l1:.9g}" '
        f'size="{r:.9g}" mass="{link_mass[0]:.9g}"/>\n'
        f'{indent}  <body name="{name}_distal" pos="0 0 {l1:.9g}" gravcomp="1">\n'
        f'{indent}    <joint name="{name}_distal" type="hinge" axis="0 1 0" range="-1.5708 2.0944"/>\n'
        f'{indent}    <geom name="{name}_distal" class="hand" type="capsule" fromto="0 0 0 0 0 {l2:.9g}" '
        f'size="{r:.9g}" mass="{link_mass[1]:.9g}"/>\n'
        f"{indent}  </body>\n"
        f"{indent}</body>\n"
    )


def hand_mjcf(hand: Hand) -> dict[str, str]:
    """MJCF fragments of the hand: ``default`` (the hand's geom/joint class), ``body`` (the
    palm body with a free joint, to be welded to the ``hand_target`` mocap body, also given),
    ``equality`` (the weld and the finger-rotation coupling) and ``actuator``.

    Hand geoms collide with the objects and the table but not with each other (contype 2,
    conaffinity 0). Every hand body is gravity-compensated: the arm carries the hand's weight,
    so the soft weld only transmits contact forces."""
    px, py, pz = hand.palm_size
    fm = hand.finger_mass
    links = (0.6 * fm, 0.4 * fm)
    palm_mass = hand.mass - 3 * fm
    kx, ky, kz = hand.finger_knuckle
    tx, ty, tz = hand.thumb_knuckle
    wrist_len = hand.wrist_length
    default = (
        '<default class="hand">\n'
        f'  <geom contype="2" conaffinity="0"/>\n'
        f'  <joint damping="{hand.joint_damping:.9g}" armature="{hand.armature:.9g}"/>\n'
        "</default>\n"
    )
    body = (
        '<body name="hand_target" mocap="true" pos="0 0 2"/>\n'
        '<body name="palm" pos="0 0 2" gravcomp="1">\n'
        '  <freejoint name="palm"/>\n'
        f'  <geom name="palm" class="hand" type="box" pos="0 0 {pz / 2:.9g}" size="{px / 2:.9g} {py / 2:.9g} {pz / 2:.9g}" '
        f'mass="{palm_mass:.9g}"/>\n'
        f'  <geom name="wrist" class="hand" type="cylinder" pos="0 0 {-wrist_len / 2:.9g}" '
        f'size="{hand.wrist_radius:.9g} {wrist_len / 2:.9g}" mass="0.01"/>\n'
        f'  <body name="thumb_base" pos="{_v((tx, ty, tz))}">\n'
        + _finger_links(hand, "thumb", links, "    ")
        + "  </body>\n"
        # The rotating fingers: frame x = their closing direction at rotation 0 (-P_x, towards
        # the thumb), turning towards the tripod (-y for finger_a at +y, +y for finger_b).
        f'  <body name="finger_a_base" pos="{_v((kx, abs(ky), kz))}" quat="0 0 0 1" gravcomp="1">\n'
        '    <inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7"/>\n'
        '    <joint name="finger_a_rotation" class="hand" type="hinge" axis="0 0 1" range="0 1.5708"/>\n'
        + _finger_links(hand, "finger_a", links, "    ")
        + "  </body>\n"
        f'  <body name="finger_b_base" pos="{_v((kx, -abs(ky), kz))}" quat="0 0 0 1" gravcomp="1">\n'
        '    <inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7"/>\n'
        '    <joint name="finger_b_rotation" class="hand" type="hinge" axis="0 0 -1" range="0 1.5708"/>\n'
        + _finger_links(hand, "finger_b", links, "    ")
        + "  </body>\n"
        "</body>\n"
    )
    ws, wi = hand.weld_solref, hand.weld_solimp
    equality = (
        f'<weld name="palm_weld" body1="hand_target" body2="palm" relpose="0 0 0 1 0 0 0" torquescale="{hand.weld_torquescale:.9g}" '
        f'solref="{_v(ws)}" solimp="{_v(wi)}"/>\n'
        '<joint name="finger_coupling" joint1="finger_b_rotation" joint2="finger_a_rotation" polycoef="0 1 0 0 0"/>\n'
    )
    act = [
        f'<position name="finger_rotation" joint="finger_a_rotation" kp="{4 * hand.kp:.9g}" '
        f'kv="{4 * hand.kv:.9g}" forcerange="-{hand.proximal_torque:.9g} {hand.proximal_torque:.9g}"/>'
    ]
    for f in FINGERS:
        for j, limit in (("proximal", hand.proximal_torque), ("distal", hand.distal_torque)):
            act.append(
                f'<position name="{f}_{j}" joint="{f}_{j}" kp="{hand.kp:.9g}" kv="{hand.kv:.9g}" '
                f'forcerange="-{limit:.9g} {limit:.9g}"/>'
            )
    # The finger links' joints take the hand class too.
    body = body.replace('type="hinge" axis="0 1 0"', 'class="hand" type="hinge" axis="0 1 0"')
    return {
        "default": default,
        "body": body,
        "equality": equality,
        "actuator": "\n".join(act) + "\n",
    }
