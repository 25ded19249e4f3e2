"""Clear Room state (thesis 2.5.1, 2.7): initialise the world octree W for navigation.

W starts fully occupied (unseen space is an obstacle); the notch filters free the robot's
footprint and the object box O. Two ways to fill it (``mission.clear_room.mode``):

- ``survey`` (default; any backend). The thesis's behaviour: from where it stands, the robot
  "actively scans the front of the mobile robot in detail using all available laser scanners"
  with a pre-defined motion of the arm (2.5.1, figure 4.19a-d). Here: a Velodyne turn, then the
  wrist sweeps of ``clear_room.views`` (azimuth and elevation about the base, the sensor's
  height), each reached by IK and an arm plan in W as it stands, and inserted into W (table 2.1:
  base still, arm on a pre-defined motion, so the eye-in-hand lidar feeds W). Then exploration
  stops: while some of the poses Pick will sample around O (the annulus of
  ``planning.grasp_base``) are not free in W, the robot drives to the free pose (facing O,
  ``stop_radius`` from it) that has the most of them within ``sight`` m, and surveys again;
  at most ``stops`` drives. Every motion goes through the backend: the drives end with the base
  error, and the scans are inserted where the robot believes it is.
  Before the first motion, the box ``clearance`` m around the footprint (``[ahead, sides and
  behind]``) is freed once: the operator's promise that the robot was set down with that much
  room, without which no arm motion is possible (the hand reaches past the footprint) -- the
  thesis's robot, too, "cannot move until free space is detected".
- ``tour`` (simulation only): :func:`taskgrasp.planning.room_map.map_room`, Velodyne turns at
  the mast height and at 0.45 m over a 1 m grid of the room's floor clear of the furniture,
  read from the scene's truth. The project's earlier stand-in, kept for comparison
  (docs/mission.md): it sees more of the floor than the robot's own sensors can.
"""

from __future__ import annotations

import math

import numpy as np

from taskgrasp.config import ClearRoom
from taskgrasp.geometry import view_pose_around
from taskgrasp.mapping import WorldOctree, lidar_gate
from taskgrasp.backend import ArmStatus
from taskgrasp.mission.context import MissionAbort, MissionContext
from taskgrasp.mission.navigation_state import feed_world, fold_arm, move_arm, navigate
from taskgrasp.planning import base_pose_free, sample_grasp_base_poses
from taskgrasp.planning.room_map import map_room, scan_positions

__all__ = ["clear_room", "tour_length", "survey_views", "ring_open", "exploration_stop"]



def tour_length(positions: list[np.ndarray], start: np.ndarray) -> float:
    """Length (m) of the nearest-neighbour tour from ``start`` over ``positions`` and back."""
    todo = [np.asarray(p, float) for p in positions]
    here = np.asarray(start, float)
    total = 0.0
    while todo:
        k = int(np.argmin([np.hypot(*(p - here)) for p in todo]))
        total += float(np.hypot(*(todo[k] - here)))
        here = todo.pop(k)
    return total + float(np.hypot(*(here - start)))


def _roll(angle: float) -> np.ndarray:
    """Rotation (4, 4) by ``angle`` rad about x (the sensor's view axis)."""
    c, s = math.cos(angle), math.sin(angle)
    R = np.eye(4)
    R[1:3, 1:3] = [[c, -s], [s, c]]
    return R


def _sensor_poses(cr: ClearRoom, azimuth: float, elevation: float, height: float):
    """Candidate T_B_E (B frame) for a view looking along (azimuth, elevation) rad from a
    sensor ``height`` m above the floor, in the order tried: ``clear_room.eye_forward`` x
    ``eye_lateral`` positions in front of the arm's shoulder, each with the fan's
    ``eye_rolls_deg``."""
    look = np.array([math.cos(elevation) * math.cos(azimuth), math.cos(elevation) * math.sin(azimuth),
                     math.sin(elevation)])
    for x in cr.eye_forward:
        for y in cr.eye_lateral:
            eye = np.array([x, y, height])
            # view_pose_around puts the sensor at (az, el, 1 m) from the point it looks at.
            base = view_pose_around(eye + look, math.degrees(azimuth) + 180.0, -math.degrees(elevation), 1.0)
            for r in cr.eye_rolls:
                yield base @ _roll(r)


