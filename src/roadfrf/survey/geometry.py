"""Positions in metres, the reference line of a road, and chainage along it.

Latitude and longitude (WGS 84) are projected by pyproj to a transverse
Mercator plane centred on the data (:class:`LocalPlane`): within a few
kilometres of its centre its scale differs from 1 by less than 1e-6, so
distances in the plane are distances on the ground.

The reference line (:class:`ReferenceLine`) is a polyline in that plane with
a chainage at each vertex. From a given centreline (GeoJSON or GPX) the
chainage is the arc length. From the first pass it is that pass's own
distance axis (the integral of its speed): its positions are averaged in
bins of :data:`REFERENCE_STEP_M` of distance and smoothed by a Gaussian of
:data:`REFERENCE_SMOOTHING_M`, so that the line is free of the GPS's
point-to-point noise, whose zig-zag would otherwise lengthen it by several
per cent.

A position is put on the line by its nearest point (:meth:`ReferenceLine.project`):
its chainage and its signed offset (m, positive to the left of the line's
direction).
"""

from __future__ import annotations

import functools
import json
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError

__all__ = [
    "REFERENCE_SMOOTHING_M",
    "REFERENCE_STEP_M",
    "LocalPlane",
    "ReferenceLine",
    "read_centreline",
    "reference_from_centreline",
    "reference_from_pass",
]

#: Bin of distance in which a pass's positions are averaged for a reference line (m).
REFERENCE_STEP_M = 5.0
#: Standard deviation of the Gaussian smoothing of a reference line from a pass (m).
REFERENCE_SMOOTHING_M = 15.0
#: Longest step between the vertices of a reference line (m).
MAX_VERTEX_STEP_M = 5.0


@functools.lru_cache(maxsize=16)
def _transformers(lat0_deg: float, lon0_deg: float):
    try:
        import pyproj
    except ImportError:
        raise InputError(
            "a survey needs the optional package pyproj (pip install 'roadfrf[survey]')."
        ) from None
    crs = pyproj.CRS.from_proj4(
        f"+proj=tmerc +lat_0={lat0_deg!r} +lon_0={lon0_deg!r} +k=1 +x_0=0 +y_0=0 "
        "+ellps=WGS84 +units=m +no_defs"
    )
    forward = pyproj.Transformer.from_crs("EPSG:4326", crs, always_xy=True)
    inverse = pyproj.Transformer.from_crs(crs, "EPSG:4326", always_xy=True)
    return forward, inverse


