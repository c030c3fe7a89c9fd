"""The IRI report of an estimated profile: what ``roadfrf estimate --report`` writes.

:func:`report` rates any :class:`~roadfrf.records.Profile` the estimate
returns, whatever the drive: one wheel path or two (each path's IRI and
their mean, MRI), a drive with stops (each moving stretch rated on its own,
:func:`~roadfrf.assessment.stretches.stretch_iri`), with each segment's
interval when the estimate has a posterior
(:mod:`roadfrf.assessment.intervals`), and each segment's end positions
when the profile has ``lat``/``lon`` (:func:`segment_positions`).
:func:`iri` is :func:`roadfrf.iri`: the IRI of a profile given as arrays,
or of a :class:`~roadfrf.records.Profile`.
"""

from __future__ import annotations

import dataclasses
from typing import Literal

import numpy as np

from ..errors import InputError
from ..estimation.posterior import DEFAULT_DRAWS, DEFAULT_LEVEL, check_draws
from ..records import Profile
from . import roughness
from .intervals import with_iri_interval
from .iri_paths import iri_wheel_paths
from .stretches import stretch_iri

__all__ = ["iri", "interval_absence", "report", "segment_positions"]

LastSegment = Literal["merge", "keep", "drop"]


def segment_positions(distance_m, lat_deg, lon_deg, start_m, end_m) -> dict[str, np.ndarray]:
    """Positions of segment ends along a profile: the IRI report's position columns.

    Parameters
    ----------
    distance_m : array_like, shape (n,)
        The profile's distance (m), monotonic.
    lat_deg, lon_deg : array_like, shape (n,)
        Its positions (degrees).
    start_m, end_m : array_like, shape (n_segment,)
        Segment boundaries (m).

    Returns
    -------
    dict of str to ndarray
        ``start_lat``, ``start_lon``, ``end_lat``, ``end_lon`` (degrees),
        interpolated linearly in distance.
    """
    d = np.asarray(distance_m, dtype=float)
    lat, lon = np.asarray(lat_deg, dtype=float), np.asarray(lon_deg, dtype=float)
    if d[-1] < d[0]:
        d, lat, lon = d[::-1], lat[::-1], lon[::-1]
    # a stop (distance still, or back and forth by the GPS noise): one position per distance
    ahead = np.maximum.accumulate(d)
    keep = np.concatenate([[True], ahead[1:] > ahead[:-1]])
    d, lat, lon = d[keep], lat[keep], lon[keep]
    out = {}
    for key, x in (("start", start_m), ("end", end_m)):
        out[f"{key}_lat"] = np.interp(np.asarray(x, dtype=float), d, lat)
        out[f"{key}_lon"] = np.interp(np.asarray(x, dtype=float), d, lon)
    return out


def interval_absence(profile: Profile, n_draws: int | None = None) -> str | None:
    """Why a profile's report holds no interval, in one sentence; ``None`` when it holds one.

    Only the Wiener estimates have a posterior: one inversion of the record
    (constant speed), the spatial solve at varying speed and the drives
    with stops joined from them. The streaming filter, the windows at
    varying speed (a full car's), Tikhonov and TSVD estimates have none.
    A varying-speed posterior is drawn only when a number of draws is
    given (each draw is a solve: :func:`report`).

    Parameters
    ----------
    profile : Profile
        From :func:`roadfrf.estimate`.
    n_draws : int or None
        The draws asked of :func:`report`; ``None`` for its default.

    Returns
    -------
    str or None
        The sentence, or ``None`` when the report holds intervals.
    """
    post = profile.posterior
    if post is not None and post.n_tracks == profile.tracks_m.shape[0]:
        if n_draws is None and post.solves_per_draw:
            return (
                "no IRI interval in the report: at a varying speed each drawn profile is a "
                "solve of the estimate's own system, about half an estimate's time (ask for "
                f"them with --draws N or n_draws=N; {DEFAULT_DRAWS} give the 90 % interval "
                "its usual precision)."
            )
        return None
    diag = profile.diagnostics
    method = diag.method if diag is not None else None
    if method == "stream":
        why = "the online estimate is a causal filter and draws no posterior"
        fix = "estimate without --online for intervals"
    elif diag is not None and diag.regularization != "wiener":
        why = f"a {diag.regularization} estimate has a chosen parameter, not a prior of the road"
        fix = "the Wiener estimate (the default) gives intervals"
    elif method == "windows":
        why = "windows inverted at their own speeds carry no joint posterior"
        fix = "a constant-speed or one-track estimate gives intervals"
    else:
        why = "the profile carries no posterior"
        fix = "an estimate by roadfrf.estimate gives one"
    return f"no IRI interval in the report: {why} ({fix})."