def survey_views(ctx: MissionContext, views) -> int:
    """The pre-defined wrist sweeps ``views`` ((azimuth deg, elevation deg, height m) about the
    base, as written in ``mission.clear_room.views`` or ``stop_views``) from where the base stands.
    For each view: the first sensor pose with an IK solution and an arm plan from home in W as
    it stands, executed and scanned through the backend and inserted into W, then the same path
    back home. Going back the way it came is the pre-defined part: the scan may have marked
    leaves next to the arm occupied, after which no new plan would start. Returns how many
    views were scanned (a view without a pose is logged and skipped)."""
    gate = lidar_gate(base_stationary=True, manipulator_moving=True, movement_predefined=True)
    if not gate.enabled("eye_in_hand"):
        raise MissionAbort(f"table 2.1 keeps the eye-in-hand lidar off during the survey ({gate.comment})")
    if not fold_arm(ctx, "clear_room_planning"):
        ctx.log.note("survey skipped", reason="the arm cannot fold")
        return 0
    ik = ctx.robot.ik_solver("E")
    home = np.asarray(ctx.config.robot.home, float)
    seed = ctx.robot.configuration()
    seed[np.asarray(ctx.robot.arm_indices)] = home
    scanned = 0
    cr = ctx.config.mission.clear_room
    for az_deg, el_deg, h in views:
        az, el = math.radians(az_deg), math.radians(el_deg)
        T_B = ctx.backend.base_pose()
        found = None
        with ctx.clock.measure("clear_room_planning"):
            solved, status = 0, "no IK solution"
            for T_B_E in _sensor_poses(cr, az, el, h):
                # A fixed IK seed: the survey's arm poses are the same whatever the mission's seed.
                r = ik.solve(T_B_E, seed, 7, cr.ik_attempts)
                if not r.success:
                    continue
                solved += 1
                plan = ctx.arm_planner(T_B).plan(home, ctx.robot.arm_values(r.q), seed=ctx.next_seed())
                if plan.success:
                    found = (T_B_E, plan)
                    break
                status = plan.status.name
        view = [round(az_deg, 1), round(el_deg, 1), round(h, 2)]
        if found is None:
            ctx.log.note("survey view skipped", view=view, ik_solutions=solved, reason=f"no arm plan in W ({status})")
            continue
        T_B_E, plan = found
        path = np.asarray(plan.path, float)
        if move_arm(ctx, path, plan.duration, f"survey view {view}") is ArmStatus.done:
            with ctx.clock.measure("simulation"):
                scan = ctx.backend.eye_in_hand_scan(T_B @ T_B_E)
            ctx.clock.add_motion(scan.duration_s)
            feed_world(ctx, scan, base_stationary=True, manipulator_moving=True, predefined=True)
            scanned += 1
        # Back along the executed part of the path (all of it unless the move was aborted).
        q = ctx.backend.arm_configuration()
        k = int(np.argmin(np.max(np.abs(path - q), axis=1)))
        back = np.vstack([q, path[:k + 1][::-1]])
        move_arm(ctx, back, plan.duration * (k + 1) / max(1, len(path)), "home (survey)")
    return scanned


def _ring(ctx: MissionContext) -> list[np.ndarray]:
    """The base poses Pick samples around O (planning.grasp_base, no world): what the
    exploration tries to make free."""
    T_O, _ = ctx.object_region
    ring, _ = sample_grasp_base_poses(T_O[:3, 3], world=None, seed=ctx.seed + 11, config=ctx.config)
    return ring


def ring_open(world: WorldOctree, ring: list[np.ndarray], config) -> np.ndarray:
    """(N,) bool: which ``ring`` poses are not yet free in ``world``."""
    return np.array([not base_pose_free(world, b, config) for b in ring], bool)


def exploration_stop(world: WorldOctree, ring: list[np.ndarray], candidates: list[np.ndarray],
                     visited: list[np.ndarray], sight: float, config,
                     open_: np.ndarray | None = None) -> list[tuple[int, int]]:
    """Candidate stops (T_W_B poses) ranked for exploration: those free in ``world`` and at
    least ``clear_room.stop_spacing`` m from every ``visited`` (x, y), by the number of ``ring`` poses not yet
    free within ``sight`` m (best first; ties: the earlier candidate). ``open_``: those ring
    poses, if already known (:func:`ring_open`). Returns [(count, index)] with count > 0 only."""
    ring_xy = np.array([b[:2, 3] for b in ring]).reshape(-1, 2)
    open_ = ring_open(world, ring, config) if open_ is None else np.asarray(open_, bool)
    if not open_.any():
        return []
    todo = ring_xy[open_]
    out = []
    for i, c in enumerate(candidates):
        xy = c[:2, 3]
        if any(np.hypot(*(xy - v)) < config.mission.clear_room.stop_spacing for v in visited):
            continue
        n = int(np.sum(np.hypot(*(todo - xy).T) < sight))
        if n > 0 and base_pose_free(world, c, config):
            out.append((n, i))
    out.sort(key=lambda t: (-t[0], t[1]))
    return out


