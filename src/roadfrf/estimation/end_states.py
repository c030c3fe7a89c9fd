"""The car's unknown state at a record's cut ends: the road beyond them left free.

A record cut from a drive starts with the car already responding to road
before it (its state at the cut is unknown) and stops while it still
responds to road inside it. The FFT inversion of a zero-padded record takes
the padding for measured zeros: a car at rest before the start and after
the end, which at a moving end it is not. :func:`free_ends_wiener` solves
the same Wiener problem with the padding beside a moving end left
unobserved: the road there is free under its prior, and with it the car's
state at the cut, which the data in the record alone decide.

The estimate minimises, over the rear track's spectrum ``R`` on the
inverted bins,

    J(R) = sum_c sum_t m_t (y_c(t) - (h_c * r)(t))^2 / sigma_c^2
           + 2 sum_k |R_k|^2 n / (n_fft S_k)

with ``m_t = 1`` where a sample is observed (the record, and the padding
beside an end where the car is at rest: zeros there are measured) and 0 in
the padding beside a moving end, ``h_c * r`` the circular response of
channel ``c`` to the track (``irfft(H1_c R)``) and ``S_k`` the road
spectrum the Wiener filter uses (``E |R_k|^2`` of ``n`` samples). With
``m = 1`` everywhere its minimiser is the Wiener filter of
:mod:`roadfrf.estimation.kernel`, ``R = S g / (S g + n) z``. Its normal
equations

    (B M A + n / S) R = B M y,   A R = irfft(H1 R),   B e = sum_c conj(H1_c) rfft(e_c)

(``M`` the mask over ``sigma^2``) are solved by preconditioned conjugate
gradients started from the Wiener filter, preconditioned by its diagonal
``1 / (g + n / S)``, exact where the mask is all ones.
"""

from __future__ import annotations

import numpy as np
import scipy.fft

from .ends import DETREND_DEGREE, _legendre_rows, detrend
from .online.design import _pcg

__all__ = [
    "FREE_ENDS_RTOL",
    "FREE_ENDS_MAXITER",
    "LOCAL_MIN_S",
    "LOCAL_END_S",
    "observed_mask",
    "free_ends_wiener",
    "free_ends_track",
]

#: Relative residual of the normal equations at which conjugate gradients stop.
FREE_ENDS_RTOL = 1e-6
#: Most conjugate-gradient iterations (each two FFTs per channel).
FREE_ENDS_MAXITER = 400
#: Records at least this long (s) are solved on their ends alone (``_local_ends``):
#: the whole record's solve costs some 100 FFTs of it. Alone, an end loses what
#: the record's middle tells of it through the road spectrum's long
#: correlations (a 200 s cut, class B, 10 m/s, 100 Hz: band error of the first
#: 10 s 0.044 against 0.035 solved whole, 0.23 zero-padded).
LOCAL_MIN_S = 600.0
#: How much of each end (s) the local solve holds; its outer half is used.
LOCAL_END_S = 40.0


def observed_mask(n_samples: int, n_fft: int, ends: tuple[bool, bool]) -> np.ndarray:
    """Which samples of the padded record are observations.

    The record's ``n`` samples are; of the ``n_fft - n`` zeros after it, the
    half next to its end (circularly, the other half is next to its start)
    is unobserved when the car moves at that end, observed zeros (the car at
    rest) when it does not.

    Parameters
    ----------
    n_samples : int
        Recorded samples ``n``.
    n_fft : int
        Padded length.
    ends : (bool, bool)
        The car moving at the start, at the end
        (:func:`roadfrf.estimation.ends.moving_ends`).

    Returns
    -------
    ndarray of bool, shape (n_fft,)
        ``m_t``.
    """
    m = np.ones(n_fft, dtype=bool)
    half = n_samples + (n_fft - n_samples) // 2
    if ends[1]:
        m[n_samples:half] = False
    if ends[0]:
        m[half:] = False
    return m


