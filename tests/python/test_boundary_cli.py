"""Issue 21, the command line: every bad argument is one stderr line and exit status 2 before any
work starts, and a command that fails leaves no output behind (outputs are staged and renamed
at the end)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.cli import main


def _one_line_error(capsys, argv) -> str:
    with pytest.raises(SystemExit) as exc:
        code = main(argv)
        raise SystemExit(code)
    err = capsys.readouterr().err.strip()
    assert exc.value.code == 2, err
    lines = err.splitlines()
    assert len(lines) == 1 and ": error: " in lines[0], err
    return lines[0]


@pytest.fixture(scope="module")
def cloud_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("cli") / "cloud.ply"
    pts, _ = tg.Scene.preset("tin_can").sample_surface(3000, seed=0)
    pts.write(p)
    return p


@pytest.fixture(scope="module")
def grasps_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("cli") / "grasps.json"
    T = np.eye(4)
    T[:3, 3] = [1.3, 0.0, 0.8]
    Tp = T.copy()
    Tp[2, 3] += 0.1
    p.write_text(json.dumps({"grasps": [{"type": "lateral", "T_W_Gf": T.tolist(), "T_W_Gp": Tp.tolist()}]}))
    return p


SCAN = ["scan", "--scene", "tin_can", "--out"]


@pytest.mark.parametrize("seed", ["-1", str(2**32), str(2**64), "1.5", "0x10", ""])
@pytest.mark.parametrize("cmd", ["scan", "reach", "trial", "model", "mission"])
def test_seeds_out_of_range_are_refused_in_one_line(capsys, tmp_path, cmd, seed, grasps_file):
    """Tracebacks (TypeError from the bindings) before: every seed is checked by the parser."""
    argv = {"scan": [*SCAN, str(tmp_path / "x.ply")],
            "reach": ["reach", "--scene", "tin_can", "--grasps", str(grasps_file), "--out", str(tmp_path / "r.json")],
            "trial": ["trial", "--scene", "tin_can", "--grasps", str(grasps_file), "--out", str(tmp_path / "t.json")],
            "model": ["model", "--scene", "tin_can", "--out", str(tmp_path / "m")],
            "mission": ["mission", "--scene", "tin_can", "--out", str(tmp_path / "mi")]}[cmd]
    line = _one_line_error(capsys, [*argv, "--seed", seed])
    assert "--seed" in line and not any(tmp_path.iterdir())


@pytest.mark.parametrize("argv, words", [
    (["scan", "--scene", "tin_can", "--views", "0"], "--views must be >= 1"),
    (["scan", "--scene", "tin_can", "--views", "1000000"], "--views must be <= 64"),
    (["scan", "--scene", "tin_can", "--view", "180,30,1e-9"], "DIST_M"),
    (["scan", "--scene", "tin_can", "--view", "nan,30,1.2"], "AZ_DEG"),
    (["scan", "--scene", "tin_can", "--png", "x.jpg"], ".png"),
    (["reach", "--scene", "tin_can", "--grasps", "g.json", "--samples", "1000000000"], "--samples must be <= 100000"),
    (["reach", "--scene", "tin_can", "--grasps", "g.json", "--samples", "-1"], "--samples must be >= 1"),
    (["reach", "--scene", "tin_can", "--grasps", "g.json", "--reservoir", "1000000000"], "--reservoir"),
    (["trial", "--scene", "tin_can", "--grasps", "g.json", "--pose-error", "1e9,0"], "--pose-error M"),
    (["trial", "--scene", "tin_can", "--grasps", "g.json", "--pose-error=-1,0"], "--pose-error M"),
    (["trial", "--scene", "tin_can", "--grasps", "g.json", "--pose-error", "0,nan"], "--pose-error DEG"),
    (["trial", "--scene", "tin_can", "--grasps", "g.json", "--top", "0"], "--top"),
    (["mission", "--scene", "tin_can", "--base-error", "1e9,0"], "--base-error"),
    (["mission", "--scene", "tin_can", "--grasp-types", ""], "--grasp-types"),
    (["model", "--scene", "tin_can", "--max-views", "1000000000"], "--max-views"),
    (["model", "--scene", "tin_can", "--omega", "nan"], "omega must be in [0, 1]"),
    (["plan", "c.ply", "--types", ""], "--types"),
    (["plan", "c.ply", "--types", "lateral,,power"], "--types"),
    (["plan", "c.ply", "--voxel", "1e-9"], "--voxel"),
    (["plan", "c.ply", "--bin-deg", "inf"], "--bin-deg"),
    (["lidar", "velodyne", "--port", "70000"], "port must be 0 - 65535"),
    (["lidar", "hokuyo", "--device", "/dev/null", "--scans", "1000000000000"], "--scans must be <="),
    (["scan", "--scene", "tin_can", "--bogus"], "unrecognized arguments"),
])
def test_arguments_out_of_range_are_one_line(capsys, tmp_path, argv, words):
    out = ["--out", str(tmp_path / ("o" if argv[0] in ("model", "mission") else "o.json"))]
    if argv[0] == "scan":
        out = ["--out", str(tmp_path / "o.ply")]
    line = _one_line_error(capsys, [*argv, *out])
    assert words in line
    assert not any(p.is_file() for p in tmp_path.rglob("*"))


def test_a_failing_picture_leaves_no_cloud(capsys, tmp_path):
    """Partial results: --png fails after the cloud was made; neither file is left."""
    (tmp_path / "pic.png").mkdir()  # a directory where the picture should go
    line = _one_line_error(capsys, [*SCAN, str(tmp_path / "scan.ply"), "--png", str(tmp_path / "pic.png")])
    assert "directory" in line
    assert not (tmp_path / "scan.ply").exists()


def test_a_picture_failing_while_drawn_leaves_no_cloud(capsys, tmp_path, monkeypatch):
    """Partial results: the cloud is staged first, the picture fails (a full disk), and the
    command ends with one line and neither output, nor a temporary file, in the folder."""
    def full_disk(png, *args, **kwargs):
        png.write_bytes(b"\x89PNG half")
        raise OSError(28, "No space left on device")
    monkeypatch.setattr("taskgrasp.cli.plot_scan_png", full_disk)
    line = _one_line_error(capsys, [*SCAN, str(tmp_path / "scan.ply"), "--png", str(tmp_path / "scan.png")])
    assert "No space left on device" in line
    assert list(tmp_path.iterdir()) == []


def test_outputs_that_cannot_be_written_are_one_line(capsys, tmp_path, cloud_file):
    (tmp_path / "regular").write_text("x")
    (tmp_path / "out.json").mkdir()
    for out, words in ((tmp_path / "regular" / "g.json", "not a directory"), (tmp_path / "out.json", "directory"),
                       ("/dev/full", "device")):
        line = _one_line_error(capsys, ["plan", str(cloud_file), "--out", str(out)])
        assert words in line.lower()
    line = _one_line_error(capsys, ["model", "--scene", "tin_can", "--out", str(tmp_path / "regular")])
    assert "not a directory" in line


def test_plan_with_an_empty_type_list_is_refused_not_every_type(capsys, tmp_path, cloud_file):
    """Silent acceptance before: --types "" planned every type."""
    line = _one_line_error(capsys, ["plan", str(cloud_file), "--types", "", "--out", str(tmp_path / "g.json")])
    assert "--types" in line
    with pytest.raises(tg.InvalidInputError, match="at least one grasp type"):
        tg.GraspPlanner(tg.GripperModel.sdh()).plan(tg.PointCloud.read(cloud_file), types=[])


def test_trial_refuses_an_empty_grasps_list_as_reach_does(capsys, tmp_path):
    p = tmp_path / "empty.json"
    p.write_text('{"grasps": []}')
    for cmd in ("trial", "reach"):
        line = _one_line_error(capsys, [cmd, "--scene", "tin_can", "--grasps", str(p), "--out", str(tmp_path / "o.json")])
        assert "empty" in line


def test_unknown_grasp_types_are_refused_by_reach_and_trial(capsys, tmp_path, grasps_file):
    doc = json.loads(grasps_file.read_text())
    doc["grasps"].append(dict(doc["grasps"][0], type="spherical"))
    p = tmp_path / "g.json"
    p.write_text(json.dumps(doc))
    for cmd in ("trial", "reach"):
        line = _one_line_error(capsys, [cmd, "--scene", "tin_can", "--grasps", str(p), "--top", "1",
                                        "--out", str(tmp_path / "o.json")] if cmd == "trial" else
                               [cmd, "--scene", "tin_can", "--grasps", str(p), "--out", str(tmp_path / "o.json")])
        assert "'spherical'" in line and "grasps[1]" in line


def test_no_pcl_or_rply_lines_on_stderr_for_bad_files(capfd, tmp_path):
    """Noisy: PCL's console and Open3D's RPly warnings come before the typed line no more."""
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                    b"property float z\nend_header\n1 2 x\n4 5 6\n")
    with pytest.raises(tg.TaskgraspError):
        tg.PointCloud.read(bad)
    mesh = tmp_path / "m.ply"
    mesh.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                     b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                     b"0 0 0\n1 0 0\n")
    with pytest.raises(tg.TaskgraspError):
        tg.Scene.from_spec({"objects": [{"mesh": str(mesh)}]})
    err = capfd.readouterr().err
    assert err == "", err
