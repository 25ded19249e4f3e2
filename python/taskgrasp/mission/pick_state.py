"""Pick state (thesis 2.5.3, figure 2.5; 2.9.2, 3.6, 3.6.1).

Loop 1: grasping base poses sampled around the grasps (free in W), ranked by the grasps they
reach (with ``mission.rank_collision_free``, along states free of the arm planner's W and the
table box) and, with reservoir sampling, by the pre-grasp clones still reached; the best base whose
arm plan to its best grasp's G_p and straight line to G_f both exist is driven to (Navigation
state). Loop 3: the eye-in-hand lidar scans the object again from that base (laser servoing),
the scan is registered against the model, the transform corrects the grasp (T_W_G1 = T_corr
T_W_G0; the base pose that would keep the planned arm configuration, B_1, is logged), the arm
is re-planned to the corrected grasp from where the base stands (the thesis does not drive
again: that would bring back the base error; when the corrected grasp has no plan there, the
base's other reachable grasps, corrected too, are tried before a short move to B_1), executed,
and the hand closes and lifts. A failure before the hand moves to the object (no plan, goal not
free, blocked drive, laser servoing, unreachable after correction, an aborted trajectory)
disables that grasp and base and returns to modelling (loop 2), and so does a failed lift,
after which the hand has put the object down and backed out (the thesis lists laser servoing,
planning and execution; a lift that slips is the same kind of failure on a real robot); a
contact with the scene ends the mission.
Poses in W (the model's frame); m, rad, s."""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
from scipy.spatial import cKDTree

from taskgrasp.backend import ArmStatus, GripFailure
from taskgrasp.geometry import perturb_planar, view_pose_around
from taskgrasp.mission.context import MissionAbort, MissionContext
from taskgrasp.mission.navigation_state import feed_world, fold_arm, move_arm, navigate
from taskgrasp.mission.pick_failure import PickFailure
from taskgrasp.mission.preshape_rank import rank_in_preshape
from taskgrasp.planning import (PlanStatus, ReservoirSampler, StateCheck, base_pose_free, correct_base_pose,
                                correct_grasp_pose, sample_grasp_base_poses)

__all__ = ["PickOutcome", "pick"]


@dataclass
class PickOutcome:
    """``success``; ``reason`` what happened, in words; ``failure`` its class (None for a lift);
    ``grip`` the backend's :class:`GripFailure` of a lift that failed; ``grasp`` the grasp
    executed (or tried); ``reselected`` the executed choice was not the first one ranked;
    ``l2_cm`` the correction at the grasp (cm); ``lift_m``."""

    success: bool
    reason: str
    failure: PickFailure | None
    grasp: object | None = None
    grip: GripFailure | None = None
    reselected: bool = False
    l2_cm: float | None = None
    lift_m: float = 0.0


def _plan_grasp(ctx: MissionContext, T_W_B: np.ndarray, q_start: np.ndarray, Gp: np.ndarray, Gf: np.ndarray,
                grasp_type: str):
    """Arm plan from q_start to G_p with the hand as it moves, and the straight line to G_f with
    the hand pre-shaped for ``grasp_type`` (G_p included), at base T_W_B (both against the arm
    planner's W and the table box): ((to_pre, line), "", None), or (None, why, blocked_by) with
    ``blocked_by`` the StateCheck of the invalid goal configuration or of the line's first
    colliding segment (None when the failure was another one)."""
    with ctx.clock.measure("pick_planning"):
        to_pre = ctx.arm_planner(T_W_B).plan_to_pose(Gp, q_start=q_start, seed=ctx.next_seed())
        if not to_pre.success:
            goal_invalid = to_pre.status is PlanStatus.goal_invalid
            why = to_pre.status.name + (f": {to_pre.goal_check.name}" if goal_invalid else "")
            return None, f"no arm plan to G_p ({why})", to_pre.goal_check if goal_invalid else None
        # The hand pre-shapes at G_p (the MuJoCo trial opens it there). The line ends inside O,
        # which W leaves free: what it can hit there is the table top.
        line = ctx.arm_planner(T_W_B, hand=grasp_type).line_to_pose(to_pre.path[-1], Gf)
        if not line.success:
            return None, f"no straight line G_p -> G_f ({line.message})", line.check
    return (to_pre, line), "", None


