"""Files: recording, profile and IRI CSVs, the FRF file, UFF export.

No numerics here beyond checking what a file holds. Every reader raises
:class:`~roadfrf.errors.InputError` (or its subclass
:class:`~roadfrf.errors.FileFormatError`) with one sentence naming the file
and what is wrong; every writer writes to a temporary file in the target
folder and renames it, so a failure leaves either the old file or the
complete new one.

Recording CSV (method.md section 9): optional ``#`` comment lines, a header,
column ``time`` (s, uniform, strictly increasing), one column per sensor
(m/s^2), optional ``speed`` (m/s, signed).

Profile CSV and IRI CSV (the outputs): they open with their header row, no
comment lines before it, so that pandas, spreadsheets and
``numpy.genfromtxt(..., names=True)`` read them with their defaults.

FRF file (``.frf``): UTF-8 JSON, ``{"format": "roadfrf-frf", "version": 1,
...}``; complex arrays as ``{"real": [...], "imag": [...]}``; floats are
written with their shortest exact repr, so a load returns the same bits.
"""

from __future__ import annotations

import io as _io
import json
import os
import re
import stat
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

from .errors import FileFormatError, InputError, RoadFRFError
from .files import atomic_path, atomic_write
from .frf import FRF, HermiteResponse, ModalResponse, ModelResponse, TabulatedResponse
from .limits import ACCELERATION_MAX_M_S2, check_rate, check_speed, float_array
from .records import Profile, Recording
from .vehicle import VehicleMatrices

__all__ = [
    "read_recording",
    "write_recording",
    "read_profile",
    "write_profile",
    "write_table",
    "write_iri",
    "save_frf",
    "load_frf",
    "export_uff",
    "FRF_FORMAT",
    "FRF_VERSION",
    "TIME_TOLERANCE",
    "RECORDING_COLUMNS",
    "profile_columns",
    "iri_columns",
    "IRI_POSITION_COLUMNS",
]

#: The ``format`` field of an FRF file.
FRF_FORMAT = "roadfrf-frf"
#: The FRF file version this roadfrf writes, and the newest it reads.
FRF_VERSION = 1
#: What building an FRF from malformed JSON fields can raise.
_MALFORMED = (
    TypeError,
    ValueError,
    IndexError,
    AttributeError,
    OverflowError,
    np.linalg.LinAlgError,
)

#: Columns of a recording CSV that are not sensors.
RECORDING_COLUMNS = ("time", "speed", "distance", "lat", "lon")
#: Largest allowed deviation of a time step from the mean step, as a
#: fraction of the mean step (1 % jitter is accepted; more is uneven).
TIME_TOLERANCE = 0.01


def write_table(
    path,
    columns: Mapping[str, np.ndarray],
    *,
    comments: Iterable[str] = (),
    fmt: str | None = None,
    empty: Iterable[str] = (),
) -> None:
    """Write named columns as CSV with a header, atomically.

    A NaN or infinite value raises :class:`~roadfrf.errors.RoadFRFError` and
    nothing is written: a result that is not whole is not a result. Only in
    the columns named by ``empty`` a NaN means "no value here" (a stopped
    stretch of a profile) and is written as an empty field.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file to write.
    columns : mapping of str to array_like
        Column name to values, all of one length, in the order to write
        them; the values in whatever unit the format gives the column.
    comments : iterable of str, optional
        Lines written before the header, each as ``# line``. Only recordings
        may have them (method.md section 9); outputs open with the header.
    fmt : str, optional
        ``printf`` format of every value. By default each column gets as
        many significant digits as it needs to keep neighbouring values
        apart (:func:`column_format`): ten, and more for a column such as
        Unix-epoch times, whose values are large against their steps.
    empty : iterable of str, optional
        Columns whose NaN values are written as empty fields.
    """
    if not isinstance(columns, Mapping):
        raise InputError(
            f"columns is a {type(columns).__name__}; a mapping of column names to values is "
            "required.",
            parameter="columns",
        )
    names = list(columns)
    data = np.column_stack([np.asarray(columns[c], dtype=float) for c in names])
    allowed = np.isin(names, list(empty))
    bad_values = ~np.isfinite(data) & ~(np.isnan(data) & allowed)
    if np.any(bad_values):
        bad = names[int(np.argwhere(bad_values)[0, 1])]
        raise RoadFRFError(
            f"{path}: column {bad!r} of the result is not finite; nothing was written."
        )
    buf = _io.StringIO()
    for line in comments:
        buf.write(f"# {line}\n")
    buf.write(",".join(names) + "\n")
    body = _io.StringIO()
    formats = fmt if fmt is not None else [column_format(data[:, j]) for j in range(len(names))]
    np.savetxt(body, data, delimiter=",", fmt=formats)
    text = body.getvalue()
    if np.isnan(data).any():  # only where allowed: an empty field, which CSV readers take as NaN
        text = re.sub(r"(?m)(?<![^,\n])nan(?=,|$)", "", text)
    buf.write(text)
    with atomic_write(path) as fh:
        fh.write(buf.getvalue())


