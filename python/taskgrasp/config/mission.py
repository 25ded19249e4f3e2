"""Schema of the ``mission`` section (the state machine's policy: thesis 2.4, 2.5, 3.6, 3.7.4,
4.8.2; docs/mission.md) and of ``sim_robot`` (what only the simulated robot does). m, s;
``_deg`` keys read in rad without the suffix; each key's reason is beside it in defaults.yaml."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, Literal, Union

from pydantic import Field, field_validator
from pydantic_core import PydanticCustomError

from taskgrasp.config.schema import UNKNOWN_NAME, Count, Names, NonNeg, Pos, PosInt, Section, Unit, section
from taskgrasp.names import NameEnum

__all__ = ["Task", "Fault", "ClearRoom", "Mission", "SimRobot", "FALLBACK_SELECTORS"]


class Task(NameEnum):
    """What the grasp is for (4.6.6)."""
    handover = "handover"
    secure = "secure"


class Fault(NameEnum):
    """Faults the simulated robot can inject, once each (docs/mission.md, "Injected faults")."""
    bad_registration = "bad_registration"
    blocked_navigation = "blocked_navigation"
    arm_abort = "arm_abort"
    slipped_lift = "slipped_lift"


#: NBV selectors Model may fall back to when every CR is zero and no grasp is usable.
FALLBACK_SELECTORS = ("frontier", "random")
#: [metres, degrees]
ErrorBound = tuple[NonNeg, NonNeg]
#: [azimuth deg (0 ahead, ccw), elevation deg, sensor height m] in the base frame
View = tuple[float, Annotated[float, Field(gt=-90, lt=90)], Pos]
Views = tuple[View, ...]


class ClearRoom(Section):
    """The Clear Room state (2.5.1; taskgrasp.mission.clear_room): ``survey`` with the robot's
    own lidars or the simulation-only ``tour``; the start clearance (ahead, sides m); the wrist
    sweeps at the start and at exploration stops; the stops' count, radius band and sight (m);
    the survey sensor offsets (m, B frame) and fan rolls; stop spacing (m) and candidates."""
    __keys__ = {tuple[NonNeg, NonNeg]: "clearance", Views: "views stop_views", Count: "stops",
                tuple[NonNeg, Pos]: "stop_radius", Pos: "sight tour_spacing", NonNeg: "stop_spacing tour_clearance",
                tuple[float, ...]: "eye_forward eye_lateral eye_rolls_deg",
                PosInt: "ik_attempts stop_samples tour_turns"}
    mode: Literal["survey", "tour"]
    __checks__ = {"a survey needs at least one view": lambda s: s.mode != "survey" or s.views,
                  "stop_radius: min must be below max, got {s.stop_radius}": lambda s: s.stop_radius[0] < s.stop_radius[1]}


class Mission(Section):
    """The mission's policy; docs/mission.md "Choices" gives every key's measured reason."""
    __keys__ = {Names: "grasp_types pad_types short_grasp_types", ErrorBound: "base_error",
                PosInt: "max_views max_grasps max_pick_attempts base_candidates rescan_views grasps_per_base "
                        "bases_per_view views_per_step correction_samples",
                bool: "rank_collision_free closure_last table_obstacle hand_unknown remodel_after_lift",
                Pos: "pad_radius rescan_max_offset rescan_max_yaw_deg rescan_overlap_radius disable_distance "
                     "disable_angle_deg base_disable_distance scan_turn_s table_thickness",
                Count: "pad_min_points correction_moves physics_check", Unit: "rescan_min_overlap",
                NonNeg: "correction_search table_reach table_clearance table_margin"}
    task: Annotated[Task, Field(strict=False)]   # a YAML name becomes the member
    registration: Literal["none", "gicp6p", "gicp3p"]
    grasp: Mapping[str, Any]                #: overrides of the grasp section (checked against it)
    level_closing_deg: Annotated[float, Field(ge=0, le=90)]
    level_closing_types: Literal["all", "pinches"]   #: which grasps the level rule holds back (model_state.py)
    short_pitch_deg: tuple[Annotated[float, Field(ge=-90, le=90)], ...]   #: pitches added for a short model
    short_height: Union[Literal["palm"], Annotated[float, Field(gt=0)]]   #: m, or the palm's width (short_object.py)
    rescan_distances: Annotated[tuple[Pos, ...], Field(min_length=1)]
    rescan_elevations_deg: Annotated[tuple[float, ...], Field(min_length=1)]
    fallback_selector: Union[str, tuple[str, ...]]
    clear_room: ClearRoom

    @field_validator("fallback_selector")
    @classmethod
    def _selectors(cls, v: Union[str, tuple[str, ...]]) -> tuple[str, ...]:
        names = (v,) if isinstance(v, str) else v
        if names == ("none",):
            return ()
        for n in names:
            if n not in FALLBACK_SELECTORS:
                raise PydanticCustomError(UNKNOWN_NAME, "unknown selector {name} (known: none, {known})",
                                          {"name": repr(n), "known": ", ".join(FALLBACK_SELECTORS)})
        if len(set(names)) != len(names):
            raise ValueError(f"a selector is listed twice: {list(names)}")
        return tuple(names)
    __checks__ = {"rescan_elevations_deg needs one elevation per rescan distance":
                  lambda s: len(s.rescan_elevations_deg) == len(s.rescan_distances)}


SimRobot = section("SimRobot", {
    NonNeg: "link_radius", Pos: "path_step_deg others_push drive_step drive_yaw_step_deg body_line_spacing",
    ErrorBound: "correction_error", PosInt: "end_draws", float: "bad_scan_yaw_deg bad_scan_shift",
    Literal["count", "fail", "off"]: "drive_contacts", tuple[Annotated[Fault, Field(strict=False)], ...]: "faults",
    Annotated[float, Field(gt=0, le=1)]: "fault_grip_scale"},
    """The simulated robot (taskgrasp.sim.robot): the arm's link capsules (m) and joint step
    checked against the true scene, another object pushed further than ``others_push`` (m) is a
    collision, what a drive that touches the scene does, the drive probe's steps, the end-pose
    draws, and the faults it injects (with their sizes).""")
