"""Reading the grasps.json that ``taskgrasp plan`` writes (``{"grasps": [{...}, ...]}``, or a
bare list of grasp entries), for the commands that act on planned grasps (reach, trial).

Every entry is checked here, where the file enters, so that reach and trial refuse the same
entries with the same message: ``type`` a non-empty name; ``T_W_Gf`` and ``T_W_Gp`` rigid 4x4
transforms with positions within MAX_COORD m of W's origin and at most MAX_APPROACH m apart;
``rank``, ``task_rank``, ``correlation`` and ``epsilon`` absent, null or finite numbers; ``object``
absent, null or a non-negative integer.

Grasps planned on a raw sensor cloud (docs/raw_clouds.md) are in the cloud's frame C (the keys
keep their names: W is "the frame of the cloud planned on"); the file then also holds ``frame``
with ``T_cloud_planner``, the planner frame P (z up, origin on the supporting plane) in C, read
by :func:`load_frame_record`. The commands that act in W (reach, trial) read such a file with
:func:`load_grasps_in_world`, which maps its grasps by the cloud's pose T_W_C and refuses the file
when that pose is not given (the grasps would be executed in the wrong frame)."""

from __future__ import annotations

import math
import numbers
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from taskgrasp.errors import InvalidInputError, MalformedFileError, ResourceLimitError, UnknownNameError
from taskgrasp.files import load_json
from taskgrasp.geometry import as_pose

__all__ = ["load_grasps", "load_frame_record", "load_grasps_in_world", "check_grasp", "check_types", "MAX_GRASPS", "MAX_COORD", "MAX_APPROACH"]

#: Grasps a file may hold: the planner writes a few hundred, a fine grid a few thousand.
MAX_GRASPS = 100_000
#: A grasp lies in the room the robot works in; no room is 1 km across (rooms: <= 100 m).
MAX_COORD = 1000.0
#: The pre-grasp G_p stands a hand's approach back from G_f (the SDH's 0.10 m); a gripper's
#: approach distance is at most 0.5 m (gripper.REACH), so 1 m apart is no planned grasp.
MAX_APPROACH = 1.0
_NUMBERS = ("rank", "task_rank", "correlation", "epsilon")


def check_grasp(g: Any, where: str) -> dict[str, Any]:
    """``g`` (a grasp entry) if it passes the module's rules; InvalidInputError naming the key."""
    if not isinstance(g, Mapping):
        raise MalformedFileError(f"{where} must be a grasp object, got {type(g).__name__}")
    for key in ("type", "T_W_Gf", "T_W_Gp"):
        if key not in g:
            raise InvalidInputError(f"{where}: '{key}' is missing (a grasp needs type, T_W_Gf and T_W_Gp)")
    if not isinstance(g["type"], str) or not g["type"]:
        raise InvalidInputError(f"{where}.type must be a grasp-type name, got {g['type']!r}")
    Gf = as_pose(g["T_W_Gf"], f"{where}.T_W_Gf")
    Gp = as_pose(g["T_W_Gp"], f"{where}.T_W_Gp")
    for key, T in (("T_W_Gf", Gf), ("T_W_Gp", Gp)):
        if np.any(np.abs(T[:3, 3]) > MAX_COORD):
            raise InvalidInputError(f"{where}.{key} lies at {T[:3, 3].tolist()} m, more than {MAX_COORD:g} m from "
                                    "W's origin: no room is that large")
    gap = float(np.linalg.norm(Gp[:3, 3] - Gf[:3, 3]))
    if gap > MAX_APPROACH:
        raise InvalidInputError(f"{where}: T_W_Gp is {gap:.3g} m from T_W_Gf; a pre-grasp stands at most "
                                f"{MAX_APPROACH:g} m back (the gripper's approach distance)")
    for key in _NUMBERS:
        v = g.get(key)
        if v is not None and (isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v)):
            raise InvalidInputError(f"{where}.{key} must be a finite number or null, got {v!r}")
    obj = g.get("object")
    if obj is not None and (isinstance(obj, bool) or not isinstance(obj, numbers.Integral) or obj < 0):
        raise InvalidInputError(f"{where}.object must be a non-negative integer or null, got {obj!r}")
    return dict(g)


