"""Calibration from real passes: hump shapes, the verdict, passes found in a drive, a profiled road.

Every record is made by roadfrf's own simulator with a fixed seed.
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

import roadfrf
from drives import road_drive
from roadfrf.calibration.drive_fit import calibrate_drive
from roadfrf.calibration.find_humps import find_humps
from roadfrf.calibration.halfcar_fit import halfcar_from_theta
from roadfrf.calibration.reference import calibrate_reference
from roadfrf.calibration.verdict import judge_fit
from roadfrf.cli.main import main
from roadfrf.errors import InputError
from roadfrf.io.humpfile import read_hump_profile
from roadfrf.io.tables import write_recording
from roadfrf.model.frf import model_frf, output_frf
from roadfrf.model.hump_shapes import CosineHump, MeasuredHump, TrapezoidHump
from roadfrf.model.roads import hump_elevation, iso8608_road, level_ends
from roadfrf.model.vehicle import HalfCar
from roadfrf.records import Recording
from roadfrf.simulation.drives import simulate_road_drive
from roadfrf.simulation.recordings import simulate_hump

CAR = HalfCar.paper()
L = CAR.wheelbase_m
TRAPEZOID = TrapezoidHump(0.05, 2.0, 0.6)


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # ill-conditioned trial poles in the modal search
        yield


def _rel(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


# -- hump shapes -----------------------------------------------------------


@pytest.mark.parametrize(
    "shape",
    [
        CosineHump(0.02, 0.5),
        TRAPEZOID,
        TrapezoidHump(0.03, 1.0, 0.5),
        MeasuredHump([0.0, 0.2, 0.5, 0.9], [0.0, 0.01, 0.012, 0.0]),
    ],
    ids=["cosine", "trapezoid", "triangle", "measured"],
)
def test_spectrum_is_the_fourier_transform_of_the_elevation(shape):
    # Z(n) = int r(z) exp(-2 pi j n z) dz, against a fine trapezoidal quadrature.
    n = np.array([0.0, 1e-5, 0.3, 1.0, 2.0, 5.0, 13.3])
    z = np.linspace(-0.1, shape.length_m + 0.1, 100_001)
    numeric = np.trapezoid(
        shape.elevation(z)[None, :] * np.exp(-2j * np.pi * n[:, None] * z[None, :]), z, axis=1
    )
    assert_allclose(shape.spectrum(n), numeric, rtol=0, atol=1e-7 * abs(numeric[0]))


def test_cosine_shape_is_the_papers_hump():
    z = np.linspace(-0.2, 0.8, 1001)
    assert_allclose(CosineHump(0.02, 0.5).elevation(z), hump_elevation(z, 0.02, 0.5), atol=1e-15)
    # Eq. 18's area h l / 2 is its spectrum at n = 0.
    assert_allclose(CosineHump(0.02, 0.5).spectrum(0.0), 0.005, rtol=1e-12)


@pytest.mark.parametrize(
    ("d", "h", "needle"),
    [
        ([0.0, 0.3, 0.2, 0.5], [0, 0.01, 0.01, 0], "increase strictly"),
        ([0.0, 0.2, 0.5], [0.0, np.nan, 0.0], "finite"),
        ([0.0, 0.2, 0.5], [0.0, 0.02, 0.01], "start and end on the level road"),
    ],
)
def test_measured_hump_is_checked(d, h, needle):
    with pytest.raises(InputError, match=needle):
        MeasuredHump(d, h, source="bump.csv")


def test_trapezoid_ramp_is_checked():
    with pytest.raises(InputError, match="half the length"):
        TrapezoidHump(0.05, 2.0, 1.5)


def test_hump_profile_file_in_both_forms(tmp_path):
    csv = tmp_path / "bump.csv"
    csv.write_text("# measured\ndistance,height\n10,0\n10.6,0.05\n11.4,0.05\n12,0.0004\n")
    shape = read_hump_profile(csv)
    assert_allclose(shape.distance_m, [0, 0.6, 1.4, 2.0])
    assert shape.height_m[-1] == 0 and shape.levelled_ends_m == pytest.approx(0.0004)
    text = tmp_path / "bump.txt"
    text.write_text("0 0\n0,6 0,05\n1,4 0,05\n2 0\n")
    assert_allclose(read_hump_profile(text).spectrum(0.7), shape.spectrum(0.7), rtol=1e-6)


# -- hump tests of any shape -----------------------------------------------


def _shaped_hump_test(shape, v, seed, decay_s=2.5, car=CAR):
    """A hump test over ``shape``: t = 0 when the front wheel meets it, at rest before."""
    pre = 0.5
    start = v * pre + L  # hump position: the front wheel (at x + L) reaches it at t = pre

    def road(x):
        return shape.elevation(x - start)

    duration = pre + (L + shape.length_m) / v + decay_s
    rec, _, _ = simulate_road_drive(
        car, road, lambda t: np.full_like(t, v), duration_s=duration, noise=0.05, seed=seed
    )
    return Recording(rec.time_s - pre, rec.channels, rec.speed_m_s, source=f"hump_{v:g}.csv")


# The tests sharing a module fixture that calibrates or simulates at length share
# one xdist group: one worker computes the fixture once (make test's --dist loadgroup).


@pytest.fixture(scope="module")
def trapezoid_tests():
    return [_shaped_hump_test(TRAPEZOID, v, seed) for v, seed in ((12.0, 1), (6.0, 2))]


@pytest.mark.xdist_group("trapezoid_tests")
def test_trapezoid_hump_calibrates_with_its_own_spectrum(trapezoid_tests):
    frf = roadfrf.calibrate(trapezoid_tests, wheelbase_m=L, hump_shape=TRAPEZOID)
    f = np.linspace(0.2, 30.0, 2000)
    assert _rel(frf.response(f), output_frf(CAR.matrices(), f)) < 0.03
    assert frf.info.verdict["accepted"] and frf.info.hump_ramp_m == 0.6


def test_verdict_weighs_the_residual_against_the_noise():
    # Y = H R + N with E|N|^2 known: a right H leaves rho ~ 1, a wrong one far more.
    rng = np.random.default_rng(0)
    k, q, nf = 3, 2, 400
    R = rng.normal(size=(k, 2, nf)) + 1j * rng.normal(size=(k, 2, nf))
    H = rng.normal(size=(q, 2, nf)) + 1j * rng.normal(size=(q, 2, nf))
    sigma2 = 0.01
    N = np.sqrt(sigma2 / 2) * (rng.normal(size=(k, q, nf)) + 1j * rng.normal(size=(k, q, nf)))
    Y = np.einsum("qcf,kcf->kqf", H, R) + N
    f = np.linspace(0.0, 50.0, nf)
    band = f > 0
    names = ["a.csv", "b.csv", "c.csv"]
    right = judge_fit(Y, R, H, np.full((1, 1, 1), sigma2), band, f, names)
    assert right.accepted and right.residual_ratio == pytest.approx(1.0, abs=0.1)
    wrong = judge_fit(Y, R, 1.1 * H, np.full((1, 1, 1), sigma2), band, f, names)
    # E|0.1 H R|^2 = 0.01 * 8 per bin (two contacts, unit-variance complex H and R), plus the
    # noise's 0.01: rho = 9.
    assert not wrong.accepted and wrong.residual_ratio == pytest.approx(9.0, rel=0.15)
    assert "does not explain" in wrong.reason and "the worst" in wrong.reason


@pytest.mark.xdist_group("trapezoid_tests")
def test_wrong_hump_through_the_cli_exits_2_in_one_sentence(trapezoid_tests, tmp_path, capsys):
    paths = []
    for rec in trapezoid_tests:
        paths.append(tmp_path / rec.source)
        write_recording(paths[-1], rec)
    out = tmp_path / "car.frf"
    argv = ["calibrate", *map(str, paths), "--wheelbase", str(L), "--out", str(out)]
    status = main([*argv, "--hump-height", "0.05", "--hump-length", "2"])
    err = capsys.readouterr().err
    assert status == 2 and not out.exists()
    assert err.count("\n") == 1 and "--force" in err and "times the noise" in err
    status = main(
        [*argv, "--hump-height", "0.05", "--hump-length", "2", "--method", "modal", "--force"]
    )
    assert status == 0 and "written with --force" in capsys.readouterr().err
    saved = json.loads(out.read_text())
    assert not saved["info"]["verdict"]["accepted"]
    status = main(
        [
            *argv,
            "--hump-height",
            "0.05",
            "--hump-length",
            "2",
            "--hump-shape",
            "trapezoid",
            "--hump-ramp",
            "0.6",
        ]
    )
    assert status == 0, capsys.readouterr().err
    saved = json.loads(out.read_text())
    assert saved["info"]["verdict"]["accepted"] and "trapezoid" in saved["info"]["hump"]


def test_record_ending_a_little_early_is_used_once_settled():
    # 1.9 s of settling instead of 2 s (the phone snippet of the report): used.
    tests = [simulate_hump(CAR, v, decay_s=1.9, seed=s) for v, s in ((15.0, 1), (11.0, 2))]
    frf = roadfrf.calibrate(tests, wheelbase_m=L, hump_height_m=0.02, hump_length_m=0.5)
    assert frf.info.verdict["accepted"]
    short = [simulate_hump(CAR, 15.0, decay_s=0.8, seed=1), tests[1]]
    with pytest.raises(InputError, match="settling"):
        roadfrf.calibrate(short, wheelbase_m=L, hump_height_m=0.02, hump_length_m=0.5)


def test_half_car_parameters_stay_a_car_however_far_the_search_goes():
    # An unbounded search once put the centre of mass on an axle (e2 = 0),
    # which HalfCar refuses: the fraction is kept off the axles.
    for end in (-80.0, 80.0):
        car = halfcar_from_theta(np.r_[np.zeros(11), end], 3.2)
        assert 0 < car.rear_distance_m < 3.2 and car.front_distance_m > 0


# -- passes found in a drive ------------------------------------------------

PASS_TIMES_S = (20.213, 48.707)
PASS_SPEEDS = (14.0, 7.0)
HUMP = CosineHump(0.02, 0.5)


def _humped_drive(car, knots_t, knots_v, humps, *, seed, noise=0.05, travel_points=None):
    """A drive over a class A road at the speed ``interp(t, knots_t, knots_v)``, with
    a hump laid where the car's travel is at each time of ``humps`` ({time: shape});
    the road is drawn with ``seed``, the recording's noise with ``seed + 1``."""
    duration = knots_t[-1]

    def speed(t):
        return np.interp(t, knots_t, knots_v)

    tf = np.linspace(0, duration, travel_points or int(1000 * duration) + 1)
    s = np.concatenate([[0], np.cumsum(0.5 * (speed(tf[1:]) + speed(tf[:-1])) * np.diff(tf))])
    placed = [(float(np.interp(t, tf, s)), shape) for t, shape in humps.items()]
    wheelbase, spacing = car.wheelbase_m, 0.05
    length = s[-1] + 10
    road = iso8608_road("A", road_length_m=length + wheelbase, seed=seed)
    grid = np.arange(0, length + wheelbase + 1, spacing)
    base = road.sample(0.0, spacing, grid.size) * level_ends(grid, length, wheelbase, 10.0)

    def elevation(x):
        out = np.interp(x, grid, base)
        for xh, shape in placed:
            out = out + shape.elevation(x - xh)
        return out

    rec, _, _ = simulate_road_drive(
        car, elevation, speed, duration_s=duration, noise=noise, seed=seed + 1
    )
    return rec


