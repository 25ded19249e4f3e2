"""The reconstruction check (taskgrasp.experiments.recon_check): the hull of a known box's
points with the table's noise around it, its scene in MuJoCo, the summary's known answers, and
bad input."""

from __future__ import annotations

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.errors import InvalidInputError
from taskgrasp.experiments.recon_check import summarise
from taskgrasp.physics.reconstruction import ReconstructionCheck, hull_mesh, reconstruction_scene

PLANE = np.array([0.0, 0.0, 1.0, -0.72])  # the table top at z = 0.72


def _box_on_table(size=(0.06, 0.10, 0.15), centre_xy=(1.3, 0.0), n=3000, seed=0) -> np.ndarray:
    """Points on the five visible faces of a box standing on the table, and table points with
    1 cm of vertical noise around it (what a lidar model holds)."""
    rng = np.random.default_rng(seed)
    half = np.asarray(size) / 2
    p = rng.uniform(-half, half, (n, 3))
    axis = rng.integers(0, 3, n)
    side = np.where(rng.random(n) < 0.5, -1.0, 1.0)
    side[axis == 2] = 1.0  # no bottom face: it rests on the table
    p[np.arange(n), axis] = side * half[axis]
    p += [centre_xy[0], centre_xy[1], 0.72 + half[2]]
    table = np.column_stack([rng.uniform(1.1, 1.5, 2000), rng.uniform(-0.2, 0.2, 2000),
                             0.72 + rng.normal(0.0, 0.01, 2000)])
    return np.vstack([p, table])


def _volume(V: np.ndarray, F: np.ndarray) -> float:
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def test_the_hull_of_a_box_is_the_box_closed_at_the_table():
    size = (0.06, 0.10, 0.15)
    V, F = hull_mesh(_box_on_table(size), PLANE)
    # Outward faces: a positive volume, the box's within 5 % (the table's noise left out).
    assert _volume(V, F) == pytest.approx(np.prod(size), rel=0.05)
    assert V[:, 2].min() == pytest.approx(0.72, abs=1e-9) and V[:, 2].max() == pytest.approx(0.72 + 0.15, abs=1e-9)
    np.testing.assert_allclose(V[:, :2].min(axis=0), [1.27, -0.05], atol=2e-3)


def test_the_reconstruction_scene_puts_the_hull_where_the_model_is(tmp_path):
    """The table's top at the plane, the hull on it where the points are; a plane that is not
    level is refused."""
    scene = reconstruction_scene(_box_on_table(centre_xy=(1.1, 0.2)), PLANE, tmp_path)
    (obj,) = scene.objects
    assert obj.name == "reconstruction" and scene.table_height == pytest.approx(0.72, abs=1e-9)
    np.testing.assert_allclose(obj.T_W_O[:2, 3], [1.1, 0.2], atol=5e-3)
    assert obj.T_W_O[2, 3] == pytest.approx(0.72, abs=1e-6)
    with pytest.raises(InvalidInputError, match="5 deg"):
        reconstruction_scene(_box_on_table(), np.array([0.0, 0.2, 1.0, -0.72]), tmp_path)


def test_no_object_or_a_flat_one_is_refused():
    rng = np.random.default_rng(1)
    table = np.column_stack([rng.uniform(1.1, 1.5, 500), rng.uniform(-0.2, 0.2, 500), np.full(500, 0.72)])
    with pytest.raises(InvalidInputError, match="no object"):
        hull_mesh(table, PLANE)
    # A sheet standing upright (one vertical plane, its projection a line in it): no volume.
    sheet = np.column_stack([np.full(400, 1.3), rng.uniform(-0.05, 0.05, 400), rng.uniform(0.75, 0.85, 400)])
    with pytest.raises(InvalidInputError, match="no volume"):
        hull_mesh(sheet, PLANE)


def _model(rows):
    return {"rows": [{"rank": k, "true_success": t, "recon_success": r, "true_failure": None if t else "slipped"}
                     for k, t, r in rows],
            "seconds": {"plan": 1.0, "build": 0.5, "trials": 0.3, "per_trial": 0.1}}


