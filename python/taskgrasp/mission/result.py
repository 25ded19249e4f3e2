"""The mission's result: the keys of ``mission.json`` (issue 7, tables 4.4 / 4.5) and what the
report draws. Times in s (``total_run_s`` = compute + simulated motion), the correction in cm."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from taskgrasp.mission.localise import summarise_localisation
from taskgrasp.names import NameEnum

__all__ = ["MissionResult", "MissionEnd", "JSON_KEYS"]

#: Exactly the keys of mission.json.
JSON_KEYS = ("success", "end", "lift_m", "grasp_type", "task", "nbv_scans", "final_pose_reselected", "total_run_s",
             "motion_execution_s", "base_planning_s", "nbv_planning_s", "pick_planning_s",
             "l2_error_compensated_cm", "collisions", "localisation", "events")


class MissionEnd(NameEnum):
    """How a mission ended (``MissionResult.reason`` says it in words)."""

    lifted = "lifted"                            #: the object was lifted and held
    pick_attempts_spent = "pick_attempts_spent"  #: ``mission.max_pick_attempts`` Pick attempts failed
    no_grasp_views_spent = "no_grasp_views_spent"  #: no usable grasp after ``mission.max_views`` scans
    no_grasp_modelling_ended = "no_grasp_modelling_ended"  #: no usable grasp and modelling has terminated
    collision = "collision"                      #: the robot touched the scene (MissionAbort)
    aborted = "aborted"                          #: another explained stop (MissionAbort), e.g. a gated lidar


@dataclass
class MissionResult:
    """``end`` is how the mission ended (:class:`MissionEnd`), ``reason`` the same in words;
    ``timing`` every clock bucket (s); ``report`` the
    records of each stage (room map, scans, grasp plans, picks) for :mod:`report`;
    ``drive_contacts`` how many drives the backend reported touching the scene (simulation,
    ``sim_robot.drive_contacts: count``)."""

    success: bool
    lift_m: float
    grasp_type: str | None
    task: str
    nbv_scans: int
    final_pose_reselected: bool
    total_run_s: float
    motion_execution_s: float
    base_planning_s: float
    nbv_planning_s: float
    pick_planning_s: float
    l2_error_compensated_cm: float | None
    collisions: int
    events: list[dict[str, Any]]
    end: MissionEnd
    reason: str = ""
    pick_attempts: int = 0
    timing: dict[str, float] = field(default_factory=dict)
    report: dict[str, Any] = field(default_factory=dict, repr=False)
    scene: str = ""
    seed: int = 0
    drive_contacts: int = 0
    world: Any = field(default=None, repr=False)
    #: base localisation over the stops (mission/localise.py): counts by status and, in
    #: simulation, the median / p95 planar error before and after the correction (m, deg)
    localisation: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_run(cls, ctx: Any, end: MissionEnd, reason: str, outcome: Any, attempts: int) -> "MissionResult":
        c = ctx.clock
        success = end is MissionEnd.lifted
        grasp = None if outcome is None else outcome.grasp
        timing = dict(c.compute)
        timing.update({"motion": c.motion_s, "compute": c.compute_s, "simulation_wall": c.simulation_s})
        return cls(
            success=success,
            lift_m=float(outcome.lift_m) if outcome is not None else 0.0,
            grasp_type=None if grasp is None or not success else grasp.type,
            task=ctx.task,
            nbv_scans=len(ctx.modeller.records) if ctx.modeller is not None else 0,
            final_pose_reselected=bool(outcome is not None and outcome.reselected),
            total_run_s=c.compute_s + c.motion_s,
            motion_execution_s=c.motion_s,
            base_planning_s=c.compute["base_planning"],
            nbv_planning_s=c.compute["nbv_planning"],
            pick_planning_s=c.compute["pick_planning"],
            l2_error_compensated_cm=None if outcome is None or outcome.l2_cm is None else float(outcome.l2_cm),
            collisions=int(ctx.collisions),
            events=list(ctx.log.events),
            end=end,
            reason=reason,
            pick_attempts=attempts,
            timing=timing,
            report=ctx.report,
            scene=ctx.scene.name if ctx.scene is not None else "robot",
            seed=ctx.seed,
            drive_contacts=int(ctx.drive_contacts),
            world=ctx.world,
            localisation=summarise_localisation(ctx.report.get("localisation", [])),
        )

    @property
    def planning_s(self) -> float:
        """Base + NBV + pick planning compute (s): the issue's < 10 s target."""
        return self.base_planning_s + self.nbv_planning_s + self.pick_planning_s

    def to_dict(self) -> dict[str, Any]:
        """mission.json: exactly :data:`JSON_KEYS`."""
        return {k: getattr(self, k) for k in JSON_KEYS}

    def write_json(self, path: str | Path) -> None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(self.to_dict(), indent=1))
