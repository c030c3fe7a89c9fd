"""The speed a drive's data say: the delay between its rear and front axle channels.

The front wheel meets each point of the road ``t0 = L / v`` before the rear
one (method.md section 3), so the rear axle's acceleration repeats the
front axle's ``t0`` later, each through its own FRF. With numpy's sign, the
cross-spectrum of the front (``x``) and the rear (``y``) axle channel is

.. math::

    G_{xy}(\\omega) = E[X^* Y] \\approx H_{ff}^*(\\omega) H_{rr}(\\omega)
    e^{-j\\omega t_0} S_r(\\omega),

with ``H_ff``, ``H_rr`` each axle's FRF to its own contact and ``S_r`` the
road's (real, positive) spectrum. Divided by ``H_ff^* H_rr`` its phase is
the delay alone; the generalised cross-correlation

.. math::

    c(\\tau) = \\sum_k w_k \\frac{Z_k}{|Z_k|} e^{j\\omega_k \\tau}, \\qquad
    Z_k = \\frac{G_{xy}(\\omega_k)}{H_{ff}^*(\\omega_k) H_{rr}(\\omega_k)}, \\qquad
    w_k = \\frac{\\gamma_k^2}{1 - \\gamma_k^2}

(coherence ``gamma^2`` weights, Hannan and Thomson's) peaks at ``tau = t0``,
evaluated by one zero-padded inverse FFT on a grid of ``1 / (16 fs)`` and
refined between grid points by a parabola. The record is cut into chunks,
each measured alone, so that a varying speed is followed and the chunks'
spread gives the measurement's precision. A speed column (or a speed
given) predicts each chunk's delay from the distance it integrates to; the
ratio of measured to predicted delay is the column's error of scale (3.6
for km/h, -1 for a wrong sign).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..model.frf import FRF
from ..records import travel_m
from ..spectra import csd_and_psds

__all__ = [
    "AxleDelays",
    "axle_pairs",
    "chunk_spans",
    "column_delay_s",
    "measure_axle_delays",
    "spans_predicted",
]

#: Slowest speed whose delay is searched for (m/s): the delay window is
#: ``|t0| <= L / MIN_DELAY_SPEED_M_S``.
MIN_DELAY_SPEED_M_S = 2.0
#: Band of the axle channels used (Hz): above the body's modes, below what
#: any car's axles still transmit of a road.
DELAY_BAND_HZ = (1.0, 40.0)
#: Share of the Nyquist frequency used (an anti-alias filter's roll-off above).
NYQUIST_SHARE = 0.8
#: Least length of a chunk measured alone (s).
MIN_CHUNK_S = 12.0
#: Most chunks a record is cut into (longer chunks beyond).
MAX_CHUNKS = 64
#: A chunk's delay is trusted when its normalised correlation peak reaches this.
MIN_PEAK = 0.3
#: Largest change of the predicted delay within a chunk (its range over its mean)
#: for the chunk to be judged: a braking car's correlation peak is smeared over
#: the delays it passes through, weighted towards its faster, louder part.
MAX_DELAY_CHANGE = 0.1


@dataclass(frozen=True)
class AxleDelays:
    """Front-rear delays measured chunk by chunk, and what the speed column predicts.

    Attributes
    ----------
    pair : (str, str)
        The rear and front axle channels used.
    start_s, end_s : ndarray, shape (k,)
        Each chunk's span (s).
    delay_s : ndarray, shape (k,)
        Measured delay of the rear channel behind the front one (s; negative
        when reversing).
    column_delay_s : ndarray, shape (k,)
        The delay the speed predicts over the wheelbase (s, signed).
    peak : ndarray, shape (k,)
        Normalised correlation peak (1 when every frequency agrees).
    delay_change : ndarray, shape (k,)
        Range of the predicted delay within each chunk over its mean.
    measure_plain : callable
        ``() -> ndarray``: :attr:`plain_delay_s` of the same chunks, measured
        when first asked for (only a contradicted speed needs it).
    kind : {"axles", "pitch"}
        What showed the delay: a rear and a front axle channel, or the body's
        bounce and pitch (:mod:`roadfrf.estimation.pitch_delay`).
    """

    pair: tuple[str, str]
    start_s: np.ndarray
    end_s: np.ndarray
    delay_s: np.ndarray
    column_delay_s: np.ndarray
    peak: np.ndarray
    delay_change: np.ndarray
    measure_plain: Callable[[], np.ndarray] = field(repr=False, compare=False)
    kind: str = "axles"

    @cached_property
    def plain_delay_s(self) -> np.ndarray:
        """The delay of the plain cross-correlation per chunk (s), measured once when asked.

        Without the FRF's axle responses divided out: biased by their phase
        difference, but independent of the FRF (NaN where its peak is unclear).
        """
        return self.measure_plain()

    @property
    def trusted(self) -> np.ndarray:
        """Which chunks have a clear peak, a predicted delay and a steady speed (bool, (k,))."""
        with np.errstate(invalid="ignore"):
            steady = self.delay_change <= MAX_DELAY_CHANGE
        return (
            (self.peak >= MIN_PEAK)
            & np.isfinite(self.column_delay_s)
            & np.isfinite(self.delay_s)
            & steady
        )


def axle_pairs(frf: FRF, names) -> list[tuple[str, str, int, int]]:
    """The rear and front axle channels of each wheel path that the FRF and the record share.

    A half car's ``rear_axle`` and ``front_axle`` (contacts ``rear``,
    ``front``); a full car's ``rear_left_axle`` and ``front_left_axle``, and
    the right ones. An axle channel is named by its contact and ``_axle``.

    Parameters
    ----------
    frf : FRF
        The FRF; its ``contacts`` name the axles.
    names : sequence of str
        The channels used.

    Returns
    -------
    list of (str, str, int, int)
        Rear channel, front channel, and their contacts' indices.
    """
    names = tuple(names)
    pairs = []
    for i, rear in enumerate(frf.contacts):
        if not rear.startswith("rear"):
            continue
        front = "front" + rear[len("rear") :]
        if front not in frf.contacts:
            continue
        r, f = f"{rear}_axle", f"{front}_axle"
        if r in names and f in names:
            pairs.append((r, f, i, frf.contacts.index(front)))
    return pairs


def column_delay_s(time_s: np.ndarray, speed_m_s: np.ndarray, wheelbase_m: float) -> np.ndarray:
    """The delay ``tau(t)`` the speed predicts: the time the car took for its last wheelbase.

    ``x(t - tau) = x(t) - L`` with ``x`` the distance the speed integrates to
    (:func:`roadfrf.records.travel_m` of ``|v|``), signed as the speed; NaN
    before the car has covered a wheelbase.

    Parameters
    ----------
    time_s : ndarray, shape (n,)
        Sample times (s).
    speed_m_s : ndarray, shape (n,)
        Signed speed (m/s) of one sign.
    wheelbase_m : float
        ``L`` (m).

    Returns
    -------
    ndarray, shape (n,)
        The predicted delay (s).
    """
    x = travel_m(time_s, np.abs(speed_m_s))
    x += 1e-9 * np.arange(x.size)  # strictly increasing through stops
    back = x - wheelbase_m
    tau = np.full(x.shape, np.nan)
    ok = back >= 0
    tau[ok] = time_s[ok] - np.interp(back[ok], x, time_s)
    return tau * np.sign(np.mean(speed_m_s))


def chunk_spans(n: int, fs_hz: float, segment: int) -> list[tuple[int, int]]:
    """Index spans of the chunks measured alone: none for a record under two segments.

    Parameters
    ----------
    n : int
        Samples in the record.
    fs_hz : float
        Sampling rate (Hz).
    segment : int
        Samples per Welch segment.

    Returns
    -------
    list of (int, int)
        Each chunk's ``[start, stop)``: at least 2.5 segments and
        :data:`MIN_CHUNK_S` long, at most :data:`MAX_CHUNKS` of them.
    """
    if n < 2 * segment:
        return []
    size = max(int(2.5 * segment), int(MIN_CHUNK_S * fs_hz))
    count = min(MAX_CHUNKS, max(1, n // size))
    edges = np.linspace(0, n, count + 1).astype(int)
    return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:], strict=True)]


def spans_predicted(predicted: np.ndarray, spans) -> tuple[np.ndarray, np.ndarray]:
    """Each chunk's mean predicted delay, and its range over that mean.

    Parameters
    ----------
    predicted : ndarray, shape (n,)
        :func:`column_delay_s` (s; NaN before the first wheelbase).
    spans : list of (int, int)
        :func:`chunk_spans`.

    Returns
    -------
    column : ndarray, shape (k,)
        The chunks' mean predicted delay (s; NaN where none is predicted).
    change : ndarray, shape (k,)
        ``ptp(|tau|) / |mean|`` within each chunk (NaN where undefined).
    """
    with np.errstate(invalid="ignore"):
        column = [
            float(np.nanmean(predicted[a:b])) if np.any(np.isfinite(predicted[a:b])) else np.nan
            for a, b in spans  # loop over chunks
        ]
        change = [
            float(np.ptp(np.abs(predicted[a:b][np.isfinite(predicted[a:b])])) / abs(c))
            if np.isfinite(c) and c != 0
            else np.nan
            for (a, b), c in zip(spans, column, strict=True)  # loop over chunks
        ]
    return np.array(column, dtype=float), np.array(change, dtype=float)


def _delay_of_chunk(
    front: np.ndarray,
    rear: np.ndarray,
    fs_hz: float,
    segment: int,
    compensation,
    max_delay_s: float,
) -> tuple[float, float]:
    """The peak of the FRF-compensated cross-correlation: (delay in s, normalised peak).

    Measured twice: then with the rear channel moved back by the whole
    samples of the first delay, which leaves only a fraction of a sample to
    find and keeps the Welch window from biasing the phase of a long delay.
    """
    tau = None
    shift = 0
    for _ in range(2):  # as recorded, then aligned by the first delay's whole samples
        x = front[: front.size - shift] if shift >= 0 else front[-shift:]
        y = rear[shift:] if shift >= 0 else rear[: rear.size + shift]
        f, G, Sff, Srr = csd_and_psds(x, y, fs_hz, segment)
        top = min(DELAY_BAND_HZ[1], NYQUIST_SHARE * fs_hz / 2)
        band = (f >= DELAY_BAND_HZ[0]) & (f <= top)
        if np.count_nonzero(band) < 8:
            return np.nan, 0.0
        f = f[band]
        rest, peak = _peak(
            f, G[band], Sff[band], Srr[band], compensation(f, tau), fs_hz, segment, max_delay_s
        )
        if not np.isfinite(rest):
            return np.nan, 0.0
        tau = shift / fs_hz + rest
        shift = int(np.rint(tau * fs_hz))
    return tau, peak


def _peak(f, G, Sff, Srr, compensation, fs_hz, segment, max_delay_s) -> tuple[float, float]:
    """The delay at the peak of ``c(tau)`` and the normalised peak."""
    with np.errstate(divide="ignore", invalid="ignore"):
        coherence = np.abs(G) ** 2 / (Sff * Srr)
        Z = G / compensation
        weights = np.clip(coherence / (1 - coherence), 0.0, 100.0)
        z = np.where(np.abs(Z) > 0, weights * Z / np.abs(Z), 0.0)
    weights = np.nan_to_num(weights)
    z = np.nan_to_num(z)
    if not weights.sum() > 0:
        return np.nan, 0.0
    # c(tau) on a grid of 1 / (16 fs) by one padded inverse FFT of z on the Welch bins.
    df = fs_hz / segment
    size = 16 * segment
    full = np.zeros(size, dtype=complex)
    full[np.rint(f / df).astype(int)] = z
    score = np.real(np.fft.ifft(full)) * size
    step = 1.0 / (size * df)
    reach = int(max_delay_s / step)
    score = np.concatenate([score[-reach:], score[: reach + 1]])
    tau = np.arange(-reach, reach + 1) * step
    i = int(np.clip(np.argmax(score), 1, tau.size - 2))
    a, b, c = score[i - 1 : i + 2]
    curvature = a - 2 * b + c
    shift = 0.5 * (a - c) / curvature if curvature < 0 else 0.0
    return float(tau[i] + np.clip(shift, -1, 1) * step), float(b / weights.sum())


def _unity(f, tau):
    """No compensation: the plain coherence-weighted cross-correlation."""
    return np.ones(f.size)


def measure_axle_delays(
    accel: np.ndarray,
    time_s: np.ndarray,
    speed_m_s: np.ndarray,
    frf: FRF,
    names,
) -> list[AxleDelays]:
    """The front-rear delay of every axle pair, chunk by chunk, beside the speed's prediction.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2), one row per name.
    time_s : ndarray, shape (n,)
        Uniform sample times (s).
    speed_m_s : ndarray, shape (n,)
        Signed speed (m/s) as the record gives it, of one sign.
    frf : FRF
        Its wheelbase and each axle's FRF to its own contact.
    names : sequence of str
        The rows of ``accel``.

    Returns
    -------
    list of AxleDelays
        One per axle pair (:func:`axle_pairs`); empty without one.
    """
    names = tuple(names)
    n = time_s.size
    fs = float((n - 1) / (time_s[-1] - time_s[0]))
    L = frf.wheelbase_m
    max_delay_s = L / MIN_DELAY_SPEED_M_S
    segment = int(2 ** np.ceil(np.log2(2 * max_delay_s * fs)))
    predicted = column_delay_s(time_s, speed_m_s, L)
    out = []
    for rear, front, i_rear, i_front in axle_pairs(frf, names):  # loop over wheel paths

        def compensation(f, tau, rear=rear, front=front, i_rear=i_rear, i_front=i_front):
            H = frf.response(f, (rear, front))
            if tau is None:  # each axle to its own contact
                return np.conj(H[1, i_front]) * H[0, i_rear]
            shift = np.exp(2j * np.pi * f * tau)  # and through the body to the other one
            return np.conj(H[1, i_front] + H[1, i_rear] / shift) * (
                H[0, i_rear] + H[0, i_front] * shift
            )

        y_rear, y_front = accel[names.index(rear)], accel[names.index(front)]
        spans = chunk_spans(n, fs, segment)
        measured = [
            _delay_of_chunk(y_front[a:b], y_rear[a:b], fs, segment, compensation, max_delay_s)
            for a, b in spans  # loop over chunks
        ]

        def plain(y_front=y_front, y_rear=y_rear, spans=spans):
            """The chunks' delays without compensation (NaN where the peak is unclear)."""
            found = [
                _delay_of_chunk(y_front[a:b], y_rear[a:b], fs, segment, _unity, max_delay_s)
                for a, b in spans  # loop over chunks
            ]
            return np.array([d if peak >= MIN_PEAK else np.nan for d, peak in found])

        column, change = spans_predicted(predicted, spans)
        out.append(
            AxleDelays(
                pair=(rear, front),
                start_s=np.array([time_s[a] for a, _ in spans]),
                end_s=np.array([time_s[b - 1] for _, b in spans]),
                delay_s=np.array([m[0] for m in measured]),
                column_delay_s=column,
                peak=np.array([m[1] for m in measured]),
                delay_change=change,
                measure_plain=plain,
            )
        )
    return out
