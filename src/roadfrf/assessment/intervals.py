"""IRI intervals from an estimate's posterior, for any number of wheel paths, and MRI.

Draws of the road from the estimate's posterior
(:class:`~roadfrf.estimation.posterior.Posterior`, of one track or ``p``
drawn jointly, ``(n_draws, p, n)``) are rated segment by segment exactly as
the estimate is (:func:`~roadfrf.assessment.stretches.stretch_iri`), path by
path, and each segment's interval is the central quantiles
``(1 -+ level) / 2`` of its draws. A report of several paths rates per
segment the mean of their IRI (MRI for two, ``(IRI_left + IRI_right) /
2``); its interval is that of the mean of each draw's paths' IRI, which the
joint draws give the right spread.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InputError
from ..estimation.posterior import DEFAULT_DRAWS, DEFAULT_LEVEL, Posterior
from ..estimation.posterior_draws import _report_mismatch
from ..progress import stage
from .profile_checks import _checked, _stretches, _uniform_step
from .roughness import _batch_segment_iri
from .stretches import stretch_iri

__all__ = [
    "iri_draws",
    "central_interval",
    "iri_interval",
    "with_iri_interval",
    "with_wheel_paths_interval",
]


def iri_draws(
    distance_m,
    draws_m,
    *,
    segment_m: float = 100.0,
    last_segment: str = "merge",
) -> np.ndarray:
    """IRI per segment of each drawn profile of one wheel path (m/km).

    Each draw is reported exactly as :func:`roadfrf.estimation.stretches.stretch_iri`
    reports the estimate (the same segments, rows without data where the
    profile is NaN), so row ``i`` of every draw is segment ``i`` of the
    estimate's report.

    Parameters
    ----------
    distance_m : array_like, shape (n,)
        Distance of the samples (m).
    draws_m : array_like, shape (n_draws, n)
        Drawn elevations (m), e.g. :meth:`Posterior.draw`.
    segment_m : float
        Nominal segment length (m).
    last_segment : {"merge", "keep", "drop"}
        The last partial segment's rule, as in :func:`roadfrf.iri`.

    Returns
    -------
    ndarray, shape (n_draws, n_segment)
        IRI of each draw in each segment (m/km); NaN in rows without data.
    """
    draws = np.atleast_2d(np.asarray(draws_m, dtype=float))
    batch = _uniform_batch(distance_m, draws, segment_m, last_segment)
    if batch is not None:
        return batch
    options = dict(segment_m=segment_m, last_segment=last_segment, iso_classes=False)
    return np.stack(
        [stretch_iri(distance_m, z, **options).iri_m_km for z in draws]  # a car run per draw
    )


def _uniform_batch(distance_m, draws: np.ndarray, segment_m: float, last_segment: str):
    """All draws' IRI in one pass when the profile is one uniform stretch; else None."""
    d = np.asarray(distance_m, dtype=float)
    if not np.all(np.isfinite(draws)) or d.size != draws.shape[1]:
        return None
    x, _ = _checked(d, draws[0])
    if x[0] != d[0]:  # a reversed record: driven in ascending distance
        draws = draws[:, ::-1]
    step = _uniform_step(x)
    if step is None or len(_stretches(x)) != 1:
        return None
    seg = float(segment_m)
    return _batch_segment_iri(x, draws, step, seg, last_segment)


def central_interval(values, level: float = DEFAULT_LEVEL) -> tuple[np.ndarray, np.ndarray]:
    """Central interval of sampled values along the first axis: quantiles ``(1 -+ level) / 2``.

    Parameters
    ----------
    values : array_like, shape (n_draws, ...)
        Samples, e.g. :func:`iri_draws` (or the mean of two paths' draws for
        MRI).
    level : float
        Probability the interval holds, in (0, 1).

    Returns
    -------
    low, high : ndarray, shape (...)
        The interval's ends; NaN where the samples are.
    """
    if not (isinstance(level, float | int | np.floating) and 0.0 < float(level) < 1.0):
        raise InputError(
            f"level = {level!r}; a probability strictly between 0 and 1 is required.",
            parameter="level",
        )
    v = np.asarray(values, dtype=float)
    tail = 0.5 * (1.0 - float(level))
    low, high = np.quantile(v, [tail, 1.0 - tail], axis=0)
    return low, high


