"""What every experiment shares: its command line's output folder, where its results go (one
JSON, one Markdown table, one PNG in that folder), and how its command reports an error."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Callable

from taskgrasp.errors import TaskgraspError
from taskgrasp.viz import pyplot

__all__ = ["experiment_parser", "save_figure", "write_results", "run_main"]


def experiment_parser(doc: str | None) -> argparse.ArgumentParser:
    """The experiment's command line: described by its module docstring's first line, with the
    ``--out`` folder every experiment writes to."""
    parser = argparse.ArgumentParser(description=(doc or "").split("\n")[0])
    parser.add_argument("--out", type=Path, required=True, help="output folder (JSON, Markdown, PNG)")
    return parser


def save_figure(fig: Any, path: Path, title: str | None = None) -> None:
    """Titles, lays out, writes (PNG at ``path``) and closes an experiment's figure."""
    if title is not None:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path)
    pyplot().close(fig)


def write_results(out: Path, result: dict[str, Any], json_name: str, markdown: Callable[[dict], str],
                  md_name: str, plot: Callable[[dict, Path], None], png_name: str) -> None:
    """Creates ``out`` and writes ``result`` as JSON, its Markdown table and its plot there."""
    out.mkdir(parents=True, exist_ok=True)
    (out / json_name).write_text(json.dumps(result, indent=1))
    (out / md_name).write_text(markdown(result))
    plot(result, out / png_name)
    print(f"wrote {out}/{json_name}, {md_name}, {png_name}")


def run_main(main: Callable[[list[str] | None], None], argv: list[str] | None = None) -> None:
    """Runs an experiment's ``main`` as a command: a taskgrasp error (bad input, a scheduler that
    does not answer) is one line on stderr and exit status 2, as for the ``taskgrasp`` command."""
    try:
        main(argv)
    except TaskgraspError as exc:
        prog = getattr(sys.modules.get("__main__"), "__spec__", None)
        name = prog.name if prog is not None else "experiment"
        print(f"{name}: error: {exc}", file=sys.stderr)
        sys.exit(2)
