"""--find-humps through the command line on cars, humps and speeds drawn at random.

Each case draws (seeded) a half car of method.md's form: body mass 800-2000
kg, wheelbase 2.4-3.2 m with the centre of mass at 40-60 % of it, body
bounce 1.0-1.6 Hz on each axle's static load, damping ratios 0.2-0.4, axle
masses 5-12 % of the body's, tyres 150-350 kN/m; every other car has tyre
damping (100-500 N s/m), the others none. The hump is a cosine (1.5-5 cm
high, 0.4-1.0 m long) or a trapezoid road hump (5-8 cm, 3-4 m, ramps
0.6-1.2 m), passed four times at speeds drawn from 4-18 m/s (at least 2 m/s
apart) in the 5-minute drive of :func:`bench_calibrate_drive.hump_drive`.
The drive is written as a CSV file and calibrated by ``roadfrf calibrate
--find-humps``, as a user would. Rows: the FRF error against the exact one
over 0.2-30 Hz (goal <= 0.02), and the band error of the estimate with it on
the paper's scenario drive against the Wiener bound's (goal <= 1.15), with
the same figure for the exact FRF as its baseline (what the estimator
reaches on that car with no calibration error; the ratio column is then
the calibration's own share); a refusal is a row of its own, its message
the figure.
"""

from __future__ import annotations

import contextlib
import io
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

import roadfrf
from roadfrf.cli.main import main
from roadfrf.io.tables import write_recording
from roadfrf.model.frf import model_frf
from roadfrf.model.hump_shapes import CosineHump, TrapezoidHump
from roadfrf.model.vehicle import HalfCar

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from bench_calibrate_drive import _bound_ratio, _frf_error, hump_drive  # noqa: E402

#: Number of cases drawn.
CASES = 8
SEED = 2026


def random_car(rng: np.random.Generator, tyre_damping: bool) -> HalfCar:
    """A half car drawn from the ranges of the module docstring."""
    m1 = rng.uniform(800.0, 2000.0)
    L = rng.uniform(2.4, 3.2)
    e1 = L * rng.uniform(0.4, 0.6)
    e2 = L - e1
    w = 2 * np.pi * rng.uniform(1.0, 1.6, size=2)  # rear, front bounce on their static loads
    loads = m1 * np.array([e2, e1]) / L  # the body mass each axle carries
    k = loads * w**2
    c = 2 * rng.uniform(0.2, 0.4, size=2) * np.sqrt(k * loads)
    ct = rng.uniform(100.0, 500.0, size=2) if tyre_damping else np.zeros(2)
    axles = m1 * rng.uniform(0.05, 0.12, size=2)
    tyres = rng.uniform(150e3, 350e3, size=2)
    return HalfCar(
        body_mass_kg=m1,
        pitch_inertia_kg_m2=m1 * e1 * e2 * rng.uniform(0.8, 1.2),
        rear_axle_mass_kg=axles[0],
        front_axle_mass_kg=axles[1],
        rear_spring_n_m=k[0],
        front_spring_n_m=k[1],
        rear_tyre_n_m=tyres[0],
        front_tyre_n_m=tyres[1],
        rear_damper_n_s_m=c[0],
        front_damper_n_s_m=c[1],
        rear_distance_m=e1,
        front_distance_m=e2,
        rear_tyre_damping_n_s_m=ct[0],
        front_tyre_damping_n_s_m=ct[1],
    )


def random_hump(rng: np.random.Generator):
    """A hump and the options that tell the command line its shape."""
    if rng.uniform() < 0.5:
        h, w = rng.uniform(0.015, 0.05), rng.uniform(0.4, 1.0)
        return CosineHump(h, w), ["--hump-height", f"{h:.4f}", "--hump-length", f"{w:.3f}"]
    h, w, ramp = rng.uniform(0.05, 0.08), rng.uniform(3.0, 4.0), rng.uniform(0.6, 1.2)
    return TrapezoidHump(h, w, ramp), [
        "--hump-shape",
        "trapezoid",
        "--hump-height",
        f"{h:.4f}",
        "--hump-length",
        f"{w:.3f}",
        "--hump-ramp",
        f"{ramp:.3f}",
    ]


def random_speeds(rng: np.random.Generator) -> tuple[float, ...]:
    """Four pass speeds in 4-18 m/s, at least 2 m/s apart, in a random order."""
    while True:
        v = np.round(rng.uniform(4.0, 18.0, size=4), 1)
        if np.min(np.diff(np.sort(v))) >= 2.0:
            return tuple(float(x) for x in v)


def _calibrate(rec, car, options, folder: Path):
    """``roadfrf calibrate --find-humps`` on the drive: the FRF, or the refusal's message."""
    drive, out = folder / "drive.csv", folder / "car.frf"
    write_recording(drive, rec)
    err = io.StringIO()
    argv = ["calibrate", str(drive), "--find-humps", "--wheelbase", f"{car.wheelbase_m:.6f}"]
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        status = main([*argv, *options, "--out", str(out)])
    if status != 0:
        return None, err.getvalue().strip().splitlines()[-1]
    return roadfrf.load_frf(out), None


def run() -> list[dict]:
    warnings.simplefilter("ignore")  # ill-conditioned trial poles in the modal search
    rng = np.random.default_rng(SEED)
    rows = []
    for case in range(CASES):
        car = random_car(rng, tyre_damping=bool(case % 2))
        hump, options = random_hump(rng)
        speeds = random_speeds(rng)
        seed = int(rng.integers(1, 10_000))
        label = (
            f"car {case} ({car.body_mass_kg:.0f} kg{', tyre damping' if case % 2 else ''}; "
            f"{type(hump).__name__[:-4].lower()} {100 * hump.height_m:.1f} cm; "
            f"{'/'.join(f'{v:g}' for v in speeds)} m/s)"
        )
        rec = hump_drive(car, seed=seed, hump=hump, speeds=speeds)
        with tempfile.TemporaryDirectory() as folder:
            frf, refusal = _calibrate(rec, car, options, Path(folder))
        if frf is None:
            rows.append({"name": f"{label}: refused ({refusal})", "value": np.nan, "passed": False})
            continue
        error = _frf_error(frf, car)
        sensors = ("body", "rear_axle", "front_axle")
        ratio = _bound_ratio(frf, car, sensors)[1]
        exact = _bound_ratio(model_frf(car.matrices(), car.wheelbase_m), car, sensors)[1]
        rows += [
            {
                "name": f"{label}: FRF error",
                "value": error,
                "goal": "<= 0.02",
                "passed": error <= 0.02,
            },
            {
                "name": f"{label}: estimate / Wiener bound (baseline: the exact FRF's)",
                "value": ratio,
                "baseline": exact,
                "ratio": ratio / exact,
                "goal": "<= 1.15",
                "passed": ratio <= 1.15,
            },
        ]
    return rows


if __name__ == "__main__":
    from _scenario import table

    print(table(run()))
