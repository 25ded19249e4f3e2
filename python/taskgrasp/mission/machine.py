"""The mission's state machine (thesis 2.5, figure 2.3): Clear Room, then Model and Pick by
priority (Pick before Model while it is enabled), Navigation entered from either, End.

:class:`Mission` checks its inputs (scene, task, grasp types, configuration) before anything
moves, then runs to End: the object lifted, or an explained failure (a contact with the
scene, a failed lift, Pick attempts or modelling views exhausted). Deterministic under the
seed (OMPL's RRT-Connect paths excepted, docs/mission.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

from tqdm import tqdm

from taskgrasp.backend import RobotBackend
from taskgrasp.config import Config, Task, default_config
from taskgrasp.errors import InvalidInputError, UnknownNameError
from taskgrasp.geometry import as_box
from taskgrasp.grasp import TASKS, GraspPlanner
from taskgrasp.mission.clear_room import clear_room
from taskgrasp.mission.context import GraspCheck, MissionAbort, MissionContext
from taskgrasp.mission.log import EventLog, MissionClock
from taskgrasp.mission.model_state import ModelStep, model_step, new_modeller, plan_grasps, restart_model
from taskgrasp.mission.navigation_state import fold_arm
from taskgrasp.mission.pick_failure import PickFailure
from taskgrasp.mission.pick_state import pick
from taskgrasp.mission.result import MissionEnd, MissionResult
from taskgrasp.robot import Robot

__all__ = ["Mission", "TASKS", "check_base_error"]


class Mission:
    """One autonomous mission on ``backend`` (a :class:`RobotBackend`: a real robot, or the
    simulated one that :func:`taskgrasp.simulation.simulated_mission` builds). ``task`` /
    ``grasp_types`` / ``base_error`` ((m, deg): the bound the planner assumes) default to the
    ``mission`` section; ``object_region=(T_W_O, size)`` is the box O (W, m; W is the robot's
    start frame) where the object stands, which the operator gives (the thesis's "known bounded
    region"); default: the scene's. ``scene``: the simulated scene, if any (a
    :class:`taskgrasp.sim.Scene`: its truth feeds the model's evaluation, the target's
    designation and the ``tour`` Clear Room), else None; ``target`` names the object of
    interest (needs the scene); ``robot`` the :class:`Robot` the backend already loaded;
    ``grasp_check`` a :data:`~taskgrasp.mission.context.GraspCheck` (e.g.
    :func:`taskgrasp.physics.reconstruction_lifts`) that Pick's first ``mission.physics_check``
    grasps of every plan are put to (grasps it fails go after the others; none: no check).

    Raises UnknownNameError for an unknown task, grasp type or target, InvalidInputError for a
    bad base error, seed, object region or configuration, before anything moves."""

    def __init__(self, scene: Any, backend: RobotBackend | None = None, config: Config | None = None,
                 task: str | None = None, grasp_types: Sequence[str] | None = None,
                 base_error: tuple[float, float] | None = None, seed: int = 0,
                 target: str | None = None, object_region: tuple[Any, Any] | None = None,
                 robot: Robot | None = None, grasp_check: GraspCheck | None = None) -> None:
        cfg = config or default_config()
        if not isinstance(cfg, Config):
            raise InvalidInputError(f"config must be a taskgrasp Config, got {type(cfg).__name__}")
        if not isinstance(backend, RobotBackend):
            raise InvalidInputError(f"a mission needs backend= (the robot: a RobotBackend), got {type(backend).__name__}")
        mc = cfg.mission
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise InvalidInputError(f"seed must be an integer >= 0, got {seed!r}")
        task = mc.task if task is None else task
        if task not in TASKS:
            raise UnknownNameError(f"unknown task {task!r} (known: {', '.join(TASKS)})")
        err = check_base_error(mc.base_error if base_error is None else base_error)
        if scene is None:
            if object_region is None:
                raise InvalidInputError("a mission without a simulated scene needs object_region=(T_W_O, size)")
            if target is not None:
                raise InvalidInputError("target needs the simulated scene (scene=None given)")
            if mc.clear_room.mode == "tour":
                raise InvalidInputError("mission.clear_room.mode 'tour' reads the simulated scene; use 'survey' "
                                        "without one")
        elif target is not None:
            names = [o.name for o in scene.objects]
            if target not in names:
                raise UnknownNameError(f"no object {target!r} in scene '{scene.name}' "
                                       f"(objects: {', '.join(names)})")
        self.scene = scene
        self.object_region = as_box(scene.object_region if object_region is None else object_region,
                                    "object_region")
        self.target = target
        planner = GraspPlanner(None, cfg.mission_grasp(), cfg)
        types = tuple(mc.grasp_types if grasp_types is None else grasp_types) or tuple(planner.gripper.default_type_names)
        for t in (*types, *mc.short_grasp_types):
            planner.gripper.type(t)  # UnknownNameError
        # Types given here are the caller's choice (a power-only row, the CLI's --types): the
        # short-object rule does not add to them; the configuration's own list it extends.
        short_types = mc.short_grasp_types if grasp_types is None else ()
        mission = mc.model_copy(update={"task": Task(task), "grasp_types": types, "base_error": err,
                                        "short_grasp_types": short_types})
        self.config = cfg.replace(mission=mission)
        self.seed = int(seed)
        self.robot = robot if robot is not None else Robot.load(config=self.config)
        for t in (*types, *short_types):
            self.robot.preshape(t)  # UnknownNameError: a type physics.hand does not shape has no hand at G_p
        self.backend = backend
        self.planner = planner
        if grasp_check is not None and not callable(grasp_check):
            raise InvalidInputError(f"grasp_check must be callable (points, plane, grasps) -> flags, "
                                    f"got {type(grasp_check).__name__}")
        self.grasp_check = grasp_check

    def run(self, progress: bool = False) -> MissionResult:
        """Runs the mission to End and returns its result (never raises for a failed mission:
        the failure is in ``result.reason`` and the log)."""
        clock = MissionClock()
        log = EventLog(clock)
        mc = self.config.mission
        ctx = MissionContext(self.scene, self.config, self.robot, self.backend, self.planner, mc.task,
                             mc.grasp_types, self.seed, clock, log, target=self.target,
                             object_region=self.object_region, grasp_check=self.grasp_check)
        bar = tqdm(total=mc.max_views + mc.max_pick_attempts, desc="mission", unit="step", disable=not progress)
        bar.set_postfix(state="clear_room")
        run = _Run()
        try:
            log.transition("clear_room", "mission start: Clear Room and Model active (figure 2.3)")
            clear_room(ctx)
            ctx.modeller = new_modeller(ctx, self.seed)
            ctx.report["views_xy"] = [v[:2, 3].tolist() for v in ctx.modeller.views]
            log.transition("model", "room cleared: W holds the free space around the robot")
            while run.end is None:
                if run.pick_enabled:
                    _pick(ctx, run, bar)
                else:
                    _model(ctx, run, bar)
        except MissionAbort as exc:
            run.stop(MissionEnd.collision if exc.collision else MissionEnd.aborted, exc.reason)
            if exc.collision and log.state == "pick":
                # A Pick attempt that touched the scene: the attempt's class, for the counts.
                run.failure = {"failure": PickFailure.collision.value,
                               "grip": None if exc.grip is None else str(exc.grip)}
        success = run.end is MissionEnd.lifted
        log.transition("end", run.reason if success else f"mission failed: {run.reason}", **run.failure)
        bar.close()
        clock.settle()
        return MissionResult.from_run(ctx, run.end, run.reason, run.outcome, run.attempts)


def check_base_error(err: Any) -> tuple[float, float]:
    """A base-error bound (m >= 0, deg >= 0) as floats, or InvalidInputError."""
    e = tuple(err) if isinstance(err, (list, tuple)) else (err,)
    if len(e) != 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                              and v >= 0 for v in e):
        raise InvalidInputError(f"base error must be (metres >= 0, degrees >= 0), got {err!r}")
    return float(e[0]), float(e[1])


@dataclass
class _Run:
    """Where the state machine stands: Pick enabled or Model active (figure 2.3), the Pick
    attempts made, the last Pick's outcome, and how the mission ended (None: running), with
    the reason in words."""

    pick_enabled: bool = False
    attempts: int = 0
    outcome: Any = None
    end: MissionEnd | None = None
    reason: str = ""
    failure: dict[str, Any] = field(default_factory=dict)  #: the end transition's Pick failure fields

    def stop(self, end: MissionEnd, reason: str) -> None:
        self.end, self.reason = end, reason


def _pick(ctx: MissionContext, run: _Run, bar: Any) -> None:
    """Pick (figure 2.5): ends the mission on a lift or when the attempts are spent; a failed
    attempt disables Pick and modelling goes on (loop 2)."""
    mc = ctx.config.mission
    if run.attempts >= mc.max_pick_attempts:
        run.stop(MissionEnd.pick_attempts_spent, f"{run.attempts} Pick attempts failed")
        return
    ctx.log.transition("pick", f"{len(ctx.grasps)} usable grasps: modelling paused")
    run.attempts += 1
    run.outcome = pick(ctx, reselected=run.attempts > 1)
    bar.update(1)
    bar.set_postfix(state="pick", result="lifted" if run.outcome.success else "failed")
    if run.outcome.success:
        run.stop(MissionEnd.lifted, "object lifted")
        return
    run.pick_enabled = False
    fold_arm(ctx, "pick_planning")
    out = run.outcome
    ctx.log.transition("model", f"Pick disabled: {out.reason}; modelling goes on (figure 2.5 loop 2)",
                       failure=out.failure.value, grip=None if out.grip is None else out.grip.value)
    if out.failure is PickFailure.not_lifted and mc.remodel_after_lift:
        restart_model(ctx)


def _model(ctx: MissionContext, run: _Run, bar: Any) -> None:
    """One Model pass: a scan whose model has a grasp with a level closing axis pauses
    modelling (figure 2.3; the others wait for modelling to end); when modelling cannot go on,
    Pick gets the remaining grasps, or the mission ends without one."""
    mc = ctx.config.mission
    step = model_step(ctx)
    if step is ModelStep.empty:
        return
    if step is ModelStep.scanned:
        bar.update(1)
        bar.set_postfix(state="model", scans=len(ctx.modeller.records))
        if plan_grasps(ctx, level_only=True) > 0:
            run.pick_enabled = True
        return
    if plan_grasps(ctx) > 0 and run.attempts < mc.max_pick_attempts:
        ctx.log.note("modelling ended", why=step.value)
        run.pick_enabled = True
        return
    if step is ModelStep.budget:
        run.stop(MissionEnd.no_grasp_views_spent, "no usable grasp and the view budget is spent")
    else:
        run.stop(MissionEnd.no_grasp_modelling_ended, "no usable grasp and modelling has terminated")