def test_summary_known_answers():
    models = [
        _model([(0, False, False), (1, True, True), (2, False, True)]),   # check picks rank 1: lifted
        _model([(0, True, False), (1, False, False)]),                    # none lifts on recon: top (lifted)
        _model([(0, False, True), (1, True, True)]),                      # check picks rank 0: failed
    ]
    s = summarise(models, top=6)
    assert s["agreement"] == {"true_lift_recon_lift": 2, "true_lift_recon_fail": 1,
                              "true_fail_recon_lift": 2, "true_fail_recon_fail": 2}
    assert s["top_grasp_lifted"] == 1 and s["checked_pick_lifted"] == 2 and s["no_top_grasp_lifts_on_recon"] == 1
    assert s["lift_rate_when_recon_lifts"] == pytest.approx(0.5) and s["lift_rate_when_recon_fails"] == pytest.approx(1 / 3)
    assert summarise(models, top=1)["checked_pick_lifted"] == 1  # only rank 0 may be chosen
    assert s["caught_by_class"] == {"slipped": {"trials": 4, "recon_failed": 2}}


def test_the_box_models_hull_holds_the_true_box(tmp_path):
    """Against the simulation's truth: the hull of the box preset's four-view lidar model (1 cm
    range noise) holds at least 97 % of the true surface above the table (it errs outward, by the noise: its
    MuJoCo mass is above the true box's, less than 2.5 times it)."""
    from scipy.spatial import Delaunay
    from taskgrasp.experiments.grasp_trials import partial_model
    from taskgrasp.physics import GraspTrial
    scene = tg.Scene.preset("box")
    cloud = partial_model(scene, seed=0)
    plan = tg.GraspPlanner("sdh").plan(cloud, table="auto", task=None)
    V, _ = hull_mesh(cloud.points, plan.table.plane)
    truth, _ = scene.sample_surface(3000, seed=2)
    sides = truth.points[truth.points[:, 2] > scene.table_height + 0.003]   # the bottom face lies on the plane
    assert np.mean(Delaunay(V).find_simplex(sides) >= 0) >= 0.97
    recon = ReconstructionCheck(cloud.points, plan.table.plane)
    (true_mass,) = GraspTrial(scene, "sdh").physics.object_mass.values()
    assert true_mass < recon.mass_kg < 2.5 * true_mass
    # Its trials are seeded: the same grasps, the same verdicts.
    assert recon.lifts(plan.grasps[:3], seed=4) == recon.lifts(plan.grasps[:3], seed=4)


def test_checked_first_puts_passed_then_unchecked_then_failed():
    from taskgrasp.physics import checked_first
    assert checked_first([False, True, None, True, False, None]) == [1, 3, 2, 5, 0, 4]
    assert checked_first([]) == [] and checked_first([None, None]) == [0, 1]


def test_table_4_3_refuses_a_negative_physics_check(tmp_path, capsys):
    from taskgrasp.experiments import grasp_trials
    with pytest.raises(SystemExit) as e:
        grasp_trials.run_main(grasp_trials.main, ["--out", str(tmp_path), "--physics-check", "-1"])
    assert e.value.code == 2 and "--physics-check" in capsys.readouterr().err


def test_the_top_grasp_run_with_the_check_reports_its_pick():
    """Table 4.3's top-grasp task with --physics-check: the check's counts and its first grasp
    are recorded, its trial is the top grasp's when the top grasp stays first, and the Markdown
    of a run without the table's rows says both figures."""
    from taskgrasp.experiments import grasp_trials
    r = grasp_trials.top_grasp("box", 0, physics_check=2)
    assert 0 <= r["checked_passed"] <= 2 and r["checked_rank"] in range(r["grasps"])
    if r["checked_rank"] == 0:
        assert r["checked_success"] == r["success"] and r["checked_failure"] == r["failure"]
    assert r["checked_passed"] > 0 or r["checked_rank"] == 2  # none passed: the first unchecked goes first
    top = {"objects": {"box": r}, "successes": int(r["success"]), "trials": 1, "success_rate": float(r["success"]),
           "wilson_95": [0.0, 1.0], "physics_check": 2, "checked_successes": int(r["checked_success"])}
    text = grasp_trials.markdown({"pose_error": [0.005, 2.0], "trials_per_type": 10, "table": [], "top_grasp": top,
                                  "elapsed_s": 1.0})
    assert "--skip-table" in text and "With the physics check of the top 2" in text