def load_frame_record(path: str | Path) -> dict[str, Any] | None:
    """The ``frame`` record of a grasps file planned on a raw cloud (None when it has none),
    with ``T_cloud_planner`` checked as a rigid transform (returned as a (4, 4) array). Raises as
    :func:`load_grasps`."""
    doc = load_json(path, "grasps file")
    rec = doc.get("frame") if isinstance(doc, dict) else None
    if rec is None:
        return None
    if not isinstance(rec, dict) or "T_cloud_planner" not in rec:
        raise MalformedFileError(f"grasps file '{path}': 'frame' must be an object with T_cloud_planner")
    out = dict(rec)
    out["T_cloud_planner"] = as_pose(rec["T_cloud_planner"], f"grasps file '{path}': frame.T_cloud_planner")
    return out


def load_grasps(path: str | Path, allow_empty: bool = True) -> list[dict[str, Any]]:
    """The grasp entries of ``path``. Raises FileIOError (not a readable file), MalformedFileError
    (not JSON, or not a list of grasp objects), InvalidInputError for an entry that breaks a rule
    (module docstring) and, unless ``allow_empty``, for an empty list."""
    doc = load_json(path, "grasps file")
    p = Path(path)
    grasps = doc.get("grasps") if isinstance(doc, dict) else doc
    if not isinstance(grasps, list) or not all(isinstance(g, dict) for g in grasps):
        raise MalformedFileError(f"grasps file '{p}' must hold a list 'grasps' of grasp objects "
                                 "(the output of taskgrasp plan)")
    if len(grasps) > MAX_GRASPS:
        raise ResourceLimitError(f"grasps file '{p}' holds {len(grasps)} grasps; at most {MAX_GRASPS} are read")
    if not grasps and not allow_empty:
        raise InvalidInputError(f"grasps file '{p}': the grasp list is empty")
    return [check_grasp(g, f"grasps file '{p}': grasps[{i}]") for i, g in enumerate(grasps)]


def check_types(grasps: list[dict[str, Any]], type_names: list[str], gripper: str, where: str) -> None:
    """UnknownNameError for the first grasp whose type ``gripper`` lacks (every entry, not only
    those a command would use, so that a file is refused or accepted whole)."""
    for i, g in enumerate(grasps):
        if g["type"] not in type_names:
            raise UnknownNameError(f"{where}: grasps[{i}] has type '{g['type']}', which gripper '{gripper}' lacks "
                                   f"(known: {', '.join(type_names)})")


def load_grasps_in_world(path: str | Path, T_W_cloud: Any = None, allow_empty: bool = True) -> list[dict[str, Any]]:
    """The grasp entries of ``path`` with their poses (``T_W_Gf``, ``T_W_Gp``) and ``contacts``
    (k, 3) and ``contact_normals`` in W. A file with a ``frame`` record whose grasps are in the
    planned cloud's frame C (``grasps_in: "cloud"``) needs ``T_W_cloud`` (4, 4), the cloud's pose
    in W (identity for a cloud written in W), and is mapped by it; a file without one is in W
    already and takes no ``T_W_cloud``. Raises as :func:`load_grasps`, and InvalidInputError for a
    cloud-frame file without ``T_W_cloud``, a ``T_W_cloud`` for a file in W, or a non-rigid one."""
    grasps = load_grasps(path, allow_empty=allow_empty)
    rec = load_frame_record(path)
    in_cloud = rec is not None and rec.get("grasps_in", "cloud") == "cloud"
    if not in_cloud:
        if T_W_cloud is not None:
            raise InvalidInputError(f"grasps file '{path}' has no frame record: its grasps are in W already; "
                                    "a cloud pose applies only to grasps planned on a raw cloud")
        return grasps
    if T_W_cloud is None:
        raise InvalidInputError(
            f"grasps file '{path}' holds grasps in the frame of the cloud it was planned on (frame.grasps_in "
            "'cloud'); give that cloud's pose in W (--cloud-pose FILE: a 4x4 T_W_C, raw-scan's --pose-out, or "
            "'world' for a cloud written in W)")
    T = as_pose(T_W_cloud, "T_W_cloud")
    R, t = T[:3, :3], T[:3, 3]
    out = []
    for i, g in enumerate(grasps):
        m = dict(g)
        m["T_W_Gf"] = (T @ np.asarray(g["T_W_Gf"], float)).tolist()
        m["T_W_Gp"] = (T @ np.asarray(g["T_W_Gp"], float)).tolist()
        for key, shift in (("contacts", True), ("contact_normals", False)):
            if g.get(key) is not None:
                v = np.asarray(g[key], float).reshape(-1, 3) @ R.T + (t if shift else 0.0)
                m[key] = v.tolist()
        out.append(check_grasp(m, f"grasps file '{path}': grasps[{i}] in W"))
    return out
