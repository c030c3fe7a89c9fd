"""What the offline estimate computes once and passes on: each shortcut equals the long way.

The record is detrended once, its moving ends found once, the FRF evaluated
once (the posterior takes the information ``g`` the inversion kept), and a
live channel is told from a dead one without a median where its samples
change often enough. These tests hold each shortcut to the computation it
replaces.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.integrate import cumulative_trapezoid

import roadfrf.estimation.posterior
from drives import road_drive
from roadfrf.calibration.uncertainty import ParameterCovariance, halfcar_theta
from roadfrf.errors import InputError
from roadfrf.estimation.blocks import invert_block
from roadfrf.estimation.calibration_modes import calibration_modes
from roadfrf.estimation.ends import (
    TAPERED_WARNING,
    _legendre_rows,
    detrend,
    edge_taper,
    moving_ends,
    statistics_window,
)
from roadfrf.estimation.kernel import pad_length
from roadfrf.estimation.pipeline import estimate
from roadfrf.estimation.posterior import posterior_from_inversion
from roadfrf.model.frf import FRF, ModelResponse, model_frf
from roadfrf.model.vehicle import HalfCar
from roadfrf.records import Recording, travel_m

FS = 400.0
SENSORS = ("body", "rear_axle", "front_axle")

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("estimate_shortcuts")


@pytest.fixture(scope="module")
def car():
    return HalfCar.paper()


@pytest.fixture(scope="module")
def exact(car):
    return model_frf(car.matrices(), car.wheelbase_m)


@pytest.fixture(scope="module")
def drive(car):
    """A 50 s drive from rest to rest at 10 m/s, 5 % noise."""
    return road_drive(car, "B", 500.0, road_seed=3, seed=4, noise=0.05).recording


def _cut(rec: Recording, start_s: float, stop_s: float) -> Recording:
    """The part of a drive between two times: the car moving at both its ends."""
    k = slice(int(start_s * FS), int(stop_s * FS))
    t = rec.time_s[k] - rec.time_s[k][0]
    return Recording(t, {c: v[k] for c, v in rec.channels.items()}, rec.speed_m_s[k])


def test_detrend_into_a_padded_buffer_is_the_same_to_the_bit():
    rng = np.random.default_rng(0)
    n = 4000
    x = np.linspace(-1.0, 1.0, n)
    a = rng.standard_normal((3, n)) + np.array([[9.81], [0.3], [-2.0]]) + 0.5 * x - 0.2 * x**2
    padded = np.zeros((3, pad_length(n, FS)))
    out = detrend(a, out=padded[:, :n])
    assert np.shares_memory(out, padded)
    assert_array_equal(out, detrend(a))
    assert_array_equal(padded[:, n:], 0.0)
    # The least-squares quadratic in time is removed: the residual is orthogonal to it.
    V = np.polynomial.legendre.legvander(x, 2)
    assert_allclose(out @ V, 0.0, atol=1e-9 * np.abs(a).sum())


@pytest.mark.parametrize("degree", [0, 1, 2, 3, 4])
def test_legendre_rows_are_legvanders_to_the_bit(degree):
    for n in (2, 7, 1001):
        V = np.polynomial.legendre.legvander(np.linspace(-1.0, 1.0, n), degree)
        assert_array_equal(_legendre_rows(n, degree), V.T)


@pytest.mark.parametrize("n", [1, 2, 1000])
def test_travel_is_the_trapezoidal_integral_of_the_speed(n):
    rng = np.random.default_rng(n)
    t = np.cumsum(rng.uniform(0.001, 0.01, n))
    v = rng.uniform(-20.0, 20.0, n)
    x = travel_m(t, v)
    assert x[0] == 0.0
    assert_allclose(x[1:], cumulative_trapezoid(v, t), rtol=1e-12, atol=1e-12)


def test_a_quadratic_alone_is_removed_exactly():
    x = np.linspace(-1.0, 1.0, 1000)
    drift = np.array([9.81 + 0.5 * x - 0.2 * x**2])
    assert_allclose(detrend(drift), 0.0, atol=1e-12)


@pytest.mark.parametrize("quiet_ends", [True, False])
def test_windows_from_known_ends_equal_those_that_find_them(quiet_ends):
    rng = np.random.default_rng(1)
    n = 8000
    a = rng.standard_normal((3, n))
    if quiet_ends:  # a car at rest at both ends: sensor noise only there
        a[:, :800] *= 0.01
        a[:, -800:] *= 0.01
    ends = moving_ends(a, FS)
    assert ends == ((False, False) if quiet_ends else (True, True))
    assert_array_equal(edge_taper(a, FS, ends=ends), edge_taper(a, FS))
    assert_array_equal(statistics_window(a, FS, ends=ends), statistics_window(a, FS))


def test_the_kernel_says_which_ends_it_tapered_and_the_estimate_warns_then(drive, exact):
    cut = _cut(drive, 10.0, 40.0)
    _, at_rest = invert_block(drive.matrix(SENSORS), FS, 10.0, exact, SENSORS)
    _, moving = invert_block(cut.matrix(SENSORS), FS, 10.0, exact, SENSORS)
    assert at_rest.tapered_ends == (False, False)
    assert moving.tapered_ends == (True, True)
    assert TAPERED_WARNING not in estimate(drive, exact).diagnostics.warnings
    assert TAPERED_WARNING in estimate(cut, exact).diagnostics.warnings


@pytest.mark.parametrize("sensors", [SENSORS, ("body",)])
def test_posterior_from_the_kept_information_equals_the_frf_evaluated_again(drive, exact, sensors):
    a = drive.matrix(sensors)
    elevation, inv = invert_block(a, FS, 10.0, exact, sensors)
    assert inv.information is not None and inv.information.shape == inv.freq_hz.shape
    kept = posterior_from_inversion(elevation, inv, exact, sensors, 10.0, FS, a.shape[1])
    again = posterior_from_inversion(
        elevation, dataclasses.replace(inv, information=None), exact, sensors, 10.0, FS, a.shape[1]
    )
    assert_allclose(kept.error_psd_m2_cyc_m, again.error_psd_m2_cyc_m, rtol=1e-12, atol=0)
    assert_array_equal(kept.wavenumber_cyc_m, again.wavenumber_cyc_m)


def test_a_held_channel_that_rarely_steps_is_live(drive, exact):
    # A 5 Hz sensor logged at 400 Hz repeats each value 80 times: it steps on
    # 1.25 % of the samples, fewer than the shortcut needs, and still changes
    # on most of them, so the median decides, and it is live.
    body = drive.channels["body"]
    held = np.repeat(body[::80], 80)[: body.size]
    rec = Recording(drive.time_s, {**drive.channels, "body": held}, drive.speed_m_s)
    profile = estimate(rec, exact)
    assert np.all(np.isfinite(profile.elevation_m))


def test_a_channel_that_mostly_repeats_one_value_is_refused(drive, exact):
    rng = np.random.default_rng(2)
    dead = np.zeros(drive.time_s.size)
    dead[rng.choice(dead.size, size=dead.size // 200, replace=False)] = 1.0  # 0.5 % differ
    rec = Recording(drive.time_s, {**drive.channels, "rear_axle": dead}, drive.speed_m_s)
    with pytest.raises(InputError, match=r"'rear_axle' holds 0 m/s\^2 in 99.50% of its samples"):
        estimate(rec, exact)
    # the same rule as the command line's (roadfrf.limits.dead_channel): 90 % on one value
    mostly = np.zeros(drive.time_s.size)
    mostly[rng.choice(mostly.size, size=mostly.size // 15, replace=False)] = 1.0  # 6.7 % differ
    rec = Recording(drive.time_s, {**drive.channels, "rear_axle": mostly}, drive.speed_m_s)
    with pytest.raises(InputError, match="'rear_axle' holds 0 m/s"):
        estimate(rec, exact)


def _calibrated(car) -> FRF:
    """The true car as a calibrated FRF carrying a covariance of 1 % per parameter."""
    params = {name: float(getattr(car, name)) for name in car.__dataclass_fields__}
    theta = halfcar_theta(params, car.wheelbase_m)
    theta[9:11] = np.log(1e-3)  # tyres' damping: none to speak of, but a derivative
    model = ModelResponse(car.matrices(), SENSORS)
    covariance = ParameterCovariance("halfcar", theta, np.diag(np.full(12, 0.01**2)))
    return FRF(SENSORS, car.wheelbase_m, "halfcar", (0.05, 50.0), model, covariance=covariance)


def test_calibration_modes_are_made_on_first_use_and_once(drive, car, monkeypatch):
    """The estimate keeps what the modes need; reading them makes them, the same to the bit."""
    calls = []

    def _counted(*args):
        calls.append(1)
        return calibration_modes(*args)

    monkeypatch.setattr(roadfrf.estimation.posterior, "calibration_modes", _counted)
    frf = _calibrated(car)
    a = drive.matrix(SENSORS)
    elevation, inv = invert_block(a, FS, 10.0, frf, SENSORS)
    post = posterior_from_inversion(elevation, inv, frf, SENSORS, 10.0, FS, a.shape[1])
    assert calls == []
    modes = post.calibration_modes_m
    assert calls == [1]
    assert_array_equal(modes, calibration_modes(inv, frf, SENSORS, 10.0, FS, a.shape[1]))
    assert post.calibration_modes_m is modes and not modes.flags.writeable
    assert_array_equal(post.elevation_std_m, np.sqrt(post.std_m**2 + np.sum(modes**2, axis=0)))
    assert calls == [1]
    profile = estimate(drive, frf)
    assert calls == [1]  # the estimate alone makes no modes
    profile.posterior.draw(2, 0)
    assert calls == [1, 1]
