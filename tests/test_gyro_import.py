"""``roadfrf import ACCEL --gyro GYRO --gps GPS``: the body's pitch rate from a phone's gyroscope.

A tilted phone in a pitching half car (:class:`roadfrf.model.vehicle.PhoneCar`)
logs its accelerometer and, as phyphox does, its gyroscope to a file of
its own, with a bias on each axis; the imported ``pitch_rate`` is judged
against the simulated body's pitch rate in the road's band.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from phonelog import simulate_phone_drive, write_accel, write_gps_csv, write_gyro
from roadfrf.cli.main import main
from roadfrf.io.tables import read_recording
from roadfrf.model.vehicle import HalfCar, PhoneCar

#: Speeding up and slowing down between 8 and 15 m/s: the direction of travel shows.
PLAN = [(0, 8), (30, 14), (30, 9), (30, 15), (30, 10)]
pytest.importorskip("pyproj", reason="a GPS track needs pyproj (the field extra)")

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("gyro_import")


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("gyro")
    car = PhoneCar(HalfCar(), sensor_ahead_m=0.6)
    drive = simulate_phone_drive(PLAN, seed=3, road_class="C", car=car,
                                 gyro_bias_rad_s=(0.01, -0.02, 0.005))  # fmt: skip
    paths = {k: folder / f"{k}.csv" for k in ("accel", "gyro", "gps")}
    write_accel(paths["accel"], drive, units="m/s2", header=("time", "x", "y", "z"),
                time="s_relative")  # fmt: skip
    write_gyro(paths["gyro"], drive)
    write_gps_csv(paths["gps"], drive, time="s_relative")
    return drive, paths, folder


def _band(x, fs):
    sos = scipy.signal.butter(4, (0.5, 5.0), btype="band", fs=fs, output="sos")
    return scipy.signal.sosfiltfilt(sos, x)


def test_pitch_rate_is_the_body_s(logs, capsys):
    drive, paths, folder = logs
    out = folder / "drive.csv"
    argv = ["import", paths["accel"], "--gyro", paths["gyro"], "--gps", paths["gps"]]
    assert main([str(a) for a in [*argv, "--out", out]]) == 0
    err = capsys.readouterr().err
    assert "pitch_rate from the gyroscope" in err
    rec = read_recording(out)
    assert {"body", "pitch_rate"} <= set(rec.channels)
    truth = np.interp(rec.time_s, drive.time_s, drive.pitch_rate_rad_s)
    got, want = _band(rec.channels["pitch_rate"], rec.fs_hz), _band(truth, rec.fs_hz)
    inner = slice(int(5 * rec.fs_hz), -int(5 * rec.fs_hz))
    got, want = got[inner], want[inner]
    assert np.corrcoef(got, want)[0, 1] > 0.95  # the sign is right, the axis too
    assert 0.9 < np.std(got) / np.std(want) < 1.1


def test_without_gps_no_pitch_rate_and_why(logs, capsys):
    _, paths, folder = logs
    out = folder / "nogps.csv"
    assert main([str(a) for a in ["import", paths["accel"], "--gyro", paths["gyro"],
                                   "--out", out]]) == 0  # fmt: skip
    assert "pitch_rate not written" in capsys.readouterr().err
    assert "pitch_rate" not in read_recording(out).channels


def test_a_gyroscope_on_another_clock_is_refused(logs, capsys):
    _, paths, folder = logs
    shifted = folder / "late.csv"
    lines = paths["gyro"].read_text().splitlines()
    moved = [lines[0]] + [
        ",".join([f"{float(r.split(',')[0]) + 500.0:.3f}", *r.split(",")[1:]]) for r in lines[1:]
    ]
    shifted.write_text("\n".join(moved) + "\n")
    out = folder / "late_drive.csv"
    argv = ["import", paths["accel"], "--gyro", shifted, "--gps", paths["gps"], "--out", out]
    assert main([str(a) for a in argv]) == 2
    assert "one clock" in capsys.readouterr().err
    assert not out.exists()
