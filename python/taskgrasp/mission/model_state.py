"""Model state (thesis 2.5.2, figure 2.4; 3.3 - 3.5): one NBV scan, then grasp planning.

Loop 1: the next best view (:meth:`ObjectModeller.next_view`), base poses under it from which
IK reaches it and whose footprint is free in W (:func:`modelling_base_poses`), a collision-free
arm plan to the view at that base (RRT-Connect against W), and the drive there (Navigation
state). Loop 2: the arm moves to the view, the backend's wrist sweeps (table 2.1 "scanning":
the eye-in-hand lidar feeds W), :meth:`ObjectModeller.integrate_scan` registers and merges the
scan. A view that no base pose or arm plan reaches is excluded and the next one is tried.
After every scan the grasp planner runs on the model; grasps of the allowed types that Pick has
not disabled pause modelling (the "final grasp pose MSG" of figure 2.3). Poses in W (the
model's frame)."""

from __future__ import annotations

from typing import Any, Callable, NamedTuple, Sequence

import numpy as np

from taskgrasp.localisation import object_prior_sigma
from taskgrasp.mapping import lidar_gate
from taskgrasp.backend import ArmStatus, GroundTruth
from taskgrasp.grasp.check_order import checked_first
from taskgrasp.grasp.pinch import pinch_axis, pinch_tilt
from taskgrasp.grasp.planner import hand_blocked
from taskgrasp.names import NameEnum
from taskgrasp.mission.context import MissionAbort, MissionContext
from taskgrasp.mission.navigation_state import fold_arm, move_arm, navigate
from taskgrasp.mission.short_object import ShortObjectPlanner
from taskgrasp.mission.pad_support import pads_supported
from taskgrasp.modelling import ObjectModeller
from taskgrasp.planning import modelling_base_poses

__all__ = ["model_step", "plan_grasps", "ModelStep", "Deferral", "deferred", "pick_order"]

#: Grasps of each plan the report keeps in full (poses and quality), in Pick's order.
REPORT_GRASPS = 20


class ModelStep(NameEnum):
    """How one pass of the Model state ended."""

    scanned = "scanned"        #: a scan was merged (or dropped by its registration check: the log says why)
    empty = "empty"            #: the sweep had no returns: the view is excluded
    terminated = "terminated"  #: every CR zero, no view left, or none reachable
    budget = "budget"          #: ``mission.max_views`` scans made


class Deferral(NamedTuple):
    """Pick's sort key for one grasp: why it waits until modelling has ended and then goes
    behind the others, in priority order (False sorts first; all False: it may pause
    modelling)."""

    pads_off: bool        #: a pad of the real hand finds no surface (mission/pad_support.py)
    not_in_closure: bool  #: evaluated and found not in force closure, with ``mission.closure_last``
    tilted: bool          #: its closing axis leaves the horizontal by more than ``mission.level_closing_deg``


def designated(ctx: MissionContext) -> dict[str, np.ndarray]:
    """Where each object appears in the robot's first scan (the model's frame): the operator's
    designation of the object of interest, as if clicked in that scan (simulation: the object's
    true centre mapped into the first scan's believed frame)."""
    B0 = ctx.modeller.first_base_pose if ctx.modeller.first_base_pose is not None else np.eye(4)
    out = {}
    for o in ctx.scene.objects:
        c = o.T_W_O[:3, 3] + o.T_W_O[:3, :3] @ np.array([0.0, 0.0, o.dimensions[2] / 2])
        out[o.name] = B0[:3, :3] @ c + B0[:3, 3]
    return out


def on_target(ctx: MissionContext, g) -> bool:
    """With ``ctx.target`` set, whether grasp ``g``'s centre is nearer the target's designation
    than any other object's; always True without a target."""
    if ctx.target is None:
        return True
    pts = designated(ctx)
    d = {n: float(np.linalg.norm(g.T_W_Gf[:3, 3] - p)) for n, p in pts.items()}
    return min(d, key=d.get) == ctx.target


_G_Y, _W_UP = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])


