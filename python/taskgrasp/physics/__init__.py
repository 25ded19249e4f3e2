"""Physics grasp trials in MuJoCo (thesis 4.8.2): ``GraspTrial(scene, gripper).run(grasp,
seed=..., pose_error=...)`` executes a planned grasp (open hand at G_p, straight line to G_f,
close, lift 10 cm, hold 2 s) and returns a ``TrialResult``. Modelling choices: docs/physics.md.
"""

from taskgrasp.physics.convex import ConvexPiece, coacd_pieces, convex_pieces
from taskgrasp.physics.hand import T_P_G, HandPosture, hand_posture
from taskgrasp.physics.model import PhysicsModel, build_model
from taskgrasp.physics.noise import perturb_grasp
from taskgrasp.physics.stats import wilson_interval
from taskgrasp.physics.trial import FAILURES, GraspTrial, TrialFailure, TrialResult
from taskgrasp.physics.reconstruction import ReconstructionCheck, check_raw_plan, checked_first, reconstruction_lifts

__all__ = [
    "FAILURES",
    "TrialFailure",
    "T_P_G",
    "ConvexPiece",
    "GraspTrial",
    "HandPosture",
    "PhysicsModel",
    "ReconstructionCheck",
    "TrialResult",
    "build_model",
    "check_raw_plan",
    "checked_first",
    "coacd_pieces",
    "convex_pieces",
    "hand_posture",
    "perturb_grasp",
    "reconstruction_lifts",
    "wilson_interval",
]
