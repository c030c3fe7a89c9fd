"""Files: recording, profile and IRI CSVs.

No numerics here beyond checking what a file holds. Every reader raises
:class:`~roadfrf.errors.InputError` (or its subclass
:class:`~roadfrf.errors.FileFormatError`) with one sentence naming the file
and what is wrong; every writer writes to a temporary file in the target
folder and renames it, so a failure leaves either the old file or the
complete new one. The checked reading of text files and the CSV table
writer are :mod:`roadfrf.io.text`; the FRF file and its UFF export are
:mod:`roadfrf.io.frffile`.

Recording CSV (method.md section 9): optional ``#`` comment lines, a header,
column ``time`` (s, uniform, strictly increasing), one column per sensor
(m/s^2), optional ``speed`` (m/s, signed).

Profile CSV and IRI CSV (the outputs): they open with their header row, no
comment lines before it, so that pandas, spreadsheets and
``numpy.genfromtxt(..., names=True)`` read them with their defaults.
"""

from __future__ import annotations

import io as _io
import re
import warnings
from collections.abc import Iterable, Mapping

import numpy as np

from ..errors import FileFormatError, InputError
from ..limits import ACCELERATION_MAX_M_S2, check_rate, check_speed
from ..records import Profile, Recording
from .atomic import atomic_write
from .hump_under import hump_under
from .text import _is_comment, _is_float, _numeric_table, _read_lines, _require, write_table

__all__ = [
    "read_recording",
    "write_recording",
    "read_profile",
    "read_wheel_paths",
    "read_profile_file",
    "write_profile",
    "write_table",
    "write_iri",
    "TIME_TOLERANCE",
    "RECORDING_COLUMNS",
    "profile_columns",
    "iri_columns",
    "IRI_POSITION_COLUMNS",
]

#: Columns of a recording CSV that are not sensors.
RECORDING_COLUMNS = ("time", "speed", "distance", "lat", "lon")
#: Largest allowed deviation of a time step from the mean step, as a
#: fraction of the mean step (1 % jitter is accepted; more is uneven).
TIME_TOLERANCE = 0.01


def _check_time(name: str, t: np.ndarray, line_no: np.ndarray, min_samples: int = 2) -> None:
    if t.size < min_samples:
        raise FileFormatError(
            f"{name}: {t.size} data row{'s' if t.size != 1 else ''}; "
            f"at least {min_samples} are required."
        )
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        dt = np.diff(t)
        span = t[-1] - t[0]
        rate = (t.size - 1) / span
    if np.any(dt <= 0):
        k = int(np.argmax(dt <= 0))
        raise FileFormatError(
            f"{name}: column 'time' does not increase at line {line_no[k + 1]} "
            f"({float(t[k + 1]):g} s after {float(t[k]):g} s); "
            "strictly increasing times are required."
        )
    mean = span / (t.size - 1)
    if not (np.all(np.isfinite(dt)) and np.isfinite(span) and np.isfinite(rate)):
        raise FileFormatError(
            f"{name}: column 'time' spans {float(span):g} s in steps of {float(mean):g} s; "
            "times in seconds with a finite, non-vanishing step are required."
        )
    deviation = np.abs(dt - mean)
    worst = float(np.max(deviation) / mean)
    if worst > TIME_TOLERANCE:
        k = int(np.argmax(deviation))
        raise FileFormatError(
            f"{name}: column 'time' is unevenly sampled (the step to line {line_no[k + 1]} is "
            f"{worst:.1%} off the mean step of {float(mean):g} s); uniform sampling within "
            f"{TIME_TOLERANCE:.0%} is required."
        )


