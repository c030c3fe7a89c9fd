"""GPS fixes as receivers give them: dropped or weighted by their accuracy and the speed.

A receiver reports with each fix how far off it may be: phones a horizontal
accuracy in metres (Android's ``accuracy``, iOS's and phyphox's
``Horizontal Accuracy (m)``, the radius of about 68 % confidence), GPX files
and NMEA loggers a horizontal dilution of precision (HDOP), which times the
receiver's user equivalent range error (:data:`UERE_M`) is such a radius.
The first fixes of a recording are often far off (a cold start: thousands
of metres), and a fix can jump away from the road while the receiver says
nothing of it. :func:`screen_fixes` decides which fixes a track keeps:

1. A fix whose reported accuracy is worse than :data:`MAX_ACCURACY_M` is
   dropped: it cannot place a 100 m segment.
2. A fix that the speed cannot have reached is dropped: between fixes ``i``
   and ``j`` the distance ``d`` over ``dt`` is compared with the logged
   speed, ``|d / dt - (v_i + v_j) / 2| > (JUMP_SIGMAS sqrt(a_i^2 + a_j^2) +
   JUMP_SPEED_SHARE (v_i + v_j) / 2 dt) / dt + JUMP_SPEED_M_S`` is a jump
   (``a`` the accuracies, :data:`DEFAULT_ACCURACY_M` where none is
   reported); without a speed column ``d / dt`` is compared with
   :data:`MAX_SPEED_M_S`. The jumps cut the track into runs; a run of at
   most :data:`MAX_OUTLIER_RUN` fixes that is not the longest is dropped
   (a first fix, or a few, kilometres off; a fix that jumps out and back).
3. The fixes kept are weighted by ``(a_ref / a_i)^2`` (the inverse variance,
   ``a_ref`` their median accuracy, ``a`` at least :data:`MIN_ACCURACY_M`)
   in the smoothing spline of :class:`roadfrf.field.gps.GPSTrack`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "DEFAULT_ACCURACY_M",
    "FixScreen",
    "JUMP_SIGMAS",
    "JUMP_SPEED_M_S",
    "JUMP_SPEED_SHARE",
    "MAX_ACCURACY_M",
    "MAX_OUTLIER_RUN",
    "MAX_SPEED_M_S",
    "MIN_ACCURACY_M",
    "UERE_M",
    "screen_fixes",
]

#: A fix reported less accurate than this is dropped (m).
MAX_ACCURACY_M = 50.0
#: Accuracy assumed for a fix that reports none (m): a consumer receiver in the open.
DEFAULT_ACCURACY_M = 10.0
#: Accuracies below this count as this in the weights (m).
MIN_ACCURACY_M = 1.0
#: User equivalent range error of a consumer receiver (m): accuracy = HDOP x UERE.
UERE_M = 5.0
#: Accuracies (combined over the two fixes) a step may be off by before it is a jump.
JUMP_SIGMAS = 3.0
#: Share of the logged speed a step's own speed may differ by (speed noise, curves).
JUMP_SPEED_SHARE = 0.5
#: Speed (m/s) a step may differ by beyond those.
JUMP_SPEED_M_S = 5.0
#: Without a speed column, a step faster than this is a jump (m/s; 250 km/h).
MAX_SPEED_M_S = 70.0
#: Runs between jumps of at most this many fixes are dropped (never the longest).
MAX_OUTLIER_RUN = 10


@dataclass(frozen=True, eq=False)
class FixScreen:
    """Which fixes a track keeps, and their weights.

    Attributes
    ----------
    keep : ndarray of bool, shape (m,)
        The fixes kept.
    weights : ndarray, shape (m,)
        Smoothing weights of the fixes kept (mean 1 over them; 0 for dropped ones).
    inaccurate : int
        Fixes dropped for a reported accuracy worse than :data:`MAX_ACCURACY_M`.
    worst_accuracy_m : float
        The worst accuracy among them (m; NaN when none).
    jumps : int
        Fixes dropped as jumps the speed does not allow.
    farthest_jump_m : float
        The largest distance of a dropped jump from the fix kept before or after it (m).
    """

    keep: np.ndarray
    weights: np.ndarray
    inaccurate: int
    worst_accuracy_m: float
    jumps: int
    farthest_jump_m: float

    def warning(self, total: int) -> str | None:
        """One sentence: how many fixes were dropped and why; None when none were.

        Parameters
        ----------
        total : int
            Fixes in the track as read.

        Returns
        -------
        str or None
            The sentence.
        """
        if not self.inaccurate and not self.jumps:
            return None
        why = []
        if self.inaccurate:
            why.append(
                f"{self.inaccurate} reporting an accuracy worse than {MAX_ACCURACY_M:g} m "
                f"(up to {self.worst_accuracy_m:.4g} m)"
            )
        if self.jumps:
            why.append(
                f"{self.jumps} off the track by a jump the speed does not allow (up to "
                f"{self.farthest_jump_m:.4g} m)"
            )
        dropped = self.inaccurate + self.jumps
        return (
            f"GPS: {dropped} of {total} fixes dropped, {' and '.join(why)}; their positions do "
            "not reach the recording."
        )


def _step_is_jump(east, north, t, speed, acc) -> tuple[np.ndarray, np.ndarray]:
    """Whether each step between consecutive fixes is a jump, and its length (m)."""
    d = np.hypot(np.diff(east), np.diff(north))
    dt = np.diff(t)
    combined = np.hypot(acc[1:], acc[:-1])
    if speed is None:
        allowed = MAX_SPEED_M_S + JUMP_SIGMAS * combined / dt
        return d / dt > allowed, d
    v = 0.5 * (speed[1:] + speed[:-1])
    allowed = (JUMP_SIGMAS * combined + JUMP_SPEED_SHARE * v * dt) / dt + JUMP_SPEED_M_S
    return np.abs(d / dt - v) > allowed, d


def _short_runs(jump: np.ndarray) -> np.ndarray:
    """Fixes in runs of at most :data:`MAX_OUTLIER_RUN` between jumps; never the longest run."""
    run = np.concatenate([[0], np.cumsum(jump)])  # run index of each fix
    sizes = np.bincount(run)
    short = sizes <= MAX_OUTLIER_RUN
    short[int(np.argmax(sizes))] = False
    return short[run]


def screen_fixes(
    east_m, north_m, time_s, speed_m_s, accuracy_m, *, jumps: bool = True
) -> FixScreen:
    """Fixes to drop for their reported accuracy or a jump the speed does not allow.

    Parameters
    ----------
    east_m, north_m : ndarray, shape (m,)
        The fixes on a local plane (m).
    time_s : ndarray, shape (m,)
        Their times (s), strictly increasing.
    speed_m_s : ndarray, shape (m,), or None
        The logged speed (m/s), when the track has one.
    accuracy_m : ndarray, shape (m,), or None
        Each fix's reported horizontal accuracy (m); NaN where a fix reports
        none; None for a track without accuracies.
    jumps : bool, keyword-only
        Also drop the jumps (step 2 of the module's rules); ``False`` screens
        by the accuracy alone.

    Returns
    -------
    FixScreen
        The fixes kept, their weights ``(a_ref / a)^2`` and what was dropped.
    """
    east, north = np.asarray(east_m, dtype=float), np.asarray(north_m, dtype=float)
    t = np.asarray(time_s, dtype=float)
    n = t.size
    reported = (
        np.full(n, np.nan) if accuracy_m is None else np.asarray(accuracy_m, dtype=float).copy()
    )
    reported[~(reported > 0)] = np.nan  # 0 or negative: no accuracy (Android's "unknown")
    inaccurate = reported > MAX_ACCURACY_M
    keep = ~inaccurate
    acc = np.where(np.isfinite(reported), reported, DEFAULT_ACCURACY_M)
    acc = np.maximum(acc, MIN_ACCURACY_M)
    jumped = np.zeros(n, dtype=bool)
    distance = np.zeros(n)
    # dropping a run changes its neighbours' steps: settled in a few rounds
    for _ in range(3 if jumps else 0):
        idx = np.flatnonzero(keep & ~jumped)
        if idx.size < 3:
            break
        v = None if speed_m_s is None else np.asarray(speed_m_s, dtype=float)[idx]
        jump, d = _step_is_jump(east[idx], north[idx], t[idx], v, acc[idx])
        if not jump.any():
            break
        out = _short_runs(jump)
        if not out.any():
            break
        # how far each dropped fix is from the fixes around it: the steps at the run's ends
        step_before = np.concatenate([[0.0], d])
        step_after = np.concatenate([d, [0.0]])
        distance[idx[out]] = np.maximum(step_before, step_after)[out]
        jumped[idx[out]] = True
    keep &= ~jumped
    w = np.zeros(n)
    if keep.any():
        ref = float(np.median(acc[keep]))
        w[keep] = (ref / acc[keep]) ** 2
        w[keep] /= w[keep].mean()
    return FixScreen(
        keep=keep,
        weights=w,
        inaccurate=int(inaccurate.sum()),
        worst_accuracy_m=float(np.max(reported[inaccurate])) if inaccurate.any() else np.nan,
        jumps=int(jumped.sum()),
        farthest_jump_m=float(np.max(distance[jumped])) if jumped.any() else np.nan,
    )
