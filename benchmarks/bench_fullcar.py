"""Two wheel paths with a full car: each path's error against its own bound, IRI and MRI.

Scenario: roadfrf's FullCar with all seven sensors (body, body_left,
body_right and the four axles), 5 % noise, 400 Hz, 1600 m at 10 m/s over
independent left and right ISO 8608 roads of classes A, B and C (one seed
per class), estimated with the exact full-car FRF by ``roadfrf.estimate``
(noise and road spectra from the data).

- Each path's error in the band of waves (method.md section 6) against the
  two-track Wiener bound of the same path: the exact multichannel Wiener
  estimate with the true noise and the true spectra of both paths
  (:func:`roadfrf.assessment.accuracy.wheel_paths_wiener_bound`). Goal: ratio <= 1.15.
- IRI per 100 m of each path against the IRI of the true path: the worst
  segment's relative error. Goal: <= 5 %.
- MRI per 100 m against the true MRI, worst segment. Goal: <= 3 %.
- Coverage of the nominal 90 % intervals of each path's IRI and of MRI
  (:func:`roadfrf.assessment.intervals.with_iri_interval`) over 240
  segments of 100 m (classes A-C, five drives each with its own seed, exact
  FRF, noise and road spectra from the data), with all seven sensors (case
  A) and with the body's three alone (case D); and case A with the
  calibrated FRF below, whose own error the posterior does not hold. Goal:
  85 to 95 %.

Each figure twice: with the exact FRF, and with the FRF calibrated from
simulated hump passes (:func:`roadfrf.calibration.fullcar_fit.calibrate_full_car`; full
width at 20, 15, 11 and 5 m/s, under each path alone at 15 and 8 m/s, 5 %
noise), judged against the same bound. Then two harder cases: records of
140 s cut out of each drive (the car moving at both ends, judged against
the bound on the same cut record; the goal on the errors pooled over the
classes and paths), and another car (lighter, tyre
damping, e1 != e2, another track) with five sensors only (body and the
four axles), calibrated from passes that include reversing, on class C at
14 m/s.
"""

from __future__ import annotations

import numpy as np
import scipy.fft

import roadfrf
from roadfrf.assessment.accuracy import (
    EVALUATION_BAND_M,
    process_spectrum,
    relative_error,
    wheel_paths_wiener_bound,
)
from roadfrf.assessment.intervals import with_iri_interval
from roadfrf.assessment.iri_paths import iri_wheel_paths
from roadfrf.calibration.fullcar_fit import calibrate_full_car
from roadfrf.estimation.kernel import pad_length
from roadfrf.estimation.wheel_paths import estimate_wheel_paths
from roadfrf.model.frf import model_frf
from roadfrf.model.vehicle import FullCar
from roadfrf.records import Profile, Recording
from roadfrf.simulation.fullcar import (
    simulate_fullcar_drive,
    simulate_fullcar_hump,
    two_track_roads,
)

CAR = FullCar()
FS_HZ = 400.0
NOISE = 0.05
LENGTH_M = 1600.0
SPEED_M_S = 10.0
CLASSES = {"A": 21, "B": 22, "C": 23}  # road class: seed
OTHER_CAR = FullCar(
    body_mass_kg=900.0,
    pitch_inertia_kg_m2=1300.0,
    roll_inertia_kg_m2=350.0,
    rear_axle_mass_kg=30.0,
    front_axle_mass_kg=38.0,
    rear_spring_n_m=15_000.0,
    front_spring_n_m=19_000.0,
    rear_tyre_n_m=180_000.0,
    front_tyre_n_m=190_000.0,
    rear_damper_n_s_m=1100.0,
    front_damper_n_s_m=1300.0,
    rear_distance_m=1.3,
    front_distance_m=1.1,
    track_m=1.45,
    rear_tyre_damping_n_s_m=50.0,
    front_tyre_damping_n_s_m=60.0,
)
FIVE_SENSORS = ("body", "rear_left_axle", "rear_right_axle", "front_left_axle", "front_right_axle")
OTHER_PASSES = [("both", v) for v in (18.0, 12.0, 7.0, -3.0)] + [("left", 10.0), ("right", -4.0)]
CUT_S = (10.0, 150.0)
RATIO_GOAL = 1.15
IRI_GOAL = 0.05
MRI_GOAL = 0.03


PASSES = [("both", v) for v in (20.0, 15.0, 11.0, 5.0)] + [
    (side, v) for side in ("left", "right") for v in (15.0, 8.0)
]


