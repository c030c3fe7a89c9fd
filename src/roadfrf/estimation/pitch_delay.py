"""The speed a drive's data say without axle sensors: the body's bounce against its pitch.

A half car's body meets the road at two contacts, the front one ``t0 = L /
v`` ahead of the rear one (method.md section 3). Any channel of it, with
numpy's sign, answers the road under the rear wheel ``R`` as

.. math::

    Y_c(\\omega) = \\left(H_{c,r}(\\omega) + H_{c,f}(\\omega) e^{j\\omega t_0}\\right) R(\\omega)
    = A_c(\\omega; t_0) R(\\omega).

Bounce (the ``body`` accelerometer) and pitch (the gyroscope's
``pitch_rate``) weigh the two contacts differently: bounce their sum, pitch
their difference, so their cross-spectrum

.. math::

    G_{bp}(\\omega) = E[Y_b^* Y_p] = A_b^*(\\omega; t_0) A_p(\\omega; t_0) S_r(\\omega)

has the phase of ``A_b^* A_p`` alone (``S_r`` is real and positive), and
that phase turns by about pi at every ``omega t0 = k pi``: the wheelbase
filter's notches, placed by the delay. The delay is the ``tau`` whose
predicted phase agrees with the measured one, scored as

.. math::

    c(\\tau) = \\frac{\\sum_k w_k \\operatorname{Re}\\left(\\frac{G_k}{|G_k|}
    \\frac{P_k^*(\\tau)}{|P_k(\\tau)|}\\right)}{\\sum_k w_k}, \\qquad
    P_k(\\tau) = A_b^*(\\omega_k; \\tau) A_p(\\omega_k; \\tau), \\qquad
    w_k = \\frac{\\gamma_k^2}{1 - \\gamma_k^2},

1 when every frequency agrees. ``c`` is searched on a grid of ``|tau|``
spaced by :data:`COARSE_STEP` of itself, of both signs, and refined on a
finer grid about its best point. The chunks and what the speed column
predicts are those of :mod:`roadfrf.estimation.axle_delay`, so that
:mod:`roadfrf.estimation.speed_check` judges them alike.

Unlike the axles' delay, this one is read through the FRF's body rows only:
an FRF of another car moves it (by 6-9 % with a van's FRF on a sedan), and
its score then stays well below 1. :data:`FIT_SCORE` separates the two.
"""

from __future__ import annotations

import numpy as np

from ..model.frf import FRF
from ..spectra import csd_and_psds
from .axle_delay import (
    MIN_DELAY_SPEED_M_S,
    NYQUIST_SHARE,
    AxleDelays,
    axle_pairs,
    chunk_spans,
    column_delay_s,
    spans_predicted,
)

__all__ = ["BOUNCE_PITCH", "FIT_SCORE", "measure_pitch_delays"]

#: The bounce and pitch channels, in the order of the pair measured.
BOUNCE_PITCH = ("body", "pitch_rate")
#: Band of the body's channels used (Hz): from below its bounce mode to
#: above its wheel-hop modes.
PITCH_BAND_HZ = (0.5, 30.0)
#: Fastest speed whose delay is searched for (m/s).
MAX_DELAY_SPEED_M_S = 100.0
#: Relative spacing of the coarse grid of ``|tau|``, and of the fine one about its best point.
COARSE_STEP = 0.02
FINE_STEP = 0.0005
#: Least score of an FRF whose body rows explain the bounce and pitch: the
#: car's own FRF scores 0.99-1 on simulated drives, another car's 0.6-0.7.
FIT_SCORE = 0.9


def _score(tau: np.ndarray, f, G, w, H) -> np.ndarray:
    """``c(tau)`` for each delay in ``tau`` (s) over the bins ``f`` (Hz)."""
    shift = np.exp(2j * np.pi * f[None, :] * tau[:, None])
    bounce = H[0, 0][None] + H[0, 1][None] * shift
    pitch = H[1, 0][None] + H[1, 1][None] * shift
    P = np.conj(bounce) * pitch
    with np.errstate(divide="ignore", invalid="ignore"):
        agree = np.real(G / np.abs(G) * np.conj(P) / np.abs(P))
    return np.nan_to_num(agree) @ w / w.sum()


