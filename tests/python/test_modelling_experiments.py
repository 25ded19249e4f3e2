"""The issue-4 experiments (table 3.1, NBV selectors) on a tiny budget: the per-cell summaries
agree with their runs, and the outputs are written."""

import json

import numpy as np

from taskgrasp.experiments import nbv_selectors, registration_overlap


def test_table_3_1_summaries_follow_their_runs(tmp_path):
    result = registration_overlap.run("box", seeds=2, scans=3, pose_error=(0.05, 2.0), omegas=(0.4,),
                                      methods=("gicp6p",))
    cell = result["cells"]["0.4"]["gicp6p"]
    runs, s = cell["runs"], cell["summary"]
    assert s["runs"] == 2 and all(r["scans"] <= 3 for r in runs)
    assert result["range_sigma_m"] == 0.01  # the simulator's Hokuyo noise, recorded
    assert s["registrations"] == sum(len(r["ts_cm"]) for r in runs)
    assert np.isclose(s["mean_ts_cm"], np.mean([np.mean(r["ts_cm"]) for r in runs if r["ts_cm"]]))
    assert s["failure_rate"] == np.mean([bool(r["failed_scans"]) for r in runs])
    # A failure is a TS over 5 cm (or a registration that did not converge).
    for r in runs:
        for scan, ts in zip(range(2, 2 + len(r["ts_cm"])), r["ts_cm"]):
            if ts > 5.0:
                assert scan in r["failed_scans"]
    md = registration_overlap.markdown(result)
    assert "| 0.4 | gicp6p |" in md and "1.88" in md  # the thesis's TS for GICP_6P at 0.4
    registration_overlap.main(["--out", str(tmp_path), "--scene", "box", "--seeds", "1", "--scans", "2",
                               "--omegas", "0.5"])
    assert json.loads((tmp_path / "table_3_1.json").read_text())["cells"]["0.5"]
    assert (tmp_path / "table_3_1.png").read_bytes()[:4] == b"\x89PNG"


def test_nbv_selector_summaries_follow_their_runs(tmp_path):
    result = nbv_selectors.run(("box",), seeds=2, max_views=3, omega=None, registration="none",
                               pose_error=(0.0, 0.0))
    for sel in nbv_selectors.SELECTORS:
        cell = result["cells"]["box"][sel]
        runs, s = cell["runs"], cell["summary"]
        reached = [r["views_to_90"] for r in runs if r["views_to_90"] is not None]
        assert s["views_to_90"]["reached"] == len(reached)
        for r in runs:
            cov = r["coverage"]
            first = next((i + 1 for i, c in enumerate(cov) if c >= 0.9), None)
            assert r["views_to_90"] == first and len(cov) == r["views"] <= 3
    nbv_selectors.main(["--out", str(tmp_path), "--objects", "box", "--seeds", "1", "--max-views", "2"])
    assert "| box | cr |" in (tmp_path / "nbv_selectors.md").read_text()


def test_table_3_1_localised_and_with_a_config_file(tmp_path):
    """--localise and --config reach the loop and the result says which: localised at every
    view (the default object prior), the box's registrations stay under the 5 cm failure line of
    a 15 cm / 5 deg error; with the prior off (a config file) the result records it."""
    registration_overlap.main(["--out", str(tmp_path), "--scene", "box", "--seeds", "1", "--scans", "3",
                               "--omegas", "0.5", "--pose-error", "0.15,5", "--localise"])
    result = json.loads((tmp_path / "table_3_1.json").read_text())
    assert result["localise"] is True and result["object_prior"] is True and result["config"] is None
    assert "localised against W" in (tmp_path / "table_3_1.md").read_text()
    for method in ("gicp3p", "gicp6p"):
        run = result["cells"]["0.5"][method]["runs"][0]
        assert run["ts_cm"] and max(run["ts_cm"]) < 5.0 and not run["failed_scans"]
    cfg = tmp_path / "noprior.yaml"
    cfg.write_text("localisation:\n  object_prior: false\n")
    off = registration_overlap.run("box", seeds=1, scans=2, pose_error=(0.05, 2.0), omegas=(0.4,),
                                   methods=("gicp6p",), localise=True, config_path=str(cfg))
    assert off["object_prior"] is False and off["config"] == str(cfg)
    assert "`localisation.object_prior` off" in registration_overlap.markdown(off)


def test_table_3_1_refuses_a_missing_config_file(tmp_path, capsys):
    import pytest
    with pytest.raises(SystemExit) as e:
        registration_overlap.run_main(registration_overlap.main, [
            "--out", str(tmp_path), "--scene", "box", "--seeds", "1", "--scans", "2", "--omegas", "0.5",
            "--config", str(tmp_path / "none.yaml")])
    assert e.value.code == 2 and "none.yaml" in capsys.readouterr().err