def _held_band(profile: Profile) -> tuple[float, float]:
    """Spatial frequencies (cycles/m) the profile holds: its estimate's band of waves, if known.

    ``(1 / longest, 1 / shortest)`` of ``Diagnostics.band_m`` (narrowed when
    the sampling rate could not resolve 0.7 m waves), else
    :data:`roadfrf.assessment.roughness.ISO_BAND_CYCLES_M` (0.7-50 m waves).
    """
    band = profile.diagnostics.band_m if profile.diagnostics is not None else None
    if band is None or not (0 < band[0] < band[1] and np.isfinite(band[1])):
        return roughness.ISO_BAND_CYCLES_M
    return 1.0 / band[1], 1.0 / band[0]


def report(
    profile: Profile,
    *,
    segment_m: float = 100.0,
    last_segment: LastSegment = "merge",
    intervals: bool = True,
    n_draws: int | None = None,
    level: float = DEFAULT_LEVEL,
    seed=0,
    iso_classes: bool = True,
    smooth_250mm: bool = True,
    iso_class_from: Literal["iri", "psd"] = "iri",
):
    """The IRI report of an estimated profile, as ``roadfrf estimate --report`` writes it.

    One wheel path: the IRI per segment within each moving stretch
    (:func:`~roadfrf.assessment.stretches.stretch_iri`; a drive without
    stops is one stretch, rated exactly as :func:`roadfrf.iri` rates it).
    Two wheel paths: each path's IRI and ``MRI = (IRI_left + IRI_right) /
    2`` per segment (:func:`~roadfrf.assessment.iri_paths.iri_wheel_paths`).
    With the estimate's posterior and ``intervals``, each segment's central
    interval from ``n_draws`` drawn profiles (quantiles ``(1 -+ level) /
    2``); with positions in the profile, each segment's end positions. A
    varying-speed posterior, whose every draw is a solve, is drawn only
    when ``n_draws`` is given (:func:`interval_absence` says so).

    Parameters
    ----------
    profile : Profile
        From :func:`roadfrf.estimate`, or any profile (one path or two).
    segment_m : float
        Nominal segment length (m).
    last_segment : {"merge", "keep", "drop"}
        The rule for a stretch's last partial segment, as in :func:`roadfrf.iri`.
    intervals : bool
        Give each segment its interval when the profile has a posterior.
    n_draws : int or None
        Profiles drawn for the intervals, 1 to
        :data:`roadfrf.estimation.posterior.MAX_DRAWS`; ``None``:
        :data:`~roadfrf.estimation.posterior.DEFAULT_DRAWS` where a draw is
        a filtered noise (constant speed), none where it is a solve.
    level : float
        Probability of the intervals, in (0, 1).
    seed : int or numpy.random.Generator
        Source of the draws: the same seed, the same intervals.
    iso_classes : bool
        Give each segment's ISO 8608 class.
    smooth_250mm : bool
        ASTM E1926's 250 mm moving average before the quarter car (default);
        ``False`` rates the raw profile, without intervals (they are drawn
        by the standard's rule).
    iso_class_from : {"iri", "psd"}
        The class of the ISO 8608 road with the segment's IRI (default), or
        fitted to the profile's PSD over the waves it holds (its estimate's
        band, ``Diagnostics.band_m``; 0.7-50 m otherwise), which the
        inverse shrinks: classes one or two below the IRI's.

    Returns
    -------
    IRIReport
        The segments; ``positions`` set when the profile has ``lat_deg`` and
        ``lon_deg``.

    Examples
    --------
    >>> import numpy as np, roadfrf
    >>> x = np.arange(0.0, 300.0, 0.05)
    >>> road = 0.002 * np.sin(2 * np.pi * x / 15.0)
    >>> profile = roadfrf.Profile(x / 10.0, x, road)
    >>> print(np.round(roadfrf.report(profile).iri_m_km, 2))
    [0.77 0.82 0.82]
    """
    if not isinstance(profile, Profile):
        raise InputError(
            f"profile is a {type(profile).__name__}; a roadfrf.Profile is required "
            "(roadfrf.estimate returns one).",
            parameter="profile",
        )
    if intervals and profile.posterior is not None and n_draws is None:
        intervals = not profile.posterior.solves_per_draw  # interval_absence says why
    n_draws = DEFAULT_DRAWS if n_draws is None else n_draws
    if intervals and profile.posterior is not None:
        check_draws(n_draws)  # before any work, for one path or two
        if not smooth_250mm:
            raise InputError(
                "smooth_250mm=False with intervals: the intervals are drawn by ASTM E1926's "
                "250 mm rule; intervals=False is required to rate the raw profile.",
                parameter="smooth_250mm",
            )
    options = dict(
        segment_m=segment_m,
        last_segment=last_segment,
        smooth_250mm=smooth_250mm,
        iso_class_from=iso_class_from,
    )
    if profile.is_two_track:
        table = iri_wheel_paths(profile.distance_m, profile.left_m, profile.right_m, **options)
    else:
        table = stretch_iri(
            profile.distance_m,
            profile.elevation_m,
            iso_classes=iso_classes,
            iso_band_cycles_m=_held_band(profile),
            **options,
        )
    posterior = profile.posterior if intervals else None
    draws = dict(last_segment=last_segment, n_draws=n_draws, seed=seed, level=level)
    if posterior is not None and posterior.n_tracks == profile.tracks_m.shape[0]:
        # iri_low, iri_high; or iri_left_low ... mri_high for two paths
        table = with_iri_interval(table, profile.distance_m, posterior, **draws)
    if profile.lat_deg is not None and profile.lon_deg is not None:
        positions = segment_positions(
            profile.distance_m, profile.lat_deg, profile.lon_deg, table.start_m, table.end_m
        )
        table = dataclasses.replace(table, positions=positions)
    return table


