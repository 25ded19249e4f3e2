"""The tables 4.4 / 4.5 experiment (taskgrasp.experiments.missions): its summary and Markdown."""

from __future__ import annotations


def test_mission_table_summary_and_markdown():
    from taskgrasp.experiments.missions import markdown, summarise

    def run(seed, ok, plan, cr=None):
        r = {"success": ok, "lift_m": 0.1 if ok else 0.0, "grasp_type": "lateral" if ok else None,
             "task": "handover", "nbv_scans": 2, "final_pose_reselected": False, "total_run_s": 600.0,
             "motion_execution_s": 590.0, "base_planning_s": 0.1, "nbv_planning_s": 0.3, "pick_planning_s": 1.0,
             "l2_error_compensated_cm": 10.0 if ok else None, "collisions": 0, "seed": seed,
             "reason": "object lifted" if ok else "the lateral grasp did not lift the object (slipped)",
             "pick_attempts": 1, "planning_s": plan, "grasp_planning_s": 0.1, "other_compute_s": 1.0, "wall_s": 9.0}
        if cr is not None:
            r["clear_room_planning_s"] = cr
        return r

    new = [run(0, True, 1.0, 2.0), run(1, True, 3.0, 4.0), run(2, False, 5.0, 6.0)]
    s = summarise(new)
    assert s["successes"] == 2 and s["missions"] == 3
    assert s["planning_s_all"] == {"mean": 3.0, "min": 1.0, "max": 5.0}
    assert s["clear_room_planning_s_all"] == {"mean": 4.0, "min": 2.0, "max": 6.0}
    assert s["failures"] == {"the lateral grasp did not lift the object (slipped)": 1}
    old = summarise([run(0, True, 1.0)])  # a table from before the survey: no Clear Room column
    assert old["clear_room_planning_s_all"] is None
    result = {"seeds": 3, "first_seed": 0, "base_error": [0.15, 5.0], "config": None, "elapsed_s": 30.0,
              "rows": [{"table": "4.4", "scene": "tin_can", "types": "default", "summary": s, "runs": new},
                       {"table": "4.4", "scene": "box", "types": "default", "summary": old, "runs": []}]}
    md = markdown(result).splitlines()
    row = next(line for line in md if line.startswith("| 4.4 | tin_can"))
    assert "| 2/3 |" in row and "| 3.00 (1.00 - 5.00) | 4.00 (2.00 - 6.00) |" in row
    assert row.endswith("| - |")  # these runs have no drive-contact count
    touched = summarise([dict(r, drive_contacts=k) for r, k in zip(new, (0, 2, 1))])
    assert touched["drive_contact_missions"] == 2
    assert "| 1.00 (1.00 - 1.00) | - |" in next(line for line in md if line.startswith("| 4.4 | box"))


def _table(first, seeds, oks, base_error=(0.15, 5.0), scene="tin_can"):
    from taskgrasp.experiments.missions import summarise

    runs = [{"success": ok, "lift_m": 0.1 if ok else 0.0, "grasp_type": "lateral" if ok else None,
             "task": "handover", "nbv_scans": 2, "final_pose_reselected": False, "total_run_s": 600.0,
             "motion_execution_s": 590.0, "base_planning_s": 0.1, "nbv_planning_s": 0.3, "pick_planning_s": 1.0,
             "l2_error_compensated_cm": 10.0 if ok else None, "collisions": 0, "seed": first + i,
             "reason": "object lifted" if ok else "the lateral grasp did not lift the object (slipped)",
             "pick_attempts": 1, "planning_s": 1.0 + i, "grasp_planning_s": 0.1, "other_compute_s": 1.0,
             "wall_s": 9.0} for i, ok in enumerate(oks)]
    return {"seeds": seeds, "first_seed": first, "base_error": list(base_error), "config": None, "elapsed_s": 10.0,
            "rows": [{"table": "4.4", "scene": scene, "types": "default", "summary": summarise(runs), "runs": runs}]}


def test_merged_halves_are_one_table_of_all_their_seeds():
    from taskgrasp.experiments.missions import merge

    m = merge([_table(2, 2, [True, True]), _table(0, 2, [True, False])])  # in any order
    assert m["seeds"] == 4 and m["first_seed"] == 0 and m["elapsed_s"] == 20.0
    row = m["rows"][0]
    assert [r["seed"] for r in row["runs"]] == [0, 1, 2, 3]
    assert row["summary"]["successes"] == 3 and row["summary"]["missions"] == 4


def test_merge_refuses_tables_that_do_not_fit_together():
    import pytest

    from taskgrasp.errors import InvalidInputError
    from taskgrasp.experiments.missions import merge

    for parts in ([_table(0, 2, [True, True])],  # one table
                  [_table(0, 2, [True, True]), _table(3, 2, [True, True])],  # a gap in the seeds
                  [_table(0, 2, [True, True]), _table(2, 2, [True, True], base_error=(0.1, 5.0))],
                  [_table(0, 2, [True, True]), _table(2, 2, [True, True], scene="box")]):
        with pytest.raises(InvalidInputError):
            merge(parts)


