"""Tests of roadfrf.assessment.roughness (IRI): published matrices, closed forms."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("hypothesis", reason="property tests need hypothesis (the test extra)")

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from numpy.testing import assert_allclose, assert_array_equal  # noqa: E402

from roadfrf.assessment import golden_car, roughness  # noqa: E402
from roadfrf.assessment.golden_car import rectified_slope, transition_matrices  # noqa: E402
from roadfrf.assessment.roughness import IRIReport, iri, iri_overall, ride_category  # noqa: E402
from roadfrf.errors import InputError  # noqa: E402

DATA = Path(__file__).parent / "data"

# Golden car of Sayers (1995) / ASTM E1926, per unit sprung mass; written out
# here again so the frequency-domain reference does not use the module.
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

# Sayers' published ST and PR for the golden car at 80 km/h, as printed (7
# significant figures) in M. W. Sayers, T. D. Gillespie, W. D. O. Paterson,
# "Guidelines for conducting and calibrating road roughness measurements",
# World Bank Technical Paper 46 (1986), coefficient table (p. 36), and used by
# Sayers (1995, TRR 1501); the same digits are in the comments of
# github.com/michalsorel/iri, iri.m ("Default for dx == 0.25").
ST_025_PUBLISHED = np.array(
    [
        [0.9966071, 1.091514e-2, -2.083274e-3, 3.190145e-4],
        [-0.5563044, 0.9438768, -0.8324718, 5.064701e-2],
        [2.153176e-2, 2.126763e-3, 0.7508714, 8.221888e-3],
        [3.335013, 0.3376467, -39.12762, 0.4347564],
    ]
)
PR_025_PUBLISHED = np.array([5.476107e-3, 1.388776, 0.2275968, 35.79262])
# WTP-46, same table, 0.05 m interval.
ST_005_PUBLISHED = np.array(
    [
        [0.9998452, 2.235208e-3, 1.062545e-4, 1.476399e-5],
        [-0.1352583, 0.9870245, 7.098568e-2, 1.292695e-2],
        [1.030173e-3, 9.842664e-5, 0.9882941, 2.143501e-3],
        [0.8983268, 8.617964e-2, -10.2297, 0.9031446],
    ]
)
PR_005_PUBLISHED = np.array([4.858894e-5, 6.427258e-2, 1.067582e-2, 9.331372])


def load_profile_1() -> tuple[np.ndarray, np.ndarray]:
    """profile_1.txt of github.com/michalsorel/iri (MIT), see tests/data/README.md."""
    data = np.loadtxt(DATA / "profile_1.txt")
    return data[:, 0], data[:, 1]


def sayers_loop(elevation_m, spacing_m, ST, PR) -> np.ndarray:
    """Sayers' (1995) recursion written literally, one Python step per sample (reference only)."""
    y = np.asarray(elevation_m, dtype=float)
    i11 = int(round(11.0 / spacing_m))
    s0 = (y[i11] - y[0]) / (i11 * spacing_m)
    z = np.array([s0, 0.0, s0, 0.0])
    out = np.empty(y.size - 1)
    for i in range(1, y.size):
        z = ST @ z + PR * (y[i] - y[i - 1]) / spacing_m
        out[i - 1] = abs(z[0] - z[2])
    return out


def smooth_road(seed: int, shortest_wavelength_m: float):
    """A smooth random road: ISO 8608 class B slope, wavelengths from 100 m to the given one."""
    rng = np.random.default_rng(seed)
    n = np.geomspace(1 / 100.0, 1 / shortest_wavelength_m, 400)  # cycles/m
    amplitude = np.sqrt(2 * 64e-6 * (n / 0.1) ** -2 * np.gradient(n))
    phase = rng.uniform(0, 2 * np.pi, n.size)
    return lambda x: np.sin(2 * np.pi * n * np.asarray(x)[:, None] + phase) @ amplitude


# --------------------------------------------------------------------------
# the quarter car


