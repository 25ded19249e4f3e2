"""The grasp planner (thesis chapter 4) through ``taskgrasp.GraspPlanner``: which grasp types
it finds on which shapes, where the contacts and the hand end up, the table filter, the task
ranks, force closure, the two correlation backends, stage 1, the output and bad input.

Clouds are sampled on the true surfaces (exact outward normals) with a few thousand points and
fixed seeds; searches are restricted where a test allows it, to keep the module fast.
"""

from __future__ import annotations

from dataclasses import replace

import json
import math

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp import _core
from taskgrasp.errors import InvalidInputError, ResourceLimitError, UnknownNameError
from taskgrasp.cloud import PointCloud
from taskgrasp.grasp import Grasp, GraspPlanner, GripperModel
from taskgrasp.grasp.planner import hand_blocked

from conftest import to_frame

SDH = GripperModel.sdh()
#: The SDH wrist constraint box in the model frame g (sdh.yaml, the same for every type).
WRIST_MIN = np.array([-0.06, -0.06, -0.17])
WRIST_MAX = np.array([0.06, 0.06, -0.07])


def search(roll=(0, 360), pitch=(-90, 30), yaw=(0, 360)) -> dict:
    """A grasp.search override: a pair is a [start, stop) range at bin_deg steps, a list the
    explicit angles (deg)."""
    def axis(v):
        return {"values": list(v)} if isinstance(v, list) else list(v)
    return {"roll_deg": axis(roll), "pitch_deg": axis(pitch), "yaw_deg": axis(yaw)}


def cube_cloud(size: float, count: int, seed: int, z0: float = 0.72, xy=(1.3, 0.0)):
    """Points uniformly on the six faces of an axis-aligned cube of edge ``size`` resting on
    z = z0, with the exact outward normals of their faces."""
    rng = np.random.default_rng(seed)
    h = size / 2
    per = count // 6
    pts, nrm = [], []
    for ax in range(3):
        others = [a for a in range(3) if a != ax]
        for sign in (-1.0, 1.0):
            p = np.zeros((per, 3))
            p[:, others] = rng.uniform(-h, h, (per, 2))
            p[:, ax] = sign * h
            n = np.zeros((per, 3))
            n[:, ax] = sign
            pts.append(p)
            nrm.append(n)
    return np.vstack(pts) + np.array([xy[0], xy[1], z0 + h]), np.vstack(nrm)


def box_faces(faces, count: int, seed: int, dims=(0.09, 0.06, 0.15), xy=(1.3, 0.0), z0=0.72):
    """Points on the given faces ((axis, sign) pairs) of an axis-aligned box of the preset
    box's size standing on z = z0, with the exact outward normal of each face."""
    rng = np.random.default_rng(seed)
    d = np.asarray(dims)
    centre = np.array([xy[0], xy[1], z0 + d[2] / 2])
    pts, nrm = [], []
    for axis, sign in faces:
        p = rng.uniform(-d / 2, d / 2, (count, 3))
        p[:, axis] = sign * d[axis] / 2
        n = np.zeros((count, 3))
        n[:, axis] = sign
        pts.append(p + centre)
        nrm.append(n)
    return np.vstack(pts), np.vstack(nrm)


def box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array([[(hi if i & (1 << k) else lo)[k] for k in range(3)] for i in range(8)])


def in_frame(T: np.ndarray, points_W: np.ndarray) -> np.ndarray:
    """Points of W in the frame whose pose is T."""
    return (points_W - T[:3, 3]) @ T[:3, :3]


def grasp_signature(plan) -> list:
    """Everything of a plan's grasps that must repeat exactly (poses, values, order)."""
    return [(g.type, g.T_W_Gf.tobytes(), g.T_W_Gp.tobytes(), g.correlation, g.rank,
             g.handover_rank, g.secure_rank, g.force_closure, g.epsilon, g.contacts.tobytes())
            for g in plan.grasps]


# -- plans shared by several tests (module scope: each is made once) -------------------------

@pytest.fixture(scope="module")
def box_plan(box_scene, box_surface):
    cloud, _ = box_surface
    return GraspPlanner("sdh").plan(cloud, table=box_scene.table_height, task=None)


@pytest.fixture(scope="module")
def tin_can_plan(tin_can_scene, tin_can_surface):
    cloud, _ = tin_can_surface
    # Force closure is the slow part (a 6-D hull per contact set): 40 sets are enough here.
    return GraspPlanner("sdh", {"quality_limit": 40}).plan(cloud, table=tin_can_scene.table_height,
                                                          task=None)


@pytest.fixture(scope="module")
def tin_can_restricted():
    """Planner over horizontal and top-down approaches only, rolls 0 and 90 deg (36 distinct
    orientations instead of 444), force closure for the best 30 contact sets."""
    return GraspPlanner("sdh", {"search": search(roll=[0, 90], pitch=[-90, 0]),
                                "quality_limit": 30})


# == 1. Shape / grasp-type association ==========================================================

def test_box_lateral_contacts_on_opposite_faces(box_scene, box_plan):
    # A lateral grasp pinches between two opposed fingertips: on a box the fingers close along
    # one of its axes, and the two finger contacts lie on the two faces across that axis, so
    # their distance is the box's size along it (up to the voxel rounding of the contacts).
    obj = box_scene.objects[0]
    dims = np.asarray(obj.dimensions)
    lo = np.array([-dims[0] / 2, -dims[1] / 2, 0.0])
    hi = np.array([dims[0] / 2, dims[1] / 2, dims[2]])
    voxel = box_plan.stats["voxel"]
    lateral = box_plan.of_type("lateral")
    assert len(lateral) > 20
    interior_pairs = 0
    for g in lateral:
        c_O = to_frame(obj.T_W_O, g.contacts[:2])
        # The fingers close along the model's y axis, which must be one of the box's axes.
        closing_O = obj.T_W_O[:3, :3].T @ g.T_W_Gf[:3, 1]
        a = int(np.argmax(np.abs(closing_O)))
        assert abs(closing_O[a]) > 1 - 1e-9
        # Finger 0 opens on the -y side of the model frame and finger 1 on the +y side.
        near, far = (lo[a], hi[a]) if closing_O[a] > 0 else (hi[a], lo[a])
        # Contacts are downsampled cloud points (centroids of a voxel's points): on the face,
        # or less than half a voxel inside at an edge.
        assert abs(c_O[0, a] - near) < voxel / 2 and abs(c_O[1, a] - far) < voxel / 2, \
            "finger contacts not on opposite faces"
        assert np.all((c_O >= lo - 1e-6) & (c_O <= hi + 1e-6))  # sampled in float32
        sep = np.linalg.norm(g.contacts[0] - g.contacts[1])
        assert np.min(np.abs(sep - dims)) < 1.5 * voxel
        assert abs(abs(c_O[0, a] - c_O[1, a]) - dims[a]) < voxel
        # Away from the face edges (more than a voxel) a downsampled normal is its face's own,
        # so the two contact normals are anti-parallel there.
        def interior(p):
            return all(min(p[k] - lo[k], hi[k] - p[k]) > voxel for k in range(3) if k != a)
        if interior(c_O[0]) and interior(c_O[1]):
            interior_pairs += 1
            assert g.contact_normals[0] @ g.contact_normals[1] < -0.9
    assert interior_pairs > len(lateral) // 2


