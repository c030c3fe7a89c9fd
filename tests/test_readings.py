"""The readings experiment (roadfrf.study.readings, roadfrf reproduce --readings)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.signal

from roadfrf.calibration.paper_fit import direct_frf, shape_basis, shape_update
from roadfrf.calibration.passes import hump_data
from roadfrf.cli.main import main
from roadfrf.errors import InputError
from roadfrf.model.frf import hermite_basis
from roadfrf.simulation.recordings import simulate_hump
from roadfrf.study import PAPER_EPS, READINGS, Reading, Scenario, reproduce_readings, run_study
from roadfrf.study import readings as R
from roadfrf.study.readings_records import (
    _window,
    hump_spectra,
    noise_levels,
    noisy_drive,
    noisy_humps,
    unit_noise,
)
from roadfrf.study.readings_run import error_forms, run_readings
from roadfrf.study.scenario import hump_tests, offline_drive

# The paper's scenario with its smallest hump case (two speeds) and no online drive.
SMALL = Scenario(
    hump_cases=(("Case 5", (15.0, 11.0)),),
    reference_case="Case 5",
    online_length_m=None,
    methods=("direct", "shape", "modal"),
)
BASE = Reading("roadfrf")
GEOMETRY = dict(wheelbase_m=3.2, hump_height_m=0.02, hump_length_m=0.5)

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("readings")


@pytest.fixture(scope="module")
def humps():
    """The small scenario's hump tests under the study's reading."""
    return noisy_humps(SMALL, BASE)


# --------------------------------------------------------------------------
# The study's reading is the study


def test_study_reading_reproduces_the_study_records(humps):
    study = hump_tests(SMALL)
    for v, (rec, _) in humps.items():
        for s in rec.sensors:
            np.testing.assert_array_equal(rec.channels[s], study[v].channels[s])
    rec, truth, _ = noisy_drive(SMALL, BASE)
    drive = offline_drive(SMALL)
    for s in rec.sensors:
        np.testing.assert_array_equal(rec.channels[s], drive.recording.channels[s])
    np.testing.assert_array_equal(truth.elevation_m, drive.truth.elevation_m)


def test_study_reading_takes_the_study_spectra(humps):
    recs = [humps[v][0] for v in (15.0, 11.0)]
    data = hump_spectra(recs, SMALL, BASE)
    ref = hump_data(recs, **GEOMETRY)
    np.testing.assert_array_equal(data.Y, ref.Y)
    np.testing.assert_array_equal(data.R, ref.R)
    # any other FFT length: the same accelerations' spectra, zero-padded
    padded = hump_spectra(recs, SMALL, Reading("x", n_fft="padded"))
    step = padded.n_fft // ref.n_fft
    if padded.n_fft == step * ref.n_fft:
        np.testing.assert_allclose(padded.Y[..., ::step], ref.Y, rtol=1e-9, atol=1e-9)


def test_study_reading_gives_the_study_tables():
    # Same records, FRFs, estimator and Eq. 33: the study's own numbers, to the last bit.
    readings = run_readings(SMALL, [BASE], progress=False)["roadfrf"]
    study = run_study(SMALL, progress=False)
    for method in ("direct", "shape"):
        for s, eps in study.eps[method]["Case 5"].items():
            assert readings[method]["Case 5"][s]["record"] == eps
            assert readings[method]["Case 5"][s]["band"] == study.eps_band[method]["Case 5"][s]
    for s, eps in study.eps["exact"].items():
        assert readings["exact"][s]["record"] == eps


# --------------------------------------------------------------------------
# Each reading changes what it claims


def test_noise_definitions_change_the_noise_std():
    levels = {ref: noisy_humps(SMALL, Reading("x", hump_noise=ref)) for ref in R.NOISE_REFERENCES}
    for v in (15.0, 11.0):
        record, passed, peak = (levels[ref][v][1] for ref in R.NOISE_REFERENCES)
        # pass RMS > whole-record std (the record is mostly settling); peak above both
        assert np.all(passed > 1.5 * record) and np.all(peak > passed)
        clean = simulate_hump(SMALL.vehicle, v, noise=0.0)
        y = clean.matrix(clean.sensors)
        np.testing.assert_allclose(record, 0.05 * y.std(axis=1), rtol=1e-12)
        np.testing.assert_allclose(peak, 0.05 * np.abs(y).max(axis=1), rtol=1e-12)
        for ref in R.NOISE_REFERENCES:  # the noise actually added has that std
            rec, sigma = levels[ref][v]
            added = rec.matrix(rec.sensors) - y
            np.testing.assert_allclose(added.std(axis=1), sigma, rtol=0.05)
    t = np.arange(4000) / 400.0
    sig = np.where(t < 1.0, np.sin(2 * np.pi * 5 * t), 0.0)[None]
    np.testing.assert_allclose(noise_levels(sig, t, "record", 0.05, 0.0), 0.05 * sig.std())
    np.testing.assert_allclose(noise_levels(sig, t, "peak", 0.05, 0.0), 0.05, rtol=1e-3)
    np.testing.assert_allclose(
        noise_levels(sig, t, "pass", 0.05, 0.0), 0.05 * np.sqrt(0.5), rtol=1e-2
    )


def test_drive_noise_definition_changes_the_drive_noise():
    base = noisy_drive(SMALL, BASE)
    peak = noisy_drive(SMALL, Reading("x", drive_noise="peak"), base[2])
    clean = base[2][0]
    for s in clean.sensors:
        y = clean.channels[s]
        np.testing.assert_allclose(np.std(base[0].channels[s] - y), 0.05 * y.std(), rtol=0.02)
        np.testing.assert_allclose(
            np.std(peak[0].channels[s] - y), 0.05 * np.abs(y).max(), rtol=0.02
        )


def test_band_limited_noise_has_no_power_above_its_band():
    gen = np.random.default_rng(3)
    z = unit_noise(gen, (2, 40000), "band", 400.0)
    np.testing.assert_allclose(z.std(axis=1), 1.0, rtol=1e-12)
    # Welch PSD (Hann segments: no leakage from the record's circular discontinuity);
    # 4th-order Butterworth run forward and back: |H|^4 = 1 / (1 + 2^16)^2 at twice the edge
    f, p = scipy.signal.welch(z, fs=400.0, nperseg=1024, axis=1)
    above = np.median(p[:, f > 2 * R.BAND_NOISE_HZ], axis=1)
    below = np.median(p[:, f < R.BAND_NOISE_HZ / 2], axis=1)
    assert np.all(above < 1e-8 * below)
    white = unit_noise(np.random.default_rng(3), (2, 40000), "white", 400.0)
    np.testing.assert_array_equal(white, np.random.default_rng(3).standard_normal((2, 40000)))


def test_settling_time_sets_the_record_length():
    short = noisy_humps(SMALL, Reading("x", hump_decay_s=2.5))[15.0][0]
    long = noisy_humps(SMALL, Reading("x", hump_decay_s=16.0))[15.0][0]
    np.testing.assert_allclose(long.time_s[-1] - short.time_s[-1], 13.5, atol=1.5 / 400)


def test_fft_length_and_window(humps):
    recs = [humps[v][0] for v in (15.0, 11.0)]
    n = max(r.time_s.size for r in recs)
    sizes = {k: hump_spectra(recs, SMALL, Reading("x", n_fft=k)).n_fft for k in R.FFT_LENGTHS}
    assert sizes["fast"] >= n and sizes["pow2"] >= n and sizes["padded"] >= R.PADDING * n
    assert sizes["pow2"] & (sizes["pow2"] - 1) == 0
    base = hump_spectra(recs, SMALL, BASE)
    for kind in ("exponential", "hann"):
        windowed = hump_spectra(recs, SMALL, Reading("x", window=kind))
        assert windowed.n_fft == base.n_fft
        assert not np.allclose(windowed.Y, base.Y)
    w = _window(101, "exponential")
    np.testing.assert_allclose([w[0], w[-1]], [1.0, R.EXPONENTIAL_END])


def test_every_weighting_of_eq20_recovers_an_exact_frf():
    rng = np.random.default_rng(0)
    k, q, nf = 4, 3, 7
    H = rng.standard_normal((q, 2, nf)) + 1j * rng.standard_normal((q, 2, nf))
    Rs = rng.standard_normal((k, 2, nf)) + 1j * rng.standard_normal((k, 2, nf))
    Y = np.einsum("qcf,kcf->kqf", H, Rs)
    noise = rng.uniform(0.5, 2.0, (k, q))
    for weighting in R.DIRECT_WEIGHTINGS:
        got = direct_frf(Y, Rs, weighting=weighting, noise_std=noise)
        np.testing.assert_allclose(got, H, rtol=1e-10, atol=1e-10)
    # With noise the readings differ; with exactly two tests R^T and R^H agree (R is square).
    Yn = Y + 0.1 * rng.standard_normal(Y.shape)
    ls = direct_frf(Yn, Rs)
    for weighting in ("transpose", "normalised", "noise"):
        assert not np.allclose(direct_frf(Yn, Rs, weighting=weighting, noise_std=noise), ls)
    np.testing.assert_allclose(
        direct_frf(Yn[:2], Rs[:2], weighting="transpose"), direct_frf(Yn[:2], Rs[:2]), rtol=1e-8
    )


def test_shape_bases_differ_only_in_the_slope_functions():
    nodes = np.linspace(0.0, 10.0, 6)
    f = np.linspace(0.0, 10.0, 201)
    c1 = hermite_basis(f, nodes)
    np.testing.assert_array_equal(shape_basis(f, nodes, "c1"), c1)
    printed, swapped = shape_basis(f, nodes, "printed"), shape_basis(f, nodes, "swapped")
    for other in (printed, swapped):
        np.testing.assert_array_equal(other[:, 0::2], c1[:, 0::2])  # value functions: Eq. 21
        assert not np.allclose(other[:, 1::2], c1[:, 1::2])
    # printed: node 2's slope function on its right element is the negative of the C1 one
    right = (f > nodes[2]) & (f < nodes[3])
    np.testing.assert_allclose(printed[right, 5], -c1[right, 5])
    left = (f > nodes[1]) & (f < nodes[2])
    np.testing.assert_allclose(printed[left, 5], c1[left, 5])
    # swapped: node 2's pieces exchanged between its two elements
    xi = (f[right] - nodes[2]) / 2.0
    np.testing.assert_allclose(swapped[right, 5], -(xi**2) * (1 - xi))


def test_shape_thresholds_change_the_fit():
    f = np.linspace(0.0, 40.0, 801)
    rng = np.random.default_rng(1)
    h = (np.sin(f / 5) + 3j * np.cos(f / 7))[None, None] * np.ones((1, 2, 1))
    h = h + 0.05 * rng.standard_normal(h.shape)
    h[..., 100] += 40.0  # a singular point in the real part
    # and a smaller one in the imaginary part: its own threshold (5, 2.5, 1.25, ...) drops
    # it; the joint one (from the real part's 41) keeps it through the four passes
    h[..., 300] += 2.0j
    fits = {t: shape_update(f, h, threshold=t).response(f) for t in R.SHAPE_THRESHOLDS}
    assert not np.allclose(fits["part"], fits["joint"])
    assert not np.allclose(fits["part"], fits["complex"])
    np.testing.assert_array_equal(fits["part"], shape_update(f, h).response(f))
    for basis in ("printed", "swapped"):
        other = shape_update(f, h, basis=basis).response(f)
        assert other.shape == fits["part"].shape and not np.allclose(other, fits["part"])


def test_error_forms_are_four_different_judgements():
    rec, truth, _ = noisy_drive(SMALL, BASE)
    est = truth.elevation_m + 0.001 * np.sin(np.arange(truth.elevation_m.size) / 50.0)
    forms = error_forms(est, truth.elevation_m, SMALL)
    assert list(forms) == list(R.ERROR_FORMS)
    assert len({round(v, 12) for v in forms.values()}) == 4


def test_readings_are_checked():
    with pytest.raises(InputError, match="hump_noise"):
        Reading("x", hump_noise="rms")
    assert BASE.changes() == {}
    assert Reading("x", window="hann").changes() == {"window": "hann"}
    names = [r.name for r in READINGS]
    assert len(set(names)) == len(names) and names[0] == "roadfrf"
    with pytest.raises(InputError, match="Unknown reading"):
        reproduce_readings("unused", readings=["no such reading"], progress=False)


# --------------------------------------------------------------------------
# The command


def test_reproduce_readings_writes_a_table(tmp_path, capsys):
    out = tmp_path / "readings"
    args = ["reproduce", "--readings", "--reading", "roadfrf", "--reading", "Eq. 20: R^T"]
    assert main([*args, "--case", "Case 5", "--out-dir", str(out)]) == 0
    doc = json.loads((out / "readings.json").read_text())
    assert doc["command"].startswith("roadfrf reproduce --readings")
    assert set(doc["readings"]) == {"roadfrf", "Eq. 20: R^T"}
    for reading in doc["readings"].values():
        for method in ("direct", "shape"):
            cells = reading[method]["Case 5"]
            assert set(cells) == set("ABCD")
            assert all(0 < cells[s][form] < 10 for s in cells for form in R.ERROR_FORMS)
        assert reading["agreement"]["cells"] == 8
    md = (out / "readings.md").read_text()
    assert "| paper | Case 5 | 54.9 | 42.5 | 53.5 | 52.8 |" in md
    rows = [line for line in md.splitlines() if line.startswith("| roadfrf | Case 5 |")]
    cells = [c.strip().strip("*") for c in rows[0].split("|")[3:-1]]  # direct A-D, shape A-D
    ours = doc["readings"]["roadfrf"]
    expected = [100 * ours[m]["Case 5"][s]["record"] for m in ("direct", "shape") for s in "ABCD"]
    np.testing.assert_allclose([float(c) for c in cells], expected, atol=0.05 + 1e-9)
    assert md in capsys.readouterr().out
    assert PAPER_EPS["direct"]["Case 5"]["A"] == pytest.approx(0.5485)


def test_reproduce_reading_needs_readings(tmp_path, capsys):
    assert main(["reproduce", "--reading", "roadfrf", "--out-dir", str(tmp_path / "x")]) == 2
    assert "--readings" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
