"""What the command line and the package import at start-up, and small fits on one BLAS thread.

``roadfrf --help`` and a bad option need none of the numerics: the import
of :mod:`roadfrf.cli` (and the parser it builds) must not import the heavy
modules, which each command imports when it runs. Checked in a fresh
interpreter, where nothing else has imported them. The public names of
:mod:`roadfrf` and :mod:`roadfrf.io`, loaded when first used, must all
resolve to the objects of the modules that define them.
"""

from __future__ import annotations

import importlib
import json
import subprocess
import sys

import pytest

import roadfrf
from roadfrf.threads import one_blas_thread

#: Modules a start of the command line must not import.
HEAVY = ("scipy.signal", "scipy.optimize", "matplotlib", "pandas", "roadfrf.survey.core")


def _modules_after(code: str) -> set[str]:
    """The modules a fresh interpreter holds after running ``code``."""
    script = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True
    ).stdout
    return set(json.loads(out.splitlines()[-1]))


def _heavy(modules: set[str]) -> list[str]:
    return sorted(m for m in modules if any(m == h or m.startswith(h + ".") for h in HEAVY))


def test_the_command_line_starts_without_the_numerics():
    loaded = _modules_after(
        "import roadfrf.cli\nfrom roadfrf.cli.parser import build_parser\nbuild_parser()"
    )
    assert "roadfrf.cli.main" in loaded
    assert _heavy(loaded) == []


def test_help_prints_without_the_numerics():
    loaded = _modules_after(
        "import contextlib, io\nfrom roadfrf.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    assert main(['--help']) == 0 and main(['estimate', '--help']) == 0"
    )
    assert _heavy(loaded) == []


@pytest.mark.parametrize("end_speed_m_s", [None, 6.0])
def test_an_estimate_and_its_report_need_no_scipy_signal(tmp_path, end_speed_m_s):
    # scipy.signal imports scipy.stats and most of scipy: more CPU than the estimate
    # of a phone's drive. The one-channel fit, a steady and a slowing drive.
    from roadfrf.io.frffile import save_frf
    from roadfrf.io.tables import write_recording
    from roadfrf.model.frf import model_frf
    from roadfrf.model.roads import iso8608_road
    from roadfrf.model.vehicle import HalfCar
    from roadfrf.simulation.recordings import simulate_drive

    car = HalfCar.paper()
    road = iso8608_road("B", road_length_m=420.0, seed=4)
    rec, _ = simulate_drive(
        car, road, road_length_m=400.0, speed_m_s=10.0, end_speed_m_s=end_speed_m_s,
        fs_hz=100.0, noise=0.05, seed=5, sensors=("body",),
    )  # fmt: skip
    write_recording(tmp_path / "drive.csv", rec)
    save_frf(tmp_path / "car.frf", model_frf(car.matrices(), car.wheelbase_m))
    argv = [str(tmp_path / n) for n in ("drive.csv", "car.frf", "profile.csv", "iri.csv")]
    loaded = _modules_after(
        "import contextlib, io\nfrom roadfrf.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    assert main(['estimate', {argv[0]!r}, '--frf', {argv[1]!r}, '--out', {argv[2]!r},"
        f" '--report', {argv[3]!r}]) == 0"
    )
    assert (tmp_path / "iri.csv").exists()
    assert "roadfrf.assessment.golden_car" in loaded
    assert [m for m in loaded if m.startswith(("scipy.signal", "scipy.stats"))] == []


def test_a_command_still_finds_its_modules(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "roadfrf.cli", "iri", str(tmp_path / "none.csv"), "--out", "x.csv"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert out.returncode == 2 and "none.csv" in out.stderr and "Traceback" not in out.stderr


@pytest.mark.parametrize("package", ["roadfrf", "roadfrf.io"])
def test_every_public_name_resolves_to_its_module(package):
    module = importlib.import_module(package)
    for name in module.__all__:
        value = getattr(module, name)
        origin = module._LAZY.get(name) if hasattr(module, "_LAZY") else None
        if origin is not None:  # the defining module's own object
            prefix = "roadfrf" if package == "roadfrf" else package
            assert value is getattr(importlib.import_module(f"{prefix}.{origin}"), name)
    assert set(module.__all__) <= set(dir(module))


def test_the_stages_are_attributes_of_the_package():
    assert roadfrf.estimation.pipeline.estimate is roadfrf.estimate
    with pytest.raises(AttributeError):
        roadfrf.no_such_name  # noqa: B018


def test_one_blas_thread_inside_and_the_setting_back_after():
    threadpoolctl = pytest.importorskip("threadpoolctl")

    def blas_threads():
        info = threadpoolctl.threadpool_info()
        return [p["num_threads"] for p in info if p["user_api"] == "blas"]

    before = blas_threads()
    with one_blas_thread():
        inside = blas_threads()
    assert inside and all(n == 1 for n in inside)
    assert blas_threads() == before
