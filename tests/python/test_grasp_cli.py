"""``taskgrasp plan``: grasps for a point-cloud file, in-process through ``taskgrasp.cli.main``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cli_tools import run_cli

import taskgrasp as tg
from taskgrasp.grasp import GraspPlanner

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: Options that keep a CLI plan quick: coarser voxels and two grasp types.
FAST = ["--voxel", "0.015", "--types", "lateral,tripodal", "--table", "0.72"]


@pytest.fixture(scope="module")
def tin_can_ply(tmp_path_factory, tin_can_surface):
    """The sampled tin can (true normals) as a binary PLY."""
    cloud, _ = tin_can_surface
    path = tmp_path_factory.mktemp("plan") / "tin_can.ply"
    cloud.write(path)
    return path


def test_plan_writes_grasps_json(capsys, tmp_path, quick_config, tin_can_ply, tin_can_surface):
    out_json = tmp_path / "res" / "grasps.json"
    code, out, err = run_cli(capsys, "--config", quick_config, "plan", tin_can_ply, *FAST,
                          "--task", "handover", "--out", out_json)
    assert code == 0, err
    assert err == ""
    data = json.loads(out_json.read_text())
    assert {"grasps", "counts", "stats", "task"} <= set(data)
    assert data["task"] == "handover"
    assert set(data["counts"]) == {"lateral", "tripodal"}
    assert sum(data["counts"].values()) == len(data["grasps"]) > 0
    for g in data["grasps"]:
        assert {"type", "T_W_Gf", "T_W_Gp", "correlation", "rank", "task_rank", "force_closure",
                "epsilon", "contacts"} <= set(g)
        assert g["type"] in ("lateral", "tripodal")
    st = data["stats"]
    assert {"orientations_searched", "orientations_kept", "correlations", "backend",
            "timing_s"} <= set(st)
    assert st["voxel"] == 0.015
    assert st["force_closure_evaluations"] <= 30  # the --config overlay was applied
    np.testing.assert_allclose(data["table_plane"], [0, 0, 1, -0.72])
    assert str(out_json) in out and "picture" not in out
    assert not list(tmp_path.glob("*.png"))

    # The command plans exactly what the API plans with the same options (the cloud went
    # through a float64 PLY unchanged).
    cloud, _ = tin_can_surface
    ref = GraspPlanner("sdh", {"voxel": 0.015, "quality_limit": 30}).plan(
        cloud, types=["lateral", "tripodal"], task="handover", table=0.72)
    assert len(ref.grasps) == len(data["grasps"])
    for a, b in zip(ref.grasps, data["grasps"]):
        assert a.type == b["type"] and a.correlation == b["correlation"]
        np.testing.assert_allclose(a.T_W_Gf, b["T_W_Gf"], atol=1e-12)


def test_plan_writes_png(capsys, tmp_path, quick_config, tin_can_ply):
    # Tripodal grasps only (a few dozen arrows): the picture is the slow part.
    out_json, out_png = tmp_path / "grasps.json", tmp_path / "pics" / "grasps.png"
    code, out, err = run_cli(capsys, "--config", quick_config, "plan", tin_can_ply, "--voxel", "0.015",
                          "--types", "tripodal", "--table", "0.72", "--backend", "fft",
                          "--out", out_json, "--png", out_png)
    assert code == 0, err
    data = json.loads(out_json.read_text())
    assert data["stats"]["backend"] == "fft"
    assert data["counts"]["tripodal"] == len(data["grasps"]) > 0
    assert out_png.read_bytes()[:8] == PNG_SIGNATURE
    assert f"picture -> {out_png}" in out


def _assert_one_error_line(code, out, err):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("taskgrasp plan: error:")
    assert out == ""


def test_plan_cloud_without_normals_fails(capsys, tmp_path, tin_can_surface):
    cloud, _ = tin_can_surface
    bare = tmp_path / "bare.ply"
    tg.PointCloud(cloud.points).write(bare)
    out_json = tmp_path / "grasps.json"
    code, out, err = run_cli(capsys, "plan", bare, "--out", out_json)
    _assert_one_error_line(code, out, err)
    assert "normals" in err
    assert not out_json.exists()


def test_plan_unknown_type_fails(capsys, tmp_path, tin_can_ply):
    out_json = tmp_path / "grasps.json"
    code, out, err = run_cli(capsys, "plan", tin_can_ply, "--types", "lateral,hook",
                          "--out", out_json)
    _assert_one_error_line(code, out, err)
    assert "hook" in err
    assert not out_json.exists()


@pytest.mark.parametrize("argv, needle", [
    (["--bin-deg", "25"], "180"),
    (["--table", "high"], "--table"),
    (["--gripper", "robotiq"], "robotiq"),
])
def test_plan_bad_options_fail(capsys, tmp_path, tin_can_ply, argv, needle):
    code, out, err = run_cli(capsys, "plan", tin_can_ply, *argv, "--out", tmp_path / "g.json")
    _assert_one_error_line(code, out, err)
    assert needle in err


def test_plan_missing_cloud_file_fails(capsys, tmp_path):
    code, out, err = run_cli(capsys, "plan", tmp_path / "missing.ply", "--out", tmp_path / "g.json")
    _assert_one_error_line(code, out, err)