@pytest.mark.parametrize(
    "spacing_m, ST_published, PR_published",
    [(0.25, ST_025_PUBLISHED, PR_025_PUBLISHED), (0.05, ST_005_PUBLISHED, PR_005_PUBLISHED)],
)
def test_transition_matrices_reproduce_sayers(spacing_m, ST_published, PR_published):
    # Published to 7 significant figures, so |computed - published| <=
    # 1e-6 + 1e-6 |published|. Measured at 0.25 m: every element within 1e-6
    # absolute except the two printed with only 5 decimals, PR[3] = 35.79262
    # (2.0e-6 off, within its rounding) and ST[3, 2] = -39.12762 (1.5e-5 off,
    # 3.8e-7 relative: 1.5 units of its last digit). The small PR[0] is off
    # by 1e-7 at 0.25 m and 3e-8 at 0.05 m (1.8e-5 and 6e-4 relative), the size
    # of a single-precision cancellation in A^-1 (ST - I) B, presumably how
    # the table was computed.
    ST, PR = transition_matrices(spacing_m)
    assert_allclose(ST, ST_published, rtol=1e-6, atol=1e-6)
    assert_allclose(PR, PR_published, rtol=1e-6, atol=1e-6)
    assert np.max(np.abs(ST - ST_published) / np.abs(ST_published)) < 5e-7


def test_fast_filter_equals_literal_recursion():
    # The lfilter (modal) form must be the same linear recursion as
    # Sayers' loop, to round-off (measured 5e-16 m/m at 0.25 m).
    x, y = load_profile_1()
    for dx in (0.25, 0.05):
        yy = np.interp(np.arange(x[0], x[-1], dx), x, y) if dx != 0.25 else y
        ST, PR = transition_matrices(dx)
        k = golden_car._smoothing_count(dx)
        ys = np.convolve(yy - yy[0], np.full(k, 1.0 / k), mode="valid")
        assert_allclose(rectified_slope(yy, dx), sayers_loop(ys, dx, ST, PR), rtol=0, atol=1e-13)


def test_published_matrices_give_the_same_iri():
    # Sayers' loop with his printed 7-digit ST/PR against our exact
    # exponential: measured 2e-9 relative on profile_1.
    x, y = load_profile_1()
    published = 1000 * sayers_loop(y, 0.25, ST_025_PUBLISHED, PR_025_PUBLISHED).mean()
    assert_allclose(iri_overall(x, y), published, rtol=1e-7)


# --------------------------------------------------------------------------
# closed forms


@pytest.mark.parametrize("spacing_m", [0.01, 0.05, 0.25, 1.0])
def test_flat_and_tilted_profiles_have_zero_iri(spacing_m):
    # A plane (offset + constant slope) moves the car rigidly: Z = s [1, 0, 1, 0]
    # is a fixed point of the recursion, so |Z1 - Z3| = 0 exactly in exact
    # arithmetic; the round-off measured for an 8 % slope is 1e-10 m/km.
    x = 478.0 + np.arange(0.0, 2000.0 + spacing_m / 2, spacing_m)
    assert iri_overall(x, np.full(x.size, 583.0)) == 0.0
    assert_allclose(iri_overall(x, 583.0 + 0.08 * x), 0.0, atol=1e-9)
    assert_allclose(iri(x, 12.0 - 0.05 * x).iri_m_km, 0.0, atol=1e-9)


def relative_slope_frf(wavelength_m) -> complex:
    """Steady-state relative slope (z_s' - z_u') / v per unit profile amplitude.

    Frequency domain, continuous time: X = (j w I - A)^-1 B Y, w = 2 pi v / lambda,
    relative slope = (j w / v)(X_1 - X_3).
    """
    w = 2 * np.pi * V_M_S / wavelength_m
    X = np.linalg.solve(1j * w * np.eye(4) - A_GOLDEN, B_GOLDEN)
    return 1j * w / V_M_S * (X[0] - X[2])