def column_format(values) -> str:
    """The ``printf`` format that writes a column without merging neighbouring values.

    Ten significant digits, or more (up to 17, all a double holds) when the
    column's values are large against their typical step: ``d = ceil(log10(
    max|x| / median|step|)) + 4`` keeps a thousandth of a step, so that a
    Unix-epoch time column (1.7e9 s in steps of 2.5 ms) is written with 16
    digits instead of coming back as one repeated value.

    Parameters
    ----------
    values : array_like, shape (n,)
        The column (NaN allowed, ignored).

    Returns
    -------
    str
        A format such as ``"%.10g"``.
    """
    a = np.asarray(values, dtype=float)
    a = a[np.isfinite(a)]
    digits = 10
    if a.size > 1:
        steps = np.abs(np.diff(a))
        steps = steps[steps > 0]
        largest = float(np.max(np.abs(a)))
        if steps.size and largest > 0:
            with np.errstate(over="ignore", divide="ignore"):
                ratio = largest / float(np.median(steps))
            if np.isfinite(ratio) and ratio > 1:
                digits = int(np.clip(np.ceil(np.log10(ratio)) + 4, 10, 17))
            elif not np.isfinite(ratio):
                digits = 17
    return f"%.{digits}g"


# --------------------------------------------------------------------------
# Reading CSV


#: Largest file the readers read (bytes): hours of a multi-channel record
#: at 400 Hz fit many times over; a larger file is refused before it fills
#: the memory.
MAX_FILE_BYTES = 1 << 30


def _size(n: int) -> str:
    return f"{n / 2**30:.3g} GiB" if n >= 2**30 else f"{n / 2**20:.3g} MiB"


def _input_path(path) -> Path:
    """``path`` as a Path, or an InputError naming the parameter."""
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if not isinstance(path, (str, os.PathLike)):
        shown = repr(path) if len(repr(path)) <= 40 else repr(path)[:37] + "..."
        raise InputError(
            f"path = {shown}; a file name (str or os.PathLike) is required.", parameter="path"
        )
    if not os.fspath(path):
        raise InputError("path is empty; a file name is required.", parameter="path")
    return Path(path)


def _read_bytes(path, kind: str) -> tuple[str, bytes]:
    """The bytes of a regular file of at most :data:`MAX_FILE_BYTES`; never a device or pipe."""
    p = _input_path(path)
    name = str(path)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        fd = os.open(p, flags)  # non-blocking: opening a named pipe does not wait for a writer
    except FileNotFoundError:
        raise InputError(f"{name}: no such file.") from None
    except IsADirectoryError:
        raise InputError(f"{name}: is a folder, not a file.") from None
    except (OSError, ValueError) as exc:  # unreadable, name too long, NUL in the name
        if p.is_dir():
            raise InputError(f"{name}: is a folder, not a file.") from None
        reason = getattr(exc, "strerror", None) or str(exc)
        raise InputError(f"{name}: cannot be read ({reason}).") from None
    st = os.fstat(fd)
    if stat.S_ISDIR(st.st_mode):
        os.close(fd)
        raise InputError(f"{name}: is a folder, not a file.")
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(st.st_mode):
            what = next(
                (
                    label
                    for test, label in (
                        (stat.S_ISCHR, "a character device"),
                        (stat.S_ISBLK, "a block device"),
                        (stat.S_ISFIFO, "a named pipe (FIFO)"),
                        (stat.S_ISSOCK, "a socket"),
                    )
                    if test(st.st_mode)
                ),
                "not a regular file",
            )
            raise InputError(f"{name}: is {what}, not a regular file; {kind} is required.")
        too_big = (
            f"{name}: is larger than {_size(MAX_FILE_BYTES)}, the most roadfrf reads; "
            "split it into shorter files."
        )
        if st.st_size > MAX_FILE_BYTES:
            raise InputError(
                f"{name}: is {_size(st.st_size)}, more than the {_size(MAX_FILE_BYTES)} "
                "roadfrf reads; split it into shorter files."
            )
        try:
            raw = fh.read(MAX_FILE_BYTES + 1)
        except OSError as exc:
            raise InputError(f"{name}: cannot be read ({exc.strerror or exc}).") from None
        if len(raw) > MAX_FILE_BYTES:  # it grew while being read
            raise InputError(too_big)
    return name, raw


