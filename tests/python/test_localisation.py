"""Base localisation against the room map (issue 19; taskgrasp.localisation): known answers in a
synthetic room (walls + a table), the zero-offset invariant, scenes that cannot fix x / y / yaw
(one wall, a corridor) coming back untrusted, typed errors for bad input, the leaf-centroid map
against W's leaf centres, and the config section's validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from taskgrasp.config import default_config
from taskgrasp.errors import InvalidInputError, UnknownNameError
from taskgrasp.localisation import (BaseLocaliser, LeafCentroids, LocalisationStatus, planar_error,
                                    region_box)
from taskgrasp.sim.robot import planar_pose

ROOM = 3.0          # walls at x, y = +-3 m (a 6 x 6 m room about the origin)
HEIGHT = 2.5


def _plane(rng, n, origin, u, v):
    """n points uniform on the parallelogram origin + [0,1] u + [0,1] v."""
    a, b = rng.uniform(size=(2, n, 1))
    return np.asarray(origin) + a * np.asarray(u) + b * np.asarray(v)


def _room(rng, n=1500, walls=("x+", "x-", "y+", "y-"), table=True, noise=0.01) -> np.ndarray:
    """Points (W, m) on the chosen walls of the room and on a 1.2 x 0.8 x 0.75 m table at
    (1.2, -0.5), with Gaussian noise ``noise`` m."""
    z = [0, 0, HEIGHT]
    parts = {"x+": _plane(rng, n, [ROOM, -ROOM, 0], [0, 2 * ROOM, 0], z),
             "x-": _plane(rng, n, [-ROOM, -ROOM, 0], [0, 2 * ROOM, 0], z),
             "y+": _plane(rng, n, [-ROOM, ROOM, 0], [2 * ROOM, 0, 0], z),
             "y-": _plane(rng, n, [-ROOM, -ROOM, 0], [2 * ROOM, 0, 0], z)}
    pts = [parts[w] for w in walls]
    if table:
        lo, hi = np.array([0.6, -0.9, 0.0]), np.array([1.8, -0.1, 0.75])
        d = hi - lo
        pts += [_plane(rng, n // 4, lo, [d[0], 0, 0], [0, 0, d[2]]),
                _plane(rng, n // 4, [lo[0], hi[1], 0], [d[0], 0, 0], [0, 0, d[2]]),
                _plane(rng, n // 4, lo, [0, d[1], 0], [0, 0, d[2]]),
                _plane(rng, n // 4, [hi[0], lo[1], 0], [0, d[1], 0], [0, 0, d[2]]),
                _plane(rng, n // 4, [lo[0], lo[1], hi[2]], [d[0], 0, 0], [0, d[1], 0])]
    P = np.concatenate(pts)
    return P + rng.normal(scale=noise, size=P.shape)


def _as_believed(P_true: np.ndarray, T_true: np.ndarray, T_believed: np.ndarray) -> np.ndarray:
    """The returns as a robot that believes itself at T_believed expresses them."""
    M = T_believed @ np.linalg.inv(T_true)
    return P_true @ M[:3, :3].T + M[:3, 3]


@pytest.fixture(scope="module")
def localiser():
    return BaseLocaliser(default_config())


@pytest.mark.parametrize("offset", [(0.12, 0.0, 4.0), (-0.08, 0.09, -4.0), (0.0, -0.12, 3.0)])
def test_recovers_a_known_offset_in_a_room_with_a_table(localiser, offset):
    rng = np.random.default_rng(3)
    world = _room(rng)
    T_true = planar_pose(0.4, 0.3, 0.7)
    dx, dy, dyaw = offset
    T_bel = planar_pose(0.4 + dx, 0.3 + dy, 0.7 + math.radians(dyaw))
    scan = _as_believed(_room(rng), T_true, T_bel)
    r = localiser.localise(scan, world, T_bel)
    assert r.status is LocalisationStatus.trusted, r.to_dict()
    d, a = planar_error(T_true, r.T_W_B)
    assert d < 0.01 and math.degrees(a) < 0.5, (d, math.degrees(a))
    # delta is the correction the base was given: the believed pose moved by it
    assert abs(r.T_W_B[0, 3] - T_bel[0, 3] - r.delta[0]) < 1e-9
    assert r.inlier_fraction > 0.8 and r.information[0] > 0.05


def test_zero_offset_stays_zero(localiser):
    rng = np.random.default_rng(4)
    world = _room(rng)
    T = planar_pose(-0.5, 0.8, -2.0)
    r = localiser.localise(_room(rng), world, T)
    assert r.trusted
    d, a = planar_error(T, r.T_W_B)
    assert d < 0.003 and math.degrees(a) < 0.05


@pytest.mark.parametrize("walls", [("x+",), ("x+", "x-")], ids=["one wall", "corridor"])
def test_a_scene_that_leaves_a_direction_free_is_untrusted(localiser, walls):
    rng = np.random.default_rng(5)
    world = _room(rng, walls=walls, table=False)
    T_true = planar_pose(0.0, 0.0, 0.0)
    T_bel = planar_pose(0.1, 0.08, math.radians(3.0))
    r = localiser.localise(_as_believed(_room(rng, walls=walls, table=False), T_true, T_bel), world, T_bel)
    assert r.status is LocalisationStatus.degenerate, r.to_dict()
    # Untrusted: the believed pose is handed back unchanged, not a guess along the wall.
    np.testing.assert_array_equal(r.T_W_B, T_bel)
    # The weakest direction is the one along the walls (y).
    assert abs(r.weakest[1]) > 0.9


def test_a_scan_of_another_room_is_not_trusted(localiser):
    rng = np.random.default_rng(6)
    world = _room(rng)
    other = _room(rng, table=False) * np.array([0.6, 0.6, 1.0])  # a 3.6 x 3.6 m room
    r = localiser.localise(other, world, np.eye(4))
    assert not r.trusted
    np.testing.assert_array_equal(r.T_W_B, np.eye(4))


def test_too_few_points_in_the_band(localiser):
    rng = np.random.default_rng(7)
    floor = np.column_stack([rng.uniform(-2, 2, 500), rng.uniform(-2, 2, 500), np.zeros(500)])
    r = localiser.localise(floor, _room(rng), np.eye(4))
    assert r.status is LocalisationStatus.too_few_points


def test_the_excluded_region_is_left_out(localiser):
    """An object that moved between the map and the scan does not pull the estimate when its
    region is excluded."""
    rng = np.random.default_rng(8)
    box = _plane(rng, 3000, [1.0, 0.0, 0.8], [0.3, 0, 0], [0, 0, 0.3])
    world = np.concatenate([_room(rng), box])
    moved = box + np.array([0.0, 0.15, 0.0])
    T = planar_pose(0.0, 0.0, 0.0)
    scan = np.concatenate([_room(rng), moved])
    region = [(np.array([0.8, -0.3, 0.76]), np.array([1.5, 0.4, 1.3]))]
    r = localiser.localise(scan, world, T, exclude=region)
    d, a = planar_error(T, r.T_W_B)
    assert r.trusted and d < 0.005 and math.degrees(a) < 0.1
    whole = localiser.localise(scan, world, T)
    assert r.source_points < whole.source_points and r.target_points < whole.target_points


@pytest.mark.parametrize("scan, pose, match", [
    (np.zeros((0, 3)), np.eye(4), "empty"),
    (np.full((10, 3), np.nan), np.eye(4), "finite"),
    (np.ones((10, 2)), np.eye(4), r"\(N, 3\)"),
    (np.ones((10, 3)), np.full((4, 4), np.nan), "finite"),
    (np.ones((10, 3)), np.diag([2.0, 1.0, 1.0, 1.0]), "orthonormal|rigid|rotation"),
    (np.ones((10, 3)), np.eye(3), r"\(4, 4\)"),
])
def test_bad_inputs_raise_typed_errors(localiser, scan, pose, match):
    with pytest.raises(InvalidInputError, match=match):
        localiser.localise(scan, _room(np.random.default_rng(0), n=200), pose)


def test_empty_map_and_bad_box_raise(localiser):
    scan = _room(np.random.default_rng(0), n=200)
    with pytest.raises(InvalidInputError, match="map is empty"):
        localiser.localise(scan, np.zeros((0, 3)), np.eye(4))
    with pytest.raises(InvalidInputError, match="min > max"):
        localiser.localise(scan, scan, np.eye(4), exclude=[(np.ones(3), np.zeros(3))])
    with pytest.raises(InvalidInputError, match="exclusion box"):
        localiser.localise(scan, scan, np.eye(4), exclude=[(np.ones(2), np.zeros(3))])


def test_leaf_centroids_lie_on_the_surface_and_leaf_centres_do_not():
    """A wall on a leaf boundary (x = 3.0 with 10 cm leaves): the returns' centroids per leaf are
    on the wall, the leaf centres half a leaf off it."""
    rng = np.random.default_rng(9)
    P = _plane(rng, 5000, [ROOM, -1, 0.5], [0, 2, 0], [0, 0, 1]) + rng.normal(scale=0.01, size=(5000, 3)) * [1, 0, 0]
    lc = LeafCentroids(0.1)
    lc.add(P[:2500])
    lc.add(P[2500:])
    C = lc.centroids()
    # a leaf holds the noise on its side of the boundary: its centroid is ~0.8 sigma off, and
    # the two layers' offsets cancel
    assert np.all(np.abs(C[:, 0] - ROOM) < 0.02) and abs(C[:, 0].mean() - ROOM) < 0.002
    centres = (np.floor(C / 0.1) + 0.5) * 0.1
    assert np.all(np.abs(np.abs(centres[:, 0] - ROOM) - 0.05) < 1e-9)
    # adding in two batches is adding at once
    one = LeafCentroids(0.1)
    one.add(P)
    np.testing.assert_allclose(np.sort(one.centroids(), axis=0), np.sort(C, axis=0))
    with pytest.raises(InvalidInputError):
        lc.add(np.full((3, 3), np.inf))
    with pytest.raises(InvalidInputError):
        LeafCentroids(0.0)


def test_region_box_holds_the_rotated_box():
    T = planar_pose(1.0, 2.0, math.radians(45))
    lo, hi = region_box(T, [1.0, 1.0, 0.5], pad=0.1)
    h = math.sqrt(0.5) + 0.1
    np.testing.assert_allclose(lo, [1 - h, 2 - h, -0.35], atol=1e-12)
    np.testing.assert_allclose(hi, [1 + h, 2 + h, 0.35], atol=1e-12)


@pytest.mark.parametrize("override, error", [
    ({"min_height": 2.5}, InvalidInputError),
    ({"min_correspondence": 0.5}, InvalidInputError),
    ({"min_inlier_fraction": 1.5}, InvalidInputError),
    ({"max_offset": -0.1}, InvalidInputError),
    ({"lidars": ["velodyne", "kinect"]}, UnknownNameError),
    ({"lidars": []}, InvalidInputError),
    ({"enabled": "yes"}, InvalidInputError),
    ({"grid_cell": 0.0001}, InvalidInputError),
    ({"search": 1}, InvalidInputError),
])
def test_config_section_is_validated(override, error):
    with pytest.raises(error):
        default_config().localisation.overridden(override, "localisation")


def test_config_sick_is_validated():
    with pytest.raises(InvalidInputError):
        default_config().sensors.sick.overridden({"min_range": 30.0}, "sensors.sick")
    with pytest.raises(InvalidInputError):
        default_config().sensors.sick.overridden({"resolution_deg": 0.0}, "sensors.sick")
