"""The per-frequency inversion every road estimate is built on (method.md section 6).

At each frequency the drive gives ``Y(w) = Hyr1(w, v) R1(w) + N(w)`` (Eq. 16):
``q`` measured spectra, one unknown. With the channels whitened by their
noise, ``y_c = Y_c / sigma_c`` and ``h_c = Hyr1_c / sigma_c``, every
regulariser here is a filter on the weighted least-squares estimate

.. math::

    z(w) = \\frac{h^H y}{g}, \\quad g = h^H h, \\qquad
    \\hat R_1(w) = \\frac{g}{g + \\lambda(w)}\\, z(w),

``lambda = 0`` being the weighted pseudo-inverse of Eq. 16-17. White noise
of variance ``sigma^2`` gives every bin of the unnormalised FFT of ``n``
recorded samples (zero padding adds none) the power ``n sigma^2``, written
``n_samples`` below after whitening.

- ``"wiener"`` (default): ``lambda(w) = n_samples / S(w)`` with ``S`` the
  road's spectrum estimated from the data themselves (empirical Bayes):
  ``E |z|^2 = S + n_samples / g``, so ``S`` is the smoothed
  ``|z|^2 - n_samples / g``. It is the Tikhonov filter with the
  frequency-dependent parameter that minimises the expected error.
- ``"tikhonov"``: one ``lambda`` for all frequencies chosen by generalised
  cross validation (GCV) or by the discrepancy principle.
- ``"tsvd"``: per frequency the single singular value ``sqrt(g)`` of ``h``
  is kept or dropped (filter factor 1 or 0), the threshold chosen likewise.

The ``"two-track"`` form inverts Eq. 11 instead (both contacts unknown, no
time-shift constraint), Tikhonov-regularised.

The noise ``sigma_c`` of each channel is estimated from the drive itself:
with two or more channels from what no road can explain (the part of ``y``
orthogonal to ``h`` at every frequency, a robust median over frequencies),
with one channel from the white floor of its spectrum above ``fs / 4``.

This module is the one kernel: the offline estimate
(:mod:`roadfrf.offline`), the windowed forms (:mod:`roadfrf.estimation.windows`), the
streaming filter design (:mod:`roadfrf.estimation.online`) and the benchmarks' bound
(:mod:`roadfrf.assessment.accuracy`) all call it. Options are checked at the boundary
(:func:`roadfrf.estimate`); the functions here assume valid ones.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.fft

from ..errors import InputError
from ..model.frf import FRF, time_shift_frf
from .ends import detrend, edge_taper, moving_ends, statistics_window
from .noise import noise_from_data, resolved_road_psd, road_psd_from_data, single_channel_noise

__all__ = [
    "BAND_EDGE_TOLERANCE",
    "EVALUATION_BAND_M",
    "LONG_WAVE_FACTOR",
    "NOISE_BAND_HZ",
    "REGULARIZATIONS",
    "PARAMETER_CHOICES",
    "FORMS",
    "Inversion",
    "pad_length",
    "bands",
    "weighted_least_squares",
    "wiener_gain",
    "wiener_filter",
    "invert_track",
    "invert_two_track",
    "narrowed_band_m",
    "block_noise",
    "block_road_spectrum",
    "invert_block",
]

Regularization = Literal["wiener", "tikhonov", "tsvd"]
ParameterChoice = Literal["gcv", "discrepancy"]
Form = Literal["track", "two-track"]
REGULARIZATIONS: tuple[Regularization, ...] = ("wiener", "tikhonov", "tsvd")
PARAMETER_CHOICES: tuple[ParameterChoice, ...] = ("gcv", "discrepancy")
FORMS: tuple[Form, ...] = ("track", "two-track")

#: Band of road waves in which estimates are made and judged (m): 0.7 m to
#: 50 m wavelength (method.md section 6).
EVALUATION_BAND_M = (0.7, 50.0)
#: Highest frequency used to estimate the sensor noise (Hz).
NOISE_BAND_HZ = 60.0
#: Most bins the noise estimate looks at: a regular subset keeps its
#: medians exact to a fraction of a percent at a fixed cost.
NOISE_MAX_BINS = 32768
#: Relative slack at a band's edges: a bin on an edge is inside whatever the
#: rounding of ``fs`` (a rate from time stamps, 199.99999999999997 Hz for 200,
#: moved the 50 m bin out, and 3 % of a record's band energy with it).
BAND_EDGE_TOLERANCE = 1e-9
#: Fraction of Nyquist a record is used to, where anti-alias filters start.
USABLE_NYQUIST_FRACTION = 0.4
#: Points of the log grid the regularisation parameter is chosen on.
PARAMETER_GRID = 200
#: How far past the band's longest wave a record cut from a drive is
#: inverted (where the FRF is trusted). Its FFT sees the record's ends as a
#: step, through which waves longer than the band leak into the band's
#: longest bins; inverted there at the band's FRF (about ``(f_in /
#: f_out)^2`` too strong at the body), they become error. Estimated
#: themselves, they leak as the truth does. On ISO 8608 roads with waves to
#: 90 m (class B, 15 m/s, ``benchmarks/bench_cut.py``) the error against the
#: Wiener bound went 1.91 -> 1.13; with :func:`roadfrf.estimation.noise.resolved_road_psd`
#: roads that stop at 45 m lose nothing. A record at rest at both ends has no
#: step and is inverted in the band alone.
LONG_WAVE_FACTOR = 2.0


@dataclass(frozen=True, eq=False)
class Inversion:
    """Spectrum of the estimated rear track on the inverted bins, and how it was obtained.

    Attributes
    ----------
    R1 : ndarray, shape (nf,), complex
        Rear-track spectrum (m, unnormalised rfft units).
    freq_hz : ndarray, shape (nf,)
        Frequencies of the bins (Hz).
    noise_std_m_s2 : ndarray, shape (q,)
        Noise standard deviation of each channel (m/s^2).
    parameter : float or None
        The single regularisation parameter (Tikhonov ``lambda``, TSVD
        threshold on ``g``); ``None`` for the Wiener filter.
    road_psd : ndarray, shape (nf,), or None
        The road spectrum ``S = E |R1|^2`` the Wiener filter used.
    band_m : (float, float) or None
        The band of waves inverted (m), narrowed to what the record resolves.
    tapered_ends : (bool, bool)
        Whether the block was tapered at its start and at its end, where the
        car was moving (:func:`roadfrf.estimation.ends.edge_taper`).
    information : ndarray, shape (nf,), or None
        ``g = h^H h`` per bin, the whitened FRF's information the track
        form used (:func:`weighted_least_squares`); ``None`` for two tracks.
    """

    R1: np.ndarray
    freq_hz: np.ndarray
    noise_std_m_s2: np.ndarray
    parameter: float | None
    road_psd: np.ndarray | None
    band_m: tuple[float, float] | None = None
    tapered_ends: tuple[bool, bool] = (False, False)
    information: np.ndarray | None = None


def pad_length(n_samples: int, fs_hz: float) -> int:
    """FFT length: the record plus at least 10 s (or 25 %) of zeros, fast for scipy.

    Parameters
    ----------
    n_samples : int
        Recorded samples.
    fs_hz : float
        Sampling rate (Hz).

    Returns
    -------
    int
        ``next_fast_len(n + max(10 fs, n / 4))``.
    """
    return scipy.fft.next_fast_len(n_samples + max(int(10 * fs_hz), n_samples // 4), real=True)


def bands(
    freq_hz: np.ndarray,
    frf: FRF,
    speed_m_s: float,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
) -> tuple[np.ndarray, np.ndarray]:
    """Bins the FRF is trusted on (noise estimate), and those also in the road's band (inversion).

    Parameters
    ----------
    freq_hz : ndarray
        Bin frequencies (Hz).
    frf : FRF
        Its ``band_hz`` is the trusted band, cut at :data:`NOISE_BAND_HZ`.
    speed_m_s : float
        Signed speed (m/s): waves of ``lambda`` m lie at ``|v| / lambda`` Hz.
    band_m : (float, float) or None
        Shortest and longest road wave (m); ``None``: no such limit.

    Returns
    -------
    trusted, inband : ndarray of bool
        ``0 < f``, ``band_hz[0] <= f <= min(band_hz[1], NOISE_BAND_HZ)``;
        and within ``|v| / band_m[1] <= f <= |v| / band_m[0]`` as well
        (to :data:`BAND_EDGE_TOLERANCE`).
    """
    f = freq_hz
    trusted = (f > 0) & (f >= frf.band_hz[0]) & (f <= min(frf.band_hz[1], NOISE_BAND_HZ))
    inband = trusted.copy()
    if band_m is not None:
        v = abs(speed_m_s)
        slack = 1.0 + BAND_EDGE_TOLERANCE
        inband &= (f * slack >= v / band_m[1]) & (f <= slack * v / band_m[0])
    return trusted, inband


def _thin(indices: np.ndarray, most: int = NOISE_MAX_BINS) -> np.ndarray:
    """Every k-th index, so that at most ``most`` remain."""
    step = max(1, int(np.ceil(indices.size / most)))
    return indices[::step]


def weighted_least_squares(
    Y: np.ndarray, H1: np.ndarray, noise_std_m_s2: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Whitened channels and their least-squares combination per bin.

    ``h_c = Hyr1_c / sigma_c``, ``y_c = Y_c / sigma_c``, ``g = sum_c |h_c|^2``
    and ``z = h^H y / g`` (zero where ``g = 0``).

    Parameters
    ----------
    Y, H1 : ndarray, shape (q, nf)
        Measured spectra and ``Hyr1`` on the same bins.
    noise_std_m_s2 : ndarray, shape (q,)
        Noise of each channel (m/s^2); zeros are taken as the smallest float.

    Returns
    -------
    z : ndarray, shape (nf,), complex
        Weighted least-squares estimate of ``R1``.
    g : ndarray, shape (nf,)
        ``h^H h``, the information per bin.
    yperp2 : ndarray, shape (nf,)
        ``|y|^2 - g |z|^2``: whitened power no road can explain.
    """
    sigma = np.where(noise_std_m_s2 > 0, noise_std_m_s2, np.finfo(float).tiny)
    h = H1 / sigma[:, None]
    y = Y / sigma[:, None]
    g = np.sum(np.abs(h) ** 2, axis=0)
    active = g > 0
    z = np.zeros(Y.shape[1], dtype=complex)
    z[active] = np.sum(np.conj(h[:, active]) * y[:, active], axis=0) / g[active]
    yperp2 = np.clip(np.sum(np.abs(y) ** 2, axis=0) - g * np.abs(z) ** 2, 0.0, None)
    return z, g, yperp2