def _read_text(path, kind: str = "a CSV text file") -> tuple[str, str]:
    """The file's name (for messages) and its text, decoded as UTF-8 (a BOM is dropped).

    Only a regular file of at most :data:`MAX_FILE_BYTES` is read.
    """
    name, raw = _read_bytes(path, kind)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise FileFormatError(f"{name}: not a UTF-8 text file; {kind} is required.") from None
    if "\x00" in text:
        raise FileFormatError(f"{name}: holds binary data (NUL bytes); {kind} is required.")
    return name, text


def _read_lines(path) -> tuple[str, list[str]]:
    name, text = _read_text(path)
    return name, text.splitlines()


def _is_comment(line: str) -> bool:
    return not line.strip() or line.lstrip().startswith("#")


def _numeric_table(
    path, *, empty: Iterable[str] = (), text: tuple[str, list[str]] | None = None
) -> tuple[str, list[str], np.ndarray, np.ndarray]:
    """Header names, data (n_rows, n_cols) and the file line number of each data row.

    An empty field reads as NaN in the columns named by ``empty`` (an error
    elsewhere); ``text``, the file's name and lines when already read.
    """
    name, lines = _read_lines(path) if text is None else text
    i = 0
    while i < len(lines) and _is_comment(lines[i]):
        i += 1
    if i == len(lines):
        raise FileFormatError(
            f"{name}: the file is empty; a header row and data rows are required."
        )
    header = [h.strip() for h in lines[i].split(",")]
    if any(not h for h in header):
        raise FileFormatError(f"{name}: the header row (line {i + 1}) has an empty column name.")
    if len(set(header)) != len(header):
        dup = next(h for h in header if header.count(h) > 1)
        raise FileFormatError(f"{name}: column {dup!r} appears twice in the header.")
    numbered = [(k, ln) for k, ln in enumerate(lines[i + 1 :], start=i + 2) if not _is_comment(ln)]
    if not numbered:
        raise FileFormatError(f"{name}: the header has no data rows below it.")
    line_no = np.array([k for k, _ in numbered])
    body = [ln for _, ln in numbered]
    data = _fast_parse(body, len(header))
    blank = None
    if data is None:
        data, blank = _careful_parse(name, header, body, line_no, empty=empty)
    bad = ~np.isfinite(data)
    if blank is not None:
        bad &= ~blank  # an empty field where allowed: no value, not a bad one
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise FileFormatError(
            f"{name}: line {line_no[r]}, column {header[c]!r} holds {float(data[r, c])}; "
            "finite numbers are required."
        )
    return name, header, data, line_no


def _fast_parse(body: list[str], n_cols: int) -> np.ndarray | None:
    """numpy's compiled parser; ``None`` when anything is off (the careful parser then explains)."""
    try:
        data = np.loadtxt(body, delimiter=",", dtype=float, ndmin=2, comments=None)
    except ValueError:
        return None
    return data if data.shape == (len(body), n_cols) else None


