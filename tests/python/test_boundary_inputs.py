"""Issue 21, what the files and the API describe: scene placement, grasps.json entries, gripper
descriptions, physics meshes and MuJoCo's stability, and the API's sizes, seeds and dtypes."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.errors import DecompositionError, InvalidInputError, ResourceLimitError, UnknownNameError
from taskgrasp.grasp.grasps_file import check_grasp, load_grasps
from taskgrasp.physics.convex import convex_pieces
from taskgrasp.physics.trial import _check_stable


# -- scenes ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("spec, words", [
    ({"objects": [{"library": "tin_can", "xy": [2.5, 0.0]}]}, "off the table"),
    ({"objects": [{"library": "tin_can", "xy": [100.0, 0.0], "z": 0.0}]}, "outside the room"),
    ({"objects": [{"library": "tin_can", "xy": [1.3, 0.0], "z": -10.0}]}, "under the floor"),
    ({"objects": [{"library": "tin_can"}, {"library": "box", "xy": [1.31, 0.0]}]}, "overlap"),
    ({"objects": [{"library": "tin_can", "xy": [0.0, 2.0], "z": 0.0}],
      "obstacles": [{"size": [0.5, 0.5, 0.5], "xy": [0.0, 2.0]}]}, "overlap"),
    ({"objects": [{"library": "tin_can", "xy": [1.3, 0.0], "z": 0.6}]}, "overlap"),  # inside the table top
    ({"table": {"size": [20.0, 20.0]}, "objects": [{"library": "tin_can"}]}, "outside the room"),
    ({"room": {"size": [1e-9, 1e-9]}, "objects": [{"library": "tin_can"}]}, "room.size"),
    ({"objects": [{"library": "tin_can", "xy": [True, False]}]}, "expected 2 numbers"),
    ({"objects": [{"library": None}]}, r"library: must be a library object name .*got null"),
    ({"objects": [{"library": "tin_can", "name": "a", "xy": [1.2, 0.2]},
                  {"library": "box", "name": "a", "xy": [1.4, -0.2]}]}, "a second element named 'a'"),
    ({"name": [1, 2], "objects": [{"library": "tin_can"}]}, "name"),
    ({"objects": [{"library": "tin_can"}], "object_region": {"size": [1000, 1000, 1000]}}, "object_region"),
])
def test_scenes_that_place_things_where_they_cannot_be_are_refused(spec, words):
    """Silent acceptance before: each of these built a scene."""
    with pytest.raises(InvalidInputError, match=words):
        tg.Scene.from_spec(spec)


def test_every_preset_passes_the_placement_rules():
    for name in tg.Scene.preset_names():
        tg.Scene.preset(name)  # the rules hold for the scenes the project ships


def test_objects_close_but_apart_are_accepted():
    scene = tg.Scene.from_spec({"objects": [{"library": "tin_can", "xy": [1.3, -0.1]},
                                            {"library": "box", "xy": [1.3, 0.12]}]})
    assert len(scene.objects) == 2


def test_too_many_objects_is_a_resource_limit():
    with pytest.raises(ResourceLimitError, match="at most 100"):
        tg.Scene.from_spec({"objects": [{"library": "tin_can"}] * 500})


def _obj(path, faces):
    v = [(x, y, z) for x in (0, .05) for y in (0, .05) for z in (0, .05)]
    path.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in v) + "".join(f"f {a} {b} {c}\n" for a, b, c in faces))
    return path


CUBE = [(1, 2, 4), (1, 4, 3), (1, 5, 6), (1, 6, 2), (1, 3, 7), (1, 7, 5), (2, 6, 8), (2, 8, 4), (3, 4, 8),
        (3, 8, 7), (5, 7, 8), (5, 8, 6)]


def test_physics_refuses_a_mesh_that_is_not_watertight(tmp_path):
    """Hang before: CoACD and MuJoCo on an open box. Now a DecompositionError at once."""
    open_box = tg.Scene.from_spec({"objects": [{"mesh": str(_obj(tmp_path / "open.obj", CUBE[:-2]))}]})
    cfg = tg.default_config().physics.coacd
    with pytest.raises(DecompositionError, match="not watertight"):
        convex_pieces(open_box, "open", cfg)


def test_mujoco_instability_is_a_typed_error_and_its_warning_is_not_printed(capfd):
    m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body>"
                                       "</worldbody></mujoco>")
    d = mujoco.MjData(m)
    d.qvel[:] = 1e30  # diverged: MuJoCo warns (BADQVEL) and resets
    mujoco.mj_step(m, d)
    with pytest.raises(InvalidInputError, match="went unstable"):
        _check_stable(d, "cube")
    assert "WARNING" not in capfd.readouterr().err


# -- grasps.json ----------------------------------------------------------------------------------
def _grasp(**kw):
    T = np.eye(4)
    T[:3, 3] = [1.3, 0.0, 0.8]
    Tp = T.copy()
    Tp[2, 3] += 0.1
    g = {"type": "lateral", "T_W_Gf": T.tolist(), "T_W_Gp": Tp.tolist(), "rank": 1.0}
    g.update(kw)
    return g


def _far(z):
    T = np.eye(4)
    T[:3, 3] = [1.3, 0.0, z]
    return T.tolist()


@pytest.mark.parametrize("entry, words", [
    (_grasp(T_W_Gf=_far(1e30), T_W_Gp=_far(1e30)), "more than 1000 m"),
    (_grasp(T_W_Gp=_far(100.8)), "T_W_Gp is 100 m from T_W_Gf"),
    (_grasp(rank=float("nan")), "rank must be a finite number"),
    (_grasp(rank="best"), "rank must be a finite number"),
    (_grasp(task_rank=True), "task_rank"),
    (_grasp(type=""), "type must be a grasp-type name"),
    (_grasp(type=7), "type must be a grasp-type name"),
    ({"type": "lateral"}, "'T_W_Gf' is missing"),
    (_grasp(T_W_Gf="identity"), "T_W_Gf"),
    (_grasp(T_W_Gf=[[2, 0, 0, 1.3], [0, 1, 0, 0], [0, 0, 1, 0.8], [0, 0, 0, 1]]), "T_W_Gf"),
])
def test_grasp_entries_out_of_bounds_are_refused(entry, words):
    with pytest.raises(InvalidInputError, match=words):
        check_grasp(entry, "grasps[0]")


def test_a_grasps_file_with_nan_rank_is_refused_whole(tmp_path):
    p = tmp_path / "g.json"
    p.write_text('{"grasps": [' + json.dumps(_grasp()) + ', {"type": "lateral", "rank": NaN}]}')
    with pytest.raises(InvalidInputError, match=r"grasps\[1\]"):
        load_grasps(p)


def test_a_trial_refuses_a_pre_grasp_beyond_its_types_approach(tin_can_scene):
    from taskgrasp.physics import GraspTrial
    trial = GraspTrial(tin_can_scene, "sdh")
    with pytest.raises(InvalidInputError, match="at most 1 m back"):
        trial.run(_grasp(T_W_Gp=_far(2.3)))
    with pytest.raises(InvalidInputError, match="outside scene"):
        trial.run(_grasp(T_W_Gf=_far(40.0), T_W_Gp=_far(40.1)))
    with pytest.raises(InvalidInputError, match="seed"):
        trial.run(_grasp(), seed=-1)
    with pytest.raises(InvalidInputError, match="pose_error"):
        trial.run(_grasp(), pose_error=(1e9, 0))


# -- gripper descriptions -------------------------------------------------------------------------
def _sdh(mutate):
    d = tg.GripperModel.sdh().to_dict()
    mutate(d["types"])
    return d


@pytest.mark.parametrize("mutate, words", [
    (lambda t: t["lateral"]["constraints"].__setitem__(0, {"min": [-1000] * 3, "max": [1000] * 3}), "within 0.5 m"),
    (lambda t: t["lateral"].__setitem__("fingers", t["lateral"]["fingers"][:1]), "2 - 16 contact vectors"),
    (lambda t: t["power"]["fingers"][0].__setitem__("length", 1e9), "length must be a length in"),
    (lambda t: t["power"]["fingers"][0].__setitem__("spacing", -1.0), "spacing"),
    (lambda t: t["power"].__setitem__("approach_distance", 1e6), "approach_distance"),
    (lambda t: t["power"]["fingers"][0].__setitem__("start", [0, 50.0, 0]), "within 0.5 m"),
    (lambda t: t["power"]["fingers"][0].__setitem__("start", [True, 0, 0]), "three numbers"),
    (lambda t: t["power"].__setitem__("fingers", t["power"]["fingers"] * 10), "2 - 16"),
])
def test_gripper_descriptions_out_of_bounds_are_refused(mutate, words):
    """Hang before (+-1000 m boxes), silent acceptance (a one-finger lateral type)."""
    with pytest.raises(InvalidInputError, match=words):
        tg.GripperModel.from_dict(_sdh(mutate))


def test_the_shipped_grippers_pass_the_bounds():
    assert tg.GripperModel.sdh().type_names == ["lateral", "tripodal", "power", "fingertip", "two_finger"]
    assert tg.GripperModel.parallel_jaw().type_names


# -- the API's sizes, seeds and dtypes ------------------------------------------------------------
@pytest.mark.parametrize("call, error", [
    (lambda s: s.sample_surface(10**10), ResourceLimitError),
    (lambda s: s.sample_surface(0), InvalidInputError),
    (lambda s: s.sample_surface(2.5), InvalidInputError),
    (lambda s: s.sample_surface(10, seed=-1), InvalidInputError),
    (lambda s: s.scan(seed=2**64), InvalidInputError),
    (lambda s: s.scan(seed=1.5), InvalidInputError),
    (lambda s: s.scan(threads=2**40), ResourceLimitError),
    (lambda s: s.scan(view=(0, 30, 0.0)), InvalidInputError),
    (lambda s: s.scan(view=(1j, 30, 1.2)), InvalidInputError),
    (lambda s: s.velodyne_scan(np.eye(4), seed=-3), InvalidInputError),
])
def test_scene_calls_out_of_range_are_typed(tin_can_scene, call, error):
    """Tracebacks before (TypeError / OverflowError from the bindings)."""
    with pytest.raises(error):
        call(tin_can_scene)


@pytest.mark.parametrize("indices", [[10**9], [-10], [0.5], [[0, 1]], np.ones(2, bool)])
def test_select_refuses_indices_out_of_range(indices):
    with pytest.raises(InvalidInputError, match="select"):
        tg.PointCloud(np.zeros((3, 3))).select(indices)


def test_select_still_takes_indices_masks_and_empty_lists():
    c = tg.PointCloud(np.arange(9.0).reshape(3, 3))
    assert len(c.select([0, -1])) == 2 and len(c.select(np.array([True, False, True]))) == 2
    assert len(c.select([])) == 0


@pytest.mark.parametrize("dtype", [complex, bool, object])
def test_clouds_refuse_complex_boolean_and_object_arrays(dtype):
    with pytest.raises(InvalidInputError, match="real numbers|numbers"):
        tg.PointCloud(np.zeros((3, 3), dtype=dtype))


def test_planner_threads_and_seeds_elsewhere_are_bounded(tin_can_scene):
    cloud, _ = tin_can_scene.sample_surface(500, seed=0)
    with pytest.raises(ResourceLimitError):
        tg.GraspPlanner(tg.GripperModel.sdh()).plan(cloud, threads=2**40)
    from taskgrasp.robot import Robot
    robot = Robot.load()
    with pytest.raises(InvalidInputError, match="seed"):
        robot.ik(robot.fk([0, 0.8, 0.9, 0, 0.6, 0], "G"), seed=-1)
    from taskgrasp.simulation import simulated_mission
    with pytest.raises(InvalidInputError, match="seed"):
        simulated_mission("tin_can", seed=2**64)


def test_an_unknown_trial_target_is_still_an_unknown_name(tin_can_scene):
    from taskgrasp.physics import GraspTrial
    from taskgrasp.physics.batch import run_trials
    with pytest.raises(UnknownNameError):
        run_trials(GraspTrial(tin_can_scene, "sdh"), [(0, _grasp())], target="teapot")


def test_a_region_centre_outside_the_room_and_a_device_as_scene_are_refused():
    with pytest.raises(InvalidInputError, match="object_region.center"):
        tg.Scene.from_spec({"objects": [{"library": "tin_can"}], "object_region": {"center": [100, 0, 1]}})
    with pytest.raises(tg.FileIOError, match="device"):
        tg.Scene.load("/dev/zero")  # a path, not an unknown preset


@pytest.mark.parametrize("q", [[0j] * 6, [float("nan")] * 6, ["a"] * 6])
def test_robot_configurations_are_real_and_finite(q):
    from taskgrasp.robot import Robot
    with pytest.raises(InvalidInputError, match="configuration"):
        Robot.load().fk(q, "G")


@pytest.mark.parametrize("overlay", [
    {"planning": {"grasp_base": {"samples": 10**9}}},          # reach hung on it
    {"perception": {"table": {"max_iterations": 10**12}}},
    {"world_octree": {"resolution": 1e-6}},
    {"object_map": {"resolution": 1e-9}},
    {"registration": {"max_iterations": 10**9}},
    {"scan": {"view": [180, 30, 1e-9]}},
    {"nbv": {"views": 10**9}},                                 # model ran out of memory on it
    {"sensors": {"hokuyo": {"beams": 10**9}}},
    {"sensors": {"hokuyo": {"sweep_step_deg": 1e-9}}},         # vector::reserve before
])
def test_config_values_that_would_allocate_or_run_without_bound_are_refused(overlay):
    with pytest.raises(InvalidInputError):
        tg.load_config(overrides=overlay)


def test_a_mesh_scaled_a_million_times_is_refused_before_physics(tmp_path):
    """Hang before: MuJoCo went unstable on a 50 km cube and ran on."""
    with pytest.raises(InvalidInputError, match="outside the room"):
        tg.Scene.from_spec({"objects": [{"mesh": str(_obj(tmp_path / "cube.obj", CUBE)), "scale": 1e6}]})
