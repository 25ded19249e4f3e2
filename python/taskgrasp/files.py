"""Reading the user's files at the boundary: one place that says what a path is when it is not a
readable regular file (missing, a dangling link, a symbolic-link loop, a directory, a FIFO, a
device, a socket, not readable), bounds the bytes read, decodes UTF-8 with a clear error, and
parses YAML (safely: no tags that build Python objects) and JSON with a bound on nesting and on
the number of values, so that a hostile file costs bounded time and memory.

Every error is FileIOError (the file cannot be read) or MalformedFileError / ResourceLimitError
(it was read, its content is refused), in one line that names ``what`` and the path."""

from __future__ import annotations

import errno
import json
import os
import stat
from pathlib import Path
from typing import Any, Callable

import yaml

from taskgrasp.errors import FileIOError, InvalidInputError, MalformedFileError, ResourceLimitError

__all__ = ["MAX_TEXT_BYTES", "MAX_DEPTH", "MAX_VALUES", "kind_of", "check_readable", "read_text", "load_yaml",
           "load_json", "check_tree"]

#: A scene, gripper, config or grasps file larger than this is not one the package wrote or a
#: person typed (the largest grasps.json of the thesis's experiments is about 1 MiB).
MAX_TEXT_BYTES = 64 * 1024 * 1024
#: Nesting deeper than this is no schema of the package (the deepest, a config overlay, is 5).
MAX_DEPTH = 32
#: Values (scalars and containers) in one parsed file, counted through YAML aliases as often as
#: they are used, so that an alias bomb (a few lines that expand to billions) is refused.
MAX_VALUES = 5_000_000


def kind_of(mode: int) -> str | None:
    """What a non-regular file is, in words (None for a regular file)."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def check_readable(path: str | Path, what: str) -> Path:
    """``path`` if it is a regular file this process may read; else FileIOError saying what it
    is. Opening is left to the caller (a FIFO must never be opened: that would block)."""
    if not isinstance(path, (str, os.PathLike)) or not str(path):
        raise InvalidInputError(f"{what}: expected the path of a file, got {path!r}")
    p = Path(path)
    try:
        st = p.stat()
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise FileIOError(f"{what} '{p}': a symbolic-link loop") from None
        if exc.errno == errno.ENOENT and p.is_symlink():
            raise FileIOError(f"{what} '{p}': a symbolic link to a missing file ({os.readlink(p)})") from None
        if exc.errno == errno.ENOENT:
            raise FileIOError(f"{what} '{p}': no such file") from None
        if exc.errno == errno.ENOTDIR:
            raise FileIOError(f"{what} '{p}': a part of the path is not a directory") from None
        raise FileIOError(f"{what} '{p}' cannot be read: {exc.strerror}") from None
    kind = kind_of(st.st_mode)
    if kind is not None:
        raise FileIOError(f"{what} '{p}' is {kind}, not a regular file")
    if not os.access(p, os.R_OK):
        raise FileIOError(f"{what} '{p}' cannot be read: permission denied")
    return p


def read_text(path: str | Path, what: str, max_bytes: int = MAX_TEXT_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``max_bytes``."""
    p = check_readable(path, what)
    try:
        with open(p, "rb") as f:
            data = f.read(max_bytes + 1)
    except OSError as exc:
        raise FileIOError(f"{what} '{p}' cannot be read: {exc.strerror}") from None
    if len(data) > max_bytes:
        raise ResourceLimitError(f"{what} '{p}' is larger than {max_bytes // 2**20} MiB; no file of this kind is")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise MalformedFileError(f"{what} '{p}' is not UTF-8 text: byte 0x{data[exc.start]:02x} at offset "
                                 f"{exc.start} ({exc.reason})") from None


def check_tree(doc: Any, where: str, max_depth: int = MAX_DEPTH, max_values: int = MAX_VALUES,
               note: str = "") -> Any:
    """``doc`` if it nests at most ``max_depth`` deep and holds at most ``max_values`` values
    (iteratively: a deep document cannot exhaust the stack here)."""
    stack = [(doc, 1)]
    seen = 0
    while stack:
        node, depth = stack.pop()
        seen += 1
        if seen > max_values:
            raise ResourceLimitError(f"{where} holds more than {max_values} values{note}")
        if isinstance(node, (dict, list, tuple)):
            if depth > max_depth:
                raise MalformedFileError(f"{where} is nested deeper than {max_depth} levels; no schema of "
                                         "taskgrasp is")
            children = node.values() if isinstance(node, dict) else node
            if isinstance(node, dict):
                stack.extend((k, depth + 1) for k in node)
            stack.extend((c, depth + 1) for c in children)
    return doc


def _first_line(exc: Exception) -> str:
    """A parser's message in one line: its problem and where (PyYAML's are several lines)."""
    problem = getattr(exc, "problem", None)
    mark = getattr(exc, "problem_mark", None)
    if problem and mark is not None:
        return f"{problem} at line {mark.line + 1}, column {mark.column + 1}"
    return " ".join(str(exc).split())


def _parse(path: str | Path, what: str, parse: Callable[[str], Any], error: type, language: str,
           where_in: Callable[[Exception], str]) -> Any:
    """``parse`` of the file's text; its ``error`` (one line, with ``where_in``'s position) and
    a RecursionError (nesting beyond the parser's stack) as MalformedFileError."""
    text = read_text(path, what)
    where = f"{what} '{path}'"
    try:
        doc = parse(text)
    except RecursionError:
        raise MalformedFileError(f"{where} is nested deeper than {MAX_DEPTH} levels; no schema of taskgrasp is") from None
    except error as exc:
        raise MalformedFileError(f"{where} is not {language}: {where_in(exc)}") from None
    return check_tree(doc, where, note=" (YAML aliases count each use)" if language == "valid YAML" else "")


class _UniqueKeyLoader(yaml.SafeLoader):
    """yaml.SafeLoader (plain data only) that refuses a key given twice in one mapping: PyYAML
    keeps the last silently, so a typo'd overlay would drop the first value unseen."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        self.flatten_mapping(node)  # YAML merge keys (<<) first, as SafeLoader does
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if isinstance(key, (str, int, float, bool)) and key in seen:
                raise yaml.constructor.ConstructorError(None, None, f"the key {key!r} is given twice",
                                                        key_node.start_mark)
            if isinstance(key, (str, int, float, bool)):
                seen.add(key)
        return super().construct_mapping(node, deep=deep)


def load_yaml(path: str | Path, what: str) -> Any:
    """A YAML file parsed safely (plain data only; a key given twice refused), nesting and size
    bounded."""
    return _parse(path, what, lambda text: yaml.load(text, Loader=_UniqueKeyLoader), yaml.YAMLError, "valid YAML",
                  _first_line)


def load_json(path: str | Path, what: str) -> Any:
    """A JSON file, nesting and size bounded (NaN and Infinity are parsed; callers check values)."""
    return _parse(path, what, json.loads, json.JSONDecodeError, "JSON",
                  lambda e: f"{e.msg} at line {e.lineno}, column {e.colno}")
