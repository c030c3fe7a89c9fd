"""Peak memory of ``roadfrf estimate`` with and without ``--report``, per sample of the drive.

Drives of 5 and 20 minutes at 400 Hz and 20 m/s (ISO 8608 class A, the
paper's car) are simulated by ``roadfrf simulate drive``; the FRF is
calibrated from Case 1's hump tests (it carries its parameters'
covariance, so the intervals' draws carry the calibration's error too).
Each ``roadfrf estimate DRIVE --frf FRF --out p.csv [--report iri.csv]``
runs in a fresh interpreter that reports its own peak resident memory. The
figures: peak bytes per sample with and without ``--report``, their ratio
(the baseline is the estimate without the report, measured in the same
run), and the peak of a 2-hour drive (2.88 million samples) projected by
the straight line through the two drives' peaks with ``--report``: the
report's draws are made a block at a time, so that its memory beyond the
profile's own does not grow with the drive's length.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

from roadfrf.io.frffile import save_frf
from roadfrf.model.vehicle import HalfCar

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _scenario import calibrated  # noqa: E402

FS_HZ = 400.0
SPEED_M_S = 20.0
MINUTES = (5, 20)
TWO_HOURS_SAMPLES = 2 * 3600 * FS_HZ
GOAL_BYTES = 2e9  # a 2-hour 400 Hz drive's report within 2 GB

_MEASURE = """
import resource, sys
from roadfrf.cli.main import main
status = main(sys.argv[1:])
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print("PEAK", status, peak * (1 if sys.platform == "darwin" else 1024))
"""


def _peak_bytes(argv: list[str]) -> int:
    """Peak resident memory (bytes) of one command in a fresh interpreter."""
    done = subprocess.run(
        [sys.executable, "-c", _MEASURE, *argv],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONWARNINGS": "ignore"},
        check=False,
    )
    line = next((s for s in done.stdout.splitlines() if s.startswith("PEAK")), None)
    if line is None or line.split()[1] != "0":
        raise RuntimeError(f"roadfrf {' '.join(argv)} failed: {done.stderr.strip()}")
    return int(line.split()[2])


def run() -> list[dict]:
    car = HalfCar.paper()
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        frf = root / "car.frf"
        save_frf(frf, calibrated(car))
        peaks = {}
        for minutes in MINUTES:
            drive = root / f"drive_{minutes}.csv"
            length = minutes * 60 * SPEED_M_S
            _peak_bytes(
                [
                    "simulate",
                    "drive",
                    "--length",
                    f"{length:g}",
                    "--speed",
                    f"{SPEED_M_S:g}",
                    "--fs",
                    f"{FS_HZ:g}",
                    "--seed",
                    "5",
                    "--out",
                    str(drive),
                ]
            )
            n = minutes * 60 * FS_HZ
            base = ["estimate", str(drive), "--frf", str(frf), "--out", str(root / "p.csv")]
            without = _peak_bytes(base)
            with_report = _peak_bytes([*base, "--report", str(root / "iri.csv")])
            peaks[minutes] = (n, with_report)
            ratio = with_report / without
            rows.append(
                {
                    "name": f"{minutes} min at 400 Hz: peak bytes per sample, with --report",
                    "value": with_report / n,
                    "unit": "B",
                    "baseline": without / n,
                    "ratio": ratio,
                    "goal": "ratio <= 2",
                    "passed": ratio <= 2.0,
                }
            )
    (n1, p1), (n2, p2) = peaks[MINUTES[0]], peaks[MINUTES[1]]
    slope = (p2 - p1) / (n2 - n1)
    projected = p2 + slope * (TWO_HOURS_SAMPLES - n2)
    rows.append(
        {
            "name": "2 h at 400 Hz, projected: peak of estimate --report (GB)",
            "value": projected / 1e9,
            "unit": "GB",
            "baseline": GOAL_BYTES / 1e9,
            "ratio": projected / GOAL_BYTES,
            "goal": "<= 2 GB",
            "passed": projected <= GOAL_BYTES,
        }
    )
    rows.append(
        {
            "name": "peak's growth with --report per sample of the drive",
            "value": slope,
            "unit": "B",
            "baseline": None,
            "ratio": None,
            "goal": "",
            "passed": None,
        }
    )
    return rows


if __name__ == "__main__":
    from _scenario import table

    print(table(run()))
