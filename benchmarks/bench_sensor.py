"""The sensor as it is: a phone's low-pass filter and its mount's resonance, against the bare drive.

Phone-like drives (the body channel alone at 100 Hz, 5 % noise, 1.2 km,
the speed varying as a sine of 40 s about its mean) of three cars (the
paper's, a light and a heavy one) on ISO 8608 roads of classes A, B and C
with waves down to 0.35 m (a real road does not stop at the band's 0.7 m),
each estimated with its car's exact FRF:

- as recorded: the baseline, measured in the same run;
- low-passed by a 6th-order Butterworth at 15, 20 and 30 Hz (as a MEMS
  part or a logger does, ``scipy.signal.sosfilt``): the mean IRI per 100 m
  of the estimate in the band it states, against that of the baseline's
  estimate band-passed to the same band (both on one distance grid of
  5 cm, FFT mask in cycles/m); goal: within 10 %, or the drive refused;
- with a 15 Hz mount resonance added (white noise through a resonator of
  Q = 10, 0.3 m/s^2 RMS): the same comparison; goal: under 5 %.

Beside each row the mean IRI of the same drive estimated without the sensor
band (``sensor_band`` made to see nothing), to show what it does.
"""

from __future__ import annotations

import sys
import time
from contextlib import contextmanager
from unittest import mock

import numpy as np
import scipy.fft
import scipy.signal

import roadfrf
from roadfrf.errors import InputError
from roadfrf.estimation import pipeline as _pipeline
from roadfrf.estimation.sensor_band import SensorBand, sensor_band
from roadfrf.model.frf import model_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import HalfCar
from roadfrf.simulation.drives import simulate_road_drive

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _scenario import table  # noqa: E402
from bench_cut import HEAVY, LIGHT  # noqa: E402

FS_HZ = 100.0
LENGTH_M = 1200.0
SPEED_SWING, SPEED_PERIOD_S = 0.3, 40.0  # a fraction of the mean speed, and the period
GRID_M = 0.05
CUTOFFS_HZ = (15.0, 20.0, 30.0)
RESONANCE_HZ, RESONANCE_Q, RESONANCE_RMS_M_S2 = 15.0, 10.0, 0.3
#: name: (car, road class, mean speed m/s, seed)
CASES = {
    "paper car, A, 10 m/s": (HalfCar.paper(), "A", 10.0, 11),
    "paper car, C, 16 m/s": (HalfCar.paper(), "C", 16.0, 12),
    "light car, B, 12 m/s": (LIGHT, "B", 12.0, 13),
    "heavy car, B, 20 m/s": (HEAVY, "B", 20.0, 14),
    "heavy car, C, 8 m/s": (HEAVY, "C", 8.0, 15),
}


def phone_drive(car, road_class: str, mean_speed_m_s: float, seed: int):
    """The body channel at 100 Hz over ``LENGTH_M`` at a speed varying by 30 %."""
    road = iso8608_road(road_class, road_length_m=LENGTH_M + 40.0, seed=seed, n_upper_cycles_m=2.83)
    x = np.arange(0.0, LENGTH_M + 40.0, 0.02)
    z = road.evaluate(x) * np.clip(x / 20.0, 0.0, 1.0)  # eased in over 20 m from level

    def _road(s):
        return np.interp(s, x, z - z[0], left=0.0)

    swing = SPEED_SWING * mean_speed_m_s

    def _speed(t):
        return mean_speed_m_s + swing * np.sin(2 * np.pi * t / SPEED_PERIOD_S)

    grid = np.linspace(0.0, 2 * LENGTH_M / mean_speed_m_s, 20001)
    travel = mean_speed_m_s * grid + swing * SPEED_PERIOD_S / (2 * np.pi) * (
        1 - np.cos(2 * np.pi * grid / SPEED_PERIOD_S)
    )
    duration = float(np.interp(LENGTH_M, travel, grid))
    rec, _, _ = simulate_road_drive(
        car, _road, _speed, duration_s=duration, fs_hz=FS_HZ, seed=seed + 1, sensors=("body",)
    )
    return rec


