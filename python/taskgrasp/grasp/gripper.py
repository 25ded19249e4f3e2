"""Grippers and grasp types as data (thesis 4.6.4, 4.7.2).

Every grasp type is described in its model frame g: origin at the grasp centre (the robot's
gripper frame G unless ``frame_offset`` says otherwise), +z the approach direction out of the
palm, +y the closing axis of opposed fingers; lengths in m. A ``GripperModel`` is a named set
of grasp types, built from YAML (``from_yaml``), a dict, the presets ``sdh()`` and
``parallel_jaw(...)``, or directly from the dataclasses below.

YAML schema (see ``grippers/sdh.yaml``)::

    name: my_gripper
    types:
      pinch:
        fingers:                      # 2 - 16 contact vectors (a grasp needs two opposing contacts)
          - {start: [x, y, z], direction: [dx, dy, dz], length: d_f, spacing: d_s,
             normal: [nx, ny, nz]}    # normal optional: defaults to direction
        palm: {start: ..., direction: ..., length: ..., spacing: ...}   # optional palm contact
        constraints:                  # boxes of g that must stay free (wrist, palm)
          - {min: [x, y, z], max: [x, y, z]}
        approach_distance: 0.10       # pre-grasp this far back along +z
    # Every start, box corner and frame offset within 0.5 m of the grasp centre, every length
    # 0 - 0.5 m (REACH): a hand of a mobile manipulator fits in a 1 m box.
        frame_offset: {xyz: [0, 0, 0], rpy_deg: [0, 0, 0]}   # T_g_G, optional (4.6.7)
        on_request: false             # true: planned only when asked for by name, not among
                                      # "every type" (default_type_names)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from taskgrasp import _core
from taskgrasp.errors import InvalidInputError, MalformedFileError, UnknownNameError
from taskgrasp.files import load_yaml
from taskgrasp.geometry import as_pose, pose_from_xyz_rpy

__all__ = ["ContactVector", "ConstraintBox", "GraspType", "GripperModel"]


#: Bounds of a gripper description. A hand of a mobile manipulator fits in a 1 m box: every
#: contact start, constraint-box corner and frame offset lies within REACH of the grasp centre,
#: and lengths (d_f, d_s, the approach distance) are at most REACH. Beyond that the planner's
#: voxel grids grow with the box (a +-1000 m box is a grid of 10^15 voxels).
REACH = 0.5
#: Fingers of a type: a grasp needs two opposing contacts at least (a one-finger "lateral" type
#: can never close on an object); more than 16 is no hand.
FINGERS = (2, 16)
#: Grasp types of a gripper and constraint boxes of a type.
MAX_TYPES, MAX_BOXES = 16, 16


def _vec3(value: Any, where: str, bound: float | None = REACH) -> np.ndarray:
    if not isinstance(value, (list, tuple, np.ndarray)) or any(isinstance(v, (bool, str)) for v in value):
        raise InvalidInputError(f"{where} must be three numbers, got {value!r}")
    try:
        arr = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{where} must be three numbers, got {value!r}") from exc
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{where} must be three finite numbers, got {value!r}")
    if bound is not None and np.any(np.abs(arr) > bound):
        raise InvalidInputError(f"{where} must lie within {bound} m of the grasp centre (a hand's size), "
                                f"got {value!r}")
    return arr


def _unit(value: Any, where: str) -> np.ndarray:
    v = _vec3(value, where, bound=None)
    n = float(np.linalg.norm(v))
    if n < 1e-9:
        raise InvalidInputError(f"{where} must be a non-zero direction, got {value!r}")
    return v / n


def _length(d: Mapping[str, Any], key: str, where: str, default: float | None = None) -> float:
    if key not in d:
        if default is None:
            raise InvalidInputError(f"{where}.{key} is required (a length in m)")
        return default
    value = d[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InvalidInputError(f"{where}.{key} must be a finite length in m, got {value!r}")
    if not 0 <= value <= REACH:
        raise InvalidInputError(f"{where}.{key} must be a length in [0, {REACH}] m (a hand's size), got {value!r}")
    return float(value)


def _check_keys(d: Any, allowed: set[str], where: str) -> Mapping[str, Any]:
    if not isinstance(d, Mapping):
        raise InvalidInputError(f"{where} must be a mapping, got {type(d).__name__}")
    unknown = set(d) - allowed
    if unknown:
        raise InvalidInputError(f"{where}: unknown keys {sorted(unknown)}; known: {sorted(allowed)}")
    return d


@dataclass(frozen=True)
class ContactVector:
    """A finger (or palm) contact: open at ``start`` (m, in g), closing along the unit
    ``direction`` over ``length`` (d_f, m); ``spacing`` (d_s, m) behind the start must stay
    free. ``normal`` is the unit direction the pad faces (the object's normal there is its
    opposite); it defaults to ``direction``."""

    start: np.ndarray
    direction: np.ndarray
    length: float = 0.0375
    spacing: float = 0.015
    normal: np.ndarray | None = None

    @classmethod
    def from_dict(cls, d: Any, where: str) -> "ContactVector":
        d = _check_keys(d, {"start", "direction", "normal", "length", "spacing"}, where)
        for key in ("start", "direction"):
            if key not in d:
                raise InvalidInputError(f"{where}.{key} is required")
        direction = _unit(d["direction"], where + ".direction")
        normal = _unit(d["normal"], where + ".normal") if "normal" in d else None
        return cls(
            start=_vec3(d["start"], where + ".start"),
            direction=direction,
            length=_length(d, "length", where, 0.0375),
            spacing=_length(d, "spacing", where, 0.015),
            normal=normal,
        )

    def to_dict(self) -> dict[str, Any]:
        out = {
            "start": [float(v) for v in self.start],
            "direction": [float(v) for v in self.direction],
            "length": self.length,
            "spacing": self.spacing,
        }
        if self.normal is not None:
            out["normal"] = [float(v) for v in self.normal]
        return out

    def _core(self) -> _core.ContactVector:
        c = _core.ContactVector()
        c.start = np.asarray(self.start, float)
        c.direction = np.asarray(self.direction, float)
        c.normal = np.asarray(self.direction if self.normal is None else self.normal, float)
        c.length = float(self.length)
        c.spacing = float(self.spacing)
        return c


@dataclass(frozen=True)
class ConstraintBox:
    """Axis-aligned box of g (corners in m) that the object must not occupy."""

    min: np.ndarray
    max: np.ndarray

    @classmethod
    def from_dict(cls, d: Any, where: str) -> "ConstraintBox":
        d = _check_keys(d, {"min", "max"}, where)
        if "min" not in d or "max" not in d:
            raise InvalidInputError(f"{where} needs min and max corners")
        return cls(min=_vec3(d["min"], where + ".min"), max=_vec3(d["max"], where + ".max"))

    def to_dict(self) -> dict[str, Any]:
        return {"min": [float(v) for v in self.min], "max": [float(v) for v in self.max]}

    def _core(self) -> _core.ConstraintBox:
        b = _core.ConstraintBox()
        b.min = np.asarray(self.min, float)
        b.max = np.asarray(self.max, float)
        return b


@dataclass(frozen=True)
class GraspType:
    """One grasp type: finger contact vectors, an optional palm contact, constraint boxes, the
    pre-grasp ``approach_distance`` (m) and the calibration ``frame_offset`` T_g_G (4x4)."""

    name: str
    fingers: tuple[ContactVector, ...]
    palm: ContactVector | None = None
    constraints: tuple[ConstraintBox, ...] = ()
    approach_distance: float = 0.10
    frame_offset: np.ndarray = field(default_factory=lambda: np.eye(4))
    #: Planned only when a caller names it (the mission's short-object rule names the SDH's
    #: two_finger); a plan of "every type" leaves it out (GripperModel.default_type_names).
    on_request: bool = False

    @property
    def contact_count(self) -> int:
        """Contacts including the palm: the correlation value a candidate must reach."""
        return len(self.fingers) + (1 if self.palm is not None else 0)

    @classmethod
    def from_dict(cls, name: str, d: Any, where: str | None = None) -> "GraspType":
        where = where or f"grasp type '{name}'"
        d = _check_keys(d, {"fingers", "palm", "constraints", "approach_distance", "frame_offset", "on_request"}, where)
        on_request = d.get("on_request", False)
        if not isinstance(on_request, bool):
            raise InvalidInputError(f"{where}.on_request must be true or false, got {on_request!r}")
        fingers = d.get("fingers")
        if not isinstance(fingers, list) or not FINGERS[0] <= len(fingers) <= FINGERS[1]:
            raise InvalidInputError(f"{where}.fingers must be a list of {FINGERS[0]} - {FINGERS[1]} contact vectors "
                                    f"(a grasp needs two opposing contacts), got "
                                    f"{len(fingers) if isinstance(fingers, list) else repr(fingers)}")
        constraints = d.get("constraints", []) or []
        if not isinstance(constraints, list) or len(constraints) > MAX_BOXES:
            raise InvalidInputError(f"{where}.constraints must be a list of at most {MAX_BOXES} boxes")
        offset = np.eye(4)
        if "frame_offset" in d:
            fo = d["frame_offset"]
            if isinstance(fo, Mapping):
                fo = _check_keys(fo, {"xyz", "rpy_deg"}, where + ".frame_offset")
                xyz = _vec3(fo.get("xyz", [0, 0, 0]), where + ".frame_offset.xyz")
                rpy = np.radians(_vec3(fo.get("rpy_deg", [0, 0, 0]), where + ".frame_offset.rpy_deg", bound=None))
                offset = pose_from_xyz_rpy(xyz, rpy)
            else:
                offset = as_pose(fo, where + ".frame_offset")
            if np.any(np.abs(offset[:3, 3]) > REACH):
                raise InvalidInputError(f"{where}.frame_offset must move the frame by at most {REACH} m, got "
                                        f"{offset[:3, 3].tolist()}")
        t = cls(
            name=name,
            fingers=tuple(ContactVector.from_dict(f, f"{where}.fingers[{i}]") for i, f in enumerate(fingers)),
            palm=ContactVector.from_dict(d["palm"], where + ".palm") if d.get("palm") is not None else None,
            constraints=tuple(ConstraintBox.from_dict(b, f"{where}.constraints[{i}]")
                              for i, b in enumerate(constraints)),
            approach_distance=_length(d, "approach_distance", where, 0.10),
            frame_offset=offset,
            on_request=on_request,
        )
        t._core().validate()  # the core's checks (positive lengths, boxes with max > min, ...)
        return t

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "fingers": [f.to_dict() for f in self.fingers],
            "constraints": [b.to_dict() for b in self.constraints],
            "approach_distance": self.approach_distance,
        }
        if self.palm is not None:
            out["palm"] = self.palm.to_dict()
        if not np.allclose(self.frame_offset, np.eye(4)):
            out["frame_offset"] = np.asarray(self.frame_offset).tolist()
        if self.on_request:
            out["on_request"] = True
        return out

    def _core(self) -> _core.GraspType:
        t = _core.GraspType()
        t.name = self.name
        t.fingers = [f._core() for f in self.fingers]
        t.has_palm_contact = self.palm is not None
        if self.palm is not None:
            t.palm = self.palm._core()
        t.constraints = [b._core() for b in self.constraints]
        t.frame_offset = np.asarray(self.frame_offset, float)
        t.approach_distance = float(self.approach_distance)
        return t


@dataclass(frozen=True)
class GripperModel:
    """A named gripper: its grasp types by name."""

    name: str
    types: Mapping[str, GraspType]

    @property
    def type_names(self) -> list[str]:
        """Every type's name, in the file's order."""
        return list(self.types)

    @property
    def default_type_names(self) -> list[str]:
        """The types a plan of "every type" uses: all but those marked ``on_request``."""
        return [n for n, t in self.types.items() if not t.on_request]

    def silhouettes(self) -> dict[str, dict[str, Any]]:
        """What a picture needs to draw each type's open hand in the grasp frame G (m), by type
        name: ``tips`` (k, 3) the fingers' open contact positions, ``palm_z`` where the hand's body
        begins on the approach axis (the top of the type's constraint boxes, the space the body
        keeps free; -0.07 without boxes) and ``half_size`` (2,) the body's half-size in x and y."""
        out: dict[str, dict[str, Any]] = {}
        for name, t in self.types.items():
            T_G_g = np.linalg.inv(t.frame_offset)
            tips = np.array([T_G_g[:3, :3] @ f.start + T_G_g[:3, 3] for f in t.fingers])
            if t.constraints:
                top = max(t.constraints, key=lambda b: b.max[2])
                palm_z, half = float(top.max[2]), 0.5 * (top.max[:2] - top.min[:2])
            else:
                palm_z, half = -0.07, np.maximum(np.abs(tips[:, :2]).max(axis=0), 0.02)
            out[name] = {"tips": tips, "palm_z": palm_z, "half_size": np.asarray(half, float)}
        return out

    def type(self, name: str) -> GraspType:
        """The grasp type ``name``; UnknownNameError lists the known ones."""
        if name not in self.types:
            raise UnknownNameError(f"gripper '{self.name}' has no grasp type '{name}' "
                                   f"(known: {', '.join(self.types)})")
        return self.types[name]

    # Construction -------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: Any, where: str = "gripper") -> "GripperModel":
        d = _check_keys(d, {"name", "types"}, where)
        name = d.get("name")
        if not isinstance(name, str) or not name:
            raise InvalidInputError(f"{where}.name must be a non-empty string")
        types = d.get("types")
        if not isinstance(types, Mapping) or not 1 <= len(types) <= MAX_TYPES:
            raise InvalidInputError(f"{where}.types must map 1 - {MAX_TYPES} grasp-type names to their models")
        return cls(name=name, types={str(k): GraspType.from_dict(str(k), v) for k, v in types.items()})

    @classmethod
    def from_yaml(cls, path: str | Path) -> "GripperModel":
        """Reads a gripper YAML file (schema in this module's docstring).

        Raises FileIOError when the file is missing, MalformedFileError when it is not a YAML
        mapping, InvalidInputError (naming the field) for a wrong or missing value."""
        data = load_yaml(path, "gripper file")
        p = Path(path)
        if not isinstance(data, Mapping):
            raise MalformedFileError(f"gripper file '{p}' must hold a mapping with name and types")
        return cls.from_dict(data, where=f"gripper file '{p}'")

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "types": {k: t.to_dict() for k, t in self.types.items()}}

    def to_yaml(self, path: str | Path) -> None:
        Path(path).write_text(yaml.safe_dump(self.to_dict(), sort_keys=False))

    @classmethod
    def sdh(cls) -> "GripperModel":
        """The Schunk SDH's lateral, tripodal and power types of thesis 4.7.2 (objects 3.5 -
        11 cm wide), from ``grippers/sdh.yaml``."""
        text = resources.files("taskgrasp.grasp").joinpath("grippers/sdh.yaml").read_text()
        return cls.from_dict(yaml.safe_load(text), where="sdh.yaml")

    @classmethod
    def parallel_jaw(
        cls,
        max_opening: float = 0.08,
        min_opening: float = 0.01,
        finger_thickness: float = 0.012,
        finger_length: float = 0.045,
        hand_width: float = 0.20,
        hand_depth: float = 0.07,
        approach_distance: float = 0.10,
        palm_contact: bool = True,
        name: str = "parallel",
    ) -> "GripperModel":
        """A two-finger parallel-jaw gripper (defaults: a Franka-hand-like 8 cm opening) with one
        grasp type, ``pinch``: two opposed pads close from ``max_opening`` to ``min_opening``
        (m), each needing ``finger_thickness`` of free space behind it; the palm contact makes
        the hand face an observed surface within ``finger_length`` of the grasp centre; the hand
        body (``hand_width`` along the closing axis, ``hand_depth`` across) stays free over the
        ``approach_distance``."""
        for key, v in (("max_opening", max_opening), ("min_opening", min_opening),
                       ("finger_thickness", finger_thickness), ("finger_length", finger_length),
                       ("hand_width", hand_width), ("hand_depth", hand_depth)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InvalidInputError(f"parallel_jaw {key} must be a positive length in m, got {v!r}")
        if min_opening >= max_opening:
            raise InvalidInputError("parallel_jaw needs min_opening < max_opening")
        r_open, r_closed = max_opening / 2, min_opening / 2
        travel = r_open - r_closed
        fingers = (
            ContactVector(np.array([0.0, -r_open, 0.0]), np.array([0.0, 1.0, 0.0]), travel, finger_thickness),
            ContactVector(np.array([0.0, r_open, 0.0]), np.array([0.0, -1.0, 0.0]), travel, finger_thickness),
        )
        palm = None
        if palm_contact:
            palm = ContactVector(np.array([0.0, 0.0, -finger_length]), np.array([0.0, 0.0, 1.0]),
                                 finger_length - r_closed, 0.0)
        hand = ConstraintBox(
            np.array([-hand_depth / 2, -hand_width / 2, -finger_length - approach_distance]),
            np.array([hand_depth / 2, hand_width / 2, -finger_length]),
        )
        pinch = GraspType("pinch", fingers, palm, (hand,), approach_distance)
        pinch._core().validate()
        return cls(name=name, types={"pinch": pinch})

    @classmethod
    def named(cls, name_or_path: str | Path) -> "GripperModel":
        """``sdh``, ``parallel`` (default parallel_jaw) or the path of a gripper YAML file."""
        if str(name_or_path) == "sdh":
            return cls.sdh()
        if str(name_or_path) in ("parallel", "parallel_jaw"):
            return cls.parallel_jaw()
        p = Path(name_or_path)
        if p.suffix in (".yaml", ".yml") or p.exists():
            return cls.from_yaml(p)
        raise UnknownNameError(f"unknown gripper '{name_or_path}' (known: sdh, parallel, or a YAML file)")

    def _core(self) -> _core.GripperModel:
        g = _core.GripperModel()
        g.name = self.name
        g.types = [t._core() for t in self.types.values()]
        return g