def test_box_has_no_power_grasp(box_plan):
    # The power grasp's four pads face +-30 deg off the closing axis; a box has no normals
    # there, so stage 1 keeps no power orientation and no power grasp can exist.
    assert box_plan.counts["power"] == 0
    assert box_plan.stats["per_type"]["power"]["orientations_kept"] == 0
    assert box_plan.counts["lateral"] > 0


def test_softball_tripodal_contacts_on_sphere():
    # Three fingertips at 120 deg plus the palm fit a sphere; every contact is a cloud point on
    # the sphere, so its distance to the centre is the radius (downsampled points, which are
    # centroids of a voxel's surface points, sit a fraction of a voxel inside).
    scene = tg.Scene.preset("softball")
    obj = scene.objects[0]
    r = obj.dimensions[0] / 2
    centre = obj.T_W_O[:3, :3] @ np.array([0, 0, r]) + obj.T_W_O[:3, 3]
    cloud, _ = scene.sample_surface(3000, seed=2)
    planner = GraspPlanner("sdh", {"search": search(pitch=[-90, -30, 0]), "quality": False})
    plan = planner.plan(cloud, types=["tripodal"], table=scene.table_height, task=None)
    assert plan.counts["tripodal"] > 0
    voxel = plan.stats["voxel"]
    for g in plan.grasps:
        assert g.contacts.shape == (4, 3)
        dist = np.linalg.norm(g.contacts - centre, axis=1)
        assert np.all(np.abs(dist - r) < voxel)


def test_standing_cylinder_types_and_approaches(tin_can_plan):
    # A standing can: its side fits the lateral and power grasps approaching horizontally, and
    # the tripodal grasp only fits its round top face (seen from above): from the side the
    # three 120-deg pads would need normals 30 deg off the vertical, which a cylinder lacks.
    def approach_z(type_name):
        return np.array([g.approach[2] for g in tin_can_plan.of_type(type_name)])

    for t in ("lateral", "power"):
        z = approach_z(t)
        assert np.sum(np.abs(z) < 0.1) > 5, f"no horizontal {t} grasp"
    z = approach_z("tripodal")
    assert len(z) > 0 and np.all(z < -0.9)


def test_object_wider_than_the_hand_has_no_lateral_grasp():
    # The SDH fingers start 5.5 cm from the axis: a 20 cm cube cannot be pinched, although
    # stage 1 finds the orientations (its faces are opposite). The same cloud generator at
    # 10 cm does give lateral grasps, so the test does not pass for an unrelated reason.
    planner = GraspPlanner("sdh", {"quality": False})
    big = planner.plan(cube_cloud(0.20, 3000, seed=3), types=["lateral"], table=0.72, task=None)
    assert big.stats["per_type"]["lateral"]["orientations_kept"] > 0
    assert big.counts["lateral"] == 0
    small = planner.plan(cube_cloud(0.10, 3000, seed=3), types=["lateral"], table=0.72, task=None)
    assert small.counts["lateral"] > 0


def test_object_two_voxels_wider_than_the_reach_has_no_lateral_grasp():
    # Voxel rounding may let an object up to one voxel wider than the 11 cm reach through, not
    # two: a 13 cm cube at 1 cm voxels must get no lateral grasp.
    plan = GraspPlanner("sdh").plan(cube_cloud(0.13, 3000, seed=3), types=["lateral"], table=0.72,
                                    task=None)
    assert plan.counts["lateral"] == 0


def test_single_face_view_has_no_lateral_grasp():
    # A view showing one face only has one normal direction: no opposed pair for the lateral
    # fingers, so stage 1 already rejects every lateral orientation. Adding the opposite face
    # (9 cm away, within reach) and a side face for the palm contact to face makes lateral
    # grasps appear, so the test does not pass for an unrelated reason.
    planner = GraspPlanner("sdh", {"quality": False})
    one = planner.plan(box_faces([(0, -1)], 1500, seed=4), types=["lateral"], table=0.72, task=None)
    assert one.counts["lateral"] == 0
    assert one.stats["per_type"]["lateral"]["orientations_kept"] == 0
    three = planner.plan(box_faces([(0, -1), (0, 1), (1, -1)], 1500, seed=4), types=["lateral"],
                         table=0.72, task=None)
    assert three.counts["lateral"] > 0


def test_lateral_positions_agree_across_voxel_sizes(tin_can_scene, tin_can_surface):
    # The same grasps are found at neighbouring resolutions (thesis 4.7, experiment 3): every
    # lateral grasp at 1.5 or 2 cm voxels has one at 1 cm within two of the coarser voxels.
    cloud, _ = tin_can_surface
    s = search(roll=[0, 90], pitch=[0])
    plans = {v: GraspPlanner("sdh", {"voxel": v, "search": s, "quality": False}).plan(
        cloud, types=["lateral"], table=tin_can_scene.table_height, task=None)
        for v in (0.01, 0.015, 0.02)}
    fine = np.array([g.position for g in plans[0.01].grasps])
    assert len(fine) > 0
    for v in (0.015, 0.02):
        assert plans[v].counts["lateral"] > 0
        for g in plans[v].grasps:
            assert np.min(np.linalg.norm(fine - g.position, axis=1)) <= 2 * v


def _gripper_corners_W(g: Grasp, voxel: float) -> np.ndarray:
    """Corners in W of the SDH tips box (finger segments) and wrist box, each grown by a voxel
    as the planner's table filter uses them."""
    t = SDH.type(g.type)
    ends = np.array([p for f in t.fingers for p in (f.start, f.start + f.length * f.direction)])
    tips = box_corners(ends.min(0) - voxel, ends.max(0) + voxel)
    wrist = box_corners(WRIST_MIN - voxel, WRIST_MAX + voxel)
    both = np.vstack([tips, wrist])
    return both @ g.T_W_Gf[:3, :3].T + g.T_W_Gf[:3, 3]


