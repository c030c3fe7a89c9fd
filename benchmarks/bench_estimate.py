"""Road estimation offline: accuracy against the Wiener bound, varying speed, speed.

Accuracy (each figure against its reference measured in the same run):

- the paper's scenario (class A, 1600 m, 10 m/s, 5 % noise), the default
  FRF calibrated from Case 1, sensor cases A-D: error of the default
  estimator over the error of the Wiener bound (exact FRF, true noise and
  road spectra) on the same record; both as the paper measures (whole
  record) and in the road's band of waves (0.7-50 m, 10 s ends dropped).
  Goals: A-C within 1.10, D within 1.3;
- other cars, speeds and road classes (tyre damping, e1 != e2, reversing),
  band form: goals 1.15 for A and 1.5 for D;
- a record cut out of a longer drive (the car moving at both ends), band
  form: goals 1.15 for A and 1.5 for D;
- a car slowing from 12 to 8 m/s: error over the error of a steady drive at
  10 m/s of the same car on the same road (goal 1.3), both judged in the
  band of waves on the distance axis, and the distance error over 1.6 km
  (goal 1 m);
- a car braking from 12 to 2 m/s over 300 m of class C road: the worst
  relative IRI error per 50 m (goal 10 %), beside the windows inverted at
  their mean speed that varying speed used before (:mod:`roadfrf.estimation.spatial`).

Speed: one hour (1.44 M samples, 3 channels) estimated, against the bare FFT
work of the same length (rfft of the 3 channels and one irfft) in the same
process (goal: 3x, issue 11's), with the extra peak memory (tracemalloc; goal 600 MB);
and the same estimate with an FRF that carries no calibration covariance,
whose posterior therefore has no calibration modes (the inverse FFT of the
whole record per mode, :func:`roadfrf.calibration.uncertainty.calibration_modes`;
goal: 3x). The posterior makes its modes the first time they are read
(draws, ``elevation_std_m``, intervals), so neither estimate pays for them
and the two rows measure the same work.
"""

from __future__ import annotations

import dataclasses
import sys
import tracemalloc

import numpy as np
import scipy.fft

from roadfrf.assessment.roughness import iri
from roadfrf.estimation.consistency import check_drive
from roadfrf.estimation.kernel import pad_length
from roadfrf.estimation.pipeline import estimate
from roadfrf.estimation.windows import varying_speed as windows_at_mean_speed
from roadfrf.model.vehicle import HalfCar
from roadfrf.records import Profile, Recording

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _scenario import (  # noqa: E402
    FS_HZ,
    SENSOR_CASES,
    best_time,
    bound,
    calibrated,
    drive,
    errors,
    table,
)

OTHER_CARS = {
    "tyre damping, 15 m/s, class B": (
        HalfCar(rear_tyre_damping_n_s_m=300.0, front_tyre_damping_n_s_m=300.0),
        "B",
        15.0,
    ),
    "e1 != e2, 20 m/s, class C": (
        HalfCar(rear_distance_m=1.9, front_distance_m=1.1, pitch_inertia_kg_m2=2500.0),
        "C",
        20.0,
    ),
    "light car, reversing -8 m/s, class A": (
        HalfCar(
            body_mass_kg=1400.0,
            pitch_inertia_kg_m2=2200.0,
            rear_axle_mass_kg=45.0,
            front_axle_mass_kg=55.0,
            rear_spring_n_m=28e3,
            front_spring_n_m=32e3,
            rear_tyre_n_m=220e3,
            front_tyre_n_m=240e3,
            rear_damper_n_s_m=2500.0,
            front_damper_n_s_m=3000.0,
            rear_distance_m=1.5,
            front_distance_m=1.2,
            rear_tyre_damping_n_s_m=150.0,
            front_tyre_damping_n_s_m=150.0,
        ),
        "A",
        -8.0,
    ),
}


def _row(name, value, baseline, goal):
    ratio = value / baseline
    return {
        "name": name,
        "value": value,
        "unit": "",
        "baseline": baseline,
        "ratio": ratio,
        "goal": f"<= {goal}",
        "passed": ratio <= goal,
    }


