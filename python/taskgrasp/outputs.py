"""Writing a command's outputs all or nothing: each output is written to a temporary file in the
folder of its final path (same file system, so the rename is atomic) and every one is renamed
into place only after all of them were written; a failure removes the temporaries and leaves the
final paths as they were. An output that cannot be written is a FileIOError in one line.

    with Outputs() as out:
        cloud.write(out.stage("scan.ply"))
        draw_png(out.stage("scan.png"))
    # both exist now, or neither changed
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from taskgrasp.errors import FileIOError, InvalidInputError
from taskgrasp.files import kind_of

__all__ = ["Outputs", "check_output_path", "check_output_dir"]


def _existing_kind(p: Path) -> str | None:
    """What is at ``p`` when it is there and not a regular file (None: absent or regular)."""
    try:
        mode = p.stat().st_mode
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise FileIOError(f"output '{p}' cannot be written: {exc.strerror}") from None
    return kind_of(mode)


def check_output_dir(folder: Path, what: str = "output folder", create: bool = True) -> Path:
    """``folder`` made (with its parents) if missing; FileIOError if it is not a writable
    directory. ``create=False`` only checks that it could be: it or its nearest existing
    ancestor is a writable directory (a command checks before its work, and makes nothing)."""
    p = Path(folder)
    if p.exists() and not p.is_dir():
        raise FileIOError(f"{what} '{p}' exists and is not a directory")
    if not create:
        probe = p
        while not probe.exists():
            probe = probe.parent
        if not probe.is_dir():
            raise FileIOError(f"{what} '{p}': '{probe}' is not a directory")
        if not os.access(probe, os.W_OK | os.X_OK):
            raise FileIOError(f"{what} '{p}' cannot be created in '{probe}': permission denied")
        return p
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FileIOError(f"{what} '{p}' cannot be created: {exc.strerror}") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise FileIOError(f"{what} '{p}' is not writable: permission denied")
    return p


def check_output_path(path: str | Path, suffixes: tuple[str, ...] | None = None, create: bool = True) -> Path:
    """``path`` if a regular file may be written there (absent, or a regular file) with one of
    ``suffixes``; its folder is made unless ``create`` is False. FileIOError / InvalidInputError
    otherwise."""
    p = Path(path)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise InvalidInputError(f"output '{p}' has extension '{p.suffix}'; accepted: {', '.join(suffixes)}")
    kind = _existing_kind(p)
    if kind is not None:
        raise FileIOError(f"output '{p}' is {kind}; give a file path")
    check_output_dir(p.parent if str(p.parent) else Path("."), f"folder of output '{p}'", create)
    return p


class Outputs:
    """Stages outputs as temporaries and commits them together (see the module docstring)."""

    def __init__(self) -> None:
        self._staged: list[tuple[Path, Path]] = []

    def stage(self, path: str | Path, suffixes: tuple[str, ...] | None = None) -> Path:
        """The temporary path to write ``path``'s content to; it keeps the suffix, since writers
        choose the format by it."""
        final = check_output_path(path, suffixes)
        tmp = final.with_name(f".{final.stem}.tmp{os.getpid()}-{len(self._staged)}{final.suffix}")
        self._staged.append((tmp, final))
        return tmp

    def commit(self) -> None:
        for tmp, final in self._staged:
            if not tmp.is_file():
                raise FileIOError(f"output '{final}' was not written")
        for tmp, final in self._staged:
            try:
                os.replace(tmp, final)
            except OSError as exc:
                raise FileIOError(f"output '{final}' cannot be written: {exc.strerror}") from None
        self._staged.clear()

    def discard(self) -> None:
        for tmp, _ in self._staged:
            try:
                tmp.unlink()
            except OSError:
                pass  # never written, or already gone: nothing to clean up
        self._staged.clear()

    def __enter__(self) -> "Outputs":
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is None:
            try:
                self.commit()
            finally:
                self.discard()
        else:
            self.discard()
            if isinstance(exc, OSError) and not isinstance(exc, FileIOError):
                # A writer's raw OSError (a full disk, a vanished folder) as the typed error.
                raise FileIOError(f"writing the outputs failed: {exc.strerror or exc}") from None
