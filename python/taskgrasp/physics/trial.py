"""``GraspTrial``: one grasp executed in MuJoCo as in the thesis's experiment 6 (4.8.2): the
open hand at the pre-grasp pose G_p, a straight line to the final grasp pose G_f, every finger
motor closing at once, a 10 cm lift and a 2 s hold; the result says whether the object was
lifted and stayed in the hand, whether it was pushed before the fingers closed, the contacts
per finger and the reason for a failure. Poses are (4, 4) T_W_G in W; SI units."""

from __future__ import annotations

import enum
import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import mujoco
import numpy as np

from taskgrasp.config import Config, default_config
from taskgrasp.errors import InvalidInputError, UnknownNameError
from taskgrasp.geometry import as_pose
from taskgrasp.inputs import as_seed
from taskgrasp.grasp import Grasp, GripperModel
from taskgrasp.grasp.grasps_file import MAX_APPROACH
from taskgrasp.physics.hand import FINGERS, T_P_G, HandPosture, hand_posture
from taskgrasp.physics.model import PhysicsModel, build_model, quat_from_matrix
from taskgrasp.physics.noise import parse_pose_error, perturb_grasp

__all__ = ["FAILURES", "GraspTrial", "TrialFailure", "TrialResult"]


class TrialFailure(enum.Enum):
    """Why a trial failed, in the order the reasons are judged (see TrialResult.failure)."""

    collided = enum.auto()
    knocked_over = enum.auto()
    missed = enum.auto()
    slipped = enum.auto()


#: The failure reasons' names, in the order they are judged (the keys of the JSON summaries).
FAILURES = tuple(f.name for f in TrialFailure)


@dataclass(frozen=True)
class TrialResult:
    """Outcome of one trial.

    - ``success``: the palm reached G_f (within ``collision_lag``), and the object rose at least
      ``physics.trial.success_lift`` (0.09 m) and is still held by the hand (touching a finger,
      off the table) at the end of the hold.
    - ``lift_m``: rise of the object's centre of mass at the end of the hold (m).
    - ``pushed`` (a push or bump, table 4.3): before the lift the object moved more than
      ``push_distance`` (0.01 m) or tilted more than ``tip_deg``; ``push_m`` / ``tilt_deg`` are
      the largest displacement (m) and tilt (deg) before the lift.
    - ``failure``: None on success, else a :class:`TrialFailure`: ``collided`` (the approach
      was blocked, the palm stopping more than ``collision_lag`` short of G_f, or it drove the
      object more than ``collision_push``), ``knocked_over`` (tilted past ``knocked_over_deg``
      before the lift), ``missed`` (after closing, the thumb or both fingers do not touch the
      object) or ``slipped`` (held after closing, but not lifted or lost during the lift or
      hold).
    - ``contacts``: contact points with the object per finger (thumb, finger_a, finger_b) and the
      palm when the fingers have closed; ``contacts_end`` the same at the end of the hold.
    - ``approach_lag_m``: palm distance from G_f at the end of the approach; ``approach_push_m``
      the object's displacement during the approach; ``others_push_m`` the largest displacement
      of any other object of the scene before the lift (a neighbour bumped); ``max_weld_force_n``
      the largest force the soft weld applied to the palm during the approach (N).
    - ``T_W_Gf`` / ``T_W_Gp``: the poses executed (with the pose error); ``pose_error`` the
      error's (m, deg); ``object`` / ``mass_kg`` the grasped object; ``sim_time_s`` simulated;
      ``start_penetration_m`` how deep the open hand at G_p overlapped anything (a trial whose
      hand starts more than ``start_penetration`` inside an object or the table is not simulated:
      it fails as ``collided`` with ``sim_time_s`` 0).
    - ``released``: the failed lift was followed by the put-back (``run(release=True)``), whose
      time is in ``sim_time_s`` and whose bumps of other objects are in ``others_push_m``;
      ``object_poses_end``: T_W_O (4, 4 lists) of every object when the trial ended (at rest
      after a put-back).
    """

    grasp_type: str
    object: str
    success: bool
    lift_m: float
    pushed: bool
    push_m: float
    tilt_deg: float
    failure: TrialFailure | None
    contacts: dict[str, int]
    contacts_end: dict[str, int]
    approach_lag_m: float
    approach_push_m: float
    others_push_m: float
    max_weld_force_n: float
    mass_kg: float
    seed: int
    pose_error: tuple[float, float]
    T_W_Gf: np.ndarray = field(repr=False)
    T_W_Gp: np.ndarray = field(repr=False)
    sim_time_s: float = 0.0
    start_penetration_m: float = 0.0
    released: bool = False
    object_poses_end: dict[str, list] | None = field(default=None, repr=False)

    @property
    def collided(self) -> bool:
        """The trial failed because the approach was blocked or drove the object away."""
        return self.failure is TrialFailure.collided

    @property
    def failure_name(self) -> str | None:
        """``failure``'s name (None on success): what the JSON outputs write."""
        return None if self.failure is None else self.failure.name

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["failure"] = self.failure_name
        d["T_W_Gf"] = np.asarray(self.T_W_Gf).tolist()
        d["T_W_Gp"] = np.asarray(self.T_W_Gp).tolist()
        d["pose_error"] = list(self.pose_error)
        return d


