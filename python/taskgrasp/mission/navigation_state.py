"""Navigation state (thesis 2.5.4): fold the arm over the footprint, accept the goal only if
the footprint and the volume above it are free in W, plan the drive on W's costmap and drive;
when the base stands still again with the arm homed, a Velodyne turn localises the base against
W (:mod:`taskgrasp.mission.localise`: the believed pose is corrected first) and then updates W
(table 2.1, "navigation ended"). Poses (4, 4) T_W_B in W; s."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskgrasp.backend import ArmStatus, BaseStatus
from taskgrasp.localisation import LeafCentroids
from taskgrasp.mapping import lidar_gate
from taskgrasp.mission.context import MissionAbort, MissionContext
from taskgrasp.mission.localise import localise_stop
from taskgrasp.planning import Navigator, base_pose_free

__all__ = ["NavOutcome", "fold_arm", "navigate", "move_arm", "feed_world"]


@dataclass(frozen=True)
class NavOutcome:
    """``arrived`` or not; ``reason`` why not (goal not free, no path, blocked)."""

    arrived: bool
    reason: str
    duration_s: float = 0.0


def feed_world(ctx: MissionContext, scan, base_stationary: bool, manipulator_moving: bool,
               predefined: bool = False) -> None:
    """Inserts a backend scan into W if table 2.1 lets its lidar update W in this motion state,
    then re-applies the notch filters; a scan without returns is logged and changes nothing."""
    gate = lidar_gate(base_stationary, manipulator_moving, predefined)
    T_B = ctx.backend.base_pose()
    if len(scan.points_W) == 0:
        # No returns (a lidar fault, or nothing in range): no ray to insert; W stays as it was.
        ctx.log.note("world update", lidar=scan.lidar, gate=gate.comment, inserted=False, rays=0,
                     reason="the scan had no returns")
        return
    with ctx.clock.measure("other"):
        st = ctx.world.insert_scan(scan.origins_W, scan.points_W, ignore_boxes=[ctx.world.base_box(T_B)],
                                   lidar=scan.lidar, gate=gate)
        ctx.notch()
        if not st.gated_off:  # the returns W took, for the localisation's map (sub-leaf positions)
            if ctx.leaf_centroids is None:
                ctx.leaf_centroids = LeafCentroids(ctx.world.resolution)
            ctx.leaf_centroids.add(scan.points_W)
    ctx.log.note("world update", lidar=scan.lidar, gate=gate.comment, inserted=not st.gated_off,
                 rays=int(st.rays))


def move_arm(ctx: MissionContext, path: np.ndarray, duration_s: float, what: str) -> ArmStatus:
    """Executes an arm path on the backend; a collision ends the mission. Returns the move's
    status (done or aborted)."""
    with ctx.clock.measure("simulation"):
        res = ctx.backend.execute_arm(path, duration_s)
    ctx.clock.add_motion(res.duration_s)
    if res.status is ArmStatus.collision:
        ctx.collisions += 1
        ctx.log.note("arm collision", motion=what, contact=res.contact)
        raise MissionAbort(f"the arm touched {res.contact} while moving to {what}", collision=True)
    if res.status is ArmStatus.aborted:
        ctx.log.note("arm trajectory aborted", motion=what, message=res.message)
    return res.status


def fold_arm(ctx: MissionContext, bucket: str) -> bool:
    """Plans and executes the arm's way home (``robot.home``); False when no plan is found."""
    q = ctx.backend.arm_configuration()
    home = np.asarray(ctx.config.robot.home, float)
    if np.max(np.abs(q - home)) < 1e-6:
        return True
    with ctx.clock.measure(bucket):
        plan = ctx.arm_planner(ctx.backend.base_pose()).plan(q, home, seed=ctx.next_seed())
    if not plan.success:
        ctx.log.note("fold failed", status=plan.status.name, message=plan.message)
        return False
    move_arm(ctx, plan.path, plan.duration, "home")
    return True


def navigate(ctx: MissionContext, goal: np.ndarray, grasping: bool, bucket: str, back_to: str,
             short: bool = False) -> NavOutcome:
    """Navigation state: from the current base pose to ``goal``; ``grasping`` uses the slower
    limits of 3.7.1, ``short`` marks the move to a corrected base pose (3.6). ``bucket`` books
    the fold's arm planning; the log returns to ``back_to``."""
    ctx.log.transition("navigation", f"base goal ({goal[0, 3]:.2f}, {goal[1, 3]:.2f}) m from {back_to}")
    if not fold_arm(ctx, bucket):
        return _done(ctx, back_to, NavOutcome(False, "the arm cannot fold"))
    with ctx.clock.measure("base_planning"):
        free = base_pose_free(ctx.world, goal, ctx.config)
        path = Navigator(ctx.world, ctx.config).plan(ctx.backend.base_pose(), goal, grasping=grasping) if free else None
    if not free:
        return _done(ctx, back_to, NavOutcome(False, "goal rejected: footprint or the volume above not free in W"))
    if not path.success:
        return _done(ctx, back_to, NavOutcome(False, f"no drive to the goal: {path.status.name}"))
    ctx.localised = None  # the stop's localisation says nothing about where the drive ends
    with ctx.clock.measure("simulation"):
        res = ctx.backend.move_base(path.waypoints, path.duration, grasping=grasping, short=short)
    ctx.clock.add_motion(res.duration_s)
    if res.status is BaseStatus.collision:
        ctx.collisions += 1
        ctx.log.note("base collision", contact=res.contact, goal=[round(float(v), 3) for v in goal[:2, 3]])
        raise MissionAbort(f"the base touched {res.contact} while driving", collision=True)
    if not res.arrived:
        return _done(ctx, back_to, NavOutcome(False, f"navigation blocked: {res.message}"))
    if res.contact is not None:
        ctx.drive_contacts += 1
        ctx.log.note("drive contact", contact=res.contact, goal=[round(float(v), 3) for v in goal[:2, 3]],
                     message=res.message)
    with ctx.clock.measure("simulation"):
        turn = ctx.backend.velodyne_scan()
    ctx.clock.add_motion(turn.duration_s)
    # Localise against W before the turn enters it: inserted from the drive's believed pose, a
    # turn would smear W by the base error; inserted from the corrected pose, it agrees with W.
    turn = localise_stop(ctx, turn)
    feed_world(ctx, turn, base_stationary=True, manipulator_moving=False)
    return _done(ctx, back_to, NavOutcome(True, "arrived", path.duration))


def _done(ctx: MissionContext, back_to: str, out: NavOutcome) -> NavOutcome:
    ctx.log.transition(back_to, "navigation ended: " + out.reason)
    return out
