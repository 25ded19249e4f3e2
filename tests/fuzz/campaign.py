"""A campaign of hostile and careless inputs against the ``taskgrasp`` command line and the
Python API (issue 21). Every case runs in its own child process, bounded in time (a hang is a
timeout) and in address space (RLIMIT_AS: a runaway allocation fails instead of eating the
machine), and its result is put in one class:

- ``typed``: the contract: a typed error (CLI: exit 2 and exactly one stderr line
  ``taskgrasp CMD: error: ...``; API: a TaskgraspError subclass, the expected one);
- ``ok``: a case that should succeed did (a sanity case, or a documented deliberate acceptance);
- ``traceback``: an uncaught exception, or an untyped one from the API;
- ``hang``: the time bound ran out;
- ``runaway``: MemoryError / std::bad_alloc / killed by the address-space bound;
- ``silent``: a bad input accepted (exit 0 / no exception);
- ``misleading``: typed, but the message does not say what the case is about;
- ``noisy``: typed, but other lines were printed to stderr as well;
- ``partial``: the command failed but left an output file behind.

Run: ``python tests/fuzz/campaign.py [--only SUBSTR] [--json out.json] [--jobs 2]``. It prints
one line per case that is not ``typed`` / ``ok`` and the counts per class; exit status 0.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

PY = [sys.executable]
#: ``--package DIR``: run the children on the package in DIR (an older copy, for the "before"
#: figures) instead of the installed one; ``-S`` skips the editable install's import hook.
PACKAGE_ENV: dict[str, str] = {}
AS_LIMIT = 6 * 1024**3  # bytes of address space a case may reserve (the package needs ~3 GiB)
GOOD = {"typed", "ok"}


@dataclass
class Case:
    name: str
    argv: list[str] | None = None           # CLI arguments (after ``taskgrasp``)
    code: str | None = None                 # Python API snippet (``tg`` is the package)
    expect: str = "error"                   # "error" (typed), "ok" (must succeed)
    error: str = "TaskgraspError"           # the API's expected exception class
    mention: str | None = None              # a regex the message must match (else misleading)
    outputs: list[str] = field(default_factory=list)  # files that must not exist after an error
    timeout: float = 90.0
    unprivileged: bool = False              # run as 'nobody' (root reads and writes anything)


HARNESS = r"""
import json, sys, traceback
import numpy as np
import taskgrasp as tg
from taskgrasp import errors as E
out = {}
try:
    exec(compile(CODE, "<case>", "exec"))
    out = {"outcome": "ok"}
except MemoryError as exc:
    out = {"outcome": "runaway", "type": "MemoryError", "msg": str(exc)}
except BaseException as exc:
    out = {"outcome": "raised", "type": type(exc).__name__,
           "mro": [c.__name__ for c in type(exc).__mro__], "msg": str(exc),
           "tb": traceback.format_exc()[-600:]}
