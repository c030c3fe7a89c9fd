"""``roadfrf simulate hump`` and ``roadfrf simulate drive``: the half car's forms.

Their arguments are checked before any work (:func:`check_hump_args`,
:func:`check_drive_args`), turned into the simulators' keywords
(:func:`hump_keywords`, :func:`drive_keywords`), and the recordings written
(:func:`write_drive`). The full car's forms are :mod:`roadfrf.cli.fullcar`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.atomic import make_folder
from ..io.targets import check_folder
from .common import distinct_outputs, out_file

__all__ = [
    "MAX_SIM_SAMPLES",
    "MAX_ROAD_M",
    "check_samples",
    "check_hump_args",
    "check_drive_args",
    "hump_keywords",
    "drive_keywords",
    "write_drive",
    "run_simulate_hump",
    "run_simulate_drive",
    "run_simulate_humped_drive",
]


#: Largest record the simulator is asked for (samples per channel); beyond it
#: memory, not the input, would decide the outcome.
MAX_SIM_SAMPLES = 2_000_000


#: Longest simulated road (m).
MAX_ROAD_M = 100_000.0


def check_samples(what: str, duration_s: float, fs_hz: float) -> None:
    """Refuse a simulated record of more than :data:`MAX_SIM_SAMPLES` or fewer than 2 samples.

    Parameters
    ----------
    what : str
        The options that set the record, for the sentence.
    duration_s : float
        The record's length (s).
    fs_hz : float
        Its sampling rate (Hz).
    """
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


def check_hump_args(args, wheelbase_m: float) -> Path:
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
        check_samples(
            f"--speeds {v:g} m/s", (wheelbase_m + args.hump_length) / abs(v) + 8.0, args.fs
        )
    return out


def check_drive_args(args) -> tuple[Path, Path | None]:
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

    out = out_file(args.out)
    truth_path = out_file(args.truth) if args.truth else None
    distinct_outputs({"--out": args.out, "--truth": args.truth}, {})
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
        check_samples(
            f"--length {args.length:g} m at {args.speed:g} m/s",
            2 * args.length / abs(args.speed + end),
            args.fs,
        )
    return out, truth_path


def hump_keywords(args, seed: np.random.SeedSequence) -> dict:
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


def drive_keywords(args, seed: np.random.SeedSequence) -> dict:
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


def write_drive(out: Path, truth_path: Path | None, rec, truth, note: str) -> int:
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
    from ..progress import stage

    stage("writing")
    write_recording(out, rec, comments=[note])
    if truth_path is not None:
        write_profile(truth_path, truth)
    print(out)
    if truth_path is not None:
        print(truth_path)
    return 0


def run_simulate_hump(args) -> int:
    """``roadfrf simulate hump``: the paper's half car over the hump at each speed.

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
    from ..io.tables import write_recording
    from ..model.vehicle import HalfCar
    from ..simulation.recordings import simulate_hump

    car = HalfCar.paper()
    out = check_hump_args(args, car.wheelbase_m)
    speeds = args.speeds
    seeds = np.random.SeedSequence(args.seed).spawn(len(speeds))
    records = [
        simulate_hump(
            car,
            v,
            **hump_keywords(args, s),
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


def run_simulate_drive(args) -> int:
    """``roadfrf simulate drive``: the paper's half car over an ISO 8608 road.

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
    from ..model.roads import iso8608_road
    from ..model.vehicle import HalfCar
    from ..simulation.recordings import simulate_drive

    if args.humps is not None:
        return run_simulate_humped_drive(args)
    for flag in ("hump_height", "hump_length", "hump_ramp"):
        if getattr(args, flag, None) is not None:
            raise InputError(f"--{flag.replace('_', '-')} describes the hump of --humps.")
    from ..progress import stage

    out, truth_path = check_drive_args(args)
    car = HalfCar.paper()
    road_seed, noise_seed = np.random.SeedSequence(args.seed).spawn(2)
    stage("the road")
    road = iso8608_road(
        args.road_class,
        road_length_m=args.length + car.wheelbase_m,
        seed=np.random.default_rng(road_seed),
    )
    stage("the car's response")
    rec, truth = simulate_drive(
        car,
        road,
        **drive_keywords(args, noise_seed),
    )
    note = (
        f"roadfrf simulated drive: paper half car, ISO 8608 class {args.road_class.upper()}, "
        f"{args.length:g} m, speed {args.speed:g} m/s, noise {args.noise:g}, seed {args.seed}"
    )
    return write_drive(out, truth_path, rec, truth, note)


def run_simulate_humped_drive(args) -> int:
    """``roadfrf simulate drive --humps V1,V2,...``: a drive for ``calibrate --find-humps``.

    The paper's half car over an ISO 8608 road of ``--road-class`` with the
    hump of ``--hump-height``, ``--hump-length`` (0.02 m and 0.5 m when
    omitted), ``--hump-shape`` and ``--hump-ramp`` passed once at each
    speed (:func:`roadfrf.simulation.humped.simulate_humped_drive`).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments.

    Returns
    -------
    int
        The exit status, 0.
    """
    import argparse

    from ..limits import HUMP_SPEED_MAX_M_S, check_rate, check_speed
    from ..model.roads import iso8608_road
    from ..model.vehicle import HalfCar
    from ..simulation.humped import humped_drive_plan, simulate_humped_drive
    from .calibrate import shape_from_options

    out = out_file(args.out)
    truth_path = out_file(args.truth) if args.truth else None
    distinct_outputs({"--out": args.out, "--truth": args.truth}, {})
    if args.end_speed is not None:
        raise InputError("--end-speed is for --speed; --humps sets the drive's speeds.")
    for v in args.humps:
        check_speed(v, "--humps")
        if not 0 < v <= HUMP_SPEED_MAX_M_S:
            raise InputError(
                f"--humps {v:g} m/s: forward speeds up to {HUMP_SPEED_MAX_M_S:g} m/s over a "
                "hump are required."
            )
    check_rate(args.fs, "--fs")
    knots_t, _, _ = humped_drive_plan(args.humps)
    check_samples(f"--humps {','.join(f'{v:g}' for v in args.humps)}", knots_t[-1], args.fs)
    options = argparse.Namespace(**vars(args))
    options.hump_profile = None
    options.hump_height = 0.02 if args.hump_height is None else args.hump_height
    options.hump_length = 0.5 if args.hump_length is None else args.hump_length
    shape = shape_from_options(options)
    car = HalfCar.paper()
    road_seed, noise_seed = np.random.SeedSequence(args.seed).spawn(2)
    travel_m = float(np.trapezoid(*humped_drive_plan(args.humps)[1::-1]))
    road = iso8608_road(
        args.road_class,
        road_length_m=travel_m + 20.0 + car.wheelbase_m,
        seed=np.random.default_rng(road_seed),
    )
    rec, truth = simulate_humped_drive(
        car,
        road,
        args.humps,
        shape,
        fs_hz=args.fs,
        noise=args.noise,
        seed=np.random.default_rng(noise_seed),
    )
    note = (
        f"roadfrf simulated drive: paper half car, ISO 8608 class {args.road_class.upper()}, "
        f"a {args.hump_shape} hump {shape.height_m:g} m x {shape.length_m:g} m "
        f"passed at {', '.join(f'{v:g}' for v in args.humps)} m/s, noise {args.noise:g}, "
        f"seed {args.seed}"
    )
    return write_drive(out, truth_path, rec, truth, note)
