"""International Roughness Index (IRI) of a longitudinal road profile, in segments.

The IRI (ASTM E1926; Sayers 1995) is the average rectified slope of the
suspension of the *golden quarter car* driven over the profile at 80 km/h,
times 1000 (m/km): the car, its exact steps at any spacing and the
references are in :mod:`roadfrf.golden_car`; the profile's checks, its
gaps and its uniform spacing in :mod:`roadfrf.iri_profile`.

:func:`iri` reports per segment the IRI, the ISO 8608 class of the profile
(from :mod:`roadfrf.roads`) and the FHWA ride category; :func:`iri_overall`
and :func:`rectified_slope` are the plain numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .golden_car import (
    GOLDEN_CAR_C_PER_S,
    GOLDEN_CAR_K1_PER_S2,
    GOLDEN_CAR_K2_PER_S2,
    GOLDEN_CAR_MU,
    INIT_LENGTH_M,
    IRI_SPEED_M_S,
    TYRE_BASE_M,
    _rectified_slope,
    golden_car_state_space,
    rectified_slope,
    transition_matrices,
)
from .iri_profile import MAX_GAP_M, MAX_RMS_SLOPE, MAX_SPACING_M, _checked, _usable_stretches
from .limits import real

__all__ = [
    "GOLDEN_CAR_K1_PER_S2",
    "GOLDEN_CAR_K2_PER_S2",
    "GOLDEN_CAR_C_PER_S",
    "GOLDEN_CAR_MU",
    "IRI_SPEED_M_S",
    "TYRE_BASE_M",
    "INIT_LENGTH_M",
    "MAX_GAP_M",
    "MAX_SPACING_M",
    "MAX_RMS_SLOPE",
    "NO_DATA",
    "golden_car_state_space",
    "transition_matrices",
    "rectified_slope",
    "iri_overall",
    "iri",
    "IRIReport",
    "ride_category",
]

# FHWA ride-quality bands, 23 CFR 490.313 (and HPMS): IRI < 95 in/mi good,
# 95 to 170 in/mi fair, > 170 in/mi poor. 1 in/mi = 0.0254 m / 1.609344 km.
_M_KM_PER_IN_MI = 0.0254 / 1.609344
_FHWA_GOOD_BELOW_M_KM = 95.0 * _M_KM_PER_IN_MI  # 1.4994 m/km
_FHWA_POOR_ABOVE_M_KM = 170.0 * _M_KM_PER_IN_MI  # 2.6831 m/km
#: Ride category of a segment without profile (a gap).
NO_DATA = "no data"


def iri_overall(distance_m, elevation_m) -> float:
    """IRI of a whole profile (m/km).

    Parameters
    ----------
    distance_m, elevation_m : array_like, shape (n,)
        Distance along the road and elevation (m); see :func:`iri` for
        ordering, irregular spacing and gaps.

    Returns
    -------
    iri_m_km : float
        ``1000 * mean(|Z1 - Z3|)`` over the profile's steps, m/km (= mm/m);
        over several stretches when the profile has gaps.
    """
    x, y = _checked(distance_m, elevation_m)
    pieces, dx, _, _ = _usable_stretches(x, y)
    rs = np.concatenate([_rectified_slope(ys, dx)[0] for _, ys, _, _ in pieces])
    return float(1000.0 * np.mean(rs))


def ride_category(iri_m_km) -> tuple[str, ...]:
    """FHWA ride quality of IRI values: ``"good"``, ``"fair"`` or ``"poor"``.

    Bands of 23 CFR 490.313 (FHWA pavement condition measures, also the HPMS
    ride-quality criteria): good below 95 in/mi (1.499 m/km), fair from 95 to
    170 in/mi (2.683 m/km) inclusive, poor above 170 in/mi.

    Parameters
    ----------
    iri_m_km : array_like
        IRI (m/km).

    Returns
    -------
    categories : tuple of str
        One per value (flattened); ``"no data"`` for a NaN (a segment
        without profile).
    """
    if isinstance(iri_m_km, (str, bytes)) or iri_m_km is None:
        raise InputError(
            f"iri_m_km is {iri_m_km!r:.40}; IRI values (m/km) are required.", parameter="iri_m_km"
        )
    try:
        v = np.atleast_1d(np.asarray(iri_m_km, dtype=float)).ravel()
    except (TypeError, ValueError):
        raise InputError(
            "iri_m_km holds values that are not numbers; IRI values (m/km) are required.",
            parameter="iri_m_km",
        ) from None
    bad = np.isinf(v) | (v < 0)
    if bad.any():
        raise InputError(
            f"iri_m_km holds {v[bad][0]}; IRI values >= 0 m/km (NaN where there is no data) "
            "are required.",
            parameter="iri_m_km",
        )
    labels = np.where(
        v < _FHWA_GOOD_BELOW_M_KM, "good", np.where(v <= _FHWA_POOR_ABOVE_M_KM, "fair", "poor")
    )
    labels = np.where(np.isnan(v), NO_DATA, labels)
    return tuple(str(s) for s in labels)


def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class IRIReport:
    """IRI per segment of a profile, with its ISO 8608 class and ride quality.

    What :func:`iri` returns; read-only. ``plot()`` draws it (matplotlib),
    ``to_pandas()`` gives it as a table with the columns of the IRI CSV.

    Attributes
    ----------
    start_m, end_m : ndarray, shape (n_segment,)
        Nominal segment boundaries (m): ``x0 + i * segment_m`` from the first
        sample ``x0``, the last segment ending at the profile's end. The
        profile steps averaged in a segment are those whose midpoints fall
        inside it; with the tyre-footprint moving average of ``k`` samples
        (spacing below 1/6 m) the first and last segment thus average
        ``(k - 1) dx / 2`` less profile than their nominal extent.
    iri_m_km : ndarray, shape (n_segment,)
        IRI of each segment (m/km).
    iso_class : tuple of str
        ISO 8608 class letter ``"A"`` .. ``"H"`` of each segment, from
        ``roadfrf.roads``; ``""`` where the segment is too short for its PSD.
    gd_n0_m3 : ndarray, shape (n_segment,)
        Fitted displacement PSD at ``n0 = 0.1 cycle/m``, Gd(n0) (m^3); NaN
        where no class was given.
    ride_category : tuple of str
        FHWA ride quality of each segment (see :func:`ride_category`).
    overall_iri_m_km : float
        IRI of the whole profile (m/km), the mean rectified slope over every
        step: the mean of the segment values weighted by the number of steps
        each averages (proportional to ``length_m`` but for the smoothing's
        half-base at the two ends).
    segment_m : float
        Nominal segment length asked for (m).
    spacing_m : float
        Uniform spacing the quarter car ran at (m).
    resampled : bool
        Whether the input was irregular and resampled to ``spacing_m``.
    warnings : tuple of str
        One sentence for everything the user should know of the report
        (gaps in the profile, segments without data).

    Segments over a gap of the profile (a step longer than
    :data:`MAX_GAP_M`) have ``iri_m_km`` and ``gd_n0_m3`` NaN, no class and
    the ride category :data:`NO_DATA`.
    """

    start_m: np.ndarray
    end_m: np.ndarray
    iri_m_km: np.ndarray
    iso_class: tuple[str, ...]
    gd_n0_m3: np.ndarray
    ride_category: tuple[str, ...]
    overall_iri_m_km: float
    segment_m: float
    spacing_m: float
    resampled: bool
    warnings: tuple[str, ...] = ()

    @property
    def length_m(self) -> np.ndarray:
        """Length of each segment, ``end_m - start_m`` (m)."""
        return self.end_m - self.start_m

    def __len__(self) -> int:
        """Number of segments."""
        return self.iri_m_km.size

    def rows(self) -> list[dict]:
        """One dict per segment, keyed like the attributes.

        Returns
        -------
        list of dict
            ``start_m``, ``end_m``, ``iri_m_km``, ``iso_class``, ``gd_n0_m3``
            and ``ride_category`` of each segment.
        """
        return [
            {
                "start_m": float(self.start_m[i]),
                "end_m": float(self.end_m[i]),
                "iri_m_km": float(self.iri_m_km[i]),
                "iso_class": self.iso_class[i],
                "gd_n0_m3": float(self.gd_n0_m3[i]),
                "ride_category": self.ride_category[i],
            }
            for i in range(len(self))
        ]

    def plot(self, ax=None):
        """Draw each segment's IRI (m/km) over its extent, and the overall IRI.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw in; a new figure's when omitted.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn in.
        """
        from .plot import plot_iri  # matplotlib only when a plot is asked for

        return plot_iri(self, ax=ax)

    def to_pandas(self):
        """The report as a :class:`pandas.DataFrame`, one row per segment.

        pandas is optional (the ``field`` extra); it is imported here, when
        asked for.

        Returns
        -------
        pandas.DataFrame
            The columns of the IRI CSV (method.md section 9): ``start``,
            ``end`` (m), ``iri`` (m/km), ``iso8608_class``, ``gd_n0`` (m^3)
            and ``ride``; ``DataFrame.attrs`` holds ``overall_iri_m_km``,
            ``segment_m``, ``spacing_m``, ``resampled`` and ``warnings``.
        """
        import pandas as pd  # an optional dependency, imported when asked for

        frame = pd.DataFrame(
            {
                "start": np.array(self.start_m),
                "end": np.array(self.end_m),
                "iri": np.array(self.iri_m_km),
                "iso8608_class": list(self.iso_class),
                "gd_n0": np.array(self.gd_n0_m3),
                "ride": list(self.ride_category),
            }
        )
        frame.attrs.update(
            overall_iri_m_km=self.overall_iri_m_km,
            segment_m=self.segment_m,
            spacing_m=self.spacing_m,
            resampled=self.resampled,
            warnings=list(self.warnings),
        )
        return frame


def _iso_classes(x, y, start_m, end_m) -> tuple[tuple[str, ...], np.ndarray]:
    """ISO 8608 class and Gd(n0) of the raw profile within each segment."""
    from .roads import iso8608_class, profile_psd  # imported here: roads is optional to IRI

    first = np.searchsorted(x, np.asarray(start_m) - 1e-9, side="left")  # x is ascending
    last = np.searchsorted(x, np.asarray(end_m) + 1e-9, side="right")
    letters, gd = [], []
    for i0, i1 in zip(first, last, strict=True):
        try:
            n_cycles_m, psd_m3 = profile_psd(x[i0:i1], y[i0:i1])
            letter, gd_n0 = iso8608_class(n_cycles_m, psd_m3)
        except InputError:  # segment too short for a PSD estimate
            letter, gd_n0 = "", np.nan
        letters.append(str(letter))
        gd.append(float(gd_n0))
    return tuple(letters), np.array(gd)


def _segments(x: np.ndarray, y: np.ndarray, dx: float, seg: float) -> dict:
    """IRI per nominal segment of one uniform stretch (see :func:`iri`)."""
    rs, k = _rectified_slope(y, dx)

    # Step i runs between smoothed samples i and i + 1, centred at
    # x0 + (i + k/2) dx. Assign it by that midpoint, in units of samples.
    n_steps = rs.size
    steps_per_segment = seg / dx
    n_whole = int(np.floor((x[-1] - x[0]) / seg + 1e-9))
    remainder_m = (x[-1] - x[0]) - n_whole * seg
    n_segment = n_whole + 1 if (n_whole == 0 or remainder_m >= 0.5 * seg) else n_whole
    mid = np.arange(n_steps) + 0.5 * k
    index = np.minimum(np.floor(mid / steps_per_segment + 1e-9).astype(int), n_segment - 1)

    count = np.bincount(index, minlength=n_segment)
    if np.any(count == 0):
        raise InputError(
            f"segment_m = {seg:g} m leaves segment {int(np.argmin(count))} without a profile step "
            f"at {dx:g} m spacing; segments of at least the {TYRE_BASE_M:g} m tyre base "
            "are required.",
            parameter="segment_m",
        )
    total = np.bincount(index, weights=rs, minlength=n_segment)
    first = np.searchsorted(index, np.arange(n_segment))  # index is non-decreasing
    x_smooth0 = x[0] + 0.5 * (k - 1) * dx  # position of smoothed sample 0
    iso, gd = _iso_classes(x, y, x_smooth0 + first * dx, x_smooth0 + (first + count) * dx)
    # Reported extents are the nominal segments (x0 + i segment_m, the last
    # one ending with the profile), as road agencies tabulate them; the
    # steps averaged in each are those whose midpoints fall inside it.
    start = x[0] + np.arange(n_segment) * seg
    return {
        "start": start,
        "end": np.append(start[1:], x[-1]),
        "iri": 1000.0 * total / count,
        "iso": list(iso),
        "gd": gd,
        "sum": float(np.sum(rs)),
        "steps": int(n_steps),
    }


def _no_data(start: float, end: float) -> dict:
    """The report row of a stretch without profile."""
    return {
        "start": np.array([start]),
        "end": np.array([end]),
        "iri": np.array([np.nan]),
        "iso": [""],
        "gd": np.array([np.nan]),
        "sum": 0.0,
        "steps": 0,
    }


def iri(distance_m, elevation_m, *, segment_m: float = 100.0) -> IRIReport:
    """IRI of a profile in segments, with ISO 8608 class and ride quality.

    The quarter car runs once over each stretch of the profile (continuous
    across segment boundaries); the IRI of a segment is
    ``1000 * mean(|Z1 - Z3|)`` over the steps whose midpoints fall in it, so
    the step-weighted mean of the segments equals the IRI of the whole
    profile.

    A step between samples longer than :data:`MAX_GAP_M` is a gap, never
    interpolated across: the profile is split there into stretches, each
    with its own quarter car (started on its first 11 m) and its own
    segments from its first sample, and the gap is one row of the report
    with no IRI (NaN), no class and the ride category ``"no data"``; a
    stretch shorter than 11 m between gaps joins the gap. The report's
    ``warnings`` say so.

    Parameters
    ----------
    distance_m : array_like, shape (n,)
        Distance along the road (m). Strictly increasing, or strictly
        decreasing (a record made in reverse, which is then reversed so the
        car drives in ascending distance); the median step at most
        :data:`MAX_SPACING_M`. Steps equal within 0.01 % are taken as
        uniform; otherwise the stretches are resampled by linear
        interpolation to a uniform spacing equal to the median step, at
        most 0.25 m, each starting at its first sample.
    elevation_m : array_like, shape (n,)
        Elevation (m), finite; its RMS slope below :data:`MAX_RMS_SLOPE`
        (elevations in millimetres are refused). The profile must span at
        least 11 m without a gap somewhere.
    segment_m : float, keyword-only
        Nominal segment length (m), > 0. Segments start at the first sample
        of each stretch. A last partial segment is kept when it is at least
        half of ``segment_m`` long, otherwise merged into the segment
        before it (a stretch shorter than one segment is one segment).

    Returns
    -------
    IRIReport
        Nominal segment extents, IRI (m/km), ISO 8608 class and Gd(n0) from
        ``roadfrf.roads.profile_psd`` / ``iso8608_class`` of the (uniform)
        profile within each segment, FHWA ride category, overall IRI, and
        warnings.

    Raises
    ------
    InputError
        For values that are not finite numbers, mismatched lengths,
        non-monotonic distance, samples further apart than
        :data:`MAX_SPACING_M`, elevations that look like millimetres, no
        stretch of 11 m, or ``segment_m`` not a finite number > 0 (or so
        short that a segment holds no profile step); ``parameter`` names the
        argument.
    """
    seg = real(segment_m, "segment_m", what="a finite segment length > 0 m")
    if not seg > 0:
        raise InputError(
            f"segment_m = {segment_m!r}; a finite segment length > 0 m is required.",
            parameter="segment_m",
        )
    x, y = _checked(distance_m, elevation_m)
    pieces, dx, resampled, note = _usable_stretches(x, y)
    rows: list[dict] = []
    position = x[0]
    for xs, ys, first, last in pieces:
        if first > position:  # a gap (and any stretch too short) before this stretch
            rows.append(_no_data(position, first))
        rows.append(_segments(xs, ys, dx, seg))
        position = last
    if x[-1] > position:
        rows.append(_no_data(position, x[-1]))

    def _cat(key):
        return np.concatenate([r[key] for r in rows])

    iri_m_km = _cat("iri")
    warnings = ()
    if note:
        empty = int(np.sum(np.isnan(iri_m_km)))
        warnings = (
            f"{note[0].upper()}{note[1:]}: {empty} row{'s' if empty != 1 else ''} of "
            f"{iri_m_km.size} marked {NO_DATA!r}.",
        )
    return IRIReport(
        start_m=_readonly(_cat("start")),
        end_m=_readonly(_cat("end")),
        iri_m_km=_readonly(iri_m_km),
        iso_class=tuple(c for r in rows for c in r["iso"]),
        gd_n0_m3=_readonly(_cat("gd")),
        ride_category=ride_category(iri_m_km),
        overall_iri_m_km=float(
            1000.0 * sum(r["sum"] for r in rows) / sum(r["steps"] for r in rows)
        ),
        segment_m=seg,
        spacing_m=float(dx),
        resampled=bool(resampled),
        warnings=warnings,
    )
