"""The full car's forms of ``roadfrf simulate hump``, ``simulate drive`` and ``calibrate``.

``--car half`` (the default) runs the half car's commands of
:mod:`roadfrf.cli.simulate` and :mod:`roadfrf.cli.calibrate` unchanged; ``--car full`` simulates
:class:`roadfrf.model.vehicle.FullCar` on two wheel paths
(:mod:`roadfrf.simulation.fullcar`). A full car's hump file says which wheel
paths its hump lies under in a comment line before its header,
``# hump-under: left`` (method.md section 9); ``roadfrf calibrate`` given
hump files with a full car's sensors (``body_left``, ``rear_left_axle``,
...) fits a full car to all of them in one call
(:func:`roadfrf.calibration.fullcar_fit.calibrate_full_car`).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..io.atomic import make_folder
from .calibrate import run_calibrate
from .common import check_live, distinct_outputs, out_file
from .simulate import (
    check_drive_args,
    check_hump_args,
    drive_keywords,
    hump_keywords,
    run_simulate_drive,
    run_simulate_hump,
    write_drive,
)

__all__ = ["HUMP_UNDER_COMMENT", "cmd_simulate_hump", "cmd_simulate_drive", "cmd_calibrate"]

#: The comment that says which wheel paths a hump lies under.
HUMP_UNDER_COMMENT = "hump-under:"


def _refuse_on_half_car(value, flag: str) -> None:
    """Refuse an option of the full car's only, given with ``--car half``.

    Parameters
    ----------
    value : object
        The option's parsed value; ``None`` when it was not given.
    flag : str
        The option, for the message.
    """
    if value is not None:
        raise InputError(f"{flag} applies to --car full; the half car has one wheel path.")


def cmd_simulate_hump(args) -> int:
    """``roadfrf simulate hump``: the half car's, or passes of a full car with ``--under``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments.

    Returns
    -------
    int
        The exit status.
    """
    if args.car == "half":
        _refuse_on_half_car(args.under, "--under")
        return run_simulate_hump(args)
    from ..io.tables import write_recording
    from ..model.vehicle import FullCar
    from ..simulation.fullcar import simulate_fullcar_hump

    car = FullCar()
    out = check_hump_args(args, car.wheelbase_m)
    speeds = args.speeds
    passes = [(v, under) for under in args.under or ("both",) for v in speeds]
    seeds = np.random.SeedSequence(args.seed).spawn(len(passes))
    records = [
        simulate_fullcar_hump(
            car,
            v,
            under=under,
            **hump_keywords(args, s),
        )
        for (v, under), s in zip(passes, seeds, strict=True)
    ]
    out = make_folder(out)
    for i, ((v, under), rec) in enumerate(zip(passes, records, strict=True)):
        speed = f"{v:+g}ms".replace("+", "p").replace("-", "m")
        name = out / f"hump_{i + 1:02d}_{speed}_{under}.csv"
        write_recording(
            name,
            rec,
            comments=[
                f"{HUMP_UNDER_COMMENT} {under}",
                f"roadfrf simulated hump test: full car, speed {v:g} m/s, hump "
                f"{args.hump_height:g} m x {args.hump_length:g} m under {under} wheel path"
                f"{'s' if under == 'both' else ''}, noise {args.noise:g}, seed {args.seed}",
                "t = 0 when the leading wheels reach the hump; car at rest before",
            ],
        )
        print(name)
    return 0


def cmd_simulate_drive(args) -> int:
    """``roadfrf simulate drive``: the half car's, or a full car on two wheel paths.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments.

    Returns
    -------
    int
        The exit status.
    """
    if args.car == "half":
        _refuse_on_half_car(args.coherence, "--coherence")
        return run_simulate_drive(args)
    if args.humps is not None:
        raise InputError("--humps simulates the half car; leave out --car full.")
    from ..model.vehicle import FullCar
    from ..simulation.fullcar import simulate_fullcar_drive, two_track_roads

    out, truth_path = check_drive_args(args)
    car = FullCar()
    coherence = 0.0 if args.coherence is None else args.coherence
    road_seed, noise_seed = np.random.SeedSequence(args.seed).spawn(2)
    left, right = two_track_roads(
        args.road_class,
        road_length_m=args.length + car.wheelbase_m,
        coherence=coherence,
        seed=np.random.default_rng(road_seed),
    )
    rec, truth = simulate_fullcar_drive(
        car,
        left,
        right,
        **drive_keywords(args, noise_seed),
    )
    note = (
        f"roadfrf simulated drive: full car, ISO 8608 class {args.road_class.upper()} on two "
        f"wheel paths of coherence {coherence:g}, {args.length:g} m, speed {args.speed:g} m/s, "
        f"noise {args.noise:g}, seed {args.seed}"
    )
    return write_drive(out, truth_path, rec, truth, note)


#: Options of ``roadfrf calibrate`` a full car's calibration does not take (yet).
_HALF_CAR_ONLY = {
    "find_humps": "--find-humps",
    "hump_profile": "--hump-profile",
    "reference_profile": "--reference-profile",
    "speed": "--speed",
    "sensors": "--sensors",
    "from_drives": "--from-drives",
}


def _header(path) -> list[str]:
    """Column names of a CSV's header row (the first line that is not a comment)."""
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            for line in fh:
                if line.strip() and not line.lstrip().startswith("#"):
                    return [h.strip() for h in line.split(",")]
    except OSError:
        return []  # the half car's command reports what is wrong with the file
    return []


