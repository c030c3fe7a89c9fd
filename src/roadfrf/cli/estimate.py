"""``roadfrf estimate``: the road profile of a drive, and its IRI report.

The drive and the FRF are read once and checked against each other (the
band they share, live channels), the profile is
:func:`roadfrf.estimate`'s and the report :func:`roadfrf.report`'s; both
are written with their provenance.
"""

from __future__ import annotations

import sys
import warnings

import numpy as np

from ..errors import InputError
from .common import PROG, check_live, distinct_outputs, lower_first, out_file, print_plausibility

__all__ = ["run_estimate"]


def _check_band(rec, frf, args) -> None:
    """The drive must hold frequencies where the FRF is trusted and road waves of 0.7-50 m lie.

    At speed ``v`` those waves are ``|v| / 50`` to ``|v| / 0.7`` Hz; a record
    sampled too slowly (or an FRF fitted only above them) leaves nothing to invert.
    """
    from ..estimation.kernel import EVALUATION_BAND_M, NOISE_BAND_HZ

    v = rec.speed_m_s if args.speed is None else np.array([args.speed])
    if v is None or np.any(v == 0) or np.any(np.sign(v) != np.sign(v[0])):
        return  # estimate() explains what is wrong with the speed
    speed = np.abs(v)
    trusted = (frf.band_hz[0], min(frf.band_hz[1], NOISE_BAND_HZ))
    waves = (speed.min() / EVALUATION_BAND_M[1], speed.max() / EVALUATION_BAND_M[0])
    lo = max(trusted[0], waves[0])
    hi = min(trusted[1], waves[1], rec.fs_hz / 2)
    if not hi > lo:
        at = f"{speed.min():g}" if np.ptp(speed) == 0 else f"{speed.min():g} to {speed.max():g}"
        raise InputError(
            f"{args.drive}: nothing to invert, since road waves of {EVALUATION_BAND_M[0]:g} to "
            f"{EVALUATION_BAND_M[1]:g} m at {at} m/s lie at {waves[0]:.3g} to {waves[1]:.3g} Hz, "
            f"the record resolves up to {rec.fs_hz / 2:.3g} Hz and {args.frf} is used from "
            f"{trusted[0]:g} to {trusted[1]:g} Hz; all three must overlap."
        )


def run_estimate(args) -> int:
    """``roadfrf estimate``: a drive's road profile and, with ``--report``, its IRI report.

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
    from ..estimation.pipeline import estimate
    from ..io.frffile import load_frf
    from ..io.tables import read_recording

    out = out_file(args.out)
    report = out_file(args.report) if args.report else None
    distinct_outputs(
        {"--out": args.out, "--report": args.report},
        {f"drive {args.drive}": args.drive, f"--frf {args.frf}": args.frf},
    )
    if args.speed is not None:
        from ..limits import check_speed

        check_speed(args.speed, "--speed")
    from ..progress import stage

    frf = load_frf(args.frf)
    _check_verdict(frf, args)
    stage("reading the drive")
    rec = read_recording(args.drive)
    print_plausibility(rec)
    sensors = None
    if args.sensors is not None:
        sensors = [s.strip() for s in args.sensors.split(",") if s.strip()]
        if not sensors:
            raise InputError("--sensors: the list is empty; name sensors such as body,rear_axle.")
        twice = next((s for s in sensors if sensors.count(s) > 1), None)
        if twice is not None:
            raise InputError(f"--sensors: {twice!r} is named twice; name each sensor once.")
        for s in sensors:
            if s not in frf.sensors:
                raise InputError(
                    f"--sensors: {s!r} is not in {args.frf} (it has {', '.join(frf.sensors)})."
                )
            if s not in rec.channels:
                raise InputError(
                    f"--sensors: {s!r} is not in {args.drive} (it has {', '.join(rec.sensors)})."
                )
    check_live(
        rec,
        sensors if sensors is not None else [s for s in frf.sensors if s in rec.channels],
        "leave it out with --sensors",
    )
    _check_band(rec, frf, args)
    from ..calibration.verdict import RefusedFRFWarning

    stage("the road profile")
    with warnings.catch_warnings():  # said once above, in the command's words
        warnings.simplefilter("ignore", RefusedFRFWarning)
        profile = estimate(
            rec,
            frf,
            speed_m_s=args.speed,
            sensors=sensors,
            online=args.online,
            online_method=args.online_method,
            regularization=args.regularization,
            parameter_choice=args.parameter_choice,
            form=args.form,
            speed_check=args.speed_check,
            force=True,
            strict=args.strict,
        )
    for warning in profile.diagnostics.warnings:
        print(f"{PROG}: warning: {args.drive}: {warning}", file=sys.stderr)
    table = None
    if report is not None:  # computed before anything is written, so a failure leaves nothing
        from ..assessment.report import interval_absence
        from ..assessment.report import report as iri_report

        stage("the IRI report")
        try:
            table = iri_report(
                profile,
                segment_m=args.segment,
                last_segment=args.last_segment,
                n_draws=args.draws,
                level=args.interval,
            )
        except InputError as exc:
            raise InputError(f"--report {args.report}: {lower_first(str(exc))}") from None
        absent = interval_absence(profile, args.draws)
        if absent is not None:
            print(f"{PROG}: warning: {args.report}: {absent}", file=sys.stderr)
    stage("writing")
    _write_estimate(args, out, report, profile, table)
    return 0


def _check_verdict(frf, args) -> None:
    """Refuse an FRF its verdict refused unless ``--force``; with it, one warning line."""
    from ..calibration.verdict import check_refused

    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        check_refused(frf, args.force, name=args.frf, flag="--force")
    for w in seen:
        print(f"{PROG}: warning: {w.message}.", file=sys.stderr)


def _write_estimate(args, out, report, profile, table) -> None:
    """The profile and the report in ``--format``, with their provenance."""
    from ..io.formats import provenance, write_parquet, write_sidecar
    from ..io.tables import iri_columns, profile_columns, write_iri, write_profile

    doc = provenance(
        command=[PROG, *args.argv],
        inputs={"drive": args.drive, "frf": args.frf},
        diagnostics=profile.diagnostics,
    )
    if args.format == "parquet":
        write_parquet(out, profile_columns(profile), metadata={**doc, "content": "profile"})
        if report is not None:
            write_parquet(report, iri_columns(table), metadata={**doc, "content": "iri report"})
    else:
        write_profile(out, profile)
        write_sidecar(out, {**doc, "content": "profile"})
        if report is not None:
            write_iri(report, table)
            write_sidecar(report, {**doc, "content": "iri report"})
    print(out)
    if report is not None:
        print(report)