@pytest.mark.parametrize("wavelength_m", [2.0, 2.5, 5.0, 10.0, 12.5, 25.0, 50.0])
def test_sinusoid_matches_frequency_response(wavelength_m):
    # y = a sin(2 pi x / lambda): in steady state the rectified slope is
    # |R sin|, whose mean is (2 / pi) R, with R = a |H(lambda)| D S where
    #   H  the golden car's relative-slope FRF (above, from A and B alone),
    #   D  = sin(pi k dx / lambda) / (k sin(pi dx / lambda)), the k-sample
    #        moving average of a sampled sinusoid (Dirichlet kernel),
    #   S  = sinc(dx / lambda)^2, the fundamental of its linear interpolation.
    # Segments of 50 m hold whole periods; the first 100 m (initial
    # transient, time constant 8.6 m) and the last segment (shortened by the
    # moving average) are left out. Measured agreement: 4e-5 (the mean of
    # a sampled |sin| differs from 2 / pi by that much).
    a_m, dx = 1e-3, 0.05
    x = np.arange(0.0, 1050.0 + dx / 2, dx)
    report = iri(x, a_m * np.sin(2 * np.pi * x / wavelength_m), segment_m=50.0)
    k = 5  # 0.25 m / 0.05 m
    D = np.sin(np.pi * k * dx / wavelength_m) / (k * np.sin(np.pi * dx / wavelength_m))
    S = np.sinc(dx / wavelength_m) ** 2
    expected_m_km = 1000 * (2 / np.pi) * a_m * abs(relative_slope_frf(wavelength_m)) * abs(D) * S
    assert_allclose(report.iri_m_km[2:-1], expected_m_km, rtol=2e-4)


@settings(derandomize=True, max_examples=30, deadline=None)
@given(
    gain=st.floats(0.01, 100.0).flatmap(lambda g: st.sampled_from([g, -g])),
    offset_m=st.floats(-1000.0, 1000.0),
    tilt=st.floats(-0.1, 0.1),
)
def test_iri_scales_with_amplitude_and_ignores_planes(gain, offset_m, tilt):
    # The IRI is linear in the profile before rectification: IRI(g y + a + b x) = |g| IRI(y).
    x, y = load_profile_1()
    base = iri_overall(x, y)
    changed = iri_overall(x, gain * y + offset_m + tilt * x)
    assert_allclose(changed, abs(gain) * base, rtol=1e-6, atol=1e-9)


# --------------------------------------------------------------------------
# the measured profile


def test_profile_1_plausible_and_segments_consistent():
    x, y = load_profile_1()
    report = iri(x, y, segment_m=100.0)
    assert isinstance(report, IRIReport)
    assert np.all(np.isfinite(report.iri_m_km)) and np.all(report.iri_m_km > 0)
    # A paved road measured by a profiler: IRI of 1 to 10 m/km; 3.335 m/km measured.
    assert 1.0 < report.overall_iri_m_km < 10.0
    assert_allclose(report.overall_iri_m_km, iri_overall(x, y), rtol=1e-12)
    weighted = np.sum(report.iri_m_km * report.length_m) / np.sum(report.length_m)
    assert_allclose(weighted, report.overall_iri_m_km, rtol=1e-9)
    # 544 m in 100 m segments: the 44 m remainder (< 50 m) joins the last one.
    assert_allclose(report.start_m, [478, 578, 678, 778, 878], atol=1e-9)
    assert_allclose(report.end_m, [578, 678, 778, 878, 1022], atol=1e-9)
    assert report.spacing_m == pytest.approx(0.25) and not report.resampled


