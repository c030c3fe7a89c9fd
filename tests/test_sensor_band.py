"""The sensor as it is (estimation.sensor_band) and the one rate rule (estimation.rates)."""

from __future__ import annotations

import dataclasses
import re
from functools import cache

import numpy as np
import pytest
import scipy.signal

import roadfrf
from roadfrf.errors import InputError
from roadfrf.estimation.rates import (
    LONGEST_SHORTEST_WAVE_M,
    iri_band_bias,
    rate_needed_hz,
    resolved_wave_m,
)
from roadfrf.estimation.sensor_band import channel_band, sensor_band
from roadfrf.field.plausibility import rate_warnings
from roadfrf.model.frf import model_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import HalfCar
from roadfrf.simulation.recordings import simulate_drive

FS_HZ = 100.0
CAR = HalfCar.paper()


FRF = model_frf(CAR.matrices(), CAR.wheelbase_m)


@cache
def _drive(road_class: str = "B", speed_m_s: float = 12.0, end_speed_m_s: float | None = None):
    """A phone's drive: the body channel at 100 Hz, on a road with waves down to 0.35 m."""
    road = iso8608_road(road_class, road_length_m=620.0, seed=5, n_upper_cycles_m=2.83)
    rec, _ = simulate_drive(
        CAR,
        road,
        road_length_m=600.0,
        speed_m_s=speed_m_s,
        end_speed_m_s=end_speed_m_s,
        fs_hz=FS_HZ,
        seed=6,
        sensors=("body",),
    )
    return rec


def _band(values, speed_m_s=12.0):
    """The body channel's findings, judged against its road response at the drive's speed."""
    return sensor_band(np.asarray(values)[None, :], FS_HZ, ("body",), FRF, speed_m_s).channels[0]


def _low_passed(values, cutoff_hz):
    sos = scipy.signal.butter(6, cutoff_hz, fs=FS_HZ, output="sos")
    return scipy.signal.sosfilt(sos, values)


@pytest.mark.parametrize("road_class,speed", [("A", 10.0), ("B", 12.0), ("C", 20.0)])
def test_an_unfiltered_channel_shows_no_limit(road_class, speed):
    band = _band(_drive(road_class, speed).channels["body"], speed)
    assert band.top_hz is None and band.roll_off_hz is None and band.resonance_hz is None
    assert band.clipped_at_m_s2 is None and not band.quantised
    assert channel_band(_drive(road_class, speed).channels["body"], FS_HZ).clipped_at_m_s2 is None


@pytest.mark.parametrize("cutoff_hz", [15.0, 20.0, 30.0])
def test_a_sixth_order_low_pass_is_seen_below_its_corner(cutoff_hz):
    x = _low_passed(_drive().channels["body"], cutoff_hz)
    band = _band(x)
    assert band.roll_off_hz is not None
    # trusted only where the filter passes the signal: below its corner
    assert band.top_hz < cutoff_hz
    gain = 1.0 / np.sqrt(1.0 + (band.top_hz / cutoff_hz) ** 12)
    assert gain > 0.95


def test_a_mount_resonance_is_seen_and_the_band_stops_below_it():
    # speeding up from 10 to 14 m/s: at a steady speed a peak on one of the
    # wheelbase comb's is the road's
    rec = _drive("B", 10.0, 14.0)
    x = rec.channels["body"]
    rng = np.random.default_rng(3)
    b, a = scipy.signal.iirpeak(15.0, 10.0, fs=FS_HZ)
    ring = scipy.signal.lfilter(b, a, rng.standard_normal(x.size))
    band = _band(x + 0.3 * ring / np.std(ring), rec.speed_m_s)
    assert band.resonance_hz == pytest.approx(15.0, rel=0.1)
    assert band.top_hz < 15.0


@pytest.mark.parametrize("seed", [1, 2])
def test_an_frf_calibrated_bin_by_bin_from_noisy_passes_shows_no_resonance(seed):
    # The direct FRF of two passes at 10 % noise dips here and there; the channel's
    # spectrum relative to its response then has peaks its own spectrum does not: they
    # had been taken for resonances (76 Hz on the rear axle, 144 Hz on the body) and
    # had refused the paper's study under a noisier reading of its humps.
    car = HalfCar.paper()
    humps = [roadfrf.simulate_hump(car, v, noise=0.1, seed=seed + k)
             for k, v in enumerate((15.0, 11.0))]  # fmt: skip
    frf = roadfrf.calibrate(humps, wheelbase_m=car.wheelbase_m, hump_height_m=0.02,
                            hump_length_m=0.5, method="direct", force=True)  # fmt: skip
    road = iso8608_road("B", road_length_m=1020.0, seed=seed)
    rec, _ = simulate_drive(car, road, road_length_m=1000.0, speed_m_s=10.0, seed=seed)
    names = tuple(rec.sensors)
    band = sensor_band(rec.matrix(list(names)), rec.fs_hz, names, frf, rec.speed_m_s)
    assert [c.resonance_hz for c in band.channels] == [None] * len(names)


