"""The raw_views experiment's bookkeeping: failed trials counted by class, and the planner
frame's error against the truth on known frames."""

from __future__ import annotations

import numpy as np
import pytest

from taskgrasp.experiments.raw_views import CONDITIONS, _frame_error, markdown, summarise
from taskgrasp.sim import Scene


def _rows(name, planned=True, grasps=10, lifted=False, failure=None):
    """One object's rows: the first condition as given, the others lifted."""
    first = {"condition": CONDITIONS[0], "planned": planned, "grasps": grasps, "lifted": lifted, "failure": failure}
    others = [{"condition": c, "planned": True, "grasps": 5, "lifted": True, "failure": None} for c in CONDITIONS[1:]]
    return [{**r, "object": name, "seed": 0, "azimuth_deg": 10.0, "distance_m": 0.8} for r in [first] + others]


def test_failures_are_counted_by_class():
    c = CONDITIONS[0]
    rows = (_rows("a", lifted=True) + _rows("b", failure="slipped") + _rows("c", failure="slipped")
            + _rows("d", grasps=0) + _rows("e", planned=False, grasps=0))
    s = summarise(rows)[c]
    assert (s["objects"], s["planned"], s["with_grasps"], s["lifted"]) == (5, 4, 3, 1)
    assert s["failures"] == {"error": 1, "no grasp": 1, "slipped": 2}
    assert summarise(rows)[CONDITIONS[2]]["failures"] == {}
    text = markdown({"seeds": [0, 1], "elevation_deg": 35.0, "rows": rows, "summary": summarise(rows)})
    assert "error 1, no grasp 1, slipped 2" in text and "10 / slipped" in text


def test_frame_error_on_known_frames():
    scene = Scene.preset("box")
    T = np.eye(4)
    T[:3, 3] = [1.0, 0.0, scene.table_height + 0.002]
    a = np.radians(50.0)  # 50 deg from the box's x: 40 deg from its y axis
    T[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    e = _frame_error(scene, T)
    assert e["frame_tilt_deg"] == pytest.approx(0.0, abs=1e-9)
    assert e["frame_height_m"] == pytest.approx(0.002)
    assert e["frame_yaw_to_object_deg"] == pytest.approx(40.0)
    tilt = np.radians(3.0)
    R = np.array([[1, 0, 0], [0, np.cos(tilt), -np.sin(tilt)], [0, np.sin(tilt), np.cos(tilt)]])
    T[:3, :3] = R @ T[:3, :3]
    assert _frame_error(scene, T)["frame_tilt_deg"] == pytest.approx(3.0)


def test_the_physics_checks_pick_is_counted_and_reported():
    """With --physics-check the summary counts the check's lifts and the rows where it chose
    another grasp than the top one; without it, neither appears."""
    rows = _rows("a", failure="slipped") + _rows("b", lifted=True)
    rows[0].update(checked_rank=7, checked_lifted=True, checked_failure=None)
    rows[3].update(checked_rank=0, checked_lifted=True, checked_failure=None)
    s = summarise(rows)[CONDITIONS[0]]
    assert (s["lifted"], s["checked_lifted"], s["checked_other_pick"]) == (1, 2, 1)
    text = markdown({"seeds": [0], "elevation_deg": 35.0, "physics_check": 6, "rows": rows, "summary": summarise(rows)})
    assert f"| {CONDITIONS[0]} | 1/2 | 2/2 | 1 |" in text and "top 6" in text
    plain = [{k: v for k, v in r.items() if not k.startswith("checked")} for r in rows]
    assert "checked_lifted" not in summarise(plain)[CONDITIONS[0]]
    assert "physics check" not in markdown({"seeds": [0], "elevation_deg": 35.0, "rows": plain,
                                            "summary": summarise(plain)})


def test_a_negative_physics_check_is_refused(tmp_path, capsys):
    from taskgrasp.experiments import raw_views
    with pytest.raises(SystemExit) as e:
        raw_views.run_main(raw_views.main, ["--out", str(tmp_path), "--physics-check", "-1"])
    assert e.value.code == 2 and "--physics-check" in capsys.readouterr().err