# IRI of profile_1 in 20 m segments from the reference implementation of
# Sroubek, Sorel & Zak (2021), github.com/michalsorel/iri, python/iri.py,
# method 2 (their semi-analytical solution of the quarter-car ODE for a
# profile linear between samples, independent of ST/PR), segments from the
# first sample, box filter on (not applied at 0.25 m). The repository
# publishes no IRI values for this profile: these were obtained for this test
# by running that code's algorithm (its fM and fintM functions, initial
# state, segment loop and sums, transcribed) on profile_1.txt; its Sayers
# method 0 gives the same values to 5e-9.
REFERENCE_START_M = np.arange(578.0, 998.0, 20.0)
REFERENCE_IRI_M_KM = np.array(
    [
        2.186240837,
        2.7089439155,
        1.9189497193,
        2.3719408338,
        3.0244839051,
        4.6792363394,
        3.0150990266,
        2.122417987,
        3.2287895098,
        4.7300094189,
        4.0968850683,
        4.268679199,
        3.2649152476,
        3.2820226148,
        5.5151823539,
        2.9497818044,
        2.3993287496,
        1.7872500003,
        3.761264957,
        2.641829475,
        5.2606303348,
    ]
)


def test_profile_1_matches_reference_implementation():
    # Segments before 578 m are left out: the reference initialises with the
    # slope over 0.5 s (11.1 m) rather than 11 m, which changes the first
    # 100 m by up to 5e-5 relative. From 578 m on the agreement measured is
    # 3e-9, within rtol 1e-8. Their last segment (998-1018 m) drops the 4 m
    # remainder, which ours merges, so it is not compared.
    x, y = load_profile_1()
    report = iri(x, y, segment_m=20.0)
    compare = (report.start_m >= 578.0 - 1e-9) & (report.start_m < 998.0 - 1e-9)
    assert_allclose(report.start_m[compare], REFERENCE_START_M, atol=1e-9)
    assert_allclose(report.iri_m_km[compare], REFERENCE_IRI_M_KM, rtol=1e-8)


# --------------------------------------------------------------------------
# sampling


def test_spacing_independence():
    # A smooth road (wavelengths 1-100 m) sampled at 0.05, 0.1 and 0.25 m.
    # Measured against the 0.05 m value: -0.98 % at 0.1 m and -1.65 % at
    # 0.25 m (seeds 2-3: -1.02 %, -1.07 % and -1.80 %, -1.76 %). The moving
    # average is 0.25 m, 0.3 m (NINT(2.5) = 3 samples, the standard
    # program's rule) and none (the 0.25 m step itself), and at 0.25 m the
    # linear interpolation between samples damps the 1-2 m waves, so the car
    # sees the short waves a little differently. Tolerances: 1 % and 2 %
    # for seed 1.
    road = smooth_road(1, 1.0)
    value = {}
    for dx in (0.05, 0.1, 0.25):
        x = np.arange(0.0, 500.0 + dx / 2, dx)
        value[dx] = iri_overall(x, road(x))
    assert_allclose(value[0.1], value[0.05], rtol=0.01)
    assert_allclose(value[0.25], value[0.05], rtol=0.02)


def test_irregular_spacing_is_integrated_not_resampled():
    # Exact integration through the actual steps (tests/test_iri_exact.py
    # holds the reference); here: nothing resampled, the median step reported,
    # and the same road sampled uniformly within 0.5 % per segment.
    road = smooth_road(1, 1.0)
    rng = np.random.default_rng(3)
    x = np.arange(0.0, 500.0 + 0.025, 0.05)
    xj = x + rng.uniform(-0.015, 0.015, x.size)
    xj[0], xj[-1] = 0.0, 500.0
    irregular = iri(xj, road(xj))
    assert not irregular.resampled
    assert irregular.spacing_m == pytest.approx(np.median(np.diff(xj)), rel=1e-12)
    assert_allclose(irregular.iri_m_km, iri(x, road(x)).iri_m_km, rtol=5e-3)