def test_resolution_and_its_noise_floor():
    x = np.round(_drive().channels["body"] / 0.01) * 0.01
    band = channel_band(x, FS_HZ, "body")
    assert band.quantised and band.resolution_m_s2 == pytest.approx(0.01, rel=1e-6)
    assert band.noise_floor_m_s2 == pytest.approx(0.01 / np.sqrt(12), rel=1e-6)
    unstepped = channel_band(_drive().channels["body"], FS_HZ, "body")
    span = np.ptp(_drive().channels["body"])
    assert unstepped.resolution_m_s2 == pytest.approx(span / 2**16)
    assert unstepped.noise_floor_m_s2 > 0


def test_saturation_is_seen():
    x = _drive().channels["body"]
    level = 2.0 * np.std(x)
    band = channel_band(np.clip(x, -level, level), FS_HZ, "body")
    assert abs(band.clipped_at_m_s2) == pytest.approx(level)
    expected = max(np.mean(x >= level), np.mean(x <= -level))
    assert band.clipped_fraction == pytest.approx(expected, rel=0.05)
    assert "clipped" in " ".join(band.seen())


def test_estimate_of_a_low_passed_drive_narrows_its_band_with_one_warning():
    rec = _drive()
    filtered = dataclasses.replace(rec, channels={"body": _low_passed(rec.channels["body"], 20.0)})
    profile = roadfrf.estimate(filtered, FRF)
    said = [w for w in profile.diagnostics.warnings if "falls off above" in w]
    assert len(said) == 1
    shortest = float(re.search(r"waves shorter than ([0-9.]+) m", said[0]).group(1))
    assert profile.diagnostics.band_m[0] == pytest.approx(shortest, rel=1e-2)
    assert shortest > 12.0 / 20.0  # at 12 m/s, nothing above the corner is used
    assert profile.diagnostics.noise_std_m_s2["body"] > 0


def test_a_sensor_band_without_waves_under_2_5_m_is_refused():
    x = _low_passed(_drive("B", 12.0).channels["body"], 15.0)
    band = sensor_band(x[None, :], FS_HZ, ("body",), FRF, 12.0)
    fast = 1.01 * LONGEST_SHORTEST_WAVE_M * band.top_hz  # the shortest wave just over 2.5 m
    with pytest.raises(InputError, match="falls off above"):
        band.narrowed((0.7, 50.0), fast)


def test_one_rate_rule_for_import_and_estimate():
    speed, fs_hz = 12.0, 10.0
    assert resolved_wave_m(fs_hz, speed) == pytest.approx(speed / (0.4 * fs_hz))
    assert resolved_wave_m(rate_needed_hz(speed, 0.7), speed) == pytest.approx(0.7)
    (said,) = rate_warnings(fs_hz, np.full(100, speed))
    assert f"down to {resolved_wave_m(fs_hz, speed):.3g} m" in said
    assert f"needs {rate_needed_hz(speed, 0.7):.3g} Hz" in said
    assert "refuses" in said  # 2.5 m: the estimate refuses it too
    from roadfrf.estimation.rates import check_rate

    with pytest.raises(InputError, match=f"{rate_needed_hz(speed, 0.7):.3g} Hz for waves down"):
        check_rate(fs_hz, speed, (0.7, 50.0))


def test_the_iri_bias_of_a_narrowed_band_falls_with_the_band():
    assert iri_band_bias(0.7, (0.7, 50.0)) == 0.0
    biases = [iri_band_bias(w, (0.7, 50.0)) for w in (1.0, 1.5, 2.0, 2.5)]
    assert all(b < 0 for b in biases) and np.all(np.diff(biases) < 0)


def test_the_noise_of_a_low_passed_drive_is_the_noise_it_had_before_its_filter():
    # the filter scales road and noise alike: with the fitted roll-off divided
    # out the channel's noise is that of the drive before it (same order, not 0)
    rec = _drive("B", 10.0, 14.0)
    before = roadfrf.estimate(rec, FRF).diagnostics.noise_std_m_s2["body"]
    filtered = dataclasses.replace(rec, channels={"body": _low_passed(rec.channels["body"], 20.0)})
    after = roadfrf.estimate(filtered, FRF).diagnostics.noise_std_m_s2["body"]
    assert 0.5 < after / before < 2.0
