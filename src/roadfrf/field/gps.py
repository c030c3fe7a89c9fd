"""GPS tracks: speed, distance along the track and positions at the accelerometer's samples.

A track is a CSV (a time column as in :mod:`roadfrf.field.rawlog`, ``lat`` or
``latitude``, ``lon``, ``lng`` or ``longitude``, optionally ``speed`` or
``velocity`` and a horizontal accuracy, ``accuracy``, ``Horizontal Accuracy
(m)``, ``hacc``, or ``hdop``) or a GPX file (read with gpxpy; its
``<speed>`` or an extension's speed, and its ``<hdop>``, when present). Its
times must be on the accelerometer's clock. Fixes reported less accurate
than 50 m, and fixes the speed cannot have reached (a first fix kilometres
off), are dropped with one warning, and the others weighted by their
accuracy (:mod:`roadfrf.field.fix_screening`).

The positions are put on a local plane around the track's mean point by
geodesic distances and azimuths (:class:`pyproj.Geod`, WGS 84; an azimuthal
equidistant plane, exact in distance from that point, whose scale error
over a few kilometres is below 1e-6) and smoothed there by a cubic
smoothing spline in time whose strength is chosen by generalised cross
validation (:func:`scipy.interpolate.make_smoothing_spline`): differences of
noisy fixes would overstate the distance (3 m of noise per fix at 1 Hz adds
about 10 % at 10 m/s). Speed is the receiver's Doppler speed when the track
has it (smoothed the same way), else the smoothed track's velocity along its
heading (the heading low-passed, and carried across stops, so that the
noise of a car at rest averages out instead of adding up: at a standstill
this speed scatters around 0, of either sign); the distance along the track
is the integral of that speed, so that the two agree as
:func:`roadfrf.records.travel_m` needs. A speed
column is taken in m/s unless its header says km/h (or mph), or it agrees
with the positions only when read so (said).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.interpolate

from ..errors import FileFormatError, InputError
from .fix_screening import MAX_ACCURACY_M, UERE_M, screen_fixes

__all__ = ["GPSTrack", "TrackSamples", "read_gps"]

#: Speeds of a moving car used to compare a speed column with the positions (m/s).
_MOVING_M_S = 2.0
#: Step of the grid speed is computed on (s).
_GRID_S = 0.1
#: Faster than this the smoothed track's own direction is its heading (m/s).
_HEADING_M_S = 4.0
#: The heading is low-passed at this (Hz).
_HEADING_HZ = 0.1
#: Above this fraction of fixes without a speed, the speed column is not used.
_MISSING_SPEED = 0.2
#: A gap between fixes longer than this is said (s).
_FIX_GAP_S = 10.0
_KMH = 1 / 3.6
_MPH = 0.44704


@dataclass(frozen=True, eq=False)
class TrackSamples:
    """A track evaluated at given times.

    Attributes
    ----------
    speed_m_s : ndarray, shape (n,)
        Speed (m/s, >= 0).
    lat_deg, lon_deg : ndarray, shape (n,)
        Smoothed positions (degrees, WGS 84).
    """

    speed_m_s: np.ndarray
    lat_deg: np.ndarray
    lon_deg: np.ndarray


@dataclass(frozen=True, eq=False)
class GPSTrack:
    """A GPS track as read, smoothed on a local plane.

    Attributes
    ----------
    source : str
        The file name.
    time_s : ndarray, shape (m,)
        Fix times (s), strictly increasing, from the origin given to
        :func:`read_gps`.
    lat_deg, lon_deg : ndarray, shape (m,)
        Fixes as read (degrees).
    speed_m_s : ndarray, shape (m,), or None
        The receiver's speed (m/s), when the track has one.
    absolute : bool
        Whether the times are absolute.
    notes : tuple of str
        What was found and concluded.
    weights : ndarray, shape (m,), or None
        Each fix's weight in the smoothing spline (the inverse of its
        reported accuracy squared, mean 1); None weighs all alike.
    warnings : tuple of str
        What the user should hear of: fixes dropped, and why.
    """

    source: str
    time_s: np.ndarray
    lat_deg: np.ndarray
    lon_deg: np.ndarray
    speed_m_s: np.ndarray | None
    absolute: bool
    notes: tuple[str, ...] = field(default_factory=tuple)
    weights: np.ndarray | None = None
    warnings: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        pyproj = _optional("pyproj", f"{self.source}: speed and distance from a GPS track")
        geod = pyproj.Geod(ellps="WGS84")
        lat0, lon0 = float(np.mean(self.lat_deg)), float(np.mean(self.lon_deg))
        n = self.time_s.size
        az, _, dist = geod.inv(np.full(n, lon0), np.full(n, lat0), self.lon_deg, self.lat_deg)
        az = np.radians(az)
        east, north = dist * np.sin(az), dist * np.cos(az)
        t = self.time_s - self.time_s[0]
        w = self.weights
        splines = [scipy.interpolate.make_smoothing_spline(t, c, w=w) for c in (east, north)]
        object.__setattr__(self, "_geod", geod)
        object.__setattr__(self, "_origin", (lat0, lon0))
        object.__setattr__(self, "_splines", splines)
        grid = np.linspace(0.0, t[-1], max(2, int(np.ceil(t[-1] / _GRID_S)) + 1))
        if self.speed_m_s is not None:
            fit = scipy.interpolate.make_smoothing_spline(t, self.speed_m_s, w=w)
            speed = np.maximum(fit(grid), 0)
        else:
            speed = self._along_track(grid)
        object.__setattr__(self, "_grid", (grid, speed))

    def _along_track(self, grid: np.ndarray) -> np.ndarray:
        """Velocity of the smoothed track along the direction of travel, on a uniform grid.

        ``v . u``, ``u`` the heading of the track where it moves faster than
        :data:`_HEADING_M_S`, interpolated across slower stretches and
        low-passed at :data:`_HEADING_HZ`. The magnitude ``|v|`` would turn
        the noise of a car at rest into a speed that adds up to metres per
        stop; its projection on a heading that does not follow the noise
        averages to zero there, and across the noise of a moving car.
        """
        ve, vn = (s.derivative()(grid) for s in self._splines)
        fast = np.hypot(ve, vn) > _HEADING_M_S
        if fast.sum() < 2:
            return np.hypot(ve, vn)
        heading = np.interp(grid, grid[fast], np.unwrap(np.arctan2(ve[fast], vn[fast])))
        step = grid[1] - grid[0]
        if grid.size > 30 and _HEADING_HZ < 0.5 / step:
            import scipy.signal

            sos = scipy.signal.butter(2, _HEADING_HZ, fs=1.0 / step, output="sos")
            heading = scipy.signal.sosfiltfilt(sos, heading)
        return ve * np.sin(heading) + vn * np.cos(heading)

    def spread_m(self) -> float:
        """Largest distance of a smoothed fix from the track's mean point (m).

        Returns
        -------
        float
            ``max_i |p_i - p_mean|`` on the local plane (m); a few metres for
            a frozen fix, half the track's extent or more for a drive.
        """
        t = self.time_s - self.time_s[0]
        east, north = (s(t) for s in self._splines)
        return float(np.max(np.hypot(east - east.mean(), north - north.mean())))

    def _position_speed(self, t_rel: np.ndarray) -> np.ndarray:
        ve, vn = (s.derivative()(t_rel) for s in self._splines)
        return np.hypot(ve, vn)

    def on(self, time_s) -> TrackSamples:
        """Speed and positions at the given times.

        Parameters
        ----------
        time_s : array_like, shape (n,)
            Times on the track's clock (s), within its span.

        Returns
        -------
        TrackSamples
            Speed (m/s) and smoothed positions (degrees).
        """
        t = np.asarray(time_s, dtype=float) - self.time_s[0]
        speed = np.interp(t, *self._grid)
        east, north = (s(t) for s in self._splines)
        lat0, lon0 = self._origin
        n = t.size
        lon, lat, _ = self._geod.fwd(
            np.full(n, lon0), np.full(n, lat0), np.degrees(np.arctan2(east, north)),
            np.hypot(east, north),
        )  # fmt: skip
        return TrackSamples(speed, np.asarray(lat), np.asarray(lon))

    def distance_function(self):
        """Distance along the track since its first fix, as a function of time.

        The speed of :meth:`on` integrated by the trapezoidal rule on its
        grid of 0.1 s and interpolated linearly.

        Returns
        -------
        callable
            ``distance_m = f(time_s)`` (m).
        """
        grid, v = self._grid
        d = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(grid))])
        grid = grid + self.time_s[0]

        def _distance(time_s):
            return np.interp(np.asarray(time_s, dtype=float), grid, d)

        return _distance


def _optional(module: str, what: str):
    """Import an optional dependency of the ``field`` extra, or say how to install it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise InputError(
            f"{what} needs the optional package {module} (pip install 'roadfrf[field]')."
        ) from None