print("@@RESULT@@" + json.dumps(out))
"""


def _limit_child() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (AS_LIMIT, AS_LIMIT))


# Root reads and writes any file: the unreadable-file and read-only-folder cases drop the two
# capabilities that let it (setpriv, util-linux), so the child meets permissions as a user does.
UNPRIVILEGED = ["setpriv", "--inh-caps=-dac_override,-dac_read_search",
                "--bounding-set=-dac_override,-dac_read_search"]


def run_case(case: Case, work: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("TASKGRASP_")}
    env["MPLCONFIGDIR"] = str(work / "mpl")
    env["PYTHONUNBUFFERED"] = "1"
    env.update(PACKAGE_ENV)
    if case.argv is not None:
        cmd = [*PY, "-m", "taskgrasp.cli", *case.argv]
    else:
        cmd = [*PY, "-c", f"CODE = {case.code!r}\n" + HARNESS]
    if case.unprivileged and os.geteuid() == 0:
        cmd = UNPRIVILEGED + cmd
    # Its own process group, so that a timeout ends the helpers it started too (CoACD workers).
    child = subprocess.Popen(cmd, cwd=work, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, errors="replace", preexec_fn=_limit_child, start_new_session=True)
    try:
        out, err = child.communicate(timeout=case.timeout)
    except subprocess.TimeoutExpired:
        os.killpg(child.pid, signal.SIGKILL)
        child.communicate()
        return {"name": case.name, "class": "hang", "detail": f"no answer in {case.timeout:g} s"}
    p = subprocess.CompletedProcess(cmd, child.returncode, out, err)
    return {"name": case.name, **classify(case, p, work)}


def _partial(case: Case, work: Path) -> str | None:
    for o in case.outputs:
        if (work / o).exists() and not (work / o).is_dir():
            return o
    return None


def classify(case: Case, p: subprocess.CompletedProcess, work: Path) -> dict:
    err = p.stderr.strip()
    memory = re.search(r"MemoryError|bad_alloc|Cannot allocate memory|std::length_error", err)
    if case.argv is not None:
        lines = [ln for ln in err.splitlines() if ln.strip()]
        if p.returncode < 0:
            return {"class": "runaway" if memory else "traceback", "detail": f"signal {-p.returncode}: {err[-300:]}"}
        if memory:
            return {"class": "runaway", "detail": err[-300:]}
        if "Traceback" in err:
            return {"class": "traceback", "detail": err.splitlines()[-1][:300]}
        if case.expect == "ok":
            return {"class": "ok" if p.returncode == 0 else "unexpected", "detail": err[-300:]}
        if p.returncode in (0, 1) and not re.search(r"error", err):
            return {"class": "silent", "detail": (p.stdout.strip().splitlines() or [""])[-1][:300]}
        if p.returncode != 2:
            return {"class": "traceback", "detail": f"exit {p.returncode}: {err[-300:]}"}
        typed = [ln for ln in lines if re.match(r"taskgrasp( \S+)*: error: ", ln)]
        if not typed:
            return {"class": "noisy", "detail": err[-300:]}
        if len(lines) > 1:
            return {"class": "noisy", "detail": " | ".join(lines)[:300]}
        if re.search(r"out of memory", typed[0]):  # the CLI's last-resort line: still a runaway allocation
            return {"class": "runaway", "detail": typed[0][:300]}
        part = _partial(case, work)
        if part:
            return {"class": "partial", "detail": f"{part} left behind; {typed[0][:200]}"}
        if case.mention and not re.search(case.mention, typed[0], re.I):
            return {"class": "misleading", "detail": typed[0][:300]}
        return {"class": "typed", "detail": typed[0][:300]}
    m = re.search(r"@@RESULT@@(.*)", p.stdout)
    if not m:
        return {"class": "runaway" if memory else "traceback", "detail": f"exit {p.returncode}: {err[-300:]}"}
    res = json.loads(m.group(1))
    noise = [ln for ln in err.splitlines() if ln.strip()]
    if res["outcome"] == "runaway":
        return {"class": "runaway", "detail": res["msg"][:200]}
    if res["outcome"] == "ok":
        return {"class": "ok" if case.expect == "ok" else "silent", "detail": ""}
    if case.expect == "ok":
        return {"class": "unexpected", "detail": f"{res['type']}: {res['msg'][:200]}"}
    if case.error not in res["mro"]:
        return {"class": "traceback", "detail": f"{res['type']}: {res['msg'][:200]}"}
    if noise:
        return {"class": "noisy", "detail": " | ".join(noise)[:300]}
    if case.mention and not re.search(case.mention, res["msg"], re.I):
        return {"class": "misleading", "detail": f"{res['type']}: {res['msg'][:200]}"}
    return {"class": "typed", "detail": f"{res['type']}: {res['msg'][:200]}"}


# -- the hostile files ----------------------------------------------------------------------------

def _ply_header(count: str, fmt: str = "binary_little_endian") -> bytes:
    return (f"ply\nformat {fmt} 1.0\nelement vertex {count}\nproperty double x\nproperty double y\n"
            "property double z\nend_header\n").encode()


def _pcd_header(points: str, data: str = "binary", width: str | None = None) -> bytes:
    w = width if width is not None else points
    return (f"# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {w}\n"
            f"HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {points}\nDATA {data}\n").encode()


def _nested_yaml(depth: int) -> str:
    return "a: " + "[" * depth + "]" * depth + "\n"


def _grasp(T_f=None, T_p=None, **extra) -> dict:
    import numpy as np
    Tf = np.eye(4) if T_f is None else np.asarray(T_f)
    if T_f is None:
        Tf[:3, 3] = [1.3, 0.0, 0.80]
    Tp = Tf.copy() if T_p is None else np.asarray(T_p)
    if T_p is None:
        Tp[2, 3] -= 0.10
    g = {"type": "lateral", "T_W_Gf": Tf.tolist(), "T_W_Gp": Tp.tolist(), "rank": 1.0}
    g.update(extra)
    return g


OPEN_BOX_OBJ = "".join(f"v {x} {y} {z}\n" for x in (0, .05) for y in (0, .05) for z in (0, .05)) + \
    "f 1 2 4\nf 1 4 3\nf 1 5 6\nf 1 6 2\nf 1 3 7\nf 1 7 5\nf 2 6 8\nf 2 8 4\nf 3 4 8\nf 3 8 7\n"  # no lid
CUBE_OBJ = OPEN_BOX_OBJ + "f 5 7 8\nf 5 8 6\n"


def make_fixtures(work: Path) -> None:
    """The files the cases read: valid ones (made by the package itself) and hostile ones."""
    (work / "mpl").mkdir(exist_ok=True)
    w = lambda name, data: (work / name).write_bytes(data if isinstance(data, bytes) else data.encode())  # noqa: E731
    subprocess.run([*PY, "-m", "taskgrasp.cli", "scan", "--scene", "tin_can", "--crop", "--out",
                    str(work / "cloud.ply")], check=True, capture_output=True, cwd=work, env={**os.environ, **PACKAGE_ENV})
    subprocess.run([*PY, "-m", "taskgrasp.cli", "plan", str(work / "cloud.ply"), "--out",
                    str(work / "grasps.json")], check=True, capture_output=True, cwd=work, env={**os.environ, **PACKAGE_ENV})
    doc = json.loads((work / "grasps.json").read_text())
    good = doc["grasps"][0]
    w("one_grasp.json", json.dumps({"grasps": [good]}))
    # point clouds
    w("huge_count.ply", _ply_header("4000000000") + b"\0" * 48)
    w("negative_count.ply", _ply_header("-5") + b"\0" * 48)
    w("ascii_huge.ply", _ply_header("3000000000", "ascii") + b"0 0 0\n")
    w("truncated.ply", _ply_header("1000") + b"\0" * 100)
    w("garbage.ply", os.urandom(2000))
    w("empty.ply", b"")
    w("header_only.ply", b"ply\nformat ascii 1.0\nend_header\n")
    w("bad_property.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quux x\nend_header\n1\n")
    w("list_bomb.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty list uint32 double x\n"
      b"end_header\n\xff\xff\xff\xff")
    w("huge_count.pcd", _pcd_header("4000000000") + b"\0" * 48)
    w("negative_count.pcd", _pcd_header("-5") + b"\0" * 48)
    w("width_mismatch.pcd", _pcd_header("10", width="1000000000") + b"\0" * 240)
    w("truncated.pcd", _pcd_header("1000") + b"\0" * 100)
    w("ascii_huge.pcd", _pcd_header("3000000000", "ascii") + b"0 0 0\n")
    w("garbage.pcd", os.urandom(2000))
    w("cloud.txt", b"0 0 0\n")
    w("one_point.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
      b"property double z\nproperty double nx\nproperty double ny\nproperty double nz\nend_header\n1.3 0 0.8 0 0 1\n")
    w("far_cloud.ply", b"ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
      b"property double z\nproperty double nx\nproperty double ny\nproperty double nz\nend_header\n"
      b"1e30 0 0 0 0 1\n-1e30 0 0 0 0 1\n")
    w("no_normals.ply", _ply_header("3", "ascii") + b"0 0 0\n1 0 0\n0 1 0\n")
    w("nan_cloud.ply", _ply_header("2", "ascii") + b"nan 0 0\n1 0 0\n")
    w("no_width.pcd", b"0 1 0\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 4\nDATA ascii\n0 0 \n1 0 0\n0 1 0\n1 1 1\n")
    w("short_rows.pcd", _pcd_header("3", "ascii").replace(b"SIZE 8 8 8", b"SIZE 4 4 4") + b"0 0\n1\n0 1 0\n")
    w("compressed_bomb.pcd", _pcd_header("1000000", "binary_compressed") + b"\x10\x00\x00\x00\xff\xff\xff\x7f" + b"\0" * 16)
    w("face_bomb.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      b"property float z\nelement face 1\nproperty list uint32 int vertex_indices\nend_header\n" + b"\0" * 12 +
      b"\xff\xff\xff\xff")
    # text files that are not UTF-8 / nested / malformed
    bad_utf8 = b"name: \xff\xfe\xfa\n"
    for n in ("scene.yaml", "gripper.yaml", "config.yaml", "grasps.json"):
        w("latin1_" + n, bad_utf8)
    w("nested_config.yaml", _nested_yaml(20000))
    w("nested_scene.yaml", "objects: " + "[" * 20000 + "]" * 20000 + "\n")
    w("nested_gripper.yaml", "name: x\ntypes: " + "[" * 20000 + "]" * 20000 + "\n")
    w("nested_grasps.json", '{"grasps": ' + "[" * 100000 + "]" * 100000 + "}")
    w("multiline_bad.yaml", "a: [1, 2\nb: {c: d\n  e: : :\n")
    w("alias_bomb.yaml", "a: &a [x,x,x,x,x,x,x,x,x]\nb: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]\nc: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]\n"
      "d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]\ne: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]\nf: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]\n"
      "g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]\nh: [*g,*g,*g,*g,*g,*g,*g,*g,*g]\n")
    w("python_tag.yaml", "a: !!python/object/apply:os.system ['echo pwned > pwned.txt']\n")
    # links, special files
    os.symlink("loop_b.yaml", work / "loop_a.yaml")
    os.symlink("loop_a.yaml", work / "loop_b.yaml")
    os.symlink("loop_b.ply", work / "loop_a.ply")
    os.symlink("loop_a.ply", work / "loop_b.ply")
    os.symlink("loop_b.json", work / "loop_a.json")
    os.symlink("loop_a.json", work / "loop_b.json")
    os.symlink("loop_b.obj", work / "loop_a.obj")
    os.symlink("loop_a.obj", work / "loop_b.obj")
    os.symlink("/nonexistent/target.yaml", work / "dangling.yaml")
    (work / "adir.yaml").mkdir()
    (work / "adir.ply").mkdir()
    (work / "adir.json").mkdir()
    (work / "outdir.json").mkdir()
    (work / "outdir.ply").mkdir()
    os.mkfifo(work / "fifo.yaml")
    os.mkfifo(work / "fifo.ply")
    os.mkfifo(work / "fifo.json")
    os.mkfifo(work / "fifo.obj")
    w("regular.txt", "x")
    for n in ("scene.yaml", "cloud.ply", "grasps.json", "config.yaml"):
        shutil.copy(work / ("cloud.ply" if n.endswith(".ply") else "one_grasp.json"), work / ("noread_" + n))
        os.chmod(work / ("noread_" + n), 0)
    (work / "readonly").mkdir()
    os.chmod(work / "readonly", stat.S_IRUSR | stat.S_IXUSR | stat.S_IRGRP | stat.S_IXGRP | stat.S_IROTH | stat.S_IXOTH)
    os.chmod(work, 0o777)
    # configs
    cfgs = {
        "sweep_tiny.yaml": "sensors: {hokuyo: {sweep_step_deg: 1.0e-9}}\n",
        "beams_huge.yaml": "sensors: {hokuyo: {beams: 1000000000}}\n",
        "azimuth_huge.yaml": "sensors: {velodyne: {azimuth_steps: 1000000000}}\n",
        "threads_huge.yaml": "threads: 1099511627776\n",
        "views_huge.yaml": "nbv: {views: 1000000000}\n",
        "range_huge.yaml": "sensors: {hokuyo: {max_range: 1.0e300}}\n",
        "octree_tiny.yaml": "world_octree: {resolution: 1.0e-6}\n",
        "objmap_tiny.yaml": "object_map: {resolution: 1.0e-7}\n",
        "samples_huge.yaml": "planning: {grasp_base: {samples: 1000000000}}\n",
        "library_null.yaml": "a: 1\n",
        "config_list.yaml": "- 1\n- 2\n",
        "config_bool_key.yaml": "true: 1\n",
        "iterations_huge.yaml": "perception: {table: {max_iterations: 1000000000000}}\n",
        "dup_key.yaml": "threads: 1\nthreads: 2\n",
        "unknown_key.yaml": "sensors: {hokuyo: {beamz: 10}}\n",
    }
    for n, t in cfgs.items():
        w(n, t)
    # scenes
    scenes = {
        "off_table.yaml": "objects: [{library: tin_can, xy: [2.5, 0.0]}]\n",
        "out_of_room.yaml": "objects: [{library: tin_can, xy: [100.0, 0.0], z: 0.0}]\n",
        "under_floor.yaml": "objects: [{library: tin_can, xy: [1.3, 0.0], z: -10.0}]\n",
        "overlap.yaml": "objects: [{library: tin_can, xy: [1.3, 0.0]}, {library: box, xy: [1.31, 0.0]}]\n",
        "in_obstacle.yaml": "objects: [{library: tin_can, xy: [0.0, 2.0], z: 0.0}]\nobstacles: [{size: [0.5, 0.5, 0.5], xy: [0.0, 2.0]}]\n",
        "obstacle_on_table.yaml": "objects: [{library: tin_can}]\nobstacles: [{size: [0.5, 0.5, 1.0], xy: [1.3, 0.0]}]\n",
        "big_table.yaml": "table: {size: [20.0, 20.0]}\nobjects: [{library: tin_can}]\n",
        "table_out.yaml": "table: {center_xy: [50.0, 0.0]}\nobjects: [{library: tin_can, xy: [50.0, 0.0]}]\n",
        "bool_xy.yaml": "objects: [{library: tin_can, xy: [true, false]}]\n",
        "library_null.yaml": "objects: [{library: null}]\n",
        "library_int.yaml": "objects: [{library: 7}]\n",
        "library_unknown.yaml": "objects: [{library: teapot}]\n",
        "objects_map.yaml": "objects: {library: tin_can}\n",
        "scene_list.yaml": "- 1\n",
        "scene_empty.yaml": "",
        "open_mesh.yaml": "objects: [{mesh: open_box.obj}]\n",
        "huge_mesh.yaml": "objects: [{mesh: cube.obj, scale: 1000000.0}]\n",
        "tiny_mesh.yaml": "objects: [{mesh: cube.obj, scale: 1.0e-9}]\n",
        "mesh_loop.yaml": "objects: [{mesh: loop_a.obj}]\n",
        "mesh_dir.yaml": "objects: [{mesh: adir.obj}]\n",
        "mesh_garbage.yaml": "objects: [{mesh: garbage.obj}]\n",
        "room_tiny.yaml": "room: {size: [1.0e-9, 1.0e-9]}\nobjects: [{library: tin_can}]\n",
        "room_huge.yaml": "room: {size: [1.0e9, 1.0e9]}\nobjects: [{library: tin_can}]\n",
        "dup_names.yaml": "objects: [{library: tin_can, xy: [1.2, 0.2]}, {library: tin_can, xy: [1.4, -0.2]}]\n",
        "region_huge.yaml": "objects: [{library: tin_can}]\nobject_region: {size: [1000, 1000, 1000]}\n",
        "name_weird.yaml": "name: [1, 2]\nobjects: [{library: tin_can}]\n",
        "many_objects.yaml": "objects: [" + ", ".join(["{library: tin_can}"] * 5000) + "]\n",
        "obstacle_negative.yaml": "objects: [{library: tin_can}]\nobstacles: [{size: [-1, 1, 1], xy: [0.0, 2.0]}]\n",
        "table_high.yaml": "table: {height: 100.0}\nobjects: [{library: tin_can}]\n",
        "table_negative.yaml": "table: {height: -1.0}\nobjects: [{library: tin_can}]\n",
        "region_outside.yaml": "objects: [{library: tin_can}]\nobject_region: {center: [100, 0, 1]}\n",
        "scale_list2.yaml": "objects: [{mesh: cube.obj, scale: [1, 1]}]\n",
        "scale_zero.yaml": "objects: [{mesh: cube.obj, scale: 0}]\n",
        "rpy_nan.yaml": "objects: [{library: tin_can, rpy_deg: [.nan, 0, 0]}]\n",
        "mesh_fifo.yaml": "objects: [{mesh: fifo.obj}]\n",
        "mesh_device.yaml": "objects: [{mesh: /dev/zero}]\n",
        "mesh_ply_bomb.yaml": "objects: [{mesh: huge_count.ply}]\n",
        "convex_open.yaml": "objects: [{mesh: cube.obj, convex_parts: [open_box.obj]}]\n",
        "obstacles_map.yaml": "objects: [{library: tin_can}]\nobstacles: {size: [1, 1, 1]}\n",
        "room_list.yaml": "room: [1, 2]\nobjects: [{library: tin_can}]\n",
        "wall_low.yaml": "room: {wall_height: 0.01}\nobjects: [{library: tin_can}]\n",
        "mesh_number.yaml": "objects: [{mesh: 42}]\n",
    }
    for n, t in scenes.items():
        w("scene_" + n if n == "library_null.yaml" else n, t)
    w("open_box.obj", OPEN_BOX_OBJ)
    w("cube.obj", CUBE_OBJ)
    w("garbage.obj", os.urandom(500))
    (work / "adir.obj").mkdir()
    # grippers
    import yaml
    sdh = yaml.safe_load((Path(__file__).resolve().parents[2] / "python/taskgrasp/grasp/grippers/sdh.yaml").read_text())
    def gripper(name: str, mutate: Callable[[dict], None]) -> None:
        d = json.loads(json.dumps(sdh))
        mutate(d)
        w(name, yaml.safe_dump(d))
    gripper("g_boxes_huge.yaml", lambda d: d["types"]["lateral"]["constraints"].__setitem__(
        0, {"min": [-1000, -1000, -1000], "max": [1000, 1000, 1000]}))
    gripper("g_one_finger.yaml", lambda d: d["types"]["lateral"]["fingers"].pop())
    gripper("g_no_fingers.yaml", lambda d: d["types"]["tripodal"].__setitem__("fingers", []))
    gripper("g_length_huge.yaml", lambda d: d["types"]["power"]["fingers"][0].__setitem__("length", 1.0e9))
    gripper("g_zero_dir.yaml", lambda d: d["types"]["power"]["fingers"][0].__setitem__("direction", [0, 0, 0]))
    gripper("g_approach_huge.yaml", lambda d: d["types"]["power"].__setitem__("approach_distance", 1.0e6))
    gripper("g_start_far.yaml", lambda d: d["types"]["power"]["fingers"][0].__setitem__("start", [0, 50.0, 0]))
    gripper("g_many_fingers.yaml", lambda d: d["types"]["power"].__setitem__("fingers", d["types"]["power"]["fingers"] * 2000))
    gripper("g_no_types.yaml", lambda d: d.__setitem__("types", {}))
    gripper("g_types_list.yaml", lambda d: d.__setitem__("types", [1, 2]))
    gripper("g_offset_far.yaml", lambda d: d["types"]["power"].__setitem__("frame_offset", {"xyz": [0, 0, 3.0]}))
    gripper("g_neg_spacing.yaml", lambda d: d["types"]["power"]["fingers"][0].__setitem__("spacing", -1.0))
    # grasps files
    import numpy as np
    far = np.eye(4)
    far[:3, 3] = 1e30
    gp_far = np.eye(4)
    gp_far[:3, 3] = [1.3, 0.0, 100.8]
    grasps = {
        "g_far.json": {"grasps": [_grasp(T_f=far, T_p=far)]},
        "g_gp_far.json": {"grasps": [_grasp(T_p=gp_far)]},
        "g_empty.json": {"grasps": []},
        "g_rank_nan.json": '{"grasps": [' + json.dumps(_grasp())[:-1].replace('"rank": 1.0', '"rank": NaN') + "}]}",
        "g_rank_str.json": {"grasps": [_grasp(rank="best")]},
        "g_task_rank_str.json": {"grasps": [_grasp(task_rank="best"), _grasp(task_rank=1.0)]},
        "g_unknown_type.json": {"grasps": [_grasp(type="spherical")]},
        "g_no_type.json": {"grasps": [{k: v for k, v in _grasp().items() if k != "type"}]},
        "g_not_rigid.json": {"grasps": [_grasp(T_f=[[2, 0, 0, 1.3], [0, 1, 0, 0], [0, 0, 1, 0.8], [0, 0, 0, 1]], T_p=[[2, 0, 0, 1.3], [0, 1, 0, 0], [0, 0, 1, 0.7], [0, 0, 0, 1]])]},
        "g_shape.json": {"grasps": [_grasp(T_f=[[1, 0], [0, 1]], T_p=[[1, 0], [0, 1]])]},
        "g_nan_pose.json": '{"grasps": [{"type": "lateral", "T_W_Gf": [[NaN,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], '
                           '"T_W_Gp": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}',
        "g_top_number.json": "42",
        "g_grasps_map.json": {"grasps": {"a": 1}},
        "g_missing_pose.json": {"grasps": [{"type": "lateral"}]},
        "g_string_pose.json": {"grasps": [_grasp(T_f="identity", T_p="identity")]},
        "g_many.json": {"grasps": [_grasp()] * 200000},
        "g_5x5.json": {"grasps": [_grasp(T_f=np.eye(5), T_p=np.eye(5))]},
        "g_gp_half.json": {"grasps": [_grasp(T_p=[[1, 0, 0, 1.3], [0, 1, 0, 0], [0, 0, 1, 1.3], [0, 0, 0, 1]])]},
        "g_numbers.json": [1, 2, 3],
    }
    for n, d in grasps.items():
        w(n, d if isinstance(d, str) else json.dumps(d))


# -- the cases ------------------------------------------------------------------------------------

def cases() -> list[Case]:
    C: list[Case] = []
    add = C.append
    scan = ["scan", "--scene", "tin_can", "--out"]
    # sanity
    add(Case("sanity: scan", [*scan, "ok.ply"], expect="ok"))
    add(Case("sanity: API scan", code="tg.Scene.preset('tin_can').scan(seed=3)", expect="ok"))
    # outputs that cannot be written (and partial results)
    add(Case("out: scan into read-only dir", [*scan, "readonly/x.ply"], unprivileged=True, mention="readonly|permission"))
    add(Case("out: scan --out a directory", [*scan, "outdir.ply"], mention="directory"))
    add(Case("out: scan under a regular file", [*scan, "regular.txt/x.ply"], mention="regular.txt|directory"))
    add(Case("out: scan --out /dev/full", [*scan, "/dev/full"], mention="device|extension|regular|full"))
    add(Case("out: scan --png fails after --out", [*scan, "a.ply", "--png", "readonly/a.png"],
             unprivileged=True, outputs=["a.ply"]))
    add(Case("out: scan --png bad format", [*scan, "b.ply", "--png", "b.xyz"], outputs=["b.ply", "b.xyz"]))
    add(Case("out: scan --png a directory", [*scan, "c.ply", "--png", "outdir.ply"], outputs=["c.ply"]))
    add(Case("out: scan --out .txt", [*scan, "x.txt"], outputs=["x.txt"], mention="extension"))
    add(Case("out: plan read-only", ["plan", "cloud.ply", "--out", "readonly/g.json"], unprivileged=True))
    add(Case("out: plan --out a directory", ["plan", "cloud.ply", "--out", "outdir.json"], mention="directory"))
    add(Case("out: plan --png fails", ["plan", "cloud.ply", "--out", "p.json", "--png", "readonly/p.png"],
             unprivileged=True, outputs=["p.json"]))
    add(Case("out: plan under a regular file", ["plan", "cloud.ply", "--out", "regular.txt/g.json"]))
    add(Case("out: scene-export to a directory", ["scene-export", "--scene", "tin_can", "--out", "outdir.ply"]))
    add(Case("out: scene-export read-only", ["scene-export", "--scene", "tin_can", "--out", "readonly/s.ply"],
             unprivileged=True))
    add(Case("out: trial --out a directory", ["trial", "--scene", "tin_can", "--grasps", "one_grasp.json",
                                              "--out", "outdir.json"]))
    add(Case("out: reach --out under a file", ["reach", "--scene", "tin_can", "--grasps", "one_grasp.json",
                                               "--samples", "20", "--out", "regular.txt/r.json"]))
    add(Case("out: model --out a regular file", ["model", "--scene", "tin_can", "--max-views", "1",
                                                 "--out", "regular.txt"]))
    add(Case("out: mission --out a regular file", ["mission", "--scene", "tin_can", "--out", "regular.txt"]))
    # seeds and counts on the command line
    for cmd in (["scan", "--scene", "tin_can", "--out", "s.ply"],
                ["reach", "--scene", "tin_can", "--grasps", "one_grasp.json", "--samples", "20", "--out", "r.json"],
                ["trial", "--scene", "tin_can", "--grasps", "one_grasp.json", "--out", "t.json"],
                ["model", "--scene", "tin_can", "--max-views", "1", "--out", "m"],
                ["mission", "--scene", "tin_can", "--out", "mi"]):
        for seed in ("-1", str(2**64), str(2**64 - 1), "1.5", "0x10"):
            add(Case(f"seed: {cmd[0]} --seed {seed}", [*cmd, "--seed", seed], mention="seed", outputs=[cmd[-1]],
                     timeout=120))
    add(Case("count: scan --views 0", [*scan, "v.ply", "--views", "0"], mention="views"))
    add(Case("count: scan --views 1000000", [*scan, "v.ply", "--views", "1000000"], mention="views"))
    add(Case("count: reach --samples 1e9", ["reach", "--scene", "tin_can", "--grasps", "one_grasp.json",
                                            "--samples", "1000000000", "--out", "r.json"], mention="samples"))
    add(Case("count: reach --samples -1", ["reach", "--scene", "tin_can", "--grasps", "one_grasp.json",
                                           "--samples", "-1", "--out", "r.json"], mention="samples"))
    add(Case("count: reach --reservoir 1e9", ["reach", "--scene", "tin_can", "--grasps", "one_grasp.json",
                                              "--samples", "20", "--reservoir", "1000000000", "--out", "r.json"],
             mention="reservoir"))
    add(Case("count: trial --top 0", ["trial", "--scene", "tin_can", "--grasps", "one_grasp.json", "--top", "0",
                                      "--out", "t.json"], mention="top"))
    add(Case("count: model --max-views 1e9", ["model", "--scene", "tin_can", "--max-views", "1000000000",
                                              "--out", "m"], mention="max-views"))
    add(Case("count: model --max-views 0", ["model", "--scene", "tin_can", "--max-views", "0", "--out", "m"],
             mention="max-views"))
    add(Case("count: lidar --scans 1e12", ["lidar", "hokuyo", "--device", "/dev/null", "--scans", "1000000000000",
                                           "--out", "l.json"], mention="scans"))
    add(Case("count: lidar velodyne --port 70000", ["lidar", "velodyne", "--port", "70000", "--out", "l.json"],
             mention="port"))
    # floats on the command line
    for what, args in (("--pose-error 1e9,0", ["trial", "--scene", "tin_can", "--grasps", "one_grasp.json",
                                                "--pose-error", "1e9,0", "--out", "t.json"]),
                       ("--pose-error -1,0", ["trial", "--scene", "tin_can", "--grasps", "one_grasp.json",
                                               "--pose-error", "-1,0", "--out", "t.json"]),
                       ("--pose-error nan,0", ["trial", "--scene", "tin_can", "--grasps", "one_grasp.json",
                                                "--pose-error", "nan,0", "--out", "t.json"]),
                       ("--pose-error 0,1e9", ["model", "--scene", "tin_can", "--pose-error", "0,1e9",
                                                "--max-views", "1", "--out", "m"]),
                       ("--base-error 1e9,0", ["mission", "--scene", "tin_can", "--base-error", "1e9,0",
                                                "--out", "mi"]),
                       ("--view dist 1e-9", [*scan, "v.ply", "--view", "180,30,1e-9"]),
                       ("--view dist 1e9", [*scan, "v.ply", "--view", "180,30,1e9"]),
                       ("--view nan", [*scan, "v.ply", "--view", "nan,30,1.2"]),
                       ("--view el 400", [*scan, "v.ply", "--view", "180,400,1.2"]),
                       ("--voxel 1e-9", ["plan", "cloud.ply", "--voxel", "1e-9", "--out", "p.json"]),
                       ("--voxel nan", ["plan", "cloud.ply", "--voxel", "nan", "--out", "p.json"]),
                       ("--voxel -1", ["plan", "cloud.ply", "--voxel", "-1", "--out", "p.json"]),
                       ("--bin-deg 0", ["plan", "cloud.ply", "--bin-deg", "0", "--out", "p.json"]),
                       ("--bin-deg inf", ["plan", "cloud.ply", "--bin-deg", "inf", "--out", "p.json"]),
                       ("--table nan", ["plan", "cloud.ply", "--table", "nan", "--out", "p.json"]),
                       ("--table 1e9", ["plan", "cloud.ply", "--table", "1e9", "--out", "p.json"]),
                       ("--omega nan", ["model", "--scene", "tin_can", "--omega", "nan", "--max-views", "1",
                                        "--out", "m"]),
                       ("--omega 5", ["model", "--scene", "tin_can", "--omega", "5", "--max-views", "1",
                                      "--out", "m"])):
        add(Case(f"float: {what}", args, outputs=[args[-1]], timeout=120))
    # names on the command line
    add(Case("names: plan --types ''", ["plan", "cloud.ply", "--types", "", "--out", "p.json"], mention="types"))
    add(Case("names: plan --types ','", ["plan", "cloud.ply", "--types", ",", "--out", "p.json"], mention="types"))
    add(Case("names: plan --types spherical", ["plan", "cloud.ply", "--types", "spherical", "--out", "p.json"]))
    add(Case("names: mission --grasp-types ''", ["mission", "--scene", "tin_can", "--grasp-types", "",
                                                 "--out", "mi"], mention="types"))
    add(Case("names: mission --task fly", ["mission", "--scene", "tin_can", "--task", "fly", "--out", "mi"]))
    add(Case("names: trial --object ''", ["trial", "--scene", "tin_can", "--grasps", "one_grasp.json",
                                          "--object", "", "--out", "t.json"]))
    add(Case("names: --scene ''", ["scan", "--scene", "", "--out", "x.ply"]))
    add(Case("names: trial --gripper nope", ["trial", "--scene", "tin_can", "--grasps", "one_grasp.json",
                                             "--gripper", "nope", "--out", "t.json"]))
    add(Case("argparse: unknown option", ["scan", "--scene", "tin_can", "--bogus", "--out", "x.ply"]))
    add(Case("argparse: missing --out", ["scan", "--scene", "tin_can"]))
    # new cases of the same kinds (not in the list)
    add(Case("new: --out ''", [*scan, ""], mention="directory"))
    add(Case("new: --out a very long name", [*scan, "x" * 5000 + ".ply"]))
    add(Case("new: scene-export --out .xyz", ["scene-export", "--scene", "tin_can", "--out", "s.xyz"],
             outputs=["s.xyz"], mention="extension"))
    add(Case("new: mission --out /dev/null", ["mission", "--scene", "tin_can", "--out", "/dev/null"], mention="directory"))
    add(Case("new: model --png into a directory", ["model", "--scene", "tin_can", "--max-views", "1", "--out", "m",
                                                   "--png", "outdir.ply"]))
    add(Case("new: no command", []))
    add(Case("new: --scene a directory", ["scan", "--scene", "adir.yaml", "--out", "x.ply"], mention="directory"))
    add(Case("new: --scene a FIFO without suffix", ["scan", "--scene", "fifo.yaml", "--out", "x.ply"], mention="FIFO"))
    add(Case("new: --gripper /dev/zero", ["plan", "cloud.ply", "--gripper", "/dev/zero", "--out", "p.json"],
             mention="device"))
    add(Case("new: --gripper a directory", ["plan", "cloud.ply", "--gripper", "outdir.json", "--out", "p.json"],
             mention="directory"))
    add(Case("new: config with a duplicate key", ["--config", "dup_key.yaml", "scan", "--scene", "tin_can", "--out", "x.ply"],
             mention="twice"))
    add(Case("new: config with unknown key", ["--config", "unknown_key.yaml", "scan", "--scene", "tin_can", "--out", "x.ply"],
             mention="unknown|extra|not permitted"))
    add(Case("new: config octree 1e-6 on reach", ["--config", "octree_tiny.yaml", "reach", "--scene", "tin_can",
                                                  "--grasps", "one_grasp.json", "--samples", "20", "--out", "r.json"]))
    add(Case("new: plan a cloud of one point", ["plan", "one_point.ply", "--out", "p.json"], outputs=["p.json"]))
    add(Case("new: plan a cloud far away", ["plan", "far_cloud.ply", "--out", "p.json"], outputs=["p.json"]))
    add(Case("new: plan a cloud without normals", ["plan", "no_normals.ply", "--out", "p.json"], outputs=["p.json"],
             mention="normal"))
    add(Case("new: plan a cloud with NaN", ["plan", "nan_cloud.ply", "--out", "p.json"], outputs=["p.json"],
             mention="finite"))
    add(Case("new: PCD without WIDTH", ["plan", "no_width.pcd", "--out", "p.json"], outputs=["p.json"]))
    add(Case("new: PCD with short ascii rows", ["plan", "short_rows.pcd", "--out", "p.json"], outputs=["p.json"]))
    add(Case("new: PCD compressed bomb", ["plan", "compressed_bomb.pcd", "--out", "p.json"], outputs=["p.json"]))
    add(Case("new: PLY face list bomb", ["plan", "face_bomb.ply", "--out", "p.json"], outputs=["p.json"]))
    for n, mention in (("obstacle_negative.yaml", "size|obstacle"), ("table_high.yaml", "room"),
                       ("table_negative.yaml", "floor|room|table"), ("region_outside.yaml", "region"),
                       ("scale_list2.yaml", "scale"), ("scale_zero.yaml", "scale"), ("rpy_nan.yaml", "rpy"),
                       ("mesh_fifo.yaml", "FIFO"), ("mesh_device.yaml", "device"), ("mesh_ply_bomb.yaml", None),
                       ("convex_open.yaml", None), ("obstacles_map.yaml", "obstacles"), ("room_list.yaml", "room"),
                       ("wall_low.yaml", "wall_height"), ("mesh_number.yaml", "mesh")):
        add(Case(f"new: scene {n}", ["scan", "--scene", n, "--out", "x.ply"], mention=mention, outputs=["x.ply"],
                 timeout=120))
    add(Case("new: trial on convex_open", ["trial", "--scene", "convex_open.yaml", "--grasps", "one_grasp.json",
                                           "--out", "t.json"], outputs=["t.json"], timeout=120))
    add(Case("new: grasps with a 5x5 pose", ["trial", "--scene", "tin_can", "--grasps", "g_5x5.json", "--out", "t.json"],
             outputs=["t.json"], mention="T_W_Gf"))
    add(Case("new: grasps with G_p 0.5 m back (accepted: a longer approach)", ["trial", "--scene", "tin_can",
                                                                                "--grasps", "g_gp_half.json",
                                                                                "--out", "t.json"], expect="ok"))
    add(Case("new: grasps file a bare number list", ["reach", "--scene", "tin_can", "--grasps", "g_numbers.json",
                                                     "--out", "r.json"], outputs=["r.json"]))
    add(Case("new: gripper types a list", ["plan", "cloud.ply", "--gripper", "g_types_list.yaml", "--out", "p.json"],
             outputs=["p.json"], mention="types"))
    add(Case("new: gripper frame offset far", ["plan", "cloud.ply", "--gripper", "g_offset_far.yaml", "--out", "p.json"],
             outputs=["p.json"], mention="frame_offset"))
    add(Case("new: lidar velodyne pcap a directory", ["lidar", "velodyne", "--pcap", "outdir.json", "--out", "l.json"],
             outputs=["l.json"]))
    add(Case("new: lidar velodyne pcap garbage", ["lidar", "velodyne", "--pcap", "garbage.pcd", "--out", "l.json"],
             outputs=["l.json"]))
    add(Case("new: lidar hokuyo device a directory", ["lidar", "hokuyo", "--device", "outdir.json", "--out", "l.json"],
             outputs=["l.json"]))
    add(Case("new: lidar --timeout nan", ["lidar", "hokuyo", "--device", "/dev/null", "--timeout", "nan",
                                          "--out", "l.json"], outputs=["l.json"]))
    # point-cloud files
    for n, mention in (("huge_count.ply", None), ("negative_count.ply", None), ("ascii_huge.ply", None),
                       ("truncated.ply", None), ("garbage.ply", None), ("empty.ply", "empty|PLY"),
                       ("header_only.ply", None), ("bad_property.ply", None), ("list_bomb.ply", None),
                       ("huge_count.pcd", None), ("negative_count.pcd", None), ("width_mismatch.pcd", None),
                       ("truncated.pcd", None), ("ascii_huge.pcd", None), ("garbage.pcd", None),
                       ("cloud.txt", "extension"), ("loop_a.ply", "symbolic|symlink|loop"),
                       ("adir.ply", "directory"), ("fifo.ply", "FIFO|pipe|regular"),
                       ("/dev/zero.ply", None), ("noread_cloud.ply", "permission|cannot be read|not readable"),
                       ("missing.ply", "no such file")):
        add(Case(f"cloud: plan {n}", ["plan", n, "--out", "p.json"], mention=mention, outputs=["p.json"],
                 timeout=60, unprivileged=n.startswith("noread")))
        add(Case(f"cloud: API read {n}", code=f"tg.PointCloud.read({n!r})", mention=mention, timeout=60,
                 unprivileged=n.startswith("noread")))
    # text files: scene, gripper, config, grasps
    for kind, flag, base in (("scene", ["scan", "--scene"], ["--out", "x.ply"]),
                             ("gripper", ["plan", "cloud.ply", "--gripper"], ["--out", "p.json"]),
                             ("config", ["--config"], ["scan", "--scene", "tin_can", "--out", "x.ply"]),
                             ("grasps", ["trial", "--scene", "tin_can", "--grasps"], ["--out", "t.json"])):
        ext = "json" if kind == "grasps" else "yaml"
        files = {f"latin1_{kind}.{'json' if kind == 'grasps' else 'yaml'}": "UTF-8",
                 f"nested_{kind}.{ext}": "nest|deep",
                 f"loop_a.{ext}": "symbolic|symlink|loop", f"adir.{ext}": "directory",
                 f"fifo.{ext}": "FIFO|pipe|regular",
                 f"noread_{kind if kind != 'gripper' else 'config'}.{ext}": "permission|cannot be read|not readable",
                 "/dev/zero": "device|regular"}
        if ext == "yaml":
            files.update({"multiline_bad.yaml": None, "alias_bomb.yaml": None, "python_tag.yaml": None,
                          "dangling.yaml": "no such file|dangling|symbolic"})
        for n, mention in files.items():
            if kind == "gripper" and n.startswith("noread"):
                n = "noread_config.yaml"
            if kind == "gripper" and n.startswith("nested"):
                n = "nested_gripper.yaml"
            if kind == "scene" and n.startswith("nested"):
                n = "nested_scene.yaml"
            args = [*flag, n, *base]
            add(Case(f"{kind}: {n}", args, mention=mention, outputs=[base[-1]] if base[-1] != "x.ply" else ["x.ply"],
                     timeout=60, unprivileged=n.startswith("noread")))
    # config values
    for n in ("sweep_tiny.yaml", "beams_huge.yaml", "azimuth_huge.yaml", "threads_huge.yaml", "range_huge.yaml",
              "octree_tiny.yaml", "samples_huge.yaml", "iterations_huge.yaml", "config_list.yaml",
              "config_bool_key.yaml"):
        add(Case(f"config: scan with {n}", ["--config", n, "scan", "--scene", "tin_can", "--out", "x.ply"],
                 outputs=["x.ply"], timeout=120))
    add(Case("config: velodyne with azimuth_huge", code="c=tg.load_config('azimuth_huge.yaml'); "
             "s=tg.Scene.preset('tin_can', c); s.velodyne_scan(np.eye(4))", timeout=120))
    add(Case("config: reach with samples_huge", ["--config", "samples_huge.yaml", "reach", "--scene", "tin_can",
                                                 "--grasps", "one_grasp.json", "--out", "r.json"], timeout=120))
    add(Case("config: model with views_huge", ["--config", "views_huge.yaml", "model", "--scene", "tin_can",
                                               "--max-views", "1", "--out", "m"], timeout=120))
    add(Case("config: model with objmap_tiny", ["--config", "objmap_tiny.yaml", "model", "--scene", "tin_can",
                                                "--max-views", "1", "--out", "m"], timeout=120))
    # scenes: placement and values
    for n, mention in (("off_table.yaml", "table"), ("out_of_room.yaml", "room"), ("under_floor.yaml", "floor|room"),
                       ("overlap.yaml", "overlap"), ("in_obstacle.yaml", "overlap|obstacle"),
                       ("obstacle_on_table.yaml", "overlap|obstacle"), ("big_table.yaml", "room"),
                       ("table_out.yaml", "room"), ("bool_xy.yaml", "number"), ("scene_library_null.yaml", "library"),
                       ("library_int.yaml", "library|unknown"), ("library_unknown.yaml", "teapot"),
                       ("objects_map.yaml", "list"), ("scene_list.yaml", "mapping"), ("scene_empty.yaml", None),
                       ("mesh_loop.yaml", "symbolic|loop"), ("mesh_dir.yaml", "directory"),
                       ("mesh_garbage.yaml", None), ("room_tiny.yaml", "room"), ("room_huge.yaml", "room"),
                       ("tiny_mesh.yaml", None), ("region_huge.yaml", "region"), ("name_weird.yaml", "name"),
                       ("many_objects.yaml", "objects"), ("dup_names.yaml", "name")):
        add(Case(f"scene: scan {n}", ["scan", "--scene", n, "--out", "x.ply"], mention=mention, outputs=["x.ply"],
                 timeout=120))
    add(Case("scene: trial on an open mesh", ["trial", "--scene", "open_mesh.yaml", "--grasps", "one_grasp.json",
                                              "--out", "t.json"], mention="watertight", timeout=120))
    add(Case("scene: trial on a mesh scaled 1e6", ["trial", "--scene", "huge_mesh.yaml", "--grasps",
                                                   "one_grasp.json", "--out", "t.json"], timeout=120))
    add(Case("scene: API library None", code="tg.Scene.from_spec({'objects': [{'library': None}]})",
             mention="library"))
    add(Case("scene: API xy complex", code="tg.Scene.from_spec({'objects': [{'library': 'tin_can', 'xy': [1+2j, 0]}]})"))
    # grippers
    for n, mention in (("g_boxes_huge.yaml", "constraint"), ("g_one_finger.yaml", "finger"),
                       ("g_no_fingers.yaml", "finger"), ("g_length_huge.yaml", "length"),
                       ("g_zero_dir.yaml", "direction"), ("g_approach_huge.yaml", "approach"),
                       ("g_start_far.yaml", "start"), ("g_many_fingers.yaml", "finger"),
                       ("g_no_types.yaml", "type"), ("g_neg_spacing.yaml", "spacing")):
        add(Case(f"gripper: plan {n}", ["plan", "cloud.ply", "--gripper", n, "--out", "p.json"], mention=mention,
                 outputs=["p.json"], timeout=120))
    # grasps files
    for n, mention in (("g_far.json", "T_W_Gf|room|range|far"), ("g_gp_far.json", "T_W_Gp|apart|far"),
                       ("g_empty.json", "empty"), ("g_rank_nan.json", "rank"), ("g_rank_str.json", "rank"),
                       ("g_task_rank_str.json", "rank"), ("g_unknown_type.json", "spherical"),
                       ("g_no_type.json", "type"), ("g_not_rigid.json", "rigid|rotation"),
                       ("g_shape.json", "4"), ("g_nan_pose.json", "finite|NaN"), ("g_top_number.json", "grasps"),
                       ("g_grasps_map.json", "list"), ("g_missing_pose.json", "T_W_Gf"),
                       ("g_string_pose.json", "T_W_Gf"), ("g_many.json", "grasps")):
        add(Case(f"grasps: trial {n}", ["trial", "--scene", "tin_can", "--grasps", n, "--top", "1", "--out",
                                        "t.json"], mention=mention, outputs=["t.json"], timeout=120))
        add(Case(f"grasps: reach {n}", ["reach", "--scene", "tin_can", "--grasps", n, "--samples", "20", "--out",
                                        "r.json"], mention=mention, outputs=["r.json"], timeout=120))
    # the Python API
    api = [
        ("sample_surface(10**10)", "tg.Scene.preset('tin_can').sample_surface(10**10)", "InvalidInputError"),
        ("sample_surface(-1)", "tg.Scene.preset('tin_can').sample_surface(-1)", "InvalidInputError"),
        ("sample_surface(2.5)", "tg.Scene.preset('tin_can').sample_surface(2.5)", "InvalidInputError"),
        ("sample_surface seed=-1", "tg.Scene.preset('tin_can').sample_surface(10, seed=-1)", "InvalidInputError"),
        ("scan seed=-1", "tg.Scene.preset('tin_can').scan(seed=-1)", "InvalidInputError"),
        ("scan seed=2**64", "tg.Scene.preset('tin_can').scan(seed=2**64)", "InvalidInputError"),
        ("scan seed=1.5", "tg.Scene.preset('tin_can').scan(seed=1.5)", "InvalidInputError"),
        ("scan seed='3'", "tg.Scene.preset('tin_can').scan(seed='3')", "InvalidInputError"),
        ("scan seed=True", "tg.Scene.preset('tin_can').scan(seed=True)", "InvalidInputError"),
        ("scan threads=2**40", "tg.Scene.preset('tin_can').scan(threads=2**40)", "InvalidInputError"),
        ("scan threads=-3", "tg.Scene.preset('tin_can').scan(threads=-3)", "InvalidInputError"),
        ("scan view dist 0", "tg.Scene.preset('tin_can').scan(view=(0, 30, 0.0))", "InvalidInputError"),
        ("scan view complex", "tg.Scene.preset('tin_can').scan(view=(1j, 30, 1.2))", "InvalidInputError"),
        ("cloud select 10**9", "tg.PointCloud(np.zeros((3, 3))).select([10**9])", "InvalidInputError"),
        ("cloud select -10", "tg.PointCloud(np.zeros((3, 3))).select([-10])", "InvalidInputError"),
        ("cloud select floats", "tg.PointCloud(np.zeros((3, 3))).select([0.5])", "InvalidInputError"),
        ("cloud complex", "tg.PointCloud(np.zeros((3, 3), complex))", "InvalidInputError"),
        ("cloud object dtype", "tg.PointCloud(np.array([[1, 2, 'a']], object))", "InvalidInputError"),
        ("cloud bool", "tg.PointCloud(np.ones((3, 3), bool))", "InvalidInputError"),
        ("cloud write dir", "import os; os.makedirs('wdir.ply', exist_ok=True); tg.PointCloud(np.zeros((3,3))).write('wdir.ply')",
         "FileIOError"),
        ("plan complex", "from taskgrasp import GraspPlanner, GripperModel; "
         "GraspPlanner(GripperModel.sdh()).plan((np.zeros((10, 3), complex), np.ones((10, 3))))", "InvalidInputError"),
        ("plan threads 2**40", "from taskgrasp import GraspPlanner, GripperModel; "
         "c = tg.PointCloud.read('cloud.ply'); GraspPlanner(GripperModel.sdh()).with_params(threads=2**40).plan(c)",
         "InvalidInputError"),
        ("planner with_params unknown", "from taskgrasp import GraspPlanner, GripperModel; "
         "GraspPlanner(GripperModel.sdh()).with_params(voxle=0.01)", "InvalidInputError"),
        ("plan types []", "from taskgrasp import GraspPlanner, GripperModel; "
         "c = tg.PointCloud.read('cloud.ply'); GraspPlanner(GripperModel.sdh()).plan(c, types=[])", "InvalidInputError"),
        ("plan types ''", "from taskgrasp import GraspPlanner, GripperModel; "
         "c = tg.PointCloud.read('cloud.ply'); GraspPlanner(GripperModel.sdh()).plan(c, types='')", "InvalidInputError"),
        ("gripper from_dict 1 finger lateral", "from taskgrasp import GripperModel; import yaml; "
         "d = GripperModel.sdh().to_dict(); d['types']['lateral']['fingers'] = d['types']['lateral']['fingers'][:1]; "
         "GripperModel.from_dict(d)", "InvalidInputError"),
        ("load_config nested dict", "tg.load_config(overrides={'sensors': {'hokuyo': {'beams': [[[1]]]}}})",
         "InvalidInputError"),
        ("load_config 1.5 threads", "tg.load_config(overrides={'threads': 1.5})", "InvalidInputError"),
        ("load_config given a dict as path", "tg.load_config({'threads': 1})", "InvalidInputError"),
        ("Scene.from_yaml given a dict", "tg.Scene.from_yaml({'objects': []})", "InvalidInputError"),
        ("load_grasps given None", "from taskgrasp.grasp.grasps_file import load_grasps; load_grasps(None)",
         "InvalidInputError"),
        ("robot ik seed -1", "from taskgrasp.robot import Robot; r = Robot.load(); "
         "r.ik(r.fk([0, 0.8, 0.9, 0, 0.6, 0], 'G'), seed=-1)", "InvalidInputError"),
        ("robot fk complex", "from taskgrasp.robot import Robot; Robot.load().fk([0j]*6, 'G')", "InvalidInputError"),
        ("robot fk nan", "from taskgrasp.robot import Robot; Robot.load().fk([float('nan')]*6, 'G')", "InvalidInputError"),
        ("voxel_downsample 1e-12", "from taskgrasp.perception import voxel_downsample; "
         "voxel_downsample(tg.PointCloud.read('cloud.ply'), 1e-12)", "InvalidInputError"),
        ("trial run seed -1", "from taskgrasp.physics import GraspTrial; import json; "
         "g = json.load(open('one_grasp.json'))['grasps'][0]; GraspTrial(tg.Scene.preset('tin_can'), 'sdh').run(g, seed=-1)",
         "InvalidInputError"),
        ("trial run pose_error 1e9", "from taskgrasp.physics import GraspTrial; import json; "
         "g = json.load(open('one_grasp.json'))['grasps'][0]; "
         "GraspTrial(tg.Scene.preset('tin_can'), 'sdh').run(g, pose_error=(1e9, 0))", "InvalidInputError"),
        ("simulated_mission seed 2**64", "from taskgrasp.simulation import simulated_mission; "
         "simulated_mission('tin_can', seed=2**64)", "InvalidInputError"),
        ("world octree 1e-9 res", "from taskgrasp.mapping import WorldOctree; "
         "c = tg.load_config(overrides={'world_octree': {'resolution': 1e-9}}); WorldOctree([-1,-1,-1],[1,1,1], c.world_octree)",
         "InvalidInputError"),
        ("world octree room nan", "from taskgrasp.mapping import WorldOctree; WorldOctree([np.nan,-1,-1],[1,1,1])",
         "InvalidInputError"),
        ("world octree room 1e6", "from taskgrasp.mapping import WorldOctree; WorldOctree([-1e6,-1e6,-1],[1e6,1e6,1])",
         "InvalidInputError"),
        ("object map 1e-9", "from taskgrasp.mapping import ObjectMap; "
         "c = tg.load_config(overrides={'object_map': {'resolution': 1e-9}}); ObjectMap(np.eye(4), [1, 1, 1], c.object_map)",
         "InvalidInputError"),
        ("cloud 1e30 coordinates plan", "from taskgrasp import GraspPlanner, GripperModel; "
         "p = np.random.default_rng(0).normal(size=(200, 3)) * 1e30; n = p / np.linalg.norm(p, axis=1)[:, None]; "
         "GraspPlanner(GripperModel.sdh()).plan((p, n), table=None)", "InvalidInputError"),
        ("cloud one point plan", "from taskgrasp import GraspPlanner, GripperModel; "
         "GraspPlanner(GripperModel.sdh()).plan((np.zeros((1, 3)) + [1.3, 0, 0.8], [[0, 0, 1.0]]), table=None)",
         "InvalidInputError"),
        ("cloud identical points normals", "from taskgrasp.perception import estimate_normals; "
         "estimate_normals(tg.PointCloud(np.ones((500, 3))), [0, 0, 0])", "InvalidInputError"),
        ("move_objects nan pose", "s = tg.Scene.preset('tin_can'); T = np.eye(4); T[0, 3] = np.nan; "
         "s.move_objects({'tin_can': T})", "InvalidInputError"),
        ("view_pose distance -1", "tg.Scene.preset('tin_can').scan(view=(0, 30, -1))", "InvalidInputError"),
        ("GraspTrial unknown gripper", "from taskgrasp.physics import GraspTrial; GraspTrial(tg.Scene.preset('tin_can'), 'nope')",
         "UnknownNameError"),
        ("Scene.load a directory", "import os; os.makedirs('sd', exist_ok=True); tg.Scene.load('sd')", "FileIOError"),
    ]
    for name, code, err in api:
        add(Case(f"api: {name}", code=code, error=err, timeout=120))
    return C


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", default=None, help="run the cases whose name contains this")
    ap.add_argument("--json", type=Path, default=None, help="write every case's result here")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--keep", action="store_true", help="keep the work folder")
    ap.add_argument("--package", type=Path, default=None,
                    help="folder holding another copy of the taskgrasp package to run the cases on")
    args = ap.parse_args()
    if args.package is not None:
        import sysconfig
        PY.append("-S")
        PACKAGE_ENV["PYTHONPATH"] = f"{args.package.resolve()}{os.pathsep}{sysconfig.get_paths()['purelib']}"
    selected = [c for c in cases() if args.only is None or args.only in c.name]
    root = Path(tempfile.mkdtemp(prefix="tg-campaign-"))
    fixtures = root / "fixtures"
    fixtures.mkdir()
    make_fixtures(fixtures)

    def one(ic: tuple[int, Case]) -> dict:
        i, case = ic
        work = root / f"case{i:04d}"
        shutil.copytree(fixtures, work, symlinks=True, ignore=lambda d, names: [n for n in names if n.startswith("fifo")])
        for f in ("fifo.yaml", "fifo.ply", "fifo.json", "fifo.obj"):
            os.mkfifo(work / f)
        os.chmod(work, 0o777)
        for n in os.listdir(work):
            if n.startswith("noread_"):
                os.chmod(work / n, 0)
        os.chmod(work / "readonly", 0o555)
        try:
            res = run_case(case, work)
        except Exception as exc:  # the campaign itself must go on: say which case broke it
            res = {"name": case.name, "class": "campaign-error", "detail": repr(exc)}
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
        return res

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(one, enumerate(selected)))
    counts: dict[str, int] = {}
    for r in results:
        counts[r["class"]] = counts.get(r["class"], 0) + 1
        if r["class"] not in GOOD:
            print(f"{r['class']:10s} {r['name']}: {r['detail']}")
    print(f"\n{len(results)} cases: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    if args.json:
        args.json.write_text(json.dumps({"counts": counts, "results": results}, indent=1))
    if not args.keep:
        shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
