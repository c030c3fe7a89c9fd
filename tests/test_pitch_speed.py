"""The speed checked without axle sensors: the body's bounce against its pitch rate.

A phone's accelerometer and gyroscope on the body of cars drawn from
published ranges (:func:`roadfrf.calibration.car_classes.draw_car`), off
the centre of mass, at 100 Hz: the faults a user makes in the speed column
(km/h, mph, a wrong sign, a speedometer 20 % high) are refused from the
delay the two channels show through the car's FRF; the right speed passes;
another car's FRF is warned of, not blamed on the speed.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import roadfrf
from roadfrf.calibration.car_classes import draw_car
from roadfrf.errors import InputError
from roadfrf.estimation.pitch_delay import BOUNCE_PITCH, FIT_SCORE
from roadfrf.estimation.speed_check import SPEED_TOLERANCE
from roadfrf.model.frf import model_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import PhoneCar
from roadfrf.simulation.recordings import simulate_drive

#: (class, wheelbase m, phone ahead of the centre of mass m, speed m/s, road class, seed)
DRIVES = {
    "sedan": ("sedan", 2.7, 0.5, 12.0, "B", 3),
    "van": ("van", 3.1, -0.6, 21.0, "C", 5),
    "hatchback": ("hatchback", 2.5, 0.2, 7.0, "A", 8),
}


def _phone_drive(name: str, *, seconds: float = 60.0, end_speed_m_s=None, frf_class=None):
    """A phone's drive of ``seconds`` with ``body`` and ``pitch_rate``, and an FRF of the car."""
    cls, wheelbase, ahead, speed, road_class, seed = DRIVES[name]
    car = PhoneCar(draw_car(cls, wheelbase, np.random.default_rng(seed)), sensor_ahead_m=ahead)
    length = speed * seconds if end_speed_m_s is None else 0.5 * (speed + end_speed_m_s) * seconds
    road = iso8608_road(road_class, road_length_m=length + 10.0, seed=seed)
    rec, _ = simulate_drive(
        car,
        road,
        road_length_m=length,
        speed_m_s=speed,
        end_speed_m_s=end_speed_m_s,
        fs_hz=100.0,
        noise=0.05,
        seed=seed + 1,
        sensors=BOUNCE_PITCH,
    )
    if frf_class is not None:  # another class's car, its phone elsewhere
        other = draw_car(frf_class, wheelbase, np.random.default_rng(seed + 7))
        car = PhoneCar(other, sensor_ahead_m=-ahead / 2)
    return rec, model_frf(car.matrices(), wheelbase, sensors=BOUNCE_PITCH)


def _speed_figures(profile) -> dict:
    return profile.diagnostics.settings["checks"]["speed"]


@pytest.fixture(scope="module", params=sorted(DRIVES))
def drive(request):
    return _phone_drive(request.param)


def test_right_speed_passes_and_is_measured_by_bounce_and_pitch(drive):
    rec, frf = drive
    profile = roadfrf.estimate(rec, frf)
    figures = _speed_figures(profile)
    assert figures["measured"] and figures["pairs"] == [list(BOUNCE_PITCH)]
    assert abs(figures["speed_ratio"] - 1) < 0.01
    assert not any("speed" in w for w in profile.diagnostics.warnings)


@pytest.mark.parametrize(
    ("factor", "words"),
    [
        (3.6, "km/h"),
        (2.236936, "mph"),
        (-1.0, "sign is wrong"),
        (1.2, "% off"),
    ],
)
def test_wrong_speed_is_refused_from_bounce_and_pitch(drive, factor, words):
    rec, frf = drive
    bad = dataclasses.replace(rec, speed_m_s=factor * rec.speed_m_s)
    with pytest.raises(InputError, match="bounce and pitch") as refused:
        roadfrf.estimate(bad, frf)
    assert words in str(refused.value)
    said = float(str(refused.value).split(" m/s; ")[0].rsplit(" says ", 1)[1])
    assert said == pytest.approx(float(np.median(rec.speed_m_s)), rel=0.02)


def test_speed_20_percent_high_corrected_when_asked(drive):
    rec, frf = drive
    bad = dataclasses.replace(rec, speed_m_s=1.2 * rec.speed_m_s)
    profile = roadfrf.estimate(bad, frf, speed_check="correct")
    assert any("divided by" in w for w in profile.diagnostics.warnings)
    assert _speed_figures(profile)["speed_ratio"] == pytest.approx(1.2, rel=0.01)


def test_pitch_rate_upside_down_is_refused(drive):
    rec, frf = drive
    ch = rec.channels
    bad = dataclasses.replace(rec, channels={**ch, "pitch_rate": -ch["pitch_rate"]})
    with pytest.raises(InputError, match="upside down"):
        roadfrf.estimate(bad, frf)


def test_varying_speed_measured_where_it_is_steady():
    rec, frf = _phone_drive("sedan", seconds=90.0, end_speed_m_s=16.0)
    figures = _speed_figures(roadfrf.estimate(rec, frf))
    assert figures["chunks"] >= 3 and abs(figures["speed_ratio"] - 1) < 0.02
    bad = dataclasses.replace(rec, speed_m_s=3.6 * rec.speed_m_s)
    with pytest.raises(InputError, match="km/h"):
        roadfrf.estimate(bad, frf)


@pytest.mark.parametrize(
    ("name", "other", "factor"),
    [
        ("sedan", "van", 1.0),
        ("hatchback", "suv", 1.0),
        ("van", "sedan", 1.0),
        ("sedan", "suv", 3.6),
    ],
)
def test_another_cars_frf_is_warned_of_not_blamed_on_the_speed(name, other, factor):
    """Through another car's body rows the delay is the FRF's as much as the speed's."""
    rec, frf = _phone_drive(name, frf_class=other)
    rec = dataclasses.replace(rec, speed_m_s=factor * rec.speed_m_s)
    profile = roadfrf.estimate(rec, frf)
    figures = _speed_figures(profile)
    assert figures["pitch_fit"] < FIT_SCORE
    off = abs(figures["speed_ratio"] - 1) > SPEED_TOLERANCE
    warned = any("explains them only partly" in w for w in profile.diagnostics.warnings)
    assert warned == off
    if factor != 1.0:
        assert warned


def test_the_cars_own_frf_explains_its_bounce_and_pitch(drive):
    rec, frf = drive
    assert _speed_figures(roadfrf.estimate(rec, frf))["pitch_fit"] > FIT_SCORE


def test_body_alone_leaves_the_speed_unmeasured():
    rec, frf = _phone_drive("sedan")
    body = dataclasses.replace(rec, channels={"body": rec.channels["body"]})
    figures = _speed_figures(roadfrf.estimate(body, frf, sensors=("body",)))
    assert figures["measured"] is False
