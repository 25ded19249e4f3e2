"""Checks of the plain values that enter the package (seeds, counts, thread counts, finite
numbers), each with its bound and the reason for it, so that the command line and the Python API
refuse the same values with the same typed message (docs/security.md lists the bounds).

A value is an integer only when it is one: ``True``, ``1.5``, ``"3"`` and complex numbers are
refused, not rounded or coerced; NumPy integers are integers."""

from __future__ import annotations

import math
import numbers
from typing import Any

from taskgrasp.errors import InvalidInputError, ResourceLimitError

__all__ = ["SEED_MAX", "THREADS_MAX", "SAMPLES_MAX", "as_seed", "as_count", "as_threads", "as_finite"]

#: Seeds are 32-bit unsigned integers: every seeded engine (NumPy, the C++ std::mt19937_64 and
#: MuJoCo's noise) takes them, and a command that derives seed + k for its k-th run stays far
#: from the 64-bit limit of the bindings.
SEED_MAX = 2**32 - 1
#: More worker threads than this never helps on a machine of today and a typo such as 2**40
#: would otherwise reach the thread pool.
THREADS_MAX = 1024
#: Points asked of a sampler (``Scene.sample_surface``): 10^7 points are 240 MB of float64
#: coordinates, ten times a dense model; more is a mistake, not a request.
SAMPLES_MAX = 10_000_000


def _integer(value: Any, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidInputError(f"{what} must be an integer, got {value!r} ({type(value).__name__})")
    return int(value)


def as_seed(value: Any, what: str = "seed") -> int:
    """``value`` as a seed: an integer in [0, SEED_MAX]."""
    seed = _integer(value, what)
    if not 0 <= seed <= SEED_MAX:
        raise InvalidInputError(f"{what} must be an integer in [0, {SEED_MAX}] (32-bit unsigned), got {seed}")
    return seed


def as_count(value: Any, what: str, lo: int, hi: int, why: str = "") -> int:
    """``value`` as an integer count in [lo, hi]; above ``hi`` a ResourceLimitError (``why`` says
    what the bound protects), below ``lo`` an InvalidInputError."""
    n = _integer(value, what)
    if n < lo:
        raise InvalidInputError(f"{what} must be >= {lo}, got {n}")
    if n > hi:
        raise ResourceLimitError(f"{what} must be <= {hi}{' (' + why + ')' if why else ''}, got {n}")
    return n


def as_threads(value: Any, what: str = "threads") -> int:
    """A worker-thread count: 0 (TASKGRASP_THREADS or every hardware thread) up to THREADS_MAX."""
    return as_count(value, what, 0, THREADS_MAX, "more threads never help")


def as_finite(value: Any, what: str, lo: float = -math.inf, hi: float = math.inf) -> float:
    """A real, finite number in [lo, hi] (not a bool, not complex, not a string)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidInputError(f"{what} must be a real number, got {value!r} ({type(value).__name__})")
    x = float(value)
    if not math.isfinite(x) or not lo <= x <= hi:
        raise InvalidInputError(f"{what} must be a finite number in [{lo:g}, {hi:g}], got {value!r}")
    return x
