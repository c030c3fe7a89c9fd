"""roadfrf survey and the FRFs their calibrations' verdicts refused: used only with --force.

The survey judges every FRF it is given (``--frf``, each of ``--frf-map``'s) by
the check ``estimate`` makes (roadfrf.calibration.verdict.check_refused), a
half car's and a full car's alike, before any drive is read: refused (exit 2,
one sentence naming the file, nothing written) unless ``--force``, and with it
one warning line per such file. The FRFs are each car's exact model FRF
carrying a verdict of roadfrf's own judge (judge_fit) on passes the FRF
explains (accepted) or leaves three times too large (refused), or an edited
verdict (accepted, with a residual above its limit).
"""

from __future__ import annotations

import dataclasses
import json
import warnings

import numpy as np
import pytest

pytest.importorskip("dask")
pytest.importorskip("folium")
pytest.importorskip("pyproj")

from roadfrf import FullCar, Recording, model_frf  # noqa: E402
from roadfrf.calibration.verdict import RefusedFRF, RefusedFRFWarning, judge_fit  # noqa: E402
from roadfrf.cli.main import main  # noqa: E402
from roadfrf.io.frffile import load_frf, save_frf  # noqa: E402
from roadfrf.io.tables import write_recording  # noqa: E402
from roadfrf.simulation.fullcar import simulate_fullcar_drive, two_track_roads  # noqa: E402
from roadfrf.survey.core import run_survey  # noqa: E402
from roadfrf.survey.geometry import LocalPlane  # noqa: E402
from roadfrf.survey.synthetic import simulate_survey  # noqa: E402

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("survey_force")

REFUSED = "its calibration was refused"


def _verdict(scale: float) -> dict:
    """judge_fit's verdict on two passes of three channels whose accelerations are
    ``scale`` times what the FRF predicts, plus noise of the power it is told."""
    rng = np.random.default_rng(3)
    n_bins = 64

    def gauss(*shape):
        return (rng.normal(size=shape) + 1j * rng.normal(size=shape)) / np.sqrt(2.0)

    H, R = gauss(3, 2, n_bins), gauss(2, 2, n_bins)
    Y = scale * np.einsum("qcf,kcf->kqf", H, R) + gauss(2, 3, n_bins)
    freq_hz = np.linspace(0.5, 20.0, n_bins)
    in_band = np.ones(n_bins, dtype=bool)
    verdict = judge_fit(Y, R, H, np.ones((1, 1, n_bins)), in_band, freq_hz, ["a", "b"])
    return verdict.as_info()


def _with_verdict(source, target, verdict: dict):
    """The FRF file ``source`` written to ``target`` carrying ``verdict``."""
    frf = load_frf(source)
    save_frf(target, dataclasses.replace(frf, info=frf.info.replace(verdict=verdict)))
    return target


@pytest.fixture(scope="module")
def verdicts():
    refused, accepted = _verdict(3.0), _verdict(1.0)
    assert not refused["accepted"] and accepted["accepted"]
    edited = {**refused, "accepted": True}  # still above its limit
    return {"refused": refused, "accepted": accepted, "edited": edited}


@pytest.fixture(scope="module")
def small(tmp_path_factory, verdicts):
    """Two simulated passes of 300 m (the paper's car, a heavy car), their FRFs refused too."""
    folder = tmp_path_factory.mktemp("force")
    files = simulate_survey(2, length_m=300.0, stop_every=0, fs_hz=100.0, seed=11).write(folder)
    for car in ("paper", "heavy"):
        for kind, verdict in verdicts.items():
            _with_verdict(files["frfs"][car], folder / f"{car}_{kind}.frf", verdict)
    return files


def _map(path, rows) -> str:
    path.write_text("drive,frf\n" + "".join(f"{d},{f}\n" for d, f in rows), encoding="utf-8")
    return str(path)


def _survey(argv, capture) -> tuple[int, list[str]]:
    """The survey's exit status and stderr lines (``capture``: capsys, or capfd)."""
    status = main(["survey", *map(str, argv)])
    return status, capture.readouterr().err.strip().splitlines()


def _refused_once(argv, capture, frf, out) -> str:
    status, err = _survey(argv, capture)
    assert status == 2 and len(err) == 1, err
    assert err[0].startswith("roadfrf: error:") and "Traceback" not in err[0]
    assert str(frf) in err[0] and REFUSED in err[0] and "--force" in err[0]
    assert not out.exists()
    return err[0]


def _forced_lines(err) -> list[str]:
    return [line for line in err if line.startswith("roadfrf: warning:") and REFUSED in line]


def _verdict_reason(frf) -> str:
    return load_frf(frf).info.verdict["reason"]


def _segments(out) -> list[dict]:
    return json.loads((out / "segments.geojson").read_text(encoding="utf-8"))["features"]


