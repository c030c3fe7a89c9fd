"""Progress lines on stderr (roadfrf.progress): on a terminal only, never in a file.

``estimate`` (its stretches and its IRI intervals' blocks of draws) and
``simulate drive`` move one line on stderr when it is a terminal and
``tqdm`` is installed; in a pipe, a log or without the extra they say
nothing, and nothing of the line goes into what they write.
"""

from __future__ import annotations

import sys

import pytest

from roadfrf import progress
from roadfrf.cli.main import main
from roadfrf.io.frffile import save_frf
from roadfrf.io.tables import write_recording
from roadfrf.model.frf import model_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import HalfCar
from roadfrf.simulation.recordings import simulate_drive


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    root = tmp_path_factory.mktemp("progress")
    car = HalfCar.paper()
    road = iso8608_road("B", road_length_m=260.0, seed=1)
    rec, _ = simulate_drive(car, road, road_length_m=250.0, speed_m_s=12.0, fs_hz=200.0, seed=2)
    write_recording(root / "drive.csv", rec)
    save_frf(root / "car.frf", model_frf(car.matrices(), car.wheelbase_m))
    return root


def _estimate(root, tag: str) -> int:
    return main(
        [
            "estimate",
            str(root / "drive.csv"),
            "--frf",
            str(root / "car.frf"),
            "--out",
            str(root / f"p_{tag}.csv"),
            "--report",
            str(root / f"iri_{tag}.csv"),
            "--draws",
            "40",
        ]
    )


def test_estimate_shows_its_stages_on_a_terminal_only(files, capsys, monkeypatch):
    assert _estimate(files, "pipe") == 0
    assert "estimate:" not in capsys.readouterr().err  # not a terminal: no line
    pytest.importorskip("tqdm")
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert _estimate(files, "tty") == 0
    err = capsys.readouterr().err
    assert "estimate: IRI intervals, draws 40 of 40" in err and "estimate: writing" in err
    for name in ("p", "iri"):  # the files are the same, with a line shown or not
        shown = (files / f"{name}_tty.csv").read_bytes()
        assert shown == (files / f"{name}_pipe.csv").read_bytes()
        assert b"estimate:" not in shown
    monkeypatch.setitem(sys.modules, "tqdm", None)  # the extra missing: the command runs
    assert _estimate(files, "bare") == 0
    assert "estimate:" not in capsys.readouterr().err


def test_simulate_drive_shows_its_stages_on_a_terminal(tmp_path, capsys, monkeypatch):
    pytest.importorskip("tqdm")
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    out = tmp_path / "d.csv"
    argv = ["simulate", "drive", "--length", "200", "--fs", "100", "--out", str(out)]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "simulate: the car's response" in err and "simulate: writing" in err
    assert b"simulate:" not in out.read_bytes()


def test_a_stage_outside_a_shown_line_says_nothing(capsys):
    progress.stage("anything")
    with progress.shown(False, "estimate"):
        progress.stage("anything")
        assert not progress.active()
    assert capsys.readouterr().err == ""
