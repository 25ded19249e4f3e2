"""Preset scenes: every library object alone on the default table (named after the object),
and the YAML scenes shipped in ``taskgrasp/sim/scenes/`` (tin_can_lying, tin_can_drill,
cluttered_room, ...)."""

from __future__ import annotations

from importlib import resources
from typing import Any

import yaml

from taskgrasp import _core

__all__ = ["preset_names", "preset_spec"]


def _shipped() -> dict[str, Any]:
    folder = resources.files("taskgrasp.sim").joinpath("scenes")
    out = {}
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".yaml"):
            out[entry.name[: -len(".yaml")]] = entry
    return out


def preset_names() -> list[str]:
    """Single-object scenes (library order), then the shipped YAML scenes."""
    return list(_core.library_object_names()) + sorted(_shipped())


def preset_spec(name: str) -> dict[str, Any]:
    """The scene spec (YAML schema) of preset ``name``; raises UnknownNameError."""
    if name in _core.library_object_names():
        return {"name": name, "objects": [{"library": name}]}
    shipped = _shipped()
    if name in shipped:
        spec = yaml.safe_load(shipped[name].read_text())
        return {"name": name, **spec}
    raise _core.UnknownNameError(f"unknown scene '{name}'; presets: {', '.join(preset_names())} "
                                 "(or give a path to a scene YAML file)")
