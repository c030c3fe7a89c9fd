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
    "observed_mask",
    "free_ends_wiener",
    "free_ends_track",
]

#: Relative residual of the normal equations at which conjugate gradients stop.
FREE_ENDS_RTOL = 1e-6
#: Most conjugate-gradient iterations (each two FFTs per channel).
FREE_ENDS_MAXITER = 400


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
    degree: int = DETREND_DEGREE,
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
    degree : int
        The polynomial in time removed from the record
        (:func:`roadfrf.estimation.ends.detrend`) is a nuisance solved with
        the road: the residual on the record is projected off the Legendre
        polynomials up to ``degree`` (negative: none).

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
    precond = 1.0 / (g + prior)
    X = np.zeros((q, nf), dtype=complex)
    V = _legendre_rows(n_samples, degree) if degree >= 0 else np.zeros((0, n_samples))
    gram_inv = np.linalg.inv(V @ V.T) if degree >= 0 else np.zeros((0, 0))

    def _project(e: np.ndarray) -> np.ndarray:
        """The record's part of ``e`` less its least-squares polynomial, in place."""
        rec = e[:, :n_samples]
        rec -= ((rec @ V.T) @ gram_inv) @ V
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
    n_fft: int,
    bins: np.ndarray,
    H1: np.ndarray,
    R1: np.ndarray,
    road_psd: np.ndarray,
    noise_std_m_s2: np.ndarray,
    ends: tuple[bool, bool],
) -> tuple[np.ndarray, int]:
    """A record's Wiener track estimate with the road beyond its moving ends left free.

    The record detrended (:func:`roadfrf.estimation.ends.detrend`), not
    tapered, zero-padded to ``n_fft``, and :func:`free_ends_wiener` with
    :func:`observed_mask` of ``ends``, started from ``R1``.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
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
    padded = np.zeros((q, n_fft))
    detrend(accel, out=padded[:, :n])
    mask = observed_mask(n, n_fft, ends)
    return free_ends_wiener(padded, H1, bins, road_psd, sigma, n, mask, R1)
