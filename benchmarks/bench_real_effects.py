"""What a real car adds, on simulated drives with the truth known: cuts and another car's FRF.

Each case is a car (the paper's, or one drawn from a class of
:mod:`roadfrf.calibration.car_classes`) on an ISO 8608 road of class A, B
or C, driven for :data:`DRIVE_S` at a speed that varies (two sines), its
body channel alone at 100 Hz (a phone) with what a real car adds
(:func:`roadfrf.simulation.car_noise.car_noise`: engine vibration at a
frequency following the speed, three harmonics, and broadband vibration
whose level changes from stretch to stretch by up to ten times). The
exact FRF is the car's own.

- **Cuts**: the drive is estimated whole and in :data:`CUTS` cuts of 1 to
  5 min starting anywhere (seeded); on every 100 m segment lying more than
  :data:`END_MARGIN_S` from a cut's ends the IRI of the cut's profile is
  compared with the whole drive's (the same samples, the same IRI
  routine), the cuts keeping the drive's clock and, in a second row,
  starting theirs at 0. Goal: the largest relative difference within 2 %; the
  baseline is the same drive with white noise of one level, the car's
  noise's RMS (the figure a simulation without these effects gives).
- **Another car's FRF**: the whole drive estimated with the next case's
  car's FRF; where its IRI differs from the own FRF's by more than 10 %
  the estimate must warn that the FRF does not fit the drive. Goal: every
  such case warned.
"""

from __future__ import annotations

import dataclasses
import sys

import numpy as np

from roadfrf.assessment.roughness import iri_overall
from roadfrf.calibration.car_classes import draw_car
from roadfrf.estimation.pipeline import estimate
from roadfrf.estimation.stretches import sub_recording
from roadfrf.model.frf import model_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import HalfCar
from roadfrf.records import Recording
from roadfrf.simulation.car_noise import car_noise
from roadfrf.simulation.drives import simulate_road_drive

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _scenario import table  # noqa: E402

FS_HZ = 100.0
DRIVE_S = 420.0
#: Cuts per drive, and their shortest and longest lengths (s).
CUTS = 2
CUT_S = (60.0, 300.0)
#: Segments this close to a cut's end (s) are not compared.
END_MARGIN_S = 10.0
SEGMENT_M = 100.0
#: name: (car, road class, mean speed m/s, seed)
CASES = {
    "paper car, A": (HalfCar.paper(), "A", 12.0, 1),
    "hatchback, B": (draw_car("hatchback", 2.6, np.random.default_rng(5)), "B", 10.0, 2),
    "van, C": (draw_car("van", 3.2, np.random.default_rng(6)), "C", 8.0, 3),
}
#: Relative IRI change by another car's FRF beyond which a warning is due.
FRF_CHANGE = 0.10
CUT_GOAL = 0.02


def _speed(mean_m_s):
    def speed(t):
        return mean_m_s * (1 + 0.25 * np.sin(2 * np.pi * t / 70.0) + 0.1 * np.sin(t / 11.0))

    return speed


def drive(car, road_class, mean_m_s, seed, *, real=True):
    """The body channel of a drive at 100 Hz with the car's own noise (or white noise)."""
    speed = _speed(mean_m_s)
    length = 1.5 * mean_m_s * DRIVE_S + 2 * car.wheelbase_m + 50.0
    road = iso8608_road(road_class, road_length_m=length, seed=seed)
    x = np.arange(0.0, length, 0.05)
    z = road.evaluate(x) * np.clip(x / 20.0, 0.0, 1.0)  # eased in over 20 m from level

    def _road(s):
        return np.interp(s, x, z - z[0], left=0.0)

    rec, clean, _ = simulate_road_drive(
        car,
        _road,
        speed,
        duration_s=DRIVE_S,
        fs_hz=FS_HZ,
        noise=0.0,
        seed=seed + 100,
        sensors=("body",),
    )
    added = car_noise(rec.time_s, rec.speed_m_s, seed=seed + 200)
    if not real:  # white, of one level: the added noise's RMS
        added = np.std(added) * np.random.default_rng(seed + 300).standard_normal(added.size)
    body = clean.channels["body"] + added
    return Recording(rec.time_s, {"body": body}, rec.speed_m_s, source="simulated drive")


