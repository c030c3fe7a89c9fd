"""A drive checked against its FRF: speed from the axle delay, channels, form, aliasing.

Every input is made here by roadfrf's simulator, on cars, speeds and roads
the other tests do not use; each fault is the same kind of input a user
hands in (a km/h column, a swapped pair of columns, a body channel in g).
"""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest
import scipy.signal

import roadfrf
from roadfrf.errors import InputError
from roadfrf.estimation.channel_ratios import GRAVITY_M_S2
from roadfrf.estimation.consistency import MISFIT_RATIO, MISFIT_SHARE
from roadfrf.estimation.speed_check import SPEED_TOLERANCE
from roadfrf.model.frf import TabulatedResponse, model_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import FullCar, HalfCar
from roadfrf.records import Recording
from roadfrf.simulation import simulate_drive
from roadfrf.simulation.fullcar import simulate_fullcar_drive

#: Cars unlike the paper's: a small hatchback, a heavy van, a car with soft tyres.
CARS = {
    "hatchback": HalfCar(
        body_mass_kg=900.0,
        pitch_inertia_kg_m2=1300.0,
        rear_axle_mass_kg=45.0,
        front_axle_mass_kg=70.0,
        rear_spring_n_m=26_000.0,
        front_spring_n_m=30_000.0,
        rear_tyre_n_m=210_000.0,
        front_tyre_n_m=230_000.0,
        rear_damper_n_s_m=1800.0,
        front_damper_n_s_m=2200.0,
        rear_distance_m=1.35,
        front_distance_m=1.05,
    ),
    "van": HalfCar(
        body_mass_kg=2200.0,
        pitch_inertia_kg_m2=5200.0,
        rear_axle_mass_kg=160.0,
        front_axle_mass_kg=120.0,
        rear_spring_n_m=90_000.0,
        front_spring_n_m=60_000.0,
        rear_tyre_n_m=420_000.0,
        front_tyre_n_m=380_000.0,
        rear_damper_n_s_m=6000.0,
        front_damper_n_s_m=4500.0,
        rear_distance_m=1.3,
        front_distance_m=2.0,
    ),
    "soft": HalfCar(
        body_mass_kg=1300.0,
        pitch_inertia_kg_m2=2100.0,
        rear_axle_mass_kg=60.0,
        front_axle_mass_kg=55.0,
        rear_spring_n_m=22_000.0,
        front_spring_n_m=24_000.0,
        rear_tyre_n_m=150_000.0,
        front_tyre_n_m=160_000.0,
        rear_damper_n_s_m=2500.0,
        front_damper_n_s_m=2600.0,
        rear_distance_m=1.45,
        front_distance_m=1.25,
        rear_tyre_damping_n_s_m=300.0,
        front_tyre_damping_n_s_m=300.0,
    ),
}


def _drive(car: str, speed_m_s: float, road_class: str, *, seconds: float = 60.0, **kw):
    """A drive of ``seconds`` on an ISO road, and the car's exact FRF."""
    vehicle = CARS[car]
    length = abs(speed_m_s) * seconds
    road = iso8608_road(road_class, road_length_m=length + 20.0, seed=11)
    rec, truth = simulate_drive(
        vehicle, road, road_length_m=length, speed_m_s=speed_m_s, seed=12, **kw
    )
    return rec, truth, model_frf(vehicle.matrices(), vehicle.wheelbase_m)


def _with(rec: Recording, *, speed=None, **channels) -> Recording:
    """The recording with its speed or some channels replaced."""
    chans = {**rec.channels, **channels}
    return dataclasses.replace(
        rec, channels=chans, speed_m_s=rec.speed_m_s if speed is None else speed
    )


CLEAN = [
    ("hatchback", 7.0, "B", 400.0),
    ("van", 24.0, "C", 200.0),
    ("soft", 13.0, "A", 400.0),
    ("hatchback", 29.0, "D", 400.0),
    ("van", 5.0, "A", 100.0),
    ("soft", -9.0, "B", 400.0),
]


