"""The ratios between a drive's channels, which do not depend on the road.

At a constant speed ``v`` the three sensors of method.md see one road,
``Y_c(w) = h_c(w, v) R_1(w)`` with ``h = Hyr1`` (method.md section 3), so
the ratio of two channels ``rho_i = h_i / h_j`` is the car's alone. From a
whole drive it is estimated without bias by the third channel ``k`` as an
instrument (the channels' noises are independent):

.. math::

    \\hat\\rho_i = \\frac{S_{ik}}{S_{jk}},

``S`` the Welch cross-spectra over stretches driven at one speed. Minutes
of ordinary road pin the body modes relative to the axles where a few hump
passes, drowned in that same road, cannot; the passes then fix the
road-to-axle scale (:mod:`roadfrf.calibration.halfcar_fit`). The fit uses the residual
linear in the data,

.. math::

    e_i = \\frac{S_{ik} - \\rho_i(\\theta) S_{jk}}{\\sqrt{S_{ee} S_{kk} / n}},
    \\qquad S_{ee} = S_{ii} - 2 \\operatorname{Re}(\\hat\\rho_i^* S_{ij})
    + |\\hat\\rho_i|^2 S_{jj},

a standard normal variable per bin for ``n`` averaged windows (the
variance of a cross-spectrum of independent signals is
``S_ee S_kk / n``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.ndimage
import scipy.signal

from ..records import Recording

__all__ = [
    "RATIO_WINDOW_S",
    "RATIO_SPEED_STEP",
    "RATIO_MIN_WINDOWS",
    "SMOOTH_BINS",
    "RATIO_BAND_HZ",
    "RATIO_MIN_COHERENCE",
    "ChannelRatios",
    "channel_ratios",
]

#: Length of each Welch window (s): 0.125 Hz bins, the body modes resolved.
RATIO_WINDOW_S = 8.0
#: Windows are grouped by speed in relative steps of this size, and a window
#: whose speed changes by more than it is left out (the front-rear delay
#: ``L / v`` must hold within a window).
RATIO_SPEED_STEP = 0.015
#: Fewest windows a speed group needs to be used.
RATIO_MIN_WINDOWS = 4
#: Bins of the running mean that steadies each bin's noise estimate ``S_ee``.
SMOOTH_BINS = 9
#: Band of the ratios used (Hz).
RATIO_BAND_HZ = (0.2, 30.0)
#: Smallest squared coherence between the reference and instrument channels
#: in a bin for the bin to be used (below it the ratio is noise).
RATIO_MIN_COHERENCE = 0.05


@dataclass(frozen=True, eq=False)
class ChannelRatios:
    """Cross-spectra of a drive grouped by speed, for the road-free channel ratios.

    Attributes
    ----------
    freq_hz : ndarray, shape (nf,)
        Frequencies of the bins (Hz).
    speeds_m_s : ndarray, shape (g,)
        Mean speed of each group of windows (m/s, signed).
    n_windows : ndarray of int, shape (g,)
        Number of windows averaged in each group.
    pairs : tuple of (int, int, int)
        ``(i, j, k)`` per ratio ``h_i / h_j`` with instrument ``k``, indices
        into ``sensors``.
    S_ik, S_jk : ndarray, shape (g, p, nf), complex
        The cross-spectra of each ratio's numerator and denominator with the
        instrument ((m/s^2)^2/Hz).
    scale : ndarray, shape (g, p, nf)
        ``sqrt(S_ee S_kk / n)`` of each bin ((m/s^2)^2/Hz); zero where a bin
        is not used.
    sensors : tuple of str
        The channels.
    wheelbase_m : float
        Distance between the contacts (m).
    """

    freq_hz: np.ndarray
    speeds_m_s: np.ndarray
    n_windows: np.ndarray
    pairs: tuple
    S_ik: np.ndarray
    S_jk: np.ndarray
    scale: np.ndarray
    sensors: tuple[str, ...]
    wheelbase_m: float

    def as_info(self) -> dict:
        """What the FRF file records of the ratios: speeds (m/s), windows and bins used.

        Returns
        -------
        dict
            ``speeds_m_s``, ``windows`` (per speed group), ``window_s`` (s)
            and ``bins`` (used bins of all ratios and groups).
        """
        return {
            "speeds_m_s": [float(v) for v in self.speeds_m_s],
            "windows": [int(n) for n in self.n_windows],
            "window_s": RATIO_WINDOW_S,
            "bins": int(np.count_nonzero(self.scale)),
        }

    def residual(self, Hyr: np.ndarray) -> np.ndarray:
        """Normalised residuals ``e_i`` (module docstring) of an FRF on :attr:`freq_hz`.

        Parameters
        ----------
        Hyr : ndarray, shape (q, 2, nf), complex
            The FRF (s^-2) of :attr:`sensors` at :attr:`freq_hz`.

        Returns
        -------
        ndarray, shape (2 * used bins,)
            Real and imaginary parts of every used bin's residual
            (dimensionless, standard normal for the true car).
        """
        w = 2 * np.pi * self.freq_hz
        t0 = self.wheelbase_m / self.speeds_m_s  # (g,)
        shift = np.exp(1j * w[None, :] * t0[:, None])  # (g, nf)
        h = Hyr[None, :, 0, :] + Hyr[None, :, 1, :] * shift[:, None, :]  # (g, q, nf)
        i, j, _ = (np.array(c) for c in zip(*self.pairs, strict=True))
        rho = h[:, i] / h[:, j]  # (g, p, nf)
        use = self.scale > 0
        e = (self.S_ik - rho * self.S_jk)[use] / self.scale[use]
        return np.concatenate([e.real, e.imag])


def channel_ratios(
    recording: Recording,
    sensors: Sequence[str],
    *,
    wheelbase_m: float,
    speeds_m_s: np.ndarray,
) -> ChannelRatios | None:
    """The road-free channel ratios of a drive (module docstring).

    The drive is cut into Hann windows of :data:`RATIO_WINDOW_S` (half
    overlapping); a window is kept when its speed changes by less than
    :data:`RATIO_SPEED_STEP`; the windows are grouped by their mean speed
    (relative steps of the same size) and each group with at least
    :data:`RATIO_MIN_WINDOWS` windows gives its Welch cross-spectra. Front
    axle is the reference channel: ``body / front_axle`` with the rear axle
    as instrument, ``rear_axle / front_axle`` with the body.

    Parameters
    ----------
    recording : Recording
        The drive (m/s^2).
    sensors : sequence of str
        Channels of the fit, in its order; the ratios need ``body``,
        ``rear_axle`` and ``front_axle`` among them.
    wheelbase_m : float
        Distance between the contacts (m).
    speeds_m_s : ndarray, shape (n,)
        The drive's speed at each sample (m/s, signed).

    Returns
    -------
    ChannelRatios or None
        ``None`` when a channel is missing or no speed group is long enough.
    """
    names = list(sensors)
    if not {"body", "rear_axle", "front_axle"} <= set(names):
        return None
    b, r, f = (names.index(c) for c in ("body", "rear_axle", "front_axle"))
    pairs = ((b, f, r), (r, f, b))
    fs = recording.fs_hz
    nper = int(round(RATIO_WINDOW_S * fs))
    a = recording.matrix(names)
    v = np.asarray(speeds_m_s, dtype=float)
    if a.shape[1] < nper * RATIO_MIN_WINDOWS:
        return None
    starts = np.arange(0, a.shape[1] - nper + 1, nper // 2)
    vw = np.array([v[s : s + nper] for s in starts])  # (w, nper)
    mean_v = vw.mean(axis=1)
    steady = (np.abs(mean_v) > 0.5) & (
        np.ptp(np.abs(vw), axis=1) <= RATIO_SPEED_STEP * np.abs(mean_v)
    )
    steady &= np.all(np.sign(vw) == np.sign(mean_v)[:, None], axis=1)
    if not steady.any():
        return None
    group = np.round(np.log(np.abs(mean_v[steady])) / RATIO_SPEED_STEP).astype(int)
    group = group * np.sign(mean_v[steady]).astype(int)
    starts, mean_v = starts[steady], mean_v[steady]
    freq = scipy.fft.rfftfreq(nper, 1.0 / fs)
    inband = (freq >= RATIO_BAND_HZ[0]) & (freq <= min(RATIO_BAND_HZ[1], 0.45 * fs))
    window = scipy.signal.get_window("hann", nper)
    norm = 2.0 / (fs * np.sum(window**2))  # one-sided PSD scaling
    speeds, counts, Sik, Sjk, scale = [], [], [], [], []
    for g in np.unique(group):
        chosen = starts[group == g]
        if chosen.size < RATIO_MIN_WINDOWS:
            continue
        seg = np.stack([a[:, s : s + nper] for s in chosen])  # (w, q, nper)
        seg = seg - seg.mean(axis=-1, keepdims=True)
        X = scipy.fft.rfft(seg * window, axis=-1)[..., inband]  # (w, q, nf)
        S = norm * np.einsum("wif,wjf->ijf", X, np.conj(X)) / chosen.size  # S_ij = E X_i X_j*
        n = chosen.size
        rows_ik, rows_jk, rows_scale = [], [], []
        for i, j, k in pairs:
            rho = S[i, k] / np.where(S[j, k] != 0, S[j, k], 1.0)
            # S_ee of e = y_i - rho y_j, floored: the model's own misfit at least
            s_ee = S[i, i].real - 2 * np.real(np.conj(rho) * S[i, j]) + np.abs(rho) ** 2 * S[j, j]
            s_ee = np.maximum(s_ee.real, 1e-3 * S[i, i].real)
            # rho fitted to the same n windows leaves n - 1 of them to the noise;
            # a running mean over neighbouring bins steadies the weights
            s_ee = scipy.ndimage.uniform_filter1d(s_ee * n / (n - 1), SMOOTH_BINS, mode="nearest")
            coh = np.abs(S[j, k]) ** 2 / (S[j, j].real * S[k, k].real)
            sc = np.sqrt(s_ee * S[k, k].real / n)
            rows_ik.append(S[i, k])
            rows_jk.append(S[j, k])
            rows_scale.append(np.where(coh >= RATIO_MIN_COHERENCE, sc, 0.0))
        speeds.append(float(np.mean(mean_v[group == g])))
        counts.append(n)
        Sik.append(rows_ik)
        Sjk.append(rows_jk)
        scale.append(rows_scale)
    if not speeds:
        return None
    return ChannelRatios(
        freq_hz=freq[inband],
        speeds_m_s=np.array(speeds),
        n_windows=np.array(counts),
        pairs=pairs,
        S_ik=np.array(Sik),
        S_jk=np.array(Sjk),
        scale=np.array(scale),
        sensors=tuple(names),
        wheelbase_m=float(wheelbase_m),
    )
