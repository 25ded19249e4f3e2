"""Schema of the ``physics`` section: the MuJoCo grasp trials (4.8.2, appendix A;
docs/physics.md). m, kg, s, N m; ``_deg`` keys read in rad without the suffix."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Literal

from pydantic import Field

from taskgrasp.config.schema import Count, NonNeg, Pos, PosInt, Section, Vec2, Vec3, section

__all__ = ["Coacd", "Hand", "HandType", "Trial", "Physics"]

Solimp = tuple[float, float, float, float, float]


Coacd = section("Coacd", {Pos: "threshold", Annotated[int, Field(ge=-1)]: "max_convex_hull",
                         PosInt: "preprocess_resolution mcts_iterations mcts_nodes", Count: "seed"},
                "CoACD settings for user meshes without a given convex decomposition.")


class HandType(Section):
    """How the hand is shaped and closed for one grasp type: the rotation of the two fingers on
    their shared axis (0 faces the thumb, 60 deg the tripod, 90 each other) and the closing
    joints: ``proximal`` (every finger's proximal joint), ``proximal_distal`` (and the distal
    ones), ``fingers`` (the two rotating fingers' proximal joints; the thumb stays open)."""
    rotation_deg: Annotated[float, Field(ge=0, le=90)]
    close: Literal["proximal", "proximal_distal", "fingers"]

    close_distal = property(lambda self: self.close == "proximal_distal", doc="The distal joints close too.")
    thumb_closes = property(lambda self: self.close != "fingers", doc="The thumb closes with the fingers.")


Hand = section("Hand", {
    Pos: "mass finger_mass wrist_radius wrist_length grasp_offset proximal_length distal_length link_radius kp "
         "proximal_torque distal_torque weld_torquescale max_lead open_reach",
    NonNeg: "kv joint_damping armature", tuple[Pos, Pos, Pos]: "palm_size", Vec3: "thumb_knuckle finger_knuckle",
    Vec2: "weld_solref", Solimp: "weld_solimp", float: "distal_splay_deg close_reach power_distal_close_deg",
    Annotated[Mapping[str, HandType], Field(min_length=1)]: "types"},
    "The simulated Schunk SDH (DESIGN.md): palm frame P at the palm base, +z out of the palm; G is "
    "``grasp_offset`` in front of it; positions in P (m); gains N m / rad, torques N m.",
    checks={"three fingers of finger_mass must weigh less than the hand's mass": lambda s: 3 * s.finger_mass < s.mass,
            "close_reach must be below open_reach": lambda s: s.close_reach < s.open_reach})

Trial = section("Trial", {NonNeg: "rest_min rest_max settle_time dwell_time grip_time hold_time",
                         Pos: "rest_speed rest_spin approach_speed close_time lift_height lift_speed success_lift "
                              "push_distance tip_deg knocked_over_deg collision_lag collision_push start_penetration"},
                "The trial protocol (4.8.2) and the thresholds that judge it (m, s, m/s, rad/s, deg).",
                checks={"success_lift must not exceed lift_height": lambda s: s.success_lift <= s.lift_height})


def _whole_steps(s: Section) -> bool:
    steps = s.control_period / s.timestep
    return abs(steps - round(steps)) <= 1e-6 and round(steps) >= 1


Physics = section("Physics", {
    Pos: "timestep density control_period", PosInt: "iterations", NonNeg: "tolerance", Vec3: "friction",
    Vec2: "contact_solref", Solimp: "contact_solimp", Literal["newton", "cg", "pgs"]: "solver",
    Literal["elliptic", "pyramidal"]: "cone", Annotated[float, Field(ge=1)]: "impratio",
    Literal[1, 3, 4, 6]: "condim", Coacd: "coacd", Hand: "hand", Trial: "trial"},
    "MuJoCo model and solver settings (s, kg/m^3), the hand, the trial protocol and CoACD.",
    checks={"control_period must be a whole number of timesteps": _whole_steps,
            "contact_solref time constant must be >= 2 timesteps (stability)":
            lambda s: s.contact_solref[0] >= 2 * s.timestep})
