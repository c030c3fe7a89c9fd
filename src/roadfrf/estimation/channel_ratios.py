"""The channels of a drive against the FRF's ratios between them: signs, swaps, units.

On one wheel track every channel is the same road through its own FRF,
``Y_b = H_b(w, v) R(w)`` (method.md section 3), so the ratio of two
channels does not depend on the road:

.. math::

    T_b(\\omega) = \\frac{S_{a b}(\\omega)}{S_{a a}(\\omega)}
    \\approx \\frac{H_b(\\omega, v)}{H_a(\\omega, v)},

``a`` a reference channel, ``S_ab = E[Y_a^* Y_b]`` the Welch cross-spectrum.
Each hypothesis about the channels (as labelled; one of them upside down;
one in g, or the others in g; the rear and front axle swapped) predicts
the ratios ``c_b H_pb / (c_a H_pa)`` with a factor ``c`` and a permutation
``p`` of the channels; it is scored by the coherence-weighted mean of
``|log(T_b / T_b,predicted)|^2`` (the complex logarithm: a sign costs
``pi^2``, a factor of 9.81 ``(ln 9.81)^2``) over the band where the FRF is
trusted. A hypothesis other than the labels' that explains the ratios
markedly better (:data:`MARGIN` times and by :data:`LEAST_GAIN`) is a
contradiction of the labels by the data. A common factor of all channels
(the whole recording upside down or in g) leaves the ratios as they are
and is not seen.
"""

from __future__ import annotations

import numpy as np

from ..model.frf import FRF
from ..spectra import csd_and_psds

__all__ = [
    "GRAVITY_M_S2",
    "channel_hypotheses",
    "contradiction",
    "measured_ratios",
    "score_hypotheses",
]

#: Standard gravity (m/s^2): one g.
GRAVITY_M_S2 = 9.80665
#: A hypothesis contradicts the labels when it scores this many times better ...
MARGIN = 4.0
#: ... and better by at least this (a mean squared log-ratio).
LEAST_GAIN = 0.1
#: Band of the ratios used (Hz), within the FRF's and 80 % of the Nyquist frequency.
RATIO_BAND_HZ = (0.5, 30.0)


def channel_hypotheses(names) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """What may have gone wrong with the channels, each as factors and a permutation.

    Parameters
    ----------
    names : sequence of str
        The channels, as labelled.

    Returns
    -------
    list of (str, ndarray, ndarray)
        A sentence saying what the hypothesis is (``""`` for the labels),
        the factor of each channel and which FRF row each channel holds.
    """
    names = tuple(names)
    q = len(names)
    ident = np.arange(q)
    out = [("", np.ones(q), ident)]
    for i, name in enumerate(names):  # loop over channels
        c = np.ones(q)
        c[i] = -1.0
        out.append((f"channel {name!r} is upside down (its sign reversed)", c, ident))
        c = np.ones(q)
        c[i] = 1.0 / GRAVITY_M_S2
        out.append((f"channel {name!r} is in g, not m/s^2", c, ident))
        if q > 2:
            c = np.ones(q)
            c[i] = GRAVITY_M_S2
            others = ", ".join(repr(n) for n in names if n != name)
            out.append((f"channels {others} are in g, not m/s^2, and {name!r} in m/s^2", c, ident))
    if "rear_axle" in names and "front_axle" in names:
        perm = ident.copy()
        i, j = names.index("rear_axle"), names.index("front_axle")
        perm[i], perm[j] = j, i
        out.append(("channels 'rear_axle' and 'front_axle' are swapped", np.ones(q), perm))
    return out


