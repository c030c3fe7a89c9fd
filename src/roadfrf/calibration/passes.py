"""Hump tests checked and brought to one frequency grid (method.md sections 4 and 5).

Every identification method (:mod:`roadfrf.calibration.dispatch`) works on the hump
tests zero-padded to one common FFT length (each record starts at rest and
ends settled, so padding adds nothing), so tests of different durations
share one frequency grid. The hump under each contact is its exact
spectrum (:mod:`roadfrf.model.hump_shapes`) at the speed each wheel crosses it,
delayed to the instant it does (to a fraction of a sample when a pass was
found in a drive, :mod:`roadfrf.calibration.find_humps`):

.. math::

    R_i(f) = \\frac{f_s}{|v_i|} Z\\left(\\frac{f}{|v_i|}\\right)
    e^{-2 \\pi j f (t_i - t_{start})},

``t_i`` the instant contact ``i`` reaches the hump's start and ``t_start``
the record's first sample (the ``f_s`` factor makes it comparable with the
unnormalised FFT of the samples).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.fft

from ..errors import InputError
from ..limits import (
    HUMP_FS_MIN_HZ,
    HUMP_SPEED_MAX_M_S,
    WHEELBASE_RANGE_M,
    check_acceleration,
    check_rate,
    check_speed,
    dead_channel,
    real,
)
from ..records import Recording

__all__ = [
    "MIN_DECAY_S",
    "MIN_SETTLING_S",
    "MAX_SETTLED_RATIO",
    "MAX_END_RATIO",
    "HumpData",
    "HumpPass",
    "hump_data",
    "pass_data",
]

#: Settling time a hump record must hold after the trailing wheel leaves the hump (s).
MIN_DECAY_S = 2.0
#: Largest RMS of a hump record after its settling time, as a fraction of
#: its RMS while the wheels cross the hump: a single pass settles to the
#: noise (2 to 10 % measured with 5 to 20 % noise), a drive over a road
#: keeps moving (over 100 %).
MAX_SETTLED_RATIO = 0.5
#: Shortest settling a hump record may hold when its end has settled (s): a
#: record that stops a little before ``MIN_DECAY_S`` is used when its last
#: ``END_WINDOW_S`` keep under ``MAX_END_RATIO`` of the crossing's level.
MIN_SETTLING_S = 1.5
#: Length of a record's end judged for settling (s).
END_WINDOW_S = 0.3
#: Largest RMS of a short record's end, as a fraction of its RMS during the
#: crossing, for it to count as settled (the car's free decay is then below
#: a few percent of the response and the sensor noise dominates).
MAX_END_RATIO = 0.05


@dataclass(frozen=True, eq=False)
class HumpData:
    """Hump tests on one frequency grid, as :func:`hump_data` makes them.

    Spectra are unnormalised real FFTs of the records zero-padded to
    ``n_fft`` samples, ``X[m] = sum_n x[n] exp(-2 pi j m n / n_fft)``
    (numpy's sign convention), so that ``Y = H R`` bin by bin for an FRF
    ``H`` in s^-2.

    Attributes
    ----------
    freq_hz : ndarray, shape (nf,)
        Frequencies of the bins (Hz), ``m fs_hz / n_fft`` for
        ``m = 0 .. n_fft // 2``.
    Y : ndarray, shape (k, q, nf), complex
        Spectra of the measured accelerations (m/s^2 summed over samples),
        test by test, sensor by sensor in the order of ``sensors``.
    R : ndarray, shape (k, 2, nf), complex
        Spectra of the hump under the rear and front contact (m summed over
        samples), rebuilt from the speed, wheelbase and hump shape.
    speeds_m_s : ndarray, shape (k,)
        Speed of each test (m/s, signed: negative when reversing).
    sensors : tuple of str
        Names of the ``q`` sensors.
    n_fft : int
        Common FFT length (samples), at least the longest record.
    fs_hz : float
        Sampling rate (Hz), the same for every test.
    wheelbase_m : float
        Distance between the rear and front contacts (m).
    """

    freq_hz: np.ndarray
    Y: np.ndarray
    R: np.ndarray
    speeds_m_s: np.ndarray
    sensors: tuple[str, ...]
    n_fft: int
    fs_hz: float
    wheelbase_m: float


@dataclass(frozen=True, eq=False)
class HumpPass:
    """One crossing of the hump: the record and when and how fast each wheel met it.

    Attributes
    ----------
    recording : Recording
        The accelerations around the crossing (m/s^2), one uniform rate.
    lead_time_s : float
        Instant the leading wheel (front when moving forwards) reaches the
        hump's start, on the record's own time axis (s); any real number,
        not only a sample time.
    speed_m_s : float
        Signed speed of the leading wheel over the hump (m/s).
    trail_delay_s : float
        Time from the leading to the trailing wheel reaching the hump (s),
        ``L / |v|`` at constant speed.
    trail_speed_m_s : float
        Signed speed of the trailing wheel over the hump (m/s).
    """

    recording: Recording
    lead_time_s: float
    speed_m_s: float
    trail_delay_s: float
    trail_speed_m_s: float


def pass_data(
    passes: Sequence[HumpPass],
    *,
    wheelbase_m: float,
    shape,
    sensors: tuple[str, ...],
    road=None,
) -> HumpData:
    """Hump passes on one frequency grid, the hump under each contact from its exact spectrum.

    ``Y`` is the FFT of each record zero-padded to the common length;
    ``R_i = fs / |v_i| Z(f / |v_i|) exp(-2 pi j f (t_i - t_0))`` for the
    leading and trailing contact (module docstring), rows rear then front.

    Parameters
    ----------
    passes : sequence of HumpPass
        The crossings, all at one sampling rate (Hz), with the channels of
        ``sensors`` (m/s^2).
    wheelbase_m : float
        Distance between the contacts (m).
    shape : CosineHump, TrapezoidHump or MeasuredHump
        The hump (:mod:`roadfrf.model.hump_shapes`).
    sensors : tuple of str
        Channels to use, in this order.
    road : tuple of two ndarray, optional
        For one pass over a known road instead of the hump: the road under
        the rear and front contact at the record's samples (m); its FFT is
        the input spectrum, and ``shape`` is unused.

    Returns
    -------
    HumpData
        The spectra of the accelerations and of the hump under each contact.
    """
    fs = passes[0].recording.fs_hz
    n_fft = scipy.fft.next_fast_len(max(p.recording.time_s.size for p in passes), real=True)
    f = scipy.fft.rfftfreq(n_fft, 1.0 / fs)
    Y = np.stack([scipy.fft.rfft(p.recording.matrix(sensors), n=n_fft, axis=-1) for p in passes])
    if road is not None:
        R = scipy.fft.rfft(np.vstack(road), n=n_fft, axis=-1)[None]
    else:
        R = hump_spectra(passes, shape=shape, freq_hz=f)
    return HumpData(
        freq_hz=f,
        Y=Y,
        R=R,
        speeds_m_s=np.array([p.speed_m_s for p in passes]),
        sensors=tuple(sensors),
        n_fft=n_fft,
        fs_hz=fs,
        wheelbase_m=float(wheelbase_m),
    )


def hump_spectra(passes: Sequence[HumpPass], *, shape, freq_hz: np.ndarray) -> np.ndarray:
    """The hump under each contact of each pass, on the FFT grid ``freq_hz``.

    ``R_i = fs / |v_i| Z(f / |v_i|) exp(-2 pi j f (t_i - t_0))`` (with its
    images, :func:`_sampled_spectrum`), ``t_0`` the pass record's first
    sample, ``t_i`` the instant the contact meets the hump.

    Parameters
    ----------
    passes : sequence of HumpPass
        The crossings, all at one sampling rate (Hz).
    shape : CosineHump, TrapezoidHump or MeasuredHump
        The hump (:mod:`roadfrf.model.hump_shapes`).
    freq_hz : ndarray, shape (nf,)
        The grid (Hz), ``rfftfreq`` of any length at the passes' rate.

    Returns
    -------
    ndarray, shape (k, 2, nf), complex
        Rows rear then front (m per unit of the FFT, as the records').
    """
    f = np.asarray(freq_hz, dtype=float)
    R = np.empty((len(passes), 2, f.size), dtype=complex)
    for k, p in enumerate(passes):
        fs, t0 = p.recording.fs_hz, p.recording.time_s[0]
        lead = _sampled_spectrum(shape, f, fs, p.speed_m_s, p.lead_time_s - t0)
        trail = _sampled_spectrum(
            shape, f, fs, p.trail_speed_m_s, p.lead_time_s + p.trail_delay_s - t0
        )
        R[k] = (trail, lead) if p.speed_m_s > 0 else (lead, trail)
    return R


#: Images of the hump's spectrum summed on each side of the band (Poisson's
#: sum): the FFT of the hump sampled at the record's times, as the
#: accelerations are, without an anti-alias filter.
ALIAS_TERMS = 16


def _sampled_spectrum(
    shape, f: np.ndarray, fs: float, v: float, delay_s: float, images: int = ALIAS_TERMS
) -> np.ndarray:
    """FFT of the hump met at ``delay_s`` after the first sample at speed ``v``, sampled at ``fs``.

    Poisson's sum of the continuous transform ``fs / |v| Z(f / |v|)
    exp(-2 pi j f delay)`` over its images ``f + m fs``, ``|m| <=``
    ``images`` (default :data:`ALIAS_TERMS`): exact for any ``delay_s``
    (not only whole samples).
    """
    images = f[:, None] + fs * np.arange(-images, images + 1)[None, :]
    terms = shape.spectrum(images / abs(v)) * np.exp(-2j * np.pi * images * delay_s)
    return fs / abs(v) * terms.sum(axis=1)


def _constant_speed(rec: Recording) -> float:
    """The recording's one speed (m/s, signed); an error unless it is constant and non-zero."""
    if rec.speed_m_s is None:
        raise InputError(f"{rec.source}: no 'speed' column; every hump test needs its speed.")
    v = rec.speed_m_s
    if np.any(v == 0):
        raise InputError(f"{rec.source}: column 'speed' is 0; a hump test needs a non-zero speed.")
    if np.ptp(v) > 1e-6 * np.abs(v).max():
        raise InputError(
            f"{rec.source}: column 'speed' changes; a hump test needs a constant speed."
        )
    return float(v[0])


def hump_data(
    recordings: list[Recording],
    *,
    wheelbase_m: float,
    hump_height_m: float | None = None,
    hump_length_m: float | None = None,
    sensors: Sequence[str] | None = None,
    hump_shape=None,
) -> HumpData:
    """Check hump recordings and bring them to one frequency grid.

    The hump under each contact is its exact spectrum at the recording's
    speed, delayed to the instant the contact meets it (t = 0 when the
    leading wheel reaches the hump, method.md section 4; the trailing one
    ``L / |v|`` later): :func:`pass_data`. By default the hump is the
    cosine of Eq. 18,

    .. math::

        r(z) = \\frac{h}{2} \\left(1 - \\cos \\frac{2 \\pi z}{l}\\right),
        \\qquad 0 \\le z \\le l,

    zero elsewhere; ``hump_shape`` gives another.

    Parameters
    ----------
    recordings : list of Recording
        Hump tests, each at a constant non-zero speed (its ``speed``
        column, m/s), starting by t = 0 (s) and running on for the hump to
        pass both contacts plus ``MIN_DECAY_S`` (s) of settling, all at one
        sampling rate (Hz).
    wheelbase_m : float
        Distance between the rear and front contacts ``L`` (m), > 0.
    hump_height_m : float, optional
        Height of the cosine hump ``h`` (m), > 0; unused with ``hump_shape``.
    hump_length_m : float, optional
        Length of the cosine hump along the road ``l`` (m), > 0; unused
        with ``hump_shape``.
    sensors : sequence of str, optional
        Channels to use, in this order; every recording must have them. By
        default all channels of the first recording, which every other
        recording must have too (no more, no fewer).
    hump_shape : CosineHump, TrapezoidHump or MeasuredHump, optional
        The hump's shape (:mod:`roadfrf.model.hump_shapes`); the cosine of the
        given height and length when omitted.

    Returns
    -------
    HumpData
        The spectra of the accelerations and of the hump under each contact
        on the common grid.

    Raises
    ------
    InputError
        When a geometry value is not finite and > 0 (its ``parameter`` names
        it), a recording lacks a sensor or its speed, a speed is zero or
        changes, the rates differ, a channel is constant, or a record is too
        short or starts after t = 0.
    """
    from ..model.hump_shapes import hump_shape as _the_shape

    recordings = _recording_list(recordings)
    for name, value, (low, high) in (("wheelbase_m", wheelbase_m, WHEELBASE_RANGE_M),):
        number = real(value, name, what="a finite length > 0 m")
        if not number > 0:
            raise InputError(
                f"{name} = {value!r} is not usable; a finite length > 0 m is required.",
                parameter=name,
            )
        if not low <= number <= high:
            raise InputError(
                f"{name} = {number:g} m is outside the {low:g} to {high:g} m expected of "
                "a road vehicle; a length in metres is required.",
                parameter=name,
            )
    shape = _the_shape(hump_shape, hump_height_m=hump_height_m, hump_length_m=hump_length_m)
    hump_length_m = shape.length_m
    names = tuple(recordings[0].sensors) if sensors is None else _sensor_names(sensors)
    if not names:
        raise InputError(
            "sensors is empty; name at least one channel of the recordings.", parameter="sensors"
        )
    for rec in recordings:
        if sensors is None and set(rec.sensors) != set(names):
            raise InputError(
                f"{rec.source}: sensors {', '.join(rec.sensors)} differ from "
                f"{recordings[0].source}'s {', '.join(names)}; "
                "all hump tests need the same sensors."
            )
        missing = [c for c in names if c not in rec.channels]
        if missing:
            raise InputError(
                f"{rec.source}: no channel {missing[0]!r}; sensors may name only channels "
                f"every hump test has ({', '.join(rec.sensors)} here).",
                parameter="sensors",
            )
    fs = recordings[0].fs_hz
    speeds = []
    for rec in recordings:
        check_rate(rec.fs_hz, rec.source, low_hz=HUMP_FS_MIN_HZ)
        if abs(rec.fs_hz - fs) > 1e-6 * fs:
            raise InputError(
                f"{rec.source}: sampled at {rec.fs_hz:g} Hz, {recordings[0].source} at {fs:g} Hz; "
                "all hump tests need the same rate."
            )
        v = _constant_speed(rec)
        check_speed(v, f"{rec.source}, column 'speed'", limit_m_s=HUMP_SPEED_MAX_M_S)
        for c in names:
            check_acceleration(rec.channels[c], f"{rec.source}: channel {c!r}")
            why = dead_channel(rec.channels[c])
            if why is not None:
                raise InputError(
                    f"{rec.source}: channel {c!r} {why}; a working sensor is required."
                )
        _check_settled(rec, v, names, wheelbase_m, hump_length_m)
        if rec.time_s[0] > 0:
            raise InputError(
                f"{rec.source}: starts at t = {rec.time_s[0]:g} s; a hump test must start "
                "by t = 0, when the leading wheel reaches the hump."
            )
        _check_single_pass(rec, v, names, wheelbase_m, hump_length_m)
        speeds.append(v)
    passes = [
        HumpPass(rec, 0.0, v, wheelbase_m / abs(v), v)
        for rec, v in zip(recordings, speeds, strict=True)
    ]
    return pass_data(passes, wheelbase_m=wheelbase_m, shape=shape, sensors=names)


def _check_settled(rec: Recording, v: float, names, wheelbase_m: float, length_m: float) -> None:
    """An error unless the record holds the crossing and the car's settling after it.

    ``MIN_DECAY_S`` after the trailing wheel leaves the hump is always
    enough; a record that stops earlier (but after ``MIN_SETTLING_S``) is
    used when its last ``END_WINDOW_S`` keep under ``MAX_END_RATIO`` of
    the crossing's RMS in every channel.
    """
    t = rec.time_s
    crossed = (wheelbase_m + length_m) / abs(v)
    need = crossed + MIN_DECAY_S
    if t[-1] >= need:
        return
    ratio = np.inf
    if t[-1] >= crossed + MIN_SETTLING_S:
        during = (t >= 0) & (t <= crossed + 0.5)
        end = t >= t[-1] - END_WINDOW_S
        ratios = []
        for c in names:
            a = rec.channels[c] - np.median(rec.channels[c])
            with np.errstate(all="ignore"):
                ratios.append(np.sqrt(np.mean(a[end] ** 2) / np.mean(a[during] ** 2)))
        ratio = float(np.max(ratios))  # every channel settled, the slow body too
        if ratio <= MAX_END_RATIO:
            return
    still = "" if not np.isfinite(ratio) else f" and its last {END_WINDOW_S:g} s keep {ratio:.0%} "
    if still:
        still += "of the crossing's level (the car still moves)"
    raise InputError(
        f"{rec.source}: ends at t = {t[-1]:g} s, {t[-1] - crossed:.3g} s after the trailing "
        f"wheel left the hump at {v:g} m/s{still}; a hump test must hold the car's settling "
        f"after the hump ({MIN_DECAY_S:g} s, to t = {need:.3g} s, is always enough)."
    )


def _recording_list(recordings) -> list[Recording]:
    """``recordings`` as a list of Recording, or an InputError naming the parameter."""
    if isinstance(recordings, Recording):
        raise InputError(
            "recordings is one Recording; a list of hump tests at two or more distinct speeds "
            "is required, such as [hump_20, hump_11].",
            parameter="recordings",
        )
    if isinstance(recordings, (str, bytes, dict)) or not hasattr(recordings, "__iter__"):
        raise InputError(
            f"recordings is a {type(recordings).__name__}; a list of Recording (hump tests at "
            "two or more distinct speeds) is required.",
            parameter="recordings",
        )
    recordings = list(recordings)
    if not recordings:
        raise InputError(
            "recordings is empty; hump tests at two or more distinct speeds are required.",
            parameter="recordings",
        )
    for i, rec in enumerate(recordings):
        if not isinstance(rec, Recording):
            raise InputError(
                f"recordings[{i}] is a {type(rec).__name__}; a Recording (from "
                "roadfrf.read_recording) is required.",
                parameter="recordings",
            )
    return recordings


def _sensor_names(sensors) -> tuple[str, ...]:
    """``sensors`` as a tuple of names; a single string is refused, not read letter by letter."""
    if isinstance(sensors, str):
        raise InputError(
            f"sensors = {sensors!r} is one string; a list of names such as [{sensors!r}] is "
            "required.",
            parameter="sensors",
        )
    try:
        names = tuple(sensors)
    except TypeError:
        raise InputError(
            f"sensors is a {type(sensors).__name__}; a list of channel names is required.",
            parameter="sensors",
        ) from None
    bad = next((n for n in names if not isinstance(n, str)), None)
    if bad is not None:
        raise InputError(
            f"sensors holds {bad!r}; channel names (strings) are required.", parameter="sensors"
        )
    return names


def _check_single_pass(
    rec: Recording, v: float, names, wheelbase_m: float, hump_length_m: float
) -> None:
    """An error unless the record is one crossing of the hump with the car settling after it.

    The accelerations' RMS after both wheels have left the hump and
    ``MIN_DECAY_S`` has passed must stay below :data:`MAX_SETTLED_RATIO` of
    their RMS during the crossing (and 1 s after it), in the median over the
    channels; a long drive given as a hump test keeps moving.
    """
    t = rec.time_s
    crossed = (wheelbase_m + hump_length_m) / abs(v)
    during = (t >= 0) & (t <= crossed + 1.0)
    after = t > crossed + MIN_DECAY_S
    if after.sum() < 10 or during.sum() < 2:
        return
    ratios = []
    for c in names:
        a = rec.channels[c] - np.median(rec.channels[c])
        with np.errstate(all="ignore"):
            ratios.append(np.sqrt(np.mean(a[after] ** 2) / np.mean(a[during] ** 2)))
    ratio = float(np.median(ratios))
    if not ratio <= MAX_SETTLED_RATIO:
        settled_s = t[-1] - crossed - MIN_DECAY_S
        raise InputError(
            f"{rec.source}: not one pass over the hump, since {settled_s:.3g} s "
            f"after both wheels crossed it at {v:g} m/s and settled (from t = "
            f"{crossed + MIN_DECAY_S:.3g} s) the accelerations keep {ratio:.0%} of their level "
            f"during the crossing; a hump test that settles to under {MAX_SETTLED_RATIO:.0%} "
            "is required (a drive over a road is not one)."
        )


def _fit_coherence(data: HumpData, H: np.ndarray) -> np.ndarray:
    """Per-frequency fit quality ``1 - sum|Y - H R|^2 / sum|Y|^2`` over sensors and tests."""
    pred = np.einsum("qcf,kcf->kqf", H, data.R)
    num = np.sum(np.abs(data.Y - pred) ** 2, axis=(0, 1))
    den = np.sum(np.abs(data.Y) ** 2, axis=(0, 1))
    return 1.0 - num / np.where(den > 0, den, 1.0)


def _noise_std(data: HumpData, H: np.ndarray, band: np.ndarray) -> np.ndarray:
    """Per-sensor noise standard deviation (m/s^2) from the fit residuals in ``band``.

    For white noise of variance ``s^2`` an unnormalised rfft bin has
    ``E |N|^2 = n_fft s^2``.
    """
    resid = data.Y[..., band] - np.einsum("qcf,kcf->kqf", H[..., band], data.R[..., band])
    return np.sqrt(np.mean(np.abs(resid) ** 2, axis=(0, 2)) / data.n_fft)


#: Smallest noise standard deviation assumed of a channel, as a fraction of
#: its level during the crossing: noise-free (simulated) records still hold
#: the model's discretisation error, about 1e-4 of the response.
QUIET_FLOOR = 1e-3


def quiet_noise_power(recordings: list[Recording], data: HumpData, length_m: float) -> np.ndarray:
    """Expected noise power per bin of each hump test, from where the car is still.

    Where the car is at rest (before t = 0) or has settled (``MIN_DECAY_S``
    after the trailing wheel left the hump; the last ``END_WINDOW_S`` of a
    shorter record) the channels hold only the sensor noise; for white noise
    of standard deviation ``sigma`` over the record's ``n`` samples an
    unnormalised FFT bin has ``E |N|^2 = n sigma^2``.

    Parameters
    ----------
    recordings : list of Recording
        The hump tests, as given to :func:`hump_data`.
    data : HumpData
        Their spectra (for the sensors and speeds).
    length_m : float
        Length of the hump (m).

    Returns
    -------
    ndarray, shape (k, q, 1)
        ``n sigma_c^2`` per test and sensor ((m/s^2)^2).
    """
    out = np.empty((len(recordings), len(data.sensors), 1))
    for k, (rec, v) in enumerate(zip(recordings, data.speeds_m_s, strict=True)):
        t = rec.time_s
        crossed = (data.wheelbase_m + length_m) / abs(v)
        quiet = (t < 0) | (t > crossed + MIN_DECAY_S)
        if quiet.sum() < 0.5 * rec.fs_hz:
            quiet = t >= t[-1] - END_WINDOW_S
        for c, name in enumerate(data.sensors):
            a = rec.channels[name]
            floor = (QUIET_FLOOR * np.std(a[~quiet])) ** 2 if np.any(~quiet) else 0.0
            out[k, c, 0] = t.size * max(float(np.var(a[quiet])), floor, 1e-30)
    return out