def cmd_calibrate(args) -> int:
    """``roadfrf calibrate``: a full car's when the hump files carry its sensors.

    Hump files whose header names a full car's own sensors (left or right
    ones) are passes of a full car: each says where its hump lay in its
    ``# hump-under:`` line, and one full car is fitted to all of them.
    Any other files go to the half car's command unchanged.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments.

    Returns
    -------
    int
        The exit status.
    """
    from ..calibration.fullcar_fit import FULL_CAR_SENSORS

    own = set(FULL_CAR_SENSORS) - {"body"}
    if not any(own & set(_header(p)) for p in args.humps):
        return run_calibrate(args)
    from ..calibration.fullcar_fit import calibrate_full_car
    from ..calibration.verdict import UnexplainedData
    from ..io.frffile import save_frf
    from ..io.hump_under import hump_under
    from ..io.tables import read_recording
    from .calibrate import refusal, warn_if_forced

    out = out_file(args.out)
    distinct_outputs({"--out": args.out}, {f"hump test {p}": p for p in args.humps})
    for name, flag in _HALF_CAR_ONLY.items():
        if getattr(args, name, None) not in (None, False):
            raise InputError(f"{flag} is not available for a full car's hump passes.")
    if getattr(args, "method", "halfcar") != "halfcar":
        raise InputError(
            f"--method {args.method}: a full car is fitted by its own parameters; leave "
            "--method out."
        )
    if getattr(args, "uff", None) is not None:
        raise InputError("--uff exports a half car's FRF; a full car's is not exported.")
    if getattr(args, "hump_shape", "cosine") != "cosine":
        raise InputError("--hump-shape: a full car's hump passes use the cosine hump of Eq. 18.")
    for value, flag in ((args.hump_height, "--hump-height"), (args.hump_length, "--hump-length")):
        if value is None:
            raise InputError(f"{flag} is required for a full car's hump passes.")
    recordings = [read_recording(p) for p in args.humps]
    for rec in recordings:
        check_live(rec, rec.sensors, "remove the column from every hump test")
    under = [hump_under(p) for p in args.humps]
    try:
        frf = calibrate_full_car(
            recordings,
            under,
            wheelbase_m=args.wheelbase,
            hump_height_m=args.hump_height,
            hump_length_m=args.hump_length,
            force=args.force,
        )
    except UnexplainedData as exc:
        raise refusal(exc) from None
    warn_if_forced(frf)
    save_frf(out, frf)
    print(out)
    return 0
