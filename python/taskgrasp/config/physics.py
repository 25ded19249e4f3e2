"""Typed ``physics`` section of defaults.yaml: the MuJoCo grasp trials (docs/physics.md).

Lengths in m, masses in kg, times in s, torques in N m; angles given in degrees in the YAML file
are exposed in radians (names without ``_deg``)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from taskgrasp.errors import InvalidInputError

__all__ = ["CoacdConfig", "HandConfig", "HandTypeConfig", "PhysicsConfig", "TrialConfig"]


def _num(
    d: Mapping[str, Any], key: str, where: str, minimum: float | None = None, strict: bool = False
) -> float:
    if key not in d:
        raise InvalidInputError(f"{where}.{key} is required")
    value = d[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InvalidInputError(f"{where}.{key} must be a finite number, got {value!r}")
    if minimum is not None and (value <= minimum if strict else value < minimum):
        raise InvalidInputError(
            f"{where}.{key} must be {'>' if strict else '>='} {minimum}, got {value!r}"
        )
    return float(value)


def _pos(d: Mapping[str, Any], key: str, where: str) -> float:
    return _num(d, key, where, 0.0, strict=True)


def _floats(d: Mapping[str, Any], key: str, n: int, where: str) -> tuple[float, ...]:
    value = d.get(key)
    if not (isinstance(value, (list, tuple)) and len(value) == n):
        raise InvalidInputError(f"{where}.{key} must be a list of {n} numbers, got {value!r}")
    return tuple(_num({"v": v}, "v", f"{where}.{key}") for v in value)


def _bool(d: Mapping[str, Any], key: str, where: str) -> bool:
    value = d.get(key)
    if not isinstance(value, bool):
        raise InvalidInputError(f"{where}.{key} must be true or false, got {value!r}")
    return value


def _int(d: Mapping[str, Any], key: str, where: str, minimum: int) -> int:
    value = d.get(key)
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise InvalidInputError(f"{where}.{key} must be an integer >= {minimum}, got {value!r}")
    return value


@dataclass(frozen=True)
class CoacdConfig:
    """CoACD settings for user meshes without a given convex decomposition."""

    threshold: float
    max_convex_hull: int
    preprocess_resolution: int
    mcts_iterations: int
    mcts_nodes: int
    seed: int

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> CoacdConfig:
        w = "physics.coacd"
        return cls(
            threshold=_pos(d, "threshold", w),
            max_convex_hull=_int(d, "max_convex_hull", w, -1),
            preprocess_resolution=_int(d, "preprocess_resolution", w, 1),
            mcts_iterations=_int(d, "mcts_iterations", w, 1),
            mcts_nodes=_int(d, "mcts_nodes", w, 1),
            seed=_int(d, "seed", w, 0),
        )


@dataclass(frozen=True)
class HandTypeConfig:
    """How the hand is shaped and closed for one grasp type: the rotation of the two fingers
    on their shared axis (rad; 0 faces the thumb, pi/3 is the tripod) and whether the distal
    joints close too (power) or hold their open angle (lateral, tripodal)."""

    rotation: float
    close_distal: bool


@dataclass(frozen=True)
class HandConfig:
    """The simulated Schunk SDH (DESIGN.md). Palm frame P at the palm base, +z out of the
    palm; the grasp frame G is ``grasp_offset`` in front of it. Positions in P (m)."""

    mass: float
    finger_mass: float
    palm_size: tuple[float, float, float]
    wrist_radius: float
    wrist_length: float
    grasp_offset: float
    thumb_knuckle: tuple[float, float, float]
    finger_knuckle: tuple[float, float, float]
    proximal_length: float
    distal_length: float
    link_radius: float
    kp: float
    kv: float
    proximal_torque: float
    distal_torque: float
    joint_damping: float
    armature: float
    weld_solref: tuple[float, float]
    weld_solimp: tuple[float, ...]
    weld_torquescale: float
    max_lead: float
    open_reach: float
    distal_splay: float
    close_reach: float
    types: Mapping[str, HandTypeConfig]
    power_distal_close: float

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> HandConfig:
        w = "physics.hand"
        types = d.get("types")
        if not isinstance(types, Mapping) or not types:
            raise InvalidInputError(
                f"{w}.types must map grasp-type names to {{rotation_deg, close}}"
            )
        parsed = {}
        for name, t in types.items():
            if not isinstance(t, Mapping) or t.get("close") not in ("proximal", "proximal_distal"):
                raise InvalidInputError(
                    f"{w}.types.{name} needs rotation_deg and close: proximal | proximal_distal"
                )
            rot = _num(t, "rotation_deg", f"{w}.types.{name}")
            if not 0.0 <= rot <= 90.0:
                raise InvalidInputError(
                    f"{w}.types.{name}.rotation_deg must be in [0, 90] (the SDH's range)"
                )
            parsed[str(name)] = HandTypeConfig(math.radians(rot), t["close"] == "proximal_distal")
        hand = cls(
            mass=_pos(d, "mass", w),
            finger_mass=_pos(d, "finger_mass", w),
            palm_size=_floats(d, "palm_size", 3, w),  # type: ignore[arg-type]
            wrist_radius=_pos(d, "wrist_radius", w),
            wrist_length=_pos(d, "wrist_length", w),
            grasp_offset=_pos(d, "grasp_offset", w),
            thumb_knuckle=_floats(d, "thumb_knuckle", 3, w),  # type: ignore[arg-type]
            finger_knuckle=_floats(d, "finger_knuckle", 3, w),  # type: ignore[arg-type]
            proximal_length=_pos(d, "proximal_length", w),
            distal_length=_pos(d, "distal_length", w),
            link_radius=_pos(d, "link_radius", w),
            kp=_pos(d, "kp", w),
            kv=_num(d, "kv", w, 0.0),
            proximal_torque=_pos(d, "proximal_torque", w),
            distal_torque=_pos(d, "distal_torque", w),
            joint_damping=_num(d, "joint_damping", w, 0.0),
            armature=_num(d, "armature", w, 0.0),
            weld_solref=_floats(d, "weld_solref", 2, w),  # type: ignore[arg-type]
            weld_solimp=_floats(d, "weld_solimp", 5, w),
            weld_torquescale=_pos(d, "weld_torquescale", w),
            max_lead=_pos(d, "max_lead", w),
            open_reach=_pos(d, "open_reach", w),
            distal_splay=math.radians(_num(d, "distal_splay_deg", w)),
            close_reach=_num(d, "close_reach", w),
            types=parsed,
            power_distal_close=math.radians(_num(d, "power_distal_close_deg", w)),
        )
        if 3 * hand.finger_mass >= hand.mass:
            raise InvalidInputError(
                f"{w}: three fingers of finger_mass must weigh less than the hand's mass"
            )
        if hand.close_reach >= hand.open_reach:
            raise InvalidInputError(f"{w}: close_reach must be below open_reach")
        return hand


@dataclass(frozen=True)
class TrialConfig:
    """The trial protocol (4.8.2) and the thresholds that judge it (m, s, rad)."""

    settle_time: float
    rest_min: float
    rest_max: float
    rest_speed: float
    rest_spin: float
    approach_speed: float
    dwell_time: float
    close_time: float
    grip_time: float
    lift_height: float
    lift_speed: float
    hold_time: float
    success_lift: float
    push_distance: float
    tip: float
    knocked_over: float
    collision_lag: float
    collision_push: float
    start_penetration: float

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> TrialConfig:
        w = "physics.trial"
        t = cls(
            settle_time=_num(d, "settle_time", w, 0.0),
            rest_min=_num(d, "rest_min", w, 0.0),
            rest_max=_num(d, "rest_max", w, 0.0),
            rest_speed=_pos(d, "rest_speed", w),
            rest_spin=_pos(d, "rest_spin", w),
            approach_speed=_pos(d, "approach_speed", w),
            dwell_time=_num(d, "dwell_time", w, 0.0),
            close_time=_pos(d, "close_time", w),
            grip_time=_num(d, "grip_time", w, 0.0),
            lift_height=_pos(d, "lift_height", w),
            lift_speed=_pos(d, "lift_speed", w),
            hold_time=_num(d, "hold_time", w, 0.0),
            success_lift=_pos(d, "success_lift", w),
            push_distance=_pos(d, "push_distance", w),
            tip=math.radians(_pos(d, "tip_deg", w)),
            knocked_over=math.radians(_pos(d, "knocked_over_deg", w)),
            collision_lag=_pos(d, "collision_lag", w),
            collision_push=_pos(d, "collision_push", w),
            start_penetration=_pos(d, "start_penetration", w),
        )
        if t.success_lift > t.lift_height:
            raise InvalidInputError(f"{w}.success_lift must not exceed lift_height")
        return t


@dataclass(frozen=True)
class PhysicsConfig:
    """MuJoCo model and solver settings, the hand, the trial protocol and CoACD."""

    timestep: float
    solver: str
    iterations: int
    tolerance: float
    cone: str
    impratio: float
    friction: tuple[float, float, float]
    condim: int
    contact_solref: tuple[float, float]
    contact_solimp: tuple[float, ...]
    density: float
    control_period: float
    coacd: CoacdConfig
    hand: HandConfig
    trial: TrialConfig

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> PhysicsConfig:
        w = "physics"
        solver, cone = d.get("solver"), d.get("cone")
        if solver not in ("newton", "cg", "pgs"):
            raise InvalidInputError(f"{w}.solver must be newton, cg or pgs, got {solver!r}")
        if cone not in ("elliptic", "pyramidal"):
            raise InvalidInputError(f"{w}.cone must be elliptic or pyramidal, got {cone!r}")
        condim = _int(d, "condim", w, 1)
        if condim not in (1, 3, 4, 6):
            raise InvalidInputError(f"{w}.condim must be 1, 3, 4 or 6, got {condim!r}")
        cfg = cls(
            timestep=_pos(d, "timestep", w),
            solver=solver,
            iterations=_int(d, "iterations", w, 1),
            tolerance=_num(d, "tolerance", w, 0.0),
            cone=cone,
            impratio=_num(d, "impratio", w, 1.0),
            friction=_floats(d, "friction", 3, w),  # type: ignore[arg-type]
            condim=condim,
            contact_solref=_floats(d, "contact_solref", 2, w),  # type: ignore[arg-type]
            contact_solimp=_floats(d, "contact_solimp", 5, w),
            density=_pos(d, "density", w),
            control_period=_pos(d, "control_period", w),
            coacd=CoacdConfig.from_dict(d.get("coacd") or {}),
            hand=HandConfig.from_dict(d.get("hand") or {}),
            trial=TrialConfig.from_dict(d.get("trial") or {}),
        )
        steps = cfg.control_period / cfg.timestep
        if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
            raise InvalidInputError(f"{w}.control_period must be a whole number of timesteps")
        if cfg.contact_solref[0] < 2 * cfg.timestep:
            raise InvalidInputError(
                f"{w}.contact_solref time constant must be >= 2 timesteps (stability)"
            )
        return cfg
