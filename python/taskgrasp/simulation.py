"""A mission on the simulated robot: the scene, the :class:`~taskgrasp.sim.robot.SimulatedRobot`
backend in it and the :class:`~taskgrasp.mission.Mission` on that backend, built in one call.

This module sits above both the mission and the simulator (the mission never imports the
simulator): it is what ``taskgrasp mission``, the experiments and the notebooks call."""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

from taskgrasp.config import Config, Fault, default_config
from taskgrasp.errors import InvalidInputError, UnknownNameError
from taskgrasp.inputs import as_seed
from taskgrasp.mission import Mission
from taskgrasp.mission.machine import check_base_error
from taskgrasp.physics.reconstruction import reconstruction_lifts
from taskgrasp.robot import Robot
from taskgrasp.sim import Scene
from taskgrasp.sim.robot import SimulatedRobot

__all__ = ["simulated_mission"]


def simulated_mission(scene: Any, config: Config | None = None, *, seed: int = 0,
                      base_error: tuple[float, float] | None = None, faults: Sequence[str] | None = None,
                      task: str | None = None, grasp_types: Sequence[str] | None = None,
                      target: str | None = None) -> Mission:
    """The mission in ``scene`` (a :class:`Scene`, a preset name or a scene YAML path) on the
    simulated robot. ``base_error`` ((m, deg), default ``mission.base_error``) bounds the
    simulated base's error after every move and is the bound the planner assumes; ``faults``
    (default ``sim_robot.faults``) names :class:`~taskgrasp.config.Fault` s the simulated robot
    injects once each. The other arguments go to :class:`Mission`. Raises UnknownNameError for an
    unknown scene or fault, InvalidInputError for a bad base error or seed, before anything
    moves."""
    cfg = config or default_config()
    if not isinstance(cfg, Config):
        raise InvalidInputError(f"config must be a taskgrasp Config, got {type(cfg).__name__}")
    names = tuple(cfg.sim_robot.faults if faults is None else faults)
    known = [f.value for f in Fault]
    for f in names:
        if f not in known:
            raise UnknownNameError(f"unknown fault {f!r} (known: {', '.join(known)})")
    err = check_base_error(cfg.mission.base_error if base_error is None else base_error)
    seed = as_seed(seed)  # before the robot draws from it
    cfg = cfg.replace(mission=cfg.mission.model_copy(update={"base_error": err}),
                      sim_robot=cfg.sim_robot.model_copy(update={"faults": tuple(Fault(f) for f in names)}))
    world = scene if isinstance(scene, Scene) else Scene.load(scene, cfg)
    robot = Robot.load(config=cfg)
    backend = SimulatedRobot(world, robot, cfg, seed=seed)
    # The grasp check runs MuJoCo on the robot's own model of the object (never the scene's
    # truth); the mission calls it only with mission.physics_check > 0.
    return Mission(world, backend, cfg, task=task, grasp_types=grasp_types, seed=seed, target=target,
                   robot=robot, grasp_check=functools.partial(reconstruction_lifts, config=cfg, seed=seed))
