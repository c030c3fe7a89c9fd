"""International Roughness Index (IRI) of a longitudinal road profile, in segments.

The IRI (ASTM E1926; Sayers 1995) is the average rectified slope of the
suspension of the *golden quarter car* driven over the profile at 80 km/h,
times 1000 (m/km): the car, its exact steps at any spacing and the
references are in :mod:`roadfrf.assessment.golden_car`; the profile's checks, its
gaps and its uniform spacing in :mod:`roadfrf.assessment.profile_checks`.

:func:`iri` reports per segment the IRI, its ISO 8608 class (from the IRI,
:func:`roadfrf.assessment.categories.iso8608_class_of_iri`, or from the
profile's PSD, :mod:`roadfrf.model.roads`) and its ride category
(:mod:`roadfrf.assessment.categories`); :func:`iri_overall` and
:func:`rectified_slope` are the plain numbers.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ..errors import InputError
from ..limits import check_option, real
from ..model.roads import ISO_BAND_CYCLES_M
from ..model.roads import check_band as _iso_band
from ..vocabulary import LAST_SEGMENT_RULES
from .categories import NO_DATA, gd_n0_of_iri, iso8608_class_of_iri, ride_category
from .golden_car import (
    BLOCK_ELEMENTS,
    GOLDEN_CAR_C_PER_S,
    GOLDEN_CAR_K1_PER_S2,
    GOLDEN_CAR_K2_PER_S2,
    GOLDEN_CAR_MU,
    INIT_LENGTH_M,
    IRI_SPEED_M_S,
    MIN_LENGTH_M,
    TYRE_BASE_M,
    _rectified_slope,
    _rectified_slope_irregular,
    _rectified_slopes,
    _smoothing_count,
    golden_car_state_space,
    rectified_slope,
    transition_matrices,
)
from .iri_report import IRIReport
from .profile_checks import MAX_GAP_M, MAX_RMS_SLOPE, MAX_SPACING_M, _checked, _usable_stretches

__all__ = [
    "GOLDEN_CAR_K1_PER_S2",
    "GOLDEN_CAR_K2_PER_S2",
    "GOLDEN_CAR_C_PER_S",
    "GOLDEN_CAR_MU",
    "IRI_SPEED_M_S",
    "TYRE_BASE_M",
    "INIT_LENGTH_M",
    "MIN_LENGTH_M",
    "LAST_SEGMENT_RULES",
    "ISO_BAND_CYCLES_M",
    "MAX_GAP_M",
    "MAX_SPACING_M",
    "MAX_RMS_SLOPE",
    "MAX_IRI_M_KM",
    "NO_DATA",
    "golden_car_state_space",
    "transition_matrices",
    "rectified_slope",
    "iri_overall",
    "iri",
    "IRIReport",
    "ride_category",
    "ISO_CLASS_BASES",
]

#: What a report's ISO 8608 class is from: the segment's IRI (its ISO 8608
#: correspondence) or the PSD fitted to its profile.
ISO_CLASS_BASES = ("iri", "psd")

#: Largest IRI of a road (m/km): rough unpaved roads reach 20-25, the end of
#: the World Bank's scale; a profile in centimetres gives a hundred times its IRI.
MAX_IRI_M_KM = 60.0


def iri_overall(distance_m, elevation_m, *, smooth_250mm: bool = True) -> float:
    """IRI of a whole profile (m/km).

    Parameters
    ----------
    distance_m, elevation_m : array_like, shape (n,)
        Distance along the road and elevation (m); see :func:`iri` for
        ordering, irregular spacing and gaps.
    smooth_250mm : bool, keyword-only
        The 250 mm moving average below 1/6 m spacing (ASTM E1926, default);
        ``False`` rates the raw profile.

    Returns
    -------
    iri_m_km : float
        ``1000 * sum(|Z1 - Z3|_i dx_i) / sum(dx_i)`` over the profile's steps,
        m/km (= mm/m); over several stretches when the profile has gaps.
    """
    x, y = _checked(distance_m, elevation_m)
    pieces, _, _ = _usable_stretches(x, y)
    smooth = bool(smooth_250mm)
    steps = [_steps(xs, ys, step_m, smooth) for xs, ys, step_m, _, _ in pieces]
    total = sum(float(np.sum(rs * width)) for rs, _, width in steps)
    return float(1000.0 * total / sum(float(np.sum(width)) for _, _, width in steps))


def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _iso_classes(x, y, start_m, end_m, band) -> tuple[tuple[str, ...], np.ndarray]:
    """ISO 8608 class and Gd(n0) of the raw profile within each segment, fitted over ``band``."""
    from ..model.roads import iso8608_class, profile_psd  # imported here: roads is optional to IRI

    first = np.searchsorted(x, np.asarray(start_m) - 1e-9, side="left")  # x is ascending
    last = np.searchsorted(x, np.asarray(end_m) + 1e-9, side="right")
    letters, gd = [], []
    for i0, i1 in zip(first, last, strict=True):
        try:
            n_cycles_m, psd_m3 = profile_psd(x[i0:i1], y[i0:i1])
            letter, gd_n0 = iso8608_class(n_cycles_m, psd_m3, band_cycles_m=band)
        except InputError:  # segment too short for a PSD estimate
            letter, gd_n0 = "", np.nan
        letters.append(str(letter))
        gd.append(float(gd_n0))
    return tuple(letters), np.array(gd)


def _steps(xs: np.ndarray, ys: np.ndarray, step_m: float | None, smooth_250mm: bool = True):
    """Rectified slope, midpoint (m) and length (m) of each step of one stretch."""
    if step_m is not None:  # uniform: Sayers' recursion, k-sample moving average
        rs, k = _rectified_slope(ys, step_m, smooth_250mm)
        # Step i runs between smoothed samples i and i + 1, centred at x0 + (i + k/2) dx.
        mid = xs[0] + (np.arange(rs.size) + 0.5 * k) * step_m
        return rs, mid, np.full(rs.size, step_m)
    rs = _rectified_slope_irregular(xs, ys, smooth_250mm)  # each actual step, exactly
    return rs, 0.5 * (xs[1:] + xs[:-1]), np.diff(xs)


def _segment_count(span_m: float, seg: float, last_segment: str) -> int:
    """Number of segments a stretch of ``span_m`` is reported in (see :func:`iri`)."""
    n_whole = int(np.floor(span_m / seg + 1e-9))
    remainder_m = span_m - n_whole * seg
    if n_whole == 0:
        return 1
    if last_segment == "keep":
        return n_whole + 1 if remainder_m > 1e-9 * seg else n_whole
    if last_segment == "merge":
        return n_whole + 1 if remainder_m >= 0.5 * seg else n_whole
    return n_whole  # "drop"


def _assign(mid: np.ndarray, x0: float, span: float, seg: float, last_segment: str):
    """Which steps count (``inside``), the segment of each, and the segments' count."""
    n_segment = _segment_count(span, seg, last_segment)
    raw = np.floor((mid - x0) / seg + 1e-9).astype(int)
    dropped = last_segment == "drop" and span >= seg * (1 - 1e-9)
    inside = raw < n_segment if dropped else np.ones(raw.size, dtype=bool)
    index = np.minimum(raw[inside], n_segment - 1)
    count = np.bincount(index, minlength=n_segment)
    if last_segment == "keep" and n_segment > 1 and count[-1] == 0:
        # a remainder shorter than the smoothing's half-base holds no step: it joins the last
        n_segment -= 1
        index = np.minimum(index, n_segment - 1)
        count = np.bincount(index, minlength=n_segment)
    if np.any(count == 0):
        raise InputError(
            f"segment_m = {seg:g} m leaves segment {int(np.argmin(count))} without a profile step; "
            f"segments of at least the {TYRE_BASE_M:g} m tyre base are required.",
            parameter="segment_m",
        )
    return inside, index, n_segment, count, dropped