def _velodyne_gate():
    """Table 2.1 for a Velodyne turn with the base still and the arm homed; MissionAbort if it
    keeps the Velodyne off (the room could not be mapped)."""
    gate = lidar_gate(base_stationary=True, manipulator_moving=False)
    if not gate.enabled("velodyne"):
        raise MissionAbort(f"table 2.1 keeps the Velodyne off ({gate.comment}): the room cannot be mapped")
    return gate


def _survey(ctx: MissionContext) -> None:
    cr = ctx.config.mission.clear_room
    T_B = ctx.backend.base_pose()
    world = WorldOctree.from_config(ctx.config)
    # The operator's clearance around the start footprint (module docstring), freed once: the
    # scans that follow may mark it occupied again.
    (cx, cy, _), (sx, sy, sz) = ctx.config.world_octree.footprint_box()
    ahead, side = cr.clearance
    lo = np.array([cx - sx / 2 - side, cy - sy / 2 - side])
    hi = np.array([cx + sx / 2 + ahead, cy + sy / 2 + side])
    T = np.eye(4)
    T[:2, 3] = (lo + hi) / 2
    T[2, 3] = sz / 2
    world.free_box(T_B @ T, [hi[0] - lo[0], hi[1] - lo[1], sz])
    ctx.world = world
    ctx.notch()
    _velodyne_gate()
    with ctx.clock.measure("simulation"):
        turn = ctx.backend.velodyne_scan()
    ctx.clock.add_motion(turn.duration_s)
    feed_world(ctx, turn, base_stationary=True, manipulator_moving=False)
    scanned = survey_views(ctx, cr.views)
    ring = _ring(ctx)
    open_ = ring_open(ctx.world, ring, ctx.config)
    shares = [1.0 - float(open_.mean())]
    visited = [T_B[:2, 3].copy()]
    stops = 0
    T_O, _ = ctx.object_region
    for _ in range(cr.stops):
        with ctx.clock.measure("clear_room_planning"):
            cands, _ = sample_grasp_base_poses(T_O[:3, 3], world=None, seed=ctx.next_seed(), config=ctx.config,
                                               samples=cr.stop_samples, radii=cr.stop_radius)
            ranked = exploration_stop(ctx.world, ring, cands, visited, cr.sight, ctx.config, open_=open_)
        if not ranked:
            break
        arrived = None
        for n, i in ranked[:3]:
            nav = navigate(ctx, cands[i], grasping=False, bucket="clear_room_planning", back_to="clear_room")
            if nav.arrived:
                arrived = (n, i)
                break
        if arrived is None:
            ctx.log.note("exploration stopped", reason="no drive reached the best stops")
            break
        stops += 1
        visited.append(cands[arrived[1]][:2, 3].copy())
        ctx.report.setdefault("survey_stops", []).append(ctx.backend.base_pose().tolist())
        ctx.log.note("exploration stop", xy=[round(float(v), 2) for v in visited[-1]], open_poses=arrived[0])
        scanned += survey_views(ctx, cr.stop_views)
        open_ = ring_open(ctx.world, ring, ctx.config)
        shares.append(1.0 - float(open_.mean()))
    counts = ctx.world.counts()
    ctx.log.note("room mapped", mode="survey", lidar="velodyne + eye_in_hand", views=scanned, stops=stops,
                 ring_free=[round(s, 3) for s in shares], occupied_leaves=int(counts.occupied),
                 free_leaves=int(counts.free))


def _tour(ctx: MissionContext) -> None:
    if ctx.scene is None:
        raise MissionAbort("mission.clear_room.mode 'tour' reads the simulated scene; this mission has none "
                           "(use 'survey')")
    gate = _velodyne_gate()
    cr = ctx.config.mission.clear_room
    with ctx.clock.measure("simulation"):
        world = map_room(ctx.scene, ctx.config, seed=ctx.seed, spacing=cr.tour_spacing, clearance=cr.tour_clearance)
    ctx.world = world
    ctx.notch()
    positions = scan_positions(ctx.scene, cr.tour_spacing, cr.tour_clearance)
    drive = tour_length(positions, ctx.backend.base_pose()[:2, 3]) / ctx.config.planning.navigation.max_speed
    turns = cr.tour_turns * len(positions) * ctx.config.mission.scan_turn_s
    ctx.clock.add_motion(drive + turns)
    counts = world.counts()
    ctx.log.note("room mapped", mode="tour", lidar="velodyne", gate=gate.comment, positions=len(positions),
                 drive_s=round(drive, 2), occupied_leaves=int(counts.occupied), free_leaves=int(counts.free))


def clear_room(ctx: MissionContext) -> None:
    """Builds ``ctx.world`` (module docstring). Raises MissionAbort if the truth table lets no
    lidar map the room, or ``tour`` is asked for without a simulated scene."""
    if ctx.config.mission.clear_room.mode == "tour":
        _tour(ctx)
    else:
        _survey(ctx)