def _drive(with_humps=True, duration=70.0, seed=3, noise=0.05, car=CAR):
    """The paper's hump passed at PASS_SPEEDS, at PASS_TIMES_S (the travel's positions then)."""
    knots_t = [0, 28, 40, duration]
    knots_v = [PASS_SPEEDS[0], PASS_SPEEDS[0], PASS_SPEEDS[1], PASS_SPEEDS[1]]
    humps = dict.fromkeys(PASS_TIMES_S, HUMP) if with_humps else {}
    return _humped_drive(car, knots_t, knots_v, humps, seed=seed, noise=noise, travel_points=70_001)


@pytest.fixture(scope="module")
def hump_drive():
    return _drive()


@pytest.fixture(scope="module")
def hump_drive_fit(hump_drive):
    """The FRF and the search of the paper's car calibrated from ``hump_drive`` (one fit)."""
    return calibrate_drive(hump_drive, wheelbase_m=L, hump_shape=HUMP)


@pytest.mark.xdist_group("hump_drive")
def test_each_pass_is_weighed_by_the_background_at_its_own_speed(hump_drive):
    """The road's response at 14 m/s is larger than at 7: each pass's noise is the
    background of the drive's quiet segments near its speed, not one spectrum."""
    search = find_humps(hump_drive, wheelbase_m=L, hump_shape=HUMP)
    f = search.psd_freq_hz
    for v in PASS_SPEEDS:
        near = np.abs(search.background_speeds_m_s - v) < 0.01 * v
        assert near.sum() >= 4
        own = search.background_psd[near].mean(axis=0)  # the ramps' segments count a little
        assert np.median(np.abs(search.background(v) / own - 1)) < 0.1
    fast, slow = search.background(max(PASS_SPEEDS)), search.background(min(PASS_SPEEDS))
    band = (f > 2.0) & (f < 30.0)
    assert np.all(np.median(fast[:, band] / slow[:, band], axis=-1) > 1.5)