def _is_gpx(path, text: str) -> bool:
    head = text.lstrip()[:400].lower()
    return Path(path).suffix.lower() == ".gpx" or head.startswith("<?xml") or "<gpx" in head


def read_gps(path, *, time_unit: str = "auto", origin_s: float = 0.0) -> GPSTrack:
    """Read a GPS track from a CSV or GPX file.

    Parameters
    ----------
    path : str or os.PathLike
        The track.
    time_unit : {"auto", "s", "ms", "us", "ns"}
        Unit of a CSV's numeric times (see
        :func:`roadfrf.field.rawlog.time_in_seconds`).
    origin_s : float
        Subtracted from every time (s): the accelerometer log's first
        sample, so that both count from it.

    Returns
    -------
    GPSTrack
        Fixes sorted by time, repeated times dropped, with the speed in m/s.
    """
    from ..io.text import _read_text

    name, text = _read_text(path, "a GPS track (CSV or GPX)")
    if _is_gpx(path, text):
        t, lat, lon, speed, accuracy, notes = _read_gpx(name, text)
        absolute = True
    else:
        t, lat, lon, speed, accuracy, absolute, notes = _read_gps_csv(path, time_unit)
    ok = np.isfinite(t) & np.isfinite(lat) & np.isfinite(lon)
    if speed is not None:
        ok &= np.isfinite(speed)
    if not ok.all():
        notes.append(f"{int((~ok).sum())} fixes without time or position left out")
    if np.any((np.abs(lat[ok]) > 90) | (np.abs(lon[ok]) > 180)):
        raise FileFormatError(
            f"{name}: a latitude beyond +-90 or a longitude beyond +-180 degrees; "
            "positions in decimal degrees (WGS 84) are required."
        )
    order = np.argsort(t[ok], kind="stable")
    t, lat, lon = t[ok][order], lat[ok][order], lon[ok][order]
    speed = None if speed is None else speed[ok][order]
    accuracy = None if accuracy is None else accuracy[ok][order]
    keep = np.concatenate([[True], np.diff(t) > 0])
    t, lat, lon = t[keep], lat[keep], lon[keep]
    speed = None if speed is None else speed[keep]
    accuracy = None if accuracy is None else accuracy[keep]
    if t.size < 5:
        raise FileFormatError(f"{name}: {t.size} usable fixes; at least 5 are required.")
    total = t.size
    east, north = _plane(lat, lon)
    screen = screen_fixes(east, north, t, None, accuracy, jumps=False)  # the speed is unchecked
    good = screen.keep
    t, lat, lon, east, north = t[good], lat[good], lon[good], east[good], north[good]
    speed = None if speed is None else speed[good]
    accuracy = None if accuracy is None else accuracy[good]
    if t.size < 5:
        raise FileFormatError(
            f"{name}: {t.size} of {total} fixes report an accuracy within {MAX_ACCURACY_M:g} m; "
            "at least 5 are required."
        )
    gaps = np.diff(t)
    if gaps.max() > _FIX_GAP_S:
        notes.append(
            f"the GPS track has {int((gaps > _FIX_GAP_S).sum())} gaps longer than "
            f"{_FIX_GAP_S:g} s (the longest {gaps.max():.3g} s), interpolated across"
        )
    notes.append(
        f"GPS: {t.size} fixes every {float(np.median(gaps)):.3g} s; speed from "
        + ("the receiver's speed" if speed is not None else "the smoothed positions")
    )
    weights = None if accuracy is None else screen.weights[good]
    track = GPSTrack(name, t - origin_s, lat, lon, speed, absolute, tuple(notes), weights)
    if speed is not None:
        track = _check_speed_unit(track)
    # jumps judged against the speed as the track now reads it (m/s, or none)
    final = screen_fixes(east, north, t, track.speed_m_s, accuracy)
    if final.jumps:
        kept = final.keep
        track = dataclasses.replace(
            track,
            time_s=track.time_s[kept],
            lat_deg=lat[kept],
            lon_deg=lon[kept],
            speed_m_s=None if track.speed_m_s is None else track.speed_m_s[kept],
            weights=None if accuracy is None else final.weights[kept],
        )
    said = dataclasses.replace(
        final, inaccurate=screen.inaccurate, worst_accuracy_m=screen.worst_accuracy_m
    ).warning(total)
    if said:
        track = dataclasses.replace(track, warnings=(*track.warnings, said))
    return track