def wiener_gain(g: np.ndarray, power_per_sample: np.ndarray) -> np.ndarray:
    """``P / (1 + P g)``: the Wiener gain on ``h^H y`` for a road power ``P`` per sample.

    With ``P = S / n`` (``S = E |R1|^2`` of an ``n``-sample record) this is
    ``S / (S + n / g) / g``, so ``R1 = gain h^H y = S / (S + n / g) z``.

    Parameters
    ----------
    g : ndarray
        ``h^H h`` per bin (whitened).
    power_per_sample : ndarray
        ``P`` per bin: the DTFT of the road's autocovariance (m^2 per sample).

    Returns
    -------
    ndarray
        The gain per bin.
    """
    return power_per_sample / (1.0 + power_per_sample * g)


def wiener_filter(
    z: np.ndarray, g: np.ndarray, road_psd: np.ndarray, n_samples: float
) -> np.ndarray:
    """``R1 = S / (S + n / g) z``: the Wiener estimate for known spectra.

    Parameters
    ----------
    z : ndarray, shape (nf,), complex
        Weighted least-squares estimate.
    g : ndarray, shape (nf,)
        ``h^H h``; bins with ``g = 0`` give zero.
    road_psd : ndarray, shape (nf,)
        ``S = E |R1|^2`` per bin (unnormalised rfft units).
    n_samples : float
        Whitened noise power per bin.

    Returns
    -------
    ndarray, shape (nf,), complex
        The estimate of ``R1`` per bin.
    """
    return road_psd / (road_psd + n_samples / np.where(g > 0, g, np.inf)) * z