def closing_tilt(g) -> float:
    """Angle (rad) between grasp ``g``'s closing axis (its ``closing_axis`` in G, or G's y for a
    grasp without one) and the horizontal plane of W."""
    axis = getattr(g, "closing_axis", None)
    return pinch_tilt(g.T_W_Gf, _G_Y if axis is None else axis, _W_UP)


def deferred(g, limit: float | None, closure_last: bool, supported: bool = True) -> Deferral:
    """The :class:`Deferral` of grasp ``g``: ``supported`` whether its pads find surface,
    ``closure_last`` whether grasps not in force closure wait, ``limit`` (rad) the closing
    axis's largest tilt from the horizontal (None: the level rule does not apply to ``g``)."""
    tilted = limit is not None and closing_tilt(g) > limit + 1e-9
    return Deferral(not supported, bool(closure_last and g.force_closure is False), tilted)


def level_limit(ctx: MissionContext, planner) -> Callable[[Any], float | None]:
    """Per grasp, the level rule's limit (rad) for :func:`deferred`: ``mission.level_closing_deg``
    for every type, or with ``mission.level_closing_types: pinches`` for the two-finger types
    only (None for the others: in MuJoCo tilted power grasps lifted 19 of 21 times, tilted
    pinches 64 of 172; docs/grasp.md "Level pinches")."""
    mc = ctx.config.mission
    if mc.level_closing_types == "all":
        return lambda g: mc.level_closing
    pinch = {n: pinch_axis(planner.gripper.type(n)) is not None for n in planner.gripper.types}
    return lambda g: mc.level_closing if pinch.get(g.type, False) else None


def pick_order(grasps: list, limit: float | Callable[[Any], float | None], closure_last: bool = False,
               supported: list[bool] | None = None, hands: list[tuple[int, bool]] | None = None) -> list:
    """``grasps`` in Pick's order, each part keeping its given (task) order: those whose pads
    all find surface (``supported``, one flag a grasp; None: all) before the others; within
    each, those in (or not evaluated for) force closure before the ones found not in it
    (``closure_last``); within each, level closing axes before those tilted more than
    ``limit`` (rad; or per grasp, a function as :func:`level_limit` returns). Why pads first: a finger over the object's top lets the object slip or
    turn out of a two-contact pinch. Why level: the pads squeeze along the closing axis, and on
    the vertical faces of an object standing on the table a tilted axis presses them at that
    angle to the surface normal, which leaves less of the friction cone for the object's
    weight (mu 0.8: 39 deg; tilted 29 deg, lifts slipped). Why force closure (an option):
    appendix A keeps only contact sets whose wrench space holds the task's, and the handover
    rank, which orders the plan, does not look at it (docs/mission.md, "Choices"). Within each
    part, grasps whose open hand fits (``hands``: :func:`~taskgrasp.grasp.planner.hand_blocked`
    a grasp; None: all) go first, shallower table dips before deeper ones: a soft preference, as
    in the planner's own order; it does not hold a grasp back from pausing modelling (a grasp
    whose open hand met the partial model early on still lifted: docs/grasp.md)."""
    flags = [True] * len(grasps) if supported is None else list(supported)
    fits = [(0, False)] * len(grasps) if hands is None else list(hands)
    limit_of = limit if callable(limit) else (lambda g: limit)
    order = sorted(range(len(grasps)),
                   key=lambda i: (deferred(grasps[i], limit_of(grasps[i]), closure_last, flags[i]), fits[i]))
    return [grasps[i] for i in order]


def _supported(ctx: MissionContext, grasps: list) -> list[bool]:
    """:func:`pads_supported` for the grasps of ``mission.pad_types``; True for the others."""
    mc = ctx.config.mission
    flags = [True] * len(grasps)
    checked = [i for i, g in enumerate(grasps) if g.type in mc.pad_types]
    if checked and mc.pad_min_points > 0:
        res = pads_supported([grasps[i] for i in checked], ctx.modeller.model.points,
                             ctx.config.physics.hand.finger_knuckle[1], mc.pad_radius, mc.pad_min_points,
                             ctx.config.physics.hand.open_reach)
        for i, ok in zip(checked, res):
            flags[i] = ok
    return flags