def _plane(lat_deg: np.ndarray, lon_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fixes on a plane around their median point (m): ``R cos(lat0) dlon``, ``R dlat``.

    Equirectangular, for telling a jump of tens of metres from the track,
    not for distances along it (those are geodesic, :class:`GPSTrack`).
    """
    radius_m = 6371008.8  # the Earth's mean radius
    lat0, lon0 = np.radians(np.median(lat_deg)), np.radians(np.median(lon_deg))
    east = radius_m * np.cos(lat0) * (np.radians(lon_deg) - lon0)
    return east, radius_m * (np.radians(lat_deg) - lat0)


def _check_speed_unit(track: GPSTrack) -> GPSTrack:
    """A speed column that agrees with the positions only as km/h or mph is converted."""
    t_rel = track.time_s - track.time_s[0]
    from_positions = track._position_speed(t_rel)
    moving = from_positions > _MOVING_M_S
    if moving.sum() < 5:
        return track
    ratio = float(np.median(track.speed_m_s[moving]) / np.median(from_positions[moving]))
    for factor, unit in ((1 / _KMH, "km/h"), (1 / _MPH, "mph")):
        if abs(ratio / factor - 1) < 0.15 and abs(ratio - 1) > 0.5:
            notes = (*track.notes, f"the GPS speed column agrees with the positions as {unit}: "
                     f"converted to m/s")  # fmt: skip
            return dataclasses.replace(track, speed_m_s=track.speed_m_s / factor, notes=notes)
    if abs(ratio - 1) > 0.25:
        notes = (
            *track.notes,
            f"the GPS speed column is {ratio:.3g} times the positions' speed: the positions' "
            "speed is used",
        )
        return dataclasses.replace(track, speed_m_s=None, notes=notes)
    return track


def _pick(names, candidates) -> str | None:
    from .rawlog import normalise

    keys = {n: normalise(n)[0] for n in names}
    for wanted in candidates:
        for n, k in keys.items():
            if k == wanted:
                return n
    return None


_LAT = ("lat", "latitude", "location_latitude", "gps_lat", "gps_latitude", "locationlatitude")
_LON = (
    "lon", "lng", "long", "longitude", "location_longitude", "gps_lon", "gps_longitude",
    "locationlongitude",
)  # fmt: skip
_ACCURACY = (
    "horizontal_accuracy", "horizontalaccuracy", "accuracy", "hacc", "h_acc", "accuracy_m",
    "location_accuracy", "locationhorizontalaccuracy", "gps_accuracy", "horizontal_accuracy_m",
)  # fmt: skip
_SPEED = ("speed", "velocity", "gps_speed", "location_speed", "locationspeed", "speed_kmh",
          "speed_km_h", "speed_mph")  # fmt: skip


def _read_gps_csv(path, time_unit: str):
    from .rawlog import _time_column, normalise, read_table, time_in_seconds

    table = read_table(path, what="a GPS track")
    name = table.source
    tcol = _time_column(table.names)
    lat_col, lon_col = _pick(table.names, _LAT), _pick(table.names, _LON)
    missing = [
        what
        for what, col in (("time", tcol), ("lat/latitude", lat_col), ("lon/longitude", lon_col))
        if col is None
    ]
    if missing:
        raise FileFormatError(
            f"{name}: no {missing[0]} column in the GPS track's header ({', '.join(table.names)})."
        )
    t, absolute, note = time_in_seconds(
        table.text(tcol), unit=time_unit, name=tcol, source=name, typical_rate_hz=1.0
    )
    notes = [f"GPS {note}"]
    speed = None
    scol = _pick(table.names, _SPEED)
    if scol is not None:
        speed = table.numbers(scol)
        key, unit = normalise(scol)
        u = unit.lower().replace(" ", "")
        if u in ("km/h", "kmh", "kph", "km/hr") or key.endswith(("kmh", "km_h")):
            speed = speed * _KMH
            notes.append(f"GPS speed column {scol!r} in km/h by its header")
        elif u == "mph" or key.endswith("mph"):
            speed = speed * _MPH
            notes.append(f"GPS speed column {scol!r} in mph by its header")
        missing = ~np.isfinite(speed) | (speed < 0)  # empty, or Android's -1: no speed
        if missing.mean() > _MISSING_SPEED:
            speed = None
            notes.append(
                f"GPS speed column {scol!r} empty or negative in {missing.mean():.0%} of the "
                "fixes: speed from the positions instead"
            )
        elif missing.any():
            ok = ~missing & np.isfinite(t)
            order = np.argsort(t[ok])
            speed = np.interp(t, t[ok][order], speed[ok][order])
            notes.append(f"GPS speed missing in {int(missing.sum())} fixes: interpolated")
    accuracy = None
    acol = _pick(table.names, _ACCURACY)
    if acol is not None:
        accuracy = table.numbers(acol)
        notes.append(f"GPS accuracy from the column {acol!r} (m)")
    else:
        hcol = _pick(table.names, ("hdop",))
        if hcol is not None:
            accuracy = table.numbers(hcol) * UERE_M
            notes.append(f"GPS accuracy from the column {hcol!r}: HDOP x {UERE_M:g} m")
    lat, lon = table.numbers(lat_col), table.numbers(lon_col)
    return t, lat, lon, speed, accuracy, absolute, notes


def _read_gpx(name: str, text: str):
    gpxpy = _optional("gpxpy", f"{name}: reading GPX")
    gpx_types = _optional("gpxpy.gpx", f"{name}: reading GPX")
    try:
        gpx = gpxpy.parse(text)
    except gpx_types.GPXException as exc:
        raise FileFormatError(f"{name}: not a readable GPX file ({exc}).") from None
    points = [p for trk in gpx.tracks for seg in trk.segments for p in seg.points]
    if not points:
        points = [p for rte in gpx.routes for p in rte.points]
    if not points:
        raise FileFormatError(f"{name}: the GPX file holds no track points.")
    if any(p.time is None for p in points):
        raise FileFormatError(f"{name}: a GPX track point has no <time>; times are required.")
    t = np.array([_epoch(p.time) for p in points])
    lat = np.array([p.latitude for p in points], dtype=float)
    lon = np.array([p.longitude for p in points], dtype=float)
    speeds = [_gpx_speed(p) for p in points]
    speed = None
    if all(s is not None for s in speeds):
        speed = np.array(speeds, dtype=float)
    notes = ["GPS times from the GPX file (UTC)"]
    hdop = [p.horizontal_dilution for p in points]
    accuracy = None
    if any(h is not None for h in hdop):
        accuracy = np.array([np.nan if h is None else float(h) for h in hdop]) * UERE_M
        notes.append(f"GPS accuracy from the GPX <hdop>: HDOP x {UERE_M:g} m")
    return t, lat, lon, speed, accuracy, notes


def _epoch(when) -> float:
    from datetime import timezone

    if when.tzinfo is None:
        when = when.replace(tzinfo=timezone.utc)
    return when.timestamp()


def _gpx_speed(point) -> float | None:
    if point.speed is not None:
        return float(point.speed)
    for ext in point.extensions or ():
        for element in ext.iter():
            if str(element.tag).lower().endswith("speed") and element.text:
                try:
                    return float(element.text)
                except ValueError:
                    return None
    return None
