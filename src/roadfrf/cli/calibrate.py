"""What ``roadfrf calibrate`` does with its options: the hump, the passes, the verdict.

The hump is the cosine of ``--hump-height`` and ``--hump-length``, a
trapezoid (``--hump-shape trapezoid --hump-ramp R``) or a measured shape
(``--hump-profile HUMP.csv``). The recordings are hump tests, one per file,
or with ``--find-humps`` one drive whose passes are found
(:mod:`roadfrf.calibration.find_humps`). The passes used, and why others were left
out, go to stderr; an FRF that does not explain its data
(:mod:`roadfrf.calibration.verdict`) is refused unless ``--force``.
"""

from __future__ import annotations

import sys

import numpy as np

from ..errors import InputError
from .common import check_live, distinct_outputs, in_flags, out_file

__all__ = ["calibrate_command", "refusal", "shape_from_options", "warn_if_forced"]

PROG = "roadfrf"


def shape_from_options(args):
    """The hump of the command's options (module docstring).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed ``calibrate`` options.

    Returns
    -------
    CosineHump, TrapezoidHump or MeasuredHump
        The hump.

    Raises
    ------
    InputError
        When the options describe no hump or contradict each other.
    """
    from ..io.humpfile import read_hump_profile
    from ..model.hump_shapes import CosineHump, TrapezoidHump

    if args.hump_profile is not None:
        if args.hump_height is not None or args.hump_length is not None:
            raise InputError(
                "--hump-profile gives the hump's shape and size; leave out --hump-height and "
                "--hump-length."
            )
        shape = read_hump_profile(args.hump_profile)
        if shape.levelled_ends_m > 0:
            print(
                f"{PROG}: warning: {args.hump_profile}: its ends lie "
                f"{shape.levelled_ends_m:.3g} m off the level road; taken as 0.",
                file=sys.stderr,
            )
        return shape
    if args.hump_height is None or args.hump_length is None:
        missing = "--hump-height" if args.hump_height is None else "--hump-length"
        raise InputError(
            f"{missing} is missing; give the hump's height and length (m), or its measured "
            "shape with --hump-profile."
        )
    if args.hump_shape == "trapezoid":
        if args.hump_ramp is None:
            raise InputError("--hump-shape trapezoid needs --hump-ramp, each ramp's length (m).")
        return _named(lambda: TrapezoidHump(args.hump_height, args.hump_length, args.hump_ramp))
    if args.hump_ramp is not None:
        raise InputError("--hump-ramp is for --hump-shape trapezoid; the cosine has no ramps.")
    return _named(lambda: CosineHump(args.hump_height, args.hump_length))


def _named(build):
    """``build()``, its errors shown under the command's option names."""
    try:
        return build()
    except InputError as exc:
        raise InputError(in_flags(exc), parameter=exc.parameter) from None


def calibrate_command(args, recordings):
    """The FRF the command's options ask for (module docstring).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed ``calibrate`` options.
    recordings : list of Recording
        The recordings read from the command's files.

    Returns
    -------
    FRF
        The identified FRF, its verdict in ``info.verdict``.

    Raises
    ------
    InputError
        One sentence naming the file or option, for any unusable input or
        an FRF that does not explain its data without ``--force``.
    """
    from ..calibration.dispatch import calibrate
    from ..calibration.drive_fit import calibrate_drive
    from ..calibration.verdict import UnexplainedData

    sensors = None if args.sensors is None else [s.strip() for s in args.sensors.split(",")]
    if getattr(args, "from_drives", False):
        from .from_drives import from_drives_command

        return from_drives_command(args, recordings, sensors)
    if getattr(args, "update", None) is not None:
        raise InputError("--update refines a calibration from drives; it needs --from-drives.")
    if sensors is not None:
        _say_fixed(sensors)
    if args.reference_profile is not None:
        return _from_profile(args, recordings, sensors)
    shape = shape_from_options(args)
    try:
        if args.find_humps:
            if len(recordings) != 1:
                raise InputError(
                    f"--find-humps takes one drive; {len(recordings)} files were given."
                )
            frf, search = calibrate_drive(
                recordings[0],
                wheelbase_m=args.wheelbase,
                hump_shape=shape,
                method=args.method,
                sensors=sensors,
                speed_m_s=args.speed,
                force=args.force,
            )
            _report_passes(frf.info.passes or [])
            _report_ratios(frf.info.drive_ratios)
            _report_tyres((frf.info.halfcar or {}).get("tyre_damping_test"))
        else:
            if args.speed is not None:
                raise InputError(
                    "--speed is for a drive (--find-humps); a hump test carries its speed column."
                )
            frf = calibrate(
                recordings,
                wheelbase_m=args.wheelbase,
                hump_shape=shape,
                method=args.method,
                sensors=sensors,
                force=args.force,
            )
    except UnexplainedData as exc:
        raise refusal(exc) from None
    except InputError as exc:
        raise InputError(in_flags(exc), parameter=exc.parameter) from None
    warn_if_forced(frf)
    return frf


def refusal(exc) -> InputError:
    """The command's sentence for a calibration its verdict refused.

    Parameters
    ----------
    exc : roadfrf.calibration.verdict.UnexplainedData
        The library's refusal.

    Returns
    -------
    InputError
        The same sentence, with the way out (``--force``).
    """
    return InputError(f"{str(exc)[:-1]}; check them, or write the FRF anyway with --force.")


def warn_if_forced(frf) -> None:
    """A ``roadfrf: warning:`` line when ``--force`` wrote an FRF its verdict refused.

    Parameters
    ----------
    frf : FRF
        The calibrated FRF, its verdict in ``info.verdict``.
    """
    verdict = frf.info.verdict or {}
    if verdict and not verdict["accepted"]:
        print(
            f"{PROG}: warning: written with --force although {verdict['reason']}.",
            file=sys.stderr,
        )


