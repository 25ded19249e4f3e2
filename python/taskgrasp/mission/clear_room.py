"""Clear Room state (thesis 2.5.1, 2.7): initialise the world octree W for navigation.

W starts fully occupied, the notch filters free the robot's footprint and the object box, and
Velodyne turns (with the base standing still and the arm homed, table 2.1 "navigation ended":
the Velodyne feeds W, the eye-in-hand lidar does not) free what they see. The exploration
itself is :func:`taskgrasp.planning.room_map.map_room`, the project's stand-in for the thesis's
scan-the-room behaviour: turns at the mast height and low, over a 1 m grid of floor positions
clear of the furniture. Its motion time is the drive that visits those positions in
nearest-neighbour order from the start and returns (straight lines at the navigation speed
limit), plus one turn of the Velodyne per scan."""

from __future__ import annotations

import numpy as np

from taskgrasp.mapping import lidar_gate
from taskgrasp.mission.context import MissionAbort, MissionContext
from taskgrasp.planning.room_map import map_room, scan_positions

__all__ = ["clear_room", "tour_length"]

#: map_room's grid spacing and clearance (m), and how many turns it takes per position.
SPACING, CLEARANCE, TURNS_PER_POSITION = 1.0, 0.5, 2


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


def clear_room(ctx: MissionContext) -> None:
    """Builds ``ctx.world``. Raises MissionAbort if the truth table lets no lidar map the room."""
    gate = lidar_gate(base_stationary=True, manipulator_moving=False)
    if not gate.enabled("velodyne"):
        raise MissionAbort(f"table 2.1 keeps the Velodyne off ({gate.comment}): the room cannot be mapped")
    with ctx.clock.measure("simulation"):
        world = map_room(ctx.scene, ctx.config, seed=ctx.seed, spacing=SPACING, clearance=CLEARANCE)
    ctx.world = world
    ctx.notch()
    positions = scan_positions(ctx.scene, SPACING, CLEARANCE)
    drive = tour_length(positions, ctx.backend.base_pose()[:2, 3]) / ctx.config.planning.max_speed
    turns = TURNS_PER_POSITION * len(positions) * ctx.config.mission.scan_turn_s
    ctx.clock.add_motion(drive + turns)
    counts = world.counts()
    ctx.log.note("room mapped", lidar="velodyne", gate=gate.comment, positions=len(positions),
                 drive_s=round(drive, 2), occupied_leaves=int(counts.occupied), free_leaves=int(counts.free))
