"""``LidarBackendParts``: a :class:`RobotBackend` whose lidars are the real drivers.

``RobotBackend`` and ``LidarScan`` (:mod:`taskgrasp.backend`) sit in the drivers' layer, below
the mission (docs/architecture.md), so the composition lives with the drivers: they return their
own :class:`~taskgrasp.drivers.LidarCloud`, converted here. A robot subclasses it,
passes a :class:`~taskgrasp.drivers.LidarRig`, and implements only its base, arm and hand
(``base_pose``, ``correct_base_pose``, ``arm_configuration``, ``move_base``, ``execute_arm``,
``grasp_and_lift``) and the wrist motion of a sweep (:meth:`sweep_wrist`). The drivers have no
base laser (no SICK LMS100 driver yet): ``has_base_laser`` is False and ``base_laser_scan``
raises :class:`~taskgrasp.backend.SensorUnavailableError`, so the mission localises with the
Velodyne turn alone.
"""

from __future__ import annotations

from abc import abstractmethod

import numpy as np

from taskgrasp.backend import LidarScan, RobotBackend, SensorUnavailableError
from taskgrasp.drivers.rig import LidarCloud, LidarRig
from taskgrasp.drivers.sweep import JointStates

__all__ = ["LidarBackendParts"]


def _scan(cloud: LidarCloud) -> LidarScan:
    return LidarScan(cloud.lidar, cloud.points_W, cloud.origins_W, cloud.duration_s)


class LidarBackendParts(RobotBackend):
    """``eye_in_hand_scan`` and ``velodyne_scan`` on the drivers of ``rig``; the sweep's lines
    are placed by the joint states :meth:`sweep_wrist` records; poses in W as the robot
    believes them (:meth:`base_pose`)."""

    def __init__(self, rig: LidarRig) -> None:
        self.rig = rig

    @abstractmethod
    def sweep_wrist(self, T_W_E: np.ndarray) -> JointStates:
        """Pans the wrist through the sweep centred on the (believed) sensor pose ``T_W_E`` (the
        arm already stands there) and returns the joint states recorded meanwhile, stamped on
        the host's monotonic clock (s)."""

    def eye_in_hand_scan(self, T_W_E: np.ndarray) -> LidarScan:
        cloud, _ = self.rig.sweep(self.base_pose(), lambda: self.sweep_wrist(T_W_E))
        return _scan(cloud)

    def velodyne_scan(self) -> LidarScan:
        return _scan(self.rig.turn(self.base_pose()))

    @property
    def has_base_laser(self) -> bool:
        """False: the drivers have no base laser (SICK LMS100) yet."""
        return False

    def base_laser_scan(self) -> LidarScan:
        """Raises SensorUnavailableError: no base-laser driver (the mission uses the Velodyne)."""
        raise SensorUnavailableError("the drivers have no base laser (SICK LMS100) driver: localise with the "
                                     "Velodyne turn")