@pytest.mark.parametrize(("car", "speed", "road_class", "fs"), CLEAN)
def test_clean_drives_raise_no_alarm(car, speed, road_class, fs):
    rec, _, frf = _drive(car, speed, road_class, fs_hz=fs)
    profile = roadfrf.estimate(rec, frf)
    checks = profile.diagnostics.settings["checks"]
    assert checks["speed"]["measured"]
    assert abs(checks["speed"]["speed_ratio"] - 1) < SPEED_TOLERANCE / 5
    assert not any("contradicts" in w or "anti-alias" in w for w in profile.diagnostics.warnings)


@pytest.mark.parametrize(
    ("car", "speed", "road_class", "factor", "words"),
    [
        ("hatchback", 10.0, "C", 3.6, "km/h"),
        ("van", 17.0, "B", 2.236936, "mph"),
        ("soft", 22.0, "A", -1.0, "sign is wrong"),
        ("van", 8.0, "D", 1.2, "+20 % off"),
        ("hatchback", 26.0, "B", 0.8, "-20 % off"),
    ],
)
def test_speed_contradicted_by_the_axle_delay_is_refused(car, speed, road_class, factor, words):
    rec, _, frf = _drive(car, speed, road_class)
    bad = _with(rec, speed=rec.speed_m_s * factor)
    with pytest.raises(InputError, match=re.escape(words)) as err:
        roadfrf.estimate(bad, frf)
    said = float(re.search(r"says (-?[0-9.]+) m/s", str(err.value)).group(1))
    assert abs(said / speed - 1) < 0.01
    assert err.value.parameter == "speed_check"


def test_speed_given_is_checked_too():
    rec, _, frf = _drive("soft", 15.0, "B")
    with pytest.raises(InputError, match=r"speed_m_s \(54 m/s\) contradicts"):
        roadfrf.estimate(dataclasses.replace(rec, speed_m_s=None), frf, speed_m_s=54.0)


def test_speed_corrected_when_asked_equals_the_right_speed():
    rec, truth, frf = _drive("van", 12.0, "C")
    right = roadfrf.estimate(rec, frf)
    fixed = roadfrf.estimate(_with(rec, speed=rec.speed_m_s * 1.2), frf, speed_check="correct")
    assert re.search(r"divided by 1\.(19|2)", fixed.diagnostics.warnings[0])
    assert "+20 % off" in fixed.diagnostics.warnings[0]
    assert "the estimate uses the data's speed" in fixed.diagnostics.warnings[0]
    assert abs(fixed.distance_m[-1] / truth.distance_m[-1] - 1) < 0.01
    iri_right = [row["iri_m_km"] for row in roadfrf.iri(right, segment_m=100.0).rows()]
    iri_fixed = [row["iri_m_km"] for row in roadfrf.iri(fixed, segment_m=100.0).rows()]
    np.testing.assert_allclose(iri_fixed, iri_right, rtol=0.03)


def test_speed_check_off_passes_the_speed_as_it_is():
    rec, _, frf = _drive("hatchback", 11.0, "B")
    profile = roadfrf.estimate(_with(rec, speed=rec.speed_m_s * 3.6), frf, speed_check="off")
    assert profile.diagnostics.settings["checks"]["speed"]["measured"] is False
    with pytest.raises(InputError, match="speed_check='x' is unknown"):
        roadfrf.estimate(rec, frf, speed_check="x")