@pytest.mark.parametrize("plan_name", ["box_plan", "tin_can_plan"])
def test_no_grasp_passes_under_the_table(request, plan_name, box_scene):
    # With the table given, every grasp's finger and wrist boxes stay above it, and so do its
    # contacts and final position; the filter did remove some grasps (the objects' bottom
    # edges are reachable only from below the table).
    plan = request.getfixturevalue(plan_name)
    h = box_scene.table_height  # both presets stand on the default 0.72 m table
    voxel = plan.stats["voxel"]
    assert plan.grasps
    for g in plan.grasps:
        assert np.all(g.contacts[:, 2] > h)
        assert g.position[2] > h
        assert np.all(_gripper_corners_W(g, voxel)[:, 2] >= h - 1e-9)
    assert sum(t["rejected_table"] for t in plan.stats["per_type"].values()) > 0
    assert plan.table.source == "given"
    np.testing.assert_allclose(plan.table.plane, [0, 0, 1, -h])


def test_without_table_some_grasps_pass_under_it(box_scene, box_surface):
    # The counterpart: without a table the planner keeps grasps whose hand dips below the
    # table top (it knows nothing about it), which the filter above removes.
    cloud, _ = box_surface
    h = box_scene.table_height
    plan = GraspPlanner("sdh", {"quality": False}).plan(cloud, types=["lateral"], table=None,
                                                        task=None)
    assert plan.table.source == "none"
    assert plan.stats["per_type"]["lateral"]["rejected_table"] == 0
    below = [g for g in plan.grasps if np.any(_gripper_corners_W(g, plan.stats["voxel"])[:, 2] < h)]
    assert below


def test_no_wrist_collision_with_the_other_object():
    # tin_can_drill: the wrist constraint (12 cm wide, 7 - 17 cm behind the grasp centre)
    # is a penalty in the correlation, so no cloud point lies inside a grasp's wrist box (shrunk
    # by a voxel diagonal for the rasterisation), in particular no drill point for the grasps
    # on the tin can; the straight approach from T_W_Gp to T_W_Gf also stays clear of the
    # drill. The same planner without the wrist constraint does put points there, so the check
    # is not vacuous.
    scene = tg.Scene.preset("tin_can_drill")
    ids_by_name = {o.name: o.id for o in scene.objects}
    cloud, ids = scene.sample_surface(3000, seed=1)
    pts = cloud.points
    drill = pts[ids == ids_by_name["drill"]]
    s = {"search": search(pitch=[-90, -30, 0]), "quality": False}
    plan = GraspPlanner("sdh", s).plan(cloud, types=["lateral", "tripodal"],
                                       table=scene.table_height, task=None)
    voxel = plan.stats["voxel"]
    lo, hi = WRIST_MIN + math.sqrt(3) * voxel, WRIST_MAX - math.sqrt(3) * voxel

    def points_in_wrist(g, p):
        q = in_frame(g.T_W_Gf, p)
        return int(np.sum(np.all((q > lo) & (q < hi), axis=1)))

    # Nearest sampled point of each contact tells which object it is on.
    def on_tin_can(g):
        dist = np.linalg.norm(pts[None, :, :] - g.contacts[:, None, :], axis=2)
        nearest = np.argmin(dist, axis=1)
        return bool(np.all(ids[nearest] == ids_by_name["tin_can"]))

    on_can = [g for g in plan.grasps if on_tin_can(g)]
    assert len(on_can) > 10
    for g in plan.grasps:
        assert points_in_wrist(g, pts) == 0
    for g in on_can:
        a, b = g.T_W_Gp[:3, 3], g.T_W_Gf[:3, 3]
        d = b - a
        t = np.clip((drill - a) @ d / (d @ d), 0.0, 1.0)
        assert np.min(np.linalg.norm(drill - (a + t[:, None] * d), axis=1)) > 0.02

    free = GripperModel.from_dict({"name": "sdh_no_wrist", "types": {
        "lateral": {**SDH.type("lateral").to_dict(), "constraints": []}}})
    loose = GraspPlanner(free, s).plan(cloud, table=scene.table_height, task=None)
    assert sum(points_in_wrist(g, pts) > 0 for g in loose.grasps) > 0


