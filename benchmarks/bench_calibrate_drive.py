"""Calibration from real passes: humps found in a drive, a profiled road, the body sensor alone.

For two cars (the paper's, and a heavier one with tyre damping and e1 != e2):

- **--find-humps**: one 5-minute drive over a class A road with the
  paper's hump (or a street's trapezoidal road hump, 7 cm x 3.7 m) laid at
  four places, passed at 6, 9, 13 and 17 m/s (the
  speed changing between the passes, the passes at no sample-aligned
  time), 5 % noise. The FRF found is compared with the exact one
  (relative L2 of all entries over 0.2-30 Hz; goal <= 0.02), and used on
  the paper's scenario drive (class A, 1600 m at 10 m/s): its band error
  against the Wiener bound's on the same drive (goal <= 1.15).
- **--reference-profile**: one drive at 10 m/s over 500 m of class A road
  whose profile is known (with a distance offset of 123.4 m to be found);
  the same two figures.
- **body sensor alone**: the body channel only, from the paper's hump
  tests of Case 3 (20, 15, 11, 5 m/s) and from the hump drive through
  --find-humps; the body-only band error against the body-only Wiener
  bound (goal <= 1.5). From the drive the road around the humps drowns the
  body's bounce, and the verdict must refuse an FRF that misses the goal
  (kept with ``force`` so that its figure shows).
"""

from __future__ import annotations

import sys
import time
import warnings

import numpy as np
from scipy.interpolate import CubicSpline

from roadfrf.calibration.dispatch import calibrate
from roadfrf.calibration.drive_fit import calibrate_drive
from roadfrf.calibration.reference import calibrate_reference
from roadfrf.errors import InputError
from roadfrf.estimation.pipeline import estimate
from roadfrf.model.frf import output_frf
from roadfrf.model.hump_shapes import CosineHump, TrapezoidHump
from roadfrf.model.roads import iso8608_road, level_ends
from roadfrf.model.vehicle import HalfCar
from roadfrf.simulation.drives import simulate_road_drive
from roadfrf.simulation.recordings import simulate_drive

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _scenario import CASES, HUMP_H_M, HUMP_L_M, bound, drive, errors, humps, table  # noqa: E402
from bench_cut import HEAVY  # noqa: E402

HUMP = CosineHump(0.02, 0.5)
#: A road hump as built in streets: 7 cm high, 3.7 m long with 0.9 m ramps.
ROAD_HUMP = TrapezoidHump(0.07, 3.7, 0.9)
PASS_SPEEDS_M_S = (6.0, 9.0, 13.0, 17.0)
DRIVE_S = 300.0


def hump_drive(
    car: HalfCar, seed: int = 5, hump=HUMP, background: float = 1.0, speeds=PASS_SPEEDS_M_S
):
    """A 5-minute drive over a class A road with the hump at four places (module docstring).

    The speed holds each pass speed (``speeds``, m/s) for 16 s around its pass
    and changes linearly in between; the passes fall at times that are no
    sample's. The road's elevation is scaled by ``background`` (0: the humps
    on a level road).
    """
    centres = np.linspace(0, DRIVE_S, len(speeds) + 2)[1:-1]
    times = centres + np.array([7.013, -11.21, 5.377, -3.0911])
    knots_t = np.concatenate([[0], np.ravel([[tk - 8, tk + 8] for tk in times]), [DRIVE_S]])
    knots_v = np.concatenate([[speeds[0]], np.repeat(speeds, 2), [speeds[-1]]])

    def speed(t):
        return np.interp(t, knots_t, knots_v)

    tf = np.linspace(0, DRIVE_S, 300_001)
    s = np.concatenate([[0], np.cumsum(0.5 * (speed(tf[1:]) + speed(tf[:-1])) * np.diff(tf))])
    hump_x = np.interp(times, tf, s)
    length = s[-1] + 10
    road = iso8608_road(
        "A", road_length_m=length + car.wheelbase_m, seed=seed, psd_convention="paper"
    )
    spacing = 0.05
    grid = np.arange(0, length + car.wheelbase_m + 1, spacing)
    base = road.sample(0.0, spacing, grid.size) * level_ends(grid, length, car.wheelbase_m, 10.0)
    base = background * base
    spline = CubicSpline(grid, base)

    def elevation(x):
        out = spline(x)
        for xh in hump_x:
            out = out + hump.elevation(x - xh)
        return out

    rec, _, _ = simulate_road_drive(
        car, elevation, speed, duration_s=DRIVE_S, noise=0.05, seed=seed + 1
    )
    return rec


def _frf_error(frf, car, sensors=None) -> float:
    f = np.linspace(0.2, 30.0, 3000)
    exact = output_frf(car.matrices(), f, sensors)
    return float(np.linalg.norm(frf.response(f) - exact) / np.linalg.norm(exact))


