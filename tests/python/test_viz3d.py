"""The interactive 3-D pages (taskgrasp.viz3d, ``taskgrasp plan --html``) and the hand silhouette
the pictures draw grasps with: the page loads in a real headless chromium with no console error
and no request beyond the file, and draws its WebGL canvas; the figure's slider shows one grasp
at a time; the silhouette sits where the gripper's fingers are."""

from __future__ import annotations

import json

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.cli import main
from taskgrasp.errors import InvalidInputError
from taskgrasp.viz import hand_lines_W, hand_outline
from taskgrasp.viz3d import Base, GraspView, scene_figure, write_page

from browser import assert_drew_one_3d_plot, distinct_colours, load_page
from conftest import run_python


def _pose(x: float, y: float, z: float, yaw: float = 0.0) -> np.ndarray:
    T = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T[:3, 3] = [x, y, z]
    return T


def _grasps(n: int) -> list[GraspView]:
    out = []
    for k in range(n):
        Gf = _pose(1.3, 0.01 * k, 0.85, 0.3 * k)
        Gp = Gf.copy()
        Gp[2, 3] -= 0.1
        out.append(GraspView(("lateral", "power")[k % 2], Gf, Gp, f"grasp {k}"))
    return out


def test_pyplot_is_agg_outside_a_jupyter_kernel():
    r = run_python("import matplotlib\nfrom taskgrasp.viz import pyplot\npyplot()\nprint(matplotlib.get_backend())")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().lower() == "agg"  # (inside a kernel: notebooks/01 checks the inline backend)


def test_outline_holds_every_finger_tip_and_the_palm_face():
    sil = tg.GripperModel.sdh().silhouettes()
    for name, s in sil.items():
        lines = hand_outline(s)
        finite = lines[np.all(np.isfinite(lines), axis=1)]
        for tip in s["tips"]:
            assert np.min(np.linalg.norm(finite - tip, axis=1)) < 1e-12, name
        # The face: four corners at palm_z, half_size out.
        face = finite[np.isclose(finite[:, 2], s["palm_z"])]
        assert np.allclose(np.abs(face[:, :2]).max(axis=0), s["half_size"])
    assert len(sil["tripodal"]["tips"]) == 3 and len(sil["power"]["tips"]) == 4


def test_outline_moves_with_the_grasp_pose():
    lines = hand_outline(None)
    T = _pose(0.5, -0.2, 0.9, 1.0)
    moved = hand_lines_W(T, lines)
    ok = np.all(np.isfinite(lines), axis=1)
    assert np.array_equal(np.isfinite(moved), np.isfinite(lines))  # gaps stay gaps
    assert np.allclose(moved[ok], lines[ok] @ T[:3, :3].T + T[:3, 3])


def test_a_shifted_grasp_frame_moves_the_silhouette():
    sdh = tg.GripperModel.sdh()
    offset = np.eye(4)
    offset[2, 3] = -0.04  # contacts 4 cm in front of G (the thesis's banana fix)
    types = dict(sdh.types)
    from dataclasses import replace

    types["lateral"] = replace(types["lateral"], frame_offset=offset)
    shifted = tg.GripperModel("sdh", types).silhouettes()["lateral"]["tips"]
    assert np.allclose(shifted[:, 2], sdh.silhouettes()["lateral"]["tips"][:, 2] + 0.04)


