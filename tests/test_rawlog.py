"""Raw phone and logger logs into recordings (roadfrf.field.rawlog, roadfrf.field.logimport).

The logs are made by roadfrf's own simulator (tests/phonelog.py): the
paper's half car on an ISO 8608 class C road, a phone fixed in it tilted by
(25, -40, 70) degrees, sampling at 100 Hz with jittered instants and time
stamps in whole milliseconds, GPS fixes at 1 Hz with 3 m of noise.

References: the simulated truth (body acceleration, rear wheel travel);
1 g = 9.80665 m/s^2 (the conventional value, CGPM 1901); the formats named
in method.md section 9 (Raw logs).

Tolerances: distance within 1 % (the issue's requirement; measured 0.02 %
with the receiver's speed, 0.43 % from positions alone on the drive with
stops); the vertical acceleration within 4 % of the simulated body
acceleration in 0.5-15 Hz (2.7 % measured: the phone's 5 % white noise in
that band, the jitter and the ms rounding); units, separators, time formats
and gravity within 0.5 % of each other (the issue's requirement; 0.07 %
measured, without gravity, where the vertical is the vibration's axis).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.signal
from numpy.testing import assert_allclose
from scipy.interpolate import CubicSpline

from phonelog import (
    EPOCH_MS,
    MOVING_PLAN,
    STOPS_PLAN,
    simulate_phone_drive,
    write_accel,
    write_gps_csv,
    write_gpx,
)
from roadfrf.errors import FileFormatError, InputError
from roadfrf.field.accel import G_M_S2, accel_columns, read_accel_log
from roadfrf.field.logimport import import_log, output_paths
from roadfrf.field.rawlog import normalise, read_table, time_in_seconds

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("rawlog")


@pytest.fixture(scope="module")
def drive():
    """A moving drive without dropouts (the must-show log)."""
    return simulate_phone_drive(MOVING_PLAN, seed=5, dropouts=0)


@pytest.fixture(scope="module")
def stops():
    """A drive with two stops, three dropouts of 50-300 ms and two swapped rows."""
    return simulate_phone_drive(STOPS_PLAN, seed=6, dropouts=3)


def _truth_at(drive, rec, values):
    """Simulated ``values`` at the recording's sample times (its time 0 is the first stamp)."""
    offset = (drive.phone_t_ms.min() - EPOCH_MS) / 1000.0
    return CubicSpline(drive.time_s, values)(rec.time_s + offset)


def _band(x, fs_hz, band=(0.5, 15.0)):
    sos = scipy.signal.butter(4, band, btype="band", fs=fs_hz, output="sos")
    return scipy.signal.sosfiltfilt(sos, x)


def _import(tmp_path, drive, *, gps_speed="m/s", **log):
    accel, gps = tmp_path / "accel.csv", tmp_path / "gps.csv"
    write_accel(accel, drive, **log)
    write_gps_csv(gps, drive, speed=gps_speed)
    return import_log(accel, gps_path=gps)


# --------------------------------------------------------------------------
# Tables and column names


@pytest.mark.parametrize(
    ("name", "key", "unit"),
    [
        ("Acceleration x (m/s^2)", "acceleration_x", "m/s^2"),
        ("accelerometerAccelerationX(G)", "accelerometeracceleration_x", "G"),
        ("az [g]", "az", "g"),
        ("Time since start in ms ", "time_since_start_in_ms", ""),
        ('"Time (s)"', "time", "s"),
        ("gFx", "gfx", ""),
    ],
)
def test_header_names_are_normalised_with_their_units(name, key, unit):
    assert normalise(name) == (key, unit)


@pytest.mark.parametrize(
    ("header", "expected"),
    [
        (["time", "x", "y", "z"], ("x", "y", "z")),
        (["t", "ax", "ay", "az"], ("ax", "ay", "az")),
        (["timestamp", "acc_x", "acc_y", "acc_z"], ("acc_x", "acc_y", "acc_z")),
        (  # Phyphox, with and without gravity: the one with gravity is taken
            [
                "Time (s)",
                "Linear Acceleration x (m/s^2)",
                "Linear Acceleration y (m/s^2)",
                "Linear Acceleration z (m/s^2)",
                "Acceleration x (m/s^2)",
                "Acceleration y (m/s^2)",
                "Acceleration z (m/s^2)",
                "Absolute acceleration (m/s^2)",
            ],
            ("Acceleration x (m/s^2)", "Acceleration y (m/s^2)", "Acceleration z (m/s^2)"),
        ),
        (["time", "gFx", "gFy", "gFz", "TgF"], ("gFx", "gFy", "gFz")),  # Physics Toolbox
        (["time", "seconds_elapsed", "z", "y", "x"], ("x", "y", "z")),  # Sensor Logger
        (["time", "gyro_x", "gyro_y", "gyro_z", "vertical"], ("vertical",)),
        (["Time", "Z"], ("Z",)),
    ],
)
def test_acceleration_columns_are_found_by_name(header, expected):
    assert accel_columns(header[1:]) == expected  # the time column comes first