def test_lying_cylinder_task_ranks():
    # 4.6.6: the handover rank counts the grasps a grasp does not overlap (leave room for the
    # other hand), the secure rank those it overlaps (where most grasps are). On a lying can
    # grasps crowd its middle, so the best handover grasps lie towards the ends and the best
    # secure grasps towards the middle.
    scene = tg.Scene.preset("tin_can_lying")
    obj = scene.objects[0]
    dims = np.asarray(obj.dimensions)
    long_axis = int(np.argmax(dims))
    axis_W = obj.T_W_O[:3, long_axis]
    assert abs(axis_W[2]) < 1e-9  # lying: its axis is horizontal
    centre = obj.T_W_O[:3, :3] @ np.array([0, 0, dims[2] / 2]) + obj.T_W_O[:3, 3]
    cloud, _ = scene.sample_surface(3000, seed=1)
    # Without the level-pinch rule, which orders before the task rank (test_pinch.py tests it).
    planner = GraspPlanner("sdh", {"quality": False, "level_pinch_deg": None})

    def top_axial(task):
        plan = planner.plan(cloud, table=scene.table_height, task=task)
        assert plan.task == task
        ranks = [(hand_blocked(g, planner.params), -g.task_rank) for g in plan.grasps]
        assert ranks == sorted(ranks)  # best first: the open hand's fit, then the task rank
        assert all(g.task_rank == (g.handover_rank if task == "handover" else g.secure_rank)
                   for g in plan.grasps)
        axial = np.array([abs((g.position - centre) @ axis_W) for g in plan.grasps])
        n = max(1, len(axial) // 10)
        return axial[:n].mean(), axial.mean()

    handover, mean_all = top_axial("handover")
    secure, mean_all2 = top_axial("secure")
    assert mean_all == pytest.approx(mean_all2)
    assert handover > mean_all > secure
    assert handover - secure > 0.02


def test_handover_and_secure_ranks_are_complementary(tin_can_plan):
    # Every pair of grasps adds 0, 1 or 2 box overlaps: handover = 2 (n - 1) - secure.
    n = len(tin_can_plan.grasps)
    for g in tin_can_plan.grasps:
        assert g.handover_rank + g.secure_rank == 2 * (n - 1)
        assert 0 <= g.secure_rank <= 2 * (n - 1)
        assert g.task_rank is None  # planned without a task


def test_box_opposite_face_lateral_grasps_are_mostly_force_closure(box_scene, box_plan):
    # Two opposed fingertips on opposite parallel faces with friction 0.8 (plus the palm
    # contact) hold the box: most evaluated grasps are in force closure (those that are not
    # touch near an edge, where the averaged normals tilt).
    evaluated = [g for g in box_plan.of_type("lateral") if g.force_closure is not None]
    assert len(evaluated) > 20
    assert sum(g.force_closure for g in evaluated) > 0.75 * len(evaluated)
    for g in box_plan.grasps:
        if g.force_closure is None:
            assert g.epsilon is None
        elif not g.force_closure:
            assert g.epsilon == 0.0  # out of closure epsilon is 0 by definition, no hull needed
        else:
            assert g.epsilon is None or g.epsilon > 0


def _contact_key(g, gripper) -> tuple:
    fingers = len(gripper.type(g.type).fingers)  # the fingers' contacts come first, the palm's last
    return tuple(np.round(g.contacts[:fingers], 9).ravel())


def test_epsilon_goes_to_the_best_sets_in_closure_only(box_scene, box_surface):
    # The default tests every contact set (a linear programme each) and gives the hull's
    # epsilon to the first epsilon_limit sets in closure, best correlation per contact first.
    cloud, _ = box_surface
    planner = GraspPlanner("sdh", {"epsilon_limit": 5})
    plan = planner.plan(cloud, table=box_scene.table_height)
    assert all(g.force_closure is not None for g in plan.grasps)
    closed = [g for g in plan.grasps if g.force_closure]
    key = lambda g: _contact_key(g, planner.gripper)  # noqa: E731
    with_eps = {key(g) for g in closed if g.epsilon is not None}
    assert 1 <= len(with_eps) <= 5
    assert all(g.epsilon > 0 for g in closed if g.epsilon is not None)
    # A set's score is the best correlation per contact among its grasps (types differ in contacts).
    score: dict = {}
    for g in closed:
        score[key(g)] = max(score.get(key(g), -1.0), g.correlation / planner.gripper.type(g.type).contact_count)
    best_without = max((v for k, v in score.items() if k not in with_eps), default=-1.0)
    worst_with = min(score[k] for k in with_eps)
    assert worst_with >= best_without
    none = GraspPlanner("sdh", {"epsilon_limit": 0}).plan(cloud, table=box_scene.table_height)
    assert [g.force_closure for g in none.grasps] == [g.force_closure for g in plan.grasps]
    assert all(g.epsilon is None for g in none.grasps if g.force_closure)


def test_contacts_on_one_face_are_not_force_closure(box_scene, box_surface):
    # The C++ force-closure test has no Python binding, so a one-face case is built through the
    # planner: a "pusher" whose two fingers both close along +y lands both contacts on one face
    # with the same normal, which can never resist a pull off that face.
    cloud, _ = box_surface
    pusher = GripperModel.from_dict({"name": "pusher", "types": {"push": {"fingers": [
        {"start": [0.02, -0.055, 0.0], "direction": [0, 1, 0], "length": 0.0375, "spacing": 0.015},
        {"start": [-0.02, -0.055, 0.0], "direction": [0, 1, 0], "length": 0.0375, "spacing": 0.015},
    ]}}})
    planner = GraspPlanner(pusher, {"search": search(roll=[0], pitch=[0]), "quality_limit": 50})
    plan = planner.plan(cloud, table=box_scene.table_height, task=None)
    evaluated = [g for g in plan.grasps if g.force_closure is not None]
    assert evaluated
    for g in evaluated:
        # Both contacts face the same pad direction (-y of the model frame), as verified in
        # stage 2b ...
        pad = -g.T_W_Gf[:3, 1]
        assert np.all(g.contact_normals[:2] @ pad >= planner.params.normal_threshold - 1e-9)
        # ... so no such grasp is in force closure.
        assert g.force_closure is False


def test_quality_off_leaves_force_closure_unevaluated(tin_can_scene, tin_can_surface):
    cloud, _ = tin_can_surface
    plan = GraspPlanner("sdh", {"quality": False, "search": search(roll=[0], pitch=[0])}).plan(
        cloud, types=["lateral"], table=tin_can_scene.table_height, task=None)
    assert plan.grasps
    assert all(g.force_closure is None and g.epsilon is None for g in plan.grasps)
    assert plan.stats["force_closure_evaluations"] == 0


# == 2. Correlation backends ====================================================================

def test_fft_and_sparse_backends_give_identical_plans(tin_can_scene, tin_can_surface):
    # Both backends compute the same exact integer correlation, so everything downstream is
    # identical: the same grasps in the same order with the same values.
    cloud, _ = tin_can_surface
    s = search(roll=[0, 90], pitch=[-90, 0])
    plans = {b: GraspPlanner("sdh", {"backend": b, "search": s, "quality_limit": 30}).plan(
        cloud, table=tin_can_scene.table_height, task="secure") for b in ("fft", "sparse")}
    fft, sparse = plans["fft"], plans["sparse"]
    assert fft.stats["backend"] == "fft" and sparse.stats["backend"] == "sparse"
    assert all(v > 0 for v in fft.stats["fft_dims"])
    assert len(fft.grasps) == len(sparse.grasps) > 0
    assert fft.counts == sparse.counts
    for a, b in zip(fft.grasps, sparse.grasps):
        assert a.type == b.type
        np.testing.assert_array_equal(a.T_W_Gf, b.T_W_Gf)
        np.testing.assert_array_equal(a.T_W_Gp, b.T_W_Gp)
        np.testing.assert_array_equal(a.contacts, b.contacts)
        assert a.correlation == b.correlation and a.task_rank == b.task_rank
        assert a.force_closure == b.force_closure
    assert fft.stats["per_type"] == sparse.stats["per_type"]


def _direct_correlation(grid: np.ndarray, offsets: np.ndarray, values: np.ndarray) -> np.ndarray:
    """C(x) = sum_k v_k V(x + o_k) at every voxel x, with V = 0 outside the grid."""
    C = np.zeros(grid.shape, np.int64)
    idx = np.indices(grid.shape)
    for o, v in zip(offsets, values):
        q = [idx[a] + o[a] for a in range(3)]
        ok = np.ones(grid.shape, bool)
        for a in range(3):
            ok &= (q[a] >= 0) & (q[a] < grid.shape[a])
        C[ok] += int(v) * grid[q[0][ok], q[1][ok], q[2][ok]]
    return C


def _random_correlation_case(seed: int):
    rng = np.random.default_rng(seed)
    shape = tuple(int(s) for s in rng.integers(3, 12, 3))
    grid = ((rng.random(shape) < 0.3) * rng.integers(1, 3, shape)).astype(np.int32)
    lattice = np.indices((9, 9, 9)).reshape(3, -1).T - 4
    k = int(rng.integers(1, 15))
    offsets = lattice[rng.choice(len(lattice), k, replace=False)].astype(np.int32)  # distinct
    values = rng.choice([1, 1, 2, 3, -1, -255], k).astype(np.int32)
    return grid, offsets, values


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("threshold", [1, 2, 3])
def test_correlation_candidates_match_direct_sum(seed, threshold):
    # Both backends return exactly the voxels where the direct sum reaches the threshold,
    # with its exact values, in the same order.
    grid, offsets, values = _random_correlation_case(seed)
    C = _direct_correlation(grid, offsets, values)
    out = {b: _core.correlation_candidates(grid, offsets, values, threshold, b)
           for b in ("fft", "sparse")}
    np.testing.assert_array_equal(out["fft"][0], out["sparse"][0])
    np.testing.assert_array_equal(out["fft"][1], out["sparse"][1])
    pos, val = out["fft"]
    assert {tuple(p) for p in pos} == {tuple(p) for p in np.argwhere(C >= threshold)}
    assert len(pos) == len(set(map(tuple, pos)))
    if len(pos):
        np.testing.assert_array_equal(val, C[tuple(np.asarray(pos).T)])


def test_correlation_threshold_below_one_is_rejected_by_both_backends():
    # The sparse backend only visits positions a positive kernel voxel reaches, so thresholds
    # that unreached positions could meet (<= 0) are refused rather than answered differently.
    grid = (np.random.default_rng(0).random((5, 5, 5)) < 0.3).astype(np.int32)
    offsets = np.array([[0, 0, 0], [1, 0, 0]], np.int32)
    values = np.array([1, -1], np.int32)
    for backend in ("fft", "sparse"):
        with pytest.raises(InvalidInputError):
            _core.correlation_candidates(grid, offsets, values, 0, backend)


def test_correlation_candidates_rejects_bad_backend():
    grid, offsets, values = _random_correlation_case(0)
    with pytest.raises(UnknownNameError):
        _core.correlation_candidates(grid, offsets, values, 1, "gpu")


# == 3. Stage 1 =================================================================================

BOX_NORMALS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)


