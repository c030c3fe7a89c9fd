"""Bad input caught from the data: drives, full cars, reference profiles and raw logs, unseen.

Each case draws (seeded) a half car of :func:`bench_calibrate_unseen.random_car`'s
ranges, a speed of 5-30 m/s, an ISO 8608 class A-D road and a 60 s drive at
400 Hz with 5 % noise; the drive is estimated with the car's exact FRF as
it is, and again with each fault a user makes: the speed in km/h, in mph,
of the wrong sign, 20 % high (a speedometer), the body upside down, the
body in g with the axles in m/s^2, the rear and front axle swapped. The
drive's true road, as a reference profile, is checked in metres (clean)
and in centimetres and millimetres (faults; :func:`roadfrf.calibration.reference.profile_scale`,
refused by :func:`~roadfrf.calibration.reference.calibrate_reference`).
The drive's body acceleration, read by a phone at a drawn tilt with
gravity (:func:`_phone_log`), is checked in one unit (clean) and with the
unit told wrong (m/s^2 for g, g for m/s^2: refused) or one or two axes in
the other unit (converted axis by axis: the vertical's amplitude within
5 % of the clean log's; an axis that carries little of gravity cannot be
told, and changes the vertical little); a
drawn speed profile with stops, read by the phone as the car's
longitudinal acceleration, is checked in m/s (clean) and in km/h and mph
(faults) as a frozen GPS fix's speed column is (:mod:`roadfrf.field.speed_units`).
:data:`FULL_CASES` drawn full cars (:func:`random_full_car`) drive two
independent wheel paths, clean and with a channel upside down, one in g,
a side's axles swapped, the left and right axles swapped.
:data:`PHONE_CASES` drawn phones on the body of cars drawn from the car
classes' ranges (:func:`roadfrf.calibration.car_classes.draw_car`), off
the centre of mass, with a gyroscope and no axle sensors, at 100 Hz and
8-25 m/s: the speed faults refused from the body's bounce and pitch
(:mod:`roadfrf.estimation.pitch_delay`), through the car's exact FRF.

Rows: the share of each fault refused (or converted right) (goal 1)
against the clean inputs' share passed without a contradiction (the
baseline, goal 1), per fault and over all; the false alarms on the clean
inputs are the baseline's misses.
"""

from __future__ import annotations

import dataclasses
import sys

import numpy as np

import roadfrf
from roadfrf.calibration.car_classes import CAR_CLASSES, draw_car
from roadfrf.calibration.reference import SCALE_RANGE, calibrate_reference, profile_scale
from roadfrf.errors import InputError
from roadfrf.estimation.channel_ratios import GRAVITY_M_S2
from roadfrf.estimation.pitch_delay import BOUNCE_PITCH
from roadfrf.field.gravity_units import UNIFORM_MISFIT, axis_factors
from roadfrf.field.speed_units import speed_scale_from_accel, speed_unit
from roadfrf.model.frf import model_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import FullCar, PhoneCar
from roadfrf.simulation import simulate_drive, simulate_fullcar_drive
from roadfrf.simulation.fullcar import two_track_roads

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from bench_calibrate_unseen import random_car  # noqa: E402

#: Cars drawn, and the seed of the draws.
CASES = 24
SEED = 2811
#: Full cars drawn.
FULL_CASES = 8
#: Phones (bounce and pitch, no axles) drawn.
PHONE_CASES = 12
#: The speed faults, and the factor each multiplies the speed by.
SPEED_FAULTS = {
    "speed in km/h": 3.6,
    "speed in mph": 2.236936,
    "speed of the wrong sign": -1.0,
    "speed 20 % high": 1.2,
}
#: How a fault is answered when it is not refused.
ANSWERED = {"axes in mixed units": "converted, the vertical within 5 %"}


