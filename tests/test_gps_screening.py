"""GPS fixes dropped or weighted by their reported accuracy and by the speed.

A real phone's first fixes (phyphox, tests/data/phyphox_location_first60.csv:
2755 and 2767 m of reported accuracy, 128 m from the road) and simulated
tracks (tests/phonelog.py) with a first fix kilometres off, a fix that
jumps away, and accuracies in a CSV column or as GPX HDOP.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from phonelog import EPOCH_MS, MOVING_PLAN, simulate_phone_drive
from roadfrf.errors import FileFormatError
from roadfrf.field.fix_screening import MAX_ACCURACY_M, screen_fixes
from roadfrf.field.gps import read_gps

pytest.importorskip("pyproj", reason="GPS tracks need pyproj (the field extra)")

DATA = Path(__file__).parent / "data"
R_M = 6371008.8


def _metres_apart(lat_a, lon_a, lat_b, lon_b) -> np.ndarray:
    lat0 = np.radians(np.mean(lat_b))
    east = R_M * np.cos(lat0) * np.radians(np.asarray(lon_a) - np.asarray(lon_b))
    return np.hypot(east, R_M * np.radians(np.asarray(lat_a) - np.asarray(lat_b)))


@pytest.fixture(scope="module")
def drive():
    return simulate_phone_drive(MOVING_PLAN, seed=3, dropouts=0)


def _write(path, drive, accuracy=None, lat=None, lon=None, speed=True):
    """The drive's GPS CSV (time in ms, lat, lon, speed), with an accuracy column if given."""
    lat = drive.gps_lat if lat is None else lat
    lon = drive.gps_lon if lon is None else lon
    names = ["time", "latitude", "longitude"] + (["speed"] if speed else [])
    cols = [drive.gps_t_ms, lat, lon] + ([drive.gps_speed_m_s] if speed else [])
    if accuracy is not None:
        names.append("accuracy")
        cols.append(accuracy)
    lines = [",".join(names)]
    lines += [",".join(f"{v:.8f}" for v in row) for row in zip(*cols, strict=True)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _moved(lat, lon, i, east_m, north_m):
    """Copies of the fixes with fix(es) ``i`` moved by the given metres."""
    lat, lon = lat.copy(), lon.copy()
    lat[i] += np.degrees(north_m / R_M)
    lon[i] += np.degrees(east_m / (R_M * np.cos(np.radians(lat[i]))))
    return lat, lon


def test_real_phone_first_fixes_are_dropped_and_said():
    # phyphox's first five fixes report 2755, 2767, 165, 165 and 65 m: all
    # dropped (worse than 50 m), one warning naming them; the track then
    # starts at the first fix within 50 m (32 m, at 2.69 s), and its first
    # position lies 9.8 m from the nearest fix of 16 m accuracy or better
    # (with every fix kept, the positions began 87 m off at 0 s, 52 m at 1 s).
    track = read_gps(DATA / "phyphox_location_first60.csv")
    assert len(track.warnings) == 1
    said = track.warnings[0]
    assert "5 of 60 fixes dropped" in said and "2767 m" in said, said
    assert_allclose(track.time_s[0], 2.688573837)
    start = track.on(track.time_s[:1])
    fixes = np.genfromtxt(DATA / "phyphox_location_first60.csv", delimiter=",", skip_header=1)
    good = fixes[fixes[:, 6] <= 16.0]
    gap = _metres_apart(start.lat_deg[0], start.lon_deg[0], good[:, 1], good[:, 2]).min()
    assert gap < 15.0, gap
    assert track.weights is not None and track.weights[0] < 0.2 * np.median(track.weights)


def test_a_first_fix_kilometres_off_with_its_accuracy(tmp_path, drive):
    accuracy = np.full(drive.gps_t_ms.size, 5.0)
    accuracy[0] = 2017.0
    lat, lon = _moved(drive.gps_lat, drive.gps_lon, 0, 1500.0, -1200.0)
    clean = read_gps(_write(tmp_path / "clean.csv", drive), origin_s=EPOCH_MS / 1000)
    track = read_gps(
        _write(tmp_path / "gps.csv", drive, accuracy, lat, lon), origin_s=EPOCH_MS / 1000
    )
    assert len(track.warnings) == 1 and "1 reporting an accuracy worse" in track.warnings[0]
    t = clean.time_s[1:20]
    a, b = track.on(t), clean.on(t)
    # the first seconds where the bad fix was: as without it (the spline's end, a few metres)
    assert _metres_apart(a.lat_deg, a.lon_deg, b.lat_deg, b.lon_deg).max() < 5.0


@pytest.mark.parametrize("speed", [True, False])
def test_a_first_fix_off_without_any_accuracy_is_a_jump(tmp_path, drive, speed):
    # No accuracy column: three first fixes 1.5 km off (consistent with each
    # other, so only the step to the fourth is a jump). The speed (logged, or
    # none) cannot have made that step; the three are dropped as a short run.
    lat, lon = _moved(drive.gps_lat, drive.gps_lon, [0, 1, 2], 1500.0, 0.0)
    track = read_gps(_write(tmp_path / "gps.csv", drive, None, lat, lon, speed=speed),
                     origin_s=EPOCH_MS / 1000)  # fmt: skip
    assert len(track.warnings) == 1
    assert "3 off the track by a jump" in track.warnings[0], track.warnings
    assert track.time_s.size == drive.gps_t_ms.size - 3
    got = track.on(track.time_s)
    assert _metres_apart(got.lat_deg, got.lon_deg, lat[3:], lon[3:]).max() < 15.0


def test_a_fix_that_jumps_away_mid_drive(tmp_path, drive):
    # One fix 200 m off the road with an ordinary reported accuracy (5 m):
    # the logged speed (about 12 m/s) cannot go there and back in 1 s each.
    accuracy = np.full(drive.gps_t_ms.size, 5.0)
    i = drive.gps_t_ms.size // 2
    lat, lon = _moved(drive.gps_lat, drive.gps_lon, i, 0.0, 200.0)
    track = read_gps(_write(tmp_path / "gps.csv", drive, accuracy, lat, lon),
                     origin_s=EPOCH_MS / 1000)  # fmt: skip
    assert "1 off the track by a jump" in track.warnings[0]
    assert "up to 2" in track.warnings[0]  # ~200 m
    clean = read_gps(_write(tmp_path / "clean.csv", drive, accuracy), origin_s=EPOCH_MS / 1000)
    d_clean = clean.distance_function()(clean.time_s[-1])
    assert_allclose(track.distance_function()(track.time_s[-1]), d_clean, rtol=0.002)


def test_weights_follow_the_reported_accuracy(tmp_path, drive):
    # Fix 40 m off that says so (accuracy 45 m, kept): weighted by (a_ref /
    # a)^2 it moves the track far less than an unweighted fix does.
    n = drive.gps_t_ms.size
    i = n // 3
    lat, lon = _moved(drive.gps_lat, drive.gps_lon, i, 0.0, 40.0)
    said = np.full(n, 4.0)
    said[i] = 45.0
    weighted = read_gps(_write(tmp_path / "w.csv", drive, said, lat, lon), origin_s=EPOCH_MS / 1000)
    plain = read_gps(_write(tmp_path / "p.csv", drive, None, lat, lon), origin_s=EPOCH_MS / 1000)
    clean = read_gps(_write(tmp_path / "c.csv", drive), origin_s=EPOCH_MS / 1000)
    t = clean.time_s[i : i + 1]
    off = {
        name: _metres_apart(
            tr.on(t).lat_deg, tr.on(t).lon_deg, clean.on(t).lat_deg, clean.on(t).lon_deg
        )[0]  # fmt: skip
        for name, tr in (("weighted", weighted), ("plain", plain))
    }
    assert not weighted.warnings and not plain.warnings
    assert off["weighted"] < 0.25 * off["plain"], off


def test_gpx_hdop_is_an_accuracy(tmp_path, drive):
    from datetime import datetime, timezone

    def iso(ms):
        return datetime.fromtimestamp(ms / 1000, tz=timezone.utc).isoformat().replace("+00:00", "Z")

    hdop = np.full(drive.gps_t_ms.size, 1.0)
    hdop[:2] = 400.0  # x 5 m: 2000 m
    lat, lon = _moved(drive.gps_lat, drive.gps_lon, [0, 1], -900.0, 900.0)
    points = "\n".join(
        f'<trkpt lat="{la:.8f}" lon="{lo:.8f}"><time>{iso(ms)}</time><hdop>{h:g}</hdop></trkpt>'
        for ms, la, lo, h in zip(drive.gps_t_ms, lat, lon, hdop, strict=True)
    )
    path = tmp_path / "track.gpx"
    path.write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n<gpx version="1.1" creator="t" '
        f'xmlns="http://www.topografix.com/GPX/1/1"><trk><trkseg>\n{points}\n</trkseg></trk></gpx>\n',
        encoding="utf-8",
    )
    pytest.importorskip("gpxpy")
    track = read_gps(path, origin_s=EPOCH_MS / 1000)
    assert "2 of" in track.warnings[0] and "2000 m" in track.warnings[0], track.warnings
    assert any("hdop" in n.lower() for n in track.notes)


def test_no_fix_accurate_enough_is_refused(tmp_path, drive):
    accuracy = np.full(drive.gps_t_ms.size, 80.0)
    accuracy[:3] = 10.0
    with pytest.raises(FileFormatError, match=f"within {MAX_ACCURACY_M:g} m"):
        read_gps(_write(tmp_path / "gps.csv", drive, accuracy), origin_s=EPOCH_MS / 1000)


def test_screen_keeps_a_clean_track_whole():
    # A straight drive at 12 m/s, 1 Hz, 3 m noise: nothing dropped.
    rng = np.random.default_rng(7)
    t = np.arange(200.0)
    east = 12.0 * t + rng.normal(0, 3, t.size)
    north = rng.normal(0, 3, t.size)
    screen = screen_fixes(east, north, t, np.full(t.size, 12.0), np.full(t.size, 4.0))
    assert screen.keep.all() and screen.warning(t.size) is None
    assert_allclose(screen.weights, 1.0)
