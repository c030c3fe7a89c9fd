"""IRI of two wheel paths and their mean, MRI (ASTM E1926; ProVAL's convention).

Profilers measure the left and the right wheel path and report the IRI of
each and their mean, the Mean Roughness Index ``MRI = (IRI_left +
IRI_right) / 2``, segment by segment. :func:`iri_wheel_paths` computes each
path's report with the one-track IRI (:func:`roadfrf.iri`, or
:func:`roadfrf.estimation.stretches.stretch_iri` where the profile has stretches
without an estimate), on the same segments, and combines them; whatever the
one-track report gains (intervals, rules for the last segment) each path's
report carries.

The ISO 8608 class of a segment is that of its MRI (or, classed by the
PSD, of the mean of the two paths' fitted ``Gd(n0)``); its ride category
(FHWA) that of its MRI.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = ["INTERVAL_COLUMNS", "iri_wheel_paths", "iso8608_letter"]

#: The interval columns of a two-path IRI CSV (method.md section 9).
INTERVAL_COLUMNS = (
    "iri_left_low",
    "iri_left_high",
    "iri_right_low",
    "iri_right_high",
    "mri_low",
    "mri_high",
)


def iso8608_letter(gd_n0_m3) -> tuple[str, ...]:
    """ISO 8608 class letters of ``Gd(n0)`` values: the class mean nearest in log.

    Parameters
    ----------
    gd_n0_m3 : array_like
        Displacement PSD at ``n0 = 0.1`` cycle/m (m^3); NaN gives ``""``.

    Returns
    -------
    tuple of str
        ``"A"`` .. ``"H"`` per value, the geometric class means of
        :data:`roadfrf.model.roads.ISO8608_GD_N0_M3`, bounds halfway in log.
    """
    from ..model.roads import ISO8608_GD_N0_M3

    letters = list(ISO8608_GD_N0_M3)
    means = np.log(np.array(list(ISO8608_GD_N0_M3.values())))
    out = []
    for g in np.atleast_1d(np.asarray(gd_n0_m3, dtype=float)):
        out.append(
            "" if not (np.isfinite(g) and g > 0) else letters[np.argmin(abs(np.log(g) - means))]
        )
    return tuple(out)


def __getattr__(name: str):
    """``WheelPathsIRIReport``: the one report type's former name, for one release."""
    if name == "WheelPathsIRIReport":
        import warnings

        from .roughness import IRIReport

        warnings.warn(
            "roadfrf.assessment.iri_paths.WheelPathsIRIReport is now roadfrf.IRIReport "
            "(with paths=('left', 'right')).",
            DeprecationWarning,
            stacklevel=2,
        )
        return IRIReport
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _one_path(distance_m, elevation_m, segment_m, options):
    """One path's report: :func:`roadfrf.iri`, by stretches where it has no estimate."""
    from .roughness import iri
    from .stretches import stretch_iri

    if np.all(np.isfinite(elevation_m)):
        return iri(distance_m, elevation_m, segment_m=segment_m, **options)
    return stretch_iri(distance_m, elevation_m, segment_m=segment_m, **options)


def iri_wheel_paths(distance_m, left_m, right_m, *, segment_m: float = 100.0, **options):
    """IRI of the left and right wheel path per segment, and their mean (MRI).

    ``MRI = (IRI_left + IRI_right) / 2`` per segment (ASTM E1926 reports
    both paths and their mean). Each path is rated by the one-track IRI on
    the same distance axis, so their segments coincide.

    Parameters
    ----------
    distance_m : array_like, shape (n,)
        Distance travelled by the rear wheels (m).
    left_m, right_m : array_like, shape (n,)
        The two paths (m); NaN where there is no estimate (the same samples
        in both).
    segment_m : float
        Nominal segment length (m).
    **options
        Further options of the one-track IRI (e.g. ``last_segment``), the
        same for both paths.

    Returns
    -------
    IRIReport
        ``paths=("left", "right")``: the MRI per segment as its ``iri_m_km``,
        both paths' reports as ``left`` and ``right``.
    """
    from .roughness import IRIReport, ride_category

    d = np.asarray(distance_m, dtype=float)
    left = np.asarray(left_m, dtype=float)
    right = np.asarray(right_m, dtype=float)
    if left.shape != d.shape or right.shape != d.shape:
        raise InputError(
            f"distance has {d.size} samples, left {left.size} and right {right.size}; "
            "the same number is required.",
            parameter="left_m",
        )
    if not np.array_equal(np.isfinite(left), np.isfinite(right)):
        raise InputError(
            "the left and right paths have estimates at different samples; both are "
            "required at the same ones.",
            parameter="right_m",
        )
    rep_l = _one_path(d, left, segment_m, options)
    rep_r = _one_path(d, right, segment_m, options)
    if not (
        np.array_equal(rep_l.start_m, rep_r.start_m) and np.array_equal(rep_l.end_m, rep_r.end_m)
    ):
        raise InputError(
            "the two paths' segments differ; both paths need the same distance axis.",
            parameter="distance_m",
        )
    mri = 0.5 * (rep_l.iri_m_km + rep_r.iri_m_km)
    gd = 0.5 * (rep_l.gd_n0_m3 + rep_r.gd_n0_m3)
    iso = iso8608_letter(gd)
    if rep_l.iso_class_from == "iri":  # the class of the MRI, as each path's is of its IRI
        from .categories import gd_n0_of_iri, iso8608_class_of_iri

        gd, iso = gd_n0_of_iri(mri), iso8608_class_of_iri(mri)
    warnings = []
    for w in (*getattr(rep_l, "warnings", ()), *getattr(rep_r, "warnings", ())):
        if w not in warnings:
            warnings.append(w)
    return IRIReport(
        start_m=rep_l.start_m,
        end_m=rep_l.end_m,
        iri_m_km=mri,
        iso_class=iso,
        gd_n0_m3=gd,
        ride_category=ride_category(mri),
        overall_iri_m_km=0.5 * (rep_l.overall_iri_m_km + rep_r.overall_iri_m_km),
        segment_m=float(segment_m),
        spacing_m=rep_l.spacing_m,
        resampled=False,
        warnings=tuple(warnings),
        paths=("left", "right"),
        path_reports=(rep_l, rep_r),
        iso_class_from=rep_l.iso_class_from,
    )
