"""Uneven sample times made uniform: sorting, gaps, interpolation, anti-aliasing.

Phones and cheap loggers time-stamp samples unevenly: jitter of a few
milliseconds, dropped samples, now and then a sample out of order. roadfrf's
recordings are uniformly sampled (method.md section 9), so a raw log is

1. sorted by time (a stable sort; samples with equal times are averaged);
2. split where a gap exceeds a limit: a gap is never bridged, the stretches
   on either side become separate recordings;
3. interpolated by a cubic spline through the samples onto a uniform grid at
   an integer multiple of the output rate at least as fast as the log (by a
   straight line across a step of more than :data:`BRIDGE_STEPS` median
   steps, a dropped sample or more, where a cubic would overshoot), and
4. decimated to the output rate by :func:`scipy.signal.resample_poly`, whose
   FIR filter removes what would alias (when the output is slower than the
   log; upsampling needs no filter).
"""

from __future__ import annotations

import numpy as np
import scipy.interpolate
import scipy.signal

from ..errors import InputError

__all__ = [
    "BRIDGE_STEPS",
    "bridged_gaps",
    "bridged_intervals",
    "nice_rate",
    "sort_samples",
    "split_at_gaps",
    "uniform",
]

#: A log at most this fraction faster than the output rate is not filtered (nothing to alias).
SAME_RATE = 0.02
#: A step longer than this many median steps (a dropped sample or more) is bridged by a line.
BRIDGE_STEPS = 2.5


def bridged_gaps(time_s) -> tuple[int, float]:
    """How many steps :func:`uniform` bridges by straight lines, and the longest (s).

    Parameters
    ----------
    time_s : array_like, shape (n,)
        Strictly increasing times (s).

    Returns
    -------
    count : int
        Steps longer than :data:`BRIDGE_STEPS` median steps.
    longest_s : float
        The longest step (s).
    """
    step = np.diff(np.asarray(time_s, dtype=float))
    long = step > BRIDGE_STEPS * np.median(step)
    return int(long.sum()), float(step.max())


def bridged_intervals(time_s) -> tuple[tuple[float, float], ...]:
    """The steps :func:`uniform` bridges by straight lines, as ``(start, end)`` times (s).

    Parameters
    ----------
    time_s : array_like, shape (n,)
        Strictly increasing times (s).

    Returns
    -------
    tuple of (float, float)
        The sample times before and after each step longer than
        :data:`BRIDGE_STEPS` median steps.
    """
    t = np.asarray(time_s, dtype=float)
    step = np.diff(t)
    long = np.nonzero(step > BRIDGE_STEPS * np.median(step))[0]
    return tuple((float(t[k]), float(t[k + 1])) for k in long)


def sort_samples(time_s, values) -> tuple[np.ndarray, np.ndarray, str]:
    """Samples in time order, equal times merged (their mean).

    Parameters
    ----------
    time_s : array_like, shape (n,)
        Sample times (s), any order.
    values : array_like, shape (k, n)
        The samples of ``k`` channels.

    Returns
    -------
    time_s : ndarray, shape (m,)
        Strictly increasing times (s).
    values : ndarray, shape (k, m)
        The samples in that order.
    note : str
        What was done, or ``""`` when the times were already strictly
        increasing.
    """
    t = np.asarray(time_s, dtype=float)
    v = np.atleast_2d(np.asarray(values, dtype=float))
    notes = []
    back = np.diff(t) < 0
    if back.any():
        order = np.argsort(t, kind="stable")
        t, v = t[order], v[:, order]
        worst = float(-np.min(np.diff(np.asarray(time_s, dtype=float))))
        notes.append(
            f"{int(back.sum())} time step{'s' if back.sum() > 1 else ''} backwards "
            f"(up to {worst:.3g} s): samples sorted by time"
        )
    same = np.diff(t) == 0
    if same.any():
        unique, start, count = np.unique(t, return_index=True, return_counts=True)
        sums = np.add.reduceat(v, start, axis=1)
        t, v = unique, sums / count
        notes.append(f"{int(same.sum())} samples with a repeated time merged into one")
    return t, v, "; ".join(notes)


