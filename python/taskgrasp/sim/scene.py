"""``Scene``: the simulated room, table and objects, with their true poses, and the lidars that
scan it. Frames: W world (the robot's start pose, +x facing the table), O each element's frame.
Lengths in m, angles in deg where a name ends in ``_deg``."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.cloud import PointCloud
from taskgrasp.config import Config, default_config
from taskgrasp.geometry import as_pose, view_pose_around
from taskgrasp.inputs import SAMPLES_MAX, as_count, as_finite, as_seed, as_threads
from taskgrasp.sim.lidar import Scan, hokuyo_params, velodyne_params
from taskgrasp.sim.presets import preset_names, preset_spec
from taskgrasp.sim.scene_yaml import build_core_scene, read_scene_spec

__all__ = ["ElementKind", "Scene", "SceneObject"]

#: What a scene element is (enum.Enum bound from C++; ``.name`` is the spelling in JSON).
ElementKind = _core.ElementKind


@dataclass(frozen=True)
class SceneObject:
    """One element of the scene as plain data: ``T_W_O`` (4, 4), ``dimensions`` (3,) m of the
    bounding box in O, ``kind`` an :class:`ElementKind` (object, table, floor, wall, obstacle),
    ``source`` the library object, mesh file or generator it came from."""

    id: int
    name: str
    kind: ElementKind
    source: str
    T_W_O: np.ndarray
    dimensions: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "name": self.name,
            "kind": self.kind.name,
            "source": self.source,
            "T_W_O": self.T_W_O.tolist(),
            "dimensions": [float(v) for v in self.dimensions],
        }


class Scene:
    """A simulated world. Build one with :meth:`preset` or :meth:`from_yaml`, or from parts
    with the ``_core`` scene builders; then scan it with :meth:`scan` (wrist Hokuyo sweep) or
    :meth:`velodyne_scan`, and read its ground truth (:attr:`objects`, :meth:`sample_surface`).
    """

    def __init__(self, core: _core.Scene, config: Config | None = None,
                 convex_parts: dict[str, list[_core.TriangleMesh]] | None = None) -> None:
        self._core = core
        self._config = config or default_config()
        self._caster: _core.RayCaster | None = None
        #: Convex decomposition given by the user per element name (physics uses it).
        self.convex_parts: dict[str, list[_core.TriangleMesh]] = dict(convex_parts or {})

    # -- construction ---------------------------------------------------------------------
    @staticmethod
    def preset_names() -> list[str]:
        """Names accepted by :meth:`preset`."""
        return preset_names()

    @classmethod
    def from_spec(cls, spec: Mapping[str, Any], config: Config | None = None,
                  base_dir: Path | None = None) -> "Scene":
        """A scene from a dict of the YAML schema (docs/scenes.md); relative mesh paths are
        relative to ``base_dir``. Raises as :meth:`from_yaml`."""
        cfg = config or default_config()
        core, convex = build_core_scene(spec, base_dir=base_dir, config=cfg)
        return cls(core, cfg, convex)

    @classmethod
    def preset(cls, name: str, config: Config | None = None) -> "Scene":
        """A preset scene: every library object alone on the table (by its name), plus
        ``tin_can_lying``, ``tin_can_drill`` and ``cluttered_room``. Raises UnknownNameError."""
        return cls.from_spec(preset_spec(name), config)

    @classmethod
    def from_yaml(cls, path: str | Path, config: Config | None = None) -> "Scene":
        """A scene described by a YAML file (schema in docs/scenes.md). Raises FileIOError,
        MalformedFileError, UnknownNameError or InvalidInputError naming what is wrong."""
        spec, base_dir = read_scene_spec(path)
        return cls.from_spec(spec, config, base_dir)

    @classmethod
    def load(cls, name_or_path: str | Path, config: Config | None = None) -> "Scene":
        """A preset name or a YAML path (what every ``--scene`` option accepts)."""
        s = str(name_or_path)
        # A path (a separator, a YAML suffix, or anything there) is read as a file, so that a
        # directory, FIFO or device is reported as what it is, not as an unknown preset.
        if s.endswith((".yaml", ".yml")) or "/" in s or os.path.lexists(s):
            return cls.from_yaml(s, config=config)
        return cls.preset(s, config=config)

    # -- ground truth ---------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self._core.name

    @property
    def core(self) -> _core.Scene:
        """The C++ scene (for the core's algorithms)."""
        return self._core

    def _element(self, e: _core.SceneElement) -> SceneObject:
        return SceneObject(e.id, e.name, e.kind, e.source, np.asarray(e.T_W_O),
                           np.asarray(e.dimensions))

    @property
    def elements(self) -> list[SceneObject]:
        """Every element (objects, table, floor, walls, obstacles)."""
        return [self._element(e) for e in self._core.elements]

    @property
    def objects(self) -> list[SceneObject]:
        """The objects of interest (kind ``object``)."""
        return [self._element(self._core.element(i)) for i in self._core.object_ids()]

    def element(self, name: str) -> SceneObject:
        """Element by name; raises UnknownNameError listing the names."""
        return self._element(self._core.element_by_name(name))

    @property
    def table_plane(self) -> np.ndarray:
        """(n_x, n_y, n_z, d) of the table top, n . p + d = 0 in W."""
        return np.asarray(self._core.table_plane)

    @property
    def table_height(self) -> float:
        return float(-self.table_plane[3])

    @property
    def object_region(self) -> tuple[np.ndarray, np.ndarray]:
        """Box O around the objects: (T_W_O (4, 4) at its centre, size (3,) m)."""
        r = self._core.object_region
        return np.asarray(r.T_W_B), np.asarray(r.size)

    def move_objects(self, poses: Mapping[str, ArrayLike]) -> None:
        """Put the named objects (kind ``object``) at new true poses T_W_O (4, 4), in W: what a
        physics step that moved them (a dropped object, a push) leaves behind. The scene is
        rebuilt with every element's parts, ids, table plane and object region as before, so
        the lidars and contact probes see the objects where they now are. Raises
        UnknownNameError for a name the scene lacks, InvalidInputError for an element that is
        not an object or a pose that is not a rigid transform; on an error nothing moves."""
        kinds = {e.name: e.kind for e in self._core.elements}
        new = {}
        for name, T in poses.items():
            if name not in kinds:
                raise _core.UnknownNameError(f"no element '{name}' in scene '{self.name}' "
                                             f"(elements: {', '.join(kinds)})")
            if kinds[name] is not ElementKind.object:
                raise _core.InvalidInputError(f"'{name}' is a {kinds[name].name}, not an object: only objects move")
            new[name] = as_pose(T, f"pose of '{name}'")
        core = _core.Scene(self._core.name)
        for e in self._core.elements:
            core.add_element(e.name, e.kind, new.get(e.name, np.asarray(e.T_W_O)), list(e.parts), e.source)
        if self._core.has_table():
            core.set_table_plane(self._core.table_plane)
        if self._core.has_object_region():
            core.set_object_region(self._core.object_region)
        self._core, self._caster = core, None

    def sample_surface(self, count: int, seed: int = 0, names: Sequence[str] | None = None
                       ) -> tuple[PointCloud, np.ndarray]:
        """``count`` points uniformly on the true surfaces of the objects (or the named
        elements), in W with true outward normals, and the element id of each point."""
        ids = [] if names is None else [self._core.element_by_name(n).id for n in names]
        n = as_count(count, "sample_surface count", 1, SAMPLES_MAX, "240 MB of points")
        cloud, element_ids = self._core.sample_surface(n, as_seed(seed), ids)
        return PointCloud._from_core(cloud), np.asarray(element_ids, dtype=np.int64)

    def to_dict(self) -> dict[str, Any]:
        """What ``taskgrasp scenes --json`` prints for this scene."""
        T, size = self.object_region
        return {
            "name": self.name,
            "objects": [o.to_dict() for o in self.objects],
            "obstacles": [o.to_dict() for o in self.elements if o.kind is ElementKind.obstacle],
            "table_plane": [float(v) for v in self.table_plane],
            "object_region": {"T_W_O": T.tolist(), "size": [float(v) for v in size]},
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    def export_meshes(self, path: str | Path) -> None:
        """Write every element's true mesh in W to a PLY/OBJ/STL file (by extension)."""
        import open3d  # deferred on purpose: a slow import (seconds) that only mesh export needs

        mesh, _ = self._core.merged_mesh_W()
        o3d = open3d.geometry.TriangleMesh(  # np.array: Open3D needs writeable copies
            open3d.utility.Vector3dVector(np.array(mesh.vertices, dtype=np.float64)),
            open3d.utility.Vector3iVector(np.array(mesh.triangles, dtype=np.int32)),
        )
        o3d.compute_triangle_normals()
        try:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _core.FileIOError(f"cannot create the folder of '{path}': {exc}") from exc
        if not open3d.io.write_triangle_mesh(str(path), o3d):
            raise _core.FileIOError(f"could not write the scene meshes to '{path}'")

    # -- sensing ----------------------------------------------------------------------------
    @property
    def ray_caster(self) -> _core.RayCaster:
        """The Embree ray caster over the scene (built once, on first use)."""
        if self._caster is None:
            self._caster = _core.RayCaster(self._core)
        return self._caster

    def view_pose(self, azimuth_deg: float, elevation_deg: float, distance_m: float) -> np.ndarray:
        """T_W_E of a sensor at (azimuth, elevation, distance) around the object region's
        centre, looking at it (frame of thesis 3.3)."""
        T, _ = self.object_region
        return view_pose_around(T[:3, 3], azimuth_deg, elevation_deg, distance_m)

    def scan(self, view: Sequence[float] | None = None, T_W_E: ArrayLike | None = None,
             seed: int = 0, threads: int | None = None) -> Scan:
        """One wrist-Hokuyo sweep from the pose ``T_W_E`` or from ``view`` = (azimuth deg,
        elevation deg, distance m) around the object region (default ``scan.view``)."""
        if T_W_E is not None and view is not None:
            raise _core.InvalidInputError("give either view or T_W_E, not both")
        if T_W_E is None:
            az, el, dist = self._config.scan.view if view is None else _view(view)
            T_W_E = self.view_pose(az, el, dist)
        pose = as_pose(T_W_E, "T_W_E")
        return Scan._from_core(_core.hokuyo_sweep(
            self.ray_caster, pose, hokuyo_params(self._config.sensors.hokuyo), as_seed(seed), self._threads(threads)))

    def velodyne_scan(self, T_W_V: ArrayLike, seed: int = 0, threads: int | None = None) -> Scan:
        """One full Velodyne turn from the sensor pose T_W_V (x forward, z up)."""
        pose = as_pose(T_W_V, "T_W_V")
        return Scan._from_core(_core.velodyne_scan(
            self.ray_caster, pose, velodyne_params(self._config.sensors.velodyne), as_seed(seed), self._threads(threads)))

    def _threads(self, threads: int | None) -> int:
        return self._config.threads if threads is None else as_threads(threads)

    def __repr__(self) -> str:
        return f"Scene({self.name!r}, {len(self.objects)} objects, {len(self.elements)} elements)"


def _view(view: Sequence[float]) -> tuple[float, float, float]:
    """(azimuth deg, elevation deg in [-90, 90], distance in [0.05, 10] m: the wrist Hokuyo sees
    0.02 - 5.6 m, and a view from inside the object or from another room sees nothing of it)."""
    try:
        az, el, dist = view
    except (TypeError, ValueError) as exc:
        raise _core.InvalidInputError(
            f"view must be (azimuth_deg, elevation_deg, distance_m), got {view!r}") from exc
    return (as_finite(az, "view azimuth_deg", -3600, 3600), as_finite(el, "view elevation_deg", -90, 90),
            as_finite(dist, "view distance_m", 0.05, 10.0))
