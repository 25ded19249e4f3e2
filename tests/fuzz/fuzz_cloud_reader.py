"""Coverage-guided fuzzing (atheris, libFuzzer) of the C++ PLY / PCD readers through the
bindings: every input is written to a file with a .ply suffix when it starts with "ply", else
.pcd, and read with ``taskgrasp.PointCloud.read``. The contract: a cloud, or a typed
``TaskgraspError``; anything else (another exception, a crash, a leak past the memory bound, a
hang) is a finding that libFuzzer saves as ``crash-*`` / ``oom-*`` / ``timeout-*``.

    python tests/fuzz/fuzz_cloud_reader.py NEW_CORPUS_DIR tests/fuzz/corpus/cloud -runs=20000 -keep_seed=1
    make fuzz        # ten minutes

The address space is bounded (RLIMIT_AS) so that a reader allocating what a hostile header
declares fails here with MemoryError instead of paging the machine. The C++ core is built by
g++ without libFuzzer's instrumentation, so the coverage that guides the mutations comes from
the Python side: ``taskgrasp.cloud`` and ``header_shape`` below, an instrumented walk over the
input's header lines that branches on what the C++ header checks branch on (keywords, formats,
property types, count sizes), so inputs reaching new kinds of header are kept and mutated
further. The seed corpus (valid files of both formats) is kept whole (``-keep_seed=1``).
"""

from __future__ import annotations

import atexit
import os
import resource
import shutil
import sys
import tempfile

import atheris

with atheris.instrument_imports(include=["taskgrasp.cloud"]):
    import taskgrasp
    from taskgrasp.errors import TaskgraspError

#: Address space of the fuzzing process: the package needs about 1.5 GiB mapped; a cloud file
#: of a few KiB must never need more than a few MiB on top.
AS_LIMIT = 4 * 1024**3
#: Where each input is written: TASKGRASP_FUZZ_DIR (the test's tmp_path, make fuzz's out/fuzz/),
#: else a temporary folder in /dev/shm. libFuzzer may end the process without running atexit
#: handlers, so callers that can give a folder they clean up do.
_DIR = os.environ.get("TASKGRASP_FUZZ_DIR") or tempfile.mkdtemp(
    prefix="tg-fuzz-", dir="/dev/shm" if os.path.isdir("/dev/shm") else None)
if "TASKGRASP_FUZZ_DIR" not in os.environ:
    atexit.register(shutil.rmtree, _DIR, ignore_errors=True)


_KEYS = (b"ply", b"format", b"element", b"property", b"list", b"comment", b"end_header", b"FIELDS", b"SIZE",
         b"TYPE", b"COUNT", b"WIDTH", b"HEIGHT", b"POINTS", b"DATA", b"VIEWPOINT", b"VERSION")
_WORDS = (b"ascii", b"binary", b"binary_little_endian", b"binary_big_endian", b"binary_compressed", b"vertex",
          b"face", b"float", b"double", b"uchar", b"int", b"F", b"I", b"U", b"x", b"y", b"z", b"nx", b"normal_x")


@atheris.instrument_func
def header_shape(data: bytes) -> int:
    """A coverage signal for the header's structure (see the module docstring): one branch a
    keyword, a known word after it, and the size class of every number."""
    shape = 0
    for line in data[:4096].split(b"\n")[:64]:
        w = line.split()
        if not w:
            continue
        for k, key in enumerate(_KEYS):
            if w[0] == key:
                shape += k
                for word in w[1:4]:
                    if word in _WORDS:
                        shape += 1
                    elif word.isdigit():
                        shape += 2 if len(word) < 4 else 3 if len(word) < 8 else 4
                    elif word.startswith(b"-"):
                        shape += 5
                break
    return shape


def one_input(data: bytes) -> None:
    header_shape(data)
    suffix = ".ply" if data.startswith(b"ply") else ".pcd"
    path = os.path.join(_DIR, "input" + suffix)
    with open(path, "wb") as f:
        f.write(data)
    try:
        cloud = taskgrasp.PointCloud.read(path)
    except TaskgraspError:
        return  # the contract: a typed error
    # A cloud that was read is a valid one: finite points, normals one a point when present.
    assert cloud.points.ndim == 2 and cloud.points.shape[1] == 3
    assert cloud.normals is None or cloud.normals.shape == cloud.points.shape


def main() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (AS_LIMIT, AS_LIMIT))
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
