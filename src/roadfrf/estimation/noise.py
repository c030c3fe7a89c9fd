"""What a drive says of its own noise and of its road's spectrum.

Estimates taken from the data themselves (empirical Bayes), for the kernel
(:mod:`roadfrf.estimation.kernel`) and the streaming filter's statistics:

- :func:`noise_from_data`: each channel's noise from what no road can
  explain (two or more channels);
- :func:`single_channel_noise`: one channel's noise from Whittle's fit of
  its periodogram to noise plus a power-law road through the car;
- :func:`road_psd_from_data`: the road's spectrum ``S = E |R1|^2`` per bin,
  smoothed in frequency by inverse-variance weights;
- :func:`resolved_road_psd`: the same over +-4 % of each bin's own
  frequency, and where the data cannot resolve it, the power law fitted
  where they do, capped at what they could have missed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..threads import one_blas_thread
from .nonnegative import nonnegative_lstsq_2
from .whittle import fit_whittle

__all__ = [
    "SNR_MIN_BINS",
    "SNR_SIGNIFICANCE",
    "SMOOTH_FRACTION",
    "SHORTEST_ROAD_CYCLES_M",
    "RESOLVED_MIN_BINS",
    "road_psd_from_data",
    "resolved_road_psd",
    "noise_from_data",
    "single_channel_noise",
    "single_channel_noises",
    "whittle_problem",
    "WhittleProblem",
]

#: Bins averaged at least by the road-spectrum smoother, and the
#: significance (in standard deviations of the averaged noise power) a local
#: signal-to-noise ratio needs to count.
SNR_MIN_BINS = 16
SNR_SIGNIFICANCE = 4.0
#: Width of the road-spectrum smoothing window as a fraction of the frequency.
SMOOTH_FRACTION = 0.08
#: Highest spatial frequencies (cycles/m) a road's roughness may stop at, for
#: the single-channel noise fit: waves down to 2 m, 1 m, 0.7 m, 0.35 m, or none.
SHORTEST_ROAD_CYCLES_M = (0.5, 1.0, 1.4142, 2.83, np.inf)


#: Bins :func:`resolved_road_psd` averages at least: few, so that the
#: longest waves' spectrum is not averaged across a factor of frequency.
RESOLVED_MIN_BINS = 4


def _window_sum(
    values: np.ndarray, fraction: float, min_bins: int, first_bin: int = 0
) -> np.ndarray:
    """Sum over ``max(min_bins, fraction * (first_bin + k))`` bins around bin ``k``.

    ``first_bin`` is the index on the FFT's grid of the first value, so that
    the window is a fraction of each bin's own frequency; 0 takes the
    array's index for it. By cumulative sums.
    """
    n = values.shape[-1]
    k = np.arange(n)
    half = np.maximum(min_bins // 2, np.round(0.5 * fraction * (k + first_bin))).astype(int)
    lo = np.clip(k - half, 0, n)
    hi = np.clip(k + half + 1, 0, n)
    c = np.concatenate([[0.0], np.cumsum(values)])
    return c[hi] - c[lo]


def road_psd_from_data(
    z: np.ndarray, g: np.ndarray, n_samples: float, n_iter: int = 2
) -> np.ndarray:
    """The road's spectrum ``S = E |R1|^2`` per bin, estimated from the drive.

    Each bin gives the unbiased ``s_k = |z_k|^2 - n / g_k`` with variance
    about ``(S + n / g_k)^2``; ``S`` is smooth in frequency (a road's PSD is a
    power law), so it is the inverse-variance weighted mean of ``s`` over a
    window of about 8 % of the frequency, the weights ``1 / (S + n/g)^2``
    refined from a first pass that assumes noise dominates. Bins where the
    FRF is tiny get no say. Estimates below ``SNR_SIGNIFICANCE`` times the
    spread the mean would have without any road are set to zero.

    Parameters
    ----------
    z : ndarray, shape (nf,), complex
        Weighted least-squares estimate (:func:`weighted_least_squares`).
    g : ndarray, shape (nf,)
        ``h^H h`` on the same bins, all > 0.
    n_samples : float
        Whitened noise power per bin (the recorded samples, or ``sum w^2``
        for a tapered record).
    n_iter : int
        Refinements of the weights.

    Returns
    -------
    ndarray, shape (nf,)
        ``S`` per bin, >= 0.
    """
    return _smoothed_psd(z, g, n_samples, n_iter, SNR_MIN_BINS, 0)


def _weighted_sums(s, noise, S, min_bins, first_bin):
    """Window sums of ``w``, ``w s`` and ``w^2 noise^2`` with ``w = 1 / (S + noise)^2``.

    The weighted mean is the second over the first; the square root of the
    third over the first is its spread if there were no road (variance
    ``noise^2`` per bin).
    """
    w = 1.0 / (S + noise) ** 2
    return (
        _window_sum(w, SMOOTH_FRACTION, min_bins, first_bin),
        _window_sum(w * s, SMOOTH_FRACTION, min_bins, first_bin),
        _window_sum(w**2 * noise**2, SMOOTH_FRACTION, min_bins, first_bin),
    )


def _smoothed_psd(z, g, n_samples, n_iter, min_bins, first_bin):
    """:func:`road_psd_from_data`'s iteration, with its window's least bins and first bin."""
    # A bin where the car barely responds (g -> 0) has a noise so large that its
    # weight underflows to 0; a window of such bins holds no information, and its
    # road spectrum is 0, not a 0/0 that numpy would warn of.
    with np.errstate(divide="ignore", over="ignore", under="ignore", invalid="ignore"):
        noise = n_samples / g
        s = np.abs(z) ** 2 - noise
        S = np.zeros_like(s)
        for _ in range(n_iter + 1):  # iterations of the weights, not bins
            sw, sum_ws, sum_null2 = _weighted_sums(s, noise, S, min_bins, first_bin)
            mean = sum_ws / sw
            null_std = np.sqrt(sum_null2) / sw
            S = np.where((sw > 0) & (mean > SNR_SIGNIFICANCE * null_std), mean, 0.0)
    return S


def resolved_road_psd(
    z: np.ndarray, g: np.ndarray, n_samples: float, freq_hz: np.ndarray, n_iter: int = 2
) -> np.ndarray:
    """The road's spectrum per bin at each frequency's own resolution, none of it set to zero.

    As :func:`road_psd_from_data`, with two differences that matter at the
    longest waves of a record cut from a drive:

    - The window is ``+-SMOOTH_FRACTION / 2`` of each bin's own frequency
      ``f_k`` (at least :data:`RESOLVED_MIN_BINS` bins), not of its place in
      the array: at the longest waves a window of 16 bins spans a factor of
      two or three in frequency, and its inverse-variance weights, largest
      where the road is weakest, pull the spectrum at the band's long end
      down to a fraction of its value.
    - A bin whose mean ``S_k`` is not significant is not given ``S = 0``
      (which would set the estimate there to zero, the whole road's power
      lost): the data only bound it. It takes the power law
      ``S_pl(f) = A f^b`` fitted in log-log to the resolved bins (each
      weighted by ``1 / f``, the same weight per octave), capped at what the
      data could have missed:

      .. math::

          S_k = \\min\\big(S_{pl}(f_k),\\ \\max(\\bar s_k, 0)
                + \\text{SNR\\_SIGNIFICANCE}\\,\\sigma_{0,k}\\big),

      with ``s_bar`` the weighted mean and ``sigma_0`` its spread without
      road. Too large an ``S`` costs the Wiener filter at most the noise of
      that bin; too small one costs the road's.

    Parameters
    ----------
    z : ndarray, shape (nf,), complex
        Weighted least-squares estimate on consecutive bins of one FFT grid.
    g : ndarray, shape (nf,)
        ``h^H h`` on the same bins, all > 0.
    n_samples : float
        Whitened noise power per bin.
    freq_hz : ndarray, shape (nf,)
        The bins' frequencies (Hz), evenly spaced.
    n_iter : int
        Refinements of the weights.

    Returns
    -------
    ndarray, shape (nf,)
        ``S`` per bin, >= 0.
    """
    f = np.asarray(freq_hz, dtype=float)
    if f.size < 2:
        return road_psd_from_data(z, g, n_samples, n_iter)
    first_bin = int(round(f[0] / (f[1] - f[0])))
    S = _smoothed_psd(z, g, n_samples, n_iter, RESOLVED_MIN_BINS, first_bin)
    resolved = S > 0
    if np.count_nonzero(resolved) < 4:
        return S
    sqrt_w = 1.0 / np.sqrt(f[resolved])
    A = np.column_stack([np.ones(sqrt_w.size), np.log(f[resolved])]) * sqrt_w[:, None]
    coef = np.linalg.lstsq(A, np.log(S[resolved]) * sqrt_w, rcond=None)[0]
    power_law = np.exp(coef[0] + coef[1] * np.log(f))
    # The bound the data set, with the weights of the final spectrum.
    noise = n_samples / g
    sw, sum_ws, sum_null2 = _weighted_sums(
        np.abs(z) ** 2 - noise, noise, S, RESOLVED_MIN_BINS, first_bin
    )
    cap = (np.maximum(sum_ws, 0.0) + SNR_SIGNIFICANCE * np.sqrt(sum_null2)) / sw
    return np.where(resolved, S, np.minimum(power_law, cap))


def noise_from_data(
    Y: np.ndarray,
    H1: np.ndarray,
    n_samples: float,
    *,
    floor_spectrum: np.ndarray | None = None,
    n_iter: int = 8,
) -> np.ndarray:
    """Noise standard deviation of each channel (m/s^2) from the drive itself.

    Two or more channels: at each bin the road explains only the direction
    of ``h``; the rest is noise. Two channels: Whittle's likelihood of the
    one combination without road (:func:`_two_channel_noise`). Three or
    more: per channel and bin
    ``|Y_c - Hyr1_c z|^2 / (n (1 - |h_c|^2 / g))`` estimates ``sigma_c^2``;
    it is exponentially distributed, so the median over bins divided by
    ``ln 2`` is a robust mean. Iterated because the weights use ``sigma``.
    One channel: the white floor of its spectrum, ``median |Y|^2 / (n ln 2)``
    over ``floor_spectrum`` (the bins above ``fs / 4``).

    Parameters
    ----------
    Y, H1 : ndarray, shape (q, nf)
        Measured spectra (unnormalised rfft) and ``Hyr1`` on the same bins.
    n_samples : float
        Recorded samples behind the FFT (without the zero padding).
    floor_spectrum : ndarray, shape (q, n_high), optional
        Spectra of the bins that hold noise only; required for one channel.
    n_iter : int
        Refinements of the weights.

    Returns
    -------
    ndarray, shape (q,)
        ``sigma_c`` (m/s^2).
    """
    q = Y.shape[0]
    if floor_spectrum is not None:
        var = np.median(np.abs(floor_spectrum) ** 2, axis=1) / (n_samples * np.log(2))
    elif q == 1:
        raise InputError("One channel needs the high-frequency spectrum to estimate its noise.")
    else:
        var = np.median(np.abs(Y) ** 2, axis=1) / (n_samples * np.log(2))
    if q == 1:
        return np.sqrt(var)
    usable = np.any(H1 != 0, axis=0)
    Yu, Hu = Y[:, usable], H1[:, usable]
    if q == 2:
        return _two_channel_noise(Yu, Hu, n_samples, var)
    for _ in range(n_iter):  # iterations of the weights, not bins
        sigma = np.sqrt(var)[:, None]
        h = Hu / sigma
        y = Yu / sigma
        h2 = np.abs(h) ** 2  # |h_c|^2, once for g and the leverage
        g = np.sum(h2, axis=0)
        z = np.sum(np.conj(h) * y, axis=0) / g
        lev = h2 / g
        e2 = np.abs(Yu - Hu * z) ** 2 / (n_samples * np.clip(1 - lev, 1e-3, None))
        var = np.median(e2, axis=1) / np.log(2)
    return np.sqrt(var)  # zero only for a dead channel, which estimate() refuses


#: Groups of bins (by how the two channels share the road-free combination) the
#: two-channel noise is fitted to.
TWO_CHANNEL_GROUPS = 16


def _two_channel_noise(
    Y: np.ndarray, H1: np.ndarray, n_samples: float, start: np.ndarray
) -> np.ndarray:
    """Two channels' noise from the one combination with no road in it.

    ``r_k = (H_2 Y_1 - H_1 Y_2) / |H|`` holds no road (``Y = H R + N``), and
    ``E |r_k|^2 = n (a_k sigma_1^2 + (1 - a_k) sigma_2^2)`` with
    ``a_k = |H_2|^2 / |H|^2``; as ``a_k`` changes over the bins both
    variances follow; fitted robustly to the medians of bins grouped by
    ``a_k`` (:data:`TWO_CHANNEL_GROUPS` groups), each median over ``ln 2`` the
    group's mean power.
    With two channels there is only this one direction per bin, and the
    per-channel medians of :func:`noise_from_data` mix it up between the
    channels (measured: 0.6 and 3.3 times the truth on a heavy car at 400 Hz).
    """
    norm2 = np.sum(np.abs(H1) ** 2, axis=0)
    keep = norm2 > 0
    r2 = np.abs(H1[1, keep] * Y[0, keep] - H1[0, keep] * Y[1, keep]) ** 2 / norm2[keep]
    a = np.abs(H1[1, keep]) ** 2 / norm2[keep]
    # Robust: bins grouped by a_k; each group's median / ln 2 is its mean power (the
    # powers are exponential), so a resonance the model misses cannot pull the fit.
    order = np.argsort(a)
    groups = np.array_split(order, min(TWO_CHANNEL_GROUPS, max(1, a.size // 8)))
    power = np.array([np.median(r2[g]) / (n_samples * np.log(2)) for g in groups])
    share = np.array([np.mean(a[g]) for g in groups])
    design = np.column_stack([share, 1.0 - share]) / power[:, None]  # relative residuals
    variances, _ = nonnegative_lstsq_2(design, np.ones(power.size))
    if np.any(variances <= 0):  # a channel's share never changes: keep the medians
        return np.sqrt(start)
    return np.sqrt(variances)


def single_channel_noise(
    Y: np.ndarray,
    H1: np.ndarray,
    freq_hz: np.ndarray,
    n_samples: float,
    fs_hz: float,
    speed_m_s: float,
) -> float:
    """Noise of one channel (m/s^2) when no other channel shows what the road explains.

    The periodogram is fitted by Whittle's likelihood with the model
    ``E |Y_k|^2 / n = sigma^2 + |Hyr1_k|^2 P_k``, the road's power per sample
    ``P_k = f_s G_d(f_k / |v|) / (2 |v|)`` following an ISO 8608-like power
    law ``G_d(n) = C (n / n_0)^-w`` (``n_0 = 0.1`` cycle/m): minimise
    ``sum_k log lambda_k + |Y_k|^2 / (n lambda_k)`` over ``sigma^2``, ``C``,
    ``w`` in [1, 4] and a cut ``G_d = 0`` above a highest spatial frequency
    (from :data:`SHORTEST_ROAD_CYCLES_M`), each cut from ``w = 2`` and ``w = 3``,
    all by Newton's method at once (:func:`roadfrf.estimation.whittle.fit_whittle`)
    on one BLAS thread, the fit of least ``l`` kept. Where the car responds
    strongly the road dominates, and ``sigma`` is decided where it does not,
    whatever the sampling rate:
    nothing assumes a band that holds noise only.

    Parameters
    ----------
    Y : ndarray, shape (nf,)
        Spectrum of the channel on the bins used (unnormalised rfft).
    H1 : ndarray, shape (nf,)
        ``Hyr1`` of the channel on the same bins.
    freq_hz : ndarray, shape (nf,)
        The bins (Hz), all > 0.
    n_samples : float
        White-noise power per bin per unit variance (``sum w^2`` of the taper).
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : float
        Signed speed (m/s).

    Returns
    -------
    float
        ``sigma`` (m/s^2).
    """
    return float(
        single_channel_noises([whittle_problem(Y, H1, freq_hz, n_samples, fs_hz, speed_m_s)])[0]
    )


@dataclass(frozen=True)
class WhittleProblem:
    """One channel's noise fit of :func:`single_channel_noise`, its candidate fits not yet run.

    Attributes
    ----------
    shapes : ndarray, shape (k, nf)
        Each candidate's road power at ``C = 1, w = 2``, zero above its cut.
    log_n : ndarray, shape (nf,)
        ``log(n / n_0)`` of the bins.
    periodogram : ndarray, shape (nf,)
        ``|Y|^2 / n``.
    starts : ndarray, shape (k, 3)
        Each candidate's start ``(log sigma^2, log C, w)``.
    """

    shapes: np.ndarray
    log_n: np.ndarray
    periodogram: np.ndarray
    starts: np.ndarray


def whittle_problem(
    Y: np.ndarray,
    H1: np.ndarray,
    freq_hz: np.ndarray,
    n_samples: float,
    fs_hz: float,
    speed_m_s: float,
) -> WhittleProblem:
    """The candidate fits of :func:`single_channel_noise` (same parameters), to be run.

    One candidate per cut of :data:`SHORTEST_ROAD_CYCLES_M` with bins
    between it and the lower cuts, each from ``w = 2`` and ``w = 3``.

    Parameters
    ----------
    Y : ndarray, shape (nf,)
        Spectrum of the channel on the bins used (unnormalised rfft).
    H1 : ndarray, shape (nf,)
        ``Hyr1`` of the channel on the same bins.
    freq_hz : ndarray, shape (nf,)
        The bins (Hz), all > 0.
    n_samples : float
        White-noise power per bin per unit variance.
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : float
        Signed speed (m/s).

    Returns
    -------
    WhittleProblem
        The candidates, for :func:`single_channel_noises`.
    """
    periodogram = np.abs(Y) ** 2 / n_samples
    v = abs(speed_m_s)
    n_cycles = freq_hz / v
    base = np.abs(H1) ** 2 * fs_hz / (2 * v) * (n_cycles / 0.1) ** -2.0  # w = 2, C = 1
    floor0 = np.log(max(np.quantile(periodogram, 0.1), 1e-300))
    # A road's roughness may end at some shortest wave (a generated road at
    # its series' last term, a smooth surface): the cut is chosen with the rest.
    shapes, starts, counts = [], [], set()
    for cutoff in SHORTEST_ROAD_CYCLES_M:
        below = n_cycles <= cutoff
        if np.count_nonzero(below) in counts:  # no bin between this cut and a lower one
            continue
        counts.add(np.count_nonzero(below))
        shape = np.where(below, base, 0.0)
        road = float(np.median(periodogram[shape > 0] / shape[shape > 0])) if np.any(shape) else 1.0
        for w0 in (2.0, 3.0):
            shapes.append(shape)
            starts.append((floor0, np.log(road), w0))
    return WhittleProblem(
        np.array(shapes), np.log(n_cycles / 0.1), periodogram, np.array(starts, dtype=float)
    )


def single_channel_noises(problems: list[WhittleProblem]) -> np.ndarray:
    """``sigma`` (m/s^2) of each problem: all their candidates fitted at once.

    Problems with the same bins count are stacked into one
    :func:`roadfrf.estimation.whittle.fit_whittle` (each candidate converges
    on its own, so a problem's result does not depend on its company), and
    each problem keeps its candidate of least likelihood.

    Parameters
    ----------
    problems : list of WhittleProblem
        From :func:`whittle_problem`.

    Returns
    -------
    ndarray, shape (len(problems),)
        Each problem's ``sigma``.
    """
    sigma = np.empty(len(problems))
    sizes = np.array([p.periodogram.size for p in problems])
    for size in np.unique(sizes):  # loop over bin counts (one for windows of one length)
        group = np.flatnonzero(sizes == size)
        chosen = [problems[i] for i in group]
        counts = [p.starts.shape[0] for p in chosen]
        with one_blas_thread():  # 3 x 3 solves: BLAS threads would only wait for each other
            x, value = fit_whittle(
                np.concatenate([p.shapes for p in chosen]),
                np.concatenate([np.broadcast_to(p.log_n, p.shapes.shape) for p in chosen]),
                np.concatenate([np.broadcast_to(p.periodogram, p.shapes.shape) for p in chosen]),
                np.concatenate([p.starts for p in chosen]),
            )
        edges = np.cumsum([0, *counts])
        for i, lo, hi in zip(group, edges[:-1], edges[1:], strict=True):
            sigma[i] = np.exp(0.5 * x[lo + np.argmin(value[lo:hi]), 0])
    return sigma