def free_ends_wiener(
    y_m_s2: np.ndarray,
    H1: np.ndarray,
    bins: np.ndarray,
    road_psd: np.ndarray,
    noise_std_m_s2: np.ndarray,
    n_samples: int,
    observed: np.ndarray,
    start: np.ndarray,
    nuisance: np.ndarray | None = None,
) -> tuple[np.ndarray, int]:
    """The Wiener estimate of the track with unobserved samples left free (see the module).

    Parameters
    ----------
    y_m_s2 : ndarray, shape (q, n_fft)
        The padded, detrended, untapered accelerations (m/s^2); zeros after
        the record.
    H1 : ndarray, shape (q, nb)
        The track's FRF on the inverted bins.
    bins : ndarray of int, shape (nb,)
        Their indices in ``rfftfreq(n_fft)``; none is the zero or Nyquist bin.
    road_psd : ndarray, shape (nb,)
        ``S_k = E |R_k|^2`` of ``n`` samples, as the Wiener filter takes it;
        bins with ``S_k = 0`` stay zero.
    noise_std_m_s2 : ndarray, shape (q,)
        Noise of each channel (m/s^2), positive.
    n_samples : int
        Recorded samples ``n``.
    observed : ndarray of bool, shape (n_fft,)
        ``m_t`` (:func:`observed_mask`).
    start : ndarray, shape (nb,), complex
        First guess: the Wiener filter of the zero-padded record.
    nuisance : ndarray, shape (d, n_fft), optional
        Rows of a nuisance solved with the road, zero off the record: the
        polynomial in time the record was detrended by
        (:func:`roadfrf.estimation.ends.detrend`); the weighted residual is
        projected off them. None: no nuisance.

    Returns
    -------
    R1 : ndarray, shape (nb,), complex
        The minimiser of ``J`` (m, unnormalised rfft units).
    iterations : int
        Conjugate-gradient iterations used.
    """
    q, n_fft = y_m_s2.shape
    nf = n_fft // 2 + 1
    active = road_psd > 0
    H = H1[:, active]
    cols = bins[active]
    w = observed[None, :] / np.asarray(noise_std_m_s2, dtype=float)[:, None] ** 2
    prior = n_samples / road_psd[active]
    g = np.sum(np.abs(H) ** 2 / np.asarray(noise_std_m_s2, dtype=float)[:, None] ** 2, axis=0)
    precond = 1.0 / (g * np.mean(observed) + prior)  # the diagonal of the normal operator
    X = np.zeros((q, nf), dtype=complex)
    V = np.zeros((0, n_fft)) if nuisance is None else np.asarray(nuisance, dtype=float)
    gram_inv = np.linalg.inv(V @ V.T) if V.shape[0] else np.zeros((0, 0))

    def _project(e: np.ndarray) -> np.ndarray:
        """``e`` less its least-squares fit by the nuisance rows, in place."""
        if V.shape[0]:
            e -= ((e @ V.T) @ gram_inv) @ V
        return e

    def _back(e: np.ndarray) -> np.ndarray:
        """``B e = sum_c conj(H1_c) rfft(e_c)`` on the active bins."""
        return np.sum(np.conj(H) * scipy.fft.rfft(e, axis=-1)[:, cols], axis=0)

    def _normal(x: np.ndarray) -> np.ndarray:
        """``(B M A + n / S) R``, on the real view of ``R``."""
        R = x.view(complex)
        X[:, cols] = H * R
        e = _project(scipy.fft.irfft(X, n=n_fft, axis=-1) * w)
        return (_back(e) + prior * R).view(float)

    rhs = _back(_project(y_m_s2 * w)).view(float)
    x0 = np.ascontiguousarray(start[active], dtype=complex).view(float)
    pc = np.repeat(precond, 2)
    x, iterations, _ = _pcg(_normal, lambda r: pc * r, rhs, x0, FREE_ENDS_RTOL, FREE_ENDS_MAXITER)
    R1 = np.zeros(bins.size, dtype=complex)
    R1[active] = x.view(complex)
    return R1, iterations


