"""What a real car adds to its accelerometers that no road explains.

Two sources, both seeded, both functions of the drive's time and speed only,
so that tests and benchmarks can lay them on any simulated channel:

- :func:`engine_vibration`: the engine's firing and its harmonics, a
  frequency that follows the speed through the gear, ``f_1(t) = r v(t)``
  (``r`` in Hz per m/s), ``e(t) = sum_k a_k sin(2 pi k int_0^t f_1 dt +
  phi_k)``, harmonics at or above :data:`HIGHEST_FRACTION` of the rate
  left out (a phone's filter removes them);
- :func:`broadband_vibration`: white vibration (the drivetrain, the
  wind, the cabin) whose level stays constant over stretches of random
  length and changes from one to the next, ``b(t) = s(t) w(t)``, ``w``
  unit white noise and ``s(t)`` a log-uniform level per stretch, ramped
  over :data:`RAMP_S` between stretches;
- :func:`car_noise`: their sum.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = [
    "HIGHEST_FRACTION",
    "RAMP_S",
    "broadband_vibration",
    "car_noise",
    "engine_vibration",
]

#: Harmonics at or above this fraction of the sampling rate are left out.
HIGHEST_FRACTION = 0.45
#: Time over which the broadband level moves from one stretch's to the next (s).
RAMP_S = 1.0


def _rng(seed) -> np.random.Generator:
    return seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)


def _check(time_s, speed_m_s):
    t = np.asarray(time_s, dtype=float)
    v = np.broadcast_to(np.asarray(speed_m_s, dtype=float), t.shape)
    if t.ndim != 1 or t.size < 2 or not np.all(np.diff(t) > 0):
        raise InputError(
            "time_s must hold at least two strictly increasing times (s).", parameter="time_s"
        )
    if not np.all(np.isfinite(v)):
        raise InputError("speed_m_s must be finite (m/s).", parameter="speed_m_s")
    return t, v


def engine_vibration(
    time_s: np.ndarray,
    speed_m_s,
    *,
    hz_per_m_s: float = 1.6,
    amplitudes_m_s2=(0.08, 0.04, 0.02),
    seed: int | np.random.Generator = 0,
) -> np.ndarray:
    """The engine's vibration at a frequency that follows the speed (m/s^2).

    ``e(t) = sum_k a_k sin(2 pi k r int_0^t |v| dt + phi_k)``, ``k = 1, 2, ...``
    for the amplitudes given, the phases ``phi_k`` uniform from ``seed``;
    a harmonic whose frequency reaches :data:`HIGHEST_FRACTION` of the
    sampling rate is zero there.

    Parameters
    ----------
    time_s : ndarray, shape (n,)
        Sample times (s), increasing.
    speed_m_s : float or ndarray, shape (n,)
        Speed (m/s).
    hz_per_m_s : float
        Firing frequency per unit speed ``r`` (Hz per m/s): the gear.
    amplitudes_m_s2 : sequence of float
        ``a_k`` of the firing frequency and its harmonics (m/s^2).
    seed : int or numpy.random.Generator
        Source of the phases.

    Returns
    -------
    ndarray, shape (n,)
        The vibration (m/s^2).
    """
    t, v = _check(time_s, speed_m_s)
    rng = _rng(seed)
    fs = (t.size - 1) / (t[-1] - t[0])
    speed = np.abs(v)
    phase = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])
    phase = 2 * np.pi * hz_per_m_s * phase
    out = np.zeros(t.size)
    for k, a in enumerate(amplitudes_m_s2, start=1):  # a few harmonics
        below = k * hz_per_m_s * speed < HIGHEST_FRACTION * fs
        out += np.where(below, a * np.sin(k * phase + rng.uniform(0, 2 * np.pi)), 0.0)
    return out


def broadband_vibration(
    time_s: np.ndarray,
    *,
    level_m_s2: tuple[float, float] = (0.02, 0.2),
    stretch_s: tuple[float, float] = (15.0, 60.0),
    seed: int | np.random.Generator = 0,
) -> np.ndarray:
    """White vibration whose level changes from stretch to stretch (m/s^2).

    ``b(t) = s(t) w(t)``: ``w`` unit white Gaussian noise; stretches of
    lengths uniform in ``stretch_s``, each with a level ``s`` log-uniform in
    ``level_m_s2``, joined by linear ramps of :data:`RAMP_S`.

    Parameters
    ----------
    time_s : ndarray, shape (n,)
        Sample times (s), increasing.
    level_m_s2 : (float, float)
        Least and greatest standard deviation of a stretch (m/s^2), > 0.
    stretch_s : (float, float)
        Shortest and longest stretch (s), > 0.
    seed : int or numpy.random.Generator
        Source of the stretches, their levels and the noise.

    Returns
    -------
    ndarray, shape (n,)
        The vibration (m/s^2).
    """
    t, _ = _check(time_s, 0.0)
    lo, hi = (float(x) for x in level_m_s2)
    if not (0 < lo <= hi and 0 < stretch_s[0] <= stretch_s[1]):
        raise InputError(
            f"level_m_s2 = {level_m_s2!r} and stretch_s = {stretch_s!r}: positive (least, "
            "greatest) pairs are required.",
            parameter="level_m_s2",
        )
    rng = _rng(seed)
    span = t[-1] - t[0]
    lengths = rng.uniform(*stretch_s, size=int(np.ceil(span / stretch_s[0])) + 1)
    bounds = t[0] + np.concatenate([[0.0], np.cumsum(lengths)])
    levels = np.exp(rng.uniform(np.log(lo), np.log(hi), size=lengths.size))
    # knots: each stretch's level held, ramped over RAMP_S at its start
    knots_t = np.ravel(np.column_stack([bounds[:-1], bounds[:-1] + RAMP_S]))
    knots_s = np.ravel(np.column_stack([np.r_[levels[0], levels[:-1]], levels]))
    return np.interp(t, knots_t, knots_s) * rng.standard_normal(t.size)


def car_noise(
    time_s: np.ndarray,
    speed_m_s,
    *,
    hz_per_m_s: float = 1.6,
    amplitudes_m_s2=(0.08, 0.04, 0.02),
    level_m_s2: tuple[float, float] = (0.02, 0.2),
    stretch_s: tuple[float, float] = (15.0, 60.0),
    seed: int | np.random.Generator = 0,
) -> np.ndarray:
    """Engine and broadband vibration together (m/s^2), one seed for both.

    ``e(t) + b(t)`` of :func:`engine_vibration` and :func:`broadband_vibration`.

    Parameters
    ----------
    time_s : ndarray, shape (n,)
        Sample times (s), increasing.
    speed_m_s : float or ndarray, shape (n,)
        Speed (m/s).
    hz_per_m_s : float
        Firing frequency per unit speed (Hz per m/s).
    amplitudes_m_s2 : sequence of float
        Amplitudes of the firing frequency and its harmonics (m/s^2).
    level_m_s2 : (float, float)
        Range of the broadband level (m/s^2).
    stretch_s : (float, float)
        Range of the stretches' lengths (s).
    seed : int or numpy.random.Generator
        Source of every draw.

    Returns
    -------
    ndarray, shape (n,)
        The vibration (m/s^2).
    """
    rng = _rng(seed)
    return engine_vibration(
        time_s, speed_m_s, hz_per_m_s=hz_per_m_s, amplitudes_m_s2=amplitudes_m_s2, seed=rng
    ) + broadband_vibration(time_s, level_m_s2=level_m_s2, stretch_s=stretch_s, seed=rng)