def _rescan_views(ctx: MissionContext, T_W_B: np.ndarray) -> list[np.ndarray]:
    """Candidate poses T_W_E of the correction scan from base T_W_B, in the order tried: views
    on the robot's side of the object, looking at the model's centroid from ``mission.rescan_distances``
    (m) at ``rescan_elevations_deg`` (the thesis's "predefined final scan", 3.6), then the
    ``mission.rescan_views`` NBV candidates nearest the arm's base A. Why the first: the NBV candidates lie
    1.0 - 1.5 m from the object, and from a grasping base 0.4 - 1.1 m away the nearest of them
    are beside or behind the robot; in some missions none of 12 was reachable."""
    mc = ctx.config.mission
    A = T_W_B @ ctx.robot.fk(link="A")[:, 3]  # the arm's base (its x, y: the URDF's, 10 cm ahead of B)
    views = ctx.modeller.views
    nearest = [views[i] for i in np.argsort([np.hypot(*(V[:2, 3] - A[:2])) for V in views])[:mc.rescan_views]]
    c = ctx.modeller.object_estimate()
    if c is None:
        return nearest
    az = np.degrees(np.arctan2(A[1] - c[1], A[0] - c[0]))
    ahead = [view_pose_around(c, az, e, d) for d in mc.rescan_distances for e in mc.rescan_elevations_deg]
    return ahead + nearest


def _rescan_view(ctx: MissionContext, T_W_B: np.ndarray):
    """(T_W_E, arm plan) of the correction scan: the first of :func:`_rescan_views` that IK
    reaches from T_W_B with a collision-free plan from the current configuration."""
    with ctx.clock.measure("pick_planning"):
        arm = ctx.arm_planner(T_W_B)
        for T_W_E in _rescan_views(ctx, T_W_B):
            plan = arm.plan_to_pose(T_W_E, q_start=ctx.backend.arm_configuration(), tip="E", seed=ctx.next_seed())
            if plan.success:
                return T_W_E, plan
    return None, None


def _laser_servo(ctx: MissionContext, T_W_B: np.ndarray) -> tuple[np.ndarray | None, str, PickFailure | None]:
    """3.6: scan again and register against the model; (T_corr mapping the planned model onto
    the re-scan, "", None) or (None, why, its class). A registration the modelling loop would not merge (its
    trust verdict, after the loop's retry: :meth:`ObjectModeller.align_scan`) is refused and
    moves nothing: the event "laser servoing" names the :class:`ScanDrop` (docs/mission.md)."""
    mc = ctx.config.mission
    T_W_E, plan = _rescan_view(ctx, T_W_B)
    if T_W_E is None:
        return None, "no correction-scan view reachable", PickFailure.correction_view
    if move_arm(ctx, plan.path, plan.duration, "the correction-scan view") is not ArmStatus.done:
        return None, "trajectory to the correction-scan view aborted", PickFailure.correction_view
    with ctx.clock.measure("simulation"):
        scan = ctx.backend.eye_in_hand_scan(T_W_E)
    ctx.clock.add_motion(scan.duration_s)
    feed_world(ctx, scan, base_stationary=True, manipulator_moving=True, predefined=True)
    with ctx.clock.measure("other"):
        try:
            aligned = ctx.modeller.align_scan(scan.points_W, scan.origins_W, mc.rescan_max_offset,
                                              mc.rescan_max_yaw)
        except ValueError as exc:  # InvalidInputError: nothing of the object in the scan
            return None, f"laser servoing failed: {exc}", PickFailure.laser_servoing
        res, src, tgt = aligned.result, aligned.source, aligned.target
        T = res.T_target_source
        moved = src.points @ T[:3, :3].T + T[:3, 3]
        d, _ = cKDTree(tgt.points).query(moved, distance_upper_bound=mc.rescan_overlap_radius)
        overlap = float(np.mean(np.isfinite(d)))
        reg = ctx.config.registration
        free_share = ctx.modeller.map.free_share(moved, reg.free_margin)
    T_corr = np.linalg.inv(T)
    c = tgt.points.mean(axis=0)
    shift = float(np.linalg.norm(T_corr[:3, :3] @ c + T_corr[:3, 3] - c))
    refused = aligned.refused
    ctx.log.note("laser servoing", converged=bool(res.converged), overlap=round(overlap, 3),
                 free_share=round(free_share, 4), object_shift_cm=round(100 * shift, 2), fitness=float(res.fitness),
                 trust=res.quality.reason.name, retried=aligned.retried,
                 refused=None if refused is None else str(refused))
    if refused is not None:
        # Untrusted even after the retry: the correction is refused (the grasp is not moved by a
        # transform the registration itself does not vouch for); Pick gives this attempt up.
        return None, (f"laser servoing failed: the correction scan's registration is not trusted ({refused}"
                      f"{', after a retry' if aligned.retried else ''}): no correction applied"), PickFailure.laser_servoing
    if overlap < mc.rescan_min_overlap:
        return None, (f"laser servoing failed: only {overlap:.0%} of the re-scan lies on the model "
                      f"(< {mc.rescan_min_overlap:.0%})"), PickFailure.laser_servoing
    if free_share > reg.max_free_share:
        return None, (f"laser servoing failed: {free_share:.1%} of the re-scan lands in space the model saw free "
                      f"(> {reg.max_free_share:.1%}): a wrong alignment"), PickFailure.laser_servoing
    if shift > mc.rescan_max_offset:
        return None, (f"laser servoing failed: correction {100 * shift:.1f} cm beyond the search window",
                      PickFailure.laser_servoing)
    return T_corr, "", None