def checked_order(grasps: list, level: int, passed: Sequence[bool]) -> tuple[list, int]:
    """Pick's order after the grasp check: ``passed`` says for the first ``len(passed)`` of
    ``grasps`` (in Pick's order, the first ``level`` of which may pause modelling) whether they
    passed. Those that failed go last, in their order, and no longer pause modelling; the rest
    keep theirs. Returns the order and the new ``level``. Why: a grasp that fails on what the
    robot has seen lifted the object a third of the time in MuJoCo, one that passes 87 %
    (docs/grasp.md "Physics on the reconstruction")."""
    flags = [bool(p) for p in passed[:len(grasps)]] + [None] * max(0, len(grasps) - len(passed))
    order = checked_first(flags)  # the checked ones are Pick's first: passed, unchecked, failed
    return [grasps[i] for i in order], sum(1 for f in flags[:level] if f is not False)


def unseen_space(ctx: MissionContext) -> np.ndarray:
    """Centres (W, m) of the object map's cells no scan has observed, frontier included: where
    an unseen part of the object can be, which the open-hand test treats as obstacle."""
    m = ctx.modeller.map
    return np.vstack([m.points("unknown"), m.points("frontier")])


def new_modeller(ctx: MissionContext, seed: int) -> ObjectModeller:
    """An empty object model M of the region O, with W for its views' reach (the mission's
    registration and base-error bound; ``seed`` draws its views)."""
    mc = ctx.config.mission
    m = ObjectModeller(ctx.scene, ctx.config, registration=mc.registration, pose_error=mc.base_error, seed=seed,
                       use_world=False, region=ctx.object_region)
    m.world = ctx.world
    return m


def restart_model(ctx: MissionContext) -> None:
    """After a lift that failed: M starts over (``mission.remodel_after_lift``), so that the
    next scan models the object where it now lies. Why: the hand put it down where it held it, a
    knock-over or a miss moved it, and a correction scan registered against the old model then
    overlaps it too little (softball, orange, pear: every later Pick refused by laser servoing;
    docs/mission.md, "... a new model after a failed lift ..."). W and the disabled grasps and
    bases are kept; the new model's scans count against the view budget afresh, the Pick
    attempts do not."""
    old = ctx.modeller
    ctx.modeller = new_modeller(ctx, ctx.next_seed())
    ctx.grasps = []
    # The new model is built where the object now lies, from localised sensor poses: the
    # localisation's prior on the object holds for it again (_prior_sigma).
    ctx.object_handled = False
    ctx.log.note("model restarted", reason="a lift failed: the object may have moved",
                 scans_before=0 if old is None else len(old.records))


