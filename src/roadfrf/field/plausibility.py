"""Warnings for input that runs but is probably wrong: units, gravity, sampling rate.

Each check returns sentences, one per finding, that name the column and say
what to do; :func:`recording_warnings` runs them all on a recording. They
do not raise: the data may be right after all (a car on a German motorway,
a survey at walking pace), so the user is told and decides.
"""

from __future__ import annotations

import numpy as np

from ..records import Recording

__all__ = ["MAX_PLAUSIBLE_SPEED_M_S", "recording_warnings"]

#: Above this median moving speed a speed column more likely holds km/h (m/s; 45 m/s = 162 km/h).
MAX_PLAUSIBLE_SPEED_M_S = 45.0
#: 1 g (m/s^2).
_G = 9.80665
#: Shortest road wave the estimate resolves (m), method.md section 6.
_SHORTEST_WAVE_M = 0.7


def speed_warnings(speed_m_s, *, source: str = "<memory>") -> list[str]:
    """A speed column that looks like km/h.

    Parameters
    ----------
    speed_m_s : array_like, shape (n,)
        The column (m/s as claimed).
    source : str
        File name for the message.

    Returns
    -------
    list of str
        Zero or one sentence.
    """
    v = np.abs(np.asarray(speed_m_s, dtype=float))
    moving = v[np.isfinite(v) & (v > 1.0)]
    if moving.size == 0:
        return []
    typical = float(np.median(moving))
    if typical > MAX_PLAUSIBLE_SPEED_M_S:
        return [
            f"{source}: column 'speed' has a median of {typical:.3g} m/s "
            f"({typical * 3.6:.0f} km/h) while moving; it looks like km/h (divide by 3.6): "
            "speeds are in m/s."
        ]
    return []


def accel_warnings(name: str, values, *, source: str = "<memory>") -> list[str]:
    """An acceleration channel whose mean is about 1 g, in m/s^2 or in g.

    Parameters
    ----------
    name : str
        The channel's name.
    values : array_like, shape (n,)
        Its samples (m/s^2 as claimed).
    source : str
        File name for the message.

    Returns
    -------
    list of str
        Zero or one sentence.
    """
    a = np.asarray(values, dtype=float)
    mean = abs(float(np.mean(a)))
    if 0.85 * _G <= mean <= 1.15 * _G:
        return [
            f"{source}: column {name!r} has a mean of {mean:.3g} m/s^2, about 1 g: gravity seems "
            "left in; remove it (roadfrf import does)."
        ]
    if 0.85 <= mean <= 1.15 and float(np.std(a)) < 0.5 * mean:
        return [
            f"{source}: column {name!r} has a mean of {mean:.3g}, about 1 g if the column is in "
            "g: accelerations are in m/s^2 with gravity removed (roadfrf import "
            "--accel-units g converts)."
        ]
    return []


def rate_warnings(fs_hz: float, speed_m_s, *, source: str = "<memory>") -> list[str]:
    """A sampling rate too low for the road waves down to 0.7 m at the record's top speed.

    The estimate's own rule (:mod:`roadfrf.estimation.rates`): the record is
    used up to 0.4 of its rate, so at the top speed ``v`` it resolves waves
    down to ``v / (0.4 fs)``; the sentence says the rate 0.7 m waves need,
    the IRI's expected bias without the shorter ones, and whether the
    estimate will refuse the record (no wave shorter than 2.5 m).

    Parameters
    ----------
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : array_like, shape (n,)
        Speed (m/s).
    source : str
        File name for the message.

    Returns
    -------
    list of str
        Zero or one sentence.
    """
    from ..estimation.rates import (
        LONGEST_SHORTEST_WAVE_M,
        iri_band_bias,
        rate_needed_hz,
        resolved_wave_m,
    )

    v = np.abs(np.asarray(speed_m_s, dtype=float))
    v = v[np.isfinite(v)]
    if v.size == 0:
        return []
    fast = float(np.max(v))
    shortest = resolved_wave_m(fs_hz, fast)
    if shortest <= _SHORTEST_WAVE_M:
        return []
    needed = rate_needed_hz(fast, _SHORTEST_WAVE_M)
    if shortest > LONGEST_SHORTEST_WAVE_M:
        outcome = (
            f"the estimate refuses it (it needs waves down to {LONGEST_SHORTEST_WAVE_M:g} m, "
            f"{rate_needed_hz(fast, LONGEST_SHORTEST_WAVE_M):.3g} Hz)"
        )
    else:
        bias = iri_band_bias(shortest, (_SHORTEST_WAVE_M, 50.0))
        outcome = (
            f"filtered before its rate was lowered, the profile lacks the shorter waves and "
            f"its IRI is low, by about {-100 * bias:.0f} % on a road of ISO 8608's slope; "
            "sampled without an anti-alias filter, they fold into the record and its IRI is "
            "high (the estimate tells which from the spectrum)"
        )
    return [
        f"{source}: {fs_hz:.3g} Hz is a low rate for {fast:.3g} m/s: it resolves road waves "
        f"down to {shortest:.3g} m only, not {_SHORTEST_WAVE_M:g} m (that needs "
        f"{needed:.3g} Hz): {outcome}."
    ]


def recording_warnings(recording: Recording, *, sensors=None) -> list[str]:
    """Every warning for a recording: speed unit, gravity or g, sampling rate.

    Parameters
    ----------
    recording : Recording
        The drive.
    sensors : sequence of str, optional
        Channels to check; all by default.

    Returns
    -------
    list of str
        One sentence per finding, naming the file and column.
    """
    src = recording.source
    out = []
    names = recording.sensors if sensors is None else tuple(sensors)
    for name in names:
        if name in recording.channels:
            out.extend(accel_warnings(name, recording.channels[name], source=src))
    if recording.speed_m_s is not None:
        out.extend(speed_warnings(recording.speed_m_s, source=src))
        if recording.time_s.size > 1:
            out.extend(rate_warnings(recording.fs_hz, recording.speed_m_s, source=src))
    return out
