"""The hardware backend the mission drives (thesis 2.2, 2.5): base, arm, gripper and lidars.

The state machine (:mod:`taskgrasp.mission`) only ever talks to a :class:`RobotBackend`;
:class:`taskgrasp.sim.robot.SimulatedRobot` implements it on the simulated scene, and a real
robot implements the same methods on its drivers. A backend that also knows where its sensor
really was (a simulator) implements :class:`GroundTruth` besides, for the model's evaluation. Everything the backend reports is what the robot can know: poses are
the believed (localised) ones in W, scans are expressed from the believed sensor pose. Poses
are (4, 4) ``T_W_<frame>``; arm configurations are the arm joints' values (rad, order of
``robot.arm_joints``); lengths m, times s.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from taskgrasp.errors import TaskgraspError
from taskgrasp.names import NameEnum

__all__ = ["BaseStatus", "ArmStatus", "GripFailure", "BaseMove", "ArmMove", "GripResult", "LidarScan", "RobotBackend",
           "GroundTruth", "SceneTruth", "SceneObjectTruth", "SensorUnavailableError"]


class SensorUnavailableError(TaskgraspError):
    """The backend has no such sensor (e.g. no base laser): the message names it. The mission
    asks ``has_base_laser`` first and then does without."""


class BaseStatus(NameEnum):
    """How a base motion ended."""

    arrived = "arrived"
    blocked = "blocked"        #: the base did not move: an obstacle the map did not hold
    collision = "collision"    #: the base or the folded arm touched something and stopped there


class GripFailure(NameEnum):
    """Why a grasp-and-lift failed."""

    collided = "collided"            #: the hand met something on its way to G_f
    knocked_over = "knocked_over"    #: the object fell before the lift
    missed = "missed"                #: the fingers closed on nothing
    slipped = "slipped"              #: the object left the hand during the lift or the hold
    others_pushed = "others_pushed"  #: another object was moved: a collision with the scene


class ArmStatus(NameEnum):
    """How an arm trajectory ended."""

    done = "done"
    aborted = "aborted"        #: stopped at q_end without touching anything (a missed waypoint)
    collision = "collision"    #: the arm touched the scene


@dataclass(frozen=True)
class BaseMove:
    """A base motion: ``status`` arrived, blocked (the base did not move: an obstacle the map
    did not hold) or collision (the base or the folded arm touched something on the way and
    stopped there); ``contact`` what was touched, if anything (also on an arrival, when the
    backend only reports it); ``T_W_B`` the believed pose at the end; ``duration_s`` the
    motion time."""

    status: BaseStatus
    T_W_B: np.ndarray
    duration_s: float
    message: str = ""
    contact: str | None = None

    @property
    def arrived(self) -> bool:
        return self.status is BaseStatus.arrived


@dataclass(frozen=True)
class ArmMove:
    """An arm trajectory: ``status`` done, aborted (the arm stopped at ``q_end`` without
    touching anything: a joint missed its waypoint) or collision (the arm touched the scene:
    ``contact`` says where); ``duration_s`` the motion time."""

    status: ArmStatus
    q_end: np.ndarray
    duration_s: float
    contact: str | None = None
    message: str = ""

    @property
    def done(self) -> bool:
        return self.status is ArmStatus.done


@dataclass(frozen=True)
class GripResult:
    """Closing the hand at the final grasp pose and lifting (4.8.2): ``success`` the object
    was raised ``lift_m`` (m) and is held; ``failure`` None or a :class:`GripFailure`;
    ``collision`` whether the hand or the lift
    disturbed the scene beyond the grasped object's own motion; ``duration_s`` motion time;
    ``details`` the backend's own record (JSON-ready)."""

    success: bool
    lift_m: float
    failure: GripFailure | None
    collision: bool
    duration_s: float
    details: dict


@dataclass(frozen=True)
class LidarScan:
    """Returns ``points_W`` (N, 3) and their ray origins ``origins_W`` (N, 3) in W as the robot
    believes it, from ``lidar`` (velodyne, eye_in_hand or sick: the base laser), taking
    ``duration_s``."""

    lidar: str
    points_W: np.ndarray
    origins_W: np.ndarray
    duration_s: float