def plan_grasps(ctx: MissionContext, level_only: bool = False) -> int:
    """Grasp planning on the current model; keeps ``ctx.grasps`` (allowed types, not disabled,
    in :func:`pick_order`; with ``level_only`` only those :func:`deferred` does not hold back,
    for use while modelling can go on: the others wait for modelling to end)
    and returns how many there are."""
    model = ctx.modeller.model
    if model is None or len(model) == 0:
        ctx.grasps = []
        return 0
    if ctx.grasp_choice is None:
        ctx.grasp_choice = ShortObjectPlanner(ctx.planner, ctx.grasp_types, ctx.config)
    planner, types, short = ctx.grasp_choice.for_model(model.points, ctx.modeller.table_plane)
    mc = ctx.config.mission
    with ctx.clock.measure("grasp_planning"):
        unseen = unseen_space(ctx) if mc.hand_unknown else None
        plan = planner.plan(model, types=list(types), task=ctx.task, unknown=unseen)
    usable = [g for g in plan.grasps if not ctx.grasp_disabled(g) and on_target(ctx, g)]
    supported = _supported(ctx, usable)
    hands = [hand_blocked(g, planner.params) for g in usable]
    # The grasps that may pause modelling: pick_order puts them first.
    limit = level_limit(ctx, planner)
    level = sum(1 for g, ok in zip(usable, supported) if not any(deferred(g, limit(g), mc.closure_last, ok)))
    ctx.grasps = pick_order(usable, limit, mc.closure_last, supported, hands)
    failed = 0
    if ctx.grasp_check is not None and mc.physics_check > 0 and ctx.grasps:
        with ctx.clock.measure("grasp_planning"):
            passed = [bool(v) for v in ctx.grasp_check(model.points, ctx.modeller.table_plane,
                                                       ctx.grasps[:mc.physics_check])]
        failed = passed.count(False)
        ctx.grasps, level = checked_order(ctx.grasps, level, passed)
    ctx.report["grasp_plans"].append({"scan": len(ctx.modeller.records), "counts": dict(plan.counts),
                                      "usable": len(ctx.grasps),
                                      "positions": [g.position.tolist() for g in plan.grasps[:400]],
                                      "types": [g.type for g in plan.grasps[:400]],
                                      # The first few Pick would try, in full, for the report's 3-D view.
                                      "best": [g.to_dict() for g in ctx.grasps[:REPORT_GRASPS]]})
    if "hand" not in ctx.report:
        ctx.report["hand"] = {t: {k: np.asarray(v).tolist() for k, v in sil.items()}
                              for t, sil in ctx.planner.gripper.silhouettes().items()}
    ctx.log.note("grasps planned", counts=dict(plan.counts), usable=len(ctx.grasps), level=level, short=short,
                 pads_off=int(len(supported) - sum(supported)), hand_blocked=sum(1 for h in hands if any(h)),
                 unseen_cells=None if unseen is None else len(unseen), physics_failed=failed,
                 seconds=round(plan.stats["timing_s"]["total"], 3))
    if level_only:
        ctx.grasps = ctx.grasps[:level]
    return len(ctx.grasps)


def next_selector(current: str, fallbacks: tuple[str, ...]) -> str | None:
    """The NBV selector after ``current`` ("cr" or one of ``fallbacks``) in the fallback chain
    ``mission.fallback_selector``; None at its end."""
    if current not in fallbacks:
        return fallbacks[0] if fallbacks else None
    i = fallbacks.index(current) + 1
    return fallbacks[i] if i < len(fallbacks) else None


def next_view_or_fallback(m: Any, fallbacks: tuple[str, ...], note: Callable[..., None]) -> tuple[int, Any] | None:
    """The modeller ``m``'s next view; when its selector has none left, the next selector of
    ``fallbacks`` takes over (``m.selector`` is changed and ``note("NBV selector changed", ...)``
    logs it), until one offers a view or the chain ends (None). Model runs only while no grasp
    is usable, so running out of CR-ranked views means modelling on: first the views that still
    see unknown surface (frontier), then any view not yet scanned (random), whose overlap still
    adds points where the model is thin."""
    choice = m.next_view()
    while choice is None:
        nxt = next_selector(m.selector, fallbacks)
        if nxt is None:
            return None
        note("NBV selector changed", selector=nxt,
             reason=("every CR is zero" if m.selector == "cr" else f"no view left for the {m.selector} selector")
             + " and no grasp is usable")
        m.selector = nxt
        choice = m.next_view()
    return choice


def _prior_sigma(ctx: MissionContext) -> float | None:
    """The 1-sigma bound (m) the stop's trusted localisation leaves at the object region's
    centre, seen from the localised base (:func:`object_prior_sigma`), or None: ``localisation.object_prior`` off, no trusted
    localisation since the base last moved, or the hand has tried a lift: the object may have
    moved since, and then only the object registration says where it lies relative to its model
    (a pyramid that slipped lay 6 cm away; with the prior, every later scan of it was dropped as
    contradicting M's free space)."""
    if ctx.object_region is None or ctx.object_handled:
        return None
    return object_prior_sigma(ctx.localised, ctx.object_region[0], ctx.config)


