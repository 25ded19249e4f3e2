"""Issue 21: property-based fuzzing (Hypothesis) of the boundary. The property is the error
contract itself: whatever the input, the reader, loader or argument type either returns a value
that satisfies its documented bounds, or raises a TaskgraspError (argparse's error for the CLI);
never another exception. Examples are few a test (the suite stays within a minute); ``make
fuzz`` runs the same tests with many more (TASKGRASP_FUZZ_EXAMPLES)."""

from __future__ import annotations

import argparse
import atexit
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import taskgrasp as tg
from taskgrasp import cli_common, files
from taskgrasp.cli import _parse_view
from taskgrasp.errors import TaskgraspError
from taskgrasp.grasp import gripper as gripper_mod
from taskgrasp.grasp.grasps_file import MAX_APPROACH, MAX_COORD, check_grasp
from taskgrasp.inputs import SEED_MAX

EXAMPLES = int(os.environ.get("TASKGRASP_FUZZ_EXAMPLES", "40"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize="TASKGRASP_FUZZ_EXAMPLES" not in os.environ,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
_DIR = Path(tempfile.mkdtemp(prefix="tg-hypothesis-"))
atexit.register(shutil.rmtree, _DIR, ignore_errors=True)

# Plain data as YAML / JSON hold it, with the awkward values careless files have.
scalars = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70), st.text(max_size=8),
                    st.floats(allow_nan=True, allow_infinity=True), st.just(1e30), st.just(-1e-9))
data = st.recursive(scalars, lambda kids: st.one_of(st.lists(kids, max_size=4),
                                                    st.dictionaries(st.text(max_size=6), kids, max_size=4)),
                    max_leaves=12)


def _write(name: str, content: bytes) -> Path:
    p = _DIR / name
    p.write_bytes(content)
    return p


# -- point-cloud files ----------------------------------------------------------------------------
@st.composite
def ply_files(draw):
    """PLY headers with random formats, counts, property types and body lengths: the cases the
    C++ header check decides (fits, too short, huge, negative, unknown types, lists)."""
    fmt = draw(st.sampled_from(["ascii", "binary_little_endian", "binary_big_endian", "binary_wrong"]))
    count = draw(st.one_of(st.integers(0, 50), st.sampled_from(["-5", "4000000000", "1e3", "x", "99999999999"])))
    props = draw(st.lists(st.sampled_from(["float x", "float y", "float z", "double x", "double y", "double z",
                                           "uchar red", "list uchar int idx", "quux q", "float nx"]),
                          min_size=0, max_size=6))
    head = f"ply\nformat {fmt} 1.0\nelement vertex {count}\n" + "".join(f"property {p}\n" for p in props)
    body = draw(st.binary(max_size=400)) if fmt != "ascii" else draw(
        st.text(alphabet="0123456789.- \nnae", max_size=400)).encode()
    return (head + draw(st.sampled_from(["end_header\n", "end_header\r\n", "", "end_header"]))).encode() + body


@st.composite
def pcd_files(draw):
    fields = draw(st.sampled_from(["x y z", "x y z normal_x normal_y normal_z", "x y", "a b c"]))
    n = len(fields.split())
    size = draw(st.sampled_from(["4", "8", "3", "-1"]))
    width = draw(st.one_of(st.integers(0, 20).map(str), st.sampled_from(["-1", "4000000000", "x"])))
    points = draw(st.one_of(st.just(width), st.integers(0, 20).map(str)))
    kind = draw(st.sampled_from(["ascii", "binary", "binary_compressed", "text"]))
    head = (f"# .PCD v0.7\nVERSION 0.7\nFIELDS {fields}\nSIZE {' '.join([size] * n)}\nTYPE {' '.join('F' * n)}\n"
            f"COUNT {' '.join('1' * n)}\nWIDTH {width}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {points}\n"
            f"DATA {kind}\n")
    return head.encode() + draw(st.binary(max_size=400))


