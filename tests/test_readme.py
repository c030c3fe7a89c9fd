"""The README's shell examples, run as written, in order, in one folder.

Every indented line of README.md that starts with ``roadfrf`` or
``python -c`` is run as it stands (``roadfrf`` through
:func:`roadfrf.cli.main` in-process, its globs expanded as a shell would),
each on what the lines before it made; each must exit 0. Left out, and
said so: the two ``reproduce`` runs (minutes each; tests/test_study.py runs
the study) and synopses with ``[optional]`` parts or ``HOST:PORT``. The
phone's ``accel.csv`` and ``gps.csv``, which the README says are the
user's, are made by tests/phonelog.py (a simulated phone drive).
"""

from __future__ import annotations

import glob
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from phonelog import simulate_phone_drive, write_accel, write_gps_csv
from roadfrf.cli.main import main

README = Path(__file__).resolve().parents[1] / "README.md"
pytestmark = pytest.mark.xdist_group("readme")


def _shell_examples() -> list[str]:
    """The README's indented command lines (``#`` comments stripped), in order."""
    lines = []
    for line in README.read_text(encoding="utf-8").splitlines():
        if not line.startswith("    "):
            continue
        command = line.strip()
        if command.startswith("roadfrf") or command.startswith("python -c"):
            lines.append(command)
    return lines


def _skipped(command: str) -> str | None:
    if command.startswith("roadfrf reproduce"):
        return "the paper's study takes minutes (tests/test_study.py runs it)"
    if "[--" in command or "HOST:PORT" in command:
        return "a synopsis, not a command"
    return None


def _argv(command: str) -> list[str]:
    """The words of a command line as a shell gives them: comments cut, globs expanded."""
    words = shlex.split(command, comments=True)
    out = []
    for word in words:
        matches = sorted(glob.glob(word)) if re.search(r"[*?]", word) else []
        out.extend(matches or [word])
    return out


def test_readme_examples_are_found():
    commands = _shell_examples()
    assert any("--find-humps" in c for c in commands)
    assert any("--reference-profile" in c for c in commands)
    assert any(c.startswith("roadfrf iri") and "parquet" in c for c in commands)
    # The calibration examples fit the car the README's simulations drive.
    for c in commands:
        if c.startswith("roadfrf calibrate") and "full" not in c and _skipped(c) is None:
            assert "--wheelbase 3.2" in c, c


def test_readme_shell_examples_run_as_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    phone = simulate_phone_drive(seed=5, road_class="B")
    write_accel(tmp_path / "accel.csv", phone)
    write_gps_csv(tmp_path / "gps.csv", phone)
    ran, skipped = [], []
    for command in _shell_examples():
        why = _skipped(command)
        if why is not None:
            skipped.append((command, why))
            continue
        argv = _argv(command)
        if argv[0] == "python":
            done = subprocess.run([sys.executable, *argv[1:]], capture_output=True, text=True)
            assert done.returncode == 0, f"{command}\n{done.stderr}"
        else:
            status = main(argv[1:])
            err = capsys.readouterr().err
            assert status == 0, f"{command}\n{err}"
            assert "Warning" not in err and "RuntimeWarning" not in err, f"{command}\n{err}"
        ran.append(command)
    assert len(ran) >= 20 and len(skipped) == 6, skipped  # two studies and four synopses
    # What the commands made reads back.
    for name in ("car.frf", "passes.frf", "shaped.frf", "profiled.frf", "phone.frf", "full.frf"):
        assert (tmp_path / name).is_file(), name
    first = np.genfromtxt(tmp_path / "phone_iri.csv", delimiter=",", names=True, dtype=None)
    again = np.genfromtxt(tmp_path / "phone_iri_again.csv", delimiter=",", names=True, dtype=None)
    np.testing.assert_allclose(again["iri"], first["iri"], rtol=1e-9)