def _careful_parse(
    name: str, header: list[str], body: list[str], line_no: np.ndarray, empty: Iterable[str] = ()
) -> tuple[np.ndarray, np.ndarray]:
    """Line-by-line parse that names the first bad line and column.

    Returns the data and where an empty field (allowed in the columns of
    ``empty``) was read as NaN.
    """
    rows, blanks = [], []
    blank_ok = [h in set(empty) for h in header]
    for k, line in zip(line_no, body, strict=True):
        fields = line.split(",")
        if len(fields) != len(header):
            raise FileFormatError(
                f"{name}: line {k} has {len(fields)} fields; the header has {len(header)}."
            )
        blank = [ok and not f.strip() for ok, f in zip(blank_ok, fields, strict=True)]
        if any(blank):
            fields = ["nan" if b else f for b, f in zip(blank, fields, strict=True)]
        blanks.append(blank)
        try:
            rows.append([float(f) for f in fields])
        except ValueError:
            col, text = next(
                (h, f.strip()) for h, f in zip(header, fields, strict=True) if not _is_float(f)
            )
            shown = text if len(text) <= 40 else text[:37] + "..."
            raise FileFormatError(
                f"{name}: line {k}, column {col!r} holds {shown!r}; a number is required."
            ) from None
    return np.array(rows, dtype=float), np.array(blanks, dtype=bool).reshape(len(rows), -1)


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _require(value, cls, name: str, what: str) -> None:
    """An InputError naming ``name`` unless ``value`` is a ``cls``."""
    if not isinstance(value, cls):
        raise InputError(f"{name} is a {type(value).__name__}; {what} is required.", parameter=name)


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
    name, header, data, line_no = _numeric_table(path)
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
    )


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
    cols = {"time": recording.time_s, **recording.channels}
    for key, values in (
        ("speed", recording.speed_m_s),
        ("distance", recording.distance_m),
        ("lat", recording.lat_deg),
        ("lon", recording.lon_deg),
    ):
        if values is not None:
            cols[key] = values
    write_table(path, cols, comments=comments)


