"""Typed configuration loaded from ``defaults.yaml`` (the one place for parameters).

Angles are given in degrees in the YAML file and exposed in radians here, as the C++ core
expects. ``load_config(path)`` overlays a user file on the defaults.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import yaml

from taskgrasp.config.mission import MissionConfig
from taskgrasp.config.physics import PhysicsConfig, _bool
from taskgrasp.errors import FileIOError, InvalidInputError, MalformedFileError

__all__ = [
    "Config",
    "HokuyoConfig",
    "VelodyneConfig",
    "PerceptionConfig",
    "TableSegmentationConfig",
    "GraspConfig",
    "ObjectMapConfig",
    "NbvConfig",
    "RegistrationConfig",
    "WorldOctreeConfig",
    "RobotConfig",
    "IkConfig",
    "PlanningConfig",
    "PhysicsConfig",
    "MissionConfig",
    "load_config",
    "default_config",
    "raw_defaults",
]


def raw_defaults() -> dict[str, Any]:
    """The parsed ``defaults.yaml`` as a plain nested dict (a fresh copy)."""
    text = resources.files("taskgrasp.config").joinpath("defaults.yaml").read_text()
    return yaml.safe_load(text)


def _merge(base: dict[str, Any], override: Mapping[str, Any], path: str = "", strict: bool = True) -> dict[str, Any]:
    """``base`` overlaid by ``override``; ``strict``: a key ``base`` lacks is an error."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        where = f"{path}{key}"
        if key not in out:
            if strict:
                raise InvalidInputError(f"unknown configuration key '{where}'; known: {sorted(out)}")
            out[key] = copy.deepcopy(value)
        elif isinstance(out[key], dict) and (strict or isinstance(value, Mapping)):
            if not isinstance(value, Mapping):
                raise InvalidInputError(f"configuration key '{where}' must be a mapping")
            out[key] = _merge(out[key], value, where + ".", strict)
        else:
            out[key] = value  # (not strict: a value replaces a mapping, as {values: [...]} a range)
    return out


def _merge_user(base: dict[str, Any], user: Mapping[str, Any]) -> dict[str, Any]:
    """:func:`_merge` of a user's settings, except that ``mission.grasp`` (overrides of the
    ``grasp`` section for the mission's planner) may set any key of the ``grasp`` section, not
    only those defaults.yaml already overrides there; its keys are checked against ``grasp``."""
    mission = user.get("mission")
    if not (isinstance(mission, Mapping) and "grasp" in mission):
        return _merge(base, user)
    grasp = mission["grasp"]
    if not isinstance(grasp, Mapping):
        raise InvalidInputError("configuration key 'mission.grasp' must be a mapping")
    rest = dict(user)
    rest["mission"] = {k: v for k, v in mission.items() if k != "grasp"}
    out = _merge(base, rest)
    _merge(out["grasp"], grasp, "mission.grasp.")  # only the key check
    out["mission"]["grasp"] = _merge(out["mission"]["grasp"], grasp, "mission.grasp.", strict=False)
    return out


def _num(d: Mapping[str, Any], key: str, where: str, positive: bool = False) -> float:
    value = d[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InvalidInputError(f"{where}.{key} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise InvalidInputError(f"{where}.{key} must be > 0, got {value!r}")
    return float(value)


def _int(d: Mapping[str, Any], key: str, where: str, minimum: int = 0) -> int:
    value = d[key]
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise InvalidInputError(f"{where}.{key} must be an integer >= {minimum}, got {value!r}")
    return value


@dataclass(frozen=True)
class RangeConfig:
    """Range window (m), Gaussian range noise sigma (m) and grazing cut-off (rad)."""

    min_range: float
    max_range: float
    range_sigma: float
    max_incidence: float

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], where: str) -> "RangeConfig":
        return cls(
            min_range=_num(d, "min_range", where),
            max_range=_num(d, "max_range", where, positive=True),
            range_sigma=_num(d, "range_sigma", where),
            max_incidence=math.radians(_num(d, "max_incidence_deg", where, positive=True)),
        )