def model_step(ctx: MissionContext) -> ModelStep:
    """One pass of the Model state (its :class:`ModelStep`); ``terminated`` also when none of
    ``mission.views_per_step`` views is reachable."""
    m = ctx.modeller
    mc = ctx.config.mission
    if len(m.records) >= mc.max_views:
        return ModelStep.budget
    T_O, _ = ctx.object_region
    for _ in range(mc.views_per_step):
        with ctx.clock.measure("nbv_planning"):
            choice = next_view_or_fallback(m, mc.fallback_selector, ctx.log.note)
        if choice is None:
            m.terminated = True
            return ModelStep.terminated
        index, rank = choice
        T_W_E = m.views[index]
        with ctx.clock.measure("base_planning"):
            bases, _ = modelling_base_poses(ctx.robot, [T_W_E], T_O[:3, 3], world=ctx.world, seed=ctx.next_seed(),
                                            config=ctx.config)
        reached = None
        for b in bases[:mc.bases_per_view]:
            q = ctx.robot.arm_values(b.q)
            with ctx.clock.measure("nbv_planning"):
                arm = ctx.arm_planner(b.T_W_B)
                plan = arm.plan(np.asarray(ctx.config.robot.home, float), q, seed=ctx.next_seed())
            if not plan.success:
                continue
            nav = navigate(ctx, b.T_W_B, grasping=False, bucket="nbv_planning", back_to="model")
            if not nav.arrived:
                continue
            # The robot believes it reached the goal (its error is unknown to it): the planned
            # arm path stands.
            if move_arm(ctx, plan.path, plan.duration, f"view {index}") is not ArmStatus.done:
                fold_arm(ctx, "nbv_planning")
                continue
            reached = b
            break
        if reached is None:
            m.excluded[index] = True
            ctx.log.note("view unreachable", view=int(index), reason="no base pose with a collision-free arm plan")
            continue
        break
    else:
        ctx.log.note("no view reachable", tried=mc.views_per_step)
        return ModelStep.terminated
    gate = lidar_gate(base_stationary=True, manipulator_moving=True, movement_predefined=True)
    if not gate.enabled("eye_in_hand"):
        raise MissionAbort(f"table 2.1 keeps the eye-in-hand lidar off while scanning ({gate.comment})")
    T_B = ctx.backend.base_pose()
    # The backend's sweep, in W as the robot believes it (the arm reaches the view within IK's
    # 0.5 cm / 1 deg); the simulated one also says where the sensor really was, which adds the
    # truth-based registration errors to the record (None on a real robot).
    with ctx.clock.measure("simulation"):
        scan = ctx.backend.eye_in_hand_scan(T_W_E)
    ctx.clock.add_motion(scan.duration_s)
    T_true = ctx.backend.true_sensor_pose(T_W_E) if isinstance(ctx.backend, GroundTruth) else None
    if len(scan.points_W) == 0:
        m.excluded[index] = True
        ctx.log.note("scan empty", view=int(index), reason="the sweep had no returns; the view is excluded")
        return ModelStep.empty
    with ctx.clock.measure("other"):
        rec = m.integrate_scan((index, rank), scan.points_W, scan.origins_W, T_W_B=T_B, T_W_E_true=T_true,
                               prior_sigma=_prior_sigma(ctx))
        ctx.notch()
    ctx.report["scans"].append({"view": int(index), "cr": float(rec.cr), "coverage": None if rec.coverage is None else float(rec.coverage),
                                "points": int(len(m.model) if m.model is not None else 0),
                                "ranks": None if m.last_ranks is None else [float(r.cr) for r in m.last_ranks],
                                "T_W_B": T_B.tolist(), "T_W_E": T_W_E.tolist(),
                                "model": None if m.model is None else m.model.points[::4].tolist()})
    ctx.log.note("scan", view=int(index), pose_source=str(rec.pose_source), cr=round(float(rec.cr), 2), coverage=None if rec.coverage is None else round(float(rec.coverage), 3),
                 lidar="eye_in_hand", gate=gate.comment, registration_failed=bool(rec.registration_failed),
                 free_share=None if rec.free_share is None else round(float(rec.free_share), 4),
                 rejected=bool(rec.rejected), dropped=None if rec.dropped is None else str(rec.dropped),
                 retried=bool(rec.retried), trust=None if rec.quality is None else rec.quality.reason.name,
                 object_error_cm=None if rec.object_error_cm is None else round(float(rec.object_error_cm), 2))
    return ModelStep.scanned
