"""The ends of a cut record: the first and last 10 s against a Kalman/RTS smoother.

For several cars (the paper's, tyre damping, e1 != e2, a light, a heavy one
and a van drawn from its class), ISO 8608 classes A-C and speeds at which the
axle delay is a whole number of samples at 100 Hz, a drive is simulated at
400 Hz, decimated to 100 Hz (as a logger records it) and three 120 s records
cut out of it back to back, the car moving at every cut. The rear track is estimated three
ways, all with the exact car: roadfrf's estimate (exact FRF, noise and road
spectrum its own), the stationary Wiener filter with the true spectra
(:func:`roadfrf.assessment.accuracy.wiener_bound`, the zero-padded record),
and the Kalman/RTS smoother of ``_rts.py`` (the exact state space, the road
a shaping filter fitted to its PSD, the true noise), which models the car's
unknown state at the cut. Each is judged in the band of waves
(0.7-50 m, FFT mask over the whole record, as
:func:`roadfrf.assessment.accuracy.relative_error`) on the first 10 s, the
middle and the last 10 s: ``||band(r_est - r)|| / ||band(r)||`` there,
pooled over the three records (one 10 s stretch alone varies by tens of
percent from record to record).
Rows: the estimate's ends against the smoother's (goal <= 1.2) and its
middle against the Wiener bound (goal <= 1.15, as ``bench_cut.py``); the
smoother's and the Wiener filter's own figures beside them.
"""

from __future__ import annotations

import sys
import time
from functools import cache

import numpy as np
import scipy.fft
import scipy.signal

from roadfrf.assessment.accuracy import (
    EVALUATION_BAND_M,
    band_limit,
    process_spectrum,
    wiener_bound,
)
from roadfrf.calibration.car_classes import draw_car
from roadfrf.estimation.kernel import pad_length
from roadfrf.estimation.pipeline import estimate_profile
from roadfrf.model.frf import model_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import HalfCar
from roadfrf.simulation.recordings import simulate_drive
from roadfrf.simulation.response import add_noise

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _rts import rts_rear_road  # noqa: E402
from _scenario import table  # noqa: E402
from bench_cut import HEAVY, LIGHT  # noqa: E402

FS_SIM_HZ = 400.0
FS_HZ = 100.0
CUT_S = 120.0
CUTS = 3
LEAD_S = 30.0
EDGE_S = 10.0
SENSORS = ("body", "rear_axle", "front_axle")
#: name: (car, road class, speed m/s); each speed puts L / v on a whole number of samples.
CASES = {
    "paper car, A, 10 m/s": (HalfCar.paper(), "A", 10.0),
    "tyre damping, B, 16 m/s": (
        HalfCar(rear_tyre_damping_n_s_m=300.0, front_tyre_damping_n_s_m=300.0),
        "B",
        16.0,
    ),
    "e1 != e2, C, 20 m/s": (
        HalfCar(rear_distance_m=1.9, front_distance_m=1.1, pitch_inertia_kg_m2=2500.0),
        "C",
        20.0,
    ),
    "light car, B, 5 m/s": (LIGHT, "B", 5.0),
    "heavy car, C, 25 m/s": (HEAVY, "C", 25.0),
    "van, A, 13.6 m/s": (draw_car("van", 3.4, np.random.default_rng(7)), "A", 3.4 * FS_HZ / 25),
}


