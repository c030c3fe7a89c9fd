"""A phone's drive through the command line: start-up, and the estimate beside busy neighbours.

- ``roadfrf --help`` (``python -m roadfrf.cli --help``): the best wall and
  CPU time of five runs, against ``python -c pass`` in the same run (goal:
  0.3 s of wall);
- a 1.27 km drive at 100 Hz, the body's channel only (a phone), its speed
  varying between 8 and 16 m/s (a sine of 40 s), class B road, 5 % noise,
  through ``roadfrf estimate --report`` in a process of its own: its CPU
  time and wall time, on a machine as it is and with two numpy jobs (matrix
  products on their BLAS's default threads) running beside it (goals: 1 s
  of CPU and 2 s of wall beside them, issue 27's);
- the same estimate and report in this process, against the bare FFT work of
  the same record (one rfft of its channel at the record's length and one
  irfft; goal: 10x), under the same two jobs.

The FRF is the paper car's exact one: the cost of an estimate does not depend
on where its FRF came from, and the benchmark needs no calibration.
"""

from __future__ import annotations

import atexit
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import scipy.fft

from roadfrf.assessment.report import report
from roadfrf.estimation.pipeline import estimate
from roadfrf.io.frffile import save_frf
from roadfrf.io.tables import write_recording
from roadfrf.model.frf import model_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.records import Recording
from roadfrf.simulation.drives import simulate_road_drive

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _scenario import PAPER_CAR, best_time, table  # noqa: E402

FS_HZ = 100.0
LENGTH_M = 1270.0
MEAN_SPEED_M_S, SPEED_SWING_M_S, SPEED_PERIOD_S = 12.0, 4.0, 40.0
#: Side of the matrices the neighbouring numpy jobs multiply.
NEIGHBOUR_N = 1500
REPEATS = 5

_NEIGHBOUR = (
    "import numpy as np\n"
    f"a = np.random.default_rng(0).random(({NEIGHBOUR_N}, {NEIGHBOUR_N}))\n"
    "while True:\n"
    "    a = a @ a\n"
    "    a /= np.abs(a).max()\n"
)


def _speed(t):
    return MEAN_SPEED_M_S + SPEED_SWING_M_S * np.sin(2 * np.pi * t / SPEED_PERIOD_S)


def phone_drive() -> Recording:
    """The 1.27 km drive: body channel and speed, from rest on a road that starts level."""
    road = iso8608_road("B", road_length_m=LENGTH_M + 2 * PAPER_CAR.wheelbase_m + 10.0, seed=27)
    x = np.arange(0.0, LENGTH_M + 2 * PAPER_CAR.wheelbase_m + 10.0, 0.05)
    z = road.evaluate(x) * np.clip(x / 20.0, 0.0, 1.0)  # eased in over 20 m from level

    def _road(s):
        return np.interp(s, x, z - z[0], left=0.0)

    # time of travel of LENGTH_M: s(T) = v T + swing P / (2 pi) (1 - cos(2 pi T / P))
    grid = np.linspace(0.0, 2 * LENGTH_M / MEAN_SPEED_M_S, 20001)
    travel = MEAN_SPEED_M_S * grid + SPEED_SWING_M_S * SPEED_PERIOD_S / (2 * np.pi) * (
        1 - np.cos(2 * np.pi * grid / SPEED_PERIOD_S)
    )
    duration = float(np.interp(LENGTH_M, travel, grid))
    rec, _, _ = simulate_road_drive(
        PAPER_CAR, _road, _speed, duration_s=duration, fs_hz=FS_HZ, seed=28, sensors=("body",)
    )
    return rec


@contextmanager
def neighbours(count: int = 2):
    """``count`` numpy jobs multiplying matrices in processes of their own while inside."""
    jobs = [
        subprocess.Popen([sys.executable, "-c", _NEIGHBOUR], stdout=subprocess.DEVNULL)
        for _ in range(count)
    ]
    try:
        time.sleep(1.0)  # let them reach their products
        yield
    finally:
        for job in jobs:
            job.kill()
            job.wait()


