"""Reading the grasps.json that ``taskgrasp plan`` writes (``{"grasps": [{...}, ...]}``, or a
bare list of grasp entries), for the commands that act on planned grasps (reach, trial)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from taskgrasp.errors import FileIOError, InvalidInputError, MalformedFileError

__all__ = ["load_grasps"]


def load_grasps(path: str | Path, allow_empty: bool = True) -> list[dict[str, Any]]:
    """The grasp entries of ``path``. Raises FileIOError (no such file), MalformedFileError (not
    JSON, or not a list of grasp objects) and, unless ``allow_empty``, InvalidInputError for an
    empty list."""
    p = Path(path)
    if not p.is_file():
        raise FileIOError(f"grasps file '{p}': no such file")
    try:
        doc = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise MalformedFileError(f"grasps file '{p}' is not JSON: {exc}") from exc
    grasps = doc.get("grasps") if isinstance(doc, dict) else doc
    if not isinstance(grasps, list) or not all(isinstance(g, dict) for g in grasps):
        raise MalformedFileError(f"grasps file '{p}' must hold a list 'grasps' of grasp objects "
                                 "(the output of taskgrasp plan)")
    if not grasps and not allow_empty:
        raise InvalidInputError(f"grasps file '{p}': the grasp list is empty")
    return grasps
