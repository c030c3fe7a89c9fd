"""A record sampled without an anti-alias filter, told from its spectrum through the FRF.

A road with ISO 8608's displacement spectrum (``~ n^-2``, method.md section
4) makes each channel's spectrum, up to a level ``a`` and a white noise
floor ``N``, the FRF's shape

.. math::

    P(f) = \\sum_p |H_p(f, v)|^2 f^{-2},

``H_p`` the channel's one-track response to wheel path ``p``. Sampled at
``fs`` without an anti-alias filter, what lay above the Nyquist frequency
folds back onto the band:

.. math::

    P_a(f) = P(f) + \\sum_{k \\ge 1} P(k f_s - f) + P(k f_s + f).

Both models are fitted to the Welch spectrum by non-negative least squares
of the relative misfit ``(S - a P - N) / S``; the folded model explaining
the spectrum :data:`MARGIN` times better, with folded energy at least
:data:`LEAST_SHARE` of the fit's, says the record was not filtered. A car
(its wheel hop) carries energy there, which the estimate then reads as
road: the IRI comes out high, not low as when the short waves are merely
missing.
"""

from __future__ import annotations

import numpy as np

from ..model.frf import FRF
from ..spectra import welch
from .nonnegative import nonnegative_lstsq_2

__all__ = ["CHECKED_BELOW_HZ", "aliasing_fit"]

#: Records sampled below this are checked (Hz); a car's response above 100 Hz is negligible.
CHECKED_BELOW_HZ = 200.0
#: Highest frequency folded back (Hz).
FOLDED_UP_TO_HZ = 100.0
#: Shortest road wave modelled (m): the estimate's band (method.md section 6).
SHORTEST_WAVE_M = 0.7
#: The folded model must fit this many times better ...
MARGIN = 1.25
#: ... with folded energy at least this share of the fitted spectrum.
LEAST_SHARE = 0.1


def _shape(frf: FRF, names, freq_hz: np.ndarray, speed_m_s: float) -> np.ndarray:
    """``P(f)`` of each channel (rows): the road's ``f^-2`` through each wheel path."""
    H = frf.response(freq_hz, names)  # (q, contacts, f)
    contacts = frf.contacts
    phase = np.exp(2j * np.pi * freq_hz * frf.wheelbase_m / speed_m_s)
    P = np.zeros((len(names), freq_hz.size))
    for i, rear in enumerate(contacts):  # loop over wheel paths, by their rear contact
        front = "front" + rear[len("rear") :]
        if rear.startswith("rear") and front in contacts:
            P += np.abs(H[:, i] + H[:, contacts.index(front)] * phase) ** 2
    road = freq_hz <= abs(speed_m_s) / SHORTEST_WAVE_M  # the road's band of waves
    return road * P / np.maximum(freq_hz, 1e-9) ** 2


def _misfit(S: np.ndarray, model: np.ndarray) -> tuple[float, float]:
    """Relative misfit of ``a model + N`` to ``S``, and the fitted level ``a``."""
    A = np.stack([model / S, 1.0 / S], axis=1)
    scale = np.max(A, axis=0)
    scale[scale == 0] = 1.0
    coef, residual = nonnegative_lstsq_2(A / scale, np.ones_like(S))
    return float(residual / np.sqrt(S.size)), float(coef[0] / scale[0])


def aliasing_fit(accel: np.ndarray, fs_hz: float, frf: FRF, names, speed_m_s: float) -> dict | None:
    """The clean and the folded model's misfit to the channels' spectra.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    frf : FRF
        The car's FRF (evaluated above the Nyquist frequency too).
    names : sequence of str
        The rows of ``accel``.
    speed_m_s : float
        Signed speed (m/s).

    Returns
    -------
    dict or None
        ``clean`` and ``folded`` (the misfits summed over channels),
        ``folded_share`` (of the folded model's fit in the band) and
        ``aliased`` (bool); None when the rate is above
        :data:`CHECKED_BELOW_HZ` or the band is empty.
    """
    if fs_hz >= CHECKED_BELOW_HZ:
        return None
    names = tuple(names)
    n = accel.shape[1]
    segment = min(n, int(2 ** np.round(np.log2(8.0 * fs_hz))))
    f, S = welch(accel, fs_hz, segment)
    keep = (f >= max(0.5, frf.band_hz[0])) & (f <= 0.95 * fs_hz / 2)
    if np.count_nonzero(keep) < 8:
        return None
    f, S = f[keep], S[:, keep]
    P = _shape(frf, names, f, speed_m_s)
    folded = np.zeros_like(P)
    for k in range(1, int(FOLDED_UP_TO_HZ // fs_hz) + 2):  # loop over images of the band
        for g in (k * fs_hz - f, k * fs_hz + f):
            inside = g <= FOLDED_UP_TO_HZ
            if np.any(inside):
                folded[:, inside] += _shape(frf, names, g[inside], speed_m_s)[:, inside]
    clean = folded_fit = 0.0
    share = []
    for i in range(len(names)):  # loop over channels
        good = S[i] > 0
        clean += _misfit(S[i, good], P[i, good])[0]
        r, a = _misfit(S[i, good], P[i, good] + folded[i, good])
        folded_fit += r
        share.append(float(np.sum(a * folded[i, good]) / np.sum(S[i, good])))
    aliased = folded_fit * MARGIN < clean and max(share) >= LEAST_SHARE
    return {
        "clean": clean,
        "folded": folded_fit,
        "folded_share": max(share),
        "aliased": bool(aliased),
    }
