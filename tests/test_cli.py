"""The command line's happy path, end to end (roadfrf.cli).

Every command runs in-process through ``roadfrf.cli.main(argv)``: simulate
hump tests, calibrate the FRF from them, simulate a drive with its true
profile, estimate the profile with an IRI report, and compute the IRI of the
estimate and of the truth. What the commands write is read back with
``numpy.genfromtxt``'s defaults (method.md section 9: outputs open with their
header row) and checked against outside references: the paper car's poles
and FRF magnitudes (method.md section 2), the simulated truth profile, and
the IRI of that truth.

Tolerances are 1.5 times the worst error measured over five seed pairs
(hump seed k, drive seed k + 1, k = 1..5); the test runs the first pair.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from roadfrf.assessment.accuracy import relative_error
from roadfrf.assessment.roughness import iri
from roadfrf.cli.main import main
from roadfrf.io.frffile import load_frf
from roadfrf.io.tables import read_recording
from roadfrf.model.frf import ModalResponse, ModelResponse
from roadfrf.model.state_space import modes

# The tests share the module's fixtures (every command's run):
# one xdist group, one worker computes them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("cli")

GEOMETRY = ["--wheelbase", "3.2", "--hump-height", "0.02", "--hump-length", "0.5"]
SPEED_M_S = 10.0
#: 40 s at 10 m/s: 20 s are judged once 10 s are dropped at each end (method.md section 6).
DRIVE_M = 400.0
SEGMENT_M = 100.0

# method.md section 2, the paper's car: damped poles |s| / 2 pi (Hz), their
# damping ratios, and |Hyr| (s^-2) for sensors body, rear axle, front axle
# (rows) and the rear, front contact (columns) at 1, 5 and 10 Hz.
REFERENCE_POLES_HZ = [0.8043, 1.0263, 7.0503, 8.6425]
REFERENCE_DAMPING = [0.4714, 0.5998, 0.3048, 0.3709]
REFERENCE_FREQ_HZ = [1.0, 5.0, 10.0]
REFERENCE_ABS_H = np.moveaxis(
    np.array(
        [
            [[27.362, 27.555], [42.481, 1.279], [1.279, 42.783]],
            [[169.500, 203.408], [1272.523, 39.618], [39.618, 1530.812]],
            [[275.432, 192.432], [4351.373, 64.818], [64.818, 3027.615]],
        ]
    ),
    0,
    -1,
)  # (sensor, contact, frequency)


def _table(path: Path) -> np.ndarray:
    """A CSV read as numpy reads it by default: header row first, then numbers or text."""
    return np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> SimpleNamespace:
    """Every command once, in order, each exiting 0."""
    root = tmp_path_factory.mktemp("cli")

    def ok(*argv) -> None:
        args = [str(a) for a in argv]
        assert main(args) == 0, " ".join(args)

    humps = root / "humps"
    ok("simulate", "hump", "--speeds", "20,11", "--noise", 0.05, "--seed", 1, "--out-dir", humps)
    hump_files = sorted(humps.glob("*.csv"))
    ok("calibrate", *hump_files, *GEOMETRY, "--out", root / "car.frf")
    drive = ["--length", DRIVE_M, "--speed", SPEED_M_S, "--noise", 0.05, "--seed", 2]
    ok("simulate", "drive", "--road-class", "A", *drive,
       "--out", root / "drive.csv", "--truth", root / "truth.csv")  # fmt: skip
    ok("estimate", root / "drive.csv", "--frf", root / "car.frf",
       "--out", root / "profile.csv", "--report", root / "report.csv")  # fmt: skip
    ok("iri", root / "profile.csv", "--segment", SEGMENT_M, "--out", root / "iri.csv")
    ok("iri", root / "truth.csv", "--segment", SEGMENT_M, "--out", root / "truth_iri.csv")
    return SimpleNamespace(root=root, humps=hump_files)


def test_simulate_hump_writes_one_recording_per_speed(run):
    recordings = [read_recording(p) for p in run.humps]
    assert [float(r.speed_m_s[0]) for r in recordings] == [20.0, 11.0]
    for rec in recordings:
        assert rec.sensors == ("body", "rear_axle", "front_axle")
        assert np.ptp(rec.speed_m_s) == 0
        assert rec.fs_hz == pytest.approx(400.0, rel=1e-9)


def test_calibrated_frf_has_the_paper_cars_poles_and_gains(run):
    frf = load_frf(run.root / "car.frf")
    assert frf.sensors == ("body", "rear_axle", "front_axle")
    assert frf.method in ("halfcar", "modal")
    if isinstance(frf.model, ModelResponse):
        car = modes(frf.model.matrices)
        poles_hz, damping = car.damped_freq_hz, car.damping_ratio
    else:
        assert isinstance(frf.model, ModalResponse)
        p = frf.model.poles_rad_s[np.argsort(np.abs(frf.model.poles_rad_s))]
        poles_hz, damping = np.abs(p) / (2 * np.pi), -p.real / np.abs(p)
    # Measured: frequencies within 0.21 % (worst seed 0.60 %), damping 0.15 % (worst 0.69 %),
    # |Hyr| at the table's points 0.94 % (worst 1.6 %).
    assert_allclose(poles_hz, REFERENCE_POLES_HZ, rtol=9e-3)
    assert_allclose(damping, REFERENCE_DAMPING, rtol=1.1e-2)
    assert_allclose(np.abs(frf.response(REFERENCE_FREQ_HZ)), REFERENCE_ABS_H, rtol=2.5e-2)


def test_profile_csv_matches_the_truth_in_the_road_band(run):
    estimate = _table(run.root / "profile.csv")
    truth = _table(run.root / "truth.csv")
    assert estimate.dtype.names == ("time", "distance", "elevation")
    assert truth.dtype.names == ("time", "distance", "elevation")
    n = int(round(DRIVE_M / SPEED_M_S * 400.0))
    assert estimate.size == truth.size == n
    assert_allclose(estimate["time"], truth["time"], rtol=0, atol=1e-9)
    assert_allclose(np.diff(estimate["time"]), 1 / 400.0, rtol=1e-6)
    # Constant speed: the rear wheel has travelled v t since the record's start.
    assert_allclose(estimate["distance"], SPEED_M_S * estimate["time"], rtol=0, atol=1e-6)
    assert_allclose(truth["distance"], estimate["distance"], rtol=0, atol=1e-6)

    def eps(band_m):
        return relative_error(
            estimate["elevation"],
            truth["elevation"],
            fs_hz=400.0,
            speed_m_s=SPEED_M_S,
            band_m=band_m,
            drop_s=10.0,
        )

    # Judged as method.md section 6 orders: 0.7-50 m waves, 10 s dropped at each end.
    # Measured 7.6 % (the worst of the five seed pairs; 3.4 % at best).
    assert eps((0.7, 50.0)) < 0.113
    # The short waves IRI responds to, 0.7-5 m: measured 0.96 % (worst 1.1 %). A profile
    # one sample (2.5 cm) late or early is 8.7 % off here.
    assert eps((0.7, 5.0)) < 0.0165


def test_iri_report_matches_the_iri_of_the_truth(run):
    report = _table(run.root / "report.csv")
    again = _table(run.root / "iri.csv")
    truth = _table(run.root / "truth_iri.csv")
    for table in (report, again, truth):
        assert table.dtype.names[:3] == ("start", "end", "iri")
        assert_allclose(table["start"], [0.0, 100.0, 200.0, 300.0], rtol=0, atol=1e-9)
        # the last segment ends at the last sample, one step short of 400 m
        assert_allclose(table["end"], [100.0, 200.0, 300.0, DRIVE_M - 0.025], rtol=0, atol=1e-6)
    # estimate --report and iri on the written profile: the same IRI, up to
    # the profile CSV's ten printed digits.
    assert_allclose(again["iri"], report["iri"], rtol=1e-8)
    # The command computes what the library does on the profile it reads.
    road = _table(run.root / "truth.csv")
    expected = iri(road["distance"], road["elevation"], segment_m=SEGMENT_M)
    assert_allclose(truth["iri"], expected.iri_m_km, rtol=1e-8)
    # Measured: within 0.30 % of the truth's IRI per segment (worst seed 0.59 %).
    assert_allclose(report["iri"], truth["iri"], rtol=9e-3)
    assert np.all((truth["iri"] > 1.0) & (truth["iri"] < 6.0))  # a class A road, in m/km


def test_an_online_report_says_it_has_no_interval(run, capsys, tmp_path):
    capsys.readouterr()
    common = [str(run.root / "drive.csv"), "--frf", str(run.root / "car.frf"),
              "--out", str(tmp_path / "p.csv"), "--report", str(tmp_path / "r.csv")]  # fmt: skip
    assert main(["estimate", *common, "--online"]) == 0
    err = capsys.readouterr().err
    assert "r.csv: no IRI interval in the report: the online estimate" in err
    assert "iri_low" not in (tmp_path / "r.csv").read_text().splitlines()[0]
    assert "iri_low" in (run.root / "report.csv").read_text().splitlines()[0]


def test_help_lists_the_commands(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for command in ("simulate", "calibrate", "estimate", "iri", "reproduce"):
        assert command in out