def read_recording(path) -> Recording:
    """Read a recording CSV (method.md section 9) and check it.

    Parameters
    ----------
    path : str or os.PathLike
        A UTF-8 CSV file: optional ``#`` comment lines, a header, column
        ``time`` (s, uniform within :data:`TIME_TOLERANCE`, strictly
        increasing), one column per sensor (m/s^2), optional ``speed`` (m/s,
        signed), ``distance`` (m along the track), ``lat`` and ``lon``
        (degrees, WGS 84), as ``roadfrf import`` writes them.

    Returns
    -------
    Recording
        ``time_s`` (s), ``channels`` (every column but those of
        :data:`RECORDING_COLUMNS`, m/s^2), ``speed_m_s`` (m/s, or ``None``
        without a ``speed`` column), ``distance_m``, ``lat_deg`` and
        ``lon_deg`` (``None`` without their columns) and ``source``, the
        file name.

    Raises
    ------
    InputError
        When the file cannot be read; :class:`~roadfrf.errors.FileFormatError`
        when its content breaks the format. The message names the file, and
        the line and column where there is one.
    """
    name, lines = _read_lines(path)
    name, header, data, line_no = _numeric_table(path, text=(name, lines))
    if "time" not in header:
        raise FileFormatError(f"{name}: no 'time' column; the header has {', '.join(header)}.")
    sensors = [h for h in header if h not in RECORDING_COLUMNS]
    if not sensors:
        raise FileFormatError(
            f"{name}: no sensor column besides {', '.join(map(repr, RECORDING_COLUMNS))}."
        )
    t = data[:, header.index("time")]
    _check_time(name, t, line_no)
    check_rate((t.size - 1) / (t[-1] - t[0]), name)

    def _column(key):
        return data[:, header.index(key)] if key in header else None

    channels = {s: data[:, header.index(s)] for s in sensors}
    for s, values in channels.items():
        i = int(np.argmax(np.abs(values)))
        if abs(values[i]) > ACCELERATION_MAX_M_S2:
            raise FileFormatError(
                f"{name}: line {line_no[i]}, column {s!r} holds {values[i]:.4g}; an accelerometer "
                f"in a car reads within +-{ACCELERATION_MAX_M_S2:g} m/s^2 (about 1000 g), "
                "and sensor columns are in m/s^2."
            )
    if "speed" in header:
        check_speed(_column("speed"), f"{name}, column 'speed'")
    return Recording(
        t,
        channels,
        _column("speed"),
        source=name,
        distance_m=_column("distance"),
        lat_deg=_column("lat"),
        lon_deg=_column("lon"),
        hump_under=_hump_under(path),
        bridged_s=_bridged(name, lines),
    )


def _hump_under(path) -> str | None:
    """The ``# hump-under:`` line of a full car's hump file, or ``None`` without one."""
    return hump_under(path, default=None)


def write_recording(path, recording: Recording, *, comments: Iterable[str] = ()) -> None:
    """Write a recording CSV: ``time``, the channels, ``speed``, ``distance``, ``lat``, ``lon``.

    The last four are written when the recording has them.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file to write, atomically.
    recording : Recording
        Times (s), accelerations (m/s^2), the speed (m/s), track distance
        (m) and positions (degrees), as far as known.
    comments : iterable of str, optional
        Lines written before the header, each as ``# line``.
    """
    _require(recording, Recording, "recording", "a roadfrf.Recording")
    comments = list(comments)
    under = getattr(recording, "hump_under", None)
    if under is not None and not any(c.strip().startswith("hump-under:") for c in comments):
        comments.insert(0, f"hump-under: {under}")  # a full car's hump file (method.md 9)
    cols = {"time": recording.time_s, **recording.channels}
    for key, values in (
        ("speed", recording.speed_m_s),
        ("distance", recording.distance_m),
        ("lat", recording.lat_deg),
        ("lon", recording.lon_deg),
    ):
        if values is not None:
            cols[key] = values
    if recording.bridged_s:
        spans = ", ".join(f"{a:.4f}-{b:.4f}" for a, b in recording.bridged_s)
        comments = [*comments, f"{BRIDGED_COMMENT} {spans}"]
    write_table(path, cols, comments=comments)


#: The comment line that lists a recording's bridged intervals (s).
BRIDGED_COMMENT = "bridged (s):"


def _bridged(name: str, lines) -> tuple:
    """The intervals of a ``# bridged (s): a-b, c-d`` comment line, if any."""
    spans = []
    for line in lines:  # the comment lines before the header
        if not _is_comment(line):
            break
        text = line.lstrip().lstrip("#").strip()
        if not text.startswith(BRIDGED_COMMENT):
            continue
        for item in filter(None, (x.strip() for x in text[len(BRIDGED_COMMENT) :].split(","))):
            try:
                start, end = (float(x) for x in item.rsplit("-", 1))
            except ValueError:
                raise FileFormatError(
                    f"{name}: the comment '# {BRIDGED_COMMENT}' holds {item!r}; intervals "
                    "'start-end' in s are required."
                ) from None
            spans.append((start, end))
    return tuple(spans)