def test_slider_shows_one_grasp_at_a_time():
    grasps = _grasps(5)
    fig = scene_figure(cloud_W=np.random.default_rng(0).normal([1.3, 0, 0.85], 0.03, (500, 3)), grasps=grasps,
                       top=3, bases=[Base("B0", _pose(0.6, 0, 0), "blue")], footprint=[[-0.3, -0.3], [0.3, -0.3],
                                                                                         [0.3, 0.3], [-0.3, 0.3]],
                       world_W=np.random.default_rng(1).uniform(-1, 2, (100, 3)),
                       executed=grasps[1], title="t")
    steps = fig.layout.sliders[0].steps
    assert [s.label for s in steps] == ["all", "1", "2", "3"]
    names = [t.name for t in fig.data]
    hands = [i for i, t in enumerate(fig.data) if t.legendgroup in ("best", "lateral", "power")]
    assert len(hands) == 2 * 3  # G_f and G_p of the best three; grasps 4 and 5 only as dots
    assert any("other lateral grasps (1" in n for n in names)  # grasp 5 (index 4)
    for k, step in enumerate(steps[1:]):
        vis = step.args[0]["visible"]
        shown = [i for i in hands if vis[i]]
        assert shown == hands[2 * k:2 * k + 2]
        assert all(vis[i] for i in range(len(fig.data)) if i not in hands)  # map, model, bases stay
    assert all(steps[0].args[0]["visible"])
    assert fig.layout.sliders[0].active == 1  # the page opens on the best grasp alone
    assert [fig.data[i].visible for i in hands] == [True, True] + [False] * 4
    # The best is drawn thickest.
    widths = [fig.data[i].line.width for i in hands[::2]]
    assert widths[0] > max(widths[1:])


@pytest.mark.parametrize("kwargs, needle", [
    ({"cloud_W": [[0.0, np.nan, 0.0]]}, "cloud_W holds NaN"),
    ({"world_W": [[np.inf, 0.0, 0.0]]}, "world_W holds NaN"),
    ({"top": 0}, "top must be an integer >= 1"),
    ({"grasps": [{"type": "lateral", "T_W_Gf": np.eye(3), "T_W_Gp": np.eye(4)}]}, "T_W_Gf must be a finite"),
])
def test_bad_figure_input_is_refused(kwargs, needle):
    with pytest.raises(InvalidInputError, match=needle):
        scene_figure(**kwargs)


def test_a_bad_base_pose_is_refused():
    with pytest.raises(InvalidInputError, match="T_W_B must be a finite"):
        Base("B0", np.full((4, 4), np.nan), "red")


def test_browser_harness_sees_errors_requests_and_blank_canvases(tmp_path):
    # The checks below would pass on a broken page if the harness missed these.
    bad = tmp_path / "bad.html"
    bad.write_text("<html><body><img src='http://127.0.0.1:9/x.png'><script>console.error('boom');"
                   "throw new Error('uncaught-x')</script></body></html>")
    r = load_page(bad, ready="plots", wait_s=3)
    assert any("boom" in e for e in r.errors) and any("uncaught-x" in e for e in r.errors)
    assert any(u.startswith("http://127.0.0.1:9/") for u in r.requests)
    blank = tmp_path / "blank.html"
    blank.write_text("<html><body style='margin:0;background:#fff'></body></html>")
    r = load_page(blank, ready="plots", wait_s=3)
    assert distinct_colours(r.screenshot, [0, 0, 400, 300]) == 1


def test_plan_html_loads_and_draws_in_chromium(capsys, tmp_path, tin_can_surface):
    cloud, _ = tin_can_surface
    ply = tmp_path / "tin_can.ply"
    cloud.write(ply)
    page = tmp_path / "grasps.html"
    code = main(["plan", str(ply), "--voxel", "0.015", "--types", "lateral,power", "--table", "0.72",
                 "--out", str(tmp_path / "grasps.json"), "--html", str(page), "--html-top", "5"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert f"picture -> {page}" in out
    grasps = json.loads((tmp_path / "grasps.json").read_text())["grasps"]
    assert len(grasps) > 5
    assert_drew_one_3d_plot(load_page(page))


def test_plan_html_top_zero_is_one_error_line(capsys, tmp_path, tin_can_surface):
    code = main(["plan", str(tmp_path / "none.ply"), "--out", str(tmp_path / "g.json"), "--html",
                 str(tmp_path / "g.html"), "--html-top", "0"])
    out, err = capsys.readouterr()
    assert code == 2 and err.strip().splitlines() == [
        "taskgrasp plan: error: --html-top must be >= 1 (grasps drawn as hands), got 0"]
    assert not (tmp_path / "g.html").exists()


def test_page_from_the_python_api(tmp_path):
    page = tmp_path / "p" / "scene.html"
    write_page(page, scene_figure(cloud_W=np.random.default_rng(0).normal([1.3, 0, 0.85], 0.03, (300, 3)),
                                  grasps=_grasps(4), top=4, title="api"), "a scene")
    assert_drew_one_3d_plot(load_page(page))
