"""Tests of roadfrf.estimation.posterior: error spectrum, draws, IRI intervals."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.fft
from numpy.testing import assert_allclose

from drives import road_drive
from roadfrf.assessment.intervals import (
    central_interval,
    iri_draws,
    iri_interval,
    with_iri_interval,
)
from roadfrf.assessment.roughness import iri
from roadfrf.assessment.stretches import stretch_iri
from roadfrf.cli.main import main
from roadfrf.errors import InputError
from roadfrf.estimation.pipeline import estimate
from roadfrf.estimation.posterior import Posterior, error_spectrum
from roadfrf.io.frffile import save_frf
from roadfrf.io.tables import write_recording
from roadfrf.model.frf import model_frf
from roadfrf.model.vehicle import HalfCar

FS_HZ = 400.0  # simulate_drive's default rate
SENSOR_CASES = {"A": ("body", "rear_axle", "front_axle"), "D": ("body",)}


@pytest.fixture(scope="module")
def car():
    return HalfCar.paper()


@pytest.fixture(scope="module")
def exact(car):
    return model_frf(car.matrices(), car.wheelbase_m)


def _drive(car, seed, length=600.0, road_class="B"):
    """10 m/s, 5 % noise; the road drawn from ``seed``, the noise from ``seed + 1``."""
    d = road_drive(car, road_class, length, road_seed=seed, seed=seed + 1, noise=0.05)
    return d.recording, d.truth


def _band_rms(e: np.ndarray, spacing_m: float, band_m) -> float:
    """RMS of ``e`` within the band of waves, by an FFT mask."""
    k = scipy.fft.rfftfreq(e.size, spacing_m)
    E = np.where((k >= 1 / band_m[1]) & (k <= 1 / band_m[0]), scipy.fft.rfft(e), 0)
    return float(np.std(scipy.fft.irfft(E, n=e.size)))


def _flat_posterior(n=4000, spacing_m=0.05):
    k = np.linspace(0.02, 1.4, 300)
    return Posterior(np.zeros(n), spacing_m, k, np.full(k.size, 1e-8), (0.7, 50.0))


def test_error_spectrum_limits():
    # S_e = (1/S + g/n)^-1: the prior without information, the noise bound
    # n/g with plenty, zero where there is no road.
    n = 1000.0
    g = np.array([0.0, 1e-3, 1e3, 1e9])
    S = np.array([5.0, 5.0, 5.0, 5.0])
    assert_allclose(error_spectrum(g, S, n), 1.0 / (1.0 / S + g / n), rtol=1e-12)
    assert error_spectrum(0.0, 5.0, n) == 5.0
    assert error_spectrum(1e9, 5.0, n) == pytest.approx(n / 1e9, rel=1e-5)
    assert error_spectrum(1.0, 0.0, n) == 0.0


def test_draws_are_seeded_and_have_the_posterior_variance():
    post = _flat_posterior()
    a, b = post.draw(50, seed=3), post.draw(50, seed=3)
    assert np.array_equal(a, b) and a.shape == (50, 4000)
    assert not np.array_equal(a, post.draw(50, seed=4))
    # Variance integral G_e dn = 1e-8 * 1.38 m^2: 600 draws x 4000 samples,
    # correlated over a metre or so: measured within 1 %; 5 % allowed.
    errors = post.draw_errors(600, seed=1)
    assert_allclose(errors.std(), post.std_m, rtol=0.05)
    assert_allclose(post.std_m, np.sqrt(1e-8 * 1.38), rtol=1e-9)
    assert_allclose(post.elevation_std_m, post.std_m)


def test_one_track_of_p_draws_as_the_one_track_posterior():
    # p = 1 as a (1, n) mean with a (1, 1, nf) spectrum: the same draws, bit for
    # bit, as the one-track form (n,), which draw_tracks gives as (n_draws, 1, n).
    post = _flat_posterior()
    as_p = Posterior(
        post.mean_m[None, :],
        post.spacing_m,
        post.wavenumber_cyc_m,
        post.error_psd_m2_cyc_m[None, None, :],
        post.band_m,
    )
    assert as_p.n_tracks == post.n_tracks == 1
    d = post.draw(6, seed=11)
    assert np.array_equal(as_p.draw(6, seed=11)[:, 0], d)
    assert np.array_equal(post.draw_tracks(6, seed=11)[:, 0], d)
    assert post.averaged() is post and post.track(0) is post
    x = np.arange(post.mean_m.size) * post.spacing_m
    one = iri_interval(x, post, segment_m=50.0, n_draws=20, seed=2)
    other = iri_interval(x, as_p, segment_m=50.0, n_draws=20, seed=2)
    for a, b in zip(one, other, strict=True):
        assert np.array_equal(a, b)


def test_two_paths_interval_in_one_call_is_the_mean_of_joint_draws():
    # Two independent paths in one posterior: iri_interval rates each path of
    # each joint draw; the MRI interval of the mean is narrower than a path's.
    post = _flat_posterior()
    G = np.zeros((2, 2, post.wavenumber_cyc_m.size), dtype=complex)
    G[0, 0] = G[1, 1] = post.error_psd_m2_cyc_m
    both = Posterior(np.zeros((2, post.mean_m.size)), post.spacing_m, post.wavenumber_cyc_m, G)
    x = np.arange(post.mean_m.size) * post.spacing_m
    low, high, values = iri_interval(x, both, segment_m=50.0, seed=1)
    assert low.shape == (2, 4) and values.shape == (200, 2, 4)
    assert np.all(low <= high)
    mri_low, mri_high = central_interval(values.mean(axis=1))
    assert np.all(mri_high - mri_low < np.min(high - low, axis=0))


def test_bad_arguments_are_refused():
    post = _flat_posterior()
    for n in (0, -1, 2.5, True):
        with pytest.raises(InputError):
            post.draw(n)
    for level in (0.0, 1.0, 1.5, np.nan):
        with pytest.raises(InputError):
            central_interval(np.zeros((10, 3)), level)


def test_batch_iri_of_draws_equals_the_report_of_each():
    post = _flat_posterior()
    x = np.arange(4000) * 0.05
    draws = post.draw(4, seed=2)
    values = iri_draws(x, draws, segment_m=50.0)
    for value, z in zip(values, draws, strict=True):
        assert_allclose(value, stretch_iri(x, z, segment_m=50.0).iri_m_km, rtol=1e-10)
    # A reversed record (distance decreasing) is driven in ascending distance by both.
    backward = iri_draws(-x, draws, segment_m=50.0)
    for value, z in zip(backward, draws, strict=True):
        assert_allclose(value, stretch_iri(-x, z, segment_m=50.0).iri_m_km, rtol=1e-10)
    # A profile with a gap (NaN) goes the per-draw way, with the same rows.
    gap = draws.copy()
    gap[:, 1500:1700] = np.nan
    rows = iri_draws(x, gap, segment_m=50.0)
    assert rows.shape == (4, stretch_iri(x, gap[0], segment_m=50.0).iri_m_km.size)


@pytest.mark.parametrize("last_segment", ["merge", "keep", "drop"])
def test_batch_iri_in_blocks_of_draws_equals_each_draw_alone(last_segment):
    # 20 draws of 8190 steps: blocks of 8, 8 and 4 draws (BLOCK_ELEMENTS), the
    # last segment partial (409.5 m in segments of 60 m).
    x = np.arange(8191) * 0.05
    draws = _flat_posterior(x.size).draw(20, seed=5)
    assert draws.shape == (20, x.size)
    values = iri_draws(x, draws, segment_m=60.0, last_segment=last_segment)
    for value, z in zip(values, draws, strict=True):
        alone = stretch_iri(x, z, segment_m=60.0, last_segment=last_segment).iri_m_km
        assert_allclose(value, alone, rtol=1e-10)


@pytest.mark.parametrize("case", ["A", "D"])
def test_offline_wiener_estimate_carries_its_posterior(car, exact, case):
    # The posterior's standard deviation against the actual error in the
    # band, away from the ends: measured 0.89 (A) and 0.89 (D) on this
    # drive; the error spectrum is the data's own (noise and road spectrum
    # estimated from the drive), so agreement within 25 % is asked.
    rec, truth = _drive(car, seed=7)
    profile = estimate(rec, exact, sensors=SENSOR_CASES[case])
    post = profile.posterior
    assert isinstance(post, Posterior) and post.band_m == profile.diagnostics.band_m
    assert profile.elevation_std_m.shape == profile.elevation_m.shape
    e = (profile.elevation_m - truth.elevation_m)[2000:-2000]
    ratio = _band_rms(e, post.spacing_m, post.band_m) / post.std_m
    assert 0.8 < ratio < 1.25, ratio


def test_no_posterior_where_there_is_none(car, exact):
    # Tikhonov, the online stream and varying speed have no posterior:
    # no interval rather than a wrong one.
    rec, _ = _drive(car, seed=7, length=300.0)
    assert estimate(rec, exact, regularization="tikhonov").posterior is None
    assert estimate(rec, exact, online=True).posterior is None


def test_interval_ordered_and_covering_on_a_few_segments(car, exact):
    # A small coverage sanity check (the benchmark has hundreds of
    # segments): body sensor only, two drives of 600 m in 100 m segments;
    # measured 11 of 12 covered.
    hits, total = 0, 0
    for seed in (11, 12):
        rec, truth = _drive(car, seed=seed)
        profile = estimate(rec, exact, sensors=("body",))
        report = with_iri_interval(
            iri(profile.distance_m, profile.elevation_m), profile.distance_m, profile.posterior
        )
        low, high = report.iri_low_m_km, report.iri_high_m_km
        assert report.interval_level == 0.9
        assert np.all(low < high)
        true_iri = iri(truth.distance_m, truth.elevation_m).iri_m_km
        hits += int(np.sum((low <= true_iri) & (true_iri <= high)))
        total += low.size
    assert hits >= 0.6 * total, (hits, total)


def test_mri_interval_from_two_paths_draws():
    post = _flat_posterior()
    x = np.arange(4000) * 0.05
    low_l, high_l, left = iri_interval(x, post, segment_m=50.0, seed=1)
    _, _, right = iri_interval(x, post, segment_m=50.0, seed=2)
    low, high = central_interval(0.5 * (left + right))
    assert left.shape == (200, low_l.size) and np.all(low_l <= high_l)
    # The mean of two independent paths spreads less than either.
    assert np.all(high - low < high_l - low_l)


def test_estimate_report_has_the_interval_columns(car, exact, tmp_path, capsys):
    rec, _ = _drive(car, seed=7, length=400.0)
    drive, frf = tmp_path / "drive.csv", tmp_path / "car.frf"
    write_recording(drive, rec)
    save_frf(frf, exact)
    tables = []
    for name in ("a", "b"):
        out, report = tmp_path / f"{name}.csv", tmp_path / f"{name}_iri.csv"
        argv = ["estimate", str(drive), "--frf", str(frf), "--out", str(out)]
        assert main([*argv, "--report", str(report), "--draws", "50"]) == 0
        tables.append(report.read_bytes())
    capsys.readouterr()
    assert tables[0] == tables[1]  # seeded: the same command, the same bytes
    table = np.genfromtxt(
        tmp_path / "a_iri.csv", delimiter=",", names=True, dtype=None, encoding="utf-8"
    )
    assert table.dtype.names[:5] == ("start", "end", "iri", "iri_low", "iri_high")
    assert np.all(table["iri_low"] <= table["iri_high"])
    inside = (table["iri_low"] <= table["iri"]) & (table["iri"] <= table["iri_high"])
    assert inside.mean() >= 0.5  # the shrunk estimate's IRI is mostly inside


def test_profile_plot_shows_the_band(car, exact):
    pytest.importorskip("matplotlib")
    rec, _ = _drive(car, seed=7, length=300.0)
    profile = estimate(rec, exact)
    ax = profile.plot()
    assert any(c.get_label() == "90 % band" for c in ax.collections)


def test_drive_with_a_stop_has_each_stretchs_posterior(car, exact):
    # The speed column says the car stood for 20 s in the middle: two
    # stretches estimated on their own, their posteriors joined; the draws
    # are NaN where the profile is, and the interval rows match the report.
    from roadfrf.estimation.posterior import JoinedPosterior
    from roadfrf.records import Recording

    rec, _ = _drive(car, seed=7, length=800.0)
    v = rec.speed_m_s.copy()
    v[(rec.time_s > 35.0) & (rec.time_s < 55.0)] = 0.0
    stopped = Recording(rec.time_s, rec.channels, v, source="stop.csv")
    profile = estimate(stopped, exact)
    post = profile.posterior
    assert isinstance(post, JoinedPosterior) and len(post.pieces) == 2
    draws = post.draw(5, seed=1)
    assert np.array_equal(np.isnan(draws[0]), np.isnan(profile.elevation_m))
    assert np.array_equal(draws, post.draw(5, seed=1), equal_nan=True)
    std = profile.elevation_std_m
    assert np.array_equal(np.isnan(std), np.isnan(profile.elevation_m))
    report = stretch_iri(profile.distance_m, profile.elevation_m)
    with_interval = with_iri_interval(report, profile.distance_m, post, n_draws=20)
    has_data = np.isfinite(report.iri_m_km)
    assert np.all(np.isnan(with_interval.iri_low_m_km[~has_data]))
    assert np.all(with_interval.iri_low_m_km[has_data] <= with_interval.iri_high_m_km[has_data])