@dataclass(frozen=True)
class HokuyoConfig:
    """Wrist lidar: beams over ``fov`` (rad), swept by ``sweep`` (rad) in ``sweep_step`` steps."""

    beams: int
    fov: float
    sweep: float
    sweep_step: float
    scan_rate_hz: float
    range: RangeConfig

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "HokuyoConfig":
        w = "sensors.hokuyo"
        return cls(
            beams=_int(d, "beams", w, 2),
            fov=math.radians(_num(d, "fov_deg", w, positive=True)),
            sweep=math.radians(_num(d, "sweep_deg", w)),
            sweep_step=math.radians(_num(d, "sweep_step_deg", w, positive=True)),
            scan_rate_hz=_num(d, "scan_rate_hz", w, positive=True),
            range=RangeConfig.from_dict(d, w),
        )


@dataclass(frozen=True)
class VelodyneConfig:
    """Mast lidar: ``lasers`` between the elevations (rad), ``azimuth_steps`` a turn."""

    lasers: int
    min_elevation: float
    max_elevation: float
    azimuth_steps: int
    mast_height: float
    range: RangeConfig

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "VelodyneConfig":
        w = "sensors.velodyne"
        return cls(
            lasers=_int(d, "lasers", w, 1),
            min_elevation=math.radians(_num(d, "min_elevation_deg", w)),
            max_elevation=math.radians(_num(d, "max_elevation_deg", w)),
            azimuth_steps=_int(d, "azimuth_steps", w, 1),
            mast_height=_num(d, "mast_height", w, positive=True),
            range=RangeConfig.from_dict(d, w),
        )


@dataclass(frozen=True)
class TableSegmentationConfig:
    """RANSAC table plane: inlier distance (m), iterations, max tilt from +z (rad)."""

    distance_threshold: float
    max_iterations: int
    max_tilt: float


@dataclass(frozen=True)
class PerceptionConfig:
    """Normal estimation, downsampling and outlier removal (appendix B)."""

    normals_k: int
    voxel_leaf: float
    outlier_k: int
    outlier_std: float
    table: TableSegmentationConfig

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "PerceptionConfig":
        w = "perception"
        t = d["table"]
        return cls(
            normals_k=_int(d, "normals_k", w, 3),
            voxel_leaf=_num(d, "voxel_leaf", w, positive=True),
            outlier_k=_int(d, "outlier_k", w, 1),
            outlier_std=_num(d, "outlier_std", w, positive=True),
            table=TableSegmentationConfig(
                distance_threshold=_num(t, "distance_threshold", w + ".table", positive=True),
                max_iterations=_int(t, "max_iterations", w + ".table", 1),
                max_tilt=math.radians(_num(t, "max_tilt_deg", w + ".table")),
            ),
        )


def _tolerance(d: Mapping[str, Any], bin_deg: float) -> float:
    tol = _num(d, "bin_tolerance_deg", "grasp")
    if not 0 <= tol < bin_deg / 2:
        raise InvalidInputError(f"grasp.bin_tolerance_deg must be in [0, bin_deg / 2), got {tol!r}")
    return math.radians(tol)


def _angles(value: Any, step: float, where: str) -> tuple[float, ...]:
    """A search axis: [start, stop) in deg at ``step`` rad, or {values: [deg, ...]}; in rad."""
    if isinstance(value, Mapping):
        if set(value) != {"values"} or not isinstance(value["values"], list) or not value["values"]:
            raise InvalidInputError(f"{where} must be {{values: [deg, ...]}} with at least one angle")
        out = []
        for v in value["values"]:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InvalidInputError(f"{where} values must be finite numbers (deg), got {v!r}")
            out.append(math.radians(v))
        return tuple(out)
    if not (isinstance(value, (list, tuple)) and len(value) == 2):
        raise InvalidInputError(f"{where} must be [start_deg, stop_deg] or {{values: [...]}}, got {value!r}")
    start, stop = (_num({"v": v}, "v", where) for v in value)
    if stop < start:
        raise InvalidInputError(f"{where} needs stop >= start, got {value!r}")
    n = 0
    out = []
    while True:
        a = math.radians(start) + n * step
        if a >= math.radians(stop) - 1e-9 * step:
            break
        out.append(a)
        n += 1
    if not out:
        raise InvalidInputError(f"{where} holds no angle: {value!r}")
    return tuple(out)


