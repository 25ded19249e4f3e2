"""The ``taskgrasp`` command line, in-process through ``taskgrasp.cli.main`` and once through
the installed console script."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.cli import main
from taskgrasp.perception import estimate_normals

SCRIPT = Path(sys.executable).parent / "taskgrasp"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
SUMMARY = re.compile(
    r"^scan (?P<scene>\S+) view az=(?P<az>\S+) el=(?P<el>\S+) d=(?P<d>\S+) m seed=(?P<seed>\d+): "
    r"(?P<rays>\d+) rays, (?P<returns>\d+) returns \((?P<on_objects>\d+) on objects\), "
    r"(?P<no_hit>\d+) no hit, (?P<grazing>\d+) grazing, (?P<out_of_range>\d+) out of range, "
    r"(?P<dropped>\d+) without normal; (?P<points>\d+) points with normals -> (?P<out>.+) "
    r"\((?P<duration>[\d.]+) s sweep\)$")


def _run(capsys, *argv):
    code = main(list(map(str, argv)))
    out, err = capsys.readouterr()
    return code, out, err


def _expected_cloud(scene_name: str, seed: int, view=None) -> tg.PointCloud:
    scene = tg.Scene.load(scene_name)
    scan = scene.scan(view=view, seed=seed)
    return estimate_normals(tg.PointCloud(scan.points_W), scan.origins_W).cloud


def test_scenes_lists_presets(capsys):
    code, out, err = _run(capsys, "scenes")
    assert code == 0 and err == ""
    assert out.split() == tg.Scene.preset_names()


def test_scenes_json(capsys):
    code, out, _ = _run(capsys, "scenes", "--json")
    assert code == 0
    data = json.loads(out)
    by_name = {s["name"]: s for s in data["scenes"]}
    assert sorted(by_name) == sorted(tg.Scene.preset_names())
    s = by_name["tin_can_drill"]
    assert len(s["objects"]) == 2
    assert sorted(o["name"] for o in s["objects"]) == ["drill", "tin_can"]
    for o in s["objects"]:
        assert np.asarray(o["T_W_O"]).shape == (4, 4)
        assert len(o["dimensions"]) == 3 and all(d > 0 for d in o["dimensions"])
        assert o["kind"] == "object"
    np.testing.assert_allclose(s["table_plane"], [0, 0, 1, -0.72], atol=1e-12)
    assert s == json.loads(json.dumps(tg.Scene.preset("tin_can_drill").to_dict()))
    assert len(by_name["cluttered_room"]["obstacles"]) == 4


def test_scan_writes_cloud_and_picture(capsys, tmp_path):
    ply, png = tmp_path / "x.ply", tmp_path / "x.png"
    code, out, err = _run(capsys, "scan", "--scene", "tin_can", "--seed", "1", "--out", ply, "--png", png)
    assert code == 0, err
    lines = out.strip().splitlines()
    summaries = [l for l in lines if SUMMARY.match(l)]
    assert len(summaries) == 1, out
    m = SUMMARY.match(summaries[0])
    cloud = tg.PointCloud.read(ply)
    assert cloud.has_normals
    np.testing.assert_allclose(np.linalg.norm(cloud.normals, axis=1), 1.0, atol=1e-9)
    # the file is the API's scan of the same seed, with its normals
    expected = _expected_cloud("tin_can", 1)
    np.testing.assert_array_equal(cloud.points, expected.points)
    np.testing.assert_array_equal(cloud.normals, expected.normals)
    # and the summary tells the truth about it
    scan = tg.Scene.preset("tin_can").scan(seed=1)
    assert int(m["points"]) == len(cloud)
    assert int(m["returns"]) == len(scan) == int(m["points"]) + int(m["dropped"])
    for key in ("rays", "no_hit", "grazing", "out_of_range"):
        assert int(m[key]) == scan.stats[key], key
    assert int(m["on_objects"]) == int(np.sum(scan.element_ids == tg.Scene.preset("tin_can").objects[0].id))
    assert (m["scene"], float(m["az"]), float(m["el"]), float(m["d"]), m["seed"]) == ("tin_can", 180, 30, 1.2, "1")
    assert png.read_bytes()[:8] == PNG_SIGNATURE
    assert png.stat().st_size > 10000


def test_scan_prints_one_line_without_picture(capsys, tmp_path):
    code, out, _ = _run(capsys, "scan", "--scene", "box", "--out", tmp_path / "b.pcd")
    assert code == 0
    assert len(out.strip().splitlines()) == 1 and SUMMARY.match(out.strip())
    assert tg.PointCloud.read(tmp_path / "b.pcd").has_normals


def test_scan_view_changes_the_cloud(capsys, tmp_path):
    a, b = tmp_path / "a.ply", tmp_path / "b.ply"
    assert _run(capsys, "scan", "--scene", "tin_can", "--out", a)[0] == 0
    code, out, _ = _run(capsys, "scan", "--scene", "tin_can", "--view", "90,20,1.3", "--out", b)
    assert code == 0
    m = SUMMARY.match(out.strip())
    assert (float(m["az"]), float(m["el"]), float(m["d"])) == (90, 20, 1.3)
    ca, cb = tg.PointCloud.read(a), tg.PointCloud.read(b)
    assert len(ca) != len(cb) or not np.array_equal(ca.points, cb.points)
    np.testing.assert_array_equal(cb.points, _expected_cloud("tin_can", 0, (90, 20, 1.3)).points)


def test_scan_same_seed_same_file(capsys, tmp_path):
    files = [tmp_path / "1.ply", tmp_path / "2.ply", tmp_path / "3.ply"]
    for f, seed in zip(files, (5, 5, 6)):
        assert _run(capsys, "scan", "--scene", "box", "--seed", seed, "--out", f)[0] == 0
    assert files[0].read_bytes() == files[1].read_bytes()
    assert files[0].read_bytes() != files[2].read_bytes()


def test_scan_scene_yaml(capsys, tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text("objects:\n  - {library: box, xy: [1.3, -0.1]}\n  - {library: tin_can, xy: [1.3, 0.15]}\n")
    code, out, err = _run(capsys, "scan", "--scene", path, "--out", tmp_path / "two.ply")
    assert code == 0, err
    assert SUMMARY.match(out.strip())["scene"] == "two"
    np.testing.assert_array_equal(tg.PointCloud.read(tmp_path / "two.ply").points,
                                  _expected_cloud(str(path), 0).points)


def test_unknown_scene_is_exit_2_with_presets(capsys, tmp_path):
    code, out, err = _run(capsys, "scan", "--scene", "teapot", "--out", tmp_path / "t.ply")
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "error" in lines[0] and "teapot" in lines[0]
    for name in tg.Scene.preset_names():
        assert name in lines[0]
    assert not (tmp_path / "t.ply").exists()


def test_bad_view_value_is_exit_2(capsys, tmp_path):
    code, _, err = _run(capsys, "scan", "--scene", "tin_can", "--view", "0,90,1", "--out", tmp_path / "t.ply")
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "elevation" in err


@pytest.mark.parametrize("view", ["1,2", "a,b,c", "1;2;3", "1,2,3,4", ""])
def test_malformed_view_is_argparse_exit_2(capsys, tmp_path, view):
    with pytest.raises(SystemExit) as info:
        main(["scan", "--scene", "tin_can", "--view", view, "--out", str(tmp_path / "t.ply")])
    assert info.value.code == 2
    assert "--view" in capsys.readouterr().err


def test_missing_required_arguments(capsys):
    for argv in ([], ["scan"], ["scan", "--scene", "tin_can"], ["frobnicate"]):
        with pytest.raises(SystemExit) as info:
            main(argv)
        assert info.value.code == 2
    capsys.readouterr()


def test_config_option(capsys, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("sensors:\n  hokuyo:\n    beams: 101\n")
    code, out, _ = _run(capsys, "--config", cfg, "scan", "--scene", "box", "--out", tmp_path / "c.ply")
    assert code == 0
    assert int(SUMMARY.match(out.strip())["rays"]) == 101 * 161


def test_missing_config_file_is_exit_2(capsys, tmp_path):
    code, _, err = _run(capsys, "--config", tmp_path / "nothere.yaml", "scenes", "--json")
    assert code == 2
    assert "nothere.yaml" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("ext", ["ply", "obj", "stl"])
def test_scene_export(capsys, tmp_path, ext):
    import open3d

    out_path = tmp_path / f"m.{ext}"
    code, out, err = _run(capsys, "scene-export", "--scene", "box", "--out", out_path)
    assert code == 0, err
    mesh = open3d.io.read_triangle_mesh(str(out_path))
    assert len(mesh.triangles) > 0
    scene = tg.Scene.preset("box")
    merged, _ = scene.core.merged_mesh_W()
    assert len(mesh.triangles) == len(np.asarray(merged.triangles))
    v = np.asarray(mesh.vertices)
    V = np.asarray(merged.vertices)
    np.testing.assert_allclose(v.min(0), V.min(0), atol=1e-5)
    np.testing.assert_allclose(v.max(0), V.max(0), atol=1e-5)
    assert str(len(scene.elements)) in out


def test_console_script_subprocess(tmp_path):
    r = subprocess.run([str(SCRIPT), "scenes"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0
    assert r.stdout.split() == tg.Scene.preset_names()
    r = subprocess.run([str(SCRIPT), "scan", "--scene", "teapot", "--out", str(tmp_path / "t.ply")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert r.stdout == ""
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and "tin_can_drill" in err[0], r.stderr


def test_scan_views_merge_and_crop_to_the_object_region(capsys, tmp_path):
    # --views 2 merges a second sweep 45 deg further round; --crop keeps the region O only.
    out_file = tmp_path / "m.ply"
    code, out, err = _run(capsys, "scan", "--scene", "tin_can", "--views", "2", "--crop", "--out", out_file)
    assert code == 0, err
    views = [SUMMARY.match(l) for l in out.strip().splitlines() if SUMMARY.match(l)]
    assert [float(m["az"]) for m in views] == [180.0, 225.0]
    assert [m["seed"] for m in views] == ["0", "1"]
    cloud = tg.PointCloud.read(out_file)
    assert len(cloud) == sum(int(m["points"]) for m in views)
    scene = tg.Scene.preset("tin_can")
    T, size = scene.object_region
    rel = (cloud.points - T[:3, 3]) @ T[:3, :3]
    assert np.all(np.abs(rel) <= size / 2 + 1e-9)
    # the first view's cropped points are the single-view scan's points inside O
    full = _expected_cloud("tin_can", 0)
    rel_full = (full.points - T[:3, 3]) @ T[:3, :3]
    inside = np.all(np.abs(rel_full) <= size / 2, axis=1)
    np.testing.assert_array_equal(cloud.points[: int(views[0]["points"])], full.points[inside])
    with pytest.raises(SystemExit) as exc:  # refused by the parser, in one line
        _run(capsys, "scan", "--scene", "tin_can", "--views", "0", "--out", out_file)
    assert exc.value.code == 2
