"""Tests of roadfrf.report and roadfrf.iri of a Profile (roadfrf.assessment.report).

What ``roadfrf estimate --report`` writes is one library call: the same
segments as the one-path, stops and two-path IRIs it is made of, their
intervals from the estimate's posterior, and the positions of a drive that
has them. Checked against the functions it combines, computed here apart.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("hypothesis", reason="property tests need hypothesis (the test extra)")

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from numpy.testing import assert_allclose, assert_array_equal  # noqa: E402

import roadfrf  # noqa: E402
from drives import road_drive  # noqa: E402
from roadfrf.assessment.intervals import with_iri_interval  # noqa: E402
from roadfrf.assessment.iri_paths import iri_wheel_paths  # noqa: E402
from roadfrf.assessment.report import interval_absence  # noqa: E402
from roadfrf.assessment.roughness import iri as one_path_iri  # noqa: E402
from roadfrf.assessment.stretches import stretch_iri  # noqa: E402
from roadfrf.model.roads import iso8608_road  # noqa: E402
from roadfrf.records import Profile  # noqa: E402

SEGMENT_M = 50.0


def _road(n: int, seed: int, step_m: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    x = np.arange(n) * step_m
    road = iso8608_road("B", road_length_m=x[-1] + 1.0, seed=seed)
    return x, road.evaluate(x)


@pytest.fixture(scope="module")
def drive():
    car = roadfrf.HalfCar.paper()
    frf = roadfrf.model_frf(car.matrices(), car.wheelbase_m)
    rec = road_drive(car, "B", 320.0, road_length_m=330.0, road_seed=4, seed=5, fs_hz=200.0)[0]
    lat = 47.0 + rec.time_s * 1e-5
    lon = 8.0 + rec.time_s * 2e-5
    rec = dataclasses.replace(rec, lat_deg=lat, lon_deg=lon)
    return rec, roadfrf.estimate(rec, frf)


def test_estimate_gives_a_drive_without_stops_its_positions(drive):
    rec, profile = drive
    assert_array_equal(profile.lat_deg, rec.lat_deg)
    assert_array_equal(profile.lon_deg, rec.lon_deg)


def test_report_of_an_estimate_is_its_iri_with_the_posteriors_interval(drive):
    _, profile = drive
    table = roadfrf.report(profile, segment_m=SEGMENT_M, n_draws=40, seed=3)
    base = one_path_iri(profile.distance_m, profile.elevation_m, segment_m=SEGMENT_M)
    assert_array_equal(table.iri_m_km, base.iri_m_km)
    alone = with_iri_interval(base, profile.distance_m, profile.posterior, n_draws=40, seed=3)
    assert_array_equal(table.iri_low_m_km, alone.iri_low_m_km)
    assert_array_equal(table.iri_high_m_km, alone.iri_high_m_km)
    assert np.all(table.iri_low_m_km <= table.iri_high_m_km)
    # each segment's end positions, interpolated in distance along the drive
    ends = np.interp(table.end_m, profile.distance_m, profile.lat_deg)
    assert_allclose(table.positions["end_lat"], ends, rtol=0, atol=1e-12)
    # roadfrf.iri of the profile is the report without its interval
    plain = roadfrf.iri(profile, segment_m=SEGMENT_M)
    assert_array_equal(plain.iri_m_km, base.iri_m_km)
    assert plain.iri_low_m_km is None


def test_a_report_without_interval_says_why(drive):
    rec, profile = drive
    assert interval_absence(profile) is None  # the Wiener estimate has its posterior
    car = roadfrf.HalfCar.paper()
    frf = roadfrf.model_frf(car.matrices(), car.wheelbase_m)
    online = roadfrf.estimate(rec, frf, online=True)
    assert online.posterior is None
    assert roadfrf.report(online, segment_m=SEGMENT_M).iri_low_m_km is None
    assert "online estimate" in interval_absence(online)
    tikhonov = roadfrf.estimate(rec, frf, regularization="tikhonov")
    assert "tikhonov estimate" in interval_absence(tikhonov)
    bare = Profile(profile.time_s, profile.distance_m, profile.elevation_m)
    assert "no posterior" in interval_absence(bare)


def test_write_iri_writes_the_reports_positions(drive, tmp_path):
    _, profile = drive
    table = roadfrf.report(profile, segment_m=SEGMENT_M, intervals=False)
    roadfrf.write_iri(tmp_path / "iri.csv", table)
    data = np.genfromtxt(tmp_path / "iri.csv", delimiter=",", names=True, dtype=None)
    assert_allclose(data["start_lat"], table.positions["start_lat"], rtol=0, atol=1e-9)


def test_iri_of_a_profile_with_stops_rates_each_stretch_on_its_own():
    x, z = _road(4000, seed=7)
    z = z.copy()
    z[1500:1700] = np.nan  # the car stood: no estimate there
    profile = Profile(x / 10.0, x, z)
    report = roadfrf.iri(profile, segment_m=SEGMENT_M)
    alone = stretch_iri(x, z, segment_m=SEGMENT_M)
    assert_array_equal(report.iri_m_km, alone.iri_m_km)
    assert "no data" in report.ride_category
    with pytest.raises(roadfrf.InputError, match="elevation_m"):
        roadfrf.iri(x, z)  # arrays must be finite: a Profile carries where it has no estimate


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**16), st.integers(0, 2**16))
def test_mri_is_the_mean_of_the_two_paths_iri(seed_left, seed_right):
    x, left = _road(3000, seed_left)
    _, right = _road(3000, seed_right)
    profile = Profile.two_track(x / 10.0, x, left, right)
    report = roadfrf.iri(profile, segment_m=SEGMENT_M)
    alone = iri_wheel_paths(x, left, right, segment_m=SEGMENT_M)
    assert_array_equal(report.mri_m_km, alone.mri_m_km)
    assert_array_equal(report.iri_left_m_km, one_path_iri(x, left, segment_m=SEGMENT_M).iri_m_km)
    assert_array_equal(report.iri_right_m_km, one_path_iri(x, right, segment_m=SEGMENT_M).iri_m_km)
    assert_allclose(report.mri_m_km, (report.iri_left_m_km + report.iri_right_m_km) / 2, rtol=1e-15)


def test_report_refuses_what_is_not_a_profile():
    with pytest.raises(roadfrf.InputError, match="Profile"):
        roadfrf.report(np.zeros(10))


def test_intervals_widen_with_the_noise():
    # The posterior's error spectrum grows with the noise it is estimated from: the same
    # road and car with 2, 5 and 10 % sensor noise give ever wider IRI intervals.
    car = roadfrf.HalfCar.paper()
    frf = roadfrf.model_frf(car.matrices(), car.wheelbase_m)
    widths = []
    for noise in (0.02, 0.05, 0.10):
        rec = road_drive(
            car, "B", 320.0, road_length_m=330.0, road_seed=8, seed=9, fs_hz=200.0, noise=noise
        ).recording
        table = roadfrf.report(roadfrf.estimate(rec, frf), segment_m=SEGMENT_M, n_draws=60)
        widths.append(float(np.nanmean(table.iri_high_m_km - table.iri_low_m_km)))
    assert widths[0] < widths[1] < widths[2], widths


def test_stretches_rated_in_one_report_equal_each_rated_alone():
    x, z = _road(5000, seed=12)
    z = z.copy()
    z[2000:2300] = np.nan  # a stop: no estimate
    report = roadfrf.iri(Profile(x / 10.0, x, z), segment_m=SEGMENT_M)
    first = one_path_iri(x[:2000], z[:2000], segment_m=SEGMENT_M)
    second = one_path_iri(x[2300:], z[2300:], segment_m=SEGMENT_M)
    n1, n2 = len(first), len(second)
    assert_array_equal(report.iri_m_km[:n1], first.iri_m_km)
    assert np.isnan(report.iri_m_km[n1])  # the stop: one row without data
    assert_array_equal(report.iri_m_km[n1 + 1 :], second.iri_m_km)
    assert len(report) == n1 + 1 + n2
