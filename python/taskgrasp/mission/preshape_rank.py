"""The checked base-pose ranking with every grasp tested in its own hand: the grasp type's
pre-shape (:meth:`taskgrasp.robot.Robot.preshape`), the posture the hand opens to at G_p and
keeps on the line to G_f, not the posture it has while the arm moves. Grasps whose types share
a pre-shape (the SDH's lateral, fingertip and power: fingers facing the thumb) are ranked in one
call; the rankings of different pre-shapes are summed per base pose, in the C++ ranking's own
order (docs/mission.md "Pre-shape"). Frames and units as in
:func:`taskgrasp.planning.rank_grasp_base_poses`.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from taskgrasp.mission.context import MissionContext
from taskgrasp.planning import RankedBase, ReservoirSampler, rank_grasp_base_poses

__all__ = ["rank_in_preshape"]


def _hand_groups(ctx: MissionContext, grasps: Sequence) -> dict[tuple, list[int]]:
    """Grasp indices per pre-shape (its joint values as the key), in grasp order."""
    groups: dict[tuple, list[int]] = {}
    for i, g in enumerate(grasps):
        key = tuple(sorted((j, round(v, 9)) for j, v in ctx.robot.preshape(g.type).items()))
        groups.setdefault(key, []).append(i)
    return groups


def rank_in_preshape(ctx: MissionContext, bases: Sequence[np.ndarray], grasps: Sequence,
                     sampler: ReservoirSampler | None, seed: int) -> list[RankedBase]:
    """:func:`rank_grasp_base_poses` of ``grasps`` over ``bases`` (T_W_B, W) with collision
    checks (``mission.rank_collision_free``; IK alone when off) in each grasp's pre-shaped hand.
    ``reachable`` indexes ``grasps``; best first (reservoir rank, then rank; ties: earlier base)."""
    checked = ctx.config.mission.rank_collision_free
    merged: dict[int, dict] = {}
    for indices in _hand_groups(ctx, grasps).values():
        hand = grasps[indices[0]].type
        planners = [ctx.arm_planner(b, hand=hand) for b in bases] if checked else None
        part = rank_grasp_base_poses(ctx.robot, bases, [grasps[i] for i in indices], sampler, seed=seed,
                                     config=ctx.config, planners=planners)
        for r in part:
            m = merged.setdefault(r.sample, {"T": r.T_W_B, "rank": 0, "reach": [], "res": None, "clones": []})
            m["rank"] += r.rank
            m["reach"] += [indices[k] for k in r.reachable]
            m["clones"] += list(r.clones_reaching)
            if r.reservoir_rank is not None:
                m["res"] = (m["res"] or 0) + r.reservoir_rank
    out = []
    for sample in sorted(merged):
        m = merged[sample]
        order = np.argsort(m["reach"], kind="stable")
        out.append(RankedBase(sample, m["T"], m["rank"], tuple(int(m["reach"][k]) for k in order), m["res"],
                              tuple(int(m["clones"][k]) for k in order) if m["clones"] else ()))
    with_reservoir = sampler is not None
    out.sort(key=lambda r: ((-(r.reservoir_rank or 0)) if with_reservoir else 0, -r.rank))
    return out