def split_at_gaps(time_s, max_gap_s: float) -> tuple[list[slice], str]:
    """Slices of a sorted time axis between gaps longer than ``max_gap_s``.

    Parameters
    ----------
    time_s : array_like, shape (n,)
        Strictly increasing times (s).
    max_gap_s : float
        Longest step that does not split (s).

    Returns
    -------
    slices : list of slice
        Consecutive stretches, each with its steps at most ``max_gap_s``.
    note : str
        The gaps found (how many, the longest, where), or ``""``.
    """
    t = np.asarray(time_s, dtype=float)
    dt = np.diff(t)
    cuts = np.flatnonzero(dt > max_gap_s) + 1
    bounds = np.concatenate([[0], cuts, [t.size]])
    slices = [slice(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
    if cuts.size == 0:
        return slices, ""
    longest = float(dt.max())
    at = float(t[int(np.argmax(dt))] - t[0])
    note = (
        f"{cuts.size} gap{'s' if cuts.size > 1 else ''} longer than {max_gap_s:g} s "
        f"(the longest {longest:.3g} s, {at:.1f} s into the log) not bridged: the log is split "
        f"into {len(slices)} stretches there"
    )
    return slices, note


def nice_rate(fs_hz: float) -> float:
    """A log's median rate rounded to what its logger was set to: whole Hz from 20 Hz up.

    Parameters
    ----------
    fs_hz : float
        The measured rate (Hz).

    Returns
    -------
    float
        Rounded to an integer from 20 Hz up, to 0.1 Hz below (Hz).
    """
    return float(round(fs_hz)) if fs_hz >= 20 else round(fs_hz, 1)


def uniform(time_s, values, rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Samples at uneven, strictly increasing times onto a uniform grid at ``rate_hz``.

    The grid starts at the first sample and ends at or before the last. A
    not-a-knot cubic spline through the samples is evaluated on a grid at
    ``m * rate_hz`` with the smallest integer ``m`` that is not slower than
    the log's median rate (a log up to :data:`SAME_RATE` faster counts as
    the same rate); for ``m > 1`` :func:`scipy.signal.resample_poly`
    then decimates by ``m`` (its Kaiser-windowed FIR filter takes out what
    would alias, and ``padtype="line"`` keeps the ends from ringing).

    Parameters
    ----------
    time_s : array_like, shape (n,)
        Strictly increasing times (s), without gaps that should not be
        bridged.
    values : array_like, shape (k, n)
        The samples of ``k`` channels.
    rate_hz : float
        Output rate (Hz), > 0.

    Returns
    -------
    time_s : ndarray, shape (m,)
        ``t0 + i / rate_hz`` (s).
    values : ndarray, shape (k, m)
        The channels on it.
    """
    t = np.asarray(time_s, dtype=float)
    v = np.atleast_2d(np.asarray(values, dtype=float))
    if t.size < 4 or np.any(np.diff(t) <= 0):
        raise InputError(
            "resampling needs at least 4 samples at strictly increasing times.",
            parameter="time_s",
        )
    if not (np.isfinite(rate_hz) and rate_hz > 0):
        raise InputError(f"rate_hz={rate_hz!r}: a rate > 0 Hz is required.", parameter="rate_hz")
    fs_in = 1.0 / float(np.median(np.diff(t)))
    factor = max(1, int(np.ceil(fs_in / rate_hz * (1 - SAME_RATE))))
    fine_rate = factor * rate_hz
    n_out = int(np.floor((t[-1] - t[0]) * rate_hz * (1 + 1e-12))) + 1
    n_fine = (n_out - 1) * factor + 1
    grid = t[0] + np.arange(n_fine) / fine_rate
    spline = scipy.interpolate.CubicSpline(t, v, axis=1)
    at = np.minimum(grid, t[-1])
    fine = spline(at)
    # Across a dropped sample or more, a cubic through the neighbours overshoots (by as much
    # as the signal over a 0.3 s gap): there, a straight line between the two samples.
    step = np.diff(t)
    long = step > BRIDGE_STEPS * np.median(step)
    if long.any():
        interval = np.clip(np.searchsorted(t, at, side="right") - 1, 0, t.size - 2)
        inside = long[interval]
        for row in range(v.shape[0]):
            fine[row, inside] = np.interp(at[inside], t, v[row])
    if factor == 1:
        return grid, fine
    out = scipy.signal.resample_poly(fine, 1, factor, axis=1, padtype="line")[:, :n_out]
    return t[0] + np.arange(out.shape[1]) / rate_hz, out
