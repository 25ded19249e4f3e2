"""taskgrasp's exceptions (defined by the C++ extension so both sides raise the same types).

- ``TaskgraspError``: base of all.
- ``InvalidInputError`` (also a ``ValueError``): bad input; the message says what is accepted.
  Subclasses: ``UnknownNameError``, ``MalformedFileError``, ``ResourceLimitError``.
- ``FileIOError`` (also an ``OSError``): a file that cannot be opened, read or written.
"""

from taskgrasp._core import (  # noqa: F401
    FileIOError,
    InvalidInputError,
    MalformedFileError,
    ResourceLimitError,
    TaskgraspError,
    UnknownNameError,
)

__all__ = [
    "TaskgraspError",
    "InvalidInputError",
    "UnknownNameError",
    "MalformedFileError",
    "ResourceLimitError",
    "FileIOError",
]
