"""Records as they come from the road: cut mid-drive, offsets and drift, any sampling rate."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal
from numpy.testing import assert_allclose

from drives import road_drive
from roadfrf.assessment.accuracy import EVALUATION_BAND_M, relative_error
from roadfrf.errors import InputError
from roadfrf.estimation.pipeline import estimate, estimate_profile
from roadfrf.model.frf import model_frf
from roadfrf.model.vehicle import HalfCar
from roadfrf.records import Recording

FS = 400.0
SPEED = 10.0
ALL = ("body", "rear_axle", "front_axle")

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("cut_records")


@pytest.fixture(scope="module")
def car():
    return HalfCar.paper()


@pytest.fixture(scope="module")
def exact(car):
    return model_frf(car.matrices(), car.wheelbase_m)


@pytest.fixture(scope="module")
def cut(car):
    """60 s cut out of a 900 m drive (moving at both ends), with its clean twin and truth."""
    kw = dict(road_seed=21, speed_m_s=SPEED, fs_hz=FS)
    rec, truth, _ = road_drive(car, "B", 900.0, seed=22, noise=0.05, **kw)
    clean = road_drive(car, "B", 900.0, seed=0, noise=0.0, **kw).recording
    k = slice(int(15 * FS), int(75 * FS))
    t = rec.time_s[k] - rec.time_s[k][0]
    return (
        {c: v[k] for c, v in rec.channels.items()},
        {c: v[k] for c, v in clean.channels.items()},
        t,
        truth.elevation_m[k],
    )


def _band(estimate_m, reference_m, fs_hz=FS):
    return relative_error(
        estimate_m,
        reference_m,
        fs_hz=fs_hz,
        speed_m_s=SPEED,
        band_m=EVALUATION_BAND_M,
        drop_s=10.0,
    )


def test_noise_of_a_cut_record_is_not_biased_by_its_ends(cut, exact):
    # Untapered, the ends read as noise (13-34 % too much on such cuts); tapered at
    # its moving ends the record gives 3 %, 4 % and 12 % here.
    channels, clean, t, _ = cut
    rec = Recording(t, channels, np.full(t.size, SPEED))
    found = estimate(rec, exact).diagnostics.noise_std_m_s2
    true = [np.std(channels[c] - clean[c]) for c in ALL]
    assert_allclose([found[c] for c in ALL], true, rtol=0.15)


@pytest.mark.parametrize("sensors", [("body", "front_axle"), ("body", "rear_axle")])
def test_two_channels_noise_is_each_channels_own(cut, exact, sensors):
    # Two channels leave one combination without road per bin; Whittle's fit of it
    # gives each channel its own noise (measured within 2 % here), where per-channel
    # medians mixed it up (0.6 and 3.3 times the truth on a heavy car at 400 Hz).
    channels, clean, t, _ = cut
    rec = Recording(t, {c: channels[c] for c in sensors}, np.full(t.size, SPEED))
    found = estimate(rec, exact).diagnostics.noise_std_m_s2
    true = [np.std(channels[c] - clean[c]) for c in sensors]
    assert_allclose([found[c] for c in sensors], true, rtol=0.1)


@pytest.mark.parametrize("sensors", [ALL, ("body",)])
@pytest.mark.parametrize(
    "nuisance",
    [
        lambda t: 9.81 + 0 * t,  # gravity left in
        lambda t: 0.05 - 0.002 * t,  # a bias drifting linearly
        lambda t: 0.3 * (t / t[-1]) ** 2,  # a slow quadratic drift
    ],
    ids=["gravity", "trend", "drift"],
)
def test_offsets_and_slow_drifts_do_not_change_the_estimate(cut, exact, sensors, nuisance):
    channels, _, t, _ = cut
    a = np.stack([channels[c] for c in sensors])
    base = estimate_profile(a, t, SPEED, exact, sensors).elevation_m
    moved = estimate_profile(a + nuisance(t), t, SPEED, exact, sensors).elevation_m
    assert _band(moved, base) < 1e-3  # the bound: under 0.1 %


def _at_400_and_200(cut, exact):
    channels, _, t, truth = cut
    a = np.stack([channels[c] for c in ALL])
    at_400 = estimate_profile(a, t, SPEED, exact, ALL).elevation_m
    a_200 = scipy.signal.resample_poly(a, 1, 2, axis=-1)
    at_200 = estimate_profile(a_200, t[::2], SPEED, exact, ALL).elevation_m
    return at_400, at_200, truth


def test_resampling_a_record_keeps_its_accuracy(cut, exact):
    # 400 -> 200 Hz (decimated with an anti-alias filter): the band is resolved at
    # both, and both estimates are as close to the road (measured 4.6 % and 4.2 %).
    at_400, at_200, truth = _at_400_and_200(cut, exact)
    err_400, err_200 = _band(at_400, truth), _band(at_200, truth[::2], fs_hz=200.0)
    assert err_400 < 0.06 and err_200 < 0.06
    assert abs(err_200 - err_400) < 0.1 * err_400


def test_resampling_a_record_changes_its_estimate_under_two_percent(cut, exact):
    # Measured 0.02 %, since a bin on a band's edge is inside whatever the rounding
    # of the rate read off the time stamps (3.1 % before: the 50 m bin went out).
    at_400, at_200, _ = _at_400_and_200(cut, exact)
    assert _band(at_200, at_400[::2], fs_hz=200.0) < 0.02


def test_an_upsampled_record_gives_the_same_estimate(cut, exact):
    # 100 Hz made 400 Hz (resample_poly): nothing above 50 Hz, yet the estimate
    # is unchanged within 2 % (measured 0.6 %): the noise is fitted where the car
    # responds, not read off the empty band above fs / 4.
    channels, _, t, _ = cut
    body = channels["body"][None, ::4]
    at_100 = estimate_profile(body, t[::4], SPEED, exact, ("body",))
    up = scipy.signal.resample_poly(body, 4, 1, axis=-1)
    at_400 = estimate_profile(up, np.arange(up.shape[1]) / FS, SPEED, exact, ("body",))
    assert _band(at_400.elevation_m[::4], at_100.elevation_m, fs_hz=100.0) < 0.02


@pytest.mark.parametrize("fs_hz", [20.0, 16.7])
def test_a_low_rate_is_estimated_in_a_stated_narrower_band(cut, exact, fs_hz):
    # A phone's body channel at 20 or 16.7 Hz: never a profile of zeros.
    channels, _, t, truth = cut
    # A logger low-passes before it samples: the 400 Hz record resampled by FFT.
    body = scipy.signal.resample(channels["body"], int(round(t.size * fs_hz / FS)))
    t_low = np.arange(body.size) / fs_hz
    profile = estimate_profile(body[None], t_low, SPEED, exact, ("body",))
    d = profile.diagnostics
    shortest = SPEED / (0.4 * fs_hz)
    assert d.band_m[0] == pytest.approx(shortest)
    assert any("resolves road waves down" in w for w in d.warnings)
    assert np.std(profile.elevation_m) > 0.3 * np.std(truth)


def test_a_rate_too_low_for_the_speed_is_refused_naming_the_lowest_usable(cut, exact):
    channels, _, t, _ = cut
    fs = 6.0
    body = scipy.signal.resample(channels["body"], int(t.size * fs / FS))
    t_low = np.arange(body.size) / fs
    with pytest.raises(InputError, match=r"at least 10 Hz is required"):
        estimate_profile(body[None], t_low, SPEED, exact, ("body",))


def test_waves_longer_than_the_band_do_not_spoil_a_cut_records_band(car, exact):
    # ISO 8608's range reaches 90 m, past the band's 50 m: inverted in the band alone,
    # their leakage through the cut ends made the band's error 1.9x the bound
    # (benchmarks/bench_cut.py); estimated themselves they leak as the truth does.
    from roadfrf.assessment.accuracy import process_spectrum, wiener_bound
    from roadfrf.estimation.kernel import pad_length

    kw = dict(road_seed=31, n_lower_cycles_m=0.011, speed_m_s=15.0, fs_hz=FS)
    rec, truth, road = road_drive(car, "B", 1500.0, seed=32, noise=0.05, **kw)
    clean = road_drive(car, "B", 1500.0, seed=0, noise=0.0, **kw).recording
    k = slice(int(20 * FS), int(80 * FS))
    a = rec.matrix()[:, k]
    c = clean.matrix()[:, k]
    n = a.shape[1]
    t = np.arange(n) / FS
    f = np.fft.rfftfreq(pad_length(n, FS), 1.0 / FS)[1:]
    spectrum = process_spectrum(f, n, FS, road, 15.0)
    best = wiener_bound(a, (a - c).std(axis=1), spectrum, FS, 15.0, exact, rec.sensors)
    ours = estimate_profile(a, t, 15.0, exact, rec.sensors).elevation_m
    band = dict(fs_hz=FS, speed_m_s=15.0, band_m=EVALUATION_BAND_M, drop_s=10.0)
    ratio = relative_error(ours, truth.elevation_m[k], **band) / relative_error(
        best, truth.elevation_m[k], **band
    )
    assert ratio < 1.2