def test_a_header_without_accelerations_names_what_is_accepted():
    with pytest.raises(InputError, match="x,y,z"):
        accel_columns(["time", "pressure"])


@pytest.mark.parametrize(
    ("text", "delimiter", "decimal_comma"),
    [
        ("time,x,y,z\n0,1,2,3\n10,1,2,3\n", ",", False),
        ("time\tx\ty\tz\n0\t1\t2\t3\n10\t1\t2\t3\n", "\t", False),
        ("time;x;y;z\n0;1;2;3\n10;1;2;3\n", ";", False),
        ("time;x;y;z\n0;1,5;2;3\n10;1,5;2;3\n", ";", True),
        ('sep=,\n# a comment\n"time","x","y","z"\n0,1,2,3\n10,1,2,3\n', ",", False),
    ],
)
def test_tables_in_csv_tsv_and_semicolons(tmp_path, text, delimiter, decimal_comma):
    path = tmp_path / "log.txt"
    path.write_text(text, encoding="utf-8")
    table = read_table(path)
    assert table.delimiter == delimiter
    assert table.decimal_comma == decimal_comma
    assert table.names == ("time", "x", "y", "z")
    assert_allclose(table.numbers("x"), [1.5, 1.5] if decimal_comma else [1.0, 1.0])


def test_a_bad_field_is_named_by_line_and_column(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("time,x,y,z\n0,1,2,3\n10,1,oops,3\n", encoding="utf-8")
    with pytest.raises(FileFormatError, match=r"line 3, column 'y' holds 'oops'"):
        read_accel_log(path)


# --------------------------------------------------------------------------
# Time


@pytest.mark.parametrize(
    ("values", "name", "unit", "absolute"),
    [
        (np.arange(5) * 0.01, "time", "s", False),
        (np.arange(5) * 10.0, "timestamp", "ms", False),
        (np.arange(5) * 1e4, "t", "us", False),
        (np.arange(5) * 1e7, "t", "ns", False),
        (1.7e9 + np.arange(5) * 0.01, "time", "s", True),
        (1.7e12 + np.arange(5) * 10.0, "time", "ms", True),
        (1.7e18 + np.arange(5) * 1e7, "time", "ns", True),
        (3.6e12 + np.arange(5) * 1e7, "t", "ns", False),  # ns since a phone's boot
        (np.arange(5) * 0.5, "Time (ms)", "ms", False),  # the header decides: 2 kHz
        (np.arange(5) * 60.0, "Time since start in ms", "ms", False),  # 16.7 Hz
    ],
)
def test_time_units_are_found(values, name, unit, absolute):
    t, is_absolute, note = time_in_seconds(values, name=name)
    scale = {"s": 1, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[unit]
    assert_allclose(t, np.asarray(values) * scale, rtol=1e-12)
    assert is_absolute == absolute
    assert f"taken as {unit}" in note


def test_iso_8601_times_with_offsets_and_times_of_day():
    iso = np.array(["2024-05-04T10:00:00.000Z", "2024-05-04T12:00:00.010+02:00",
                    "2024-05-04 10:00:00,020"])  # fmt: skip
    t, absolute, note = time_in_seconds(iso)
    assert absolute and "ISO 8601" in note
    assert_allclose(t - 1_714_816_800.0, [0.0, 0.01, 0.02], atol=1e-6)
    clock = np.array(["10:00:00:000", "10:00:00:010"])  # Physics Toolbox's HH:MM:SS:ms
    t, absolute, _ = time_in_seconds(clock)
    assert not absolute
    assert_allclose(np.diff(t), [0.01], atol=1e-9)


def test_a_time_unit_given_wins_and_an_unknown_one_is_refused():
    t, _, note = time_in_seconds(np.arange(3) * 10.0, unit="s")
    assert_allclose(t, [0, 10, 20]) and "as told" in note
    with pytest.raises(InputError, match="allowed: auto, s, ms, us, ns"):
        time_in_seconds(np.arange(3.0), unit="minutes")


# --------------------------------------------------------------------------
# Units of acceleration


@pytest.mark.parametrize(
    ("header", "scale", "says"),
    [
        ("t,ax [g],ay [g],az [g]", G_M_S2, "by the header"),
        ("t,gFx,gFy,gFz", G_M_S2, "by the header"),
        ("t,x,y,z", None, "taken as"),
    ],
)
def test_units_from_the_header_or_gravity(tmp_path, header, scale, says):
    rows = [f"{k * 0.01:.2f},0.1,0.2,0.97" for k in range(50)]  # gravity reads 0.98
    path = tmp_path / "log.csv"
    path.write_text(header + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
    raw = read_accel_log(path)
    expected = G_M_S2 if scale is None else scale  # about 1: g
    assert_allclose(raw.accel_m_s2[2], 0.97 * expected)
    assert says in raw.notes[1]


def test_a_header_unit_that_gravity_contradicts_is_refused(tmp_path):
    rows = [f"{k * 0.01:.2f},0.1,0.2,0.97" for k in range(50)]  # gravity reads 0.98: g
    path = tmp_path / "log.csv"
    path.write_text("t,ax (m/s^2),ay (m/s^2),az (m/s^2)\n" + "\n".join(rows) + "\n")
    with pytest.raises(InputError, match=r"reads 0.995, 1 g in g, .* not in m/s\^2 by the header"):
        read_accel_log(path)


def test_gravity_in_m_s2_and_an_option_that_overrides(tmp_path):
    rows = [f"{k * 0.01:.2f},0.5,1.2,9.7" for k in range(50)]
    path = tmp_path / "log.csv"
    path.write_text("t,x,y,z\n" + "\n".join(rows) + "\n", encoding="utf-8")
    assert_allclose(read_accel_log(path).accel_m_s2[2], 9.7)
    with pytest.raises(InputError, match="gravity reads 9.79, 1 g in m/s"):
        read_accel_log(path, accel_units="g")  # gravity contradicts it
    linear = tmp_path / "linear.csv"  # no gravity in it: the option decides
    rows = [f"{k * 0.01:.2f},0.05,0.02,{0.1 * (-1) ** k}" for k in range(50)]
    linear.write_text("t,x,y,z\n" + "\n".join(rows) + "\n", encoding="utf-8")
    assert_allclose(read_accel_log(linear, accel_units="g").accel_m_s2[0], 0.05 * G_M_S2)
    with pytest.raises(InputError, match="allowed: auto, m/s2, g"):
        read_accel_log(path, accel_units="ft/s2")


# --------------------------------------------------------------------------
# The import of a phone-like log


def test_import_gives_the_body_acceleration_speed_and_distance(tmp_path, drive):
    result = _import(tmp_path, drive)
    (rec,) = result.recordings
    assert rec.sensors == ("body",)
    assert_allclose(rec.fs_hz, 100.0, rtol=1e-9)
    assert_allclose(np.diff(rec.time_s), 0.01, atol=1e-9)
    fs = rec.fs_hz
    truth = _truth_at(drive, rec, drive.body_m_s2)
    err = np.linalg.norm(_band(rec.channels["body"] - truth, fs)) / np.linalg.norm(_band(truth, fs))
    assert err < 0.04
    travelled = _truth_at(drive, rec, drive.travel_m)
    assert_allclose(rec.distance_m[-1] - rec.distance_m[0], travelled[-1] - travelled[0], rtol=0.01)
    assert_allclose(rec.speed_m_s, _truth_at(drive, rec, drive.speed_m_s), atol=0.3)
    assert result.origin.startswith("2024-05-04T10:00:00")
    notes = " ".join(result.notes)
    assert "taken as ms" in notes and "taken as g" in notes and "sorted" in notes
    assert "tilted 47" in notes  # the phone's z is 47.3 deg from the vertical
    assert rec.lat_deg is not None and abs(rec.lat_deg[0] - 48.137) < 1e-3


def test_positions_alone_give_the_distance_within_1_percent(tmp_path, stops):
    (rec,) = _import(tmp_path, stops, gps_speed=None).recordings
    travelled = _truth_at(stops, rec, stops.travel_m)
    assert_allclose(rec.distance_m[-1], travelled[-1] - travelled[0], rtol=0.01)


def _same(a, b):
    fs = a.fs_hz
    va, vb = _band(a.channels["body"], fs), _band(b.channels["body"], fs)
    return np.linalg.norm(va - vb) / np.linalg.norm(va)


@pytest.fixture(scope="module")
def reference(tmp_path_factory, drive):
    return _import(tmp_path_factory.mktemp("ref"), drive).recordings[0]


@pytest.mark.parametrize(
    "variant",
    [
        {"units": "m/s2"},
        {"units": "m/s2", "gravity": False},
        {"units": "g", "sep": "\t", "time": "ns"},
        {"units": "g", "sep": ";", "decimal_comma": True, "time": "iso"},
        {"units": "g", "header": ("Time (s)", "ax", "ay", "az"), "time": "s"},
    ],
    ids=["m/s2", "no gravity", "tsv ns", "semicolon comma iso", "seconds"],
)
def test_other_units_and_formats_give_the_same_recording(tmp_path, drive, reference, variant):
    (rec,) = _import(tmp_path, drive, **variant).recordings
    assert rec.time_s.shape == reference.time_s.shape
    assert _same(reference, rec) < 0.005
    assert_allclose(rec.distance_m, reference.distance_m, rtol=1e-6, atol=1e-6)


def test_a_gpx_track_gives_the_same_distance(tmp_path, drive, reference):
    accel, gpx = tmp_path / "accel.csv", tmp_path / "track.gpx"
    write_accel(accel, drive, time="iso")
    write_gpx(gpx, drive)
    (rec,) = import_log(accel, gps_path=gpx).recordings
    travelled = _truth_at(drive, rec, drive.travel_m)
    assert_allclose(rec.distance_m[-1], travelled[-1] - travelled[0], rtol=0.01)


def test_gps_speed_in_km_h_is_recognised(tmp_path, drive, reference):
    result = _import(tmp_path, drive, gps_speed="km/h")
    assert any("as km/h" in n for n in result.notes)
    assert_allclose(result.recordings[0].speed_m_s, reference.speed_m_s, atol=1e-3)


def test_a_gap_longer_than_the_limit_splits_the_log(tmp_path, drive):
    accel, gps = tmp_path / "accel.csv", tmp_path / "gps.csv"
    write_accel(accel, drive)
    write_gps_csv(gps, drive)
    lines = accel.read_text().splitlines()
    del lines[8000:8100]  # one second without samples, 80 s into the log
    accel.write_text("\n".join(lines) + "\n")
    result = import_log(accel, gps_path=gps)
    first, second = result.recordings
    assert any("not bridged" in n for n in result.notes)
    assert 79 < first.time_s[-1] < 81 and 80 < second.time_s[0] < 82
    assert second.distance_m[0] > first.distance_m[-1]  # one distance along the track
    assert output_paths("out/drive.csv", 2) == [Path("out/drive_1.csv"), Path("out/drive_2.csv")]
    assert output_paths("drive.csv", 1) == [Path("drive.csv")]


def test_dropped_samples_are_bridged_and_said(tmp_path, stops):
    result = _import(tmp_path, stops)
    (rec,) = result.recordings
    notes = " ".join(result.notes)
    assert "bridged by straight lines" in notes and "sorted by time" in notes
    assert_allclose(np.diff(rec.time_s), 0.01, atol=1e-9)


def test_a_gps_track_on_another_clock_is_refused(tmp_path, drive):
    accel, gps = tmp_path / "accel.csv", tmp_path / "gps.csv"
    write_accel(accel, drive, time="ms")
    write_gps_csv(gps, drive, time="s_relative")
    with pytest.raises(InputError, match="on the accelerometer's clock"):
        import_log(accel, gps_path=gps)
    write_accel(accel, drive, time="ms_relative")
    lines = gps.read_text().splitlines()
    shifted = [lines[0]] + [f"{float(x.split(',')[0]) + 5000:.3f}," + x.split(",", 1)[1]
                            for x in lines[1:]]  # fmt: skip
    gps.write_text("\n".join(shifted) + "\n")
    with pytest.raises(InputError, match="does not overlap"):
        import_log(accel, gps_path=gps)


def test_a_log_without_gps_has_no_speed(tmp_path, drive):
    accel = tmp_path / "accel.csv"
    write_accel(accel, drive, sep="\t")
    (rec,) = import_log(accel, sensor="rear_axle").recordings
    assert rec.sensors == ("rear_axle",) and rec.speed_m_s is None and rec.lat_deg is None


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"sensor": "speed"}, "sensor='speed'"),
        ({"sensor": "a b"}, "letters, digits"),
        ({"rate_hz": 0.0}, "rate_hz=0.0"),
    ],
)
def test_bad_options_are_named(tmp_path, drive, kwargs, match):
    accel = tmp_path / "accel.csv"
    write_accel(accel, drive)
    with pytest.raises(InputError, match=match):
        import_log(accel, **kwargs)