def read_profile(path) -> tuple[np.ndarray, np.ndarray]:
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
    name, lines = _read_lines(path)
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
    write_table(path, profile_columns(profile), empty=("elevation",))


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
        profile has positions.
    """
    cols = {
        "time": profile.time_s,
        "distance": profile.distance_m,
        "elevation": profile.elevation_m,
    }
    if profile.lat_deg is not None and profile.lon_deg is not None:
        cols["lat"], cols["lon"] = profile.lat_deg, profile.lon_deg
    return cols


# --------------------------------------------------------------------------
# FRF files


def _complex_to_json(a) -> dict:
    a = np.asarray(a, dtype=complex)
    return {
        "shape": list(a.shape),
        "real": a.real.ravel().tolist(),
        "imag": a.imag.ravel().tolist(),
    }


def _complex_from_json(d) -> np.ndarray:
    shape = tuple(int(s) for s in d["shape"])
    re = np.asarray(d["real"], dtype=float)
    im = np.asarray(d["imag"], dtype=float)
    return (re + 1j * im).reshape(shape)


def _real_to_json(a) -> dict:
    a = np.asarray(a, dtype=float)
    return {"shape": list(a.shape), "values": a.ravel().tolist()}


def _real_from_json(d) -> np.ndarray:
    return np.asarray(d["values"], dtype=float).reshape(tuple(int(s) for s in d["shape"]))


def _model_to_json(model) -> dict:
    if isinstance(model, ModalResponse):
        return {
            "kind": "modal",
            "poles_rad_s": _complex_to_json(model.poles_rad_s),
            "residues": _complex_to_json(model.residues),
            "derivative_order": int(model.derivative_order),
        }
    if isinstance(model, HermiteResponse):
        return {
            "kind": "hermite",
            "nodes_hz": _real_to_json(model.nodes_hz),
            "coefficients": _complex_to_json(model.coefficients),
        }
    if isinstance(model, TabulatedResponse):
        return {
            "kind": "tabulated",
            "freq_hz": _real_to_json(model.freq_hz),
            "values": _complex_to_json(model.values),
        }
    if isinstance(model, ModelResponse):
        m = model.matrices
        return {
            "kind": "model",
            "sensors": list(model.sensors),
            "matrices": {
                key: _real_to_json(getattr(m, key)) for key in ("M", "C", "K", "Kt", "Ct")
            },
            "dof_names": list(m.dof_names),
            "contact_names": list(m.contact_names),
            "sensor_rows": {k: list(map(float, v)) for k, v in m.sensors.items()},
        }
    raise InputError(f"Cannot save an FRF represented by {type(model).__name__}.")


def _model_from_json(d):
    kind = d["kind"]
    if kind == "modal":
        return ModalResponse(
            _complex_from_json(d["poles_rad_s"]),
            _complex_from_json(d["residues"]),
            int(d["derivative_order"]),
        )
    if kind == "hermite":
        return HermiteResponse(
            _real_from_json(d["nodes_hz"]), _complex_from_json(d["coefficients"])
        )
    if kind == "tabulated":
        return TabulatedResponse(_real_from_json(d["freq_hz"]), _complex_from_json(d["values"]))
    if kind == "model":
        mats = VehicleMatrices(
            **{k: _real_from_json(v) for k, v in d["matrices"].items()},
            dof_names=tuple(d["dof_names"]),
            contact_names=tuple(d["contact_names"]),
            sensors=d["sensor_rows"],
        )
        return ModelResponse(mats, tuple(d["sensors"]))
    raise KeyError(kind)


def _finite_or_none(x: float):
    return float(x) if np.isfinite(x) else None


def frf_to_json(frf: FRF) -> str:
    """The FRF file's text (see the module docstring).

    Parameters
    ----------
    frf : FRF
        The FRF to store; its ``info`` must hold only what JSON can.

    Returns
    -------
    str
        The JSON text, ending with a newline; every float in its shortest
        exact repr.

    Raises
    ------
    TypeError, ValueError
        When a value is not finite or ``info`` holds what JSON cannot.
    """
    doc = {
        "format": FRF_FORMAT,
        "version": FRF_VERSION,
        "sensors": list(frf.sensors),
        "wheelbase_m": float(frf.wheelbase_m),
        "method": frf.method,
        "band_hz": [_finite_or_none(b) for b in frf.band_hz],
        "model": _model_to_json(frf.model),
        "quality_freq_hz": _real_to_json(frf.quality_freq_hz),
        "quality": _real_to_json(frf.quality),
        "noise_std_m_s2": {  # in the order of the sensors, which load_frf checks
            k: float(frf.noise_std_m_s2[k])
            for k in sorted(
                frf.noise_std_m_s2,
                key=lambda s: frf.sensors.index(s) if s in frf.sensors else len(frf.sensors),
            )
        },
        "info": frf.info,
    }
    return json.dumps(doc, indent=1, allow_nan=False) + "\n"


def save_frf(path, frf: FRF) -> None:
    """Save an FRF to a versioned JSON file, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (by convention ``.frf``).
    frf : FRF
        The FRF to store.

    Raises
    ------
    RoadFRFError
        When the FRF cannot be stored (a NaN, or an ``info`` entry JSON
        cannot hold); nothing is written.
    """
    _require(frf, FRF, "frf", "a roadfrf.FRF")
    try:
        text = frf_to_json(frf)
    except (TypeError, ValueError) as exc:  # a NaN, or an entry of info JSON cannot hold
        raise RoadFRFError(
            f"{path}: the FRF cannot be saved ({exc}); nothing was written."
        ) from None
    with atomic_write(path) as fh:
        fh.write(text)


def _no_constant(text: str):
    raise ValueError(f"{text} is not a number an FRF file may hold")


def _finite_float(text: str) -> float:
    value = float(text)
    if not np.isfinite(value):
        raise ValueError(f"{text} overflows")
    return value


#: Largest ``|H| / (2 pi f)^2`` an FRF may show: how many times the road's
#: displacement a sensor moves. A car amplifies it about 10-fold at most
#: (at resonance); 1000-fold is no car.
MAX_TRANSMISSIBILITY = 1.0e3
#: Smallest largest ``|H| / (2 pi f)^2`` over sensors and frequencies: an
#: FRF under it gives (nearly) no response at all.
MIN_TRANSMISSIBILITY = 1.0e-3


def _check_loaded(name: str, frf: FRF) -> None:
    """Consistency an FRF file must have beyond its fields' types, and the physics of a car."""
    from .limits import WHEELBASE_RANGE_M

    problem = None
    lo, hi = frf.band_hz
    noise = frf.noise_std_m_s2
    model_sensors = getattr(frf.model, "sensors", None)
    if not frf.sensors:
        problem = "it names no sensors"
    elif len(set(frf.sensors)) != len(frf.sensors):
        problem = "it names a sensor twice"
    elif not WHEELBASE_RANGE_M[0] <= frf.wheelbase_m <= WHEELBASE_RANGE_M[1]:
        problem = (
            f"its wheelbase_m of {frf.wheelbase_m:.4g} m is not a road vehicle's, "
            f"{WHEELBASE_RANGE_M[0]:g} to {WHEELBASE_RANGE_M[1]:g} m"
        )
    elif not (0.0 <= lo < hi):
        problem = f"its band {lo:g} to {hi:g} Hz is not 0 <= low < high"
    elif frf.quality.ndim != 1 or frf.quality.shape != frf.quality_freq_hz.shape:
        problem = "its quality and quality frequencies differ in shape"
    elif any(v < 0 for v in noise.values()):
        problem = "it holds a negative noise level"
    elif any(v > ACCELERATION_MAX_M_S2 for v in noise.values()):
        problem = (
            f"its noise_std_m_s2 holds {max(noise.values()):.4g} m/s^2, beyond any "
            f"accelerometer's range of {ACCELERATION_MAX_M_S2:g} m/s^2"
        )
    elif noise and set(noise) != set(frf.sensors):
        problem = (
            f"its sensors ({', '.join(frf.sensors)}) differ from those of its noise_std_m_s2 "
            f"({', '.join(noise)})"
        )
    elif noise and tuple(noise) != frf.sensors:
        problem = (
            f"its sensors are listed as {', '.join(frf.sensors)} but its noise_std_m_s2 as "
            f"{', '.join(noise)}; the list was reordered"
        )
    elif model_sensors is not None and tuple(model_sensors) != frf.sensors:
        problem = (
            f"its sensors ({', '.join(frf.sensors)}) differ from its model's "
            f"({', '.join(map(str, model_sensors))})"
        )
    if problem is None:
        problem = _implausible_response(frf)
    if problem is not None:
        raise FileFormatError(f"{name}: corrupt FRF file ({problem}).")


