"""The paper's own FRF methods under each reading of what the paper leaves open.

The paper's Tables 4-5 (direct and shape-updated FRFs, Eq. 19-27) depend on
details it does not print: how its 5 % noise is defined, how long each hump
record is, how the spectra are taken, how Eq. 19-20 weights the speeds, the
band and thresholds of the shape update, which regularised inverse of
Eq. 16 it used and on what part of the record Eq. 33 is judged. A
:class:`Reading` fixes each of these; its defaults are the study's own
(:func:`roadfrf.study.run_study`), so the reading ``"roadfrf"`` gives the
study's Tables 4-5. :data:`READINGS` changes one factor at a time from it,
then combines the factors that matter; :func:`run_readings` computes the
Tables 4-5 of every reading with the study's hump tests, drive and
estimator (the same random streams: only what a reading names changes).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.fft
import scipy.signal

from ..calibration.paper_fit import (
    DIRECT_WEIGHTINGS,
    SHAPE_BAND_HZ,
    SHAPE_BASES,
    SHAPE_PASSES,
    SHAPE_SEGMENTS,
    SHAPE_THRESHOLDS,
    direct_frf,
    shape_update,
)
from ..calibration.passes import HumpData, _noise_std, hump_data
from ..errors import InputError
from ..model.frf import FRF, TabulatedResponse, model_frf
from ..model.roads import hump_contacts, iso8608_road
from ..records import Recording
from ..simulation.response import simulate_drive, simulate_hump
from .paper import PAPER_EPS, PAPER_METHODS
from .run import EVALUATION_BAND_M, Progress, estimate, relative_error
from .scenario import _DRIVE, _ROAD, Scenario, _hump_rng, _rng

__all__ = [
    "NOISE_REFERENCES",
    "NOISE_COLOURS",
    "FFT_LENGTHS",
    "WINDOWS",
    "REGULARIZATIONS",
    "ERROR_FORMS",
    "BAND_NOISE_HZ",
    "PASS_EXTRA_S",
    "AGREEMENT",
    "Reading",
    "READINGS",
    "noise_levels",
    "unit_noise",
    "noisy_humps",
    "hump_spectra",
    "paper_frfs",
    "noisy_drive",
    "error_forms",
    "agreement",
    "run_readings",
]

NOISE_REFERENCES = ("record", "pass", "peak")
NOISE_COLOURS = ("white", "band")
FFT_LENGTHS = ("fast", "pow2", "padded")
WINDOWS = ("none", "exponential", "hann")
REGULARIZATIONS = ("wiener", "tikhonov", "tsvd")
#: Forms of Eq. 33: whole record (the paper's words), whole band with
#: ``drop_s`` dropped at each end, the road's band of waves (0.7-50 m) with
#: and without the ends dropped.
ERROR_FORMS = ("record", "trimmed", "band", "band-untrimmed")
#: Upper edge of band-limited noise (Hz): a 4th-order Butterworth low-pass.
BAND_NOISE_HZ = 50.0
#: The "pass" of a hump test: until the trailing wheel leaves the hump, plus this (s).
PASS_EXTRA_S = 1.0
#: Value of the exponential window at a hump record's end.
EXPONENTIAL_END = 0.01
#: Zero padding of the ``"padded"`` FFT length (times the longest record).
PADDING = 8
#: A cell agrees with the paper when within this fraction of the paper's figure.
AGREEMENT = 0.25

#: Purpose key of the other noise draws of the hump tests (after the study's own keys).
_DRAWS = 100

NoiseReference = Literal["record", "pass", "peak"]


@dataclass(frozen=True)
class Reading:
    """One reading of what the paper leaves open; the defaults are the study's.

    Attributes
    ----------
    name : str
        Short name (a row of the table).
    what : str
        What the reading changes, with the paper's words where it has any.
    hump_noise, drive_noise : {"record", "pass", "peak"}
        Noise standard deviation of each channel as 5 % (the scenario's
        level) of: its standard deviation over the whole record; its RMS
        over the pass (t = 0 until :data:`PASS_EXTRA_S` after the trailing
        wheel leaves the hump; the whole record for the drive); its peak
        ``max |y|``. For the hump tests and for the drive.
    noise_colour : {"white", "band"}
        White, or low-passed to :data:`BAND_NOISE_HZ` (same standard deviation).
    hump_decay_s : float
        Settling time recorded after the trailing wheel leaves the hump (s).
    n_fft : {"fast", "pow2", "padded"}
        Common FFT length of the hump tests: ``next_fast_len`` of the longest
        record, the next power of two, or :data:`PADDING` times zero padding.
    window : {"none", "exponential", "hann"}
        Window on every hump record (accelerations and hump alike): none, a
        decaying exponential down to :data:`EXPONENTIAL_END` at the end, a
        Hann window over the record.
    weighting : {"ls", "transpose", "normalised", "noise"}
        Reading of Eq. 19-20 (:func:`roadfrf.calibration.paper_fit.direct_frf`).
    shape_band_hz : (float, float)
        Band the 80 elements of the shape update cover (Hz).
    shape_segments, shape_passes : int
        Number of elements and of halving passes.
    shape_threshold, shape_basis : str
        Readings of Eq. 27 and Eq. 22 (:func:`roadfrf.calibration.paper_fit.shape_update`).
    regularization : {"wiener", "tikhonov", "tsvd"}
        The regularised inverse of Eq. 16 (:func:`roadfrf.estimate`).
    error : {"record", "trimmed", "band", "band-untrimmed"}
        Form of Eq. 33 shown in the table (:data:`ERROR_FORMS`).
    noise_draw : int
        0: the study's noise streams for the hump tests; another number: an
        independent draw of the same noise (the realisation's own scatter).
    """

    name: str
    what: str = ""
    hump_noise: NoiseReference = "record"
    drive_noise: NoiseReference = "record"
    noise_colour: Literal["white", "band"] = "white"
    hump_decay_s: float = 8.0
    n_fft: Literal["fast", "pow2", "padded"] = "fast"
    window: Literal["none", "exponential", "hann"] = "none"
    weighting: Literal["ls", "transpose", "normalised", "noise"] = "ls"
    shape_band_hz: tuple = SHAPE_BAND_HZ
    shape_segments: int = SHAPE_SEGMENTS
    shape_passes: int = SHAPE_PASSES
    shape_threshold: Literal["part", "joint", "complex"] = "part"
    shape_basis: Literal["c1", "printed", "swapped"] = "c1"
    regularization: Literal["wiener", "tikhonov", "tsvd"] = "wiener"
    error: Literal["record", "trimmed", "band", "band-untrimmed"] = "record"
    noise_draw: int = 0

    def __post_init__(self) -> None:
        allowed = {
            "hump_noise": NOISE_REFERENCES,
            "drive_noise": NOISE_REFERENCES,
            "noise_colour": NOISE_COLOURS,
            "n_fft": FFT_LENGTHS,
            "window": WINDOWS,
            "weighting": DIRECT_WEIGHTINGS,
            "shape_threshold": SHAPE_THRESHOLDS,
            "shape_basis": SHAPE_BASES,
            "regularization": REGULARIZATIONS,
            "error": ERROR_FORMS,
        }
        for key, values in allowed.items():
            if getattr(self, key) not in values:
                raise InputError(
                    f"Reading {self.name!r}: {key} = {getattr(self, key)!r}; allowed: "
                    f"{', '.join(values)}.",
                    parameter=key,
                )
        low, high = self.shape_band_hz
        if not (0 <= low < high) or self.hump_decay_s <= 0:
            raise InputError(f"Reading {self.name!r}: needs 0 <= band low < high, decay > 0.")
        object.__setattr__(self, "shape_band_hz", (float(low), float(high)))

    def changes(self) -> dict:
        """The fields that differ from the study's reading, as JSON-able values.

        Returns
        -------
        dict
            ``{field: value}``; empty for the study's own reading.
        """
        base = Reading("roadfrf")
        out = {}
        for f in dataclasses.fields(self):
            if f.name in ("name", "what"):
                continue
            value = getattr(self, f.name)
            if value != getattr(base, f.name):
                out[f.name] = list(value) if isinstance(value, tuple) else value
        return out

    def computation(self) -> Reading:
        """The same reading with the error form and name set aside (what is computed).

        Returns
        -------
        Reading
            Equal for two readings that differ only in the form of Eq. 33.
        """
        return dataclasses.replace(self, name="", what="", error="record")


def _r(name: str, what: str, **changes) -> Reading:
    return Reading(name, what, **changes)


# Factors, each quoted from the paper where it speaks of them.
_COMBINED_NOISE = dict(hump_noise="peak", drive_noise="peak")

#: The readings of the experiment: the study's own, one factor at a time,
#: then combinations of the factors that move the figures.
READINGS = (
    _r("roadfrf", "the study's reading (the defaults of Reading)"),
    # noise: "a 5% Gaussian noise is considered"; abstract: "5% Gaussian white noise"
    _r("noise: pass RMS", "hump noise 5 % of each channel's RMS over the pass", hump_noise="pass"),
    _r("noise: peak, humps", "hump noise 5 % of each channel's peak", hump_noise="peak"),
    _r("noise: peak, all", "hump and drive noise 5 % of each channel's peak", **_COMBINED_NOISE),
    _r("noise: band-limited", "noise low-passed to 50 Hz, same std", noise_colour="band"),
    # record length: "the initial position can be right in front of the hump"; no end given
    _r("record: 2.5 s settling", "2.5 s kept after the trailing wheel", hump_decay_s=2.5),
    _r("record: 4 s settling", "4 s kept after the trailing wheel leaves", hump_decay_s=4.0),
    _r("record: 16 s settling", "16 s kept after the trailing wheel leaves", hump_decay_s=16.0),
    # spectra: "Fourier transform" only
    _r("FFT: power of two", "FFT length the next power of two", n_fft="pow2"),
    _r("FFT: padded x8", "hump records zero-padded to 8 times their length", n_fft="padded"),
    _r("window: exponential", "exponential window to 1 % at the record end", window="exponential"),
    _r("window: Hann", "Hann window over each hump record", window="hann"),
    # Eq. 20 prints R^T
    _r("Eq. 20: R^T", "Eq. 20 as printed, plain transpose", weighting="transpose"),
    _r(
        "Eq. 20: speeds equal",
        "each speed's spectra divided by the norm of its R_i",
        weighting="normalised",
    ),
    _r("Eq. 20: noise-weighted", "each test weighted by 1/its noise std", weighting="noise"),
    # "The vehicle FRF curve is divided into 80 segments"
    _r("shape: 0-200 Hz", "80 segments over the whole curve, to Nyquist", shape_band_hz=(0, 200)),
    _r("shape: 0-50 Hz", "80 segments over 0-50 Hz", shape_band_hz=(0, 50)),
    _r("shape: 0-20 Hz", "80 segments over 0-20 Hz", shape_band_hz=(0, 20)),
    _r("shape: 8 passes", "8 halvings instead of 4 ('until it converges')", shape_passes=8),
    # "The maximum value of the imaginary or real part is taken as the initial threshold"
    _r("shape: joint threshold", "one beta^1 for real and imaginary", shape_threshold="joint"),
    _r(
        "shape: complex residual",
        "one weight per bin, from the complex residual",
        shape_threshold="complex",
    ),
    _r("shape: Eq. 22 printed", "slope functions with Eq. 22's signs", shape_basis="printed"),
    _r("shape: Eq. 22 swapped", "Eq. 22's two pieces on the other sides", shape_basis="swapped"),
    # "truncated singular value decomposition (TSVD) [34] or Tikhonov regularization"
    _r("inverse: Tikhonov", "Eq. 16 Tikhonov, one lambda by GCV", regularization="tikhonov"),
    _r("inverse: TSVD", "Eq. 16 TSVD, threshold by GCV", regularization="tsvd"),
    # Eq. 33 "||r_id(t) - r(t)|| / ||r(t)||"
    _r("error: ends dropped", "Eq. 33 with 10 s dropped at each end", error="trimmed"),
    _r("error: road band", "Eq. 33 in 0.7-50 m waves, ends dropped", error="band"),
    _r("error: road band, whole", "Eq. 33 in 0.7-50 m waves, whole record", error="band-untrimmed"),
    # the noise realisation: the same readings with other draws of the hump tests' noise
    *(
        _r(f"roadfrf, draw {k}", f"the study's reading, noise draw {k}", noise_draw=k)
        for k in (1, 2, 3)
    ),
    *(
        _r(
            f"speeds equal, draw {k}",
            f"speeds equal, noise draw {k}",
            weighting="normalised",
            noise_draw=k,
        )
        for k in (1, 2, 3)
    ),
    # combinations of the factors that move the figures towards the paper's
    _r("equal + padded", "speeds equal, padded x8", weighting="normalised", n_fft="padded"),
    _r("equal + 16 s", "speeds equal, 16 s settling", weighting="normalised", hump_decay_s=16.0),
    _r("padded + 16 s", "padded x8, 16 s settling", n_fft="padded", hump_decay_s=16.0),
    _r(
        "equal + padded + 16 s",
        "speeds equal, padded x8, 16 s settling",
        weighting="normalised",
        n_fft="padded",
        hump_decay_s=16.0,
    ),
    _r("noise-w + padded", "noise-weighted, padded x8", weighting="noise", n_fft="padded"),
    _r(
        "equal + padded + 0-50 Hz",
        "speeds equal, padded x8, shape over 0-50 Hz",
        weighting="normalised",
        n_fft="padded",
        shape_band_hz=(0, 50),
    ),
    _r(
        "equal + padded + Tikhonov",
        "speeds equal, padded x8, Tikhonov inverse",
        weighting="normalised",
        n_fft="padded",
        regularization="tikhonov",
    ),
    _r(
        "equal + pow2",
        "speeds equal, FFT length a power of two",
        weighting="normalised",
        n_fft="pow2",
    ),
)


def noise_levels(
    clean: np.ndarray, time_s: np.ndarray, reference: str, level: float, crossed_s: float
) -> np.ndarray:
    """Noise standard deviation of each channel under one definition of "5 % noise".

    Parameters
    ----------
    clean : ndarray, shape (q, n)
        The clean channels (m/s^2).
    time_s : ndarray, shape (n,)
        Their times (s), 0 when the leading wheel reaches the hump.
    reference : {"record", "pass", "peak"}
        What the level is a fraction of (:class:`Reading`).
    level : float
        The fraction (0.05).
    crossed_s : float
        Time the trailing wheel leaves the hump (s); ``inf`` for a drive.

    Returns
    -------
    ndarray, shape (q,)
        ``level`` times the standard deviation over the record, the RMS
        over ``t <= crossed_s + PASS_EXTRA_S``, or ``max |y|`` (m/s^2).
    """
    if reference == "record":
        ref = clean.std(axis=1)
    elif reference == "pass":
        during = time_s <= crossed_s + PASS_EXTRA_S
        ref = np.sqrt(np.mean(clean[:, during] ** 2, axis=1))
    else:
        ref = np.max(np.abs(clean), axis=1)
    return level * ref


def unit_noise(gen: np.random.Generator, shape: tuple, colour: str, fs_hz: float) -> np.ndarray:
    """Gaussian noise of unit standard deviation per row, white or band-limited.

    Parameters
    ----------
    gen : numpy.random.Generator
        The source; white noise is exactly ``gen.standard_normal(shape)``
        (the draw of :func:`roadfrf.simulation.response.add_noise`).
    shape : tuple of int
        ``(q, n)``.
    colour : {"white", "band"}
        Band-limited noise is the white draw low-passed to
        :data:`BAND_NOISE_HZ` (4th-order Butterworth, zero phase) and
        rescaled to unit standard deviation.
    fs_hz : float
        Sampling rate (Hz).

    Returns
    -------
    ndarray, shape ``shape``
        The noise.
    """
    z = gen.standard_normal(shape)
    if colour == "white":
        return z
    sos = scipy.signal.butter(4, BAND_NOISE_HZ, fs=fs_hz, output="sos")
    z = scipy.signal.sosfiltfilt(sos, z, axis=-1)
    return z / z.std(axis=-1, keepdims=True)


def noisy_humps(scenario: Scenario, reading: Reading) -> dict[float, tuple[Recording, np.ndarray]]:
    """The study's hump tests with the reading's record length and noise.

    The noise of each test comes from the study's stream for its speed, so
    the study's own reading gives the study's records exactly.

    Parameters
    ----------
    scenario : Scenario
        The car, hump, sampling, noise level, speeds and seed.
    reading : Reading
        Its ``hump_decay_s``, ``hump_noise`` and ``noise_colour``.

    Returns
    -------
    dict of float to (Recording, ndarray)
        Per signed speed (m/s): the noisy test and the noise standard
        deviation of each channel (m/s^2).
    """
    sc, car = scenario, scenario.vehicle
    out = {}
    for v in sc.speeds_m_s:
        clean = simulate_hump(
            car,
            v,
            fs_hz=sc.fs_hz,
            hump_height_m=sc.hump_height_m,
            hump_length_m=sc.hump_length_m,
            decay_s=reading.hump_decay_s,
            noise=0.0,
        )
        y = clean.matrix(clean.sensors)
        crossed = (car.wheelbase_m + sc.hump_length_m) / abs(v)
        sigma = noise_levels(y, clean.time_s, reading.hump_noise, sc.noise, crossed)
        gen = _hump_rng(sc, v)
        if reading.noise_draw:
            key = [int(sc.seed), _DRAWS, int(reading.noise_draw), int(round(abs(v) * 1000)), v < 0]
            gen = np.random.default_rng(np.random.SeedSequence(key))
        noisy = y + sigma[:, None] * unit_noise(gen, y.shape, reading.noise_colour, sc.fs_hz)
        channels = dict(zip(clean.sensors, noisy, strict=True))
        out[v] = (Recording(clean.time_s, channels, clean.speed_m_s, source=clean.source), sigma)
    return out


def _window(n: int, kind: str) -> np.ndarray:
    """The window of one hump record of ``n`` samples."""
    if kind == "none":
        return np.ones(n)
    if kind == "hann":
        return scipy.signal.windows.hann(n, sym=False)
    return np.exp(np.log(EXPONENTIAL_END) * np.arange(n) / max(n - 1, 1))


def hump_spectra(recordings, scenario: Scenario, reading: Reading) -> HumpData:
    """Spectra of hump tests on one grid, with the reading's FFT length and window.

    The study's FFT length without a window is :func:`roadfrf.calibration.passes.hump_data`
    itself. Any other is computed here the same way (unnormalised real
    FFTs), with the hump under each contact sampled at the records' times
    (:func:`roadfrf.model.roads.hump_contacts`; "the shape of the hump surface
    ... in the frequency domain is taken as the road roughness R") and the
    window multiplying the accelerations and the hump alike.

    Parameters
    ----------
    recordings : list of Recording
        Hump tests from :func:`noisy_humps`.
    scenario : Scenario
        The car and hump.
    reading : Reading
        Its ``n_fft`` and ``window``.

    Returns
    -------
    HumpData
        Spectra of the accelerations and of the hump under each contact.
    """
    sc = scenario
    geometry = (sc.vehicle.wheelbase_m, sc.hump_height_m, sc.hump_length_m)
    if reading.n_fft == "fast" and reading.window == "none":
        return hump_data(
            list(recordings),
            wheelbase_m=geometry[0],
            hump_height_m=geometry[1],
            hump_length_m=geometry[2],
        )
    longest = max(r.time_s.size for r in recordings)
    n_fft = {
        "fast": scipy.fft.next_fast_len(longest, real=True),
        "pow2": 1 << (longest - 1).bit_length(),
        "padded": scipy.fft.next_fast_len(PADDING * longest, real=True),
    }[reading.n_fft]
    Y, R, speeds = [], [], []
    for rec in recordings:
        v = float(rec.speed_m_s[0])
        w = _window(rec.time_s.size, reading.window)
        Y.append(scipy.fft.rfft(rec.matrix(rec.sensors) * w, n=n_fft, axis=-1))
        R.append(scipy.fft.rfft(hump_contacts(rec.time_s, v, *geometry) * w, n=n_fft, axis=-1))
        speeds.append(v)
    fs = recordings[0].fs_hz
    return HumpData(
        freq_hz=scipy.fft.rfftfreq(n_fft, 1.0 / fs),
        Y=np.stack(Y),
        R=np.stack(R),
        speeds_m_s=np.array(speeds),
        sensors=tuple(recordings[0].sensors),
        n_fft=n_fft,
        fs_hz=fs,
        wheelbase_m=float(geometry[0]),
    )


def paper_frfs(data: HumpData, reading: Reading, noise_std: np.ndarray) -> dict[str, FRF]:
    """The paper's direct (Eq. 19-20) and shape-updated (Eq. 21-27) FRFs under a reading.

    Built as :func:`roadfrf.calibration.dispatch.calibrate` builds its ``"direct"`` and
    ``"shape"`` FRFs, which the study's reading reproduces.

    Parameters
    ----------
    data : HumpData
        From :func:`hump_spectra`.
    reading : Reading
        Its ``weighting`` and ``shape_*`` fields.
    noise_std : ndarray, shape (k, q)
        Noise of each test and sensor (m/s^2), for ``weighting="noise"``.

    Returns
    -------
    dict of str to FRF
        ``{"direct": ..., "shape": ...}``.
    """
    f = data.freq_hz
    H = direct_frf(data.Y, data.R, weighting=reading.weighting, noise_std=noise_std)
    H[..., f == 0] = 0.0  # an acceleration FRF is zero at 0 Hz; Eq. 20 cannot tell
    keep = f <= data.fs_hz / 2
    shape = shape_update(
        f,
        H,
        band_hz=reading.shape_band_hz,
        n_segments=reading.shape_segments,
        n_passes=reading.shape_passes,
        basis=reading.shape_basis,
        threshold=reading.shape_threshold,
    )
    out = {}
    for method, model, band in (
        ("direct", TabulatedResponse(f[keep], H[..., keep]), (0.0, float(f[-1]))),
        ("shape", shape, reading.shape_band_hz),
    ):
        inband = (f > 0) & (f <= band[1])
        noise = _noise_std(data, model.response(f), inband)
        out[method] = FRF(
            sensors=data.sensors,
            wheelbase_m=data.wheelbase_m,
            method=method,
            band_hz=band,
            model=model,
            noise_std_m_s2=dict(zip(data.sensors, map(float, noise), strict=True)),
        )
    return out


def noisy_drive(scenario: Scenario, reading: Reading, clean=None):
    """The study's offline drive with the reading's noise.

    Parameters
    ----------
    scenario : Scenario
        Road class, length, speed, sampling, noise level and seed.
    reading : Reading
        Its ``drive_noise`` and ``noise_colour``.
    clean : (Recording, Profile), optional
        The drive without noise, when already simulated.

    Returns
    -------
    recording : Recording
        The noisy drive; the study's exactly for the study's reading.
    truth : Profile
        The rear track.
    clean : (Recording, Profile)
        The drive without noise, to pass back in.
    """
    sc = scenario
    if clean is None:
        road = iso8608_road(
            sc.road_class,
            road_length_m=sc.road_length_m + sc.vehicle.wheelbase_m,
            seed=_rng(sc, _ROAD),
        )
        clean = simulate_drive(
            sc.vehicle,
            road,
            road_length_m=sc.road_length_m,
            speed_m_s=sc.speed_m_s,
            fs_hz=sc.fs_hz,
            noise=0.0,
        )
    rec, truth = clean
    y = rec.matrix(rec.sensors)
    sigma = noise_levels(y, rec.time_s, reading.drive_noise, sc.noise, np.inf)
    noisy = y + sigma[:, None] * unit_noise(
        _rng(sc, _DRIVE), y.shape, reading.noise_colour, sc.fs_hz
    )
    channels = dict(zip(rec.sensors, noisy, strict=True))
    return Recording(rec.time_s, channels, rec.speed_m_s, source=rec.source), truth, clean


def error_forms(elevation_m: np.ndarray, truth_m: np.ndarray, scenario: Scenario) -> dict:
    """Eq. 33 in each of :data:`ERROR_FORMS`.

    Parameters
    ----------
    elevation_m, truth_m : ndarray, shape (n,)
        Estimated and true rear track (m).
    scenario : Scenario
        Sampling rate, speed and ``drop_s``.

    Returns
    -------
    dict of str to float
        ``eps`` (fractions) by form.
    """
    sc = scenario
    common = dict(fs_hz=sc.fs_hz, speed_m_s=sc.speed_m_s)
    return {
        "record": relative_error(elevation_m, truth_m),
        "trimmed": relative_error(elevation_m, truth_m, **common, drop_s=sc.drop_s),
        "band": relative_error(
            elevation_m, truth_m, **common, band_m=EVALUATION_BAND_M, drop_s=sc.drop_s
        ),
        "band-untrimmed": relative_error(elevation_m, truth_m, **common, band_m=EVALUATION_BAND_M),
    }


def agreement(tables: dict, form: str) -> dict:
    """How close one reading's Tables 4-5 are to the paper's.

    Parameters
    ----------
    tables : dict
        ``tables[method][case][sensor_case][form]`` for the paper's methods.
    form : str
        The form of Eq. 33 compared.

    Returns
    -------
    dict
        ``within`` (cells within :data:`AGREEMENT` of the paper's figure),
        ``cells`` (cells compared), ``median_ratio`` (median of ours over
        the paper's).
    """
    ratios = [
        tables[m][case][s][form] / PAPER_EPS[m][case][s]
        for m in PAPER_METHODS
        for case in tables.get(m, {})
        if case in PAPER_EPS[m]
        for s in tables[m][case]
    ]
    ratios = np.asarray(ratios, dtype=float)
    return {
        "within": int(np.sum(np.abs(ratios - 1) <= AGREEMENT)),
        "cells": int(ratios.size),
        "median_ratio": float(np.median(ratios)) if ratios.size else float("nan"),
    }


def run_readings(
    scenario: Scenario | None = None,
    readings=READINGS,
    *,
    cases=None,
    sensor_cases=None,
    progress: bool | Progress = True,
) -> dict:
    """Tables 4-5 (and the exact FRF's Table 6) under each reading.

    Parameters
    ----------
    scenario : Scenario, optional
        The paper's by default (its online drive is not used).
    readings : sequence of Reading
        :data:`READINGS` by default; names must be distinct.
    cases : sequence of str, optional
        Hump cases to compute (all of the scenario's by default).
    sensor_cases : sequence of str, optional
        Sensor cases to compute (all by default).
    progress : bool or Progress
        Progress lines on stderr.

    Returns
    -------
    dict
        Per reading name: ``what``, ``changes`` (fields against the study's
        reading), ``error`` (its form), ``direct`` and ``shape``
        (``[case][sensor_case][form] -> eps``), ``exact``
        (``[sensor_case][form]``), ``hump_noise_std_m_s2`` and
        ``drive_noise_std_m_s2`` (per speed and sensor; per sensor) and
        ``agreement`` (:func:`agreement`).
    """
    sc = Scenario() if scenario is None else scenario
    say = progress if isinstance(progress, Progress) else Progress(progress)
    names = [r.name for r in readings]
    if not names or len(set(names)) != len(names):
        raise InputError("readings need distinct names, at least one.", parameter="readings")
    hump_cases = [(c, s) for c, s in sc.hump_cases if cases is None or c in cases]
    sensors = [(n, s) for n, s in sc.sensor_cases if sensor_cases is None or n in sensor_cases]
    for asked, known, what in (
        (cases, [c for c, _ in sc.hump_cases], "hump case"),
        (sensor_cases, [n for n, _ in sc.sensor_cases], "sensor case"),
    ):
        unknown = [x for x in (asked or ()) if x not in known]
        if unknown:
            raise InputError(f"Unknown {what} {unknown[0]!r}; known: {', '.join(known)}.")
    exact_frf = model_frf(sc.vehicle.matrices(), sc.vehicle.wheelbase_m)
    clean = None
    computed: dict = {}
    exact: dict = {}
    out: dict = {}
    for reading in readings:
        key = reading.computation()
        if key not in computed:
            say(f"reading {reading.name!r}...")
            tests = noisy_humps(sc, reading)
            rec, truth, clean = noisy_drive(sc, reading, clean)

            def judge(frf: FRF, sensor_names, _rec=rec, _truth=truth, _reg=reading.regularization):
                """Eq. 33 in every form for one FRF and sensor case (:func:`error_forms`).

                Parameters
                ----------
                frf : FRF
                    The FRF inverted.
                sensor_names : sequence of str
                    The sensor case.
                _rec, _truth, _reg : Recording, Profile, str
                    The drive, its truth and the regularisation (bound here).

                Returns
                -------
                dict of str to float
                    eps by form.
                """
                est = estimate(_rec, frf, sensors=sensor_names, regularization=_reg)
                return error_forms(est.elevation_m, _truth.elevation_m, sc)

            tables = {m: {} for m in PAPER_METHODS}
            for case, speeds in hump_cases:
                recs = [tests[float(v)][0] for v in speeds]
                noise = np.stack([tests[float(v)][1] for v in speeds])
                frfs = paper_frfs(hump_spectra(recs, sc, reading), reading, noise)
                for m in PAPER_METHODS:
                    tables[m][case] = {n: judge(frfs[m], s) for n, s in sensors}
            drive_key = (reading.drive_noise, reading.noise_colour, reading.regularization)
            if drive_key not in exact:
                exact[drive_key] = {n: judge(exact_frf, s) for n, s in sensors}
            tables["exact"] = exact[drive_key]
            tables["hump_noise_std_m_s2"] = {
                f"{v:g}": dict(zip(rec.sensors, map(float, sd), strict=True))
                for v, (_, sd) in tests.items()
            }
            y = clean[0].matrix(rec.sensors)
            tables["drive_noise_std_m_s2"] = {
                s: float(np.std(rec.channels[s] - y[i])) for i, s in enumerate(rec.sensors)
            }
            computed[key] = tables
        tables = computed[key]
        out[reading.name] = {
            "what": reading.what,
            "changes": reading.changes(),
            "error": reading.error,
            **tables,
            "agreement": agreement(tables, reading.error),
        }
    say("readings computed")
    return out
