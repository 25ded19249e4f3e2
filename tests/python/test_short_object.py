"""The short-object rule (mission/short_object.py): a model lower than mission.short_height above
its table plane is planned with the fingertip type and the steeper pitches too."""

import math

import numpy as np
import pytest

from taskgrasp.config import default_config, load_config
from taskgrasp.errors import InvalidInputError
from taskgrasp.grasp import GraspPlanner
from taskgrasp.mission.short_object import ShortObjectPlanner, is_short, model_height, short_height

TABLE = np.array([0.0, 0.0, 1.0, -0.72])  # z = 0.72 m, normal up


def _box(height: float, top: float = 0.72) -> np.ndarray:
    """Points on a 10 x 8 cm box standing on z = top, ``height`` m tall (m, W)."""
    g = np.linspace(0.0, 1.0, 6)
    x, y, z = np.meshgrid(0.10 * g, 0.08 * g, height * g)
    return np.column_stack([x.ravel() + 1.3, y.ravel(), top + z.ravel()])


def test_the_height_is_the_highest_point_above_the_plane():
    assert model_height(_box(0.034), TABLE) == pytest.approx(0.034)
    tilted = np.array([0.0, math.sin(0.1), math.cos(0.1), 0.0])  # through the origin
    p = np.array([[0.0, 0.0, 0.05]])
    assert model_height(p, tilted) == pytest.approx(0.05 * math.cos(0.1))
    assert model_height(_box(0.03), None) is None and model_height(np.zeros((0, 3)), TABLE) is None


def test_a_flat_can_is_short_a_standing_bottle_is_not_and_without_a_table_nothing_is():
    cfg = default_config()
    assert is_short(_box(0.034), TABLE, cfg)       # tuna can, 3.4 cm
    assert is_short(_box(0.07), TABLE, cfg)        # orange, 7 cm
    assert not is_short(_box(0.20), TABLE, cfg)    # spray bottle
    assert short_height(cfg) == pytest.approx(max(cfg.physics.hand.palm_size[:2]))  # palm: the hand's own width
    assert not is_short(_box(short_height(cfg) + 1e-6), TABLE, cfg)  # just above the bound
    fixed = load_config(overrides={"mission": {"short_height": 0.05}})
    assert short_height(fixed) == 0.05 and not is_short(_box(0.07), TABLE, fixed)
    assert not is_short(_box(0.03), None, cfg)     # no plane: nothing to measure from


def test_a_short_model_gets_the_extra_types_and_pitches_a_tall_one_the_missions_own():
    cfg = default_config()
    base = GraspPlanner(None, cfg.mission_grasp(), cfg)
    choice = ShortObjectPlanner(base, ("lateral", "power"), cfg)
    planner, types, short = choice.for_model(_box(0.20), TABLE)
    assert planner is base and types == ("lateral", "power") and not short
    planner, types, short = choice.for_model(_box(0.04), TABLE)
    assert short and types == ("lateral", "power", "fingertip", "two_finger")
    pitches = sorted(round(math.degrees(p)) for p in planner.params.pitch)
    assert pitches == [-45, -30, -15, 0]
    assert choice.for_model(_box(0.05), TABLE)[0] is planner  # built once
    # A type the mission already plans is not added twice.
    assert ShortObjectPlanner(base, ("fingertip",), cfg).for_model(_box(0.04), TABLE)[1] == ("fingertip", "two_finger")


def test_the_short_pitches_join_a_range_search_too():
    cfg = load_config(overrides={"mission": {"grasp": {"search": {"pitch_deg": [-30.0, 1.0]}},
                                             "short_pitch_deg": [-60.0, -90.0]}})
    pitches = sorted(round(math.degrees(p)) for p in cfg.mission_grasp(short=True).pitch)
    assert pitches[:2] == [-90, -60] and -30 in pitches and 0 in pitches
    assert not cfg.mission_grasp(short=False).pitch == cfg.mission_grasp(short=True).pitch


def test_bad_short_object_settings_are_refused():
    with pytest.raises(InvalidInputError, match="short_pitch_deg"):
        load_config(overrides={"mission": {"short_pitch_deg": [-120.0]}})
    with pytest.raises(InvalidInputError, match="short_height"):
        load_config(overrides={"mission": {"short_height": 0.0}})
    with pytest.raises(InvalidInputError, match="short_height"):
        load_config(overrides={"mission": {"short_height": "fist"}})


def test_types_the_caller_gives_the_mission_get_no_short_object_type():
    from taskgrasp.simulation import simulated_mission
    assert simulated_mission("box", seed=0).config.mission.short_grasp_types == ("fingertip", "two_finger")
    assert simulated_mission("box", seed=0, grasp_types=["power"]).config.mission.short_grasp_types == ()


def test_an_unknown_short_object_type_stops_the_mission_before_anything_moves():
    from taskgrasp.errors import UnknownNameError
    from taskgrasp.simulation import simulated_mission
    cfg = load_config(overrides={"mission": {"short_grasp_types": ["suction"]}})
    with pytest.raises(UnknownNameError, match="suction"):
        simulated_mission("box", cfg, seed=0)