def _batch_segment_iri(
    xs: np.ndarray,
    Y: np.ndarray,
    step_m: float,
    seg: float,
    last_segment: str,
    smooth_250mm: bool = True,
) -> np.ndarray:
    """IRI per segment (m/km) of several profiles on one uniform stretch, rows of ``Y``.

    The steps and their segments as :func:`_segments` takes them, the
    rectified slopes of the rows (:func:`roadfrf.assessment.golden_car._rectified_slopes`)
    a block of rows at a time, so that each block's work stays in the processor's
    cache, and each segment's IRI ``1000 sum_{i in segment} rs_i / count`` by sums
    over its consecutive steps.
    """
    k = _smoothing_count(step_m, smooth_250mm)
    n_steps = Y.shape[1] - k  # the smoothed profile's n - k + 1 samples, one step fewer
    mid = xs[0] + (np.arange(n_steps) + 0.5 * k) * step_m
    inside, index, n_segment, count, _ = _assign(
        mid, xs[0], float(xs[-1] - xs[0]), seg, last_segment
    )
    starts = np.flatnonzero(np.diff(index, prepend=-1))  # index ascends: segments are runs
    out = np.empty((Y.shape[0], n_segment))
    rows = max(1, BLOCK_ELEMENTS // max(n_steps, 1))
    for first in range(0, Y.shape[0], rows):  # blocks of profiles, not samples
        rs = _rectified_slopes(Y[first : first + rows], step_m, smooth_250mm)
        out[first : first + rows] = np.add.reduceat(rs[:, inside], starts, axis=1)
    return 1000.0 * out / count


def _segments(
    xs: np.ndarray,
    ys: np.ndarray,
    step_m: float | None,
    seg: float,
    last_segment: str,
    iso_classes: bool = True,
    iso_band: tuple[float, float] = ISO_BAND_CYCLES_M,
    smooth_250mm: bool = True,
) -> dict:
    """IRI per nominal segment of one stretch (see :func:`iri`)."""
    rs, mid, width = _steps(xs, ys, step_m, smooth_250mm)
    span = float(xs[-1] - xs[0])
    inside, index, n_segment, count, dropped = _assign(mid, xs[0], span, seg, last_segment)
    weighted = rs[inside] * width[inside]
    total = np.bincount(index, weights=weighted, minlength=n_segment)
    length = np.bincount(index, weights=width[inside], minlength=n_segment)
    first = np.searchsorted(index, np.arange(n_segment))  # index is non-decreasing
    last = first + count - 1
    m, w = mid[inside], width[inside]
    xp, yp = xs, ys
    if step_m is None and iso_classes:  # the PSD needs uniform samples: for the class only
        step = float(np.median(np.diff(xs)))
        xp = xs[0] + step * np.arange(int(np.floor(span / step + 1e-9)) + 1)
        yp = np.interp(xp, xs, ys)
    if iso_classes:
        iso, gd = _iso_classes(xp, yp, m[first] - 0.5 * w[first], m[last] + 0.5 * w[last], iso_band)
    else:
        iso, gd = ("",) * n_segment, np.full(n_segment, np.nan)
    # Reported extents are the nominal segments (x0 + i segment_m, the last
    # one ending with the profile unless its remainder was dropped), as road
    # agencies tabulate them; the steps averaged in each are those whose
    # midpoints fall inside it.
    start = xs[0] + np.arange(n_segment) * seg
    end_last = start[-1] + seg if dropped else xs[-1]
    return {
        "start": start,
        "end": np.append(start[1:], end_last),
        "iri": 1000.0 * total / length,
        "iso": list(iso),
        "gd": gd,
        "sum": float(np.sum(rs * width)),
        "length": float(np.sum(width)),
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
        "length": 0.0,
    }


def iri(
    distance_m,
    elevation_m,
    *,
    segment_m: float = 100.0,
    last_segment: Literal["merge", "keep", "drop"] = "merge",
    iso_classes: bool = True,
    iso_band_cycles_m: tuple[float, float] = ISO_BAND_CYCLES_M,
    max_iri_m_km: float | None = MAX_IRI_M_KM,
    smooth_250mm: bool = True,
    iso_class_from: Literal["iri", "psd"] = "iri",
) -> IRIReport:
    """IRI of a profile in segments, with ISO 8608 class and ride quality.

    The quarter car runs once over each stretch of the profile (continuous
    across segment boundaries), through every actual step between samples
    exactly (:mod:`roadfrf.assessment.golden_car`); the IRI of a segment is
    ``1000 * sum(|Z1 - Z3|_i dx_i) / sum(dx_i)`` over the steps whose
    midpoints fall in it, so the length-weighted mean of the segments equals
    the IRI of the whole profile. The car starts on the slope of the first
    11 m, or of the whole stretch when it is shorter (TP46, ASTM E1926).

    A step between samples longer than :data:`MAX_GAP_M` is a gap, never
    interpolated across: the profile is split there into stretches, each
    with its own quarter car and its own segments from its first sample, and
    the gap is one row of the report with no IRI (NaN), no class and the
    ride category ``"no data"``; a stretch shorter than :data:`MIN_LENGTH_M`
    (5 m) between gaps joins the gap. The report's
    ``warnings`` say so.

    Parameters
    ----------
    distance_m : array_like, shape (n,)
        Distance along the road (m). Strictly increasing, or strictly
        decreasing (a record made in reverse, which is then reversed so the
        car drives in ascending distance); the median step at most
        :data:`MAX_SPACING_M`. Steps equal within 0.01 % are taken as
        uniform (Sayers' recursion with a ``max(1, NINT(0.25 / dx))``-sample
        moving average, the rule of the standard's program: 10 samples at
        25 mm, 5 at 50 mm, 3 at 100 mm); otherwise the golden car is stepped
        exactly through each actual step, after averaging the samples within
        0.125 m of each sample when the median step is below 1/6 m.
    elevation_m : array_like, shape (n,)
        Elevation (m), finite; its RMS slope below :data:`MAX_RMS_SLOPE`
        (elevations in millimetres are refused). The profile must span at
        least :data:`MIN_LENGTH_M` (5 m) without a gap somewhere.
    segment_m : float, keyword-only
        Nominal segment length (m), > 0. Segments start at the first sample
        of each stretch.
    last_segment : {"merge", "keep", "drop"}, keyword-only
        What becomes of a stretch's last partial segment (the remainder
        after its whole segments): ``"merge"`` (default) joins a remainder
        shorter than half of ``segment_m`` to the segment before it and
        keeps a longer one as a short segment of its own, so no segment is
        shorter than half the length asked for nor longer than one and a
        half; ``"keep"`` reports any remainder as a short segment (one too
        short to hold a profile step joins the segment before); ``"drop"``
        reports whole segments only, the remainder's steps in no segment
        (they still count in ``overall_iri_m_km``). A stretch shorter than
        one segment is one segment under every rule.
    iso_classes : bool, keyword-only
        Give each segment's ISO 8608 class; ``False`` leaves ``iso_class``
        empty and ``gd_n0_m3`` NaN.
    iso_band_cycles_m : (float, float), keyword-only
        With ``iso_class_from="psd"``, the band of spatial frequencies
        (cycles/m) over which ``Gd(n) = Gd(n0) (n / n0)^-2`` is fitted: by
        default the waves of 0.7 to 50 m an estimated profile holds
        (:data:`ISO_BAND_CYCLES_M`); ISO 8608's own 0.011-2.83 cycles/m
        would count the waves an estimate (or a simulated road) does not
        have as a smooth road.
    max_iri_m_km : float or None, keyword-only
        A profile whose IRI exceeds it is refused as one in centimetres
        (:data:`MAX_IRI_M_KM`: no road a car drives is rougher); ``None``
        rates any profile, such as a simulated road of ISO 8608's roughest
        classes (F to H).
    smooth_250mm : bool, keyword-only
        ASTM E1926's 250 mm moving average (the tyre's footprint) of a
        profile sampled more finely than 1/6 m, before the quarter car
        (default); ``False`` runs the car over the raw profile, as some
        older programs do (ProVAL's and the standard's program smooth).
    iso_class_from : {"iri", "psd"}, keyword-only
        ``"iri"`` (default): the class and ``Gd(n0)`` of the ISO 8608 road
        with the segment's IRI, ``Gd(n0) = (IRI / 543.1)^2``
        (:func:`roadfrf.assessment.categories.iso8608_class_of_iri`), so
        that a segment's class never contradicts its IRI; ``"psd"``: fitted
        to the profile's PSD over ``iso_band_cycles_m``, which an estimate
        biases low where its inverse shrinks the waves (the report's
        ``iso_class_from`` says which).

    Returns
    -------
    IRIReport
        Nominal segment extents, IRI (m/km), ISO 8608 class and Gd(n0) from
        ``roadfrf.model.roads.profile_psd`` / ``iso8608_class`` of the profile
        within each segment over ``iso_band_cycles_m`` (interpolated to its
        median step for the PSD when irregular), FHWA ride category, overall
        IRI, and warnings.

    Raises
    ------
    InputError
        For values that are not finite numbers, mismatched lengths,
        non-monotonic distance, samples further apart than
        :data:`MAX_SPACING_M`, elevations that look like millimetres, no
        stretch of 5 m, ``segment_m`` not a finite number > 0 (or so short
        that a segment holds no profile step), or ``last_segment`` not one of
        :data:`LAST_SEGMENT_RULES`; ``parameter`` names the argument.
    """
    seg = real(segment_m, "segment_m", what="a finite segment length > 0 m")
    if not seg > 0:
        raise InputError(
            f"segment_m = {segment_m!r}; a finite segment length > 0 m is required.",
            parameter="segment_m",
        )
    if last_segment not in LAST_SEGMENT_RULES:
        raise InputError(
            f"last_segment = {last_segment!r:.40}; one of "
            f"{', '.join(repr(r) for r in LAST_SEGMENT_RULES)} is required.",
            parameter="last_segment",
        )
    check_option("iso_class_from", iso_class_from, ISO_CLASS_BASES)
    band = _iso_band(iso_band_cycles_m)
    from_psd = bool(iso_classes) and iso_class_from == "psd"
    x, y = _checked(distance_m, elevation_m)
    pieces, dx, note = _usable_stretches(x, y)
    rows: list[dict] = []
    position = x[0]
    for xs, ys, step_m, first, last in pieces:
        if first > position:  # a gap (and any stretch too short) before this stretch
            rows.append(_no_data(position, first))
        rows.append(
            _segments(xs, ys, step_m, seg, last_segment, from_psd, band, bool(smooth_250mm))
        )
        position = last
    if x[-1] > position:
        rows.append(_no_data(position, x[-1]))

    def _cat(key):
        return np.concatenate([r[key] for r in rows])

    iri_m_km = _cat("iri")
    overall = float(1000.0 * sum(r["sum"] for r in rows) / sum(r["length"] for r in rows))
    if max_iri_m_km is not None and overall > max_iri_m_km:
        raise InputError(
            f"elevation_m gives an IRI of {overall:.4g} m/km, where the roughest roads a car "
            f"drives stay under {max_iri_m_km:g} m/km; the elevations look like centimetres "
            f"(in metres the IRI would be {overall / 100:.3g} m/km), and elevations in metres "
            "are required.",
            parameter="elevation_m",
        )
    warnings = ()
    if note:
        empty = int(np.sum(np.isnan(iri_m_km)))
        warnings = (
            f"{note[0].upper()}{note[1:]}: {empty} row{'s' if empty != 1 else ''} of "
            f"{iri_m_km.size} marked {NO_DATA!r}.",
        )
    iso, gd = tuple(c for r in rows for c in r["iso"]), _cat("gd")
    if iso_classes and not from_psd:  # the class of the segment's IRI
        iso, gd = iso8608_class_of_iri(iri_m_km), gd_n0_of_iri(iri_m_km)
    return IRIReport(
        start_m=_readonly(_cat("start")),
        end_m=_readonly(_cat("end")),
        iri_m_km=_readonly(iri_m_km),
        iso_class=iso,
        gd_n0_m3=_readonly(gd),
        ride_category=ride_category(iri_m_km),
        overall_iri_m_km=overall,
        segment_m=seg,
        spacing_m=float(dx),
        resampled=False,
        warnings=warnings,
        iso_class_from=iso_class_from if iso_classes else "",
    )