def _implausible_response(frf: FRF) -> str | None:
    """What makes the FRF's response no car's, or ``None``.

    It must be finite (0.5 to 30 Hz, and in its band), move each sensor by
    at most :data:`MAX_TRANSMISSIBILITY` times the road (``|H| / (2 pi
    f)^2``, 0.5 to 30 Hz), respond at all, and an axle sensor
    (``rear_axle``, ``front_axle``) must follow its own contact more than
    the other (between 1 and 6 Hz, where the paper's car does so 7 to 35
    times over): a sensor list reordered against the model's rows fails it.
    """
    lo, hi = frf.band_hz
    n = len(frf.sensors)
    f = np.geomspace(0.5, 30.0, 40)  # where every car responds, whatever the band
    in_band = 0.5 * (lo + min(hi, 2 * lo + 1.0))
    try:
        with np.errstate(all="ignore"):
            H = frf.response(f)
            gain = np.abs(H) / (2 * np.pi * f) ** 2
            finite = np.all(np.isfinite(frf.response(np.array([in_band]))))
    except (InputError, *_MALFORMED):
        H, finite = None, False
    if H is None or H.shape != (n, 2, f.size) or not (finite and np.all(np.isfinite(gain))):
        return (
            f"its {frf.model.kind} model does not give finite values for the {n} "
            f"sensor{'s' if n != 1 else ''} it names"
        )
    i, c, k = np.unravel_index(int(np.argmax(gain)), gain.shape)
    if gain[i, c, k] > MAX_TRANSMISSIBILITY:
        return (
            f"its model moves sensor {frf.sensors[i]!r} {gain[i, c, k]:.3g} times the road under "
            f"the {('rear', 'front')[c]} contact at {f[k]:.3g} Hz, where a car moves at most about "
            f"10 times, so no more than {MAX_TRANSMISSIBILITY:g} is accepted"
        )
    if gain.max() < MIN_TRANSMISSIBILITY:
        return (
            f"its model gives no response: at most {gain.max():.3g} times the road's "
            f"displacement from {f[0]:.3g} to {f[-1]:.3g} Hz"
        )
    band = (f >= 1.0) & (f <= 6.0)
    if band.any():
        for own, sensor in enumerate(("rear_axle", "front_axle")):
            if sensor not in frf.sensors:
                continue
            j = frf.sensors.index(sensor)
            with np.errstate(all="ignore"):
                ratio = float(np.median(gain[j, own, band] / gain[j, 1 - own, band]))
            if not ratio >= 2.0:
                return (
                    f"its row for {sensor!r} follows the {('front', 'rear')[own]} contact as much "
                    f"as the {('rear', 'front')[own]} one ({ratio:.2g} times, median over 1 to "
                    "6 Hz, where an axle follows its own contact several times more): the "
                    "sensors are listed in another order than the model's rows"
                )
    return None


