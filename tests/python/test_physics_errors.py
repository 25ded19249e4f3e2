"""Bad input to the physics trials raises typed errors (issue 6): grasps that are not rigid
transforms, unknown object names and grasp types, object meshes that cannot be split; and the
convex pieces of user meshes (given or by CoACD)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import taskgrasp as tg
from taskgrasp.errors import DecompositionError
from taskgrasp.physics import GraspTrial, convex_pieces


@pytest.fixture(scope="module")
def trial(box_scene) -> GraspTrial:
    return GraspTrial(box_scene, "sdh")


def _grasp(T=None):
    Gf = np.eye(4) if T is None else T
    Gf = Gf.copy()
    Gf[:3, 3] = [1.3, 0.0, 0.8]
    Gp = Gf.copy()
    Gp[:3, 3] -= 0.1 * Gf[:3, 2]
    return {"type": "lateral", "T_W_Gf": Gf, "T_W_Gp": Gp}


@pytest.mark.parametrize("bad", ["scaled", "sheared", "nan", "last_row", "shape"])
def test_grasps_that_are_not_rigid_transforms_are_rejected(trial, bad):
    g = _grasp()
    T = np.array(g["T_W_Gf"])
    if bad == "scaled":
        T[:3, :3] *= 1.5
    elif bad == "sheared":
        T[0, 1] = 0.3
    elif bad == "nan":
        T[0, 3] = np.nan
    elif bad == "last_row":
        T[3, 0] = 1.0
    else:
        T = T[:3]
    g["T_W_Gf"] = T
    with pytest.raises(tg.InvalidInputError, match="T_W_Gf"):
        trial.run(g)


def test_missing_pose_and_bad_pose_error_and_seed(trial):
    g = _grasp()
    del g["T_W_Gp"]
    with pytest.raises(tg.InvalidInputError, match="T_W_Gp"):
        trial.run(g)
    with pytest.raises(tg.InvalidInputError, match="pose_error"):
        trial.run(_grasp(), pose_error=(-0.01, 0))
    with pytest.raises(tg.InvalidInputError, match="pose_error"):
        trial.run(_grasp(), pose_error=(0.01,))
    with pytest.raises(tg.InvalidInputError, match="seed"):
        trial.run(_grasp(), seed=1.5)


def test_unknown_object_and_grasp_type(trial):
    with pytest.raises(tg.UnknownNameError, match="no object 'mug'.*box"):
        trial.run(_grasp(), target="mug")
    g = _grasp()
    g["type"] = "hook"
    with pytest.raises(tg.UnknownNameError, match="hook"):
        trial.run(g)


def test_unknown_object_in_the_cli_is_an_error(tmp_path, capsys):
    from taskgrasp.cli import main

    g = _grasp()
    path = tmp_path / "grasps.json"
    path.write_text(
        json.dumps(
            {
                "grasps": [
                    {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in g.items()}
                ]
            }
        )
    )
    rc = main(
        [
            "trial",
            "--scene",
            "box",
            "--grasps",
            str(path),
            "--object",
            "mug",
            "--out",
            str(tmp_path / "t.json"),
        ]
    )
    assert rc == 2
    assert "no object 'mug'" in capsys.readouterr().err
    assert not (tmp_path / "t.json").exists()


def test_a_flat_mesh_cannot_be_split(tmp_path):
    # A closed but flat mesh (two triangles back to back): it encloses no volume.
    (tmp_path / "flat.obj").write_text(
        "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.1 0.1 0\nf 1 2 3\nf 2 4 3\nf 3 2 1\nf 3 4 2\n"
    )
    (tmp_path / "s.yaml").write_text("objects:\n  - {mesh: flat.obj, name: sheet}\n")
    scene = tg.Scene.from_yaml(tmp_path / "s.yaml")
    with pytest.raises(DecompositionError, match="sheet"):
        GraspTrial(scene, "sdh")
    assert issubclass(DecompositionError, tg.InvalidInputError)


def test_a_flat_given_convex_part_is_rejected(tmp_path):
    import open3d

    box = open3d.geometry.TriangleMesh.create_box(0.05, 0.05, 0.05)
    open3d.io.write_triangle_mesh(str(tmp_path / "box.obj"), box)
    (tmp_path / "flat.obj").write_text(
        "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.1 0.1 0\nf 1 2 3\nf 2 4 3\n"
    )
    (tmp_path / "s.yaml").write_text(
        "objects:\n  - {mesh: box.obj, name: cube, convex_parts: [box.obj, flat.obj]}\n"
    )
    scene = tg.Scene.from_yaml(tmp_path / "s.yaml")
    with pytest.raises(DecompositionError, match="convex part 1"):
        GraspTrial(scene, "sdh")


def test_coacd_splits_a_concave_user_mesh(tmp_path):
    """A user's L-shaped mesh without convex parts is split by CoACD into at least two convex
    pieces that together span the L, and the trial model carries one geom per piece with the
    L's mass at the configured density."""
    import open3d

    a = open3d.geometry.TriangleMesh.create_box(0.12, 0.04, 0.04)
    b = open3d.geometry.TriangleMesh.create_box(0.04, 0.04, 0.12)
    L = (a + b).merge_close_vertices(1e-9)
    open3d.io.write_triangle_mesh(str(tmp_path / "L.obj"), L)
    (tmp_path / "s.yaml").write_text("objects:\n  - {mesh: L.obj, name: ell}\n")
    # A lighter CoACD search than the default (about 2 s instead of 6 s a run).
    config = tg.load_config(
        overrides={"physics": {"coacd": {"mcts_iterations": 50, "mcts_nodes": 10}}}
    )
    scene = tg.Scene.from_yaml(tmp_path / "s.yaml", config)
    cfg = config.physics
    pieces = convex_pieces(scene, "ell", cfg.coacd)
    assert len(pieces) >= 2
    allv = np.vstack([p.vertices for p in pieces])
    assert np.allclose(allv.max(axis=0) - allv.min(axis=0), [0.12, 0.04, 0.12], atol=5e-3)
    trial = GraspTrial(scene, "sdh", config)
    assert len(trial.physics.object_geoms["ell"]) == len(pieces)
    volume = 0.12 * 0.04 * 0.04 + 0.04 * 0.04 * 0.08
    assert trial.physics.object_mass["ell"] == pytest.approx(cfg.density * volume, rel=0.15)


def test_library_parts_are_used_as_they_are(box_scene):
    cfg = tg.default_config().physics.coacd
    pieces = convex_pieces(box_scene, "box", cfg)
    assert len(pieces) == 1 and len(pieces[0].vertices) == 8
    drill = tg.Scene.preset("drill")
    assert (
        len(convex_pieces(drill, "drill", cfg))
        == len(drill.core.element_by_name("drill").parts)
        > 1
    )
    with pytest.raises(tg.UnknownNameError):
        convex_pieces(box_scene, "mug", cfg)


def test_physics_config_is_typed_and_checked():
    cfg = tg.default_config().physics
    assert cfg.friction[0] == 0.8 and cfg.cone == "elliptic"
    assert cfg.trial.lift_height == pytest.approx(0.10) and cfg.trial.hold_time == pytest.approx(
        2.0
    )
    with pytest.raises(tg.InvalidInputError, match="physics.cone"):
        tg.load_config(overrides={"physics": {"cone": "round"}})
    with pytest.raises(tg.InvalidInputError, match="success_lift"):
        tg.load_config(overrides={"physics": {"trial": {"success_lift": 0.2}}})
