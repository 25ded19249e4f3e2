"""The order of grasps after a check of some of them (the physics check on the model's hull:
docs/grasp.md "Physics on the reconstruction"): those that passed, then those not checked, then
those that failed, each part in its given order. One rule for the mission's Pick order, the raw
path's `plan --physics-check` and the experiments."""

from __future__ import annotations

from typing import Sequence

__all__ = ["checked_first"]


def checked_first(flags: Sequence[bool | None]) -> list[int]:
    """Indices of the grasps in their order after a check (``flags`` per grasp: True passed,
    None not checked, False failed): passed, then unchecked, then failed."""
    return ([i for i, f in enumerate(flags) if f is True] + [i for i, f in enumerate(flags) if f is None]
            + [i for i, f in enumerate(flags) if f is False])
