"""Hump passes found in an ordinary drive, aligned to a fraction of a sample, and the FRF from them.

A drive that crosses the calibration hump several times (at whatever
speeds, the ``speed`` column varying as recorded) holds hump tests; they
only need finding, timing and checking.

1. **Find.** A matched filter per speed: the response of a generic half
   car (the paper's, on this wheelbase) to the hump at speed ``v``,
   ``T_v = IFFT(H R_v)``, correlated with each channel; each sample takes
   the filter of the speed recorded there. The channels' outputs, each in
   units of its robust spread (median absolute deviation),
   are summed; a pass is a peak above :data:`DETECTION_LEVEL`. The spread is
   the one near that filter's speed (:data:`SPREAD_SPEED_BAND`). The peak's
   time is refined by a parabola through its three samples.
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
4. **Fit and refine.** The FRF is fitted to the passes kept
   (:func:`roadfrf.calibration.dispatch.fit_passes`, the hump's exact spectrum
   delayed to each wheel's crossing); each pass is then re-timed by the
   cross-correlation of its record with the response the FRF predicts
   (weighted by the background noise, peak refined by a parabola on an
   8-times finer lag grid), and the FRF refitted, :data:`REFINE_ROUNDS`
   times, with the maximum-likelihood weights of the background road.
   With an axle channel the half car is fitted with a time shift of each
   pass (the body alone is re-timed, :data:`BODY_REFINE_ROUNDS`; a re-timing
   against the fitted FRF would drift: a common shift of every pass and
   the tyres' damping are nearly the same phase lead, and alternating
   the two walked 1 ms off, 12 % of the FRF at 20 Hz), and with the
   ratios between the channels over the whole drive's steady stretches
   (:mod:`roadfrf.calibration.drive_ratios`), which do not depend on the road: the
   passes alone, in the road's own response, left the body modes 20 %
   off below 2 Hz. A pass whose residual stays far above the noise while
   the others fit (:data:`MISMATCH_RATIO`) is not this hump (an
   obstacle, a pothole, another bump) and is left out; so is one in which
   the hump looks larger or smaller than in the others (the least-squares
   gain of its predicted response, :data:`MAX_GAIN_SPREAD`), and the FRF is
   refitted without it: over a rough road a residual can stay within the
   road's while the FRF's scale follows the odd pass.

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
from .drive_ratios import channel_ratios
from .passes import HumpData, HumpPass, _sampled_spectrum, hump_spectra, pass_data

__all__ = [
    "DETECTION_LEVEL",
    "BODY_DETECTION_LEVEL",
    "PRE_S",
    "POST_S",
    "MAX_SPEED_CHANGE",
    "DELAY_TOLERANCE",
    "MISMATCH_RATIO",
    "REFINE_ROUNDS",
    "BODY_REFINE_ROUNDS",
    "PassReport",
    "HumpSearch",
    "find_humps",
    "calibrate_drive",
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
#: A pass whose residual exceeds this many times the noise, while the fit
#: as a whole explains its data, is not a pass of this hump.
MISMATCH_RATIO = 4.0
#: Width ``beta`` of the background's weights in the logarithm of speed
#: (module docstring): segments within about 15 % of a pass's speed count.
BACKGROUND_SPEED_WIDTH = 0.15
#: Largest relative departure of a pass's hump gain from the median's
#: (:func:`_pass_gains`): the same hump's passes agree within 1.4 % at 5 %
#: noise on a class A road; a 3 cm x 0.4 m bump among 2 cm x 0.5 m passes
#: stands 49 % off.
MAX_GAIN_SPREAD = 0.05
#: Largest change of a pass's timing at the first re-timing (s).
FIRST_LAG_S = 0.5
#: How long past a pass's record its predicted response is taken out (s).
PREDICTION_TAIL_S = 10.0
#: Re-timing and refitting rounds after the first fit. Each round takes the
#: channel ratios from the drive less the passes as the last FRF predicts
#: them; a second round took what the first FRF's error had left of the
#: humps there (a 7 cm road hump's, heavy car: FRF error 2.5 % -> 1.4 %).
REFINE_ROUNDS = 2
#: The same without an axle channel: the body alone times a pass too
#: loosely for its shift to be fitted with the car, so each round re-times
#: the passes against the FRF and refits it, the last with the background
#: road's weights.
BODY_REFINE_ROUNDS = 3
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


def _speeds(rec: Recording, speed_m_s: float | None) -> np.ndarray:
    """The drive's speed per sample (m/s), from its column or ``speed_m_s``."""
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


def _parabola(y: np.ndarray, k: int) -> float:
    """Fractional offset of the peak of ``y`` at ``k`` by a parabola through three samples."""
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
    v = _speeds(rec, speed_m_s)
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
        t_lead = float(t[0] + (k + _parabola(z, k)) / fs)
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


