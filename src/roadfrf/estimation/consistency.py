"""A drive checked against its FRF before it is estimated: form, channels, speed, aliasing.

What parses but is physically wrong, told from the data themselves, each a
refusal (:class:`~roadfrf.errors.InputError`, one sentence naming what
contradicts what) or a warning kept in the estimate's diagnostics:

- the FRF's form against the recording's channels (a half car's FRF on a
  full car's drive, or the reverse: refused, :func:`check_form`);
- the channels against the FRF's ratios between them (one upside down,
  in g, the axles swapped: refused, :mod:`roadfrf.estimation.channel_ratios`;
  a full car's, predicted from two of them, :mod:`roadfrf.estimation.channel_paths`);
- the speed against the front-rear delay the axles show, or without axle
  sensors the body's bounce and pitch (km/h, mph, a wrong sign, a
  speedometer off: refused or corrected, :mod:`roadfrf.estimation.speed_check`);
- the spectrum against aliasing (a rate without an anti-alias filter:
  warned, :mod:`roadfrf.estimation.aliasing`);
- after the estimate, the FRF against the drive (:func:`frf_fit`): what the
  drive leaves where no road explains it through this FRF: the shape of
  each channel's spectrum against the FRF's
  (:func:`roadfrf.estimation.frf_misfit.spectral_misfit`), and the noise
  ``sigma_c`` the estimate fitted against the FRF's calibration noise when
  the FRF holds it; beyond :data:`MISFIT_SHAPE` or :data:`MISFIT_RATIO`
  one warning (a refusal with ``strict``).

:func:`check_drive` runs the first once per estimate; its figures go to
``Diagnostics.settings["checks"]``, :func:`frf_fit`'s to
``Diagnostics.settings["checks"]["frf_fit"]``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..model.frf import FRF
from .aliasing import aliasing_fit
from .axle_delay import MIN_DELAY_SPEED_M_S, measure_axle_delays
from .channel_paths import score_path_hypotheses
from .channel_ratios import contradiction, score_hypotheses
from .ends import detrend
from .frf_misfit import spectral_misfit
from .pitch_delay import measure_pitch_delays
from .speed_check import SpeedCheck, judge_speed, speed_from_data

__all__ = [
    "MISFIT_RATIO",
    "MISFIT_SHAPE",
    "Checked",
    "check_drive",
    "check_form",
    "frf_fit",
    "with_checks",
]

#: Spectral misfit ``D`` beyond which the FRF is taken not to fit the drive
#: (measured on simulated phone drives of 150 s with an engine's and the
#: cabin's vibration: 0.10-0.14 through the car's own FRF, 0.38-1.01 through
#: another car's, which moved the IRI by 22-140 %).
MISFIT_SHAPE = 0.3
#: Drive's noise over the FRF's calibration noise beyond which the same is said,
#: when that noise also holds at least :data:`MISFIT_SHARE` of the channel's
#: variance (a drive noisier than the humps, whose noise is still a small part
#: of what the channel holds, is explained by the FRF).
MISFIT_RATIO = 10.0
#: Share of a channel's variance left as noise from which the ratio counts.
MISFIT_SHARE = 0.2
#: The channel whose spectrum's shape is judged: the body's, which every
#: setup has (a phone); the shape test was not established on axle channels,
#: whose spectra through the car's own FRF reach misfits beyond the limit.
SHAPE_CHANNEL = "body"

#: The axle channels of each car's form, by the FRF's number of contacts.
FORM_CHANNELS = {
    2: ("rear_axle", "front_axle"),
    4: ("rear_left_axle", "rear_right_axle", "front_left_axle", "front_right_axle"),
}
_FORM_NAME = {2: "a half car's", 4: "a full car's"}


@dataclass(frozen=True)
class Checked:
    """What the checks let through.

    Attributes
    ----------
    speed_m_s : ndarray, shape (n,)
        The speed to estimate with (corrected when asked and contradicted).
    warnings : tuple of str
        One sentence per finding.
    figures : dict
        What each check measured (JSON-able).
    """

    speed_m_s: np.ndarray
    warnings: tuple[str, ...] = ()
    figures: dict = field(default_factory=dict)


def check_form(frf: FRF, channels, names, *, source: str = "<memory>") -> None:
    """Refuse an FRF of another car's form than the recording's channels.

    A recording holding the axle channels of the other form (a full car's
    four where the FRF is a half car's, or the reverse) and none of the
    FRF's own is of another car: the channels in common (``body``) would be
    inverted through the wrong car.

    Parameters
    ----------
    frf : FRF
        The FRF.
    channels : sequence of str
        The recording's channels.
    names : sequence of str
        The channels the estimate would use.
    source : str
        The file, for the message.

    Raises
    ------
    InputError
        Naming the channels of each.
    """
    own = FORM_CHANNELS.get(len(frf.contacts), ())
    other = next((k for k in FORM_CHANNELS if k != len(frf.contacts)), None)
    theirs = [c for c in FORM_CHANNELS.get(other, ()) if c in channels]
    if theirs and not any(c in channels for c in own):
        raise InputError(
            f"{source}: the recording has {_FORM_NAME[other]} channels "
            f"({', '.join(theirs)}) where the FRF is {_FORM_NAME.get(len(frf.contacts), 'another')}"
            f" ({', '.join(frf.sensors)}), so only {', '.join(names) or 'none'} would be used "
            "through another car's form; an FRF calibrated on this car is required."
        )


def check_drive(
    accel: np.ndarray,
    time_s: np.ndarray,
    speed_m_s: np.ndarray,
    frf: FRF,
    names,
    *,
    speed_check: SpeedCheck = "refuse",
    speed_given: bool = False,
    source: str = "<memory>",
) -> Checked:
    """Channels, speed and aliasing of a drive against its FRF, once, before the estimate.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2), one row per name.
    time_s : ndarray, shape (n,)
        Uniform sample times (s).
    speed_m_s : ndarray, shape (n,)
        Signed speed (m/s), of one sign.
    frf : FRF
        The FRF.
    names : sequence of str
        The rows of ``accel``.
    speed_check : {"refuse", "correct", "off"}
        What a speed the axle delay contradicts does.
    speed_given : bool
        The speed is ``speed_m_s`` given by the caller, not a column.
    source : str
        The file, for messages.

    Returns
    -------
    Checked
        The speed to use, the warnings and the figures.

    Raises
    ------
    InputError
        A channel or speed the data contradict (one sentence naming both).
    """
    names = tuple(names)
    v = np.asarray(speed_m_s, dtype=float)
    if not np.median(np.abs(v)) >= MIN_DELAY_SPEED_M_S:  # mostly standing: the estimate refuses
        return Checked(v, figures={"skipped": "the car mostly stands"})
    fs = float((time_s.size - 1) / (time_s[-1] - time_s[0]))
    what = "speed_m_s" if speed_given else "column 'speed'"
    delays = []
    if speed_check != "off":  # the axles' delay, or else the body's bounce and pitch
        delays = measure_axle_delays(accel, time_s, v, frf, names)
        delays = delays or measure_pitch_delays(accel, time_s, v, frf, names)
    typical = float(np.median(np.abs(v))) * np.sign(np.mean(v))
    v_data = speed_from_data(delays, v)
    figures = {}
    scores = None
    if len(frf.contacts) == 2 and len(names) >= 2:  # one track: the ratios between channels
        scores = score_hypotheses(accel, fs, frf, names, v_data, swap_speed_m_s=-v_data)
    elif len(frf.contacts) == 4 and len(names) >= 3:  # two paths: predicted from two channels
        scores = score_path_hypotheses(accel, fs, frf, names, (v_data, typical))
    if scores is not None:
        figures["channels"] = {what or "labels": score for what, score in scores}
        found = contradiction(scores)
        if found is not None:
            raise InputError(
                f"{source}: the ratios between channels {', '.join(names)} contradict the FRF's "
                f"(misfit {found[2]:.2g}) and fit them as if {found[0]} (misfit {found[1]:.2g}); "
                "channels as the FRF names them, in m/s^2, are required."
            )
    verdict = judge_speed(delays, v, frf.wheelbase_m, speed_check, what=what, source=source)
    figures["speed"] = verdict.figures
    warnings = list(verdict.warnings)
    aliasing = aliasing_fit(accel, fs, frf, names, v_data)
    if aliasing is not None:
        figures["aliasing"] = aliasing
        if aliasing["aliased"]:
            warnings.append(
                f"the spectrum at {fs:.3g} Hz holds the car's response from above its Nyquist "
                f"frequency ({fs / 2:.3g} Hz) folded back ({100 * aliasing['folded_share']:.0f} % "
                "of a channel's power): it was sampled without an anti-alias filter, and the "
                "estimate reads the folded energy as road, so the profile is too rough and its "
                "IRI high; a log filtered before its rate was lowered is required for a right IRI."
            )
    return Checked(verdict.speed_m_s, tuple(warnings), figures)


def frf_fit(
    accel: np.ndarray,
    time_s: np.ndarray,
    speed_m_s: np.ndarray,
    frf: FRF,
    names,
    noise_std_m_s2: dict,
    *,
    strict: bool = False,
    source: str = "<memory>",
) -> tuple[tuple[str, ...], dict]:
    """Does the FRF fit this drive? What no road explains through it, against its own figures.

    For each channel ``c``: the misfit ``D_c`` of its spectrum's shape to
    the FRF's (:func:`roadfrf.estimation.frf_misfit.spectral_misfit`, on the
    :data:`SHAPE_CHANNEL` only), the share of its variance the estimate left
    as noise ``s_c = sigma_c^2 / var(y_c)`` and, when the FRF holds its
    calibration noise ``sigma_c^cal``, the ratio ``sigma_c / sigma_c^cal``;
    ``D_c`` beyond :data:`MISFIT_SHAPE`, or the ratio beyond
    :data:`MISFIT_RATIO` with ``s_c >= MISFIT_SHARE``, give one warning
    naming them.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2), one row per name, finite.
    time_s : ndarray, shape (n,)
        Uniform sample times (s).
    speed_m_s : ndarray, shape (n,)
        Signed speed (m/s).
    frf : FRF
        The FRF the drive was estimated with.
    names : sequence of str
        The rows of ``accel``.
    noise_std_m_s2 : dict of str to float
        The estimate's noise per channel (``Diagnostics.noise_std_m_s2``).
    strict : bool
        Refuse instead of warning.
    source : str
        The file, for messages.

    Returns
    -------
    warnings : tuple of str
        None or one sentence.
    figures : dict
        Per channel: ``shape_misfit`` (``None`` for a full car or a channel
        other than the body), ``noise_m_s2``, ``share``,
        ``calibration_noise_m_s2`` and ``ratio`` (``None`` without one);
        ``misfit`` (bool).

    Raises
    ------
    InputError
        With ``strict``, when the FRF does not fit the drive.
    """
    y = detrend(np.asarray(accel, dtype=float))
    v = np.asarray(speed_m_s, dtype=float)
    fs = float((time_s.size - 1) / (time_s[-1] - time_s[0]))
    moving = np.abs(v) >= MIN_DELAY_SPEED_M_S
    judged = [c for c, name in enumerate(names) if name == SHAPE_CHANNEL]
    shapes = {}
    if judged and np.all(moving):  # the one channel whose shape is judged
        shapes = spectral_misfit(y[judged], fs, v, frf, (SHAPE_CHANNEL,)) or {}
    figures, worst = {}, None
    for name, row in zip(names, y, strict=True):
        sigma = noise_std_m_s2.get(name)
        finite = row[np.isfinite(row)]
        if sigma is None or finite.size < 2 or not np.var(finite) > 0:
            continue
        share = float(sigma) ** 2 / float(np.var(finite))
        cal = frf.noise_std_m_s2.get(name)
        ratio = float(sigma) / float(cal) if cal else None
        shape = shapes.get(name)
        figures[name] = {
            "shape_misfit": shape,
            "noise_m_s2": float(sigma),
            "share": share,
            "calibration_noise_m_s2": None if cal is None else float(cal),
            "ratio": ratio,
        }
        noisy = ratio is not None and ratio > MISFIT_RATIO and share >= MISFIT_SHARE
        if (shape or 0.0) > MISFIT_SHAPE or noisy:
            if worst is None or (shape or 0.0) > (figures[worst]["shape_misfit"] or 0.0):
                worst = name
    figures["misfit"] = worst is not None
    if worst is None:
        return (), figures
    w = figures[worst]
    against = (
        f", {w['ratio']:.3g} times the FRF's calibration noise ({w['calibration_noise_m_s2']:.3g})"
        if w["ratio"] is not None
        else ""
    )
    shape = "" if w["shape_misfit"] is None else f"misfit {w['shape_misfit']:.2g} of "
    said = (
        f"the FRF does not fit this drive: channel {worst!r} has a spectrum of another shape "
        f"than the FRF gives it ({shape}limit {MISFIT_SHAPE:g}) and leaves "
        f"{100 * w['share']:.0f} % of its variance as noise no road explains through it "
        f"({w['noise_m_s2']:.3g} m/s^2{against}; limit {MISFIT_RATIO:g} times): an FRF of another "
        "car, or of this car loaded otherwise; the IRI may be far off"
    )
    if strict:
        raise InputError(f"{source}: {said}; an FRF calibrated on this car is required (strict).")
    return (said + ".",), figures


def with_checks(profile, checked: Checked):
    """The profile with the checks' warnings first in its diagnostics, their figures in settings.

    Parameters
    ----------
    profile : Profile
        An estimate.
    checked : Checked
        From :func:`check_drive`.

    Returns
    -------
    Profile
        The same profile; ``diagnostics.settings["checks"]`` holds the figures.
    """
    diag = profile.diagnostics
    diag = dataclasses.replace(
        diag,
        warnings=(*checked.warnings, *(w for w in diag.warnings if w not in checked.warnings)),
        settings={**diag.settings, "checks": checked.figures},
    )
    return dataclasses.replace(profile, diagnostics=diag)
