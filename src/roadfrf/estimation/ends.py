"""The ends of a record cut from a longer drive, and what does not belong to the road.

A record rarely starts and stops with the car at rest: cut from a drive,
it starts with the car already responding to road before it and stops
while it still responds to road inside it, and a phone's or logger's
channel carries an offset (gravity), a bias or a slow drift. This module
finds the moving ends (:func:`moving_ends`), removes a polynomial drift
(:func:`detrend`), and gives the tapers the kernel applies: at moving ends
to the data it inverts (:func:`edge_taper`; the offline Wiener estimate
then solves for the car's state there instead,
:mod:`roadfrf.estimation.end_states`) and, longer, to the copy its noise
and road spectrum come from (:func:`statistics_window`).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "STATISTICS_TAPER",
    "tukey_window",
    "DETREND_DEGREE",
    "EDGE_TAPER_S",
    "MOVING_RMS_FRACTION",
    "TAPERED_WARNING",
    "detrend",
    "moving_ends",
    "statistics_window",
    "edge_taper",
]

#: Tukey taper (fraction in the cosine ends) of the copy of a record the
#: noise and the road spectrum are estimated from: cut from a longer drive,
#: a record holds the car's response to road before it and lacks its
#: response to road near its end, which the untapered spectrum takes for
#: noise (24-34 % too much on 140 s cuts) and road.
STATISTICS_TAPER = 0.25
#: Degree of the polynomial in time removed from every channel (an offset,
#: a trend, a slow drift: gravity left in, a sensor's bias).
DETREND_DEGREE = 2
#: Length of the half-cosine taper applied to the accelerations at an end of
#: a record where the car is already moving (s): cut from a longer drive, the
#: channels start with a step that reaches the long waves through the inverse
#: filter. Measured on drives cut from longer ones (band error): one channel
#: 0.189 -> 0.070 and 0.111 -> 0.078; three channels (benchmarks/bench_cut.py,
#: ratio to the Wiener bound at 400 Hz) 1.31 -> 0.99 (paper car), 1.73 ->
#: 0.60 (light car), 1.33 -> 1.10 (e1 != e2), 1.24 -> 0.81 (heavy car).
EDGE_TAPER_S = 2.0
#: An end counts as "moving" when the RMS of its first 0.25 s exceeds this
#: fraction of the record's RMS (a car at rest shows sensor noise only).
MOVING_RMS_FRACTION = 0.3
#: Said when an estimate met a moving end: the offline Wiener estimate leaves
#: the road beyond it free (:mod:`roadfrf.estimation.end_states`), the others
#: (windows, Tikhonov, TSVD, two tracks) taper the channels there.
TAPERED_WARNING = (
    "the record starts or ends in motion; the car's state there was solved for with the road "
    f"beyond the record left free (offline Wiener) or its channels tapered over {EDGE_TAPER_S:g} s."
)


def detrend(
    accel: np.ndarray,
    degree: int = DETREND_DEGREE,
    measured: np.ndarray | None = None,
    *,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """Each channel less its least-squares polynomial of ``degree`` in time.

    ``y_c - V (V^T V)^-1 V^T y_c`` with ``V`` the Legendre polynomials
    ``P_0 .. P_degree`` on the record mapped to ``[-1, 1]``: an offset
    (gravity, a sensor bias), a linear trend or a slow drift is a nuisance
    with no road in it, and is removed exactly. A road's response has
    almost no power at periods this long, so little of it goes with them.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    degree : int
        Highest polynomial degree removed (0: the mean only).
    measured : ndarray of bool, shape (n,), optional
        The samples the polynomial is fitted to (all by default); it is
        removed from every sample.
    out : ndarray, shape (q, n), optional
        Where to write the result (the head of a zero-padded array, so that
        an FFT of it copies nothing); a new array by default.

    Returns
    -------
    ndarray, shape (q, n)
        The detrended accelerations (``out`` when given).
    """
    n = accel.shape[1]
    V = _legendre_rows(n, degree)  # (d + 1, n)
    # Normal equations: Legendre polynomials on [-1, 1] are nearly orthogonal, so
    # V^T V is well conditioned and (d + 1) x (d + 1); far faster than an SVD of V.
    Vm, am = (V, accel) if measured is None else (V[:, measured], accel[:, measured])
    coef = np.linalg.solve(Vm @ Vm.T, Vm @ am.T)  # (d + 1, q)
    trend = np.matmul(coef.T, V, out=out)  # then y - trend in its place: one array of n
    return np.subtract(accel, trend, out=trend)


def _legendre_rows(n: int, degree: int) -> np.ndarray:
    """``P_0 .. P_degree`` at ``n`` points spread over [-1, 1], one row each.

    Bonnet's recursion ``k P_k = (2k - 1) x P_(k-1) - (k - 1) P_(k-2)``, as
    :func:`numpy.polynomial.legendre.legvander` computes it (the same values),
    laid out in rows so that each is one contiguous pass over the record.
    """
    x = np.linspace(-1.0, 1.0, n)
    V = np.empty((degree + 1, n))
    V[0] = 1.0
    if degree > 0:
        V[1] = x
    for k in range(2, degree + 1):  # loop over degrees, not samples
        # In place, in legvander's order of operations: no temporary of the record's size.
        np.multiply(V[k - 1], x, out=V[k])
        V[k] *= 2 * k - 1
        V[k] -= V[k - 2] if k == 2 else V[k - 2] * (k - 1)  # P_0 * 1 is P_0
        V[k] /= k
    return V


def edge_taper(
    accel: np.ndarray, fs_hz: float, *, ends: tuple[bool, bool] | None = None
) -> np.ndarray:
    """Window for the accelerations (q, n): ramps of ``EDGE_TAPER_S`` at moving ends.

    See :data:`EDGE_TAPER_S`; ones where the car is at rest.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    ends : (bool, bool), optional
        :func:`moving_ends` of ``accel`` when already known.

    Returns
    -------
    ndarray, shape (n,)
        Weights in [0, 1]: a half-cosine ramp over ``EDGE_TAPER_S`` at each
        end whose first 0.25 s carry more than ``MOVING_RMS_FRACTION`` of
        the record's RMS.
    """
    n = accel.shape[1]
    w = np.ones(n)
    k = min(int(round(EDGE_TAPER_S * fs_hz)), n // 4)
    if k == 0:
        return w
    start, end = moving_ends(accel, fs_hz) if ends is None else ends
    ramp = 0.5 * (1 - np.cos(np.pi * (np.arange(k) + 0.5) / k))
    if start:
        w[:k] = ramp
    if end:
        w[n - k :] = ramp[::-1]
    return w


def moving_ends(accel: np.ndarray, fs_hz: float) -> tuple[bool, bool]:
    """Whether the car is moving at the record's start and at its end.

    A car at rest shows sensor noise only; one cut out of a drive shows the
    road: an end counts as moving when the RMS of its first (last) 0.25 s
    exceeds ``MOVING_RMS_FRACTION`` of the record's, in the median over
    channels (measured: at most 0.18 at the ends of drives from rest and to
    a stop, in the median of three channels, at least 0.74 at cuts).

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2), detrended.
    fs_hz : float
        Sampling rate (Hz).

    Returns
    -------
    (bool, bool)
        Moving at the start, moving at the end.
    """
    probe = max(1, int(round(0.25 * fs_hz)))
    rms = np.sqrt(np.einsum("ij,ij->i", accel, accel) / accel.shape[1])  # no squared copy
    head = np.sqrt(np.mean(accel[:, :probe] ** 2, axis=1))
    tail = np.sqrt(np.mean(accel[:, -probe:] ** 2, axis=1))
    return bool(np.median(head / rms) > MOVING_RMS_FRACTION), bool(
        np.median(tail / rms) > MOVING_RMS_FRACTION
    )


def statistics_window(
    accel: np.ndarray, fs_hz: float, *, ends: tuple[bool, bool] | None = None
) -> np.ndarray:
    """Weights of the copy the noise and road spectrum come from: tapered at moving ends only.

    At an end where the car moves, a half-cosine over ``STATISTICS_TAPER / 2``
    of the record (the end of a Tukey window); at an end where it is at rest,
    none: a taper mixes neighbouring bins, whose channels point in slightly
    different directions, and that mixing reads as noise (measured: 5-17 %
    too much on a 33 s drive from rest, against 1-2 % untapered).

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2), detrended.
    fs_hz : float
        Sampling rate (Hz).
    ends : (bool, bool), optional
        :func:`moving_ends` of ``accel`` when already known.

    Returns
    -------
    ndarray, shape (n,)
        Weights in [0, 1].
    """
    n = accel.shape[1]
    start, end = moving_ends(accel, fs_hz) if ends is None else ends
    w = np.ones(n)
    if not (start or end):
        return w
    tukey = tukey_window(n, STATISTICS_TAPER)
    half = n // 2
    if start:
        w[:half] = tukey[:half]
    if end:
        w[half:] = tukey[half:]
    return w


def tukey_window(n: int, alpha: float) -> np.ndarray:
    """The symmetric Tukey window of ``n`` samples, cosine over a fraction ``alpha``.

    ``w_k = (1 + cos(pi (2 k / (alpha (n - 1)) - 1))) / 2`` for
    ``k <= alpha (n - 1) / 2``, mirrored at the other end, 1 between: as
    :func:`scipy.signal.windows.tukey` computes it (``alpha >= 1`` the Hann
    window, ``alpha <= 0`` ones), without importing scipy.signal.

    Parameters
    ----------
    n : int
        Samples.
    alpha : float
        Fraction of the window inside the cosine tapers.

    Returns
    -------
    ndarray, shape (n,)
        The weights, in [0, 1].
    """
    if n <= 1 or alpha <= 0:
        return np.ones(n)
    if alpha >= 1.0:
        return 0.5 + 0.5 * np.cos(np.linspace(-np.pi, np.pi, n))
    k = np.arange(0, n, dtype=float)
    width = int(np.floor(alpha * (n - 1) / 2.0))
    head = 0.5 * (1 + np.cos(np.pi * (-1 + 2.0 * k[: width + 1] / alpha / (n - 1))))
    tail = k[n - width - 1 :]
    tail = 0.5 * (1 + np.cos(np.pi * (-2.0 / alpha + 1 + 2.0 * tail / alpha / (n - 1))))
    return np.concatenate((head, np.ones(max(n - 2 * width - 2, 0)), tail))
