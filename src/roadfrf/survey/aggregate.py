"""One answer per segment of the reference line, from every pass over it.

Segments are ``[k s, (k + 1) s)`` of the reference line's chainage
(:func:`segment_edges`). A pass's IRI in a segment (:func:`pass_segment_iri`)
is the golden car's (ASTM E1926, :func:`roadfrf.assessment.golden_car.rectified_slope`)
run once over each stretch of the pass's profile on the chainage grid, the
mean rectified slope of the steps whose midpoints fall in the segment
times 1000 (m/km); a pass counts in a segment only where its profile covers
the whole segment. Per segment (:func:`segment_statistics`): the number of
passes ``n``, their mean ``m``, their standard deviation ``s`` (the spread
between passes) and the 95 % interval of the mean, Cox's on the log scale
(:func:`mean_interval`: positive, none with one pass), and per lane the
passes a segment needs for a given precision (:func:`passes_needed`). The
ISO 8608 class and ``Gd(n0)`` are those of the ISO 8608 road with the
segment's mean IRI (:func:`roadfrf.assessment.categories.iso8608_class_of_iri`),
so that the class never contradicts the IRI beside it; each pass keeps its
own fitted ``Gd(n0)`` (:func:`pass_segment_iri`). Two passes tell little:
their interval has one degree of freedom (:func:`few_passes_warning`).

The repeatability of two passes (:func:`repeatability`) is ProVAL's
cross-correlation of their IRI-filtered profiles (Karamihas, "Development
of cross-correlation for objective comparison of profiles", UMTRI 2002):
the golden car's signed slope response ``p`` and ``q`` over the chainage
both cover, zero-mean, and
``rho = sum p q / sqrt(sum p^2 sum q^2) * min(sd_p, sd_q) / max(sd_p, sd_q)``,
taken at zero lag since the passes are already aligned. Made for
profilers, it rates response-based estimates low (they do not hold the
road's shortest waves, which the IRI filter weighs in the slope): their
agreement is told on the IRI's own scale by :func:`iri_agreement`.
"""

from __future__ import annotations

import numpy as np

from ..assessment.golden_car import (
    INIT_LENGTH_M,
    _smoothing_count,
    rectified_slope,
    transition_matrices,
)
from ..errors import InputError
from .align import GRID_STEP_M

__all__ = [
    "COVER_TOLERANCE_M",
    "FILTERED_STEP",
    "few_passes_warning",
    "iri_agreement",
    "iri_filtered",
    "mean_interval",
    "pass_segment_iri",
    "passes_needed",
    "repeatability",
    "segment_edges",
    "segment_statistics",
]

#: A pass covers a segment "whole" when its profile reaches within this of both edges (m):
#: the tyre's moving average and the resampling take a few centimetres off each end.
COVER_TOLERANCE_M = 1.0
#: The IRI-filtered profile is kept at every FILTERED_STEP-th grid point (0.25 m).
FILTERED_STEP = 5


def segment_edges(length_m: float, segment_m: float) -> np.ndarray:
    """Edges of the segments of a reference line.

    ``0, s, 2 s, ...`` up to ``length_m``; a last partial segment shorter
    than ``s / 2`` joins the one before it.

    Parameters
    ----------
    length_m : float
        Length of the reference line (m).
    segment_m : float
        Segment length (m).

    Returns
    -------
    ndarray, shape (n_segment + 1,)
        The edges (m).
    """
    whole = int(np.floor(length_m / segment_m + 1e-9))
    edges = np.arange(whole + 1) * segment_m
    rest = length_m - edges[-1]
    if whole == 0:
        return np.array([0.0, float(length_m)])
    if rest >= 0.5 * segment_m:
        edges = np.append(edges, length_m)
    elif rest > 0:
        edges[-1] = length_m
    return edges


def _runs(finite: np.ndarray) -> list[tuple[int, int]]:
    """Start and stop (exclusive) of each run of True."""
    padded = np.concatenate([[False], finite, [False]])
    change = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return list(zip(change[::2].tolist(), change[1::2].tolist(), strict=True))