def test_sparse_irregular_profile_is_not_resampled():
    rng = np.random.default_rng(5)
    x = np.concatenate([[0.0], np.sort(rng.uniform(0.0, 200.0, 300)), [200.0]])
    y = 1e-3 * np.sin(2 * np.pi * x / 7.0)
    report = iri(x, y)
    assert not report.resampled
    # Some of these random steps exceed 2 m: gaps, reported without IRI.
    has_data = np.isfinite(report.iri_m_km)
    assert has_data.any() and np.all(report.iri_m_km[has_data] > 0)


def test_reversed_record_equals_sorted():
    x, y = load_profile_1()
    forward = iri(x, y)
    backward = iri(x[::-1], y[::-1])
    for name in ("start_m", "end_m", "iri_m_km", "gd_n0_m3"):
        assert_array_equal(getattr(backward, name), getattr(forward, name))
    assert backward.overall_iri_m_km == forward.overall_iri_m_km
    assert backward.iso_class == forward.iso_class


# --------------------------------------------------------------------------
# segments, report and categories


def test_last_partial_segment_rule():
    x, y = load_profile_1()  # 544 m
    # 80 m: 6 whole segments and 64 m left (>= 40 m): kept on its own.
    r80 = iri(x, y, segment_m=80.0)
    assert len(r80) == 7
    assert_allclose(r80.end_m[-2:], [958.0, 1022.0], atol=1e-9)
    # Longer than the profile: one segment, equal to the overall IRI.
    r1000 = iri(x, y, segment_m=1000.0)
    assert len(r1000) == 1
    assert_allclose(r1000.iri_m_km[0], r1000.overall_iri_m_km, rtol=1e-12)


def test_segments_are_reported_on_the_nominal_grid():
    # At 0.05 m the 5-sample moving average starts 0.1 m in and ends 0.1 m
    # early; the report still gives the nominal segments, and their
    # length-weighted mean is the overall IRI up to those 0.1 m ends.
    road = smooth_road(2, 1.0)
    x = np.arange(0.0, 300.0 + 0.025, 0.05)
    report = iri(x, road(x), segment_m=100.0)
    assert_allclose(report.start_m, [0.0, 100.0, 200.0], atol=1e-9)
    assert_allclose(report.end_m, [100.0, 200.0, 300.0], atol=1e-9)
    weighted = np.sum(report.iri_m_km * report.length_m) / np.sum(report.length_m)
    assert_allclose(weighted, report.overall_iri_m_km, rtol=2e-3)


def test_rows_and_immutability():
    x, y = load_profile_1()
    report = iri(x, y)
    rows = report.rows()
    assert len(rows) == len(report) == 5
    keys = {"start_m", "end_m", "iri_m_km", "iso_class", "gd_n0_m3", "ride_category"}
    assert set(rows[0]) == keys
    assert rows[1]["iri_m_km"] == report.iri_m_km[1]
    with pytest.raises(ValueError):
        report.iri_m_km[0] = 0.0
    with pytest.raises(AttributeError):
        report.overall_iri_m_km = 0.0


def test_to_pandas_has_the_iri_csv_columns(tmp_path):
    # pandas is in the test extra; the package itself imports it only here.
    import pandas as pd

    from roadfrf.io.tables import write_iri

    x, y = load_profile_1()
    report = iri(x, y)
    frame = report.to_pandas()
    write_iri(tmp_path / "iri.csv", report)
    from_csv = pd.read_csv(tmp_path / "iri.csv")  # the IRI CSV, read with pandas' defaults
    assert list(frame.columns) == list(from_csv.columns)
    assert list(frame.columns[:3]) == ["start", "end", "iri"]  # method.md section 9
    for name in ("start", "end", "iri"):  # written with 10 significant digits
        assert_allclose(frame[name], from_csv[name], rtol=1e-9)
    assert_allclose(frame["gd_n0"], from_csv["gd_n0"], rtol=5e-6)  # written with 6
    assert_array_equal(frame["iri"], report.iri_m_km)
    assert tuple(frame["iso8608_class"]) == report.iso_class
    assert tuple(frame["ride"]) == report.ride_category
    assert frame.attrs["overall_iri_m_km"] == report.overall_iri_m_km
    assert frame.attrs["segment_m"] == 100.0 and frame.attrs["resampled"] is False
    frame.loc[0, "iri"] = 0.0  # the frame is the caller's copy: the report stays as it was
    assert report.iri_m_km[0] != 0.0


