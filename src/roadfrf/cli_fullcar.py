"""The full car's forms of ``roadfrf simulate hump``, ``simulate drive`` and ``calibrate``.

``--car half`` (the default) runs the half car's commands of
:mod:`roadfrf.cli_commands` unchanged; ``--car full`` simulates
:class:`roadfrf.vehicle.FullCar` on two wheel paths
(:mod:`roadfrf.simulate_fullcar`). A full car's hump file says which wheel
paths its hump lies under in a comment line before its header,
``# hump-under: left`` (method.md section 9); ``roadfrf calibrate`` given
hump files with a full car's sensors (``body_left``, ``rear_left_axle``,
...) fits a full car to all of them in one call
(:func:`roadfrf.fullcar_fit.calibrate_full_car`).
"""

from __future__ import annotations

import numpy as np

from .cli_commands import (
    MAX_ROAD_M,
    _check_live,
    _check_samples,
    _cmd_calibrate,
    _cmd_simulate_drive,
    _cmd_simulate_hump,
    _distinct_outputs,
    _out_folder,
)
from .errors import InputError
from .files import check_folder, make_folder

__all__ = ["HUMP_UNDER_COMMENT", "cmd_simulate_hump", "cmd_simulate_drive", "cmd_calibrate"]

#: The comment that says which wheel paths a hump lies under.
HUMP_UNDER_COMMENT = "hump-under:"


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
        if args.under is not None:
            raise InputError("--under applies to --car full; the half car has one wheel path.")
        return _cmd_simulate_hump(args)
    from .io import write_recording
    from .limits import HUMP_SPEED_MAX_M_S, check_rate, check_speed
    from .simulate_fullcar import simulate_fullcar_hump
    from .vehicle import FullCar

    out = check_folder(args.out_dir)
    speeds = args.speeds
    if any(v == 0 for v in speeds):
        raise InputError(
            "--speeds: 0 m/s is not a speed a car can cross a hump at; use non-zero values."
        )
    check_speed(speeds, "--speeds", limit_m_s=HUMP_SPEED_MAX_M_S)
    check_rate(args.fs, "--fs")
    car = FullCar()
    for v in speeds:
        _check_samples(
            f"--speeds {v:g} m/s", (car.wheelbase_m + args.hump_length) / abs(v) + 8.0, args.fs
        )
    passes = [(v, under) for under in args.under or ("both",) for v in speeds]
    seeds = np.random.SeedSequence(args.seed).spawn(len(passes))
    records = [
        simulate_fullcar_hump(
            car,
            v,
            under=under,
            fs_hz=args.fs,
            hump_height_m=args.hump_height,
            hump_length_m=args.hump_length,
            noise=args.noise,
            seed=np.random.default_rng(s),
            scheme=args.scheme,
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
        if args.coherence is not None:
            raise InputError("--coherence applies to --car full; the half car has one wheel path.")
        return _cmd_simulate_drive(args)
    from .io import write_profile, write_recording
    from .limits import check_rate, check_speed
    from .simulate_fullcar import simulate_fullcar_drive, two_track_roads
    from .vehicle import FullCar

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
    car = FullCar()
    end = args.speed if args.end_speed is None else args.end_speed
    if end * args.speed > 0:
        _check_samples(
            f"--length {args.length:g} m at {args.speed:g} m/s",
            2 * args.length / abs(args.speed + end),
            args.fs,
        )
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
        road_length_m=args.length,
        speed_m_s=args.speed,
        end_speed_m_s=args.end_speed,
        fs_hz=args.fs,
        noise=args.noise,
        seed=np.random.default_rng(noise_seed),
        scheme=args.scheme,
    )
    note = (
        f"roadfrf simulated drive: full car, ISO 8608 class {args.road_class.upper()} on two "
        f"wheel paths of coherence {coherence:g}, {args.length:g} m, speed {args.speed:g} m/s, "
        f"noise {args.noise:g}, seed {args.seed}"
    )
    write_recording(out, rec, comments=[note])
    if truth_path is not None:
        write_profile(truth_path, truth)
    print(out)
    if truth_path is not None:
        print(truth_path)
    return 0


#: Options of ``roadfrf calibrate`` a full car's calibration does not take (yet).
_HALF_CAR_ONLY = {
    "find_humps": "--find-humps",
    "hump_profile": "--hump-profile",
    "reference_profile": "--reference-profile",
    "speed": "--speed",
    "sensors": "--sensors",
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
    from .fullcar_fit import FULL_CAR_SENSORS

    own = set(FULL_CAR_SENSORS) - {"body"}
    if not any(own & set(_header(p)) for p in args.humps):
        return _cmd_calibrate(args)
    from .frffile import save_frf
    from .fullcar_fit import calibrate_full_car, hump_under
    from .io import read_recording

    out = _out_folder(args.out)
    _distinct_outputs({"--out": args.out}, {f"hump test {p}": p for p in args.humps})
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
        _check_live(rec, rec.sensors, "remove the column from every hump test")
    under = [hump_under(p) for p in args.humps]
    frf = calibrate_full_car(
        recordings,
        under,
        wheelbase_m=args.wheelbase,
        hump_height_m=args.hump_height,
        hump_length_m=args.hump_length,
    )
    save_frf(out, frf)
    print(out)
    return 0
