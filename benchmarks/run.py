"""Run every benchmark and print its figures beside their references.

``python benchmarks/run.py [name ...]`` runs the named ones (``simulate``,
``identify``, ``estimate``, ``cut``, ``online``, ``iri``, ``fullcar``,
``uncertainty``, ``survey``, ``calibrate_drive``, ``calibrate_sweep``,
``calibrate_unseen``, ``bad_input``, ``phone``, ``calibrate_from_drives``, ``sensor``,
``real_effects``, ``ends``, ``report_memory``) or all of them. ``cluster`` (a 500-drive network
survey serially and on 1, 2 and 4 dask workers, 15-20 minutes on two cores)
runs only when named: ``python benchmarks/run.py cluster``.
"""

from __future__ import annotations

import importlib
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _scenario import table  # noqa: E402

ALL = (
    "simulate",
    "identify",
    "estimate",
    "cut",
    "online",
    "iri",
    "fullcar",
    "uncertainty",
    "survey",
    "calibrate_drive",
    "calibrate_sweep",
    "calibrate_unseen",
    "bad_input",
    "phone",
    "calibrate_from_drives",
    "sensor",
    "real_effects",
    "ends",
)


def main(argv: list[str]) -> int:
    names = argv or list(ALL)
    missed = 0
    for name in names:
        module = importlib.import_module(f"bench_{name}")
        start = time.perf_counter()
        rows = module.run()
        print(f"\n== {name} ({time.perf_counter() - start:.0f} s) ==")
        print(table(rows))
        missed += sum(r.get("passed") is False for r in rows)
    print(f"\n{missed} goal(s) missed." if missed else "\nEvery goal met.")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