def calibrated(car=CAR, passes=PASSES, sensors=None, seed: int = 1):
    """The FRF identified from simulated hump passes of both kinds."""
    seeds = np.random.SeedSequence(seed).spawn(len(passes))
    recs = [
        simulate_fullcar_hump(
            car,
            v,
            under=u,
            fs_hz=FS_HZ,
            noise=NOISE,
            sensors=sensors,
            seed=np.random.default_rng(s),
        )
        for (u, v), s in zip(passes, seeds, strict=True)
    ]
    return calibrate_full_car(
        recs,
        [u for u, _ in passes],
        wheelbase_m=car.wheelbase_m,
        hump_height_m=0.02,
        hump_length_m=0.5,
    )


def _band_error(est, truth, speed_m_s: float = SPEED_M_S) -> float:
    return relative_error(
        est, truth, fs_hz=FS_HZ, speed_m_s=speed_m_s, band_m=EVALUATION_BAND_M, drop_s=10.0
    )


def _scenario(road_class: str, seed: int, car=CAR, speed_m_s=SPEED_M_S, sensors=None):
    road_seed, noise_seed = np.random.SeedSequence(seed).spawn(2)
    left, right = two_track_roads(
        road_class,
        road_length_m=LENGTH_M + car.wheelbase_m,
        seed=np.random.default_rng(road_seed),
        psd_convention="paper",  # the paper's Eq. 31 amplitudes, as the other benchmarks
    )
    kwargs = dict(road_length_m=LENGTH_M, speed_m_s=speed_m_s, fs_hz=FS_HZ, sensors=sensors)
    rec, truth = simulate_fullcar_drive(
        car, left, right, noise=NOISE, seed=np.random.default_rng(noise_seed), **kwargs
    )
    clean, _ = simulate_fullcar_drive(car, left, right, noise=0.0, **kwargs)
    return rec, truth, clean, (left, right)


def _bound(rec, clean, roads, frf, speed_m_s: float = SPEED_M_S) -> np.ndarray:
    names = rec.sensors
    a = rec.matrix(names)
    noise = (a - clean.matrix(names)).std(axis=1)
    n = a.shape[1]
    f = scipy.fft.rfftfreq(pad_length(n, FS_HZ), 1.0 / FS_HZ)[1:]
    S = np.zeros((2, 2, f.size))
    for k, road in enumerate(roads):  # independent paths: S is diagonal
        S[k, k] = process_spectrum(f, n, FS_HZ, road, speed_m_s)
    return wheel_paths_wiener_bound(a, noise, S, FS_HZ, speed_m_s, frf, names)


def _cut(rec, first: int, last: int):
    """The samples first..last-1 of a recording, time from 0."""
    return Recording(
        rec.time_s[first:last] - rec.time_s[first],
        {k: v[first:last] for k, v in rec.channels.items()},
        rec.speed_m_s[first:last],
    )


def _rows(label, profile, truth, bound, speed_m_s=SPEED_M_S, iri_rows=True) -> list[dict]:
    """Each path's error against its bound, and the worst IRI and MRI per 100 m."""
    rows = []
    est_paths = {"left": profile.left_m, "right": profile.right_m}
    true_paths = {"left": truth.left_m, "right": truth.right_m}
    for k, side in enumerate(("left", "right")):
        ours = _band_error(est_paths[side], true_paths[side], speed_m_s)
        ref = _band_error(bound[k], true_paths[side], speed_m_s)
        rows.append(
            {
                "name": f"{label}, {side} path, band / 2-track bound",
                "value": ours,
                "baseline": ref,
                "ratio": ours / ref,
                "goal": f"<= {RATIO_GOAL}",
                "passed": ours / ref <= RATIO_GOAL,
            }
        )
    if not iri_rows:
        return rows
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
                "name": f"{label}, {what} / 100 m, worst of {rel.size}",
                "value": 100 * worst,
                "unit": "%",
                "baseline": 100 * float(np.median(rel)),  # the median segment, for scale
                "goal": f"<= {100 * goal:g} %",
                "passed": worst <= goal,
            }
        )
    return rows


