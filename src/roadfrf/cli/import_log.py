"""``roadfrf import``: a raw phone or logger log (and a GPS track) into recordings.

Parses nothing itself: :func:`roadfrf.field.logimport.import_log` reads and
checks the log; this writes its recordings (one per stretch between gaps)
with their notes and warnings.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from .common import PROG, distinct_outputs, out_file

__all__ = ["IMPORT_MARK", "run_import", "stale_outputs"]


def run_import(args) -> int:
    """``roadfrf import``: a raw log and its GPS track into recordings.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments.

    Returns
    -------
    int
        The exit status, 0 (bad input raises
        :class:`~roadfrf.errors.InputError`, which :func:`roadfrf.cli.main`
        turns into exit status 2).
    """
    from ..field.logimport import import_log, output_paths
    from ..io.tables import write_recording

    out_file(args.out)
    inputs = {f"log {args.log}": args.log}
    if args.gps is not None:
        inputs[f"--gps {args.gps}"] = args.gps
    if args.gyro is not None:
        inputs[f"--gyro {args.gyro}"] = args.gyro
    distinct_outputs({"--out": args.out}, inputs)
    result = import_log(
        args.log,
        gps_path=args.gps,
        gyro_path=args.gyro,
        date=args.date,
        utc_offset=args.utc_offset,
        clock_offset_s=args.clock_offset,
        sensor=args.sensor,
        accel_units=args.accel_units,
        time_unit=args.time_unit,
        rate_hz=args.rate,
    )
    for note in result.notes:
        print(f"{PROG}: {args.log}: {note}.", file=sys.stderr)
    for warning in result.warnings:
        print(f"{PROG}: warning: {warning}", file=sys.stderr)
    paths = output_paths(args.out, len(result.recordings))
    for path in paths:
        out_file(str(path))
    distinct_outputs({f"--out {p}": str(p) for p in paths}, inputs)
    if len(paths) > 1:
        moved = " and moves" if any("the phone turned" in w for w in result.warnings) else ""
        print(
            f"{PROG}: {args.log}: split at gaps{moved} into {len(paths)} recordings: "
            f"{', '.join(map(str, paths))} ({args.out} itself is not written).",
            file=sys.stderr,
        )
    gps = f" and {Path(args.gps).name}" if args.gps else ""
    header = [
        f"roadfrf import of {Path(args.log).name}{gps}; time 0 s is {result.origin}",
        *result.notes,
    ]
    stale = stale_outputs(args.out, paths)  # refused before anything is written
    for k, (path, rec) in enumerate(zip(paths, result.recordings, strict=True)):
        part = [f"part {k + 1} of {len(paths)}"] if len(paths) > 1 else []
        write_recording(path, rec, comments=header + part)
        print(path)
    for path in stale:
        path.unlink(missing_ok=True)
        print(
            f"{PROG}: removed {path}, left by an earlier import to {args.out}: it is not part "
            "of this one.",
            file=sys.stderr,
        )
    return 0


#: First line of every recording ``roadfrf import`` writes.
IMPORT_MARK = "# roadfrf import of "


def stale_outputs(out, paths) -> list[Path]:
    """Files an earlier import to ``out`` left that this one does not write.

    ``out`` itself when the log is split (into ``out_1``, ``out_2``, ...),
    and any ``out_K`` this import does not write (all of them when it writes
    ``out`` alone): left in place they would read as part of this drive.
    Each must open with :data:`IMPORT_MARK` (a recording ``roadfrf import``
    wrote), else the import is refused rather than remove a file it did not
    write.

    Parameters
    ----------
    out : str or os.PathLike
        The ``--out`` asked for.
    paths : list of pathlib.Path
        The files this import writes.

    Returns
    -------
    list of pathlib.Path
        The stale files, to remove once the new ones are written.

    Raises
    ------
    InputError
        When such a file was not written by ``roadfrf import``.
    """
    from ..errors import InputError

    base = Path(out)
    keep = {Path(p) for p in paths}
    found = [base] if base not in keep and base.is_file() else []
    pattern = re.compile(rf"{re.escape(base.stem)}_[0-9]+{re.escape(base.suffix)}")
    if base.parent.is_dir():
        found += sorted(
            p
            for p in base.parent.iterdir()
            if pattern.fullmatch(p.name) and p not in keep and p.is_file()
        )
    for path in found:
        try:
            with open(path, encoding="utf-8", errors="replace") as f:
                first = f.readline()
        except OSError:
            first = ""
        if not first.startswith(IMPORT_MARK):
            raise InputError(
                f"{path}: would be left beside this import's {', '.join(map(str, paths))} as if "
                "part of it, and roadfrf import did not write it; move it away or choose "
                "another --out."
            )
    return found
