"""What ``roadfrf survey`` does once its arguments are parsed.

The parser is :mod:`roadfrf.cli.parser`; running the command as one
transaction (all outputs or none, exit 2 on bad input) is
:func:`roadfrf.cli.main`. Everything heavy is imported when the command runs.
"""

from __future__ import annotations

import sys
import warnings
from dataclasses import replace
from pathlib import Path

from ..errors import InputError

__all__ = ["cmd_survey"]

PROG = "roadfrf"


def cmd_survey(args) -> int:
    """Run ``roadfrf survey``: estimate every drive, aggregate per segment, write the maps.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status, 0.
    """
    from ..io.targets import check_folder
    from .core import run_survey
    from .outputs import survey_inputs, write_survey_files

    if not args.drives:
        raise InputError("no DRIVE.csv given; a survey needs at least one drive.")
    out = check_folder(args.out_dir)
    if args.dataset is not None:
        check_folder(args.dataset)
    if args.frf is None and args.frf_map is None:
        raise InputError("--frf or --frf-map is required: the FRF of each drive's car.")
    if args.frf is not None and args.frf_map is not None:
        raise InputError(
            "--frf and --frf-map both given; --frf for one car, or --frf-map with a row per drive."
        )
    if args.centreline is not None and not Path(args.centreline).is_file():
        raise InputError(f"--centreline {args.centreline}: no such file.")
    for option, path in (("--frf", args.frf), ("--frf-map", args.frf_map)):
        if path is not None and not Path(path).is_file():
            raise InputError(f"{option} {path}: no such file.")
    outside = [d for d in args.drives if Path(d).resolve().parent == Path(out).resolve()]
    for d in outside:
        if Path(d).name in ("segments.csv", "passes.csv", "repeatability.csv"):
            raise InputError(f"--out-dir {out}: it would overwrite the input {d}.")
    from ..calibration.verdict import RefusedFRFWarning
    from .frfs import check_frfs

    forced = check_frfs(_frf_files(args), force=args.force, flag="--force")
    show = args.progress or sys.stderr.isatty()
    try:
        with warnings.catch_warnings():  # said below, in the command's words
            warnings.simplefilter("ignore", RefusedFRFWarning)
            result = run_survey(
                args.drives,
                frf=args.frf,
                frf_map=args.frf_map,
                segment_m=args.segment,
                scheduler=args.scheduler,
                centreline=args.centreline,
                progress=show,
                scheduler_timeout_s=args.scheduler_timeout,
                strict=args.strict,
                precision=args.precision,
                force=args.force,
            )
    except InputError as exc:
        if exc.parameter != "scheduler":
            raise
        raise InputError(f"--{exc}") from None  # "scheduler X: ..." named as the option
    result = replace(result, warnings=(*(f"{s}." for s in forced.values()), *result.warnings))
    written = write_survey_files(
        result,
        out,
        inputs=survey_inputs(result, frf_map=args.frf_map, centreline=args.centreline),
        road=args.road,
        dataset=args.dataset,
    )
    for warning in result.warnings:
        print(f"{PROG}: warning: {warning}", file=sys.stderr)
    for path in written:
        print(path)
    seg = result.segments
    rated = int((seg["passes"] > 0).sum())
    skipped = sum(1 for d in result.drives if d.skipped)
    print(
        f"{len(result.passes)} passes over "
        f"{sum(r.length_m for r in result.reference.roads.values()):.0f} m"
        + (f" of {len(result.reference.roads)} roads" if len(result.reference.roads) > 1 else "")
        + f": "
        f"{rated} of {seg['passes'].size} segments rated"
        + (f"; {skipped} drive{'s' if skipped > 1 else ''} skipped" if skipped else "")
    )
    return 0


def _frf_files(args) -> list[str]:
    """The FRF files of the drives given: ``--frf``, or their rows of ``--frf-map``.

    A row for no drive given, or a drive without a row, is refused by
    :func:`roadfrf.survey.core.run_survey`.
    """
    from .core import read_frf_map

    if args.frf is not None:
        return [args.frf]
    rows = read_frf_map(args.frf_map)
    given = (str(Path(d).resolve()) for d in args.drives)
    return [rows[key] for key in given if key in rows]
