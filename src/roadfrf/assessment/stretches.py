"""The IRI of a profile with stops: each moving stretch rated on its own.

A drive with stops is estimated stretch by stretch
(:mod:`roadfrf.estimation.stretches`) and joined into one profile with NaN
between its stretches; its IRI gives each stretch its own quarter car and
its own segments, so no segment straddles a stop.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..estimation.stretches import finite_runs
from .golden_car import MIN_LENGTH_M
from .roughness import ISO_BAND_CYCLES_M, IRIReport, iri, ride_category

__all__ = ["stretch_iri"]


def stretch_iri(
    distance_m,
    elevation_m,
    *,
    segment_m: float = 100.0,
    last_segment: str = "merge",
    iso_classes: bool = True,
    iso_band_cycles_m: tuple[float, float] = ISO_BAND_CYCLES_M,
    smooth_250mm: bool = True,
    iso_class_from: str = "iri",
):
    """IRI per segment within each stretch of a profile with NaN between stretches.

    Each finite stretch gets its own quarter car and its own segments from
    its own start (:func:`roadfrf.iri`), so no segment straddles a stop;
    between two stretches the report has one row without IRI (NaN, ride
    ``"no data"``), as :func:`roadfrf.iri` marks a gap. Stretches shorter
    than the IRI's 5 m join the rows without data.

    Parameters
    ----------
    distance_m : array_like, shape (n,)
        Continuous distance (m).
    elevation_m : array_like, shape (n,)
        Elevation (m), NaN where there is no estimate.
    segment_m : float
        Nominal segment length (m).
    last_segment : {"merge", "keep", "drop"}
        The rule for each stretch's last partial segment, as in
        :func:`roadfrf.iri`.
    iso_classes : bool
        Fit each segment's ISO 8608 class, as :func:`roadfrf.iri`.
    iso_band_cycles_m : (float, float)
        Band (cycles/m) the class is fitted over, as in
        :func:`roadfrf.assessment.roughness.iri`.
    smooth_250mm : bool
        The 250 mm moving average of ASTM E1926 before the quarter car, as
        in :func:`roadfrf.assessment.roughness.iri`.
    iso_class_from : {"iri", "psd"}
        What each segment's ISO 8608 class is from, as in
        :func:`roadfrf.assessment.roughness.iri`.

    Returns
    -------
    roadfrf.assessment.roughness.IRIReport
        The stretches' segments in order with the rows between them;
        ``overall_iri_m_km`` is the mean over the segments with data,
        weighted by their lengths.
    """

    d = np.asarray(distance_m, dtype=float)
    z = np.asarray(elevation_m, dtype=float)
    runs = [sl for sl in finite_runs(z) if abs(d[sl][-1] - d[sl][0]) >= MIN_LENGTH_M]
    if not runs:
        raise InputError(
            f"no stretch of the profile spans the {MIN_LENGTH_M:g} m the IRI needs.",
            parameter="elevation_m",
        )
    options = dict(
        segment_m=segment_m,
        last_segment=last_segment,
        iso_classes=iso_classes,
        iso_band_cycles_m=iso_band_cycles_m,
        smooth_250mm=smooth_250mm,
        iso_class_from=iso_class_from,
    )
    if len(runs) == 1 and runs[0] == slice(0, z.size):
        return iri(d, z, **options)
    rows, reports, warnings = [], [], []  # rows: (start_m, end_m, iri_m_km, class, gd_n0_m3)

    def _no_data(a: float, b: float) -> None:
        rows.append(([a], [b], [np.nan], [""], [np.nan]))

    position = d[0]
    for sl in runs:
        report = iri(d[sl], z[sl], **options)
        first, last = float(min(d[sl][0], d[sl][-1])), float(max(d[sl][0], d[sl][-1]))
        if first > position:
            _no_data(position, first)
        rows.append(
            (report.start_m, report.end_m, report.iri_m_km, report.iso_class, report.gd_n0_m3)
        )
        warnings.extend(w for w in getattr(report, "warnings", ()) if w not in warnings)
        reports.append(report)
        position = last
    if d[-1] > position:
        _no_data(position, float(d[-1]))
    starts, ends, values, classes, gd = (list(column) for column in zip(*rows, strict=True))
    iri_m_km = np.concatenate(values)
    starts, ends = np.concatenate(starts), np.concatenate(ends)
    ok = np.isfinite(iri_m_km)
    lengths = (ends - starts)[ok]
    fields = {}
    if "warnings" in IRIReport.__dataclass_fields__:
        empty = int((~ok).sum())
        warnings.append(
            f"the car stopped or crawled between {len(runs)} stretches: {empty} row"
            f"{'s' if empty != 1 else ''} of {iri_m_km.size} without IRI."
        )
        fields["warnings"] = tuple(warnings)
    return IRIReport(
        start_m=starts,
        end_m=ends,
        iri_m_km=iri_m_km,
        iso_class=tuple(c for group in classes for c in group),
        gd_n0_m3=np.concatenate(gd),
        ride_category=ride_category(iri_m_km),
        overall_iri_m_km=float(np.sum(iri_m_km[ok] * lengths) / np.sum(lengths)),
        segment_m=float(segment_m),
        spacing_m=float(max(r.spacing_m for r in reports)),
        resampled=any(r.resampled for r in reports),
        iso_class_from=reports[0].iso_class_from,
        **fields,
    )
