"""Shared fixtures of the taskgrasp Python tests.

Scenes and scans are session-scoped: building a preset takes milliseconds and a Hokuyo sweep
about 0.03 s, but normal estimation over a whole scan takes ~0.5 s, so each is made once.
Fixtures hand out read-only data; tests must not modify them.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import taskgrasp as tg

#: Hokuyo without range noise: every return lies exactly on a true surface.
NOISELESS = {"sensors": {"hokuyo": {"range_sigma": 0.0}}}


def run_python(code: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter of this venv (isolates crashes and import order)."""
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=timeout)


def box_bounds_O(obj) -> tuple[np.ndarray, np.ndarray]:
    """Bounding box (lo, hi) of a library object in its frame O: origin at the centre of the
    bottom face, +z up (object_library.hpp)."""
    d = np.asarray(obj.dimensions, dtype=float)
    return np.array([-d[0] / 2, -d[1] / 2, 0.0]), np.array([d[0] / 2, d[1] / 2, d[2]])


def to_frame(T_W_O: np.ndarray, points_W: np.ndarray) -> np.ndarray:
    """Points in W mapped into O."""
    R, t = T_W_O[:3, :3], T_W_O[:3, 3]
    return (points_W - t) @ R


def angles_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise angle between unit vectors (deg)."""
    return np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", a, b), -1.0, 1.0)))


@pytest.fixture(scope="session")
def noiseless_config() -> tg.Config:
    return tg.load_config(overrides=NOISELESS)


@pytest.fixture(scope="session")
def tin_can_scene() -> tg.Scene:
    return tg.Scene.preset("tin_can")


@pytest.fixture(scope="session")
def box_scene() -> tg.Scene:
    return tg.Scene.preset("box")


@pytest.fixture(scope="session")
def box_scene_noiseless(noiseless_config) -> tg.Scene:
    return tg.Scene.preset("box", noiseless_config)


@pytest.fixture(scope="session")
def tin_can_scene_noiseless(noiseless_config) -> tg.Scene:
    return tg.Scene.preset("tin_can", noiseless_config)


@pytest.fixture(scope="session")
def box_scan(box_scene) -> tg.Scan:
    """Default view, default noise, seed 1."""
    return box_scene.scan(seed=1)


@pytest.fixture(scope="session")
def box_scan_noiseless(box_scene_noiseless) -> tg.Scan:
    """Same rays as ``box_scan`` (default view, seed 1) without range noise."""
    return box_scene_noiseless.scan(seed=1)


@pytest.fixture(scope="session")
def tin_can_scan(tin_can_scene) -> tg.Scan:
    return tin_can_scene.scan(seed=1)


@pytest.fixture(scope="session")
def box_mesh_files(tmp_path_factory) -> dict[str, Path]:
    """A 100 x 60 x 40 mm box (corner at the origin, units mm) written as OBJ, STL and PLY by
    Open3D, plus a 50 x 60 x 40 mm half box (a convex part) as OBJ."""
    import open3d

    folder = tmp_path_factory.mktemp("meshes")
    box = open3d.geometry.TriangleMesh.create_box(100.0, 60.0, 40.0)
    box.compute_triangle_normals()  # the STL writer needs them
    files = {}
    for ext in ("obj", "stl", "ply"):
        path = folder / f"box_mm.{ext}"
        assert open3d.io.write_triangle_mesh(str(path), box)
        files[ext] = path
    half = open3d.geometry.TriangleMesh.create_box(50.0, 60.0, 40.0)
    half.compute_triangle_normals()
    files["half"] = folder / "half_mm.obj"
    assert open3d.io.write_triangle_mesh(str(files["half"]), half)
    return files


# -- grasp planner (test_grasp_*.py) ---------------------------------------------------------
# Clouds sampled on the true surfaces (exact outward normals), a few thousand points, so that
# a full SDH plan takes well under a second.

#: Points per sampled object cloud of the grasp tests.
GRASP_CLOUD_POINTS = 3000


@pytest.fixture(scope="session")
def box_surface(box_scene) -> tuple[tg.PointCloud, np.ndarray]:
    """3000 points (seed 1) on the preset box (0.09 x 0.06 x 0.15 m) with true normals, and
    their element ids."""
    return box_scene.sample_surface(GRASP_CLOUD_POINTS, seed=1)


@pytest.fixture(scope="session")
def tin_can_surface(tin_can_scene) -> tuple[tg.PointCloud, np.ndarray]:
    """3000 points (seed 1) on the standing tin can (d 0.105 m, h 0.22 m) with true normals."""
    return tin_can_scene.sample_surface(GRASP_CLOUD_POINTS, seed=1)


@pytest.fixture(scope="module")
def quick_config(tmp_path_factory):
    """A --config overlay for the CLI tests: force closure for the best 30 contact sets only."""
    path = tmp_path_factory.mktemp("cfg") / "quick.yaml"
    path.write_text("grasp:\n  quality_limit: 30\n")
    return path
