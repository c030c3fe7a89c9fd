"""A phone and no hump: the gyroscope as a sensor, and the car identified from its drives.

The pitch rate's FRF is checked against the simulator's steady state (two
independent paths: the modal expansion of the FRF and the first-order-hold
recursion), and the phone's body row against bounce minus its place times
pitch. Calibration from drives runs on a car drawn from another class's
ranges than the prior it is given, its FRF judged against the exact one
and against its own stated uncertainty; the refusals each name their cause.
"""

from __future__ import annotations

import numpy as np
import pytest

from roadfrf.calibration.car_classes import CAR_CLASSES, class_prior, draw_car
from roadfrf.calibration.from_drives import calibrate_from_drives
from roadfrf.cli.main import main
from roadfrf.errors import InputError
from roadfrf.io.frffile import load_frf, save_frf
from roadfrf.io.tables import write_recording
from roadfrf.model.frf import model_frf, output_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import HalfCar, PhoneCar
from roadfrf.simulation.recordings import simulate_drive
from roadfrf.simulation.response import simulate_response

PHONE = ("body", "pitch_rate")
FS_HZ = 100.0
BAND_HZ = (0.5, 20.0)

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("from_drives")


def _drives(car, speeds, *, length_m=800.0, seed=0, road_class="B"):
    out = []
    for i, v in enumerate(speeds):
        road = iso8608_road(road_class, road_length_m=length_m + 10.0, seed=seed + i)
        rec, _ = simulate_drive(
            car,
            road,
            road_length_m=length_m,
            speed_m_s=v,
            fs_hz=FS_HZ,
            noise=0.05,
            seed=seed + 100 + i,
            sensors=PHONE,
        )
        out.append(rec)
    return out


def test_pitch_rate_frf_is_the_simulated_steady_state():
    car = PhoneCar(HalfCar(), sensor_ahead_m=0.7)
    mat = car.matrices()
    fs, f0 = 400.0, 1.3
    t = np.arange(int(100 * fs)) / fs
    road = np.vstack([0.01 * np.sin(2 * np.pi * f0 * t), np.zeros_like(t)])
    y = simulate_response(mat, road, fs, sensors=PHONE)
    tail = t[-int(10 * fs) :]
    basis = np.column_stack([np.sin(2 * np.pi * f0 * tail), np.cos(2 * np.pi * f0 * tail)])
    H = output_frf(mat, [f0], PHONE)[:, 0, 0]
    for i in range(2):
        c = np.linalg.lstsq(basis, y[i, -tail.size :], rcond=None)[0]
        # y = |H| r0 sin(w t + arg H): sin and cos coefficients |H| r0 (cos, sin) of arg H
        assert abs(complex(c[0], c[1]) - 0.01 * H[i]) < 1e-3 * 0.01 * abs(H[i])


def test_phone_body_row_is_bounce_less_place_times_pitch():
    f = np.geomspace(0.3, 30.0, 50)
    x = -0.4
    half = HalfCar().matrices()
    H = output_frf(PhoneCar(HalfCar(), x).matrices(), f, ("body", "pitch_rate"))
    bounce = output_frf(half, f, ("body",))[0]
    pitch_acc = H[1] * (2j * np.pi * f)  # the rate's derivative
    np.testing.assert_allclose(H[0], bounce - x * pitch_acc, rtol=1e-10, atol=1e-12)
    at_centre = output_frf(PhoneCar(HalfCar(), 0.0).matrices(), f, ("body",))
    np.testing.assert_array_equal(at_centre, output_frf(half, f, ("body",)))


def test_phone_off_the_body_is_refused():
    with pytest.raises(InputError, match="off the body"):
        PhoneCar(HalfCar(), sensor_ahead_m=5.0)


def test_frf_file_keeps_the_rate_sensor(tmp_path):
    frf = model_frf(PhoneCar(HalfCar(), 0.3).matrices(), 3.2, sensors=PHONE)
    save_frf(tmp_path / "p.frf", frf)
    back = load_frf(tmp_path / "p.frf")
    f = np.geomspace(0.5, 20, 30)
    np.testing.assert_array_equal(back.response(f), frf.response(f))


def test_every_class_prior_is_a_proper_gaussian():
    for name in CAR_CLASSES:
        mean, cov = class_prior(name, 2.7)
        free = np.diag(cov) > 0
        assert free.sum() == 10  # the tyres' damping is held
        assert np.all(np.linalg.eigvalsh(cov[np.ix_(free, free)]) > 0)
        assert np.all(np.isfinite(mean))


@pytest.fixture(scope="module")
def unseen():
    """A van's car calibrated with the sedan's prior, from four drives at four speeds."""
    truth = PhoneCar(draw_car("van", 3.0, np.random.default_rng(11)), sensor_ahead_m=0.9)
    drives = _drives(truth, (9.0, 13.0, 18.0, 23.0), seed=30)
    frf, summary = calibrate_from_drives(drives, wheelbase_m=3.0, car_class="suv")
    return truth, frf, summary


