"""Enums whose members are their names, for outcomes and reasons that files keep as strings."""

from __future__ import annotations

from enum import Enum

__all__ = ["NameEnum"]


class NameEnum(str, Enum):
    """An enum whose members are their names: equal to them, printed and written to JSON as
    them (``str()`` too, whatever the Python version), so files keep their strings."""

    def __str__(self) -> str:
        return str(self.value)
