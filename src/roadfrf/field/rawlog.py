"""Raw accelerometer logs of phones and loggers, and ``roadfrf import``.

A raw log is a delimited text file (comma, tab or semicolon; a decimal comma
is accepted with the last two) with a header row, optionally after ``#``
lines. Its columns are found by name, in any case, with a unit in brackets
or parentheses after the name (``Acceleration x (m/s^2)``, ``gFx``,
``az [g]``):

- time: ``time``, ``timestamp``, ``t``, ``seconds_elapsed``, or a name with
  ``time`` or ``stamp`` in it (``Time since start in ms``). Seconds,
  milliseconds, microseconds, nanoseconds (numbers, relative or since
  1970) or ISO 8601 date-times; the unit is taken from the header, else
  from the numbers (see :func:`time_in_seconds`), and is stated.
- acceleration: three axis columns ending in ``x``, ``y``, ``z``
  (``x,y,z``, ``ax,ay,az``, ``acc_x``, ``accelerationX``, ``gFx``), or one
  vertical column (``vertical``, ``acc``, ``acceleration``, ``z`` alone).
  In m/s^2 or g: declared in the header, given by the caller, or read off
  gravity's magnitude (about 9.8 or about 1), and stated.
- gyroscope (optional, in the same file): three axis columns whose name
  holds ``gyro``, ``rotation_rate`` or ``angular`` (``gyro_x``,
  ``rotationRateX``, ``gyroX (rad/s)``), in the accelerometer's axes; in
  rad/s or deg/s, declared in the header or read off their size (a car
  turns at well under 2 rad/s, so rates whose 99th percentile passes it are
  deg/s), and stated. The vertical is then tracked with them
  (:func:`roadfrf.field.orientation.vertical_acceleration`).

:func:`roadfrf.field.logimport.import_log` turns such a log (and a GPS track on
the same clock, :mod:`roadfrf.field.gps`) into recordings.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass, field
from datetime import datetime, timezone
from typing import Literal

import numpy as np

from ..errors import FileFormatError, InputError

__all__ = [
    "ACCEL_UNITS",
    "G_M_S2",
    "RawTable",
    "RawAccel",
    "TIME_UNITS",
    "accel_columns",
    "gyro_columns",
    "normalise",
    "read_accel_log",
    "read_table",
    "time_in_seconds",
]

AccelUnits = Literal["auto", "m/s2", "g"]
TimeUnit = Literal["auto", "s", "ms", "us", "ns"]
ACCEL_UNITS: tuple[AccelUnits, ...] = ("auto", "m/s2", "g")
TIME_UNITS: tuple[TimeUnit, ...] = ("auto", "s", "ms", "us", "ns")
#: Standard gravity (m/s^2), the value of 1 g.
G_M_S2 = 9.80665
#: Seconds per unit of time.
_SECONDS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}
#: Time column names in order of preference (normalised: lower case, ``_`` for separators).
TIME_NAMES = ("time", "timestamp", "t", "seconds_elapsed", "elapsed", "time_s", "ts")
#: Names of a single vertical acceleration column.
VERTICAL_NAMES = ("vertical", "acc", "accel", "acceleration", "a", "acc_z", "az", "z")
#: Sampling rates the "auto" time unit accepts for epoch times (Hz): GPS to accelerometer.
PLAUSIBLE_RATE_HZ = (0.05, 20_000.0)
#: Epoch times (s since 1970) are taken as absolute between these years' starts.
_EPOCH_RANGE_S = (3.0e8, 4.2e9)  # 1979 to 2103


# --------------------------------------------------------------------------
# Tables


@dataclass(frozen=True)
class RawTable:
    """A delimited text table as read: header names and text fields per column.

    Attributes
    ----------
    source : str
        The file name, for messages.
    names : tuple of str
        Header names as written.
    columns : dict of str to ndarray of str
        Fields of each column, stripped.
    delimiter : str
        The separator found.
    decimal_comma : bool
        Whether numbers use a decimal comma.
    first_line : int
        File line number of the first data row (1-based).
    """

    source: str
    names: tuple[str, ...]
    columns: dict
    delimiter: str
    decimal_comma: bool
    first_line: int

    def text(self, name: str) -> np.ndarray:
        """A column's fields, a decimal comma turned into a point.

        Parameters
        ----------
        name : str
            Header name as written.

        Returns
        -------
        ndarray of str, shape (n,)
            The fields.
        """
        text = self.columns[name]
        return np.char.replace(text, ",", ".") if self.decimal_comma else text

    def numbers(self, name: str) -> np.ndarray:
        """A column as floats; empty fields are NaN.

        Parameters
        ----------
        name : str
            Header name as written.

        Returns
        -------
        ndarray, shape (n,)
            The values.
        """
        text = self.columns[name]
        if self.decimal_comma:
            text = np.char.replace(text, ",", ".")
        text = np.where(text == "", "nan", text)
        try:
            return text.astype(float)
        except ValueError:
            bad = next(i for i, f in enumerate(text) if not _is_number(f))
            field_text = str(text[bad])
            shown = field_text if len(field_text) <= 40 else field_text[:37] + "..."
            raise FileFormatError(
                f"{self.source}: line {self.first_line + bad}, column {name!r} holds "
                f"{shown!r}; a number is required."
            ) from None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _delimiter(header: str) -> str:
    counts = {d: header.count(d) for d in ("\t", ";", ",")}
    if counts["\t"]:
        return "\t"
    if counts[";"]:
        return ";"
    return ","


def read_table(path, *, what: str = "a raw log") -> RawTable:
    """Read a delimited text file with a header row (comma, tab or semicolon).

    Leading blank lines, ``#`` lines and a spreadsheet's ``sep=`` line are
    skipped; fields may be quoted. With tab or semicolon separators a
    decimal comma (``0,981``) is accepted.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    what : str
        What the file should be, for messages.

    Returns
    -------
    RawTable
        The header and the fields of each column.
    """
    from ..io.text import _read_text  # the one reader of text files, with its checks

    name, text = _read_text(path, f"{what} (delimited text)")
    lines = text.splitlines()
    i = 0
    while i < len(lines) and (
        not lines[i].strip()
        or lines[i].lstrip().startswith("#")
        or lines[i].strip().lower().startswith("sep=")
    ):
        i += 1
    if i == len(lines):
        raise FileFormatError(
            f"{name}: the file is empty; a header row and data rows are required."
        )
    delimiter = _delimiter(lines[i])
    rows = [
        r
        for r in csv.reader(lines[i:], delimiter=delimiter, skipinitialspace=True)
        if r and any(f.strip() for f in r) and not r[0].lstrip().startswith("#")
    ]
    header = tuple(h.strip() for h in rows[0])
    if any(not h for h in header):
        empty = [k for k, h in enumerate(header) if not h]
        if empty == [len(header) - 1]:  # a trailing separator on every line
            header = header[:-1]
        else:
            raise FileFormatError(
                f"{name}: the header row (line {i + 1}) has an empty column name."
            )
    if len(set(header)) != len(header):
        dup = next(h for h in header if header.count(h) > 1)
        raise FileFormatError(f"{name}: column {dup!r} appears twice in the header.")
    body = rows[1:]
    if not body:
        raise FileFormatError(f"{name}: the header has no data rows below it.")
    width = len(header)
    for k, r in enumerate(body):
        if len(r) < width or (len(r) > width and any(f.strip() for f in r[width:])):
            raise FileFormatError(
                f"{name}: data row {k + 1} (near line {i + 2 + k}) has {len(r)} fields; "
                f"the header has {width}."
            )
    fields = np.array([[f.strip() for f in r[:width]] for r in body], dtype=str)
    columns = {h: fields[:, c] for c, h in enumerate(header)}
    sample = " ".join(fields[: min(50, len(fields))].ravel())
    decimal_comma = delimiter != "," and bool(re.search(r"\d,\d", sample))
    return RawTable(name, header, columns, delimiter, decimal_comma, i + 2)


# --------------------------------------------------------------------------
# Column names


def normalise(name: str) -> tuple[str, str]:
    """A header name as a key and a unit: ``Acc x (m/s^2)`` is ``acc_x``, ``m/s^2``.

    Parameters
    ----------
    name : str
        Header name as written.

    Returns
    -------
    key : str
        Lower case, runs of other characters than letters and digits as
        ``_``, a camel-case axis split off (``accelerationX`` ->
        ``acceleration_x``).
    unit : str
        What stood in the last brackets or parentheses, stripped, or ``""``.
    """
    text = name.strip().strip('"').strip("'")
    unit = ""
    m = re.search(r"[\[(]([^\[\]()]*)[\])]\s*$", text)
    if m:
        unit = m.group(1).strip()
        text = text[: m.start()]
    text = re.sub(r"(?<=[a-z])([XYZ])$", r"_\1", text.strip())  # accelerationX, gFx stays
    key = re.sub(r"[^a-z0-9]+", "_", text.lower()).strip("_")
    return key, unit


def _time_column(names) -> str | None:
    keys = {n: normalise(n)[0] for n in names}
    for wanted in TIME_NAMES:
        for n, k in keys.items():
            if k == wanted:
                return n
    for n, k in keys.items():
        if "time" in k or "stamp" in k:
            return n
    return None


_AXIS = re.compile(r"^(?P<prefix>[a-z0-9_]*?)_?(?P<axis>[xyz])$")
_NOT_ACCEL = ("gyro", "rot", "mag", "orient", "angle", "grav", "gps", "loc", "pos", "euler", "quat")


def _axis_groups(names) -> dict[str, dict[str, str]]:
    groups: dict[str, dict[str, str]] = {}
    for n in names:
        key, _ = normalise(n)
        m = _AXIS.match(key)
        if not m:
            continue
        prefix = m.group("prefix").strip("_")
        if any(word in prefix for word in _NOT_ACCEL):
            continue
        groups.setdefault(prefix, {})[m.group("axis")] = n
    return groups


def _accel_like(prefix: str) -> bool:
    return prefix in ("", "a", "g", "gf", "f", "acc", "accel") or "acc" in prefix


def accel_columns(names) -> tuple[str, ...]:
    """The acceleration columns of a header: three axes ``x, y, z``, or one vertical column.

    Parameters
    ----------
    names : sequence of str
        Header names as written.

    Returns
    -------
    tuple of str
        Three names (x, y, z) or one.

    Raises
    ------
    InputError
        When the header names no acceleration (the message lists what is
        accepted).
    """
    groups = {p: g for p, g in _axis_groups(names).items() if _accel_like(p)}
    full = {p: g for p, g in groups.items() if len(g) == 3}
    if full:
        # with gravity first: the vertical is found from it ("linear" has it removed)
        prefix = sorted(full, key=lambda p: ("linear" in p or "user" in p, len(p)))[0]
        return tuple(full[prefix][a] for a in "xyz")
    keys = {n: normalise(n)[0] for n in names}
    for wanted in VERTICAL_NAMES:
        for n, k in keys.items():
            if k == wanted:
                return (n,)
    raise InputError(
        "no acceleration columns found in the header "
        f"({', '.join(names)}); three axis columns such as x,y,z / ax,ay,az / acc_x,acc_y,acc_z "
        "or one vertical column (vertical, acc, z) are required."
    )


# --------------------------------------------------------------------------
# Time


_ISO = re.compile(
    r"^(\d{4})-(\d{2})-(\d{2})[T ](\d{2}):(\d{2}):(\d{2}(?:[.,]\d+)?)\s*"
    r"(Z|[+-]\d{2}:?\d{2})?$"
)
_CLOCK = re.compile(r"^(\d{1,2}):(\d{2}):(\d{2})(?:[.:,](\d+))?$")


def _iso_seconds(text: np.ndarray) -> np.ndarray | None:
    """Seconds since 1970 of ISO 8601 date-times (UTC unless an offset says otherwise)."""
    out = np.empty(text.size)
    for k, s in enumerate(text):
        m = _ISO.match(s)
        if not m:
            return None
        y, mo, d, h, mi = (int(m.group(i)) for i in range(1, 6))
        sec = float(m.group(6).replace(",", "."))
        base = datetime(y, mo, d, h, mi, tzinfo=timezone.utc).timestamp()
        offset = 0.0
        if m.group(7) and m.group(7) != "Z":
            z = m.group(7).replace(":", "")
            offset = (1 if z[0] == "+" else -1) * (int(z[1:3]) * 3600 + int(z[3:5]) * 60)
        out[k] = base + sec - offset
    return out


def _clock_seconds(text: np.ndarray) -> np.ndarray | None:
    """Seconds since midnight of ``HH:MM:SS.fff`` (or ``HH:MM:SS:fff``) times of day."""
    out = np.empty(text.size)
    for k, s in enumerate(text):
        m = _CLOCK.match(s)
        if not m:
            return None
        frac = m.group(4) or "0"
        out[k] = int(m.group(1)) * 3600 + int(m.group(2)) * 60 + int(m.group(3))
        out[k] += int(frac) / 10 ** len(frac)
    return out


_UNIT_WORDS = {
    "s": ("s", "sec", "secs", "second", "seconds"),
    "ms": ("ms", "msec", "millis", "millisecond", "milliseconds"),
    "us": ("us", "usec", "micros", "microsecond", "microseconds"),
    "ns": ("ns", "nsec", "nanos", "nanosecond", "nanoseconds"),
}


def _unit_from_name(name: str) -> str | None:
    """The time unit a header name declares: ``Time (s)``, ``time_ms``, ``... in ms``."""
    key, unit = normalise(name)
    tokens = [unit.lower().replace("µ", "u").replace("μ", "u")] + key.split("_")[1:]
    for u, words in _UNIT_WORDS.items():
        if any(tok in words for tok in tokens):
            return u
    if key.startswith("seconds"):
        return "s"
    return None


def time_in_seconds(
    values,
    *,
    unit: TimeUnit = "auto",
    name: str = "time",
    source: str = "<memory>",
    typical_rate_hz: float = 100.0,
) -> tuple[np.ndarray, bool, str]:
    """Times of a log in seconds, with the unit found and what was concluded.

    With ``unit="auto"`` the unit comes from the column name (``(s)``,
    ``[ms]``, ``in ms``, ``_ns``), else from the numbers: epoch times
    (since 1970) are recognised by their size in s, ms, us or ns; other
    times by their median step, the unit that makes the sampling rate
    closest to ``typical_rate_hz`` on a log scale (an accelerometer's 100
    Hz, a GPS receiver's 1 Hz); epoch times need a rate within 0.05 Hz to
    20 kHz.

    Parameters
    ----------
    values : array_like of str or float, shape (n,)
        The time column as read.
    unit : {"auto", "s", "ms", "us", "ns"}
        The unit of numeric times; ISO 8601 date-times need none.
    name : str
        The column's header name (its unit may be there).
    source : str
        File name for messages.
    typical_rate_hz : float
        The rate the "auto" unit makes the median step closest to (Hz).

    Returns
    -------
    time_s : ndarray, shape (n,)
        Times (s), in file order; absolute ones as seconds since 1970.
    absolute : bool
        Whether the times are absolute (ISO 8601 or epoch), so that another
        file's absolute times can be matched with them.
    note : str
        One sentence saying how the times were read.
    """
    if unit not in TIME_UNITS:
        raise InputError(
            f"time_unit={unit!r} is unknown; allowed: {', '.join(TIME_UNITS)}.",
            parameter="time_unit",
        )
    text = np.asarray(values)
    if text.dtype.kind in "US":
        text = np.char.strip(text.astype(str))
        numeric = all(_is_number(s) for s in text[: min(20, text.size)])
        if not numeric:
            t = _iso_seconds(text)
            if t is not None:
                return t, True, f"column {name!r} read as ISO 8601 date-times"
            t = _clock_seconds(text)
            if t is not None:
                return t, False, f"column {name!r} read as times of day (HH:MM:SS)"
            first = str(text[0]) if len(text[0]) <= 40 else str(text[0])[:37] + "..."
            raise FileFormatError(
                f"{source}: column {name!r} holds {first!r}; times as numbers (s, ms, us, ns) "
                "or ISO 8601 date-times are required."
            )
        raw = np.where(text == "", "nan", text).astype(float)
    else:
        raw = np.asarray(values, dtype=float)
    finite = raw[np.isfinite(raw)]
    if finite.size < 2:
        raise FileFormatError(f"{source}: column {name!r} has fewer than 2 times.")
    if unit == "auto":
        declared = _unit_from_name(name)
        if declared is not None:
            chosen, why = declared, "by its name"
        else:
            chosen, why = _guess_unit(finite, typical_rate_hz), None
        if why is None:
            dt = float(np.median(np.abs(np.diff(np.sort(finite)))))
            step = dt * _SECONDS[chosen]
            why = f"from its values (median step {_short(step)}, {1 / step:.4g} Hz)"
        note = f"column {name!r} taken as {chosen} {why}"
    else:
        chosen = unit
        note = f"column {name!r} in {unit} as told"
    t = raw * _SECONDS[chosen]
    absolute = bool(_EPOCH_RANGE_S[0] < np.nanmedian(t) < _EPOCH_RANGE_S[1])
    return t, absolute, note


def _short(step_s: float) -> str:
    if step_s >= 1:
        return f"{step_s:.3g} s"
    if step_s >= 1e-3:
        return f"{step_s * 1e3:.3g} ms"
    return f"{step_s * 1e6:.3g} us"


def _guess_unit(raw: np.ndarray, typical_rate_hz: float = 100.0) -> str:
    steps = np.diff(np.sort(raw))
    steps = steps[steps > 0]
    if steps.size == 0:
        return "s"
    dt = float(np.median(steps))
    t0 = float(np.median(raw))
    lo, hi = PLAUSIBLE_RATE_HZ
    for u in ("s", "ms", "us", "ns"):  # an epoch time of a plausible rate decides
        rate = 1.0 / (dt * _SECONDS[u])
        if _EPOCH_RANGE_S[0] < t0 * _SECONDS[u] < _EPOCH_RANGE_S[1] and lo <= rate <= hi:
            return u
    return min(_SECONDS, key=lambda u: abs(np.log(1.0 / (dt * _SECONDS[u]) / typical_rate_hz)))


# --------------------------------------------------------------------------
# Accelerations


@dataclass(frozen=True, eq=False)
class RawAccel:
    """An accelerometer log as read: its samples in file order, in m/s^2.

    Attributes
    ----------
    source : str
        The file name.
    time_s : ndarray, shape (n,)
        Times (s) as read (not sorted); absolute ones since 1970.
    accel_m_s2 : ndarray, shape (k, n)
        Three axes or one vertical column (m/s^2).
    columns : tuple of str
        The header names they came from.
    absolute : bool
        Whether the times are absolute.
    notes : tuple of str
        What was found and concluded (time unit, acceleration unit).
    gyro_rad_s : ndarray, shape (3, n), or None
        The gyroscope's rates in the accelerometer's axes (rad/s), when the
        log has them.
    """

    source: str
    time_s: np.ndarray
    accel_m_s2: np.ndarray
    columns: tuple[str, ...]
    absolute: bool
    notes: tuple[str, ...] = field(default_factory=tuple)
    gyro_rad_s: np.ndarray | None = None


_GYRO_WORDS = ("gyro", "rotation_rate", "rotationrate", "rot_rate", "angular")
#: Rates whose 99th percentile exceeds this are taken as deg/s (a car turns slower, rad/s).
GYRO_RAD_S_MAX = 2.0


def gyro_columns(names) -> tuple[str, ...] | None:
    """The gyroscope's three axis columns of a header (x, y, z), or ``None``.

    Parameters
    ----------
    names : sequence of str
        Header names as written.

    Returns
    -------
    tuple of str or None
        Three names whose normalised prefix holds ``gyro``, ``rotation_rate``
        or ``angular``; ``None`` when the header has no such three.
    """
    groups: dict[str, dict[str, str]] = {}
    for n in names:
        m = _AXIS.match(normalise(n)[0])
        if m and any(word in m.group("prefix") for word in _GYRO_WORDS):
            groups.setdefault(m.group("prefix"), {})[m.group("axis")] = n
    full = [g for _, g in sorted(groups.items()) if len(g) == 3]
    return tuple(full[0][a] for a in "xyz") if full else None


def _gyro_scale(raw: np.ndarray, names) -> tuple[float, str]:
    """Factor to rad/s, and the sentence that says why."""
    units = {normalise(n)[1].lower().replace(" ", "").replace("°", "deg") for n in names}
    if units <= {"rad/s", "rads^-1", "rad/sec"}:
        return 1.0, "in rad/s by the header"
    if units <= {"deg/s", "dps", "deg/sec"}:
        return np.pi / 180.0, "in deg/s by the header"
    p99 = float(np.percentile(np.linalg.norm(raw, axis=0), 99))
    if p99 > GYRO_RAD_S_MAX:
        return np.pi / 180.0, f"taken as deg/s (99 % of the rates below {p99:.3g})"
    return 1.0, f"taken as rad/s (99 % of the rates below {p99:.3g})"


def _units_from_header(names) -> str | None:
    found = set()
    for n in names:
        key, unit = normalise(n)
        u = unit.lower().replace(" ", "").replace("²", "^2")
        if u in ("g", "gs", "g-force", "gforce"):
            found.add("g")
        elif u in ("m/s^2", "m/s2", "ms^-2", "m*s^-2", "m/s/s", "ms-2", "m/ss", "m.s^-2"):
            found.add("m/s2")
        elif key.startswith("gf"):
            found.add("g")
    return found.pop() if len(found) == 1 else None


def _gravity_reading(raw: np.ndarray) -> float:
    """What gravity reads in a log: the median magnitude of the mean over 20 chunks.

    A chunk's mean averages the car's vibration and accelerations away but
    keeps gravity, even for a sensor that turns slowly; a log without
    gravity (a "linear acceleration") reads near 0.
    """
    chunks = np.array_split(raw, min(20, raw.shape[1]), axis=1)
    means = np.stack([np.nanmean(c, axis=1) for c in chunks])  # (chunks, k)
    return float(np.median(np.linalg.norm(means, axis=1)))


def _accel_scale(raw: np.ndarray, names, accel_units: AccelUnits, source: str) -> tuple[float, str]:
    """Factor to m/s^2, and the sentence that says why."""
    if accel_units not in ACCEL_UNITS:
        raise InputError(
            f"accel_units={accel_units!r} is unknown; allowed: {', '.join(ACCEL_UNITS)}.",
            parameter="accel_units",
        )
    declared = _units_from_header(names)
    if accel_units != "auto":
        scale = G_M_S2 if accel_units == "g" else 1.0
        note = f"accelerations in {accel_units} as told"
        if declared is not None and declared != accel_units:
            note += f" (the header says {declared})"
        return scale, note
    if declared is not None:
        return (G_M_S2 if declared == "g" else 1.0), f"accelerations in {declared} by the header"
    magnitude = _gravity_reading(raw)
    if 0.5 <= magnitude <= 2.0:
        return G_M_S2, f"accelerations taken as g (gravity reads {magnitude:.3g})"
    if 5.0 <= magnitude <= 20.0:
        return 1.0, f"accelerations taken as m/s^2 (gravity reads {magnitude:.3g})"
    return 1.0, (
        f"accelerations taken as m/s^2: no gravity in {source} to tell the unit by "
        f"(it reads {magnitude:.3g}); say --accel-units g if they are in g"
    )


def read_accel_log(
    path, *, time_unit: TimeUnit = "auto", accel_units: AccelUnits = "auto"
) -> RawAccel:
    """Read a raw accelerometer log: its times and accelerations, units found and stated.

    Parameters
    ----------
    path : str or os.PathLike
        Delimited text with a header (see the module docstring).
    time_unit : {"auto", "s", "ms", "us", "ns"}
        Unit of numeric times; found from the header or the values when
        ``"auto"``.
    accel_units : {"auto", "m/s2", "g"}
        Unit of the accelerations; from the header, else from gravity's
        magnitude when ``"auto"``.

    Returns
    -------
    RawAccel
        Samples in file order, accelerations in m/s^2, and notes.
    """
    table = read_table(path, what="an accelerometer log")
    name = table.source
    tcol = _time_column(table.names)
    if tcol is None:
        raise FileFormatError(
            f"{name}: no time column (time, timestamp, t, seconds_elapsed) in the header "
            f"({', '.join(table.names)})."
        )
    try:
        acols = accel_columns([n for n in table.names if n != tcol])
    except InputError as exc:
        raise FileFormatError(f"{name}: {exc}") from None
    t, absolute, time_note = time_in_seconds(
        table.text(tcol), unit=time_unit, name=tcol, source=name
    )
    gcols = gyro_columns(table.names) if len(acols) == 3 else None
    raw = np.stack([table.numbers(c) for c in acols + tuple(gcols or ())])
    keep = np.isfinite(t) & np.all(np.isfinite(raw), axis=0)
    notes = [time_note]
    if not keep.all():
        notes.append(f"{int((~keep).sum())} rows with an empty or non-finite field left out")
        t, raw = t[keep], raw[:, keep]
    if t.size < 2:
        raise FileFormatError(f"{name}: fewer than 2 complete rows of time and acceleration.")
    raw, gyro = raw[: len(acols)], (raw[len(acols) :] if gcols else None)
    scale, unit_note = _accel_scale(raw, acols, accel_units, name)
    notes.append(f"acceleration from column{'s' if len(acols) > 1 else ''} "
                 f"{', '.join(acols)}; {unit_note}")  # fmt: skip
    if gyro is not None:
        gyro_scale, gyro_note = _gyro_scale(gyro, gcols)
        notes.append(f"gyroscope from columns {', '.join(gcols)}, {gyro_note}")
        gyro = gyro * gyro_scale
    return RawAccel(name, t, raw * scale, tuple(acols), absolute, tuple(notes), gyro)