def _bool_inside(value, where: str = "") -> str | None:
    """The place of the first true/false in a parsed JSON value, or ``None``."""
    if isinstance(value, bool):
        return where or "value"
    if isinstance(value, dict):
        items = value.items()
    elif isinstance(value, list):
        items = ((f"{i}", v) for i, v in enumerate(value))
    else:
        return None
    for key, v in items:
        found = _bool_inside(v, f"{where}[{key!r}]" if where else repr(key))
        if found is not None:
            return found
    return None


def load_frf(path) -> FRF:
    """Load an FRF file written by :func:`save_frf`.

    Parameters
    ----------
    path : str or os.PathLike
        The FRF file.

    Returns
    -------
    FRF
        The FRF as saved, bit for bit.

    Raises
    ------
    InputError
        When the file cannot be read.
    FileFormatError
        Not an FRF file, corrupt, or written by a newer roadfrf.
    """
    name, text = _read_text(path, "an FRF file (JSON text) written by 'roadfrf calibrate'")
    try:
        doc = json.loads(text, parse_constant=_no_constant, parse_float=_finite_float)
    except (ValueError, RecursionError):  # JSONDecodeError, NaN, 1e999, a 5000-digit integer
        raise FileFormatError(
            f"{name}: not an FRF file (not valid JSON of finite numbers); use one written by "
            "'roadfrf calibrate'."
        ) from None
    if not isinstance(doc, dict) or doc.get("format") != FRF_FORMAT:
        raise FileFormatError(
            f"{name}: not a roadfrf FRF file (its 'format' is not {FRF_FORMAT!r})."
        )
    version = doc.get("version")
    if not isinstance(version, int) or isinstance(version, bool):
        raise FileFormatError(
            f"{name}: the FRF file has no integer 'version'; version {FRF_VERSION} is read."
        )
    if version > FRF_VERSION:
        raise FileFormatError(
            f"{name}: FRF file version {version} is newer than this roadfrf reads "
            f"(up to {FRF_VERSION}); upgrade roadfrf."
        )
    if version < 1:
        raise FileFormatError(
            f"{name}: FRF file version {version} is not valid; "
            f"versions 1 to {FRF_VERSION} are read."
        )
    flag = _bool_inside({k: v for k, v in doc.items() if k != "info"})
    if flag is not None:
        raise FileFormatError(
            f"{name}: corrupt FRF file (its {flag} is true or false where a number or a "
            "name belongs)."
        )
    wheelbase = doc.get("wheelbase_m")
    if not isinstance(wheelbase, (int, float)):
        raise FileFormatError(
            f"{name}: corrupt FRF file (its 'wheelbase_m' is {wheelbase!r:.40}; a number of "
            "metres is required)."
        )
    try:
        band = doc["band_hz"]
        frf = FRF(
            sensors=tuple(_name(s) for s in doc["sensors"]),
            wheelbase_m=float(doc["wheelbase_m"]),
            method=_name(doc["method"]),
            band_hz=(
                float(band[0]) if band[0] is not None else 0.0,
                float(band[1]) if band[1] is not None else np.inf,
            ),
            model=_model_from_json(doc["model"]),
            quality_freq_hz=_real_from_json(doc["quality_freq_hz"]),
            quality=_real_from_json(doc["quality"]),
            noise_std_m_s2={_name(k): float(v) for k, v in doc["noise_std_m_s2"].items()},
            info=dict(doc["info"]),
        )
    except InputError as exc:
        raise FileFormatError(f"{name}: corrupt FRF file ({str(exc).rstrip('.')}).") from None
    except (KeyError, *_MALFORMED):
        raise FileFormatError(
            f"{name}: corrupt FRF file (fields missing or inconsistent)."
        ) from None
    _check_loaded(name, frf)
    return frf


def _name(value) -> str:
    """A sensor or method name as stored: a non-empty string."""
    if not isinstance(value, str) or not value:
        raise TypeError("names are non-empty strings")
    return value