def test_a_refused_frf_stops_the_survey_unless_forced_and_is_said_once(small, tmp_path, capsys):
    drive = small["drives"][0]
    frf = small["frf_map"].parent / "paper_refused.frf"
    out = tmp_path / "out"
    argv = [drive, "--frf", frf, "--out-dir", out]
    _refused_once(argv, capsys, frf, out)
    status, err = _survey([*argv, "--force"], capsys)
    assert status == 0, err
    forced = _forced_lines(err)
    assert len(forced) == 1 and str(frf) in forced[0] and "--force" in forced[0]
    assert _verdict_reason(frf) in forced[0]  # and why
    summary = json.loads((out / "survey.json").read_text(encoding="utf-8"))
    assert sum(REFUSED in w for w in summary["warnings"]) == 1
    # The FRF is used as it is: the survey is the one its accepted twin gives.
    twin = tmp_path / "twin"
    status, err = _survey([drive, "--frf", small["frfs"]["paper"], "--out-dir", twin], capsys)
    assert status == 0 and not _forced_lines(err)
    assert _segments(out) == _segments(twin)


def test_an_edited_verdict_is_refused_as_estimate_refuses_it(small, tmp_path, capsys):
    frf = small["frf_map"].parent / "paper_edited.frf"
    out = tmp_path / "out"
    err = _refused_once([small["drives"][0], "--frf", frf, "--out-dir", out], capsys, frf, out)
    assert "above" in err


def test_an_frf_whose_verdict_accepts_it_is_used_without_a_word(small, tmp_path, capsys):
    frf = small["frf_map"].parent / "paper_accepted.frf"
    out = tmp_path / "out"
    status, err = _survey([small["drives"][0], "--frf", frf, "--out-dir", out], capsys)
    assert status == 0 and not any(REFUSED in line for line in err), err
    assert (out / "survey.json").is_file()


def test_each_refused_frf_of_an_frf_map_is_refused_and_forced_once(small, tmp_path, capfd):
    first, second = small["drives"]
    folder = small["frf_map"].parent
    out = tmp_path / "out"
    one_refused = _map(tmp_path / "one.csv", [(first, folder / "paper_accepted.frf"),
                                              (second, folder / "heavy_refused.frf")])  # fmt: skip
    argv = [first, second, "--frf-map", one_refused, "--out-dir", out]
    _refused_once(argv, capfd, folder / "heavy_refused.frf", out)
    status, err = _survey([*argv, "--force"], capfd)
    assert status == 0, err
    forced = _forced_lines(err)
    assert len(forced) == 1 and str(folder / "heavy_refused.frf") in forced[0]
    # Two refused files: each said once, in the map's order, whichever drive runs where.
    both = _map(tmp_path / "both.csv", [(first, folder / "paper_refused.frf"),
                                        (second, folder / "heavy_edited.frf")])  # fmt: skip
    argv = [first, second, "--frf-map", both, "--out-dir", tmp_path / "both"]
    _refused_once(argv, capfd, folder / "paper_refused.frf", tmp_path / "both")
    for scheduler in ("local", "processes"):  # none repeated by threads or worker processes
        status, err = _survey([*argv, "--force", "--scheduler", scheduler], capfd)
        assert status == 0, err
        forced = _forced_lines(err)
        assert len(forced) == 2, err
        assert str(folder / "paper_refused.frf") in forced[0]
        assert str(folder / "heavy_edited.frf") in forced[1]


def test_run_survey_takes_force_as_estimate_does(small):
    drives = small["drives"]
    frf = small["frf_map"].parent / "paper_refused.frf"
    with pytest.raises(RefusedFRF, match="force=True"):
        run_survey(drives[:1], frf=frf, scheduler="serial")
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        result = run_survey(drives[:1], frf=frf, scheduler="serial", force=True)
    forced = [w for w in seen if issubclass(w.category, RefusedFRFWarning)]
    assert len(forced) == 1 and str(frf) in str(forced[0].message)
    assert len(result.passes) == 1


@pytest.fixture(scope="module")
def full_car(tmp_path_factory, verdicts):
    """A full car's drive of 300 m with positions, and its exact FRF refused."""
    folder = tmp_path_factory.mktemp("force_full")
    rng = np.random.default_rng(8)
    car = FullCar()
    exact = folder / "fullcar.frf"
    save_frf(exact, model_frf(car.matrices(), car.wheelbase_m))
    left, right = two_track_roads("B", road_length_m=400.0, seed=rng)
    rec, truth = simulate_fullcar_drive(
        car, left, right, road_length_m=300.0, speed_m_s=12.0, fs_hz=100.0, seed=rng
    )
    lon, lat = LocalPlane(47.0, 15.0).to_lonlat(truth.distance_m, np.zeros(rec.time_s.size))
    drive = folder / "full.csv"
    positioned = Recording(rec.time_s, rec.channels, rec.speed_m_s, source="full car",
                           lat_deg=lat, lon_deg=lon)  # fmt: skip
    write_recording(drive, positioned)
    return {
        "drive": drive,
        "refused": _with_verdict(exact, folder / "full_refused.frf", verdicts["refused"]),
    }


def test_a_full_cars_refused_frf_goes_through_the_same_check(full_car, tmp_path, capsys):
    frf, out = full_car["refused"], tmp_path / "out"
    argv = [full_car["drive"], "--frf", frf, "--out-dir", out]
    _refused_once(argv, capsys, frf, out)
    status, err = _survey([*argv, "--force"], capsys)
    assert status == 0, err
    forced = _forced_lines(err)
    assert len(forced) == 1 and str(frf) in forced[0]
    assert all("mri" in feature["properties"] for feature in _segments(out))
