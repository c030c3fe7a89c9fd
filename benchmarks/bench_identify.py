"""FRF identification: every method on every hump case of the paper's Table 3.

For each method (direct, shape, modal, halfcar = the default) and case:

- the FRF error against the exact FRF, relative L2 over 0.2-30 Hz of all
  entries (goal for the default: within 2 % in every case);
- the road error it leads to on the paper's scenario (class A, 1600 m at
  10 m/s, 5 % noise, sensor case A, the default estimator), as the paper
  measures it (whole record), and its ratio to the exact FRF's error in the
  same run (goal for the default: within 1.10).

The paper's own methods (direct, shape) do not explain their tests within
the noise in every case, and the verdict refuses such an FRF; here each is
taken with ``force`` so that its figures can still be compared, and the
row says when it was refused.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from roadfrf.calibration.dispatch import calibrate
from roadfrf.estimation.pipeline import estimate
from roadfrf.model.frf import model_frf, output_frf
from roadfrf.model.vehicle import HalfCar

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _scenario import CASES, HUMP_H_M, HUMP_L_M, drive, errors, humps, table  # noqa: E402

METHODS = ("direct", "shape", "modal", "halfcar")


def run() -> list[dict]:
    car = HalfCar.paper()
    tests = humps(car)
    rec, truth, _, _ = drive(car)
    f = np.linspace(0.2, 30.0, 3000)
    exact_H = output_frf(car.matrices(), f)
    exact_err = errors(
        estimate(rec, model_frf(car.matrices(), car.wheelbase_m)).elevation_m, truth, 10.0
    )
    rows = [
        {
            "name": "road error, exact FRF (sensor case A)",
            "value": exact_err[0],
            "unit": "",
            "baseline": None,
            "ratio": None,
            "goal": "",
            "passed": None,
        }
    ]
    for method in METHODS:
        for case, speeds in CASES.items():
            start = time.perf_counter()
            frf = calibrate(
                [tests[v] for v in speeds],
                wheelbase_m=car.wheelbase_m,
                hump_height_m=HUMP_H_M,
                hump_length_m=HUMP_L_M,
                method=method,
                force=True,
            )
            seconds = time.perf_counter() - start
            refused = "" if frf.info.verdict["accepted"] else ", refused by the verdict"
            H = frf.response(f)
            frf_err = float(np.linalg.norm(H - exact_H) / np.linalg.norm(exact_H))
            road = errors(estimate(rec, frf, force=True).elevation_m, truth, 10.0)
            default = method == "halfcar"
            rows.append(
                {
                    "name": f"{method} {case}: FRF error 0.2-30 Hz "
                    f"({frf.method}, {seconds:.1f} s{refused})",
                    "value": frf_err,
                    "unit": "",
                    "baseline": None,
                    "ratio": None,
                    "goal": "<= 0.02, accepted" if default else "",
                    "passed": frf_err <= 0.02 and not refused if default else None,
                }
            )
            ratio = road[0] / exact_err[0]
            rows.append(
                {
                    "name": f"{method} {case}: road error A / exact FRF's",
                    "value": road[0],
                    "unit": "",
                    "baseline": exact_err[0],
                    "ratio": ratio,
                    "goal": "<= 1.10" if default else "",
                    "passed": ratio <= 1.10 if default else None,
                }
            )
    return rows


if __name__ == "__main__":
    print(table(run()))
