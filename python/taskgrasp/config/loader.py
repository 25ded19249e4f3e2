"""Reading the YAML files of the configuration: the packaged defaults.yaml and a user's overlay."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from taskgrasp.files import load_yaml

__all__ = ["raw_defaults", "read_yaml"]


def raw_defaults() -> dict[str, Any]:
    """The parsed ``defaults.yaml`` as a plain nested dict (a fresh copy)."""
    text = resources.files("taskgrasp.config").joinpath("defaults.yaml").read_text(encoding="utf-8")
    return yaml.safe_load(text)


def read_yaml(path: str | Path) -> Any:
    """A user's YAML file, or FileIOError / MalformedFileError that say what is wrong
    (taskgrasp.files: safe_load, UTF-8, nesting and size bounded)."""
    return load_yaml(path, "config")
