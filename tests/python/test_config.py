"""Typed configuration: defaults.yaml values (thesis), degrees to radians, overlays, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

import taskgrasp as tg
from taskgrasp.config import load_config, raw_defaults
from taskgrasp.config.schema import Core
from taskgrasp.errors import InvalidInputError, UnknownNameError
from taskgrasp.sim import hokuyo_params, velodyne_params


def test_defaults_load_with_thesis_values():
    c = tg.default_config()
    assert c is tg.default_config()  # parsed once
    h = c.sensors.hokuyo
    assert h.beams == 682
    assert h.min_range == 0.02 and h.max_range == 5.6
    assert h.range_sigma == 0.01
    assert h.scan_rate_hz == 10.0
    v = c.sensors.velodyne
    assert v.lasers == 32 and v.azimuth_steps == 2250 and v.mast_height == 1.80
    p = c.perception
    assert (p.voxel_leaf, p.outlier_k, p.outlier_std) == (0.004, 12, 2.0)  # appendix B
    assert c.scan.view == (180.0, 30.0, 1.2)
    assert c.threads == 0
    assert c.scene.table.height == 0.72


def test_degrees_converted_to_radians():
    c = tg.default_config()
    assert c.sensors.hokuyo.fov == pytest.approx(math.radians(239.77), abs=1e-12)
    # 682 beams over 239.77 deg: 0.352 deg a step
    assert math.degrees(c.sensors.hokuyo.fov / (c.sensors.hokuyo.beams - 1)) == pytest.approx(0.352, abs=5e-4)
    assert c.sensors.hokuyo.sweep == pytest.approx(math.radians(40.0), abs=1e-12)
    assert c.sensors.hokuyo.sweep_step == pytest.approx(math.radians(0.25), abs=1e-12)
    assert c.sensors.hokuyo.max_incidence == pytest.approx(math.radians(80.0), abs=1e-12)
    assert c.sensors.velodyne.min_elevation == pytest.approx(math.radians(-30.67), abs=1e-12)
    assert c.sensors.velodyne.max_elevation == pytest.approx(math.radians(10.67), abs=1e-12)
    assert c.perception.table.max_tilt == pytest.approx(math.radians(15.0), abs=1e-12)


def test_core_parameters_follow_config():
    """The C++ structs get the config's values (no second set of numbers)."""
    c = tg.default_config()
    h = hokuyo_params()
    assert (h.beams, h.fov, h.sweep, h.sweep_step) == (c.sensors.hokuyo.beams, c.sensors.hokuyo.fov,
                                                       c.sensors.hokuyo.sweep, c.sensors.hokuyo.sweep_step)
    assert h.range.range_sigma == c.sensors.hokuyo.range_sigma
    assert h.range.max_incidence == c.sensors.hokuyo.max_incidence
    v = velodyne_params()
    assert (v.lasers, v.azimuth_steps, v.min_elevation, v.max_elevation) == (
        c.sensors.velodyne.lasers, c.sensors.velodyne.azimuth_steps, c.sensors.velodyne.min_elevation,
        c.sensors.velodyne.max_elevation)
    assert v.range.max_range == 70.0
    # and the C++ struct defaults agree with defaults.yaml (they are written to 5 decimals)
    from taskgrasp import _core
    d = _core.HokuyoParams()
    assert d.beams == h.beams and d.fov == pytest.approx(h.fov, abs=1e-4)
    assert d.sweep == pytest.approx(h.sweep, abs=1e-4)
    assert d.sweep_step == pytest.approx(h.sweep_step, abs=1e-6)
    assert d.range.max_incidence == pytest.approx(h.range.max_incidence, abs=1e-4)
    dv = _core.VelodyneParams()
    assert dv.lasers == v.lasers and dv.azimuth_steps == v.azimuth_steps
    assert dv.min_elevation == pytest.approx(v.min_elevation, abs=1e-4)
    assert dv.max_elevation == pytest.approx(v.max_elevation, abs=1e-4)