@pytest.mark.xdist_group("hump_drive")
def test_passes_are_found_at_their_times_and_speeds(hump_drive):
    search = find_humps(hump_drive, wheelbase_m=L, hump_shape=HUMP)
    leads = [p.lead_time_s for p in search.passes]
    # The front wheel meets the hump L / v before the rear one.
    truth = [t - L / v for t, v in zip(PASS_TIMES_S, PASS_SPEEDS, strict=True)]
    assert len(leads) == 2 and all(r.used for r in search.reports)
    assert_allclose(leads, truth, atol=0.01)  # the generic car's timing; refined in the fit
    assert_allclose([p.speed_m_s for p in search.passes], PASS_SPEEDS, rtol=1e-3)


@pytest.mark.xdist_group("hump_drive")
def test_find_humps_through_the_cli(hump_drive, tmp_path, capsys):
    path = tmp_path / "drive.csv"
    write_recording(path, hump_drive)
    out = tmp_path / "car.frf"
    status = main(
        [
            "calibrate",
            str(path),
            "--find-humps",
            "--wheelbase",
            str(L),
            "--hump-height",
            "0.02",
            "--hump-length",
            "0.5",
            "--out",
            str(out),
        ]
    )
    err = capsys.readouterr().err
    assert status == 0, err
    assert err.count("pass at t = ") == 2 and err.count(": used") == 2
    assert "ratios between its channels over" in err and "s of steady driving at" in err
    assert "the tyres' damping held at none" in err  # the paper's car has none
    frf = roadfrf.load_frf(out)
    f = np.linspace(0.2, 30.0, 2000)
    assert _rel(frf.response(f), output_frf(CAR.matrices(), f)) < 0.1
    truth = [t - L / v for t, v in zip(PASS_TIMES_S, PASS_SPEEDS, strict=True)]
    assert frf.info.verdict["accepted"]
    assert_allclose([p["time_s"] for p in frf.info.passes], truth, atol=0.01)


