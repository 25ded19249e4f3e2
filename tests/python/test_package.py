"""The package as installed: taskgrasp and Open3D share one process in either import order
(both bring native libraries: Embree/TBB, PCL, Eigen), and the console script exists."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from conftest import run_python

# Uses both libraries after importing them: a taskgrasp scan, an Open3D voxel filter and
# normal estimation on it, and the Open3D cloud back into taskgrasp.
_USE_BOTH = """
import numpy as np
s = taskgrasp.Scene.preset("box")
scan = s.scan(seed=0)
cloud = taskgrasp.PointCloud(scan.points_W)
o = cloud.to_open3d()
assert len(o.points) == len(scan) > 100000, len(o.points)
d = o.voxel_down_sample(0.05)
n = len(d.points)
# a 6 x 6 m room seen by one sweep: thousands of 5 cm voxels, far fewer than the points
assert 1000 < n < len(scan) // 4, n
lo, hi = scan.points_W.min(0), scan.points_W.max(0)
dp = np.asarray(d.points)
assert np.all(dp >= lo - 1e-9) and np.all(dp <= hi + 1e-9)
d.estimate_normals()
back = taskgrasp.PointCloud.from_open3d(d)
assert len(back) == n and back.has_normals
assert np.allclose(np.linalg.norm(back.normals, axis=1), 1.0)
print("OK", n)
"""


@pytest.mark.parametrize("order", [("open3d", "taskgrasp"), ("taskgrasp", "open3d")],
                         ids=["open3d_first", "taskgrasp_first"])
def test_import_with_open3d_in_both_orders(order):
    code = f"import {order[0]}\nimport {order[1]}\n" + _USE_BOTH
    r = run_python(code)
    assert r.returncode == 0, f"exit {r.returncode}\nstdout:\n{r.stdout}\nstderr:\n{r.stderr[-3000:]}"
    assert r.stdout.startswith("OK")


def test_console_script_exists_and_help_exits_zero():
    script = Path(sys.executable).parent / "taskgrasp"
    assert script.is_file(), f"no console script at {script}"
    r = subprocess.run([str(script), "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    for command in ("scenes", "scan", "scene-export"):
        assert command in r.stdout


def test_public_names():
    import taskgrasp as tg

    for name in tg.__all__:
        assert hasattr(tg, name), name
    assert issubclass(tg.InvalidInputError, ValueError)
    assert issubclass(tg.InvalidInputError, tg.TaskgraspError)
    for sub in (tg.UnknownNameError, tg.MalformedFileError, tg.ResourceLimitError):
        assert issubclass(sub, tg.InvalidInputError)
    assert issubclass(tg.FileIOError, OSError) and issubclass(tg.FileIOError, tg.TaskgraspError)
    assert not issubclass(tg.FileIOError, ValueError)