def test_load_config_yaml_file_overrides(tmp_path):
    path = tmp_path / "user.yaml"
    path.write_text("sensors:\n  hokuyo:\n    beams: 100\n    fov_deg: 180\n"
                    "perception:\n  table:\n    distance_threshold: 0.02\n")
    c = tg.load_config(path)
    assert c.sensors.hokuyo.beams == 100
    assert c.sensors.hokuyo.fov == pytest.approx(math.pi, abs=1e-12)
    assert c.perception.table.distance_threshold == 0.02
    # everything else stays at the defaults
    d = tg.default_config()
    assert c.sensors.hokuyo.min_range == d.sensors.hokuyo.min_range and c.sensors.velodyne == d.sensors.velodyne
    assert c.perception.voxel_leaf == d.perception.voxel_leaf
    # and the defaults themselves are untouched
    assert d.sensors.hokuyo.beams == 682 and raw_defaults()["sensors"]["hokuyo"]["beams"] == 682


def test_overrides_apply_after_file(tmp_path):
    path = tmp_path / "user.yaml"
    path.write_text("sensors:\n  hokuyo:\n    beams: 100\n")
    c = tg.load_config(path, overrides={"sensors": {"hokuyo": {"beams": 50}}})
    assert c.sensors.hokuyo.beams == 50


def test_config_changes_the_scan(tmp_path):
    path = tmp_path / "user.yaml"
    path.write_text("sensors:\n  hokuyo:\n    beams: 100\n    sweep_deg: 10\n")
    scene = tg.Scene.preset("box", tg.load_config(path))
    scan = scene.scan(seed=0)
    assert scan.sensor_poses.shape[0] == 41  # 10 deg / 0.25 deg + 1 lines
    assert scan.stats["rays"] == 100 * 41


def test_empty_file_gives_defaults(tmp_path):
    path = tmp_path / "empty.yaml"
    path.write_text("")
    assert tg.load_config(path).sensors.hokuyo == tg.default_config().sensors.hokuyo


@pytest.mark.parametrize("override", [
    {"nope": 1},
    {"sensors": {"hokuyo": {"nope": 1}}},
    {"perception": {"table": {"max_tilt": 10}}},   # it is max_tilt_deg
])
def test_unknown_key(override):
    with pytest.raises(tg.InvalidInputError) as info:
        tg.load_config(overrides=override)
    assert "unknown configuration key" in str(info.value)


def test_unknown_key_in_file(tmp_path):
    path = tmp_path / "user.yaml"
    path.write_text("sensors:\n  hokuyo:\n    beamz: 100\n")
    with pytest.raises(tg.InvalidInputError) as info:
        tg.load_config(path)
    assert "sensors.hokuyo.beamz" in str(info.value)


@pytest.mark.parametrize("text", ["sensors: [1, 2\n", "a: b: c\n", "sensors:\n\thokuyo: 1\n"])
def test_malformed_yaml(tmp_path, text):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(tg.MalformedFileError) as info:
        tg.load_config(path)
    assert isinstance(info.value, ValueError)