def test_a_lower_rate_is_anti_aliased(tmp_path, drive):
    accel = tmp_path / "accel.csv"
    write_accel(accel, drive)
    result = import_log(accel, rate_hz=40.0)
    (rec,) = result.recordings
    assert_allclose(rec.fs_hz, 40.0)
    assert any("anti-aliased" in n for n in result.notes)
    truth = _truth_at(drive, rec, drive.body_m_s2)
    err = np.linalg.norm(_band(rec.channels["body"] - truth, 40.0, (0.5, 12.0)))
    assert err / np.linalg.norm(_band(truth, 40.0, (0.5, 12.0))) < 0.08


# --------------------------------------------------------------------------
# Files as phone apps write them (header names as those apps use)


def _write_rows(path, header, rows, sep=","):
    path.write_text(
        sep.join(header) + "\n" + "\n".join(sep.join(r) for r in rows) + "\n", encoding="utf-8"
    )


def test_a_sensor_logger_style_pair_of_files(tmp_path, drive, reference):
    """Nanosecond epoch ``time`` with ``seconds_elapsed``, axes z, y, x; GPS with -1 speeds."""
    f = drive.specific_force  # m/s^2 with gravity
    ns = (drive.phone_t_ms * 1_000_000).astype(np.int64)
    rows = [
        [str(n), f"{(n - ns.min()) / 1e9:.3f}", f"{f[2, k]:.5f}", f"{f[1, k]:.5f}",
         f"{f[0, k]:.5f}"]
        for k, n in enumerate(ns)
    ]  # fmt: skip
    _write_rows(
        tmp_path / "TotalAcceleration.csv", ["time", "seconds_elapsed", "z", "y", "x"], rows
    )
    speed = drive.gps_speed_m_s.copy()
    speed[::7] = -1.0  # no Doppler fix
    gps_ns = (drive.gps_t_ms * 1_000_000).astype(np.int64)
    header = ["time", "seconds_elapsed", "horizontalAccuracy", "speed", "bearing", "altitude",
              "longitude", "latitude"]  # fmt: skip
    rows = [
        [str(n), "0", "3.0", f"{v:.3f}", "0", "500", f"{lo:.8f}", f"{la:.8f}"]
        for n, v, lo, la in zip(gps_ns, speed, drive.gps_lon, drive.gps_lat, strict=True)
    ]
    _write_rows(tmp_path / "Location.csv", header, rows)
    result = import_log(tmp_path / "TotalAcceleration.csv", gps_path=tmp_path / "Location.csv")
    (rec,) = result.recordings
    assert any("taken as ns" in n for n in result.notes)
    assert any("interpolated" in n for n in result.notes)
    assert _same(reference, rec) < 0.005
    assert_allclose(rec.distance_m[-1], reference.distance_m[-1], rtol=0.005)