def test_find_humps_refuses_a_height_the_passes_contradict(tmp_path, capsys):
    # The passes found in a drive are checked as hump tests are: twice the height
    # of a hump the passes can measure (7 cm x 3.7 m) is refused, naming the height
    # they hold. (A 2 cm x 0.5 m hump on this drive's road leaves it open to
    # +-1.2 cm: no height of one is refused.)
    drive = tmp_path / "humped.csv"
    hump = ["--hump-length", "3.7", "--hump-shape", "trapezoid", "--hump-ramp", "0.9"]
    made = ["simulate", "drive", "--humps", "14,7", "--hump-height", "0.07", *hump]
    assert main([*made, "--seed", "3", "--fs", "100", "--out", str(drive)]) == 0
    capsys.readouterr()
    argv = ["calibrate", str(drive), "--find-humps", "--wheelbase", str(L), *hump]
    assert main([*argv, "--hump-height", "0.14", "--out", str(tmp_path / "car.frf")]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "the data say the hump is" in err and "not the 0.14 m given" in err
    said = float(err.split("the hump is ")[1].split(" m")[0])
    std = float(err.split("(+-")[1].split(" m")[0])
    assert abs(said - 0.07) <= 5 * std < 0.035
    assert not (tmp_path / "car.frf").exists()


@pytest.mark.xdist_group("hump_drive")
def test_tyre_damping_is_held_at_none_when_the_passes_do_not_show_it(hump_drive_fit):
    """A common shift of the passes and the tyres' phase lead are nearly one: the
    tyres' damping is held at none unless it fits better than chance would."""
    frf, _ = hump_drive_fit
    test = frf.info.halfcar["tyre_damping_test"]
    assert test["held"] and test["F"] <= test["needed"]
    assert frf.info.halfcar["fixed"]["rear_tyre_damping_n_s_m"] < 1e-5
    f = np.linspace(0.2, 30.0, 2000)
    assert _rel(frf.response(f), output_frf(CAR.matrices(), f)) < 0.02


def test_tyre_damping_is_fitted_when_the_passes_show_it():
    """The same drive by a car with tyres' damping (a 2 ms phase lead): fitted.
    (Apart from the test above so that the two fits may run on two workers.)"""
    f = np.linspace(0.2, 30.0, 2000)
    damped = HalfCar(rear_tyre_damping_n_s_m=600.0, front_tyre_damping_n_s_m=600.0)  # 2 ms
    frf, _ = calibrate_drive(_drive(car=damped), wheelbase_m=L, hump_shape=HUMP)
    test = frf.info.halfcar["tyre_damping_test"]
    assert not test["held"] and test["F"] > test["needed"]
    lead_s = [
        frf.info.halfcar["half_car_per_unit_body_mass"][f"{axle}_tyre_damping_n_s_m"]
        / frf.info.halfcar["half_car_per_unit_body_mass"][f"{axle}_tyre_n_m"]
        for axle in ("rear", "front")
    ]
    assert_allclose(lead_s, 2e-3, rtol=0.1)  # 2.02 and 2.04 ms measured
    assert _rel(frf.response(f), output_frf(damped.matrices(), f)) < 0.02


@pytest.mark.xdist_group("hump_drive")
def test_body_alone_from_a_drive_is_refused_when_its_passes_leave_the_body_open(
    hump_drive, tmp_path, capsys
):
    # The road around the humps drowns the body's bounce: a car with its centre
    # of mass anywhere between the axles explains the body channel as well.
    path = tmp_path / "drive.csv"
    write_recording(path, hump_drive)
    out = tmp_path / "phone.frf"
    argv = ["calibrate", str(path), "--find-humps", "--wheelbase", str(L), "--sensors", "body"]
    argv += ["--hump-height", "0.02", "--hump-length", "0.5", "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "does not determine the car's body" in err and "Traceback" not in err
    assert not out.exists()
    assert main([*argv, "--force"]) == 0
    verdict = roadfrf.load_frf(out).info.verdict
    assert not verdict["accepted"] and "does not determine the car's body" in verdict["reason"]


@pytest.mark.xdist_group("hump_drive")
def test_the_channel_ratios_see_the_road_without_the_humps(hump_drive, hump_drive_fit):
    """The drive less the passes' predicted response is the same drive over the
    road without its humps (noise-free drives: the noise is a fraction of each
    channel's spread, humps or not)."""
    from roadfrf.calibration.drive_fit import _without_humps

    _, search = hump_drive_fit  # the passes timed
    names = list(search.sensors)
    clean, road = _drive(noise=0.0).matrix(names), _drive(False, noise=0.0).matrix(names)
    exact = model_frf(CAR.matrices(), L)
    free = _without_humps(
        Recording(hump_drive.time_s, dict(zip(names, clean, strict=True)), None),
        names,
        search.passes,
        HUMP,
        exact,
    ).matrix(names)
    left = np.linalg.norm(free - road, axis=-1)
    humps = np.linalg.norm(clean - road, axis=-1)
    assert np.all(left < 0.01 * humps), left / humps  # 0.2 to 0.3 % measured


def test_a_pass_over_another_bump_is_left_out_not_fitted():
    """Four passes, one over a 3 cm x 0.4 m bump instead of the 2 cm x 0.5 m hump:
    every residual stays within the rough road's, but fitted it moved the FRF 40 %."""
    odd = CosineHump(0.03, 0.4)
    times = np.array([15.3, 40.7, 65.2, 88.9])
    humps = {t: odd if k == 2 else HUMP for k, t in enumerate(times)}
    knots_t, knots_v = [0, 25, 30, 50, 55, 100], [8, 8, 12, 12, 16, 16]
    rec = _humped_drive(CAR, knots_t, knots_v, humps, seed=21)
    frf, search = calibrate_drive(rec, wheelbase_m=L, hump_shape=HUMP)
    left = [r for r in search.reports if not r.used]
    assert len(left) == 1 and abs(left[0].time_s - (times[2] - L / 16)) < 0.05
    assert "times as large in it as in the others" in left[0].reason
    f = np.linspace(0.2, 30.0, 2000)
    assert _rel(frf.response(f), output_frf(CAR.matrices(), f)) < 0.03  # 1.3 % measured


def test_a_fast_stretch_of_road_is_no_hump():
    """100 s at 5 m/s, then 20 m/s: the road's response at 20 m/s is much larger
    than at 5, and spread measured over the whole drive had made five false
    finds of it; measured near each speed, only the three humps are found."""
    car = HalfCar(
        body_mass_kg=1800.0,
        pitch_inertia_kg_m2=3200.0,
        rear_axle_mass_kg=130.0,
        front_axle_mass_kg=150.0,
        rear_spring_n_m=35e3,
        front_spring_n_m=30e3,
        rear_distance_m=1.7,
        front_distance_m=1.3,
        rear_tyre_damping_n_s_m=400.0,
        front_tyre_damping_n_s_m=400.0,
    )
    wheelbase = car.wheelbase_m
    times = np.array([30.3, 70.2, 115.7])
    knots_t, knots_v = [0, 100, 105, 130], [5, 5, 20, 20]
    rec = _humped_drive(car, knots_t, knots_v, dict.fromkeys(times, HUMP), seed=31)
    search = find_humps(rec, wheelbase_m=wheelbase, hump_shape=HUMP)
    found = [r.time_s for r in search.reports]
    assert_allclose(found, times - wheelbase / np.interp(times, knots_t, knots_v), atol=0.05)


def test_drive_without_a_hump_is_refused():
    rec = _drive(with_humps=False, duration=40.0)
    with pytest.raises(InputError, match="no pass over the hump found"):
        calibrate_drive(rec, wheelbase_m=L, hump_shape=HUMP)


@pytest.mark.xdist_group("hump_drive")
def test_drive_without_a_speed_is_refused(hump_drive, tmp_path, capsys):
    rec = Recording(hump_drive.time_s, hump_drive.channels, None, source="drive.csv")
    with pytest.raises(InputError, match="no 'speed' column"):
        find_humps(rec, wheelbase_m=L, hump_shape=HUMP)
    path = tmp_path / "drive.csv"
    write_recording(path, rec)
    status = main(
        [
            "calibrate",
            str(path),
            "--find-humps",
            "--wheelbase",
            str(L),
            "--hump-height",
            "0.02",
            "--hump-length",
            "0.5",
            "--out",
            str(tmp_path / "car.frf"),
        ]
    )
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and "speed" in err


# -- a profiled road ---------------------------------------------------------


def test_reference_profile_aligns_and_identifies(tmp_path, capsys):
    rec, truth, _ = road_drive(CAR, "A", 240.0, road_seed=11, seed=12)
    frf = calibrate_reference(rec, truth.distance_m + 50.0, truth.elevation_m, wheelbase_m=L)
    assert frf.info.reference["offset_m"] == pytest.approx(50.0, abs=0.01)
    f = np.linspace(0.2, 30.0, 2000)
    assert _rel(frf.response(f), output_frf(CAR.matrices(), f)) < 0.02
    assert frf.info.verdict["accepted"]
    with pytest.raises(InputError, match="no 'speed' column"):
        calibrate_reference(
            Recording(rec.time_s, rec.channels, None),
            truth.distance_m,
            truth.elevation_m,
            wheelbase_m=L,
        )


def test_reference_profile_through_the_cli(tmp_path, capsys):
    rec, truth, _ = road_drive(CAR, "A", 240.0, road_seed=11, seed=12)
    drive, profile, out = tmp_path / "drive.csv", tmp_path / "profile.txt", tmp_path / "car.frf"
    write_recording(drive, rec)
    np.savetxt(profile, np.c_[truth.distance_m + 7.0, truth.elevation_m])  # distance, elevation
    argv = ["calibrate", str(drive), "--reference-profile", str(profile), "--wheelbase", str(L)]
    assert main([*argv, "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "offset 7.00" in err and "H1 (Welch)" in err
    assert json.loads(out.read_text())["info"]["reference"]["offset_m"] == pytest.approx(
        7.0, abs=0.01
    )
    assert main([*argv, "--hump-height", "0.02", "--out", str(out)]) == 2
    assert "--hump-height" in capsys.readouterr().err


def test_body_sensor_alone_fits_the_body_and_says_what_it_held(tmp_path, capsys):
    paths = []
    for v, seed in ((15.0, 1), (5.0, 2)):
        paths.append(tmp_path / f"hump_{v:g}.csv")
        write_recording(paths[-1], simulate_hump(CAR, v, decay_s=4.0, seed=seed))
    out = tmp_path / "phone.frf"
    argv = ["calibrate", *map(str, paths), "--wheelbase", str(L), "--hump-height", "0.02"]
    assert main([*argv, "--hump-length", "0.5", "--sensors", "body", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "body sensor alone" in err and "tyre stiffness 300 N/m" in err
    assert "_" not in err.split("body sensor alone")[1].splitlines()[0]  # no internal names
    frf = roadfrf.load_frf(out)
    assert frf.sensors == ("body",) and frf.info.halfcar["fixed"]["rear_axle_mass_kg"] == 0.1
    f = np.linspace(0.2, 30.0, 2000)
    assert _rel(frf.response(f), output_frf(CAR.matrices(), f, ["body"])) < 0.02
