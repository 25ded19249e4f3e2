"""``taskgrasp raw-scan`` and ``taskgrasp plan`` on raw sensor clouds: the three failures of
issue 20 as a new user met them, and the command line's typed errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cli_tools import run_cli

from taskgrasp.cli import main
from taskgrasp.grasp.grasps_file import load_frame_record, load_grasps

QUICK = ["--types", "lateral,power"]


@pytest.fixture(scope="module")
def camera_scan(tmp_path_factory):
    """A depth camera's cloud of the tin can: x y z only, organised, NaN, camera frame."""
    folder = tmp_path_factory.mktemp("raw")
    code = main(["raw-scan", "--scene", "tin_can", "--view", "20,35,0.8", "--out", str(folder / "scan.pcd"),
                 "--pose-out", str(folder / "pose.json")])
    assert code == 0
    return folder / "scan.pcd", np.asarray(json.loads((folder / "pose.json").read_text())["T_W_S"])


def test_plan_on_a_depth_camera_cloud(capsys, tmp_path, camera_scan, quick_config):
    """Failures 1 and 2: "the cloud has no normals", then 0 grasps on one view."""
    scan, T_W_C = camera_scan
    head = scan.read_bytes()[:400].decode(errors="replace")
    assert "FIELDS x y z\n" in head and "WIDTH 640" in head and "HEIGHT 480" in head and "VIEWPOINT" in head
    out = tmp_path / "grasps.json"
    code, stdout, err = run_cli(capsys, "--config", quick_config, "plan", scan, "--out", out, *QUICK)
    assert code == 0, err
    assert "raw cloud of 307200 points (640 x 480, float32)" in stdout
    grasps = load_grasps(out)
    assert len(grasps) > 0
    frame = load_frame_record(out)
    # Grasps in the camera frame: the planner frame's z (up) is the camera's -y tilted by 35 deg.
    up_W = T_W_C[:3, :3] @ frame["T_cloud_planner"][:3, 2]
    assert np.degrees(np.arccos(up_W[2])) < 1.0
    contacts_W = np.asarray(grasps[0]["contacts"]) @ T_W_C[:3, :3].T + T_W_C[:3, 3]
    from taskgrasp.sim import Scene

    can = Scene.preset("tin_can").element("tin_can")
    radial = np.linalg.norm(contacts_W[:, :2] - can.T_W_O[:2, 3], axis=1)
    assert np.all(radial < can.dimensions[0] / 2 + 0.015)
    assert all(isinstance(g["completed_contacts"], int) for g in grasps)


def test_plan_on_a_whole_room_scan(capsys, tmp_path, quick_config):
    """Failure 3: a whole-room wrist scan (no --crop) needed 1744 MiB of grids; now the planner
    works on the object cluster."""
    room = tmp_path / "s.ply"
    assert main(["scan", "--scene", "tin_can", "--out", str(room)]) == 0
    capsys.readouterr()
    out = tmp_path / "g.json"
    code, stdout, err = run_cli(capsys, "--config", quick_config, "plan", room, "--out", out, *QUICK)
    assert code == 0, err
    assert "planning the object clusters instead" in stdout
    assert len(load_grasps(out)) > 0


def test_world_frame_cloud_plans_for_trial(capsys, tmp_path, quick_config):
    """A cloud written in W (VIEWPOINT the camera pose) gives grasps in W, what trial reads."""
    scan = tmp_path / "w.pcd"
    assert main(["raw-scan", "--scene", "box", "--frame", "world", "--float64", "--out", str(scan)]) == 0
    out = tmp_path / "g.json"
    code, stdout, err = run_cli(capsys, "--config", quick_config, "plan", scan, "--out", out, "--object", "nearest",
                             *QUICK)
    assert code == 0, err
    assert "float64" in stdout and "viewpoint file" in stdout
    grasps = load_grasps(out)
    from taskgrasp.sim import Scene

    box = Scene.preset("box").element("box")
    for g in grasps[:5]:
        assert np.linalg.norm(np.asarray(g["T_W_Gf"])[:2, 3] - box.T_W_O[:2, 3]) < 0.15


@pytest.fixture(scope="module")
def camera_grasps(camera_scan, tmp_path_factory):
    """The camera scan's grasps file (planned once: in the cloud's frame, with a frame record)."""
    from taskgrasp.config import load_config
    from taskgrasp.grasp.plan_raw import plan_cloud
    from taskgrasp.raw_cloud import RawCloud

    out = tmp_path_factory.mktemp("grasps") / "g.json"
    plan_cloud(RawCloud.read(camera_scan[0]), config=load_config(overrides={"grasp": {"quality_limit": 30}}),
               types="lateral,power").to_json(out)
    return out