def test_a_phyphox_style_pair_of_files(tmp_path, drive, reference):
    """Relative seconds, quoted names with units, semicolons and decimal commas."""
    f = drive.specific_force
    t = (drive.phone_t_ms - EPOCH_MS) / 1000.0
    header = ['"Time (s)"', '"Acceleration x (m/s^2)"', '"Acceleration y (m/s^2)"',
              '"Acceleration z (m/s^2)"', '"Absolute acceleration (m/s^2)"']  # fmt: skip
    rows = [
        [f"{t[k]:.4f}".replace(".", ",")]
        + [f"{x:.5f}".replace(".", ",") for x in (*f[:, k], np.linalg.norm(f[:, k]))]
        for k in range(t.size)
    ]
    _write_rows(tmp_path / "Accelerometer.csv", header, rows, sep=";")
    tg = (drive.gps_t_ms - EPOCH_MS) / 1000.0
    header = ['"Time (s)"', '"Latitude (°)"', '"Longitude (°)"', '"Height (m)"',
              '"Velocity (m/s)"', '"Direction (°)"', '"Horizontal Accuracy (m)"']  # fmt: skip
    rows = [
        [f"{a:.3f}", f"{la:.8f}", f"{lo:.8f}", "500", f"{v:.3f}", "0", "3"]
        for a, la, lo, v in zip(tg, drive.gps_lat, drive.gps_lon, drive.gps_speed_m_s,
                                strict=True)
    ]  # fmt: skip
    _write_rows(tmp_path / "Location.csv", [h.replace('"', "") for h in header], rows)
    result = import_log(tmp_path / "Accelerometer.csv", gps_path=tmp_path / "Location.csv")
    (rec,) = result.recordings
    assert any("by the header" in n for n in result.notes)  # (m/s^2)
    assert _same(reference, rec) < 0.005
    assert_allclose(rec.distance_m[-1], reference.distance_m[-1], rtol=1e-3)
