"""``roadfrf iri``: the IRI report of a profile file, one wheel path or two.

A profile with ``left`` and ``right`` columns gets each path's IRI and MRI
(:func:`roadfrf.assessment.iri_paths.iri_wheel_paths`); one elevation, its
IRI (:func:`roadfrf.assessment.roughness.iri`) with the rows that have no
elevation left out.
"""

from __future__ import annotations

import sys

import numpy as np

from ..errors import InputError
from .common import PROG, distinct_outputs, lower_first, out_file

__all__ = ["run_iri"]


def run_iri(args) -> int:
    """``roadfrf iri``: the IRI report of a profile file.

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
    from ..assessment.roughness import MAX_GAP_M, iri
    from ..io.tables import read_profile_file, write_iri

    out = out_file(args.out)
    distinct_outputs({"--out": args.out}, {f"profile {args.profile}": args.profile})
    from ..io.formats import is_parquet, read_parquet_profile

    reader = read_parquet_profile if is_parquet(args.profile) else read_profile_file
    columns = reader(args.profile)  # the file read once; Parquet as estimate --format writes
    if "paths" in columns:  # two wheel paths: their IRI and MRI (assessment.iri_paths)
        return _iri_wheel_paths(args, out, *columns["paths"])
    distance, elevation = columns["profile"]
    positions = columns["positions"]
    if positions is not None:  # every row's position, the stops' included
        positions = (distance, *positions)
    known = np.isfinite(elevation)  # an empty field: no estimate there, left out
    if not known.all():
        print(
            f"{PROG}: warning: {args.profile}: {int(np.sum(~known))} of {known.size} rows have "
            f"no elevation and are left out; where they span more than {MAX_GAP_M:g} m the "
            "report has no IRI.",
            file=sys.stderr,
        )
        distance, elevation = distance[known], elevation[known]
    try:
        table = iri(
            distance,
            elevation,
            segment_m=args.segment,
            last_segment=args.last_segment,
            smooth_250mm=getattr(args, "smooth_250mm", True),
        )
    except InputError as exc:
        raise InputError(f"{args.profile}: {lower_first(str(exc))}") from None
    for warning in table.warnings:
        print(f"{PROG}: warning: {args.profile}: {lower_first(warning)}", file=sys.stderr)
    if positions is not None:  # segment start and end positions, as estimate --report has
        from ..assessment.report import segment_positions

        located = np.isfinite(positions[1]) & np.isfinite(positions[2])
        positions = segment_positions(*(p[located] for p in positions), table.start_m, table.end_m)
    write_iri(out, table, positions=positions)
    print(out)
    with_data = int(np.sum(np.isfinite(table.iri_m_km)))
    print(f"overall IRI {table.overall_iri_m_km:.3f} m/km over {with_data} segments")
    return 0


def _iri_wheel_paths(args, out, distance, left, right) -> int:
    """``roadfrf iri`` of a profile with ``left`` and ``right`` wheel paths."""
    from ..assessment.iri_paths import iri_wheel_paths
    from ..io.tables import write_iri

    try:
        table = iri_wheel_paths(
            distance,
            left,
            right,
            segment_m=args.segment,
            last_segment=args.last_segment,
            smooth_250mm=getattr(args, "smooth_250mm", True),
        )
    except InputError as exc:
        raise InputError(f"{args.profile}: {lower_first(str(exc))}") from None
    for warning in table.warnings:
        print(f"{PROG}: warning: {args.profile}: {lower_first(warning)}", file=sys.stderr)
    write_iri(out, table)
    print(out)
    with_data = int(np.sum(np.isfinite(table.mri_m_km)))
    print(f"overall MRI {table.overall_mri_m_km:.3f} m/km over {with_data} segments")
    return 0
