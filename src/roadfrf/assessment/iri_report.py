"""The IRI report: segments of one wheel path or two, their IRI, class and ride quality.

What :func:`roadfrf.iri` (:func:`roadfrf.assessment.roughness.iri`) and
:func:`roadfrf.report` return, for one path or a full car's two
(:func:`roadfrf.assessment.iri_paths.iri_wheel_paths`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["IRIReport"]


def _floats(values) -> list[float]:
    """A column of a table: Python floats."""
    return [float(x) for x in values]


@dataclass(frozen=True, eq=False)
class IRIReport:
    """IRI per segment of a profile, with its ISO 8608 class and ride quality.

    What :func:`iri` returns; read-only. ``plot()`` draws it (matplotlib),
    ``to_pandas()`` gives it as a table with the columns of the IRI CSV.

    Attributes
    ----------
    start_m, end_m : ndarray, shape (n_segment,)
        Nominal segment boundaries (m): ``x0 + i * segment_m`` from the first
        sample ``x0``, the last segment ending at the profile's end (or a
        whole segment after its start, when the remainder is dropped). The
        profile steps averaged in a segment are those whose midpoints fall
        inside it; with the tyre-footprint moving average of ``k`` samples
        (spacing below 1/6 m) the first and last segment thus average
        ``(k - 1) dx / 2`` less profile than their nominal extent.
    iri_m_km : ndarray, shape (n_segment,)
        IRI of each segment (m/km).
    iso_class : tuple of str
        ISO 8608 class letter ``"A"`` .. ``"H"`` of each segment, from its
        IRI or its profile's PSD as ``iso_class_from`` says; ``""`` where
        the segment has no IRI or is too short for its PSD.
    gd_n0_m3 : ndarray, shape (n_segment,)
        Displacement PSD at ``n0 = 0.1 cycle/m``, Gd(n0) (m^3), of the same
        basis: that of the ISO 8608 road with the segment's IRI, or fitted
        to its PSD; NaN where no class was given.
    ride_category : tuple of str
        Ride quality of each segment, FHWA's categories
        (:func:`roadfrf.assessment.categories.ride_category`).
    overall_iri_m_km : float
        IRI of the whole profile (m/km), the mean rectified slope over every
        step weighted by the step's length: the mean of the segment values
        weighted by the profile length each averages (``length_m`` but for
        the smoothing's half-base at the two ends), a dropped remainder
        included.
    segment_m : float
        Nominal segment length asked for (m).
    spacing_m : float
        Median step of the profile (m); the quarter car ran over every
        actual step.
    resampled : bool
        Always False: an irregular profile is integrated exactly through its
        own steps, never resampled (kept for readers of earlier reports).
    warnings : tuple of str
        One sentence for everything the user should know of the report
        (gaps in the profile, segments without data).
    iri_low_m_km, iri_high_m_km : ndarray, shape (n_segment,), or None
        A central interval of each segment's IRI (m/km) from profiles drawn
        from the estimate's posterior (:mod:`roadfrf.estimation.posterior`), or None.
    interval_level : float or None
        The probability that interval holds (0.9 for 90 %).
    positions : dict of str to ndarray, or None
        ``start_lat``, ``start_lon``, ``end_lat``, ``end_lon`` of each
        segment (degrees), when the profile has positions
        (:func:`roadfrf.report`).
    paths : tuple of str
        The wheel paths rated: ``()`` for one track; ``("left", "right")``
        for a full car's profile, whose ``iri_m_km`` is then the MRI
        ``(IRI_left + IRI_right) / 2`` per segment (ASTM E1926),
        ``overall_iri_m_km`` the overall MRI, ``iso_class`` and ``gd_n0_m3``
        those of the mean of the paths' ``Gd(n0)``, ``ride_category`` that
        of the MRI and ``iri_low_m_km``, ``iri_high_m_km`` the MRI's
        interval (:func:`roadfrf.assessment.iri_paths.iri_wheel_paths`).
    path_reports : tuple of IRIReport
        Each path's own report, on the same segments, in the order of
        ``paths`` (:attr:`left`, :attr:`right`).
    iso_class_from : str
        What ``iso_class`` and ``gd_n0_m3`` are from: ``"iri"`` (the ISO
        8608 road with the segment's IRI,
        :func:`roadfrf.assessment.categories.iso8608_class_of_iri`),
        ``"psd"`` (fitted to the profile's PSD), ``""`` without classes.

    Segments over a gap of the profile (a step longer than
    :data:`roadfrf.assessment.profile_checks.MAX_GAP_M`) have ``iri_m_km``
    and ``gd_n0_m3`` NaN, no class and the ride category
    :data:`roadfrf.assessment.roughness.NO_DATA`.
    """

    start_m: np.ndarray
    end_m: np.ndarray
    iri_m_km: np.ndarray
    iso_class: tuple[str, ...]
    gd_n0_m3: np.ndarray
    ride_category: tuple[str, ...]
    overall_iri_m_km: float
    segment_m: float
    spacing_m: float
    resampled: bool
    warnings: tuple[str, ...] = ()
    iri_low_m_km: np.ndarray | None = None
    iri_high_m_km: np.ndarray | None = None
    interval_level: float | None = None
    positions: dict | None = None
    paths: tuple[str, ...] = ()
    path_reports: tuple = ()
    iso_class_from: str = ""

    @property
    def length_m(self) -> np.ndarray:
        """Length of each segment, ``end_m - start_m`` (m)."""
        return self.end_m - self.start_m

    @property
    def left(self) -> IRIReport | None:
        """The left wheel path's report; ``None`` for one track."""
        return self._path("left")

    @property
    def right(self) -> IRIReport | None:
        """The right wheel path's report; ``None`` for one track."""
        return self._path("right")

    @property
    def iri_left_m_km(self) -> np.ndarray | None:
        """IRI per segment (m/km) of the left wheel path; ``None`` for one track."""
        return None if self.left is None else self.left.iri_m_km

    @property
    def iri_right_m_km(self) -> np.ndarray | None:
        """IRI per segment (m/km) of the right wheel path; ``None`` for one track."""
        return None if self.right is None else self.right.iri_m_km

    @property
    def mri_m_km(self) -> np.ndarray | None:
        """MRI per segment (m/km) of two wheel paths; ``None`` for one track."""
        return self.iri_m_km if self.paths else None

    @property
    def overall_mri_m_km(self) -> float | None:
        """The overall MRI (m/km) of two wheel paths; ``None`` for one track."""
        return self.overall_iri_m_km if self.paths else None

    def _path(self, name: str) -> IRIReport | None:
        """The report of the path named ``name``; ``None`` when there is no such path."""
        return dict(zip(self.paths, self.path_reports, strict=True)).get(name)

    def columns(self) -> dict[str, list]:
        """The columns of the IRI CSV, in order (method.md section 9).

        Returns
        -------
        dict of str to list
            ``start``, ``end`` (m), ``iri`` (m/km), with an interval
            ``iri_low`` and ``iri_high`` (m/km), then ``iso8608_class``,
            ``gd_n0`` (m^3) and ``ride``. Two wheel paths have
            ``iri_left``, ``iri_right`` and ``mri`` instead of ``iri``, and
            with intervals ``iri_left_low``, ``iri_left_high``,
            ``iri_right_low``, ``iri_right_high``, ``mri_low``,
            ``mri_high``. With classes, ``iso8608_from`` after
            ``iso8608_class``: ``iri`` or ``psd``, what the class is from.
        """
        cols = {"start": _floats(self.start_m), "end": _floats(self.end_m)}
        names = [*(f"iri_{p}" for p in self.paths), "mri" if self.paths else "iri"]
        reports = [*self.path_reports, self]
        for name, rep in zip(names, reports, strict=True):
            cols[name] = _floats(rep.iri_m_km)
        if self.iri_low_m_km is not None:
            for name, rep in zip(names, reports, strict=True):
                cols[f"{name}_low"] = _floats(rep.iri_low_m_km)
                cols[f"{name}_high"] = _floats(rep.iri_high_m_km)
        cols["iso8608_class"] = list(self.iso_class)
        if self.iso_class_from:
            cols["iso8608_from"] = [self.iso_class_from if c else "" for c in self.iso_class]
        cols["gd_n0"] = _floats(self.gd_n0_m3)
        cols["ride"] = list(self.ride_category)
        return cols

    def __len__(self) -> int:
        """Number of segments."""
        return self.iri_m_km.size

    def rows(self) -> list[dict]:
        """One dict per segment, keyed like the attributes.

        Returns
        -------
        list of dict
            ``start_m``, ``end_m``, ``iri_m_km``, ``iso_class``, ``gd_n0_m3``
            and ``ride_category`` of each segment.
        """
        return [
            {
                "start_m": float(self.start_m[i]),
                "end_m": float(self.end_m[i]),
                "iri_m_km": float(self.iri_m_km[i]),
                "iso_class": self.iso_class[i],
                "gd_n0_m3": float(self.gd_n0_m3[i]),
                "ride_category": self.ride_category[i],
            }
            for i in range(len(self))
        ]

    def plot(self, ax=None):
        """Draw each segment's IRI (m/km) over its extent, and the overall IRI.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw in; a new figure's when omitted.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn in.
        """
        from ..plot import plot_iri  # matplotlib only when a plot is asked for

        return plot_iri(self, ax=ax)

    def to_pandas(self):
        """The report as a :class:`pandas.DataFrame`, one row per segment.

        pandas is optional (the ``field`` extra); it is imported here, when
        asked for.

        Returns
        -------
        pandas.DataFrame
            The columns of the IRI CSV (:meth:`columns`); ``DataFrame.attrs``
            holds ``overall_iri_m_km``, ``segment_m``, ``spacing_m``,
            ``resampled`` and ``warnings`` (and ``overall_mri_m_km`` for two
            wheel paths).
        """
        import pandas as pd  # an optional dependency, imported when asked for

        frame = pd.DataFrame(self.columns())
        frame.attrs.update(
            overall_iri_m_km=self.overall_iri_m_km,
            segment_m=self.segment_m,
            spacing_m=self.spacing_m,
            resampled=self.resampled,
            warnings=list(self.warnings),
        )
        if self.paths:
            frame.attrs["overall_mri_m_km"] = self.overall_mri_m_km
        return frame
