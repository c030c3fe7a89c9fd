r"""Design of the streaming inverse filter: the finite-lag Wiener smoother.

The offline estimator maps the channels to the rear track with the
per-frequency gain (:func:`roadfrf.estimation.kernel.wiener_gain`)

.. math::

    \hat R_1(\omega) = \sum_c G_c(\omega) Y_c(\omega), \qquad
    G_c = \frac{P\,\bar h_c}{(1 + P g)\,\sigma_c},

``h_c = Hyr1_c / sigma_c``, ``g = sum |h_c|^2``, ``P`` the road's power per
sample. Its impulse response is long: the road's energy sits in the longest
waves, where ``G ~ 1 / w^2`` and the band edge is sharp. Truncating it to a
few seconds and tapering it (the ``"tapered"`` design) loses most of the
accuracy: 15-20 % error against 4-5 % offline on the paper's scenario. The
taps are instead the *best* filter of the allowed support: with ``D`` future
lags (the delay) and ``D_p`` past lags,
``e[k] = sum_c sum_{j=-D}^{D_p} w_c[j] y_c[k - j]`` minimises
``E (r[k] - e[k])^2`` under the model ``y = h * r + n`` (white unit noise),
the block-Toeplitz normal equations

.. math::

    \Pi\Big[\bar h_c P \sum_{c'} h_{c'} W_{c'} + W_c\Big]
    = \Pi\big[\bar h_c P\big],

``Pi`` keeping the lags ``-D..D_p`` of an inverse FFT. They are solved by
conjugate gradients with FFT products, preconditioned by the unconstrained
inverse ``(I + h-bar P h^T)^-1 = I - h-bar P h^T / (1 + P g)``
(Sherman-Morrison per bin). As ``D, D_p -> inf`` the taps tend to the
offline gain. Only the future lags cost delay, so the past support is longer:
past data pin the long waves down at no latency.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import scipy.fft

from ...limits import check_option
from ...model.frf import FRF
from ..kernel import EVALUATION_BAND_M, bands, wiener_gain
from .statistics import RoadStatistics

__all__ = ["DESIGNS", "DESIGN_RTOL", "TAPER_FRACTION", "InverseFilter", "design_filter"]

Design = Literal["wiener", "tapered"]
DESIGNS: tuple[Design, ...] = ("wiener", "tapered")
#: Relative residual of the normal equations at which the design stops.
DESIGN_RTOL = 1e-6
#: The ``"tapered"`` design's cosine ramp, as a fraction of each side's lags.
TAPER_FRACTION = 0.25


@dataclass(frozen=True, eq=False)
class InverseFilter:
    """FIR taps mapping the channels to the rear track.

    ``taps[c, m]`` multiplies ``y_c[k - (m - future_n)]`` in the estimate
    of ``r[k]``: lags ``-future_n .. past_n``; run causally, the output is
    delayed by ``future_n`` samples. Units m per m/s^2.
    """

    taps: np.ndarray
    future_n: int
    past_n: int
    speed_m_s: float
    version: int
    iterations: int = 0
    converged: bool = True
    whitened: np.ndarray | None = field(default=None, repr=False)  # taps sigma: the unknowns


def _two_sided_taper(future_n: int, past_n: int, fraction: float) -> np.ndarray:
    """One on the middle lags, a half-cosine to zero over ``fraction`` of each side's lags."""
    lags = np.arange(-future_n, past_n + 1, dtype=float)
    side = np.where(lags < 0, future_n, past_n).astype(float)
    ramp = np.maximum(fraction * side, 1.0)
    x = np.clip((side + 1 - np.abs(lags)) / ramp, 0.0, 1.0)
    return 0.5 * (1 - np.cos(np.pi * x))


