"""Judging an estimate: errors in the road's band of waves, and the best one possible.

- :func:`relative_error`: ``eps = ||r_est - r|| / ||r||`` (Eq. 33), on the
  whole record as the paper, or judged in the road's band of waves with the
  ends dropped (method.md section 6).
- :func:`wiener_bound`: the best linear estimate there is, the kernel's
  Wiener filter with the exact FRF, the true noise and the true road
  spectrum; :func:`record_line_spectrum` and :func:`process_spectrum` give
  that spectrum for a generated road.
- :func:`wheel_paths_wiener_bound`: the same for a full car's two wheel
  paths, the exact multichannel Wiener estimate
  (:func:`roadfrf.estimation.tracks.multichannel_wiener`).
"""

from __future__ import annotations

import numpy as np
import scipy.fft

from ..errors import InputError
from ..estimation.kernel import (
    BAND_EDGE_TOLERANCE,
    EVALUATION_BAND_M,
    pad_length,
    weighted_least_squares,
    wiener_filter,
)
from ..model.frf import FRF

__all__ = [
    "EVALUATION_BAND_M",
    "band_limit",
    "relative_error",
    "record_line_spectrum",
    "process_spectrum",
    "wiener_bound",
    "wheel_paths_wiener_bound",
]


def band_limit(signal: np.ndarray, fs_hz: float, band_hz: tuple[float, float]) -> np.ndarray:
    """Zero every FFT bin outside ``band_hz``: an ideal band-pass, the FFT mask of method.md 6.

    Parameters
    ----------
    signal : ndarray, shape (..., n)
        Samples along the last axis.
    fs_hz : float
        Sampling rate (Hz), or samples per metre for a distance axis.
    band_hz : (float, float)
        Lowest and highest frequency kept (Hz, or cycles/m).

    Returns
    -------
    ndarray, shape (..., n)
        The band-passed signal.
    """
    n = signal.shape[-1]
    n_fft = scipy.fft.next_fast_len(n, real=True)
    X = scipy.fft.rfft(signal, n=n_fft, axis=-1)
    f = scipy.fft.rfftfreq(n_fft, 1.0 / fs_hz)
    slack = 1.0 + BAND_EDGE_TOLERANCE  # a bin on an edge is inside
    X[..., (f * slack < band_hz[0]) | (f > band_hz[1] * slack)] = 0
    return scipy.fft.irfft(X, n=n_fft, axis=-1)[..., :n]


def relative_error(
    estimate_m,
    truth_m,
    *,
    fs_hz: float | None = None,
    speed_m_s: float | None = None,
    band_m: tuple[float, float] | None = None,
    drop_s: float = 0.0,
    distance_m=None,
) -> float:
    """``eps = ||r_est - r|| / ||r||`` (Eq. 33), optionally judged in a band of waves.

    With ``band_m = (shortest, longest)`` wavelength both signals are
    band-passed (FFT mask) to ``|v| / longest .. |v| / shortest`` Hz, and
    ``drop_s`` seconds are dropped at each end (method.md section 6). When
    the speed varies, pass ``distance_m`` (the rear wheel's travel per
    sample) instead of one speed: both signals are then resampled on a
    uniform distance grid and band-passed in cycles/m, so every wave is
    judged in the same band whatever the speed it was met at.

    Parameters
    ----------
    estimate_m, truth_m : array_like, shape (n,)
        Estimated and true elevation (m).
    fs_hz : float, optional
        Sampling rate (Hz); required with ``band_m`` or ``drop_s``.
    speed_m_s : float, optional
        Constant speed (m/s) that puts the band of waves in Hz.
    band_m : (float, float), optional
        Shortest and longest wave judged (m); ``None``: the whole record.
    drop_s : float
        Seconds dropped at each end after the band-pass.
    distance_m : array_like, shape (n,), optional
        Travel per sample (m), for a varying speed.

    Returns
    -------
    float
        ``eps`` (a fraction, not a percentage).
    """
    e = np.asarray(estimate_m, dtype=float)
    r = np.asarray(truth_m, dtype=float)
    if band_m is not None:
        if fs_hz is None or (speed_m_s is None and distance_m is None):
            raise InputError("A band of waves needs the sampling rate and the speed or distance.")
        if distance_m is None:
            v = abs(speed_m_s)
            e = band_limit(e, fs_hz, (v / band_m[1], v / band_m[0]))
            r = band_limit(r, fs_hz, (v / band_m[1], v / band_m[0]))
        else:  # the same number of points, evenly spread over the distance travelled
            x = np.abs(np.asarray(distance_m, dtype=float) - distance_m[0])
            step = x[-1] / (x.size - 1)
            grid = np.arange(x.size) * step
            band = (1.0 / band_m[1], 1.0 / band_m[0])
            e = band_limit(np.interp(grid, x, e), 1.0 / step, band)
            r = band_limit(np.interp(grid, x, r), 1.0 / step, band)
    if drop_s > 0:  # after the band-pass, as method.md section 6 orders it
        k = int(round(drop_s * (fs_hz or 1.0)))
        e, r = e[k:-k], r[k:-k]
    return float(np.linalg.norm(e - r) / np.linalg.norm(r))


