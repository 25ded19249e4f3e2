"""Success-rate statistics of a set of trials."""

from __future__ import annotations

import math

from taskgrasp.errors import InvalidInputError

__all__ = ["wilson_interval"]


def wilson_interval(
    successes: int, trials: int, z: float = 1.959963984540054
) -> tuple[float, float]:
    """Wilson score interval (lo, hi) of a success rate; z = 1.96 is the 95 % interval. With no
    trials the interval is (0, 1): nothing is known."""
    if trials < 0 or successes < 0 or successes > trials:
        raise InvalidInputError(f"need 0 <= successes <= trials, got {successes} of {trials}")
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    denom = 1 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denom
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)
