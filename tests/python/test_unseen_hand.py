"""The unseen-space study (taskgrasp.experiments.unseen_hand): its summary and Markdown on
synthetic trials with known tallies, one model recomputed against the trials it must match, and
its command's bad input (no MuJoCo here)."""

from __future__ import annotations

import json

import pytest

from taskgrasp.errors import InvalidInputError
from taskgrasp.experiments import unseen_hand
from taskgrasp.experiments.lift_terms import study_planner
from taskgrasp.experiments.unseen_hand import markdown, model_counts, summarise


def _row(unknown: int, points: int, success: bool, failure: str | None = None, rank: int = 1) -> dict:
    return {"object": "box", "seed": 0, "rank": rank, "type": "lateral", "hand_unknown": unknown,
            "hand_points": points, "success": success, "failure": None if success else failure}


def test_summary_tallies_bins_and_the_newly_blocked():
    rows = [_row(0, 0, True), _row(0, 5, False, "collided"), _row(2, 0, True), _row(3, 0, False, "slipped", rank=0),
            _row(4, 9, False, "knocked_over"), _row(12, 1, True)]
    s = summarise(rows, max_points=2)
    by_bin = {tuple(b["bin"]): (b["trials"], b["lifted"], b["collided"]) for b in s["bins"]}
    assert by_bin[(0, 1)] == (2, 1, 1) and by_bin[(1, 3)] == (1, 1, 0) and by_bin[(3, 5)] == (2, 0, 1)
    assert by_bin[(9, 10**9)] == (1, 1, 0) and by_bin[(5, 9)] == (0, 0, 0)
    assert sum(b["trials"] for b in s["bins"]) == len(rows)
    # More than 2 unseen cells: 3, 4, 12; more than 2 model points: 5, 9; newly: 3 and 12 (points <= 2).
    assert (s["blocked_by_unseen"]["trials"], s["blocked_by_points"]["trials"]) == (3, 2)
    assert (s["newly_blocked"]["trials"], s["newly_blocked"]["lifted"], s["top_grasps_newly_blocked"]) == (2, 1, 1)
    text = markdown({"rows": rows, "summary": s})
    assert "| 3 - 4 | 2 | 0 | 1 |" in text and "| >= 9 | 1 | 1 | 0 |" in text


def test_a_model_recomputed_matches_its_trials_or_says_it_does_not():
    """The tin can's model at seed 0, planned as lift_terms plans it: its grasp of rank 0
    carries its correlation; a trial row with another correlation is refused."""
    from taskgrasp.experiments.grasp_trials import partial_model
    import taskgrasp as tg
    cloud = partial_model(tg.Scene.preset("tin_can"), seed=0)
    plan = study_planner().plan(cloud, table="auto", task=None)
    assert plan.grasps
    g = plan.grasps[0]
    trial = {"object": "tin_can", "seed": 0, "rank": 0, "correlation": g.correlation, "success": True, "failure": None}
    (row,) = model_counts("tin_can", 0, [trial])
    assert row["hand_points"] == g.hand_points and row["hand_unknown"] >= 0 and row["unseen_cells"] > 0
    with pytest.raises(InvalidInputError, match="not the one"):
        model_counts("tin_can", 0, [dict(trial, correlation=g.correlation + 1.0)])


def test_the_command_refuses_a_missing_or_foreign_trials_file(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        unseen_hand.run_main(unseen_hand.main, ["--out", str(tmp_path / "o"), "--trials", str(tmp_path / "none.json")])
    assert e.value.code == 2 and "cannot read" in capsys.readouterr().err
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"cells": {}}))
    with pytest.raises(SystemExit) as e:
        unseen_hand.run_main(unseen_hand.main, ["--out", str(tmp_path / "o"), "--trials", str(other)])
    assert e.value.code == 2 and "not a lift_terms result" in capsys.readouterr().err
