"""taskgrasp's exceptions (defined by the C++ extension so both sides raise the same types).

- ``TaskgraspError``: base of all.
- ``InvalidInputError`` (also a ``ValueError``): bad input; the message says what is accepted.
  Subclasses: ``UnknownNameError``, ``MalformedFileError``, ``ResourceLimitError``.
- ``FileIOError`` (also an ``OSError``): a file that cannot be opened, read or written.
- ``DecompositionError`` (an ``InvalidInputError``, defined here in Python: only the physics
  module raises it): an object mesh that cannot be split into convex pieces for collision.
- ``NoPlaneError`` / ``NoObjectError`` (``InvalidInputError`` s, defined here in Python: only
  raw-cloud planning raises them): a sensor cloud with no supporting plane, or only a plane.
- ``SchedulerUnreachableError`` (a ``TaskgraspError`` and a ``ConnectionError``, defined here in
  Python: only the experiments' Dask runs raise it): no Dask scheduler answered at an address.
"""

from taskgrasp._core import (  # noqa: F401
    FileIOError,
    InvalidInputError,
    MalformedFileError,
    ResourceLimitError,
    TaskgraspError,
    UnknownNameError,
)


class DecompositionError(InvalidInputError):
    """An object mesh that cannot be split into convex pieces (flat, degenerate, or CoACD found
    no solid piece); the message names the object and what was wrong."""


class NoPlaneError(InvalidInputError):
    """A raw cloud (raw_cloud.py) in which no supporting plane was found: no plane of enough
    points within the tolerance of the guessed up; the message says what was searched and how
    to give the up direction."""


class NoObjectError(InvalidInputError):
    """A raw cloud whose supporting plane holds no object: only the plane, or nothing that rests
    on it and fits an object's size; the message counts what was found."""


class SchedulerUnreachableError(TaskgraspError, ConnectionError):
    """No Dask scheduler answered at the address given (``--scheduler``) in time; the message
    names the address and the wait."""


__all__ = [
    "TaskgraspError",
    "InvalidInputError",
    "UnknownNameError",
    "MalformedFileError",
    "ResourceLimitError",
    "FileIOError",
    "DecompositionError",
    "NoPlaneError",
    "NoObjectError",
    "SchedulerUnreachableError",
]
