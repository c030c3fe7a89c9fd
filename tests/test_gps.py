"""GPS tracks: speed, distance and positions (roadfrf.field.gps).

References: the simulated truth of tests/phonelog.py (1 Hz fixes with 3 m
of noise per coordinate along a curve of 600 m radius); geodesic distances
on WGS 84 (pyproj.Geod, Karney's algorithm). Tolerances: distance within
1 % (the issue's requirement; measured 0.02 % to 0.43 %), speed within the
measured RMS errors times 1.5.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from phonelog import EPOCH_MS, MOVING_PLAN, STOPS_PLAN, simulate_phone_drive, write_gps_csv
from roadfrf.assessment.report import segment_positions
from roadfrf.errors import FileFormatError
from roadfrf.field.gps import read_gps

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("gps")


@pytest.fixture(scope="module", params=["moving", "stops"])
def drive(request):
    plan = MOVING_PLAN if request.param == "moving" else STOPS_PLAN
    return simulate_phone_drive(plan, seed=3, dropouts=0)


def _track(tmp_path, drive, **kwargs):
    path = tmp_path / "gps.csv"
    write_gps_csv(path, drive, **kwargs)
    return read_gps(path, origin_s=EPOCH_MS / 1000)


@pytest.mark.parametrize("speed", ["m/s", None])
def test_distance_along_the_track_within_1_percent(tmp_path, drive, speed):
    track = _track(tmp_path, drive, speed=speed)
    t = np.arange(0.0, track.time_s[-1], 0.5)
    truth = np.interp(t, drive.time_s, drive.travel_m)
    assert_allclose(track.distance_function()(t)[-1], truth[-1], rtol=0.01)
    rms = np.sqrt(
        np.mean((track.on(t).speed_m_s - np.interp(t, drive.time_s, drive.speed_m_s)) ** 2)
    )
    assert rms < (0.15 if speed else 1.1)


def test_stops_do_not_add_distance(tmp_path):
    drive = simulate_phone_drive(STOPS_PLAN, seed=4, dropouts=0)
    track = _track(tmp_path, drive, speed=None)
    stopped = np.arange(62.0, 76.0, 0.1)  # the first stop lasts from 61 s to 76 s
    d = track.distance_function()(stopped)
    # 3 m of noise per fix: the smoothed track wanders by a few metres while at rest, where
    # summing the lengths of the steps between fixes would add some 70 m
    assert abs(d[-1] - d[0]) < 8.0


def test_positions_are_smoothed_fixes(tmp_path, drive):
    track = _track(tmp_path, drive)
    on = track.on(track.time_s)
    import pyproj

    _, _, dist = pyproj.Geod(ellps="WGS84").inv(
        on.lon_deg, on.lat_deg, track.lon_deg, track.lat_deg
    )
    assert 1.5 < np.sqrt(np.mean(dist**2)) < 5.0  # 3 m per coordinate: 4.2 m apart on average


def test_a_speed_column_in_km_h_is_converted_and_said(tmp_path, drive):
    ms = _track(tmp_path, drive, speed="m/s")
    kmh = _track(tmp_path, drive, speed="km/h")
    assert any("as km/h" in n for n in kmh.notes)
    t = np.arange(0.0, ms.time_s[-1], 1.0)
    # the file holds 3 decimals of either unit: 1 mm/s apart at most
    assert_allclose(kmh.on(t).speed_m_s, ms.on(t).speed_m_s, atol=2e-3)


def test_a_speed_header_in_km_h(tmp_path, drive):
    track = _track(tmp_path, drive, speed="km/h", header=("time", "lat", "lon", "Speed (km/h)"))
    assert any("km/h by its header" in n for n in track.notes)


def test_segment_positions_interpolate_along_distance():
    d = np.array([0.0, 50.0, 50.0, 49.9, 100.0])  # a stop, and the noise of one
    lat = np.array([48.0, 48.001, 48.001, 48.001, 48.002])
    lon = np.array([11.0, 11.0, 11.0, 11.0, 11.0])
    pos = segment_positions(d, lat, lon, [0.0, 25.0], [25.0, 100.0])
    assert_allclose(pos["start_lat"], [48.0, 48.0005])
    assert_allclose(pos["end_lat"], [48.0005, 48.002])


def test_a_track_without_positions_is_refused(tmp_path):
    path = tmp_path / "gps.csv"
    path.write_text("time,speed\n0,1\n1,2\n", encoding="utf-8")
    with pytest.raises(FileFormatError, match="no lat/latitude column"):
        read_gps(path)
    path.write_text("time,lat,lon\n" + "".join(f"{k},95,11\n" for k in range(6)), encoding="utf-8")
    with pytest.raises(FileFormatError, match="beyond"):
        read_gps(path)
