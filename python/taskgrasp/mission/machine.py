"""The mission's state machine (thesis 2.5, figure 2.3): Clear Room, then Model and Pick by
priority (Pick before Model while it is enabled), Navigation entered from either, End.

:class:`Mission` checks its inputs (scene, task, grasp types, configuration) before anything
moves, then runs to End: the object lifted, or an explained failure (a contact with the
scene, a failed lift, Pick attempts or modelling views exhausted). Deterministic under the
seed (OMPL's RRT-Connect paths excepted, docs/mission.md)."""

from __future__ import annotations

import math
from typing import Any, Sequence

from taskgrasp.config import Config, default_config
from taskgrasp.errors import InvalidInputError, UnknownNameError
from taskgrasp.geometry import as_box
from taskgrasp.grasp import GraspPlanner
from taskgrasp.mission.backend import RobotBackend
from taskgrasp.mission.clear_room import clear_room
from taskgrasp.mission.context import MissionAbort, MissionContext
from taskgrasp.mission.log import EventLog, MissionClock
from taskgrasp.mission.model_state import model_step, plan_grasps
from taskgrasp.mission.navigation_state import fold_arm
from taskgrasp.mission.pick_state import pick
from taskgrasp.mission.result import MissionResult
from taskgrasp.modelling import ObjectModeller
from taskgrasp.robot import Robot

__all__ = ["Mission", "TASKS"]

TASKS = ("handover", "secure")