def record_line_spectrum(
    freq_hz, n_samples: int, fs_hz: float, line_freq_hz, line_amp_m
) -> np.ndarray:
    """Expected ``|R_k|^2`` of a sum of random-phase cosines seen through an ``n``-sample record.

    ``r(t) = sum_l a_l cos(2 pi f_l t + phi_l)`` with independent uniform
    phases gives ``E |R_k|^2 = sum_l a_l^2 / 4 (D(f_k - f_l) + D(f_k + f_l))``
    with the Dirichlet kernel ``D(df) = sin^2(pi n df / fs) / sin^2(pi df / fs)``:
    the true spectrum of the record, leakage of the finite record included
    (the energy of a long wave near the band edge spills into the bins
    beside it; a per-bin PSD would miss it).

    Parameters
    ----------
    freq_hz : array_like
        Bins (Hz) of an rfft.
    n_samples : int
        Recorded samples ``n``.
    fs_hz : float
        Sampling rate (Hz).
    line_freq_hz : array_like, shape (n_lines,)
        Frequencies ``f_l`` of the cosines (Hz).
    line_amp_m : array_like, shape (n_lines,)
        Amplitudes ``a_l`` (m).

    Returns
    -------
    ndarray
        ``E |R_k|^2`` (m^2, unnormalised rfft units), shaped like ``freq_hz``.
    """
    f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    fl = np.asarray(line_freq_hz, dtype=float)
    power = np.asarray(line_amp_m, dtype=float) ** 2 / 4
    out = np.zeros(f.size)
    block = max(1, 4_000_000 // max(1, fl.size))
    # Far above the highest line the kernel's tail is below 1e-10 of the peak.
    reach = np.nonzero(f <= 2 * np.abs(fl).max() + 100 * fs_hz / n_samples)[0]
    f_all, f = f, f[reach]
    for start in range(0, f.size, block):  # blocks of bins bound the memory
        fb = f[start : start + block, None]
        total = np.zeros(fb.shape[0])
        for df in (fb - fl, fb + fl):
            x = np.pi * df / fs_hz
            den = np.sin(x) ** 2
            kernel = np.where(
                den > 1e-300,
                np.sin(n_samples * x) ** 2 / np.where(den > 1e-300, den, 1.0),
                float(n_samples) ** 2,
            )
            total += kernel @ power
        out[reach[start : start + block]] = total
    return out.reshape(f_all.shape)


def process_spectrum(
    freq_hz, n_samples: int, fs_hz: float, road, speed_m_s: float, density: int = 4
) -> np.ndarray:
    """Expected ``|R_k|^2`` of a road *process* with a series' PSD, seen through the record.

    The true road spectrum of an estimation bound: the series' one-sided PSD
    (:meth:`roadfrf.model.roads.RoadSeries.psd`), not the positions of its lines,
    spread over ``density`` times more random-phase lines (each carrying
    ``2 Gd(n) dn / density`` of variance) and passed through
    :func:`record_line_spectrum` at ``|v|``: smooth in frequency like a real
    road's, with the finite record's leakage at the band edges.

    Parameters
    ----------
    freq_hz : array_like
        Bins (Hz) of an rfft.
    n_samples : int
        Recorded samples.
    fs_hz : float
        Sampling rate (Hz).
    road : roadfrf.model.roads.RoadSeries
        The generated road whose PSD is used.
    speed_m_s : float
        Signed speed (m/s).
    density : int
        Lines per line of the series.

    Returns
    -------
    ndarray
        ``E |R_k|^2`` (m^2, unnormalised rfft units), shaped like ``freq_hz``.
    """
    dn = road.dn_cycles_m / density
    n_lines = np.arange(
        road.n_cycles_m[0] - 0.5 * road.dn_cycles_m + 0.5 * dn,
        road.n_cycles_m[-1] + 0.5 * road.dn_cycles_m,
        dn,
    )
    amp = np.sqrt(2 * road.psd(n_lines) * dn)
    v = abs(speed_m_s)
    return record_line_spectrum(freq_hz, n_samples, fs_hz, n_lines * v, amp)


def wiener_bound(
    accel: np.ndarray,
    noise_std_m_s2: np.ndarray,
    road_spectrum: np.ndarray,
    fs_hz: float,
    speed_m_s: float,
    frf: FRF,
    sensors: tuple[str, ...],
) -> np.ndarray:
    """The best linear estimate: exact FRF, true noise and true road spectra (the Wiener bound).

    ``R1 = S / (S + n / g) z`` per bin with ``g`` from the given (exact) FRF
    and the true noise, and ``S`` the road's true expected ``|R1|^2`` on the
    bins ``rfftfreq(pad_length(n, fs), 1 / fs)[1:]`` (for a generated road:
    :func:`record_line_spectrum` of its series). No band limit: ``S`` says
    where the road has content.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    noise_std_m_s2 : ndarray, shape (q,)
        The true noise of each channel (m/s^2).
    road_spectrum : ndarray
        ``S = E |R1|^2`` on the bins above, without the zero bin.
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : float
        Signed speed (m/s).
    frf : FRF
        The exact FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.

    Returns
    -------
    ndarray, shape (n,)
        The estimated rear-track elevation (m).
    """
    n = accel.shape[1]
    n_fft = pad_length(n, fs_hz)
    f = scipy.fft.rfftfreq(n_fft, 1.0 / fs_hz)[1:]
    Y = scipy.fft.rfft(accel, n=n_fft, axis=-1)[:, 1:]
    H1 = frf.track_response(f, speed_m_s, sensors)
    z, g, _ = weighted_least_squares(Y, H1, np.asarray(noise_std_m_s2, dtype=float))
    R1 = np.concatenate([[0.0], wiener_filter(z, g, np.asarray(road_spectrum), n)])
    return scipy.fft.irfft(R1, n=n_fft)[:n]


def wheel_paths_wiener_bound(
    accel: np.ndarray,
    noise_std_m_s2: np.ndarray,
    road_spectra: np.ndarray,
    fs_hz: float,
    speed_m_s: float,
    frf: FRF,
    sensors: tuple[str, ...],
) -> np.ndarray:
    """The best linear estimate of a full car's two wheel paths (the two-track Wiener bound).

    ``R = (S G + n I)^-1 S a^H y`` per bin (the posterior mean) with ``a``
    the exact FRF per wheel path whitened by the true noise, and ``S`` the
    true ``(2 x 2)`` spectrum of the two paths on the bins
    ``rfftfreq(pad_length(n, fs), 1 / fs)[1:]`` (for independent generated
    paths ``diag(S_left, S_right)``, each :func:`process_spectrum` of its
    series). No band limit: ``S`` says where each path has content.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    noise_std_m_s2 : ndarray, shape (q,)
        The true noise of each channel (m/s^2).
    road_spectra : ndarray, shape (2, 2, nf)
        ``S = E[R R^H]`` of the left and right path on the bins above.
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : float
        Signed speed (m/s).
    frf : FRF
        The exact full-car FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.

    Returns
    -------
    ndarray, shape (2, n)
        The estimated left and right rear wheel paths (m).
    """
    from ..estimation.tracks import multichannel_wiener, wheel_path_frf, whitened_normal_equations

    n = accel.shape[1]
    n_fft = pad_length(n, fs_hz)
    f = scipy.fft.rfftfreq(n_fft, 1.0 / fs_hz)[1:]
    Y = scipy.fft.rfft(accel, n=n_fft, axis=-1)[:, 1:]
    A = wheel_path_frf(frf.response(f, sensors), f, frf.wheelbase_m, speed_m_s)
    G, b = whitened_normal_equations(Y, A, np.asarray(noise_std_m_s2, dtype=float))
    R, _ = multichannel_wiener(G, b, road_spectra, n)
    R = np.concatenate([np.zeros((R.shape[0], 1)), R], axis=1)
    return scipy.fft.irfft(R, n=n_fft, axis=-1)[:, :n]
