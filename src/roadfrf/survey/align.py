"""Each pass's distance axis put on the reference line's chainage.

A pass's own distance ``d`` (the integral of its speed) is exact in shape
but has an unknown origin, and a speed scale error stretches it; its GPS
positions put it on the road, but wander by metres. Two steps:

1. **By position** (:func:`fit_by_position`): the positions projected on
   the reference line give chainages ``c_i``; the affine map
   ``c = a + b d`` is fitted to them by least squares, one point per
   :data:`POSITION_STEP_M` of distance (a stop does not weigh more), three
   times with points beyond three robust standard deviations
   (``1.4826 MAD``) of the residual left out.
2. **By the profile** (:func:`refine_by_profile`): the pass's estimated
   profile, resampled on the chainage grid and band-passed, is
   cross-correlated with the reference pass's in windows of
   :data:`REFINE_WINDOW_M`, in :data:`REFINE_ROUNDS`: first the waves of
   :data:`COARSE_BAND_M` over lags of up to 20 m (long waves stay alike
   when the positions' scale error shifts a window's ends by a metre or
   two against each other), then those of :data:`REFINE_BAND_M` over up to
   2 m and 1 m; the lag of each window's peak
   (normalised correlation above :data:`MIN_CORRELATION`, refined by a
   parabola through the peak and its neighbours) is how far the pass's
   chainage is off there, and an affine correction fitted to those lags
   removes the GPS's error along the road. The road's own short waves fix
   the position to centimetres where the GPS knows it to metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "GRID_STEP_M",
    "MIN_CORRELATION",
    "POSITION_STEP_M",
    "COARSE_BAND_M",
    "REFINE_BAND_M",
    "REFINE_ROUNDS",
    "REFINE_WINDOW_M",
    "Alignment",
    "band_pass",
    "fit_by_position",
    "on_grid",
    "refine_by_profile",
]

#: One position per this much distance in the fit by position (m).
POSITION_STEP_M = 2.0
#: Spacing of the chainage grid profiles are compared and rated on (m).
GRID_STEP_M = 0.05
#: Band of road waves the profiles are cross-correlated in (m).
REFINE_BAND_M = (1.0, 10.0)
#: Band of the first, coarse round (m).
COARSE_BAND_M = (2.0, 20.0)
#: The rounds of refinement: band of waves (m) and largest lag sought (m).
REFINE_ROUNDS = ((COARSE_BAND_M, 20.0), (REFINE_BAND_M, 2.0), (REFINE_BAND_M, 1.0))
#: Length of the windows cross-correlated, and the step between their starts (m).
REFINE_WINDOW_M = 100.0
REFINE_STEP_M = 50.0
#: Largest correction sought by cross-correlation (m).
REFINE_MAX_LAG_M = 20.0
#: Smallest peak of the normalised cross-correlation for a window to count.
MIN_CORRELATION = 0.5


@dataclass(frozen=True)
class Alignment:
    """How a pass's distance maps to chainage: ``c = offset_m + scale * d``.

    Attributes
    ----------
    offset_m : float
        Chainage at the pass's distance 0 (m).
    scale : float
        Chainage per metre of the pass's distance.
    position_rms_m : float
        RMS of the positions' chainage about the fit by position (m).
    refined : bool
        Whether the profile refined it.
    windows : int
        Windows whose cross-correlation counted.
    correlation : float
        Median peak correlation of those windows (NaN when none).
    shift_m : float
        Correction the refinement made at the pass's mid-chainage (m).
    """

    offset_m: float
    scale: float
    position_rms_m: float
    refined: bool = False
    windows: int = 0
    correlation: float = float("nan")
    shift_m: float = 0.0

    def chainage(self, distance_m) -> np.ndarray:
        """Chainage of distances along the pass.

        Parameters
        ----------
        distance_m : array_like
            The pass's distance (m).

        Returns
        -------
        ndarray
            ``offset_m + scale * distance_m`` (m).
        """
        return self.offset_m + self.scale * np.asarray(distance_m, dtype=float)


def _robust_line(x: np.ndarray, y: np.ndarray, rounds: int = 3) -> tuple[float, float, float]:
    """Least-squares ``y = a + b x`` with outliers (3 robust sigma) dropped; (a, b, rms)."""
    keep = np.ones(x.size, bool)
    a = b = 0.0
    for _ in range(rounds):
        X = np.column_stack([np.ones(keep.sum()), x[keep]])
        (a, b), *_ = np.linalg.lstsq(X, y[keep], rcond=None)
        r = y - (a + b * x)
        sigma = 1.4826 * np.median(np.abs(r[keep] - np.median(r[keep])))
        new = np.abs(r) <= max(3.0 * sigma, 1e-3)
        if new.sum() < 2 or np.array_equal(new, keep):
            break
        keep = new
    r = y[keep] - (a + b * x[keep])
    return float(a), float(b), float(np.sqrt(np.mean(r**2)))


def fit_by_position(distance_m, chainage_m, usable) -> tuple[float, float, float, int]:
    """Fit ``c = a + b d`` to the chainages of a pass's positions.

    Parameters
    ----------
    distance_m : array_like, shape (n,)
        The pass's distance at each sample (m), non-decreasing.
    chainage_m : array_like, shape (n,)
        Chainage of each sample's position on the reference line (m).
    usable : array_like of bool, shape (n,)
        Samples near the line and away from its ends.

    Returns
    -------
    offset_m, scale, rms_m : float
        ``a``, ``b`` and the RMS residual of the points kept (m).
    points : int
        Points fitted (one per :data:`POSITION_STEP_M` of distance).
    """
    d = np.asarray(distance_m, dtype=float)
    c = np.asarray(chainage_m, dtype=float)
    ok = np.asarray(usable, bool) & np.isfinite(d) & np.isfinite(c)
    d, c = d[ok], c[ok]
    if d.size < 2:
        return float("nan"), float("nan"), float("nan"), 0
    marks = np.arange(d[0], d[-1], POSITION_STEP_M)
    pick = np.unique(np.minimum(np.searchsorted(d, marks), d.size - 1))
    if pick.size < 2:
        return float("nan"), float("nan"), float("nan"), int(pick.size)
    a, b, rms = _robust_line(d[pick], c[pick])
    return a, b, rms, int(pick.size)


def on_grid(distance_m, elevation_m, alignment: Alignment) -> tuple[int, np.ndarray]:
    """A pass's profile resampled on the chainage grid ``k * GRID_STEP_M``.

    Each stretch of samples with elevation (between stops, which have none)
    is interpolated by a cubic spline in chainage (``scipy.interpolate.CubicSpline``,
    not-a-knot ends); grid points outside the stretches get none (NaN).
    A straight line between samples would damp the short waves: at a
    spacing ``h`` a wave of length ``lambda`` keeps about
    ``1 - (pi h / lambda)^2 / 3`` of its amplitude, 95 % for 1 m waves
    sampled every 0.12 m (12 m/s at 100 Hz), and the IRI with it; the
    spline's loss is of fourth order in ``h / lambda``.

    Parameters
    ----------
    distance_m, elevation_m : array_like, shape (n,)
        The pass's profile (m).
    alignment : Alignment
        Its map to chainage, of positive scale.

    Returns
    -------
    first : int
        Grid index ``k`` of the first value.
    elevation_m : ndarray
        Elevation at grid points ``first``, ``first + 1``, ... (m).
    """
    from scipy.interpolate import CubicSpline

    d = np.asarray(distance_m, dtype=float)
    y = np.asarray(elevation_m, dtype=float)
    c = alignment.chainage(d)
    before = np.maximum.accumulate(np.concatenate([[-np.inf], c[:-1]]))
    ahead = c > before  # a stop repeats a distance (a speed's noise may step back)
    c, y = c[ahead], y[ahead]
    first = int(np.ceil(c[0] / GRID_STEP_M))
    last = int(np.floor(c[-1] / GRID_STEP_M))
    out = np.full(last - first + 1, np.nan)
    known = np.concatenate([[False], np.isfinite(y), [False]])
    edges = np.flatnonzero(np.diff(known.astype(np.int8)))
    for lo, hi in zip(edges[::2], edges[1::2], strict=True):  # stretches between stops
        if hi - lo < 4:
            continue
        k0 = max(int(np.ceil(c[lo] / GRID_STEP_M)), first)
        k1 = min(int(np.floor(c[hi - 1] / GRID_STEP_M)), last)
        if k1 >= k0:
            grid = np.arange(k0, k1 + 1) * GRID_STEP_M
            out[k0 - first : k1 - first + 1] = CubicSpline(c[lo:hi], y[lo:hi])(grid)
    return first, out


def band_pass(elevation_m, band_m=REFINE_BAND_M) -> np.ndarray:
    """Elevation on the grid limited to a band of wavelengths by an FFT mask.

    NaN (no estimate) count as zero and stay NaN.

    Parameters
    ----------
    elevation_m : array_like, shape (n,)
        Elevation at :data:`GRID_STEP_M` (m).
    band_m : (float, float)
        Shortest and longest wavelength kept (m).

    Returns
    -------
    ndarray, shape (n,)
        The band-passed elevation (m).
    """
    import scipy.fft

    y = np.asarray(elevation_m, dtype=float)
    known = np.isfinite(y)
    z = np.where(known, y - np.mean(y[known]) if known.any() else 0.0, 0.0)
    n = scipy.fft.next_fast_len(z.size, real=True)
    spectrum = scipy.fft.rfft(z, n)
    nu = scipy.fft.rfftfreq(n, GRID_STEP_M)  # cycles/m
    spectrum[(nu < 1.0 / band_m[1]) | (nu > 1.0 / band_m[0])] = 0.0
    out = scipy.fft.irfft(spectrum, n)[: z.size]
    out[~known] = np.nan
    return out


def _window_lag(ref: np.ndarray, moving: np.ndarray, max_lag: int) -> tuple[float, float]:
    """Lag (samples) at which ``moving`` best matches ``ref`` and the normalised peak.

    ``moving`` holds ``max_lag`` samples more than ``ref`` at each side;
    ``rho(l) = sum ref_i moving_{i + max_lag + l} / sqrt(sum ref^2 sum moving_win(l)^2)``.
    """
    import scipy.signal

    num = scipy.signal.correlate(moving, ref, mode="valid", method="fft")
    sq = np.concatenate([[0.0], np.cumsum(moving**2)])
    energy = sq[ref.size :] - sq[: -ref.size]
    rho = num / np.sqrt(np.maximum(energy * np.sum(ref**2), 1e-300))
    k = int(np.argmax(rho))
    if k == 0 or k == rho.size - 1:
        return float("nan"), float(rho[k])
    y0, y1, y2 = rho[k - 1], rho[k], rho[k + 1]
    denom = y0 - 2 * y1 + y2
    frac = 0.5 * (y0 - y2) / denom if denom < 0 else 0.0
    return float(k + frac - max_lag), float(y1)


def refine_by_profile(
    first: int,
    band_passed: np.ndarray,
    ref_first: int,
    ref_band_passed: np.ndarray,
    *,
    max_lag_m: float = REFINE_MAX_LAG_M,
) -> tuple[float, float, int, float] | None:
    """The correction ``delta(c) = alpha + beta c`` that aligns a pass to the reference.

    Windows of :data:`REFINE_WINDOW_M` every :data:`REFINE_STEP_M` over the
    chainage both profiles cover; in each the lag ``l`` of the peak of the
    normalised cross-correlation, where the pass's profile at chainage
    ``c + l`` matches the reference's at ``c``. The pass's chainage is then
    ``c - l``: ``alpha`` and ``beta`` are fitted to ``-l`` by least squares
    (three robust rounds; ``beta = 0`` and ``alpha`` their median with
    fewer than three windows).

    Parameters
    ----------
    first : int
        Grid index of the pass's first value.
    band_passed : ndarray
        The pass's band-passed profile on the grid (m).
    ref_first : int
        Grid index of the reference's first value.
    ref_band_passed : ndarray
        The reference's band-passed profile (m).
    max_lag_m : float
        Largest lag sought (m).

    Returns
    -------
    (alpha_m, beta, windows, correlation) or None
        The correction at chainage 0 (m), its slope, the windows that
        counted and their median peak correlation; ``None`` when no window
        counted.
    """
    max_lag = int(round(max_lag_m / GRID_STEP_M))
    win = int(round(REFINE_WINDOW_M / GRID_STEP_M))
    step = int(round(REFINE_STEP_M / GRID_STEP_M))
    lo = max(first, ref_first) + max_lag
    hi = min(first + band_passed.size, ref_first + ref_band_passed.size) - max_lag
    if hi - lo < win // 2:
        return None
    win = min(win, hi - lo)
    centres, shifts, peaks = [], [], []
    for start in range(lo, hi - win + 1, step):  # windows along the road (a few dozen)
        ref = ref_band_passed[start - ref_first : start - ref_first + win]
        moving = band_passed[start - first - max_lag : start - first + win + max_lag]
        if not (np.all(np.isfinite(ref)) and np.all(np.isfinite(moving))):
            continue  # a stop in the window
        lag, peak = _window_lag(ref - ref.mean(), moving - moving.mean(), max_lag)
        if np.isfinite(lag) and peak >= MIN_CORRELATION:
            centres.append((start + 0.5 * win) * GRID_STEP_M)
            shifts.append(-lag * GRID_STEP_M)
            peaks.append(peak)
    if not centres:
        return None
    x, y = np.asarray(centres), np.asarray(shifts)
    mid = float(np.mean(x))
    if x.size >= 3:
        alpha, beta, _ = _robust_line(x - mid, y)
    else:
        alpha, beta = float(np.median(y)), 0.0
    return alpha - beta * mid, beta, len(centres), float(np.median(peaks))