def _is_axis(v: np.ndarray) -> bool:
    return bool(np.isclose(np.max(np.abs(v)), 1.0, atol=1e-9))


def test_stage1_box_orientations_align_with_its_axes():
    # On the six face normals of an axis-aligned box, a lateral orientation matches exactly when
    # the fingers' closing axis (R[:,1]) and the palm's approach (R[:,2]) both point along
    # coordinate axes: only then do their inverted pad normals fall in occupied bins.
    bin_rad = math.pi / 6
    lateral = SDH.type("lateral")._core()
    s = _core.default_search(bin_rad)
    kept = _core.match_orientations(BOX_NORMALS, lateral, bin_rad, s)
    assert kept
    kept_set = set()
    for roll, pitch, yaw, rank in kept:
        R = _core.search_rotation(roll, pitch, yaw)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert _is_axis(R[:, 1]) and _is_axis(R[:, 2])
        assert rank == pytest.approx(0.0)  # one normal per bin: sum of log 1
        kept_set.add((roll, pitch, yaw))
    # ... and every such orientation of the search is kept.
    for roll, pitch, yaw in _core.distinct_orientations(s)[0]:
        R = _core.search_rotation(roll, pitch, yaw)
        if _is_axis(R[:, 1]) and _is_axis(R[:, 2]):
            assert (roll, pitch, yaw) in kept_set
    # No other SDH type matches a box (their pads face 30 or 120 deg apart).
    for t in ("tripodal", "power"):
        assert _core.match_orientations(BOX_NORMALS, SDH.type(t)._core(), bin_rad, s) == []


