"""What each ``roadfrf`` command does, once its arguments are parsed.

One ``_cmd_*`` function per command, each taking the parsed arguments and
returning the exit status: it checks its outputs before any work, calls the
library and writes through :mod:`roadfrf.io`, :mod:`roadfrf.io.frffile` and
:mod:`roadfrf.io.formats`. The parser is :mod:`roadfrf.cli.parser`; running a
command as one transaction, with its messages, is :func:`roadfrf.cli.main`.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.atomic import make_folder
from ..io.targets import check_folder, check_target

PROG = "roadfrf"


def _out_folder(path: str) -> Path:
    """An output file, checked before any work (see :func:`roadfrf.io.targets.check_target`)."""
    check_target(path)
    return Path(path)


def _same_file(a, b) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist (yet)
        return os.path.abspath(a) == os.path.abspath(b)


def _distinct_outputs(outputs: dict[str, str | None], inputs: dict[str, str]) -> None:
    """No output may overwrite an input, and no two outputs may be one file."""
    named = [(opt, path) for opt, path in outputs.items() if path is not None]
    for i, (opt, path) in enumerate(named):
        for what, source in inputs.items():
            if _same_file(path, source):
                raise InputError(
                    f"{opt} {path}: is also the input {what}; "
                    "an output must not overwrite an input."
                )
        for opt2, path2 in named[i + 1 :]:
            if _same_file(path, path2):
                raise InputError(
                    f"{opt} and {opt2} both name {path}; different files are required."
                )


#: Largest record the simulator is asked for (samples per channel); beyond it
#: memory, not the input, would decide the outcome.
MAX_SIM_SAMPLES = 2_000_000
#: Longest simulated road (m).
MAX_ROAD_M = 100_000.0


def _check_samples(what: str, duration_s: float, fs_hz: float) -> None:
    n = duration_s * fs_hz
    if n > MAX_SIM_SAMPLES:
        raise InputError(
            f"{what} at --fs {fs_hz:g} Hz needs {n:.3g} samples per record; at most "
            f"{MAX_SIM_SAMPLES:,} are allowed "
            "(use a faster speed, a shorter length or a lower --fs)."
        )
    if n < 2:
        raise InputError(
            f"{what} at --fs {fs_hz:g} Hz gives {n:.3g} samples per record; at least 2 are "
            "required (use a higher rate)."
        )


def _check_hump_args(args, wheelbase_m: float) -> Path:
    """The arguments of ``roadfrf simulate hump``, checked before any work.

    Non-zero plausible ``--speeds``, a plausible ``--fs``, and a record of
    ``(L + l) / |v| + 8`` s per speed (both wheels over the hump, then the
    8 s of settling the simulators record) within :data:`MAX_SIM_SAMPLES`.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments.
    wheelbase_m : float
        The simulated car's wheelbase ``L`` (m).

    Returns
    -------
    Path
        The ``--out-dir`` folder, checked (see :func:`roadfrf.io.targets.check_folder`).
    """
    from ..limits import HUMP_SPEED_MAX_M_S, check_rate, check_speed

    out = check_folder(args.out_dir)
    speeds = args.speeds
    if any(v == 0 for v in speeds):
        raise InputError(
            "--speeds: 0 m/s is not a speed a car can cross a hump at; use non-zero values."
        )
    check_speed(speeds, "--speeds", limit_m_s=HUMP_SPEED_MAX_M_S)
    check_rate(args.fs, "--fs")
    for v in speeds:
        _check_samples(
            f"--speeds {v:g} m/s", (wheelbase_m + args.hump_length) / abs(v) + 8.0, args.fs
        )
    return out


def _check_drive_args(args) -> tuple[Path, Path | None]:
    """The arguments of ``roadfrf simulate drive``, checked before any work.

    Distinct writable ``--out`` and ``--truth``, plausible speeds and
    ``--fs``, at most :data:`MAX_ROAD_M` of road, and a record of
    ``2 L / |v0 + v1|`` s within :data:`MAX_SIM_SAMPLES`.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments.

    Returns
    -------
    out : Path
        The recording to write.
    truth : Path or None
        The true profile to write, when ``--truth`` is given.
    """
    from ..limits import check_rate, check_speed

    out = _out_folder(args.out)
    truth_path = _out_folder(args.truth) if args.truth else None
    _distinct_outputs({"--out": args.out, "--truth": args.truth}, {})
    check_speed(args.speed, "--speed")
    if args.end_speed is not None:
        check_speed(args.end_speed, "--end-speed")
    check_rate(args.fs, "--fs")
    if args.length > MAX_ROAD_M:
        raise InputError(
            f"--length {args.length:g} m: at most {MAX_ROAD_M:g} m of road are simulated."
        )
    end = args.speed if args.end_speed is None else args.end_speed
    if end * args.speed > 0:
        _check_samples(
            f"--length {args.length:g} m at {args.speed:g} m/s",
            2 * args.length / abs(args.speed + end),
            args.fs,
        )
    return out, truth_path


def _hump_keywords(args, seed: np.random.SeedSequence) -> dict:
    """The keywords of :func:`~roadfrf.simulation.simulate_hump` from the options.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments of ``roadfrf simulate hump``.
    seed : numpy.random.SeedSequence
        The pass's own seed, for its noise.

    Returns
    -------
    dict
        ``fs_hz``, ``hump_height_m``, ``hump_length_m``, ``noise``, ``seed``
        and ``scheme``.
    """
    return dict(
        fs_hz=args.fs,
        hump_height_m=args.hump_height,
        hump_length_m=args.hump_length,
        noise=args.noise,
        seed=np.random.default_rng(seed),
        scheme=args.scheme,
    )


def _drive_keywords(args, seed: np.random.SeedSequence) -> dict:
    """The keywords of :func:`~roadfrf.simulation.simulate_drive` from the options.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments of ``roadfrf simulate drive``.
    seed : numpy.random.SeedSequence
        The seed of the drive's noise.

    Returns
    -------
    dict
        ``road_length_m``, ``speed_m_s``, ``end_speed_m_s``, ``fs_hz``,
        ``noise``, ``seed`` and ``scheme``.
    """
    return dict(
        road_length_m=args.length,
        speed_m_s=args.speed,
        end_speed_m_s=args.end_speed,
        fs_hz=args.fs,
        noise=args.noise,
        seed=np.random.default_rng(seed),
        scheme=args.scheme,
    )


def _write_drive(out: Path, truth_path: Path | None, rec, truth, note: str) -> int:
    """Write a simulated drive and, when asked, its true profile; print their paths.

    Parameters
    ----------
    out : Path
        The recording CSV.
    truth_path : Path or None
        The profile CSV, or ``None`` for none.
    rec : Recording
        The simulated drive.
    truth : Profile
        Its true road.
    note : str
        The recording's comment line.

    Returns
    -------
    int
        The exit status, 0.
    """
    from ..io.tables import write_profile, write_recording

    write_recording(out, rec, comments=[note])
    if truth_path is not None:
        write_profile(truth_path, truth)
    print(out)
    if truth_path is not None:
        print(truth_path)
    return 0


# --------------------------------------------------------------------------
# simulate


def _cmd_simulate_hump(args) -> int:
    from ..io.tables import write_recording
    from ..model.vehicle import HalfCar
    from ..simulation.recordings import simulate_hump

    car = HalfCar.paper()
    out = _check_hump_args(args, car.wheelbase_m)
    speeds = args.speeds
    seeds = np.random.SeedSequence(args.seed).spawn(len(speeds))
    records = [
        simulate_hump(
            car,
            v,
            **_hump_keywords(args, s),
        )
        for v, s in zip(speeds, seeds, strict=True)
    ]
    out = make_folder(out)  # part of the command's outputs: removed again if they are
    for i, (v, rec) in enumerate(zip(speeds, records, strict=True)):
        name = out / f"hump_{i + 1:02d}_{v:+g}ms.csv".replace("+", "p").replace("-", "m")
        write_recording(
            name,
            rec,
            comments=[
                f"roadfrf simulated hump test: paper half car, speed {v:g} m/s, "
                f"hump {args.hump_height:g} m x {args.hump_length:g} m, "
                f"noise {args.noise:g}, seed {args.seed}",
                "t = 0 when the leading wheel reaches the hump; car at rest before",
            ],
        )
        print(name)
    return 0


def _cmd_simulate_drive(args) -> int:
    from ..model.roads import iso8608_road
    from ..model.vehicle import HalfCar
    from ..simulation.recordings import simulate_drive

    out, truth_path = _check_drive_args(args)
    car = HalfCar.paper()
    road_seed, noise_seed = np.random.SeedSequence(args.seed).spawn(2)
    road = iso8608_road(
        args.road_class,
        road_length_m=args.length + car.wheelbase_m,
        seed=np.random.default_rng(road_seed),
    )
    rec, truth = simulate_drive(
        car,
        road,
        **_drive_keywords(args, noise_seed),
    )
    note = (
        f"roadfrf simulated drive: paper half car, ISO 8608 class {args.road_class.upper()}, "
        f"{args.length:g} m, speed {args.speed:g} m/s, noise {args.noise:g}, seed {args.seed}"
    )
    return _write_drive(out, truth_path, rec, truth, note)


def _cmd_import(args) -> int:
    from ..field.logimport import import_log, output_paths
    from ..io.tables import write_recording

    _out_folder(args.out)
    inputs = {f"log {args.log}": args.log}
    if args.gps is not None:
        inputs[f"--gps {args.gps}"] = args.gps
    _distinct_outputs({"--out": args.out}, inputs)
    result = import_log(
        args.log,
        gps_path=args.gps,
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
        _out_folder(str(path))
    _distinct_outputs({f"--out {p}": str(p) for p in paths}, inputs)
    if len(paths) > 1:
        print(
            f"{PROG}: {args.log}: split at gaps into {len(paths)} recordings: "
            f"{', '.join(map(str, paths))} ({args.out} itself is not written).",
            file=sys.stderr,
        )
    gps = f" and {Path(args.gps).name}" if args.gps else ""
    header = [
        f"roadfrf import of {Path(args.log).name}{gps}; time 0 s is {result.origin}",
        *result.notes,
    ]
    for k, (path, rec) in enumerate(zip(paths, result.recordings, strict=True)):
        part = [f"part {k + 1} of {len(paths)}"] if len(paths) > 1 else []
        write_recording(path, rec, comments=header + part)
        print(path)
    return 0


def _cmd_calibrate(args) -> int:
    from ..io.frffile import export_uff, save_frf
    from ..io.tables import read_recording

    out = _out_folder(args.out)
    uff = _out_folder(args.uff) if args.uff else None
    _distinct_outputs(
        {"--out": args.out, "--uff": args.uff}, {f"hump test {p}": p for p in args.humps}
    )
    if uff is not None:
        import importlib.util

        if importlib.util.find_spec("pyuff") is None:
            raise InputError("--uff needs the optional package pyuff (pip install roadfrf[uff]).")
    recordings = [read_recording(p) for p in args.humps]
    for rec in recordings:
        _check_live(rec, rec.sensors, "remove the column from every hump test")
    from .calibrate import calibrate_command

    frf = calibrate_command(args, recordings)
    save_frf(out, frf)  # first: it refuses an FRF it cannot store before writing anything
    if uff is not None:
        hi = min(frf.band_hz[1], recordings[0].fs_hz / 2)
        export_uff(uff, frf, np.linspace(0.0, hi, 1 + int(round(hi / 0.05))))
    print(out)
    if uff is not None:
        print(uff)
    return 0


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


def _check_live(rec, sensors, remedy: str) -> None:
    """A channel with no real signal is a dead or disconnected accelerometer.

    Constant, stuck on one value in nearly all samples (a few glitches
    aside), or varying by less than any accelerometer's noise: see
    :func:`roadfrf.limits.dead_channel`.
    """
    from ..limits import dead_channel

    for s in sensors:
        why = dead_channel(rec.channels[s])
        if why is not None:
            raise InputError(
                f"{rec.source}: column {s!r} {why}; a working accelerometer is required ({remedy})."
            )


def _cmd_estimate(args) -> int:
    from ..estimation.pipeline import estimate
    from ..io.frffile import load_frf
    from ..io.tables import read_recording

    out = _out_folder(args.out)
    report = _out_folder(args.report) if args.report else None
    _distinct_outputs(
        {"--out": args.out, "--report": args.report},
        {f"drive {args.drive}": args.drive, f"--frf {args.frf}": args.frf},
    )
    if args.speed is not None:
        from ..limits import check_speed

        check_speed(args.speed, "--speed")
    frf = load_frf(args.frf)
    rec = read_recording(args.drive)
    _print_plausibility(rec)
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
    _check_live(
        rec,
        sensors if sensors is not None else [s for s in frf.sensors if s in rec.channels],
        "leave it out with --sensors",
    )
    _check_band(rec, frf, args)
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
    )
    for warning in profile.diagnostics.warnings:
        print(f"{PROG}: warning: {args.drive}: {warning}", file=sys.stderr)
    table = None
    if report is not None:  # computed before anything is written, so a failure leaves nothing
        from ..assessment.report import report as iri_report

        try:
            table = iri_report(
                profile,
                segment_m=args.segment,
                last_segment=args.last_segment,
                n_draws=args.draws,
                level=args.interval,
            )
        except InputError as exc:
            raise InputError(f"--report {args.report}: {_lower_first(str(exc))}") from None
    _write_estimate(args, out, report, profile, table)
    return 0


def _print_plausibility(rec) -> None:
    """A ``roadfrf: warning:`` line per suspicious feature of a recording: km/h, gravity, rate."""
    from ..field.plausibility import recording_warnings

    for warning in recording_warnings(rec):
        print(f"{PROG}: warning: {warning}", file=sys.stderr)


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
            write_parquet(
                report, iri_columns(table), metadata={**doc, "content": "iri report"}
            )
    else:
        write_profile(out, profile)
        write_sidecar(out, {**doc, "content": "profile"})
        if report is not None:
            write_iri(report, table)
            write_sidecar(report, {**doc, "content": "iri report"})
    print(out)
    if report is not None:
        print(report)


def _cmd_iri(args) -> int:
    from ..assessment.roughness import MAX_GAP_M, iri
    from ..io.tables import read_profile, read_profile_positions, write_iri

    out = _out_folder(args.out)
    _distinct_outputs({"--out": args.out}, {f"profile {args.profile}": args.profile})
    from ..io.tables import read_wheel_paths

    paths = read_wheel_paths(args.profile)
    if paths is not None:  # two wheel paths: their IRI and MRI (assessment.iri_paths)
        return _iri_wheel_paths(args, out, *paths)
    distance, elevation = read_profile(args.profile)
    positions = read_profile_positions(args.profile)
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
        table = iri(distance, elevation, segment_m=args.segment, last_segment=args.last_segment)
    except InputError as exc:
        raise InputError(f"{args.profile}: {_lower_first(str(exc))}") from None
    for warning in table.warnings:
        print(f"{PROG}: warning: {args.profile}: {_lower_first(warning)}", file=sys.stderr)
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
            distance, left, right, segment_m=args.segment, last_segment=args.last_segment
        )
    except InputError as exc:
        raise InputError(f"{args.profile}: {_lower_first(str(exc))}") from None
    for warning in table.warnings:
        print(f"{PROG}: warning: {args.profile}: {_lower_first(warning)}", file=sys.stderr)
    write_iri(out, table)
    print(out)
    with_data = int(np.sum(np.isfinite(table.mri_m_km)))
    print(f"overall MRI {table.overall_mri_m_km:.3f} m/km over {with_data} segments")
    return 0


def _lower_first(message: str) -> str:
    """Lower-case a leading word (``The`` -> ``the``, ``FRF`` stays) to follow a prefix."""
    if len(message) > 1 and message[0].isupper() and message[1].islower():
        return message[0].lower() + message[1:]
    return message


def _cmd_reproduce(args) -> int:
    from ..study import reproduce, reproduce_readings

    if args.readings:
        reproduce_readings(check_folder(args.out_dir), readings=args.reading, cases=args.case)
        return 0
    if args.reading or args.case:
        raise InputError("--reading and --case need --readings.", parameter="reading")
    reproduce(check_folder(args.out_dir), figures=not args.no_figures)
    return 0