@pytest.mark.parametrize("factor", [1.0, 3.6])
def test_an_frf_whose_axles_the_delay_contradicts_is_warned_of_not_the_speed(factor):
    # The FRF's front axle half a second late (as a calibration gone wrong reads it:
    # the paper's study under a Hann window had 1.5 s): through it the delay says 3.9
    # m/s, the plain cross-correlation of the channels says the column's 10 m/s. The
    # speed is kept, and the FRF warned of; a column in km/h is still refused.
    rec, _, frf = _drive("hatchback", 10.0, "B", seconds=90.0)
    f = np.linspace(0.0, 100.0, 4001)
    H = frf.response(f).copy()
    H[frf.sensors.index("front_axle")] *= np.exp(-2j * np.pi * f * 0.5)
    late = dataclasses.replace(frf, model=TabulatedResponse(f, H), method="direct")
    if factor != 1.0:
        with pytest.raises(InputError, match="contradicts the delay"):
            roadfrf.estimate(_with(rec, speed=rec.speed_m_s * factor), late)
        return
    profile = roadfrf.estimate(rec, late)
    said = [w for w in profile.diagnostics.warnings if "do not explain this drive" in w]
    assert len(said) == 1 and "agrees with the delay between the axle channels" in said[0]
    speed = profile.diagnostics.settings["checks"]["speed"]
    assert speed["frf_contradicted"] and abs(speed["plain_speed_ratio"] - 1) < 0.05
    assert abs(speed["speed_ratio"] - 1) > 0.5


def test_varying_speed_checked_chunk_by_chunk():
    rec, _, frf = _drive("soft", 16.0, "B", seconds=80.0, end_speed_m_s=6.0)
    profile = roadfrf.estimate(rec, frf)
    # The energy of the faster chunks' ends weighs most: a bias well inside the tolerance.
    ratio = profile.diagnostics.settings["checks"]["speed"]["speed_ratio"]
    assert abs(ratio - 1) < SPEED_TOLERANCE / 2
    with pytest.raises(InputError, match=r"\+[12][0-9] % off"):
        roadfrf.estimate(_with(rec, speed=rec.speed_m_s * 1.2), frf)
    with pytest.raises(InputError, match="km/h"):
        roadfrf.estimate(_with(rec, speed=rec.speed_m_s * 3.6), frf)


@pytest.mark.parametrize(
    ("car", "speed", "road_class"), [("hatchback", 14.0, "B"), ("van", 21.0, "C")]
)
def test_body_upside_down_is_refused(car, speed, road_class):
    rec, _, frf = _drive(car, speed, road_class)
    with pytest.raises(InputError, match="'body' is upside down"):
        roadfrf.estimate(_with(rec, body=-rec.channels["body"]), frf)


@pytest.mark.parametrize(("car", "speed"), [("hatchback", 12.0), ("soft", 19.0)])
def test_body_in_g_with_axles_in_m_s2_is_refused(car, speed):
    rec, _, frf = _drive(car, speed, "B")
    with pytest.raises(InputError, match="'body' is in g"):
        roadfrf.estimate(_with(rec, body=rec.channels["body"] / GRAVITY_M_S2), frf)


@pytest.mark.parametrize(("car", "speed"), [("hatchback", 18.0), ("van", 9.0), ("soft", 25.0)])
def test_axles_swapped_are_refused(car, speed):
    rec, _, frf = _drive(car, speed, "C")
    swapped = _with(rec, rear_axle=rec.channels["front_axle"], front_axle=rec.channels["rear_axle"])
    with pytest.raises(InputError, match="swapped"):
        roadfrf.estimate(swapped, frf)


def _full_drive(speed_m_s: float = 12.0):
    car = FullCar(rear_distance_m=1.5, front_distance_m=1.1, track_m=1.55)
    length = speed_m_s * 40.0
    left = iso8608_road("B", road_length_m=length + 20.0, seed=21)
    right = iso8608_road("B", road_length_m=length + 20.0, seed=22)
    rec, _ = simulate_fullcar_drive(
        car, left, right, road_length_m=length, speed_m_s=speed_m_s, seed=23
    )
    return rec, model_frf(car.matrices(), car.wheelbase_m)


