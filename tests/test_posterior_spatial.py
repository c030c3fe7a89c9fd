"""The varying-speed estimate's posterior, drawn by perturbation through its own solver.

The draws' covariance is checked against the exact posterior covariance of a
small problem formed densely; on simulated drives (roadfrf's simulator) at a
varying speed and with a stop, the report gets its intervals, the draws are
the seed's, and block by block they are the same numbers as all at once.
"""

from __future__ import annotations

import numpy as np
import pytest

import roadfrf
from roadfrf.estimation.posterior_joined import JoinedPosterior
from roadfrf.estimation.posterior_spatial import PerturbationSolver, SpatialPosterior, block_cg
from roadfrf.model.frf import model_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import HalfCar

CAR = HalfCar.paper()


def test_perturbation_draws_have_the_posterior_covariance():
    """delta = (I + P'P)^-1 (P' e1 + e0) has covariance (I + P'P)^-1, here to sampling error."""
    rng = np.random.default_rng(3)
    q, n, m = 2, 15, 12
    phi = rng.standard_normal((q * n, m)) * np.linspace(0.2, 2.0, m)
    normal = np.eye(m) + phi.T @ phi
    solver = PerturbationSolver(
        lambda w: w @ normal,  # rows: normal is symmetric
        lambda w: w / np.diag(normal),  # Jacobi
        lambda z: z.reshape(z.shape[0], -1) @ phi,
        (q, n),
        m,
        lambda w: w,  # the whitened road itself, at m "samples"
    )
    draws = solver.errors(20000, np.random.default_rng(4))
    exact = np.linalg.inv(normal)
    sample = np.cov(draws, rowvar=False)
    scale = np.sqrt(np.outer(np.diag(exact), np.diag(exact)))
    # a covariance estimated from N draws errs by about scale * sqrt(2 / N): 1 % here
    assert np.max(np.abs(sample - exact) / scale) < 0.05
    assert np.allclose(np.diag(sample) / np.diag(exact), 1.0, atol=0.04)


def test_block_cg_solves_each_row_as_its_own_run_would():
    rng = np.random.default_rng(5)
    a = rng.standard_normal((30, 30))
    spd = a @ a.T + 30 * np.eye(30)
    rhs = rng.standard_normal((4, 30))

    def apply(w):  # row by row, as the spatial operator is
        return np.stack([spd @ row for row in w])

    x, converged = block_cg(apply, lambda w: w, rhs, 1e-10, 200)
    assert converged
    np.testing.assert_allclose(x, np.linalg.solve(spd, rhs.T).T, rtol=1e-8, atol=1e-12)
    one, _ = block_cg(apply, lambda w: w, rhs[2:3], 1e-10, 200)
    assert np.array_equal(one[0], x[2])  # a row's steps do not depend on the others


def _drive(length_m=600.0, **kw):
    road = iso8608_road("B", road_length_m=length_m + 20.0, seed=11)
    rec, truth = roadfrf.simulate_drive(
        CAR, road, road_length_m=length_m, fs_hz=200.0, noise=0.05, seed=12, **kw
    )
    return rec, truth


@pytest.fixture(scope="module")
def varying():
    rec, _ = _drive(speed_m_s=8.0, end_speed_m_s=14.0)
    frf = model_frf(CAR.matrices(), CAR.wheelbase_m)
    return rec, frf, roadfrf.estimate(rec, frf)


def test_a_varying_speed_estimate_has_a_posterior_drawn_by_its_solver(varying):
    _, _, profile = varying
    assert profile.diagnostics.method == "spatial"
    post = profile.posterior
    assert isinstance(post, SpatialPosterior) and post.n_tracks == 1
    a, b = post.draw(5, seed=1), post.draw(5, seed=1)
    assert np.array_equal(a, b) and not np.array_equal(a, post.draw(5, seed=2))
    blocks = np.concatenate(list(post.draw_blocks(5, seed=1, rows=2)))
    assert np.array_equal(blocks[:, 0], a)
    spread = np.std(a - profile.elevation_m, axis=0)
    assert np.all(spread > 0) and np.median(spread) < 0.3 * np.std(profile.elevation_m)


def test_the_report_of_a_varying_speed_drive_has_intervals(varying):
    from roadfrf.assessment.report import interval_absence

    _, _, profile = varying
    # each draw a solve: drawn when asked for, and the report says so when not
    assert roadfrf.report(profile).iri_low_m_km is None
    assert "--draws N" in interval_absence(profile)
    assert interval_absence(profile, 20) is None
    report = roadfrf.report(profile, n_draws=20, seed=0)
    assert report.iri_low_m_km is not None
    ok = np.isfinite(report.iri_m_km)
    assert np.all(report.iri_low_m_km[ok] <= report.iri_high_m_km[ok])
    assert np.all(report.iri_low_m_km[ok] < report.iri_high_m_km[ok])