def _plan_corrected(ctx: MissionContext, T_B: np.ndarray, T_corr: np.ndarray, candidates: list):
    """The first of ``candidates`` (the planned grasp, then the base's other reachable grasps in
    task order) whose corrected G_p / G_f (T_corr applied) has an arm plan from where the base
    stands: (grasp, G1p, G1f, (to_pre, line), "") or (None, None, None, None, why of the first)."""
    first_why = ""
    for g in candidates:
        G1p = correct_grasp_pose(T_corr, g.T_W_Gp)
        G1f = correct_grasp_pose(T_corr, g.T_W_Gf)
        planned, why, _ = _plan_grasp(ctx, T_B, ctx.backend.arm_configuration(), G1p, G1f, g.type)
        if planned is not None:
            return g, G1p, G1f, planned, ""
        first_why = first_why or why
    return None, None, None, None, first_why


def _corrected_base(ctx: MissionContext, B1: np.ndarray, T_corr: np.ndarray, candidates: list):
    """Where the short move after the correction goes: B_1 when its footprint is free in W;
    else, of ``mission.correction_samples`` poses drawn within ``mission.correction_search`` m (and the
    base error's yaw) of B_1 whose footprint is free, the one whose checked rank of the
    corrected ``candidates`` is best (ties: nearest B_1); None when none reaches any. Why: B_1
    is the pose from which the planned arm configuration reaches G_1, but after a correction of
    10 - 25 cm it often lands on a footprint W does not hold free (the table's edge)."""
    if base_pose_free(ctx.world, B1, ctx.config):
        return B1
    mc = ctx.config.mission
    if mc.correction_search <= 0:
        return None
    rng = np.random.default_rng(ctx.next_seed())
    draws = (perturb_planar(B1, rng, mc.correction_search, np.radians(mc.base_error[1]))
             for _ in range(mc.correction_samples))
    poses = [T for T in draws if base_pose_free(ctx.world, T, ctx.config)]
    ctx.log.note("corrected base pose not free", searched=mc.correction_samples, free=len(poses))
    if not poses:
        return None
    corrected = [SimpleNamespace(T_W_Gp=correct_grasp_pose(T_corr, g.T_W_Gp),
                                 T_W_Gf=correct_grasp_pose(T_corr, g.T_W_Gf), type=g.type) for g in candidates]
    ranked = rank_in_preshape(ctx, poses, corrected, None, seed=ctx.next_seed())
    best = max((b for b in ranked if b.rank > 0), default=None,
               key=lambda b: (b.rank, -float(np.hypot(*(b.T_W_B[:2, 3] - B1[:2, 3])))))
    return None if best is None else best.T_W_B