def _parameter_grid(g: np.ndarray, points: int) -> np.ndarray:
    """Log grid of regularisation parameters spanning the information ``g``."""
    return np.geomspace(max(g.max() * 1e-14, 1e-300), g.max() * 10, points)


def _filter_factors(g: np.ndarray, grid: np.ndarray, regularization: Regularization) -> np.ndarray:
    """``f = g / (g + lambda)`` (Tikhonov) or ``[g >= lambda]`` (TSVD), shape (grid, nf)."""
    if regularization == "tikhonov":
        return g[None, :] / (g[None, :] + grid[:, None])
    return (g[None, :] >= grid[:, None]).astype(float)


def _choose_parameter(
    yperp2: np.ndarray,
    z: np.ndarray,
    g: np.ndarray,
    n_data: int,
    n_samples: float,
    regularization: Regularization,
    parameter_choice: ParameterChoice,
) -> float:
    """Tikhonov ``lambda`` or TSVD threshold by GCV or the discrepancy principle.

    Whitened residual over all bins:
    ``RSS(lambda) = sum |y_perp|^2 + sum (1 - f)^2 g |z|^2``.
    GCV minimises ``RSS / (n_data - sum f)^2``; the discrepancy principle
    takes the largest ``lambda`` whose ``RSS <= n_data n_samples`` (the
    whitened noise power).
    """
    gz2 = g * np.abs(z) ** 2
    base = np.sum(yperp2)
    if parameter_choice == "gcv":
        grid = _parameter_grid(g, PARAMETER_GRID)
        f = _filter_factors(g, grid, regularization)
        rss = base + np.sum((1 - f) ** 2 * gz2, axis=1)
        dof = n_data - f.sum(axis=1)
        return float(grid[np.nanargmin(rss / np.where(dof > 0, dof, np.nan) ** 2)])
    grid = _parameter_grid(g, 2 * PARAMETER_GRID)
    f = _filter_factors(g, grid, regularization)
    rss = base + np.sum((1 - f) ** 2 * gz2, axis=1)
    below = rss <= n_data * n_samples
    return float(grid[np.nonzero(below)[0][-1]] if below.any() else grid[0])