def measured_ratios(
    accel: np.ndarray, fs_hz: float, segment: int, band_hz: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each channel's ratio to the first and its coherence with it, over ``band_hz``.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        The channels (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    segment : int
        Welch segment length (samples).
    band_hz : (float, float)
        Frequencies kept (Hz).

    Returns
    -------
    freq_hz : ndarray, shape (m,)
        Frequencies (Hz).
    ratio : ndarray, shape (q - 1, m), complex
        ``S_ab / S_aa`` of every other channel ``b`` to the first ``a``.
    coherence : ndarray, shape (q - 1, m)
        ``|S_ab|^2 / (S_aa S_bb)``.
    """
    f, S_ab, S_a, S_b = csd_and_psds(accel[:1], accel[1:], fs_hz, segment)
    S = np.concatenate([S_a, S_b])
    keep = (f >= band_hz[0]) & (f <= band_hz[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = S_ab[:, keep] / S[:1, keep]
        coherence = np.abs(S_ab[:, keep]) ** 2 / (S[:1, keep] * S[1:, keep])
    return f[keep], ratio, np.nan_to_num(coherence)


def score_hypotheses(
    accel: np.ndarray,
    fs_hz: float,
    frf: FRF,
    names,
    speed_m_s: float,
    *,
    swap_speed_m_s: float | None = None,
    segment: int | None = None,
) -> list[tuple[str, float]]:
    """Every hypothesis of :func:`channel_hypotheses` with its misfit to the measured ratios.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        The channels (m/s^2), q >= 2, of a one-track FRF's sensors.
    fs_hz : float
        Sampling rate (Hz).
    frf : FRF
        The half car's FRF.
    names : sequence of str
        The rows of ``accel``.
    speed_m_s : float
        Signed speed of the ratios predicted (m/s).
    swap_speed_m_s : float, optional
        The speed under the swapped axles' hypothesis (the axle delay's
        sign turns with the swap); ``speed_m_s`` when omitted.
    segment : int, optional
        Welch segment (samples); about 4 s by default.

    Returns
    -------
    list of (str, float)
        Each hypothesis's sentence (``""`` for the labels) and its
        coherence-weighted mean squared log-ratio, in the order of
        :func:`channel_hypotheses`; empty when no frequency is usable.
    """
    names = tuple(names)
    n = accel.shape[1]
    seg = segment or min(n, int(2 ** np.round(np.log2(4.0 * fs_hz))))
    top = min(RATIO_BAND_HZ[1], 0.4 * fs_hz, frf.band_hz[1])
    band = (max(RATIO_BAND_HZ[0], frf.band_hz[0]), top)
    if not band[1] > band[0]:
        return []
    f, ratio, coherence = measured_ratios(accel, fs_hz, seg, band)
    weights = np.clip(coherence / np.maximum(1 - coherence, 1e-12), 0.0, 100.0)
    weights[~np.isfinite(ratio) | (ratio == 0)] = 0.0
    if f.size == 0 or not weights.sum() > 0:
        return []
    ratio = np.where(weights > 0, ratio, 1.0)
    H = {v: frf.track_response(f, v, names) for v in {speed_m_s, swap_speed_m_s or speed_m_s}}
    out = []
    for what, c, perm in channel_hypotheses(names):  # loop over hypotheses
        swapped = np.any(perm != np.arange(perm.size))
        h = H[swap_speed_m_s or speed_m_s] if swapped else H[speed_m_s]
        predicted = (c[1:, None] * h[perm[1:]]) / (c[0] * h[perm[0]])
        with np.errstate(divide="ignore", invalid="ignore"):
            misfit = np.abs(np.log(ratio / predicted)) ** 2
        misfit = np.where(np.isfinite(misfit), misfit, 0.0)
        out.append((what, float(np.sum(weights * misfit) / np.sum(weights))))
    return out


def contradiction(scores: list[tuple[str, float]]) -> tuple[str, float, float] | None:
    """The hypothesis that explains the ratios markedly better than the labels, if one does.

    Parameters
    ----------
    scores : list of (str, float)
        From :func:`score_hypotheses`, the labels' first.

    Returns
    -------
    (str, float, float) or None
        The hypothesis's sentence, its misfit and the labels' misfit.
    """
    if not scores:
        return None
    labels = scores[0][1]
    what, best = min(scores[1:], key=lambda s: s[1], default=("", labels))
    if best * MARGIN < labels and labels - best > LEAST_GAIN:
        return what, best, labels
    return None