def _faults(rec):
    """The faulty versions of a drive, by name."""
    ch = rec.channels

    def put(speed=None, **channels):
        speed = rec.speed_m_s if speed is None else speed
        return dataclasses.replace(rec, channels={**ch, **channels}, speed_m_s=speed)

    return {
        **{name: put(factor * rec.speed_m_s) for name, factor in SPEED_FAULTS.items()},
        "body upside down": put(body=-ch["body"]),
        "body in g": put(body=ch["body"] / GRAVITY_M_S2),
        "axles swapped": put(rear_axle=ch["front_axle"], front_axle=ch["rear_axle"]),
    }


def random_full_car(rng: np.random.Generator) -> FullCar:
    """A full car drawn from ranges like :func:`bench_calibrate_unseen.random_car`'s, per wheel."""
    m1 = rng.uniform(800.0, 2000.0)
    L = rng.uniform(2.4, 3.2)
    e1 = L * rng.uniform(0.4, 0.6)
    track = rng.uniform(1.4, 1.7)
    loads = m1 * np.array([L - e1, e1]) / L / 2  # the body mass each rear, front wheel carries
    k = loads * (2 * np.pi * rng.uniform(1.0, 1.6, size=2)) ** 2
    c = 2 * rng.uniform(0.2, 0.4, size=2) * np.sqrt(k * loads)
    axles = m1 * rng.uniform(0.025, 0.06, size=2)
    tyres = rng.uniform(150e3, 350e3, size=2)
    return FullCar(
        body_mass_kg=m1,
        pitch_inertia_kg_m2=m1 * e1 * (L - e1) * rng.uniform(0.8, 1.2),
        roll_inertia_kg_m2=m1 * (track / 2) ** 2 * rng.uniform(0.6, 1.0),
        rear_axle_mass_kg=axles[0],
        front_axle_mass_kg=axles[1],
        rear_spring_n_m=k[0],
        front_spring_n_m=k[1],
        rear_tyre_n_m=tyres[0],
        front_tyre_n_m=tyres[1],
        rear_damper_n_s_m=c[0],
        front_damper_n_s_m=c[1],
        rear_distance_m=e1,
        front_distance_m=L - e1,
        track_m=track,
    )


def _refused(call) -> bool:
    try:
        call()
    except InputError:
        return True
    return False


def _full_car_case(case: int) -> tuple[bool, dict[str, bool]]:
    """A drawn full car's clean drive passed, and each of its faults refused."""
    rng = np.random.default_rng([SEED, 1, case])
    car = random_full_car(rng)
    speed = float(rng.uniform(5.0, 30.0))
    left, right = two_track_roads(
        "ABCD"[case % 4], road_length_m=speed * 40 + 20, seed=int(rng.integers(1 << 31))
    )
    rec, _ = simulate_fullcar_drive(
        car, left, right, road_length_m=speed * 40, speed_m_s=speed, seed=case
    )
    frf = model_frf(car.matrices(), car.wheelbase_m)
    ch = rec.channels
    one = str(rng.choice(frf.sensors))
    side = str(rng.choice(["left", "right"]))
    rear, front = f"rear_{side}_axle", f"front_{side}_axle"

    def put(**channels):
        return dataclasses.replace(rec, channels={**ch, **channels})

    faults = {
        "full car: a channel upside down": put(**{one: -ch[one]}),
        "full car: a channel in g": put(**{one: ch[one] / GRAVITY_M_S2}),
        "full car: a side's axles swapped": put(**{rear: ch[front], front: ch[rear]}),
        "full car: left and right axles swapped": put(
            rear_left_axle=ch["rear_right_axle"],
            rear_right_axle=ch["rear_left_axle"],
            front_left_axle=ch["front_right_axle"],
            front_right_axle=ch["front_left_axle"],
        ),  # fmt: skip
    }
    clean = not _refused(lambda: roadfrf.estimate(rec, frf))
    refused = {
        name: _refused(lambda b=bad: roadfrf.estimate(b, frf)) for name, bad in faults.items()
    }  # noqa: E501
    return clean, refused


