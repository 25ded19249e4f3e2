"""The short-object type study (taskgrasp.experiments.short_types): its tallies and Markdown on
synthetic trials with known counts, and its refusals of bad input."""

from __future__ import annotations

import pytest

from taskgrasp.experiments import short_types
from taskgrasp.experiments.short_types import TYPES, markdown, summarise


def _row(obj, seed, t, rank, ok, failure=None, height=0.05):
    return {"object": obj, "seed": seed, "type": t, "rank": rank, "success": ok, "failure": None if ok else failure,
            "height": height, "planned": 3}


def test_tallies_per_object_and_type_and_the_markdown():
    rows = [_row("a", 0, "fingertip", 0, True), _row("a", 0, "fingertip", 1, False, "slipped"),
            _row("a", 0, "two_finger", 0, False, "missed"), _row("b", 0, "two_finger", 0, True, height=0.04),
            {"object": "c", "seed": 0, "type": None, "rank": None, "success": False, "failure": "no grasp",
             "height": None, "planned": 0}]
    s = summarise(rows, ["a", "b", "c"])
    assert s["per_object"]["a"]["fingertip"] == {"trials": 2, "lifted": 1, "failures": {"slipped": 1}}
    assert s["per_type"]["two_finger"] == {"trials": 2, "lifted": 1, "failures": {"missed": 1}}
    assert s["per_type"]["lateral"]["trials"] == 0 and s["per_object"]["c"]["power"]["trials"] == 0
    assert s["heights"]["b"] == [0.04] and s["heights"]["c"] == [None]  # a model without grasps counts
    md = markdown({"objects": ["a", "b", "c"], "seeds": [0], "top": 2, "pose_error": [0.005, 2.0], "summary": s})
    assert "| a | 5.0 | - | - | 1/2 | 0/1 |" in md and "| c | - | - | - | - | - |" in md
    assert "**1/2**" in md and "two_finger missed 1" in md
    assert len(TYPES) == 4


def test_bad_arguments_are_refused(tmp_path):
    with pytest.raises(SystemExit):
        short_types.main(["--out", str(tmp_path), "--top", "0"])
    with pytest.raises(SystemExit) as e:
        short_types.run_main(short_types.main, ["--out", str(tmp_path), "--objects", "teapot"])
    assert e.value.code == 2
