"""The --find-humps figures of bench_calibrate_drive alone, with the FRF error per band.

For the paper's car and the heavier one (tyre damping, e1 != e2): the
5-minute drive over a class A road passing the paper's hump four times
(bench_calibrate_drive.hump_drive), and the same drive on a level road
(the hump alone, to tell the background road's share of the error from the
method's). Each row: the FRF error against the exact one over 0.2-30 Hz
(goal <= 0.02) and, for the drive over the road, its band error on the
scenario drive against the Wiener bound (goal <= 1.15); the FRF error per
band (0.2-1, 1-2, 2-5, 5-12, 12-30 Hz) and the time of each calibration.
About half the full benchmark's time.
"""

from __future__ import annotations

import sys
import time
import warnings

import numpy as np

from roadfrf.calibration.drive_fit import calibrate_drive
from roadfrf.model.frf import output_frf
from roadfrf.model.vehicle import HalfCar

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from bench_calibrate_drive import HUMP, _bound_ratio, hump_drive  # noqa: E402
from bench_cut import HEAVY  # noqa: E402

#: Bands of the error breakdown (Hz).
BANDS_HZ = ((0.2, 1.0), (1.0, 2.0), (2.0, 5.0), (5.0, 12.0), (12.0, 30.0))


def _band_errors(frf, car) -> tuple[float, list[float]]:
    """Relative L2 error of all FRF entries over 0.2-30 Hz, and per band of :data:`BANDS_HZ`."""
    f = np.linspace(0.2, 30.0, 3000)
    exact = output_frf(car.matrices(), f)
    diff = frf.response(f) - exact
    per = [
        float(np.linalg.norm(diff[..., m]) / np.linalg.norm(exact[..., m]))
        for m in ((f >= lo) & (f < hi) for lo, hi in BANDS_HZ)
    ]
    return float(np.linalg.norm(diff) / np.linalg.norm(exact)), per


def run() -> list[dict]:
    warnings.simplefilter("ignore")  # ill-conditioned trial poles in the modal search
    rows = []
    for name, car in (("paper car", HalfCar.paper()), ("heavy car", HEAVY)):
        for road, level in (("class A road", False), ("level road", True)):
            rec = hump_drive(car, background=0.0 if level else 1.0)
            start = time.perf_counter()
            frf, search = calibrate_drive(
                rec, wheelbase_m=car.wheelbase_m, hump_shape=HUMP, force=True
            )
            seconds = time.perf_counter() - start
            used = sum(r.used for r in search.reports)
            total, per = _band_errors(frf, car)
            label = f"{name}, {road}"
            rows.append(
                {
                    "name": f"{label}: --find-humps time ({used} passes)",
                    "value": seconds,
                    "unit": "s",
                }
            )
            rows.append(
                {
                    "name": f"{label}: FRF error 0.2-30 Hz",
                    "value": total,
                    "goal": "<= 0.02",
                    "passed": total <= 0.02,
                }
            )
            rows += [
                {"name": f"{label}:   of which {lo:g}-{hi:g} Hz", "value": e}
                for (lo, hi), e in zip(BANDS_HZ, per, strict=True)
            ]
            if not level:
                got, ratio = _bound_ratio(frf, car, ("body", "rear_axle", "front_axle"))
                rows.append(
                    {
                        "name": f"{label}: band error / Wiener bound",
                        "value": got,
                        "baseline": got / ratio,
                        "ratio": ratio,
                        "goal": "<= 1.15",
                        "passed": ratio <= 1.15,
                    }
                )
    return rows


if __name__ == "__main__":
    from _scenario import table

    print(table(run()))
