"""The localised prior (docs/registration.md, "The localised prior"): with the base localised at
the stop, the modelling loop keeps the believed pose when the object registration is untrusted
or less informed than the localisation, and keeps the registration when it is better informed;
the two 1-sigma bounds it compares have known answers."""

import math

import numpy as np
import pytest

import taskgrasp as tg
from taskgrasp.errors import InvalidInputError
from taskgrasp.localisation import Localisation, LocalisationStatus
from taskgrasp.modelling import ObjectModeller, PoseSource, ScanDrop
from taskgrasp.registration import RegistrationQuality, Trust, TrustReason


def _quality(rmse, inliers, info):
    return RegistrationQuality(rmse, 1.0, inliers, np.asarray(info, float), np.array([1.0, 0, 0]), 1.0, 0.05,
                               Trust.trusted, TrustReason.ok)


def _localisation(status, rmse, inliers, info, T_W_B=None):
    T = np.eye(4) if T_W_B is None else T_W_B
    return Localisation(status, T, T, np.zeros(3), np.zeros(3), 1.0, rmse, 0.9, np.asarray(info, float),
                        np.array([1.0, 0, 0]), 1000, 1000, inliers, 5)


def test_the_registration_bound_is_the_rms_over_the_root_of_the_weakest_information():
    assert _quality(0.01, 100, [0.01, 0.5, 0.9]).sigma_m == pytest.approx(0.01)  # 0.01 / sqrt(100 x 0.01)
    assert _quality(0.004, 400, [0.25, 0.5, 0.9]).sigma_m == pytest.approx(0.004 / 10.0)
    assert _quality(0.01, 0, [0.0, 0.0, 0.0]).sigma_m == math.inf  # nothing matched
    assert _quality(0.01, 50, [0.0, 0.2, 0.3]).sigma_m == math.inf  # a free direction


def test_the_localisation_bound_grows_with_the_distance_and_is_infinite_when_untrusted():
    loc = _localisation(LocalisationStatus.trusted, 0.02, 400, [0.01, 0.1, 0.2])  # 0.02 / sqrt(4) = 1 cm
    assert loc.sigma_at(0.0) == pytest.approx(0.01)
    assert loc.sigma_at(1.5) == pytest.approx(0.025)  # offset plus yaw x distance
    bad = _localisation(LocalisationStatus.degenerate, 0.02, 400, [0.01, 0.1, 0.2])
    assert bad.sigma_at(1.0) == math.inf
    for distance in (-0.1, math.nan, math.inf):
        with pytest.raises(InvalidInputError):
            loc.sigma_at(distance)


def _believed_scan(m: ObjectModeller, index: int):
    """The scan from view ``index`` with the sensor exactly where it was believed (a localised base)."""
    T = m.views[index]
    scan = m.scene.scan(T_W_E=T, seed=m.seed + 1000 + len(m.records))
    return scan.points_W, scan.origins_W, T


def _two_scans(scene_name: str, prior: float | None):
    m = ObjectModeller(tg.Scene.load(scene_name), registration="gicp3p", pose_error=(0.0, 0.0), seed=0)
    first = m.next_view()
    pts, origins, T = _believed_scan(m, first[0])
    m.integrate_scan(first, pts, origins, T_W_E_true=T)
    second = m.next_view()
    pts, origins, T = _believed_scan(m, second[0])
    return m, m.integrate_scan(second, pts, origins, T_W_E_true=T, prior_sigma=prior)


def test_a_small_object_keeps_its_localised_pose_instead_of_being_dropped():
    # An orange (7 cm) holds a few dozen points above the table per scan: fewer than GICP's
    # min_points, so without the prior the scan is dropped and the model stalls at one view.
    m0, without = _two_scans("orange", None)
    assert without.rejected and without.dropped is ScanDrop.too_few_points
    assert without.pose_source is PoseSource.registration
    m1, with_prior = _two_scans("orange", 0.003)
    assert not with_prior.rejected and with_prior.dropped is None
    assert with_prior.pose_source is PoseSource.localised and with_prior.prior_sigma_m == 0.003
    assert with_prior.object_error_cm == pytest.approx(0.0, abs=1e-6)  # merged exactly where it was
    assert with_prior.coverage > without.coverage
    assert with_prior.to_dict()["pose_source"] == "localised"


