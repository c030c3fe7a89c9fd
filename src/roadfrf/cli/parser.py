"""The argument parser of the ``roadfrf`` command: options, their checks, examples.

Every option with a vocabulary takes its choices from the library's tuple
(``METHODS``, ``REGULARIZATIONS``, ...), so the command and the library
cannot disagree on what is allowed. A bad option is an
:class:`~roadfrf.errors.InputError` of one line (exit
status 2 from :func:`roadfrf.cli.main`), never argparse's usage dump; each
sub-command's ``run`` is the function of its own module of :mod:`roadfrf.cli`.
"""

from __future__ import annotations

import argparse
import importlib

from ..errors import InputError
from ..vocabulary import (
    ACCEL_UNITS,
    CAR_CLASS_NAMES,
    FORMATS,
    FORMS,
    LAST_SEGMENT_RULES,
    METHODS,
    ONLINE_METHODS,
    PARAMETER_CHOICES,
    REGULARIZATIONS,
    SCHEMES,
    SPEED_CHECKS,
    TIME_UNITS,
)
from .argtypes import (
    float_list,
    fraction,
    hump_under,
    nonnegative,
    nonzero,
    positive,
    probability,
    road_class,
    seed,
)
from .common import PROG, draws_count, sampling_rate

__all__ = ["build_parser"]


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad option in one line and exits with status 2."""

    def error(self, message: str):  # noqa: D401 - argparse API
        raise InputError(f"{message} (see '{self.prog} --help').")


def _later(module: str, name: str):
    """A command's run function, its module (relative to this package) imported when it runs.

    ``roadfrf --help`` and a bad option thus import no command and none of the numerics.
    """

    def run(args):
        return getattr(importlib.import_module(module, __package__), name)(args)

    run.__qualname__ = run.__name__ = name
    return run


def _add_car_option(parser) -> None:
    parser.add_argument(
        "--car",
        choices=("half", "full"),
        default="half",
        help="the paper's half car (default) or a full car on two wheel paths",
    )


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
    "survey": "roadfrf survey drives/*.csv --frf car.frf --segment 100 --out-dir survey",
}


def _sub(subparsers, name: str, key: str, help_: str) -> argparse.ArgumentParser:
    return subparsers.add_parser(
        name,
        help=help_,
        description=help_,
        epilog=f"example:\n  {EXAMPLES[key]}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def _add_humped_drive_options(drive, float_list, positive) -> None:
    """The options of ``roadfrf simulate drive --humps`` (run by ``cli.simulate``).

    Parameters
    ----------
    drive : argparse.ArgumentParser
        The ``simulate drive`` parser.
    float_list, positive : callable
        The parser's argument types for a list of numbers and a number > 0.
    """
    drive.add_argument(
        "--humps",
        type=float_list,
        default=None,
        metavar="V1,V2,...",
        help="a drive for 'calibrate --find-humps' instead of --length/--speed: a hump passed "
        "once at each forward speed (m/s), 20 s at each, 8 s to change between",
    )
    drive.add_argument("--hump-height", type=positive, default=None, help="with --humps (m)")
    drive.add_argument("--hump-length", type=positive, default=None, help="with --humps (m)")
    drive.add_argument(
        "--hump-shape", choices=("cosine", "trapezoid"), default="cosine", help="with --humps"
    )
    drive.add_argument(
        "--hump-ramp", type=positive, default=None, help="with --humps: each ramp's length (m)"
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every sub-command."""
    parser = _Parser(
        prog=PROG,
        description="Road profile and roughness from a car's accelerometers and its FRF.",
        epilog="examples:\n" + "\n".join(f"  {e}" for e in EXAMPLES.values()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    from .._version import __version__

    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    sim = sub.add_parser("simulate", help="simulate hump tests or a drive of the paper's car")
    sim_sub = sim.add_subparsers(dest="what", metavar="WHAT", parser_class=_Parser)
    hump = _sub(sim_sub, "hump", "simulate hump", "Simulate hump tests, one CSV per speed.")
    hump.add_argument(
        "--speeds", type=float_list, required=True, help="signed speeds (m/s), comma-separated"
    )
    hump.add_argument(
        "--noise", type=nonnegative, default=0.05, help="noise level (fraction, default 0.05)"
    )
    hump.add_argument("--seed", type=seed, default=0, help="random seed (integer >= 0, default 0)")
    hump.add_argument("--out-dir", required=True, help="folder for the CSV files")
    hump.add_argument("--fs", type=positive, default=400.0, help="sampling rate (Hz, default 400)")
    hump.add_argument(
        "--hump-height", type=positive, default=0.02, help="hump height (m, default 0.02)"
    )
    hump.add_argument(
        "--hump-length", type=positive, default=0.5, help="hump length (m, default 0.5)"
    )
    hump.add_argument(
        "--scheme",
        choices=SCHEMES,
        default="foh",
        help="integration scheme (default foh, exact for a linear input between samples)",
    )
    _add_car_option(hump)
    hump.add_argument(
        "--under",
        type=hump_under,
        default=None,
        help="with --car full: wheel paths the hump lies under, comma-separated from both, "
        "left, right (default both); one file per speed and entry",
    )
    hump.set_defaults(run=_later(".fullcar", "cmd_simulate_hump"))

    drive = _sub(
        sim_sub, "drive", "simulate drive", "Simulate a drive over an ISO 8608 random road."
    )
    drive.add_argument(
        "--road-class", type=road_class, default="A", help="ISO 8608 class A-H (default A)"
    )
    drive.add_argument(
        "--length", type=positive, default=1600.0, help="road length (m, default 1600)"
    )
    drive.add_argument("--speed", type=nonzero, default=10.0, help="signed speed (m/s, default 10)")
    drive.add_argument(
        "--end-speed",
        type=nonzero,
        default=None,
        help="speed at the end (m/s): the speed changes linearly from --speed to it",
    )
    drive.add_argument(
        "--noise", type=nonnegative, default=0.05, help="noise level (fraction, default 0.05)"
    )
    drive.add_argument("--seed", type=seed, default=0, help="random seed (integer >= 0, default 0)")
    drive.add_argument("--fs", type=positive, default=400.0, help="sampling rate (Hz, default 400)")
    drive.add_argument("--scheme", choices=SCHEMES, default="foh", help="integration scheme")
    drive.add_argument("--out", required=True, help="recording CSV to write")
    drive.add_argument(
        "--truth", default=None, help="profile CSV of the true rear-track road to write"
    )
    _add_car_option(drive)
    drive.add_argument(
        "--coherence",
        type=fraction,
        default=None,
        help="with --car full: magnitude-squared coherence of the left and right wheel paths "
        "(0 to 1, default 0: independent)",
    )
    _add_humped_drive_options(drive, float_list, positive)
    drive.set_defaults(run=_later(".fullcar", "cmd_simulate_drive"))

    _add_analysis_commands(sub)
    _add_import_command(sub)
    _add_survey_command(sub)
    return parser


_LAST_SEGMENT_HELP = (
    "a stretch's last partial segment: merge (default; joins the segment before when "
    "shorter than half a segment, else stands alone), keep (always its own short segment) "
    "or drop (whole segments only)"
)


def _add_analysis_commands(sub) -> None:
    """calibrate, estimate, iri and reproduce."""
    cal = _sub(
        sub, "calibrate", "calibrate", "Identify the car's FRF from hump tests (one CSV per test)."
    )
    cal.add_argument(
        "humps",
        nargs="+",
        metavar="HUMP.csv",
        help="hump recordings with a 'speed' column (with --find-humps: one drive)",
    )
    cal.add_argument("--wheelbase", type=positive, required=True, help="wheelbase (m)")
    cal.add_argument(
        "--hump-height", type=positive, default=None, help="hump height (m; cosine, trapezoid)"
    )
    cal.add_argument(
        "--hump-length",
        type=positive,
        default=None,
        help="hump length along the road (m; cosine, trapezoid with its ramps)",
    )
    cal.add_argument(
        "--hump-shape",
        choices=("cosine", "trapezoid"),
        default="cosine",
        help="shape of a hump given by its size: cosine (the paper's, default) or trapezoid "
        "(ramps of --hump-ramp up and down, a flat top between)",
    )
    cal.add_argument(
        "--hump-ramp", type=positive, default=None, help="length of each trapezoid ramp (m)"
    )
    cal.add_argument(
        "--hump-profile",
        default=None,
        metavar="HUMP.csv",
        help="measured hump shape instead: CSV with 'distance' and 'height' columns (m) or two "
        "numbers a line; it must start and end at height 0",
    )
    cal.add_argument(
        "--find-humps",
        action="store_true",
        help="the recording is one drive over the hump several times: find each pass, time it "
        "and use those it trusts (which, and why others not, on stderr)",
    )
    cal.add_argument(
        "--reference-profile",
        default=None,
        metavar="PROFILE.csv",
        help="calibrate from one drive over a stretch whose profile was measured instead of a "
        "hump: the profile CSV (distance, elevation) or a distance/elevation text file",
    )
    cal.add_argument("--from-drives", action="store_true", help="ordinary drives, no hump: "
                     "body and pitch_rate (a phone) or body and axles")  # fmt: skip
    cal.add_argument("--car-class", choices=CAR_CLASS_NAMES, default="sedan",
                     help="prior for what the drives leave open (default sedan)")  # fmt: skip
    cal.add_argument("--update", default=None, metavar="CAR.frf",
                     help="with --from-drives: refine this earlier calibration from drives "
                     "with the new drives (its car class is kept)")  # fmt: skip
    cal.add_argument(
        "--speed", type=nonzero, default=None, help="speed for a drive with no speed column (m/s)"
    )
    cal.add_argument(
        "--sensors",
        default=None,
        help="channels to use, comma-separated (default all), such as 'body' for a phone alone",
    )
    cal.add_argument(
        "--force",
        action="store_true",
        help="write an FRF that does not explain its data (the verdict is kept in the file)",
    )
    cal.add_argument(
        "--method",
        choices=METHODS,
        default="halfcar",
        help="identification method (default halfcar: grey-box half car, kept unless the data "
        "reject it for the modal fit; shape and direct are the paper's)",
    )
    cal.add_argument("--out", required=True, help="FRF file to write (.frf, JSON)")
    cal.add_argument(
        "--uff", default=None, help="also export the FRF to a Universal File (dataset 58)"
    )
    cal.set_defaults(run=_later(".fullcar", "cmd_calibrate"))

    est = _sub(
        sub, "estimate", "estimate", "Estimate the road profile of a drive with a calibrated FRF."
    )
    est.add_argument("drive", metavar="DRIVE.csv", help="drive recording")
    est.add_argument("--frf", required=True, help="FRF file from 'roadfrf calibrate'")
    est.add_argument(
        "--speed",
        type=nonzero,
        default=None,
        help="signed speed (m/s); overrides the recording's 'speed' column",
    )
    est.add_argument(
        "--speed-check",
        choices=SPEED_CHECKS,
        default="refuse",
        help="a speed the front-rear axle delay contradicts (km/h, a wrong sign, a speedometer "
        "over 5 %% off) is refused (default), corrected to the data's with a warning, or not "
        "checked",
    )
    est.add_argument(
        "--sensors",
        default=None,
        help="comma-separated sensors to use (default: every FRF sensor in the file)",
    )
    est.add_argument("--online", action="store_true", help="causal estimate, its delay compensated")
    est.add_argument(
        "--force",
        action="store_true",
        help="use an FRF its calibration's verdict refused (with a warning)",
    )
    est.add_argument(
        "--strict",
        action="store_true",
        help="refuse a drive the FRF does not fit (default: a warning): a channel's spectrum "
        "of another shape than the FRF gives it, or a noise over 10 times its calibration noise",
    )
    est.add_argument(
        "--online-method",
        choices=ONLINE_METHODS,
        default="stream",
        help="with --online: streaming Wiener filter (default) or the paper's Eq. 28 windows",
    )
    est.add_argument(
        "--regularization",
        choices=REGULARIZATIONS,
        default=None,
        help="regularised inverse (default wiener: noise-weighted, data-driven)",
    )
    est.add_argument(
        "--parameter-choice",
        choices=PARAMETER_CHOICES,
        default=None,
        help="with tikhonov or tsvd: generalised cross validation (default) or discrepancy",
    )
    est.add_argument(
        "--form",
        choices=FORMS,
        default="track",
        help="one track with the front-rear time shift (default) or both contacts (Eq. 11)",
    )
    est.add_argument("--out", required=True, help="profile CSV to write")
    est.add_argument(
        "--report", default=None, help="also write the IRI segment report of the estimate"
    )
    est.add_argument(
        "--segment", type=positive, default=100.0, help="report segment length (m, default 100)"
    )
    est.add_argument(
        "--last-segment",
        choices=LAST_SEGMENT_RULES,
        default="merge",
        help=_LAST_SEGMENT_HELP,
    )
    est.add_argument(
        "--interval",
        type=probability,
        default=0.9,
        help="probability of the report's iri_low-iri_high interval, from profiles drawn from "
        "the estimate's posterior (default 0.9; offline Wiener estimates, at a varying speed "
        "when --draws is given)",
    )
    est.add_argument(
        "--draws",
        type=draws_count,
        default=None,
        help="profiles drawn for the interval (default 200 at constant speed, none at a varying "
        "speed, where each is a solve; seeded: the same command, the same bytes)",
    )
    est.add_argument(
        "--format",
        choices=FORMATS,
        default="csv",
        help="format of the profile and the report (default csv, provenance in a FILE.json "
        "beside each; parquet needs pyarrow and holds its provenance in its metadata)",
    )
    est.set_defaults(run=_later(".estimate", "run_estimate"))

    iri = _sub(sub, "iri", "iri", "IRI (ASTM E1926), ISO 8608 class and ride category per segment.")
    iri.add_argument(
        "profile",
        metavar="PROFILE.csv",
        help="profile CSV (distance, elevation columns) or two-column distance/elevation text",
    )
    iri.add_argument(
        "--segment", type=positive, default=100.0, help="segment length (m, default 100)"
    )
    iri.add_argument(
        "--last-segment",
        choices=LAST_SEGMENT_RULES,
        default="merge",
        help=_LAST_SEGMENT_HELP,
    )
    iri.add_argument(
        "--no-smooth-250mm",
        dest="smooth_250mm",
        action="store_false",
        help="rate the raw profile: no 250 mm moving average (ASTM E1926's tyre footprint, "
        "max(1, NINT(0.25 / dx)) samples below 1/6 m spacing; on by default)",
    )
    iri.add_argument("--out", required=True, help="IRI CSV to write")
    iri.set_defaults(run=_later(".iri", "run_iri"))

    rep = _sub(
        sub, "reproduce", "reproduce", "Run the paper's numerical study: tables and figures."
    )
    rep.add_argument(
        "--out-dir", required=True, help="folder for tables.md, tables.json, report.md, figures"
    )
    rep.add_argument("--no-figures", action="store_true", help="tables only")
    rep.add_argument(
        "--readings",
        action="store_true",
        help="instead of the study: the paper's direct and shape-updated FRFs under each "
        "reading of what the paper leaves open (readings.md, readings.json)",
    )
    rep.add_argument(
        "--reading",
        action="append",
        metavar="NAME",
        help="with --readings: only this reading (repeatable; default all)",
    )
    rep.add_argument(
        "--case",
        action="append",
        metavar="NAME",
        help="with --readings: only this hump case, such as 'Case 1' (repeatable)",
    )
    rep.set_defaults(run=_later(".reproduce", "run_reproduce"))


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
    imp.add_argument("--gyro", metavar="GYRO.csv", help="gyroscope log on the same clock: "
                     "with --gps, the body's pitch rate as pitch_rate (rad/s)")  # fmt: skip
    imp.add_argument("--date", help="date of a log stamped with times of day (YYYY-MM-DD)")
    imp.add_argument("--utc-offset", help="its clock's offset from UTC (+02:00; default UTC)")
    imp.add_argument("--clock-offset", type=float, metavar="S",
                     help="seconds added to the log's times to meet the GPS clock")  # fmt: skip
    imp.add_argument("--sensor", default="body", help="name of the channel written (default body)")
    imp.add_argument(
        "--accel-units",
        choices=ACCEL_UNITS,
        default="auto",
        help="unit of the accelerations (default auto: the header, else gravity's magnitude)",
    )
    imp.add_argument(
        "--time-unit",
        choices=TIME_UNITS,
        default="auto",
        help="unit of numeric times (default auto: the header, else the values)",
    )
    imp.add_argument(
        "--rate",
        type=sampling_rate,
        default=None,
        help="output sampling rate (Hz; default the log's median rate, rounded)",
    )
    imp.add_argument("--out", required=True, help="recording CSV to write")
    imp.set_defaults(run=_later(".import_log", "run_import"))


def _add_survey_command(sub) -> None:
    """survey: many drives over one road, one IRI per segment on a map."""
    sur = _sub(
        sub,
        "survey",
        "survey",
        "Survey a road with many drives (recordings with lat/lon): each estimated, cut into "
        "the parts that follow the road's reference line (the first drive's track or "
        "--centreline) either way, each put on its lane and aligned by its profile; per "
        "segment the IRI of each pass, their mean, spread and 95-percent interval, and the "
        "ISO 8608 class, per road and direction. Writes segments.geojson, segments.csv, "
        "segments.parquet, segments.kml, segments.gpkg, passes.csv, repeatability.csv, "
        "survey.json, map.html and map.png.",
    )
    sur.add_argument("drives", nargs="*", metavar="DRIVE.csv", help="drive recordings")
    sur.add_argument("--frf", default=None, help="FRF file of the car that drove every drive")
    sur.add_argument(
        "--frf-map",
        default=None,
        metavar="CARS.csv",
        help="CSV with columns drive,frf: each drive's FRF, a row per drive, for a fleet of cars",
    )
    sur.add_argument(
        "--segment", type=positive, default=100.0, help="segment length (m, default 100)"
    )
    sur.add_argument(
        "--scheduler",
        default="local",
        metavar="local|processes|tcp://HOST:PORT",
        help="where the drives are estimated: threads here (default), worker processes here, "
        "or a dask.distributed scheduler's address",
    )
    sur.add_argument(
        "--scheduler-timeout",
        type=positive,
        default=30.0,
        metavar="S",
        help="seconds a scheduler's address has to answer and have a worker (default 30)",
    )
    sur.add_argument(
        "--centreline",
        default=None,
        metavar="FILE.geojson|FILE.gpx",
        help="the road's centreline as reference line (default: the first drive's track)",
    )
    sur.add_argument(
        "--road", default=None, help="the road's name in the Parquet outputs (default: from files)"
    )
    sur.add_argument(
        "--dataset",
        default=None,
        metavar="DIR",
        help="also add the segments to this Parquet dataset, DIR/road=ROAD/survey=ID/",
    )
    sur.add_argument(
        "--precision",
        type=probability,
        default=0.05,
        metavar="P",
        help="relative half-width of a segment's 95-percent interval the passes needed are "
        "counted for (default 0.05)",
    )
    sur.add_argument(
        "--strict",
        action="store_true",
        help="stop at the first drive that cannot be used (default: skip it with a warning)",
    )
    sur.add_argument(
        "--force",
        action="store_true",
        help="use an FRF its calibration's verdict refused (with a warning per FRF file)",
    )
    sur.add_argument(
        "--progress", action="store_true", help="progress bar on stderr even when not a terminal"
    )
    sur.add_argument("--out-dir", required=True, help="folder for the outputs")
    sur.set_defaults(run=_later("..survey.command", "cmd_survey"))
