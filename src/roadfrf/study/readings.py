"""What the paper leaves open in its own FRF methods, as readings of it.

The paper's Tables 4-5 (direct and shape-updated FRFs, Eq. 19-27) depend on
details it does not print: how its 5 % noise is defined, how long each hump
record is, how the spectra are taken, how Eq. 19-20 weights the speeds, the
band and thresholds of the shape update, which regularised inverse of
Eq. 16 it used and on what part of the record Eq. 33 is judged. A
:class:`Reading` fixes each of these; its defaults are the study's own
(:func:`roadfrf.study.run_study`), so the reading ``"roadfrf"`` gives the
study's Tables 4-5. :data:`READINGS` changes one factor at a time from it,
then combines the factors that matter. The module also holds the values
each factor may take and the constants the readings name.

:mod:`~roadfrf.study.readings_records` makes a reading's hump tests, drive,
spectra and FRFs; :func:`roadfrf.study.readings_run.run_readings` computes
the Tables 4-5 of every reading with the study's hump tests, drive and
estimator (the same random streams: only what a reading names changes).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal

from ..calibration.paper_fit import (
    DIRECT_WEIGHTINGS,
    SHAPE_BAND_HZ,
    SHAPE_BASES,
    SHAPE_PASSES,
    SHAPE_SEGMENTS,
    SHAPE_THRESHOLDS,
)
from ..errors import InputError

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