def test_failure_kinds_and_the_plot(tmp_path):
    from taskgrasp.experiments.missions import failure_kind, plot

    def failed(reason, collisions=0):
        return {"success": False, "reason": reason, "collisions": collisions}

    assert failure_kind(failed("the lateral grasp did not lift the object (slipped)")) == "slipped"
    assert failure_kind(failed("the power grasp did not lift the object (knocked_over)")) == "knocked_over"
    assert failure_kind(failed("no usable grasp and the view budget is spent")) == "no grasp"
    assert failure_kind(failed("6 Pick attempts failed")) == "Pick attempts spent"
    assert failure_kind(failed("the base touched table while driving", collisions=1)) == "collision"
    assert failure_kind(failed("the hand disturbed the scene (pushed) on the lateral grasp", 1)) == "collision"
    assert failure_kind(failed("table 2.1 keeps the Velodyne off")) == "other"
    path = tmp_path / "t.png"
    plot(_table(0, 3, [True, False, True]), path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_first_attempt_successes_are_counted_and_shown():
    """A success with one Pick attempt counts as a first-attempt success, one with three does
    not; a failure never does. The Markdown row shows both beside the successes."""
    from taskgrasp.experiments.missions import markdown, summarise

    t = _table(0, 3, [True, True, False])
    runs = t["rows"][0]["runs"]
    runs[1]["pick_attempts"] = 3
    runs[2]["pick_attempts"] = 1  # failed on its one attempt: not a first-attempt success
    s = summarise(runs)
    assert s["first_attempt"] == 1 and s["pick_attempts"] == {"mean": 2.0, "min": 1.0, "max": 3.0}
    t["rows"][0]["summary"] = s
    row = next(line for line in markdown(t).splitlines() if line.startswith("| 4.4 | tin_can"))
    assert "| 2/3 | 1 | - | 2.0 (1.0 - 3.0) |" in row  # first lift: not recorded in these runs


def test_library_rows_with_the_thesis_rows_cover_the_whole_library_once():
    from taskgrasp.experiments.missions import ROWS, library_rows
    from taskgrasp.sim import library_object_names

    default = [scene for _, scene, types in ROWS if types is None] + [scene for _, scene, _ in library_rows()]
    assert sorted(default) == sorted(library_object_names()) and len(default) == 19
    assert all(table == "library" and types is None for table, _, types in library_rows())


def test_the_failed_pick_attempts_are_read_from_the_events_in_order_as_classes():
    from taskgrasp.experiments.missions import lifts_tried, markdown, pick_failures, summarise
    from taskgrasp.mission import PickFailure

    def t(frm, to, reason, **data):
        return {"kind": "transition", "from": frm, "to": to, "reason": reason, **data}

    events = [t("model", "pick", "12 usable grasps: modelling paused"),
              t("pick", "navigation", "base goal (0.29, -0.01) m from pick"),  # a drive, not a failure
              t("navigation", "pick", "navigation ended: arrived"),
              t("pick", "model", "Pick disabled: the lateral grasp did not lift the object (slipped); ...",
                failure="not_lifted", grip="slipped"),
              {"kind": "event", "what": "grasps planned"},
              t("pick", "model", "Pick disabled: no ranked base pose ...", failure="no_ranked_base", grip=None),
              t("pick", "model", "Pick disabled: laser servoing failed: ...", failure="laser_servoing", grip=None),
              t("pick", "end", "mission failed: the hand disturbed the scene (collided) on the power grasp",
                failure="collision", grip="collided"),
              t("pick", "end", "object lifted")]  # the lift itself is no failure
    assert pick_failures(events) == ["not_lifted (slipped)", "no_ranked_base", "laser_servoing", "collision (collided)"]
    assert all(PickFailure(f.split(" ")[0]) for f in pick_failures(events))
    # A table written before the classes were enums (their words) still counts its lifts.
    assert lifts_tried({"success": True, "pick_failures": ["did not lift (slipped)", "laser servoing failed"]}) == 2
    t0 = _table(0, 3, [True, True, False])
    runs = t0["rows"][0]["runs"]
    for r, fails in zip(runs, ([], ["not_lifted (slipped)"], ["laser_servoing", "not_lifted (missed)"])):
        r["pick_failures"] = fails
    s = summarise(runs)
    assert s["first_failures"] == {"not_lifted (slipped)": 1, "laser_servoing": 1}
    t0["rows"][0]["summary"] = s
    row = next(line for line in markdown(t0).splitlines() if line.startswith("| 4.4 | tin_can"))
    assert "| not_lifted (slipped) (1); laser_servoing (1) |" in row
    # Lifted by the first grasp closed: run 0 (no failure) and run 1 (its failed attempt was a
    # lift) count once each as Pick attempts go; as lifts, only run 0 (run 1 tried two).
    runs[0]["pick_attempts"], runs[1]["pick_attempts"] = 1, 2
    assert lifts_tried(runs[0]) == 1 and lifts_tried(runs[1]) == 2 and lifts_tried(runs[2]) == 1
    runs[1]["pick_failures"] = ["no_ranked_base"]
    s = summarise(runs)
    assert lifts_tried(runs[1]) == 1 and s["first_attempt"] == 1 and s["first_lift"] == 2
    t0["rows"][0]["summary"] = s
    row = next(line for line in markdown(t0).splitlines() if line.startswith("| 4.4 | tin_can"))
    assert "| 2/3 | 1 | 2 |" in row
    del runs[0]["pick_failures"]  # a table from before: not recorded
    assert summarise(runs)["first_failures"] is None and summarise(runs)["first_lift"] is None
    assert lifts_tried(runs[0]) is None