@cache
def cut_records(label: str, seed: int) -> list[tuple]:
    """``CUTS`` records of 120 s at 100 Hz cut from one drive: noisy, clean, truth; and the road.

    The drive is simulated at 400 Hz, decimated, and cut back to back
    after ``LEAD_S`` (the car moving at every cut).
    """
    car, road_class, v = CASES[label]
    length = v * (LEAD_S + CUTS * CUT_S + LEAD_S)
    road = iso8608_road(
        road_class,
        road_length_m=length + car.wheelbase_m,
        n_lower_cycles_m=0.0221,
        n_upper_cycles_m=1.4142,
        psd_convention="paper",
        seed=seed,
    )
    clean, truth = simulate_drive(
        car, road, road_length_m=length, speed_m_s=v, fs_hz=FS_SIM_HZ, noise=0.0, seed=0
    )
    rows = [clean.sensors.index(s) for s in SENSORS]
    c400 = clean.matrix()[rows]
    a400 = add_noise(c400, 0.05, seed + 1)
    step = int(FS_SIM_HZ / FS_HZ)
    a = scipy.signal.decimate(a400, step, axis=-1, zero_phase=True)
    c = scipy.signal.decimate(c400, step, axis=-1, zero_phase=True)
    r = truth.elevation_m[::step]
    cuts = []
    for j in range(CUTS):
        k = slice(int((LEAD_S + j * CUT_S) * FS_HZ), int((LEAD_S + (j + 1) * CUT_S) * FS_HZ))
        cuts.append((a[:, k], c[:, k], r[k]))
    return cuts, road


def region_errors(estimate_m, truth_m, speed_m_s, fs_hz=FS_HZ, edge_s=EDGE_S):
    """``||band(r_est - r)||^2`` and ``||band(r)||^2`` on the first, middle and last part."""
    v = abs(speed_m_s)
    band = (v / EVALUATION_BAND_M[1], v / EVALUATION_BAND_M[0])
    d = band_limit(np.asarray(estimate_m) - truth_m, fs_hz, band)
    r = band_limit(np.asarray(truth_m, dtype=float), fs_hz, band)
    k = int(round(edge_s * fs_hz))
    parts = (slice(0, k), slice(k, -k), slice(-k, None))
    return np.array([[np.sum(d[p] ** 2), np.sum(r[p] ** 2)] for p in parts])


def estimates(label: str, seed: int) -> dict[str, np.ndarray]:
    """Band errors (first 10 s, middle, last 10 s) of the estimate, Wiener bound and smoother.

    Pooled over the cuts: ``sqrt(sum ||band(r_est - r)||^2 / sum ||band(r)||^2)``.
    """
    car, _, v = CASES[label]
    cuts, road = cut_records(label, seed)
    exact = model_frf(car.matrices(), car.wheelbase_m)
    sums = {name: np.zeros((3, 2)) for name in ("estimate", "wiener", "rts")}
    for a, c, r in cuts:
        n = a.shape[1]
        sigma = (a - c).std(axis=1)
        f = scipy.fft.rfftfreq(pad_length(n, FS_HZ), 1.0 / FS_HZ)[1:]
        spectrum = process_spectrum(f, n, FS_HZ, road, v)
        ours = estimate_profile(a, np.arange(n) / FS_HZ, v, exact, SENSORS).elevation_m
        sums["estimate"] += region_errors(ours, r, v)
        wiener = wiener_bound(a, sigma, spectrum, FS_HZ, v, exact, SENSORS)
        sums["wiener"] += region_errors(wiener, r, v)
        sums["rts"] += region_errors(rts_rear_road(a, car, SENSORS, road, v, FS_HZ, sigma), r, v)
    return {name: np.sqrt(s[:, 0] / s[:, 1]) for name, s in sums.items()}


def _row(name, value, baseline, goal):
    return {
        "name": name,
        "value": value,
        "unit": "",
        "baseline": baseline,
        "ratio": value / baseline,
        "goal": f"<= {goal}" if goal else "",
        "passed": value / baseline <= goal if goal else None,
    }


def run() -> list[dict]:
    rows = []
    for i, label in enumerate(CASES):
        e = estimates(label, seed=500 + 10 * i)
        est, wie, rts = e["estimate"], e["wiener"], e["rts"]
        for j, part in ((0, "first 10 s"), (2, "last 10 s")):
            rows.append(_row(f"{label}, {part}: estimate / RTS", est[j], rts[j], 1.2))
            rows.append(_row(f"{label}, {part}: Wiener / RTS", wie[j], rts[j], None))
        rows.append(_row(f"{label}, middle: estimate / Wiener", est[1], wie[1], 1.15))
        rows.append(_row(f"{label}, middle: RTS / Wiener", rts[1], wie[1], None))
    return rows


if __name__ == "__main__":
    start = time.perf_counter()
    print(table(run()))
    print(f"({time.perf_counter() - start:.0f} s)")
