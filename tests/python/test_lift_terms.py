"""The lift-terms study (taskgrasp.experiments.lift_terms): the AUC's known answers, the terms of a
constructed grasp, the summary and the Markdown on synthetic trials (no MuJoCo here)."""

from __future__ import annotations

import numpy as np
import pytest

from taskgrasp.experiments.lift_terms import TERMS, auc, markdown, summarise, terms
from taskgrasp.grasp import Grasp


def test_auc_known_answers():
    assert auc([3, 4, 5], [True, True, True]) is None          # no failed trial
    assert auc([1, 2, 3, 4], [False, False, True, True]) == 1.0  # every lifted value above
    assert auc([1, 2, 3, 4], [True, True, False, False]) == 0.0
    assert auc([1, 1, 1, 1], [True, False, True, False]) == 0.5  # ties count half
    # None and NaN values are left out, not counted as ties.
    assert auc([None, 2, float("nan"), 4, 1], [True, True, False, True, False]) == 1.0
    # Against scipy's Mann-Whitney U on random data.
    from scipy.stats import mannwhitneyu
    rng = np.random.default_rng(3)
    x = rng.integers(0, 6, 60).astype(float)
    y = rng.random(60) < 0.5
    assert auc(x, y) == pytest.approx(mannwhitneyu(x[y], x[~y]).statistic / (y.sum() * (~y).sum()))


def _grasp(roll_deg: float) -> Grasp:
    # A side grasp at (1, 0, 0.8) approaching along W x, closing axis rolled about the approach.
    c, s = np.cos(np.radians(roll_deg)), np.sin(np.radians(roll_deg))
    R = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]) @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [1.0, 0.0, 0.8]
    Tp = T.copy()
    Tp[:3, 3] -= 0.1 * R[:, 2]
    y = R[:, 1]
    return Grasp("lateral", T, Tp, 8, 1.0, 0, 0, None, True, 0.05, np.array([[1.0, -0.03, 0.8], [1.0, 0.03, 0.8]]),
                 np.array([-y, y]), (0.0, 0.0, 0.0), 0.0, 0)


def test_terms_of_a_known_grasp():
    # A column of points around the grasp centre, its centroid 5 cm behind G along the approach.
    pts = np.array([[1.05, dy, 0.72 + dz] for dy in (-0.03, 0.0, 0.03) for dz in np.linspace(0.01, 0.16, 16)])
    plane = np.array([0.0, 0.0, 1.0, -0.72])
    t = terms(_grasp(30.0), pts, plane, 3, 0.033)
    assert t["tilt_deg"] == pytest.approx(30.0, abs=1e-9) and t["pinch"] and t["rank"] == 3
    assert terms(_grasp(0.0), pts, plane, 0, 0.033)["tilt_deg"] == pytest.approx(0.0, abs=1e-9)
    # Torque arm: the centroid (1.05, 0, 0.805) lies 5 cm ahead and 5 mm above G; at roll 0 the
    # closing axis is W y, so the distance from it is hypot(0.05, 0.005).
    assert terms(_grasp(0.0), pts, plane, 0, 0.033)["torque_arm_m"] == pytest.approx(np.hypot(0.05, 0.005), abs=1e-9)
    # Contact normals along the closing axis: no angle to it.
    assert t["normal_angle_deg"] == pytest.approx(0.0, abs=1e-6)
    assert t["closure"] == 1.0 and t["epsilon"] == 0.05


def test_summary_and_markdown_on_synthetic_trials():
    rows = []
    for k in range(20):
        tilt = 0.0 if k < 10 else 30.0
        rows.append({"type": "lateral" if k % 2 else "fingertip", "pinch": True, "tilt_deg": tilt, "rank": k,
                     "success": tilt == 0.0 or k == 19, "failure": None if (tilt == 0.0 or k == 19) else "slipped",
                     **{t: float(k) for t in TERMS if t not in ("tilt_deg", "rank")}})
    rows.append({"type": "power", "pinch": False, "tilt_deg": 30.0, "rank": 0, "success": True, "failure": None,
                 **{t: 1.0 for t in TERMS if t not in ("tilt_deg", "rank")}})
    s = summarise(rows)
    assert s["trials"] == 21 and s["lifted"] == 12 and s["failures"] == {"slipped": 9}
    assert s["auc_all"]["tilt_deg"] < 0.2  # level ones lift
    pinch = {tuple(b["bin_deg"]): (b["lifted"], b["trials"]) for b in s["by_tilt"]["pinch"]}
    assert pinch[(0.0, 5.0)] == (10, 10) and pinch[(25.0, 35.0)] == (1, 10)
    other = {tuple(b["bin_deg"]): (b["lifted"], b["trials"]) for b in s["by_tilt"]["other"]}
    assert other[(25.0, 35.0)] == (1, 1)
    md = markdown({"seeds": [0], "top": 6, "objects": ["box"], "rows": rows, "summary": s})
    assert "| 0 - 5 | 10 / 10 | 0 / 0 |" in md and "| 25 - 35 | 1 / 10 | 1 / 1 |" in md


def test_a_bad_top_is_a_typed_error(tmp_path):
    from taskgrasp.errors import InvalidInputError
    from taskgrasp.experiments.lift_terms import main
    with pytest.raises(InvalidInputError, match="--top"):
        main(["--out", str(tmp_path), "--top", "0"])