def _bound_ratio(frf, car, sensors) -> tuple[float, float]:
    """(band error with ``frf``, its ratio to the Wiener bound's) on the scenario drive."""
    rec, truth, clean, road = drive(car)
    got = errors(estimate(rec, frf, sensors=list(sensors), force=True).elevation_m, truth, 10.0)[1]
    best = errors(bound(car, rec, clean, road, sensors, 10.0), truth, 10.0)[1]
    return got, got / best


def _rows(label: str, car: HalfCar, frf, seconds: float, sensors) -> list[dict]:
    body_only = tuple(sensors) == ("body",)
    frf_err = _frf_error(frf, car, list(sensors))
    got, ratio = _bound_ratio(frf, car, sensors)
    goal = 1.5 if body_only else 1.15
    rows = [
        {
            "name": f"{label}: band error / Wiener bound ({frf.method}, {seconds:.0f} s)",
            "value": got,
            "baseline": got / ratio,
            "ratio": ratio,
            "goal": f"<= {goal}",
            "passed": ratio <= goal,
        }
    ]
    rows.insert(
        0,
        {
            "name": f"{label}: FRF error 0.2-30 Hz" + (" (body entries)" if body_only else ""),
            "value": frf_err,
            "goal": "" if body_only else "<= 0.02",
            "passed": None if body_only else frf_err <= 0.02,
        },
    )
    return rows


def run() -> list[dict]:
    warnings.simplefilter("ignore")  # ill-conditioned trial poles in the modal search
    rows = []
    for name, car in (("paper car", HalfCar.paper()), ("heavy car", HEAVY)):
        for hump_name, hump in (("paper's hump", HUMP), ("road hump", ROAD_HUMP)):
            start = time.perf_counter()
            try:
                frf, search = calibrate_drive(
                    hump_drive(car, hump=hump), wheelbase_m=car.wheelbase_m, hump_shape=hump
                )
            except InputError as exc:  # refused: the figure is the refusal
                rows.append({"name": f"{name}, {hump_name}: {exc}", "value": np.nan})
                continue
            used = sum(r.used for r in search.reports)
            rows += _rows(
                f"{name}, {hump_name}, --find-humps ({used} passes)",
                car,
                frf,
                time.perf_counter() - start,
                ("body", "rear_axle", "front_axle"),
            )
        rec = hump_drive(car)
        start = time.perf_counter()
        tests = humps(car)
        frf_body = calibrate(
            [tests[v] for v in CASES["Case 3"]],
            wheelbase_m=car.wheelbase_m,
            hump_height_m=HUMP_H_M,
            hump_length_m=HUMP_L_M,
            sensors=["body"],
        )
        rows += _rows(
            f"{name}, body alone, hump tests of Case 3",
            car,
            frf_body,
            time.perf_counter() - start,
            ("body",),
        )
        start = time.perf_counter()
        frf_body, _ = calibrate_drive(
            rec, wheelbase_m=car.wheelbase_m, hump_shape=HUMP, sensors=["body"], force=True
        )
        accepted = frf_body.info.verdict["accepted"]
        body_rows = _rows(
            f"{name}, body alone, --find-humps ({'accepted' if accepted else 'refused, forced'})",
            car,
            frf_body,
            time.perf_counter() - start,
            ("body",),
        )
        ratio = body_rows[-1]["ratio"]
        # Refused is the right answer for an FRF that misses the goal; forced, the
        # figure it would have given shows, the goal not applying.
        body_rows[-1].update(
            goal="<= 1.5 when accepted", passed=None if not accepted else ratio <= 1.5
        )
        rows += body_rows
        rows.append(
            {
                "name": f"{name}, body alone, --find-humps: "
                + ("accepted" if accepted else "refused"),
                "value": np.nan,
                "goal": "refused unless within 1.5x",
                "passed": (ratio <= 1.5) if accepted else True,
            }
        )
        road = iso8608_road(
            "A", road_length_m=500 + car.wheelbase_m, seed=7, psd_convention="paper"
        )
        ref_rec, truth = simulate_drive(
            car, road, road_length_m=500.0, speed_m_s=10.0, noise=0.05, seed=8
        )
        start = time.perf_counter()
        frf_ref = calibrate_reference(
            ref_rec, truth.distance_m + 123.4, truth.elevation_m, wheelbase_m=car.wheelbase_m
        )
        offset = frf_ref.info.reference["offset_m"]
        rows += _rows(
            f"{name}, --reference-profile 500 m (offset {offset:.3f} of 123.4 m)",
            car,
            frf_ref,
            time.perf_counter() - start,
            ("body", "rear_axle", "front_axle"),
        )
    return rows


if __name__ == "__main__":
    print(table(run()))
