"""Issue 21: a bounded run of the coverage-guided fuzzer of the PLY / PCD readers
(tests/fuzz/fuzz_cloud_reader.py, atheris) from the seed corpus; ``make fuzz`` runs it for ten
minutes. A finding (an untyped exception, a crash, an allocation past the bound) fails here with
the input that caused it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("atheris")

ROOT = Path(__file__).resolve().parents[2]


def test_cloud_reader_fuzzing_finds_nothing(tmp_path):
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    cmd = [sys.executable, str(ROOT / "tests/fuzz/fuzz_cloud_reader.py"), str(corpus),
           str(ROOT / "tests/fuzz/corpus/cloud"), "-runs=40000", "-seed=1", "-keep_seed=1",
           "-rss_limit_mb=4096", "-timeout=20", f"-artifact_prefix={tmp_path}/"]
    # The timeout guards a hang of the whole run; it is not a measurement.
    env = {**os.environ, "TASKGRASP_FUZZ_DIR": str(tmp_path)}
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=tmp_path, env=env)
    findings = [p.name for p in tmp_path.iterdir() if p.name.startswith(("crash-", "oom-", "timeout-", "leak-"))]
    assert out.returncode == 0 and not findings, (findings, out.stderr[-3000:])
    assert "Done 40000 runs" in out.stderr