def iri_interval(
    distance_m,
    posterior: Posterior,
    *,
    segment_m: float = 100.0,
    last_segment: str = "merge",
    n_draws: int = DEFAULT_DRAWS,
    seed=0,
    level: float = DEFAULT_LEVEL,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Central interval of each segment's IRI of each wheel path, from posterior draws.

    ``n_draws`` draws of the paths from :meth:`Posterior.draw_tracks`
    (seeded, jointly; made and rated a block of draws at a time by
    :meth:`Posterior.draw_blocks`, so that the memory beyond the profile's
    own is that of a block, not of every draw), the IRI of each path of
    each draw in the segments
    :func:`roadfrf.estimation.stretches.stretch_iri` gives the estimate
    (:func:`iri_draws`), and their quantiles ``(1 -+ level) / 2``. MRI's
    interval is ``central_interval(values.mean(axis=1), level)`` over the
    returned draws of two paths (:func:`with_iri_interval` sets it).

    Parameters
    ----------
    distance_m : array_like, shape (n,)
        Distance of the estimate's samples (m).
    posterior : Posterior
        The estimate's posterior (or a drive's
        :class:`~roadfrf.estimation.posterior.JoinedPosterior`).
    segment_m : float
        Nominal segment length (m).
    last_segment : {"merge", "keep", "drop"}
        The last partial segment's rule, as in :func:`roadfrf.iri`.
    n_draws : int
        Profiles drawn.
    seed : int or numpy.random.Generator
        Source of the draws.
    level : float
        Probability of the interval, in (0, 1).

    Returns
    -------
    low, high : ndarray, shape (n_segment,) or (p, n_segment)
        The interval's ends (m/km), per path for ``p`` paths; NaN in rows
        without data.
    values : ndarray, shape (n_draws, n_segment) or (n_draws, p, n_segment)
        Each draw's IRI (m/km).
    """
    options = dict(segment_m=segment_m, last_segment=last_segment)
    blocks, done = [], 0  # a block of draws at a time: their IRI kept, the profiles not
    for draws in posterior.draw_blocks(n_draws, seed):
        done += draws.shape[0]
        stage(f"IRI intervals, draws {done} of {n_draws}")
        blocks.append(
            [
                iri_draws(distance_m, np.ascontiguousarray(draws[:, i]), **options)
                for i in range(draws.shape[1])
            ]
        )
    values = [np.concatenate([b[i] for b in blocks]) for i in range(posterior.n_tracks)]
    ends = [central_interval(v, level) for v in values]
    if posterior.n_tracks == 1:  # one path: its arrays as they are
        return ends[0][0], ends[0][1], values[0]
    low = np.stack([e[0] for e in ends])
    high = np.stack([e[1] for e in ends])
    return low, high, np.stack(values, axis=1)


def with_iri_interval(
    report,
    distance_m,
    posterior: Posterior,
    *,
    last_segment: str = "merge",
    n_draws: int = DEFAULT_DRAWS,
    seed=0,
    level: float = DEFAULT_LEVEL,
):
    """An IRI report of the estimate with its intervals, one path or ``p`` and their mean.

    One path: ``iri_low_m_km``, ``iri_high_m_km`` of its IRI. ``p`` paths:
    each path's report (``report.path_reports``) gets its own, and the
    report's own row values, the mean of the paths' IRI (MRI for two), the
    interval of the mean of each draw's paths' IRI (:func:`iri_interval`).

    Parameters
    ----------
    report : roadfrf.assessment.roughness.IRIReport
        The estimate's report, from :func:`roadfrf.iri` (of a profile, or
        :func:`roadfrf.estimation.stretches.stretch_iri`,
        :func:`~roadfrf.assessment.iri_paths.iri_wheel_paths`) with the same
        ``last_segment`` and as many paths as the posterior.
    distance_m : array_like, shape (n,)
        Distance of the estimate's samples (m).
    posterior : Posterior
        The estimate's posterior.
    last_segment : {"merge", "keep", "drop"}
        The rule the report was made with.
    n_draws : int
        Profiles drawn.
    seed : int or numpy.random.Generator
        Source of the draws.
    level : float
        Probability of the interval, in (0, 1).

    Returns
    -------
    roadfrf.assessment.roughness.IRIReport
        The same report with ``iri_low_m_km``, ``iri_high_m_km`` and
        ``interval_level`` set, on it and on each path's report.
    """
    p = posterior.n_tracks
    if len(report.path_reports) != (p if p > 1 else 0):
        raise InputError(
            f"The report rates {max(len(report.path_reports), 1)} wheel path(s) and the "
            f"posterior holds {p}; the report of this profile is required.",
            parameter="report",
        )
    low, high, values = iri_interval(
        distance_m,
        posterior,
        segment_m=report.segment_m,
        last_segment=last_segment,
        n_draws=n_draws,
        seed=seed,
        level=level,
    )
    if low.shape[-1] != len(report):
        raise _report_mismatch(len(report), low.shape[-1])
    level = float(level)
    if p == 1:
        return dataclasses.replace(
            report, iri_low_m_km=low, iri_high_m_km=high, interval_level=level
        )
    paths = tuple(
        dataclasses.replace(rep, iri_low_m_km=lo, iri_high_m_km=hi, interval_level=level)
        for rep, lo, hi in zip(report.path_reports, low, high, strict=True)
    )
    mean_low, mean_high = central_interval(np.mean(values, axis=1), level)  # MRI for two
    return dataclasses.replace(
        report,
        iri_low_m_km=mean_low,
        iri_high_m_km=mean_high,
        interval_level=level,
        path_reports=paths,
    )


#: The two-path report's intervals: :func:`with_iri_interval`, which takes any
#: number of paths (this name kept for one release).
with_wheel_paths_interval = with_iri_interval
