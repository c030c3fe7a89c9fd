"""``roadfrf import``: a raw phone or logger log (and a GPS track) into recordings.

:func:`import_log` reads the accelerometer log (:mod:`roadfrf.field.accel`),
sorts and resamples it to a uniform rate (:mod:`roadfrf.field.resampling`), takes
the vertical acceleration along gravity and removes gravity
(:mod:`roadfrf.field.orientation`), and adds speed, distance along the track and
positions from a GPS track on the same clock (:mod:`roadfrf.field.gps`). Times in
the output are seconds since the log's first sample. Gaps longer than
:data:`MAX_GAP_S` split the log into several recordings, written as
``drive_1.csv``, ``drive_2.csv``, ... (:func:`output_paths`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..limits import FS_RANGE_HZ, MAX_SAMPLES
from ..records import Recording
from .accel import AccelUnits, read_accel_log
from .clock import on_gps_clock
from .rawlog import TimeUnit
from .speed_units import (
    MIN_ACCEL_STD_M_S2,
    MIN_CORRELATION,
    frozen_fix,
    speed_scale_from_accel,
    speed_unit,
)

__all__ = ["MAX_GAP_S", "MIN_STRETCH_S", "ImportedLog", "import_log", "output_paths"]


@dataclass(frozen=True)
class ImportedLog:
    """What :func:`import_log` made of a raw log.

    Attributes
    ----------
    recordings : tuple of Recording
        One per stretch of the log without a gap longer than the limit or
        a move of the phone, in time order; times in s since the log's
        first sample.
    notes : tuple of str
        What was found and done: units, sorting, resampling, the vertical.
    warnings : tuple of str
        What looks wrong in the input, and what was done: a phone moved
        during the drive (:mod:`roadfrf.field.phone_moves`), axes in mixed
        units converted (:mod:`roadfrf.field.gravity_units`), a frozen GPS
        fix whose speed nothing could check (:mod:`roadfrf.field.speed_units`),
        and :mod:`roadfrf.field.plausibility`'s findings.
    origin : str
        The log's first sample: an ISO 8601 date-time when its times are
        absolute, else its time in the log's own unit.
    """

    recordings: tuple[Recording, ...]
    notes: tuple[str, ...]
    warnings: tuple[str, ...]
    origin: str


#: Longest gap between samples that is bridged (by a straight line, s); longer ones split.
MAX_GAP_S = 0.5
#: Shortest stretch between gaps that is kept (s): the estimate needs at least 10 s.
MIN_STRETCH_S = 10.0


def import_log(
    accel_path,
    *,
    gps_path=None,
    gyro_path=None,
    date: str | None = None,
    utc_offset: str | None = None,
    clock_offset_s: float | None = None,
    sensor: str = "body",
    accel_units: AccelUnits = "auto",
    time_unit: TimeUnit = "auto",
    rate_hz: float | None = None,
    max_gap_s: float = MAX_GAP_S,
    min_stretch_s: float = MIN_STRETCH_S,
) -> ImportedLog:
    """Turn a raw accelerometer log (and a GPS track) into roadfrf recordings.

    Steps: read and convert units (:func:`read_accel_log`); sort the
    samples by time (out-of-order samples are counted and said), merge
    equal times; split at gaps longer than ``max_gap_s`` (never bridged) and
    where the phone was moved (:mod:`roadfrf.field.phone_moves`, with a warning);
    resample each stretch to ``rate_hz`` with an anti-aliasing filter
    (:func:`roadfrf.field.resampling.uniform`); take the vertical acceleration
    along low-passed gravity and remove gravity
    (:func:`roadfrf.field.orientation.vertical_acceleration`); with a GPS track,
    add speed, distance along the track and positions
    (:func:`roadfrf.field.gps.track_on`); a frozen fix's speed column is
    checked against the accelerometer (:mod:`roadfrf.field.speed_units`).
    Stretches shorter than ``min_stretch_s`` are left out, and said.

    Parameters
    ----------
    accel_path : str or os.PathLike
        The accelerometer log.
    gps_path : str or os.PathLike, optional
        A GPS CSV or GPX file on the same clock.
    gyro_path : str or os.PathLike, optional
        A gyroscope's own log on the same clock (:mod:`roadfrf.field.gyro`),
        in the accelerometer's axes. With a gyroscope and a GPS speed the
        body's pitch rate is written as ``pitch_rate`` (rad/s,
        :mod:`roadfrf.field.pitch`).
    date, utc_offset : str, optional
        For a log stamped with times of day: its date (``YYYY-MM-DD``; the
        GPS track's when omitted) and its clock's offset from UTC
        (``+02:00``; UTC when omitted), :mod:`roadfrf.field.clock`.
    clock_offset_s : float, optional
        Seconds added to the log's times to put them on the GPS track's
        clock (a measured offset).
    sensor : str
        Name of the output channel (the sensor's place in the car, as in
        the FRF: ``body``, ``rear_axle``, ``front_axle``).
    accel_units : {"auto", "m/s2", "g"}
        Unit of the accelerations.
    time_unit : {"auto", "s", "ms", "us", "ns"}
        Unit of numeric times.
    rate_hz : float, optional
        Output sampling rate (Hz); the log's own median rate, rounded, when
        omitted.
    max_gap_s : float
        Longest gap bridged by interpolation (s).
    min_stretch_s : float
        Shortest stretch kept (s).

    Returns
    -------
    ImportedLog
        The recordings, with notes and warnings.

    Raises
    ------
    InputError
        For a file that cannot be read or understood, options out of range,
        a GPS track on another clock, or no stretch long enough.
    """
    from .orientation import vertical_acceleration
    from .plausibility import recording_warnings
    from .resampling import (
        bridged_gaps,
        bridged_intervals,
        nice_rate,
        sort_samples,
        split_at_gaps,
        uniform,
    )

    if not sensor or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", sensor) or sensor in (
        "time", "speed", "distance", "lat", "lon"
    ):  # fmt: skip
        raise InputError(
            f"sensor={sensor!r}: a column name of letters, digits and '_' other than time, "
            "speed, distance, lat, lon is required (such as body).",
            parameter="sensor",
        )
    for key, value in (("rate_hz", rate_hz), ("max_gap_s", max_gap_s)):
        if value is not None and not (np.isfinite(value) and value > 0):
            raise InputError(f"{key}={value!r}: a finite value > 0 is required.", parameter=key)
    raw = read_accel_log(accel_path, time_unit=time_unit, accel_units=accel_units)
    notes = list(raw.notes)
    k = raw.accel_m_s2.shape[0]  # the gyroscope's rows, if any, follow the accelerometer's
    values = raw.accel_m_s2
    gyro_rad_s = raw.gyro_rad_s
    if gyro_path is not None:
        gyro_rad_s = _own_gyro(gyro_path, raw, time_unit, notes)
    if gyro_rad_s is not None:
        values = np.vstack([values, gyro_rad_s])
    times_of_day = any("times of day" in n for n in raw.notes[:1])
    gps_first_s = None
    if gps_path is not None and times_of_day and date is None:  # the GPS track's date
        from .gps import read_gps

        peek = read_gps(gps_path, time_unit=time_unit)
        gps_first_s = float(peek.time_s[0]) if peek.absolute else None
    raw_t, raw_absolute, clock_notes = on_gps_clock(
        raw.time_s,
        absolute=raw.absolute,
        times_of_day=times_of_day,
        date=date,
        utc_offset=utc_offset,
        clock_offset_s=clock_offset_s,
        gps_first_s=gps_first_s,
        source=raw.source,
    )
    notes.extend(clock_notes)
    t, accel, sort_note = sort_samples(raw_t, values)
    if sort_note:
        notes.append(sort_note)
    origin_s = float(t[0])
    origin = (
        datetime.fromtimestamp(origin_s, tz=timezone.utc).isoformat().replace("+00:00", "Z")
        if raw_absolute
        else f"{origin_s:g} s"
    )
    t = t - origin_s  # seconds since the first sample: exact steps, whatever the epoch
    track = None
    if gps_path is not None:
        from .gps import read_gps

        track = read_gps(gps_path, time_unit=time_unit, origin_s=origin_s)
        notes.extend(track.notes)
        if track.absolute != raw_absolute:
            if times_of_day:
                raise InputError(
                    f"{raw.source}: its times are times of day and {track.source}'s relative; "
                    "give --clock-offset S (the seconds to add to the log's times)."
                )
            kinds = {True: "absolute (dates or epoch)", False: "relative"}
            raise InputError(
                f"{track.source}: its times are {kinds[track.absolute]}, those of {raw.source} "
                f"{kinds[raw_absolute]}; the GPS track must be on the accelerometer's clock."
            )
        lo, hi = max(t[0], track.time_s[0]), min(t[-1], track.time_s[-1])
        if not hi > lo:
            raise InputError(
                f"{track.source}: the GPS track ({_span(track.time_s + origin_s, raw_absolute)}) "
                f"does not overlap {raw.source} ({_span(t + origin_s, raw_absolute)}); they must "
                "be on one clock"
                + (" (--utc-offset, --date or --clock-offset)." if times_of_day else ".")
            )
        inside = (t >= track.time_s[0]) & (t <= track.time_s[-1])
        if not inside.all():
            notes.append(
                f"{int((~inside).sum())} accelerometer samples outside the GPS track's time "
                "left out"
            )
            t, accel = t[inside], accel[:, inside]
    frozen = None
    if track is not None and track.speed_m_s is not None:
        frozen = frozen_fix(track.spread_m(), track.time_s, track.speed_m_s)
    pieces, gap_note = split_at_gaps(t, max_gap_s)
    if gap_note:
        notes.append(gap_note)
    moved = []
    if k == 3:  # gravity's direction in three axes tells a phone moved in the car
        pieces, moved = _split_at_moves(t, accel[:k], pieces)
    bridged = [bridged_gaps(t[sl]) for sl in pieces if sl.stop - sl.start > 3]
    count = sum(c for c, _ in bridged)
    if count:
        longest = max(g for c, g in bridged if c)
        notes.append(
            f"{count} gap{'s' if count > 1 else ''} of dropped samples (up to {longest:.3g} s) "
            "bridged by straight lines"
        )
    fs_in = 1.0 / float(np.median(np.diff(t)))
    rate = nice_rate(fs_in) if rate_hz is None else float(rate_hz)
    _check_output_rate(rate, max(t[sl][-1] - t[sl][0] for sl in pieces), raw.source)
    notes.append(
        f"resampled from a median {fs_in:.4g} Hz to a uniform {rate:g} Hz"
        + (" (anti-aliased)" if rate < fs_in * 0.999 else "")
    )
    recordings, short, vertical_notes, fits = [], [], [], []
    distance_of = None if track is None else track.distance_function()
    for sl in pieces:
        span = t[sl][-1] - t[sl][0]
        if span < min_stretch_s:
            short.append(span)
            continue
        tu, au = uniform(t[sl], accel[:, sl], rate)
        gyro = au[k:] if au.shape[0] > k else None
        vertical, note = vertical_acceleration(au[:k], rate, gyro_rad_s=gyro)
        vertical_notes.append(note)
        channels = {sensor: vertical}
        kwargs = {}
        if track is not None:
            on = track.on(tu)
            if frozen is not None and k == 3:
                fits.append(speed_scale_from_accel(au[:k], on.speed_m_s, rate))
            kwargs = dict(
                speed_m_s=on.speed_m_s,
                distance_m=distance_of(tu),
                lat_deg=on.lat_deg,
                lon_deg=on.lon_deg,
            )
        if gyro is not None and k == 3:
            channels.update(_pitch(au[:k], gyro, track, tu, rate, vertical_notes))
        kwargs["bridged_s"] = bridged_intervals(t[sl])  # no measurement there
        recordings.append(Recording(tu, channels, source=raw.source, **kwargs))
    if short:
        notes.append(
            f"{len(short)} stretch{'es' if len(short) > 1 else ''} between gaps shorter than "
            f"{min_stretch_s:g} s left out ({', '.join(f'{s:.3g} s' for s in short)})"
        )
    if not recordings:
        raise InputError(
            f"{raw.source}: no stretch of at least {min_stretch_s:g} s without a gap longer than "
            f"{max_gap_s:g} s; nothing to import."
        )
    notes.extend(sorted(set(vertical_notes)))
    warnings = list(raw.warnings) + moved
    if track is not None:
        warnings.extend(track.warnings)  # fixes dropped for their accuracy or a jump
    if frozen is not None:
        said, warned = _frozen_speed(track, frozen, fits, axes=k)
        (warnings if warned else notes).append(said)
    for rec in recordings:
        warnings.extend(w for w in recording_warnings(rec) if w not in warnings)
    return ImportedLog(tuple(recordings), tuple(notes), tuple(warnings), origin)


def _split_at_moves(t: np.ndarray, accel: np.ndarray, pieces) -> tuple[list[slice], list[str]]:
    """``pieces`` split where the phone was moved, the handling left out, and one line per move.

    Moves are found per piece by :func:`roadfrf.field.phone_moves.phone_moves`.
    """
    from .phone_moves import phone_moves

    out, said = [], []
    for sl in pieces:
        start = sl.start
        for move in phone_moves(t[sl], accel[:, sl]):
            i0 = sl.start + int(np.searchsorted(t[sl], move.start_s))
            i1 = sl.start + int(np.searchsorted(t[sl], move.end_s, side="right"))
            if i0 > start:
                out.append(slice(start, i0))
            start = max(start, i1)
            said.append(
                f"the phone turned {move.angle_deg:.0f} degrees between {move.start_s:.1f} s and "
                f"{move.end_s:.1f} s of the log (moved in the car): the log is split there, "
                "that handling left out, and each part's vertical found on its own"
            )
        if start < sl.stop:
            out.append(slice(start, sl.stop))
    return out, said


def _check_output_rate(rate_hz: float, longest_s: float, source: str) -> None:
    """Refuse a rate outside ``FS_RANGE_HZ`` or a recording of more than ``MAX_SAMPLES``."""
    lo, hi = FS_RANGE_HZ
    if not lo <= rate_hz <= hi:
        raise InputError(
            f"rate_hz={rate_hz:g}: a rate from {lo:g} to {hi:g} Hz is required.",
            parameter="rate_hz",
        )
    n = longest_s * rate_hz
    if n > MAX_SAMPLES:
        raise InputError(
            f"{source}: {longest_s:.4g} s at {rate_hz:g} Hz would be {n:.3g} samples per "
            f"channel; at most {MAX_SAMPLES:,} are allowed (a rate of at most "
            f"{MAX_SAMPLES / longest_s:.4g} Hz fits).",
            parameter="rate_hz",
        )


def _own_gyro(gyro_path, raw, time_unit, notes: list) -> np.ndarray:
    """A gyroscope's own log at the accelerometer's instants (file order), its note said."""
    from .gyro import gyro_on, read_gyro_log

    if raw.accel_m_s2.shape[0] != 3:
        raise InputError(
            f"{gyro_path}: a gyroscope needs the accelerometer's three axes; {raw.source} has "
            "one vertical column."
        )
    if raw.gyro_rad_s is not None:
        raise InputError(
            f"{raw.source} already holds a gyroscope's columns; leave out --gyro {gyro_path}."
        )
    gt, rates, absolute, note = read_gyro_log(gyro_path, time_unit=time_unit)
    if absolute != raw.absolute:
        raise InputError(
            f"{gyro_path}: its times and those of {raw.source} are not on one clock (one "
            "absolute, the other relative)."
        )
    notes.append(note)
    return gyro_on(raw.time_s, gt, rates, source=str(gyro_path))


def _pitch(accel, gyro, track, tu, rate_hz: float, said: list) -> dict:
    """``{"pitch_rate": ...}`` of a stretch, or nothing (the reason said)."""
    from .pitch import pitch_rate

    if track is None:
        said.append(
            "pitch_rate not written: the direction of travel is found from the GPS speed's "
            "changes; give --gps"
        )
        return {}
    rate, note = pitch_rate(accel, gyro, track.on(tu).speed_m_s, rate_hz)
    said.append(note)
    return {} if rate is None else {"pitch_rate": rate}


def _frozen_speed(track, travelled_m: float, fits, *, axes: int) -> tuple[str, bool]:
    """A frozen fix's speed column against the accelerometer: refused, or said.

    Returns the sentence and whether it is a warning: a note when the
    accelerometer confirms m/s, a warning when nothing can check the column.
    """
    fits = [f for f in fits if f is not None and f["ratio"] is not None]
    best = max(fits, key=lambda f: f["accel_std_m_s2"], default=None)
    unit = speed_unit(best)
    spread = round(track.spread_m(), 1)
    frozen = (
        f"the GPS positions stay within {spread:g} m of one point while its speed column "
        f"travels {travelled_m:.4g} m, so the fix is frozen and the speed cannot be checked "
        "against the positions"
    )
    if unit in ("km/h", "mph"):
        raise InputError(
            f"{track.source}: {frozen}; against the accelerometer, the speed column changes "
            f"{1 / best['ratio']:.3g} times as fast as the car's longitudinal acceleration, as a "
            f"speed in {unit} does; a speed in m/s, or a header naming its unit such as "
            f"'speed ({unit})', is required."
        )
    if unit == "m/s":
        return (
            f"{frozen}; the speed column's changes agree with the accelerometer's longitudinal "
            f"acceleration in m/s (ratio {best['ratio']:.3g})"
        ), False
    if axes != 3:
        why = "a single vertical column has no horizontal axes to compare it with"
    elif not fits:
        why = "the stretches are too short to compare it with the accelerometer"
    elif best["accel_std_m_s2"] >= MIN_ACCEL_STD_M_S2 and best["correlation"] >= MIN_CORRELATION:
        why = (
            f"against the accelerometer its changes are {1 / best['ratio']:.3g} times the car's "
            "longitudinal acceleration, no unit's"
        )
    else:
        why = "the speed changes too little to be compared with the accelerometer"
    return f"{track.source}: {frozen}, and {why}: it is taken as m/s as read.", True


def _span(t: np.ndarray, absolute: bool) -> str:
    if absolute:
        a, b = (
            datetime.fromtimestamp(float(x), tz=timezone.utc).strftime("%Y-%m-%d %H:%M:%S")
            for x in (t[0], t[-1])
        )
        return f"{a} to {b} UTC"
    return f"{t[0]:g} to {t[-1]:g} s"


def output_paths(out, count: int) -> list[Path]:
    """Where the recordings of an import go: ``out`` itself, or ``out_1``, ``out_2``, ... .

    A log split at gaps gives several recordings; they are written beside
    ``out`` with ``_1``, ``_2``, ... before its suffix (``drive.csv`` ->
    ``drive_1.csv``), and ``out`` itself is not written.

    Parameters
    ----------
    out : str or os.PathLike
        The output file asked for.
    count : int
        Number of recordings.

    Returns
    -------
    list of pathlib.Path
        One path per recording.
    """
    p = Path(out)
    if count == 1:
        return [p]
    return [p.with_name(f"{p.stem}_{k + 1}{p.suffix}") for k in range(count)]
