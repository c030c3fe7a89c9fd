"""A drive cut into the parts that follow a reference line, in either direction.

A drive is not a clean pass: it may drive the road out and back, leave it
and come back, or follow it only for a while. :func:`split_drive` looks at
the drive one point per :data:`~roadfrf.survey.align.POSITION_STEP_M` of
its distance (a stop does not weigh more): each point's position projected
on the line gives its chainage ``c`` and offset; the chainage, smoothed by
a Gaussian of :data:`DIRECTION_SMOOTHING_M` (ends continued by point
reflection), is differentiated along the drive's distance ``d``. Where the
point lies within :data:`~roadfrf.survey.passes.MAX_OFFSET_M` of the line,
inside its ends, and ``|dc/dd| > MIN_ALONG`` the drive follows the line,
``forward`` (``dc/dd > 0``, along the line as drawn) or ``backward``.
Each run of such points in one direction, at least :data:`MIN_PART_M`
long, is a part; it is extended over the points next to it that lie beyond
the line's ends (the road before and after it), and to the drive's ends
when it reaches them, so that a drive along the whole line is one part
holding the whole drive. Everything else is left out, with its reason:
off the line, turning (neither way along it), or too short.

Each part is then put on its lane's chainage by its positions
(:func:`~roadfrf.survey.align.fit_by_position` on its points near the
line): ``c = a + b d`` as drawn, and for a backward part the chainage of
the line run the other way, ``c' = L - c = (L - a) - b d``, so that every
part's chainage grows as it drives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .align import POSITION_STEP_M, Alignment, fit_by_position
from .geometry import ReferenceLine, _smoothed

__all__ = [
    "DIRECTION_SMOOTHING_M",
    "MIN_ALONG",
    "MIN_PART_M",
    "DrivePart",
    "LeftOut",
    "scale_tolerance",
    "split_drive",
]

#: Standard deviation of the smoothing of the chainage before its slope is taken (m).
DIRECTION_SMOOTHING_M = 10.0
#: Smallest |dc/dd| of a point that follows the line (chainage per metre driven).
MIN_ALONG = 0.5
#: Shortest part kept (m of the drive's distance).
MIN_PART_M = 50.0
#: Largest disagreement between a part's distance and its chainage by positions,
#: beyond what the positions' own error allows (:func:`scale_tolerance`).
MAX_SCALE_ERROR = 0.05
#: Standard errors of the part's length by positions allowed on top of it.
SCALE_SIGNIFICANCE = 3.0


def scale_tolerance(position_rms_m: float, span_m: float) -> float:
    """How far a part's distance and its chainage by positions may disagree (a fraction).

    The chainage's error wanders slowly (a receiver's error is correlated
    over tens of seconds), so a part's length by positions is off by about
    the error at its two ends, ``sqrt(2) rms`` (m): on a short part that is
    a large share of its length. The tolerance is

    .. math::

        \\epsilon = \\epsilon_0 + k \\frac{\\sqrt{2}\\, \\mathrm{rms}}{\\Delta d},

    with ``epsilon_0`` :data:`MAX_SCALE_ERROR`, ``k``
    :data:`SCALE_SIGNIFICANCE` and ``Delta d`` the part's distance (m).

    Parameters
    ----------
    position_rms_m : float
        RMS of the positions about the part's fitted chainage (m).
    span_m : float
        The part's distance (m), > 0.

    Returns
    -------
    float
        ``epsilon``; :data:`MAX_SCALE_ERROR` when the RMS is not finite.

    Examples
    --------
    >>> round(scale_tolerance(3.0, 250.0), 3)
    0.101
    """
    spread = position_rms_m if np.isfinite(position_rms_m) else 0.0
    return MAX_SCALE_ERROR + SCALE_SIGNIFICANCE * np.sqrt(2.0) * spread / span_m


@dataclass(frozen=True)
class DrivePart:
    """A stretch of a drive that follows the line one way.

    Attributes
    ----------
    start, stop : int
        Its samples ``start:stop`` of the drive.
    direction : str
        ``"forward"`` along the line as drawn, ``"backward"`` against it.
    alignment : Alignment
        Its distance to the lane's chainage (for ``backward``, the chainage
        of the line run the other way).
    """

    start: int
    stop: int
    direction: str
    alignment: Alignment


@dataclass(frozen=True)
class LeftOut:
    """A stretch of a drive left out of the survey, and why.

    Attributes
    ----------
    start_m, end_m : float
        Its distance along the drive (m).
    reason : str
        Why, in a few words.
    """

    start_m: float
    end_m: float
    reason: str


def _runs(labels: np.ndarray) -> list[tuple[int, int, int]]:
    """Start, stop (exclusive) and value of each run of equal values."""
    change = np.flatnonzero(np.diff(labels)) + 1
    starts = np.concatenate([[0], change])
    stops = np.concatenate([change, [labels.size]])
    return [(int(a), int(b), int(labels[a])) for a, b in zip(starts, stops, strict=True)]


def _points(distance_m: np.ndarray) -> np.ndarray:
    """Sample indices one per :data:`POSITION_STEP_M` of distance, as the fit by position takes."""
    d = distance_m
    marks = np.arange(d[0], d[-1], POSITION_STEP_M)
    return np.unique(np.minimum(np.searchsorted(d, marks), d.size - 1))


def _why(near: np.ndarray, along: np.ndarray) -> str:
    if np.mean(near) < 0.5:
        return "off the reference line"
    if np.mean(along) < 0.5:
        return "turning (neither way along the line)"
    return f"shorter than {MIN_PART_M:g} m along the line"


def split_drive(
    distance_m, chainage_m, offset_m, line: ReferenceLine, *, max_offset_m: float
) -> tuple[list, list, list]:
    """The parts of a drive that follow the line, their alignment, and what is left out.

    Parameters
    ----------
    distance_m : ndarray, shape (n,)
        The drive's distance at each sample (m), non-decreasing.
    chainage_m, offset_m : ndarray, shape (n,)
        Each sample's position projected on the line as drawn (m); NaN
        chainage and infinite offset where it has no position.
    line : ReferenceLine
        The line, as drawn.
    max_offset_m : float
        Farthest a position may lie from the line to count as on it (m).

    Returns
    -------
    parts : list of DrivePart
        In the order driven.
    left_out : list of LeftOut
        The stretches of no part, in the order driven.
    refused : list of str
        Why each run that looked like a part was not kept (its speed and
        positions disagree), one sentence each.
    """
    d = np.asarray(distance_m, dtype=float)
    c = np.asarray(chainage_m, dtype=float)
    off = np.asarray(offset_m, dtype=float)
    length = line.length_m
    pick = _points(d)
    if pick.size < 3:
        return [], [LeftOut(float(d[0]), float(d[-1]), "too short a drive")], []
    dp, cp = d[pick], c[pick]
    has = np.isfinite(cp)
    near = has & (np.abs(off[pick]) <= max_offset_m)
    inside = near & (cp > 0.5) & (cp < length - 0.5)
    filled = np.interp(dp, dp[has], cp[has]) if has.sum() >= 2 else np.zeros_like(dp)
    smooth = _smoothed(filled, DIRECTION_SMOOTHING_M / POSITION_STEP_M)
    slope = np.gradient(smooth, dp)
    along = np.abs(slope) > MIN_ALONG
    label = np.where(inside & along, np.sign(slope), 0).astype(int)
    beyond = near & ~inside  # on the road before or after the line's ends
    parts, kept, refused = [], np.zeros(pick.size, bool), []
    for lo, hi, sign in _runs(label):
        if sign == 0 or dp[hi - 1] - dp[lo] < MIN_PART_M:
            continue
        while lo > 0 and beyond[lo - 1] and not kept[lo - 1]:  # the road before the line
            lo -= 1
        while hi < pick.size and beyond[hi] and label[hi] == 0:  # and after it
            hi += 1
        start = 0 if lo == 0 else int(pick[lo])
        stop = d.size if hi == pick.size else int(pick[hi - 1]) + 1
        usable = np.zeros(d.size, bool)
        usable[start:stop] = True
        usable &= np.isfinite(c) & (np.abs(off) <= max_offset_m) & (c > 0.5) & (c < length - 0.5)
        a, b, rms, points = fit_by_position(d, c, usable)
        direction = "forward" if sign > 0 else "backward"
        tolerance = scale_tolerance(rms, float(d[stop - 1] - d[start]))
        if points < 10 or not np.isfinite(b) or abs(abs(b) - 1) > tolerance:
            refused.append(
                f"its part at {d[start]:.0f}-{d[stop - 1]:.0f} m driving {direction}: its "
                f"distance from the speed and along the road from its positions disagree by "
                f"{100 * abs(abs(b) - 1):.1f} % (at most {100 * tolerance:.2g} % with its "
                f"positions' error of {rms:.2g} m)"
                if np.isfinite(b)
                else f"its part at {d[start]:.0f}-{d[stop - 1]:.0f} m has too few positions"
            )
            continue
        if sign < 0:  # the chainage of the line run the other way: L - c
            a, b = length - a, -b
        kept[lo:hi] = True
        parts.append(DrivePart(start, stop, direction, Alignment(a, b, rms)))
    left_out = []
    taken = np.zeros(d.size, bool)
    for p in parts:
        taken[p.start : p.stop] = True
    for lo, hi, value in _runs(taken.astype(int)):
        if value:
            continue
        inner = (pick >= lo) & (pick < hi)
        reason = _why(near[inner], along[inner]) if inner.any() else "too short a stretch"
        if inner.any() and not inside[inner].any() and beyond[inner].any():
            reason = "beyond the ends of the reference line"
        left_out.append(LeftOut(float(d[lo]), float(d[hi - 1]), reason))
    return parts, left_out, refused
