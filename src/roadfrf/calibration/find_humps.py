"""Hump passes found in an ordinary drive, aligned to a fraction of a sample, and checked.

A drive that crosses the calibration hump several times (at whatever
speeds, the ``speed`` column varying as recorded) holds hump tests; they
only need finding, timing and checking. The FRF fitted to the passes
found, and their re-timing against it, are in
:mod:`roadfrf.calibration.drive_fit`.

1. **Find.** A matched filter per speed: the response of a generic half
   car (the paper's, on this wheelbase) to the hump at speed ``v``,
   ``T_v = IFFT(H R_v)``, correlated with each channel; each sample takes
   the filter of the speed recorded there. The channels' outputs, each in
   units of its robust spread (median absolute deviation),
   are summed; a pass is a peak above :data:`DETECTION_LEVEL`. The spread is
   the one near that filter's speed (:data:`SPREAD_SPEED_BAND`). The peak's
   time is refined by a parabola through its three samples (:func:`parabola`).
2. **Cut.** Each pass from :data:`PRE_S` before the leading wheel meets the
   hump to :data:`POST_S` after the trailing wheel has left it: the car's
   settling. The speeds at which each wheel crosses the hump and the
   delay between them (``int v dt = L``) come from the speed column, so a
   speed that changes during the pass is handled on the distance axis.
3. **Check.** A pass is left out, with a reason, when it runs off the
   record or into another pass, its speed changes by more than
   :data:`MAX_SPEED_CHANGE` within it (braking pitches the body), or the
   peaks of the two axle channels are not one wheelbase apart at that
   speed (:data:`DELAY_TOLERANCE`; the lag that best lays the trailing
   axle's band-passed envelope on the leading one's).

The noise each pass should leave is the drive's own background at that
pass's speed: the channels' periodograms ``S_s(f)`` over Hann segments away
from the passes, each at its segment's mean speed ``v_s``, scaled to the
pass's speed ``v`` as the response to a road of ISO 8608's ``n^-2``
spectrum grows (``S_v(f) = C v / f^2`` at the road) and weighted by how near
``v_s`` is,

.. math::

    S(f; v) = \\frac{\\sum_s w_s S_s(f) v / v_s}{\\sum_s w_s}, \\qquad
    w_s = \\exp\\left(-\\frac{\\ln^2(v_s / v)}{2 \\beta^2}\\right),

``beta`` = :data:`BACKGROUND_SPEED_WIDTH`, and ``E |N|^2 = n fs S / 2`` per
bin of an ``n``-sample cut.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.fft
import scipy.signal

from ..errors import InputError
from ..model.frf import output_frf
from ..records import Recording
from .passes import HumpData, HumpPass, _sampled_spectrum

__all__ = [
    "DETECTION_LEVEL",
    "BODY_DETECTION_LEVEL",
    "PRE_S",
    "POST_S",
    "MAX_SPEED_CHANGE",
    "DELAY_TOLERANCE",
    "PassReport",
    "HumpSearch",
    "drive_speeds",
    "parabola",
    "find_humps",
]

#: Matched-filter peak a pass needs, in robust standard deviations of the
#: filter's output over the drive: the road's own peaks reach about 9 with
#: the three channels of method.md, 6.5 with the body channel alone
#: (measured on class A drives), whence :data:`BODY_DETECTION_LEVEL` for one
#: channel.
DETECTION_LEVEL = 12.0
#: The robust spread of each speed's matched filter is taken where the
#: speed is within this band of it (in its logarithm: +-15 %), when the
#: drive holds :data:`SPREAD_MIN_S` seconds there; else over the whole drive.
SPREAD_SPEED_BAND = 0.15
SPREAD_MIN_S = 10.0
#: The same for a single channel (a phone on the floor).
BODY_DETECTION_LEVEL = 8.0
#: Record kept before the leading wheel meets the hump (s).
PRE_S = 0.3
#: Record kept after the trailing wheel has left the hump (s): the settling.
POST_S = 3.0
#: Largest relative change of speed within a pass.
MAX_SPEED_CHANGE = 0.15
#: Largest difference between the axle peaks' delay and the wheelbase's at
#: the recorded speed, relative (with at least 2 samples allowed).
DELAY_TOLERANCE = 0.15
#: Width ``beta`` of the background's weights in the logarithm of speed
#: (module docstring): segments within about 15 % of a pass's speed count.
BACKGROUND_SPEED_WIDTH = 0.15
#: Matched-filter speeds: one per this relative step of speed.
SPEED_STEP = 0.03
#: Channels the generic car of the matched filter knows.
_KNOWN = ("body", "rear_axle", "front_axle")


@dataclass(frozen=True)
class PassReport:
    """One candidate pass: when, how fast, whether it is used and why not.

    Attributes
    ----------
    time_s : float
        When the leading wheel met the hump (s, the drive's time axis).
    speed_m_s : float
        Speed there (m/s).
    level : float
        Matched-filter peak, in robust standard deviations.
    used : bool
        Whether the pass is used.
    reason : str
        Why it is left out (empty when used).
    """

    time_s: float
    speed_m_s: float
    level: float
    used: bool
    reason: str = ""


@dataclass(frozen=True, eq=False)
class HumpSearch:
    """The passes found in a drive (:func:`find_humps`).

    Attributes
    ----------
    passes : list of HumpPass
        The passes used, cut from the drive.
    reports : list of PassReport
        Every candidate, used or not, in time order.
    background_psd : ndarray, shape (m, q, nf)
        One-sided periodogram of each channel over each of ``m`` Hann
        segments away from the passes ((m/s^2)^2/Hz).
    psd_freq_hz : ndarray, shape (nf,)
        Its frequencies (Hz).
    background_speeds_m_s : ndarray, shape (m,)
        Each segment's mean speed (m/s, > 0).
    sensors : tuple of str
        The channels, in the order of the PSD's rows.
    """

    passes: list
    reports: list
    background_psd: np.ndarray
    psd_freq_hz: np.ndarray
    sensors: tuple[str, ...]
    background_speeds_m_s: np.ndarray
    notes: list = field(default_factory=list)

    def background(self, speed_m_s: float) -> np.ndarray:
        """The background's PSD at one speed, ``S(f; v)`` of the module docstring.

        Parameters
        ----------
        speed_m_s : float
            The speed (m/s, signed or not).

        Returns
        -------
        ndarray, shape (q, nf)
            ((m/s^2)^2/Hz) on :attr:`psd_freq_hz`.
        """
        v = abs(float(speed_m_s))
        log_ratio = np.log(self.background_speeds_m_s / v)
        w = np.exp(-0.5 * (log_ratio**2 - np.min(log_ratio**2)) / BACKGROUND_SPEED_WIDTH**2)
        scale = w * v / self.background_speeds_m_s
        return np.einsum("m,mqf->qf", scale, self.background_psd) / w.sum()

    def noise_power(self, data: HumpData) -> np.ndarray:
        """Expected noise power per bin of each pass, ``n fs S(f; v) / 2``.

        Parameters
        ----------
        data : HumpData
            The passes' spectra, in the order of ``passes``.

        Returns
        -------
        ndarray, shape (k, q, nf)
            ((m/s^2)^2, unnormalised FFT units).
        """
        out = np.empty((len(self.passes), len(self.sensors), data.freq_hz.size))
        for k, p in enumerate(self.passes):  # a handful of passes
            S = self.background(p.speed_m_s)
            out[k] = [np.interp(data.freq_hz, self.psd_freq_hz, row) for row in S]
            out[k] *= p.recording.time_s.size * data.fs_hz / 2.0
        return out


def _generic_car(wheelbase_m: float):
    from ..model.vehicle import HalfCar

    return HalfCar(rear_distance_m=wheelbase_m / 2, front_distance_m=wheelbase_m / 2)


def drive_speeds(rec: Recording, speed_m_s: float | None) -> np.ndarray:
    """The drive's speed per sample (m/s), from its column or ``speed_m_s``.

    Parameters
    ----------
    rec : Recording
        The drive.
    speed_m_s : float or None
        One speed for the whole drive (m/s); ``None``: the drive's ``speed``
        column.

    Returns
    -------
    ndarray, shape (n,)
        The speed at each sample (m/s).

    Raises
    ------
    InputError
        When no speed is given and the drive has no ``speed`` column.
    """
    if speed_m_s is not None:
        return np.full(rec.time_s.size, float(speed_m_s))
    if rec.speed_m_s is None:
        raise InputError(
            f"{rec.source}: no 'speed' column and no speed given; the hump passes cannot be "
            "timed without the speed they were driven at.",
            parameter="speed_m_s",
        )
    return np.asarray(rec.speed_m_s, dtype=float)


def _crossing(t: np.ndarray, travel: np.ndarray, v: np.ndarray, t_lead: float, L: float):
    """Trailing wheel's delay (s) and speed (m/s) for a lead crossing at ``t_lead``."""
    s0 = np.interp(t_lead, t, travel)
    t_trail = float(np.interp(s0 + L, travel, t)) if travel[-1] > s0 + L else np.inf
    return t_trail - t_lead, float(np.interp(t_trail, t, v)) if np.isfinite(t_trail) else np.nan


def parabola(y: np.ndarray, k: int) -> float:
    """Fractional offset of the peak of ``y`` at ``k`` by a parabola through three samples.

    Parameters
    ----------
    y : ndarray, shape (n,)
        The samples.
    k : int
        Index of the peak.

    Returns
    -------
    float
        The offset of the parabola's vertex from ``k`` (samples, within
        +-0.5); 0 at an end of ``y`` or where the three samples are collinear.
    """
    if k <= 0 or k >= y.size - 1:
        return 0.0
    a, b, c = y[k - 1], y[k], y[k + 1]
    den = a - 2 * b + c
    return 0.0 if den == 0 else float(np.clip(0.5 * (a - c) / den, -0.5, 0.5))


def _matched_filter(rec, names, shape, wheelbase_m, v):
    """Summed, robustly normalised matched-filter output per sample (module docstring, 1)."""
    fs = rec.fs_hz
    a = rec.matrix(names)
    a = a - np.median(a, axis=1, keepdims=True)
    speeds = np.abs(v)
    lo, hi = max(speeds.min(), 0.5), max(speeds.max(), 0.5)
    grid = np.exp(np.arange(np.log(lo), np.log(hi) + SPEED_STEP, SPEED_STEP))
    n = a.shape[1]
    known = [c for c in names if c in _KNOWN]
    car = _generic_car(wheelbase_m).matrices()
    out = np.zeros(n)
    which = np.argmin(np.abs(np.log(np.maximum(speeds, 0.5))[:, None] - np.log(grid)[None]), axis=1)
    for g, vg in enumerate(grid):
        use = which == g
        if not use.any():
            continue
        span = (wheelbase_m + shape.length_m) / vg + 1.5
        m = int(np.ceil(span * fs))
        n_fft = scipy.fft.next_fast_len(n + m, real=True)
        f = scipy.fft.rfftfreq(n_fft, 1.0 / fs)
        lead = _sampled_spectrum(shape, f, fs, vg, 0.0, images=0)
        trail = lead * np.exp(-2j * np.pi * f * wheelbase_m / vg)
        H = output_frf(car, f, known)  # (q', 2, nf)
        Tf = H[:, 0] * trail + H[:, 1] * lead  # template spectra, lead at sample 0
        template = scipy.fft.irfft(Tf, n=n_fft)[:, :m]
        T = scipy.fft.rfft(template, n=n_fft)
        A = scipy.fft.rfft(a[[names.index(c) for c in known]], n=n_fft)
        corr = scipy.fft.irfft(A * np.conj(T), n=n_fft)[:, :n]  # corr[n0] = sum a[n0+k] T[k]
        # The spread where the car drives near this speed: the road's response grows
        # with speed, and the whole drive's spread let a fast stretch's road pass
        # for humps (six false finds at 20 m/s in a drive mostly at 4-10 m/s).
        near = np.abs(np.log(np.maximum(speeds, 0.5) / vg)) < SPREAD_SPEED_BAND
        ref = corr[:, near] if near.sum() >= SPREAD_MIN_S * fs else corr
        mad = np.median(np.abs(ref - np.median(ref, axis=1, keepdims=True)), axis=1)
        z = (corr / (1.4826 * np.maximum(mad, 1e-30))[:, None]).sum(axis=0) / np.sqrt(len(known))
        out[use] = z[use]
    return out


def find_humps(
    recording: Recording,
    *,
    wheelbase_m: float,
    hump_shape,
    sensors: Sequence[str] | None = None,
    speed_m_s: float | None = None,
) -> HumpSearch:
    """Find, time, cut and check the hump passes of a drive (module docstring, steps 1-3).

    Parameters
    ----------
    recording : Recording
        The drive: accelerations (m/s^2) and its ``speed`` column (m/s).
    wheelbase_m : float
        Distance between the contacts (m).
    hump_shape : CosineHump, TrapezoidHump or MeasuredHump
        The hump (:mod:`roadfrf.model.hump_shapes`).
    sensors : sequence of str, optional
        Channels to use; all by default.
    speed_m_s : float, optional
        One speed for the whole drive (m/s), instead of its column.

    Returns
    -------
    HumpSearch
        The passes used, every candidate with its reason, the background PSD.

    Raises
    ------
    InputError
        When the speed is unknown, no channel is one the matched filter
        knows (body, rear_axle, front_axle), or no pass is found.
    """
    rec = recording
    names = list(rec.sensors if sensors is None else sensors)
    missing = [c for c in names if c not in rec.channels]
    if missing:
        raise InputError(
            f"{rec.source}: no channel {missing[0]!r}; it has {', '.join(rec.sensors)}.",
            parameter="sensors",
        )
    if not any(c in _KNOWN for c in names):
        raise InputError(
            f"{rec.source}: none of the channels {', '.join(names)} is body, rear_axle or "
            "front_axle; finding hump passes needs one of them.",
            parameter="sensors",
        )
    v = drive_speeds(rec, speed_m_s)
    t, fs = rec.time_s, rec.fs_hz
    L = float(wheelbase_m)
    z = _matched_filter(rec, names, hump_shape, L, v)
    min_gap = int(fs * (PRE_S + POST_S))
    need = DETECTION_LEVEL if len(names) > 1 else BODY_DETECTION_LEVEL
    peaks, props = scipy.signal.find_peaks(z, height=need, distance=max(min_gap, 1))
    if peaks.size == 0:
        top = float(np.max(z)) if z.size else 0.0
        raise InputError(
            f"{rec.source}: no pass over the hump found; the matched filter for "
            f"{hump_shape.describe()} peaks at {top:.3g} robust standard deviations, "
            f"{need:g} being needed (is the hump in this drive, its size right?)."
        )
    travel = np.concatenate([[0.0], np.cumsum(0.5 * np.abs(v[1:] + v[:-1]) / fs)])
    reports, passes, windows = [], [], []
    for k in peaks:
        t_lead = float(t[0] + (k + parabola(z, k)) / fs)
        vk = float(np.interp(t_lead, t, v))
        delay, v_trail = _crossing(t, travel, np.abs(v), t_lead, L)
        level = float(z[k])
        start = t_lead - PRE_S
        end = t_lead + delay + hump_shape.length_m / max(abs(v_trail), 0.1) + POST_S
        reason = ""
        if not np.isfinite(delay) or start < t[0] or end > t[-1]:
            reason = "it is cut off by the start or end of the record"
        elif vk == 0 or np.sign(v_trail * np.sign(vk)) < 0:
            reason = "the car stops on the hump"
        else:
            inside = (t >= start) & (t <= end)
            sv = np.abs(v[inside])
            change = float(np.ptp(sv) / np.mean(sv))
            if change > MAX_SPEED_CHANGE:
                reason = (
                    f"its speed changes by {change:.0%} within it (at most "
                    f"{MAX_SPEED_CHANGE:.0%}; braking or accelerating pitches the body)"
                )
            else:
                reason = _delay_check(rec, names, inside, t_lead, delay, vk)
        if not reason and windows and start < windows[-1][1]:
            reason = "it overlaps the previous pass"
        used = not reason
        reports.append(PassReport(t_lead, vk, level, used, reason))
        if used:
            inside = (t >= start) & (t <= end)
            cut = Recording(
                t[inside],
                {c: rec.channels[c][inside] for c in names},
                v[inside],
                source=f"{rec.source} at t = {t_lead:.2f} s",
            )
            passes.append(HumpPass(cut, t_lead, vk, delay, float(np.sign(vk) * abs(v_trail))))
            windows.append((start, end))
    quiet = np.ones(t.size, dtype=bool)
    for r in reports:
        quiet &= ~((t >= r.time_s - PRE_S) & (t <= r.time_s + PRE_S + POST_S + 2 * L / 1.0))
    f_psd, psd, speeds = _background_psd(rec, names, quiet, v)
    return HumpSearch(passes, reports, psd, f_psd, tuple(names), speeds)


def _delay_check(rec, names, inside, t_lead, delay, v) -> str:
    """Why the axle peaks are not a wheelbase apart, or ``""`` when they are (or cannot be told)."""
    if not {"rear_axle", "front_axle"} <= set(names):
        return ""
    fs = rec.fs_hz
    sos = scipy.signal.butter(4, [3.0, min(40.0, 0.45 * fs)], "bandpass", fs=fs, output="sos")
    lead_c, trail_c = ("front_axle", "rear_axle") if v > 0 else ("rear_axle", "front_axle")
    env = {}
    for c in (lead_c, trail_c):
        x = scipy.signal.sosfiltfilt(sos, rec.channels[c][inside])
        env[c] = np.abs(scipy.signal.hilbert(x))
    # The lag that best lays the trailing axle's envelope on the leading one's
    # (a long hump shows as two ramps on each: their pattern, not one peak).
    a, b = env[lead_c], env[trail_c]
    lags = np.arange(int(0.3 * delay * fs), int(2.0 * delay * fs) + 1)
    lags = lags[lags < a.size - 1]
    if lags.size < 3:
        return ""
    score = np.array([np.dot(a[: a.size - m], b[m:]) for m in lags])  # a few hundred lags
    got = lags[int(np.argmax(score))] / fs
    if abs(got - delay) > max(DELAY_TOLERANCE * delay, 2.0 / fs + 0.03):
        return (
            f"its axle peaks are {got:.3g} s apart where the wheelbase at {abs(v):.3g} m/s "
            f"needs {delay:.3g} s (not this hump, or not both wheels on it)"
        )
    return ""


def _background_psd(rec, names, quiet, speeds_m_s):
    """Periodograms of each channel over the Hann segments of the quiet stretches.

    Segments of 4 s (at most a quarter of the quiet samples), half
    overlapping, each wholly quiet and moving; with none, every moving one
    (an overestimate). Returns the frequencies (Hz), the periodograms
    ((m, q, nf), (m/s^2)^2/Hz) and each segment's mean speed (m/s).
    """
    fs = rec.fs_hz
    nper = int(min(4.0 * fs, max(quiet.sum() // 4, 16)))
    f, times, P = scipy.signal.spectrogram(
        rec.matrix(names), fs=fs, window="hann", nperseg=nper, noverlap=nper // 2, axis=-1
    )  # (q, nf, m)
    starts = np.round(times * fs).astype(int) - nper // 2
    hit = np.concatenate([[0], np.cumsum(~quiet)])
    travel = np.concatenate([[0.0], np.cumsum(np.abs(speeds_m_s))])
    mean_v = (travel[starts + nper] - travel[starts]) / nper
    keep = (hit[starts + nper] == hit[starts]) & (mean_v > 0.5)
    if not keep.any():
        keep = mean_v > 0.5
    if not keep.any():
        keep, mean_v = np.ones(starts.size, dtype=bool), np.maximum(mean_v, 0.5)
    return f, np.moveaxis(P[..., keep], -1, 0), mean_v[keep]