def invert_track(
    Y: np.ndarray,
    H1: np.ndarray,
    freq_hz: np.ndarray,
    n_samples: float,
    noise_std_m_s2: np.ndarray,
    *,
    regularization: Regularization = "wiener",
    parameter_choice: ParameterChoice = "gcv",
    road_psd: np.ndarray | None = None,
) -> Inversion:
    """Regularised inversion of Eq. 16 at every bin (see the module docstring).

    Parameters
    ----------
    Y : ndarray, shape (q, nf)
        Measured spectra (unnormalised rfft of the zero-padded record).
    H1 : ndarray, shape (q, nf)
        ``Hyr1(w, v)``; bins where it is all zero give ``R1 = 0``.
    freq_hz : ndarray, shape (nf,)
        Bin frequencies (Hz), kept in the result.
    n_samples : float
        Recorded samples behind the FFT.
    noise_std_m_s2 : ndarray, shape (q,)
        Noise of each channel (m/s^2), e.g. from :func:`noise_from_data`.
    regularization : {"wiener", "tikhonov", "tsvd"}
        The filter on the weighted least-squares estimate.
    parameter_choice : {"gcv", "discrepancy"}
        How Tikhonov's and TSVD's single parameter is chosen; the Wiener
        filter has none.
    road_psd : ndarray, shape (nf,), optional
        The Wiener filter's ``S = E |R1|^2`` per bin; estimated from ``Y``
        by :func:`road_psd_from_data` when omitted.

    Returns
    -------
    Inversion
        ``R1`` on the given bins, the noise used and the parameter chosen.
    """
    sigma = np.asarray(noise_std_m_s2, dtype=float)
    z, g, yperp2 = weighted_least_squares(Y, H1, sigma)
    active = g > 0
    R1 = np.zeros_like(z)
    parameter = None
    psd = None
    if regularization == "wiener":
        if road_psd is None:
            psd = np.zeros_like(g)
            psd[active] = road_psd_from_data(z[active], g[active], n_samples)
        else:
            psd = np.asarray(road_psd, dtype=float)
        R1[active] = wiener_filter(z[active], g[active], psd[active], n_samples)
    else:
        n_data = Y.shape[0] * int(active.sum())
        ga, za = g[active], z[active]
        parameter = _choose_parameter(
            yperp2[active], za, ga, n_data, n_samples, regularization, parameter_choice
        )
        R1[active] = _filter_factors(ga, np.array([parameter]), regularization)[0] * za
    sigma = np.where(sigma > 0, sigma, np.finfo(float).tiny)
    return Inversion(R1, freq_hz, sigma, parameter, psd, information=g)


