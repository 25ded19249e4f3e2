"""Scenes described as data (YAML files or dicts): room, table, objects (library objects or
the user's own OBJ/STL/PLY meshes with pose, scale and optional convex parts) and box
obstacles. The schema is documented in docs/scenes.md. This module builds the C++ scene and the
convex parts; :class:`taskgrasp.sim.scene.Scene` wraps them (the dependency goes one way)."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from taskgrasp import _core
from taskgrasp.config import Config, default_config
from taskgrasp.files import check_readable, load_yaml
from taskgrasp.geometry import pose_from_xyz_rpy
from taskgrasp.sim.placement import MAX_ELEMENTS, check_placement

__all__ = ["build_core_scene", "read_scene_spec", "load_mesh_file"]

_TOP_KEYS = {"name", "room", "table", "objects", "obstacles", "object_region"}
_OBJECT_KEYS = {"name", "library", "mesh", "scale", "xy", "z", "rpy_deg", "yaw_deg", "convex_parts"}
_MESH_SUFFIXES = (".obj", ".stl", ".ply")


def _bad(where: str, msg: str) -> _core.InvalidInputError:
    return _core.InvalidInputError(f"scene {where}: {msg}")


def _vec(value: Any, n: int, where: str) -> np.ndarray:
    if not isinstance(value, (list, tuple, np.ndarray)) or any(
            isinstance(v, (bool, np.bool_, str, bytes)) for v in np.ravel(np.asarray(value, dtype=object))):
        raise _bad(where, f"expected {n} numbers, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise _bad(where, f"expected {n} numbers, got {value!r}") from exc
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise _bad(where, f"expected {n} finite numbers, got {value!r}")
    return arr


def _float(value: Any, where: str) -> float:
    if isinstance(value, bool):
        raise _bad(where, f"expected a number, got {value!r}")
    try:
        out = float(value)
    except (TypeError, ValueError) as exc:
        raise _bad(where, f"expected a number, got {value!r}") from exc
    if not math.isfinite(out):
        raise _bad(where, f"expected a finite number, got {value!r}")
    return out


def _check_keys(d: Mapping[str, Any], allowed: set[str], where: str) -> None:
    unknown = set(d) - allowed
    if unknown:
        raise _bad(where, f"unknown keys {sorted(unknown)}; accepted: {sorted(allowed)}")


def load_mesh_file(path: Path, scale: np.ndarray) -> _core.TriangleMesh:
    """A triangle mesh from an OBJ, STL or PLY file (through Open3D), scaled per axis.

    Faces are re-oriented outward when the mesh is closed and its volume comes out negative.
    Raises FileIOError (missing file), MalformedFileError (no triangles or unreadable),
    InvalidInputError (unsupported extension).
    """
    import open3d  # deferred on purpose: a slow import (seconds) that only mesh files need

    if path.suffix.lower() not in _MESH_SUFFIXES:
        if os.path.lexists(path):
            check_readable(path, "mesh")  # a directory or device there is said to be one, whatever its name
        raise _core.InvalidInputError(f"mesh '{path}': extension not supported; accepted: {_MESH_SUFFIXES}")
    check_readable(path, "mesh")
    if path.suffix.lower() == ".ply":
        _core.check_ply_header(str(path))  # its counts against its size, before RPly allocates them
    # Open3D's readers (RPly for PLY) print their own warnings on a bad file; the typed error
    # below says it in one line instead.
    with open3d.utility.VerbosityContextManager(open3d.utility.VerbosityLevel.Error):
        mesh = open3d.io.read_triangle_mesh(str(path))
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    triangles = np.asarray(mesh.triangles, dtype=np.int32)
    if len(triangles) == 0 or len(vertices) < 3:
        raise _core.MalformedFileError(f"mesh '{path}' has no triangles (not a valid {path.suffix} mesh)")
    core = _core.TriangleMesh(vertices, triangles).scaled(scale)
    if core.is_watertight() and core.volume() < 0:
        core = _core.TriangleMesh(np.asarray(core.vertices), np.asarray(core.triangles)[:, ::-1].copy())
    return core


#: A room's sides (m): the robot (0.9 m long) must turn in it, and the world octree W of a
#: larger room (10 cm leaves) is more than a mission maps.
ROOM_SIDE = (1.0, 100.0)
WALL_HEIGHT = (0.5, 20.0)
#: The object region O's sides (m): it boxes the objects on a table (thesis 0.7 x 0.7 x 0.5 m);
#: the object map M over a larger box at 8 mm cells is more memory than a model needs.
REGION_SIDE = (0.05, 5.0)


def _room(scene: _core.Scene, spec: Mapping[str, Any]) -> None:
    _check_keys(spec, {"center_xy", "size", "wall_height", "wall_thickness", "floor_thickness"}, "room")
    r = _core.RoomSpec()
    r.center_xy = _vec(spec["center_xy"], 2, "room.center_xy")
    r.size = _vec(spec["size"], 2, "room.size")
    if not np.all((r.size >= ROOM_SIDE[0]) & (r.size <= ROOM_SIDE[1])):
        raise _bad("room.size", f"each side must be {ROOM_SIDE[0]:g} - {ROOM_SIDE[1]:g} m, got {spec['size']!r}")
    r.wall_height = _float(spec["wall_height"], "room.wall_height")
    if not WALL_HEIGHT[0] <= r.wall_height <= WALL_HEIGHT[1]:
        raise _bad("room.wall_height", f"must be {WALL_HEIGHT[0]:g} - {WALL_HEIGHT[1]:g} m, got {r.wall_height:g}")
    r.wall_thickness = _float(spec["wall_thickness"], "room.wall_thickness")
    r.floor_thickness = _float(spec["floor_thickness"], "room.floor_thickness")
    _core.add_room(scene, r)


def _table(scene: _core.Scene, spec: Mapping[str, Any]) -> None:
    _check_keys(spec, {"center_xy", "yaw_deg", "size", "height", "top_thickness", "leg_width"}, "table")
    t = _core.TableSpec()
    t.center_xy = _vec(spec["center_xy"], 2, "table.center_xy")
    t.yaw = math.radians(_float(spec["yaw_deg"], "table.yaw_deg"))
    t.top_size = _vec(spec["size"], 2, "table.size")
    t.height = _float(spec["height"], "table.height")
    t.top_thickness = _float(spec["top_thickness"], "table.top_thickness")
    t.leg_width = _float(spec["leg_width"], "table.leg_width")
    _core.add_table(scene, t)


def _rotation(obj: Mapping[str, Any], where: str) -> np.ndarray:
    if "rpy_deg" in obj and "yaw_deg" in obj:
        raise _bad(where, "give rpy_deg or yaw_deg, not both")
    rpy = np.zeros(3)
    if "rpy_deg" in obj:
        rpy = np.radians(_vec(obj["rpy_deg"], 3, where + ".rpy_deg"))
    elif "yaw_deg" in obj:
        rpy[2] = math.radians(_float(obj["yaw_deg"], where + ".yaw_deg"))
    return pose_from_xyz_rpy(np.zeros(3), rpy)[:3, :3]


def _object(scene: _core.Scene, obj: Mapping[str, Any], index: int, base_dir: Path | None,
            convex: dict[str, list[_core.TriangleMesh]], default_xy: np.ndarray, resting: set[str]) -> None:
    where = f"objects[{index}]"
    if not isinstance(obj, Mapping):
        raise _bad(where, f"expected a mapping, got {obj!r}")
    _check_keys(obj, _OBJECT_KEYS, where)
    if ("library" in obj) == ("mesh" in obj):
        raise _bad(where, "give exactly one of 'library' (a library object name) or 'mesh' (a file)")
    xy = _vec(obj.get("xy", default_xy), 2, where + ".xy")
    R = _rotation(obj, where)
    if "library" in obj:
        if "scale" in obj or "convex_parts" in obj:
            raise _bad(where, "'scale' and 'convex_parts' apply to 'mesh' objects only")
        if not isinstance(obj["library"], str):
            raise _bad(where + ".library", f"must be a library object name (one of "
                                           f"{', '.join(_core.library_object_names())}), got "
                                           f"{'null' if obj['library'] is None else repr(obj['library'])}")
        model = _core.make_library_object(obj["library"])
        parts, source = list(model.parts), model.name
        name = str(obj.get("name", model.name))
    else:
        scale_value = obj.get("scale", 1.0)
        scale = np.full(3, _float(scale_value, where + ".scale")) if np.isscalar(scale_value) else _vec(scale_value, 3, where + ".scale")
        if not np.all(scale > 0):
            raise _bad(where, f"scale must be > 0, got {scale_value!r}")
        root = base_dir or Path.cwd()
        if not isinstance(obj["mesh"], str) or not obj["mesh"]:
            raise _bad(where + ".mesh", f"must be the path of an OBJ, STL or PLY file, got {obj['mesh']!r}")
        mesh_path = root / obj["mesh"]  # not resolved: a symbolic-link loop is reported as such
        parts, source = [load_mesh_file(mesh_path, scale)], str(mesh_path)
        name = str(obj.get("name", mesh_path.stem))
        if "convex_parts" in obj:
            files = obj["convex_parts"]
            if not isinstance(files, list) or not files:
                raise _bad(where, "convex_parts must be a non-empty list of mesh files")
            convex[name] = [load_mesh_file(root / str(f), scale) for f in files]
    if "z" in obj:
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = (xy[0], xy[1], _float(obj["z"], where + ".z"))
    else:
        if not scene.has_table():
            raise _bad(where, "needs 'z' when the scene has no table to rest on")
        T = np.asarray(_core.resting_pose(parts, R, xy, -scene.table_plane[3]))
        resting.add(name)
    if any(e.name == name for e in scene.elements):
        raise _bad(where, f"a second element named '{name}'; give each object its own 'name'")
    scene.add_element(name, _core.ElementKind.object, T, parts, source)


def build_core_scene(spec: Mapping[str, Any], base_dir: Path | None = None, config: Config | None = None
                     ) -> tuple[_core.Scene, dict[str, list[_core.TriangleMesh]]]:
    """The C++ scene of a dict of the YAML schema, and the convex parts given per element name;
    room and table default to ``scene.*`` of the config, unless given as ``null`` (no room / no
    table)."""
    cfg = config or default_config()
    if not isinstance(spec, Mapping):
        raise _core.MalformedFileError(f"a scene must be a mapping, got {type(spec).__name__}")
    _check_keys(spec, _TOP_KEYS, "(top level)")
    defaults = cfg.scene.yaml()
    name = spec.get("name", "scene")
    if not isinstance(name, str) or not name:
        raise _bad("name", f"must be a non-empty string, got {name!r}")
    scene = _core.Scene(name)
    try:
        room = spec.get("room", {})
        if room is not None:
            if not isinstance(room, Mapping):
                raise _bad("room", f"expected a mapping or null, got {room!r}")
            room = {**defaults["room"], **room}
            _room(scene, room)
        table = spec.get("table", {})
        if table is not None:
            if not isinstance(table, Mapping):
                raise _bad("table", f"expected a mapping or null, got {table!r}")
            table = {**defaults["table"], **table}
            _table(scene, table)
        objects = spec.get("objects") or []
        if not isinstance(objects, list) or not objects:
            raise _bad("objects", "a scene needs a non-empty list of objects")
        if len(objects) > MAX_ELEMENTS:
            raise _core.ResourceLimitError(f"scene objects: at most {MAX_ELEMENTS}, got {len(objects)}")
        convex: dict[str, list[_core.TriangleMesh]] = {}
        default_xy = np.asarray(defaults["object_xy"], dtype=float)
        resting: set[str] = set()
        for i, obj in enumerate(objects):
            _object(scene, obj, i, base_dir, convex, default_xy, resting)
        obstacles = spec.get("obstacles") or []
        if not isinstance(obstacles, list) or len(obstacles) > MAX_ELEMENTS:
            raise _bad("obstacles", f"expected a list of at most {MAX_ELEMENTS} obstacles, got {obstacles!r:.80}")
        for i, obs in enumerate(obstacles):
            where = f"obstacles[{i}]"
            if not isinstance(obs, Mapping):
                raise _bad(where, f"expected a mapping, got {obs!r}")
            _check_keys(obs, {"name", "size", "xy", "yaw_deg"}, where)
            _core.add_box_obstacle(scene, str(obs.get("name", f"obstacle_{i}")),
                                   _vec(obs["size"], 3, where + ".size"), _vec(obs["xy"], 2, where + ".xy"),
                                   math.radians(_float(obs.get("yaw_deg", 0.0), where + ".yaw_deg")))
        check_placement(scene, room, table, resting)
        region = spec.get("object_region") or {}
        _check_keys(region, {"size", "center"}, "object_region")
        size = _vec(region.get("size", defaults["object_region"]), 3, "object_region.size")
        if not np.all((size >= REGION_SIDE[0]) & (size <= REGION_SIDE[1])):
            raise _bad("object_region.size", f"each side must be {REGION_SIDE[0]:g} - {REGION_SIDE[1]:g} m (the box O "
                                             f"around table-top objects), got {size.tolist()}")
        if "center" in region:
            T = np.eye(4)
            T[:3, 3] = _vec(region["center"], 3, "object_region.center")
            if room is not None and np.any(np.abs(T[:2, 3] - np.asarray(room["center_xy"], float))
                                           > np.asarray(room["size"], float) / 2):
                raise _bad("object_region.center", f"{T[:3, 3].tolist()} lies outside the room")
            scene.set_object_region(_core.OrientedBox(T, size))
        else:
            _core.set_default_object_region(scene, size, 0.0)
    except KeyError as exc:
        raise _bad("(spec)", f"missing key {exc}") from exc
    except (TypeError, ValueError) as exc:
        if isinstance(exc, _core.TaskgraspError):
            raise
        raise _bad("(spec)", str(exc)) from exc
    return scene, convex


def read_scene_spec(path: str | Path) -> tuple[dict[str, Any], Path]:
    """The spec of a scene YAML file (named after the file unless it names itself) and the
    folder that its relative mesh paths are relative to."""
    spec = load_yaml(path, "scene file")
    p = Path(path)
    if not isinstance(spec, Mapping):
        raise _core.MalformedFileError(f"scene file '{p}' must hold a mapping (name, objects, ...)")
    return {"name": p.stem, **spec}, p.parent