def accuracy() -> list[dict]:
    rows = []
    car = HalfCar.paper()
    frf = calibrated(car)
    rec, truth, clean, road = drive(car)
    for sc, sensors in SENSOR_CASES.items():
        goal = 1.3 if sc == "D" else 1.10
        ours = errors(estimate(rec, frf, sensors=sensors).elevation_m, truth, 10.0)
        ref = errors(bound(car, rec, clean, road, sensors, 10.0), truth, 10.0)
        rows.append(
            _row(f"paper scenario, case {sc}, whole record / Wiener bound", ours[0], ref[0], goal)
        )
        rows.append(
            _row(f"paper scenario, case {sc}, band of waves / Wiener bound", ours[1], ref[1], goal)
        )
    for label, (other, road_class, v) in OTHER_CARS.items():
        frf = calibrated(other)
        rec, truth, clean, road = drive(other, road_class, 1600.0, v)
        for sc in ("A", "D"):
            sensors = SENSOR_CASES[sc]
            ours = errors(estimate(rec, frf, sensors=sensors).elevation_m, truth, v)[1]
            ref = errors(bound(other, rec, clean, road, sensors, v), truth, v)[1]
            rows.append(
                _row(
                    f"{label}, case {sc}, band / Wiener bound",
                    ours,
                    ref,
                    1.5 if sc == "D" else 1.15,
                )
            )
    return rows


def cut_record() -> list[dict]:
    """A record cut out of a longer drive: the car is moving at both ends."""
    car = HalfCar.paper()
    frf = calibrated(car)
    rec, truth, clean, road = drive(car, "A", 2000.0, 10.0, seed=5)
    k = slice(int(20 * FS_HZ), int(180 * FS_HZ))
    t = rec.time_s[k] - rec.time_s[k][0]
    cut = Recording(t, {c: v[k] for c, v in rec.channels.items()}, rec.speed_m_s[k])
    cut_clean = Recording(t, {c: v[k] for c, v in clean.channels.items()}, rec.speed_m_s[k])
    cut_truth = Profile(t, truth.distance_m[k], truth.elevation_m[k])
    rows = []
    for sc in ("A", "D"):
        sensors = SENSOR_CASES[sc]
        ours = errors(estimate(cut, frf, sensors=sensors).elevation_m, cut_truth, 10.0)[1]
        ref = errors(bound(car, cut, cut_clean, road, sensors, 10.0), cut_truth, 10.0)[1]
        goal = 1.5 if sc == "D" else 1.15
        rows.append(
            _row(f"record cut from a drive, case {sc}, band / Wiener bound", ours, ref, goal)
        )
    return rows


def varying_speed() -> list[dict]:
    car = HalfCar.paper()
    frf = calibrated(car)
    steady_rec, steady_truth, _, _ = drive(car, "A", 1600.0, 10.0)
    slow_rec, slow_truth, _, _ = drive(car, "A", 1600.0, 12.0, 8.0)
    steady = errors(estimate(steady_rec, frf).elevation_m, steady_truth, None)[1]
    profile = estimate(slow_rec, frf)
    slowing = errors(profile.elevation_m, slow_truth, None)[1]
    distance_err = float(np.max(np.abs(profile.distance_m - slow_truth.distance_m)))
    return [
        _row("slowing 12 -> 8 m/s, band error / steady 10 m/s", slowing, steady, 1.3),
        {
            "name": "slowing 12 -> 8 m/s, worst distance error over 1.6 km",
            "value": distance_err,
            "unit": "m",
            "baseline": None,
            "ratio": None,
            "goal": "<= 1 m",
            "passed": distance_err <= 1.0,
        },
    ]


