"""Typed ``mission`` section of defaults.yaml: the autonomous mission's state machine
(thesis 2.4, 2.5, 3.6, 3.7.4, 4.8.2; docs/mission.md).

Lengths in m, times in s; angles given in degrees in the YAML file are exposed in radians
(names without ``_deg``)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from taskgrasp.config.physics import _bool, _int, _num, _pos
from taskgrasp.errors import InvalidInputError, UnknownNameError

__all__ = ["FAULTS", "ClearRoomConfig", "MissionConfig"]

#: Faults the simulated mission can inject (docs/mission.md, "Injected faults").
FAULTS = ("bad_registration", "unreachable_after_correction", "blocked_navigation", "arm_abort", "slipped_lift")
TASKS = ("handover", "secure")
REGISTRATIONS = ("none", "gicp6p", "gicp3p")


def _pair(d: Mapping[str, Any], key: str, where: str) -> tuple[float, float]:
    v = d.get(key)
    if not (isinstance(v, (list, tuple)) and len(v) == 2):
        raise InvalidInputError(f"{where}.{key} must be [metres, degrees], got {v!r}")
    a = _num({"v": v[0]}, "v", f"{where}.{key}[0]", 0.0)
    b = _num({"v": v[1]}, "v", f"{where}.{key}[1]", 0.0)
    return a, b


def _names(d: Mapping[str, Any], key: str, where: str) -> tuple[str, ...]:
    v = d.get(key)
    if not isinstance(v, (list, tuple)) or not all(isinstance(t, str) for t in v):
        raise InvalidInputError(f"{where}.{key} must be a list of grasp type names, got {v!r}")
    return tuple(v)


def _level_closing_deg(d: Mapping[str, Any], where: str) -> float:
    v = _num(d, "level_closing_deg", where, 0.0)
    if v > 90.0:
        raise InvalidInputError(f"{where}.level_closing_deg must be in [0, 90] deg, got {v}")
    return v


def _choice(d: Mapping[str, Any], key: str, where: str, known: tuple[str, ...]) -> str:
    v = d.get(key)
    if v not in known:
        raise UnknownNameError(f"unknown {where}.{key} {v!r} (known: {', '.join(known)})")
    return str(v)


#: NBV selectors Model may fall back to when every CR is zero and no grasp is usable.
FALLBACK_SELECTORS = ("frontier", "random")


def _fallback_selectors(d: Mapping[str, Any], where: str) -> tuple[str, ...]:
    """``fallback_selector``: one name or a list of distinct names from frontier and random;
    "none" or an empty list: ()."""
    v = d.get("fallback_selector")
    names = [v] if isinstance(v, str) else v
    if not isinstance(names, (list, tuple)):
        raise InvalidInputError(f"{where}.fallback_selector must be a selector name or a list of them, got {v!r}")
    if list(names) == ["none"]:
        return ()
    for n in names:
        if n not in FALLBACK_SELECTORS:
            raise UnknownNameError(f"unknown {where}.fallback_selector {n!r} (known: none, "
                                   f"{', '.join(FALLBACK_SELECTORS)})")
    if len(set(names)) != len(names):
        raise InvalidInputError(f"{where}.fallback_selector lists a selector twice: {list(names)}")
    return tuple(str(n) for n in names)


CLEAR_ROOM_MODES = ("survey", "tour")
DRIVE_CONTACTS = ("count", "fail", "off")


def _views(d: Mapping[str, Any], key: str, where: str, required: bool) -> tuple[tuple[float, float, float], ...]:
    """A list of [azimuth deg, elevation deg, height m] as (rad, rad, m) tuples."""
    views = d.get(key)
    if not isinstance(views, (list, tuple)) or (required and len(views) == 0):
        raise InvalidInputError(f"{where}.{key} must be a{' non-empty' if required else ''} list of "
                                f"[azimuth deg, elevation deg, height m], got {views!r}")
    out = []
    for i, v in enumerate(views):
        if not (isinstance(v, (list, tuple)) and len(v) == 3):
            raise InvalidInputError(f"{where}.{key}[{i}] must be [azimuth deg, elevation deg, height m], got {v!r}")
        az = _num({"v": v[0]}, "v", f"{where}.{key}[{i}][0]")
        el = _num({"v": v[1]}, "v", f"{where}.{key}[{i}][1]")
        if abs(el) >= 90.0:
            raise InvalidInputError(f"{where}.{key}[{i}]: elevation must be in (-90, 90) deg, got {el}")
        h = _pos({"v": v[2]}, "v", f"{where}.{key}[{i}][2]")
        out.append((math.radians(az), math.radians(el), h))
    return tuple(out)


@dataclass(frozen=True)
class ClearRoomConfig:
    """The Clear Room state (2.5.1; taskgrasp.mission.clear_room).

    - ``mode``: ``survey`` (the robot's own lidars through the backend) or ``tour`` (the
      simulation-only stand-in that reads the scene).
    - ``clearance``: (ahead, sides and behind) m around the start footprint the operator keeps
      clear, freed in W once before the first arm motion.
    - ``views``: wrist sweeps at the start, each (azimuth rad, elevation rad, sensor height m)
      in the base frame (azimuth from the base's heading, counter-clockwise; elevation up from
      level); ``stop_views`` the same at exploration stops.
    - ``stops``: exploration drives at most; ``stop_radius`` (min, max m): stops are drawn
      facing O between these distances from its centre; ``sight`` (m): a stop counts the not
      yet free poses of Pick's annulus this close to it.
    """

    mode: str = "survey"
    clearance: tuple[float, float] = (0.5, 0.3)
    views: tuple[tuple[float, float, float], ...] = ()
    stop_views: tuple[tuple[float, float, float], ...] = ()
    stops: int = 3
    stop_radius: tuple[float, float] = (1.4, 2.2)
    sight: float = 1.5

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ClearRoomConfig":
        w = "mission.clear_room"
        if not isinstance(d, Mapping):
            raise InvalidInputError(f"{w} must be a mapping")
        mode = _choice(d, "mode", w, CLEAR_ROOM_MODES)
        clearance = d.get("clearance")
        if not (isinstance(clearance, (list, tuple)) and len(clearance) == 2):
            raise InvalidInputError(f"{w}.clearance must be [ahead m, sides and behind m], got {clearance!r}")
        c = (_num({"v": clearance[0]}, "v", f"{w}.clearance[0]", 0.0),
             _num({"v": clearance[1]}, "v", f"{w}.clearance[1]", 0.0))
        views = _views(d, "views", w, required=mode == "survey")
        stop_views = _views(d, "stop_views", w, required=False)
        radius = d.get("stop_radius")
        if not (isinstance(radius, (list, tuple)) and len(radius) == 2):
            raise InvalidInputError(f"{w}.stop_radius must be [min m, max m], got {radius!r}")
        r = (_num({"v": radius[0]}, "v", f"{w}.stop_radius[0]", 0.0), _pos({"v": radius[1]}, "v", f"{w}.stop_radius[1]"))
        if r[0] >= r[1]:
            raise InvalidInputError(f"{w}.stop_radius: min must be below max, got {list(radius)}")
        return cls(mode=mode, clearance=c, views=views, stop_views=stop_views, stops=_int(d, "stops", w, 0),
                   stop_radius=r, sight=_pos(d, "sight", w))


@dataclass(frozen=True)
class MissionConfig:
    """The mission's parameters.

    - ``task``: handover or secure (4.6.6); ``grasp_types``: the types the mission may use
      (empty: every type of the gripper).
    - ``base_error``: (m, deg) bound of the base's error at the end of every move (3.7.1: up to
      15 cm and 5 deg); drawn uniformly in a disc and in +-deg from the seed.
    - ``max_views``: NBV scans before modelling gives up; ``registration``: the modelling
      loop's (3.5); ``grasp``: overrides of the ``grasp`` section for the mission's planner
      (table 4.1, bottom).
    - ``max_grasps``: best grasps (task order) given to the base-pose ranking;
      ``max_pick_attempts``: Pick attempts before the mission ends; ``base_candidates``: ranked
      base poses tried per attempt (figure 2.5 loop 1); ``rank_collision_free``: a base's rank
      counts only the grasps it reaches along valid states (the G_p solution and every waypoint
      of the line to G_f free of the arm planner's W, the table box and self-collision), not IK
      alone as in 2.9.2; ``level_closing``: grasps whose closing axis (G's y) is tilted more
      than this (rad) from the horizontal go after every other grasp in Pick's order (kept, not
      dropped; pi/2 keeps the planner's order); ``closure_last``: grasps the planner evaluated
      and found not in force closure (appendix A) go after all the others (kept, not dropped).
    - ``pad_types`` / ``pad_radius`` (m) / ``pad_min_points``: grasps of those types whose
      thumb or either finger of the real hand (``physics.hand.finger_knuckle[1]`` either side
      of G along G's x) has fewer than ``pad_min_points`` model points within ``pad_radius`` of
      its line go behind every other grasp (:mod:`taskgrasp.mission.pad_support`; 0: off;
      types the gripper lacks are ignored, so the default suits any gripper).
    - ``rescan_max_offset`` (m) / ``rescan_max_yaw`` (rad): window of the correction scan's
      planar search; ``rescan_min_overlap``: share of the re-scan's points that must lie within
      ``rescan_overlap_radius`` (m) of the model after registration, else the laser servoing
      failed (3.6).
    - ``link_radius`` (m): radius of the capsules around the arm links that are checked against
      the true scene; ``path_step`` (rad): joint step between checked states.
    - ``others_push`` (m): another object moved further than this is a collision.
    - ``disable_distance`` (m) / ``disable_angle`` (rad): a grasp this close to a disabled one
      (same type) stays disabled; ``base_disable_distance`` (m) the same for base poses.
    - ``scan_turn_s``: one Velodyne turn (s); ``faults``: names of FAULTS injected once each.
    - ``correction_moves``: how often Pick may drive to the corrected base pose B_1 (3.6) when
      the corrected grasp has no arm plan from where the base stands; ``correction_error``
      (m, deg) bounds the error of that short move (the grasping tolerance of 3.7.1);
      ``correction_search`` (m): when B_1's footprint is not free in W, the move goes to the
      free pose within this distance of B_1 that reaches the most corrected grasps (0: B_1 only).
    - ``table_obstacle``: W's table-layer leaves (those connected to O, within ``table_reach``
      m of it) are freed and the arm planner avoids a box in their place instead, its top
      ``table_clearance`` m above the table plane segmented from the first scan, ``table_thickness``
      m deep but not below ``planning.floor_clearance``, grown by ``table_margin`` m on every
      side (mission/table.py); the straight line G_p -> G_f is checked against it too.
    - ``fallback_selector``: when every CR is zero but no grasp is usable, modelling goes on
      with these NBV selectors, each until it has no view left (frontier: none sees unknown
      surface; random: none unvisited), until ``max_views``. The YAML gives one name or a list
      (frontier, random); none (or an empty list) terminates modelling, as in 3.4.2. Held as a
      tuple of names, in order.
    - ``clear_room``: the Clear Room state's :class:`ClearRoomConfig`.
    - ``drive_contacts``: what the simulated robot does when a planned drive touches the true
      scene: ``count`` (logged as ``drive contact`` and counted, the drive goes on: a real
      base's local planner would steer round what its lidar sees, which this simulation does
      not model), ``fail`` (the base stops there: a collision that fails the mission) or
      ``off`` (not probed).
    """

    task: str
    grasp_types: tuple[str, ...]
    base_error: tuple[float, float]
    max_views: int
    registration: str
    grasp: Mapping[str, Any]
    max_grasps: int
    max_pick_attempts: int
    base_candidates: int
    rescan_max_offset: float
    rescan_max_yaw: float
    rescan_min_overlap: float
    rescan_overlap_radius: float
    link_radius: float
    path_step: float
    others_push: float
    disable_distance: float
    disable_angle: float
    base_disable_distance: float
    scan_turn_s: float
    faults: tuple[str, ...]
    correction_moves: int = 1
    correction_error: tuple[float, float] = (0.04, 5.0)
    correction_search: float = 0.25
    table_obstacle: bool = True
    table_thickness: float = 0.05
    table_clearance: float = 0.01
    table_reach: float = 0.5
    table_margin: float = 0.0
    fallback_selector: tuple[str, ...] = ("frontier", "random")
    rank_collision_free: bool = True
    level_closing: float = math.radians(15.0)
    closure_last: bool = False
    pad_types: tuple[str, ...] = ("lateral",)
    pad_radius: float = 0.01
    pad_min_points: int = 3
    clear_room: ClearRoomConfig = ClearRoomConfig()
    drive_contacts: str = "count"

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "MissionConfig":
        w = "mission"
        if not isinstance(d, Mapping):
            raise InvalidInputError("mission must be a mapping")
        task = d.get("task")
        if task not in TASKS:
            raise UnknownNameError(f"unknown task {task!r} (known: {', '.join(TASKS)})")
        types = _names(d, "grasp_types", w)
        reg = d.get("registration")
        if reg not in REGISTRATIONS:
            raise UnknownNameError(f"unknown {w}.registration {reg!r} (known: {', '.join(REGISTRATIONS)})")
        grasp = d.get("grasp")
        if not isinstance(grasp, Mapping):
            raise InvalidInputError(f"{w}.grasp must be a mapping of grasp-section overrides")
        faults = d.get("faults")
        if not isinstance(faults, (list, tuple)):
            raise InvalidInputError(f"{w}.faults must be a list, got {faults!r}")
        for f in faults:
            if f not in FAULTS:
                raise UnknownNameError(f"unknown fault {f!r} (known: {', '.join(FAULTS)})")
        overlap = _num(d, "rescan_min_overlap", w, 0.0)
        if overlap > 1:
            raise InvalidInputError(f"{w}.rescan_min_overlap must be in [0, 1], got {overlap}")
        err_m, err_deg = _pair(d, "base_error", w)
        return cls(
            task=str(task),
            grasp_types=types,
            base_error=(err_m, err_deg),
            max_views=_int(d, "max_views", w, 1),
            registration=str(reg),
            grasp=dict(grasp),
            max_grasps=_int(d, "max_grasps", w, 1),
            max_pick_attempts=_int(d, "max_pick_attempts", w, 1),
            base_candidates=_int(d, "base_candidates", w, 1),
            rescan_max_offset=_pos(d, "rescan_max_offset", w),
            rescan_max_yaw=math.radians(_pos(d, "rescan_max_yaw_deg", w)),
            rescan_min_overlap=overlap,
            rescan_overlap_radius=_pos(d, "rescan_overlap_radius", w),
            link_radius=_num(d, "link_radius", w, 0.0),
            path_step=math.radians(_pos(d, "path_step_deg", w)),
            others_push=_pos(d, "others_push", w),
            disable_distance=_pos(d, "disable_distance", w),
            disable_angle=math.radians(_pos(d, "disable_angle_deg", w)),
            base_disable_distance=_pos(d, "base_disable_distance", w),
            scan_turn_s=_pos(d, "scan_turn_s", w),
            faults=tuple(faults),
            correction_moves=_int(d, "correction_moves", w, 0),
            correction_error=_pair(d, "correction_error", w),
            correction_search=_num(d, "correction_search", w, 0.0),
            table_obstacle=_bool(d, "table_obstacle", w),
            table_thickness=_pos(d, "table_thickness", w),
            table_clearance=_num(d, "table_clearance", w, 0.0),
            table_reach=_num(d, "table_reach", w, 0.0),
            table_margin=_num(d, "table_margin", w, 0.0),
            fallback_selector=_fallback_selectors(d, w),
            rank_collision_free=_bool(d, "rank_collision_free", w),
            level_closing=math.radians(_level_closing_deg(d, w)),
            closure_last=_bool(d, "closure_last", w),
            pad_types=_names(d, "pad_types", w),
            pad_radius=_pos(d, "pad_radius", w),
            pad_min_points=_int(d, "pad_min_points", w, 0),
            clear_room=ClearRoomConfig.from_dict(d.get("clear_room")),
            drive_contacts=_choice(d, "drive_contacts", w, DRIVE_CONTACTS),
        )
