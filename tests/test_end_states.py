"""The car's unknown state at a record's cut ends: the road beyond them left free.

The free-ends solve is the Wiener filter when every sample is observed, the
padding beside a moving end is what it leaves unobserved, and on a record
cut from a drive its first and last 10 s are closer to the truth than the
zero-padded, tapered inversion's, while its middle stays where it was, and
so are a long record's ends solved alone.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.fft
import scipy.signal
from numpy.testing import assert_allclose, assert_array_equal

import roadfrf.estimation.end_states as end_states
from drives import road_drive
from roadfrf.assessment.accuracy import EVALUATION_BAND_M, band_limit
from roadfrf.estimation.end_states import free_ends_track, free_ends_wiener, observed_mask
from roadfrf.estimation.kernel import weighted_least_squares, wiener_filter
from roadfrf.estimation.pipeline import estimate_profile
from roadfrf.model.frf import model_frf
from roadfrf.model.vehicle import HalfCar

FS = 100.0
SPEED = 10.0
SENSORS = ("body", "rear_axle", "front_axle")


def test_with_every_sample_observed_it_is_the_wiener_filter():
    rng = np.random.default_rng(3)
    q, n, n_fft = 3, 700, 1000
    y = np.zeros((q, n_fft))
    y[:, :n] = rng.standard_normal((q, n))
    bins = np.arange(5, 200)
    H1 = rng.standard_normal((q, bins.size)) + 1j * rng.standard_normal((q, bins.size))
    psd = rng.uniform(0.1, 2.0, bins.size)
    sigma = np.array([0.5, 1.0, 2.0])
    z, g, _ = weighted_least_squares(scipy.fft.rfft(y, axis=-1)[:, bins], H1, sigma)
    expected = wiener_filter(z, g, psd, n)
    mask = np.ones(n_fft, dtype=bool)
    R, _ = free_ends_wiener(y, H1, bins, psd, sigma, n, mask, np.zeros(bins.size))
    assert_allclose(R, expected, rtol=1e-5, atol=1e-8 * np.abs(expected).max())


def test_the_padding_beside_a_moving_end_is_unobserved():
    n, n_fft = 100, 140
    assert_array_equal(observed_mask(n, n_fft, (False, False)), np.ones(n_fft, dtype=bool))
    both = observed_mask(n, n_fft, (True, True))
    assert both[:n].all() and not both[n:].any()
    end_only = observed_mask(n, n_fft, (False, True))
    assert not end_only[n:120].any() and end_only[120:].all()
    start_only = observed_mask(n, n_fft, (True, False))
    assert start_only[:120].all() and not start_only[120:].any()


def test_a_record_at_rest_at_both_ends_keeps_its_estimate():
    R1 = np.ones(4, dtype=complex)
    out, iterations = free_ends_track(
        np.zeros((1, 50)),
        FS,
        64,
        np.arange(1, 5),
        np.ones((1, 4)),
        R1,
        np.ones(4),
        np.ones(1),
        (False, False),
    )
    assert out is R1 and iterations == 0


@pytest.fixture(scope="module")
def cut():
    """A 200 s record at 100 Hz (simulated at 400 Hz, decimated) cut out of a 2300 m drive."""
    car = HalfCar.paper()
    drive = road_drive(car, "B", 2300.0, road_seed=31, seed=32, noise=0.05)
    accel = scipy.signal.decimate(drive.recording.matrix(SENSORS), 4, axis=-1, zero_phase=True)
    k = slice(int(15 * FS), int(215 * FS))
    return car, accel[:, k], drive.truth.elevation_m[::4][k]


def _parts(estimate_m, truth_m, edge_s=10.0):
    """Band error of the first ``edge_s``, the middle and the last ``edge_s`` seconds."""
    band = (SPEED / EVALUATION_BAND_M[1], SPEED / EVALUATION_BAND_M[0])
    d = band_limit(estimate_m - truth_m, FS, band)
    r = band_limit(truth_m, FS, band)
    k = int(edge_s * FS)
    return [
        np.linalg.norm(d[p]) / np.linalg.norm(r[p])
        for p in (slice(0, k), slice(k, -k), slice(-k, None))
    ]


def test_a_cut_records_ends_are_closer_to_the_truth_and_its_middle_stays(cut, monkeypatch):
    car, accel, truth = cut
    exact = model_frf(car.matrices(), car.wheelbase_m)
    t = np.arange(accel.shape[1]) / FS
    free = _parts(estimate_profile(accel, t, SPEED, exact, SENSORS).elevation_m, truth)
    monkeypatch.setattr(end_states, "FREE_ENDS_MAXITER", 0)  # the tapered, zero-padded inversion
    padded = _parts(estimate_profile(accel, t, SPEED, exact, SENSORS).elevation_m, truth)
    assert free[0] < padded[0] and free[2] < padded[2]
    assert free[1] <= 1.02 * padded[1]


def test_a_long_records_ends_solved_alone_beat_the_padded_inversion(cut, monkeypatch):
    car, accel, truth = cut
    exact = model_frf(car.matrices(), car.wheelbase_m)
    t = np.arange(accel.shape[1]) / FS
    whole = _parts(estimate_profile(accel, t, SPEED, exact, SENSORS).elevation_m, truth)
    monkeypatch.setattr(end_states, "LOCAL_MIN_S", 150.0)  # the 200 s record counts as long
    alone = _parts(estimate_profile(accel, t, SPEED, exact, SENSORS).elevation_m, truth)
    monkeypatch.setattr(end_states, "FREE_ENDS_MAXITER", 0)
    padded = _parts(estimate_profile(accel, t, SPEED, exact, SENSORS).elevation_m, truth)
    assert alone[0] < padded[0] and alone[2] < padded[2]
    assert alone[1] <= padded[1]  # the middle: no worse than before
    assert whole[0] <= alone[0] and whole[2] <= alone[2]  # what the middle tells an end
