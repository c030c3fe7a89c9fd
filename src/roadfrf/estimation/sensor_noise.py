"""The noise of a channel its own filter has cut: estimated on the channel with the filter undone.

A channel low-passed by its sensor holds no noise above the corner, where
the one-channel noise fit (:func:`roadfrf.estimation.noise.single_channel_noise`)
decides it, and below it the road dominates: fitted above, the noise comes
out near zero and the inverse stops regularising; fitted below, the road's
misfit reads as noise. The filter scales road and noise alike, so the
channel with the fitted gain ``|B(f)|^2 = 1 / (1 + (f / f_c)^(2 N))``
(:func:`roadfrf.estimation.sensor_band.fit_roll_off`) divided out,

.. math::

    \\tilde Y(f) = Y(f) / |B(f)|, \\qquad |B(f)|^2 \\ge 10^{-\\text{EQUALISED\\_DB} / 10},

has the noise it had before the filter up to where the gain falls
:data:`EQUALISED_DB` below one, or the channel to :data:`FLOOR_MARGIN` times
its resolution's floor ``q^2 / 12`` (rounding after the filter is not
divided out): :func:`equalised_noise` estimates it there,
as the estimate would (one block, or the varying-speed drive's windows),
bounded below by each channel's resolution. A channel whose band a
resonance ends keeps the FRF's whole band for its noise: cut below the
resonance, the road would be all it holds.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.fft

from ..model.frf import FRF
from .blocks import block_noise
from .ends import detrend
from .sensor_band import SensorBand
from .spatial import drive_noise

__all__ = ["EQUALISED_DB", "equalised_noise"]

#: Depth (dB) of the fitted filter's gain down to which it is divided out.
EQUALISED_DB = 45.0
#: Nor beyond where the filtered channel's power, averaged over this width
#: (Hz), falls below this many times its resolution's white floor.
FLOOR_WINDOW_HZ = 0.5
FLOOR_MARGIN = 10.0


def equalised_noise(
    sensor: SensorBand,
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: np.ndarray,
    frf: FRF,
    sensors: tuple[str, ...],
    *,
    band_m: tuple[float, float] | None,
    varying: bool,
    measured: np.ndarray | None = None,
) -> np.ndarray | None:
    """Each channel's noise (m/s^2) with the roll-offs ``sensor`` found divided out; ``None``.

    Parameters
    ----------
    sensor : SensorBand
        What the channels show.
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : ndarray, shape (n,)
        Signed speed per sample (m/s).
    frf : FRF
        The FRF as calibrated (its trusted band not cut by ``sensor``).
    sensors : tuple of str
        Names of the rows.
    band_m : (float, float) or None
        Band of waves (m).
    varying : bool
        The speed varies: the noise of :func:`roadfrf.estimation.spatial.drive_noise`,
        else of one block.
    measured : ndarray of bool, shape (n,), optional
        Which samples are measurements.

    Returns
    -------
    ndarray, shape (q,) or None
        ``max(sigma_c, q_c / sqrt(12))``; ``None`` when the channels carry
        road to the record's top (the estimate's own noise then stands). A
        channel with a resonance and no roll-off is taken as it is, its noise
        over the FRF's whole band (the resonance only adds to it).
    """
    if sensor.top_hz is None:
        return None
    y = np.array(accel, dtype=float)
    n = y.shape[1]
    f = scipy.fft.rfftfreq(n, 1.0 / fs_hz)
    tops = []
    for row, c in zip(y, sensor.channels, strict=True):
        if c.corner_hz is None:
            continue
        gain2 = 1.0 / (1.0 + (f / c.corner_hz) ** (2 * c.order))
        spectrum = scipy.fft.rfft(row - np.mean(row))
        # not where the filtered channel is down to its rounding's floor, n q^2 / 12 per bin
        width = max(1, int(round(FLOOR_WINDOW_HZ * n / fs_hz)))
        power = np.convolve(np.abs(spectrum) ** 2, np.ones(width) / width, mode="same")
        above = power > FLOOR_MARGIN * n * c.noise_floor_m_s2**2
        keep = (gain2 >= 10.0 ** (-EQUALISED_DB / 10.0)) & np.minimum.accumulate(above)
        spectrum[keep] /= np.sqrt(gain2[keep])
        spectrum[~keep] = 0.0
        row[:] = scipy.fft.irfft(spectrum, n=n)
        tops.append(float(f[np.flatnonzero(keep)[-1]]) if np.any(keep) else c.corner_hz)
    top = min([*tops, frf.band_hz[1]])
    within = dataclasses.replace(frf, band_hz=(frf.band_hz[0], max(top, frf.band_hz[0])))
    v = np.asarray(speed_m_s, dtype=float)
    if varying:
        sigma = drive_noise(detrend(y), fs_hz, v, within, sensors, band_m=band_m, measured=measured)
    else:
        sigma = block_noise(y, fs_hz, float(np.mean(v)), within, sensors, band_m=band_m)
    return np.maximum(sigma, sensor.noise_floor_m_s2)
