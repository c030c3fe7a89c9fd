"""Judging estimates (roadfrf.assessment.accuracy): band limits, Eq. 33, the bound's spectra."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

from roadfrf.assessment.accuracy import band_limit, record_line_spectrum, relative_error

FS = 400.0


def test_band_limit_keeps_in_band_sines_and_removes_others():
    t = np.arange(8000) / FS
    inside = np.sin(2 * np.pi * 2.0 * t)
    outside = np.sin(2 * np.pi * 50.0 * t)
    assert_allclose(band_limit(inside + outside, FS, (1.0, 10.0)), inside, atol=1e-9)


def test_relative_error_in_the_band_ignores_out_of_band_error():
    # A 1 m wave at 10 m/s (10 Hz) lies in the 0.7-50 m band; a 0.2 m one (50 Hz) does not.
    t = np.arange(20000) / FS
    truth = np.sin(2 * np.pi * 1.0 * t)
    estimate = 1.1 * truth + np.sin(2 * np.pi * 50.0 * t)
    whole = relative_error(estimate, truth)
    band = relative_error(estimate, truth, fs_hz=FS, speed_m_s=10.0, band_m=(0.7, 50.0))
    assert_allclose(band, 0.1, rtol=1e-3)  # only the 10 % amplitude error is left
    assert whole > 1.0


def test_record_line_spectrum_matches_random_phase_averages():
    # E |R_k|^2 of random-phase cosines through an n-sample record, against a
    # seeded Monte Carlo average of 400 draws (tolerance: 3 sigma of the mean).
    n, fs = 512, 100.0
    lines_hz = np.array([3.125, 7.37, 12.21])  # one on bin 16 (fs / n = 0.1953 Hz), two between
    amps = np.array([1.0, 0.5, 0.25])
    t = np.arange(n) / fs
    rng = np.random.default_rng(7)
    f = np.fft.rfftfreq(n, 1 / fs)[1:]
    power = np.zeros(f.size)
    for _ in range(400):
        phase = rng.uniform(0, 2 * np.pi, lines_hz.size)
        x = (amps[:, None] * np.cos(2 * np.pi * lines_hz[:, None] * t + phase[:, None])).sum(0)
        power += np.abs(np.fft.rfft(x)[1:]) ** 2 / 400
    expected = record_line_spectrum(f, n, fs, lines_hz, amps)
    strong = expected > 1e-3 * expected.max()
    assert_allclose(power[strong], expected[strong], rtol=0.25)
    on_bin = np.argmin(np.abs(f - 3.125))
    assert_allclose(expected[on_bin], n**2 * 1.0 / 4, rtol=1e-3)