def read_profile(path, *, text=None) -> tuple[np.ndarray, np.ndarray]:
    """Distance and elevation from a profile CSV or a two-column text file.

    Parameters
    ----------
    path : str or os.PathLike
        The profile CSV of method.md section 9 (``distance`` and
        ``elevation`` columns, m; an empty ``elevation`` field where a
        stretch has no estimate) or plain text with exactly two numeric
        columns per line, distance (m) and elevation (m), separated by a
        comma, spaces, tabs or a semicolon; with spaces, tabs or semicolons
        between them the numbers may use a decimal comma (``12,5 0,003``).
        ``#`` lines are skipped in both.
    text : (str, list of str), optional
        The file's name and lines when it has been read already
        (:func:`read_profile_file`); read from ``path`` otherwise.

    Returns
    -------
    distance_m : ndarray, shape (n,)
        Distance along the track (m).
    elevation_m : ndarray, shape (n,)
        Road elevation (m); NaN where a profile CSV has an empty field.

    Raises
    ------
    InputError
        When the file cannot be read; :class:`~roadfrf.errors.FileFormatError`
        when it holds no such columns, a line that is not two numbers, a
        value that is not a finite number, or fewer than 2 rows.
    """
    name, lines = _read_lines(path) if text is None else text
    body = [(k, ln) for k, ln in enumerate(lines, start=1) if not _is_comment(ln)]
    if not body:
        raise FileFormatError(
            f"{name}: the file is empty; a profile needs distance and elevation rows."
        )
    if _text_row(body[0][1]) is None and not all(
        _is_float(f) for f in re.split(r"[\s,;]+", body[0][1].strip())
    ):
        _, header, data, _ = _numeric_table(path, empty=("elevation",), text=(name, lines))
        missing = [c for c in ("distance", "elevation") if c not in header]
        if missing:
            raise FileFormatError(
                f"{name}: no {missing[0]!r} column; a profile needs 'distance' and 'elevation'."
            )
        d, z = data[:, header.index("distance")], data[:, header.index("elevation")]
    else:
        rows = []
        for line_no, ln in body:
            row = _text_row(ln)
            if row is None:
                shown = ln.strip() if len(ln.strip()) <= 40 else ln.strip()[:37] + "..."
                raise FileFormatError(
                    f"{name}: line {line_no} is not two numbers (distance, elevation); "
                    f"it holds {shown!r}."
                )
            if not np.all(np.isfinite(row)):
                raise FileFormatError(
                    f"{name}: line {line_no} holds {row[0]:g} {row[1]:g}; "
                    "finite numbers are required."
                )
            rows.append(row)
        data = np.array(rows)
        d, z = data[:, 0], data[:, 1]
    if d.size < 2:
        raise FileFormatError(f"{name}: {d.size} profile row; at least 2 are required.")
    return d, z


_DECIMAL_COMMA = re.compile(r"^[+-]?\d*,\d+(?:[eE][+-]?\d+)?$|^[+-]?\d+,?(?:[eE][+-]?\d+)?$")


def _text_row(line: str) -> tuple[float, float] | None:
    """A line of a two-column text profile as (distance, elevation), or ``None``.

    Comma-separated first (``0.5, 0.003``); then separated by spaces, tabs
    or a semicolon, where a comma inside a number is its decimal mark
    (``0,5 0,003``, ``0,5;0,003``). Exactly two fields.
    """
    fields = [f.strip() for f in line.split(",")]
    if len(fields) == 2 and all(_is_float(f) for f in fields):
        return float(fields[0]), float(fields[1])
    fields = re.split(r"[\s;]+", line.strip())
    if len(fields) != 2:
        return None
    if any("," in f for f in fields):
        if not all(_DECIMAL_COMMA.match(f) for f in fields):
            return None
        fields = [f.replace(",", ".") for f in fields]
    if not all(_is_float(f) for f in fields):
        return None
    return float(fields[0]), float(fields[1])


