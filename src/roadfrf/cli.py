"""The ``roadfrf`` command line: thin wrappers around the library.

``main(argv=None)`` returns the exit status: 0 on success, 2 on bad input
with one sentence on stderr and nothing written, 1 on an unexpected error.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import os
import re
import signal
import sys
import warnings
from io import StringIO
from pathlib import Path

import numpy as np

from .errors import InputError, RoadFRFError
from .files import OutputSet, check_folder, check_target, handle_signals, make_folder

__all__ = ["main"]

PROG = "roadfrf"


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad option in one line and exits with status 2."""

    def error(self, message: str):  # noqa: D401 - argparse API
        raise InputError(f"{message} (see '{self.prog} --help').")


def _float_list(text: str) -> list[float]:
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a comma-separated list of numbers such as 20,15,-3"
        ) from None
    if not values:
        raise argparse.ArgumentTypeError("the list is empty; give numbers such as 20,15,-3")
    if not all(np.isfinite(values)):
        raise argparse.ArgumentTypeError(f"{text!r} holds a value that is not a finite number")
    return values


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not np.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def _positive(text: str) -> float:
    value = _finite(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be > 0")
    return value


def _nonnegative(text: str) -> float:
    value = _finite(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 0")
    return value


def _nonzero(text: str) -> float:
    value = _finite(text)
    if value == 0:
        raise argparse.ArgumentTypeError(
            "0 m/s is not a speed a drive can have; use a non-zero value"
        )
    return value


def _road_class(text: str) -> str:
    from .roads import ISO8608_GD_N0_M3

    letter = text.strip().upper()
    if letter not in ISO8608_GD_N0_M3:
        raise argparse.ArgumentTypeError(
            f"unknown road class {text!r}; allowed: {', '.join(ISO8608_GD_N0_M3)}"
        )
    return letter


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be an integer >= 0")
    return value


def _out_folder(path: str) -> Path:
    """An output file, checked before any work (see :func:`roadfrf.files.check_target`)."""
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


# --------------------------------------------------------------------------
# simulate


def _cmd_simulate_hump(args) -> int:
    from .io import write_recording
    from .limits import HUMP_SPEED_MAX_M_S, check_rate, check_speed
    from .simulate import simulate_hump
    from .vehicle import HalfCar

    out = check_folder(args.out_dir)
    speeds = args.speeds
    if any(v == 0 for v in speeds):
        raise InputError(
            "--speeds: 0 m/s is not a speed a car can cross a hump at; use non-zero values."
        )
    check_speed(speeds, "--speeds", limit_m_s=HUMP_SPEED_MAX_M_S)
    check_rate(args.fs, "--fs")
    car = HalfCar.paper()
    for v in speeds:
        _check_samples(
            # both wheels over the hump, then the 8 s of settling simulate_hump records
            f"--speeds {v:g} m/s",
            (car.wheelbase_m + args.hump_length) / abs(v) + 8.0,
            args.fs,
        )
    seeds = np.random.SeedSequence(args.seed).spawn(len(speeds))
    records = [
        simulate_hump(
            car,
            v,
            fs_hz=args.fs,
            hump_height_m=args.hump_height,
            hump_length_m=args.hump_length,
            noise=args.noise,
            seed=np.random.default_rng(s),
            scheme=args.scheme,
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
    from .io import write_profile, write_recording
    from .roads import iso8608_road
    from .simulate import simulate_drive
    from .vehicle import HalfCar

    out = _out_folder(args.out)
    truth_path = _out_folder(args.truth) if args.truth else None
    _distinct_outputs({"--out": args.out, "--truth": args.truth}, {})
    from .limits import check_rate, check_speed

    check_speed(args.speed, "--speed")
    if args.end_speed is not None:
        check_speed(args.end_speed, "--end-speed")
    check_rate(args.fs, "--fs")
    if args.length > MAX_ROAD_M:
        raise InputError(
            f"--length {args.length:g} m: at most {MAX_ROAD_M:g} m of road are simulated."
        )
    car = HalfCar.paper()
    end = args.speed if args.end_speed is None else args.end_speed
    if end * args.speed > 0:
        _check_samples(
            f"--length {args.length:g} m at {args.speed:g} m/s",
            2 * args.length / abs(args.speed + end),
            args.fs,
        )
    road_seed, noise_seed = np.random.SeedSequence(args.seed).spawn(2)
    road = iso8608_road(
        args.road_class,
        road_length_m=args.length + car.wheelbase_m,
        seed=np.random.default_rng(road_seed),
    )
    rec, truth = simulate_drive(
        car,
        road,
        road_length_m=args.length,
        speed_m_s=args.speed,
        end_speed_m_s=args.end_speed,
        fs_hz=args.fs,
        noise=args.noise,
        seed=np.random.default_rng(noise_seed),
        scheme=args.scheme,
    )
    note = (
        f"roadfrf simulated drive: paper half car, ISO 8608 class {args.road_class.upper()}, "
        f"{args.length:g} m, speed {args.speed:g} m/s, noise {args.noise:g}, seed {args.seed}"
    )
    write_recording(out, rec, comments=[note])
    if truth_path is not None:
        write_profile(truth_path, truth)
    print(out)
    if truth_path is not None:
        print(truth_path)
    return 0


# --------------------------------------------------------------------------
# the parser


EXAMPLES = {
    "simulate hump": (
        "roadfrf simulate hump --speeds 20,17,15,13,11,7,5,-3 --noise 0.05 --seed 1 --out-dir humps"
    ),
    "simulate drive": (
        "roadfrf simulate drive --road-class A --length 1600 --speed 10 --noise 0.05 --seed 2 "
        "--out drive.csv --truth truth.csv"
    ),
    "calibrate": (
        "roadfrf calibrate humps/*.csv --wheelbase 3.2 --hump-height 0.02 --hump-length 0.5 "
        "--out car.frf"
    ),
    "estimate": "roadfrf estimate drive.csv --frf car.frf --out profile.csv --report iri.csv",
    "iri": "roadfrf iri profile.csv --segment 100 --out iri.csv",
    "reproduce": "roadfrf reproduce --out-dir study",
    "import": "roadfrf import accel.csv --gps gps.csv --sensor body --out drive.csv",
}


def _sub(subparsers, name: str, key: str, help_: str) -> argparse.ArgumentParser:
    return subparsers.add_parser(
        name,
        help=help_,
        description=help_,
        epilog=f"example:\n  {EXAMPLES[key]}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every sub-command."""
    parser = _Parser(
        prog=PROG,
        description="Road profile and roughness from a car's accelerometers and its FRF.",
        epilog="examples:\n" + "\n".join(f"  {e}" for e in EXAMPLES.values()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    sim = sub.add_parser("simulate", help="simulate hump tests or a drive of the paper's car")
    sim_sub = sim.add_subparsers(dest="what", metavar="WHAT", parser_class=_Parser)
    hump = _sub(sim_sub, "hump", "simulate hump", "Simulate hump tests, one CSV per speed.")
    hump.add_argument(
        "--speeds", type=_float_list, required=True, help="signed speeds (m/s), comma-separated"
    )
    hump.add_argument(
        "--noise", type=_nonnegative, default=0.05, help="noise level (fraction, default 0.05)"
    )
    hump.add_argument("--seed", type=_seed, default=0, help="random seed (integer >= 0, default 0)")
    hump.add_argument("--out-dir", required=True, help="folder for the CSV files")
    hump.add_argument("--fs", type=_positive, default=400.0, help="sampling rate (Hz, default 400)")
    hump.add_argument(
        "--hump-height", type=_positive, default=0.02, help="hump height (m, default 0.02)"
    )
    hump.add_argument(
        "--hump-length", type=_positive, default=0.5, help="hump length (m, default 0.5)"
    )
    hump.add_argument(
        "--scheme",
        choices=("foh", "newmark"),
        default="foh",
        help="integration scheme (default foh, exact for a linear input between samples)",
    )
    hump.set_defaults(run=_cmd_simulate_hump)

    drive = _sub(
        sim_sub, "drive", "simulate drive", "Simulate a drive over an ISO 8608 random road."
    )
    drive.add_argument(
        "--road-class", type=_road_class, default="A", help="ISO 8608 class A-H (default A)"
    )
    drive.add_argument(
        "--length", type=_positive, default=1600.0, help="road length (m, default 1600)"
    )
    drive.add_argument(
        "--speed", type=_nonzero, default=10.0, help="signed speed (m/s, default 10)"
    )
    drive.add_argument(
        "--end-speed",
        type=_nonzero,
        default=None,
        help="speed at the end (m/s): the speed changes linearly from --speed to it",
    )
    drive.add_argument(
        "--noise", type=_nonnegative, default=0.05, help="noise level (fraction, default 0.05)"
    )
    drive.add_argument(
        "--seed", type=_seed, default=0, help="random seed (integer >= 0, default 0)"
    )
    drive.add_argument(
        "--fs", type=_positive, default=400.0, help="sampling rate (Hz, default 400)"
    )
    drive.add_argument(
        "--scheme", choices=("foh", "newmark"), default="foh", help="integration scheme"
    )
    drive.add_argument("--out", required=True, help="recording CSV to write")
    drive.add_argument(
        "--truth", default=None, help="profile CSV of the true rear-track road to write"
    )
    drive.set_defaults(run=_cmd_simulate_drive)

    _add_analysis_commands(sub)
    _add_import_command(sub)
    return parser


def _add_analysis_commands(sub) -> None:
    """calibrate, estimate, iri and reproduce."""
    cal = _sub(
        sub, "calibrate", "calibrate", "Identify the car's FRF from hump tests (one CSV per test)."
    )
    cal.add_argument(
        "humps", nargs="+", metavar="HUMP.csv", help="hump recordings with a 'speed' column"
    )
    cal.add_argument("--wheelbase", type=_positive, required=True, help="wheelbase (m)")
    cal.add_argument("--hump-height", type=_positive, required=True, help="hump height (m)")
    cal.add_argument("--hump-length", type=_positive, required=True, help="hump length (m)")
    cal.add_argument(
        "--method",
        choices=("halfcar", "modal", "shape", "direct"),
        default="halfcar",
        help="identification method (default halfcar: grey-box half car, kept unless the data "
        "reject it for the modal fit; shape and direct are the paper's)",
    )
    cal.add_argument("--out", required=True, help="FRF file to write (.frf, JSON)")
    cal.add_argument(
        "--uff", default=None, help="also export the FRF to a Universal File (dataset 58)"
    )
    cal.set_defaults(run=_cmd_calibrate)

    est = _sub(
        sub, "estimate", "estimate", "Estimate the road profile of a drive with a calibrated FRF."
    )
    est.add_argument("drive", metavar="DRIVE.csv", help="drive recording")
    est.add_argument("--frf", required=True, help="FRF file from 'roadfrf calibrate'")
    est.add_argument(
        "--speed",
        type=_nonzero,
        default=None,
        help="signed speed (m/s); overrides the recording's 'speed' column",
    )
    est.add_argument(
        "--sensors",
        default=None,
        help="comma-separated sensors to use (default: every FRF sensor in the file)",
    )
    est.add_argument("--online", action="store_true", help="causal estimate, its delay compensated")
    est.add_argument(
        "--online-method",
        choices=("stream", "paper"),
        default="stream",
        help="with --online: streaming Wiener filter (default) or the paper's Eq. 28 windows",
    )
    est.add_argument(
        "--regularization",
        choices=("wiener", "tikhonov", "tsvd"),
        default=None,
        help="regularised inverse (default wiener: noise-weighted, data-driven)",
    )
    est.add_argument(
        "--parameter-choice",
        choices=("gcv", "discrepancy"),
        default=None,
        help="with tikhonov or tsvd: generalised cross validation (default) or discrepancy",
    )
    est.add_argument(
        "--form",
        choices=("track", "two-track"),
        default="track",
        help="one track with the front-rear time shift (default) or both contacts (Eq. 11)",
    )
    est.add_argument("--out", required=True, help="profile CSV to write")
    est.add_argument(
        "--report", default=None, help="also write the IRI segment report of the estimate"
    )
    est.add_argument(
        "--segment", type=_positive, default=100.0, help="report segment length (m, default 100)"
    )
    est.add_argument(
        "--format",
        choices=("csv", "parquet"),
        default="csv",
        help="format of the profile and the report (default csv, provenance in a FILE.json "
        "beside each; parquet needs pyarrow and holds its provenance in its metadata)",
    )
    est.set_defaults(run=_cmd_estimate)

    iri = _sub(sub, "iri", "iri", "IRI (ASTM E1926), ISO 8608 class and ride category per segment.")
    iri.add_argument(
        "profile",
        metavar="PROFILE.csv",
        help="profile CSV (distance, elevation columns) or two-column distance/elevation text",
    )
    iri.add_argument(
        "--segment", type=_positive, default=100.0, help="segment length (m, default 100)"
    )
    iri.add_argument("--out", required=True, help="IRI CSV to write")
    iri.set_defaults(run=_cmd_iri)

    rep = _sub(
        sub, "reproduce", "reproduce", "Run the paper's numerical study: tables and figures."
    )
    rep.add_argument(
        "--out-dir", required=True, help="folder for tables.md, tables.json, report.md, figures"
    )
    rep.add_argument("--no-figures", action="store_true", help="tables only")
    rep.set_defaults(run=_cmd_reproduce)


def _add_import_command(sub) -> None:
    """import: a raw phone or logger log (and a GPS track) into a recording."""
    imp = _sub(
        sub,
        "import",
        "import",
        "Turn a raw accelerometer log (phone, logger) and a GPS track into a recording: "
        "units and time found, samples sorted and resampled, the vertical found from gravity. "
        "A log with gaps longer than 0.5 s is split there: OUT_1.csv, OUT_2.csv, ... instead "
        "of OUT.csv.",
    )
    imp.add_argument("log", metavar="ACCEL.csv", help="accelerometer log (CSV, TSV, semicolons)")
    imp.add_argument(
        "--gps", default=None, metavar="GPS", help="GPS track on the same clock (CSV or GPX)"
    )
    imp.add_argument("--sensor", default="body", help="name of the channel written (default body)")
    imp.add_argument(
        "--accel-units",
        choices=("auto", "m/s2", "g"),
        default="auto",
        help="unit of the accelerations (default auto: the header, else gravity's magnitude)",
    )
    imp.add_argument(
        "--time-unit",
        choices=("auto", "s", "ms", "us", "ns"),
        default="auto",
        help="unit of numeric times (default auto: the header, else the values)",
    )
    imp.add_argument(
        "--rate",
        type=_positive,
        default=None,
        help="output sampling rate (Hz; default the log's median rate, rounded)",
    )
    imp.add_argument("--out", required=True, help="recording CSV to write")
    imp.set_defaults(run=_cmd_import)


def _cmd_import(args) -> int:
    from .io import write_recording
    from .logimport import import_log, output_paths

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
    from .frffile import export_uff, save_frf
    from .identify import calibrate
    from .io import read_recording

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
    frf = calibrate(
        recordings,
        wheelbase_m=args.wheelbase,
        hump_height_m=args.hump_height,
        hump_length_m=args.hump_length,
        method=args.method,
    )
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
    from .inversion import EVALUATION_BAND_M, NOISE_BAND_HZ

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
    from .limits import dead_channel

    for s in sensors:
        why = dead_channel(rec.channels[s])
        if why is not None:
            raise InputError(
                f"{rec.source}: column {s!r} {why}; a working accelerometer is required "
                f"({remedy})."
            )


def _cmd_estimate(args) -> int:
    from .frffile import load_frf
    from .io import read_recording
    from .pipeline import estimate

    out = _out_folder(args.out)
    report = _out_folder(args.report) if args.report else None
    _distinct_outputs(
        {"--out": args.out, "--report": args.report},
        {f"drive {args.drive}": args.drive, f"--frf {args.frf}": args.frf},
    )
    if args.speed is not None:
        from .limits import check_speed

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
    if profile.lat_deg is None and rec.lat_deg is not None and rec.lon_deg is not None:
        profile = dataclasses.replace(profile, lat_deg=rec.lat_deg, lon_deg=rec.lon_deg)
    table = positions = None
    if report is not None:  # computed before anything is written, so a failure leaves nothing
        from .stretches import stretch_iri

        try:
            table = stretch_iri(profile.distance_m, profile.elevation_m, segment_m=args.segment)
        except InputError as exc:
            raise InputError(f"--report {args.report}: {_lower_first(str(exc))}") from None
        if profile.lat_deg is not None and profile.lon_deg is not None:
            from .gps import segment_positions

            positions = segment_positions(
                profile.distance_m, profile.lat_deg, profile.lon_deg, table.start_m, table.end_m
            )
    _write_estimate(args, out, report, profile, table, positions)
    return 0


def _print_plausibility(rec) -> None:
    """A ``roadfrf: warning:`` line per suspicious feature of a recording: km/h, gravity, rate."""
    from .plausibility import recording_warnings

    for warning in recording_warnings(rec):
        print(f"{PROG}: warning: {warning}", file=sys.stderr)


def _write_estimate(args, out, report, profile, table, positions) -> None:
    """The profile and the report in ``--format``, with their provenance."""
    from .formats import provenance, write_parquet, write_sidecar
    from .io import iri_columns, profile_columns, write_iri, write_profile

    doc = provenance(
        command=[PROG, *args.argv],
        inputs={"drive": args.drive, "frf": args.frf},
        diagnostics=profile.diagnostics,
    )
    if args.format == "parquet":
        write_parquet(out, profile_columns(profile), metadata={**doc, "content": "profile"})
        if report is not None:
            write_parquet(
                report, iri_columns(table, positions), metadata={**doc, "content": "iri report"}
            )
    else:
        write_profile(out, profile)
        write_sidecar(out, {**doc, "content": "profile"})
        if report is not None:
            write_iri(report, table, positions=positions)
            write_sidecar(report, {**doc, "content": "iri report"})
    print(out)
    if report is not None:
        print(report)


def _cmd_iri(args) -> int:
    from .io import read_profile, write_iri
    from .roughness import MAX_GAP_M, iri

    out = _out_folder(args.out)
    _distinct_outputs({"--out": args.out}, {f"profile {args.profile}": args.profile})
    distance, elevation = read_profile(args.profile)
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
        table = iri(distance, elevation, segment_m=args.segment)
    except InputError as exc:
        raise InputError(f"{args.profile}: {_lower_first(str(exc))}") from None
    for warning in table.warnings:
        print(f"{PROG}: warning: {args.profile}: {_lower_first(warning)}", file=sys.stderr)
    write_iri(out, table)
    print(out)
    with_data = int(np.sum(np.isfinite(table.iri_m_km)))
    print(f"overall IRI {table.overall_iri_m_km:.3f} m/km over {with_data} segments")
    return 0


def _lower_first(message: str) -> str:
    """Lower-case a leading word (``The`` -> ``the``, ``FRF`` stays) to follow a prefix."""
    if len(message) > 1 and message[0].isupper() and message[1].islower():
        return message[0].lower() + message[1:]
    return message


def _cmd_reproduce(args) -> int:
    from .study import reproduce

    reproduce(check_folder(args.out_dir), figures=not args.no_figures)
    return 0


#: The command line's name for each Python parameter a library message may name.
FLAGS = {
    "speed_m_s": "--speed",
    "sensors": "--sensors",
    "regularization": "--regularization",
    "parameter_choice": "--parameter-choice",
    "form": "--form",
    "online": "--online",
    "online_method": "--online-method",
    "wheelbase_m": "--wheelbase",
    "hump_height_m": "--hump-height",
    "hump_length_m": "--hump-length",
    "segment_m": "--segment",
    "noise": "--noise",
    "method": "--method",
    "recordings": "HUMP.csv",
    "seed": "--seed",
    "fs_hz": "--fs",
    "accel_units": "--accel-units",
    "time_unit": "--time-unit",
    "rate_hz": "--rate",
    "sensor": "--sensor",
    "gps_path": "--gps",
}


def _in_flags(error: InputError) -> str:
    """The library's message with the parameter it names shown as the command line's flag."""
    message = str(error)
    flag = FLAGS.get(getattr(error, "parameter", None) or "")
    if flag is None:
        return message
    name = error.parameter
    message = re.sub(rf"\b{name}\s*=\s*", f"{flag} ", message)
    return re.sub(rf"\b{name}\b", flag, message)


def _run(argv: list[str]) -> int:
    """Parse ``argv`` and run the command it names; its exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help printed its text; bad options raise InputError instead
        return exc.code if isinstance(exc.code, int) else 0
    args.argv = list(argv)  # the command line, for the provenance of what it writes
    if getattr(args, "run", None) is None:
        if getattr(args, "command", None) == "simulate":
            raise InputError(
                "simulate: say what to simulate, hump or drive (see 'roadfrf simulate --help')."
            )
        raise InputError(
            "no command given; use simulate, import, calibrate, estimate, iri or reproduce "
            "(see 'roadfrf --help')."
        )
    return int(args.run(args) or 0)


@contextlib.contextmanager
def _warnings_kept(caught: list):
    """Python and numpy warnings of the command collected in ``caught``, none printed."""
    with (
        warnings.catch_warnings(record=True) as seen,
        np.errstate(over="warn", invalid="warn", divide="warn", under="ignore"),
    ):
        warnings.simplefilter("always")
        try:
            yield
        finally:
            caught.extend(seen)


def _warning_lines(caught: list) -> list[str]:
    """One ``roadfrf: warning:`` line per distinct warning; numerical ones in a single line."""
    numerical, other = [], []
    for w in caught:
        text = str(w.message).strip().rstrip(".")
        kind = numerical if issubclass(w.category, RuntimeWarning) else other
        if text and text not in kind:
            kind.append(text)
    lines = [f"{PROG}: warning: {text}." for text in other]
    if numerical:
        lines.append(
            f"{PROG}: warning: the computation met {'; '.join(numerical[:3])}"
            f"{' and more' if len(numerical) > 3 else ''}; an input may hold extreme values, "
            "so check the result."
        )
    return lines


def _interrupted(exc: KeyboardInterrupt, outputs) -> tuple[str, int]:
    """The true final message of an interrupted command, and its exit status."""
    signum = int(getattr(exc, "signum", signal.SIGINT))
    name = signal.Signals(signum).name
    if outputs.state == "committed":
        written = ", ".join(str(p) for p in outputs.written) or "nothing"
        message = f"interrupted ({name}) after its outputs were written: {written}."
    else:
        message = f"interrupted ({name}); nothing was written."
        if outputs.left_behind:
            message = (
                f"interrupted ({name}); nothing was written, but "
                f"{', '.join(map(str, outputs.left_behind))} could not be removed."
            )
    return message, 128 + signum


def main(argv: list[str] | None = None) -> int:
    """Run ``roadfrf`` with ``argv``; return the exit status.

    The command runs as one transaction (:class:`roadfrf.files.OutputSet`):
    its outputs appear together when it succeeds, and none of them (the old
    files kept) when it fails or is interrupted by SIGINT or SIGTERM. What
    it prints on stdout is released once its outputs are in place; Python
    and numpy warnings become ``roadfrf: warning:`` lines on stderr.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name; ``sys.argv[1:]`` when omitted.

    Returns
    -------
    int
        0 on success, 2 on bad input (one sentence on stderr), 1 on another
        roadfrf error, 128 + the signal's number when interrupted (130 for
        SIGINT, 143 for SIGTERM).
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    outputs = OutputSet()
    stdout = StringIO()
    caught: list = []
    try:
        with handle_signals():
            with _warnings_kept(caught), outputs, contextlib.redirect_stdout(stdout):
                status = _run(argv)
    except InputError as exc:
        print(f"{PROG}: error: {_in_flags(exc)}", file=sys.stderr)
        return 2
    except RoadFRFError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:
        if outputs.state == "committed":
            sys.stdout.write(stdout.getvalue())
        message, status = _interrupted(exc, outputs)
        print(f"{PROG}: {message}", file=sys.stderr)
        return status
    except MemoryError:
        print(f"{PROG}: error: out of memory; nothing was written.", file=sys.stderr)
        return 1
    except OSError as exc:  # a system failure no check foresaw: still one sentence
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"{PROG}: error: {where}{exc.strerror or exc}; nothing was written.", file=sys.stderr)
        return 1
    except Exception as exc:
        if os.environ.get("ROADFRF_DEBUG"):
            raise
        print(
            f"{PROG}: error: internal error ({type(exc).__name__}: {exc}); nothing was written; "
            "please report it (ROADFRF_DEBUG=1 shows the traceback).",
            file=sys.stderr,
        )
        return 1
    sys.stdout.write(stdout.getvalue())
    for line in _warning_lines(caught):
        print(line, file=sys.stderr)
    return status


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
