"""Does a channel's spectrum have the shape its FRF gives it? The misfit of an FRF to a drive.

Through the right FRF a channel's periodogram is noise plus a road spectrum
seen through the car, ``E P_k = sigma^2 + |Hyr1_k|^2 fs G_d(f_k / |v|) / (2 |v|)``
with ``G_d`` a power law (ISO 8608), averaged over the speeds the window
holds; through another car's FRF the body's
modes sit at other frequencies, and the power law cannot take the
difference up: the periodogram over the model, averaged per half
octave, departs from one where the modes are. With one channel the noise
fit (Whittle's) absorbs much of a wrong FRF into the road's level and
slope, so the noise it leaves says little (measured: 2-10 % of the
variance through the car's own FRF and through another's alike); the
shape does.

:func:`spectral_misfit`: on the :data:`MISFIT_WINDOWS` steadiest windows
of :data:`MISFIT_WINDOW_S` each, the model fitted by Whittle's likelihood
between :data:`MISFIT_BAND_HZ` (the body's and the axles' modes, below the
engine's firing frequencies), and the misfit

.. math::

    D = \\Big(\\frac{1}{B} \\sum_b \\log^2 \\bar r_b\\Big)^{1/2},
    \\qquad \\bar r_b = \\operatorname{mean}_{k \\in b} P_k / \\lambda_k,

over the ``B`` half-octave bands ``b`` (the mean over every window's bins
in the band). Its null value is the scatter of ``bar r_b`` alone, about
``(B^{-1} \\sum_b 1 / N_b)^{1/2}`` for ``N_b`` bins per band.
"""

from __future__ import annotations

import numpy as np

from ..model.frf import FRF, time_shift_frf
from ..threads import one_blas_thread
from .whittle import fit_whittle

__all__ = ["MISFIT_BAND_HZ", "MISFIT_WINDOWS", "MISFIT_WINDOW_S", "spectral_misfit"]

#: Band of the misfit (Hz): the body's modes and the axles' up to where an
#: engine's firing frequency may begin.
MISFIT_BAND_HZ = (0.5, 8.0)
#: Length of each window (s) and the number of the steadiest used.
MISFIT_WINDOW_S = 20.48
MISFIT_WINDOWS = 6
#: Quantiles of a window's speed its model is averaged over (a speed that varies
#: within the window smears the front-rear notches).
SPEED_QUANTILES = (0.0625, 0.1875, 0.3125, 0.4375, 0.5625, 0.6875, 0.8125, 0.9375)
#: Bands per octave.
BANDS_PER_OCTAVE = 2
#: Variance of a band's log-mean times its count of bins without misfit: the
#: Hann window's neighbouring bins are correlated, so above one.
NULL_SCALE = 1.5


def _windows(v: np.ndarray, win: int) -> list[slice]:
    """The :data:`MISFIT_WINDOWS` windows of ``win`` samples whose speed changes least."""
    n = v.size
    starts = range(0, max(1, n - win + 1), win)
    windows = [slice(k, min(n, k + win)) for k in starts]

    def _variation(w):
        return float(np.ptp(v[w]) / max(abs(np.mean(v[w])), 1e-9))

    return sorted(windows, key=_variation)[:MISFIT_WINDOWS]


def spectral_misfit(
    accel: np.ndarray, fs_hz: float, speed_m_s: np.ndarray, frf: FRF, sensors
) -> dict[str, float] | None:
    """Each channel's misfit ``D`` to its FRF's shape (module docstring).

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2), finite.
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : ndarray, shape (n,)
        Signed speed (m/s), of one sign.
    frf : FRF
        The FRF (one track: two contacts).
    sensors : sequence of str
        The rows of ``accel``.

    Returns
    -------
    dict of str to float or None
        ``D`` per channel; ``None`` for a full car's FRF or a record with no
        bin in the band.
    """
    if len(frf.contacts) != 2:
        return None
    y = np.asarray(accel, dtype=float)
    v = np.broadcast_to(np.asarray(speed_m_s, dtype=float), y.shape[-1:])
    win = min(y.shape[1], int(round(MISFIT_WINDOW_S * fs_hz)))
    taper = np.hanning(win)
    n_eff = float(np.sum(taper**2))
    f = np.fft.rfftfreq(win, 1.0 / fs_hz)
    lo, hi = max(MISFIT_BAND_HZ[0], frf.band_hz[0]), min(MISFIT_BAND_HZ[1], frf.band_hz[1])
    use = (f >= lo) & (f <= hi) & (f > 0)
    if np.count_nonzero(use) < 8:
        return None
    fu = f[use]
    bands = np.floor(BANDS_PER_OCTAVE * np.log2(fu / lo)).astype(int)
    Hyr = frf.response(fu, tuple(sensors))
    out = {}
    for c, name in enumerate(sensors):  # loop over channels
        periodograms, shapes, log_ns, starts = [], [], [], []
        for w in _windows(v, win):  # the steadiest windows
            seg = y[c, w]
            if seg.size < win:
                continue
            speed = float(np.mean(v[w]))
            P = np.abs(np.fft.rfft((seg - np.mean(seg)) * taper)[use]) ** 2 / n_eff
            shape = np.zeros(fu.size)
            for u in np.quantile(v[w], SPEED_QUANTILES):  # the window's speeds, weighted alike
                h1 = time_shift_frf(Hyr[c : c + 1], fu, frf.wheelbase_m, float(u))[0]
                shape += np.abs(h1) ** 2 * fs_hz / (2 * abs(u)) * (fu / abs(u) / 0.1) ** -2.0
            shape /= len(SPEED_QUANTILES)
            road = float(np.median(P / shape))
            periodograms.append(P)
            shapes.append(shape)
            log_ns.append(np.log(fu / abs(speed) / 0.1))
            starts.append((np.log(max(np.quantile(P, 0.1), 1e-300)), np.log(road), 2.0))
        ratios = []
        if periodograms:  # every window's fit at once
            shape, log_n, P = np.array(shapes), np.array(log_ns), np.array(periodograms)
            with one_blas_thread():
                x, _ = fit_whittle(shape, log_n, P, np.array(starts))
            lam = np.exp(x[:, :1]) + shape * np.exp(x[:, 1:2] - (x[:, 2:3] - 2.0) * log_n)
            ratios = list(P / lam)
        if not ratios:
            continue
        r = np.stack(ratios)  # (windows, bins)
        groups = [bands == b for b in np.unique(bands)]
        means = np.array([np.mean(r[:, g]) for g in groups])
        counts = np.array([r.shape[0] * np.count_nonzero(g) for g in groups])
        # each band's log-mean less its scatter without misfit (1 / N_b of an exponential)
        out[name] = float(np.sqrt(max(0.0, np.mean(np.log(means) ** 2 - NULL_SCALE / counts))))
    return out or None