def _grasp_poses(grasp: Any) -> tuple[str, np.ndarray, np.ndarray]:
    if isinstance(grasp, Grasp):
        t, Gf, Gp = grasp.type, grasp.T_W_Gf, grasp.T_W_Gp
    elif isinstance(grasp, Mapping):
        for key in ("type", "T_W_Gf", "T_W_Gp"):
            if key not in grasp:
                raise InvalidInputError(
                    f"a grasp needs type, T_W_Gf and T_W_Gp; '{key}' is missing"
                )
        t, Gf, Gp = grasp["type"], grasp["T_W_Gf"], grasp["T_W_Gp"]
    else:
        raise InvalidInputError(
            f"a grasp must be a taskgrasp Grasp or a mapping with type, T_W_Gf and "
            f"T_W_Gp, got {type(grasp).__name__}"
        )
    return str(t), as_pose(Gf, "T_W_Gf"), as_pose(Gp, "T_W_Gp")


_UNSTABLE = (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL, mujoco.mjtWarning.mjWARN_BADQACC)
_log = logging.getLogger(__name__)


def _log_mujoco_warning(text: str) -> None:
    # MuJoCo prints its warnings to stderr by default; here they go to the log, and the ones
    # that mean the simulation diverged end the trial as a typed error (_check_stable).
    _log.info("MuJoCo: %s", text)


mujoco.set_mju_user_warning(_log_mujoco_warning)


def _check_stable(d: mujoco.MjData, obj: str) -> None:
    """InvalidInputError once MuJoCo found NaN, infinite or huge positions, velocities or
    accelerations (it resets the state and would go on simulating a different scene): the model
    (a mesh far too large or small, an extreme mass) is not one a trial can run on."""
    if any(d.warning[w].number for w in _UNSTABLE):
        raise InvalidInputError(f"the physics of the trial on '{obj}' went unstable at t = {d.time:.3f} s "
                                "(NaN or huge accelerations): check the scene's mesh sizes and scales")


def _tilt(R0: np.ndarray, R: np.ndarray) -> float:
    """Angle (rad) by which the world's up direction moved in the body frame: a tilt off the
    rest pose, blind to spins about the vertical."""
    u0, u = R0[2, :], R[2, :]
    return math.acos(max(-1.0, min(1.0, float(u0 @ u))))


