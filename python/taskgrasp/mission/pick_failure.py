"""Why a Pick attempt failed (figure 2.5): one class per place in the Pick state where an attempt
can end without a lift. The Pick state sets it on its outcome, the state machine writes it to the
transition out of Pick (``failure``, and ``grip`` for a lift the physics or the robot reports
failed), and the missions experiment counts attempts by it (docs/mission.md)."""

from __future__ import annotations

from taskgrasp.names import NameEnum

__all__ = ["PickFailure", "LIFT_TRIED"]


class PickFailure(NameEnum):
    """The failure class of one Pick attempt, in the order the attempt reaches them."""

    no_grasp = "no_grasp"                  #: the model had no usable grasp
    no_free_base = "no_free_base"          #: no grasping base pose sampled around the grasps is free in W
    no_ranked_base = "no_ranked_base"      #: no ranked base pose has a collision-free arm plan to its grasp
    navigation = "navigation"              #: the drive to the grasping base pose failed (goal, path, blocked)
    correction_view = "correction_view"    #: no correction-scan view reachable, or the arm's move there aborted
    laser_servoing = "laser_servoing"      #: the correction scan's registration was refused (3.6)
    unreachable_after_correction = "unreachable_after_correction"  #: no arm plan to the corrected grasp
    pre_grasp_aborted = "pre_grasp_aborted"  #: the arm's trajectory to G_p stopped short
    not_lifted = "not_lifted"              #: the hand closed and lifted without the object (``GripFailure``)
    collision = "collision"                #: the hand disturbed the scene: the mission ends


#: Classes after which the hand had gone to the object and closed (a lift tried), as opposed to
#: a Pick that found no plan, or a correction that failed, first.
LIFT_TRIED = (PickFailure.not_lifted, PickFailure.collision)
