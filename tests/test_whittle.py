"""The one-channel noise fit's Newton method: its derivatives, its minimum, its bounds.

:func:`roadfrf.estimation.whittle.fit_whittle` replaces a general optimiser
by Newton's method on the exact Hessian; it must reach the minimum a
general optimiser reaches (or a lower one), keep the exponent in its
interval, and give the closed form where there is one.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.optimize

from roadfrf.estimation.whittle import _derivatives, fit_whittle, whittle_nll

N_BINS = 400


def _data(seed: int, sigma2: float = 0.3, log_c: float = 0.0, w: float = 2.5):
    """A periodogram of noise ``sigma2`` plus a power-law road, cut above bin 300."""
    rng = np.random.default_rng(seed)
    log_n = np.log(np.linspace(0.2, 40.0, N_BINS))
    shape = rng.uniform(0.5, 2.0, N_BINS) * (np.arange(N_BINS) < 300)
    lam = sigma2 + shape * np.exp(log_c - (w - 2.0) * log_n)
    return shape, log_n, rng.exponential(lam)


def _scalar(x, shape, log_n, periodogram):
    return float(whittle_nll(np.atleast_2d(x), shape[None], log_n, periodogram)[0])


@pytest.mark.parametrize("x", [[np.log(0.3), 0.0, 2.0], [-1.0, 0.5, 3.2], [0.5, -2.0, 1.0]])
def test_gradient_and_hessian_are_those_of_the_likelihood(x):
    shape, log_n, periodogram = _data(3)
    x = np.array(x)
    grad, hess, _ = _derivatives(x[None], shape[None], log_n, periodogram)
    numeric = scipy.optimize.approx_fprime(x, _scalar, 1e-7, shape, log_n, periodogram)
    assert np.allclose(grad[0], numeric, rtol=1e-5, atol=1e-5 * np.abs(numeric).max())
    rows = [
        scipy.optimize.approx_fprime(
            x,
            lambda y, i=i: _derivatives(y[None], shape[None], log_n, periodogram)[0][0, i],
            1e-7,
        )
        for i in range(3)
    ]
    assert np.allclose(hess[0], np.array(rows), rtol=1e-5, atol=1e-5 * np.abs(hess).max())


@pytest.mark.parametrize("seed", range(6))
def test_newton_reaches_the_minimum_a_general_optimiser_reaches(seed):
    shape, log_n, periodogram = _data(seed, w=[1.5, 2.5, 3.5][seed % 3])
    starts = np.array([[np.log(np.quantile(periodogram, 0.1)), 0.0, w0] for w0 in (2.0, 3.0)])
    x, value = fit_whittle(np.array([shape, shape]), log_n, periodogram, starts)
    for start, ours, our_value in zip(starts, x, value, strict=True):
        theirs = scipy.optimize.minimize(
            _scalar,
            start,
            args=(shape, log_n, periodogram),
            method="L-BFGS-B",
            bounds=[(None, None), (None, None), (1.0, 4.0)],
            options={"ftol": 1e-15, "gtol": 1e-12},
        )
        assert our_value <= theirs.fun + 1e-9 * abs(theirs.fun)
        assert np.allclose(ours, theirs.x, atol=1e-4)


def test_the_exponent_stays_in_its_interval_and_stops_at_the_bound():
    # a road whose power falls as n^-6: the best w within [1, 4] is 4
    shape, log_n, periodogram = _data(7, sigma2=1e-3, log_c=2.0, w=6.0)
    start = np.array([[np.log(1e-3), 2.0, 2.0]])
    x, _ = fit_whittle(shape[None], log_n, periodogram, start)
    assert x[0, 2] == 4.0
    grad, _, _ = _derivatives(x, shape[None], log_n, periodogram)
    assert grad[0, 2] < 0  # the likelihood would fall further beyond the bound
    assert np.allclose(grad[0, :2], 0.0, atol=1e-6 * N_BINS)


def test_with_no_road_the_noise_is_the_mean_of_the_periodogram():
    # l = sum log s + p / s is least at s = mean(p): the closed form
    _, log_n, periodogram = _data(5)
    x, _ = fit_whittle(np.zeros((1, N_BINS)), log_n, periodogram, np.array([[0.0, 0.0, 2.0]]))
    # to the tolerance NEWTON_DECREMENT promises, 1e-6 in log sigma^2
    assert np.exp(x[0, 0]) == pytest.approx(np.mean(periodogram), rel=1e-6)


def test_many_bins_give_back_the_parameters_they_were_drawn_with():
    rng = np.random.default_rng(11)
    n = 200_000
    log_n = np.log(np.linspace(0.2, 40.0, n))
    shape = np.ones(n)
    truth = np.array([np.log(0.3), 0.5, 2.6])
    lam = np.exp(truth[0]) + shape * np.exp(truth[1] - (truth[2] - 2.0) * log_n)
    periodogram = rng.exponential(lam)
    x, _ = fit_whittle(shape[None], log_n, periodogram, np.array([[0.0, 0.0, 2.0]]))
    assert np.allclose(x[0], truth, atol=0.02)


def test_the_fit_never_warns_even_far_from_its_minimum():
    n = np.linspace(0.1, 10.0, 50)
    shape, far = np.ones((1, 50)), np.array([[800.0, -800.0, 3.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert whittle_nll(far, shape, np.log(n), np.ones(50))[0] == np.inf
        # from a start whose road is e^600 times the data: finite, its square is not
        start = np.array([[0.0, 600.0, 1.0]])
        _, value = fit_whittle(shape, np.log(n), np.ones(50), start)
    assert value[0] < whittle_nll(start, shape, np.log(n), np.ones(50))[0]


def test_a_start_far_from_the_minimum_still_reaches_it():
    shape, log_n, periodogram = _data(2)
    near = np.array([[np.log(0.3), 0.0, 2.5]])
    far = np.array([[np.log(0.3) - 15.0, 20.0, 1.0]])  # noise e^-15 and road e^20 times off
    x_near, v_near = fit_whittle(shape[None], log_n, periodogram, near)
    x_far, v_far = fit_whittle(shape[None], log_n, periodogram, far)
    assert v_far[0] == pytest.approx(v_near[0], rel=1e-12)
    assert np.allclose(x_far, x_near, atol=1e-5)


def test_no_floating_point_error_where_the_road_vanishes():
    # a road e^-700 below the noise: its power underflows in the bins of the longer waves
    rng = np.random.default_rng(0)
    log_n = np.log(np.linspace(0.1, 400.0, 500))
    periodogram = rng.exponential(1e-3, 500)
    with np.errstate(all="raise"):
        x, _ = fit_whittle(
            np.ones((1, 500)), log_n, periodogram, np.array([[np.log(1e-3), -700.0, 4.0]])
        )
    assert np.exp(x[0, 0]) == pytest.approx(np.mean(periodogram), rel=1e-3)