class RobotBackend(ABC):
    """What the mission needs of a mobile manipulator. Implementations must never move base
    and arm together (table 2.1, "not possible")."""

    @abstractmethod
    def base_pose(self) -> np.ndarray:
        """The believed base pose T_W_B (localisation)."""

    @abstractmethod
    def arm_configuration(self) -> np.ndarray:
        """The arm's current values (rad)."""

    @abstractmethod
    def move_base(self, waypoints: np.ndarray, duration_s: float, grasping: bool = False,
                  short: bool = False) -> BaseMove:
        """Drives along planned (K, 3) (x, y, yaw) waypoints in W, the last one the goal; the
        planner's ``duration_s`` is the expected time; ``grasping``: the drive to a grasping
        base pose (slower limits, 3.7.1); ``short``: the short move to a corrected base pose
        (3.6), ended within the grasping tolerance. The arm must be folded."""

    @abstractmethod
    def execute_arm(self, path: np.ndarray, duration_s: float) -> ArmMove:
        """Follows a planned (K, 6) joint path (rad) starting at the current configuration;
        ``duration_s`` at the joints' velocity limits."""

    @abstractmethod
    def eye_in_hand_scan(self, T_W_E: np.ndarray) -> LidarScan:
        """One wrist-lidar sweep with the arm at the configuration whose (believed) sensor pose is
        ``T_W_E``."""

    @abstractmethod
    def velodyne_scan(self) -> LidarScan:
        """One Velodyne turn from the mast at the current base pose."""

    @abstractmethod
    def correct_base_pose(self, T_W_B: np.ndarray) -> None:
        """Tells the base its localised pose T_W_B (4, 4, W): from now on the believed pose, so
        :meth:`base_pose`, every later scan and every motion are expressed from it (on a real
        robot: the localisation's pose estimate reset, e.g. an ``initialpose``). Raises
        InvalidInputError for a non-rigid or non-finite pose."""

    @property
    def has_base_laser(self) -> bool:
        """Whether :meth:`base_laser_scan` works (a 2-D laser on the base, the SICK LMS100)."""
        return False

    def base_laser_scan(self) -> LidarScan:
        """One scan of the base's 2-D laser (``lidar`` "sick") from the current base pose.
        Raises :class:`SensorUnavailableError` when the backend has none (the default)."""
        raise SensorUnavailableError(f"{type(self).__name__} has no base laser: localise with the Velodyne turn")

    @abstractmethod
    def grasp_and_lift(self, grasp_type: str, T_W_Gp: np.ndarray, T_W_Gf: np.ndarray,
                       approach_path: np.ndarray | None = None) -> GripResult:
        """From the pre-grasp G_p (the hand open there), the straight line to G_f (the planned
        (K, 6) joint path ``approach_path``), closing every finger and lifting (believed poses
        in W). When the lift fails without a collision, the robot puts the object down where it
        was lifted from, opens the hand and backs out to G_p before returning (the arm then
        stands at ``approach_path[0]``): the mission goes on modelling and picking."""


@runtime_checkable
class GroundTruth(Protocol):
    """What only a simulator knows: where the sensor really is when the robot believes it at
    ``T_W_E`` (W, (4, 4)). The mission uses it, when the backend offers it, for the truth-based
    figures of the model (registration and object errors); a real robot has none."""

    def true_sensor_pose(self, T_W_E: np.ndarray) -> np.ndarray: ...


class SceneObjectTruth(Protocol):
    """One object of a simulated scene as the mission may read it: its name, true pose
    T_W_O (4, 4) and box dimensions (3,) m."""

    name: str
    T_W_O: np.ndarray
    dimensions: np.ndarray


class SceneTruth(Protocol):
    """What the mission reads of a simulated scene, when it has one (the evaluation's truth,
    the target's designation, the box O): never needed on a real robot."""

    name: str

    @property
    def objects(self) -> list[SceneObjectTruth]: ...

    @property
    def object_region(self) -> tuple[np.ndarray, np.ndarray]: ...