def _child_run(argv: list[str]) -> tuple[float, float]:
    """(wall, CPU) seconds of one process running ``argv``; CPU of the process and its children."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(
        argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=_env()
    )
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def _best(argv: list[str], repeats: int = REPEATS) -> tuple[float, float]:
    """The least wall time and the least CPU time of ``repeats`` runs."""
    runs = [_child_run(argv) for _ in range(repeats)]
    return min(r[0] for r in runs), min(r[1] for r in runs)


#: Where the children keep their compiled modules, as an installed package has them.
_BYTECODE = tempfile.mkdtemp(prefix="roadfrf-bytecode-")
atexit.register(shutil.rmtree, _BYTECODE, ignore_errors=True)


def _env() -> dict:
    """This process's environment, with this roadfrf first on the children's path.

    The children cache their compiled modules (in :data:`_BYTECODE`, the
    first of the repeats writing them) even where the environment says not
    to write bytecode: an installed package has its modules compiled, and a
    start that compiles them from source each time measures the compiler.
    """
    import roadfrf

    src = str(Path(roadfrf.__file__).resolve().parents[1])
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([src, *filter(None, [env.get("PYTHONPATH")])])
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = _BYTECODE
    return env


def startup() -> list[dict]:
    bare, bare_cpu = _best([sys.executable, "-c", "pass"])
    helped, helped_cpu = _best([sys.executable, "-m", "roadfrf.cli", "--help"])
    return [
        {
            "name": "roadfrf --help, wall (baseline: python -c pass)",
            "value": helped,
            "unit": "s",
            "baseline": bare,
            "ratio": helped / bare,
            "goal": "< 0.3 s",
            "passed": helped < 0.3,
        },
        {"name": "  the same, CPU", "value": helped_cpu, "unit": "s", "baseline": bare_cpu},
    ]


def _fft_work(accel: np.ndarray) -> None:
    spectrum = scipy.fft.rfft(accel, axis=-1)
    scipy.fft.irfft(spectrum[0], n=accel.shape[-1])


def estimate_rows() -> list[dict]:
    rec = phone_drive()
    frf = model_frf(PAPER_CAR.matrices(), PAPER_CAR.wheelbase_m)
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        drive_csv, frf_file = Path(folder, "drive.csv"), Path(folder, "car.frf")
        write_recording(drive_csv, rec)
        save_frf(frf_file, frf)
        argv = [sys.executable, "-m", "roadfrf.cli", "estimate", str(drive_csv)]
        argv += ["--frf", str(frf_file), "--out", str(Path(folder, "profile.csv"))]
        argv += ["--report", str(Path(folder, "iri.csv"))]
        quiet = _best(argv, 3)
        with neighbours():
            loaded = _best(argv, 3)
            accel = rec.matrix(("body",))
            bare = best_time(lambda: _fft_work(accel), 20)
            start = time.process_time()
            report(estimate(rec, frf))
            in_process = time.process_time() - start
    km = f"{LENGTH_M / 1000:.2f} km at {FS_HZ:g} Hz, {rec.time_s.size} samples"
    rows.append(
        {"name": f"phone drive {km}: estimate --report, CPU", "value": quiet[1], "unit": "s"}
    )
    rows.append({"name": "  the same, wall", "value": quiet[0], "unit": "s"})
    for label, value, goal in (("CPU", loaded[1], 1.0), ("wall", loaded[0], 2.0)):
        rows.append(
            {
                "name": f"  beside two numpy jobs, {label}",
                "value": value,
                "unit": "s",
                "goal": f"< {goal:g} s",
                "passed": value < goal,
            }
        )
    rows.append(
        {
            "name": "  in this process beside them, CPU / bare FFT work",
            "value": in_process,
            "unit": "s",
            "baseline": bare,
            "ratio": in_process / bare,
            "goal": "<= 10",
            "passed": in_process / bare <= 10,
        }
    )
    return rows


def run() -> list[dict]:
    """The benchmark's rows (see the module docstring)."""
    return startup() + estimate_rows()


if __name__ == "__main__":
    print(table(run()))