def test_trial_and_reach_read_a_cloud_frame_file_by_its_cloud_pose(capsys, tmp_path, camera_scan, camera_grasps):
    """Grasps planned on a camera-frame cloud are in C: trial and reach refuse them without the
    cloud's pose and execute them in W with it (raw-scan's --pose-out)."""
    scan, T_W_C = camera_scan
    grasps = camera_grasps
    for cmd in ("trial", "reach"):
        code, _, err = run_cli(capsys, cmd, "--scene", "tin_can", "--grasps", grasps, "--out", tmp_path / f"{cmd}.json")
        assert code == 2 and "--cloud-pose" in err and err.count("\n") == 1
    pose = scan.parent / "pose.json"
    code, stdout, err = run_cli(capsys, "trial", "--scene", "tin_can", "--grasps", grasps, "--top", "1",
                                "--cloud-pose", pose, "--out", tmp_path / "t.json")
    assert code == 0, err
    run = json.loads((tmp_path / "t.json").read_text())["trials"][0]
    # Mapped by T_W_C the hand closes on the can (taken as W, the camera-frame poses lie 0.8 m in
    # front of W's origin, in the air: nothing to touch).
    assert run["object"] == "tin_can" and any(run["contacts"].values()), run


@pytest.mark.parametrize("content,message", [
    (None, "no such file"),
    ('{"T_W_S": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "frame": "moon"}', "frame must be"),
    ('[[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]', "rigid"),
    ('{"pose": 1}', "must hold a 4x4 list"),
])
def test_bad_cloud_pose_is_a_one_line_error(capsys, tmp_path, camera_grasps, content, message):
    grasps = camera_grasps
    pose = tmp_path / "pose.json"
    if content is not None:
        pose.write_text(content)
    code, _, err = run_cli(capsys, "trial", "--scene", "tin_can", "--grasps", grasps, "--cloud-pose", pose,
                           "--out", tmp_path / "t.json")
    assert code == 2 and message in err and err.count("\n") == 1, err


@pytest.mark.parametrize("option,value,message", [
    ("--viewpoint", "1,2", "--viewpoint takes X,Y,Z"),
    ("--viewpoint", "a,b,c", "--viewpoint takes X,Y,Z"),
    ("--up", "0,0,0", "--up must be a non-zero direction"),
    ("--frame", "missing.json", "no such file"),
])
def test_bad_raw_options_are_one_line_errors(capsys, tmp_path, camera_scan, option, value, message):
    scan, _ = camera_scan
    code, _, err = run_cli(capsys, "plan", scan, "--out", tmp_path / "g.json", option, value)
    assert code == 2 and message in err and err.count("\n") == 1


def test_only_a_plane_and_no_plane_are_one_line_errors(capsys, tmp_path):
    from taskgrasp.cloud import PointCloud

    rng = np.random.default_rng(0)
    flat = np.column_stack([rng.uniform(-0.5, 0.5, (4000, 2)), np.full(4000, -0.7)])  # below the sensor (C's origin)
    PointCloud(flat).write(tmp_path / "flat.ply")
    code, _, err = run_cli(capsys, "plan", tmp_path / "flat.ply", "--out", tmp_path / "g.json", "--up", "0,0,1")
    assert code == 2 and "no object on it" in err
    ball = rng.normal(size=(3000, 3))
    ball = 0.05 * ball / np.linalg.norm(ball, axis=1, keepdims=True)
    PointCloud(ball).write(tmp_path / "ball.ply")
    code, _, err = run_cli(capsys, "plan", tmp_path / "ball.ply", "--out", tmp_path / "g.json")
    assert code == 2 and "no supporting plane" in err


def test_raw_scan_velodyne_and_bad_output(capsys, tmp_path):
    code, out, _ = run_cli(capsys, "raw-scan", "--scene", "tin_can", "--sensor", "velodyne", "--out", tmp_path / "v.pcd")
    assert code == 0 and "Velodyne" in out
    head = (tmp_path / "v.pcd").read_bytes()[:300].decode(errors="replace")
    assert "HEIGHT 1\n" in head
    code, _, err = run_cli(capsys, "raw-scan", "--scene", "tin_can", "--out", tmp_path / "v.ply")
    assert code == 2 and ".pcd" in err


def test_plan_with_the_physics_check_orders_by_it(capsys, tmp_path, camera_scan, quick_config):
    """--physics-check K: the top K grasps carry the check's verdict, those that lifted the hull
    first, unchecked ones next, failed ones last; the same grasps as without it, reordered, in
    the cloud's frame; a negative K is a typed error."""
    scan, _ = camera_scan
    plain, checked = tmp_path / "plain.json", tmp_path / "checked.json"
    assert run_cli(capsys, "--config", quick_config, "plan", scan, "--out", plain, *QUICK)[0] == 0
    code, stdout, err = run_cli(capsys, "--config", quick_config, "plan", scan, "--out", checked, "--physics-check",
                                "4", *QUICK)
    assert code == 0, err
    assert "physics check:" in stdout and "lifted the hull" in stdout
    a, b = json.loads(plain.read_text())["grasps"], json.loads(checked.read_text())["grasps"]
    flags = [g["physics_check"] for g in b]
    assert sum(f is not None for f in flags) == min(4, len(a))
    rank = {True: 0, None: 1, False: 2}
    assert [rank[f] for f in flags] == sorted(rank[f] for f in flags)
    key = lambda g: json.dumps(g["T_W_Gf"])  # noqa: E731
    assert sorted(map(key, a)) == sorted(map(key, b))
    assert "physics_check" not in a[0]
    code, _, err = run_cli(capsys, "--config", quick_config, "plan", scan, "--out", tmp_path / "x.json",
                           "--physics-check", "-1")
    assert code == 2 and "--physics-check" in err