def invert_two_track(
    Y: np.ndarray,
    Hyr: np.ndarray,
    noise_std_m_s2: np.ndarray,
    n_samples: float,
    *,
    parameter_choice: ParameterChoice = "gcv",
) -> tuple[np.ndarray, float]:
    """Eq. 11: both contacts free, ``R = (H^H W H + lambda I)^-1 H^H W Y``.

    Solved per bin through the SVD of the whitened ``h`` (q x 2); ``lambda``
    by GCV over all bins, or the discrepancy principle (the largest
    ``lambda`` whose whitened residual is at most the noise power
    ``q nf n_samples``).

    Parameters
    ----------
    Y : ndarray, shape (q, nf)
        Measured spectra.
    Hyr : ndarray, shape (q, 2, nf)
        FRF to the rear and the front contact.
    noise_std_m_s2 : ndarray, shape (q,)
        Noise of each channel (m/s^2).
    n_samples : float
        Recorded samples behind the FFT.
    parameter_choice : {"gcv", "discrepancy"}
        How ``lambda`` is chosen.

    Returns
    -------
    R1 : ndarray, shape (nf,), complex
        The rear-track spectrum.
    lambda : float
        The Tikhonov parameter chosen.
    """
    sigma = np.asarray(noise_std_m_s2, dtype=float)
    h = Hyr / sigma[:, None, None]  # (q, 2, nf)
    y = Y / sigma[:, None]
    Hf = np.moveaxis(h, -1, 0)  # (nf, q, 2)
    yf = y.T[:, :, None]  # (nf, q, 1)
    U, s, Vh = np.linalg.svd(Hf, full_matrices=False)  # s (nf, 2)
    beta = np.conj(np.swapaxes(U, 1, 2)) @ yf  # (nf, 2, 1)
    b2 = np.abs(beta[..., 0]) ** 2
    total = np.sum(np.abs(y) ** 2, axis=0)
    perp = np.clip(total - b2.sum(axis=1), 0.0, None)
    s2 = s**2
    grid = _parameter_grid(s2, PARAMETER_GRID)
    f = s2[None] / (s2[None] + grid[:, None, None])
    rss = perp.sum() + np.sum((1 - f) ** 2 * b2[None], axis=(1, 2))
    if parameter_choice == "gcv":
        dof = y.size - f.sum(axis=(1, 2))
        lam = grid[np.nanargmin(rss / np.where(dof > 0, dof, np.nan) ** 2)]
    else:
        below = rss <= y.size * n_samples
        lam = grid[np.nonzero(below)[0][-1]] if below.any() else grid[0]
    coef = (s / (s2 + lam))[..., None] * beta  # (nf, 2, 1)
    R = np.conj(np.swapaxes(Vh, 1, 2)) @ coef  # (nf, 2, 1)
    return R[:, 0, 0], float(lam)


@dataclass(frozen=True, eq=False)
class _BlockSpectra:
    """A block's spectra on the bins an inversion needs, and where they lie."""

    Y: np.ndarray  # (q, n_fft // 2 + 1): rfft of the detrended block, for the inversion
    Yw: np.ndarray  # the same, tapered (Tukey): for the noise and the road spectrum
    n_eff: float  # sum of the taper's squares: the white noise power per bin of Yw
    freq_hz: np.ndarray  # rfftfreq of the padded length
    n_samples: int
    n_fft: int
    idx: np.ndarray  # bins used: the road's band and the thinned noise bins
    inband: np.ndarray  # of idx: which are inverted
    noise: np.ndarray  # of idx: which the noise is estimated on
    Hyr: np.ndarray  # (q, 2, idx.size)
    H1: np.ndarray  # (q, idx.size)
    band_m: tuple[float, float] | None  # the band of waves inverted, narrowed to the rate
    tapered_ends: tuple[bool, bool] = (False, False)  # start, end: tapered (the car moving)
    long_waves: bool = False  # waves to LONG_WAVE_FACTOR x the band's longest, resolved spectrum


