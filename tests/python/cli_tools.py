"""Helpers of the command-line tests (imported by them, not collected)."""

from __future__ import annotations

from taskgrasp.cli import main


def run_cli(capsys, *argv) -> tuple[int, str, str]:
    """``taskgrasp *argv`` in this process: (exit code, stdout, stderr)."""
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err