def test_stage1_custom_search_and_rotation_convention():
    # search_rotation puts the approach (z of g) at (cos p cos y, cos p sin y, sin p).
    for roll, pitch, yaw in [(0.3, -0.5, 1.2), (2.0, 0.4, -2.5), (0.0, -math.pi / 2, 0.7)]:
        R = _core.search_rotation(roll, pitch, yaw)
        np.testing.assert_allclose(R[:, 2], [math.cos(pitch) * math.cos(yaw),
                                             math.cos(pitch) * math.sin(yaw), math.sin(pitch)],
                                   atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
    s = _core.OrientationSearch()
    s.roll, s.pitch, s.yaw = [0.0], [0.0], [0.0, math.pi / 6]
    # yaw 30 deg turns the closing axis off the box's axes: only yaw 0 matches.
    kept = _core.match_orientations(BOX_NORMALS, SDH.type("lateral")._core(), math.pi / 6, s)
    assert [(r, p, y) for r, p, y, _ in kept] == [(0.0, 0.0, 0.0)]


@pytest.mark.parametrize("polar_deg", [0.0, 1.0, 5.0, 10.0, 14.0])
def test_histogram_pole_caps(polar_deg):
    # Bins are centred on multiples of the 30 deg width; a normal within half a bin (15 deg)
    # of a pole has no meaningful azimuth and goes to the single cap bin, whatever its azimuth.
    bin_rad = math.pi / 6
    az = np.radians(np.arange(0.0, 360.0, 7.5))
    t = math.radians(polar_deg)
    north = np.c_[math.sin(t) * np.cos(az), math.sin(t) * np.sin(az), np.full(len(az), math.cos(t))]
    south = north * np.array([1, 1, -1])
    bins, size, rows, azimuth_bins = _core.histogram_bins(np.vstack([north, south]), bin_rad)
    assert (rows, azimuth_bins) == (7, 12) and size == 2 + 5 * 12
    assert bins[: len(az)] == [0] * len(az)
    assert bins[len(az):] == [size - 1] * len(az)


def test_histogram_equator_bins_by_azimuth():
    # Off the caps, azimuths 30 deg apart land in distinct bins, and +-14 deg stays in the bin.
    bin_rad = math.pi / 6
    az = np.radians(np.arange(0, 360, 30))
    for jitter in (0.0, 14.0, -14.0):
        a = az + math.radians(jitter)
        normals = np.c_[np.cos(a), np.sin(a), np.zeros(len(a))]
        bins = _core.histogram_bins(normals, bin_rad)[0]
        assert len(set(bins)) == 12
        assert bins == _core.histogram_bins(np.c_[np.cos(az), np.sin(az), np.zeros(12)], bin_rad)[0]


# == 4. Output ==================================================================================

def test_to_json_has_the_documented_keys(tmp_path, tin_can_plan):
    path = tmp_path / "out" / "grasps.json"
    tin_can_plan.to_json(path)
    data = json.loads(path.read_text())
    assert {"grasps", "counts", "stats"} <= set(data)
    assert len(data["grasps"]) == len(tin_can_plan.grasps)
    assert data["counts"] == tin_can_plan.counts
    assert sum(data["counts"].values()) == len(data["grasps"])
    for g in data["grasps"][:50]:
        assert {"type", "T_W_Gf", "T_W_Gp", "correlation", "rank", "task_rank", "force_closure",
                "epsilon", "contacts"} <= set(g)
        assert np.asarray(g["T_W_Gf"]).shape == (4, 4) and np.asarray(g["T_W_Gp"]).shape == (4, 4)
        assert np.asarray(g["contacts"]).shape == (SDH.type(g["type"]).contact_count, 3)
    st = data["stats"]
    assert {"orientations_searched", "orientations_kept", "correlations", "backend",
            "timing_s"} <= set(st)
    assert st["backend"] in ("fft", "sparse")
    assert st["orientations_kept"] <= 3 * st["orientations_searched"]
    assert st["correlations"] == st["orientations_kept"]
    assert all(isinstance(v, float) and v >= 0 for v in st["timing_s"].values())
    assert st["timing_s"]["total"] >= st["timing_s"]["stage2a_correlation"]


def test_grasp_dict_round_trip(tin_can_plan):
    for g in tin_can_plan.grasps[:30]:
        h = Grasp.from_dict(json.loads(json.dumps(g.to_dict())))
        assert (h.type, h.correlation, h.rank, h.task_rank, h.handover_rank, h.secure_rank,
                h.force_closure, h.epsilon, h.angles) == \
               (g.type, g.correlation, g.rank, g.task_rank, g.handover_rank, g.secure_rank,
                g.force_closure, g.epsilon, g.angles)
        for field in ("T_W_Gf", "T_W_Gp", "contacts", "contact_normals"):
            np.testing.assert_array_equal(getattr(h, field), getattr(g, field))


def test_grasp_from_dict_rejects_bad_entries():
    with pytest.raises(InvalidInputError):
        Grasp.from_dict({"type": "lateral"})
    with pytest.raises(InvalidInputError):
        Grasp.from_dict({"type": "lateral", "T_W_Gf": [[1, 2], [3, 4]],
                         "T_W_Gp": np.eye(4).tolist()})


def test_poses_are_rigid_and_pregrasp_is_behind(tin_can_plan):
    # T_W_Gf is a rigid transform; the pre-grasp is the same orientation moved back 10 cm
    # (approach_distance) against the approach direction, which is the model's +z.
    for g in tin_can_plan.grasps:
        for T in (g.T_W_Gf, g.T_W_Gp):
            R = T[:3, :3]
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-9)
            assert np.linalg.det(R) == pytest.approx(1.0)
            np.testing.assert_array_equal(T[3], [0, 0, 0, 1])
        np.testing.assert_allclose(g.T_W_Gp[:3, :3], g.T_W_Gf[:3, :3], atol=1e-12)
        back = g.T_W_Gp[:3, 3] - g.T_W_Gf[:3, 3]
        assert np.linalg.norm(back) == pytest.approx(0.10, abs=1e-9)
        np.testing.assert_allclose(back / np.linalg.norm(back), -g.T_W_Gf[:3, 2], atol=1e-9)
        np.testing.assert_allclose(g.approach, g.T_W_Gf[:3, 2], atol=1e-9)
        np.testing.assert_allclose(g.position, g.T_W_Gf[:3, 3])
        # ... and its orientation is the search rotation of its angles.
        np.testing.assert_allclose(g.T_W_Gf[:3, :3], _core.search_rotation(*g.angles), atol=1e-12)


def test_plans_are_deterministic_and_thread_independent(tin_can_scene, tin_can_surface,
                                                        tin_can_restricted):
    # Results are kept in orientation order and sorted stably, so neither a second run nor the
    # number of threads changes anything.
    cloud, _ = tin_can_surface
    h = tin_can_scene.table_height
    runs = [tin_can_restricted.plan(cloud, table=h, task="handover", threads=t) for t in (1, 2, 2)]
    assert runs[1].stats["threads"] == 2 and runs[0].stats["threads"] == 1
    sig = grasp_signature(runs[0])
    assert sig
    assert grasp_signature(runs[1]) == sig
    assert grasp_signature(runs[2]) == sig


def test_grasps_are_sorted_best_first(tin_can_plan):
    # Without a task: the open hand's fit first, force closure next (in closure, not
    # evaluated, not in closure), then the correlation per contact.
    key = {True: 0, None: 1, False: 2}
    per_contact = {t: SDH.type(t).contact_count for t in SDH.type_names}
    params = tg.default_config().grasp
    keys = [(hand_blocked(g, params), key[g.force_closure], -g.correlation / per_contact[g.type])
            for g in tin_can_plan.grasps]
    assert keys == sorted(keys)
    assert all(g.hand_dip_m is not None for g in tin_can_plan.grasps)  # the SDH's are tested
    assert tin_can_plan.best() is tin_can_plan.grasps[0]
    assert tin_can_plan.best("power").type == "power"


def test_types_argument_forms(tin_can_scene, tin_can_surface, tin_can_restricted):
    cloud, _ = tin_can_surface
    h = tin_can_scene.table_height
    a = tin_can_restricted.plan(cloud, types="lateral, power", table=h, task=None)
    b = tin_can_restricted.plan(cloud, types=["lateral", "power"], table=h, task=None)
    assert set(a.counts) == {"lateral", "power"}
    assert {g.type for g in a.grasps} <= {"lateral", "power"}
    assert grasp_signature(a) == grasp_signature(b)
    assert a.stats["types"] == ["lateral", "power"]


# == 6. Bad input ===============================================================================

