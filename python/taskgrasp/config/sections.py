"""Schema of the core library's sections of defaults.yaml: sensors, perception, registration,
scene, scan, grasp, object map, NBV, world octree, robot and planning. Each key's type and
bounds; its value and reason are in defaults.yaml. m, s, deg (``_deg`` keys read in rad)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Annotated, Literal, Optional, Union

from pydantic import Field, model_validator

from taskgrasp.config.localisation import Sick
from taskgrasp.config.schema import (Core, Count, Names, NonNeg, Pos, PosInt, PosVec3, Prob, Section, Unit,
                                     Vec2, Vec3, py, section)

__all__ = ["Hokuyo", "Velodyne", "DepthCamera", "RawCloud", "Sensors", "Perception", "TableSegmentation", "Coarse", "Trust", "Registration",
           "SceneDefaults", "Scan", "Grasp", "ObjectMap", "Nbv", "WorldOctree", "Ik", "RobotSection",
           "Planning"]

Int3 = Annotated[int, Field(ge=3)]
Pos2 = tuple[Pos, Pos]
#: iterations and samples that allocate or loop: at most 10^5 (issue 21; reach --samples likewise)
Bounded = Annotated[int, Field(ge=1, le=100_000)]


class _Lidar(Section):
    """Range window (m), Gaussian range noise sigma (m), grazing cut-off: the C++ RangeModel."""
    min_range: Annotated[NonNeg, Core("range.min_range")]
    max_range: Annotated[Pos, Core("range.max_range")]
    range_sigma: Annotated[NonNeg, Core("range.range_sigma")]
    max_incidence_deg: Annotated[Pos, Core("range.max_incidence")]


class Hokuyo(_Lidar):
    """Wrist URG-04LX (2.2): ``beams`` over ``fov_deg``, swept ``sweep_deg`` in ``sweep_step_deg``."""
    core_struct = "HokuyoParams"
    beams: Annotated[int, Field(ge=2, le=100_000)]
    fov_deg: Annotated[float, Field(gt=0, le=360)]
    sweep_deg: Annotated[float, Field(ge=0, le=360)]
    sweep_step_deg: Annotated[float, Field(ge=0.01)]   # bounds the lines of a sweep
    scan_rate_hz: Pos


Velodyne = section("Velodyne", {float: "min_elevation_deg max_elevation_deg", py(Pos): "mast_height",
                                Annotated[int, Field(ge=1, le=1024)]: "lasers",
                                Annotated[int, Field(ge=1, le=100_000)]: "azimuth_steps"},
                   "Mast HDL-32E: ``lasers`` between the elevations, ``azimuth_steps`` a turn; mast height m.",
                   "VelodyneParams", base=_Lidar)
DepthCamera = section("DepthCamera", {
    Annotated[int, Field(ge=1, le=4096)]: "width height", Pos: "fx fy max_range", float: "cx cy",
    NonNeg: "min_range noise_a", Annotated[float, Field(gt=0, le=90)]: "max_incidence_deg"},
    "Simulated depth camera (docs/raw_clouds.md): image size (px), pinhole intrinsics (px), depth window "
    "(m), depth noise sigma = noise_a * z^2 (1/m), grazing cut-off.")
Sensors = section("Sensors", {Hokuyo: "hokuyo", Velodyne: "velodyne", Sick: "sick", py(DepthCamera): "depth_camera"})
TableSegmentation = section("TableSegmentation", {Pos: "distance_threshold", NonNeg: "max_tilt_deg",
                                                  Annotated[int, Field(ge=1, le=1_000_000)]: "max_iterations"},
                            "RANSAC table plane: inlier distance (m), iterations, max tilt from +z.", "TableParams")
RawCloud = section("RawCloud", {Pos: "leaf plane_leaf cluster_tolerance max_object_height max_object_width "
                                     "symmetry_offset_step free_space_tolerance", NonNeg: "rest_tolerance",
                                Annotated[float, Field(gt=0, lt=90)]: "up_tolerance_deg",
                                Annotated[int, Field(ge=1, le=20)]: "max_planes",
                                Annotated[int, Field(ge=100, le=10_000_000)]: "ransac_points",
                                Annotated[int, Field(ge=3, le=1_000_000)]: "min_plane_points min_cluster_points",
                                Literal["symmetry", "none"]: "completion",
                                Annotated[float, Field(ge=1, le=90)]: "symmetry_step_deg",
                                tuple[float, float]: "symmetry_offsets"},
                   "Raw sensor clouds (docs/raw_clouds.md): downsampling leaf, supporting-plane search (tolerance "
                   "from the guessed up, planes tried, inliers), object clusters (tolerance, points, height, "
                   "how near the plane they rest), m; one-view completion by a symmetry plane (hypotheses, m, deg).",
                   checks={"perception.raw_cloud.symmetry_offsets must be [low, high] with low <= high":
                           lambda s: s.symmetry_offsets[0] <= s.symmetry_offsets[1]})
Perception = section("Perception", {Int3: "normals_k", Pos: "voxel_leaf outlier_std", PosInt: "outlier_k",
                                    py(TableSegmentation): "table", py(RawCloud): "raw_cloud"},
                     "Normal estimation (k), downsampling leaf (m) and outlier removal (appendix B): the C++ "
                     "PrepareParams of the registration pipeline; the table segmentation.", "PrepareParams")
Coarse = section("Coarse", {py(bool): "enabled", Pos: "max_offset offset_step yaw_step_deg radius",
                            NonNeg: "max_yaw_deg"},
                 "Correlative x / y / yaw search before GICP (m, deg); the C++ PlanarSearchParams.",
                 "PlanarSearchParams")
Trust = section("Trust", {Pos: "inlier_distance max_rmse", Unit: "min_overlap",
                          Annotated[float, Field(ge=1)]: "max_condition"},
                "Thresholds of the registration quality report (m; shares in [0, 1]): the C++ TrustParams.",
                "TrustParams")
Registration = section("Registration", {
    Bounded: "max_iterations", PosInt: "max_inner_iterations", Pos: "max_correspondence_distance",
    NonNeg: "transformation_epsilon fitness_epsilon normal_scale", bool: "planar mahalanobis_per_step",
    Int3: "covariance_k min_points min_correspondences", py(Pos): "merge_leaf failure_ts",
    py(bool): "loop_planar exclude_table merge_degenerate", py(NonNeg): "free_margin", py(Unit): "max_free_share",
    Literal["gicp3p", "gicp6p"]: "method", Literal["feature", "xyz"]: "gate",
    Annotated[float, Field(gt=0, le=1)]: "covariance_epsilon", py(Coarse): "coarse", Trust: "trust",
    py(Annotated[float, Field(ge=1, le=10)]): "retry_distance_factor"},
    "GICP_3P / GICP_6P (3.5, appendix B): m; ``transformation_epsilon`` m^2 and 1 - cos.", "GicpParams")

Room = section("Room", {Vec2: "center_xy", Pos2: "size", Pos: "wall_height wall_thickness floor_thickness"})
TableDefaults = section("TableDefaults", {Vec2: "center_xy", float: "yaw_deg", Pos2: "size",
                                          Pos: "height top_thickness leg_width"})
SceneDefaults = section("SceneDefaults", {Room: "room", TableDefaults: "table", Vec2: "object_xy",
                                          PosVec3: "object_region"},
                        "Defaults of preset and YAML scenes (docs/scenes.md): room, table, object place, box O.")
#: the default view: azimuth deg, elevation deg, distance m
Scan = section("Scan", {tuple[float, Annotated[float, Field(gt=-90, lt=90)],
                               Annotated[float, Field(ge=0.05, le=10)]]: "view"})  # the Hokuyo sees 0.02 - 5.6 m
#: [start, stop) deg at ``bin_deg`` steps, or {values: [deg, ...]}
_Range = Union[tuple[float, float], Annotated[Mapping[str, tuple[float, ...]], Field(min_length=1)]]
Search = section("Search", {_Range: "roll_deg pitch_deg yaw_deg"}, "The orientation search's axes.")


class Grasp(Section):
    """Grasp planner (chapter 4, table 4.1; appendix A): m, deg; the C++ PlannerParams."""
    core_struct = "PlannerParams"
    __keys__ = {py(Names): "types", float: "normal_threshold", NonNeg: "box_margin", bool: "suppress_neighbours",
                Count: "quality_limit epsilon_limit", py(NonNeg): "table_tolerance", py(Search): "search", py(bool): "hand_check",
                py(float): "hand_table_margin", py(Count): "hand_max_points",
                py(Optional[Annotated[float, Field(ge=0, le=90)]]): "level_pinch_deg",
                Literal["auto", "fft", "sparse"]: "backend", Annotated[int, Field(lt=0)]: "penalty"}
    __checks__ = {"bin_deg must divide 180 (30, 15, 10, ...), got {s.bin_deg}":
                  lambda s: abs(180 / s.bin_deg - round(180 / s.bin_deg)) <= 1e-6,
                  "bin_tolerance_deg must be below bin_deg / 2": lambda s: s.bin_tolerance_deg < s.bin_deg / 2}
    gripper: py(Annotated[str, Field(min_length=1)])
    voxel: Annotated[Pos, Core("resolution")]
    bin_deg: Annotated[float, Field(gt=0, le=90), Core("bin_rad")]
    bin_tolerance_deg: Annotated[NonNeg, Core("bin_tolerance")]
    object_box: py(Union[Literal["auto"], PosVec3])
    box_center: py(Union[Literal["auto"], Vec3])
    max_memory_mib: Annotated[Pos, Core("max_memory_bytes", scale=2**20)]
    table: py(Union[Literal["auto", "none"], float, None])   # YAML null: none
    quality: Annotated[bool, Core("evaluate_quality")]
    friction: Annotated[NonNeg, Core("force_closure.friction")]
    cone_edges: Annotated[int, Field(ge=3), Core("force_closure.cone_edges")]
    patch_radius: Annotated[NonNeg, Core("force_closure.patch_radius")]
    patch_points: Annotated[int, Field(ge=3), Core("force_closure.patch_points")]
    task: py(Literal["none", "handover", "secure"])

    @model_validator(mode="after")
    def _axes(self) -> "Grasp":
        for axis in ("roll", "pitch", "yaw"):
            self.angles(axis)  # each axis holds at least one angle
        return self

    def angles(self, axis: str) -> tuple[float, ...]:
        """The search angles (rad) of ``axis`` (roll, pitch or yaw)."""
        value = getattr(self.search, axis + "_deg")
        if isinstance(value, Mapping):
            if set(value) != {"values"} or not value["values"]:
                raise ValueError(f"search.{axis}_deg must be {{values: [deg, ...]}} with at least one angle")
            return tuple(math.radians(v) for v in value["values"])
        step, out = math.radians(self.bin_deg), []
        while (a := math.radians(value[0]) + len(out) * step) < math.radians(value[1]) - 1e-9 * step:
            out.append(a)
        if not out:
            raise ValueError(f"search.{axis}_deg holds no angle: {list(value)}")
        return tuple(out)

    roll = property(lambda self: self.angles("roll"), doc="The search's rolls (rad).")
    pitch = property(lambda self: self.angles("pitch"), doc="The search's pitches (rad).")
    yaw = property(lambda self: self.angles("yaw"), doc="The search's yaws (rad).")
    table_height = property(lambda self: None if self.table in ("none", None) else self.table,
                            doc='``table`` as the planner takes it: "auto", None (no table filter) or m.')
    task_name = property(lambda self: None if self.task == "none" else self.task, doc="The task, None for none.")


_SensorModel = section("_SensorModel", {Pos: "max_range", Prob: "prob_hit prob_miss clamp_min clamp_max",
                                        Annotated[float, Field(ge=0.001, le=1.0)]: "resolution"},  # m
                       "An occupancy map's cell edge (m), log-odds sensor model (probabilities), max range (m).")
ObjectMap = section("ObjectMap", {Prob: "free_below occupied_above"},
                    "Object map M (2.8, 3.4.1; appendix B): the free / occupied thresholds of 3.4.1.",
                    "ObjectGridParams", base=_SensorModel)
Nbv = section("Nbv", {Annotated[int, Field(ge=1, le=10_000)]: "views", PosInt: "beam_stride line_stride", NonNeg: "inner_radius", Pos: "outer_radius",
                      Vec2: "height_range", Unit: "omega", Count: "min_count",
                      Literal["cr", "random", "frontier"]: "selector"},
              "NBV candidates (ring radii and heights m) and ranking (3.3, 3.4.2, 3.7.1).")


class WorldOctree(_SensorModel):
    """World octree W (2.7): leaf m, sensor model, max range m, the PowerBot footprint (x, y in
    B, m) notch-filtered up to ``footprint_height``, the self-filter boxes (m)."""
    core_struct = "WorldOctreeParams"
    __keys__ = {Prob: "occupancy_threshold initial_occupancy", py(float): "room_margin",
                py(Pos): "footprint_height", py(PosVec3): "wrist_box base_box"}
    footprint: py(Annotated[tuple[Vec2, ...], Field(min_length=3)])

    def footprint_box(self) -> tuple[Vec3, Vec3]:
        """Centre and size (B frame, m) of the box over the footprint: its x-y bounds, from the
        floor (z = 0 in B) to ``footprint_height``."""
        (x0, x1), (y0, y1) = ((min(c), max(c)) for c in zip(*self.footprint))
        h = self.footprint_height
        return ((x1 + x0) / 2, (y1 + y0) / 2, h / 2), (x1 - x0, y1 - y0, h)


Ik = section("Ik", {Pos: "position_tolerance orientation_tolerance_deg max_step_deg",
                    PosInt: "max_iterations max_attempts", NonNeg: "time_budget damping"},
             "IK tolerances (m, deg), iterations, attempts, time budget (s), damping, step (deg).", "IkParams")


class RobotSection(Section):
    """The robot (2.2, 2.6): URDF (default: the packaged one), thesis frames -> links, the arm's
    joints, the folded home and the open hand while the arm moves (deg), the URDF joints of
    ``physics.hand``'s fingers (a grasp type's pre-shape), extra collision padding (m), IK."""
    __checks__ = {"frames must map B, A, E and G to link names": lambda s: {"B", "A", "E", "G"} <= set(s.frames),
                  "home_deg needs one angle per arm joint": lambda s: len(s.home_deg) == len(s.arm_joints),
                  "hand_joints must name rotation (one joint) and thumb, finger_a, finger_b (proximal, distal)":
                      lambda s: set(s.hand_joints) == {"rotation", "thumb", "finger_a", "finger_b"}
                      and len(s.hand_joints["rotation"]) == 1
                      and all(len(s.hand_joints[f]) == 2 for f in ("thumb", "finger_a", "finger_b"))}
    urdf: Annotated[str, Field(min_length=1)]
    frames: Mapping[str, str]
    arm_joints: Annotated[Names, Field(min_length=1)]
    home_deg: tuple[float, ...]
    hand_open_deg: Mapping[str, float]
    hand_joints: Mapping[str, Names]
    collision_padding: NonNeg
    ik: Ik

    urdf_path = property(lambda self: None if self.urdf == "default" else self.urdf,
                         doc="The URDF file, None for the packaged one.")


Arm = section("Arm", {Pos: "time_limit", NonNeg: "simplify_time fine_resolution", PosInt: "goal_ik_attempts",
                      Annotated[float, Field(gt=0, lt=1)]: "motion_check_fraction"},
              "RRT-Connect: time limit and shortcutting (s), motion-check fraction, re-check step (m).",
              "ArmPlanParams")
Cartesian = section("Cartesian", {Pos: "step angle_step_deg max_joint_step_deg"},
                    "The straight line G_p -> G_f: waypoint step (m, deg), IK continuity (deg).", "CartesianParams")
Reach = section("Reach", {PosInt: "pregrasp_tries ik_attempts"}, "IK tries of the reach test.", "ReachParams")
ModellingBase = section("ModellingBase", {Bounded: "samples_per_view", Count: "keep_per_view"},
                        "Modelling base poses (2.9.1).")
Reservoir = section("Reservoir", {tuple[NonNeg, NonNeg, NonNeg]: "box", Pos: "spacing", PosInt: "keep"},
                    "Reservoir of base-pose clones: box (m), spacing (m), clones kept.", "ReservoirParams")
Costmap = section("Costmap", {Pos: "resolution max_height", NonNeg: "inflation_radius"},
                  "Navigation costmap (appendix B): cell, obstacle height and inflation radius (m).", "CostmapParams")
Navigation = section("Navigation", {Pos: "max_speed max_turn_rate_deg grasp_max_speed grasp_max_turn_rate_deg",
                                    bool: "footprint", NonNeg: "clearance_cost approach start_escape"},
                     "Speed limits (m/s, deg/s; 3.7.1) and footprint planning (m, cost a step).")
GraspBase = section("GraspBase", {Bounded: "samples", NonNeg: "inner_radius", Pos: "outer_radius"},
                    "Grasping base poses (2.9.2): samples in the annulus between the radii (m) around the object.",
                    checks={"outer_radius must exceed inner_radius": lambda s: s.outer_radius > s.inner_radius})
Planning = section("Planning", {NonNeg: "floor_clearance", Arm: "arm", Cartesian: "cartesian", Reach: "reach",
                                ModellingBase: "modelling_base", GraspBase: "grasp_base", Reservoir: "reservoir",
                                Costmap: "costmap", Navigation: "navigation"},
                   "Base poses, arm and base motion (2.9, 3.6, 3.7.1, appendix B); floor clearance m.")
