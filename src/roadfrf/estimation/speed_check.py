"""A speed column against the speed the axle delay measures: refused, corrected or passed.

The delays of :mod:`roadfrf.estimation.axle_delay` give, chunk by chunk,
the ratio ``k = tau_measured / tau_column`` (for a constant speed
``k = v_column / v_data``): 1 for a right column, 3.6 for km/h, 2.237 for
mph, -1 for a wrong sign, 1.2 for a speedometer 20 % high. ``k`` is the
median over the chunks with a clear peak, its standard error
``1.4826 MAD / sqrt(m)`` over ``m`` chunks. The column contradicts the data
when ``|k - 1|`` exceeds :data:`SPEED_TOLERANCE` and four standard errors.

The delay measures ``v / L``, not ``v``: a wrong wheelbase in the FRF (an FRF
of another car) reads as a wrong speed. So a contradiction is refused by
default (``speed_check="refuse"``), naming the speed the data say;
``speed_check="correct"`` divides the speed by ``k`` and says so, where the
delay is measured to within :data:`CORRECTION_PRECISION`;
``speed_check="off"`` checks nothing.

The delay is measured through the FRF's axle responses; the plain
cross-correlation of the two channels measures it too, biased by their
phase difference but not by the FRF. When that one agrees with the column
(within :data:`PLAIN_AGREEMENT`) and the FRF's lies far from both (by
:data:`FRF_DISAGREEMENT`), the data contradict the FRF's axles, not the
speed: the speed is kept and a warning says so.

Without axle sensors the body's bounce and pitch show the delay
(:mod:`roadfrf.estimation.pitch_delay`), read through the FRF's body rows
alone. Where the FRF explains them only partly (their score below
:data:`~roadfrf.estimation.pitch_delay.FIT_SCORE`, as another car's FRF
does), the delay they show is the FRF's as much as the speed's: a
contradiction is warned of, the speed kept as given, never refused.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..limits import check_option
from ..vocabulary import SPEED_CHECKS, SpeedCheck
from .axle_delay import AxleDelays
from .pitch_delay import FIT_SCORE

__all__ = [
    "SPEED_CHECKS",
    "SPEED_TOLERANCE",
    "SpeedVerdict",
    "judge_speed",
    "measured_ratio",
    "pitch_fit",
    "speed_from_data",
]

#: Largest error of scale of a speed passed as it is: within it the IRI of an
#: estimate changes by a few percent, as a speedometer's usual error does.
SPEED_TOLERANCE = 0.05
#: Largest standard error of the measured ratio with which a speed is corrected.
CORRECTION_PRECISION = 0.01
#: Standard errors a ratio must lie from 1 to contradict the speed.
SIGNIFICANCE = 4.0
#: How close to 1 the plain cross-correlation's ratio must be for the data to
#: agree with the speed (its bias, the phase between the two axles' own
#: responses, stays within it).
PLAIN_AGREEMENT = 0.1
#: How far the FRF-compensated ratio must then lie from the plain one for the
#: FRF's axle responses, not the speed, to be what the data contradict.
FRF_DISAGREEMENT = 0.25
#: Units a speed column is often written in by mistake, as the factor to m/s's number.
UNITS = ((3.6, "km/h"), (2.236936, "mph"))


@dataclass(frozen=True)
class SpeedVerdict:
    """What the axle delay says of the speed.

    Attributes
    ----------
    speed_m_s : ndarray, shape (n,)
        The speed to use: the one given, or corrected.
    ratio : float or None
        ``k``, the speed's error of scale (None when not measured).
    ratio_std : float or None
        Its standard error.
    chunks : int
        Chunks measured with a clear peak.
    warnings : tuple of str
        Said when the speed was corrected.
    figures : dict
        The figures, for the diagnostics.
    """

    speed_m_s: np.ndarray
    ratio: float | None = None
    ratio_std: float | None = None
    chunks: int = 0
    warnings: tuple[str, ...] = ()
    figures: dict = field(default_factory=dict)


def _what(k: float, kind: str = "axles") -> str:
    """Words for an error of scale ``k`` of a speed the ``kind`` of delay measured."""
    for factor, unit in UNITS:  # loop over units
        if abs(abs(k) / factor - 1) <= SPEED_TOLERANCE:
            sign = "" if k > 0 else ", and of the wrong sign"
            return f"it looks like {unit}{sign}"
    if k < 0 and abs(-k - 1) <= SPEED_TOLERANCE and kind == "pitch":
        return (
            "its sign is wrong (the body's bounce and pitch say the car drove the other way), "
            "or the body or the pitch_rate channel is upside down"
        )
    if k < 0 and abs(-k - 1) <= SPEED_TOLERANCE:
        return (
            "its sign is wrong (the axles say the car drove the other way), or the rear and "
            "front axle channels are swapped"
        )
    if k < 0:
        return f"its sign is wrong and it is {abs(k):.3g} times the data's"
    return f"it is {100 * (k - 1):+.0f} % off"


def _shown_by(delays: AxleDelays) -> str:
    """Words for what showed a delay."""
    first, second = delays.pair
    if delays.kind == "pitch":
        return (
            f"between the front and rear wheels that the body's bounce and pitch ({first!r}, "
            f"{second!r}) show"
        )
    return f"from {second!r} to {first!r}"


def measured_ratio(delays: list[AxleDelays]) -> tuple[float, float, int] | None:
    """The speed's error of scale ``k`` the delays measure, its standard error and chunk count.

    Parameters
    ----------
    delays : list of AxleDelays
        From :func:`roadfrf.estimation.axle_delay.measure_axle_delays`.

    Returns
    -------
    (float, float, int) or None
        ``k`` (the median over trusted chunks of measured over predicted
        delay), ``1.4826 MAD / sqrt(m)`` (0 under three chunks) and ``m``;
        None without a trusted chunk.
    """
    if not delays:
        return None
    ratios = np.concatenate([d.delay_s[d.trusted] / d.column_delay_s[d.trusted] for d in delays])
    if ratios.size == 0:
        return None
    k = float(np.median(ratios))
    spread = 1.4826 * float(np.median(np.abs(ratios - k))) if ratios.size >= 3 else 0.0
    return k, spread / np.sqrt(ratios.size), int(ratios.size)


def pitch_fit(delays: list[AxleDelays]) -> float | None:
    """How well the FRF explains the body's bounce and pitch: their median score, or None.

    Parameters
    ----------
    delays : list of AxleDelays
        From :func:`roadfrf.estimation.axle_delay.measure_axle_delays` or
        :func:`roadfrf.estimation.pitch_delay.measure_pitch_delays`.

    Returns
    -------
    float or None
        The median score of the trusted chunks, in [0.3, 1]; None for the
        axles' delays or without a trusted chunk.
    """
    if not delays or delays[0].kind != "pitch":
        return None
    scores = np.concatenate([d.peak[d.trusted] for d in delays])
    return float(np.median(scores)) if scores.size else None


def speed_from_data(delays: list[AxleDelays], speed_m_s: np.ndarray) -> float:
    """The typical signed speed the delays say (m/s), or the given one's where they cannot.

    Parameters
    ----------
    delays : list of AxleDelays
        The delays measured.
    speed_m_s : ndarray, shape (n,)
        Signed speed (m/s) as given.

    Returns
    -------
    float
        ``median |v| sign(mean v) / k``; the given speed's own where ``k``
        is not measured, or measured through body rows that explain the
        bounce and pitch only partly (:func:`pitch_fit` under
        :data:`~roadfrf.estimation.pitch_delay.FIT_SCORE`).
    """
    v = np.asarray(speed_m_s, dtype=float)
    typical = float(np.median(np.abs(v))) * np.sign(np.mean(v))
    measured = measured_ratio(delays)
    fit = pitch_fit(delays)
    if measured is None or (fit is not None and fit < FIT_SCORE):
        return typical
    return typical / measured[0]


def _plain_ratio(delays: list[AxleDelays]) -> float | None:
    """Median of the plain cross-correlation's delay over the column's, on the trusted chunks."""
    ratios = np.concatenate(
        [d.plain_delay_s[d.trusted] / d.column_delay_s[d.trusted] for d in delays]
    )
    ratios = ratios[np.isfinite(ratios)]
    return float(np.median(ratios)) if ratios.size else None


def judge_speed(
    delays: list[AxleDelays],
    speed_m_s: np.ndarray,
    wheelbase_m: float,
    speed_check: SpeedCheck = "refuse",
    *,
    what: str = "column 'speed'",
    source: str = "<memory>",
) -> SpeedVerdict:
    """The speed checked against the delays measured: passed, refused or corrected.

    Parameters
    ----------
    delays : list of AxleDelays
        From :func:`roadfrf.estimation.axle_delay.measure_axle_delays`.
    speed_m_s : ndarray, shape (n,)
        Signed speed (m/s) as given.
    wheelbase_m : float
        The FRF's wheelbase (m).
    speed_check : {"refuse", "correct", "off"}
        What a contradiction does.
    what : str
        How the speed is named in messages.
    source : str
        The file, for messages.

    Returns
    -------
    SpeedVerdict
        The speed to use, the ratio measured and what was said.

    Raises
    ------
    InputError
        With ``speed_check="refuse"``, a speed the data contradict; with
        ``"correct"``, one they contradict but measure too loosely to correct.
    """
    check_option("speed_check", speed_check, SPEED_CHECKS)
    v = np.asarray(speed_m_s, dtype=float)
    if speed_check == "off" or not delays:
        return SpeedVerdict(v, figures={"speed_check": speed_check, "measured": False})
    measured = measured_ratio(delays)
    if measured is None:
        return SpeedVerdict(v, figures={"speed_check": speed_check, "measured": False})
    k, se, count = measured
    taus = np.concatenate([d.delay_s[d.trusted] for d in delays])
    typical = float(np.median(np.abs(v))) * np.sign(np.mean(v))
    v_data = typical / k
    tau = float(np.median(taus))
    figures = {
        "speed_check": speed_check,
        "measured": True,
        "pairs": [list(d.pair) for d in delays],
        "delay_s": tau,
        "speed_ratio": k,
        "speed_ratio_std": se,
        "speed_from_delay_m_s": v_data,
        "chunks": int(count),
    }
    fit = pitch_fit(delays)
    if fit is not None:  # how well the FRF's body rows explain the bounce and pitch
        figures["pitch_fit"] = fit
    verdict = SpeedVerdict(v, k, se, int(count), (), figures)
    if abs(k - 1) <= max(SPEED_TOLERANCE, SIGNIFICANCE * se):
        return verdict
    said = (
        f"{what} ({typical:.4g} m/s) contradicts the delay of {tau:.4g} s "
        f"{_shown_by(delays[0])}, which over the FRF's wheelbase of {wheelbase_m:g} m says "
        f"{v_data:.4g} m/s; {_what(k, delays[0].kind)}"
    )
    if fit is not None and fit < FIT_SCORE:  # the delay read is the FRF's as much as the speed's
        figures["frf_contradicted"] = True
        warning = (
            f"{what} ({typical:.4g} m/s) is {100 * (k - 1):+.0f} % off the speed the body's "
            f"bounce and pitch say ({v_data:.4g} m/s) through the FRF, but the FRF explains "
            f"them only partly (score {fit:.2f} of 1, where its own car's scores over "
            f"{FIT_SCORE:g}): another car's FRF, or a calibration gone wrong; the speed is "
            "used as given, unchecked"
        )
        return SpeedVerdict(v, k, se, int(count), (warning,), figures)
    k_plain = _plain_ratio(delays)
    if (
        k_plain is not None
        and abs(k_plain - 1) <= PLAIN_AGREEMENT
        and abs(k - k_plain) > FRF_DISAGREEMENT
    ):  # the data agree with the speed; it is the FRF's axles they contradict
        figures["plain_speed_ratio"] = k_plain
        figures["frf_contradicted"] = True
        warning = (
            f"{what} ({typical:.4g} m/s) agrees with the delay between the axle channels "
            f"({k_plain:.3g} times its own), but through the FRF's axle responses that delay "
            f"says {v_data:.4g} m/s: the FRF's axles do not explain this drive (another car's, "
            "or a calibration gone wrong); the speed is used as given"
        )
        return SpeedVerdict(v, k, se, int(count), (warning,), figures)
    if speed_check == "refuse":
        raise InputError(
            f"{source}: {said} (speed_check='correct' uses the data's speed, if the FRF's "
            "wheelbase is this car's).",
            parameter="speed_check",
        )
    if se > CORRECTION_PRECISION or count < 3:
        raise InputError(
            f"{source}: {said}, but the delay is measured to {100 * se:.2g} % over {count} "
            f"chunk(s), too loosely to correct the speed by; a right speed is required.",
            parameter="speed_check",
        )
    warning = (
        f"{what} divided by {k:.4g}, since {said}; the estimate uses the data's speed "
        f"({v_data:.4g} m/s)."
    )
    return SpeedVerdict(v / k, k, se, int(count), (warning,), figures)