def _retime(
    data: HumpData, H: np.ndarray, noise: np.ndarray, band: np.ndarray, max_lag_s: float = 0.05
) -> np.ndarray:
    """Time correction of each pass (s): the peak of the noise-weighted cross-correlation.

    ``c(tau) = sum_f Re[Y conj(H R) / E|N|^2 exp(2 pi j f tau)]`` over the
    band, on a lag grid 8 times finer than the samples, peak refined by a
    parabola; positive when the pass's record is later than assumed.
    """
    P = np.einsum("qcf,kcf->kqf", H, data.R)
    C = np.sum(data.Y * np.conj(P) / noise, axis=1) * band  # (k, nf)
    up = 8
    n_fine = data.n_fft * up
    c = scipy.fft.irfft(C, n=n_fine, axis=-1)  # c[m] at lag m / (fs up)
    max_lag = int(max_lag_s * data.fs_hz * up)
    lags = np.concatenate([np.arange(0, max_lag + 1), np.arange(-max_lag, 0)])
    cc = c[:, lags]
    out = np.empty(cc.shape[0])
    order = np.argsort(lags)
    for k in range(cc.shape[0]):  # a handful of passes
        row = cc[k, order]
        j = int(np.argmax(row))
        out[k] = (lags[order][j] + _parabola(row, j)) / (data.fs_hz * up)
    return out


def calibrate_drive(
    recording: Recording,
    *,
    wheelbase_m: float,
    hump_shape,
    method: str = "halfcar",
    sensors: Sequence[str] | None = None,
    speed_m_s: float | None = None,
    force: bool = False,
):
    """The FRF from the hump passes of a drive (module docstring, steps 1-4).

    Parameters
    ----------
    recording : Recording
        The drive: accelerations (m/s^2) and its ``speed`` column (m/s).
    wheelbase_m : float
        Distance between the contacts (m).
    hump_shape : CosineHump, TrapezoidHump or MeasuredHump
        The hump (:mod:`roadfrf.model.hump_shapes`).
    method : {"halfcar", "modal", "shape", "direct"}
        The identification method (:mod:`roadfrf.calibration.dispatch`).
    sensors : sequence of str, optional
        Channels to use; all by default.
    speed_m_s : float, optional
        One speed for the whole drive (m/s), instead of its column.
    force : bool, default False
        Return an FRF the verdict refuses instead of raising.

    Returns
    -------
    frf : FRF
        The identified FRF; ``info["passes"]`` lists every candidate pass.
    search : HumpSearch
        The passes, as finally timed and kept.

    Raises
    ------
    InputError
        As :func:`find_humps`; when fewer than two passes at distinct speeds
        remain, or the FRF does not explain them (unless ``force``).
    """
    from .verdict import UnexplainedData, Verdict, refused

    search = find_humps(
        recording,
        wheelbase_m=wheelbase_m,
        hump_shape=hump_shape,
        sensors=sensors,
        speed_m_s=speed_m_s,
    )
    reports = list(search.reports)
    passes = list(search.passes)
    if len(passes) < 2:
        raise InputError(
            f"{recording.source}: {len(passes)} usable pass over the hump "
            f"({_summary(reports)}); at least two at different speeds are required."
        )
    names = tuple(search.sensors)
    speeds = _speeds(recording, speed_m_s)
    road_free = channel_ratios(recording, names, wheelbase_m=wheelbase_m, speeds_m_s=speeds)
    initial_ratios = road_free
    fit = dict(
        search=search,
        recording=recording,
        names=names,
        speeds=speeds,
        hump_shape=hump_shape,
        wheelbase_m=wheelbase_m,
        method=method,
    )
    frf, passes, reports, data, road_free = _fit_rounds(passes, reports, road_free, **fit)
    while len(passes) >= 3:  # one at a time: an odd pass pulls the FRF, and so the others' gains
        gains, gain_sd = _pass_gains(search, passes, frf, hump_shape, wheelbase_m)
        others = np.array([np.median(np.delete(gains, k)) for k in range(gains.size)])
        departure = np.abs(gains / others - 1)
        k = int(np.argmax(departure))
        if departure[k] <= max(MAX_GAIN_SPREAD, 5 * gain_sd[k] / others[k]):
            break
        reports = _drop(
            reports,
            passes[k],
            f"the hump looks {gains[k] / others[k]:.3g} times as large in it as "
            "in the others (not this hump, or disturbed)",
        )
        # Refitted from the passes as found: the timing fitted with the odd pass is its.
        kept = [
            p
            for p in search.passes
            if abs(p.lead_time_s - passes[k].lead_time_s) > 0.5
            and any(abs(p.lead_time_s - q.lead_time_s) < 0.5 for q in passes)
        ]
        frf, passes, reports, data, road_free = _fit_rounds(kept, reports, initial_ratios, **fit)
    if np.unique(np.round(data.speeds_m_s, 1)).size < 2:
        raise InputError(
            f"{recording.source}: the passes used are all at {data.speeds_m_s[0]:.3g} m/s; "
            "passes at two or more different speeds are required."
        )
    verdict = Verdict.from_info(frf.info["verdict"])
    if names == ("body",) and frf.method != "halfcar" and verdict.accepted:
        verdict = refused(
            verdict,
            "the body channel alone does not determine the car's body from these passes: no "
            "half car explains them, and a free modal model of one channel is not checked "
            "against the physics; calibrate with the axle channels too, or over humps on a "
            "smooth road",
        )
        frf.info["verdict"] = verdict.as_info()
    if road_free is not None and frf.method == "halfcar":
        frf.info["drive_ratios"] = road_free.as_info()
    frf.info["passes"] = [
        {
            "time_s": r.time_s,
            "speed_m_s": r.speed_m_s,
            "level": r.level,
            "used": r.used,
            "reason": r.reason,
        }
        for r in reports
    ]
    if not verdict.accepted and not force:
        raise UnexplainedData(f"Calibration refused: {verdict.reason}.", verdict)
    final = HumpSearch(
        passes,
        reports,
        search.background_psd,
        search.psd_freq_hz,
        names,
        search.background_speeds_m_s,
    )
    return frf, final