def export_uff(path, frf: FRF, freq_hz) -> None:
    """Export the FRF to Universal File Format dataset 58 (one record per entry).

    Each sensor x contact pair becomes one dataset 58 record: function type
    4 (frequency response function), abscissa in Hz, ordinate complex
    acceleration per displacement (s^-2), response node = sensor index + 1,
    reference node = contact (1 rear, 2 front), both in the vertical (+Z,
    direction 3). Needs the optional dependency ``pyuff``.

    Parameters
    ----------
    path : str or os.PathLike
        The UFF file to write, atomically.
    frf : FRF
        The FRF to export.
    freq_hz : array_like, shape (nf,)
        Frequencies to evaluate it at (Hz).

    Raises
    ------
    InputError
        When ``pyuff`` is not installed.
    RoadFRFError
        When the FRF is not finite on ``freq_hz``; nothing is written.
    """
    try:
        import pyuff
    except ImportError:  # pragma: no cover - depends on the installation
        raise InputError(
            "UFF export needs the optional package pyuff (pip install roadfrf[uff])."
        ) from None
    _require(frf, FRF, "frf", "a roadfrf.FRF")
    f = float_array(freq_hz, "freq_hz")
    H = frf.response(f)
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(H))):
        raise RoadFRFError(
            f"{path}: the FRF is not finite on the export grid; nothing was written."
        )
    contacts = ("rear", "front")
    datasets = []
    for i, sensor in enumerate(frf.sensors):
        for c, contact in enumerate(contacts):
            datasets.append(
                pyuff.prepare_58(
                    binary=0,
                    id1=f"roadfrf {frf.method} FRF",
                    id2=f"{sensor} / {contact} contact",
                    id3="acceleration per road displacement",
                    id4=f"wheelbase {frf.wheelbase_m:g} m",
                    id5="roadfrf",
                    func_type=4,
                    rsp_node=i + 1,
                    rsp_dir=3,
                    ref_node=c + 1,
                    ref_dir=3,
                    ord_data_type=5,  # complex, single precision in ASCII
                    abscissa_spacing=1
                    if f.size > 1 and np.allclose(np.diff(f), f[1] - f[0])
                    else 0,
                    abscissa_spec_data_type=18,  # frequency
                    abscissa_axis_units_lab="Hz",
                    ordinate_spec_data_type=12,  # acceleration
                    ordinate_axis_units_lab="m/s^2",
                    orddenom_spec_data_type=8,  # displacement
                    orddenom_axis_units_lab="m",
                    data=H[i, c],
                    x=f,
                )
            )
    with atomic_path(path, suffix=".uff") as tmp:  # pyuff appends to a file; a new one here
        pyuff.UFF(tmp).write_sets(datasets, mode="overwrite")


def write_iri(path, report, *, source: str = "", positions=None) -> None:
    """Write an IRI segment report CSV: ``start``, ``end`` (m), ``iri`` (m/km), class, ride.

    Columns beyond method.md's three: ``iso8608_class`` (letter), ``gd_n0``
    (fitted Gd(n0), m^3) and ``ride`` (FHWA category). The file opens with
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
        (see :func:`roadfrf.gps.segment_positions`).
    """
    from .roughness import IRIReport

    _require(report, IRIReport, "report", "a roadfrf.IRIReport (from roadfrf.iri)")
    if source:
        warnings.warn(
            "write_iri(source=...) is ignored: an IRI CSV opens with its header row.",
            DeprecationWarning,
            stacklevel=2,
        )
    cols = iri_columns(report, positions)
    formats = {"iso8608_class": "{}", "ride": "{}", "gd_n0": "{:.6g}"}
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
    report : roadfrf.roughness.IRIReport
        The segments.
    positions : mapping of str to array_like, optional
        Segment end positions, keyed by :data:`IRI_POSITION_COLUMNS` (degrees).

    Returns
    -------
    dict of str to list
        ``start``, ``end`` (m), ``iri`` (m/km), ``iso8608_class``,
        ``gd_n0`` (m^3), ``ride``, then the position columns when given.
    """
    cols = {
        "start": [float(x) for x in report.start_m],
        "end": [float(x) for x in report.end_m],
        "iri": [float(x) for x in report.iri_m_km],
        "iso8608_class": list(report.iso_class),
        "gd_n0": [float(x) for x in report.gd_n0_m3],
        "ride": list(report.ride_category),
    }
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
