"""Varying speed: the road in distance, the car in time, one linear inverse problem.

A car's FRF takes contact displacement to acceleration in *time*; the road
is a function of *distance*. At a speed ``v(t)`` that varies, the rear
contact follows ``r(x(t))`` and the front ``r(x(t) + L)``, with
``x(t) = int v dt``, so the drive is

.. math::

    y_c(t_k) = \\sum_{j \\in \\{\\text{rear}, \\text{front}\\}}
        \\big[h_{cj} * r(x(\\cdot) + d_j)\\big](t_k) + e_c(t_k),
    \\qquad d_{\\text{rear}} = 0,\\; d_{\\text{front}} = L,

linear in ``r``. The road is put on a uniform distance grid (linear
interpolation to each contact's positions, the sparse matrices ``I_j``),
the convolutions are done by FFT with ``H`` restricted to the FRF's
trusted band below :data:`~roadfrf.estimation.blocks.USABLE_NYQUIST_FRACTION` of
Nyquist (the mask ``M``), the noise is white with std ``sigma_c`` per
channel (``Sigma``), and the road a Gaussian stationary process of
one-sided PSD ``G_d(n)``: on the grid its covariance ``C`` is circulant
with eigenvalues ``G_d(n_k) / (2 dx)``. The posterior mean is

.. math::

    \\hat r = C^{1/2} w, \\qquad
    (I + \\Phi^T \\Phi)\\, w = \\Phi^T \\Sigma^{-1/2} y, \\qquad
    \\Phi = \\Sigma^{-1/2} S F^{-1} M H F I\\, C^{1/2},

solved by conjugate gradients with ``Phi`` applied by FFTs and sparse
products, never formed (``S`` keeps the recorded samples). At a constant
speed this is the Wiener filter of :mod:`roadfrf.estimation.kernel`; at a varying
speed it keeps each moment's own speed and the exact front-rear delay,
where windows inverted at their mean speed do not (those misread a car
pulling away or braking by 20-140 % of IRI).

The ends. A record starts with the car moving, in a state set by the road
before it. The model includes that road: its time axis starts
:data:`PRE_S` earlier, at the first sample's speed, with no data there, so
the first samples are explained by the road the car came over rather than
by the record's own first metres. After the last sample nothing is
needed. Samples that were not measured (bridged across dropped samples on
import) are left out of ``S`` likewise.

The prior. ``G_d(n) = G_0 (n / n_0)^{-w}`` (an ISO 8608 power law, flat
beyond :data:`LONGEST_PRIOR_WAVE_M`), fitted in log-log to the road
spectrum the Wiener filter takes from the data
(:func:`roadfrf.estimation.blocks.block_road_spectrum`) on windows of the drive,
each at its own mean speed and noise. The noise is each sample's own,
``Sigma = diag(sigma_c(t_k)^2)``, from the windows around it
(:func:`roadfrf.estimation.local_noise.local_noise`): what a real car adds
changes along a drive, and one level per file would make a stretch's
estimate depend on how much of the drive the file holds. The prior's
windows are taken where every sample was measured when the drive allows.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.fft
import scipy.sparse
import scipy.sparse.linalg

from ..errors import InputError
from ..model.frf import FRF, time_shift_frf
from ..threads import one_blas_thread
from .blocks import USABLE_NYQUIST_FRACTION, block_noise, block_road_spectrum, narrowed_band_m
from .ends import detrend
from .kernel import BAND_EDGE_TOLERANCE, EVALUATION_BAND_M
from .local_noise import local_noise, noise_changes
from .posterior_spatial import PerturbationSolver

__all__ = [
    "PRE_S",
    "GRID_OVERSAMPLING",
    "LONGEST_PRIOR_WAVE_M",
    "PRIOR_WINDOW_S",
    "RoadPrior",
    "SpatialInversion",
    "drive_noise",
    "road_prior",
    "invert_spatial",
]

#: Time modelled before the first sample, at its speed (s): the car's state
#: there is the response to this road (the body's slowest mode decays in
#: well under 5 s).
PRE_S = 5.0
#: Step of the distance grid as a fraction of the shortest wave the data show
#: at the top speed (``|v|max / (0.4 fs)``): a quarter, the band held twice over.
GRID_OVERSAMPLING = 0.25
#: Waves longer than this have the prior's PSD at this wavelength (m).
LONGEST_PRIOR_WAVE_M = 100.0
#: Least noise a channel is taken to have, as a fraction of its RMS: a floor for
#: sensor and model error when a record's band holds no noise floor to see (a 20 Hz
#: body channel's estimate is 0.003 % of its RMS; measured IRI per 100 m / truth
#: there: the inverse blew up without a floor, 0.93-1.18 with 0.5 %, 0.92-0.95
#: with 1 %, 0.91-0.93 with 2 %, against 0.93 by the constant-speed Wiener filter).
NOISE_FLOOR = 0.01
#: Windows the prior's road spectrum is estimated on (s).
PRIOR_WINDOW_S = 20.48
#: Windows the noise is the median of.
NOISE_WINDOWS = 9
#: Reference spatial frequency of the power law (cycles/m), as ISO 8608's.
REFERENCE_CYC_M = 0.1
#: Relative residual at which conjugate gradients stop, and their most iterations.
CG_RTOL = 1e-6
CG_MAXITER = 2000


@dataclass(frozen=True)
class RoadPrior:
    """A power-law road spectrum ``G_d(n) = G_0 (n / n_0)^-w``.

    Attributes
    ----------
    psd_m3 : float
        ``G_0`` at ``n_0 = 0.1`` cycles/m (m^2 per cycle/m).
    exponent : float
        ``w``.
    """

    psd_m3: float
    exponent: float

    def psd(self, wavenumber_cyc_m) -> np.ndarray:
        """``G_d(n)`` (m^2 per cycle/m), flat below ``1 / LONGEST_PRIOR_WAVE_M``.

        Parameters
        ----------
        wavenumber_cyc_m : array_like
            Spatial frequencies (cycles/m), >= 0.

        Returns
        -------
        ndarray
            The one-sided PSD.
        """
        n = np.maximum(np.asarray(wavenumber_cyc_m, dtype=float), 1.0 / LONGEST_PRIOR_WAVE_M)
        return self.psd_m3 * (n / REFERENCE_CYC_M) ** (-self.exponent)


@dataclass(frozen=True, eq=False)
class SpatialInversion:
    """The road of a varying-speed drive and how it was obtained.

    Attributes
    ----------
    elevation_m : ndarray, shape (n,)
        Rear-track elevation at each sample (m), in ``band_m``.
    noise_std_m_s2 : ndarray, shape (q,)
        Noise of each channel (m/s^2), the median over the samples.
    prior : RoadPrior
        The road spectrum assumed.
    noise_changes_s : list of float
        Times (s, on the record's clock) where the noise changes along the drive
        (:func:`roadfrf.estimation.local_noise.noise_changes`).
    noise_range_m_s2 : ndarray, shape (q, 2)
        Least and greatest noise of each channel along the drive (m/s^2).
    iterations : int
        Conjugate-gradient iterations.
    grid_step_m : float
        Step of the distance grid (m).
    band_m : (float, float) or None
        The band of waves the profile holds, its short end narrowed to what
        the rate resolves at the top speed.
    solver : PerturbationSolver or None
        The operator it was solved with, to draw its posterior
        (:class:`roadfrf.estimation.posterior_spatial.SpatialPosterior`).
    """

    elevation_m: np.ndarray
    noise_std_m_s2: np.ndarray
    prior: RoadPrior
    noise_changes_s: list
    noise_range_m_s2: np.ndarray
    iterations: int
    grid_step_m: float
    band_m: tuple[float, float] | None
    solver: PerturbationSolver | None = field(default=None, repr=False)


def _travel_m(v: np.ndarray, fs_hz: float) -> np.ndarray:
    """``x_k = int_0^{t_k} v dt`` by the trapezoidal rule, ``x_0 = 0``."""
    return np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]))]) / fs_hz


def road_prior(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: np.ndarray,
    frf: FRF,
    sensors: tuple[str, ...],
    noise_std_m_s2: np.ndarray,
    *,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
    measured: np.ndarray | None = None,
) -> RoadPrior:
    """The drive's road spectrum as a power law (module docstring).

    ``log G_d = log G_0 - w log(n / n_0)`` fitted by least squares to the
    windows' positive road-spectrum estimates, each bin weighted by
    ``1 / n`` so that every octave counts alike.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : ndarray, shape (n,)
        Signed speed per sample (m/s).
    frf : FRF
        Calibrated FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.
    noise_std_m_s2 : ndarray, shape (q,) or (q, n)
        Noise of each channel (m/s^2), or of each channel at each sample (a
        window's is then the RMS over it).
    band_m : (float, float) or None
        Road's band of waves (m).
    measured : ndarray of bool, shape (n,), optional
        Which samples are measurements: windows holding others are left out
        while any window is whole.

    Returns
    -------
    RoadPrior
        ``G_0`` and ``w``.
    """
    waves, psds = [], []
    for w in _steady_windows(np.asarray(speed_m_s, dtype=float), fs_hz, measured):
        v_window = float(np.mean(speed_m_s[w]))
        noise = np.asarray(noise_std_m_s2, dtype=float)
        if noise.ndim == 2:  # each sample's: the window's RMS
            noise = np.sqrt(np.mean(noise[:, w] ** 2, axis=1))
        try:
            k, psd = block_road_spectrum(
                accel[:, w], fs_hz, v_window, frf, sensors, noise, band_m=band_m
            )
        except InputError:  # no road wave resolvable in this window
            continue
        waves.append(k[psd > 0])
        psds.append(psd[psd > 0])
    k = np.concatenate(waves) if waves else np.zeros(0)
    if k.size < 8:
        raise InputError(
            "The drive shows no road above its noise at any speed it holds; no profile "
            "can be estimated from it."
        )
    psd = np.concatenate(psds)
    slope, intercept = np.polyfit(np.log(k / REFERENCE_CYC_M), np.log(psd), 1, w=k**-0.5)
    return RoadPrior(float(np.exp(intercept)), float(-slope))


def _steady_windows(
    speed_m_s: np.ndarray, fs_hz: float, measured: np.ndarray | None, most: int | None = None
) -> list[slice]:
    """Windows of :data:`PRIOR_WINDOW_S`, whole where measured, steadiest speed first."""
    n = speed_m_s.size
    win = min(n, int(round(PRIOR_WINDOW_S * fs_hz)))
    starts = [k for k in range(0, n - win // 2, win) if min(n, k + win) - k >= win // 2]
    if measured is not None:
        starts = [k for k in starts if np.all(measured[k : k + win])] or starts
    windows = [slice(k, min(n, k + win)) for k in starts]
    windows = [w for w in windows if abs(float(np.mean(speed_m_s[w]))) >= 1.0]

    def _variation(w):
        return float(np.ptp(speed_m_s[w]) / abs(np.mean(speed_m_s[w])))

    return sorted(windows, key=_variation)[:most]


def drive_noise(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: np.ndarray,
    frf: FRF,
    sensors: tuple[str, ...],
    *,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
    measured: np.ndarray | None = None,
) -> np.ndarray:
    """Each channel's noise: the median over the steadiest windows, each at its own speed.

    :func:`roadfrf.estimation.blocks.block_noise` of a whole drive takes its mean
    speed, which smears the road's response where the speed varies; with one
    channel at 50 Hz or less the Whittle fit then reads that as noise (9 to
    40 times the true noise, measured on a car slowing from 8 to 5 m/s). On
    :data:`NOISE_WINDOWS` windows of :data:`PRIOR_WINDOW_S` with the least
    relative speed change it smears less (2.5 to 10 times); a smeared road
    only adds to what reads as noise, so each channel's noise is the lesser
    of the whole drive's and the windows' median (exact at 100 Hz there).

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2), detrended.
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : ndarray, shape (n,)
        Signed speed per sample (m/s).
    frf : FRF
        Calibrated FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.
    band_m : (float, float) or None
        Road's band of waves (m).
    measured : ndarray of bool, shape (n,), optional
        Which samples are measurements; windows holding others are left out
        while any window is whole.

    Returns
    -------
    ndarray, shape (q,)
        ``sigma_c`` (m/s^2).
    """
    found = []
    for w in _steady_windows(speed_m_s, fs_hz, measured, NOISE_WINDOWS):  # loop over windows
        try:
            found.append(
                block_noise(
                    accel[:, w], fs_hz, float(np.mean(speed_m_s[w])), frf, sensors, band_m=band_m
                )  # fmt: skip
            )
        except InputError:  # no road wave resolvable in this window
            continue
    whole = block_noise(accel, fs_hz, float(np.mean(speed_m_s)), frf, sensors, band_m=band_m)
    if not found:
        return whole
    # a road smeared by the speed only adds to what reads as noise: the lesser is nearer
    return np.minimum(whole, np.median(np.stack(found), axis=0))


def _mix(h: np.ndarray, X: np.ndarray, spec: str) -> np.ndarray:
    """``einsum(spec, h, X)`` for one vector ``X``; for rows ``(k, ...)`` the same sum each.

    The rows' sum over the small axis (contacts or channels) is taken term
    by term in a fixed order, so that a row's numbers do not depend on how
    many rows are stacked with it (the perturbation draws are solved
    together, each as its own run would be).
    """
    if X.ndim == 2:
        return np.einsum(spec, h, X)
    if spec == "cjf,jf->cf":  # (k, 2, nf) -> (k, q, nf), over the contacts
        terms = [h[:, j] * X[:, None, j, :] for j in range(h.shape[1])]
    else:  # "cjf,cf->jf": (k, q, nf) -> (k, 2, nf), over the channels
        terms = [h[c] * X[:, c, None, :] for c in range(h.shape[0])]
    total = terms[0]
    for term in terms[1:]:
        total = total + term
    return total


def _interpolation(positions_m: np.ndarray, origin_m: float, step_m: float, size: int):
    """Sparse linear interpolation from the grid ``origin + k step`` to ``positions``."""
    u = (positions_m - origin_m) / step_m
    i = np.clip(np.floor(u).astype(int), 0, size - 2)
    frac = u - i
    rows = np.repeat(np.arange(positions_m.size), 2)
    cols = np.stack([i, i + 1], axis=1).ravel()
    vals = np.stack([1.0 - frac, frac], axis=1).ravel()
    return scipy.sparse.csr_matrix((vals, (rows, cols)), shape=(positions_m.size, size))


#: Speed classes the preconditioner averages the normal operator over.
PRECONDITIONER_SPEEDS = 16


def _preconditioner(v, sigma_t, frf, sensors, wavenumber, c_sqrt, step, fs_hz, band_hz):
    """``1 / (1 + lambda_k <g(|v| n_k) / |v|> dx fs)``: the normal operator's mean symbol, inverted.

    At a constant speed the normal operator is diagonal in the grid's Fourier
    basis, ``1 + lambda_k g(|v| n_k) dx fs / |v|`` (``fs dx / |v|`` samples per
    grid step, ``g = sum_c |Hyr1_c|^2 / sigma_c^2``). At a varying one its
    symbol changes along the road; the circulant nearest to it is the
    symbol's mean over the road (T. Chan's optimal circulant
    preconditioner), here over :data:`PRECONDITIONER_SPEEDS` classes of
    equally many samples, each at its mean speed and the harmonic mean of
    its samples' noise variances. Samples weigh ``|v| / fs`` metres of road
    each, which cancels the ``1 / |v|``:
    ``<g / |v|>_road = mean_samples(g) / mean_samples(|v|)``.
    """
    lowest_hz, top_hz = band_hz
    speed = np.abs(v)
    order = np.argsort(speed, kind="stable")
    classes = np.array_split(order, min(PRECONDITIONER_SPEEDS, speed.size))
    g_k = np.zeros(wavenumber.size)
    for members in classes:  # loop over speed classes
        v_q = float(np.mean(speed[members]))
        sigma = 1.0 / np.sqrt(np.mean(1.0 / sigma_t[:, members] ** 2, axis=1))
        f_k = v_q * wavenumber
        seen = (f_k >= lowest_hz) & (f_k <= min(frf.band_hz[1], top_hz))
        h1 = time_shift_frf(frf.response(f_k[seen], sensors), f_k[seen], frf.wheelbase_m, v_q)
        g_k[seen] += members.size * np.sum(np.abs(h1 / sigma[:, None]) ** 2, axis=0)
    g_k /= speed.size
    return 1.0 / (1.0 + c_sqrt**2 * g_k * step * fs_hz / float(np.mean(speed)))


def invert_spatial(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: np.ndarray,
    frf: FRF,
    sensors: tuple[str, ...],
    *,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
    noise_std_m_s2: np.ndarray | None = None,
    prior: RoadPrior | None = None,
    measured: np.ndarray | None = None,
    noise_floor_m_s2: np.ndarray | None = None,
    start_s: float = 0.0,
) -> SpatialInversion:
    """Rear-track elevation of a drive at varying speed (module docstring).

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : ndarray, shape (n,)
        Signed speed per sample (m/s), of one sign, non-zero.
    frf : FRF
        Calibrated FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.
    band_m : (float, float) or None
        Road's band of waves the profile keeps (m); ``None``: all the grid holds.
    noise_std_m_s2 : ndarray, shape (q,), optional
        Known noise (m/s^2), one level per channel; each sample's own
        (:func:`roadfrf.estimation.local_noise.local_noise`) when omitted.
    prior : RoadPrior, optional
        Known road spectrum; fitted to the drive when omitted.
    measured : ndarray of bool, shape (n,), optional
        Which samples are measurements; the others (bridged across dropped
        samples) are left out of the fit (``S`` keeps only the measured
        ones), and the road there follows from its neighbours and the prior.
    noise_floor_m_s2 : ndarray, shape (q,), optional
        Least noise of each channel (m/s^2, its resolution's,
        :mod:`roadfrf.estimation.sensor_band`) the estimate is bounded by.
    start_s : float
        Time of the first sample on the record's clock (s): the local
        noise's windows are placed on that clock.

    Returns
    -------
    SpatialInversion
        The elevation at each sample and what it took.
    """
    v = np.asarray(speed_m_s, dtype=float)
    keep_mask = None if measured is None else np.asarray(measured, dtype=bool)
    y = detrend(np.asarray(accel, dtype=float), measured=keep_mask)
    q, n = y.shape
    top_hz = USABLE_NYQUIST_FRACTION * fs_hz
    changes = []
    if noise_std_m_s2 is None:  # each sample's, from the windows around it
        sigma_t, windows = local_noise(
            y, fs_hz, v, frf, sensors, start_s=start_s, band_m=band_m, measured=measured
        )
        changes = noise_changes(windows)
        if noise_floor_m_s2 is not None:  # never below the channel's resolution
            sigma_t = np.maximum(sigma_t, np.asarray(noise_floor_m_s2, dtype=float)[:, None])
    else:  # no channel is cleaner than NOISE_FLOOR of its RMS (sensor and model error)
        noise = np.asarray(noise_std_m_s2, dtype=float)
        sigma = np.maximum(noise, NOISE_FLOOR * np.sqrt(np.mean(y**2, axis=1)))
        sigma_t = np.repeat(sigma[:, None], n, axis=1)
    noise = np.median(sigma_t, axis=1)
    if prior is None:
        prior = road_prior(y, fs_hz, v, frf, sensors, sigma_t, band_m=band_m, measured=measured)
    keep = np.ones(n) if measured is None else np.asarray(measured, dtype=float)
    weight = keep / sigma_t  # Sigma^-1/2 S, sample by sample

    # positions of the rear contact, PRE_S before the record at its first speed
    n_pre = int(round(PRE_S * fs_hz))
    x_rear = np.concatenate([v[0] * np.arange(-n_pre, 0) / fs_hz, _travel_m(v, fs_hz)])
    L = frf.wheelbase_m
    contacts = np.stack([x_rear, x_rear + L])  # (2, n_pre + n)
    # The road is band-limited to what the data show at the top speed, so that no
    # wave on the grid aliases when the contacts are sampled at the record's rate;
    # the grid holds that band twice over.
    top_cyc_m = top_hz / float(np.max(np.abs(v)))
    step = GRID_OVERSAMPLING / top_cyc_m
    lo, hi = float(contacts.min()) - 2 * step, float(contacts.max()) + 2 * step
    # the circulant prior wraps round: pad by its longest correlated wave
    n_x = scipy.fft.next_fast_len(int(np.ceil((hi - lo + LONGEST_PRIOR_WAVE_M) / step)) + 1)
    interp = [_interpolation(c, lo, step, n_x) for c in contacts]
    interp_t = [m.T.tocsr() for m in interp]
    wavenumber = scipy.fft.rfftfreq(n_x, step)
    # eigenvalues of C: G_d(n_k) / (2 dx); zero at the mean (a level the data cannot see)
    c_sqrt = np.sqrt(prior.psd(wavenumber) / (2.0 * step))
    c_sqrt[(wavenumber == 0) | (wavenumber > top_cyc_m)] = 0.0

    n_t = scipy.fft.next_fast_len(2 * n_pre + n)
    f = scipy.fft.rfftfreq(n_t, 1.0 / fs_hz)
    # below the frequency of the longest prior wave at the slowest speed only waves the
    # estimate does not hold can explain the data
    lowest_hz = max(frf.band_hz[0], float(np.min(np.abs(v))) / LONGEST_PRIOR_WAVE_M)
    usable = (f >= lowest_hz) & (f <= min(frf.band_hz[1], top_hz))
    h = np.zeros((q, 2, f.size), dtype=complex)
    h[..., usable] = frf.response(f[usable], sensors)  # M H

    def _rows(matrix, a):  # a sparse map applied to each row of a (..., n_x) array
        if a.ndim == 1:
            return matrix @ a
        flat = a.reshape(-1, a.shape[-1])
        return (matrix @ flat.T).T.reshape(*a.shape[:-1], matrix.shape[0])

    def _c_half(w):
        return scipy.fft.irfft(c_sqrt * scipy.fft.rfft(w, axis=-1), n=n_x, axis=-1)

    def _forward(w):  # Phi w: (..., n_x) -> (..., q, n)
        r = _c_half(w)
        U = scipy.fft.rfft(np.stack([_rows(m, r) for m in interp], axis=-2), n=n_t, axis=-1)
        out = scipy.fft.irfft(_mix(h, U, "cjf,jf->cf"), n=n_t, axis=-1)
        return out[..., n_pre : n_pre + n] * weight

    def _adjoint(z):  # Phi^T z: (..., q, n) -> (..., n_x)
        padded = np.zeros((*z.shape[:-1], n_t))
        padded[..., n_pre : n_pre + n] = z * weight
        Z = scipy.fft.rfft(padded, axis=-1)
        u = scipy.fft.irfft(_mix(np.conj(h), Z, "cjf,cf->jf"), n=n_t, axis=-1)
        rear, front = (_rows(interp_t[j], u[..., j, : n_pre + n]) for j in range(2))
        return _c_half(rear + front)

    count = [0]

    def _normal(w):
        count[0] += 1
        return w + _adjoint(_forward(w))

    operator = scipy.sparse.linalg.LinearOperator((n_x, n_x), matvec=_normal, dtype=float)
    inverse = _preconditioner(
        v, sigma_t, frf, sensors, wavenumber, c_sqrt, step, fs_hz, (lowest_hz, top_hz)
    )

    # The road the data see: from the rear contact's first recorded position to the
    # front's last; elsewhere (the road before the record, the prior's padding) the
    # normal operator is nearly the identity, and so is the preconditioner.
    grid_x = lo + step * np.arange(n_x)
    recorded = contacts[:, n_pre:]
    seen_road = (grid_x >= float(recorded.min())) & (grid_x <= float(recorded.max()))

    def _precondition(w):  # (..., n_x)
        inside = np.where(seen_road, w, 0.0)
        smooth = scipy.fft.irfft(inverse * scipy.fft.rfft(inside, axis=-1), n=n_x, axis=-1)
        return np.where(seen_road, smooth, w)

    preconditioner = scipy.sparse.linalg.LinearOperator(
        (n_x, n_x), matvec=_precondition, dtype=float
    )
    rhs = _adjoint(y / sigma_t)
    with one_blas_thread():  # its dot products and norms: threads would only wait for each other
        w, _ = scipy.sparse.linalg.cg(
            operator, rhs, rtol=CG_RTOL, maxiter=CG_MAXITER, M=preconditioner
        )
    resolved = narrowed_band_m(band_m, float(np.max(np.abs(v))), top_hz)
    outside = None
    if band_m is not None:
        slack = 1.0 + BAND_EDGE_TOLERANCE
        outside = (wavenumber * slack < 1.0 / band_m[1]) | (wavenumber > slack / band_m[0])

    rear_samples = interp[0][n_pre:]

    def _at_samples(whitened):  # C^{1/2} w in the band at the rear contact's samples, (..., n)
        R = c_sqrt * scipy.fft.rfft(whitened, axis=-1)
        if outside is not None:
            R[..., outside] = 0.0
        return _rows(rear_samples, scipy.fft.irfft(R, n=n_x, axis=-1))

    def _frf_change():  # -Phi^T dPhi_k w along each direction of the FRF's error, (m, n_x)
        cov = getattr(frf, "covariance", None)
        dH = None if cov is None else cov.sensitivity(f[usable], sensors, L)  # (m, q, 2, nu)
        if dH is None or dH.shape[0] == 0:
            return None
        dh = np.zeros((dH.shape[0], q, 2, f.size), dtype=complex)
        dh[..., usable] = dH
        U = scipy.fft.rfft(np.stack([m @ _c_half(w) for m in interp]), n=n_t, axis=-1)
        dy = scipy.fft.irfft(np.einsum("mcjf,jf->mcf", dh, U), n=n_t, axis=-1)
        return -_adjoint(dy[..., n_pre : n_pre + n] * weight)

    elevation = _at_samples(w)
    iterations = count[0]
    noise_range = np.column_stack([np.min(sigma_t, axis=1), np.max(sigma_t, axis=1)])
    solver = PerturbationSolver(
        lambda w: w + _adjoint(_forward(w)),
        _precondition,
        _adjoint,
        (q, n),
        n_x,
        _at_samples,
        _frf_change,
    )
    return SpatialInversion(
        elevation, noise, prior, changes, noise_range, iterations, step, resolved, solver
    )