def narrowed_band_m(
    band_m: tuple[float, float] | None, speed_m_s: float, top_hz: float
) -> tuple[float, float] | None:
    """The band of waves with its short end moved to what ``top_hz`` resolves at this speed.

    Parameters
    ----------
    band_m : (float, float) or None
        Shortest and longest wave wanted (m).
    speed_m_s : float
        Signed speed (m/s).
    top_hz : float
        Highest usable frequency of the record (Hz).

    Returns
    -------
    (float, float) or None
        ``(max(shortest, |v| / top_hz), longest)``.
    """
    if band_m is None:
        return None
    return (max(band_m[0], abs(speed_m_s) / top_hz), band_m[1])


def _spectra(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: float,
    frf: FRF,
    sensors: tuple[str, ...],
    band_m: tuple[float, float] | None,
    taper_ends: bool = True,
    long_waves: bool = False,
) -> _BlockSpectra:
    """Spectra of a detrended block, plain and tapered, and the FRF on the bins used.

    With ``long_waves`` and an end where the car moves, the bins reach
    :data:`LONG_WAVE_FACTOR` times the band's longest wave (see there).
    """
    n = accel.shape[1]
    n_fft = pad_length(n, fs_hz)
    f = scipy.fft.rfftfreq(n_fft, 1.0 / fs_hz)
    padded = np.zeros((accel.shape[0], n_fft))  # the record, then zeros: the FFT copies nothing
    y = detrend(accel, out=padded[:, :n])
    ends = moving_ends(y, fs_hz) if taper_ends else (False, False)
    if any(ends):
        w = statistics_window(y, fs_hz, ends=ends)
        taper = edge_taper(y, fs_hz, ends=ends)
        Yw = scipy.fft.rfft(y * w, n=n_fft, axis=-1)
        n_eff = float(np.sum(w**2))
        tapered = ends if np.any(taper < 1) else (False, False)
        y *= taper  # the padded record tapered in place
        Y = scipy.fft.rfft(padded, axis=-1)
    else:  # at rest at both ends neither copy is tapered: one transform serves both
        Y = Yw = scipy.fft.rfft(padded, axis=-1)
        n_eff = float(n)
        tapered = (False, False)
    del y, padded  # the record's size: not kept while the spectra are used
    top = USABLE_NYQUIST_FRACTION * fs_hz
    longer = long_waves and any(ends) and band_m is not None
    factor = LONG_WAVE_FACTOR if longer else 1.0
    sp = _select(Y, Yw, n_eff, f, n, n_fft, fs_hz, speed_m_s, frf, sensors, band_m, top, factor)
    return dataclasses.replace(sp, tapered_ends=tapered, long_waves=longer)


def _select(Y, Yw, n_eff, f, n, n_fft, fs_hz, speed_m_s, frf, sensors, band_m, top, factor=1.0):
    """The bins a block's inversion and noise estimate use, below ``top`` Hz.

    The inverted bins reach ``factor`` times the band's longest wave.
    """
    band = narrowed_band_m(band_m, speed_m_s, top)
    # No bin above the trusted band's top or ``top`` is used: the masks stop there.
    m = int(np.searchsorted(f, min(frf.band_hz[1], NOISE_BAND_HZ, top), side="right"))
    inverted = band if band is None or factor == 1.0 else (band[0], band[1] * factor)
    trusted, inband = bands(f[:m], frf, speed_m_s, inverted)
    trusted &= f[:m] <= top
    inband &= f[:m] <= top
    if not np.any(inband):
        raise InputError(
            f"No frequency of the record lies both in the FRF's band {frf.band_hz[0]:g}-"
            f"{frf.band_hz[1]:g} Hz and in the road's band of waves at {speed_m_s:g} m/s "
            f"below {top:.3g} Hz, what the record resolves; check speed_m_s and the sampling rate."
        )
    noise = np.zeros(m, dtype=bool)
    noise[_thin(np.flatnonzero(trusted))] = True
    idx = np.flatnonzero(inband | noise)  # ascending, as their union
    Hyr = frf.response(f[idx], sensors)
    H1 = time_shift_frf(Hyr, f[idx], frf.wheelbase_m, speed_m_s)
    return _BlockSpectra(Y, Yw, n_eff, f, n, n_fft, idx, inband[idx], noise[idx], Hyr, H1, band)


