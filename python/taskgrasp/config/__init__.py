"""Typed configuration (docs/config.md): ``defaults.yaml``, the one place for parameter values,
described by the schema of :mod:`~taskgrasp.config.sections`, :mod:`~taskgrasp.config.physics` and
:mod:`~taskgrasp.config.mission`; ``load_config`` overlays a user's file and validates it once.
Sections read like the YAML (``cfg.planning.arm.time_limit``, ``_deg`` keys in rad without the
suffix: ``cfg.sensors.hokuyo.fov``); ``section.to_core()`` fills its C++ parameter struct."""

from __future__ import annotations

import math

from collections.abc import Mapping
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

import yaml
from pydantic import Field, model_validator

from taskgrasp.config.localisation import Localisation, Sick
from taskgrasp.config.mission import ClearRoom, Fault, Mission, SimRobot, Task
from taskgrasp.config.physics import Physics
from taskgrasp.config.schema import Section, merge, validate
from taskgrasp.config.sections import (Grasp, Nbv, ObjectMap, Perception, Planning, Registration,
                                       RobotSection, Scan, SceneDefaults, Sensors, WorldOctree)
from taskgrasp.errors import InvalidInputError, MalformedFileError
from taskgrasp.files import load_yaml

__all__ = ["Config", "Section", "Grasp", "Registration", "Mission", "ClearRoom", "SimRobot", "Physics",
           "Task", "Fault", "Localisation", "Sick", "load_config", "default_config", "raw_defaults"]


class Config(Section):
    """Every parameter of taskgrasp, one attribute per section of defaults.yaml."""
    threads: Annotated[int, Field(ge=0, le=4096)]   # 0: TASKGRASP_THREADS or all cores
    sensors: Sensors
    perception: Perception
    registration: Registration
    scene: SceneDefaults
    scan: Scan
    world_octree: WorldOctree
    grasp: Grasp
    object_map: ObjectMap
    nbv: Nbv
    robot: RobotSection
    planning: Planning
    physics: Physics
    mission: Mission
    sim_robot: SimRobot
    localisation: Localisation

    @model_validator(mode="after")
    def _mission_grasp(self) -> "Config":
        self.mission_grasp()  # validated with the rest (its own typed error), not at the first plan
        return self

    def mission_grasp(self, short: bool = False) -> Grasp:
        """The grasp section with the mission's overrides (``mission.grasp``) applied; ``short``:
        for a model lower than ``mission.short_height``, with ``mission.short_pitch_deg`` added
        to its search's pitches (docs/mission.md "Short objects")."""
        g = self.grasp.overridden(self.mission.grasp, "mission.grasp")
        if not short or not self.mission.short_pitch_deg:
            return g  # type: ignore[return-value]
        pitches = {round(math.degrees(p), 9) for p in g.pitch} | set(self.mission.short_pitch_deg)
        return g.overridden({"search": {"pitch_deg": {"values": sorted(pitches, reverse=True)}}},
                            "mission.short_pitch_deg")  # type: ignore[return-value]

    def replace(self, **sections: Any) -> "Config":
        """A copy with whole sections (or ``threads``) replaced."""
        return self.model_copy(update=sections)


def raw_defaults() -> dict[str, Any]:
    """The parsed ``defaults.yaml`` as a plain nested dict (a fresh copy)."""
    return yaml.safe_load(resources.files(__name__).joinpath("defaults.yaml").read_text(encoding="utf-8"))


def _read(path: str | Path) -> Any:
    """A user's YAML file, or FileIOError / MalformedFileError that say what is wrong
    (taskgrasp.files: safe_load, UTF-8, nesting and size bounded, keys given twice refused)."""
    return load_yaml(path, "config")


#: mappings a user may add keys to: mission.grasp sets any key of the grasp section (checked
#: when the mission's grasp section is validated); physics.hand.types shapes the hand for a
#: grasp type of the user's own
_OPEN = ("mission.grasp.", "physics.hand.types.")


def load_config(path: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> Config:
    """Defaults, overlaid by the YAML file ``path`` (if given) and then by ``overrides``.

    Raises FileIOError for a missing file, MalformedFileError for a file that is not a YAML
    mapping, InvalidInputError (UnknownNameError for an unknown name) for an unknown key or a
    value of the wrong type or range, naming the key and the file."""
    merged, source = raw_defaults(), "overrides" if overrides else "defaults.yaml"
    try:
        if path is not None:
            source, user = str(path), _read(path)
            if user is not None and not isinstance(user, Mapping):
                raise MalformedFileError(f"config '{path}' must be a YAML mapping")
            merged = merge(merged, user or {}, open_paths=_OPEN)
        return validate(Config, merge(merged, overrides or {}, open_paths=_OPEN))
    except InvalidInputError as exc:
        if isinstance(exc, MalformedFileError) or str(exc).startswith("config '"):
            raise
        raise type(exc)(f"config '{source}': {exc}") from None


@cache
def default_config() -> Config:
    """The defaults, parsed once."""
    return load_config()