def test_drives_identify_an_unseen_car(unseen):
    truth, frf, summary = unseen
    exact = model_frf(truth.matrices(), 3.0, sensors=frf.sensors)
    f = np.geomspace(*BAND_HZ, 80)
    for v in (10.0, 20.0):
        got = frf.track_response(f, v, ("body",))[0]
        want = exact.track_response(f, v, ("body",))[0]
        err = np.abs(got - want) / np.abs(want)
        assert err.max() < 0.05  # the goal over 0.5-20 Hz
        # the stated uncertainty is of the size of the error (not 10 times less)
        assert np.sqrt(np.mean(err**2)) < 3 * summary["frf_std"]
    assert abs(summary["sensor_ahead_m"] - truth.sensor_ahead_m) < 0.15
    assert summary["sensors"] == list(PHONE)


def test_drives_at_changing_speeds_identify_the_car():
    """Each drive speeds up or brakes throughout (8 to 25 m/s): no steady stretch."""
    truth = PhoneCar(draw_car("hatchback", 2.6, np.random.default_rng(12)), sensor_ahead_m=0.4)
    drives = []
    for i, (v0, v1) in enumerate(((8.0, 14.0), (14.0, 21.0), (21.0, 25.0), (25.0, 12.0))):
        road = iso8608_road("B", road_length_m=810.0, seed=60 + i)
        rec, _ = simulate_drive(
            truth, road, road_length_m=800.0, speed_m_s=v0, end_speed_m_s=v1,
            fs_hz=FS_HZ, sensors=PHONE, seed=70 + i,
        )  # fmt: skip
        drives.append(rec)
    frf, summary = calibrate_from_drives(drives, wheelbase_m=2.6, car_class="hatchback")
    exact = model_frf(truth.matrices(), 2.6, sensors=PHONE)
    f = np.geomspace(*BAND_HZ, 80)
    got, want = frf.response(f, ("body",))[0], exact.response(f, ("body",))[0]
    err = np.linalg.norm(got - want, axis=0) / np.linalg.norm(want, axis=0)
    assert err.max() < 0.05, err.max()
    assert summary["speeds_m_s"][1] > 1.5 * summary["speeds_m_s"][0]


def test_body_and_axles_without_a_gyroscope(tmp_path):
    axles = ("body", "rear_axle", "front_axle")
    truth = PhoneCar(draw_car("sedan", 2.8, np.random.default_rng(1)), sensor_ahead_m=0.0)
    drives = []
    for i, v in enumerate((9.0, 14.0, 19.0, 24.0)):
        road = iso8608_road("B", road_length_m=810.0, seed=40 + i)
        rec, _ = simulate_drive(truth, road, road_length_m=800.0, speed_m_s=v, fs_hz=FS_HZ,
                                sensors=axles, seed=i)  # fmt: skip
        drives.append(rec)
    frf, summary = calibrate_from_drives(drives, wheelbase_m=2.8, car_class="sedan")
    assert frf.sensors == axles and summary["sensors"] == list(axles)
    exact = model_frf(truth.matrices(), 2.8, sensors=axles)
    f = np.geomspace(*BAND_HZ, 80)
    got, want = frf.response(f), exact.response(f)
    err = np.linalg.norm(got - want, axis=(0, 1)) / np.linalg.norm(want, axis=(0, 1))
    assert err.max() < 0.05
    save_frf(tmp_path / "axles.frf", frf)
    np.testing.assert_array_equal(load_frf(tmp_path / "axles.frf").response(f), got)


def test_drive_calibration_survives_its_file(unseen, tmp_path):
    _, frf, _ = unseen
    save_frf(tmp_path / "car.frf", frf)
    back = load_frf(tmp_path / "car.frf")
    f = np.geomspace(*BAND_HZ, 20)
    np.testing.assert_array_equal(back.response(f), frf.response(f))
    np.testing.assert_array_equal(back.covariance.covariance, frf.covariance.covariance)


def test_one_speed_is_refused():
    car = PhoneCar(draw_car("sedan", 2.7, np.random.default_rng(3)), 0.5)
    with pytest.raises(InputError, match="one speed"):
        calibrate_from_drives(_drives(car, (15.0, 15.2), seed=5), wheelbase_m=2.7)


def test_too_short_is_refused():
    car = PhoneCar(draw_car("sedan", 2.7, np.random.default_rng(3)), 0.5)
    drives = _drives(car, (10.0, 20.0), length_m=300.0, seed=6)
    with pytest.raises(InputError, match="too short"):
        calibrate_from_drives(drives, wheelbase_m=2.7)


