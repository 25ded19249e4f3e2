"""The modelling loop (thesis 3.3 - 3.5): scan from the next best view, update the object map M,
add the scan to the point-cloud model, re-rank the views, until every composite rank is zero.

``ObjectModeller`` runs one view at a time (``step``) so that a state machine can interleave
grasp planning after every scan; ``run`` loops to termination or a view limit. On the simulated
robot the sensor reaches each chosen view with a pose error (the base's: a planar offset and a
yaw about the vertical), while the robot believes it is exactly at the view: the scan is taken
from the true pose and expressed from the believed one, as a real robot's would be.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any

import numpy as np
from scipy.spatial import cKDTree
from tqdm import tqdm

from taskgrasp import nbv
from taskgrasp.cloud import PointCloud
from taskgrasp.config import Config, default_config
from taskgrasp.errors import InvalidInputError, TaskgraspError, UnknownNameError
from taskgrasp.geometry import as_box, perturb_planar
from taskgrasp.localisation import object_prior_sigma
from taskgrasp.mapping import ObjectMap, WorldOctree
from taskgrasp.modelling_localise import ViewLocaliser, base_below_view, localisation_record
from taskgrasp.modelling_records import (REGISTRATIONS, AlignedScan, ModelAccuracy, ModellingResult, PoseSource,
                                         ScanDrop, ViewRecord, object_mesh)
from taskgrasp.perception import segment_table_plane
from taskgrasp.registration import (GicpTarget, RegistrationResult, TrustReason, merge_into_model, planar_search,
                                    prepare_scan, register_scans, registration_failed, transform_similarity)
from taskgrasp.surface_distance import point_mesh_distance

__all__ = ["ObjectModeller", "ViewRecord", "ModellingResult", "ModelAccuracy", "AlignedScan", "REGISTRATIONS", "ScanDrop",
           "PoseSource"]


class ObjectModeller:
    """Models the objects in an object region O, one view at a time.

    With a simulated ``scene``, O is the scene's, :meth:`step` scans it, and the truth gives
    the coverage and the registration errors. Without one (``scene=None``, a real robot),
    ``region`` = (T_W_O (4, 4), size (3,) m) gives O, the scans come from the caller through
    :meth:`integrate_scan`, and the truth-based figures are None.

    ``omega`` and ``selector`` default to the ``nbv`` section; ``pose_error`` is (max offset m,
    max yaw deg) of the simulated base error; ``registration`` one of REGISTRATIONS.

    With ``use_world`` the loop keeps a world octree W (2.7): every leaf an obstacle at first,
    the object box and the volume over the robot's start footprint freed, one Velodyne turn from
    the start pose (the robot's B = W origin, mast at ``sensors.velodyne.mast_height``) and every
    wrist scan inserted; a view whose ray to the object passes an occupied or unseen leaf of W
    before the object box is blocked (3.4.2). This stands in for the mission's Clear Room state.

    ``localise`` (needs W and the simulated scene): at every view the base is localised against
    W as the mission does at its stops (:mod:`taskgrasp.modelling_localise`), and the sensor
    reaches the view from the localised belief. None (default): on when ``localisation.enabled``,
    W is kept and there is a simulated base error to correct (``pose_error`` not zero)."""

    def __init__(self, scene: Any, config: Config | None = None, omega: float | None = None,
                 selector: str | None = None, registration: str = "none",
                 pose_error: tuple[float, float] = (0.0, 0.0), seed: int = 0, use_world: bool = True,
                 region: tuple[np.ndarray, np.ndarray] | None = None, localise: bool | None = None):
        self.config = config or default_config()
        self.scene = scene
        if scene is None and region is None:
            raise InvalidInputError("ObjectModeller needs a simulated scene or region=(T_W_O, size)")
        if scene is None and use_world:
            raise InvalidInputError("use_world takes its first Velodyne turn from the simulated scene; "
                                    "without one pass use_world=False and set .world")
        T_O, size = self.region = as_box(scene.object_region if region is None else region, "region")
        self.omega = self.config.nbv.omega if omega is None else float(omega)
        if not 0.0 <= self.omega <= 1.0:
            raise InvalidInputError(f"omega must be in [0, 1], got {self.omega!r}")
        self.selector = selector or self.config.nbv.selector
        if self.selector not in ("cr", "random", "frontier"):
            raise UnknownNameError(f"unknown NBV selector '{self.selector}' (known: cr, random, frontier)")
        if registration not in REGISTRATIONS:
            raise UnknownNameError(f"unknown registration '{registration}' (known: {', '.join(REGISTRATIONS)})")
        self.registration = registration
        if len(pose_error) != 2 or not all(math.isfinite(v) and v >= 0 for v in pose_error):
            raise InvalidInputError(f"pose_error must be (metres >= 0, degrees >= 0), got {pose_error!r}")
        self.pose_error = (float(pose_error[0]), math.radians(float(pose_error[1])))
        self.seed = int(seed)
        self._rng = np.random.default_rng(self.seed)
        self.map = ObjectMap(T_O, size, self.config)
        self.views = nbv.sample_views(T_O[:3, 3], self.config, seed=self.seed)
        self.model: PointCloud | None = None
        self.records: list[ViewRecord] = []
        self.terminated = False
        # Coverage is of the observable surface: samples on a face resting on the table (facing
        # down within a centimetre of it) can never be seen and are left out.
        self._truth: np.ndarray | None = None
        if scene is not None:
            truth, _ = scene.sample_surface(5000, seed=self.seed + 1)
            table_z = getattr(scene, "table_height", None)
            keep = np.ones(len(truth.points), bool)
            if table_z is not None:
                keep = ~((truth.normals[:, 2] < -0.9) & (truth.points[:, 2] < table_z + 0.01))
            self._truth = truth.points[keep]
        self._truth_mesh: tuple[np.ndarray, np.ndarray] | None | bool = False  # read on first accuracy()
        self.last_ranks: list[nbv.ViewRank] | None = None
        #: (N,) views a caller has ruled out (the mission: no base pose or arm plan reaches them).
        self.excluded = np.zeros(len(self.views), bool)
        self._B0: np.ndarray | None = None
        self._model_table: np.ndarray | None = None  # (n, d) of the table in the model frame
        self.world = None
        if use_world:
            self.world = WorldOctree.from_config(self.config)
            self.world.free_box(T_O, size)
            self.world.free_footprint(np.eye(4))
            T_W_V = np.eye(4)
            T_W_V[2, 3] = self.config.sensors.velodyne.mast_height
            turn = scene.velodyne_scan(T_W_V, seed=self.seed)
            self.world.insert_scan(turn, ignore_boxes=[self.world.base_box(np.eye(4))])
        auto = self.config.localisation.enabled and self.pose_error != (0.0, 0.0)
        if localise and self.world is None:
            raise InvalidInputError("localise matches the base's scans against W: it needs use_world (and a scene)")
        self._localiser = None
        if (auto if localise is None else localise) and self.world is not None:
            self._localiser = ViewLocaliser(scene, self.world, self.region, self.config, self.seed)
            self._localiser.add_returns(turn.points_W)

    # -- one view -------------------------------------------------------------------------
    def next_view(self) -> tuple[int, nbv.ViewRank | None] | None:
        """The view to scan next and its rank, or None when modelling has terminated. The first
        view is a random candidate that W does not block (nothing to rank yet, figure 3.4)."""
        if not self.records:
            open_views = np.flatnonzero(~(self.blocked_by_world(None) | self.excluded))
            if len(open_views) == 0:
                return None
            return int(open_views[self._rng.integers(len(open_views))]), None
        # A view already scanned is not offered again: from the same pose the sensor would see
        # the same surfaces (its frontier count stays up only through noise at silhouettes).
        visited = np.zeros(len(self.views), bool)
        visited[[r.view for r in self.records]] = True
        target = self.object_estimate()
        blocked = visited | self.excluded | self.blocked_by_world(target)
        ranks = nbv.rank_views(self.map, self.views, self.config, omega=self.omega, blocked=blocked,
                               target_W=target)
        self.last_ranks = ranks
        if self.selector == "cr" and nbv.terminated(ranks):
            return None
        i = nbv.select_view(ranks, self.selector, seed=self.seed + len(self.records), blocked=blocked)
        return None if i is None else (i, ranks[i])

    def step(self, choice: tuple[int, nbv.ViewRank | None] | None = None, T_W_E_true: np.ndarray | None = None,
             T_W_B: np.ndarray | None = None) -> ViewRecord | None:
        """Scan from the next best view and update M and the model; None once terminated.

        A state machine that plans the robot's motion to the view first passes the view it got
        from :meth:`next_view` as ``choice``, where the sensor really was (``T_W_E_true``, W;
        default: the view off by an error drawn from ``pose_error``) and the believed base pose
        ``T_W_B`` (W; default the origin) whose box the eye-in-hand self filter ignores in W."""
        t0 = time.perf_counter()
        if choice is None:
            choice = self.next_view()
        t_rank = time.perf_counter() - t0
        if choice is None:
            self.terminated = True
            return None
        index, rank = choice
        T_cmd = self.views[index]
        if self.scene is None:
            raise InvalidInputError("step() scans the simulated scene; without one, scan with the robot and "
                                    "pass the sweep to integrate_scan()")
        loc, t_loc, prior_sigma = None, 0.0, None
        if T_W_E_true is None:
            # The error moves the whole base: rotate about the vertical through the sensor.
            T_true = perturb_planar(T_cmd, self._rng, *self.pose_error)
            if self._localiser is not None:
                t_l = time.perf_counter()
                T_true, T_B_loc, loc, prior_sigma = self._localise_stop(T_cmd, T_true)
                T_W_B = T_B_loc if T_W_B is None else T_W_B
                t_loc = time.perf_counter() - t_l
        else:
            T_true = np.asarray(T_W_E_true, dtype=float)
        t1 = time.perf_counter()
        scan = self.scene.scan(T_W_E=T_true, seed=self.seed + 1000 + len(self.records))
        t_scan = time.perf_counter() - t1
        if len(scan.points_W) == 0:
            raise InvalidInputError(f"the scan from view {index} saw nothing")
        # What the robot measures: the returns as seen from where it believes the sensor was.
        believed = T_cmd @ np.linalg.inv(T_true)
        pts = scan.points_W @ believed[:3, :3].T + believed[:3, 3]
        origins = scan.origins_W @ believed[:3, :3].T + believed[:3, 3]
        rec = self._integrate(index, rank, pts, origins, T_true, T_W_B, t_rank, t_scan, prior_sigma)
        if self._localiser is not None and loc is not None:
            rec = dataclasses.replace(rec, localisation=loc, timing_s={**rec.timing_s, "localise": t_loc})
            self.records[-1] = rec
        return rec

    def _localise_stop(self, T_cmd: np.ndarray, T_true: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray, dict[str, Any], float | None]:
        """The stop at view T_cmd whose sensor the base error put at T_true (both W): the base
        below the view, off by the same planar motion, localises against W
        (:class:`ViewLocaliser`); the Velodyne turn goes into W from the belief it gives; the arm
        then puts the sensor at T_cmd as the robot believes it. Returns (the sensor's true pose,
        the believed base pose, the stop's record, the localised prior's 1-sigma bound at O's
        centre for :meth:`integrate_scan`'s ``prior_sigma``, None when not trusted or
        ``localisation.object_prior`` is off), as the mission's Model state gives it."""
        D = T_true @ np.linalg.inv(T_cmd)  # the base's error at this stop: a planar motion of W
        B_cmd = base_below_view(T_cmd, self.region[0][:3, 3])
        B_true = D @ B_cmd
        scans = self._localiser.stop_scans(B_true, B_cmd)  # the simulator's part
        res = self._localiser.localise(scans, B_cmd)       # the robot's: scans and W only
        B_est = res.T_W_B if res is not None and res.trusted else B_cmd
        C = B_est @ np.linalg.inv(B_cmd)
        for s in scans:
            if s.lidar == "velodyne":  # the mission's table 2.1: the turn updates W, the SICK does not
                pts, origins = s.points_W @ C[:3, :3].T + C[:3, 3], s.origins_W @ C[:3, :3].T + C[:3, 3]
                self.world.insert_scan(origins, pts, ignore_boxes=[self.world.base_box(B_est)])
                self._localiser.add_returns(pts)
        sigma = object_prior_sigma(res, self.region[0], self.config)
        return B_true @ np.linalg.inv(B_est) @ T_cmd, B_est, localisation_record(res, B_true, B_cmd), sigma

    def integrate_scan(self, choice: tuple[int, nbv.ViewRank | None], points_W: np.ndarray, origins_W: np.ndarray,
                       T_W_B: np.ndarray | None = None, T_W_E_true: np.ndarray | None = None,
                       prior_sigma: float | None = None) -> ViewRecord:
        """Registers and merges a scan the robot took from view ``choice`` (from
        :meth:`next_view`): the returns ``points_W`` and their ray origins ``origins_W``,
        (N, 3) m each, in W as the robot believes it (a :class:`RobotBackend` eye-in-hand
        scan), ``T_W_B`` the believed base pose whose box the self filter ignores in W. The same
        registration, free-space check, merge and map updates as :meth:`step`. ``T_W_E_true``
        (simulation only: where the sensor really was) adds the truth-based errors to the
        record. ``prior_sigma`` (m, > 0) is a 1-sigma bound of the believed pose's planar error
        at the object, e.g. from a trusted base localisation at this stop
        (:meth:`Localisation.sigma_at`): the registration is then only a refinement, which the
        scan keeps when it is trusted and better informed than that bound (``sigma_m``), else
        the scan is merged at its believed pose (docs/registration.md, "The localised prior");
        None: the believed pose is not known better than ``pose_error``. Raises
        InvalidInputError for an unknown view, mismatched or non-finite arrays, a scan without
        returns or a prior that is not a positive number."""
        index, rank = choice
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or not 0 <= index < len(self.views):
            raise InvalidInputError(f"integrate_scan: view index must be in 0 .. {len(self.views) - 1}, got {index!r}")
        pts = np.asarray(points_W, dtype=float)
        origins = np.asarray(origins_W, dtype=float)
        if pts.ndim != 2 or pts.shape[1:] != (3,) or origins.shape != pts.shape:
            raise InvalidInputError(f"integrate_scan: points_W and origins_W must both be (N, 3), got {pts.shape} "
                                    f"and {origins.shape}")
        if len(pts) == 0:
            raise InvalidInputError(f"integrate_scan: the scan from view {index} has no returns")
        if not (np.isfinite(pts).all() and np.isfinite(origins).all()):
            raise InvalidInputError("integrate_scan: points_W and origins_W must be finite")
        if prior_sigma is not None and (isinstance(prior_sigma, bool) or not isinstance(prior_sigma, (int, float))
                                        or not (math.isfinite(prior_sigma) and prior_sigma > 0)):
            raise InvalidInputError(f"integrate_scan: prior_sigma must be a finite number > 0 m or None, "
                                    f"got {prior_sigma!r}")
        T_true = None if T_W_E_true is None else np.asarray(T_W_E_true, dtype=float)
        return self._integrate(int(index), rank, pts, origins, T_true, T_W_B, 0.0, 0.0,
                               None if prior_sigma is None else float(prior_sigma))

    def _integrate(self, index: int, rank: nbv.ViewRank | None, pts: np.ndarray, origins: np.ndarray,
                   T_true: np.ndarray | None, T_W_B: np.ndarray | None, t_rank: float, t_scan: float,
                   prior_sigma: float | None = None) -> ViewRecord:
        """The registration, free-space check, merge and map updates of one scan (believed W);
        with the true sensor pose also the truth-based errors; ``prior_sigma`` as in
        :meth:`integrate_scan`."""
        T_cmd = self.views[index]
        base_box = None if self.world is None else self.world.base_box(np.eye(4) if T_W_B is None else T_W_B)
        believed = None if T_true is None else T_cmd @ np.linalg.inv(T_true)
        if not self.records and believed is not None:
            # The model lives in the first scan's believed frame: truth maps into it by B0.
            self._B0 = believed
        t3 = time.perf_counter()
        cloud = self._prepare(pts, origins)
        ts_cm, obj_cm, failed, t_reg, free_share, rejected = None, None, False, 0.0, None, False
        dropped, quality, retried, pose_source = None, None, False, PoseSource.registration
        if self.registration != "none" and self.model is not None and len(cloud) > 0:
            # 3.5: align the scan to the model. The ideal transform takes this scan's believed
            # frame to the model's (the first scan's believed frame): B0 inv(B_k).
            t_r = time.perf_counter()
            # The model's table is the first scan's: segmenting the merged model would fit a
            # plane to table patches that earlier registration errors left at odd places.
            plane = self._table_plane(cloud)
            source = self._above_table(cloud, plane if plane is not None else self._model_table)
            target = self._above_table(self.model, self._model_table)
            res, retried = self._register(source, target, localised=prior_sigma is not None)
            quality = res.quality
            T_used = res.T_target_source
            t_reg = time.perf_counter() - t_r
            failed = not res.converged
            if prior_sigma is not None and (self.drop_reason(res) is not None or quality.sigma_m > prior_sigma):
                # The localised pose is the better estimate: keep it (T = I); the record says so.
                pose_source, T_used, failed = PoseSource.localised, np.eye(4), False
            if believed is not None and self._B0 is not None:
                T_ideal = self._B0 @ np.linalg.inv(believed)
                ts = transform_similarity(T_used, T_ideal)
                ts_cm = 100.0 * ts
                if self._truth is not None:
                    truth_k = self._truth @ believed[:3, :3].T + believed[:3, 3]
                    obj_cm = 100.0 * transform_similarity(T_used, T_ideal, points=truth_k)
                failed = failed or registration_failed(ts, self.config.registration.failure_ts)
            moved = source.points @ T_used[:3, :3].T + T_used[:3, 3]
            # The robot's own check of the result (no ground truth): registered points where
            # earlier rays passed through free space mean a wrong alignment (a wrong peak of the
            # planar search); such a scan would smear the model, so it is not merged.
            reg = self.config.registration
            free_share = self.map.free_share(moved, reg.free_margin)
            kept = pose_source is PoseSource.localised
            dropped = None if kept else self.drop_reason(res)
            # The free-space check is for a registration's peak; a scan kept at its localised
            # pose was not moved, and its free share is M's noise at grazing faces (a can's top:
            # docs/modelling.md, "Localisation in the modelling loop").
            if dropped is None and not kept and free_share > reg.max_free_share:
                dropped = ScanDrop.free_space
            rejected = dropped is not None
            if not rejected:
                T = T_used
                cloud = cloud.transformed(T)
                pts = pts @ T[:3, :3].T + T[:3, 3]
                origins = origins @ T[:3, :3].T + T[:3, 3]
        if self.model is None:
            self._model_table = self._table_plane(cloud)
        if not rejected:
            self._merge(cloud)
        t_model = time.perf_counter() - t3 - t_reg
        t2 = time.perf_counter()
        if not rejected:
            self.map.insert_rays(origins, pts)
        if self.world is not None:
            self.world.insert_scan(origins, pts, ignore_boxes=[base_box])
            if self._localiser is not None:
                self._localiser.add_returns(pts)
        t_map = time.perf_counter() - t2
        coverage = self.coverage()
        rec = ViewRecord(
            index=len(self.records), view=index, T_W_E=T_cmd, T_W_E_true=T_true,
            cr=0.0 if rank is None else rank.cr, occupied=0 if rank is None else rank.occupied,
            frontier=0 if rank is None else rank.frontier, points=len(cloud), coverage=coverage,
            ts_cm=ts_cm, object_error_cm=obj_cm, registration_failed=failed, map_counts=self.map.counts(),
            timing_s={"rank": t_rank, "scan": t_scan, "register": t_reg, "map": t_map, "model": t_model},
            free_share=free_share, rejected=rejected, dropped=dropped, quality=quality, retried=retried,
            pose_source=pose_source, prior_sigma_m=prior_sigma,
        )
        self.records.append(rec)
        return rec

    def _register(self, source: PointCloud, target: PointCloud, window: tuple[float, float] | None = None,
                  method: str | None = None, localised: bool = False) -> tuple[RegistrationResult, bool]:
        """The loop's registration of ``source`` (the scan's points above the table) onto the
        model's, and whether it was retried: GICP from the planar search's guess; when that is
        not usable (:meth:`drop_reason`), once more from the believed pose (the identity: the
        caller's initial guess, e.g. a localised base) with ``registration.retry_distance_factor``
        times the correspondence distance, searched by the planar search instead when the first
        attempt did not use it. The retry's result stands (usable or not: the caller drops the
        scan then); the model's k-d trees and covariances are built once for both (GicpTarget).
        ``window`` (max offset m, max yaw rad) of the planar search: default the pose-error
        model's (:meth:`_initial_guess`); ``method`` default the loop's registration.
        ``localised``: the believed pose is a localised one, so the correlative search, whose
        window covers the unlocalised pose error, is not run: its wrong peaks on small objects
        would start GICP centimetres away from a pose that is millimetres off."""
        reg = self.config.registration
        params = reg.model_copy(update={"planar": reg.loop_planar})
        method = method or self.registration
        prepared = GicpTarget(target, params=params) if len(target) > 0 else target
        initial = np.eye(4) if localised else self._initial_guess(source, target, window=window)
        res = register_scans(source, prepared, method=method, params=params, initial=initial)
        if self.drop_reason(res) is None or reg.retry_distance_factor <= 1.0 and (localised or not reg.coarse.enabled):
            return res, False
        searched = reg.coarse.enabled and len(source) > 0 and len(target) > 0 and not localised
        retry_initial = (np.eye(4) if searched or localised
                         else self._initial_guess(source, target, force=True, window=window))
        wide = params.model_copy(update={"max_correspondence_distance":
                                         reg.max_correspondence_distance * reg.retry_distance_factor})
        again = register_scans(source, prepared, method=method, params=wide, initial=retry_initial)
        return again, True

    def drop_reason(self, res: RegistrationResult) -> ScanDrop | None:
        """Why the registration ``res`` may not be merged (None: it may): its quality report's
        reason when untrusted, except a registration untrusted only as degenerate when
        ``registration.merge_degenerate`` is set (the scan cannot fix its free direction, and
        the model is the same along it: a can turned about its axis)."""
        q = res.quality
        if q.trusted or (q.reason is TrustReason.degenerate and self.config.registration.merge_degenerate):
            return None
        return ScanDrop(q.reason.name)

    def align_scan(self, points_W: np.ndarray, origins_W: np.ndarray, max_offset: float, max_yaw: float
                   ) -> AlignedScan:
        """Registers a scan that is not merged (the mission's correction scan, 3.6) against the
        model as the loop registers its scans (:meth:`_register`): cropped to O and prepared,
        the points above the table, the planar search over +-``max_offset`` (m) / +-``max_yaw``
        (rad), the loop's GICP, and the same retry from the believed pose when that result is
        not usable. Returns an :class:`AlignedScan` (T_model_scan, the points used, whether it
        was retried and, by the loop's rule :meth:`drop_reason`, why it must not be used).
        Raises InvalidInputError before the first scan or when the scan has no point in O."""
        if self.model is None or len(self.model) == 0:
            raise InvalidInputError("align_scan: there is no model yet")
        cloud = self._prepare(np.asarray(points_W, float), np.asarray(origins_W, float))
        if len(cloud) == 0:
            raise InvalidInputError("align_scan: the scan has no point inside the object region O")
        plane = self._table_plane(cloud)
        source = self._above_table(cloud, plane if plane is not None else self._model_table)
        target = self._above_table(self.model, self._model_table)
        method = self.registration if self.registration != "none" else "gicp3p"
        res, retried = self._register(source, target, window=(float(max_offset), float(max_yaw)), method=method)
        return AlignedScan(res, source, target, retried, self.drop_reason(res))

    @property
    def localises(self) -> bool:
        """Whether the loop localises its base against W at every view (``localise``)."""
        return self._localiser is not None

    @property
    def first_base_pose(self) -> np.ndarray | None:
        """The believed base pose T_W_B of the first merged scan (the model's frame is that
        scan's), None before it."""
        return None if self._B0 is None else self._B0.copy()

    @property
    def table_plane(self) -> np.ndarray | None:
        """The table plane (n, d) with n . p + d = 0 (model frame, unit n pointing up), segmented
        from the first scan; None before it or when that scan held no table."""
        return None if self._model_table is None else self._model_table.copy()

    def blocked_by_world(self, target: np.ndarray | None) -> np.ndarray:
        """(N,) views whose line of sight to the object (``target``, else the box centre) passes
        an occupied or unseen leaf of W before the object box; all False without W."""
        if self.world is None:
            return np.zeros(len(self.views), bool)
        T_O, size = self.region
        aim = T_O[:3, 3] if target is None else target
        return np.array([self.world.ray_blocked_before_box(T[:3, 3], aim, T_O, size) for T in self.views])

    def object_estimate(self) -> np.ndarray | None:
        """Centroid (W) of the model's points above the table: where the NBV ranking's
        zero-information ray aims (3.4.2). None before any object point is seen."""
        if self.model is None or len(self.model) == 0:
            return None
        pts = self.model.points
        if self._model_table is not None:
            # Above the table the first scan segmented (the robot's own estimate of it).
            pts = pts[pts @ self._model_table[:3] + self._model_table[3] > 0.015]
        return pts.mean(axis=0) if len(pts) else None

    def _prepare(self, pts: np.ndarray, origins: np.ndarray) -> PointCloud:
        """The scan's points inside O through the appendix-B pipeline (voxel filter, outlier
        removal, normals oriented to the sensor): registration.prepare_scan."""
        inside = self._inside_region(pts)
        if not np.any(inside):
            return PointCloud(np.zeros((0, 3)), np.zeros((0, 3)))
        return prepare_scan(PointCloud(pts[inside]), origins[inside], config=self.config).cloud

    def _inside_region(self, pts: np.ndarray) -> np.ndarray:
        """(N,) whether each point (N, 3, W) lies inside the object region O."""
        T_O, size = self.region
        rel = (pts - T_O[:3, 3]) @ T_O[:3, :3]
        return np.all(np.abs(rel) <= np.asarray(size) / 2, axis=1)

    def _initial_guess(self, source: PointCloud, target: PointCloud, force: bool = False,
                       window: tuple[float, float] | None = None) -> np.ndarray:
        """GICP's starting T_model_scan: the believed pose (identity) refined by the correlative
        x / y / yaw search of ``registration.coarse`` when it is enabled. Its window is what the
        pose-error model allows between two views, each off by up to the offset and the yaw
        (about the sensor, so the object, up to ``nbv.outer_radius`` away, moves by range x
        sin yaw): +-2 (offset + range x sin yaw) plus a step, +-(2 yaw + a step). At 15 cm /
        5 deg that is +-0.57 m, far beyond GICP's 12.5 cm correspondence distance. ``force``
        runs the search even when it is disabled (the retry of an untrusted registration);
        ``window`` = (max offset m, max yaw rad) replaces the window derived here."""
        cc = self.config.registration.coarse
        if not (cc.enabled or force) or len(source) == 0 or len(target) == 0:
            return np.eye(4)
        if window is not None:
            return planar_search(source, target, config=self.config, max_offset=window[0],
                                 max_yaw=window[1]).T_target_source
        offset, yaw = self.pose_error
        reach = 2.0 * (offset + self.config.nbv.outer_radius * math.sin(yaw)) + cc.offset_step
        return planar_search(source, target, config=self.config, max_offset=reach,
                             max_yaw=2.0 * yaw + cc.yaw_step).T_target_source

    def _table_plane(self, cloud: PointCloud) -> np.ndarray | None:
        """The table plane (n, d) of one prepared scan (RANSAC, ``perception.table``), or None
        when the scan holds none (a view that saw only the object, or too few points)."""
        table = self.config.perception.table
        try:
            return segment_table_plane(cloud, distance_threshold=table.distance_threshold,
                                       max_iterations=table.max_iterations, max_tilt=table.max_tilt,
                                       seed=self.seed).plane
        except TaskgraspError:  # "no plane found" is an Error, too few points an InvalidInputError
            return None

    def _above_table(self, cloud: PointCloud, plane: np.ndarray | None) -> PointCloud:
        """The points of ``cloud`` more than ``perception.table.distance_threshold`` above
        ``plane``, which registration uses when ``registration.exclude_table`` is set: the table
        patch inside O is the same square at every believed pose, so it pins GICP to the odometry
        guess. The whole cloud when the option is off, there is no plane or nothing is above it."""
        if not self.config.registration.exclude_table or plane is None or len(cloud) == 0:
            return cloud
        keep = cloud.points @ plane[:3] + plane[3] > self.config.perception.table.distance_threshold
        if not np.any(keep):
            return cloud
        return PointCloud(cloud.points[keep], cloud.normals[keep])

    def _merge(self, cloud: PointCloud) -> None:
        if len(cloud) > 0:
            self.model = merge_into_model(self.model, cloud, config=self.config)

    def coverage(self, tolerance: float = 0.01) -> float | None:
        """Fraction of true-surface samples of the objects (the faces resting on the table left
        out) within ``tolerance`` (m) of a model point (0 before any scan; None without a
        simulated scene). The model lives in the frame the first scan was believed to be taken
        in, so the samples are mapped there."""
        if self._truth is None:
            return None
        if self.model is None or len(self.model) == 0:
            return 0.0
        B0 = np.eye(4) if self._B0 is None else self._B0
        truth = self._truth @ B0[:3, :3].T + B0[:3, 3]
        d, _ = cKDTree(self.model.points).query(truth, distance_upper_bound=tolerance)
        return float(np.mean(np.isfinite(d)))

    def accuracy(self) -> ModelAccuracy | None:
        """The model's distance to the true surface (:class:`ModelAccuracy`; None without a
        simulated scene). The points: the model's inside O and more than
        ``perception.table.distance_threshold`` above the table plane the first scan segmented
        (the object as the robot sees it; the true table mapped into the model's frame when the
        scan held none); the truth: the objects' meshes mapped into the model's frame by B0 as
        :meth:`coverage` maps its samples; exact point-to-mesh distances, so no sampling
        spacing inflates them."""
        if self._truth_mesh is False:  # the simulator's meshes are merged once, when first asked for
            self._truth_mesh = None if self.scene is None else object_mesh(self.scene)
        if self._truth_mesh is None:
            return None
        if self.model is None or len(self.model) == 0:
            return ModelAccuracy.of(np.zeros(0))
        B0 = np.eye(4) if self._B0 is None else self._B0
        V, F = self._truth_mesh
        V = V @ B0[:3, :3].T + B0[:3, 3]
        pts = self.model.points
        keep = self._inside_region(pts)
        plane = self._model_table
        if plane is None and getattr(self.scene, "table_plane", None) is not None:
            n, d = np.asarray(self.scene.table_plane[:3], float), float(self.scene.table_plane[3])
            n_m = B0[:3, :3] @ n
            plane = np.concatenate([n_m, [d - n_m @ B0[:3, 3]]])
        if plane is not None:
            keep &= pts @ plane[:3] + plane[3] > self.config.perception.table.distance_threshold
        return ModelAccuracy.of(point_mesh_distance(pts[keep], V, F))

    def run(self, max_views: int = 10, progress: bool = False) -> ModellingResult:
        """Steps until termination or ``max_views`` scans."""
        if max_views < 1:
            raise InvalidInputError("max_views must be >= 1")
        bar = None
        if progress:
            bar = tqdm(total=max_views, desc="modelling", unit="view")
        while len(self.records) < max_views:
            rec = self.step()
            if rec is None:
                break
            if bar is not None:
                bar.update(1)
                bar.set_postfix(coverage=f"{rec.coverage:.2f}")
        if bar is not None:
            bar.close()
        cov = [r.coverage for r in self.records]
        first = lambda thr: next((i + 1 for i, c in enumerate(cov) if c >= thr), None)  # noqa: E731
        return ModellingResult(self.records, cov[-1] if cov else 0.0, self.terminated, first(0.9), first(0.95),
                               self.model, self.accuracy())