def pass_segment_iri(first: int, elevation_m: np.ndarray, edges_m: np.ndarray):
    """IRI and ``Gd(n0)`` of one pass in each segment it covers whole.

    Parameters
    ----------
    first : int
        Grid index of the first value (chainage ``first * GRID_STEP_M``).
    elevation_m : ndarray
        The pass's profile on the chainage grid (m), NaN where none.
    edges_m : ndarray, shape (n_segment + 1,)
        Segment edges (m).

    Returns
    -------
    iri_m_km : ndarray, shape (n_segment,)
        IRI (m/km), NaN where the pass does not cover the segment.
    gd_n0_m3 : ndarray, shape (n_segment,)
        The fitted ``Gd(0.1 cycle/m)`` (m^3), NaN likewise.
    """
    from ..assessment.roughness import ISO_BAND_CYCLES_M  # the waves an estimate holds
    from ..model.roads import iso8608_class, profile_psd

    dx = GRID_STEP_M
    n_seg = edges_m.size - 1
    iri = np.full(n_seg, np.nan)
    gd = np.full(n_seg, np.nan)
    for lo, hi in _runs(np.isfinite(elevation_m)):
        if (hi - lo - 1) * dx < INIT_LENGTH_M:
            continue
        y = elevation_m[lo:hi]
        rs = rectified_slope(y, dx)
        k = y.size - rs.size  # samples of the tyre's moving average
        mid = (first + lo + np.arange(rs.size) + 0.5 * k) * dx  # chainage of each step
        index = np.searchsorted(edges_m, mid, side="right") - 1
        inside = (index >= 0) & (index < n_seg)
        total = np.bincount(index[inside], weights=rs[inside], minlength=n_seg)
        count = np.bincount(index[inside], minlength=n_seg)
        tol = COVER_TOLERANCE_M
        whole = (edges_m[:-1] >= mid[0] - tol) & (edges_m[1:] <= mid[-1] + tol)
        whole &= count > 0
        iri[whole] = 1000.0 * total[whole] / count[whole]
        for j in np.flatnonzero(whole):  # segments of the stretch: a few dozen
            a = int(round(edges_m[j] / dx)) - first - lo
            b = int(round(edges_m[j + 1] / dx)) - first - lo
            part = y[max(a, 0) : b]
            try:
                n_cycles, psd = profile_psd((np.arange(part.size)) * dx, part)
                gd[j] = iso8608_class(n_cycles, psd, band_cycles_m=ISO_BAND_CYCLES_M)[1]
            except InputError:  # a segment too short for a spectrum in the ISO band: no class
                pass
    return iri, gd


def _modal_filter(slope: np.ndarray, z0: np.ndarray, dx: float) -> np.ndarray:
    """Signed ``Z1 - Z3`` of ``Z_{i+1} = S Z_i + P s_i`` run in the eigenbasis of ``S``."""
    import scipy.signal

    ST, PR = transition_matrices(dx)
    m, V = np.linalg.eig(ST)
    q = np.linalg.solve(V, PR.astype(complex))
    w0 = np.linalg.solve(V, z0.astype(complex))
    g = V[0, :] - V[2, :]
    out = np.zeros(slope.shape, dtype=complex)
    u = slope.astype(complex)
    for k in range(4):  # the golden car's four modes
        w, _ = scipy.signal.lfilter([q[k]], [1.0, -m[k]], u, zi=[m[k] * w0[k]])
        out += g[k] * w
    return out.real


