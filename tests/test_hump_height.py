"""The hump's height from the data, and FRFs their verdict refused (calibration.hump_height).

At low frequency every part of the car follows the road, so the data fix
the hump's scale: a height 3.5 times the simulated one is refused, naming
the height the simulated passes hold, by every fit (the half car replaced
by the modal fit, the modal fit asked for, the full car); the right height
is not refused on cars of other masses, springs and geometry. An FRF its
verdict refused is used by ``estimate`` only with ``force``.
"""

from __future__ import annotations

import dataclasses
import sys
import warnings

import numpy as np
import pytest

import roadfrf
from roadfrf.calibration.dispatch import FitReplaced
from roadfrf.calibration.hump_height import (
    HEIGHT_SIGMAS,
    HEIGHT_TOLERANCE,
    HumpHeightContradicted,
)
from roadfrf.calibration.verdict import RefusedFRF, RefusedFRFWarning
from roadfrf.cli.main import main
from roadfrf.io.frffile import save_frf
from roadfrf.io.tables import write_recording
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import FullCar, HalfCar
from roadfrf.simulation import simulate_drive
from roadfrf.simulation.fullcar import simulate_fullcar_hump

HEIGHT_M = 0.02  # the simulated hump's
TALL_M = 0.07  # 3.5 times it
FS_HZ = 200.0
SPEEDS = (20.0, 11.0, 5.0)
#: Half cars other than the paper's: lighter and stiffer, heavier and softer, off-centre.
OTHER_CARS = (
    dataclasses.replace(
        HalfCar.paper(),
        body_mass_kg=700.0,
        pitch_inertia_kg_m2=1100.0,
        rear_axle_mass_kg=45.0,
        front_axle_mass_kg=50.0,
        rear_spring_n_m=30_000.0,
        front_spring_n_m=26_000.0,
        rear_tyre_n_m=220_000.0,
        front_tyre_n_m=240_000.0,
        rear_damper_n_s_m=1800.0,
        front_damper_n_s_m=2100.0,
        rear_distance_m=1.2,
        front_distance_m=1.4,
    ),
    dataclasses.replace(
        HalfCar.paper(),
        body_mass_kg=1600.0,
        pitch_inertia_kg_m2=3000.0,
        rear_axle_mass_kg=70.0,
        front_axle_mass_kg=60.0,
        rear_spring_n_m=35_000.0,
        front_spring_n_m=32_000.0,
        rear_damper_n_s_m=3500.0,
        front_damper_n_s_m=3000.0,
        rear_distance_m=1.6,
        front_distance_m=1.2,
    ),
)

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("hump_height")


def _humps(car, seed: int):
    seeds = np.random.SeedSequence(seed).spawn(len(SPEEDS))
    return [
        roadfrf.simulate_hump(car, v, fs_hz=FS_HZ, seed=np.random.default_rng(s))
        for v, s in zip(SPEEDS, seeds, strict=True)
    ]


def _full_passes(car, seed: int):
    plan = [("both", v) for v in (20.0, 11.0, 5.0)] + [("left", 15.0), ("right", 8.0)]
    seeds = np.random.SeedSequence(seed).spawn(len(plan))
    recs = [
        simulate_fullcar_hump(car, v, under=u, fs_hz=FS_HZ, seed=np.random.default_rng(s))
        for (u, v), s in zip(plan, seeds, strict=True)
    ]
    return recs


@pytest.fixture(scope="module")
def paper_humps():
    return _humps(HalfCar.paper(), 1)


