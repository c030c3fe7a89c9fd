"""IRI of two wheel paths and their mean, MRI (ASTM E1926; ProVAL's convention).

Profilers measure the left and the right wheel path and report the IRI of
each and their mean, the Mean Roughness Index ``MRI = (IRI_left +
IRI_right) / 2``, segment by segment. :func:`iri_wheel_paths` computes each
path's report with the one-track IRI (:func:`roadfrf.iri`, or
:func:`roadfrf.estimation.stretches.stretch_iri` where the profile has stretches
without an estimate), on the same segments, and combines them; whatever the
one-track report gains (intervals, rules for the last segment) each path's
report carries.

The ISO 8608 class of a segment is that of the mean of the two paths'
fitted ``Gd(n0)``; its ride category (FHWA) that of its MRI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["INTERVAL_COLUMNS", "WheelPathsIRIReport", "iri_wheel_paths", "iso8608_letter"]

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


@dataclass(frozen=True, eq=False)
class WheelPathsIRIReport:
    """IRI per segment of a left and a right wheel path, and their mean (MRI).

    Attributes
    ----------
    left, right : IRIReport
        Each path's own report (:func:`roadfrf.iri`).
    start_m, end_m : ndarray, shape (n_segment,)
        Segment boundaries (m), the same for both paths.
    iri_left_m_km, iri_right_m_km : ndarray, shape (n_segment,)
        IRI of each path (m/km).
    mri_m_km : ndarray, shape (n_segment,)
        ``(iri_left + iri_right) / 2`` (m/km).
    iso_class : tuple of str
        ISO 8608 class of the mean of the paths' ``Gd(n0)``.
    gd_n0_m3 : ndarray, shape (n_segment,)
        That mean (m^3).
    ride_category : tuple of str
        FHWA ride category of the MRI.
    overall_mri_m_km : float
        Mean of the two paths' overall IRI (m/km).
    segment_m : float
        Nominal segment length (m).
    warnings : tuple of str
        The paths' warnings, each once.
    iri_left_low_m_km, iri_left_high_m_km, iri_right_low_m_km, iri_right_high_m_km : ndarray or None
        Central interval of each path's IRI per segment (m/km), when the
        estimate's posterior gave one
        (:func:`roadfrf.assessment.intervals.with_wheel_paths_interval`).
    mri_low_m_km, mri_high_m_km : ndarray or None
        The same for MRI (m/km).
    interval_level : float or None
        Probability of the intervals (0.9 for 90 %).
    positions : dict of str to ndarray, or None
        ``start_lat``, ``start_lon``, ``end_lat``, ``end_lon`` of each
        segment (degrees), when the profile has positions
        (:func:`roadfrf.report`).
    """

    left: object
    right: object
    start_m: np.ndarray
    end_m: np.ndarray
    iri_left_m_km: np.ndarray
    iri_right_m_km: np.ndarray
    mri_m_km: np.ndarray
    iso_class: tuple[str, ...]
    gd_n0_m3: np.ndarray
    ride_category: tuple[str, ...]
    overall_mri_m_km: float
    segment_m: float
    warnings: tuple[str, ...] = ()
    iri_left_low_m_km: np.ndarray | None = None
    iri_left_high_m_km: np.ndarray | None = None
    iri_right_low_m_km: np.ndarray | None = None
    iri_right_high_m_km: np.ndarray | None = None
    mri_low_m_km: np.ndarray | None = None
    mri_high_m_km: np.ndarray | None = None
    interval_level: float | None = None
    positions: dict | None = None

    @property
    def overall_iri_m_km(self) -> float:
        """The overall MRI (m/km), under the one-track report's name."""
        return self.overall_mri_m_km

    @property
    def iri_m_km(self) -> np.ndarray:
        """The MRI per segment (m/km), under the one-track report's name."""
        return self.mri_m_km

    @property
    def length_m(self) -> np.ndarray:
        """Length of each segment, ``end_m - start_m`` (m)."""
        return self.end_m - self.start_m

    def __len__(self) -> int:
        """Number of segments."""
        return self.mri_m_km.size

    def columns(self) -> dict[str, list]:
        """The columns of the IRI CSV for two paths, in order (method.md section 9).

        Returns
        -------
        dict of str to list
            ``start``, ``end`` (m), ``iri_left``, ``iri_right``, ``mri``
            (m/km), with an interval ``iri_left_low``, ``iri_left_high``,
            ``iri_right_low``, ``iri_right_high``, ``mri_low``,
            ``mri_high`` (m/km), then ``iso8608_class``, ``gd_n0`` (m^3),
            ``ride``.
        """
        cols = {
            "start": [float(x) for x in self.start_m],
            "end": [float(x) for x in self.end_m],
            "iri_left": [float(x) for x in self.iri_left_m_km],
            "iri_right": [float(x) for x in self.iri_right_m_km],
            "mri": [float(x) for x in self.mri_m_km],
        }
        if self.mri_low_m_km is not None:
            for name in INTERVAL_COLUMNS:
                cols[name] = [float(x) for x in getattr(self, f"{name}_m_km")]
        cols["iso8608_class"] = list(self.iso_class)
        cols["gd_n0"] = [float(x) for x in self.gd_n0_m3]
        cols["ride"] = list(self.ride_category)
        return cols

    def to_pandas(self):
        """The report as a :class:`pandas.DataFrame` with the columns of :meth:`columns`.

        Returns
        -------
        pandas.DataFrame
            One row per segment; ``attrs`` holds ``overall_mri_m_km``,
            ``segment_m`` and ``warnings``.
        """
        import pandas as pd  # an optional dependency, imported when asked for

        frame = pd.DataFrame(self.columns())
        frame.attrs.update(
            overall_mri_m_km=self.overall_mri_m_km,
            segment_m=self.segment_m,
            warnings=list(self.warnings),
        )
        return frame


def _one_path(distance_m, elevation_m, segment_m, options):
    """One path's report: :func:`roadfrf.iri`, by stretches where it has no estimate."""
    from .roughness import iri
    from .stretches import stretch_iri

    if np.all(np.isfinite(elevation_m)):
        return iri(distance_m, elevation_m, segment_m=segment_m, **options)
    return stretch_iri(distance_m, elevation_m, segment_m=segment_m, **options)


def iri_wheel_paths(
    distance_m, left_m, right_m, *, segment_m: float = 100.0, **options
) -> WheelPathsIRIReport:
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
    WheelPathsIRIReport
        Both paths' reports and the combined columns.
    """
    from .roughness import ride_category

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
    warnings = []
    for w in (*getattr(rep_l, "warnings", ()), *getattr(rep_r, "warnings", ())):
        if w not in warnings:
            warnings.append(w)
    return WheelPathsIRIReport(
        left=rep_l,
        right=rep_r,
        start_m=rep_l.start_m,
        end_m=rep_l.end_m,
        iri_left_m_km=rep_l.iri_m_km,
        iri_right_m_km=rep_r.iri_m_km,
        mri_m_km=mri,
        iso_class=iso8608_letter(gd),
        gd_n0_m3=gd,
        ride_category=ride_category(mri),
        overall_mri_m_km=0.5 * (rep_l.overall_iri_m_km + rep_r.overall_iri_m_km),
        segment_m=float(segment_m),
        warnings=tuple(warnings),
    )