def _delay_of_chunk(bounce, pitch, fs_hz, segment, frf, max_delay_s) -> tuple[float, float]:
    """The delay whose bounce-pitch phase the chunk's cross-spectrum follows: (s, score)."""
    f, G, Sbb, Spp = csd_and_psds(bounce, pitch, fs_hz, segment)
    band = (f >= PITCH_BAND_HZ[0]) & (f <= min(PITCH_BAND_HZ[1], NYQUIST_SHARE * fs_hz / 2))
    if np.count_nonzero(band) < 8:
        return np.nan, 0.0
    f, G = f[band], G[band]
    with np.errstate(divide="ignore", invalid="ignore"):
        coherence = np.abs(G) ** 2 / (Sbb[band] * Spp[band])
    w = np.nan_to_num(np.clip(coherence / (1 - coherence), 0.0, 100.0))
    if not w.sum() > 0:
        return np.nan, 0.0
    H = frf.response(f, BOUNCE_PITCH)
    least = frf.wheelbase_m / MAX_DELAY_SPEED_M_S
    count = int(np.ceil(np.log(max_delay_s / least) / np.log1p(COARSE_STEP))) + 1
    grid = least * (1 + COARSE_STEP) ** np.arange(count)
    grid = np.concatenate([-grid[::-1], grid])
    coarse = _score(grid, f, G, w, H)
    best = grid[int(np.argmax(coarse))]
    reach = int(round(COARSE_STEP / FINE_STEP))  # one coarse step to either side
    fine = best * (1 + FINE_STEP * np.arange(-reach, reach + 1))
    scores = _score(fine, f, G, w, H)
    i = int(np.argmax(scores))
    return float(fine[i]), float(scores[i])


def measure_pitch_delays(
    accel: np.ndarray,
    time_s: np.ndarray,
    speed_m_s: np.ndarray,
    frf: FRF,
    names,
) -> list[AxleDelays]:
    """The front-rear delay the body's bounce and pitch show, chunk by chunk.

    Measured only where the axles cannot say it: a half car's FRF and a
    drive that share ``body`` and ``pitch_rate`` but no axle pair.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        The channels (m/s^2, ``pitch_rate`` in rad/s), one row per name.
    time_s : ndarray, shape (n,)
        Uniform sample times (s).
    speed_m_s : ndarray, shape (n,)
        Signed speed (m/s) as the record gives it, of one sign.
    frf : FRF
        Its wheelbase and the body's rows to both contacts.
    names : sequence of str
        The rows of ``accel``.

    Returns
    -------
    list of AxleDelays
        One, of the pair ``("body", "pitch_rate")``, or none.
    """
    names = tuple(names)
    usable = (
        len(frf.contacts) == 2
        and all(c in names and c in frf.sensors for c in BOUNCE_PITCH)
        and not axle_pairs(frf, names)
    )
    if not usable:
        return []
    n = time_s.size
    fs = float((n - 1) / (time_s[-1] - time_s[0]))
    L = frf.wheelbase_m
    max_delay_s = L / MIN_DELAY_SPEED_M_S
    segment = int(2 ** np.ceil(np.log2(2 * max_delay_s * fs)))
    spans = chunk_spans(n, fs, segment)
    bounce, pitch = (accel[names.index(c)] for c in BOUNCE_PITCH)
    measured = [
        _delay_of_chunk(bounce[a:b], pitch[a:b], fs, segment, frf, max_delay_s)
        for a, b in spans  # loop over chunks
    ]
    column, change = spans_predicted(column_delay_s(time_s, speed_m_s, L), spans)
    return [
        AxleDelays(
            pair=BOUNCE_PITCH,
            start_s=np.array([time_s[a] for a, _ in spans]),
            end_s=np.array([time_s[b - 1] for _, b in spans]),
            delay_s=np.array([m[0] for m in measured]),
            column_delay_s=column,
            peak=np.array([m[1] for m in measured]),
            delay_change=change,
            measure_plain=lambda: np.full(len(spans), np.nan),
            kind="pitch",
        )
    ]