def _worst_iri_error(distance_m, elevation_m, truth: Profile, segment_m: float) -> float:
    """Largest relative IRI error over the segments of a profile, against the truth's.

    The profile is rated whatever its IRI (``max_iri_m_km=None``): the
    baseline's windows at their mean speed blow up where the car brakes to
    a crawl, which is the figure being compared.
    """
    ours = iri(distance_m, elevation_m, segment_m=segment_m, max_iri_m_km=None).iri_m_km
    true = iri(truth.distance_m, truth.elevation_m, segment_m=segment_m).iri_m_km
    return float(np.max(np.abs(ours / true - 1.0)))


def braking() -> list[dict]:
    """A car braking from 12 to 2 m/s over 300 m: IRI per 50 m, against the windows."""
    car = HalfCar.paper()
    frf = calibrated(car)
    rows = []
    for sc in ("A", "D"):
        rec, truth, _, _ = drive(car, "C", 300.0, 12.0, 2.0, seed=11)
        sensors = SENSOR_CASES[sc]
        profile = estimate(rec, frf, sensors=sensors)
        a = rec.matrix(sensors)
        fs = 1.0 / float(rec.time_s[1] - rec.time_s[0])
        old = windows_at_mean_speed(a, fs, rec.speed_m_s, frf, sensors).elevation_m
        ours = _worst_iri_error(profile.distance_m, profile.elevation_m, truth, 50.0)
        windows = _worst_iri_error(profile.distance_m, old, truth, 50.0)
        rows.append(
            {
                "name": f"braking 12 -> 2 m/s, case {sc}, worst IRI error per 50 m "
                "(baseline: windows at their mean speed)",
                "value": ours,
                "unit": "",
                "baseline": windows,
                "ratio": ours / windows,
                "goal": "<= 0.10",
                "passed": ours <= 0.10,
            }
        )
    return rows


def speed() -> list[dict]:
    car = HalfCar.paper()
    frf = calibrated(car)
    rec, _, _, _ = drive(car, "A", 36_000.0, 10.0, seed=7)  # one hour at 10 m/s
    a = rec.matrix(frf.sensors)
    n_fft = pad_length(a.shape[1], FS_HZ)

    def bare():
        Y = scipy.fft.rfft(a, n=n_fft, axis=-1)
        scipy.fft.irfft(Y[0], n=n_fft)

    t_bare = best_time(bare)
    t_est = best_time(lambda: estimate(rec, frf))
    plain = dataclasses.replace(frf, covariance=None)  # its posterior: no calibration modes
    t_plain = best_time(lambda: estimate(rec, plain))
    # the physics checks the estimate starts with (channels, speed, aliasing, the FRF's fit)
    t_checks = best_time(lambda: check_drive(a, rec.time_s, rec.speed_m_s, frf, frf.sensors))
    tracemalloc.start()
    estimate(rec, frf)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    peak_mb = peak / 2**20
    return [
        _row(
            f"one hour ({a.shape[1]} samples x {a.shape[0]}), estimate / bare FFT work (s)",
            t_est,
            t_bare,
            3.0,
        ),
        _row(
            "one hour, FRF without calibration covariance, estimate / bare FFT work (s)",
            t_plain,
            t_bare,
            3.0,
        ),
        {
            "name": "one hour, of it the physics checks / bare FFT work (s)",
            "value": t_checks,
            "unit": "s",
            "baseline": t_bare,
            "ratio": t_checks / t_bare,
            "goal": "reported",
        },
        _row(
            "one hour, the estimate less its checks / bare FFT work (s)",
            t_est - t_checks,
            t_bare,
            3.0,
        ),
        {
            "name": "one hour, extra peak memory per recorded value (samples x channels)",
            "value": peak / a.size,
            "unit": "B",
            "baseline": None,
            "ratio": None,
            "goal": "<= 50 B",
            "passed": peak / a.size <= 50,
        },
        {
            "name": "one hour, extra peak memory of the estimate",
            "value": peak_mb,
            "unit": "MB",
            "baseline": None,
            "ratio": None,
            "goal": "<= 600 MB",
            "passed": peak_mb <= 600,
        },
    ]


def run() -> list[dict]:
    return accuracy() + cut_record() + varying_speed() + braking() + speed()


if __name__ == "__main__":
    print(table(run()))