def _noise(sp: _BlockSpectra, fs_hz: float, speed_m_s: float) -> np.ndarray:
    """The block's noise from its tapered spectrum: :func:`noise_from_data`, or Whittle's fit."""
    cols = sp.idx[sp.noise]
    if sp.Yw.shape[0] == 1:
        sigma = single_channel_noise(
            sp.Yw[0, cols], sp.H1[0, sp.noise], sp.freq_hz[cols], sp.n_eff, fs_hz, speed_m_s
        )
        return np.array([sigma])
    return noise_from_data(sp.Yw[:, cols], sp.H1[:, sp.noise], sp.n_eff)


def _road_psd(sp: _BlockSpectra, sigma: np.ndarray) -> np.ndarray:
    """The road's spectrum on a block's inverted bins, in the plain block's units.

    Taken from the tapered block: power per sample ``P = S_w / n_eff``, so
    ``S = P n`` (see the module docstring); at each bin's own resolution
    (:func:`roadfrf.estimation.noise.resolved_road_psd`) when the block's bins reach the
    long waves.
    """
    cols = sp.idx[sp.inband]
    z_w, g, _ = weighted_least_squares(sp.Yw[:, cols], sp.H1[:, sp.inband], sigma)
    road_psd = np.zeros(g.size)
    active = g > 0
    if sp.long_waves:
        f_active = sp.freq_hz[cols][active]
        road_psd[active] = resolved_road_psd(z_w[active], g[active], sp.n_eff, f_active)
    else:
        road_psd[active] = road_psd_from_data(z_w[active], g[active], sp.n_eff)
    return road_psd * (sp.n_samples / sp.n_eff)


def block_road_spectrum(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: float,
    frf: FRF,
    sensors: tuple[str, ...],
    noise_std_m_s2: np.ndarray,
    *,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
) -> tuple[np.ndarray, np.ndarray]:
    """The road's one-sided spatial PSD of a block, as the Wiener filter takes it.

    ``S = E |R1|^2`` per bin (:func:`roadfrf.estimation.noise.road_psd_from_data`) of a
    block of ``n`` samples is ``n fs S_t(f)`` with ``S_t`` the two-sided PSD
    of the rear track in time; at speed ``v`` the road's one-sided PSD in
    space is ``G_d(f / |v|) = 2 |v| S / (n fs)`` (m^2 per cycle/m).

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : float
        Signed speed of the block (m/s).
    frf : FRF
        Calibrated FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.
    noise_std_m_s2 : ndarray, shape (q,)
        Noise of each channel (m/s^2).
    band_m : (float, float) or None
        Road's band of waves (m).

    Returns
    -------
    wavenumber_cyc_m : ndarray
        Spatial frequencies of the inverted bins (cycles/m).
    psd_m2_cyc_m : ndarray
        ``G_d`` there (m^2 per cycle/m); zero where the data show no road.
    """
    sp = _spectra(accel, fs_hz, speed_m_s, frf, sensors, band_m)
    sigma = np.asarray(noise_std_m_s2, dtype=float)
    psd = _road_psd(sp, sigma) * (2.0 * abs(speed_m_s) / (sp.n_samples * fs_hz))
    return sp.freq_hz[sp.idx[sp.inband]] / abs(speed_m_s), psd