def _phone_case(case: int) -> tuple[bool, dict[str, bool]]:
    """A drawn phone's clean drive passed, and each speed fault refused from bounce and pitch."""
    rng = np.random.default_rng([SEED, 3, case])
    car_class = tuple(CAR_CLASSES)[case % len(CAR_CLASSES)]
    L = float(rng.uniform(2.4, 3.2))
    car = PhoneCar(draw_car(car_class, L, rng), sensor_ahead_m=float(rng.uniform(-0.8, 0.8)))
    speed = float(rng.uniform(8.0, 25.0))
    seed = int(rng.integers(1 << 31))
    road = iso8608_road("ABC"[case % 3], road_length_m=speed * 60 + 20, seed=seed)
    rec, _ = simulate_drive(
        car,
        road,
        road_length_m=speed * 60,
        speed_m_s=speed,
        fs_hz=100.0,
        seed=case,
        sensors=BOUNCE_PITCH,
    )
    frf = model_frf(car.matrices(), L, sensors=BOUNCE_PITCH)

    def estimate(factor):
        return lambda: roadfrf.estimate(
            dataclasses.replace(rec, speed_m_s=factor * rec.speed_m_s), frf
        )

    clean = not _refused(estimate(1.0))
    refused = {
        f"phone, bounce and pitch: {name}": _refused(estimate(factor))
        for name, factor in SPEED_FAULTS.items()
    }
    return clean, refused


def _reference_case(rec, truth, car) -> tuple[bool, dict[str, bool]]:
    """The drive's road as a reference profile: passed in metres, refused in cm and mm."""
    k = profile_scale(rec, truth.distance_m, truth.elevation_m, wheelbase_m=car.wheelbase_m)
    clean = SCALE_RANGE[0] <= k <= SCALE_RANGE[1]

    def calibrate(factor):
        return lambda: calibrate_reference(
            rec, truth.distance_m, factor * truth.elevation_m, wheelbase_m=car.wheelbase_m
        )

    return clean, {
        "reference profile in cm": _refused(calibrate(100.0)),
        "reference profile in mm": _refused(calibrate(1000.0)),
    }


def _phone_log(rec, rng) -> tuple[np.ndarray, np.ndarray, float]:
    """The body's vertical acceleration with gravity, read at a drawn tilt: (3, n) in m/s^2.

    Also a drawn speed profile with stops (m/s, 100 Hz) and the specific
    force the phone reads of it, ``R^T (dv/dt, v^2 / R_curve, g)`` with 0.05
    m/s^2 of noise: the longitudinal acceleration a frozen fix is checked by.
    """
    from scipy.spatial.transform import Rotation

    tilt = Rotation.random(random_state=int(rng.integers(1 << 31)))
    body = rec.channels["body"]
    up = np.vstack([np.zeros_like(body), np.zeros_like(body), GRAVITY_M_S2 + body])
    raw = tilt.inv().apply(up.T).T + 0.01 * rng.standard_normal(up.shape)
    fs = 100.0
    t = np.arange(int(240 * fs)) / fs
    stops = np.cumsum(rng.uniform(20.0, 40.0, size=12))
    target = np.where(np.arange(12) % 3 == 2, 0.0, rng.uniform(8.0, 25.0, size=12))
    v = np.interp(t, stops, target)
    v = np.convolve(v, np.ones(int(4 * fs)) / (4 * fs), mode="same")  # eased over 4 s
    a = np.gradient(v) * fs
    f = np.vstack([a, v**2 / rng.uniform(300.0, 1500.0), np.full_like(v, GRAVITY_M_S2)])
    f = tilt.inv().apply(f.T).T + 0.05 * rng.standard_normal(f.shape)
    return raw, np.vstack([f, v]), fs


def _vertical(accel: np.ndarray) -> float:
    """The spread of the axes projected on their mean direction (gravity's): the vertical's."""
    up = accel.mean(axis=1)
    vertical = (up / np.linalg.norm(up)) @ accel
    return float(np.std(vertical))


