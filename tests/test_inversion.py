"""The per-frequency kernel (roadfrf.estimation.kernel), on synthetic spectra with known truth.

Each bin is ``Y = Hyr1 R + N`` with a random complex ``Hyr1`` (3 sensors),
a road spectrum ``R`` of known power and white noise of known ``sigma``:
the kernel's steps can be checked against what they must give.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

pytest.importorskip("hypothesis", reason="property tests need hypothesis (the test extra)")

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from numpy.testing import assert_allclose  # noqa: E402

from roadfrf.estimation.kernel import invert_track, weighted_least_squares, wiener_filter  # noqa: E402
from roadfrf.estimation.noise import noise_from_data, road_psd_from_data  # noqa: E402

N_SAMPLES = 4000  # samples behind each synthetic FFT: white noise power n sigma^2 per bin
SIGMA = np.array([0.02, 0.3, 0.5])  # m/s^2, the body quieter than the axles, as on a car


def _bins(seed: int, nf: int = 3000, noise_scale: float = 1.0):
    """Random FRF, a road of power ``S`` per bin and complex white noise of power ``n sigma^2``."""
    rng = np.random.default_rng(seed)
    H1 = (rng.normal(size=(3, nf)) + 1j * rng.normal(size=(3, nf))) * np.array([[1], [20], [20]])
    S = 0.5 * np.ones(nf)  # about twice the noise n / g of the weighted combination
    R = np.sqrt(S / 2) * (rng.normal(size=nf) + 1j * rng.normal(size=nf))
    sd = noise_scale * SIGMA[:, None] * np.sqrt(N_SAMPLES / 2)
    N = sd * (rng.normal(size=(3, nf)) + 1j * rng.normal(size=(3, nf)))
    return H1, R, S, H1 * R + N


def test_noise_is_found_from_what_no_road_explains():
    H1, _, _, Y = _bins(1)
    assert_allclose(noise_from_data(Y, H1, N_SAMPLES), SIGMA, rtol=0.05)


def test_one_channel_noise_comes_from_its_white_floor():
    rng = np.random.default_rng(2)
    white = rng.normal(size=(1, 5000)) + 1j * rng.normal(size=(1, 5000))
    floor = 0.1 * np.sqrt(N_SAMPLES / 2) * white
    found = noise_from_data(floor[:, :10], np.ones((1, 10)), N_SAMPLES, floor_spectrum=floor)
    assert_allclose(found, [0.1], rtol=0.05)


def test_road_spectrum_is_estimated_without_the_noise_bias():
    H1, _, S, Y = _bins(3)
    z, g, _ = weighted_least_squares(Y, H1, SIGMA)
    found = road_psd_from_data(z, g, N_SAMPLES)
    # |z|^2 alone is biased by n / g; the estimate removes it (S is flat here).
    assert np.mean(np.abs(z) ** 2) > 1.2 * S[0]
    assert_allclose(np.median(found), S[0], rtol=0.1)


def test_road_spectrum_where_the_car_barely_responds_is_zero_without_a_warning():
    # Gains of 1e-200 (a car that does not respond there): their noise's weight
    # underflows, a window of them holds no information; numpy had warned of 0/0.
    rng = np.random.default_rng(4)
    g = np.r_[np.full(200, 1.0), np.full(200, 1e-200)]
    z = rng.standard_normal(400) + 1j * rng.standard_normal(400)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        found = road_psd_from_data(z, g, N_SAMPLES)
    assert np.all(np.isfinite(found)) and np.all(found[-100:] == 0.0)


def test_wiener_error_is_the_expected_minimum():
    # E |R_w - R|^2 = S (n/g) / (S + n/g) per bin: the Wiener filter's own error spectrum.
    H1, R, S, Y = _bins(4)
    inv = invert_track(Y, H1, np.arange(Y.shape[1]), N_SAMPLES, SIGMA)
    _, g, _ = weighted_least_squares(Y, H1, SIGMA)
    expected = np.sum(S * (N_SAMPLES / g) / (S + N_SAMPLES / g))
    assert_allclose(np.sum(np.abs(inv.R1 - R) ** 2), expected, rtol=0.1)
    z, _, _ = weighted_least_squares(Y, H1, SIGMA)
    assert np.sum(np.abs(inv.R1 - R) ** 2) < np.sum(np.abs(z - R) ** 2)


@pytest.mark.parametrize("regularization", ["wiener", "tikhonov", "tsvd"])
def test_every_regulariser_tends_to_the_weighted_pseudo_inverse_as_the_noise_vanishes(
    regularization,
):
    # Tikhonov/Wiener -> least squares as the noise -> 0: the estimate approaches
    # z = h^H y / g, whose error is the noise itself, and the gap shrinks with it.
    gaps = []
    for scale in (1e-1, 1e-3, 1e-5):
        H1, R, _, Y = _bins(5, noise_scale=scale)
        inv = invert_track(
            Y, H1, np.arange(Y.shape[1]), N_SAMPLES, scale * SIGMA, regularization=regularization
        )
        z, _, _ = weighted_least_squares(Y, H1, scale * SIGMA)
        gaps.append(np.linalg.norm(inv.R1 - z) / np.linalg.norm(z))
    assert gaps[0] > gaps[1] >= gaps[2]  # TSVD keeps every bin once the noise is small
    assert gaps[2] < 1e-4


@settings(max_examples=50, deadline=None)
@given(st.floats(1e-3, 1e3), st.integers(0, 2**31 - 1))
def test_weighted_least_squares_does_not_depend_on_a_common_noise_scale(scale, seed):
    H1, R, _, Y = _bins(seed % 1000, nf=50)
    z1, g1, p1 = weighted_least_squares(Y, H1, SIGMA)
    z2, g2, p2 = weighted_least_squares(Y, H1, scale * SIGMA)
    assert_allclose(z2, z1, rtol=1e-9, atol=1e-15)
    assert_allclose(g2 * scale**2, g1, rtol=1e-9)


@given(st.floats(1e-3, 1e3), st.floats(1e-6, 1e6))
def test_wiener_filter_is_tikhonov_with_lambda_n_over_s(g, S):
    # R = S / (S + n / g) z = g / (g + lambda) z with lambda = n / S.
    z = np.array([1.0 - 2.0j])
    out = wiener_filter(z, np.array([g]), np.array([S]), N_SAMPLES)
    assert_allclose(out, g / (g + N_SAMPLES / S) * z, rtol=1e-12)


def test_resolved_road_spectrum_keeps_the_longest_waves_a_cliff_would_dilute():
    # A road whose waves stop below a frequency: at the band's long end the
    # 16-bin windows of road_psd_from_data average across the cliff; the
    # resolved spectrum's windows are +-4 % of each bin's own frequency.
    from roadfrf.estimation.noise import resolved_road_psd, road_psd_from_data

    rng = np.random.default_rng(3)
    df = 0.006
    f = np.arange(17, 400) * df  # 0.1 to 2.4 Hz
    S = np.where(f >= 0.22, 400.0 * (f / 0.22) ** -2, 2.0)
    g = np.full(f.size, 1e4)
    n = 1e4  # noise n / g = 1 per bin
    z = (rng.normal(size=f.size) + 1j * rng.normal(size=f.size)) * np.sqrt((S + n / g) / 2)
    above = (f >= 0.23) & (f < 0.27)
    old = road_psd_from_data(z, g, n)
    new = resolved_road_psd(z, g, n, f)
    assert np.mean(new[above]) / np.mean(S[above]) > 0.6
    assert np.mean(old[above]) / np.mean(S[above]) < np.mean(new[above]) / np.mean(S[above])
    # Where nothing is resolved the spectrum stays within what the data allow: no zeros
    # that would drop the road, nor more than the cap of the data's own mean.
    assert np.all(new >= 0)
    assert np.all(new[f >= 0.22] > 0)


def test_resolved_road_spectrum_of_pure_noise_is_zero():
    from roadfrf.estimation.noise import resolved_road_psd

    rng = np.random.default_rng(4)
    f = np.arange(10, 300) * 0.01
    g = np.ones(f.size)
    z = (rng.normal(size=f.size) + 1j * rng.normal(size=f.size)) * np.sqrt(0.5)
    # Nothing resolved: no power law to take, nothing set.
    S = resolved_road_psd(z, g, 1.0, f)
    assert np.count_nonzero(S) <= 3