def block_noise(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: float,
    frf: FRF,
    sensors: tuple[str, ...],
    *,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
) -> np.ndarray:
    """Noise of each channel of a block (m/s^2), the first step of :func:`invert_block`.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : float
        Signed speed the FRF is combined at (m/s).
    frf : FRF
        Calibrated FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.
    band_m : (float, float) or None
        Road's band of waves (m).

    Returns
    -------
    ndarray, shape (q,)
        ``sigma_c`` (m/s^2).
    """
    return _noise(_spectra(accel, fs_hz, speed_m_s, frf, sensors, band_m), fs_hz, speed_m_s)


def invert_block(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: float,
    frf: FRF,
    sensors: tuple[str, ...],
    *,
    regularization: Regularization = "wiener",
    parameter_choice: ParameterChoice = "gcv",
    form: Form = "track",
    noise_std_m_s2: np.ndarray | None = None,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
    taper_ends: bool = True,
    long_waves: bool = False,
) -> tuple[np.ndarray, Inversion]:
    """Rear-track elevation (m) of one constant-speed block of accelerations.

    The block is zero-padded to :func:`pad_length`, its noise estimated on
    the FRF's trusted band (:func:`noise_from_data`) unless given, and its
    spectrum inverted (:func:`invert_track` or :func:`invert_two_track`) on
    the trusted band intersected with the road's band of waves at this speed.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : float
        Signed speed (m/s).
    frf : FRF
        Calibrated FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.
    regularization : {"wiener", "tikhonov", "tsvd"}
        Filter of the track form.
    parameter_choice : {"gcv", "discrepancy"}
        Choice of Tikhonov's or TSVD's parameter, and of the two-track form's.
    form : {"track", "two-track"}
        Eq. 16 with the time-shift constraint, or Eq. 11.
    noise_std_m_s2 : ndarray, shape (q,), optional
        Known noise (m/s^2); estimated from the block when omitted.
    band_m : (float, float) or None
        Road's band of waves (m); ``None``: the FRF's band only.
    taper_ends : bool
        Taper the block where the car moves at an end (:mod:`roadfrf.estimation.ends`);
        ``False`` for the paper's untapered windows (Eq. 28).
    long_waves : bool
        A whole record: where the car moves at an end, the Wiener filter of
        the track form also inverts waves to :data:`LONG_WAVE_FACTOR` times
        the band's longest, with the road spectrum of
        :func:`roadfrf.estimation.noise.resolved_road_psd`.

    Returns
    -------
    elevation_m : ndarray, shape (n,)
        Rear-track elevation at the block's samples (m).
    inversion : Inversion
        Its spectrum on the inverted bins and how it was obtained.
    """
    wiener_track = regularization == "wiener" and form == "track"
    sp = _spectra(
        accel, fs_hz, speed_m_s, frf, sensors, band_m, taper_ends, long_waves and wiener_track
    )
    if noise_std_m_s2 is None:
        sigma = _noise(sp, fs_hz, speed_m_s)
    else:
        sigma = np.asarray(noise_std_m_s2, dtype=float)
    cols = sp.idx[sp.inband]
    fb = sp.freq_hz[cols]
    Y_in = sp.Y[:, cols]
    if form == "two-track":
        R1b, lam = invert_two_track(
            Y_in,
            sp.Hyr[..., sp.inband],
            sigma,
            sp.n_samples,
            parameter_choice=parameter_choice,
        )
        inv = Inversion(R1b, fb, sigma, lam, None, sp.band_m, sp.tapered_ends)
    else:
        # Untapered, the statistics' copy is the data: invert_track takes the road's
        # spectrum from the same least squares, computed once.
        own_psd = regularization == "wiener" and (sp.Yw is not sp.Y or sp.long_waves)
        road_psd = _road_psd(sp, sigma) if own_psd else None
        inv = invert_track(
            Y_in,
            sp.H1[:, sp.inband],
            fb,
            sp.n_samples,
            sigma,
            regularization=regularization,
            parameter_choice=parameter_choice,
            road_psd=road_psd,
        )
        inv = dataclasses.replace(inv, band_m=sp.band_m, tapered_ends=sp.tapered_ends)
    R1 = np.zeros(sp.freq_hz.size, dtype=complex)
    R1[cols] = inv.R1
    return scipy.fft.irfft(R1, n=sp.n_fft)[: sp.n_samples], inv