def test_a_drive_with_a_stop_and_a_varying_stretch_has_intervals():
    from roadfrf.simulation.drives import simulate_road_drive

    frf = model_frf(CAR.matrices(), CAR.wheelbase_m)
    x = np.arange(0.0, 1000.0, 0.05)
    z = iso8608_road("B", road_length_m=1000.0, seed=21).evaluate(x) * np.clip(x / 20.0, 0, 1)
    knots_t, knots_v = [0, 5, 35, 40, 50, 55, 100], [10, 10, 6, 0.3, 0.3, 8, 14]  # a crawl: stopped
    rec, _, _ = simulate_road_drive(
        CAR,
        lambda s: np.interp(s, x, z - z[0], left=0.0),
        lambda t: np.interp(t, knots_t, knots_v),
        duration_s=100.0,
        fs_hz=200.0,
        noise=0.05,
        seed=22,
    )
    profile = roadfrf.estimate(rec, frf)
    assert isinstance(profile.posterior, JoinedPosterior)
    assert any(isinstance(q, SpatialPosterior) for _, _, q in profile.posterior.pieces)
    report = roadfrf.report(profile, n_draws=10, seed=0)
    ok = np.isfinite(report.iri_m_km)
    assert ok.sum() >= 4 and np.all(report.iri_low_m_km[ok] < report.iri_high_m_km[ok])


def _calibrated(theta, cov):
    """The half car of ``theta`` as a calibrated FRF, carrying ``cov`` (or none)."""
    from roadfrf.calibration.halfcar_fit import halfcar_from_theta
    from roadfrf.calibration.uncertainty import ParameterCovariance
    from roadfrf.model.frf import FRF, ModelResponse

    sensors = ("body", "rear_axle", "front_axle")
    model = ModelResponse(halfcar_from_theta(theta, CAR.wheelbase_m).matrices(), sensors)
    covariance = None if cov is None else ParameterCovariance("halfcar", theta, cov)
    return FRF(sensors, CAR.wheelbase_m, "halfcar", (0.05, 50.0), model, covariance=covariance)


@pytest.fixture(scope="module")
def covariance():
    """The paper car with 1 % per parameter: its FRF with that covariance and without."""
    from roadfrf.calibration.uncertainty import halfcar_theta

    params = {name: float(getattr(CAR, name)) for name in CAR.__dataclass_fields__}
    theta = halfcar_theta(params, CAR.wheelbase_m)
    theta[9:11] = np.log(1e-3)  # tyres' damping: none to speak of, but a derivative
    return _calibrated(theta, np.diag(np.full(12, 0.01**2))), _calibrated(theta, None)


def test_calibration_modes_are_the_change_of_the_estimate_under_a_changed_frf(
    varying, covariance
):
    """``Delta r_k`` against the spatial estimate made with the FRF moved along ``d_k``.

    The same noise and prior on both sides, so that only the FRF changes:
    away from the ends the finite difference and the mode agree.
    """
    from roadfrf.estimation.spatial import invert_spatial

    rec, _, _ = varying
    frf, _ = covariance
    sensors = frf.sensors
    y = rec.matrix(sensors)
    base = invert_spatial(y, rec.fs_hz, rec.speed_m_s, frf, sensors)
    fixed = dict(noise_std_m_s2=base.noise_std_m_s2, prior=base.prior)
    base = invert_spatial(y, rec.fs_hz, rec.speed_m_s, frf, sensors, **fixed)
    modes = base.solver.calibration_modes()
    d = frf.covariance.directions()
    assert modes.shape == (d.shape[0], y.shape[1])
    e, mid = 0.05, slice(y.shape[1] // 5, -y.shape[1] // 5)
    for k in (0, 5):
        moved = _calibrated(frf.covariance.theta + e * d[k], None)
        changed = invert_spatial(y, rec.fs_hz, rec.speed_m_s, moved, sensors, **fixed)
        diff = (changed.elevation_m - base.elevation_m) / e
        corr = np.corrcoef(diff[mid], modes[k, mid])[0, 1]
        assert corr > 0.95, (k, corr)
        np.testing.assert_allclose(np.std(modes[k, mid]), np.std(diff[mid]), rtol=0.1)


def test_a_varying_speed_posterior_with_a_covariance_is_wider(covariance, monkeypatch):
    from roadfrf.estimation import posterior_spatial

    monkeypatch.setattr(posterior_spatial, "STD_DRAWS", 8)  # the same 8 draws on both sides
    rec, _ = _drive(length_m=200.0, speed_m_s=8.0, end_speed_m_s=12.0)
    with_cov, without = covariance
    p1, p0 = roadfrf.estimate(rec, with_cov), roadfrf.estimate(rec, without)
    assert np.array_equal(p1.elevation_m, p0.elevation_m)  # the estimate is the same
    assert p0.posterior.calibration_modes_m is None
    assert p1.posterior.calibration_modes_m.shape == (12, rec.time_s.size)
    assert np.all(p1.elevation_std_m >= p0.elevation_std_m)
    a = p1.posterior.draw(5, seed=1)
    # the perturbations are those without a covariance, the calibration's error added after
    shift = a - p0.posterior.draw(5, seed=1)
    assert np.all(np.std(shift, axis=1) > 0)
    blocks = np.concatenate(list(p1.posterior.draw_blocks(5, seed=1, rows=2)))
    assert np.array_equal(blocks[:, 0], a)
    z = np.random.default_rng(7).standard_normal((5, 12))
    given = np.concatenate(list(p1.posterior.draw_blocks(5, seed=1, calibration_z=z, rows=3)))
    assert np.array_equal(given[:, 0], p1.posterior.draw(5, seed=1, calibration_z=z))
