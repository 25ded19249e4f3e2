"""taskgrasp: autonomous task-based grasping of unknown objects by a mobile manipulator.

The C++ core (``taskgrasp._core``) is wrapped here in typed classes. Frames follow the thesis
(W world, B base, E eye-in-hand sensor, G gripper, O object box); ``T_W_B`` maps frame B
coordinates into W; SI units everywhere.
"""

from taskgrasp import _core
from taskgrasp.cloud import PointCloud
from taskgrasp.config import Config, default_config, load_config
from taskgrasp.errors import (
    FileIOError,
    InvalidInputError,
    MalformedFileError,
    ResourceLimitError,
    TaskgraspError,
    UnknownNameError,
)
from taskgrasp.grasp import Grasp, GraspPlan, GraspPlanner, GripperModel
from taskgrasp.sim import Scan, Scene

__version__ = "0.1.0"

__all__ = [
    "PointCloud",
    "Scene",
    "Scan",
    "GraspPlanner",
    "GraspPlan",
    "Grasp",
    "GripperModel",
    "Config",
    "default_config",
    "load_config",
    "TaskgraspError",
    "InvalidInputError",
    "UnknownNameError",
    "MalformedFileError",
    "ResourceLimitError",
    "FileIOError",
    "_core",
]
