"""The noise as it is where each sample was recorded, not as the whole file has it.

A real car adds vibration that no road explains and whose level changes
along a drive (the engine's, which follows the speed; the drivetrain's and
the wind's, which change from stretch to stretch). One noise level per
record is then a property of the file: a stretch estimated inside a long
drive and inside a file cut to it gets two levels, two Wiener gains and
two IRIs (measured: up to 11 % per 100 m apart). Here each sample's noise
is taken from the data around it alone:

- windows of :data:`LOCAL_WINDOW_S` (the least length that keeps a
  window's noise estimate within a few percent: 1600 samples at 100 Hz,
  ~800 periodogram bins) centred every :data:`LOCAL_HOP_S` on times that
  are multiples of the hop of the record's own clock, so that a record cut
  from a drive (its times kept) has the same windows as the drive where
  both hold them; a window reaching past the record's end is moved inside;
- each window's noise by the one-block estimate at the window's mean speed
  (:func:`roadfrf.estimation.blocks.block_noise`; one channel's Whittle
  fits of all windows run at once), its floor :data:`NOISE_FLOOR` of the
  window's RMS;
- the noise of a sample, ``sigma_c(t)``, interpolated linearly between
  the window centres (held beyond the first and last).

A sample more than ``LOCAL_WINDOW_S / 2 + LOCAL_HOP_S`` from a record's
ends thus has the same noise in every record holding that neighbourhood.
:func:`noise_changes` names where the level changes along the drive: the
centres at which two windows a window apart differ by more than
:data:`CHANGE_RATIO`, beyond the estimate's scatter.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..model.frf import FRF
from ..threads import one_blas_thread
from .blocks import block_noise_problem
from .kernel import EVALUATION_BAND_M
from .noise import WhittleProblem, single_channel_noises

__all__ = [
    "CHANGE_RATIO",
    "LOCAL_HOP_S",
    "LOCAL_WINDOW_S",
    "NOISE_FLOOR",
    "local_noise",
    "noise_changes",
]

#: Length of the windows each sample's noise comes from (s).
LOCAL_WINDOW_S = 16.0
#: Step between the windows' centres (s), on the record's own clock.
LOCAL_HOP_S = 2.0
#: Least noise a channel is taken to have, as a fraction of its RMS over the
#: window (sensor and model error; :data:`roadfrf.estimation.spatial.NOISE_FLOOR`).
NOISE_FLOOR = 0.01
#: Ratio of two windows' noise a window apart that counts as a change.
CHANGE_RATIO = 1.5


def _centres(start_s: float, n: int, fs_hz: float) -> np.ndarray:
    """Centres (sample indices, float) at multiples of the hop on the record's clock."""
    t_end = start_s + (n - 1) / fs_hz
    first = np.ceil(start_s / LOCAL_HOP_S) * LOCAL_HOP_S
    times = np.arange(first, t_end + 1e-9, LOCAL_HOP_S)
    return (times - start_s) * fs_hz


def local_noise(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: np.ndarray,
    frf: FRF,
    sensors: tuple[str, ...],
    *,
    start_s: float = 0.0,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
    measured: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Each channel's noise at each sample, from the windows around it (module docstring).

    ``sigma_c(t_k) = interp(t_k; c_j, max(s_cj, NOISE_FLOOR rms_cj))`` with
    ``s_cj`` the noise of the window centred at ``c_j`` and ``rms_cj`` its RMS.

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
    start_s : float
        Time of the first sample on the record's clock (s).
    band_m : (float, float) or None
        Road's band of waves (m).
    measured : ndarray of bool, shape (n,), optional
        Which samples are measurements: windows holding others are left out
        (their samples take the noise of the windows beside them) while any
        window is whole.

    Returns
    -------
    sigma : ndarray, shape (q, n)
        ``sigma_c(t_k)`` (m/s^2).
    windows : ndarray, shape (m, 1 + q)
        Each window's centre (s, on the record's clock) and noise per channel.

    Raises
    ------
    InputError
        When no window shows a road wave to tell the noise from.
    """
    y = np.asarray(accel, dtype=float)
    q, n = y.shape
    v = np.asarray(speed_m_s, dtype=float)
    win = int(round(LOCAL_WINDOW_S * fs_hz))
    if n <= win:
        centres = np.array([(n - 1) / 2.0])
    else:
        centres = _centres(start_s, n, fs_hz)
    spans = [int(np.clip(round(c) - win // 2, 0, max(0, n - win))) for c in centres]
    spans = [slice(lo, min(n, lo + win)) for lo in spans]
    whole = [measured is None or bool(np.all(measured[w])) for w in spans]
    found, kept, used = [], [], []
    with one_blas_thread():  # each window's fits are small: one limit for all of them
        for c, w, ok in zip(centres, spans, whole, strict=True):  # loop over windows
            if any(whole) and not ok:
                continue
            try:
                sigma = block_noise_problem(
                    y[:, w], fs_hz, float(np.mean(v[w])), frf, sensors, band_m=band_m
                )
            except InputError:  # no road wave resolvable in this window
                continue
            found.append(sigma)
            kept.append(c)
            used.append(w)
        # one channel: every window's Whittle fit at once
        pending = [i for i, s in enumerate(found) if isinstance(s, WhittleProblem)]
        if pending:
            sigmas = single_channel_noises([found[i] for i in pending])
            for i, sigma in zip(pending, sigmas, strict=True):
                found[i] = np.array([sigma])
    for i, w in enumerate(used):  # no window's noise below NOISE_FLOOR of its RMS
        found[i] = np.maximum(found[i], NOISE_FLOOR * np.sqrt(np.mean(y[:, w] ** 2, axis=1)))
    if not found:
        raise InputError(
            "The drive shows no road wave in any window to tell its noise from; no profile "
            "can be estimated from it."
        )
    values = np.stack(found)  # (m, q)
    at = np.asarray(kept)
    k = np.arange(n)
    sigma = np.stack([np.interp(k, at, values[:, c]) for c in range(q)])
    return sigma, np.column_stack([start_s + at / fs_hz, values])


def noise_changes(windows: np.ndarray) -> list[float]:
    """Times (s) where the noise changes along the drive.

    A centre ``c_j`` is a change when the windows half a window before and
    after it, ``s(c_j - W/2)`` and ``s(c_j + W/2)``, differ by more than
    :data:`CHANGE_RATIO` on some channel, and it is the greatest such ratio
    within a window; consecutive ones are one change.

    Parameters
    ----------
    windows : ndarray, shape (m, 1 + q)
        From :func:`local_noise`.

    Returns
    -------
    list of float
        The times of the changes (s).
    """
    t, s = windows[:, 0], windows[:, 1:]
    half = int(round(LOCAL_WINDOW_S / (2 * LOCAL_HOP_S)))
    if t.size <= 2 * half:
        return []
    ratio = np.max(np.abs(np.log(s[2 * half :] / s[: -2 * half])), axis=1)
    mid = t[half:-half]
    peaks = []
    for j in np.flatnonzero(ratio > np.log(CHANGE_RATIO)):  # candidate centres
        near = np.abs(mid - mid[j]) <= LOCAL_WINDOW_S / 2
        if ratio[j] >= np.max(ratio[near]):
            peaks.append(round(float(mid[j]), 2))
    return peaks
