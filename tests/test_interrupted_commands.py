"""Multi-output commands killed at every point: targets old or complete, nothing staged.

In-process, ``roadfrf.cli.main`` is made to fail (an ``OSError``) or be
interrupted (``KeyboardInterrupt``, SIGTERM as ``Interrupted``) at the k-th
staging of a file, flush of its data, or rename onto its target, for every
k the command reaches; then a real SIGTERM or SIGINT is sent to a
``roadfrf`` process while it writes. After each, every target is as it was
(these commands are transactions), no hidden staged file is left, and the
one line on stderr is true.

The calibration's fit is made once (through the command, for the
inputs) and handed to every ``calibrate --uff`` run after: what is under
test there is how the command writes its two files, which is the same
whatever the fit took.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import roadfrf.calibration.dispatch as dispatch
import roadfrf.io.atomic as files
from roadfrf.cli.main import main
from roadfrf.io.signals import Interrupted

OLD = "old output\n"
GEOMETRY = ["--wheelbase", "3.2", "--hump-height", "0.02", "--hump-length", "0.5"]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    root = tmp_path_factory.mktemp("inputs")
    humps = root / "humps"
    assert (
        main(["simulate", "hump", "--speeds", "20,11", "--seed", "1", "--out-dir", str(humps)]) == 0
    )
    frf = root / "car.frf"
    argv = ["calibrate", *map(str, sorted(humps.glob("*.csv"))), *GEOMETRY, "--method", "direct"]
    assert main([*argv, "--out", str(frf)]) == 0
    drive = root / "drive.csv"
    assert main(["simulate", "drive", "--length", "120", "--seed", "2", "--out", str(drive)]) == 0
    return {"humps": sorted(humps.glob("*.csv")), "frf": frf, "drive": drive}


def _command(name: str, inputs, out: Path) -> tuple[list[str], list[Path]]:
    """argv of a command with several outputs in ``out``, and its targets."""
    if name == "estimate --report":
        targets = [out / "profile.csv", out / "iri.csv"]
        argv = ["estimate", inputs["drive"], "--frf", inputs["frf"], "--out", targets[0]]
        return [*argv, "--report", targets[1]], targets
    if name == "simulate drive --truth":
        targets = [out / "drive.csv", out / "truth.csv"]
        argv = ["simulate", "drive", "--length", "60", "--out", targets[0], "--truth", targets[1]]
        return argv, targets
    if name == "calibrate --uff":
        targets = [out / "car.frf", out / "car.uff"]
        argv = ["calibrate", *inputs["humps"], *GEOMETRY, "--method", "direct"]
        return [*argv, "--out", targets[0], "--uff", targets[1]], targets
    if name == "simulate hump":
        folder = out / "humps"
        argv = ["simulate", "hump", "--speeds", "20,11,-3", "--out-dir", folder]
        return argv, [
            folder / n for n in ("hump_01_p20ms.csv", "hump_02_p11ms.csv", "hump_03_m3ms.csv")
        ]
    raise KeyError(name)


#: FRFs the calibration gave, by its recordings and options: one fit for every run.
_FITS: dict[str, object] = {}


def _calibrated_once(recordings, **options):
    """:func:`roadfrf.calibration.dispatch.calibrate`, fitted once per recordings and options."""
    key = repr(([r.source for r in recordings], sorted(options.items())))
    if key not in _FITS:
        _FITS[key] = _real_calibrate(recordings, **options)
    return _FITS[key]


_real_calibrate = dispatch.calibrate

COMMANDS = ["estimate --report", "simulate drive --truth", "calibrate --uff", "simulate hump"]


def _state(folder: Path) -> dict[str, bytes | None]:
    """Every entry under ``folder``, hidden ones included (None for folders)."""
    return {
        str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None)
        for p in sorted(folder.rglob("*"))
    }


STEPS = {
    "stage": (files.tempfile, "mkstemp"),
    "flush": (files.os, "fsync"),
    "rename": (files.os, "replace"),
}
ERRORS = {
    "OSError": lambda: OSError(28, "No space left on device"),
    "KeyboardInterrupt": KeyboardInterrupt,
    "SIGTERM": lambda: Interrupted(signal.SIGTERM),
}


@pytest.mark.parametrize("error", sorted(ERRORS))
@pytest.mark.parametrize("step", sorted(STEPS))
@pytest.mark.parametrize("command", COMMANDS)
def test_killed_at_every_write_and_rename(
    inputs, tmp_path, capsys, monkeypatch, command, step, error
):
    module, attr = STEPS[step]
    real = getattr(module, attr)
    monkeypatch.setattr(dispatch, "calibrate", _calibrated_once)
    k, reached = 0, True
    while reached:
        out = tmp_path / f"run{k}"
        out.mkdir()
        argv, targets = _command(command, inputs, out)
        if k % 2:  # every other run replaces old outputs, the others write new ones
            targets[0].parent.mkdir(exist_ok=True)
            for t in targets:
                t.write_text(OLD, encoding="utf-8")
        before = _state(out)
        calls = []

        def fail(*args, _k=k, _calls=calls, **kwargs):
            _calls.append(args)
            if len(_calls) == _k + 1:
                raise ERRORS[error]()
            return real(*args, **kwargs)

        monkeypatch.setattr(module, attr, fail)
        capsys.readouterr()
        status = main([str(a) for a in argv])
        monkeypatch.setattr(module, attr, real)
        captured = capsys.readouterr()
        reached = len(calls) > k
        if not reached:  # the command finished before the k-th call: all outputs new
            assert status == 0, captured.err
            assert all(t.is_file() and t.read_text(encoding="utf-8") != OLD for t in targets)
            assert not [p for p in out.rglob(".*")]
            break
        assert "Traceback" not in captured.err and captured.err.count("\n") == 1, captured.err
        assert captured.out == ""
        if error == "OSError":
            assert status in (1, 2) and captured.err.startswith("roadfrf: error: ")
        else:
            signum = signal.SIGTERM if error == "SIGTERM" else signal.SIGINT
            assert status == 128 + signum
            assert captured.err.endswith("; nothing was written.\n"), captured.err
        assert _state(out) == before, (command, step, error, k)
        k += 1
    assert k >= len(targets) if step != "stage" else k >= 1


# --------------------------------------------------------------------------
# A real signal to a real process


def _roadfrf(*argv) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "roadfrf.cli", *map(str, argv)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


# Four slow passes at 10 kHz: about 3.5 s, the last of it writing 5 MB files one by one.
HUMPS = ["simulate", "hump", "--speeds", "2,3,4,5", "--fs", "10000"]
NAMES = ["hump_01_p2ms.csv", "hump_02_p3ms.csv", "hump_03_p4ms.csv", "hump_04_p5ms.csv"]


def _wait_for_staged(folder: Path, proc: subprocess.Popen, staged: int, timeout_s: float = 60.0):
    """Until ``staged`` hidden files are being written in ``folder`` (or the process ends)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and proc.poll() is None:
        if (
            folder.is_dir()
            and len([p for p in folder.iterdir() if p.name.startswith(".")]) >= staged
        ):
            return True
        time.sleep(0.002)
    return False


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
@pytest.mark.parametrize("staged", [1, 3])
def test_signal_while_writing_leaves_nothing(tmp_path, sig, staged):
    folder = tmp_path / "humps"
    proc = _roadfrf(*HUMPS, "--out-dir", folder)
    assert _wait_for_staged(folder, proc, staged), "the writes were not reached"
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, stderr
    assert stderr == f"roadfrf: interrupted ({signal.Signals(sig).name}); nothing was written.\n"
    assert stdout == ""
    assert os.listdir(tmp_path) == []  # the folder it made is gone too


