"""A phone moved during a drive: its change of orientation found from gravity.

A phone lying or held in the car reads gravity along one direction of its
own axes; the car's accelerations (braking, curves) tilt the mean reading
for seconds, never for long. A phone picked up and put back, or knocked
in its holder, reads gravity along another direction from then on. The
reading is averaged over bins of :data:`BIN_S`, each bin's mean turned into
a unit direction ``u_b``; at each bin edge ``j`` the component-wise
medians over the :data:`SETTLED_S` before and after,

.. math::

    d^-_j = \\operatorname{med}_{b \\in [j - W, j)} u_b, \\qquad
    d^+_j = \\operatorname{med}_{b \\in [j, j + W)} u_b, \\qquad
    \\alpha_j = \\angle(d^-_j, d^+_j),

ignore a braking or a curve lasting less than half of ``W``. Where
``alpha_j`` exceeds :data:`MOVE_ANGLE_DEG` and :data:`SETTLED_RATIO` times
the median angle of the bins from their own side's direction, summed over
the two sides (a phone swinging in a loose holder is settled on neither
side), its largest value in the run
marks a move, and the settled directions there ``d^-``, ``d^+``. The
move's time is the split that puts the most bins within
:data:`SETTLED_DEG` of their own side's direction (``d^-`` before it,
``d^+`` after); the phone was being handled from the last bin near
``d^-`` before it to the first near ``d^+`` after it, and
:data:`HANDLING_MARGIN_S` more on each side. A sustained braking of
1.5 m/s^2 tilts the reading by 8.7 degrees, under the threshold.

The vertical found by the low-pass of gravity
(:mod:`roadfrf.field.orientation`, 20 s at 0.05 Hz) would take that long to
follow a move, mixing the horizontal axes into the vertical, and the
handling itself is no road: the import splits the log at a move, leaves
the handling out and finds each part's vertical on its own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "BIN_S",
    "MOVE_ANGLE_DEG",
    "PhoneMove",
    "SETTLED_DEG",
    "SETTLED_RATIO",
    "SETTLED_S",
    "phone_moves",
]

#: Length of the bins the reading is averaged over (s).
BIN_S = 1.0
#: Time over which the phone's orientation before and after a move is taken (s).
SETTLED_S = 20.0
#: Least turn of the settled gravity direction that is a move (degrees).
MOVE_ANGLE_DEG = 15.0
#: A move turns the settled direction by this many times the bins' median angle
#: from it on the two sides together.
SETTLED_RATIO = 3.0
#: A bin within this angle of a settled direction is no longer handling (degrees).
SETTLED_DEG = 5.0
#: Time left out on each side of the handling found (s).
HANDLING_MARGIN_S = 1.0


@dataclass(frozen=True)
class PhoneMove:
    """A change of the phone's orientation and the handling around it.

    Attributes
    ----------
    start_s, end_s : float
        The handling left out, on the log's time axis (s).
    angle_deg : float
        Angle between the settled gravity directions before and after (degrees).
    """

    start_s: float
    end_s: float
    angle_deg: float


def _angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between directions along axis 0 (degrees), NaN where either is undefined."""
    na, nb = np.linalg.norm(a, axis=0), np.linalg.norm(b, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.sum(a * b, axis=0) / (na * nb)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def phone_moves(time_s, accel_m_s2) -> list[PhoneMove]:
    """The moves of a phone during a drive (module docstring).

    Parameters
    ----------
    time_s : array_like, shape (n,)
        Sorted sample times (s), not necessarily uniform.
    accel_m_s2 : array_like, shape (3, n)
        The three axes' readings with gravity (m/s^2).

    Returns
    -------
    list of PhoneMove
        In time order; empty for a log shorter than twice :data:`SETTLED_S`.
    """
    t = np.asarray(time_s, dtype=float)
    a = np.asarray(accel_m_s2, dtype=float)
    n_bins = int((t[-1] - t[0]) // BIN_S) if t.size else 0
    width = int(round(SETTLED_S / BIN_S))
    if n_bins < 2 * width:
        return []
    index = np.minimum(((t - t[0]) // BIN_S).astype(int), n_bins - 1)
    count = np.bincount(index, minlength=n_bins)
    sums = np.stack([np.bincount(index, weights=row, minlength=n_bins) for row in a])
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = sums / count  # (3, n_bins); NaN in an empty bin
        u = mean / np.linalg.norm(mean, axis=0)
    windows = np.lib.stride_tricks.sliding_window_view(u, width, axis=1)  # (3, m, width)
    settled = np.nanmedian(windows, axis=2)  # (3, m): median of bins [i, i + width)
    before, after = settled[:, :-width], settled[:, width:]  # edges j = width .. n_bins - width
    alpha = np.nan_to_num(_angle_deg(before, after), nan=0.0)
    # a phone swinging in a loose holder is not settled on either side: its bins'
    # median angle from their window's direction is a good part of alpha
    spread = np.nanmedian(_angle_deg(windows, settled[:, :, None]), axis=-1)
    unsettled = spread[:-width] + spread[width:]
    above = (alpha > MOVE_ANGLE_DEG) & (alpha > SETTLED_RATIO * unsettled)
    moves = []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], above.astype(int), [0]])))
    for lo, hi in zip(edges[::2], edges[1::2], strict=True):  # runs above the threshold
        k = lo + int(np.argmax(alpha[lo:hi]))
        d0, d1 = before[:, k, None], after[:, k, None]  # the settled directions
        span = np.arange(lo, min(n_bins, hi + 2 * width))  # every bin the run's windows saw
        near0 = _angle_deg(u[:, span], d0) <= SETTLED_DEG
        near1 = _angle_deg(u[:, span], d1) <= SETTLED_DEG
        # the split that puts the most bins on their own side: d0 before it, d1 after
        score = np.concatenate([[0], np.cumsum(near0)]) + near1.sum()
        score -= np.concatenate([[0], np.cumsum(near1)])
        c = int(np.argmax(score))
        last0, first1 = np.flatnonzero(near0[:c]), np.flatnonzero(near1[c:])
        first = span[last0[-1]] + 1 if last0.size else span[0]  # handling from here ...
        last = span[c + first1[0]] if first1.size else span[-1] + 1  # ... to here (bins)
        moves.append(
            PhoneMove(
                start_s=float(t[0] + first * BIN_S - HANDLING_MARGIN_S),
                end_s=float(t[0] + last * BIN_S + HANDLING_MARGIN_S),
                angle_deg=float(alpha[k]),
            )
        )
    return moves