def design_filter(
    statistics: RoadStatistics,
    fs_hz: float,
    speed_m_s: float,
    frf: FRF,
    sensors: tuple[str, ...],
    *,
    future_n: int,
    past_n: int,
    design: Design = "wiener",
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
    start: InverseFilter | None = None,
    rtol: float = DESIGN_RTOL,
) -> InverseFilter:
    """The finite-lag inverse filter of the module docstring, for one speed.

    Parameters
    ----------
    statistics : RoadStatistics
        Noise and road spectrum.
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : float
        Signed speed the filter is for (m/s).
    frf : FRF
        Calibrated FRF.
    sensors : tuple of str
        Channels, in the order of the taps' rows.
    future_n, past_n : int
        Lags on each side (samples); ``future_n`` is the delay.
    design : {"wiener", "tapered"}
        The finite-lag Wiener smoother (conjugate gradients), or the offline
        gain's impulse response truncated to the lags and tapered.
    band_m : (float, float) or None
        Road's band of waves (m); ``None``: no such limit.
    start : InverseFilter, optional
        A nearby filter to start the iteration from.
    rtol : float
        Relative residual of the normal equations at which to stop.

    Returns
    -------
    InverseFilter
        Taps in m per m/s^2 on lags ``-future_n .. past_n``.
    """
    check_option("design", design, DESIGNS)
    q = len(sensors)
    n_taps = future_n + past_n + 1
    nd = scipy.fft.next_fast_len(4 * n_taps, real=True)  # fine grid: P resolved, little aliasing
    f = scipy.fft.rfftfreq(nd, 1.0 / fs_hz)
    _, inband = bands(f, frf, speed_m_s, band_m)
    sigma = statistics.noise_std_m_s2
    sigma = np.where(sigma > 0, sigma, np.finfo(float).tiny)
    v = abs(speed_m_s)
    h = np.zeros((q, f.size), dtype=complex)
    h[:, inband] = frf.track_response(f[inband], speed_m_s, sensors) / sigma[:, None]
    g = np.sum(np.abs(h) ** 2, axis=0)
    G_d = np.interp(
        f[inband] / v, statistics.n_cycles_m, statistics.road_psd_m3, left=0.0, right=0.0
    )
    P = np.zeros(f.size)
    P[inband] = fs_hz * G_d / (2.0 * v)  # road power per sample, P(f) = f_s G_d(f / |v|) / (2 |v|)
    lags = np.arange(-future_n, past_n + 1) % nd

    def _spectrum(w: np.ndarray) -> np.ndarray:  # taps on lags -D..D_p -> rfft on the fine grid
        x = np.zeros((q, nd))
        x[:, lags] = w.reshape(q, n_taps)
        return scipy.fft.rfft(x, axis=-1)

    def _restrict(W: np.ndarray) -> np.ndarray:  # Pi: inverse FFT, keep the lags of the support
        return scipy.fft.irfft(W, n=nd, axis=-1)[:, lags].ravel()

    gain = wiener_gain(g, P)  # unconstrained Wiener solution: W_c = conj(h_c) P / (1 + P g)
    if design == "tapered":
        taper = np.tile(_two_sided_taper(future_n, past_n, TAPER_FRACTION), q)
        w = (_restrict(np.conj(h) * gain) * taper).reshape(q, n_taps)
        return InverseFilter(
            w / sigma[:, None], future_n, past_n, float(speed_m_s), statistics.version, 0, True, w
        )

    def _normal(w: np.ndarray) -> np.ndarray:  # Pi[(I + conj(h) P h^T) W]
        W = _spectrum(w)
        return _restrict(np.conj(h) * (P * np.sum(h * W, axis=0)) + W)

    def _precondition(x: np.ndarray) -> np.ndarray:  # Pi[(I + conj(h) P h^T)^-1 X], per bin
        X = _spectrum(x)
        return _restrict(X - np.conj(h) * (gain * np.sum(h * X, axis=0)))

    rhs = _restrict(np.conj(h) * P)  # R_{y_c r}[-j]
    if start is not None and start.whitened is not None and start.whitened.shape == (q, n_taps):
        x0 = start.whitened.ravel()
    else:
        x0 = _precondition(rhs)  # the truncated offline gain
    w, iterations, converged = _pcg(_normal, _precondition, rhs, x0, rtol)
    w = w.reshape(q, n_taps)
    return InverseFilter(
        w / sigma[:, None],
        future_n,
        past_n,
        float(speed_m_s),
        statistics.version,
        iterations,
        converged,
        w,
    )


def _pcg(apply_a, apply_m, b: np.ndarray, x: np.ndarray, rtol: float, maxiter: int = 2000):
    """Preconditioned conjugate gradients for ``A x = b``, ``A`` and ``M`` positive definite.

    Written out instead of :func:`scipy.sparse.linalg.cg` for its inner
    products only, taken as ``np.sum(a * b)``: a BLAS ``dot`` on long
    vectors is multi-threaded and, on a loaded machine, slower than the
    FFTs around it. Stops when ``||b - A x|| <= rtol ||b||``; returns
    ``x``, the iterations and whether it converged.
    """
    b_norm = np.sqrt(np.sum(b * b))
    if b_norm == 0:
        return np.zeros_like(b), 0, True
    r = b - apply_a(x)
    z = apply_m(r)
    p = z.copy()
    rz = np.sum(r * z)
    for k in range(maxiter):  # iterations of the solver, not samples or bins
        if np.sqrt(np.sum(r * r)) <= rtol * b_norm:
            return x, k, True
        Ap = apply_a(p)
        alpha = rz / np.sum(p * Ap)
        x = x + alpha * p
        r = r - alpha * Ap
        z = apply_m(r)
        rz_new = np.sum(r * z)
        p = z + (rz_new / rz) * p
        rz = rz_new
    return x, maxiter, bool(np.sqrt(np.sum(r * r)) <= rtol * b_norm)