def test_half_car_frf_on_a_full_car_drive_is_refused():
    rec, _ = _full_drive()
    half = model_frf(CARS["hatchback"].matrices(), CARS["hatchback"].wheelbase_m)
    with pytest.raises(InputError, match="a full car's channels .rear_left_axle") as err:
        roadfrf.estimate(rec, half)
    assert "the FRF is a half car's" in str(err.value)


def test_full_car_frf_on_a_half_car_drive_is_refused():
    _, full = _full_drive()
    rec, _, _ = _drive("hatchback", 12.0, "B", seconds=40.0)
    with pytest.raises(InputError, match="a half car's channels .rear_axle, front_axle."):
        roadfrf.estimate(rec, full)


def test_full_car_speed_from_both_wheel_paths():
    rec, frf = _full_drive(15.0)
    profile = roadfrf.estimate(rec, frf)
    speed = profile.diagnostics.settings["checks"]["speed"]
    assert len(speed["pairs"]) == 2 and abs(speed["speed_ratio"] - 1) < 0.01
    with pytest.raises(InputError, match="km/h"):
        roadfrf.estimate(_with(rec, speed=rec.speed_m_s * 3.6), frf)


def _low_rate(filtered: bool):
    """A body-only phone log at 10 Hz, decimated from 400 Hz with or without a filter."""
    rec, truth, frf = _drive("hatchback", 5.0, "C", seconds=240.0, sensors=("body",))
    body = rec.channels["body"]
    if filtered:
        body = scipy.signal.decimate(scipy.signal.decimate(body, 8, ftype="fir"), 5, ftype="fir")
    else:
        body = body[::40]
    low = Recording(rec.time_s[::40], {"body": body}, speed_m_s=rec.speed_m_s[::40])
    body_frf = model_frf(CARS["hatchback"].matrices(), CARS["hatchback"].wheelbase_m, ["body"])
    return low, truth, body_frf


def test_aliasing_told_from_the_spectrum_says_the_iri_is_high():
    low, truth, frf = _low_rate(filtered=False)
    profile = roadfrf.estimate(low, frf)
    aliased = [w for w in profile.diagnostics.warnings if "anti-alias" in w]
    assert len(aliased) == 1 and "IRI high" in aliased[0]
    assert profile.diagnostics.settings["checks"]["aliasing"]["aliased"]


def test_anti_aliased_low_rate_raises_no_aliasing_warning():
    low, _, frf = _low_rate(filtered=True)
    profile = roadfrf.estimate(low, frf)
    assert not profile.diagnostics.settings["checks"]["aliasing"]["aliased"]
    assert not any("anti-alias filter" in w for w in profile.diagnostics.warnings)


def test_clean_estimate_unchanged_by_the_checks():
    rec, _, frf = _drive("soft", 10.0, "B", seconds=40.0)
    checked = roadfrf.estimate(rec, frf)
    unchecked = roadfrf.estimate(rec, frf, speed_check=None)
    np.testing.assert_array_equal(checked.elevation_m, unchecked.elevation_m)
    assert "checks" not in unchecked.diagnostics.settings


def test_profile_in_centimetres_is_refused_like_millimetres():
    _, truth, _ = _drive("soft", 10.0, "A", seconds=40.0)
    x, y = truth.distance_m[::10], truth.elevation_m[::10]  # 0.25 m apart
    metres = roadfrf.iri(x, y, segment_m=100.0)
    with pytest.raises(InputError, match="look like centimetres") as err:
        roadfrf.iri(x, 100.0 * y, segment_m=100.0)
    said = float(re.search(r"the IRI would be ([0-9.]+) m/km", str(err.value)).group(1))
    assert abs(said / metres.overall_iri_m_km - 1) < 0.01
    with pytest.raises(InputError, match="look like millimetres"):
        roadfrf.iri(x, 1000.0 * y, segment_m=100.0)