def _optional_vec3(value: Any, where: str) -> tuple[float, float, float] | None:
    if value == "auto" or value is None:
        return None
    if not (isinstance(value, (list, tuple)) and len(value) == 3):
        raise InvalidInputError(f"{where} must be auto or three numbers, got {value!r}")
    vec = tuple(_num({"v": v}, "v", where) for v in value)
    return vec  # type: ignore[return-value]


@dataclass(frozen=True)
class GraspConfig:
    """Grasp planner parameters (chapter 4); lengths in m, angles in rad.

    ``object_box`` / ``box_center`` are None for auto; ``table`` is "auto", None (no table
    filter) or a table height in m; ``task`` is None, "handover" or "secure"."""

    gripper: str
    types: tuple[str, ...]
    voxel: float
    bin: float
    bin_tolerance: float
    roll: tuple[float, ...]
    pitch: tuple[float, ...]
    yaw: tuple[float, ...]
    normal_threshold: float
    object_box: tuple[float, float, float] | None
    box_center: tuple[float, float, float] | None
    box_margin: float
    backend: str
    penalty: int
    max_memory_mib: float
    table: str | float | None
    table_tolerance: float
    suppress_neighbours: bool
    quality: bool
    quality_limit: int
    friction: float
    cone_edges: int
    patch_radius: float
    patch_points: int
    task: str | None

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "GraspConfig":
        w = "grasp"
        bin_deg = _num(d, "bin_deg", w, positive=True)
        if bin_deg > 90 or abs(180 / bin_deg - round(180 / bin_deg)) > 1e-6:
            raise InvalidInputError(f"grasp.bin_deg must divide 180 and be at most 90 (30, 15, 10, ...), got {bin_deg!r}")
        bin_rad = math.radians(bin_deg)
        types = d["types"] or []
        if not isinstance(types, list) or not all(isinstance(t, str) for t in types):
            raise InvalidInputError("grasp.types must be a list of grasp-type names")
        backend = d["backend"]
        if backend not in ("auto", "fft", "sparse"):
            raise InvalidInputError(f"grasp.backend must be auto, fft or sparse, got {backend!r}")
        table = d["table"]
        if table in ("none", None):
            table = None
        elif table != "auto":
            table = _num(d, "table", w)
        task = d["task"]
        if task in ("none", None):
            task = None
        elif task not in ("handover", "secure"):
            raise InvalidInputError(f"grasp.task must be none, handover or secure, got {task!r}")
        penalty = d["penalty"]
        if isinstance(penalty, bool) or not isinstance(penalty, int) or penalty >= 0:
            raise InvalidInputError(f"grasp.penalty must be a negative integer, got {penalty!r}")
        quality = d["quality"]
        if not isinstance(quality, bool):
            raise InvalidInputError(f"grasp.quality must be true or false, got {quality!r}")
        gripper = d["gripper"]
        if not isinstance(gripper, str) or not gripper:
            raise InvalidInputError("grasp.gripper must be sdh, parallel or a YAML path")
        s = d["search"]
        if not isinstance(s, Mapping) or set(s) != {"roll_deg", "pitch_deg", "yaw_deg"}:
            raise InvalidInputError("grasp.search must give roll_deg, pitch_deg and yaw_deg")
        return cls(
            gripper=gripper,
            types=tuple(types),
            voxel=_num(d, "voxel", w, positive=True),
            bin=bin_rad,
            bin_tolerance=_tolerance(d, bin_deg),
            roll=_angles(s["roll_deg"], bin_rad, w + ".search.roll_deg"),
            pitch=_angles(s["pitch_deg"], bin_rad, w + ".search.pitch_deg"),
            yaw=_angles(s["yaw_deg"], bin_rad, w + ".search.yaw_deg"),
            normal_threshold=_num(d, "normal_threshold", w),
            object_box=_optional_vec3(d["object_box"], w + ".object_box"),
            box_center=_optional_vec3(d["box_center"], w + ".box_center"),
            box_margin=_num(d, "box_margin", w),
            backend=backend,
            penalty=penalty,
            max_memory_mib=_num(d, "max_memory_mib", w, positive=True),
            table=table,
            table_tolerance=_num(d, "table_tolerance", w),
            suppress_neighbours=_bool(d, "suppress_neighbours", w),
            quality=quality,
            quality_limit=_int(d, "quality_limit", w, 0),
            friction=_num(d, "friction", w),
            cone_edges=_int(d, "cone_edges", w, 3),
            patch_radius=_num(d, "patch_radius", w),
            patch_points=_int(d, "patch_points", w, 3),
            task=task,
        )