@pytest.fixture(scope="module")
def forced_tall(paper_humps):
    """The paper's passes calibrated with a 3.5 times too tall hump, ``force=True``."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        frf = roadfrf.calibrate(
            paper_humps,
            wheelbase_m=HalfCar.paper().wheelbase_m,
            hump_height_m=TALL_M,
            hump_length_m=0.5,
            force=True,
        )
    return frf, seen


def _close_to_truth(height_m: float, std_m: float) -> bool:
    """The simulated height within the data's height's stated uncertainty."""
    return abs(height_m - HEIGHT_M) <= HEIGHT_SIGMAS * std_m < HEIGHT_M


def test_a_replaced_half_car_is_said_and_its_modal_fit_refused_for_the_height(forced_tall):
    frf, seen = forced_tall
    assert frf.method == "modal"
    assert frf.info.replaced["fit"] == "halfcar" and frf.info.replaced["by"] == "modal"
    replaced = [w for w in seen if issubclass(w.category, FitReplaced)]
    assert len(replaced) == 1 and "\n" not in str(replaced[0].message)
    verdict = frf.info.verdict
    assert not verdict["accepted"]
    found = frf.info.hump_height_from_data
    assert found["by"] == "modal" and _close_to_truth(found["height_m"], found["std_m"])
    assert f"{found['height_m']:.3g} m high" in verdict["reason"]


def test_two_humps_and_a_tall_hump_exit_2_naming_the_data_height(tmp_path, capsys):
    car = HalfCar.paper()
    paths = []
    for k, rec in enumerate(_humps(car, 2)[:2]):
        paths.append(tmp_path / f"hump_{k}.csv")
        write_recording(paths[-1], rec)
    out = tmp_path / "car.frf"
    argv = ["calibrate", *map(str, paths), "--wheelbase", str(car.wheelbase_m)]
    argv += ["--hump-height", str(TALL_M), "--hump-length", "0.5", "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert "the data say the hump is" in err and "not the 0.07 m given" in err
    said = err.split("the data say the hump is ")[1].split(" m, from")[0]
    height, std = said.split(" m high (+-")
    assert _close_to_truth(float(height), float(std))
    assert "rcond" not in err and not out.exists()


def test_the_modal_fit_asked_for_is_refused_for_a_tall_hump(paper_humps):
    with pytest.raises(HumpHeightContradicted) as caught:
        roadfrf.calibrate(
            paper_humps,
            wheelbase_m=HalfCar.paper().wheelbase_m,
            hump_height_m=TALL_M,
            hump_length_m=0.5,
            method="modal",
        )
    assert _close_to_truth(caught.value.height_m, caught.value.std_m)
    assert "the data say the hump is" in str(caught.value)


def test_the_direct_fit_is_checked_for_the_height(paper_humps):
    # No static limit of its own (nor has the shape fit): a tall hump's FRF would
    # explain the passes at any scale; the modal model of the same passes measures it.
    geometry = dict(wheelbase_m=HalfCar.paper().wheelbase_m, hump_length_m=0.5, method="direct")
    with pytest.raises(HumpHeightContradicted) as caught:
        roadfrf.calibrate(paper_humps, hump_height_m=TALL_M, **geometry)
    assert _close_to_truth(caught.value.height_m, caught.value.std_m)
    assert "the data say the hump is" in str(caught.value)
    frf = roadfrf.calibrate(paper_humps, hump_height_m=HEIGHT_M, **geometry)
    found = frf.info.hump_height_from_data
    assert frf.info.verdict["accepted"] and found["by"] == "modal"
    assert _close_to_truth(found["height_m"], found["std_m"])


def test_a_full_car_is_refused_for_a_tall_hump_naming_the_data_height():
    car = FullCar()
    with pytest.raises(HumpHeightContradicted) as caught:
        roadfrf.calibrate(
            _full_passes(car, 3),
            wheelbase_m=car.wheelbase_m,
            hump_height_m=TALL_M,
            hump_length_m=0.5,
        )
    assert _close_to_truth(caught.value.height_m, caught.value.std_m)


@pytest.mark.parametrize("which", range(len(OTHER_CARS) + 2))
def test_no_false_alarm_on_good_hump_tests_of_several_cars(which, paper_humps):
    if which < len(OTHER_CARS):
        car = OTHER_CARS[which]
        recs = _humps(car, 10 + which)
    elif which == len(OTHER_CARS):
        car, recs = HalfCar.paper(), paper_humps
    else:
        car = FullCar(body_mass_kg=1400.0, rear_spring_n_m=26_000.0, track_m=1.5)
        recs = _full_passes(car, 4)
    frf = roadfrf.calibrate(
        recs, wheelbase_m=car.wheelbase_m, hump_height_m=HEIGHT_M, hump_length_m=0.5
    )
    assert frf.info.verdict["accepted"]
    found = frf.info.hump_height_from_data
    assert _close_to_truth(found["height_m"], found["std_m"]) or (
        abs(found["height_m"] / HEIGHT_M - 1) <= HEIGHT_TOLERANCE
    )


@pytest.fixture(scope="module")
def drive():
    road = iso8608_road("A", road_length_m=420.0, seed=5)
    rec, _ = simulate_drive(HalfCar.paper(), road, road_length_m=400.0, speed_m_s=10.0, seed=6)
    return rec


def test_estimate_refuses_a_refused_frf_unless_forced(forced_tall, drive):
    frf, _ = forced_tall
    with pytest.raises(RefusedFRF, match="force=True"):
        roadfrf.estimate(drive, frf)
    with pytest.warns(RefusedFRFWarning):
        profile = roadfrf.estimate(drive, frf, force=True)
    assert np.all(np.isfinite(profile.elevation_m))


def test_estimate_command_exits_2_on_a_refused_frf_and_warns_once_with_force(
    forced_tall, drive, tmp_path, capsys
):
    frf, _ = forced_tall
    frf_path, drive_path = tmp_path / "car.frf", tmp_path / "drive.csv"
    save_frf(frf_path, frf)
    write_recording(drive_path, drive)
    out = tmp_path / "profile.csv"
    argv = ["estimate", str(drive_path), "--frf", str(frf_path), "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(frf_path) in err and "--force" in err
    assert not out.exists()
    assert main([*argv, "--force"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert sum("its calibration was refused" in line for line in err) == 1
    assert out.exists()


def test_an_edited_verdict_is_refused(forced_tall, drive):
    frf, _ = forced_tall
    verdict = {**frf.info.verdict, "accepted": True}  # the residual still above its limit
    verdict["residual_ratio"] = 2 * verdict["max_residual_ratio"]
    edited = dataclasses.replace(frf, info=frf.info.replace(verdict=verdict))
    with pytest.raises(RefusedFRF, match="above"):
        roadfrf.estimate(drive, edited)


def test_calibration_progress_is_shown_only_when_asked(capsys, monkeypatch):
    from roadfrf.calibration import progress

    with progress.shown(False):
        progress.stage("modal fit, start 1 of 9")
    assert capsys.readouterr().err == ""
    pytest.importorskip("tqdm")
    with progress.shown(True):
        progress.stage("modal fit, start 1 of 9")
        progress.stage("half car fit, start 1 of 4")
    assert "calibrate: half car fit, start 1 of 4" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "tqdm", None)  # the extra missing
    with progress.shown(True):
        progress.stage("modal fit, start 1 of 9")
    assert capsys.readouterr().err == ""