def test_low_rate_warning_says_which_way_the_iri_goes():
    from roadfrf.field.plausibility import rate_warnings

    (warning,) = rate_warnings(10.0, np.full(100, 8.0))
    assert "anti-alias filter" in warning and "IRI is high" in warning and "IRI is low" in warning


# Does the FRF fit the drive? A phone's body channel at 100 Hz, at a varying speed, with what
# a real car adds (an engine's and a cabin's vibration), through its own car's FRF and another's.


@pytest.fixture(scope="module")
def phone_drive():
    from roadfrf.simulation.car_noise import car_noise
    from roadfrf.simulation.drives import simulate_road_drive

    car = HalfCar.paper()
    road = iso8608_road("A", road_length_m=2400.0, seed=1)
    x = np.arange(0.0, 2400.0, 0.05)
    z = road.sample(0.0, 0.05, x.size) * np.clip(x / 20.0, 0.0, 1.0)  # by one FFT

    def speed(t):
        return 12.0 * (1 + 0.25 * np.sin(2 * np.pi * t / 70.0) + 0.1 * np.sin(t / 11.0))

    _, clean, _ = simulate_road_drive(
        car,
        lambda s: np.interp(s, x, z - z[0], left=0.0),
        speed,
        duration_s=150.0,
        fs_hz=100.0,
        noise=0.0,
        sensors=("body",),
    )
    body = clean.channels["body"] + car_noise(clean.time_s, clean.speed_m_s, seed=201)
    rec = Recording(clean.time_s, {"body": body}, clean.speed_m_s, source="phone.csv")
    return rec, model_frf(car.matrices(), car.wheelbase_m)


def _misfit_said(profile):
    return [w for w in profile.diagnostics.warnings if "does not fit this drive" in w]


def test_the_cars_own_frf_fits_its_drive(phone_drive):
    rec, frf = phone_drive
    profile = roadfrf.estimate(rec, frf)
    assert not _misfit_said(profile)
    fit = profile.diagnostics.settings["checks"]["frf_fit"]
    assert fit["misfit"] is False and fit["body"]["shape_misfit"] is not None


@pytest.mark.parametrize("other", ["hatchback", "van"])
def test_another_cars_frf_is_warned_of_and_strict_refuses_it(phone_drive, other):
    rec, _ = phone_drive
    car = CARS[other]
    frf = model_frf(car.matrices(), car.wheelbase_m)
    profile = roadfrf.estimate(rec, frf)
    said = _misfit_said(profile)
    assert len(said) == 1 and "'body'" in said[0]
    assert profile.diagnostics.settings["checks"]["frf_fit"]["misfit"] is True
    with pytest.raises(InputError, match=r"phone\.csv: the FRF does not fit this drive"):
        roadfrf.estimate(rec, frf, strict=True)


def test_a_drive_noisier_than_the_frfs_calibration_by_far_is_warned_of(phone_drive):
    rec, frf = phone_drive
    quiet = dataclasses.replace(frf, noise_std_m_s2={"body": 0.001})
    # the car's vibration alone: 72 times the calibration's noise, but a tenth
    # of the body's variance, which its own FRF explains: nothing to say
    fit = roadfrf.estimate(rec, quiet).diagnostics.settings["checks"]["frf_fit"]
    assert fit["body"]["ratio"] > MISFIT_RATIO and fit["body"]["share"] < MISFIT_SHARE
    assert fit["misfit"] is False
    # noise no road explains holding a large share of the channel: said
    extra = np.random.default_rng(7).normal(0.0, 0.3, rec.time_s.size)
    noisy = Recording(
        rec.time_s, {"body": rec.channels["body"] + extra}, rec.speed_m_s, source="phone.csv"
    )
    profile = roadfrf.estimate(noisy, quiet)
    said = _misfit_said(profile)
    assert len(said) == 1 and "times the FRF's calibration noise" in said[0]
    assert profile.diagnostics.settings["checks"]["frf_fit"]["body"]["share"] >= MISFIT_SHARE