def read_wheel_paths(path, *, text=None) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Distance and the two wheel paths of a two-track profile CSV, or ``None``.

    Parameters
    ----------
    path : str or os.PathLike
        A profile CSV (method.md section 9).
    text : (str, list of str), optional
        The file's name and lines when it has been read already.

    Returns
    -------
    (distance_m, left_m, right_m) or None
        The columns ``distance``, ``left``, ``right`` (m; NaN for an empty
        field); ``None`` when the file has no ``left`` and ``right``
        columns (a one-track profile or a two-column text file).
    """
    name, lines = _read_lines(path) if text is None else text
    first = next((ln for ln in lines if not _is_comment(ln)), "")
    header = [h.strip() for h in first.split(",")]
    if "left" not in header and "right" not in header:
        return None
    _, header, data, _ = _numeric_table(path, empty=("left", "right"), text=(name, lines))
    missing = [c for c in ("distance", "left", "right") if c not in header]
    if missing:
        raise FileFormatError(
            f"{name}: no {missing[0]!r} column; a profile of two wheel paths needs "
            "'distance', 'left' and 'right'."
        )
    if data.shape[0] < 2:
        raise FileFormatError(f"{name}: {data.shape[0]} profile row; at least 2 are required.")
    return tuple(data[:, header.index(c)] for c in ("distance", "left", "right"))


def read_profile_positions(path, *, text=None) -> tuple[np.ndarray, np.ndarray] | None:
    """Latitude and longitude of each row of a profile CSV, or ``None``.

    Parameters
    ----------
    path : str or os.PathLike
        A profile CSV (method.md section 9).
    text : (str, list of str), optional
        The file's name and lines when it has been read already.

    Returns
    -------
    (lat_deg, lon_deg) or None
        The columns ``lat`` and ``lon`` (degrees; NaN for an empty field), row
        for row with :func:`read_profile`; ``None`` when the file has not
        both (a profile without positions or a two-column text file).
    """
    name, lines = _read_lines(path) if text is None else text
    first = next((ln for ln in lines if not _is_comment(ln)), "")
    header = [h.strip() for h in first.split(",")]
    if "lat" not in header or "lon" not in header:
        return None
    empty = tuple(c for c in ("elevation", "left", "right", "lat", "lon") if c in header)
    _, header, data, _ = _numeric_table(path, empty=empty, text=(name, lines))
    return data[:, header.index("lat")], data[:, header.index("lon")]


def read_profile_file(path) -> dict:
    """Every column of a profile file that its IRI needs, the file read once.

    Parameters
    ----------
    path : str or os.PathLike
        A profile CSV (method.md section 9) or a two-column text profile
        (a Parquet profile: :func:`roadfrf.io.formats.read_parquet_profile`).

    Returns
    -------
    dict
        ``"paths"``: ``(distance_m, left_m, right_m)`` of a two-track
        profile, or ``"profile"``: ``(distance_m, elevation_m)`` of one track
        (:func:`read_wheel_paths`, :func:`read_profile`); and ``"positions"``:
        ``(lat_deg, lon_deg)`` or None (:func:`read_profile_positions`).
    """
    text = _read_lines(path)
    paths = read_wheel_paths(path, text=text)
    out = {"paths": paths} if paths is not None else {"profile": read_profile(path, text=text)}
    out["positions"] = read_profile_positions(path, text=text)
    return out


def write_profile(path, profile: Profile, *, comments: Iterable[str] = ()) -> None:
    """Write a profile CSV: ``time`` (s), ``distance`` (m), ``elevation`` (m), ``lat``, ``lon``.

    The file opens with its header row (method.md section 9). ``lat`` and
    ``lon`` (degrees) are written when the profile has positions; where a
    stretch of the drive has no estimate (the car stopped), ``elevation`` is
    an empty field, which pandas and ``numpy.genfromtxt`` read as NaN.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file to write, atomically.
    profile : Profile
        Times (s), the rear wheel's distance travelled (m) and the rear
        track's elevation (m).
    comments : iterable of str, optional
        Deprecated and not written: a comment line before the header would
        stop the readers that the format is for. Passing any warns.
    """
    _require(profile, Profile, "profile", "a roadfrf.Profile")
    comments = list(comments)
    if comments:
        warnings.warn(
            "write_profile(comments=...) is ignored: a profile CSV opens with its header row.",
            DeprecationWarning,
            stacklevel=2,
        )
    empty = ("left", "right") if profile.is_two_track else ("elevation",)
    write_table(path, profile_columns(profile), empty=empty)


def profile_columns(profile: Profile) -> dict[str, np.ndarray]:
    """The columns of a profile file, in order: method.md section 9.

    Parameters
    ----------
    profile : Profile
        The profile.

    Returns
    -------
    dict of str to ndarray
        ``time`` (s), ``distance`` (m), ``elevation`` (m, NaN where a
        stretch has no estimate), and ``lat``, ``lon`` (degrees) when the
        profile has positions; a two-track profile has ``left`` and
        ``right`` (m) instead of ``elevation``.
    """
    cols = {"time": profile.time_s, "distance": profile.distance_m}
    if profile.is_two_track:
        cols["left"], cols["right"] = profile.left_m, profile.right_m
    else:
        cols["elevation"] = profile.elevation_m
    if profile.lat_deg is not None and profile.lon_deg is not None:
        cols["lat"], cols["lon"] = profile.lat_deg, profile.lon_deg
    return cols


def write_iri(path, report, *, source: str = "", positions=None) -> None:
    """Write an IRI segment report CSV: ``start``, ``end`` (m), ``iri`` (m/km), class, ride.

    Columns beyond method.md's three: ``iso8608_class`` (letter),
    ``iso8608_from`` (``iri`` or ``psd``: the class is that of the segment's
    IRI, or fitted to its profile's PSD), ``gd_n0`` (Gd(n0) of that basis,
    m^3) and ``ride`` (FHWA category). The file opens with
    its header row (method.md section 9).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file to write, atomically.
    report : roadfrf.iri.IRIReport
        Segments' start and end (m), IRI (m/km), ISO 8608 class, fitted
        ``Gd(n0)`` (m^3) and ride category.
    source : str, optional
        Deprecated and not written: a comment line naming the profile would
        come before the header, which the format does not allow. Passing
        one warns.
    positions : mapping of str to array_like, optional
        ``start_lat``, ``start_lon``, ``end_lat``, ``end_lon`` of each
        segment (degrees), written as four more columns after ``ride``
        (see :func:`roadfrf.field.gps.segment_positions`).
    """
    from ..assessment.roughness import IRIReport

    _require(report, IRIReport, "report", "a roadfrf.IRIReport (from roadfrf.iri)")
    if source:
        warnings.warn(
            "write_iri(source=...) is ignored: an IRI CSV opens with its header row.",
            DeprecationWarning,
            stacklevel=2,
        )
    cols = iri_columns(report, positions)
    formats = {"iso8608_class": "{}", "iso8608_from": "{}", "ride": "{}", "gd_n0": "{:.6g}"}
    buf = _io.StringIO()
    buf.write(",".join(cols) + "\n")
    lines = zip(*cols.values(), strict=True)
    field_formats = [formats.get(name, "{:.10g}") for name in cols]
    for row in lines:
        # a segment without data: empty fields, which CSV readers take as NaN
        buf.write(",".join(_field(f, v) for f, v in zip(field_formats, row, strict=True)) + "\n")
    with atomic_write(path) as fh:
        fh.write(buf.getvalue())


def _field(fmt: str, value) -> str:
    """One CSV field: ``value`` formatted, or empty for a NaN."""
    if isinstance(value, float) and np.isnan(value):
        return ""
    return fmt.format(value)


#: Position columns an IRI report carries when its profile has positions.
IRI_POSITION_COLUMNS = ("start_lat", "start_lon", "end_lat", "end_lon")


def iri_columns(report, positions: Mapping[str, np.ndarray] | None = None) -> dict[str, list]:
    """The columns of an IRI report file, in order: method.md section 9.

    Parameters
    ----------
    report : roadfrf.assessment.roughness.IRIReport
        The segments.
    positions : mapping of str to array_like, optional
        Segment end positions, keyed by :data:`IRI_POSITION_COLUMNS`
        (degrees); the report's own ``positions`` by default.

    Returns
    -------
    dict of str to list
        ``start``, ``end`` (m), ``iri`` (m/km), ``iri_low`` and ``iri_high``
        (m/km) when the report has an interval, ``iso8608_class``,
        ``gd_n0`` (m^3), ``ride``, then the position columns when given;
        for two wheel paths ``iri_left``, ``iri_right`` and ``mri`` (m/km)
        instead of ``iri``.
    """
    positions = getattr(report, "positions", None) if positions is None else positions
    cols = report.columns()
    return cols if positions is None else _with_positions(cols, positions)


def _with_positions(cols: dict[str, list], positions: Mapping[str, np.ndarray]) -> dict:
    """The report's columns followed by the segments' end positions."""
    if positions is not None:
        for key in IRI_POSITION_COLUMNS:
            values = np.asarray(positions[key], dtype=float)
            if values.shape != (len(cols["start"]),):
                raise InputError(
                    f"positions[{key!r}] has {values.size} values for {len(cols['start'])} "
                    "segments.",
                    parameter="positions",
                )
            cols[key] = values.tolist()
    return cols