def test_plot_draws_segments_and_overall():
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    x, y = load_profile_1()
    report = iri(x, y, segment_m=80.0)
    ax = report.plot()
    steps = next(p for p in ax.patches if hasattr(p, "get_data")).get_data()  # behind: categories
    assert_array_equal(steps.values, report.iri_m_km)
    assert_array_equal(steps.edges, np.append(report.start_m, report.end_m[-1]))
    assert_allclose(ax.lines[0].get_ydata(), report.overall_iri_m_km)
    assert ax.get_ylabel() == "IRI (m/km)"
    given = Figure().add_subplot()
    assert report.plot(ax=given) is given


def test_the_package_iri_rates_arrays_as_the_module_does_and_any_profile():
    # ``roadfrf.iri`` (roadfrf.assessment.report.iri) gives for arrays exactly what
    # roadfrf.assessment.roughness.iri gives, and takes a whole Profile as well.
    import roadfrf
    from roadfrf.assessment import report as report_module

    assert roadfrf.iri is report_module.iri and roadfrf.IRIReport is IRIReport
    assert roughness.__name__ == "roadfrf.assessment.roughness" and roughness.iri is iri
    x = np.arange(0.0, 230.0, 0.25)
    z = 0.003 * np.sin(2 * np.pi * x / 13.0) + 0.001 * np.sin(2 * np.pi * x / 2.1)
    a, b = roadfrf.iri(x, z, segment_m=50.0), iri(x, z, segment_m=50.0)
    assert_array_equal(a.iri_m_km, b.iri_m_km)
    assert a.iso_class == b.iso_class and a.overall_iri_m_km == b.overall_iri_m_km
    profile = roadfrf.Profile(x / 10.0, x, z)
    assert_array_equal(roadfrf.iri(profile, segment_m=50.0).iri_m_km, b.iri_m_km)