def _import_case(rec, case: int) -> tuple[bool, dict[str, bool]]:
    """A phone's log of the drive: units against gravity, and a frozen fix's speed."""
    rng = np.random.default_rng([SEED, 2, case])
    raw, moving, fs = _phone_log(rec, rng)
    names = ("x", "y", "z")
    in_g = raw / GRAVITY_M_S2
    mix = rng.permutation([1.0, 1.0, GRAVITY_M_S2] if case % 2 else [1.0, GRAVITY_M_S2,
                                                                     GRAVITY_M_S2])  # fmt: skip
    mixed = raw / mix[:, None]  # the axes with GRAVITY_M_S2 written in g

    def factors(values, told):
        return axis_factors(values, names, told)[0]

    clean = (
        np.allclose(factors(raw, None), 1.0)
        and np.allclose(factors(in_g, None), GRAVITY_M_S2)
        and axis_factors(raw, names, None)[2] is None
        and speed_unit(speed_scale_from_accel(moving[:3], moving[3], fs)) == "m/s"
    )
    gain = _vertical(mixed * factors(mixed, None)[:, None]) / _vertical(raw)
    converted = abs(gain - 1) < UNIFORM_MISFIT
    return clean, {
        "accelerations in g told m/s2": _refused(lambda: factors(in_g, "m/s2")),
        "accelerations in m/s2 told g": _refused(lambda: factors(raw, "g")),
        "axes in mixed units": converted,
        "frozen fix, speed in km/h": speed_unit(
            speed_scale_from_accel(moving[:3], 3.6 * moving[3], fs)) == "km/h",
        "frozen fix, speed in mph": speed_unit(
            speed_scale_from_accel(moving[:3], 2.236936 * moving[3], fs)) == "mph",
    }  # fmt: skip


def run() -> list[dict]:
    """Caught faults and clean passes over :data:`CASES` drives and :data:`FULL_CASES` full cars."""
    rng = np.random.default_rng(SEED)
    caught: dict[str, int] = {}
    clean_passed = clean_seen = 0
    for case in range(CASES):  # loop over drawn cars
        car = random_car(rng, tyre_damping=bool(case % 2))
        speed = float(rng.uniform(5.0, 30.0))
        road = iso8608_road("ABCD"[case % 4], road_length_m=speed * 60 + 20, seed=case)
        rec, truth = simulate_drive(car, road, road_length_m=speed * 60, speed_m_s=speed, seed=case)
        frf = model_frf(car.matrices(), car.wheelbase_m)
        try:
            profile = roadfrf.estimate(rec, frf)
            clean_passed += not any("anti-alias" in w for w in profile.diagnostics.warnings)
        except InputError:
            pass
        clean_seen += 1
        for name, bad in _faults(rec).items():  # loop over faults
            try:
                roadfrf.estimate(bad, frf)
            except InputError:
                caught[name] = caught.get(name, 0) + 1
            else:
                caught.setdefault(name, 0)
        for check in (_reference_case(rec, truth, car), _import_case(rec, case)):
            clean_passed += check[0]
            clean_seen += 1
            for name, hit in check[1].items():
                caught[name] = caught.get(name, 0) + hit
    full = [_full_car_case(case) for case in range(FULL_CASES)]
    phones = [_phone_case(case) for case in range(PHONE_CASES)]
    for clean, faults in full + phones:
        clean_passed += clean
        clean_seen += 1
        for name, hit in faults.items():
            caught[name] = caught.get(name, 0) + hit
    base = clean_passed / clean_seen
    sizes = {"full car": FULL_CASES, "phone": PHONE_CASES}
    counts = {name: sizes.get(name.split(",")[0].split(":")[0], CASES) for name in caught}
    rows = [
        {
            "name": f"{name}: {ANSWERED.get(name, 'refused')} (share of {counts[name]})",
            "value": count / counts[name],
            "baseline": base,
            "ratio": (count / counts[name]) / base if base else None,
            "goal": ">= 1",
            "passed": count == counts[name],
        }
        for name, count in caught.items()
    ]
    total = sum(caught.values()) / sum(counts.values())
    rows.append(
        {
            "name": f"every fault: answered (share), baseline {clean_seen} clean inputs passed",
            "value": total,
            "baseline": base,
            "ratio": total / base if base else None,
            "goal": ">= 1",
            "passed": total == 1.0 and base == 1.0,
        }
    )
    return rows