def _attempt(ctx: MissionContext, T_W_B0: np.ndarray, grasp, first: bool, others: list = ()) -> PickOutcome:
    """Navigation to T_W_B0 and loop 3 for ``grasp`` (``others``: the base's other reachable
    grasps, task order, tried corrected when the corrected ``grasp`` has no plan from where the
    base stands); a recoverable failure returns success=False, a terminal one raises
    MissionAbort."""
    nav = navigate(ctx, T_W_B0, grasping=True, bucket="pick_planning", back_to="pick")
    if not nav.arrived:
        return PickOutcome(False, nav.reason, PickFailure.navigation, grasp)
    moves_left = ctx.config.mission.correction_moves
    while True:
        T_B = ctx.backend.base_pose()
        T_corr, why, failure = _laser_servo(ctx, T_B)
        if T_corr is None:
            return PickOutcome(False, why, failure, grasp)
        # The planned grasp G_0 (model frame) corrected onto the object as the re-scan sees it.
        B1 = correct_base_pose(T_corr, T_W_B0, grasp.T_W_Gf)
        l2 = 100.0 * float(np.linalg.norm(correct_grasp_pose(T_corr, grasp.T_W_Gf)[:3, 3] - grasp.T_W_Gf[:3, 3]))
        ctx.log.note("pose corrected", l2_error_cm=round(l2, 2), B1=[round(float(v), 4) for v in B1[:2, 3]])
        # Loop 3 re-plans from where the base stands; when the corrected grasp is out of
        # reach there, the base's other grasps (corrected too) come before a drive to B_1.
        chosen, G1p, G1f, planned, why = _plan_corrected(ctx, T_B, T_corr, [grasp, *others])
        if planned is not None:
            if chosen is not grasp:
                ctx.log.note("grasp reselected after correction",
                             reason=f"the corrected planned grasp: {why}", grasp_type=chosen.type)
                grasp, first = chosen, False
                l2 = 100.0 * float(np.linalg.norm(G1f[:3, 3] - grasp.T_W_Gf[:3, 3]))
            break
        if moves_left == 0:
            return PickOutcome(False, f"unreachable after correction: {why}", PickFailure.unreachable_after_correction,
                               grasp, l2_cm=l2)
        # 3.6: a short move to B_1, from which the planned configuration reaches G_1; then the
        # laser servoing again (the move brings back a small error).
        moves_left -= 1
        with ctx.clock.measure("pick_planning"):
            goal = _corrected_base(ctx, B1, T_corr, [grasp, *others])
        if goal is None:
            return PickOutcome(False, "unreachable after correction: no free base pose near the corrected one reaches "
                               "the corrected grasps", PickFailure.unreachable_after_correction, grasp, l2_cm=l2)
        ctx.log.note("to the corrected base pose", reason=f"corrected grasp not reachable here: {why}",
                     offset_from_B1_m=round(float(np.hypot(*(goal[:2, 3] - B1[:2, 3]))), 3))
        nav = navigate(ctx, goal, grasping=True, bucket="pick_planning", back_to="pick", short=True)
        if not nav.arrived:
            return PickOutcome(False, f"unreachable after correction: corrected base pose not reached ({nav.reason})",
                               PickFailure.unreachable_after_correction, grasp, l2_cm=l2)
    to_pre, line = planned
    if move_arm(ctx, to_pre.path, to_pre.duration, "the pre-grasp pose") is not ArmStatus.done:
        return PickOutcome(False, "trajectory to the pre-grasp pose aborted", PickFailure.pre_grasp_aborted, grasp,
                           l2_cm=l2)
    q_line = np.asarray([ctx.robot.arm_values(q) for q in line.q])
    # From here the object may move (a slip, a push): its place in W is no longer the model's.
    ctx.object_handled = True
    with ctx.clock.measure("simulation"):
        grip = ctx.backend.grasp_and_lift(grasp.type, G1p, G1f, approach_path=q_line)
    ctx.clock.add_motion(grip.duration_s)
    ctx.report["picks"].append({"type": grasp.type, "T_W_B0": T_W_B0.tolist(), "T_W_B1": B1.tolist(),
                                "T_W_G0": grasp.T_W_Gf.tolist(), "T_W_G1": G1f.tolist(), "l2_cm": l2,
                                "lift_m": grip.lift_m, "failure": grip.failure,
                                "object": grip.details.get("object"),
                                "others_push_m": grip.details.get("others_push_m"),
                                "object_moved_m": grip.details.get("object_moved_m")})
    ctx.log.note("grasp and lift", grasp_type=grasp.type, success=grip.success, lift_m=round(grip.lift_m, 4),
                 failure=grip.failure)
    if grip.collision:
        ctx.collisions += 1
        raise MissionAbort(f"the hand disturbed the scene ({grip.failure}) on the {grasp.type} grasp", collision=True,
                           grip=grip.failure)
    if not grip.success:
        # The hand put the object down and backed out to G_p: the grasp and base are disabled
        # and modelling goes on (figure 2.5 loop 2); the next Pick's laser servoing finds the
        # object where it now lies.
        return PickOutcome(False, f"the {grasp.type} grasp did not lift the object ({grip.failure}); "
                           "the hand put it down and backed out", PickFailure.not_lifted, grasp, grip=grip.failure,
                           l2_cm=l2, lift_m=grip.lift_m)
    return PickOutcome(True, "object lifted", None, grasp, reselected=not first, l2_cm=l2, lift_m=grip.lift_m)


