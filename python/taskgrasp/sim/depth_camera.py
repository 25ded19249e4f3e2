"""A simulated depth camera (Kinect-like) and a Velodyne cloud as the sensors write them: the
test data of raw-cloud planning (docs/raw_clouds.md).

Depth camera: a pinhole camera (``sensors.depth_camera`` intrinsics) casting one ray a pixel
through the scene's Embree ray caster. Its cloud is organised (height x width, row-major), in the
camera frame C (z forward along the optical axis, x right, y down: the camera convention of ROS
and PCL), NaN where a pixel has no return (nothing hit, depth outside [min_range, max_range], a
surface more oblique than ``max_incidence_deg``), with no normals. The depth noise is Gaussian
along the ray with sigma = a * z^2 (z the depth, m): the quadratic growth of a structured-light
camera's random error measured by Khoshelham & Elberink 2012 ("Accuracy and resolution of Kinect
depth data for indoor mapping applications", Sensors 12(2)), about 4 cm at 5 m, a = 0.0016 / m.

Velodyne: one turn of the mast HDL-32E (sim/lidar.py) in its own frame V (x forward, z up),
unorganised, the sparse cloud a lidar driver writes."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from taskgrasp import _core
from taskgrasp.config import Config, default_config
from taskgrasp.config.sections import DepthCamera
from taskgrasp.errors import InvalidInputError
from taskgrasp.geometry import as_pose
from taskgrasp.inputs import as_seed
from taskgrasp.sim.scene import Scene

__all__ = ["DepthImage", "SensorCloud", "camera_pose", "depth_view", "velodyne_cloud", "write_sensor_pcd"]


def camera_pose(eye_W: ArrayLike, target_W: ArrayLike, up_W: ArrayLike = (0.0, 0.0, 1.0)) -> np.ndarray:
    """T_W_C of a camera at ``eye_W`` looking at ``target_W`` (m, W), camera convention (z along
    the optical axis, x right, y down, no roll about the optical axis w.r.t. ``up_W``). Raises
    InvalidInputError when eye and target coincide or the view is along ``up_W``."""
    eye, target, up = (np.asarray(v, dtype=float).reshape(3) for v in (eye_W, target_W, up_W))
    z = target - eye
    if not np.all(np.isfinite(z)) or np.linalg.norm(z) < 1e-9:
        raise InvalidInputError("camera_pose: eye and target must be finite and apart")
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-6:
        raise InvalidInputError("camera_pose: the view is along up; the camera's roll is undefined")
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, eye
    return T


def _quaternion_wxyz(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method, stable for all R)."""
    t = np.trace(R)
    if t > 0:
        s = 2.0 * np.sqrt(t + 1.0)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0] * 4
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q)


@dataclass(frozen=True, eq=False)
class SensorCloud:
    """A sensor's cloud as written: ``points`` (width*height, 3) m in the sensor frame S (NaN for
    no return), ``width`` x ``height`` (height 1: unorganised), ``T_W_S`` the sensor pose (ground
    truth), ``element_ids`` the scene element each point hit (-1: none), ``true_normals_W``."""

    points: np.ndarray
    width: int
    height: int
    T_W_S: np.ndarray
    element_ids: np.ndarray
    true_normals_W: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        """Mask of the points with a return."""
        return np.all(np.isfinite(self.points), axis=1)

    def points_W(self) -> np.ndarray:
        """The points in W (NaN kept)."""
        return self.points @ self.T_W_S[:3, :3].T + self.T_W_S[:3, 3]

    def write_pcd(self, path: str | Path, frame: str = "sensor", float32: bool = True) -> None:
        """Binary PCD, organised as captured, NaN kept, x y z only. ``frame`` "sensor": points in
        S with VIEWPOINT 0 0 0 1 0 0 0 (what a driver writes); "world": points in W with VIEWPOINT
        the sensor pose T_W_S (what a mapping tool writes)."""
        write_sensor_pcd(path, self, frame, float32)


@dataclass(frozen=True, eq=False)
class DepthImage(SensorCloud):
    """A depth camera's organised cloud (``SensorCloud`` with S = C, the camera frame) and the
    intrinsics it was taken with (``K`` (3, 3), px)."""

    K: np.ndarray = None  # type: ignore[assignment]

    @property
    def depth(self) -> np.ndarray:
        """(height, width) depth image z (m), NaN for no return."""
        return self.points[:, 2].reshape(self.height, self.width)