def test_core_imports_and_computes_without_pandas_or_matplotlib():
    # Neither is a dependency of the core: blocked, the package still imports and reports.
    code = (
        "import sys\n"
        "sys.modules['pandas'] = None\n"
        "sys.modules['matplotlib'] = None\n"
        "import numpy as np, roadfrf\n"
        "x = np.arange(0.0, 200.0, 0.25)\n"
        "report = roadfrf.iri(x, 1e-3 * np.sin(2 * np.pi * x / 7.0))\n"
        "assert len(report) == 2 and report.rows()\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)


def test_ride_category_fhwa_bands():
    # 23 CFR 490.313: good < 95 in/mi, fair 95-170 in/mi, poor > 170 in/mi;
    # 1 in/mi = 0.0254 m / 1.609344 km = 0.015783 m/km.
    in_mi = 0.0254 / 1.609344
    values = [0.5, 94.9 * in_mi, 95.0 * in_mi, 170.0 * in_mi, 170.1 * in_mi, 8.0]
    assert ride_category(values) == ("good", "good", "fair", "fair", "poor", "poor")
    x, y = load_profile_1()
    report = iri(x, y)
    assert report.ride_category == ride_category(report.iri_m_km)


def test_iso_class_column_uses_roads():
    from roadfrf.assessment.roughness import ISO_BAND_CYCLES_M
    from roadfrf.model.roads import iso8608_class, profile_psd

    assert ISO_BAND_CYCLES_M == pytest.approx((1 / 50.0, 1 / 0.7))  # the waves an estimate holds
    x, y = load_profile_1()
    report = iri(x, y, iso_class_from="psd")  # the class fitted to the profile's PSD
    assert report.columns()["iso8608_from"] == ["psd"] * len(report)
    for i in range(len(report)):
        inside = (x >= report.start_m[i] - 1e-9) & (x <= report.end_m[i] + 1e-9)
        n_cycles_m, psd_m3 = profile_psd(x[inside], y[inside])
        letter, gd_n0 = iso8608_class(n_cycles_m, psd_m3, band_cycles_m=ISO_BAND_CYCLES_M)
        assert report.iso_class[i] == letter
        assert_allclose(report.gd_n0_m3[i], gd_n0, rtol=1e-12)
    assert set(report.iso_class) <= set("ABCDEFGH")


def test_iso_class_of_a_class_c_road():
    # A road built with the ISO 8608 class C mean, Gd(n0) = 256e-6 m^3 and
    # Gd(n) ~ n^-2, over the whole band the classifier fits (0.011 cycles/m
    # to the 2 cycles/m Nyquist limit of 0.25 m sampling): every 200 m segment
    # is class C (Gd(n0) measured within 0.80-0.98 of the mean; class bounds
    # are a factor of 2 either side).
    rng = np.random.default_rng(0)
    n = np.linspace(0.011, 2.0, 2000)
    amplitude = np.sqrt(2 * 256e-6 * (n / 0.1) ** -2 * (n[1] - n[0]))
    phase = rng.uniform(0, 2 * np.pi, n.size)
    x = np.arange(0.0, 1000.0 + 0.125, 0.25)
    y = np.cos(2 * np.pi * n * x[:, None] + phase) @ amplitude
    report = iri(x, y, segment_m=200.0)
    assert report.iso_class == ("C",) * 5
    assert np.all((report.gd_n0_m3 > 128e-6) & (report.gd_n0_m3 < 512e-6))


# --------------------------------------------------------------------------
# bad input


def one_sentence(message: str) -> bool:
    return "\n" not in message and message.endswith(".") and "required" in message


X80 = np.arange(0.0, 20.0, 0.25)  # 80 samples, 19.75 m


def replaced(values, index, value):
    out = np.array(values, dtype=float)
    out[index] = value
    return out


@pytest.mark.parametrize(
    "distance, elevation, kwargs",
    [
        (X80, replaced(np.zeros(80), 40, np.nan), {}),  # NaN elevation
        (replaced(X80, 40, np.nan), np.zeros(80), {}),  # NaN distance
        (X80[:20], np.zeros(20), {}),  # 4.75 m < 5 m
        (X80, np.zeros(80), {"last_segment": "split"}),
        (replaced(X80, 40, 9.75), np.zeros(80), {}),  # repeated distance
        (replaced(X80, 40, 5.0), np.zeros(80), {}),  # unsorted distance
        (X80, np.zeros(79), {}),  # mismatched lengths
        (X80, np.zeros(80), {"segment_m": 0.0}),
        (X80, np.zeros(80), {"segment_m": -5.0}),
        (X80, np.zeros(80), {"segment_m": np.nan}),
        (X80, np.zeros(80), {"segment_m": 0.1}),  # shorter than a step
        (np.zeros((2, 80)), np.zeros((2, 80)), {}),  # not one-dimensional
        (np.array([0.0]), np.array([0.0]), {}),  # one sample
    ],
)
def test_bad_input_raises_input_error(distance, elevation, kwargs):
    with pytest.raises(InputError) as info:
        iri(distance, elevation, **kwargs)
    assert one_sentence(str(info.value)), str(info.value)


def test_bad_input_lower_level():
    with pytest.raises(InputError):
        rectified_slope(np.zeros(20), 0.25)  # 4.75 m
    with pytest.raises(InputError):
        rectified_slope(np.zeros(100), 0.0)
    with pytest.raises(InputError):
        rectified_slope(np.r_[np.zeros(99), np.inf], 0.25)
    with pytest.raises(InputError):
        transition_matrices(-0.25)
    with pytest.raises(InputError):
        iri_overall(np.arange(5.0), np.zeros(5))  # 4 m