def test_the_better_informed_estimate_wins():
    # A box's second scan: GICP's bound is about 8 mm (279 inliers). A 5 cm prior loses to it, a
    # 2 mm prior (what a trusted localisation leaves) beats it, and the scan merges exactly.
    _, loose = _two_scans("box", 0.05)
    assert loose.pose_source is PoseSource.registration and loose.quality.sigma_m < 0.05
    _, tight = _two_scans("box", 0.002)
    assert tight.quality.sigma_m > 0.002
    assert tight.pose_source is PoseSource.localised and not tight.rejected
    assert tight.object_error_cm == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("prior", [0.0, -0.01, math.nan, math.inf, "1 cm", True])
def test_a_bad_prior_is_refused_and_changes_nothing(prior):
    m = ObjectModeller(tg.Scene.load("orange"), pose_error=(0.0, 0.0), seed=0)
    first = m.next_view()
    pts, origins, _ = _believed_scan(m, first[0])
    with pytest.raises(InvalidInputError):
        m.integrate_scan(first, pts, origins, prior_sigma=prior)
    assert m.records == [] and m.model is None


def test_the_mission_gives_the_prior_only_while_the_stop_is_localised_and_the_object_untouched():
    from types import SimpleNamespace

    from taskgrasp.config import default_config
    from taskgrasp.mission.model_state import _prior_sigma

    T_O = np.eye(4)
    T_O[:3, 3] = (2.0, 0.0, 0.8)
    base = np.eye(4)
    base[:3, 3] = (0.5, 0.0, 0.0)  # 1.5 m from O's centre
    loc = _localisation(LocalisationStatus.trusted, 0.02, 400, [0.01, 0.1, 0.2], T_W_B=base)
    ctx = SimpleNamespace(config=default_config(), localised=loc, object_region=(T_O, np.full(3, 0.4)),
                          object_handled=False)
    assert _prior_sigma(ctx) == pytest.approx(0.025)
    ctx.object_handled = True  # a lift was tried: the object may have moved
    assert _prior_sigma(ctx) is None
    ctx.object_handled, ctx.localised = False, None  # the base moved since its localisation
    assert _prior_sigma(ctx) is None
    ctx.localised = _localisation(LocalisationStatus.poor_fit, 0.02, 400, [0.01, 0.1, 0.2], T_W_B=base)
    assert _prior_sigma(ctx) is None
    ctx.localised = loc
    ctx.config = ctx.config.model_copy(update={"localisation": ctx.config.localisation.model_copy(
        update={"object_prior": False})})
    assert _prior_sigma(ctx) is None


def test_the_prior_is_taken_at_the_objects_distance_from_the_localised_base():
    from taskgrasp.config import default_config
    from taskgrasp.localisation import object_prior_sigma

    base = np.eye(4)
    base[:3, 3] = (1.0, 1.0, 0.0)
    T_O = np.eye(4)
    T_O[:3, 3] = (1.0, 3.0, 0.8)  # 2 m away in the floor plane (its height does not count)
    loc = _localisation(LocalisationStatus.trusted, 0.02, 400, [0.01, 0.1, 0.2], T_W_B=base)
    cfg = default_config()
    assert object_prior_sigma(loc, T_O, cfg) == pytest.approx(0.01 * 3.0)
    assert object_prior_sigma(None, T_O, cfg) is None
    assert object_prior_sigma(_localisation(LocalisationStatus.trusted, 0.02, 0, [0.0, 0.1, 0.2], T_W_B=base),
                              T_O, cfg) is None  # no information: no bound
    off = cfg.model_copy(update={"localisation": cfg.localisation.model_copy(update={"object_prior": False})})
    assert object_prior_sigma(loc, T_O, off) is None
