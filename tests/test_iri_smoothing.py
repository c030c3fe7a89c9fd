"""ASTM E1926's 250 mm moving average before the quarter car, against the standard's program.

The program of the standard (Sayers 1995, TRR 1501; the ASTM E1926 sample
code) smooths a profile sampled at ``dx`` with a moving average of
``IBASE = MAX(1, NINT(0.25 / DX))`` samples, written as the slope over
``IBASE`` samples, ``(Y(I + IBASE) - Y(I)) / (IBASE DX)``, before each step
of the golden car. ``NINT`` rounds halves away from zero: at 100 mm
``0.25 / 0.1`` is exactly 2.5 in single and double precision, so the
program averages 3 samples there. The reference below is that loop, one
Python step per sample, with the car's matrices from the exponential of
its state space written out in this file.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg
from numpy.testing import assert_allclose

import roadfrf
from roadfrf.assessment.roughness import iri
from roadfrf.model.roads import iso8608_road

K1, K2, C, MU = 653.0, 63.3, 6.0, 0.15
V_M_S = 80.0 / 3.6
A_GOLDEN = np.array(
    [
        [0.0, 1.0, 0.0, 0.0],
        [-K2, -C, K2, C],
        [0.0, 0.0, 0.0, 1.0],
        [K2 / MU, C / MU, -(K1 + K2) / MU, -C / MU],
    ]
)
B_GOLDEN = np.array([0.0, 0.0, 0.0, K1 / MU])

#: IBASE of the program at each spacing (m): NINT(0.25 / DX), written out.
PROGRAM_BASE = {0.025: 10, 0.05: 5, 0.1: 3}


def program_loop(y: np.ndarray, dx: float, ibase: int) -> np.ndarray:
    """The standard's program, literally: slopes over ``ibase`` samples, one step each.

    The car starts as roadfrf's does (ASTM E1926: both masses on the profile,
    moving with the slope of its first 11 m), the slope of the averaged
    profile: the mean of ``ibase`` samples from 11 m on less the mean of the
    first ``ibase``, over 11 m.
    """
    M = np.zeros((5, 5))
    M[:4, :4], M[:4, 4] = A_GOLDEN, B_GOLDEN
    E = scipy.linalg.expm(M * dx / V_M_S)
    ST, PR = E[:4, :4], E[:4, 4]
    i11 = int(round(11.0 / dx))
    s0 = (np.mean(y[i11 : i11 + ibase]) - np.mean(y[:ibase])) / (i11 * dx)
    z = np.array([s0, 0.0, s0, 0.0])
    out = np.empty(y.size - ibase)
    for i in range(y.size - ibase):
        z = ST @ z + PR * (y[i + ibase] - y[i]) / (ibase * dx)
        out[i] = abs(z[0] - z[2])
    return out


def class_b_road(dx: float, length_m: float = 300.0, seed: int = 4):
    """A class B road of waves down to 0.1 m, sampled every ``dx`` (roadfrf's simulator)."""
    road = iso8608_road("B", road_length_m=length_m, n_upper_cycles_m=10.0, seed=seed)
    x = np.arange(0.0, length_m + dx / 2, dx)
    return x, road.evaluate(x)


@pytest.mark.parametrize("dx", sorted(PROGRAM_BASE))
def test_iri_equals_the_standards_program_at_25_50_100_mm(dx):
    # The whole profile's IRI and each 100 m segment's, from the program's
    # loop with its IBASE, equal roadfrf's to round-off (the same linear
    # recursion; measured within 1e-12 relative).
    x, y = class_b_road(dx)
    rs = program_loop(y, dx, PROGRAM_BASE[dx])
    report = iri(x, y, segment_m=100.0, iso_classes=False)
    assert_allclose(report.overall_iri_m_km, 1000.0 * rs.mean(), rtol=1e-10)
    # Step i runs between averaged samples i and i + 1, centred at (i + ibase/2) dx.
    mid = (np.arange(rs.size) + 0.5 * PROGRAM_BASE[dx]) * dx
    segment = np.minimum((mid // 100.0).astype(int), len(report) - 1)
    expected = 1000.0 * np.bincount(segment, rs) / np.bincount(segment)
    assert_allclose(report.iri_m_km, expected, rtol=1e-10)


@pytest.mark.parametrize("dx", sorted(PROGRAM_BASE))
def test_smoothing_off_runs_the_car_over_the_raw_profile(dx):
    # smooth_250mm=False: the program's loop with IBASE = 1. On this road
    # (waves down to 0.1 m) the raw profile rates rougher than the averaged
    # one: the average takes out waves the tyre bridges.
    x, y = class_b_road(dx)
    raw = iri(x, y, iso_classes=False, smooth_250mm=False)
    assert_allclose(raw.overall_iri_m_km, 1000.0 * program_loop(y, dx, 1).mean(), rtol=1e-10)
    assert raw.overall_iri_m_km > iri(x, y, iso_classes=False).overall_iri_m_km


def test_smoothing_only_below_one_sixth_metre():
    # At 0.2 and 0.25 m NINT(0.25 / dx) is 1: no average, so the option changes nothing.
    for dx in (0.2, 0.25):
        x, y = class_b_road(dx)
        on = iri(x, y, iso_classes=False).iri_m_km
        off = iri(x, y, iso_classes=False, smooth_250mm=False).iri_m_km
        assert np.array_equal(on, off)


def test_irregular_profile_takes_the_option_too():
    # Jittered steps around 0.05 m: the box average over 250 mm, or none.
    rng = np.random.default_rng(5)
    x = np.cumsum(rng.uniform(0.04, 0.06, 6000))
    road = iso8608_road("B", road_length_m=400.0, n_upper_cycles_m=10.0, seed=6)
    y = road.evaluate(x)
    on = iri(x, y, iso_classes=False).overall_iri_m_km
    off = iri(x, y, iso_classes=False, smooth_250mm=False).overall_iri_m_km
    uniform = np.arange(x[0], x[-1], 0.05)
    assert off > on
    # the irregular and the uniform rule agree on the same road (measured 0.2 %)
    assert_allclose(on, iri(uniform, road.evaluate(uniform), iso_classes=False).overall_iri_m_km,
                    rtol=0.01)  # fmt: skip


def test_a_profile_object_and_the_report_take_the_option():
    x, y = class_b_road(0.05)
    profile = roadfrf.Profile(x / 10.0, x, y)
    assert_allclose(
        roadfrf.iri(profile, smooth_250mm=False).iri_m_km,
        iri(x, y, smooth_250mm=False).iri_m_km,
        rtol=1e-12,
    )
    assert_allclose(roadfrf.report(profile).iri_m_km, iri(x, y).iri_m_km, rtol=1e-12)


def test_cli_flag(tmp_path):
    x, y = class_b_road(0.05)
    src = tmp_path / "profile.csv"
    np.savetxt(src, np.c_[x / 10.0, x, y], delimiter=",", header="time,distance,elevation",
               comments="")  # fmt: skip
    values = {}
    for flag in ((), ("--no-smooth-250mm",)):
        out = tmp_path / f"iri{len(flag)}.csv"
        done = subprocess.run(
            [sys.executable, "-m", "roadfrf.cli", "iri", str(src), "--out", str(out), *flag],
            capture_output=True,
            text=True,
        )
        assert done.returncode == 0, done.stderr
        values[flag] = np.genfromtxt(out, delimiter=",", names=True)["iri"]
    assert_allclose(values[()], iri(x, y).iri_m_km, rtol=1e-9)
    assert_allclose(values[("--no-smooth-250mm",)], iri(x, y, smooth_250mm=False).iri_m_km,
                    rtol=1e-9)  # fmt: skip