@FUZZ
@given(case=st.one_of(ply_files().map(lambda c: (".ply", c)), pcd_files().map(lambda c: (".pcd", c)),
                      st.tuples(st.sampled_from([".ply", ".pcd"]), st.binary(max_size=300))))
def test_cloud_readers_return_a_cloud_or_a_typed_error(case):
    suffix, content = case
    p = _write("fuzz" + suffix, content)
    try:
        cloud = tg.PointCloud.read(p)
    except TaskgraspError:
        return
    assert cloud.points.shape[1] == 3 and np.all(np.isfinite(cloud.points))


# -- the YAML / JSON loaders ----------------------------------------------------------------------
LOADERS = [("config.yaml", tg.load_config), ("scene.yaml", tg.Scene.from_yaml),
           ("gripper.yaml", tg.GripperModel.from_yaml),
           ("grasps.json", __import__("taskgrasp.grasp.grasps_file", fromlist=["x"]).load_grasps)]


@FUZZ
@given(which=st.sampled_from(LOADERS),
       text=st.one_of(data.map(lambda d: yaml.safe_dump(d, allow_unicode=True)), st.binary(max_size=200)))
def test_loaders_return_a_value_or_a_typed_error(which, text):
    name, load = which
    p = _write(name, text if isinstance(text, bytes) else text.encode())
    try:
        load(p)
    except TaskgraspError:
        pass


# -- scenes ---------------------------------------------------------------------------------------
coords = st.one_of(st.floats(-10, 10), st.sampled_from([float("nan"), 1e9, -1e9, True]))
scene_objects = st.lists(st.fixed_dictionaries(
    {"library": st.sampled_from(["tin_can", "box", "cone", None, "teapot", 3])},
    optional={"xy": st.lists(coords, min_size=1, max_size=3), "z": coords, "yaw_deg": coords,
              "name": st.one_of(st.text(max_size=4), st.none())}), min_size=0, max_size=3)


@FUZZ
@given(objects=scene_objects,
       room=st.one_of(st.none(), st.fixed_dictionaries({}, optional={"size": st.lists(coords, min_size=2, max_size=2),
                                                                     "center_xy": st.lists(coords, min_size=2,
                                                                                           max_size=2)})),
       obstacles=st.lists(st.fixed_dictionaries({"size": st.lists(st.floats(0.01, 3), min_size=3, max_size=3),
                                                 "xy": st.lists(coords, min_size=2, max_size=2)}), max_size=2))
def test_scene_specs_build_a_placed_scene_or_raise_typed(objects, room, obstacles):
    spec = {"objects": objects, "obstacles": obstacles}
    if room is not None:
        spec["room"] = room
    try:
        scene = tg.Scene.from_spec(spec)
    except TaskgraspError:
        return
    # Accepted: every object lies in the room (default or given) above the floor.
    r = {**tg.default_config().scene.yaml()["room"], **(room or {})}
    lo = np.asarray(r["center_xy"], float) - np.asarray(r["size"], float) / 2 - 1e-3
    hi = np.asarray(r["center_xy"], float) + np.asarray(r["size"], float) / 2 + 1e-3
    for o in scene.objects:
        assert np.all(o.T_W_O[:2, 3] >= lo) and np.all(o.T_W_O[:2, 3] <= hi) and o.T_W_O[2, 3] >= -1e-3


# -- grippers and grasps --------------------------------------------------------------------------
SDH = tg.GripperModel.sdh().to_dict()
paths = st.sampled_from([("lateral", "fingers", 0, "start"), ("lateral", "fingers", 0, "length"),
                         ("power", "approach_distance"), ("tripodal", "constraints", 0, "min"),
                         ("tripodal", "constraints", 0, "max"), ("power", "fingers"), ("lateral", "palm"),
                         ("power", "fingers", 1, "direction"), ("lateral", "frame_offset")])


