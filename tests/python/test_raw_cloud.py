"""Raw sensor clouds (issue 20): the simulated depth camera and Velodyne, organised PCD with NaN,
raw_cloud.prepare (plane, clusters, planner frame), plan_cloud (grasps in the cloud's frame,
symmetry completion) and their typed errors. Ground truth is the simulator's."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from taskgrasp.cloud import PointCloud
from taskgrasp.config import load_config
from taskgrasp.errors import InvalidInputError, NoObjectError, NoPlaneError, UnknownNameError
from taskgrasp.grasp.plan_raw import plan_cloud
from taskgrasp.raw_cloud import RawCloud, load_frame, parse_vector, prepare
from taskgrasp.sim import Scene
from taskgrasp.sim.depth_camera import camera_pose, depth_view, velodyne_cloud

#: Force closure for the best 30 contact sets only (the slow part of planning).
QUICK = load_config(overrides={"grasp": {"quality_limit": 30}})
VIEW = (30.0, 35.0, 0.8)


@pytest.fixture(scope="module")
def can_scene():
    return Scene.preset("tin_can")


@pytest.fixture(scope="module")
def can_view(can_scene):
    return depth_view(can_scene, view=VIEW, seed=1)


@pytest.fixture(scope="module")
def can_truth(can_scene):
    pts, _ = can_scene.sample_surface(200_000, seed=0, names=["tin_can"])
    return cKDTree(pts.points)


@pytest.fixture(scope="module")
def can_plan(can_view):
    return plan_cloud(can_view.points, config=QUICK)


# -- the simulated sensors -------------------------------------------------------------------
def test_depth_camera_is_organised_in_the_camera_frame_with_nan_for_no_return(can_scene, can_view):
    cam = QUICK.sensors.depth_camera
    assert can_view.points.shape == (cam.width * cam.height, 3)
    valid = can_view.valid
    assert 0 < valid.sum() < len(valid)  # the sky above the walls returns nothing ...
    assert np.all(np.isnan(can_view.points[~valid])) and np.all(can_view.element_ids[~valid] == -1)
    z = can_view.points[valid, 2]
    assert np.all((z >= cam.min_range) & (z <= cam.max_range))  # z forward, the depth window
    # Pixel (u, v) projects back to itself: the pinhole model and row-major layout.
    K = can_view.K
    uv = (can_view.points[valid] @ K.T)[:, :2] / z[:, None]
    rows, cols = np.divmod(np.flatnonzero(valid), cam.width)
    assert np.allclose(uv[:, 0], cols, atol=1e-6) and np.allclose(uv[:, 1], rows, atol=1e-6)
    # y down: the table (below the camera) has y > 0 in C; the object is what the centre sees.
    table_id = can_scene.element("table").id
    assert np.median(can_view.points[can_view.element_ids == table_id, 1]) > 0
    assert (can_view.element_ids == can_scene.element("tin_can").id).sum() > 500


def test_depth_noise_is_along_the_ray_with_sigma_a_z_squared(can_scene):
    clean_cfg = load_config(overrides={"sensors": {"depth_camera": {"noise_a": 0.0}}})
    clean = depth_view(can_scene, view=VIEW, config=clean_cfg)
    noisy = depth_view(can_scene, view=VIEW, seed=3)
    both = clean.valid & noisy.valid
    z = clean.points[both, 2]
    dz = noisy.points[both, 2] - z
    # Along the ray: x / z and y / z (the pixel) unchanged.
    assert np.allclose(noisy.points[both, :2] / noisy.points[both, 2:], clean.points[both, :2] / z[:, None], atol=1e-9)
    a = QUICK.sensors.depth_camera.noise_a
    for lo, hi in ((0.6, 1.0), (1.5, 2.5)):
        band = (z > lo) & (z < hi)
        assert band.sum() > 5000
        ratio = np.std(dz[band] / (a * z[band] ** 2))
        assert ratio == pytest.approx(1.0, abs=0.05)
    # The clean image lies on the true surfaces (the frame and the projection are right).
    pts_W = clean.points_W()[clean.valid]
    truth, _ = can_scene.sample_surface(100_000, seed=0, names=["tin_can"])
    on_can = clean.element_ids[clean.valid] == can_scene.element("tin_can").id
    d, _ = cKDTree(truth.points).query(pts_W[on_can])
    assert np.percentile(d, 95) < 0.003


def test_camera_pose_is_z_forward_y_down():
    T = camera_pose([0, 0, 1], [1, 0, 1])
    assert np.allclose(T[:3, 2], [1, 0, 0]) and np.allclose(T[:3, 1], [0, 0, -1]) and np.allclose(T[:3, 0], [0, -1, 0])
    with pytest.raises(InvalidInputError):
        camera_pose([0, 0, 1], [0, 0, 2])  # along up: no roll defined


def test_velodyne_cloud_is_in_the_sensor_frame(can_scene):
    T = np.eye(4)
    T[:3, 3] = [0.3, 0.1, 1.8]
    v = velodyne_cloud(can_scene, T)
    assert v.height == 1 and v.width == len(v.points) > 1000
    scan = can_scene.velodyne_scan(T)
    assert np.allclose(v.points_W(), scan.points_W, atol=1e-9)


# -- files -----------------------------------------------------------------------------------
@pytest.mark.parametrize("float32", [True, False])
@pytest.mark.parametrize("frame", ["sensor", "world"])
def test_organised_pcd_with_nan_round_trips(tmp_path, can_view, float32, frame):
    path = tmp_path / "scan.pcd"
    can_view.write_pcd(path, frame=frame, float32=float32)
    raw = RawCloud.read(path)
    assert (raw.width, raw.height) == (can_view.width, can_view.height)
    assert raw.dtype == ("float32" if float32 else "float64") and raw.normals is None
    expected = can_view.points if frame == "sensor" else can_view.points_W()
    nan = np.isnan(raw.points).any(axis=1)
    assert np.array_equal(nan, ~can_view.valid)  # NaN where, and only where, nothing returned
    assert np.allclose(raw.points[~nan], expected[~nan], atol=1e-6 if float32 else 1e-12, rtol=1e-6)
    if frame == "sensor":
        assert np.allclose(raw.viewpoint, 0) and np.allclose(raw.orientation, [1, 0, 0, 0])
    else:  # VIEWPOINT is the camera pose in W
        assert np.allclose(raw.viewpoint, can_view.T_W_S[:3, 3], atol=1e-5)
        w, x, y, z = raw.orientation
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        assert np.allclose(R, can_view.T_W_S[:3, :3], atol=1e-5)
    # The strict reader still refuses NaN: only the raw path accepts them.
    with pytest.raises(InvalidInputError, match="not finite"):
        PointCloud.read(path)


def test_ply_without_viewpoint_reads_as_unorganised(tmp_path):
    PointCloud(np.random.default_rng(0).normal(size=(50, 3))).write(tmp_path / "c.ply")
    raw = RawCloud.read(tmp_path / "c.ply")
    assert raw.height == 1 and raw.width == 50 and raw.viewpoint is None and raw.orientation is None


# -- preparation -----------------------------------------------------------------------------
def test_prepare_finds_the_table_and_the_object(can_scene, can_view):
    prep = prepare(can_view.points, config=QUICK)
    # The planner frame's z is the table's normal and its origin on the table, in W.
    T_W_P = can_view.T_W_S @ prep.T_C_P
    assert np.degrees(np.arccos(T_W_P[2, 2])) < 1.0
    assert T_W_P[2, 3] == pytest.approx(can_scene.table_height, abs=0.005)
    assert len(prep.objects) == 1 and prep.stats["normals_source"] == "estimated"
    obj = prep.objects[0].cloud
    can = can_scene.element("tin_can")
    pts_W = obj.points @ T_W_P[:3, :3].T + T_W_P[:3, 3]
    assert np.all(np.linalg.norm(pts_W[:, :2] - can.T_W_O[:2, 3], axis=1) < can.dimensions[0] / 2 + 0.01)
    # Outward normals: on a standing cylinder they point away from its axis (or up, on the lid).
    radial = pts_W[:, :2] - can.T_W_O[:2, 3]
    n_W = obj.normals @ T_W_P[:3, :3].T
    side = n_W[:, 2] < 0.5
    assert np.mean(np.einsum("ij,ij->i", radial[side], n_W[side, :2]) > 0) > 0.95


def test_up_and_frame_options_agree_with_the_found_plane(tmp_path, can_view):
    found = prepare(can_view.points, config=QUICK)
    up_C = can_view.T_W_S[:3, :3].T @ np.array([0.0, 0.0, 1.0])
    given = prepare(can_view.points, up=up_C, config=QUICK)
    assert given.stats["up_source"] == "given"
    # The same table (RANSAC's samples differ with the up it searches around).
    assert np.degrees(np.arccos(np.clip(given.T_C_P[:3, 2] @ found.T_C_P[:3, 2], -1, 1))) < 0.5
    assert np.linalg.norm(given.T_C_P[:3, 3] - found.T_C_P[:3, 3]) < 0.005
    path = tmp_path / "T_W_C.json"
    path.write_text('{"T_W_C": %s}' % can_view.T_W_S.tolist())
    framed = prepare(can_view.points, T_F_C=load_frame(path), config=QUICK)
    assert framed.stats["up_source"] == "given"
    assert np.allclose(framed.T_C_P, given.T_C_P, atol=1e-9)  # the frame's z is that up
    text = tmp_path / "T.txt"
    text.write_text("\n".join(" ".join(f"{v:.17g}" for v in row) for row in can_view.T_W_S))
    assert np.allclose(load_frame(text), can_view.T_W_S)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_float32_and_float64_and_organised_arrays_are_accepted(can_view, dtype):
    arr = can_view.points.astype(dtype).reshape(can_view.height, can_view.width, 3)
    prep = prepare(arr, config=QUICK)
    assert prep.stats["dtype"] == np.dtype(dtype).name
    assert (prep.stats["width"], prep.stats["height"]) == (can_view.width, can_view.height)
    assert prep.stats["non_finite_dropped"] == int((~can_view.valid).sum())
    assert len(prep.objects) == 1


def test_two_objects_largest_nearest_all():
    scene = Scene.preset("tin_can_drill")
    view = depth_view(scene, view=(0.0, 40.0, 0.9))
    prep_all = prepare(view.points, object="all", config=QUICK)
    assert len(prep_all.objects) == 2
    largest = prepare(view.points, object="largest", config=QUICK).objects[0]
    nearest = prepare(view.points, object="nearest", config=QUICK).objects[0]
    assert largest.points == max(o.points for o in prep_all.objects)
    dists = [np.linalg.norm(o.centroid_C) for o in prep_all.objects]  # the viewpoint is C's origin
    assert np.linalg.norm(nearest.centroid_C) == pytest.approx(min(dists))
    # Each cluster is one of the true objects: its centroid is within its footprint in W.
    truth = {o.name: o.T_W_O[:2, 3] for o in scene.objects}
    for o in prep_all.objects:
        c_W = view.T_W_S[:3, :3] @ o.centroid_C + view.T_W_S[:3, 3]
        assert min(np.linalg.norm(c_W[:2] - t) for t in truth.values()) < 0.08


def test_whole_room_scan_plans_on_the_object_clusters(can_scene):
    """Issue 20 failure 3: a whole-room Hokuyo scan in W (normals, no crop) exceeded the grid
    bound; the planner now sees the object cluster only."""
    scan = can_scene.scan(seed=0)
    cloud = scan.cloud()
    prep = prepare((cloud.points, cloud.normals), config=QUICK)
    assert prep.stats["normals_source"] == "file"
    size = prep.objects[0].size
    dims = can_scene.element("tin_can").dimensions
    assert np.all(size <= dims + 0.03)  # the can, not the room


# -- planning --------------------------------------------------------------------------------
def test_grasps_land_on_the_object(can_view, can_plan, can_truth):
    """Issue 20 failure 2: one view gave 0 grasps; with completion its grasps touch the can."""
    assert len(can_plan.grasps) > 0
    T = can_view.T_W_S
    for g in can_plan.grasps[:20]:
        d, _ = can_truth.query(g.contacts @ T[:3, :3].T + T[:3, 3])
        assert d.max() < 0.015  # within a planner voxel of the true surface
    comp = can_plan.completions[0]
    assert comp is not None and comp.completed.sum() > 0.3 * len(comp.completed)


def test_completed_contacts_rank_after_measured(can_plan):
    marks = can_plan.completed_contacts
    assert marks == sorted(marks)
    # Every opposed grasp of a one-sided cylinder has a finger on the hidden side; the ones
    # with fewer such contacts come first.
    assert any(m > 0 for m in marks)


def test_completion_recovers_the_hidden_side(can_scene, can_view, can_plan):
    """The mirrored points lie on the true (hidden) surface of the can."""
    comp = can_plan.completions[0]
    T_W_P = can_view.T_W_S @ can_plan.T_C_P
    pts_W = comp.cloud.points[comp.completed] @ T_W_P[:3, :3].T + T_W_P[:3, 3]
    truth, _ = can_scene.sample_surface(200_000, seed=0, names=["tin_can"])
    d, _ = cKDTree(truth.points).query(pts_W)
    assert np.median(d) < 0.005
    # A mirror that maps the seen side onto itself (a plane along the line of sight) adds nothing:
    # the chosen plane is across the line of sight.
    vp_P = can_plan.prepared.to_P(np.zeros((1, 3)))[0]
    sight = -vp_P[:2] / np.linalg.norm(vp_P[:2])
    assert abs(comp.plane[:2] @ sight) > 0.7


@pytest.mark.parametrize("threads", [1, 3])
def test_the_symmetry_plane_is_the_same_for_any_thread_count(can_plan, threads):
    from taskgrasp.grasp.completion import complete_by_symmetry
    prep = can_plan.prepared
    obj = prep.objects[0].cloud
    observed = prep.to_P(prep.observed_C)
    vp_P = prep.to_P(prep.viewpoint_C[None])[0]
    one = complete_by_symmetry(obj, observed, vp_P, QUICK, threads=1)
    many = complete_by_symmetry(obj, observed, vp_P, QUICK, threads=threads)
    assert np.array_equal(one.plane, many.plane) and one.violations == many.violations
    assert np.array_equal(one.cloud.points, many.cloud.points) and one.hypotheses == many.hypotheses


def test_no_completion_on_one_view_finds_no_opposed_normals(can_view):
    plan = plan_cloud(can_view.points, completion="none", config=QUICK)
    assert plan.completions == [None] and all(c == 0 for c in plan.completed_contacts)
    assert len(plan.grasps) < len(plan_cloud(can_view.points, config=QUICK).grasps)


def test_frame_round_trips(can_view, can_truth):
    """Planning the camera-frame cloud and the world-frame cloud gives the same planner frame and
    grasps on the same object, in their own frames."""
    in_C = plan_cloud(can_view.points, config=QUICK)
    in_W = plan_cloud(can_view.points_W(), viewpoint=can_view.T_W_S[:3, 3], up=(0, 0, 1), config=QUICK)
    T = can_view.T_W_S
    T_W_P_a, T_W_P_b = T @ in_C.T_C_P, in_W.T_C_P
    assert np.degrees(np.arccos(np.clip(T_W_P_a[:3, 2] @ T_W_P_b[:3, 2], -1, 1))) < 0.5
    assert np.linalg.norm(T_W_P_a[:3, 3] - T_W_P_b[:3, 3]) < 0.01
    assert np.allclose(T_W_P_a[:3, :3], T_W_P_b[:3, :3], atol=0.02)  # x from the sensor's foot too
    # Grasps: both sets on the can; the counts agree to within the voxel grids' alignment.
    for plan, T_frame in ((in_C, T), (in_W, np.eye(4))):
        for g in plan.grasps[:10]:
            d, _ = can_truth.query(g.contacts @ T_frame[:3, :3].T + T_frame[:3, 3])
            assert d.max() < 0.015
    a, b = len(in_C.grasps), len(in_W.grasps)
    assert abs(a - b) <= 0.35 * max(a, b)
    # The grasps file holds the planner frame beside the grasps, and the grasps map by it.
    doc = in_C.to_dict()
    T_C_P = np.asarray(doc["frame"]["T_cloud_planner"])
    g0, p0 = in_C.grasps[0], in_C.plans[0].grasps
    assert np.allclose(np.asarray(doc["grasps"][0]["T_W_Gf"]), g0.T_W_Gf)
    assert any(np.allclose(T_C_P @ p.T_W_Gf, g0.T_W_Gf, atol=1e-9) for p in p0)


def test_given_normals_are_used(can_scene):
    scan = can_scene.scan(seed=2)
    cloud = scan.cloud()
    plan = plan_cloud((cloud.points, cloud.normals), config=QUICK)
    assert plan.prepared.stats["normals_source"] == "file"


# -- bad input -------------------------------------------------------------------------------
def test_all_nan_cloud_is_a_typed_error():
    with pytest.raises(InvalidInputError, match="NaN"):
        prepare(np.full((100, 3), np.nan))
    with pytest.raises(InvalidInputError, match="empty"):
        prepare(np.zeros((0, 3)))


def test_cloud_without_a_plane_is_a_typed_error():
    rng = np.random.default_rng(0)
    ball = rng.normal(size=(4000, 3))
    ball = 0.05 * ball / np.linalg.norm(ball, axis=1, keepdims=True) + [0, 0, 0.8]
    with pytest.raises(NoPlaneError, match="no supporting plane"):
        prepare(ball)


def test_cloud_of_only_a_plane_is_a_typed_error(can_scene):
    # A depth view of the bare table: the library object moved far away.
    scene = Scene.preset("tin_can")
    T = scene.element("tin_can").T_W_O.copy()
    T[:3, 3] += [0.0, 0.0, -5.0]  # under the floor: out of sight
    scene.move_objects({"tin_can": T})
    view = depth_view(scene, view=VIEW)
    with pytest.raises(NoObjectError, match="no object on it"):
        prepare(view.points, config=QUICK)
    rng = np.random.default_rng(1)
    flat = np.column_stack([rng.uniform(-0.5, 0.5, (5000, 2)), np.zeros(5000)]) + [0, 0, -0.8]
    with pytest.raises(NoObjectError):
        prepare(flat, up=(0, 0, 1))


@pytest.mark.parametrize("text", ["1,2", "a,b,c", "1,2,nan", "", "1,,2", "1,2,3,4"])
def test_bad_vector_strings_are_typed_errors(text):
    with pytest.raises(InvalidInputError, match="--viewpoint"):
        parse_vector(text, "--viewpoint")


def test_bad_arguments_are_typed_errors(can_view):
    with pytest.raises(InvalidInputError):
        prepare(can_view.points, viewpoint=(0, 0))
    with pytest.raises(InvalidInputError):
        prepare(can_view.points, up=(0, 0, 0))
    with pytest.raises(UnknownNameError):
        prepare(can_view.points, object="smallest")
    with pytest.raises(InvalidInputError):
        plan_cloud(can_view.points, completion="magic")
    with pytest.raises(InvalidInputError):
        prepare(np.zeros((10, 2)))
    with pytest.raises(InvalidInputError):
        prepare(can_view.points, T_F_C=np.ones((4, 4)))


# -- configuration -----------------------------------------------------------------------------
@pytest.mark.parametrize("overrides", [
    {"sensors": {"depth_camera": {"width": 0}}},
    {"sensors": {"depth_camera": {"fx": -1.0}}},
    {"sensors": {"depth_camera": {"max_incidence_deg": 95.0}}},
    {"perception": {"raw_cloud": {"symmetry_offsets": [0.1, -0.1]}}},
    {"perception": {"raw_cloud": {"completion": "poisson"}}},
    {"perception": {"raw_cloud": {"up_tolerance_deg": 90.0}}},
])
def test_bad_raw_cloud_config_is_refused(overrides):
    with pytest.raises(InvalidInputError):
        load_config(overrides=overrides)


def test_camera_intrinsics_come_from_the_config(can_scene):
    small = load_config(overrides={"sensors": {"depth_camera": {"width": 160, "height": 120, "fx": 131.25,
                                                                "fy": 131.25, "cx": 79.5, "cy": 59.5}}})
    img = depth_view(can_scene, view=VIEW, config=small)
    assert img.depth.shape == (120, 160)
    full = depth_view(can_scene, view=VIEW, seed=1)
    # A quarter of the resolution at a quarter of the focal length: the same field of view, so
    # the small image's pixel centre (u, v) sees what the full one sees at (4u + 1.5, 4v + 1.5).
    u, v = 80, 60
    assert img.depth[v, u] == pytest.approx(full.depth[4 * v + 1, 4 * u + 1], abs=0.01)
    assert abs(np.nanmedian(img.depth) - np.nanmedian(full.depth)) < 0.05