class Mission:
    """One autonomous mission in ``scene`` (a :class:`taskgrasp.sim.Scene`, or a preset name or
    YAML path). ``task`` / ``grasp_types`` / ``base_error`` ((m, deg)) default to the
    ``mission`` section; ``backend`` defaults to a :class:`SimulatedRobot` in the scene;
    ``target`` names the object of interest (default: any object in O).

    On a real robot (or any backend that is not the simulated one) pass ``scene=None``,
    ``backend=`` the robot and ``object_region=(T_W_O, size)``: the box O (W, m; W is the
    robot's start frame) where the object stands, which the operator gives (the thesis's
    "known bounded region"). Nothing of the mission then reads a scene: the room is mapped by
    the survey (``mission.clear_room.mode: survey``), the model is built from the backend's
    sweeps, and the truth-based figures (coverage, registration errors) are None. ``target``
    and ``faults`` need the simulated scene.

    Raises UnknownNameError for an unknown scene, task or grasp type, InvalidInputError for a
    bad base error, seed, object region or configuration, before anything moves."""

    def __init__(self, scene: Any, config: Config | None = None, task: str | None = None,
                 grasp_types: Sequence[str] | None = None, base_error: tuple[float, float] | None = None,
                 seed: int = 0, backend: RobotBackend | None = None, faults: Sequence[str] | None = None,
                 target: str | None = None, object_region: tuple[Any, Any] | None = None) -> None:
        from dataclasses import replace

        from taskgrasp.config.mission import FAULTS
        from taskgrasp.sim import Scene

        cfg = config or default_config()
        if not isinstance(cfg, Config):
            raise InvalidInputError(f"config must be a taskgrasp Config, got {type(cfg).__name__}")
        mc = cfg.mission
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise InvalidInputError(f"seed must be an integer >= 0, got {seed!r}")
        task = mc.task if task is None else task
        if task not in TASKS:
            raise UnknownNameError(f"unknown task {task!r} (known: {', '.join(TASKS)})")
        err = mc.base_error if base_error is None else tuple(base_error)
        if len(err) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) and v >= 0 for v in err):
            raise InvalidInputError(f"base error must be (metres >= 0, degrees >= 0), got {base_error!r}")
        faults = tuple(mc.faults if faults is None else faults)
        for f in faults:
            if f not in FAULTS:
                raise UnknownNameError(f"unknown fault {f!r} (known: {', '.join(FAULTS)})")
        if scene is None:
            if backend is None or object_region is None:
                raise InvalidInputError("a mission without a simulated scene needs backend= (the robot) and "
                                        "object_region=(T_W_O, size)")
            if target is not None or faults:
                raise InvalidInputError("target and faults need the simulated scene (scene=None given)")
            if cfg.mission.clear_room.mode == "tour":
                raise InvalidInputError("mission.clear_room.mode 'tour' reads the simulated scene; use 'survey' "
                                        "without one")
            self.scene = None
        else:
            self.scene = scene if isinstance(scene, Scene) else Scene.load(scene, cfg)
            names = [o.name for o in self.scene.objects]
            if target is not None and target not in names:
                raise UnknownNameError(f"no object {target!r} in scene '{self.scene.name}' "
                                       f"(objects: {', '.join(names)})")
        self.object_region = as_box(self.scene.object_region if object_region is None else object_region,
                                    "object_region")
        self.target = target
        planner = GraspPlanner(None, mc.grasp, cfg)
        types = tuple(mc.grasp_types if grasp_types is None else grasp_types) or tuple(planner.gripper.type_names)
        for t in types:
            planner.gripper.type(t)  # UnknownNameError
        self.config = replace(cfg, mission=replace(mc, task=task, grasp_types=types, base_error=(float(err[0]),
                                                   float(err[1])), faults=faults))
        self.seed = int(seed)
        self.robot = Robot.load(config=self.config)
        if backend is None:
            from taskgrasp.mission.sim_robot import SimulatedRobot

            backend = SimulatedRobot(self.scene, self.robot, self.config, seed=self.seed, faults=faults)
        self.backend = backend
        self.planner = planner

    def run(self, progress: bool = False) -> MissionResult:
        """Runs the mission to End and returns its result (never raises for a failed mission:
        the failure is in ``result.reason`` and the log)."""
        clock = MissionClock()
        log = EventLog(clock)
        mc = self.config.mission
        ctx = MissionContext(self.scene, self.config, self.robot, self.backend, self.planner, mc.task,
                             mc.grasp_types, self.seed, clock, log, target=self.target,
                             object_region=self.object_region)
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=mc.max_views + mc.max_pick_attempts, desc="mission", unit="step")
            bar.set_postfix(state="clear_room")
        outcome = None
        reason = ""
        attempts = 0
        pick_enabled = False
        try:
            log.transition("clear_room", "mission start: Clear Room and Model active (figure 2.3)")
            clear_room(ctx)
            ctx.modeller = ObjectModeller(self.scene, self.config, registration=mc.registration,
                                          pose_error=mc.base_error, seed=self.seed, use_world=False,
                                          region=self.object_region)
            ctx.modeller.world = ctx.world
            ctx.report["views_xy"] = [v[:2, 3].tolist() for v in ctx.modeller.views]
            log.transition("model", "room cleared: W holds the free space around the robot")
            while True:
                if pick_enabled:
                    if attempts >= mc.max_pick_attempts:
                        reason = f"{attempts} Pick attempts failed"
                        break
                    log.transition("pick", f"{len(ctx.grasps)} usable grasps: modelling paused")
                    attempts += 1
                    outcome = pick(ctx, reselected=attempts > 1)
                    if bar is not None:
                        bar.update(1)
                        bar.set_postfix(state="pick", result="lifted" if outcome.success else "failed")
                    if outcome.success:
                        reason = "object lifted"
                        break
                    pick_enabled = False
                    fold_arm(ctx, "pick_planning")
                    log.transition("model", f"Pick disabled: {outcome.reason}; modelling goes on (figure 2.5 loop 2)")
                    continue
                step = model_step(ctx)
                if step == "empty":
                    continue
                if step == "scanned":
                    if bar is not None:
                        bar.update(1)
                        bar.set_postfix(state="model", scans=len(ctx.modeller.records))
                    # A grasp pauses modelling (figure 2.3); while views remain, only one with a
                    # level closing axis does (mission.level_closing_deg).
                    if plan_grasps(ctx, level_only=True) > 0:
                        pick_enabled = True
                    continue
                # Modelling cannot go on: Pick gets the remaining grasps, if any.
                if plan_grasps(ctx) > 0 and attempts < mc.max_pick_attempts:
                    log.note("modelling ended", why=step)
                    pick_enabled = True
                    continue
                reason = ("no usable grasp and " +
                          ("the view budget is spent" if step == "budget" else "modelling has terminated"))
                break
        except MissionAbort as exc:
            reason = exc.reason
        success = bool(outcome is not None and outcome.success)
        log.transition("end", reason if success else f"mission failed: {reason}")
        if bar is not None:
            bar.close()
        clock.settle()
        return MissionResult.from_run(ctx, success, reason, outcome, attempts)