def test_yaml_that_is_not_a_mapping(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- 1\n- 2\n")
    with pytest.raises(tg.MalformedFileError):
        tg.load_config(path)


def test_missing_config_file(tmp_path):
    with pytest.raises(tg.FileIOError):
        tg.load_config(tmp_path / "nothere.yaml")


@pytest.mark.parametrize("override", [
    {"sensors": {"hokuyo": {"range_sigma": "0.01"}}},
    {"sensors": {"hokuyo": {"beams": "many"}}},
    {"sensors": {"hokuyo": {"beams": 682.5}}},
    {"sensors": {"hokuyo": {"fov_deg": True}}},
    {"sensors": {"hokuyo": {"max_range": -1.0}}},
    {"sensors": {"velodyne": {"lasers": 0}}},
    {"perception": {"voxel_leaf": float("nan")}},
    {"perception": {"table": {"max_iterations": 0}}},
    {"threads": -1},
    {"threads": None},
    {"sensors": 3},
    {"scan": {"view": [180, 30]}},
    {"scan": {"view": ["west", 30, 1.2]}},
], ids=["str_float", "str_int", "float_int", "bool", "negative_range", "zero_lasers", "nan",
        "zero_iterations", "negative_threads", "null", "section_not_mapping", "short_view",
        "str_in_view"])
def test_wrong_type_or_value(override):
    with pytest.raises(tg.InvalidInputError):
        tg.load_config(overrides=override)


def test_wrong_type_in_file(tmp_path):
    path = tmp_path / "user.yaml"
    path.write_text("sensors:\n  hokuyo:\n    range_sigma: one centimetre\n")
    with pytest.raises(tg.InvalidInputError) as info:
        tg.load_config(path)
    assert "range_sigma" in str(info.value)


def test_the_missions_grasp_overrides_take_any_grasp_key_and_only_those(tmp_path):
    from taskgrasp.grasp import GraspPlanner

    p = tmp_path / "mission_grasp.yaml"
    p.write_text("mission:\n  max_views: 5\n  grasp:\n    normal_threshold: 0.9\n"
                 "    search:\n      pitch_deg: [-30.0, 0.0]\n")
    cfg = load_config(p)
    g = cfg.mission.grasp
    assert cfg.mission.max_views == 5 and g["normal_threshold"] == 0.9
    assert g["voxel"] == 0.015 and g["search"]["pitch_deg"] == (-30.0, 0.0)  # the rest kept
    assert cfg.mission_grasp().pitch == pytest.approx((math.radians(-30.0),))
    assert GraspPlanner(None, g, cfg).params.normal_threshold == 0.9
    assert cfg.grasp.normal_threshold == pytest.approx(0.7794228634059948)  # grasp itself untouched
    for bad in ({"mission": {"grasp": {"nonsense": 1}}}, {"mission": {"grasp": {"search": {"tilt_deg": [0, 1]}}}},
                {"mission": {"grasp": 3}}):
        with pytest.raises(InvalidInputError):
            load_config(overrides=bad)


def test_clear_room_section_is_typed_and_checked():
    cr = load_config().mission.clear_room
    assert cr.mode == "survey" and cr.stops == 3 and cr.clearance == (0.5, 0.3)
    assert cr.stop_radius == (1.4, 2.2) and len(cr.views) >= 5 and len(cr.stop_views) >= 1
    assert cr.views[0] == (0.0, -45.0, 1.2)                 # as written: degrees
    tour = load_config(overrides={"mission": {"clear_room": {"mode": "tour", "views": []}}}).mission.clear_room
    assert tour.mode == "tour" and tour.views == ()
    bad = [
        ({"mode": "wander"}, UnknownNameError),
        ({"clearance": [0.5]}, InvalidInputError),
        ({"clearance": [-0.1, 0.3]}, InvalidInputError),
        ({"views": []}, InvalidInputError),             # a survey without views
        ({"views": [[0.0, -45.0]]}, InvalidInputError),
        ({"views": [[0.0, 90.0, 1.2]]}, InvalidInputError),
        ({"views": [[0.0, -45.0, 0.0]]}, InvalidInputError),
        ({"stop_views": "up"}, InvalidInputError),
        ({"stops": -1}, InvalidInputError),
        ({"stop_radius": [2.2, 1.4]}, InvalidInputError),
        ({"stop_radius": 2.0}, InvalidInputError),
        ({"sight": 0.0}, InvalidInputError),
    ]
    for overrides, error in bad:
        with pytest.raises(error):
            load_config(overrides={"mission": {"clear_room": overrides}})


def test_footprint_navigation_settings_are_checked():
    pm = load_config().planning
    assert pm.navigation.footprint is True and pm.navigation.clearance_cost == 4.0 and pm.navigation.approach == 0.5
    off = load_config(overrides={"planning": {"navigation": {"footprint": False}}}).planning
    assert off.navigation.footprint is False
    for bad in ({"footprint": "yes"}, {"footprint": 1}, {"approach": -0.1}, {"clearance_cost": -1.0}):
        with pytest.raises(InvalidInputError):
            load_config(overrides={"planning": {"navigation": bad}})


def _sections(section, path=""):
    """Every (path, section) of the configuration tree."""
    yield path, section
    for name in type(section).model_fields:
        value = getattr(section, name)
        if isinstance(value, tg.config.Section):
            yield from _sections(value, f"{path}.{name}" if path else name)


def test_every_core_struct_is_filled_with_the_sections_values():
    """to_core() puts each mapped field's value (in rad for _deg keys, scaled where declared)
    into its C++ struct field: the one generic mapping, checked against every section."""
    checked = 0
    for path, section in _sections(tg.default_config()):
        if section.core_struct is None:
            continue
        struct = section.to_core()
        for name, info in type(section).model_fields.items():
            attr = name[:-4] if name.endswith("_deg") else name
            target = next((m for m in info.metadata if isinstance(m, Core)), Core(attr))
            value = getattr(section, attr)
            if target.name is None or isinstance(value, tg.config.Section):
                continue
            got = struct
            for part in target.name.split("."):
                got = getattr(got, part)
            want = value * target.scale if target.scale != 1.0 else value
            if isinstance(want, str):
                assert got.name == want, (path, name)
            elif isinstance(want, tuple):
                np.testing.assert_allclose(np.asarray(got, float), np.asarray(want, float), err_msg=f"{path}.{name}")
            else:
                assert got == pytest.approx(want), (path, name, got, want)
            checked += 1
    assert checked >= 60


def test_a_changed_value_reaches_the_struct_and_the_degrees_turn_into_radians():
    c = load_config(overrides={"planning": {"cartesian": {"angle_step_deg": 4.0}},
                               "grasp": {"max_memory_mib": 3, "backend": "sparse", "friction": 0.5}})
    assert c.planning.cartesian.to_core().angle_step == pytest.approx(math.radians(4.0))
    g = c.grasp.to_core(threads=2)
    assert g.max_memory_bytes == 3 * 2**20 and g.backend.name == "sparse" and g.threads == 2
    assert g.force_closure.friction == 0.5                 # a nested struct, by its dotted path
    assert c.grasp.to_core(threads=None).threads == 0      # None keeps the struct's own


def test_errors_name_the_key_and_the_file(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("planning:\n  arm:\n    time_limit: -1\n")
    with pytest.raises(InvalidInputError) as info:
        load_config(path)
    msg = str(info.value)
    assert "mine.yaml" in msg and "planning.arm.time_limit" in msg and "-1" in msg
    assert "\n" not in msg
    with pytest.raises(UnknownNameError) as info:
        load_config(overrides={"grasp": {"backend": "gpu"}})
    assert "grasp.backend" in str(info.value) and "overrides" in str(info.value)
    path.write_bytes(b"threads: \xff\xfe\n")
    with pytest.raises(tg.MalformedFileError, match="UTF-8"):
        load_config(path)


def test_a_cross_key_check_names_its_section():
    with pytest.raises(InvalidInputError, match="physics.trial.*success_lift"):
        load_config(overrides={"physics": {"trial": {"success_lift": 0.5}}})
    with pytest.raises(InvalidInputError, match="planning.grasp_base.*outer_radius"):
        load_config(overrides={"planning": {"grasp_base": {"outer_radius": 0.2}}})


def test_the_configuration_is_frozen():
    c = tg.default_config()
    with pytest.raises(ValidationError):
        c.planning.arm.time_limit = 1.0  # type: ignore[misc]


def test_a_directory_or_an_unreadable_file_is_a_file_error(tmp_path):
    with pytest.raises(tg.FileIOError, match="not a regular file"):
        load_config(tmp_path)
    with pytest.raises(tg.FileIOError, match="no such file"):
        load_config(tmp_path / "nothere.yaml")


def test_a_null_table_means_no_table_filter():
    assert load_config(overrides={"grasp": {"table": None}}).grasp.table_height is None
    assert load_config(overrides={"grasp": {"table": "none"}}).grasp.table_height is None
    assert load_config(overrides={"grasp": {"table": 0.7}}).grasp.table_height == 0.7