def test_body_alone_is_refused():
    car = PhoneCar(draw_car("sedan", 2.7, np.random.default_rng(3)), 0.5)
    drives = _drives(car, (10.0, 20.0), seed=7)
    with pytest.raises(InputError, match="two channels"):
        calibrate_from_drives(drives, wheelbase_m=2.7, sensors=("body",))


def test_command_line_refuses_hump_options_with_from_drives(tmp_path, capsys):
    car = PhoneCar(draw_car("sedan", 2.7, np.random.default_rng(3)), 0.5)
    path = tmp_path / "d.csv"
    write_recording(path, _drives(car, (10.0,), length_m=100.0, seed=8)[0])
    argv = ["calibrate", str(path), "--from-drives", "--wheelbase", "2.7", "--hump-height"]
    status = main([*argv, "0.02", "--out", str(tmp_path / "c.frf")])
    assert status == 2
    assert "--hump-height" in capsys.readouterr().err
    assert not (tmp_path / "c.frf").exists()


def test_estimate_uses_the_pitch_rate(unseen):
    from roadfrf.estimation.pipeline import estimate

    truth, frf, _ = unseen
    road = iso8608_road("B", road_length_m=610.0, seed=77)
    rec, _ = simulate_drive(
        truth, road, road_length_m=600.0, speed_m_s=15.0, fs_hz=FS_HZ, sensors=PHONE, seed=78
    )
    profile = estimate(rec, frf)
    assert profile.diagnostics.sensors == PHONE


@pytest.fixture(scope="module")
def refined():
    """A hatchback calibrated from two drives, then refined by two more (``update``)."""
    truth = PhoneCar(draw_car("hatchback", 2.6, np.random.default_rng(21)), sensor_ahead_m=0.5)
    first, later = _drives(truth, (9.0, 16.0), seed=80), _drives(truth, (12.0, 21.0), seed=90)
    frf_first, _ = calibrate_from_drives(first, wheelbase_m=2.6, car_class="sedan")
    return truth, first, later, frf_first


def test_a_car_refined_drive_by_drive_is_the_car_of_all_its_drives(refined):
    # The earlier posterior as the prior: the same car, to a tenth of its uncertainty,
    # as all four drives fitted at once (0.09 % apart, 1.05 % uncertain).
    truth, first, later, frf_first = refined
    frf, summary = calibrate_from_drives(later, wheelbase_m=2.6, update=frf_first)
    pooled, at_once = calibrate_from_drives(first + later, wheelbase_m=2.6, car_class="sedan")
    f = np.geomspace(*BAND_HZ, 80)

    def apart(a, b):
        got, want = a.response(f, ("body",))[0], b.response(f, ("body",))[0]
        return float((np.linalg.norm(got - want, axis=0) / np.linalg.norm(want, axis=0)).max())

    assert apart(frf, pooled) < 0.2 * at_once["frf_std"]
    assert summary["frf_std"] < frf_first.info.from_drives["frf_std"]
    assert summary["frf_std"] == pytest.approx(at_once["frf_std"], rel=0.05)
    exact = model_frf(truth.matrices(), 2.6, sensors=PHONE)
    assert apart(frf, exact) < 3 * summary["frf_std"]
    assert summary["car_class"] == "sedan" and [u["accepted"] for u in summary["updates"]] == [
        True,
        True,
    ]
    assert summary["seconds_pooled"] == pytest.approx(sum(u["seconds"] for u in summary["updates"]))


def test_update_on_the_command_line_refines_the_file_in_place(refined, tmp_path, capsys):
    _, _, later, frf_first = refined
    car = tmp_path / "car.frf"
    save_frf(car, frf_first)
    paths = []
    for k, rec in enumerate(later):
        paths.append(str(tmp_path / f"drive_{k}.csv"))
        write_recording(paths[-1], rec)
    argv = ["calibrate", *paths, "--from-drives", "--wheelbase", "2.6"]
    assert main([*argv, "--update", str(car), "--out", str(car)]) == 0
    assert "refined: " in capsys.readouterr().err
    updates = load_frf(car).info.from_drives["updates"]
    assert len(updates) == 2 and updates[-1]["sources"] == paths
    exact = tmp_path / "exact.frf"
    save_frf(exact, model_frf(HalfCar().matrices(), 2.6))
    for extra, words in (
        (["--update", str(exact)], "only a calibration from drives"),
        (["--update", str(car), "--wheelbase", "3.0"], "another car's"),
    ):
        assert main([*argv, *extra, "--out", str(tmp_path / "x.frf")]) == 2
        err = capsys.readouterr().err
        assert words in err and err.count("\n") == 1
    hump = ["calibrate", paths[0], "--wheelbase", "2.6", "--update", str(car)]
    assert main([*hump, "--out", str(tmp_path / "x.frf")]) == 2
    assert "it needs --from-drives" in capsys.readouterr().err
    assert not (tmp_path / "x.frf").exists()