def _with_body(rec, body):
    import dataclasses

    return dataclasses.replace(rec, channels={"body": np.asarray(body, dtype=float)})


def _banded_iri(profile, band_m) -> float:
    """Mean IRI per 100 m of ``profile`` band-passed to ``band_m`` on a uniform distance grid."""
    s = profile.distance_m
    grid = np.arange(s[0], s[-1], GRID_M)
    z = np.interp(grid, s, profile.elevation_m)
    spectrum = scipy.fft.rfft(z - np.mean(z))
    n = scipy.fft.rfftfreq(grid.size, GRID_M)
    spectrum[(n < 1.0 / band_m[1]) | (n > 1.0 / band_m[0])] = 0.0
    banded = scipy.fft.irfft(spectrum, n=grid.size)
    return float(np.mean(roadfrf.iri(grid - grid[0], banded, segment_m=100.0).iri_m_km))


@contextmanager
def _blind():
    """The estimate without the sensor band: every channel as if it carried road to the top."""

    def nothing(accel, fs_hz, sensors, frf=None, speed_m_s=None):
        found = sensor_band(accel, fs_hz, sensors)
        import dataclasses

        return SensorBand(
            tuple(
                dataclasses.replace(
                    c, top_hz=None, roll_off_hz=None, resonance_hz=None, corner_hz=None, order=None
                )
                for c in found.channels
            )
        )

    with mock.patch.object(_pipeline, "sensor_band", nothing):
        yield


def _resonance(size: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    b, a = scipy.signal.iirpeak(RESONANCE_HZ, RESONANCE_Q, fs=FS_HZ)
    ring = scipy.signal.lfilter(b, a, rng.standard_normal(size))
    return RESONANCE_RMS_M_S2 * ring / np.std(ring)


def _row(label, what, rec, frf, baseline, goal) -> dict:
    try:
        profile = roadfrf.estimate(rec, frf)
    except InputError as err:
        return {
            "name": f"{label}, {what}: refused ({str(err)[:40]}...)",
            "value": float("nan"),
            "goal": "refused",
            "passed": True,
        }
    band = profile.diagnostics.band_m
    value = _banded_iri(profile, band)
    base = _banded_iri(baseline, band)
    with _blind():
        blind = float(np.nanmean(roadfrf.iri(roadfrf.estimate(rec, frf)).iri_m_km))
    ratio = value / base
    return {
        "name": f"{label}, {what}: IRI in {band[0]:.2f}-{band[1]:g} m (without: {blind:.3g})",
        "value": value,
        "unit": "m/km",
        "baseline": base,
        "ratio": ratio,
        "goal": f"within {goal:.0%}",
        "passed": abs(ratio - 1) < goal,
    }


def run() -> list[dict]:
    rows = []
    for label, (car, road_class, speed, seed) in CASES.items():
        frf = model_frf(car.matrices(), car.wheelbase_m)
        rec = phone_drive(car, road_class, speed, seed)
        baseline = roadfrf.estimate(rec, frf)
        body = rec.channels["body"]
        for fc in CUTOFFS_HZ:
            sos = scipy.signal.butter(6, fc, fs=FS_HZ, output="sos")
            filtered = _with_body(rec, scipy.signal.sosfilt(sos, body))
            rows.append(_row(label, f"low-passed at {fc:g} Hz", filtered, frf, baseline, 0.10))
        ringing = _with_body(rec, body + _resonance(body.size, seed + 2))
        rows.append(_row(label, "15 Hz mount resonance", ringing, frf, baseline, 0.05))
    return rows


if __name__ == "__main__":
    start = time.perf_counter()
    print(table(run()))
    print(f"({time.perf_counter() - start:.0f} s)")