def _pass_gains(search, passes, frf, shape, wheelbase_m: float):
    """How large the hump looks in each pass under the FRF: the weighted LS gain and its error.

    ``a_k = sum Re(conj(P) Y) / E|N|^2 / sum |P|^2 / E|N|^2`` over the fitted
    band, ``P = H R_k`` the pass's predicted response as finally timed and
    ``E |N|^2`` its background. The same hump gives the same ``a`` in every
    pass (within a percent at 5 % noise); the shape of the FRF comes from the
    passes and the drive's channel ratios together, its scale from the
    passes alone, so one pass of another bump among four moved the FRF by 40 %
    while every residual stayed within the background's. Its standard error
    is ``sqrt(1 / (2 sum |P|^2 / E|N|^2))`` (real part of a complex Gaussian).
    """
    data = pass_data(passes, wheelbase_m=wheelbase_m, shape=shape, sensors=search.sensors)
    noise = _searched(search, passes).noise_power(data)
    band = (data.freq_hz > 0.2) & (data.freq_hz <= min(40.0, data.fs_hz / 2.2))
    P = np.einsum("qcf,kcf->kqf", frf.response(data.freq_hz[band]), data.R[..., band])
    w = 1.0 / noise[..., band]
    num = np.sum(np.real(np.conj(P) * data.Y[..., band]) * w, axis=(1, 2))
    den = np.sum(np.abs(P) ** 2 * w, axis=(1, 2))
    return num / den, np.sqrt(0.5 / den)


def _fit_rounds(
    passes, reports, road_free, *, search, recording, names, speeds, hump_shape, wheelbase_m, method
):
    """Fit, drop passes that are not this hump's, re-time, refit (module docstring, step 4).

    Returns the FRF, the passes kept as finally timed, the reports, the
    passes' data and the channel ratios the last fit used.
    """
    from .dispatch import fit_passes

    frf = None
    timed = any(c in ("rear_axle", "front_axle") for c in names)  # shifts fitted with the car
    rounds = REFINE_ROUNDS if timed else BODY_REFINE_ROUNDS
    for round_ in range(rounds + 1):
        data = pass_data(passes, wheelbase_m=wheelbase_m, shape=hump_shape, sensors=names)
        noise = _searched(search, passes).noise_power(data)
        last = round_ == rounds
        if frf is not None and road_free is not None:  # the ratios of the road alone
            road_free = channel_ratios(
                _without_humps(recording, names, passes, hump_shape, frf),
                names,
                wheelbase_m=wheelbase_m,
                speeds_m_s=speeds,
            )
        frf = fit_passes(
            data,
            noise,
            method=method,
            shape=hump_shape,
            names=[p.recording.source for p in passes],
            force=True,
            # coarse timing by the white fit, then ML weights (with the shifts fitted,
            # or once the re-timing is done: a coloured fit can absorb a delay)
            coloured=round_ > 0 if timed else last,
            starts=None if frf is None else [_modes(frf)],
            ratios=road_free,
            delays=timed,
            car_start=_car(frf),
        )
        ratios = np.array(frf.info["verdict"]["pass_ratios"])
        if last:
            fitted = frf.info.get("halfcar", {}).get("delays_s")
            if frf.method == "halfcar" and fitted is not None:  # the timing the FRF was fitted with
                passes = _shifted(passes, fitted)
            break
        bad = (ratios > MISMATCH_RATIO) & (ratios > 3 * np.median(ratios))
        if bad.any() and (~bad).sum() >= 2:
            for k in np.flatnonzero(bad):
                reports = _drop(
                    reports,
                    passes[k],
                    f"its residual is {ratios[k]:.3g} times the "
                    "noise where the others fit (not this hump's shape)",
                )
            passes = [p for k, p in enumerate(passes) if not bad[k]]
            continue
        band = (data.freq_hz > 0.2) & (data.freq_hz <= min(40.0, data.fs_hz / 2.2))
        H = frf.response(data.freq_hz)
        # The first re-timing may move a pass by up to half a second: a body
        # channel alone times a pass no better than its slow response.
        fitted = frf.info.get("halfcar", {}).get("delays_s") if frf.method == "halfcar" else None
        if round_ > 0 and fitted is not None:  # timed with the car, not against it
            shift = np.asarray(fitted)
        else:
            shift = _retime(data, H, noise, band, FIRST_LAG_S if round_ == 0 else 0.05)
        passes = _shifted(passes, shift)
    return frf, passes, reports, data, road_free


