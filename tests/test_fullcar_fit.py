"""A full car calibrated from hump passes across both paths and under one (fullcar_fit).

The fitted car must reproduce the simulated car's FRF (its own parameters
per unit body mass, the invariance the module docstring states) from
passes with 5 % noise: measured 3e-4 to 4e-4 relative FRF error over 0.3 to
30 Hz for the default FullCar and a heavier one with another track; the
test's tolerance is 1e-2. Full-width passes alone leave roll unexcited and
are refused.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import roadfrf
from roadfrf.assessment.accuracy import EVALUATION_BAND_M, relative_error
from roadfrf.calibration.fullcar_fit import calibrate_full_car
from roadfrf.calibration.verdict import UnexplainedData
from roadfrf.cli.main import main
from roadfrf.errors import InputError
from roadfrf.io.hump_under import hump_under
from roadfrf.model.frf import model_frf
from roadfrf.model.vehicle import FullCar
from roadfrf.simulation.fullcar import simulate_fullcar_hump

# The tests share the module's fixtures (the full car's passes and its fit):
# one xdist group, one worker computes them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("fullcar_fit")

GEOMETRY = ["--hump-height", "0.02", "--hump-length", "0.5"]
CAR = FullCar(
    body_mass_kg=1500.0,
    pitch_inertia_kg_m2=2800.0,
    roll_inertia_kg_m2=600.0,
    rear_axle_mass_kg=55.0,
    front_axle_mass_kg=45.0,
    rear_spring_n_m=28_000.0,
    front_spring_n_m=24_000.0,
    rear_tyre_n_m=250_000.0,
    front_tyre_n_m=230_000.0,
    rear_damper_n_s_m=2200.0,
    front_damper_n_s_m=1900.0,
    rear_distance_m=1.5,
    front_distance_m=1.3,
    track_m=1.6,
)
PASSES = [("both", v) for v in (20.0, 15.0, 11.0, 5.0)] + [
    (side, v) for side in ("left", "right") for v in (15.0, 8.0)
]


@pytest.fixture(scope="module")
def passes():
    seeds = np.random.SeedSequence(5).spawn(len(PASSES))
    recs = [
        simulate_fullcar_hump(CAR, v, under=u, fs_hz=200.0, seed=np.random.default_rng(s))
        for (u, v), s in zip(PASSES, seeds, strict=True)
    ]
    return recs, [u for u, _ in PASSES]


@pytest.fixture(scope="module")
def fitted(passes):
    """The full car fitted to ``passes`` with the true hump (2 cm by 0.5 m)."""
    recs, under = passes
    return calibrate_full_car(
        recs, under, wheelbase_m=CAR.wheelbase_m, hump_height_m=0.02, hump_length_m=0.5
    )


@pytest.fixture(scope="module")
def cli_humps(tmp_path_factory) -> list[str]:
    """The default full car's hump files by the command line: 20, 11, 5 m/s under both
    paths, 12 m/s under each path alone."""
    humps = tmp_path_factory.mktemp("humps")
    sim = ["simulate", "hump", "--car", "full", "--fs", "200", "--seed", "2"]
    assert main([*sim, "--speeds", "20,11,5", "--out-dir", str(humps / "full")]) == 0
    assert (
        main([*sim, "--speeds", "12", "--under", "left,right", "--out-dir", str(humps / "one")])
        == 0
    )
    return sorted(str(p) for p in humps.rglob("*.csv"))


def test_fitted_full_car_reproduces_the_cars_frf(fitted):
    # The track given differs from the car's: roll inertia / track^2 is what the data fix.
    frf = fitted
    exact = model_frf(CAR.matrices(), CAR.wheelbase_m, frf.sensors)
    f = np.linspace(0.3, 30.0, 200)
    H, H0 = frf.response(f), exact.response(f)
    assert frf.contacts == exact.contacts and frf.method == "fullcar"
    assert np.linalg.norm(H - H0) / np.linalg.norm(H0) < 1e-2
    per_kg = frf.info.full_car_per_unit_body_mass
    assert_allclose(per_kg["rear_distance_m"], CAR.rear_distance_m, rtol=1e-2)
    assert_allclose(per_kg["rear_spring_n_m"], CAR.rear_spring_n_m / CAR.body_mass_kg, rtol=2e-2)


def test_full_width_passes_alone_are_refused(passes):
    recs, under = passes
    with pytest.raises(InputError, match="roll unexcited"):
        calibrate_full_car(
            recs[:4],
            under[:4],
            wheelbase_m=CAR.wheelbase_m,
            hump_height_m=0.02,
            hump_length_m=0.5,
        )


@pytest.mark.parametrize(
    "lines, expected",
    [
        (["# hump-under: left"], "left"),
        (["# a note", "#hump-under:RIGHT"], "right"),
        (["# hump-under: both"], "both"),
        (["# a note"], "both"),
        ([], "both"),
    ],
)
def test_hump_under_line(tmp_path, lines, expected):
    path = tmp_path / "h.csv"
    path.write_text("\n".join([*lines, "time,body", "0,0", "# hump-under: left"]) + "\n")
    assert hump_under(path) == expected


def test_hump_under_line_naming_no_path(tmp_path):
    path = tmp_path / "h.csv"
    path.write_text("# hump-under: middle\ntime,body\n0,0\n")
    with pytest.raises(InputError, match="middle"):
        hump_under(path)


def test_cli_calibrates_both_kinds_in_one_call(tmp_path, capsys, cli_humps):
    files = cli_humps
    out = tmp_path / "car.frf"
    argv = ["calibrate", *files, "--wheelbase", str(FullCar().wheelbase_m), *GEOMETRY]
    assert main([*argv, "--out", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["version"] == 2 and doc["info"]["hump_under"].count("both") == 3
    frf = roadfrf.load_frf(out)
    exact = model_frf(FullCar().matrices(), FullCar().wheelbase_m, frf.sensors)
    f = np.linspace(0.3, 30.0, 100)
    assert np.linalg.norm(frf.response(f) - exact.response(f)) < 2e-2 * np.linalg.norm(
        exact.response(f)
    )
    # The calibrated FRF inverts a drive down to its longest waves (50 m, 0.2 Hz at 10 m/s).
    drive, truth, profile = (tmp_path / n for n in ("d.csv", "t.csv", "p.csv"))
    sim = ["simulate", "drive", "--car", "full", "--length", "300", "--fs", "200", "--seed", "3"]
    assert main([*sim, "--road-class", "B", "--out", str(drive), "--truth", str(truth)]) == 0
    assert main(["estimate", str(drive), "--frf", str(out), "--out", str(profile)]) == 0
    est = np.genfromtxt(profile, delimiter=",", names=True)
    true = np.genfromtxt(truth, delimiter=",", names=True)
    for side in ("left", "right"):
        eps = relative_error(
            est[side],
            true[side],
            fs_hz=200.0,
            speed_m_s=10.0,
            band_m=EVALUATION_BAND_M,
            drop_s=10.0,
        )
        assert eps < 0.16, side  # the exact FRF's tolerance (tests/test_wheel_paths.py)
    capsys.readouterr()
    full_only = [p for p in files if Path(p).parent.name == "full"]
    assert (
        main([*argv[:1], *full_only, *argv[1 + len(files) :], "--out", str(tmp_path / "x.frf")])
        == 2
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "hump-under" in err[0]
    assert not (tmp_path / "x.frf").exists()


def test_python_calibrate_takes_a_full_cars_files(tmp_path, passes):
    from roadfrf.io.tables import read_recording, write_recording

    recs, under = passes
    paths = []
    for i, rec in enumerate(recs):
        paths.append(tmp_path / f"h{i}.csv")
        write_recording(paths[-1], rec)
    read = [read_recording(p) for p in paths]
    assert [r.hump_under for r in read] == under  # the hump-under line, written and read
    frf = roadfrf.calibrate(
        read, wheelbase_m=CAR.wheelbase_m, hump_height_m=0.02, hump_length_m=0.5
    )
    assert frf.method == "fullcar" and frf.info.hump_under == under
    with pytest.raises(InputError, match="do not apply"):
        roadfrf.calibrate(
            read,
            wheelbase_m=CAR.wheelbase_m,
            hump_height_m=0.02,
            hump_length_m=0.5,
            method="direct",
        )


def test_a_full_car_that_does_not_explain_its_passes_is_refused(passes, fitted, monkeypatch):
    # The same verdict as the half car's: the residual against the noise of the passes' still
    # parts. The true hump (2 cm) leaves about the noise; a 7 cm hump given for it, hundreds.
    # Each wrong-hump fit runs once, through roadfrf.calibrate, which hands the passes,
    # their hump-under and force to calibrate_full_car as to every other fit: watched as
    # they are handed on, the refusal and the FRF are calibrate_full_car's own.
    from roadfrf.calibration import fullcar_fit

    recs, under = passes
    geometry = dict(wheelbase_m=CAR.wheelbase_m, hump_length_m=0.5)
    good = fitted
    assert good.info.verdict["accepted"]
    assert 0.8 < good.info.verdict["residual_ratio"] < 1.3
    calls = []

    def watched(recordings, under_, **options):
        calls.append({"recordings": recordings, "under": under_, "options": options})
        calls[-1]["frf"] = calibrate_full_car(recordings, under_, **options)
        return calls[-1]["frf"]

    monkeypatch.setattr(fullcar_fit, "calibrate_full_car", watched)
    # the verdict names the height the passes hold (roadfrf.calibration.hump_height)
    with pytest.raises(UnexplainedData, match="the data say the hump is 0.02 m high") as refused:
        roadfrf.calibrate(recs, hump_height_m=0.07, **geometry)
    assert refused.value.verdict.residual_ratio > 20
    forced = roadfrf.calibrate(recs, hump_height_m=0.07, force=True, **geometry)
    assert not forced.info.verdict["accepted"]
    assert len(calls) == 2 and "frf" not in calls[0] and calls[1]["frf"] is forced
    for call, force in zip(calls, (False, True), strict=True):
        assert len(call["recordings"]) == len(recs)
        assert all(a is b for a, b in zip(call["recordings"], recs, strict=True))
        assert call["under"] == under
        assert call["options"] == dict(hump_height_m=0.07, force=force, **geometry)


def test_cli_refuses_a_full_car_its_verdict_refuses_unless_forced(tmp_path, capsys, cli_humps):
    files = cli_humps
    out = tmp_path / "car.frf"
    argv = ["calibrate", *files, "--wheelbase", str(FullCar().wheelbase_m)]
    argv += ["--hump-height", "0.07", "--hump-length", "0.5", "--out", str(out)]
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "the data say the hump is 0.02 m high" in err[0]
    assert "--force" in err[0]
    assert not out.exists()
    assert main([*argv, "--force"]) == 0
    err = capsys.readouterr().err
    assert "warning: written with --force" in err
    assert json.loads(out.read_text())["info"]["verdict"]["accepted"] is False