def write_sensor_pcd(path: str | Path, cloud: SensorCloud, frame: str = "sensor", float32: bool = True) -> None:
    """See :meth:`SensorCloud.write_pcd`. Raises InvalidInputError for another frame name,
    FileIOError when the file cannot be written."""
    if frame == "sensor":
        pts, origin, q = cloud.points, np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0])
    elif frame == "world":
        pts, origin, q = cloud.points_W(), cloud.T_W_S[:3, 3], _quaternion_wxyz(cloud.T_W_S[:3, :3])
    else:
        raise InvalidInputError(f"frame must be 'sensor' or 'world', got {frame!r}")
    try:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _core.FileIOError(f"cannot create the folder of '{path}': {exc.strerror}") from None
    _core.write_raw_pcd(str(path), np.ascontiguousarray(pts, dtype=np.float64), int(cloud.width),
                        int(cloud.height), origin, q, bool(float32))


def _pixel_rays(cam: DepthCamera) -> np.ndarray:
    """(H*W, 3) ray directions in C through each pixel centre, row-major, z = 1."""
    u, v = np.meshgrid(np.arange(cam.width, dtype=float), np.arange(cam.height, dtype=float))
    return np.column_stack([((u - cam.cx) / cam.fx).ravel(), ((v - cam.cy) / cam.fy).ravel(),
                            np.ones(cam.width * cam.height)])


def depth_view(scene: Scene, T_W_C: ArrayLike | None = None, view: Sequence[float] | None = None,
               seed: int = 0, config: Config | None = None, threads: int | None = None) -> DepthImage:
    """One depth image of ``scene`` from the camera pose ``T_W_C`` (camera convention), or from
    ``view`` = (azimuth deg, elevation deg, distance m) around the object region's centre,
    looking at it. ``seed`` draws the depth noise. Raises InvalidInputError for both or neither
    pose, or a bad pose."""
    cfg = config or default_config()
    cam = cfg.sensors.depth_camera
    if (T_W_C is None) == (view is None):
        raise InvalidInputError("depth_view: give either T_W_C or view")
    if T_W_C is None:
        az, el, dist = (float(v) for v in view)  # type: ignore[union-attr]
        T_E = scene.view_pose(az, el, dist)
        centre = scene.object_region[0][:3, 3]
        T_W_C = camera_pose(T_E[:3, 3], centre)
    T = as_pose(T_W_C, "T_W_C")
    rays_C = _pixel_rays(cam)
    dirs_W = rays_C @ T[:3, :3].T
    n = rays_C.shape[0]
    # t along the unit ray; a depth of max_range is at most max_range * |ray| along it.
    t_max = cam.max_range * float(np.max(np.linalg.norm(rays_C, axis=1)))
    hits = scene.ray_caster.cast(np.tile(T[:3, 3], (n, 1)), dirs_W, 0.0, t_max,
                                 cfg.threads if threads is None else int(threads))
    t = np.asarray(hits.distance)
    ids = np.asarray(hits.element_id, dtype=np.int64).copy()
    normals_W = np.asarray(hits.normal)
    unit_C = rays_C / np.linalg.norm(rays_C, axis=1, keepdims=True)
    hit = (ids >= 0) & np.isfinite(t)
    z = np.where(hit, t, 0.0) * unit_C[:, 2]
    rng = np.random.default_rng(as_seed(seed))
    z_noisy = z + rng.standard_normal(n) * cam.noise_a * z ** 2
    with np.errstate(invalid="ignore"):
        cos_inc = np.abs(np.einsum("ij,ij->i", normals_W, dirs_W / np.linalg.norm(dirs_W, axis=1, keepdims=True)))
        # The window applies to the measured depth, as the camera reports it.
        ok = hit & (z_noisy >= cam.min_range) & (z_noisy <= cam.max_range) & (cos_inc >= np.cos(cam.max_incidence))
    pts = np.full((n, 3), np.nan)
    pts[ok] = rays_C[ok] * z_noisy[ok, None]  # rays_C has z = 1: the point at depth z_noisy
    ids[~ok] = -1
    normals_W = np.where(ok[:, None], normals_W, np.nan)
    K = np.array([[cam.fx, 0.0, cam.cx], [0.0, cam.fy, cam.cy], [0.0, 0.0, 1.0]])
    return DepthImage(pts, int(cam.width), int(cam.height), T, ids, normals_W, K)


def velodyne_cloud(scene: Scene, T_W_V: ArrayLike, seed: int = 0, threads: int | None = None) -> SensorCloud:
    """One Velodyne turn from ``T_W_V`` (x forward, z up) as the sparse, unorganised cloud its
    driver writes: the returns in V (Scene.velodyne_scan's noise and range model)."""
    T = as_pose(T_W_V, "T_W_V")
    scan = scene.velodyne_scan(T, seed=seed, threads=threads)
    pts_V = (scan.points_W - T[:3, 3]) @ T[:3, :3]
    return SensorCloud(pts_V, len(pts_V), 1, T, scan.element_ids, scan.true_normals_W)