def at_base_order(ctx: MissionContext, grasps: list, reachable) -> list[int]:
    """The indices ``reachable`` (into ``grasps``, Pick's order) in the order a base tries them:
    Pick's order, except that grasps of a bare two-contact type (no palm, two fingers: the SDH's
    two_finger) come after the others that base reaches. Why: on four-view models of the short
    library objects the top six of each type lifted in MuJoCo fingertip 47 of 62, two_finger 35
    of 75 (it misses balls: two pads and no thumb), but two_finger reaches where the others do
    not (the tuna can, the banana): so it is kept in the ranking and tried where it is the only
    one (docs/mission.md, 2026-12-25)."""
    gripper = ctx.planner.gripper
    bare = {t: gripper.type(t).contact_count < 3 for t in {grasps[i].type for i in reachable}}
    return sorted(reachable, key=lambda i: (bare[grasps[i].type], i))


def pick(ctx: MissionContext, reselected: bool) -> PickOutcome:
    """One Pick attempt on ``ctx.grasps``; ``reselected``: an earlier attempt failed."""
    mc = ctx.config.mission
    grasps = ctx.grasps[:mc.max_grasps]
    if not grasps:
        return PickOutcome(False, "no usable grasp", PickFailure.no_grasp)
    centre = np.mean([g.T_W_Gf[:3, 3] for g in grasps], axis=0)
    with ctx.clock.measure("base_planning"):
        bases, stats = sample_grasp_base_poses(centre, world=ctx.world, seed=ctx.next_seed(), config=ctx.config)
    bases = [b for b in bases if not ctx.base_disabled(b)]
    ctx.log.note("grasping base poses", sampled=stats.sampled, not_free=stats.not_free, usable=len(bases))
    if not bases:
        return PickOutcome(False, "no free grasping base pose", PickFailure.no_free_base)
    with ctx.clock.measure("pick_planning"):
        sampler = ReservoirSampler(seed=ctx.next_seed(), config=ctx.config)
        # Checked ranking: a base is ranked for the grasps whose arm states along G_p -> G_f are
        # free, so that the ones whose hand meets the table do not crowd out the rest.
        ranked = rank_in_preshape(ctx, bases, grasps, sampler, seed=ctx.next_seed())
    ranked = [r for r in ranked if r.rank > 0]
    ctx.log.note("base poses ranked", reaching=len(ranked),
                 best_rank=ranked[0].rank if ranked else 0,
                 best_reservoir_rank=ranked[0].reservoir_rank if ranked else None)
    first = not reselected
    home = np.asarray(ctx.config.robot.home, float)
    for cand in ranked[:mc.base_candidates]:
        # The base's reachable grasps in Pick's order, bare pinches last (at_base_order); the
        # first with a collision-free arm plan (RRT-Connect to G_p against W, then the straight
        # line) is the one to execute.
        grasp, why = None, "no reachable grasp"
        tried = at_base_order(ctx, grasps, cand.reachable)[:ctx.config.mission.grasps_per_base]
        for gi in tried:
            planned, why, blocked_by = _plan_grasp(ctx, cand.T_W_B, home, grasps[gi].T_W_Gp, grasps[gi].T_W_Gf,
                                                   grasps[gi].type)
            if planned is not None:
                grasp = grasps[gi]
                break
            if blocked_by is StateCheck.obstacle_collision:
                # The hand at G_p or on its line meets the table top: the same from every base,
                # so the grasp makes room in the ranked list for the next ones.
                ctx.disable(grasps[gi], None)
            first = False
        if grasp is None:
            ctx.log.note("base pose rejected", reason=why)
            ctx.disable(None, cand.T_W_B)
            first = False
            continue
        others = [grasps[gi] for gi in tried if grasps[gi] is not grasp]
        out = _attempt(ctx, cand.T_W_B, grasp, first, others)
        if out.success:
            return out
        ctx.disable(out.grasp if out.grasp is not None else grasp, cand.T_W_B)
        fold_arm(ctx, "pick_planning")
        return out
    return PickOutcome(False, "no ranked base pose has a collision-free plan to its grasp", PickFailure.no_ranked_base)