def _without_humps(recording: Recording, names, passes, shape, frf) -> Recording:
    """The drive less each pass's predicted hump response: the road alone, for the channel ratios.

    ``y(t) - irfft(H R_k)`` from the start of pass ``k``'s record over its
    length and :data:`PREDICTION_TAIL_S` more (the body's slow response
    outlasts the record: on the record's own grid it would wrap). Left in,
    a hump's transient cut by a ratio window's edges biases the ratios: the
    front and rear wheels' responses, a wheelbase apart, fall under
    different parts of the window. Below 4 Hz that had put the centre of
    mass 2 % of the wheelbase off behind a 7 cm road hump; at wheel hop it
    read as the tyres' damping (a 0.6 ms lead fitted to a car with none,
    6.6 % of its FRF). The passes are in the fit once, as passes.
    """
    fs = recording.fs_hz
    longest = max(p.recording.time_s.size for p in passes)
    n = scipy.fft.next_fast_len(longest + int(PREDICTION_TAIL_S * fs), real=True)
    f = scipy.fft.rfftfreq(n, 1.0 / fs)
    H = frf.response(f, names)
    R = hump_spectra(passes, shape=shape, freq_hz=f)
    predicted = scipy.fft.irfft(np.einsum("qcf,kcf->kqf", H, R), n=n, axis=-1)
    t = recording.time_s
    a = recording.matrix(list(names)).copy()
    for k, p in enumerate(passes):  # a handful of passes
        i0 = int(np.searchsorted(t, p.recording.time_s[0]))
        m = min(n, t.size - i0)
        a[:, i0 : i0 + m] -= predicted[k, :, :m]
    return Recording(t, dict(zip(names, a, strict=True)), None, source=recording.source)


def _shifted(passes, shift_s) -> list:
    """``passes`` with their lead times moved by ``shift_s`` (s, one per pass)."""
    return [
        HumpPass(p.recording, p.lead_time_s + dt, p.speed_m_s, p.trail_delay_s, p.trail_speed_m_s)
        for p, dt in zip(passes, shift_s, strict=True)
    ]


def _modes(frf) -> tuple:
    """A fitted FRF's modes as a start of the next modal search (frequencies, damping)."""
    return tuple(frf.info["poles_hz"]), tuple(frf.info["damping_ratio"])


def _car(frf) -> dict | None:
    """A fitted half car's parameters per kg of body mass, as the next search's start."""
    if frf is None or frf.method != "halfcar":
        return None
    return frf.info["halfcar"]["half_car_per_unit_body_mass"]


def _searched(search: HumpSearch, passes) -> HumpSearch:
    return HumpSearch(
        passes,
        search.reports,
        search.background_psd,
        search.psd_freq_hz,
        search.sensors,
        search.background_speeds_m_s,
    )


def _drop(reports, p: HumpPass, reason: str):
    """``reports`` with the pass of ``p`` marked unused for ``reason``."""
    out = []
    for r in reports:
        if r.used and abs(r.time_s - p.lead_time_s) < 0.5:
            r = PassReport(r.time_s, r.speed_m_s, r.level, False, reason)
        out.append(r)
    return out


def _summary(reports) -> str:
    """Why candidates were left out, in a phrase."""
    left = [f"t = {r.time_s:.1f} s: {r.reason}" for r in reports if not r.used]
    return "; ".join(left) if left else "no other candidate"
