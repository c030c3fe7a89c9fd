"""What a calibration's error does to a road estimate: the calibration modes.

A drawn parameter error
``dtheta ~ N(0, Sigma)`` changes the FRF by ``dH_c(f) = sum_k dH_c /
dtheta_k dtheta_k``, and the Wiener estimate ``R_hat = sum_c K_c Y_c`` of
the road, made with the calibrated FRF, by the first-order

.. math::

    \\Delta R(f) = -\\sum_c K_c(f)\\, dH_{1,c}(f)\\, \\hat R(f), \\qquad
    K_c = \\frac{S g}{S g + n} \\frac{\\bar h_c}{g \\sigma_c}, \\quad
    h_c = \\frac{H_{1,c}}{\\sigma_c}, \\quad g = h^H h,

``H_1`` the time-shift combination of one track (:func:`roadfrf.model.frf.time_shift_frf`),
``S`` and ``n`` the road spectrum and whitened noise power the inversion
used (:mod:`roadfrf.estimation.kernel`). With ``Sigma = sum_k d_k d_k^T`` (its
principal directions ``d_k = sqrt(lambda_k) u_k``) the error is ``sum_k z_k
Delta r_k`` with ``z ~ N(0, I)`` and ``Delta r_k`` the inverse FFT of
``Delta R`` for ``dtheta = d_k``: :func:`calibration_modes` gives these
profiles, and :class:`roadfrf.estimation.posterior.Posterior` adds them to each draw
with one ``z`` per draw, shared by every segment and frequency (and every
stretch of a drive), as one calibration's error is. ``dH / dtheta`` along
``d_k`` is a central difference of the model's FRF.
"""

from __future__ import annotations

import numpy as np
import scipy.fft

from ..model.frf import FRF, time_shift_frf
from .kernel import pad_length

__all__ = ["calibration_modes"]


def calibration_modes(
    inversion,
    frf: FRF,
    sensors: tuple[str, ...],
    speed_m_s: float,
    fs_hz: float,
    n_samples: int,
) -> np.ndarray | None:
    """The estimate's change along each principal direction of the calibration's error.

    ``Delta R_k(f) = -S g / (S g + n) (h^H dh_k) / g R_hat(f)`` on the
    inverted bins (the module docstring), ``dh_k = dH_{1,k} / sigma``, and
    ``Delta r_k`` its inverse FFT on the block's grid, as the estimate was
    made.

    Parameters
    ----------
    inversion : roadfrf.estimation.kernel.Inversion
        The Wiener inversion of the block (with its ``road_psd``).
    frf : FRF
        The FRF it inverted, with its ``covariance``.
    sensors : tuple of str
        Its channels.
    speed_m_s : float
        Signed speed of the block (m/s).
    fs_hz : float
        Sampling rate (Hz).
    n_samples : int
        Samples of the block.

    Returns
    -------
    ndarray, shape (m, n_samples), or None
        ``Delta r_k`` (m), one per principal direction; ``None`` when the
        FRF carries no covariance or the inversion is not a Wiener estimate.
    """
    cov = getattr(frf, "covariance", None)
    if cov is None or inversion.road_psd is None:
        return None

    f = np.asarray(inversion.freq_hz, dtype=float)
    n = int(n_samples)
    n_fft = pad_length(n, fs_hz)
    bins = np.rint(f * n_fft / fs_hz).astype(int)
    sigma = np.asarray(inversion.noise_std_m_s2, dtype=float)[:, None]
    h = frf.track_response(f, speed_m_s, sensors) / sigma
    g = np.sum(np.abs(h) ** 2, axis=0)
    S = np.asarray(inversion.road_psd, dtype=float)
    dH = cov.sensitivity(f, sensors, frf.wheelbase_m)  # (m, q, 2, nf)
    if dH.shape[0] == 0:
        return None
    dh = time_shift_frf(dH.reshape(-1, 2, f.size), f, frf.wheelbase_m, speed_m_s)
    dh = dh.reshape(dH.shape[0], len(sensors), f.size) / sigma
    with np.errstate(divide="ignore", invalid="ignore"):
        gain = np.where(g > 0, S / (S * g + float(n)), 0.0)  # S g / (S g + n) / g
    dR = -gain * np.einsum("qf,mqf->mf", h.conj(), dh) * np.asarray(inversion.R1)
    full = np.zeros((dR.shape[0], n_fft // 2 + 1), dtype=complex)
    full[:, bins] = dR
    return scipy.fft.irfft(full, n=n_fft, axis=-1)[:, :n]
