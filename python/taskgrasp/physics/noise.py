"""Pose error of a grasp (thesis 4.8.1: offsets below 1 cm are harmless). The error is drawn
from a seeded generator: a translation of exactly ``position_m`` along a uniformly random
direction in W and a rotation of exactly ``orientation_deg`` about a uniformly random axis
through the grasp centre; the pre-grasp moves with the final grasp (a calibration or base-pose
error shifts the whole approach line)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from taskgrasp.errors import InvalidInputError

__all__ = ["parse_pose_error", "perturb_grasp"]


def parse_pose_error(pose_error: Sequence[float] | None) -> tuple[float, float]:
    """(position m, orientation deg), both finite and >= 0; None is (0, 0)."""
    if pose_error is None:
        return 0.0, 0.0
    try:
        m, deg = (float(v) for v in pose_error)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(
            f"pose_error must be (position_m, orientation_deg), got {pose_error!r}"
        ) from exc
    # Beyond 1 m the hand is nowhere near the grasp it was to test; beyond 180 deg a rotation
    # repeats.
    if not (math.isfinite(m) and math.isfinite(deg)) or not (0 <= m <= 1.0 and 0 <= deg <= 180.0):
        raise InvalidInputError(
            f"pose_error must be (m in [0, 1], deg in [0, 180]), got {pose_error!r}"
        )
    return m, deg


def _unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def perturb_grasp(
    T_W_Gf: np.ndarray,
    T_W_Gp: np.ndarray,
    pose_error: tuple[float, float],
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """(T_W_Gf', T_W_Gp') with the error applied; unchanged when both magnitudes are 0 (the
    generator is drawn from either way, so a seed gives the same draws with and without)."""
    m, deg = pose_error
    direction, axis = _unit(rng), _unit(rng)
    E = np.eye(4)
    angle = math.radians(deg)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    E[:3, :3] = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
    Gf = np.array(T_W_Gf, dtype=np.float64)
    out_f = np.eye(4)
    out_f[:3, :3] = E[:3, :3] @ Gf[:3, :3]
    out_f[:3, 3] = Gf[:3, 3] + m * direction
    T_Gf_Gp = np.linalg.inv(Gf) @ np.asarray(T_W_Gp, dtype=np.float64)
    return out_f, out_f @ T_Gf_Gp