def iri_filtered(first: int, elevation_m: np.ndarray) -> tuple[int, np.ndarray]:
    """A pass's IRI-filtered profile: the golden car's signed slope, at 0.25 m.

    Each stretch (no NaN, at least 11 m) is smoothed by the 250 mm tyre
    base and run through the golden car from the slope of its first 11 m,
    as for the IRI; the signed ``Z1 - Z3`` is averaged over
    :data:`FILTERED_STEP` grid points.

    Parameters
    ----------
    first : int
        Grid index of the first value.
    elevation_m : ndarray
        The profile on the chainage grid (m).

    Returns
    -------
    first : int
        Index of the first value on the coarse grid ``k * FILTERED_STEP * GRID_STEP_M``.
    slope : ndarray
        The filtered profile (m/m), NaN outside the stretches.
    """
    dx = GRID_STEP_M
    k_base = _smoothing_count(dx)
    out = np.full(elevation_m.size, np.nan)
    for lo, hi in _runs(np.isfinite(elevation_m)):
        if (hi - lo - 1) * dx < INIT_LENGTH_M:
            continue
        y = elevation_m[lo:hi]
        ys = np.convolve(y - y[0], np.full(k_base, 1.0 / k_base), mode="valid")
        i11 = int(min(np.floor(INIT_LENGTH_M / dx + 0.5), ys.size - 1))
        s0 = (ys[i11] - ys[0]) / (i11 * dx)
        rel = _modal_filter(np.diff(ys) / dx, np.array([s0, 0.0, s0, 0.0]), dx)
        out[lo + k_base // 2 : lo + k_base // 2 + rel.size] = rel
    start = -(-first // FILTERED_STEP) * FILTERED_STEP  # first coarse point on the grid
    body = out[start - first :]
    n = body.size // FILTERED_STEP
    coarse = body[: n * FILTERED_STEP].reshape(n, FILTERED_STEP).mean(axis=1)
    return start // FILTERED_STEP, coarse


def repeatability(a: tuple[int, np.ndarray], b: tuple[int, np.ndarray]) -> tuple[float, float]:
    """ProVAL's cross-correlation of two IRI-filtered profiles over what both cover.

    Parameters
    ----------
    a, b : (int, ndarray)
        First coarse index and values, from :func:`iri_filtered`.

    Returns
    -------
    rho : float
        The agreement (1 for identical profiles), NaN without common profile.
    overlap_m : float
        Length compared (m).
    """
    (ia, pa), (ib, pb) = a, b
    lo, hi = max(ia, ib), min(ia + pa.size, ib + pb.size)
    if hi - lo < 2:
        return float("nan"), 0.0
    p, q = pa[lo - ia : hi - ia], pb[lo - ib : hi - ib]
    both = np.isfinite(p) & np.isfinite(q)
    if both.sum() < 2:
        return float("nan"), 0.0
    p, q = p[both] - p[both].mean(), q[both] - q[both].mean()
    sp, sq = np.sqrt(np.mean(p**2)), np.sqrt(np.mean(q**2))
    if sp == 0 or sq == 0:
        return float("nan"), float(both.sum() * FILTERED_STEP * GRID_STEP_M)
    rho = np.sum(p * q) / np.sqrt(np.sum(p**2) * np.sum(q**2)) * min(sp, sq) / max(sp, sq)
    return float(rho), float(both.sum() * FILTERED_STEP * GRID_STEP_M)


def _log_moments(iri_m_km: np.ndarray):
    """Per column: passes ``n``, mean and sample variance of ``ln IRI`` over the positive values."""
    x = np.atleast_2d(np.asarray(iri_m_km, dtype=float))
    have = np.isfinite(x) & (x > 0)
    n = have.sum(axis=0)
    y = np.where(have, np.log(np.where(have, x, 1.0)), 0.0)
    mean = np.where(n > 0, y.sum(axis=0) / np.maximum(n, 1), np.nan)
    dev = np.where(have, y - mean, 0.0)
    var = np.where(n > 1, (dev**2).sum(axis=0) / np.maximum(n - 1, 1), np.nan)
    return n, mean, var


def mean_interval(iri_m_km: np.ndarray, level: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """Interval of the mean IRI over passes that stays positive: Cox's, on the log scale.

    IRI is positive and the spread between passes grows with it, so the
    passes' ``y = ln IRI`` (mean ``ybar``, sample variance ``s^2`` over
    ``n`` passes) are taken as normal; the log of their mean is
    ``ybar + s^2 / 2`` with standard error
    ``se = sqrt(s^2 / n + s^4 / (2 (n - 1)))`` (Cox's method), and the
    interval is ``exp(ybar + s^2 / 2 -+ t_{(1 + level) / 2, n - 1} se)``:
    both bounds positive, wider above the mean than below it. None (NaN)
    with fewer than two passes. With two, ``t_{0.975, 1} = 12.71`` (4.30
    with three, 2.78 with five): the interval is wide, and two passes that
    happen to agree give one that only looks narrow
    (:func:`few_passes_warning`).

    Parameters
    ----------
    iri_m_km : ndarray, shape (n_pass, n_segment)
        IRI of each pass in each segment (m/km), NaN where it has none.
    level : float
        Coverage of the interval.

    Returns
    -------
    low, high : ndarray, shape (n_segment,)
        The bounds (m/km).
    """
    from scipy.stats import t as student_t

    n, ybar, var = _log_moments(iri_m_km)
    with np.errstate(invalid="ignore", divide="ignore"):
        dof = np.maximum(n - 1, 1)
        se = np.sqrt(var / np.maximum(n, 1) + var**2 / (2.0 * dof))
        half = student_t.ppf(0.5 + 0.5 * level, dof) * se
        centre = ybar + 0.5 * var
        low = np.where(n > 1, np.exp(centre - half), np.nan)
        high = np.where(n > 1, np.exp(centre + half), np.nan)
    return low, high


def passes_needed(iri_m_km: np.ndarray, precision: float = 0.05, level: float = 0.95):
    """Passes a segment needs for its interval's half-width to reach a relative precision.

    The spread between passes on the log scale is pooled over the segments
    given (``s_p^2 = sum (n_j - 1) s_j^2 / sum (n_j - 1)``, over segments of
    two passes or more; one lane's segments, whose passes share their
    cars' errors); the passes needed are the least ``n >= 2`` with
    ``t_{(1 + level) / 2, n - 1} s_p / sqrt(n) <= ln(1 + precision)``, the
    interval of the mean of ``n`` passes within ``precision`` of it.

    Parameters
    ----------
    iri_m_km : ndarray, shape (n_pass, n_segment)
        IRI of each pass in each segment (m/km), NaN where it has none.
    precision : float
        Relative half-width sought (0.05 for 5 %).
    level : float
        Coverage of the interval.

    Returns
    -------
    passes : int
        Passes needed (0 when no segment has two passes to tell the spread).
    spread : float
        The pooled relative spread between passes ``s_p`` (the standard
        deviation of ``ln IRI``; NaN without it).
    """
    from scipy.stats import t as student_t

    n, _, var = _log_moments(iri_m_km)
    two = n > 1
    if not two.any() or not precision > 0:
        return 0, float("nan")
    pooled = float(np.sqrt(np.sum((n[two] - 1) * var[two]) / np.sum(n[two] - 1)))
    from scipy.stats import norm

    # t > z: at least the normal's count; within it and 64 more, t's (t ~ z + O(1/n))
    at_least = (norm.ppf(0.5 + 0.5 * level) * pooled / np.log1p(precision)) ** 2
    k = np.arange(2, int(min(2.0 * at_least + 64.0, 1e6)) + 1)
    reach = student_t.ppf(0.5 + 0.5 * level, k - 1) * pooled / np.sqrt(k) <= np.log1p(precision)
    return (int(k[np.argmax(reach)]) if reach.any() else int(k[-1])), pooled


def iri_agreement(a_m_km: np.ndarray, b_m_km: np.ndarray) -> tuple[float, int]:
    """Agreement of two passes' IRI: the RMS relative difference over the segments both rate.

    ``D = sqrt(mean_j ((a_j - b_j) / ((a_j + b_j) / 2))^2)``, in per cent:
    0 for passes that agree in every segment; for passes whose IRI errors
    against the road are independent with relative RMS ``e_a`` and
    ``e_b``, ``D ~ sqrt(e_a^2 + e_b^2)``, so ``D / sqrt(2)`` is the error
    of one pass of such a pair. The scale is the IRI's own, which a
    response-based estimate gets right where it cannot give the road's
    shortest waves that a profile cross-correlation weighs.

    Parameters
    ----------
    a_m_km, b_m_km : ndarray, shape (n_segment,)
        Each pass's IRI per segment (m/km), NaN where it has none.

    Returns
    -------
    difference_pct : float
        ``D`` (%), NaN without a common segment.
    segments : int
        Segments both rate.
    """
    a, b = np.asarray(a_m_km, dtype=float), np.asarray(b_m_km, dtype=float)
    both = np.isfinite(a) & np.isfinite(b) & (a + b > 0)
    if not both.any():
        return float("nan"), 0
    rel = (a[both] - b[both]) / (0.5 * (a[both] + b[both]))
    return float(100.0 * np.sqrt(np.mean(rel**2))), int(both.sum())


def segment_statistics(iri_m_km: np.ndarray, gd_n0_m3: np.ndarray) -> dict[str, np.ndarray]:
    """Passes, mean, spread, 95 % interval of the mean and ISO class per segment.

    Parameters
    ----------
    iri_m_km : ndarray, shape (n_pass, n_segment)
        IRI of each pass in each segment (m/km), NaN where it has none.
    gd_n0_m3 : ndarray, shape (n_pass, n_segment)
        Each pass's ``Gd(n0)`` there (m^3).

    Returns
    -------
    dict
        ``passes`` (int), ``iri`` (the mean), ``iri_std`` (the spread
        between passes), ``iri_low``, ``iri_high`` (m/km, the positive
        interval of :func:`mean_interval`; NaN where undefined), ``gd_n0``
        (m^3) and ``iso8608_class`` (letters, ``""`` without passes) of the
        ISO 8608 road with the mean IRI, ``Gd(n0) = (IRI / 543.1)^2``
        (:func:`roadfrf.assessment.categories.gd_n0_of_iri`), each of shape
        (n_segment,). ``gd_n0_m3``, the passes' fitted values, is not used.
    """
    from ..assessment.categories import gd_n0_of_iri, iso8608_class_of_iri

    x = np.atleast_2d(np.asarray(iri_m_km, dtype=float))
    have = np.isfinite(x)
    n = have.sum(axis=0)
    filled = np.where(have, x, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(n > 0, filled.sum(axis=0) / np.maximum(n, 1), np.nan)
        dev = np.where(have, x - mean, 0.0)
        std = np.where(n > 1, np.sqrt((dev**2).sum(axis=0) / np.maximum(n - 1, 1)), np.nan)
    low, high = mean_interval(x)
    gd = gd_n0_of_iri(np.maximum(mean, 0.0))
    classes = list(iso8608_class_of_iri(np.maximum(mean, 0.0)))
    return {
        "passes": n.astype(int),
        "iri": mean,
        "iri_std": std,
        "iri_low": low,
        "iri_high": high,
        "gd_n0": gd,
        "iso8608_class": np.array(classes, dtype=object),
    }


def few_passes_warning(passes: np.ndarray, low_m_km: np.ndarray, high_m_km: np.ndarray):
    """One sentence on the segments whose interval rests on two passes, or none.

    Two passes give the interval of :func:`mean_interval` one degree of
    freedom, ``t_{0.975, 1} = 12.71`` against 4.30 with three passes: the
    sentence gives how many segments rest on two and the median factor
    ``high / low`` their intervals span.

    Parameters
    ----------
    passes : ndarray of int, shape (n_segment,)
        Passes per segment.
    low_m_km, high_m_km : ndarray, shape (n_segment,)
        The intervals (m/km).

    Returns
    -------
    tuple of str
        ``()`` when no segment has exactly two passes, else the sentence.
    """
    n = np.asarray(passes)
    two = n == 2
    if not two.any():
        return ()
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.asarray(high_m_km, dtype=float)[two] / np.asarray(low_m_km, dtype=float)[two]
    ratio = ratio[np.isfinite(ratio)]
    span = f", a median factor of {np.median(ratio):.3g} from low to high" if ratio.size else ""
    return (
        f"{int(two.sum())} of {n.size} segments rest on two passes: their 95 % interval of the "
        f"mean has one degree of freedom (t = 12.7, where three passes give 4.30){span}; two "
        "passes that happen to agree give an interval that only looks narrow, and a third pass "
        "tells far more.",
    )
