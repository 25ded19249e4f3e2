"""The pad-support test of the mission (mission/pad_support.py): the SDH's thumb and its two
fingers, 3.3 cm either side of G along G's x, must each find model points near their line."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from taskgrasp.mission.pad_support import pad_lines, pads_supported

#: A 6 cm deep, 9 cm wide, 15 cm tall box standing at the origin (faces at y = +-0.03), its
#: side faces sampled every 4 mm.
DEPTH, WIDTH, HEIGHT, STEP = 0.06, 0.09, 0.15, 0.004


def _box_sides() -> np.ndarray:
    xs = np.arange(-WIDTH / 2, WIDTH / 2 + 1e-9, STEP)
    zs = np.arange(0.0, HEIGHT + 1e-9, STEP)
    X, Z = np.meshgrid(xs, zs)
    faces = [np.c_[X.ravel(), np.full(X.size, y), Z.ravel()] for y in (-DEPTH / 2, DEPTH / 2)]
    return np.vstack(faces)


def _side_grasp(z: float) -> SimpleNamespace:
    """A level lateral grasp from -x at height z: approach +x, closing +y across the 6 cm
    depth, so the fingers stand one above the other (G's x vertical)."""
    T = np.eye(4)
    T[:3, 2] = (1.0, 0.0, 0.0)  # approach
    T[:3, 1] = (0.0, 1.0, 0.0)  # closing
    T[:3, 0] = np.cross(T[:3, 1], T[:3, 2])  # (0, 0, 1): the fingers' offset is vertical
    T[:3, 3] = (0.0, 0.0, z)
    return SimpleNamespace(T_W_Gf=T)


def test_pad_lines_are_the_thumb_and_two_fingers():
    assert pad_lines(0.033) == ((0.0, -1.0), (0.033, 1.0), (-0.033, 1.0))


def test_a_grasp_below_the_top_has_every_pad_on_the_box_and_one_at_the_top_does_not():
    pts = _box_sides()
    grasps = [_side_grasp(0.075), _side_grasp(0.147), _side_grasp(0.02), _side_grasp(0.115)]
    # Middle: all pads on the faces. 3 mm below the top: the upper finger (3.3 cm up) is over
    # the top. 2 cm up: the lower finger is below the box's bottom. 11.5 cm: the upper finger
    # at 14.8 cm still touches the face's top 2 cm band.
    assert pads_supported(grasps, pts, 0.033, 0.01, 3) == [True, False, False, True]


def test_the_thumbs_side_counts_apart_from_the_fingers():
    # Only the fingers' face (+y) observed: no grasp has the thumb's pad on a surface.
    pts = _box_sides()
    front = pts[pts[:, 1] > 0]
    assert pads_supported([_side_grasp(0.075)], front, 0.033, 0.01, 3) == [False]


def test_min_points_zero_accepts_everything_and_no_points_nothing():
    g = [_side_grasp(0.5)]
    assert pads_supported(g, np.zeros((0, 3)), 0.033, 0.01, 0) == [True]
    assert pads_supported(g, np.zeros((0, 3)), 0.033, 0.01, 3) == [False]
    assert pads_supported([], _box_sides(), 0.033, 0.01, 3) == []


def test_the_point_count_threshold():
    # Each pad of the middle grasp sees a 2 x 2 cm patch of the 4 mm grid: 25 points at most,
    # so 25 passes and 26 does not.
    pts = _box_sides()
    assert pads_supported([_side_grasp(0.075)], pts, 0.033, 0.01, 25) == [True]
    assert pads_supported([_side_grasp(0.075)], pts, 0.033, 0.01, 26) == [False]


@pytest.mark.parametrize("offset", [0.02, 0.033, 0.045])
def test_the_finger_offset_moves_the_highest_supported_grasp(offset):
    pts = _box_sides()
    zs = np.arange(0.05, 0.16, 0.001)
    ok = pads_supported([_side_grasp(z) for z in zs], pts, offset, 0.01, 3)
    highest = zs[np.flatnonzero(ok)].max()
    # The upper finger's band (+-1 cm about G + offset) must reach into the face below 15 cm.
    assert highest == pytest.approx(HEIGHT - offset + 0.01, abs=0.005)
