"""Welch's spectral densities, as :func:`scipy.signal.welch` and :func:`scipy.signal.csd` give them.

Segments of ``N`` samples overlapping by half, each detrended (its mean, or
its least-squares line), weighted by the periodic Hann window ``w`` and
transformed; the one-sided cross-spectral density of ``x`` and ``y`` is the
mean over the segments of

.. math::

    P_{xy}(f_k) = c_k\\, \\frac{\\overline{X_k}\\, Y_k}{f_s \\sum_n w_n^2},
    \\qquad c_k = 2 \\text{ but at } f = 0 \\text{ and Nyquist}, \\; 1 \\text{ there},

``X = rfft(w x)``: scipy's operations in scipy's order, equal to its
results to rounding, without importing :mod:`scipy.signal` (which imports
:mod:`scipy.stats` and most of scipy, more CPU than the estimate of a phone's
drive).
"""

from __future__ import annotations

import numpy as np
import scipy.fft
import scipy.linalg

__all__ = ["csd", "csd_and_psds", "welch"]


def _segments(z: np.ndarray, nperseg: int, detrend: str) -> np.ndarray:
    """Half-overlapping segments on the last axis, detrended, ``(..., n_segments, nperseg)``."""
    step = nperseg - nperseg // 2
    seg = np.lib.stride_tricks.sliding_window_view(z, nperseg, axis=-1)[..., ::step, :]
    if detrend == "constant":
        return seg - np.mean(seg, axis=-1, keepdims=True)
    design = np.ones((nperseg, 2))
    design[:, 0] = np.arange(1, nperseg + 1, dtype=float) / nperseg
    columns = np.moveaxis(seg, -1, 0).reshape(nperseg, -1)  # a segment per column
    coef = scipy.linalg.lstsq(design, columns)[0]
    return np.moveaxis((columns - design @ coef).reshape(nperseg, *seg.shape[:-1]), 0, -1)


def csd(x, y, fs: float, nperseg: int, detrend: str = "constant"):
    """One-sided cross-spectral density ``P_xy`` of ``x`` and ``y`` (module docstring).

    Parameters
    ----------
    x, y : array_like, shape (..., n)
        Signals, broadcast against each other, samples on the last axis.
    fs : float
        Sampling rate (Hz).
    nperseg : int
        Samples per segment; at most ``n`` are used.
    detrend : {"constant", "linear"}
        What each segment has removed: its mean, or its least-squares line.

    Returns
    -------
    freq_hz : ndarray, shape (nperseg // 2 + 1,)
        Frequencies (Hz).
    density : ndarray, shape (..., nperseg // 2 + 1), complex
        ``P_xy`` (units of ``x y`` per Hz).
    """
    freq, window, X, Y = _transforms(x, y, fs, nperseg, detrend)
    return freq, _density(X, Y, fs, window, len(window))


def _transforms(x, y, fs: float, nperseg: int, detrend: str):
    """The bins, the window and both signals' segment transforms (one when ``y is x``)."""
    same = y is x
    x = np.asarray(x, dtype=float)
    y = x if same else np.asarray(y, dtype=float)
    nperseg = int(min(nperseg, x.shape[-1], y.shape[-1]))
    window, X = _transformed(x, nperseg, detrend)
    Y = X if same else _transformed(y, nperseg, detrend)[1]
    return scipy.fft.rfftfreq(nperseg, 1.0 / fs), window, X, Y


def _transformed(z: np.ndarray, nperseg: int, detrend: str) -> tuple[np.ndarray, np.ndarray]:
    """The periodic Hann window and ``rfft(w z)`` of each detrended segment."""
    window = 0.5 + 0.5 * np.cos(np.linspace(-np.pi, np.pi, nperseg + 1))[:-1]
    return window, scipy.fft.rfft(window * _segments(z, nperseg, detrend), n=nperseg, axis=-1)


def _density(X: np.ndarray, Y: np.ndarray, fs: float, window: np.ndarray, nperseg: int):
    """The mean over the segments of ``c_k conj(X_k) Y_k / (fs sum w^2)``."""
    power = np.conj(X) * Y / (fs * np.sum(window * window))
    power[..., 1 : None if nperseg % 2 else -1] *= 2.0
    return np.mean(power, axis=-2)


def csd_and_psds(x, y, fs: float, nperseg: int, detrend: str = "constant"):
    """:func:`csd` of ``x`` and ``y`` and :func:`welch` of each, from one transform of each.

    The same numbers, bit for bit, as the three calls, for two thirds of
    their transforms.

    Parameters
    ----------
    x, y : array_like, shape (..., n)
        Signals, broadcast against each other, samples on the last axis.
    fs : float
        Sampling rate (Hz).
    nperseg : int
        Samples per segment; at most ``n`` are used.
    detrend : {"constant", "linear"}
        What each segment has removed: its mean, or its least-squares line.

    Returns
    -------
    freq_hz : ndarray, shape (nperseg // 2 + 1,)
        Frequencies (Hz).
    cross : ndarray, shape (..., nperseg // 2 + 1), complex
        ``P_xy``.
    psd_x, psd_y : ndarray
        ``P_xx`` and ``P_yy``, real, each of its signal's leading shape.
    """
    freq, window, X, Y = _transforms(x, y, fs, nperseg, detrend)
    nperseg = len(window)
    cross = _density(X, Y, fs, window, nperseg)
    return (
        freq,
        cross,
        _density(X, X, fs, window, nperseg).real,
        _density(Y, Y, fs, window, nperseg).real,
    )


def welch(x, fs: float, nperseg: int, detrend: str = "constant"):
    """One-sided power spectral density of ``x``: :func:`csd` of ``x`` with itself, real.

    Parameters
    ----------
    x : array_like, shape (..., n)
        Signal, samples on the last axis.
    fs : float
        Sampling rate (Hz).
    nperseg : int
        Samples per segment; at most ``n`` are used.
    detrend : {"constant", "linear"}
        What each segment has removed: its mean, or its least-squares line.

    Returns
    -------
    freq_hz : ndarray, shape (nperseg // 2 + 1,)
        Frequencies (Hz).
    density : ndarray, shape (..., nperseg // 2 + 1)
        The PSD (units of ``x^2`` per Hz).
    """
    x = np.asarray(x, dtype=float)
    freq, density = csd(x, x, fs, nperseg, detrend)
    return freq, density.real
