"""Full missions in simulation (issue 7): tin can, box and cone with up to 15 cm / 5 deg of base
error after every move, a power-grasp-only mission on the cone, the two-object scene, and the
mission's outputs (mission.json, report.html, the event log). The seeds are ones whose missions
succeed; the success rate over many seeds is measured in docs/experiments/tables_4_4_4_5.md."""

from __future__ import annotations

import json

import numpy as np
import pytest

from taskgrasp.grasp import GripperModel
from taskgrasp.mission import JSON_KEYS, MissionEnd
from taskgrasp.simulation import simulated_mission
from taskgrasp.mission.report import write_report

ERROR = (0.15, 5.0)
#: (scene, seed, grasp types) of missions that succeed; see the module docstring.
SUCCESSES = {"tin_can": 1, "box": 2, "cone": 0}
POWER_CONE_SEED = 0
DRILL_SEED = 0


@pytest.fixture(scope="module")
def tin_can_run():
    m = simulated_mission("tin_can", base_error=ERROR, seed=SUCCESSES["tin_can"])
    return m, m.run()


def _check_success(res) -> None:
    assert res.success, res.reason
    assert res.end is MissionEnd.lifted
    assert res.lift_m >= 0.09
    assert res.collisions == 0
    assert res.grasp_type in ("lateral", "power")
    assert res.nbv_scans >= 1
    assert res.l2_error_compensated_cm is not None and res.l2_error_compensated_cm >= 0
    # Run time is compute plus simulated motion, each column a part of it.
    assert res.total_run_s >= res.motion_execution_s + res.base_planning_s + res.nbv_planning_s + res.pick_planning_s
    assert res.motion_execution_s > 0


def test_tin_can_mission_succeeds(tin_can_run):
    _check_success(tin_can_run[1])


@pytest.mark.parametrize("scene", ["box", "cone"])
def test_box_and_cone_missions_succeed(scene):
    _check_success(simulated_mission(scene, base_error=ERROR, seed=SUCCESSES[scene]).run())


def test_power_grasp_only_mission_on_the_cone(tmp_path):
    res = simulated_mission("cone", base_error=ERROR, grasp_types=["power"], seed=POWER_CONE_SEED).run()
    _check_success(res)
    assert res.grasp_type == "power"
    # Every grasp planned in the mission was a power grasp.
    plans = [e for e in res.events if e.get("what") == "grasps planned"]
    assert plans and all(set(e["counts"]) == {"power"} for e in plans)


def test_two_object_scene_grasps_the_tin_can_without_touching_the_drill():
    res = simulated_mission("tin_can_drill", base_error=ERROR, seed=DRILL_SEED, target="tin_can").run()
    _check_success(res)
    pick = res.report["picks"][-1]
    assert pick["object"] == "tin_can"
    assert pick["others_push_m"] <= 0.01


def test_state_log_follows_figure_2_3(tin_can_run):
    res = tin_can_run[1]
    tr = [e for e in res.events if e["kind"] == "transition"]
    assert tr[0]["to"] == "clear_room"
    # Clear Room ends in Model; before that only its exploration drives (Navigation and back).
    k = next(i for i, t in enumerate(tr) if t["to"] == "model")
    assert tr[k]["from"] == "clear_room" and {t["to"] for t in tr[1:k]} <= {"navigation", "clear_room"}
    assert tr[-1]["to"] == "end" and tr[-1]["reason"] == "object lifted"
    assert all(t["reason"] for t in tr)
    assert all(a["to"] == b["from"] for a, b in zip(tr, tr[1:]))
    states = {t["to"] for t in tr}
    assert {"clear_room", "model", "navigation", "pick", "end"} <= states
    # Pick is entered only after grasps were planned, and every navigation returns to its caller.
    first_pick = next(i for i, e in enumerate(res.events) if e.get("to") == "pick")
    assert any(e.get("what") == "grasps planned" and e["usable"] > 0 for e in res.events[:first_pick])
    for a, b in zip(tr, tr[1:]):
        if a["to"] == "navigation":
            assert b["to"] == a["from"]
    times = [e["t_s"] for e in res.events]
    assert times == sorted(times)
    # Table 2.1: the eye-in-hand lidar fed W while scanning, the Velodyne when navigation ended.
    gates = {(e["lidar"], e["gate"]) for e in res.events if e.get("what") in ("scan", "world update")}
    assert ("eye_in_hand", "scanning") in gates and ("velodyne", "navigation_ended") in gates
    # Clear Room's survey: wrist sweeps on a pre-defined motion fed W, as the table allows.
    survey = [e for e in res.events if e.get("what") == "world update" and e["state"] == "clear_room"]
    assert any(e["lidar"] == "eye_in_hand" and e["inserted"] for e in survey)
    assert any(e["lidar"] == "velodyne" and e["inserted"] for e in survey)


def test_mission_json_and_report(tin_can_run, tmp_path):
    m, res = tin_can_run
    res.write_json(tmp_path / "mission.json")
    doc = json.loads((tmp_path / "mission.json").read_text())
    assert set(doc) == set(JSON_KEYS)
    assert doc["success"] is True and doc["task"] == "handover" and doc["end"] == "lifted"
    write_report(res, tmp_path / "report.html", m.config)
    page = (tmp_path / "report.html").read_text()
    # Every stage has its section; the NBV ranks have a picture only when a view was ranked
    # (a grasp found on the first scan needs none).
    ranked = any(s.get("ranks") for s in res.report["scans"])
    assert page.count("<h2>") == 8  # the 3-D view, 5 stages, timing, event log
    assert page.count("<img src=\"data:image/png;base64,") == 4 + ranked
    assert page.count("Nothing to draw") == 1 - ranked
    assert "Event log" in page and "pick planning" in page
    # The summary is a table of named values with units, not a JSON dump.
    assert "<pre>" not in page
    summary = page[page.index('<table class="summary">'):page.index("</table>")]
    assert "<th>NBV scans</th>" in summary and f"{res.lift_m:.3f} m" in summary
    # The 3-D view: the last plan's grasps in Pick's order, the hand's shape, the chosen base.
    best = res.report["grasp_plans"][-1]["best"]
    assert 0 < len(best) <= 20 and set(res.report["hand"]) == set(GripperModel.sdh().type_names)
    assert "planned grasping base B0" in page and "room map W" in page


def test_report_3d_view_loads_and_draws_in_chromium(tin_can_run, tmp_path):
    from browser import assert_drew_one_3d_plot, load_page

    m, res = tin_can_run
    write_report(res, tmp_path / "report.html", m.config)
    assert_drew_one_3d_plot(load_page(tmp_path / "report.html"))


def test_same_seed_same_mission(tin_can_run):
    """Deterministic under the seed: the same states, reasons without timings and view choices
    through Clear Room and Model (asserted), and in Pick too as long as no planner time limit
    is reached (RRT-Connect's sampler and the shortcutting are seeded per plan, but its 5 s
    limit and the simplification's safety deadline depend on the machine's load, so Pick is
    not asserted here; tests/cpp/test_planning.cpp checks the same seed gives the same path)."""
    again = simulated_mission("tin_can", base_error=ERROR, seed=SUCCESSES["tin_can"]).run()
    first = tin_can_run[1]

    def trace(res):
        out = []
        for e in res.events:
            if e["kind"] == "transition" and e.get("to") == "pick":
                break
            out.append((e["kind"], e.get("to"), e.get("what"), e.get("view")))
        return out

    assert len(trace(first)) > 3 and trace(again) == trace(first)
    assert again.nbv_scans >= 1 and first.nbv_scans >= 1
