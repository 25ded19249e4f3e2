"""What the ``taskgrasp`` commands share: a parser whose errors are one line, the argument types
with their ranges (a value out of range is refused before any work starts; the bounds are those
of ``taskgrasp.inputs`` and docs/security.md), and writing a command's JSON result."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any, Callable, NoReturn

from taskgrasp.errors import InvalidInputError
from taskgrasp.inputs import SEED_MAX, as_count, as_seed

__all__ = ["OneLineParser", "write_json", "seed_arg", "count_arg", "error_pair_arg", "png_arg", "html_arg",
           "names_arg", "finite_arg"]


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one stderr line and exit status 2, like every
    other error of the command (``--help`` still prints the usage)."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)", file=sys.stderr)
        sys.exit(2)


def _typed(parse: Callable[[str], Any], name: str) -> Callable[[str], Any]:
    """An argparse type from a parser that raises InvalidInputError (argparse reports it)."""
    def convert(text: str) -> Any:
        try:
            return parse(text)
        except InvalidInputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    convert.__name__ = name
    return convert


def _int(text: str, what: str) -> int:
    try:
        return int(text, 10)
    except ValueError:
        raise InvalidInputError(f"{what} takes a whole number, got {text!r}") from None


def seed_arg(text: str) -> int:
    """A seed: 0 .. 2**32 - 1."""
    return _typed(lambda t: as_seed(_int(t, "--seed"), "--seed"), "seed")(text)


def count_arg(lo: int, hi: int, what: str, why: str = "") -> Callable[[str], int]:
    """An integer count in [lo, hi]."""
    return _typed(lambda t: as_count(_int(t, what), what, lo, hi, why), "count")


def finite_arg(what: str, lo: float = -math.inf, hi: float = math.inf) -> Callable[[str], float]:
    """A finite number in [lo, hi]."""
    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            raise InvalidInputError(f"{what} takes a number, got {text!r}") from None
        if not (math.isfinite(x) and lo <= x <= hi):
            raise InvalidInputError(f"{what} must be a finite number in [{lo:g}, {hi:g}], got {text!r}")
        return x
    return _typed(parse, "number")


def error_pair_arg(what: str, max_m: float, max_deg: float) -> Callable[[str], tuple[float, float]]:
    """``M,DEG``: a position error in [0, max_m] m and an angle in [0, max_deg] deg."""
    def parse(text: str) -> tuple[float, float]:
        parts = text.split(",")
        if len(parts) != 2:
            raise InvalidInputError(f"{what} takes M,DEG (two numbers), got {text!r}")
        m = finite_arg(what + " M", 0.0, max_m)(parts[0])
        deg = finite_arg(what + " DEG", 0.0, max_deg)(parts[1])
        return m, deg
    return _typed(parse, "error_pair")


def _suffix_arg(flag: str, suffix: str) -> Callable[[str], Path]:
    """A path for ``flag`` that must end in ``suffix``: the writer's format, whatever else is asked."""
    def parse(text: str) -> Path:
        p = Path(text)
        if p.suffix.lower() != suffix:
            raise argparse.ArgumentTypeError(f"{flag} takes a {suffix} path, got {text!r}")
        return p
    return parse


#: a picture's path (.png) and a 3-D page's (.html)
png_arg, html_arg = _suffix_arg("--png", ".png"), _suffix_arg("--html", ".html")


def names_arg(what: str) -> Callable[[str], list[str]]:
    """A comma-separated list of at least one non-empty name (``""`` is refused: an empty list
    would silently mean every type)."""
    def parse(text: str) -> list[str]:
        names = [t.strip() for t in text.split(",")]
        if not names or any(not n for n in names):
            raise InvalidInputError(f"{what} takes comma-separated names, none empty, got {text!r}")
        return names
    return _typed(parse, "names")


def write_json(path: Path, doc: Any, indent: int | None = 1) -> None:
    """Writes a command's JSON result at ``path`` (callers stage it through ``Outputs``, which
    makes its folder)."""
    path.write_text(json.dumps(doc, indent=indent))


SEED_HELP = f"seed, 0 .. {SEED_MAX} (same seed, same result)"
