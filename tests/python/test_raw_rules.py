"""The raw-cloud rules of the failure classes (docs/raw_clouds.md "Failure classes"): the table
cut at the measured noise band when the RANSAC band left no grasp, sparse fragments refused as
objects, and grasps in a cloud's frame mapped into W by the commands that act in W. Each on
known geometry, with its failure case."""

from __future__ import annotations

import json

import numpy as np
import pytest

from taskgrasp.config import load_config
from taskgrasp.errors import InvalidInputError, NoObjectError
from taskgrasp.grasp.grasps_file import load_grasps, load_grasps_in_world
from taskgrasp.grasp.plan_raw import plan_cloud
from taskgrasp.raw_cloud import load_cloud_pose, prepare
from taskgrasp.raw_cloud.support import surface_spacing
from taskgrasp.sim import Scene
from taskgrasp.sim.depth_camera import depth_view, velodyne_cloud

QUICK = load_config(overrides={"grasp": {"quality_limit": 30}})


def test_a_short_object_is_cut_at_the_table_s_noise_band():
    """The tuna can (3.3 cm) keeps 1.3 cm above the 2 cm RANSAC band and gets no grasp there; the
    table's noise band (a few mm at 0.8 m) keeps its side (completed: one view)."""
    view = depth_view(Scene.preset("tuna_can"), view=(46.0, 35.0, 0.8), seed=0)
    thr = QUICK.perception.table.distance_threshold
    plan = plan_cloud(view.points, config=QUICK)
    assert plan.grasps and plan.table_cuts[0] < thr / 2
    assert plan.to_dict()["objects"][0]["table_cut_m"] == pytest.approx(plan.table_cuts[0])
    assert plan.plans[0].grasps and all(np.asarray(g.contacts)[:, 2].min() > plan.table_cuts[0] - 0.01
                                        for g in plan.plans[0].grasps[:10])


def test_a_tall_object_keeps_the_ransac_cut():
    """Failure case of the fallback: an object with grasps above the RANSAC band is not recut."""
    view = depth_view(Scene.preset("tin_can"), view=(30.0, 35.0, 0.8), seed=1)
    plan = plan_cloud(view.points, config=QUICK)
    assert plan.grasps and plan.table_cuts == [QUICK.perception.table.distance_threshold]


def test_surface_spacing_is_the_second_neighbour_s_distance():
    g = np.arange(0.0, 0.1, 0.003)
    sheet = np.array([[x, y, 0.0] for x in g for y in g])
    assert surface_spacing(sheet) == pytest.approx(0.003, rel=0.01)  # four neighbours at the spacing
    # Rings 4 cm apart, 1.2 cm between a ring's points: the second neighbour is along the ring.
    rings = np.array([[x, y, 0.0] for x in np.arange(0.0, 0.3, 0.012) for y in (0.0, 0.04, 0.08)])
    assert surface_spacing(rings) == pytest.approx(0.012, rel=0.01)
    assert surface_spacing(rings) > QUICK.grasp.voxel >= surface_spacing(sheet)
    assert surface_spacing(rings[:2]) == np.inf


def test_velodyne_fragments_are_not_objects():
    """The mast Velodyne sees no preset object from beside the robot's start; the 30 - 44 point
    fragments it leaves on the furniture's tops were objects before the sampling rule."""
    scene = Scene.preset("tin_can")
    T = np.eye(4)
    T[:3, 3] = [0.3, 0.1, QUICK.sensors.velodyne.mast_height]
    cloud = velodyne_cloud(scene, T)
    with pytest.raises(NoObjectError, match="sampled as densely as the planner's"):
        prepare(cloud.points[cloud.valid], object="all", config=QUICK)
    # Failure case: a planner voxel coarser than the fragments' rings takes them again.
    coarse = load_config(overrides={"grasp": {"voxel": 0.03}})
    assert prepare(cloud.points[cloud.valid], object="all", config=coarse).objects


# -- grasps in a cloud's frame, read in W -----------------------------------------------------
@pytest.fixture(scope="module")
def camera_grasps(tmp_path_factory):
    scene = Scene.preset("tin_can")
    view = depth_view(scene, view=(20.0, 35.0, 0.8), seed=1)
    plan = plan_cloud(view.points, config=QUICK, types="lateral")
    folder = tmp_path_factory.mktemp("frame")
    plan.to_json(folder / "g.json")
    (folder / "pose.json").write_text(json.dumps({"T_W_S": view.T_W_S.tolist(), "frame": "sensor"}))
    return folder, view, plan


def test_grasps_in_the_cloud_frame_round_trip_into_w(camera_grasps):
    folder, view, plan = camera_grasps
    T_W_C = load_cloud_pose(folder / "pose.json")
    assert np.allclose(T_W_C, view.T_W_S)
    in_W = load_grasps_in_world(folder / "g.json", T_W_C)
    in_C = load_grasps(folder / "g.json")
    assert len(in_W) == len(in_C) == len(plan.grasps)
    can = Scene.preset("tin_can").element("tin_can")
    for gw, gc in zip(in_W[:10], in_C[:10]):
        assert np.allclose(gw["T_W_Gf"], T_W_C @ np.asarray(gc["T_W_Gf"]), atol=1e-12)
        assert np.allclose(np.linalg.inv(T_W_C) @ np.asarray(gw["T_W_Gp"]), gc["T_W_Gp"], atol=1e-9)
        c = np.asarray(gw["contacts"])
        assert np.all(np.linalg.norm(c[:, :2] - can.T_W_O[:2, 3], axis=1) < can.dimensions[0] / 2 + 0.015)
    assert np.allclose(load_cloud_pose("world"), np.eye(4))


def test_grasps_in_the_cloud_frame_need_the_cloud_pose(camera_grasps, tmp_path):
    folder, _, _ = camera_grasps
    with pytest.raises(InvalidInputError, match="--cloud-pose"):
        load_grasps_in_world(folder / "g.json")
    # A file in W (no frame record) takes no cloud pose.
    doc = json.loads((folder / "g.json").read_text())
    del doc["frame"]
    (tmp_path / "w.json").write_text(json.dumps(doc))
    assert len(load_grasps_in_world(tmp_path / "w.json")) == len(doc["grasps"])
    with pytest.raises(InvalidInputError, match="in W already"):
        load_grasps_in_world(tmp_path / "w.json", np.eye(4))
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(InvalidInputError):
        load_grasps_in_world(folder / "g.json", bad)