def iri(
    distance_m,
    elevation_m=None,
    *,
    segment_m: float = 100.0,
    last_segment: LastSegment = "merge",
    iso_classes: bool = True,
    max_iri_m_km: float | None = roughness.MAX_IRI_M_KM,
    smooth_250mm: bool = True,
    iso_class_from: Literal["iri", "psd"] = "iri",
):
    """IRI of a profile in segments (ASTM E1926), of arrays or of a :class:`Profile`.

    ``iri(distance_m, elevation_m)`` rates one wheel path, finite
    everywhere, as :func:`roadfrf.assessment.roughness.iri` does.
    ``iri(profile)`` rates any estimated profile as :func:`report` does
    without intervals: one path or two (each path and MRI), and a drive's
    stops (NaN where the car stood) rated stretch by stretch, each with its
    own quarter car.

    Parameters
    ----------
    distance_m : array_like, shape (n,), or Profile
        Distance along the road (m), or a whole profile.
    elevation_m : array_like, shape (n,), optional
        Elevation (m); not given with a profile.
    segment_m : float, keyword-only
        Nominal segment length (m).
    last_segment : {"merge", "keep", "drop"}, keyword-only
        What becomes of a stretch's last partial segment
        (:func:`roadfrf.assessment.roughness.iri`).
    iso_classes : bool, keyword-only
        Fit each segment's ISO 8608 class.
    max_iri_m_km : float or None, keyword-only
        Arrays whose IRI exceeds it are refused as elevations in centimetres;
        ``None`` rates any (:func:`roadfrf.assessment.roughness.iri`).
    smooth_250mm : bool, keyword-only
        ASTM E1926's 250 mm moving average (the tyre's footprint) before the
        quarter car when the spacing is below 1/6 m (``max(1, NINT(0.25 /
        dx))`` samples, the standard's program's rule), the default;
        ``False`` rates the raw profile.
    iso_class_from : {"iri", "psd"}, keyword-only
        What each segment's ISO 8608 class is from: its IRI (default) or
        its profile's PSD (:func:`roadfrf.assessment.roughness.iri`).

    Returns
    -------
    IRIReport
        The segments: start, end, IRI (m/km), class and ride category.

    Examples
    --------
    >>> import numpy as np, roadfrf
    >>> x = np.arange(0.0, 200.0, 0.25)
    >>> report = roadfrf.iri(x, 0.002 * np.sin(2 * np.pi * x / 15.0))
    >>> len(report), round(float(report.overall_iri_m_km), 2)
    (2, 0.8)
    """
    options = dict(
        segment_m=segment_m,
        last_segment=last_segment,
        iso_classes=iso_classes,
        smooth_250mm=bool(smooth_250mm),
        iso_class_from=iso_class_from,
    )
    if isinstance(distance_m, Profile):
        if elevation_m is not None:
            raise InputError(
                "iri(profile, elevation_m): a Profile carries its own elevation; "
                "pass the profile alone.",
                parameter="elevation_m",
            )
        return report(distance_m, intervals=False, **options)
    return roughness.iri(distance_m, elevation_m, max_iri_m_km=max_iri_m_km, **options)
