"""Two wheel paths with a full car: each path's error against its own bound, IRI and MRI.

Scenario: roadfrf's FullCar with all seven sensors (body, body_left,
body_right and the four axles), 5 % noise, 400 Hz, 1600 m at 10 m/s over
independent left and right ISO 8608 roads of classes A, B and C (one seed
per class), estimated with the exact full-car FRF by ``roadfrf.estimate``
(noise and road spectra from the data).

- Each path's error in the band of waves (method.md section 6) against the
  two-track Wiener bound of the same path: the exact multichannel Wiener
  estimate with the true noise and the true spectra of both paths
  (:func:`roadfrf.assess.wheel_paths_wiener_bound`). Goal: ratio <= 1.15.
- IRI per 100 m of each path against the IRI of the true path: the worst
  segment's relative error. Goal: <= 5 %.
- MRI per 100 m against the true MRI, worst segment. Goal: <= 3 %.

Each figure twice: with the exact FRF, and with the FRF calibrated from
simulated hump passes (:func:`roadfrf.fullcar_fit.calibrate_full_car`; full
width at 20, 15, 11 and 5 m/s, under each path alone at 15 and 8 m/s, 5 %
noise), judged against the same bound.
"""

from __future__ import annotations

import numpy as np
import scipy.fft

import roadfrf
from roadfrf.assess import (
    EVALUATION_BAND_M,
    process_spectrum,
    relative_error,
    wheel_paths_wiener_bound,
)
from roadfrf.frf import model_frf
from roadfrf.fullcar_fit import calibrate_full_car
from roadfrf.inversion import pad_length
from roadfrf.iri_paths import iri_wheel_paths
from roadfrf.simulate_fullcar import (
    simulate_fullcar_drive,
    simulate_fullcar_hump,
    two_track_roads,
)
from roadfrf.vehicle import FullCar

CAR = FullCar()
FS_HZ = 400.0
NOISE = 0.05
LENGTH_M = 1600.0
SPEED_M_S = 10.0
CLASSES = {"A": 21, "B": 22, "C": 23}  # road class: seed
RATIO_GOAL = 1.15
IRI_GOAL = 0.05
MRI_GOAL = 0.03


PASSES = [("both", v) for v in (20.0, 15.0, 11.0, 5.0)] + [
    (side, v) for side in ("left", "right") for v in (15.0, 8.0)
]


def calibrated():
    """The FRF identified from simulated hump passes of both kinds (seed 1)."""
    seeds = np.random.SeedSequence(1).spawn(len(PASSES))
    recs = [
        simulate_fullcar_hump(
            CAR, v, under=u, fs_hz=FS_HZ, noise=NOISE, seed=np.random.default_rng(s)
        )
        for (u, v), s in zip(PASSES, seeds, strict=True)
    ]
    return calibrate_full_car(
        recs,
        [u for u, _ in PASSES],
        wheelbase_m=CAR.wheelbase_m,
        hump_height_m=0.02,
        hump_length_m=0.5,
    )


def _band_error(est, truth) -> float:
    return relative_error(
        est, truth, fs_hz=FS_HZ, speed_m_s=SPEED_M_S, band_m=EVALUATION_BAND_M, drop_s=10.0
    )


def _scenario(road_class: str, seed: int):
    road_seed, noise_seed = np.random.SeedSequence(seed).spawn(2)
    left, right = two_track_roads(
        road_class,
        road_length_m=LENGTH_M + CAR.wheelbase_m,
        seed=np.random.default_rng(road_seed),
    )
    kwargs = dict(road_length_m=LENGTH_M, speed_m_s=SPEED_M_S, fs_hz=FS_HZ)
    rec, truth = simulate_fullcar_drive(
        CAR, left, right, noise=NOISE, seed=np.random.default_rng(noise_seed), **kwargs
    )
    clean, _ = simulate_fullcar_drive(CAR, left, right, noise=0.0, **kwargs)
    return rec, truth, clean, (left, right)


def _bound(rec, clean, roads, frf) -> np.ndarray:
    names = rec.sensors
    a = rec.matrix(names)
    noise = (a - clean.matrix(names)).std(axis=1)
    n = a.shape[1]
    f = scipy.fft.rfftfreq(pad_length(n, FS_HZ), 1.0 / FS_HZ)[1:]
    S = np.zeros((2, 2, f.size))
    for k, road in enumerate(roads):  # independent paths: S is diagonal
        S[k, k] = process_spectrum(f, n, FS_HZ, road, SPEED_M_S)
    return wheel_paths_wiener_bound(a, noise, S, FS_HZ, SPEED_M_S, frf, names)


def run() -> list[dict]:
    """The figures of every class, each beside its goal."""
    exact = model_frf(CAR.matrices(), CAR.wheelbase_m)
    frfs = {"exact FRF": exact, "calibrated FRF": calibrated()}
    rows = []
    scenarios = {c: _scenario(c, seed) for c, seed in CLASSES.items()}
    bounds = {
        c: _bound(rec, clean, roads, exact) for c, (rec, _, clean, roads) in scenarios.items()
    }
    for road_class, (label, frf) in ((c, m) for c in CLASSES for m in frfs.items()):
        rec, truth, _, _ = scenarios[road_class]
        profile = roadfrf.estimate(rec, frf)
        bound = bounds[road_class]
        est_paths = {"left": profile.left_m, "right": profile.right_m}
        true_paths = {"left": truth.left_m, "right": truth.right_m}
        for k, side in enumerate(("left", "right")):
            ours = _band_error(est_paths[side], true_paths[side])
            ref = _band_error(bound[k], true_paths[side])
            rows.append(
                {
                    "name": f"{road_class}, {label}, {side} path, band / 2-track bound",
                    "value": ours,
                    "baseline": ref,
                    "ratio": ours / ref,
                    "goal": f"<= {RATIO_GOAL}",
                    "passed": ours / ref <= RATIO_GOAL,
                }
            )
        est = iri_wheel_paths(profile.distance_m, profile.left_m, profile.right_m)
        tru = iri_wheel_paths(truth.distance_m, truth.left_m, truth.right_m)
        for what, a, b, goal in (
            ("left path IRI", est.iri_left_m_km, tru.iri_left_m_km, IRI_GOAL),
            ("right path IRI", est.iri_right_m_km, tru.iri_right_m_km, IRI_GOAL),
            ("MRI", est.mri_m_km, tru.mri_m_km, MRI_GOAL),
        ):
            rel = np.abs(a / b - 1)
            worst = float(np.max(rel))
            rows.append(
                {
                    "name": f"{road_class}, {label}, {what} / 100 m, worst of {rel.size}",
                    "value": 100 * worst,
                    "unit": "%",
                    "baseline": 100 * float(np.median(rel)),  # the median segment, for scale
                    "goal": f"<= {100 * goal:g} %",
                    "passed": worst <= goal,
                }
            )
    return rows


if __name__ == "__main__":
    from _scenario import table

    print(table(run()))
