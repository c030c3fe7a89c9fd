"""--find-humps on cars, humps and speed sets that the other benchmarks do not hold.

Each case is the 5-minute drive of :func:`bench_calibrate_drive.hump_drive`
(class A road, four passes, 5 % noise) with another car (the light one of
:mod:`bench_cut`), hump (a street cushion, 7.5 cm x 3 m with 1 m ramps, or
a 5 cm x 0.9 m cosine bump), seed or set of pass speeds. Rows: the FRF
error against the exact one over 0.2-30 Hz (goal <= 0.02), the same with
the one time delay common to all its entries that fits best removed
(passes found in a drive carry no absolute timing; no goal), and the band
error of the estimate with it on the paper's scenario drive against the
Wiener bound's (goal <= 1.15).
"""

from __future__ import annotations

import sys
import warnings

import numpy as np

from roadfrf.calibration.drive_fit import calibrate_drive
from roadfrf.errors import InputError
from roadfrf.model.frf import output_frf
from roadfrf.model.hump_shapes import CosineHump, TrapezoidHump
from roadfrf.model.vehicle import HalfCar

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from bench_calibrate_drive import HUMP, ROAD_HUMP, _bound_ratio, hump_drive  # noqa: E402
from bench_cut import HEAVY, LIGHT  # noqa: E402

CUSHION = TrapezoidHump(0.075, 3.0, 1.0)
BUMP = CosineHump(0.05, 0.9)
#: (car's name, car, hump's name, hump, seed, pass speeds in m/s)
CASES = (
    ("light", LIGHT, "paper's hump", HUMP, 5, (6.0, 9.0, 13.0, 17.0)),
    ("light", LIGHT, "paper's hump", HUMP, 9, (5.0, 8.0, 11.0, 14.0)),
    ("light", LIGHT, "road hump", ROAD_HUMP, 7, (6.0, 9.0, 13.0, 17.0)),
    ("light", LIGHT, "bump", BUMP, 14, (6.0, 9.0, 13.0, 17.0)),
    ("paper", HalfCar.paper(), "bump", BUMP, 3, (6.0, 9.0, 13.0, 17.0)),
    ("paper", HalfCar.paper(), "cushion", CUSHION, 8, (8.0, 10.0, 12.0, 14.0)),
    ("paper", HalfCar.paper(), "road hump", ROAD_HUMP, 13, (10.0, 11.0, 12.0, 13.0)),
    ("heavy", HEAVY, "cushion", CUSHION, 4, (6.0, 9.0, 13.0, 17.0)),
    ("heavy", HEAVY, "paper's hump", HUMP, 12, (4.0, 7.0, 10.0, 20.0)),
)
#: Common delays tried for the delay-free FRF error (s).
DELAYS_S = np.linspace(-3e-3, 3e-3, 601)


def _errors(frf, car) -> tuple[float, float]:
    """(relative L2 FRF error over 0.2-30 Hz, the same after the best common delay)."""
    f = np.linspace(0.2, 30.0, 3000)
    exact = output_frf(car.matrices(), f)
    got = frf.response(f)
    norm = np.linalg.norm(exact)
    shifted = got[None] * np.exp(2j * np.pi * DELAYS_S[:, None] * f)[:, None, None, :]
    best = np.linalg.norm((shifted - exact[None]).reshape(DELAYS_S.size, -1), axis=1).min()
    return float(np.linalg.norm(got - exact) / norm), float(best / norm)


def run() -> list[dict]:
    warnings.simplefilter("ignore")  # ill-conditioned trial poles in the modal search
    rows = []
    for car_name, car, hump_name, hump, seed, speeds in CASES:
        label = f"{car_name}, {hump_name}, {'/'.join(f'{v:g}' for v in speeds)} m/s"
        rec = hump_drive(car, seed=seed, hump=hump, speeds=speeds)
        try:
            frf, search = calibrate_drive(rec, wheelbase_m=car.wheelbase_m, hump_shape=hump)
        except InputError as exc:  # refused: the figure is the refusal
            rows.append({"name": f"{label}: refused ({exc})", "value": np.nan, "passed": False})
            continue
        used = sum(r.used for r in search.reports)
        plain, delay_free = _errors(frf, car)
        ratio = _bound_ratio(frf, car, ("body", "rear_axle", "front_axle"))[1]
        rows += [
            {
                "name": f"{label}: FRF error ({used} passes)",
                "value": plain,
                "goal": "<= 0.02",
                "passed": plain <= 0.02,
            },
            {"name": f"{label}:   without its common delay", "value": delay_free},
            {
                "name": f"{label}: band error / Wiener bound",
                "value": ratio,
                "goal": "<= 1.15",
                "passed": ratio <= 1.15,
            },
        ]
    return rows


if __name__ == "__main__":
    from _scenario import table

    print(table(run()))