def _floats(value: Any, n: int, where: str, positive: bool = False) -> tuple[float, ...]:
    if not (isinstance(value, (list, tuple)) and len(value) == n):
        raise InvalidInputError(f"{where} must be a list of {n} numbers, got {value!r}")
    return tuple(_num({"v": v}, "v", where, positive=positive) for v in value)


@dataclass(frozen=True)
class WorldOctreeConfig:
    """World octree W (2.7): leaf edge (m), sensor model (probabilities), max range (m), the
    initial occupancy of every room leaf, the PowerBot footprint polygon (x, y in B, m) whose
    volume up to ``footprint_height`` is notch-filtered free, and the self-filter boxes
    (edge lengths, m): ``wrist_box`` around the gripper for the Velodyne, ``base_box`` around
    the base for the eye-in-hand lidar."""

    resolution: float
    prob_hit: float
    prob_miss: float
    clamp_min: float
    clamp_max: float
    max_range: float
    occupancy_threshold: float
    initial_occupancy: float
    room_margin: float
    footprint: tuple[tuple[float, float], ...]
    footprint_height: float
    wrist_box: tuple[float, float, float]
    base_box: tuple[float, float, float]

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "WorldOctreeConfig":
        w = "world_octree"
        probs = {}
        for key in ("prob_hit", "prob_miss", "clamp_min", "clamp_max", "occupancy_threshold", "initial_occupancy"):
            v = _num(d, key, w)
            if not 0.0 < v < 1.0:
                raise InvalidInputError(f"{w}.{key} must be a probability in (0, 1), got {v!r}")
            probs[key] = v
        fp = d["footprint"]
        if not isinstance(fp, list) or len(fp) < 3:
            raise InvalidInputError(f"{w}.footprint must be a list of at least 3 [x, y] points")
        footprint = tuple(_floats(p, 2, f"{w}.footprint") for p in fp)
        return cls(
            resolution=_num(d, "resolution", w, positive=True),
            max_range=_num(d, "max_range", w, positive=True),
            room_margin=_num(d, "room_margin", w),
            footprint=footprint,  # type: ignore[arg-type]
            footprint_height=_num(d, "footprint_height", w, positive=True),
            wrist_box=_floats(d["wrist_box"], 3, f"{w}.wrist_box", positive=True),  # type: ignore[arg-type]
            base_box=_floats(d["base_box"], 3, f"{w}.base_box", positive=True),  # type: ignore[arg-type]
            **probs,
        )

    def footprint_box(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Centre and size (B frame, m) of the box over the footprint: its x-y bounds, from the
        floor (z = 0 in B) to ``footprint_height``."""
        xs = [p[0] for p in self.footprint]
        ys = [p[1] for p in self.footprint]
        size = (max(xs) - min(xs), max(ys) - min(ys), self.footprint_height)
        center = ((max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2, self.footprint_height / 2)
        return center, size


@dataclass(frozen=True)
class ObjectMapConfig:
    """Object map M: cell edge (m), sensor model and the free / occupied thresholds of 3.4.1."""

    resolution: float
    prob_hit: float
    prob_miss: float
    clamp_min: float
    clamp_max: float
    max_range: float
    free_below: float
    occupied_above: float

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ObjectMapConfig":
        w = "object_map"
        return cls(**{k: _num(d, k, w, positive=True) for k in (
            "resolution", "prob_hit", "prob_miss", "clamp_min", "clamp_max", "max_range",
            "free_below", "occupied_above")})


@dataclass(frozen=True)
class NbvConfig:
    """NBV candidates (ring radii and heights in m) and ranking (omega, count threshold)."""

    views: int
    inner_radius: float
    outer_radius: float
    height_range: tuple[float, float]
    omega: float
    min_count: int
    selector: str
    beam_stride: int
    line_stride: int

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "NbvConfig":
        w = "nbv"
        hr = d["height_range"]
        if not (isinstance(hr, (list, tuple)) and len(hr) == 2):
            raise InvalidInputError("nbv.height_range must be [z_min, z_max] in m")
        z0, z1 = (_num({"v": v}, "v", w + ".height_range") for v in hr)
        omega = _num(d, "omega", w)
        if not 0.0 <= omega <= 1.0:
            raise InvalidInputError(f"nbv.omega must be in [0, 1], got {omega!r}")
        selector = d["selector"]
        if selector not in ("cr", "random", "frontier"):
            raise InvalidInputError(f"nbv.selector must be cr, random or frontier, got {selector!r}")
        return cls(
            views=_int(d, "views", w, 1),
            inner_radius=_num(d, "inner_radius", w),
            outer_radius=_num(d, "outer_radius", w, positive=True),
            height_range=(z0, z1),
            omega=omega,
            min_count=_int(d, "min_count", w, 0),
            selector=selector,
            beam_stride=_int(d, "beam_stride", w, 1),
            line_stride=_int(d, "line_stride", w, 1),
        )


@dataclass(frozen=True)
class CoarseSearchConfig:
    """The correlative x / y / yaw search before GICP (``registration.planar_search``); m, rad."""

    enabled: bool
    max_offset: float
    offset_step: float
    max_yaw: float
    yaw_step: float
    radius: float

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "CoarseSearchConfig":
        w = "registration.coarse"
        return cls(
            enabled=_bool(d, "enabled", w),
            max_offset=_num(d, "max_offset", w, positive=True),
            offset_step=_num(d, "offset_step", w, positive=True),
            max_yaw=math.radians(_nonneg(d, "max_yaw_deg", w)),
            yaw_step=math.radians(_num(d, "yaw_step_deg", w, positive=True)),
            radius=_num(d, "radius", w, positive=True),
        )


@dataclass(frozen=True)
class RegistrationConfig:
    """GICP_3P / GICP_6P parameters (thesis 3.5, appendix B); lengths in m.

    ``transformation_epsilon`` bounds the last pose increment (squared translation in m^2 and
    1 - cos of its angle); ``fitness_epsilon`` the relative change of the mean squared
    correspondence distance; ``gate`` is "feature" (6D distance) or "xyz" for GICP_6P."""

    method: str
    max_iterations: int
    max_correspondence_distance: float
    transformation_epsilon: float
    fitness_epsilon: float
    normal_scale: float
    gate: str
    covariance_k: int
    covariance_epsilon: float
    max_inner_iterations: int
    min_points: int
    min_correspondences: int
    merge_leaf: float
    failure_ts: float
    coarse: CoarseSearchConfig
    planar: bool = False
    loop_planar: bool = True
    exclude_table: bool = True
    free_margin: float = 0.02
    max_free_share: float = 1.0

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "RegistrationConfig":
        w = "registration"
        method = d["method"]
        if method not in ("gicp3p", "gicp6p"):
            raise InvalidInputError(f"registration.method must be gicp3p or gicp6p, got {method!r}")
        gate = d["gate"]
        if gate not in ("feature", "xyz"):
            raise InvalidInputError(f"registration.gate must be feature or xyz, got {gate!r}")
        eps = _num(d, "covariance_epsilon", w, positive=True)
        if eps > 1:
            raise InvalidInputError(f"registration.covariance_epsilon must be in (0, 1], got {eps!r}")
        return cls(
            method=method,
            max_iterations=_int(d, "max_iterations", w, 1),
            max_correspondence_distance=_num(d, "max_correspondence_distance", w, positive=True),
            transformation_epsilon=_nonneg(d, "transformation_epsilon", w),
            fitness_epsilon=_nonneg(d, "fitness_epsilon", w),
            normal_scale=_nonneg(d, "normal_scale", w),
            gate=gate,
            covariance_k=_int(d, "covariance_k", w, 3),
            covariance_epsilon=eps,
            max_inner_iterations=_int(d, "max_inner_iterations", w, 1),
            min_points=_int(d, "min_points", w, 3),
            min_correspondences=_int(d, "min_correspondences", w, 3),
            merge_leaf=_num(d, "merge_leaf", w, positive=True),
            failure_ts=_num(d, "failure_ts", w, positive=True),
            coarse=CoarseSearchConfig.from_dict(d["coarse"]),
            planar=_bool(d, "planar", w),
            loop_planar=_bool(d, "loop_planar", w),
            exclude_table=_bool(d, "exclude_table", w),
            free_margin=_nonneg(d, "free_margin", w),
            max_free_share=_unit(d, "max_free_share", w),
        )


def _unit(d: Mapping[str, Any], key: str, where: str) -> float:
    value = _num(d, key, where)
    if not 0.0 <= value <= 1.0:
        raise InvalidInputError(f"{where}.{key} must be in [0, 1], got {value!r}")
    return value


def _nonneg(d: Mapping[str, Any], key: str, where: str) -> float:
    value = _num(d, key, where)
    if value < 0:
        raise InvalidInputError(f"{where}.{key} must be >= 0, got {value!r}")
    return value


@dataclass(frozen=True)
class IkConfig:
    """IK tolerances (m, rad), iterations, attempts, time budget (s), damping, step (rad)."""

    position_tolerance: float
    orientation_tolerance: float
    max_iterations: int
    max_attempts: int
    time_budget: float
    damping: float
    max_step: float

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "IkConfig":
        w = "robot.ik"
        return cls(
            position_tolerance=_num(d, "position_tolerance", w, positive=True),
            orientation_tolerance=math.radians(_num(d, "orientation_tolerance_deg", w, positive=True)),
            max_iterations=_int(d, "max_iterations", w, 1),
            max_attempts=_int(d, "max_attempts", w, 1),
            time_budget=_nonneg(d, "time_budget", w),
            damping=_nonneg(d, "damping", w),
            max_step=math.radians(_num(d, "max_step_deg", w, positive=True)),
        )


@dataclass(frozen=True)
class RobotConfig:
    """The robot: URDF (None: the packaged one), thesis frames -> links, the arm's joints, the
    folded home configuration and the open hand (rad), extra collision padding (m), IK."""

    urdf: str | None
    frames: Mapping[str, str]
    arm_joints: tuple[str, ...]
    home: tuple[float, ...]
    hand_open: Mapping[str, float]
    collision_padding: float
    ik: IkConfig

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "RobotConfig":
        w = "robot"
        frames = d["frames"]
        if not isinstance(frames, Mapping) or not {"B", "A", "E", "G"} <= set(frames):
            raise InvalidInputError("robot.frames must map B, A, E and G to link names")
        joints = d["arm_joints"]
        if not isinstance(joints, list) or not joints or not all(isinstance(j, str) for j in joints):
            raise InvalidInputError("robot.arm_joints must be a list of joint names")
        home = _floats(d["home_deg"], len(joints), w + ".home_deg")
        hand = d["hand_open_deg"] or {}
        if not isinstance(hand, Mapping):
            raise InvalidInputError("robot.hand_open_deg must map joint names to angles (deg)")
        urdf = d["urdf"]
        if not isinstance(urdf, str) or not urdf:
            raise InvalidInputError("robot.urdf must be 'default' or a URDF path")
        return cls(
            urdf=None if urdf == "default" else urdf,
            frames={str(k): str(v) for k, v in frames.items()},
            arm_joints=tuple(joints),
            home=tuple(math.radians(v) for v in home),
            hand_open={str(k): math.radians(_num(hand, k, w + ".hand_open_deg")) for k in hand},
            collision_padding=_nonneg(d, "collision_padding", w),
            ik=IkConfig.from_dict(d["ik"]),
        )


@dataclass(frozen=True)
class PlanningConfig:
    """Planning parameters (2.9, 3.6, 3.7.1, appendix B); lengths m, angles rad, times s, speeds
    m/s and rad/s. Each group mirrors one C++ parameter struct."""

    arm_time_limit: float
    arm_simplify_time: float
    arm_motion_check_fraction: float
    arm_fine_resolution: float
    arm_goal_ik_attempts: int
    line_step: float
    line_angle_step: float
    line_max_joint_step: float
    reach_pregrasp_tries: int
    reach_ik_attempts: int
    modelling_samples_per_view: int
    modelling_keep_per_view: int
    grasp_samples: int
    grasp_inner_radius: float
    grasp_outer_radius: float
    reservoir_box: tuple[float, float, float]
    reservoir_spacing: float
    reservoir_keep: int
    costmap_resolution: float
    costmap_max_height: float
    inflation_radius: float
    max_speed: float
    max_turn_rate: float
    grasp_max_speed: float
    grasp_max_turn_rate: float
    floor_clearance: float
    footprint_planning: bool = True
    clearance_cost: float = 4.0
    approach: float = 0.5

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "PlanningConfig":
        a, c, r = d["arm"], d["cartesian"], d["reach"]
        mb, gb, rs = d["modelling_base"], d["grasp_base"], d["reservoir"]
        cm, nv = d["costmap"], d["navigation"]
        frac = _num(a, "motion_check_fraction", "planning.arm", positive=True)
        if frac >= 1:
            raise InvalidInputError("planning.arm.motion_check_fraction must be in (0, 1)")
        inner = _nonneg(gb, "inner_radius", "planning.grasp_base")
        outer = _num(gb, "outer_radius", "planning.grasp_base", positive=True)
        if outer <= inner:
            raise InvalidInputError("planning.grasp_base.outer_radius must exceed inner_radius")
        return cls(
            arm_time_limit=_num(a, "time_limit", "planning.arm", positive=True),
            arm_simplify_time=_nonneg(a, "simplify_time", "planning.arm"),
            arm_motion_check_fraction=frac,
            arm_fine_resolution=_nonneg(a, "fine_resolution", "planning.arm"),
            arm_goal_ik_attempts=_int(a, "goal_ik_attempts", "planning.arm", 1),
            line_step=_num(c, "step", "planning.cartesian", positive=True),
            line_angle_step=math.radians(_num(c, "angle_step_deg", "planning.cartesian", positive=True)),
            line_max_joint_step=math.radians(_num(c, "max_joint_step_deg", "planning.cartesian", positive=True)),
            reach_pregrasp_tries=_int(r, "pregrasp_tries", "planning.reach", 1),
            reach_ik_attempts=_int(r, "ik_attempts", "planning.reach", 1),
            modelling_samples_per_view=_int(mb, "samples_per_view", "planning.modelling_base", 1),
            modelling_keep_per_view=_int(mb, "keep_per_view", "planning.modelling_base", 0),
            grasp_samples=_int(gb, "samples", "planning.grasp_base", 1),
            grasp_inner_radius=inner,
            grasp_outer_radius=outer,
            reservoir_box=_floats(rs["box"], 3, "planning.reservoir.box"),  # type: ignore[arg-type]
            reservoir_spacing=_num(rs, "spacing", "planning.reservoir", positive=True),
            reservoir_keep=_int(rs, "keep", "planning.reservoir", 1),
            costmap_resolution=_num(cm, "resolution", "planning.costmap", positive=True),
            costmap_max_height=_num(cm, "max_height", "planning.costmap", positive=True),
            inflation_radius=_nonneg(cm, "inflation_radius", "planning.costmap"),
            max_speed=_num(nv, "max_speed", "planning.navigation", positive=True),
            max_turn_rate=math.radians(_num(nv, "max_turn_rate_deg", "planning.navigation", positive=True)),
            grasp_max_speed=_num(nv, "grasp_max_speed", "planning.navigation", positive=True),
            grasp_max_turn_rate=math.radians(_num(nv, "grasp_max_turn_rate_deg", "planning.navigation", positive=True)),
            floor_clearance=_nonneg(d, "floor_clearance", "planning"),
            footprint_planning=_bool(nv, "footprint", "planning.navigation"),
            clearance_cost=_nonneg(nv, "clearance_cost", "planning.navigation"),
            approach=_nonneg(nv, "approach", "planning.navigation"),
        )


@dataclass(frozen=True)
class Config:
    """Every parameter of taskgrasp. ``raw`` keeps the merged YAML for sections not typed yet."""

    threads: int
    hokuyo: HokuyoConfig
    velodyne: VelodyneConfig
    perception: PerceptionConfig
    scene: Mapping[str, Any]
    scan_view: tuple[float, float, float]
    grasp: GraspConfig
    object_map: ObjectMapConfig
    nbv: NbvConfig
    registration: RegistrationConfig
    world_octree: WorldOctreeConfig
    robot: RobotConfig
    planning: PlanningConfig
    physics: PhysicsConfig
    mission: MissionConfig
    raw: Mapping[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Config":
        view = d["scan"]["view"]
        if not (isinstance(view, (list, tuple)) and len(view) == 3):
            raise InvalidInputError("scan.view must be [azimuth_deg, elevation_deg, distance_m]")
        try:
            scan_view = (float(view[0]), float(view[1]), float(view[2]))
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"scan.view must hold three numbers, got {view!r}") from exc
        return cls(
            threads=_int(d, "threads", "config", 0),
            hokuyo=HokuyoConfig.from_dict(d["sensors"]["hokuyo"]),
            velodyne=VelodyneConfig.from_dict(d["sensors"]["velodyne"]),
            perception=PerceptionConfig.from_dict(d["perception"]),
            scene=d["scene"],
            scan_view=scan_view,
            grasp=GraspConfig.from_dict(d["grasp"]),
            object_map=ObjectMapConfig.from_dict(d["object_map"]),
            nbv=NbvConfig.from_dict(d["nbv"]),
            registration=RegistrationConfig.from_dict(d["registration"]),
            world_octree=WorldOctreeConfig.from_dict(d["world_octree"]),
            robot=RobotConfig.from_dict(d["robot"]),
            planning=PlanningConfig.from_dict(d["planning"]),
            physics=PhysicsConfig.from_dict(d["physics"]),
            mission=MissionConfig.from_dict(d["mission"]),
            raw=d,
        )


def load_config(path: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> Config:
    """Defaults, overlaid by the YAML file ``path`` (if given) and then by ``overrides``.

    Raises FileIOError for a missing file, MalformedFileError for a file that is not YAML mapping, InvalidInputError for an
    unknown key or a value of the wrong type.
    """
    merged = raw_defaults()
    if path is not None:
        if not Path(path).is_file():
            raise FileIOError(f"config '{path}': no such file")
        try:
            user = yaml.safe_load(Path(path).read_text())
        except yaml.YAMLError as exc:
            raise MalformedFileError(f"config '{path}' is not valid YAML: {exc}") from exc
        if user is not None:
            if not isinstance(user, Mapping):
                raise MalformedFileError(f"config '{path}' must be a YAML mapping")
            merged = _merge_user(merged, user)
    if overrides:
        merged = _merge_user(merged, overrides)
    try:
        return Config.from_dict(merged)
    except (KeyError, TypeError) as exc:
        raise InvalidInputError(f"configuration is missing or mistyped: {exc}") from exc


_DEFAULT: Config | None = None


def default_config() -> Config:
    """The defaults, parsed once."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = load_config()
    return _DEFAULT