def run() -> list[dict]:
    """The figures of every case, each beside its goal."""
    exact = model_frf(CAR.matrices(), CAR.wheelbase_m)
    frfs = {"exact FRF": exact, "calibrated FRF": calibrated()}
    rows = []
    scenarios = {c: _scenario(c, seed) for c, seed in CLASSES.items()}
    for road_class, (rec, truth, clean, roads) in scenarios.items():
        bound = _bound(rec, clean, roads, exact)
        for label, frf in frfs.items():
            profile = roadfrf.estimate(rec, frf)
            rows += _rows(f"{road_class}, {label}", profile, truth, bound)
    # Records cut out of each drive, moving at both ends: each path's ratio, and
    # the ratio of the errors pooled over classes and paths (one short record's
    # ratio is ruled by a few long waves).
    pooled = np.zeros(2)
    first, last = (int(round(t * FS_HZ)) for t in CUT_S)
    for road_class, (rec, truth, clean, roads) in scenarios.items():
        cut_rec, cut_clean = _cut(rec, first, last), _cut(clean, first, last)
        cut_truth = Profile.two_track(
            cut_rec.time_s,
            truth.distance_m[first:last],
            truth.left_m[first:last],
            truth.right_m[first:last],
        )
        bound = _bound(cut_rec, cut_clean, roads, exact)
        profile = roadfrf.estimate(cut_rec, exact)
        cut_rows = _rows(
            f"{road_class}, 140 s cut, exact FRF", profile, cut_truth, bound, iri_rows=False
        )
        for r in cut_rows:
            pooled += (r["value"] ** 2, r["baseline"] ** 2)
            r.update(goal="(pooled below)", passed=None)
        rows += cut_rows
    ratio = float(np.sqrt(pooled[0] / pooled[1]))
    rows.append(
        {
            "name": "140 s cuts, A-C, both paths: pooled error / pooled bound",
            "value": float(np.sqrt(pooled[0] / 6)),
            "baseline": float(np.sqrt(pooled[1] / 6)),
            "ratio": ratio,
            "goal": f"<= {RATIO_GOAL}",
            "passed": ratio <= RATIO_GOAL,
        }
    )
    # Another car, five sensors, calibrated from passes that include reversing.
    speed = 14.0
    other = calibrated(OTHER_CAR, OTHER_PASSES, FIVE_SENSORS, seed=9)
    rec, truth, clean, roads = _scenario("C", 24, OTHER_CAR, speed, FIVE_SENSORS)
    other_exact = model_frf(OTHER_CAR.matrices(), OTHER_CAR.wheelbase_m, FIVE_SENSORS)
    bound = _bound(rec, clean, roads, other_exact, speed)
    profile = roadfrf.estimate(rec, other)
    rows += _rows("other car, 5 sensors, C, calibrated", profile, truth, bound, speed)
    return rows + coverage()


#: Drives of the interval coverage check: each class its own seeds (one seed would
#: drive the same road scaled in every class, the noise being relative), 3 x 5 x 16
#: segments of 100 m.
COVERAGE_SEEDS = {"A": (31, 32, 33, 34, 35), "B": (1031, 1032, 1033, 1034, 1035)}
COVERAGE_SEEDS["C"] = (2031, 2032, 2033, 2034, 2035)
COVERAGE_GOAL = (0.85, 0.95)


#: Cases of the coverage check, each its sensors and whether its FRF is calibrated:
#: all seven channels (case A), the body's three alone (case D: the fewest that show
#: two paths and their noise), and case A with the FRF calibrated from hump passes
#: (its own error is not in the posterior: shown, judged by the same goal).
COVERAGE_CASES = {
    "case A": (None, False),
    "case D": (("body", "body_left", "body_right"), False),
    "case A, calibrated FRF": (None, True),
}


def coverage() -> list[dict]:
    """How often the nominal 90 % intervals of each path's IRI and of MRI hold the truth."""
    frfs = {False: model_frf(CAR.matrices(), CAR.wheelbase_m), True: calibrated()}
    names = ("iri_left", "iri_right", "mri")
    hits = {(case, name): [] for case in COVERAGE_CASES for name in names}
    for road_class, seeds in COVERAGE_SEEDS.items():
        for seed in seeds:
            rec, truth, _, _ = _scenario(road_class, seed)
            true = iri_wheel_paths(truth.distance_m, truth.left_m, truth.right_m)
            for case, (sensors, is_calibrated) in COVERAGE_CASES.items():
                sensors = sensors or rec.sensors
                paths, _, posterior = estimate_wheel_paths(
                    rec.matrix(sensors), FS_HZ, rec.speed_m_s, frfs[is_calibrated], sensors
                )
                report = with_iri_interval(
                    iri_wheel_paths(truth.distance_m, paths[0], paths[1]),
                    truth.distance_m,
                    posterior,
                    seed=seed,
                )
                truth_cols, cols = true.columns(), report.columns()
                for name in names:
                    t = np.array(truth_cols[name])
                    low, high = (np.array(cols[f"{name}_{e}"]) for e in ("low", "high"))
                    hits[case, name].extend((t >= low) & (t <= high))
    lo, hi = COVERAGE_GOAL
    return [
        {
            "name": f"{case}: 90 % {name}, coverage of {len(v)} segments",
            "value": 100 * float(np.mean(v)),
            "unit": "%",
            "goal": f"{100 * lo:g} to {100 * hi:g} %",
            "passed": bool(lo <= np.mean(v) <= hi),
        }
        for (case, name), v in hits.items()
    ]


if __name__ == "__main__":
    from _scenario import table

    print(table(run()))
