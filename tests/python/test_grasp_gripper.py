"""Gripper models as data (``taskgrasp.GripperModel``): the SDH preset, the parallel-jaw
preset, YAML round trips, user-defined grasp types and malformed gripper files."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

import taskgrasp as tg
from taskgrasp.errors import FileIOError, InvalidInputError, MalformedFileError, UnknownNameError
from taskgrasp.grasp import GraspPlanner, GripperModel

from conftest import to_frame

#: Horizontal approaches only (pitch 0), rolls 0 and 90 deg: 24 orientations.
SIDE_SEARCH = {"roll_deg": {"values": [0, 90]}, "pitch_deg": {"values": [0]}, "yaw_deg": [0, 360]}


def signature(plan) -> list:
    return [(g.type, g.T_W_Gf.tobytes(), g.correlation, g.rank, g.secure_rank, g.force_closure,
             g.contacts.tobytes()) for g in plan.grasps]


# == SDH preset =================================================================================

def test_sdh_types_and_contact_counts():
    # Thesis 4.7.2: lateral = 2 fingertips + palm, tripodal = 3 fingertips + palm, power = 4
    # pads without a palm contact (fingertip: the lateral at the fingertips; two_finger: the two
    # rotating fingers facing each other, no palm); the contact count is the
    # correlation a candidate must reach.
    sdh = GripperModel.sdh()
    assert sdh.name == "sdh"
    assert sdh.type_names == ["lateral", "tripodal", "power", "fingertip", "two_finger"]
    counts = {t: sdh.type(t).contact_count for t in sdh.type_names}
    assert counts == {"lateral": 3, "tripodal": 4, "power": 4, "fingertip": 3, "two_finger": 2}
    assert sdh.type("power").palm is None and sdh.type("lateral").palm is not None
    for t in sdh.types.values():
        assert t.approach_distance == pytest.approx(0.10)
        assert t._core().contact_count() == t.contact_count
        for f in t.fingers:  # unit directions, 3.75 cm travel, 1.5 cm spacing
            assert np.linalg.norm(f.direction) == pytest.approx(1.0)
            assert (f.length, f.spacing) == (pytest.approx(0.0375), pytest.approx(0.015))
    # Lateral fingers are opposed along the model's y axis.
    f0, f1 = sdh.type("lateral").fingers
    np.testing.assert_allclose(f0.direction, [0, 1, 0])
    np.testing.assert_allclose(f1.direction, [0, -1, 0])
    with pytest.raises(UnknownNameError, match="lateral, tripodal, power, fingertip, two_finger"):
        sdh.type("hook")


def test_named_grippers(tmp_path):
    assert GripperModel.named("sdh").to_dict() == GripperModel.sdh().to_dict()
    assert GripperModel.named("parallel").to_dict() == GripperModel.parallel_jaw().to_dict()
    path = tmp_path / "mine.yaml"
    GripperModel.parallel_jaw(name="mine").to_yaml(path)
    assert GripperModel.named(path).name == "mine"
    assert GraspPlanner(str(path)).gripper.name == "mine"
    with pytest.raises(UnknownNameError):
        GripperModel.named("robotiq")


# == parallel jaw ===============================================================================

# At 5 mm voxels the width is resolved well enough that only the 6 cm pair fits; at 1 cm an
# object up to a voxel wider than the opening can match (see the next test and
# docs/decisions.md), so the strict check runs at the finer grid.
@pytest.mark.parametrize("voxel", [0.005])
def test_parallel_jaw_pinches_only_faces_closer_than_its_opening(box_scene, box_surface, voxel):
    # The default parallel jaw opens 8 cm: on the 0.09 x 0.06 x 0.15 box it can only close
    # across the 6 cm faces (pads on the y faces, closing axis along y), never across the 9 or
    # 15 cm pairs.
    cloud, _ = box_surface
    obj = box_scene.objects[0]
    plan = GraspPlanner("parallel", {"voxel": voxel, "quality": False}).plan(
        cloud, table=box_scene.table_height, task=None)
    assert list(plan.counts) == ["pinch"]
    assert plan.counts["pinch"] > 10
    for g in plan.grasps:
        assert g.contacts.shape == (3, 3)  # two pads and the palm contact
        c = to_frame(obj.T_W_O, g.contacts[:2])
        width = np.linalg.norm(c[0] - c[1])
        assert width < 0.08
        assert abs(width - 0.06) < 1.5 * voxel
        closing_O = obj.T_W_O[:3, :3].T @ g.T_W_Gf[:3, 1]
        assert abs(abs(closing_O[1]) - 1) < 1e-9


def test_parallel_jaw_width_error_stays_within_a_voxel(box_scene, box_surface):
    # What voxel rounding may allow at 1 cm: never the 15 cm pair, and no pinch wider than the
    # opening plus one voxel.
    cloud, _ = box_surface
    plan = GraspPlanner("parallel", {"quality": False}).plan(cloud, table=box_scene.table_height,
                                                            task=None)
    # Width across the pads: the contacts' separation along the closing axis.
    widths = np.array([abs((g.contacts[1] - g.contacts[0]) @ g.T_W_Gf[:3, 1]) for g in plan.grasps])
    assert len(widths) > 10
    assert np.all(widths <= 0.08 + 0.01 + 1e-6)
    assert np.sum(np.abs(widths - 0.06) < 0.015) > 0.9 * len(widths)


def test_parallel_jaw_geometry_and_bad_arguments():
    g = GripperModel.parallel_jaw(max_opening=0.10, min_opening=0.02)
    pinch = g.type("pinch")
    assert pinch.contact_count == 3
    starts = np.array([f.start for f in pinch.fingers])
    ends = np.array([f.start + f.length * f.direction for f in pinch.fingers])
    np.testing.assert_allclose(np.abs(starts[:, 1]), [0.05, 0.05])  # open: 10 cm apart
    np.testing.assert_allclose(np.abs(ends[:, 1]), [0.01, 0.01])    # closed: 2 cm apart
    assert GripperModel.parallel_jaw(palm_contact=False).type("pinch").contact_count == 2
    with pytest.raises(InvalidInputError):
        GripperModel.parallel_jaw(max_opening=0.02, min_opening=0.05)
    with pytest.raises(InvalidInputError):
        GripperModel.parallel_jaw(finger_thickness=-0.01)


# == YAML =======================================================================================

def test_yaml_round_trip_plans_the_same(tmp_path, tin_can_scene, tin_can_surface):
    # A gripper written to YAML and read back is the same model, so it plans the same grasps.
    cloud, _ = tin_can_surface
    sdh = GripperModel.sdh()
    path = tmp_path / "sdh_copy.yaml"
    sdh.to_yaml(path)
    back = GripperModel.from_yaml(path)
    assert back.to_dict() == sdh.to_dict()
    params = {"search": SIDE_SEARCH, "quality_limit": 20}
    h = tin_can_scene.table_height
    a = GraspPlanner(sdh, params).plan(cloud, types=["lateral", "power"], table=h, task=None)
    b = GraspPlanner(back, params).plan(cloud, types=["lateral", "power"], table=h, task=None)
    assert a.grasps and signature(a) == signature(b)


def test_user_defined_type_from_yaml(tmp_path, tin_can_scene, tin_can_surface):
    # Grasp types are data: a new name with the lateral's geometry, written in YAML by hand,
    # plans exactly the lateral's grasps under its own name (no C++ change involved).
    cloud, _ = tin_can_surface
    lateral = GripperModel.sdh().type("lateral").to_dict()
    path = tmp_path / "pincher.yaml"
    path.write_text(yaml.safe_dump({"name": "pincher", "types": {"key_pinch": lateral}}))
    pincher = GripperModel.from_yaml(path)
    assert pincher.type_names == ["key_pinch"]
    # hand_check off: the open-hand test knows the SDH by name only, and would reorder ref.
    params = {"search": SIDE_SEARCH, "quality_limit": 20, "hand_check": False}
    h = tin_can_scene.table_height
    mine = GraspPlanner(path, params).plan(cloud, table=h, task=None)
    ref = GraspPlanner("sdh", params).plan(cloud, types=["lateral"], table=h, task=None)
    assert mine.counts == {"key_pinch": len(ref.grasps)} and ref.grasps
    assert {g.type for g in mine.grasps} == {"key_pinch"}
    assert [s[1:] for s in signature(mine)] == [s[1:] for s in signature(ref)]


def test_frame_offset_moves_the_reported_pose(tin_can_scene, tin_can_surface):
    # frame_offset T_g_G (4.6.7) re-expresses the grasp in the robot's gripper frame: the
    # final pose is T_W_g T_g_G, the contacts do not change.
    cloud, _ = tin_can_surface
    d = GripperModel.sdh().type("lateral").to_dict()
    d["frame_offset"] = {"xyz": [0.0, 0.0, -0.15], "rpy_deg": [0, 0, 90]}
    shifted = GripperModel.from_dict({"name": "sdh_palm", "types": {"lateral": d}})
    params = {"search": SIDE_SEARCH, "quality": False, "hand_check": False}  # the SDH's alone
    h = tin_can_scene.table_height
    a = GraspPlanner("sdh", params).plan(cloud, types=["lateral"], table=h, task=None)
    b = GraspPlanner(shifted, params).plan(cloud, types=["lateral"], table=h, task=None)
    T_g_G = shifted.type("lateral").frame_offset
    assert len(a.grasps) == len(b.grasps) > 0
    for x, y in zip(a.grasps, b.grasps):
        np.testing.assert_allclose(y.T_W_Gf, x.T_W_Gf @ T_g_G, atol=1e-12)
        np.testing.assert_array_equal(x.contacts, y.contacts)


# == malformed gripper files ====================================================================

def _variant(tmp_path, mutate) -> str:
    d = GripperModel.sdh().to_dict()
    mutate(d)
    path = tmp_path / "variant.yaml"
    path.write_text(yaml.safe_dump(d))
    return str(path)


def test_not_yaml_is_malformed(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: [unclosed\n  types: {\n")
    with pytest.raises(MalformedFileError):
        GripperModel.from_yaml(path)


@pytest.mark.parametrize("text", ["- 1\n- 2\n", "just a string\n", ""])
def test_not_a_mapping_is_malformed(tmp_path, text):
    path = tmp_path / "list.yaml"
    path.write_text(text)
    with pytest.raises(MalformedFileError):
        GripperModel.from_yaml(path)


def test_missing_gripper_file(tmp_path):
    with pytest.raises(FileIOError):
        GripperModel.from_yaml(tmp_path / "nope.yaml")
    with pytest.raises(FileIOError):
        GraspPlanner(str(tmp_path / "nope.yaml"))


def _lat(d):
    return d["types"]["lateral"]


@pytest.mark.parametrize("mutate, message", [
    (lambda d: _lat(d).pop("fingers"), "fingers"),
    (lambda d: _lat(d).__setitem__("fingers", []), "fingers"),
    (lambda d: _lat(d)["fingers"][0].__setitem__("direction", [0, 0, 0]), "direction"),
    (lambda d: _lat(d)["fingers"][0].__setitem__("length", -0.01), "length"),
    (lambda d: _lat(d)["fingers"][0].__setitem__("length", 0.0), "length"),
    (lambda d: _lat(d)["fingers"][0].__setitem__("spacing", -0.01), "spacing"),
    (lambda d: _lat(d)["fingers"][0].__setitem__("start", [0, 1]), "start"),
    (lambda d: _lat(d)["fingers"][0].__setitem__("lenght", 0.01), "lenght"),
    (lambda d: _lat(d).__setitem__("colour", "red"), "colour"),
    (lambda d: d.__setitem__("vendor", "schunk"), "vendor"),
    (lambda d: _lat(d)["constraints"][0].__setitem__("max", [-0.1, -0.1, -0.2]), "max"),
    (lambda d: d.__setitem__("types", {}), "types"),
    (lambda d: d.pop("name"), "name"),
])
def test_invalid_gripper_fields(tmp_path, mutate, message):
    # Each wrong or missing value is an InvalidInputError naming the field.
    with pytest.raises(InvalidInputError, match=message) as info:
        GripperModel.from_yaml(_variant(tmp_path, mutate))
    assert not isinstance(info.value, MalformedFileError)


def test_the_fingertip_type_is_the_lateral_held_at_the_fingertips(tin_can_scene, tin_can_surface):
    """sdh's fingertip type is the lateral's model with the robot's grasp frame G 4 cm behind the
    contacts (4.8.2's fix): the same grasps, each G moved 4 cm back along its approach."""
    cloud, _ = tin_can_surface
    params = {"search": SIDE_SEARCH, "quality": False, "hand_check": False}
    h = tin_can_scene.table_height
    plan = GraspPlanner("sdh", params).plan(cloud, types=["lateral", "fingertip"], table=h, task=None)
    lat, tips = plan.of_type("lateral"), plan.of_type("fingertip")
    assert lat and len(lat) == len(tips)
    key = lambda g: (g.angles, tuple(np.round(g.contacts.ravel(), 6)))  # noqa: E731
    by_key = {key(g): g for g in lat}
    for p in tips:
        g = by_key[key(p)]
        np.testing.assert_allclose(p.T_W_Gf[:3, :3], g.T_W_Gf[:3, :3], atol=1e-12)
        np.testing.assert_allclose(p.T_W_Gf[:3, 3], g.T_W_Gf[:3, 3] - 0.04 * g.T_W_Gf[:3, 2], atol=1e-9)


def test_the_hand_section_shapes_the_fingertip_type_and_takes_a_users_own():
    cfg = tg.default_config()
    assert cfg.physics.hand.types["fingertip"].rotation == 0.0
    mine = tg.load_config(overrides={"physics": {"hand": {"types": {"wide": {"rotation_deg": 30.0,
                                                                             "close": "proximal"}}}}})
    assert set(mine.physics.hand.types) == set(cfg.physics.hand.types) | {"wide"}
    with pytest.raises(tg.InvalidInputError):
        tg.load_config(overrides={"physics": {"hand": {"types": {"wide": {"rotation_deg": 30.0}}}}})