def test_empty_cloud_is_rejected():
    with pytest.raises(InvalidInputError):
        GraspPlanner("sdh").plan((np.zeros((0, 3)), np.zeros((0, 3))), table=None)


def test_cloud_without_normals_is_rejected(box_surface):
    cloud, _ = box_surface
    with pytest.raises(InvalidInputError, match="normals"):
        GraspPlanner("sdh").plan(cloud.points, table=None)
    with pytest.raises(InvalidInputError, match="normals"):
        GraspPlanner("sdh").plan(tg.PointCloud(cloud.points), table=None)


def test_nan_points_are_rejected(box_surface):
    cloud, _ = box_surface
    p = cloud.points.copy()
    p[7, 2] = np.nan
    with pytest.raises(InvalidInputError):
        GraspPlanner("sdh").plan((p, cloud.normals), table=None)


def test_non_unit_normals_are_rejected(box_surface):
    cloud, _ = box_surface
    with pytest.raises(InvalidInputError):
        GraspPlanner("sdh").plan((cloud.points, 2.0 * cloud.normals), table=None)


def test_memory_bound_is_enforced(box_surface):
    cloud, _ = box_surface
    with pytest.raises(ResourceLimitError):
        GraspPlanner("sdh", {"voxel": 0.0005, "max_memory_mib": 1}).plan(cloud, table=None)


def test_unknown_grasp_type_and_task(box_surface):
    cloud, _ = box_surface
    planner = GraspPlanner("sdh")
    with pytest.raises(UnknownNameError, match="hook"):
        planner.plan(cloud, types=["hook"], table=None)
    with pytest.raises(UnknownNameError, match="throw"):
        planner.plan(cloud, task="throw", table=None)


def test_bin_size_must_divide_180(box_surface):
    cloud, _ = box_surface
    with pytest.raises(InvalidInputError, match="180"):
        GraspPlanner("sdh", {"bin_deg": 25}).plan(cloud, table=None)


@pytest.mark.parametrize("params", [
    {"voxels": 0.01},                     # unknown parameter
    {"backend": "gpu"},                   # unknown backend
    {"voxel": -0.01},                     # not a size
    {"bin_deg": "thirty"},                # not a number
    {"search": {"roll_deg": [0, 360], "pitch_deg": [30, 0], "yaw_deg": [0, 360]}},  # stop < start
])
def test_bad_parameters_are_rejected(params):
    with pytest.raises(InvalidInputError):
        GraspPlanner("sdh", params)


def test_partial_search_override_merges_with_the_defaults():
    # Nested sections merge key by key, as in a config file: the other axes keep table 4.1.
    planner = GraspPlanner("sdh", {"search": {"yaw_deg": {"values": [0, 90]}}})
    assert planner.params.yaw == pytest.approx((0.0, np.pi / 2))
    assert len(planner.params.roll) == 12 and len(planner.params.pitch) == 4
    with pytest.raises(InvalidInputError):
        GraspPlanner("sdh", {"search": {"tilt_deg": [0, 10]}})


def test_with_params_rejects_unknown_names():
    planner = GraspPlanner("sdh")
    assert planner.with_params(voxel=0.02).params.voxel == 0.02
    assert planner.params.voxel == 0.01
    with pytest.raises(InvalidInputError):
        planner.with_params(voxels=0.02)


@pytest.mark.parametrize("table", ["floor", [0, 0, 0, 1], [0, 0, 1]])
def test_bad_table_is_rejected(box_surface, table):
    cloud, _ = box_surface
    with pytest.raises(InvalidInputError):
        GraspPlanner("sdh").plan(cloud, table=table)


def test_unknown_space_is_counted_like_the_model_points(box_surface):
    """Given the model itself as unseen space, every grasp's open hand meets as many unseen
    cells as model points (one a voxel each, the same test); given none, it meets none; not
    given, the count is absent."""
    cloud, _ = box_surface
    planner = GraspPlanner("sdh")
    plan = planner.plan(cloud, table=None, task=None, unknown=cloud.points)
    tested = [g for g in plan.grasps if g.hand_points is not None]
    assert tested and any(g.hand_points > 0 for g in tested)
    assert all(g.hand_unknown == g.hand_points for g in tested)
    assert all(g.hand_unknown == 0 for g in planner.plan(cloud, table=None, task=None, unknown=np.zeros((0, 3))).grasps
               if g.hand_points is not None)
    assert all(g.hand_unknown is None for g in planner.plan(cloud, table=None, task=None).grasps)
    # The plan's order keeps grasps whose hand meets unseen space behind those that it does not.
    keys = [hand_blocked(g, planner.params) for g in plan.grasps]
    assert keys == sorted(keys)
    # Unseen cells block a grasp as model points do, past the same noise allowance.
    clear = next(g for g in tested if g.hand_points == 0 and g.hand_dip_m == 0)
    limit = planner.params.hand_max_points
    assert hand_blocked(replace(clear, hand_unknown=limit), planner.params) == (0, False)
    assert hand_blocked(replace(clear, hand_unknown=limit + 1), planner.params) == (0, True)


@pytest.mark.parametrize("unknown", [np.zeros((4, 2)), np.zeros(3), [[0.0, 0.0, np.nan]],
                                     [["a", "b", "c"]], [[0.0, 0.0, np.inf]]])
def test_bad_unknown_space_is_rejected(box_surface, unknown):
    """The unseen space is checked before any work: wrong shape, NaN or infinite coordinates,
    values that are not numbers."""
    cloud, _ = box_surface
    with pytest.raises(InvalidInputError, match="unknown"):
        GraspPlanner("sdh").plan(cloud, table=None, unknown=unknown)


def test_numpy_pairs_and_open3d_clouds_plan_like_point_clouds(box_scene, box_surface):
    # The planner accepts what users hold: a (points, normals) pair and an Open3D cloud give the
    # same grasps as the PointCloud they were made from.
    cloud, _ = box_surface
    planner = GraspPlanner("sdh", {"quality": False})
    ref = planner.plan(cloud, types=["lateral"], table=box_scene.table_height, task=None)
    pair = planner.plan((cloud.points, cloud.normals), types=["lateral"], table=box_scene.table_height,
                        task=None)
    o3d = planner.plan(cloud.to_open3d(), types=["lateral"], table=box_scene.table_height, task=None)
    assert ref.counts["lateral"] > 0
    for other in (pair, o3d):
        assert len(other.grasps) == len(ref.grasps)
        for a, b in zip(ref.grasps, other.grasps):
            np.testing.assert_allclose(a.T_W_Gf, b.T_W_Gf, atol=1e-12)