@dataclass(frozen=True)
class LocalPlane:
    """A transverse Mercator plane (WGS 84 ellipsoid, scale 1) centred on a point.

    Attributes
    ----------
    lat0_deg, lon0_deg : float
        The centre (degrees); x is east and y north of it (m).
    """

    lat0_deg: float
    lon0_deg: float

    @classmethod
    def around(cls, lat_deg, lon_deg) -> LocalPlane:
        """The plane centred on the middle of the positions' extent.

        Parameters
        ----------
        lat_deg, lon_deg : array_like
            Positions (degrees); NaN are ignored.

        Returns
        -------
        LocalPlane
            Centred on the midpoint of their bounding box, rounded to 1e-6
            degree so that the same data give the same plane.
        """
        lat = np.asarray(lat_deg, dtype=float)
        lon = np.asarray(lon_deg, dtype=float)
        ok = np.isfinite(lat) & np.isfinite(lon)
        mid_lat = 0.5 * (np.min(lat[ok]) + np.max(lat[ok]))
        mid_lon = 0.5 * (np.min(lon[ok]) + np.max(lon[ok]))
        return cls(round(float(mid_lat), 6), round(float(mid_lon), 6))

    def to_xy(self, lat_deg, lon_deg) -> tuple[np.ndarray, np.ndarray]:
        """Project latitude and longitude to the plane.

        Parameters
        ----------
        lat_deg, lon_deg : array_like
            Positions (degrees).

        Returns
        -------
        x_m, y_m : ndarray
            East and north of the centre (m).
        """
        forward, _ = _transformers(self.lat0_deg, self.lon0_deg)
        x, y = forward.transform(np.asarray(lon_deg, float), np.asarray(lat_deg, float))
        return np.asarray(x, dtype=float), np.asarray(y, dtype=float)

    def to_lonlat(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """Positions in the plane back to longitude and latitude.

        Parameters
        ----------
        x_m, y_m : array_like
            East and north of the centre (m).

        Returns
        -------
        lon_deg, lat_deg : ndarray
            WGS 84 (degrees).
        """
        _, inverse = _transformers(self.lat0_deg, self.lon0_deg)
        lon, lat = inverse.transform(np.asarray(x_m, float), np.asarray(y_m, float))
        return np.asarray(lon, dtype=float), np.asarray(lat, dtype=float)


@dataclass(frozen=True, eq=False)
class ReferenceLine:
    """A road's reference line: vertices in a local plane, each with its chainage.

    Attributes
    ----------
    plane : LocalPlane
        The plane of the vertices.
    x_m, y_m : ndarray, shape (m,)
        The vertices (m).
    chainage_m : ndarray, shape (m,)
        Chainage of each vertex (m), strictly increasing from 0.
    source : str
        What it was made from (a file name), for messages.
    """

    plane: LocalPlane
    x_m: np.ndarray
    y_m: np.ndarray
    chainage_m: np.ndarray
    source: str = ""

    @property
    def length_m(self) -> float:
        """Chainage of the last vertex (m)."""
        return float(self.chainage_m[-1])

    def point_at(self, chainage_m) -> tuple[np.ndarray, np.ndarray]:
        """Positions on the line at chainages, linear between vertices.

        Parameters
        ----------
        chainage_m : array_like
            Chainages (m), clipped to the line.

        Returns
        -------
        x_m, y_m : ndarray
            In the plane (m).
        """
        c = np.asarray(chainage_m, dtype=float)
        return np.interp(c, self.chainage_m, self.x_m), np.interp(c, self.chainage_m, self.y_m)

    def project(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """Chainage and signed offset of each position's nearest point on the line.

        The nearest vertex is found by a k-d tree; the point is then the
        nearest of the feet of the perpendiculars on the two edges at that
        vertex, ``t = clip((p - a) . (b - a) / |b - a|^2, 0, 1)``, with chainage
        ``c_a + t (c_b - c_a)`` and offset the cross product
        ``((b - a) x (p - a)) / |b - a|``.

        Parameters
        ----------
        x_m, y_m : array_like, shape (n,)
            Positions in the plane (m).

        Returns
        -------
        chainage_m : ndarray, shape (n,)
            Chainage of the nearest point (m), within ``[0, length_m]``.
        offset_m : ndarray, shape (n,)
            Distance from it (m), positive to the left.
        """
        from scipy.spatial import cKDTree

        px, py = np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float)
        vertices = np.column_stack([self.x_m, self.y_m])
        _, nearest = cKDTree(vertices).query(np.column_stack([px, py]))
        m = self.x_m.size
        best_c = np.full(px.shape, np.nan)
        best_off = np.full(px.shape, np.inf)
        for first in (nearest - 1, nearest):  # the edges before and after the nearest vertex
            a = np.clip(first, 0, m - 2)
            b = a + 1
            ex, ey = self.x_m[b] - self.x_m[a], self.y_m[b] - self.y_m[a]
            rx, ry = px - self.x_m[a], py - self.y_m[a]
            length2 = ex * ex + ey * ey
            t = np.clip((rx * ex + ry * ey) / length2, 0.0, 1.0)
            dx, dy = rx - t * ex, ry - t * ey
            dist = np.hypot(dx, dy)
            cross = (ex * ry - ey * rx) / np.sqrt(length2)
            signed = np.where(np.abs(cross) > 0, np.sign(cross), 1.0) * dist
            better = dist < np.abs(best_off)
            best_c = np.where(
                better, self.chainage_m[a] + t * (self.chainage_m[b] - self.chainage_m[a]), best_c
            )
            best_off = np.where(better, signed, best_off)
        return best_c, best_off

    def lonlat_between(self, start_m: float, end_m: float) -> list[list[float]]:
        """Longitude and latitude of the line from one chainage to another.

        Parameters
        ----------
        start_m, end_m : float
            Chainages (m), ``start_m < end_m``.

        Returns
        -------
        list of [lon, lat]
            The end points and the vertices between them (degrees, rounded
            to 1e-7, about a centimetre).
        """
        inside = (self.chainage_m > start_m) & (self.chainage_m < end_m)
        c = np.concatenate([[start_m], self.chainage_m[inside], [end_m]])
        lon, lat = self.plane.to_lonlat(*self.point_at(c))
        return [[round(float(a), 7), round(float(b), 7)] for a, b in zip(lon, lat, strict=True)]


def _densified(x: np.ndarray, y: np.ndarray, c: np.ndarray, step_m: float):
    """Vertices added so that no edge is longer than ``step_m`` (linear in chainage)."""
    n_per = np.maximum(1, np.ceil(np.diff(c) / step_m).astype(int))
    fractions = [np.arange(k) / k for k in n_per]
    cc = np.concatenate([c[i] + f * (c[i + 1] - c[i]) for i, f in enumerate(fractions)] + [c[-1:]])
    return np.interp(cc, c, x), np.interp(cc, c, y), cc


def reference_from_centreline(
    lat_deg, lon_deg, *, plane: LocalPlane | None = None, source: str = ""
) -> ReferenceLine:
    """A reference line along a given centreline, chainage its arc length from its first point.

    Parameters
    ----------
    lat_deg, lon_deg : array_like, shape (m,)
        The centreline's points in order (degrees), at least two distinct.
    plane : LocalPlane, optional
        The plane; centred on the centreline when omitted.
    source : str
        Its name, for messages.

    Returns
    -------
    ReferenceLine
        Vertices at most :data:`MAX_VERTEX_STEP_M` apart.
    """
    lat = np.asarray(lat_deg, dtype=float)
    lon = np.asarray(lon_deg, dtype=float)
    if lat.size < 2 or not (np.all(np.isfinite(lat)) and np.all(np.isfinite(lon))):
        raise InputError(f"{source}: a centreline of at least two finite positions is required.")
    plane = plane or LocalPlane.around(lat, lon)
    x, y = plane.to_xy(lat, lon)
    step = np.hypot(np.diff(x), np.diff(y))
    keep = np.concatenate([[True], step > 1e-6])  # repeated points add nothing
    x, y = x[keep], y[keep]
    c = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    if c.size < 2:
        raise InputError(f"{source}: the centreline's points are all at one place.")
    x, y, c = _densified(x, y, c, MAX_VERTEX_STEP_M)
    return ReferenceLine(plane, x, y, c, source=source)


def _smoothed(values: np.ndarray, sigma: float) -> np.ndarray:
    """A Gaussian smoothing that keeps straight lines straight up to the ends.

    The series is extended at each end by its point reflection about the
    end value (``2 v_0 - v_k``), which continues a linear trend, so the
    ends are not pulled inwards as a plain reflection or repetition would.
    """
    from scipy.ndimage import gaussian_filter1d

    pad = min(values.size - 1, int(4 * sigma) + 1)
    if pad < 1:
        return values
    head = 2 * values[0] - values[pad:0:-1]
    tail = 2 * values[-1] - values[-2 : -pad - 2 : -1]
    out = gaussian_filter1d(np.concatenate([head, values, tail]), sigma, mode="nearest")
    return out[pad : pad + values.size]


def reference_from_pass(
    distance_m, lat_deg, lon_deg, *, plane: LocalPlane | None = None, source: str = ""
) -> ReferenceLine:
    """A reference line from one pass's positions, chainage its own distance axis.

    The positions and the distance are averaged in bins of
    :data:`REFERENCE_STEP_M` of the pass's distance, and each coordinate is
    smoothed by a Gaussian of standard deviation :data:`REFERENCE_SMOOTHING_M`
    (``scipy.ndimage.gaussian_filter1d``, the ends continued by point
    reflection so straight lines stay straight); the vertex of a
    bin gets its mean distance ``d_k`` (from the first sample's) as chainage.

    Parameters
    ----------
    distance_m : array_like, shape (n,)
        Distance travelled (m), non-decreasing.
    lat_deg, lon_deg : array_like, shape (n,)
        Positions (degrees).
    plane : LocalPlane, optional
        The plane; centred on the pass when omitted.
    source : str
        The pass's name, for messages.

    Returns
    -------
    ReferenceLine
        The line, from the pass's first sample to its last.
    """
    d = np.asarray(distance_m, dtype=float)
    lat = np.asarray(lat_deg, dtype=float)
    lon = np.asarray(lon_deg, dtype=float)
    ok = np.isfinite(d) & np.isfinite(lat) & np.isfinite(lon)
    plane = plane or LocalPlane.around(lat[ok], lon[ok])
    x, y = plane.to_xy(lat[ok], lon[ok])
    d = d[ok] - d[ok][0]
    n_bins = max(2, int(np.ceil(d[-1] / REFERENCE_STEP_M)))
    step = d[-1] / n_bins
    index = np.minimum((d / step).astype(int), n_bins - 1)
    count = np.bincount(index, minlength=n_bins)
    have = count > 0  # a bin without samples (a gap in the record) is left out
    centre = np.bincount(index, weights=d, minlength=n_bins)[have] / count[have]
    bx = np.bincount(index, weights=x, minlength=n_bins)[have] / count[have]
    by = np.bincount(index, weights=y, minlength=n_bins)[have] / count[have]
    sigma = REFERENCE_SMOOTHING_M / step
    bx, by = _smoothed(bx, sigma), _smoothed(by, sigma)
    # the line runs from the first sample to the last: on from the end bins along
    # the first and the last pair of them
    c = np.concatenate([[0.0], centre, [d[-1]]])
    head = -centre[0] / (centre[1] - centre[0])
    tail = (d[-1] - centre[-1]) / (centre[-1] - centre[-2])
    ex = np.concatenate([[bx[0] + head * (bx[1] - bx[0])], bx, [bx[-1] + tail * (bx[-1] - bx[-2])]])
    ey = np.concatenate([[by[0] + head * (by[1] - by[0])], by, [by[-1] + tail * (by[-1] - by[-2])]])
    keep = np.concatenate([[True], np.diff(c) > 1e-9])  # a bin at the very end adds nothing
    return ReferenceLine(plane, ex[keep], ey[keep], c[keep], source=source)


def _geojson_lines(doc) -> list[list]:
    """Every LineString's coordinates in a GeoJSON document, in order."""
    kind = doc.get("type") if isinstance(doc, dict) else None
    if kind == "FeatureCollection":
        return [line for f in doc.get("features", []) for line in _geojson_lines(f)]
    if kind == "Feature":
        return _geojson_lines(doc.get("geometry") or {})
    if kind == "LineString":
        return [doc.get("coordinates", [])]
    if kind == "MultiLineString":
        return list(doc.get("coordinates", []))
    if kind == "GeometryCollection":
        return [line for g in doc.get("geometries", []) for line in _geojson_lines(g)]
    return []


def read_centreline(path) -> tuple[np.ndarray, np.ndarray]:
    """A road's centreline from a GeoJSON file (LineString) or a GPX file (track or route).

    GeoJSON: the LineStrings of the file (a geometry, a Feature or a
    FeatureCollection; a MultiLineString's parts) joined in order, positions
    ``[lon, lat]``. GPX: the points of its tracks, else of its routes.

    Parameters
    ----------
    path : str or os.PathLike
        ``.geojson``/``.json`` or ``.gpx``.

    Returns
    -------
    lat_deg, lon_deg : ndarray
        The points (degrees).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        why = getattr(exc, "strerror", None) or "it is not UTF-8 text"
        raise InputError(f"{p}: the centreline cannot be read ({why}).") from None
    if p.suffix.lower() == ".gpx" or text.lstrip().startswith("<"):
        try:
            root = ElementTree.fromstring(text)
        except ElementTree.ParseError as exc:
            raise InputError(f"{p}: not a GPX file ({exc}).") from None
        points = [e for e in root.iter() if e.tag.rsplit("}", 1)[-1] == "trkpt"]
        if not points:
            points = [e for e in root.iter() if e.tag.rsplit("}", 1)[-1] == "rtept"]
        try:
            lat = [float(e.attrib["lat"]) for e in points]
            lon = [float(e.attrib["lon"]) for e in points]
        except (KeyError, ValueError):
            raise InputError(f"{p}: a GPX point lacks a numeric lat or lon.") from None
    else:
        try:
            lines = _geojson_lines(json.loads(text))
            lon = [float(q[0]) for line in lines for q in line]
            lat = [float(q[1]) for line in lines for q in line]
        except (ValueError, TypeError, IndexError):
            raise InputError(f"{p}: not a GeoJSON file of LineStrings with [lon, lat].") from None
    if len(lat) < 2:
        raise InputError(
            f"{p}: no line of at least two points (a GeoJSON LineString or a GPX track) found."
        )
    lat_a, lon_a = np.asarray(lat), np.asarray(lon)
    if np.any(np.abs(lat_a) > 90) or np.any(np.abs(lon_a) > 180):
        raise InputError(f"{p}: positions outside latitude +-90 and longitude +-180 degrees.")
    return lat_a, lon_a