@FUZZ
@given(path=paths, value=data)
def test_gripper_descriptions_load_within_their_bounds_or_raise_typed(path, value):
    d = json.loads(json.dumps(SDH))
    node = d["types"]
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    try:
        g = tg.GripperModel.from_dict(d)
    except TaskgraspError:
        return
    for t in g.types.values():
        assert gripper_mod.FINGERS[0] <= len(t.fingers) <= gripper_mod.FINGERS[1]
        for f in t.fingers:
            assert np.all(np.abs(f.start) <= gripper_mod.REACH) and 0 <= f.length <= gripper_mod.REACH
        for b in t.constraints:
            assert np.all(np.abs(b.min) <= gripper_mod.REACH) and np.all(np.abs(b.max) <= gripper_mod.REACH)


poses = st.one_of(data, st.lists(st.lists(st.floats(allow_nan=True), min_size=4, max_size=4), min_size=4,
                                 max_size=4))


@FUZZ
@given(entry=st.fixed_dictionaries({}, optional={"type": data, "T_W_Gf": poses, "T_W_Gp": poses, "rank": data,
                                                 "task_rank": data}))
def test_grasp_entries_pass_the_bounds_or_raise_typed(entry):
    try:
        g = check_grasp(entry, "grasps[0]")
    except TaskgraspError:
        return
    Gf, Gp = np.asarray(g["T_W_Gf"], float), np.asarray(g["T_W_Gp"], float)
    assert np.all(np.abs(Gf[:3, 3]) <= MAX_COORD) and np.linalg.norm(Gf[:3, 3] - Gp[:3, 3]) <= MAX_APPROACH
    assert g.get("rank") is None or math.isfinite(g["rank"])


# -- configuration overlays -----------------------------------------------------------------------
KEYS = [("threads",), ("sensors", "hokuyo", "beams"), ("sensors", "hokuyo", "sweep_step_deg"),
        ("sensors", "velodyne", "azimuth_steps"), ("nbv", "views"), ("grasp", "voxel"), ("scan", "view"),
        ("object_map", "resolution"), ("grasp", "types"), ("planning", "grasp_base", "samples")]


@FUZZ
@given(key=st.sampled_from(KEYS), value=data)
def test_config_overlays_validate_or_raise_typed(key, value):
    overlay: dict = {}
    node = overlay
    for k in key[:-1]:
        node = node.setdefault(k, {})
    node[key[-1]] = value
    try:
        tg.load_config(overrides=overlay)
    except TaskgraspError:
        pass


# -- command-line argument types ------------------------------------------------------------------
@FUZZ
@given(text=st.one_of(st.text(max_size=12), st.integers(-2**70, 2**70).map(str),
                      st.floats(allow_nan=True).map(repr)))
def test_cli_argument_types_return_a_value_in_range_or_an_argparse_error(text):
    checks = [
        (cli_common.seed_arg, lambda v: 0 <= v <= SEED_MAX),
        (cli_common.count_arg(1, 64, "--views"), lambda v: 1 <= v <= 64),
        (cli_common.finite_arg("--voxel", 1e-4, 1.0), lambda v: 1e-4 <= v <= 1.0),
        (cli_common.error_pair_arg("--pose-error", 1.0, 180.0), lambda v: 0 <= v[0] <= 1 and 0 <= v[1] <= 180),
        (cli_common.names_arg("--types"), lambda v: v and all(v)),
        (_parse_view, lambda v: -90 <= v[1] <= 90 and 0.05 <= v[2] <= 10),
    ]
    for parse, ok in checks:
        for candidate in (text, f"{text},{text}", f"{text},30,1.2"):
            try:
                value = parse(candidate)
            except argparse.ArgumentTypeError:
                continue
            assert ok(value), (candidate, value)


@pytest.fixture(autouse=True, scope="module")
def _bounded_files_for_the_module():
    """The loaders' size bound stays at its documented value while fuzzing."""
    assert files.MAX_TEXT_BYTES == 64 * 1024 * 1024
    yield