def test_fixed_object_box_is_centred_on_the_cloud_unless_given(box_scene, box_surface):
    # object_box with box_center auto sits on the object points' bounds, so the thesis's
    # 50 x 60 x 30 cm box finds the same grasps as the tight automatic box; a box centred far
    # away holds no point at all.
    cloud, _ = box_surface
    auto = GraspPlanner("sdh", {"quality": False}).plan(cloud, types=["lateral"], table=0.72, task=None)
    fixed = GraspPlanner("sdh", {"quality": False, "object_box": [0.5, 0.6, 0.3]}).plan(
        cloud, types=["lateral"], table=0.72, task=None)
    assert fixed.stats["grid_dims"] == [50, 60, 30]
    assert fixed.stats["points_outside_box"] == 0
    assert fixed.counts["lateral"] > 0
    assert abs(fixed.counts["lateral"] - auto.counts["lateral"]) <= 0.1 * auto.counts["lateral"]
    with pytest.raises(InvalidInputError):
        GraspPlanner("sdh", {"object_box": [0.5, 0.6, 0.3], "box_center": [10.0, 10.0, 10.0]}).plan(
            cloud, types=["lateral"], table=0.72)


def test_the_open_hand_test_ranks_grasps_that_dip_into_the_table_last():
    """On a baseball (7.4 cm) on the table, grasps low on it put the open SDH's fingers or
    palm below the table top: with the test on, the plan is sorted by the dip (in voxels) and
    starts with the shallowest; off, the grasps are the same set, untested. grasps.json keeps
    the test's figures."""
    scene = tg.Scene.preset("baseball")
    cloud, _ = scene.sample_surface(2000, seed=1)
    h = scene.table_height
    on = GraspPlanner("sdh", {"quality": False}).plan(cloud, table=h, task=None)
    off = GraspPlanner("sdh", {"quality": False, "hand_check": False}).plan(cloud, table=h, task=None)
    assert len(on.grasps) == len(off.grasps) > 10 and all(g.hand_dip_m is None for g in off.grasps)
    params = tg.default_config().grasp
    keys = [hand_blocked(g, params) for g in on.grasps]
    assert keys == sorted(keys)
    voxels = [int(g.hand_dip_m / params.voxel) for g in on.grasps]
    assert voxels[0] == min(voxels) and max(voxels) >= voxels[0] + 2  # low grasps reach 2 cm deeper
    back = Grasp.from_dict(on.grasps[-1].to_dict())
    assert back.hand_dip_m == on.grasps[-1].hand_dip_m and back.hand_points == on.grasps[-1].hand_points


@pytest.fixture(scope="module")
def tuna_can_view():
    # Four wrist sweeps of the 3.4 cm tall tuna can, as table 4.3's models: the Hokuyo's table
    # returns spread 1.5 cm above the table top, and the RANSAC band (2 cm) holds most of the can.
    from taskgrasp.experiments.grasp_trials import make_scene, partial_model

    scene = make_scene("tuna_can")
    return scene, partial_model(scene, seed=0)


def test_a_short_object_the_table_band_swallows_is_cut_at_the_tables_noise(tuna_can_view):
    scene, cloud = tuna_can_view
    planner = GraspPlanner("sdh", {"hand_check": False})
    ransac, used = planner._table(PointCloud.from_any(cloud), "auto")
    assert not planner._search(ransac, used, ["lateral"], None).grasps  # the RANSAC cut leaves none
    plan = planner.plan(cloud, types=["lateral"], table="auto", task=None)
    assert plan.grasps and plan.table.source == "segmented"
    assert plan.table.removed_points < len(cloud) - len(ransac)  # the noise cut kept more of the can
    (can,) = scene.objects
    centre, radius = can.T_W_O[:3, 3], can.dimensions[0] / 2
    for g in plan.grasps:  # contacts on the can: above the table, on or within its wall
        assert np.all(g.contacts[:, 2] > scene.table_height)
        assert np.all(np.linalg.norm(g.contacts[:, :2] - centre[:2], axis=1) < radius + 0.01)


def test_a_given_table_is_cut_where_the_caller_says(tuna_can_view):
    # The given plane at the true table top: the points up to the caller's cut are the table's
    # (the default cut: perception.table.distance_threshold), the rest are planned on.
    scene, cloud = tuna_can_view
    planner = GraspPlanner("sdh", {"hand_check": False})
    plane = (0.0, 0.0, 1.0, -scene.table_height)
    height = PointCloud.from_any(cloud).points[:, 2] - scene.table_height
    default = planner.plan(cloud, types=["lateral"], table=plane, task=None)
    low = planner.plan(cloud, types=["lateral"], table=plane, task=None, table_cut=0.005)
    assert default.table.removed_points == int(np.sum(height <= tg.default_config().perception.table.distance_threshold))
    assert low.table.removed_points == int(np.sum(height <= 0.005)) < default.table.removed_points
    assert low.grasps and min(g.contacts[:, 2].min() for g in low.grasps) > scene.table_height
    for bad in (-0.01, float("nan"), float("inf"), "5 mm", True):
        with pytest.raises(InvalidInputError):
            planner.plan(cloud, types=["lateral"], table=plane, task=None, table_cut=bad)


def test_the_noise_cut_is_only_a_fallback():
    # An object the RANSAC band leaves grasps on (the 9 cm box, scanned like the tuna can) keeps
    # the RANSAC cut.
    from taskgrasp.experiments.grasp_trials import make_scene, partial_model

    cloud = partial_model(make_scene("box"), seed=0)
    planner = GraspPlanner("sdh", {"hand_check": False, "quality": False})
    pc = PointCloud.from_any(cloud)
    objects, _ = planner._table(pc, "auto")
    plan = planner.plan(cloud, types=["lateral"], table="auto", task=None)
    assert plan.table.source == "segmented"
    assert plan.grasps and plan.table.removed_points == len(pc) - len(objects)


def test_the_table_noise_band_is_median_plus_four_robust_sigmas():
    from taskgrasp.grasp.planner import table_band_top

    r = np.random.default_rng(0).normal(0.003, 0.002, 200_000)
    assert table_band_top(r, 0.02) == pytest.approx(0.003 + 4 * 0.002, abs=2e-4)
    assert table_band_top(r, 0.005) == 0.005   # never above the RANSAC band
    assert table_band_top(np.empty(0), 0.02) == 0.02