class GraspTrial:
    """Physics trials of grasps on ``scene`` (a taskgrasp Scene) with ``gripper`` (a
    GripperModel or a name; its grasp types must be shaped by ``physics.hand.types``: the SDH's
    lateral, tripodal, power). The MuJoCo model is built once; every :meth:`run` starts from
    the scene's initial state, so runs are independent and a seed gives the same result.

    Raises DecompositionError when an object mesh cannot be split into convex pieces."""

    def __init__(
        self, scene, gripper: GripperModel | str = "sdh", config: Config | None = None
    ) -> None:
        self.config = config or default_config()
        self.cfg = self.config.physics
        self.scene = scene
        self.gripper = gripper if isinstance(gripper, GripperModel) else GripperModel.named(gripper)
        self.physics: PhysicsModel = build_model(scene, self.cfg)
        m = self.physics.model
        self._steps = int(round(self.cfg.control_period / self.cfg.timestep))
        self._T_G_P = np.linalg.inv(T_P_G(self.cfg.hand))
        owner = np.full(m.ngeom, -1, dtype=int)
        self._owners = list(FINGERS) + ["palm"]
        for k, f in enumerate(self._owners):
            owner[self.physics.finger_geoms[f]] = k
        self._owner = owner
        self._weld = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, "palm_weld")
        self._is_table = np.zeros(m.ngeom, dtype=bool)
        self._is_table[self.physics.table_geoms] = True
        self._settle()
        self._joint_qpos = {
            j: int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)])
            for j in ["finger_a_rotation", "finger_b_rotation"]
            + [f"{f}_{k}" for f in FINGERS for k in ("proximal", "distal")]
        }

    # -- helpers ------------------------------------------------------------------------------
    def _settle(self) -> None:
        """Let the objects come to rest on the table once, with the hand parked far above; every
        run starts from this state. Objects resting on a vertex or an edge of their facets (a
        lying can, the balls) rock onto a face over a second or two: settling them here keeps
        that motion out of every trial's push measurement. Stops when every object moved slower
        than ``rest_speed`` (m/s) and ``rest_spin`` (rad/s) for 0.1 s after at least ``rest_min``
        (a body balanced on an edge starts still), or after ``rest_max``."""
        m, tc = self.physics.model, self.cfg.trial
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        self._come_to_rest(d, lambda: mujoco.mj_step(m, d, nstep=self._steps), tc.rest_min)
        #: Simulated seconds the scene took to come to rest (<= rest_max).
        self.settle_s = float(d.time)
        self._rest_qpos = {
            n: d.qpos[self.physics.object_qpos[n] : self.physics.object_qpos[n] + 7].copy()
            for n in self.object_names
        }

    def _object_poses(self, d: mujoco.MjData) -> dict[str, list]:
        """T_W_O (4, 4, as lists) of every object body in ``d`` (a body's frame is its scene
        element's frame O)."""
        out = {}
        for n, b in self.physics.object_bodies.items():
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = d.xmat[b].reshape(3, 3), d.xpos[b]
            out[n] = T.tolist()
        return out

    def _come_to_rest(self, d: mujoco.MjData, advance, min_s: float = 0.0) -> None:
        """Calls ``advance`` (one control period) until every object moved slower than
        ``rest_speed`` (m/s) and ``rest_spin`` (rad/s) for 0.1 s after at least ``min_s`` (a
        body balanced on an edge starts still), or for ``rest_max`` s at most."""
        m, tc = self.physics.model, self.cfg.trial
        dofs = [int(m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)]) for n in self.object_names]
        calm, needed, t0 = 0, max(1, int(round(0.1 / self.cfg.control_period))), d.time
        while d.time - t0 < tc.rest_max and (calm < needed or d.time - t0 < min_s):
            advance()
            still = all(np.linalg.norm(d.qvel[a:a + 3]) < tc.rest_speed
                        and np.linalg.norm(d.qvel[a + 3:a + 6]) < tc.rest_spin for a in dofs)
            calm = calm + 1 if still else 0

    def _initial_state(self) -> mujoco.MjData:
        d = mujoco.MjData(self.physics.model)
        for n, q in self._rest_qpos.items():
            a = self.physics.object_qpos[n]
            d.qpos[a : a + 7] = q
        return d

    @property
    def object_names(self) -> list[str]:
        return list(self.physics.object_bodies)

    def target_for(self, T_W_Gf: np.ndarray) -> str:
        """The object whose centre of mass is nearest the grasp centre of T_W_Gf."""
        d = self._initial_state()
        mujoco.mj_forward(self.physics.model, d)
        p = T_W_Gf[:3, 3]
        return min(
            self.object_names,
            key=lambda n: float(np.linalg.norm(d.xipos[self.physics.object_bodies[n]] - p)),
        )

    def _set_palm(self, d: mujoco.MjData, T_W_P: np.ndarray) -> None:
        a = self.physics.palm_qpos
        q = quat_from_matrix(T_W_P[:3, :3])
        d.qpos[a : a + 3], d.qpos[a + 3 : a + 7] = T_W_P[:3, 3], q
        d.mocap_pos[self.physics.mocap], d.mocap_quat[self.physics.mocap] = T_W_P[:3, 3], q

    def _ctrl(self, d: mujoco.MjData, posture: HandPosture, s: float) -> None:
        """Set-points at closing fraction s in [0, 1] (all motors at once)."""
        act = self.physics.actuators
        d.ctrl[act["finger_rotation"]] = posture.rotation
        for f, (q1, q2) in posture.at(s).items():
            d.ctrl[act[f"{f}_proximal"]] = q1
            d.ctrl[act[f"{f}_distal"]] = q2

    def _contacts(self, d: mujoco.MjData, obj: str) -> tuple[dict[str, int], bool, bool]:
        """Contacts of the object per hand part; whether the hand touches the table; whether the
        object touches the table."""
        counts = {k: 0 for k in self._owners}
        n = d.ncon
        if n == 0:
            return counts, False, False
        pairs = np.asarray(d.contact.geom[:n], dtype=int)
        geoms = self.physics.object_geoms[obj]
        is_obj = np.isin(pairs, geoms)
        own = self._owner[pairs]
        hand_obj = (is_obj[:, 0] & (own[:, 1] >= 0)) | (is_obj[:, 1] & (own[:, 0] >= 0))
        for i in np.flatnonzero(hand_obj):
            k = own[i, 1] if is_obj[i, 0] else own[i, 0]
            counts[self._owners[k]] += 1
        tab = self._is_table[pairs]
        hand_table = bool(np.any((tab[:, 0] & (own[:, 1] >= 0)) | (tab[:, 1] & (own[:, 0] >= 0))))
        obj_table = bool(np.any((tab[:, 0] & is_obj[:, 1]) | (tab[:, 1] & is_obj[:, 0])))
        return counts, hand_table, obj_table

    def _hand_penetration(self, d: mujoco.MjData) -> float:
        """Deepest overlap (m, >= 0) between a hand geom and anything else."""
        n = d.ncon
        if n == 0:
            return 0.0
        pairs = np.asarray(d.contact.geom[:n], dtype=int)
        hand = (self._owner[pairs] >= 0).any(axis=1)
        dist = np.asarray(d.contact.dist[:n])
        return float(max(0.0, -dist[hand].min())) if hand.any() else 0.0

    def _weld_force(self, d: mujoco.MjData) -> float:
        rows = np.flatnonzero(
            (np.asarray(d.efc_type[: d.nefc]) == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
            & (np.asarray(d.efc_id[: d.nefc]) == self._weld)
        )
        return float(np.linalg.norm(d.efc_force[rows[:3]])) if len(rows) else 0.0

    def _lowest_z(self, d: mujoco.MjData, obj: str) -> float:
        m = self.physics.model
        z = math.inf
        for g in self.physics.object_geoms[obj]:
            k = int(m.geom_dataid[g])
            v = m.mesh_vert[m.mesh_vertadr[k] : m.mesh_vertadr[k] + m.mesh_vertnum[k]]
            z = min(z, float(np.min(v @ d.geom_xmat[g].reshape(3, 3)[2, :] + d.geom_xpos[g][2])))
        return z

    def rest(self, duration: float) -> dict[str, dict[str, float]]:
        """Simulate the scene for ``duration`` s with the hand parked far away (a stability
        check): per object the displacement of its centre of mass (``drift_m``), its tilt
        (``tilt_deg``) and the height of its lowest point at the end (``bottom_z``, m in W)."""
        if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
            raise InvalidInputError(
                f"duration must be a positive number of seconds, got {duration!r}"
            )
        m = self.physics.model
        d = mujoco.MjData(
            m
        )  # the scene as built, not the settled state: this measures the settling too
        mujoco.mj_forward(m, d)
        start = {
            n: (d.xipos[b].copy(), d.xmat[b].reshape(3, 3).copy())
            for n, b in self.physics.object_bodies.items()
        }
        mujoco.mj_step(m, d, nstep=max(1, int(round(duration / self.cfg.timestep))))
        out = {}
        for n, b in self.physics.object_bodies.items():
            c0, R0 = start[n]
            out[n] = {
                "drift_m": float(np.linalg.norm(d.xipos[b] - c0)),
                "tilt_deg": math.degrees(_tilt(R0, d.xmat[b].reshape(3, 3))),
                "bottom_z": self._lowest_z(d, n),
            }
        return out

    # -- the trial ----------------------------------------------------------------------------
    def run(
        self,
        grasp: Grasp | Mapping[str, Any],
        seed: int = 0,
        pose_error: Sequence[float] | None = None,
        target: str | None = None,
        release: bool = False,
    ) -> TrialResult:
        """Execute ``grasp`` (a Grasp, or a mapping with ``type``, ``T_W_Gf``, ``T_W_Gp`` as
        written by ``taskgrasp plan``). ``pose_error`` = (position m, orientation deg) is
        added to both poses, drawn from ``seed`` (noise.py); ``target`` names the object
        (default: the one nearest the grasp centre). ``release``: when the lift fails (not
        when it was never simulated), the hand then puts the object down where it was
        lifted from, opens and backs out to G_p, and the objects settle (what a robot does
        before it tries again; ``object_poses_end`` is then where they came to rest).

        Raises InvalidInputError for poses that are not rigid transforms or a bad pose error,
        UnknownNameError for a grasp type the gripper or the hand does not have, or an unknown
        target object."""
        grasp_type, Gf, Gp = self.check(grasp)
        posture = hand_posture(self.cfg.hand, grasp_type)
        err = parse_pose_error(pose_error)
        seed = as_seed(seed)
        Gf, Gp = perturb_grasp(Gf, Gp, err, np.random.default_rng(int(seed)))
        if target is None:
            target = self.target_for(Gf)
        elif target not in self.physics.object_bodies:
            raise UnknownNameError(
                f"no object '{target}' in scene '{self.scene.name}' "
                f"(objects: {', '.join(self.object_names)})"
            )
        return self._simulate(grasp_type, posture, Gf, Gp, target, int(seed), err, bool(release))

    def check(self, grasp: Grasp | Mapping[str, Any]) -> tuple[str, np.ndarray, np.ndarray]:
        """(type, T_W_Gf, T_W_Gp) of a grasp that :meth:`run` can simulate; the errors ``run``
        raises for it otherwise, without simulating (a batch checks every grasp first)."""
        grasp_type, Gf, Gp = _grasp_poses(grasp)
        self.gripper.type(grasp_type)  # UnknownNameError for a type the gripper lacks
        self._check_reachable(grasp_type, Gf, Gp)
        return grasp_type, Gf, Gp

    def _check_reachable(self, name: str, Gf: np.ndarray, Gp: np.ndarray) -> None:
        """The simulated time is bounded by the grasp's geometry: G_f inside the scene's box
        (every element, grown by a hand's reach) and G_p at most MAX_APPROACH (1 m) from G_f,
        so the straight-line approach lasts at most that long at the approach speed (a test may
        start further back than the type's approach distance, to push through an object)."""
        gap = float(np.linalg.norm(Gp[:3, 3] - Gf[:3, 3]))
        if gap > MAX_APPROACH:
            raise InvalidInputError(f"a '{name}' grasp with T_W_Gp {gap:.3g} m from T_W_Gf; a pre-grasp stands at "
                                    f"most {MAX_APPROACH:g} m back")
        lo, hi = self._scene_box
        if np.any(Gf[:3, 3] < lo) or np.any(Gf[:3, 3] > hi):
            raise InvalidInputError(f"a grasp at {np.round(Gf[:3, 3], 3).tolist()} m lies outside scene "
                                    f"'{self.scene.name}' ({np.round(lo, 2).tolist()} .. {np.round(hi, 2).tolist()} m)")

    @property
    def _scene_box(self) -> tuple[np.ndarray, np.ndarray]:
        pts = [np.asarray(p.vertices) @ np.asarray(e.T_W_O)[:3, :3].T + np.asarray(e.T_W_O)[:3, 3]
               for e in self.scene.core.elements for p in e.parts]
        allp = np.vstack(pts)
        return allp.min(axis=0) - 0.5, allp.max(axis=0) + 0.5

    def _simulate(
        self,
        grasp_type: str,
        posture: HandPosture,
        Gf: np.ndarray,
        Gp: np.ndarray,
        obj: str,
        seed: int,
        err: tuple[float, float],
        release: bool = False,
    ) -> TrialResult:
        m, tc = self.physics.model, self.cfg.trial
        hand = self.cfg.hand
        for f in ("finger_a", "finger_b"):
            for j, limit in (("proximal", hand.proximal_torque), ("distal", hand.distal_torque)):
                lim = limit * posture.finger_torque_scale
                m.actuator_forcerange[self.physics.actuators[f"{f}_{j}"]] = (-lim, lim)
        d = self._initial_state()
        P_f, P_p = Gf @ self._T_G_P, Gp @ self._T_G_P
        self._set_palm(d, P_p)
        for j, (name, value) in enumerate(self._initial_joints(posture).items()):
            d.qpos[self._joint_qpos[name]] = value
        self._ctrl(d, posture, 0.0)
        mujoco.mj_forward(m, d)
        body, palm = self.physics.object_bodies[obj], self.physics.palm_body
        depth = self._hand_penetration(d)
        if depth > tc.start_penetration:
            # The open hand at G_p already overlaps an object or the table: the approach cannot
            # start (a real arm could not be there). Simulating would only resolve the overlap
            # with a violent push, so the trial ends here as a collision.
            zero = {k: 0 for k in self._owners}
            return TrialResult(
                grasp_type=grasp_type,
                object=obj,
                success=False,
                lift_m=0.0,
                pushed=False,
                push_m=0.0,
                tilt_deg=0.0,
                failure=TrialFailure.collided,
                contacts=zero,
                contacts_end=dict(zero),
                approach_lag_m=float(np.linalg.norm(P_f[:3, 3] - P_p[:3, 3])),
                approach_push_m=0.0,
                others_push_m=0.0,
                max_weld_force_n=0.0,
                mass_kg=self.physics.object_mass[obj],
                seed=seed,
                pose_error=err,
                T_W_Gf=Gf,
                T_W_Gp=Gp,
                sim_time_s=0.0,
                start_penetration_m=depth,
                object_poses_end=self._object_poses(d),
            )
        dt = self.cfg.control_period

        def step(target_pos: np.ndarray) -> None:
            p = d.xpos[palm]
            delta = target_pos - p
            n = float(np.linalg.norm(delta))
            lead = self.cfg.hand.max_lead
            d.mocap_pos[self.physics.mocap] = target_pos if n <= lead else p + delta * (lead / n)
            mujoco.mj_step(m, d, nstep=self._steps)
            _check_stable(d, obj)

        def ticks(duration: float) -> int:
            return max(1, int(math.ceil(duration / dt - 1e-9)))

        # Settle: the objects come to rest on the table before the hand moves.
        for _ in range(ticks(tc.settle_time)) if tc.settle_time > 0 else ():
            step(P_p[:3, 3])
        c0, R0 = d.xipos[body].copy(), d.xmat[body].reshape(3, 3).copy()
        others = [b for n, b in self.physics.object_bodies.items() if n != obj]
        others0 = d.xipos[others].copy()
        push, tilt, others_push = 0.0, 0.0, 0.0

        def track() -> None:
            nonlocal push, tilt, others_push
            push = max(push, float(np.linalg.norm(d.xipos[body] - c0)))
            tilt = max(tilt, _tilt(R0, d.xmat[body].reshape(3, 3)))
            if others:
                moved = np.linalg.norm(d.xipos[others] - others0, axis=1)
                others_push = max(others_push, float(moved.max()))

        # Approach: straight line G_p -> G_f at the approach speed.
        distance = float(np.linalg.norm(P_f[:3, 3] - P_p[:3, 3]))
        n_app = ticks(distance / tc.approach_speed)
        touched, weld_force = False, 0.0
        for k in range(1, n_app + 1):
            step(P_p[:3, 3] + (P_f[:3, 3] - P_p[:3, 3]) * (k / n_app))
            counts, hand_table, _ = self._contacts(d, obj)
            touched = touched or hand_table or any(counts.values())
            weld_force = max(weld_force, self._weld_force(d))
            track()
        for _ in range(ticks(tc.dwell_time)) if tc.dwell_time > 0 else ():
            step(P_f[:3, 3])
            weld_force = max(weld_force, self._weld_force(d))
            track()
        lag = float(np.linalg.norm(d.xpos[palm] - P_f[:3, 3]))
        approach_push = push
        # Close: every motor at once from open to the closing target, then let the grip settle.
        n_close = ticks(tc.close_time)
        for k in range(1, n_close + 1):
            self._ctrl(d, posture, k / n_close)
            step(P_f[:3, 3])
            track()
        for _ in range(ticks(tc.grip_time)) if tc.grip_time > 0 else ():
            step(P_f[:3, 3])
            track()
        contacts, _, _ = self._contacts(d, obj)
        pre_lift_push, pre_lift_tilt = push, tilt
        # Lift 10 cm from where the palm is (fingers pressing on the table may have pushed the
        # compliant wrist off G_f), then hold.
        base = d.xpos[palm].copy()
        n_lift = ticks(tc.lift_height / tc.lift_speed)
        for k in range(1, n_lift + 1):
            step(base + np.array([0.0, 0.0, tc.lift_height * k / n_lift]))
        top = base + np.array([0.0, 0.0, tc.lift_height])
        for _ in range(ticks(tc.hold_time)) if tc.hold_time > 0 else ():
            step(top)
        contacts_end, _, obj_table = self._contacts(d, obj)
        lift = float(d.xipos[body][2] - c0[2])
        held = sum(contacts_end[f] for f in FINGERS) > 0 and not obj_table
        # A blocked approach is a failure even when the fingers then hold on: the arm did not
        # reach G_f (a real one would stop on the collision).
        success = lift >= tc.success_lift and held and lag <= tc.collision_lag
        pushed = pre_lift_push > tc.push_distance or pre_lift_tilt > tc.tip
        failure = None
        if not success:
            if lag > tc.collision_lag:
                failure = TrialFailure.collided
            elif pre_lift_tilt > tc.knocked_over:
                failure = TrialFailure.knocked_over
            elif touched and approach_push > tc.collision_push:
                failure = TrialFailure.collided
            elif contacts["thumb"] == 0 or contacts["finger_a"] + contacts["finger_b"] == 0:
                failure = TrialFailure.missed
            else:
                failure = TrialFailure.slipped
        released = release and not success
        if released:
            # Put back: down by what the object rose (it lands where it was lifted from), open,
            # back out along the approach, then let everything come to rest.
            drop = min(max(lift, 0.0), tc.lift_height)
            low = top - np.array([0.0, 0.0, drop])
            n_drop = ticks(drop / tc.lift_speed)
            for k in range(1, n_drop + 1):
                step(top + (low - top) * (k / n_drop))
                track()
            for k in range(1, n_close + 1):
                self._ctrl(d, posture, 1.0 - k / n_close)
                step(low)
                track()
            back = low + (P_p[:3, 3] - P_f[:3, 3])
            n_back = ticks(distance / tc.approach_speed)
            for k in range(1, n_back + 1):
                step(low + (back - low) * (k / n_back))
                track()

            def hold_back() -> None:
                step(back)
                track()

            self._come_to_rest(d, hold_back)
        return TrialResult(
            grasp_type=grasp_type,
            object=obj,
            success=bool(success),
            lift_m=lift,
            pushed=bool(pushed),
            push_m=pre_lift_push,
            tilt_deg=math.degrees(pre_lift_tilt),
            failure=failure,
            contacts=contacts,
            contacts_end=contacts_end,
            approach_lag_m=lag,
            approach_push_m=approach_push,
            others_push_m=others_push,
            max_weld_force_n=weld_force,
            mass_kg=self.physics.object_mass[obj],
            seed=seed,
            pose_error=err,
            T_W_Gf=Gf,
            T_W_Gp=Gp,
            sim_time_s=float(d.time),
            start_penetration_m=depth,
            released=released,
            object_poses_end=self._object_poses(d),
        )

    @staticmethod
    def _initial_joints(posture: HandPosture) -> dict[str, float]:
        out = {"finger_a_rotation": posture.rotation, "finger_b_rotation": posture.rotation}
        for f in FINGERS:
            out[f"{f}_proximal"], out[f"{f}_distal"] = posture.open[f]
        return out
