"""Issue 21, files: what a path is when it is not a readable regular file, UTF-8, nesting and
size bounds (taskgrasp.files), atomic outputs (taskgrasp.outputs), plain values
(taskgrasp.inputs). Each test names the class of bad input it guards."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp import files, inputs
from taskgrasp.errors import FileIOError, InvalidInputError, MalformedFileError, ResourceLimitError
from taskgrasp.outputs import Outputs

LOADERS = {
    "config": lambda p: tg.load_config(p),
    "scene": lambda p: tg.Scene.from_yaml(p),
    "gripper": lambda p: tg.GripperModel.from_yaml(p),
    "grasps": lambda p: __import__("taskgrasp.grasp.grasps_file", fromlist=["x"]).load_grasps(p),
    "cloud": lambda p: tg.PointCloud.read(p),
}
SUFFIX = {"config": ".yaml", "scene": ".yaml", "gripper": ".yaml", "grasps": ".json", "cloud": ".ply"}


@pytest.mark.parametrize("kind", sorted(LOADERS))
def test_special_paths_are_named_as_what_they_are(tmp_path, kind):
    """Misleading: a directory, FIFO, device, link loop or dangling link is said to be one."""
    ext = SUFFIX[kind]
    d = tmp_path / ("adir" + ext)
    d.mkdir()
    fifo = tmp_path / ("fifo" + ext)
    os.mkfifo(fifo)
    (tmp_path / ("a" + ext)).symlink_to(tmp_path / ("b" + ext))
    (tmp_path / ("b" + ext)).symlink_to(tmp_path / ("a" + ext))
    (tmp_path / ("dangling" + ext)).symlink_to(tmp_path / ("nowhere" + ext))
    cases = {d: "directory", fifo: "FIFO", tmp_path / ("a" + ext): "loop",
             tmp_path / ("dangling" + ext): "missing", tmp_path / ("none" + ext): "no such file"}
    for path, words in cases.items():
        with pytest.raises(FileIOError, match=words):
            LOADERS[kind](path)  # never blocks on the FIFO: it is refused before opening
    if kind != "cloud":
        with pytest.raises(FileIOError, match="device"):
            LOADERS[kind]("/dev/zero")  # never read: an endless file


@pytest.mark.parametrize("kind", ["config", "scene", "gripper", "grasps"])
def test_text_that_is_not_utf8_is_malformed_not_a_decode_error(tmp_path, kind):
    p = tmp_path / ("latin1" + SUFFIX[kind])
    p.write_bytes("name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(MalformedFileError, match=r"not UTF-8 text: byte 0xe9 at offset 9"):
        LOADERS[kind](p)


@pytest.mark.parametrize("kind", ["config", "scene", "gripper", "grasps"])
@pytest.mark.parametrize("depth", [40, 50_000])
def test_deep_nesting_is_malformed_not_a_recursion_error(tmp_path, kind, depth):
    p = tmp_path / ("deep" + SUFFIX[kind])
    p.write_text(("{\"grasps\": " if kind == "grasps" else "a: ") + "[" * depth + "]" * depth
                 + ("}" if kind == "grasps" else "\n"))
    with pytest.raises(MalformedFileError, match="nested deeper than 32"):
        LOADERS[kind](p)


def test_an_alias_bomb_is_refused_by_the_value_count(tmp_path):
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, 8)]
    p = tmp_path / "bomb.yaml"
    p.write_text("\n".join(lines) + "\n")  # 10^8 values through aliases, 700 bytes of text
    with pytest.raises(ResourceLimitError, match="more than 5000000 values"):
        files.load_yaml(p, "config")


def test_yaml_is_loaded_safely_and_errors_are_one_line(tmp_path):
    p = tmp_path / "tag.yaml"
    p.write_text("a: !!python/object/apply:os.system ['touch pwned']\n")
    with pytest.raises(MalformedFileError) as exc:
        files.load_yaml(p, "config")
    assert not (tmp_path / "pwned").exists() and "\n" not in str(exc.value)
    q = tmp_path / "bad.yaml"
    q.write_text("a: [1, 2\nb: {c: d\n  e: : :\n")
    with pytest.raises(MalformedFileError, match=r"line \d+, column \d+") as exc:
        files.load_yaml(q, "config")
    assert "\n" not in str(exc.value)


def test_a_file_larger_than_the_bound_is_a_resource_limit(tmp_path):
    p = tmp_path / "big.yaml"
    p.write_text("a: 1\n" + "#" * 2000 + "\n")
    with pytest.raises(ResourceLimitError, match="larger than"):
        files.read_text(p, "config", max_bytes=1000)


@pytest.mark.skipif(shutil.which("setpriv") is None and os.geteuid() == 0,
                    reason="root reads every file; setpriv drops that capability")
def test_an_unreadable_file_is_a_file_error_not_malformed(tmp_path):
    """Misleading: permission denied is reported as such (root drops CAP_DAC_OVERRIDE)."""
    p = tmp_path / "secret.yaml"
    p.write_text("threads: 1\n")
    p.chmod(0)
    code = ("import taskgrasp as tg\ntry:\n    tg.load_config(%r)\nexcept tg.FileIOError as e:\n    print('OK', e)\n"
            % str(p))
    cmd = [sys.executable, "-c", code]
    if os.geteuid() == 0:
        cmd = ["setpriv", "--inh-caps=-dac_override,-dac_read_search",
               "--bounding-set=-dac_override,-dac_read_search"] + cmd
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert out.stdout.startswith("OK") and "permission denied" in out.stdout, out.stdout + out.stderr


def test_outputs_are_all_or_nothing(tmp_path):
    """Partial results: a failure after one output was written leaves no output at all."""
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    with pytest.raises(RuntimeError):
        with Outputs() as out:
            out.stage(a).write_text("{}")
            raise RuntimeError("the picture failed")
    assert not a.exists() and list(tmp_path.iterdir()) == []
    a.write_text("old")
    with Outputs() as out:
        out.stage(a).write_text("new")
        out.stage(b).write_text("{}")
        assert a.read_text() == "old"  # nothing replaced until the end
    assert a.read_text() == "new" and b.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.json"]


def test_outputs_that_cannot_be_written_are_file_errors(tmp_path):
    (tmp_path / "d.json").mkdir()
    (tmp_path / "f").write_text("x")
    for bad, words in ((tmp_path / "d.json", "directory"), (tmp_path / "f" / "x.json", "(?i)not a directory"),
                       ("/dev/null", "device")):
        with pytest.raises(FileIOError, match=words):
            Outputs().stage(bad)
    with pytest.raises(InvalidInputError, match="extension"):
        Outputs().stage(tmp_path / "x.txt", (".ply", ".pcd"))


@pytest.mark.parametrize("value", [-1, 2**32, 2**64, 1.5, "3", True, 1 + 0j, None, np.float64(2.0)])
def test_a_seed_is_a_32_bit_unsigned_integer_only(value):
    with pytest.raises(InvalidInputError, match="seed"):
        inputs.as_seed(value)


def test_seeds_counts_and_threads_accept_their_whole_range():
    assert inputs.as_seed(0) == 0 and inputs.as_seed(np.uint32(2**32 - 1)) == 2**32 - 1
    assert inputs.as_threads(0) == 0 and inputs.as_threads(inputs.THREADS_MAX) == inputs.THREADS_MAX
    with pytest.raises(ResourceLimitError):
        inputs.as_threads(2**40)
    with pytest.raises(InvalidInputError):
        inputs.as_threads(-1)
    with pytest.raises(InvalidInputError, match="real number"):
        inputs.as_finite(1j, "x")
    with pytest.raises(InvalidInputError, match="finite"):
        inputs.as_finite(float("nan"), "x")


def test_a_yaml_key_given_twice_is_refused_and_merge_keys_still_work(tmp_path):
    """Silent acceptance before: PyYAML kept the last of two equal keys."""
    p = tmp_path / "dup.yaml"
    p.write_text("threads: 1\nthreads: 2\n")
    with pytest.raises(MalformedFileError, match="'threads' is given twice at line 2"):
        tg.load_config(p)
    p.write_text("a: &x {b: 1}\nd: {<<: *x, e: 2}\n")
    assert files.load_yaml(p, "config") == {"a": {"b": 1}, "d": {"b": 1, "e": 2}}


@pytest.mark.parametrize("kind", ["config", "scene", "gripper", "grasps"])
def test_a_value_that_is_not_a_path_is_invalid_input(kind):
    with pytest.raises(InvalidInputError, match="expected the path of a file"):
        LOADERS[kind]({"threads": 1})
