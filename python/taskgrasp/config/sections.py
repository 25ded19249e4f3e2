"""Schema of the core library's sections of defaults.yaml: sensors, perception, registration,
scene, scan, grasp, object map, NBV, world octree, robot and planning. Each field's type, unit
(in its description) and bounds; the value is in defaults.yaml. m, s, deg (``_deg`` keys, read
in rad without the suffix)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Annotated, Any, Literal, Union

from pydantic import Field, model_validator

from taskgrasp.config.schema import (Count, Names, NonNeg, Pos, PosInt, PosVec3, Prob, Section, Unit,
                                     Vec2, Vec3, core, py_only)

__all__ = ["Hokuyo", "Velodyne", "Sensors", "Perception", "TableSegmentation", "Coarse", "Registration",
           "SceneDefaults", "Scan", "Grasp", "ObjectMap", "Nbv", "WorldOctree", "Ik", "RobotSection",
           "Planning"]


class _Lidar(Section):
    """Range window (m), Gaussian range noise sigma (m), grazing cut-off: the C++ RangeModel."""
    min_range: NonNeg = core("range.min_range")
    max_range: Pos = core("range.max_range")
    range_sigma: NonNeg = core("range.range_sigma")
    max_incidence_deg: Pos = core("range.max_incidence")


class Hokuyo(_Lidar):
    """Wrist URG-04LX (2.2): ``beams`` over ``fov_deg``, swept ``sweep_deg`` in ``sweep_step_deg``."""
    core_struct = "HokuyoParams"
    beams: Annotated[int, Field(ge=2, le=100_000)]
    fov_deg: Annotated[float, Field(gt=0, le=360)]
    sweep_deg: Annotated[float, Field(ge=0, le=360)]
    sweep_step_deg: Annotated[float, Field(ge=0.01)]   # bounds the lines of a sweep
    scan_rate_hz: Pos


class Velodyne(_Lidar):
    """Mast HDL-32E: ``lasers`` between the elevations, ``azimuth_steps`` a turn; mast height m."""
    core_struct = "VelodyneParams"
    lasers: Annotated[int, Field(ge=1, le=1024)]
    min_elevation_deg: float
    max_elevation_deg: float
    azimuth_steps: Annotated[int, Field(ge=1, le=100_000)]
    mast_height: Pos = py_only()


class Sensors(Section):
    hokuyo: Hokuyo
    velodyne: Velodyne


class TableSegmentation(Section):
    """RANSAC table plane: inlier distance (m), iterations, max tilt from +z."""
    core_struct = "TableParams"
    distance_threshold: Pos
    max_iterations: Annotated[int, Field(ge=1, le=1_000_000)]   # RANSAC: 10^6 iterations are seconds
    max_tilt_deg: NonNeg


class Perception(Section):
    """Normal estimation (k), downsampling leaf (m) and outlier removal (appendix B): the C++
    PrepareParams of the registration pipeline; the table segmentation."""
    core_struct = "PrepareParams"
    normals_k: Annotated[int, Field(ge=3)]
    voxel_leaf: Pos
    outlier_k: PosInt
    outlier_std: Pos
    table: TableSegmentation = py_only()


class Coarse(Section):
    """Correlative x / y / yaw search before GICP (m, deg); the C++ PlanarSearchParams."""
    core_struct = "PlanarSearchParams"
    enabled: bool = py_only()
    max_offset: Pos
    offset_step: Pos
    max_yaw_deg: NonNeg
    yaw_step_deg: Pos
    radius: Pos


class Registration(Section):
    """GICP_3P / GICP_6P (3.5, appendix B): m; ``transformation_epsilon`` m^2 and 1 - cos."""
    core_struct = "GicpParams"
    method: Literal["gicp3p", "gicp6p"]
    max_iterations: Annotated[int, Field(ge=1, le=100_000)]   # GICP outer iterations
    max_correspondence_distance: Pos
    transformation_epsilon: NonNeg
    fitness_epsilon: NonNeg
    normal_scale: NonNeg
    gate: Literal["feature", "xyz"]
    covariance_k: Annotated[int, Field(ge=3)]
    covariance_epsilon: Annotated[float, Field(gt=0, le=1)]
    max_inner_iterations: PosInt
    min_points: Annotated[int, Field(ge=3)]
    min_correspondences: Annotated[int, Field(ge=3)]
    merge_leaf: Pos = py_only()
    failure_ts: Pos = py_only()
    coarse: Coarse = py_only()
    planar: bool
    loop_planar: bool = py_only()
    exclude_table: bool = py_only()
    free_margin: NonNeg = py_only()
    max_free_share: Unit = py_only()


class Room(Section):
    center_xy: Vec2
    size: tuple[Pos, Pos]
    wall_height: Pos
    wall_thickness: Pos
    floor_thickness: Pos


class TableDefaults(Section):
    center_xy: Vec2
    yaw_deg: float
    size: tuple[Pos, Pos]
    height: Pos
    top_thickness: Pos
    leg_width: Pos


class SceneDefaults(Section):
    """Defaults of preset and YAML scenes (docs/scenes.md): room, table, object place, box O."""
    room: Room
    table: TableDefaults
    object_xy: Vec2
    object_region: PosVec3


class Scan(Section):
    view: tuple[float, Annotated[float, Field(gt=-90, lt=90)], Annotated[float, Field(ge=0.05, le=10)]]  #: az deg, el deg, m (Hokuyo: 0.02 - 5.6 m)


_Range = Union[tuple[float, float], Annotated[Mapping[str, tuple[float, ...]], Field(min_length=1)]]


class Search(Section):
    """Orientation search axes: [start, stop) deg at ``bin_deg`` steps, or {values: [deg, ...]}."""
    roll_deg: _Range
    pitch_deg: _Range
    yaw_deg: _Range


class Grasp(Section):
    """Grasp planner (chapter 4, table 4.1; appendix A): m, deg; the C++ PlannerParams."""
    core_struct = "PlannerParams"
    gripper: Annotated[str, Field(min_length=1)] = py_only()
    types: Names = py_only()
    voxel: Pos = core("resolution")
    bin_deg: Annotated[float, Field(gt=0, le=90)] = core("bin_rad")
    bin_tolerance_deg: NonNeg = core("bin_tolerance")
    search: Search = py_only()
    normal_threshold: float
    object_box: Union[Literal["auto"], PosVec3] = py_only()
    box_center: Union[Literal["auto"], Vec3] = py_only()
    box_margin: NonNeg
    backend: Literal["auto", "fft", "sparse"] = core("backend")
    penalty: Annotated[int, Field(lt=0)]
    max_memory_mib: Pos = core("max_memory_bytes", scale=2**20)
    table: Union[Literal["auto", "none"], float, None] = py_only()   # YAML null: none
    table_tolerance: NonNeg = py_only()
    suppress_neighbours: bool
    quality: bool = core("evaluate_quality")
    quality_limit: Count
    friction: NonNeg = core("force_closure.friction")
    cone_edges: Annotated[int, Field(ge=3)] = core("force_closure.cone_edges")
    patch_radius: NonNeg = core("force_closure.patch_radius")
    patch_points: Annotated[int, Field(ge=3)] = core("force_closure.patch_points")
    task: Literal["none", "handover", "secure"] = py_only()

    @model_validator(mode="after")
    def _check(self) -> "Grasp":
        steps = 180 / self.bin_deg
        if abs(steps - round(steps)) > 1e-6:
            raise ValueError(f"bin_deg must divide 180 (30, 15, 10, ...), got {self.bin_deg}")
        if not self.bin_tolerance_deg < self.bin_deg / 2:
            raise ValueError("bin_tolerance_deg must be below bin_deg / 2")
        for axis in ("roll", "pitch", "yaw"):
            self.angles(axis)  # each axis holds at least one angle
        return self

    def angles(self, axis: str) -> tuple[float, ...]:
        """The search angles (rad) of ``axis`` (roll, pitch or yaw)."""
        value = getattr(self.search, axis + "_deg")
        step = math.radians(self.bin_deg)
        if isinstance(value, Mapping):
            if set(value) != {"values"} or not value["values"]:
                raise ValueError(f"search.{axis}_deg must be {{values: [deg, ...]}} with at least one angle")
            return tuple(math.radians(v) for v in value["values"])
        start, stop = value
        out = []
        while (a := math.radians(start) + len(out) * step) < math.radians(stop) - 1e-9 * step:
            out.append(a)
        if not out:
            raise ValueError(f"search.{axis}_deg holds no angle: {list(value)}")
        return tuple(out)

    @property
    def roll(self) -> tuple[float, ...]:
        return self.angles("roll")

    @property
    def pitch(self) -> tuple[float, ...]:
        return self.angles("pitch")

    @property
    def yaw(self) -> tuple[float, ...]:
        return self.angles("yaw")

    @property
    def table_height(self) -> str | float | None:
        """``table`` as the planner takes it: "auto", None (no table filter) or a height (m)."""
        return None if self.table in ("none", None) else self.table

    @property
    def task_name(self) -> str | None:
        return None if self.task == "none" else self.task


class _SensorModel(Section):
    """An occupancy map's cell edge (m), log-odds sensor model (probabilities), max range (m)."""
    resolution: Annotated[float, Field(ge=0.001, le=1.0)]   # m: a finer cell than 1 mm is no map
    prob_hit: Prob
    prob_miss: Prob
    clamp_min: Prob
    clamp_max: Prob
    max_range: Pos