def _say_fixed(sensors) -> None:
    """What a calibration from the body channel alone cannot tell, on stderr."""
    if tuple(sensors) == ("body",):
        from ..calibration.halfcar_fit import BODY_ONLY_FIXED

        f = BODY_ONLY_FIXED
        held = (
            f"axle masses {f['rear_axle_mass_kg']:g} (rear) and {f['front_axle_mass_kg']:g} "
            f"(front) kg, tyre stiffness {f['rear_tyre_n_m']:g} N/m, no tyre damping"
        )
        print(
            f"{PROG}: warning: body sensor alone: the body's modes (pitch inertia, springs, "
            "dampers, centre of mass) are identified; the axle masses and tyres, which the "
            f"body hardly feels, are held at a typical car's values per kg of body ({held}).",
            file=sys.stderr,
        )


def _report_passes(passes) -> None:
    """Which passes were used, at which speeds, and why others were left out."""
    for p in passes:
        what = "used" if p["used"] else f"left out: {p['reason']}"
        print(
            f"{PROG}: pass at t = {p['time_s']:.2f} s, {abs(p['speed_m_s']):.3g} m/s, matched "
            f"filter {p['level']:.3g}: {what}",
            file=sys.stderr,
        )


def _report_ratios(ratios) -> None:
    """How much steady driving the ratios between the channels came from (find_humps)."""
    if ratios:
        seconds = 0.5 * ratios["window_s"] * (sum(ratios["windows"]) + len(ratios["windows"]))
        speeds = ", ".join(f"{abs(v):.3g}" for v in ratios["speeds_m_s"])
        print(
            f"{PROG}: the car also fitted to the ratios between its channels over "
            f"{seconds:.0f} s of steady driving at {speeds} m/s",
            file=sys.stderr,
        )


def _report_tyres(test) -> None:
    """Whether the passes showed the tyres' damping (find_humps, the half car's F-test)."""
    if test:
        said = (
            "held at none: it would add a phase lead that a common shift of the passes, "
            "found in a drive with no timing of their own, explains as well"
            if test["held"]
            else "fitted: the passes need more than a common shift of their timing"
        )
        print(
            f"{PROG}: the tyres' damping {said} (F = {test['F']:.3g}, "
            f"{test['needed']:.3g} would show it)",
            file=sys.stderr,
        )


def _from_profile(args, recordings, sensors):
    """``--reference-profile``: the FRF from one drive over a measured profile."""
    from pathlib import Path

    from ..calibration.reference import calibrate_reference
    from ..calibration.verdict import UnexplainedData
    from ..io.tables import read_profile

    for value, flag in (
        (args.find_humps, "--find-humps"),
        (args.hump_profile, "--hump-profile"),
        (args.hump_height, "--hump-height"),
        (args.hump_length, "--hump-length"),
        (args.hump_ramp, "--hump-ramp"),
    ):
        if value not in (None, False):
            raise InputError(
                f"{flag} describes a hump; --reference-profile calibrates without one."
            )
    if len(recordings) != 1:
        raise InputError(
            f"--reference-profile takes one drive over the profiled road; {len(recordings)} "
            "files were given."
        )
    distance, elevation = read_profile(args.reference_profile)
    try:
        frf = calibrate_reference(
            recordings[0],
            distance,
            elevation,
            wheelbase_m=args.wheelbase,
            method=args.method,
            sensors=sensors,
            speed_m_s=args.speed,
            source=Path(args.reference_profile).name,
            force=args.force,
        )
    except UnexplainedData as exc:
        raise refusal(exc) from None
    except InputError as exc:
        raise InputError(in_flags(exc), parameter=exc.parameter) from None
    ref = frf.info.reference
    h1 = ref.get("h1_difference")
    print(
        f"{PROG}: {recordings[0].source} placed on {ref['profile']} at offset "
        f"{ref['offset_m']:.3f} m, {ref['seconds_used']:.3g} s used; H1 (Welch) estimate "
        + ("not coherent anywhere" if h1 is None else f"within {h1:.1%} of the fitted FRF")
        + " where coherent.",
        file=sys.stderr,
    )
    return frf


def run_calibrate(args) -> int:
    """``roadfrf calibrate``: the FRF of hump tests, a drive's passes or a profiled road.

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
    from ..io.frffile import export_uff, save_frf
    from ..io.tables import read_recording

    out = out_file(args.out)
    uff = out_file(args.uff) if args.uff else None
    distinct_outputs(
        {"--out": args.out, "--uff": args.uff}, {f"hump test {p}": p for p in args.humps}
    )
    if uff is not None:
        import importlib.util

        if importlib.util.find_spec("pyuff") is None:
            raise InputError("--uff needs the optional package pyuff (pip install roadfrf[uff]).")
    recordings = [read_recording(p) for p in args.humps]
    for rec in recordings:
        check_live(rec, rec.sensors, "remove the column from every hump test")
    from ..calibration.progress import shown
    from .calibrate import calibrate_command

    with shown(sys.stderr.isatty()):  # a progress line on a terminal, none in a pipe or a log
        frf = calibrate_command(args, recordings)
    save_frf(out, frf)  # first: it refuses an FRF it cannot store before writing anything
    if uff is not None:
        hi = min(frf.band_hz[1], recordings[0].fs_hz / 2)
        export_uff(uff, frf, np.linspace(0.0, hi, 1 + int(round(hi / 0.05))))
    print(out)
    if uff is not None:
        print(uff)
    return 0
