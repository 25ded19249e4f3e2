"""Grasp planning for several grasp types on partial point clouds (thesis chapter 4).

``GripperModel`` describes a gripper's grasp types as data; ``GraspPlanner(gripper).plan(cloud)``
returns a ``GraspPlan`` of ``Grasp`` poses in W with their statistics.
"""

from taskgrasp.grasp.gripper import ConstraintBox, ContactVector, GraspType, GripperModel
from taskgrasp.grasp.planner import TASKS, Grasp, GraspPlan, GraspPlanner, TablePlaneUsed

__all__ = [
    "ContactVector",
    "ConstraintBox",
    "GraspType",
    "GripperModel",
    "GraspPlanner",
    "GraspPlan",
    "Grasp",
    "TablePlaneUsed",
    "TASKS",
]