def free_ends_track(
    accel: np.ndarray,
    fs_hz: float,
    n_fft: int,
    bins: np.ndarray,
    H1: np.ndarray,
    R1: np.ndarray,
    road_psd: np.ndarray,
    noise_std_m_s2: np.ndarray,
    ends: tuple[bool, bool],
) -> tuple[np.ndarray, int]:
    """A record's Wiener track estimate with the road beyond its moving ends left free.

    The record detrended (:func:`roadfrf.estimation.ends.detrend`, its
    polynomial the nuisance), not tapered, zero-padded to ``n_fft``, and
    :func:`free_ends_wiener` with :func:`observed_mask` of ``ends``, started
    from ``R1``. A record longer than ``LOCAL_MIN_S`` is solved on its ends
    alone (:func:`_local_ends`): what the free ends change lies within
    seconds of them.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    n_fft : int
        Padded length of the inversion.
    bins : ndarray of int, shape (nb,)
        The inverted bins of ``rfftfreq(n_fft)``.
    H1 : ndarray, shape (q, nb)
        The track's FRF there.
    R1 : ndarray, shape (nb,), complex
        The Wiener filter's estimate of the tapered, zero-padded record.
    road_psd : ndarray, shape (nb,)
        The road spectrum it used.
    noise_std_m_s2 : ndarray, shape (q,)
        The noise it used (m/s^2).
    ends : (bool, bool)
        The car moving at the start, at the end.

    Returns
    -------
    R1 : ndarray, shape (nb,), complex
        The estimate on the same bins (``R1`` itself when no end moves or
        a channel has no noise).
    iterations : int
        Conjugate-gradient iterations used.
    """
    sigma = np.asarray(noise_std_m_s2, dtype=float)
    if not (any(ends) and np.all(sigma > np.finfo(float).tiny)):  # nothing free, or no noise
        return R1, 0
    q, n = accel.shape
    y = detrend(accel)
    local = _local_ends(y, fs_hz, n_fft, bins, H1, R1, road_psd, sigma, ends)
    if local is not None:
        return local
    V = _legendre_rows(n, DETREND_DEGREE)
    padded = np.zeros((q, n_fft))
    padded[:, :n] = y
    nuisance = np.zeros((V.shape[0], n_fft))
    nuisance[:, :n] = V
    mask = observed_mask(n, n_fft, ends)
    return free_ends_wiener(padded, H1, bins, road_psd, sigma, n, mask, R1, nuisance)


def _local_ends(y, fs_hz, n_fft, bins, H1, R1, road_psd, sigma, ends):
    """The free-ends solve of a long record on a shorter circle holding its ends; or None.

    The circle of ``n_fft / m`` samples (``m`` the largest divisor of
    ``n_fft`` that leaves room; its bins are every ``m``-th of the record's,
    so the FRF and road spectrum are the record's own) holds the first and
    last ``LOCAL_END_S`` of the record, an unobserved gap between them (the
    middle) and the padding as :func:`observed_mask`. Its estimate replaces
    the record's over the outer half of each end and in the padding, with a
    half-cosine over the next quarter: ``r = r_0 + w (r_ends - r_0)``. The
    polynomial the record was detrended by is held, not solved again: the
    long middle fixes it, and the two ends alone would trade it for long
    waves.
    """
    q, n = y.shape
    e = int(round(LOCAL_END_S * fs_hz))
    gap = int(round(10.0 * fs_hz))
    if n < LOCAL_MIN_S * fs_hz:
        return None
    need = 2 * e + 2 * gap
    m = max((k for k in range(1, n_fft // need + 1) if n_fft % k == 0), default=1)
    n_red = n_fft // m
    keep = bins % m == 0
    if m < 2 or not np.any(keep):
        return None
    n_r = n_red - (n_red - 2 * e) // 2  # first segment, gap, last segment; then the padding
    pad = n_red - n_r
    if pad > n_fft - n:  # the record's own padding is shorter: no room to place it
        return None
    y_red = np.zeros((q, n_red))
    y_red[:, :e] = y[:, :e]
    y_red[:, n_r - e : n_r] = y[:, n - e :]
    mask = observed_mask(n_r, n_red, ends)
    mask[e : n_r - e] = False
    R_red, iterations = free_ends_wiener(
        y_red, H1[:, keep], bins[keep] // m, road_psd[keep], sigma, n, mask, R1[keep]
    )
    full = np.zeros(n_fft // 2 + 1, dtype=complex)
    full[bins] = R1
    r0 = scipy.fft.irfft(full, n=n_fft)
    small = np.zeros(n_red // 2 + 1, dtype=complex)
    small[bins[keep] // m] = R_red
    r_ends = scipy.fft.irfft(small, n=n_red)
    half, fade = e // 2, e // 4
    ramp = 0.5 * (1 + np.cos(np.pi * (np.arange(fade) + 0.5) / fade))  # 1 -> 0
    w = np.concatenate([np.ones(half), ramp, np.zeros(e - half - fade)])
    tail = pad // 2  # the padding after the end, then the one before the start
    r = r0.copy()
    if ends[0]:
        r[:e] += w * (r_ends[:e] - r0[:e])
        r[n_fft - (pad - tail) :] = r_ends[n_red - (pad - tail) :]
    if ends[1]:
        r[n - e : n] += w[::-1] * (r_ends[n_r - e : n_r] - r0[n - e : n])
        r[n : n + tail] = r_ends[n_r : n_r + tail]
    return scipy.fft.rfft(r)[bins], iterations
