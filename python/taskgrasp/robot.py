"""The robot model (thesis 2.6): the mobile manipulator's URDF with forward kinematics,
Jacobians, numerical IK and link collision geometry, through the C++ core.

Frames: the model's root is the base frame B (``base_footprint``); poses are (4, 4) rigid
transforms ``T_B_<link>``; the thesis frames B, A, E, G may be named by letter (``robot.frames``
of the configuration maps them to links). Configurations are float64 vectors of
:attr:`Robot.dof` joint values (rad), in the order of :attr:`Robot.joint_names`.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.config import Config, default_config
from taskgrasp.config.sections import Ik
from taskgrasp.errors import FileIOError, InvalidInputError
from taskgrasp.geometry import as_pose
from taskgrasp.inputs import as_seed

__all__ = ["Robot", "IkSolution", "IkStatus", "default_urdf_path", "ik_params"]

#: How an IK solve ended (enum.Enum bound from C++).
IkStatus = _core.IkStatus

_URDF_NAME = "taskgrasp_robot.urdf"


def default_urdf_path() -> Path:
    """The robot description: the repository's ``hardware/urdf/`` in a source checkout (so an
    editable install never reads a stale copy), else the one packaged in the wheel
    (``taskgrasp/hardware/urdf/``)."""
    source = Path(__file__).resolve().parents[2] / "hardware" / "urdf" / _URDF_NAME
    if source.is_file():
        return source
    packaged = resources.files("taskgrasp").joinpath("hardware/urdf/" + _URDF_NAME)
    if packaged.is_file():
        return Path(str(packaged))
    raise FileIOError(f"the packaged robot description {_URDF_NAME} was not found (looked in the package and {source})")


def ik_params(cfg: Ik) -> _core.IkParams:
    """The C++ IK parameters of ``robot.ik``."""
    return cfg.to_core()


@dataclass(frozen=True)
class IkSolution:
    """An IK result: ``q`` the full configuration (the best found when ``success`` is False),
    its position (m) and orientation (rad) errors against the goal, ``status`` an
    :class:`IkStatus` (solved, attempts, time_budget, out_of_reach); attempts and iterations
    made; seconds taken."""

    success: bool
    q: np.ndarray
    position_error: float
    orientation_error: float
    status: IkStatus
    attempts: int
    iterations: int
    seconds: float


class Robot:
    """The mobile manipulator. Build with :meth:`load`."""

    def __init__(self, model: _core.RobotModel, config: Config | None = None) -> None:
        self._model = model
        self._config = config or default_config()
        rc = self._config.robot
        self.frames: Mapping[str, str] = dict(rc.frames)
        for letter, link in self.frames.items():
            model.link_index(link)  # UnknownNameError when the URDF lacks a configured frame
        self.arm_indices: tuple[int, ...] = tuple(model.variable_index(j) for j in rc.arm_joints)
        self._hand = {model.variable_index(j): v for j, v in rc.hand_open.items()}
        self._hand_joints = {f: tuple(model.variable_index(j) for j in js) for f, js in rc.hand_joints.items()}
        self._preshapes: dict[str, dict[int, float]] = {}
        self._collision = _core.RobotCollision(model, rc.collision_padding)
        self._solvers: dict[str, _core.IkSolver] = {}

    @classmethod
    def load(cls, urdf: str | Path | None = None, config: Config | None = None) -> "Robot":
        """The robot of ``urdf`` (default: ``robot.urdf`` of the configuration, i.e. the packaged
        taskgrasp_robot.urdf). Raises FileIOError for an unreadable file, MalformedFileError for
        a document urdfdom rejects, UnknownNameError when a configured frame or joint is missing."""
        cfg = config or default_config()
        path = Path(urdf) if urdf is not None else (Path(cfg.robot.urdf_path) if cfg.robot.urdf_path else default_urdf_path())
        return cls(_core.RobotModel.load_urdf(str(path)), cfg)

    @property
    def core(self) -> _core.RobotModel:
        return self._model

    @property
    def collision(self) -> _core.RobotCollision:
        return self._collision

    @property
    def config(self) -> Config:
        return self._config

    @property
    def dof(self) -> int:
        return int(self._model.dof)

    @property
    def joint_names(self) -> list[str]:
        return list(self._model.variable_names)

    @property
    def link_names(self) -> list[str]:
        return list(self._model.link_names)

    @property
    def lower_limits(self) -> np.ndarray:
        return np.asarray(self._model.lower_limits)

    @property
    def upper_limits(self) -> np.ndarray:
        return np.asarray(self._model.upper_limits)

    def link(self, name: str) -> str:
        """A link name, with the thesis frame letters B, A, E, G resolved."""
        return self.frames.get(name, name)

    def preshape(self, grasp_type: str) -> dict[int, float]:
        """The hand joints (variable index -> rad) of ``grasp_type``'s open posture, the one the
        MuJoCo trial opens the hand to at G_p (:func:`taskgrasp.grasp.sdh_hand.hand_posture` of
        ``physics.hand``, mapped to the URDF by ``robot.hand_joints``). Raises UnknownNameError
        for a type ``physics.hand.types`` does not shape."""
        if grasp_type not in self._preshapes:
            from taskgrasp.grasp.sdh_hand import hand_posture  # grasp/ is this layer's; loaded on first use
            posture = hand_posture(self._config.physics.hand, grasp_type)
            joints = {self._hand_joints["rotation"][0]: posture.rotation}
            for finger, (proximal, distal) in posture.open.items():
                i, k = self._hand_joints[finger]
                joints[i], joints[k] = proximal, distal
            self._preshapes[grasp_type] = joints
        return dict(self._preshapes[grasp_type])  # a copy: the cache stays as the physics gave it

    def configuration(self, arm: ArrayLike | None = None, hand: str | None = None) -> np.ndarray:
        """Full configuration: the arm's values (default: the folded home of ``robot.home_deg``,
        rad) with the hand open as it is while the arm moves (``robot.hand_open_deg``), or with
        ``hand`` a grasp type, pre-shaped for it (:meth:`preshape`), and every other joint at 0.
        Raises UnknownNameError for an unknown grasp type."""
        q = np.zeros(self.dof)
        for i, v in (self._hand if hand is None else self.preshape(hand)).items():
            q[i] = v
        a = np.asarray(self._config.robot.home if arm is None else arm, dtype=float)
        if a.shape != (len(self.arm_indices),):
            raise InvalidInputError(f"arm configuration: expected {len(self.arm_indices)} values, got shape {a.shape}")
        q[list(self.arm_indices)] = a
        return q

    def arm_values(self, q: ArrayLike) -> np.ndarray:
        """The arm joints' values of a full configuration."""
        return np.asarray(q, dtype=float)[list(self.arm_indices)]

    def _q(self, q: ArrayLike | None) -> np.ndarray:
        if q is None:
            return self.configuration()
        try:
            arr = np.asarray(q)
            if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
                raise TypeError(f"dtype {arr.dtype}")
            arr = arr.astype(np.float64)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"configuration: expected real joint values (rad), got {q!r}: {exc}") from None
        if not np.all(np.isfinite(arr)):
            raise InvalidInputError(f"configuration: joint values must be finite, got {arr.tolist()}")
        if arr.shape == (len(self.arm_indices),):
            return self.configuration(arr)
        if arr.shape != (self.dof,):
            raise InvalidInputError(f"configuration: expected {self.dof} (or {len(self.arm_indices)} arm) values, "
                                    f"got shape {arr.shape}")
        return arr

    def fk(self, q: ArrayLike | None = None, link: str = "G") -> np.ndarray:
        """T_B_link (4, 4) at configuration q (full, or the arm's values with the hand open;
        None: home). ``link`` is a link name or B, A, E, G."""
        return np.asarray(self._model.fk(self._q(q), self.link(link)))

    def link_poses(self, q: ArrayLike | None = None) -> dict[str, np.ndarray]:
        """T_B_link of every link."""
        return dict(zip(self.link_names, (np.asarray(T) for T in self._model.link_poses(self._q(q)))))

    def jacobian(self, q: ArrayLike | None = None, link: str = "G") -> np.ndarray:
        """Geometric Jacobian (6, dof) of the link's origin in B: rows linear (m/rad), angular."""
        return np.asarray(self._model.jacobian(self._q(q), self.link(link)))

    def ik_solver(self, tip: str = "G") -> _core.IkSolver:
        """The (cached) C++ IK solver of a tip link with the configured parameters."""
        name = self.link(tip)
        if name not in self._solvers:
            self._solvers[name] = _core.IkSolver(self._model, name, ik_params(self._config.robot.ik))
        return self._solvers[name]

    def ik(self, T_B_tip: ArrayLike, tip: str = "G", q_seed: ArrayLike | None = None, seed: int = 0) -> IkSolution:
        """Joint values reaching T_B_tip (tip pose in B) within 0.5 cm / 1 deg (``robot.ik``),
        inside the joint limits: damped least squares from q_seed (default home), then seeded
        random restarts within the attempts and time budget. Raises InvalidInputError for a
        non-rigid or non-finite goal."""
        T = as_pose(T_B_tip, "T_B_tip")
        r = self.ik_solver(tip).solve(T, self._q(q_seed), as_seed(seed))
        return IkSolution(bool(r.success), np.asarray(r.q), float(r.position_error), float(r.orientation_error),
                          r.status, int(r.attempts), int(r.iterations), float(r.seconds))

    def self_collision(self, q: ArrayLike | None = None) -> tuple[str, str] | None:
        """The first pair of links in collision at q, or None."""
        return self._collision.first_self_collision(self._q(q))

    def within_limits(self, q: ArrayLike) -> bool:
        return bool(self._model.within_limits(self._q(q)))

    def __repr__(self) -> str:
        return f"Robot({self._model.name!r}, dof={self.dof}, arm={len(self.arm_indices)} joints)"
