"""The autonomous mission (thesis chapter 2, 3.6, 3.7.4, 4.8.2; docs/mission.md): the state
machine Clear Room / Model / Pick / Navigation / End on a :class:`RobotBackend`, the mission
result and its HTML report. The simulated robot lives in :mod:`taskgrasp.sim.robot`;
:func:`taskgrasp.simulation.simulated_mission` puts the two together."""

from taskgrasp.backend import (ArmMove, ArmStatus, BaseMove, BaseStatus, GripFailure, GripResult, GroundTruth, LidarScan,
                               RobotBackend)
from taskgrasp.mission.machine import TASKS, Mission
from taskgrasp.mission.pick_failure import PickFailure
from taskgrasp.mission.result import JSON_KEYS, MissionEnd, MissionResult

__all__ = ["Mission", "MissionResult", "MissionEnd", "PickFailure", "JSON_KEYS", "TASKS", "RobotBackend", "GroundTruth", "BaseMove",
           "BaseStatus", "ArmMove", "ArmStatus", "GripResult", "GripFailure", "LidarScan"]