def _segment_iri(profile, x0_m, lo_m, hi_m):
    """IRI (m/km) of each whole 100 m segment of the absolute grid in [lo, hi]."""
    x = profile.distance_m + x0_m
    first = np.ceil(lo_m / SEGMENT_M) * SEGMENT_M
    out = {}
    for a in np.arange(first, hi_m - SEGMENT_M + 1e-9, SEGMENT_M):  # segments of the grid
        k = (x >= a) & (x < a + SEGMENT_M)
        out[float(a)] = iri_overall(x[k], profile.elevation_m[k])
    return out


def cut_spread(rec, frf, seed, *, rezero=False, whole=None):
    """Largest relative IRI difference between the whole drive and its cuts, per segment.

    ``rezero``: each cut's clock starts at 0 (a file cut by a tool that
    renumbers its times), else it keeps the drive's.
    """
    whole = estimate(rec, frf) if whole is None else whole
    x = whole.distance_m
    rng = np.random.default_rng(seed)
    worst, compared = 0.0, 0
    for _ in range(CUTS):  # seeded cuts anywhere
        length = rng.uniform(*CUT_S)
        start = rng.uniform(0.0, DRIVE_S - length)
        k = slice(int(start * FS_HZ), int((start + length) * FS_HZ))
        piece = sub_recording(rec, k)
        if rezero:
            piece = dataclasses.replace(piece, time_s=piece.time_s - piece.time_s[0])
        cut = estimate(piece, frf)
        i0, i1 = k.start, k.stop - 1
        lo = x[i0 + int(END_MARGIN_S * FS_HZ)]
        hi = x[i1 - int(END_MARGIN_S * FS_HZ)]
        ours = _segment_iri(cut, x[i0], lo, hi)
        theirs = _segment_iri(whole, 0.0, lo, hi)
        for a, value in ours.items():
            worst = max(worst, abs(value / theirs[a] - 1.0))
            compared += 1
    return worst, compared


def _fit_warning(profile) -> bool:
    return any("does not fit" in w for w in profile.diagnostics.warnings)


def run() -> list[dict]:
    rows = []
    names = list(CASES)
    for i, name in enumerate(names):  # loop over cases
        car, road_class, mean_m_s, seed = CASES[name]
        frf = model_frf(car.matrices(), car.wheelbase_m)
        real = drive(car, road_class, mean_m_s, seed)
        white = drive(car, road_class, mean_m_s, seed, real=False)
        own = estimate(real, frf)
        base, _ = cut_spread(white, frf, seed)
        for rezero in (False, True):  # the cuts keep the drive's clock, or start theirs at 0
            ours, count = cut_spread(real, frf, seed, rezero=rezero, whole=own)
            rows.append(
                {
                    "name": f"{name}: cuts vs whole, worst of {count} segments"
                    + (", clocks from 0" if rezero else ""),
                    "value": 100 * ours,
                    "unit": "%",
                    "baseline": 100 * base,
                    "ratio": ours / base if base > 0 else float("nan"),
                    "goal": f"<= {100 * CUT_GOAL:g} %",
                    "passed": ours <= CUT_GOAL,
                }
            )
        other_car = CASES[names[(i + 1) % len(names)]][0]
        other = model_frf(other_car.matrices(), other_car.wheelbase_m)
        theirs = estimate(real, other)
        change = iri_overall(theirs.distance_m, theirs.elevation_m) / iri_overall(
            own.distance_m, own.elevation_m
        )
        warned = _fit_warning(theirs)
        rows.append(
            {
                "name": f"{name}: another car's FRF, IRI change"
                + (" (warned)" if warned else " (not warned)"),
                "value": 100 * (change - 1.0),
                "unit": "%",
                "baseline": 100 * FRF_CHANGE,
                "ratio": abs(change - 1.0) / FRF_CHANGE,
                "goal": "warned if > 10 %",
                "passed": warned or abs(change - 1.0) <= FRF_CHANGE,
            }
        )
        rows.append(
            {
                "name": f"{name}: own FRF, no misfit warning",
                "value": float(_fit_warning(own)),
                "unit": "",
                "baseline": 0.0,
                "ratio": float("nan"),
                "goal": "0",
                "passed": not _fit_warning(own),
            }
        )
    return rows


if __name__ == "__main__":
    print(table(run()))