def test_sigterm_at_random_moments_leaves_old_or_complete(tmp_path):
    """Old files in place; SIGTERM at seeded random moments; each run all old or all new."""
    rng = np.random.default_rng(12)
    folder = tmp_path / "humps"
    folder.mkdir()
    outcomes = set()
    for delay in rng.uniform(0.5, 4.0, 4):
        for name in NAMES:  # every run starts from the old files, whatever the last one did
            (folder / name).write_text(OLD, encoding="utf-8")
        proc = _roadfrf(*HUMPS, "--out-dir", folder)
        time.sleep(delay)
        proc.send_signal(signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=60)
        texts = {p.name: p.read_bytes() for p in folder.iterdir()}
        assert sorted(texts) == NAMES  # nothing staged is left
        old = [t == OLD.encode() for t in texts.values()]
        if proc.returncode == -signal.SIGTERM:
            # Python's default handler: before main() set its own, or after main() gave it
            # back (the outputs then complete). Nothing is said, so either is true.
            assert (all(old) or not any(old)) and stderr == ""
            outcomes.add("old" if all(old) else "complete")
        elif proc.returncode == 0:
            assert not any(old) and stdout.split() == [str(folder / n) for n in NAMES]
            outcomes.add("complete")
        else:
            assert proc.returncode == 143, stderr
            if stderr.endswith("nothing was written.\n"):
                assert all(old)
                outcomes.add("old")
            else:  # the signal came during the last renames: held back until they were done
                assert "after its outputs were written" in stderr and not any(old)
                outcomes.add("complete")
    assert outcomes