class ObjectMap(_SensorModel):
    """Object map M (2.8, 3.4.1; appendix B): the free / occupied thresholds of 3.4.1."""
    core_struct = "ObjectGridParams"
    free_below: Prob
    occupied_above: Prob


class Nbv(Section):
    """NBV candidates (ring radii and heights m) and ranking (3.3, 3.4.2, 3.7.1)."""
    views: Annotated[int, Field(ge=1, le=10_000)]   # NBV candidates: the thesis ranks 300
    inner_radius: NonNeg
    outer_radius: Pos
    height_range: Vec2
    omega: Unit
    min_count: Count
    selector: Literal["cr", "random", "frontier"]
    beam_stride: PosInt
    line_stride: PosInt


class WorldOctree(_SensorModel):
    """World octree W (2.7): leaf m, sensor model, max range m, the PowerBot footprint (x, y in
    B, m) notch-filtered up to ``footprint_height``, the self-filter boxes (m)."""
    core_struct = "WorldOctreeParams"
    occupancy_threshold: Prob
    initial_occupancy: Prob
    room_margin: float = py_only()
    footprint: Annotated[tuple[Vec2, ...], Field(min_length=3)] = py_only()
    footprint_height: Pos = py_only()
    wrist_box: PosVec3 = py_only()
    base_box: PosVec3 = py_only()

    def footprint_box(self) -> tuple[Vec3, Vec3]:
        """Centre and size (B frame, m) of the box over the footprint: its x-y bounds, from the
        floor (z = 0 in B) to ``footprint_height``."""
        xs = [p[0] for p in self.footprint]
        ys = [p[1] for p in self.footprint]
        size = (max(xs) - min(xs), max(ys) - min(ys), self.footprint_height)
        center = ((max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2, self.footprint_height / 2)
        return center, size


class Ik(Section):
    """IK tolerances (m, deg), iterations, attempts, time budget (s), damping, step (deg)."""
    core_struct = "IkParams"
    position_tolerance: Pos
    orientation_tolerance_deg: Pos
    max_iterations: PosInt
    max_attempts: PosInt
    time_budget: NonNeg
    damping: NonNeg
    max_step_deg: Pos


class RobotSection(Section):
    """The robot (2.2, 2.6): URDF (default: the packaged one), thesis frames -> links, the arm's
    joints, the folded home and the open hand (deg), extra collision padding (m), IK."""
    urdf: Annotated[str, Field(min_length=1)]
    frames: Mapping[str, str]
    arm_joints: Annotated[Names, Field(min_length=1)]
    home_deg: tuple[float, ...]
    hand_open_deg: Mapping[str, float]
    collision_padding: NonNeg
    ik: Ik

    @model_validator(mode="after")
    def _check(self) -> "RobotSection":
        if not {"B", "A", "E", "G"} <= set(self.frames):
            raise ValueError("frames must map B, A, E and G to link names")
        if len(self.home_deg) != len(self.arm_joints):
            raise ValueError(f"home_deg needs one angle per arm joint ({len(self.arm_joints)})")
        return self

    @property
    def urdf_path(self) -> str | None:
        """The URDF file, None for the packaged one."""
        return None if self.urdf == "default" else self.urdf


class Arm(Section):
    core_struct = "ArmPlanParams"
    time_limit: Pos                       #: s
    simplify_time: NonNeg                 #: s
    motion_check_fraction: Annotated[float, Field(gt=0, lt=1)]
    fine_resolution: NonNeg               #: m
    goal_ik_attempts: PosInt


class Cartesian(Section):
    core_struct = "CartesianParams"
    step: Pos                             #: m
    angle_step_deg: Pos
    max_joint_step_deg: Pos


class Reach(Section):
    core_struct = "ReachParams"
    pregrasp_tries: PosInt
    ik_attempts: PosInt


class ModellingBase(Section):
    samples_per_view: Annotated[int, Field(ge=1, le=100_000)]   # as reach --samples
    keep_per_view: Count


class GraspBase(Section):
    samples: Annotated[int, Field(ge=1, le=100_000)]   # as reach --samples
    inner_radius: NonNeg                  #: m
    outer_radius: Pos                     #: m

    @model_validator(mode="after")
    def _check(self) -> "GraspBase":
        if self.outer_radius <= self.inner_radius:
            raise ValueError("outer_radius must exceed inner_radius")
        return self


class Reservoir(Section):
    core_struct = "ReservoirParams"
    box: tuple[NonNeg, NonNeg, NonNeg]    #: m
    spacing: Pos                          #: m
    keep: PosInt


class Costmap(Section):
    core_struct = "CostmapParams"
    resolution: Pos                       #: m
    max_height: Pos                       #: m
    inflation_radius: NonNeg              #: m


class Navigation(Section):
    """Speed limits (m/s, deg/s; 3.7.1) and footprint planning (m, cost a step)."""
    max_speed: Pos
    max_turn_rate_deg: Pos
    grasp_max_speed: Pos
    grasp_max_turn_rate_deg: Pos
    footprint: bool
    clearance_cost: NonNeg
    approach: NonNeg


class Planning(Section):
    """Base poses, arm and base motion (2.9, 3.6, 3.7.1, appendix B); a group with a
    ``core_struct`` fills that C++ struct, the others are read by taskgrasp.planning."""
    floor_clearance: NonNeg               #: m
    arm: Arm
    cartesian: Cartesian
    reach: Reach
    modelling_base: ModellingBase
    grasp_base: GraspBase
    reservoir: Reservoir
    costmap: Costmap
    navigation: Navigation

