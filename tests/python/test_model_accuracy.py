"""The model-accuracy measure: exact point-to-mesh distances on known geometry, and
ObjectModeller.accuracy on models whose distance to the truth is known by construction."""

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.errors import InvalidInputError
from taskgrasp.modelling import ObjectModeller
from taskgrasp.surface_distance import point_mesh_distance

# The unit cube [0, 1]^3 as 12 triangles.
CUBE_V = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
CUBE_F = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                   [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])


def test_point_mesh_distance_on_the_unit_cube():
    P = np.array([[0.5, 0.5, 1.0],     # on the top face
                  [0.5, 0.5, 1.3],     # above the face's interior
                  [1.2, 1.2, 1.2],     # beyond a vertex
                  [0.5, -0.3, 1.4],    # beyond an edge
                  [0.5, 0.5, 0.6],     # inside: the nearest face is the top, 0.4 away
                  [0.3, 0.2, 0.0]])    # on the bottom face
    want = [0.0, 0.3, np.sqrt(3 * 0.04), np.hypot(0.3, 0.4), 0.4, 0.0]
    np.testing.assert_allclose(point_mesh_distance(P, CUBE_V, CUBE_F), want, atol=1e-12)
    assert point_mesh_distance(np.zeros((0, 3)), CUBE_V, CUBE_F).shape == (0,)


def test_point_mesh_distance_agrees_with_a_dense_sample_and_never_exceeds_it():
    rng = np.random.default_rng(0)
    P = rng.uniform(-0.5, 1.5, (300, 3))
    d = point_mesh_distance(P, CUBE_V, CUBE_F)
    u = rng.random((20000, 2))
    u[u.sum(1) > 1] = 1 - u[u.sum(1) > 1]
    A, B, C = (CUBE_V[CUBE_F[:, k]] for k in range(3))
    S = (A[None] + u[:, None, :1] * (B - A)[None] + u[:, None, 1:] * (C - A)[None]).reshape(-1, 3)
    from scipy.spatial import cKDTree
    sampled, _ = cKDTree(S).query(P)
    assert np.all(d <= sampled + 1e-12)          # exact: never above any surface point's distance
    assert np.max(sampled - d) < 0.02            # and the sample's spacing is all that separates them


@pytest.mark.parametrize("points, vertices, triangles, match", [
    (np.zeros((3, 2)), CUBE_V, CUBE_F, "expected"),
    (np.zeros((3, 3)), CUBE_V, CUBE_F[:, :2], "expected"),
    (np.full((1, 3), np.nan), CUBE_V, CUBE_F, "finite"),
    (np.zeros((1, 3)), CUBE_V, CUBE_F + 8, "indices"),
    (np.zeros((1, 3)), CUBE_V, CUBE_F.astype(float), "indices"),
    (np.zeros((1, 3)), CUBE_V, np.zeros((0, 3), int), "no triangle"),
])
def test_point_mesh_distance_refuses_bad_input(points, vertices, triangles, match):
    with pytest.raises(InvalidInputError, match=match):
        point_mesh_distance(points, vertices, triangles)


@pytest.fixture(scope="module")
def can():
    scene = tg.Scene.preset("tin_can")
    truth, _ = scene.sample_surface(6000, seed=5)
    return scene, truth


def _modeller(scene, model_points, normals, B0=None):
    """A modeller whose model is given (no scan): in the frame B0 maps the truth into."""
    m = ObjectModeller(scene, use_world=False, localise=False)
    m.model = tg.PointCloud(model_points, normals)
    m._B0 = None if B0 is None else np.asarray(B0, float)
    B = np.eye(4) if B0 is None else B0
    n, d = scene.table_plane[:3], scene.table_plane[3]
    nm = B[:3, :3] @ n
    m._model_table = np.concatenate([nm, [d - nm @ B[:3, 3]]])
    return m


def _observable(scene, truth):
    keep = ~((truth.normals[:, 2] < -0.9) & (truth.points[:, 2] < scene.table_height + 0.01))
    return truth.points[keep], truth.normals[keep]


def test_a_model_on_the_true_surface_is_at_zero(can):
    scene, truth = can
    P, N = _observable(scene, truth)
    acc = _modeller(scene, P, N).accuracy()
    assert acc.points > 0.8 * len(P)              # the points more than 2 cm above the table
    assert acc.p95_m < 1e-9 and acc.median_m < 1e-9


@pytest.mark.parametrize("d", [0.005, 0.02])
def test_a_model_offset_along_the_normals_is_at_that_offset(can, d):
    # The can is convex: a point pushed out along its face normal by d is exactly d from it.
    scene, truth = can
    P, N = _observable(scene, truth)
    acc = _modeller(scene, P + d * N, N).accuracy()
    assert acc.median_m == pytest.approx(d, abs=1e-9) and acc.p95_m == pytest.approx(d, abs=1e-9)


def test_the_truth_is_mapped_into_the_model_frame_by_B0(can):
    # A model in the frame of the first believed scan, B0: the true surface moved by B0 is at zero;
    # the same points judged as if they were in W are off by about the shift.
    scene, truth = can
    P, N = _observable(scene, truth)
    B0 = np.eye(4)
    c, s = np.cos(np.radians(4)), np.sin(np.radians(4))
    B0[:2, :2] = [[c, -s], [s, c]]
    B0[:3, 3] = [0.08, -0.05, 0.0]
    moved = P @ B0[:3, :3].T + B0[:3, 3]
    assert _modeller(scene, moved, N @ B0[:3, :3].T, B0).accuracy().p95_m < 1e-9
    wrong = _modeller(scene, moved, N @ B0[:3, :3].T).accuracy()
    assert wrong.median_m > 0.02


def test_table_points_are_not_the_object(can):
    scene, truth = can
    P, N = _observable(scene, truth)
    T_O, _ = scene.object_region
    table = np.column_stack([T_O[0, 3] + np.linspace(-0.3, 0.3, 200), np.full(200, T_O[1, 3] + 0.25),
                             np.full(200, scene.table_height + 0.005)])
    base = _modeller(scene, P, N).accuracy()
    with_table = _modeller(scene, np.vstack([P, table]), np.vstack([N, np.tile([0, 0, 1.0], (200, 1))])).accuracy()
    assert with_table.points == base.points and with_table.p95_m == base.p95_m


def test_no_scene_no_accuracy():
    T = np.eye(4)
    T[:3, 3] = [1.3, 0, 0.97]
    assert ObjectModeller(None, region=(T, [0.7, 0.7, 0.5]), use_world=False).accuracy() is None
