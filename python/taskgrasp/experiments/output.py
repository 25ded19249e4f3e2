"""Where an experiment's results go: one JSON, one Markdown table, one PNG in its output folder."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable


def write_results(out: Path, result: dict[str, Any], json_name: str, markdown: Callable[[dict], str],
                  md_name: str, plot: Callable[[dict, Path], None], png_name: str) -> None:
    """Creates ``out`` and writes ``result`` as JSON, its Markdown table and its plot there."""
    out.mkdir(parents=True, exist_ok=True)
    (out / json_name).write_text(json.dumps(result, indent=1))
    (out / md_name).write_text(markdown(result))
    plot(result, out / png_name)
    print(f"wrote {out}/{json_name}, {md_name}, {png_name}")
