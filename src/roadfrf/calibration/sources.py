"""One calibration for every source: hump tests, the humps of a drive, or a profiled road.

:func:`calibrate` is :func:`roadfrf.calibrate`. By ``source`` it hands the
recordings to the calibration that fits them, each judged by the same
verdict (:mod:`roadfrf.calibration.verdict`) and each taking ``force``:

- ``"humps"``: hump tests, one file per pass at constant speed, of a half
  or a full car (:func:`roadfrf.calibration.dispatch.calibrate`);
- ``"drive"``: one ordinary drive over a hump of known shape, its passes
  found in it (:func:`roadfrf.calibration.drive_fit.calibrate_drive`);
- ``"reference"``: one drive over a road whose profile was measured
  (:func:`roadfrf.calibration.reference.calibrate_reference`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

from ..errors import InputError
from ..limits import check_option
from ..model.frf import FRF
from ..model.hump_shapes import hump_shape as _the_shape
from ..records import Recording
from . import dispatch

__all__ = ["SOURCES", "calibrate"]

Source = Literal["humps", "drive", "reference"]
#: What a calibration can be made from.
SOURCES: tuple[Source, ...] = ("humps", "drive", "reference")


def calibrate(
    recordings,
    *,
    wheelbase_m: float,
    hump_height_m: float | None = None,
    hump_length_m: float | None = None,
    method: dispatch.Method = "halfcar",
    sensors: Sequence[str] | None = None,
    hump_shape=None,
    force: bool = False,
    source: Source = "humps",
    reference_profile=None,
    speed_m_s: float | None = None,
) -> FRF:
    """Identify the car's FRF from hump tests, from the humps of a drive, or from a profiled road.

    Parameters
    ----------
    recordings : list of Recording, or Recording
        Hump tests (``source="humps"``); one drive otherwise.
    wheelbase_m : float
        Distance between the rear and front contacts (m), > 0.
    hump_height_m, hump_length_m : float, optional
        Height and length of a cosine hump (m); unused with ``hump_shape``
        and with a profiled road.
    method : {"halfcar", "modal", "shape", "direct"}
        The fit (:mod:`roadfrf.calibration.dispatch`).
    sensors : sequence of str, optional
        Channels to use; all by default.
    hump_shape : CosineHump, TrapezoidHump or MeasuredHump, optional
        The hump's shape (:mod:`roadfrf.model.hump_shapes`).
    force : bool, default False
        Return an FRF the verdict refuses instead of raising; the verdict is
        in its ``info.verdict`` either way.
    source : {"humps", "drive", "reference"}
        What the recordings are (module docstring).
    reference_profile : (array_like, array_like), optional
        With ``source="reference"``: the measured road's distance and
        elevation (m).
    speed_m_s : float, optional
        With a drive: one speed for the whole of it (m/s), instead of its
        ``speed`` column.

    Returns
    -------
    FRF
        The identified FRF with its verdict (:func:`roadfrf.calibration.dispatch.calibrate`;
        from a drive, ``info.passes`` lists the passes found; from a
        profiled road, ``info.reference`` the alignment).

    Raises
    ------
    InputError
        An unknown ``source``; options that do not belong to it; more than
        one drive; or as the calibration it hands the recordings to.

    Examples
    --------
    >>> import roadfrf
    >>> from roadfrf.model.roads import iso8608_road
    >>> car = roadfrf.HalfCar.paper()
    >>> road = iso8608_road("A", road_length_m=250.0, seed=11)
    >>> drive, truth = roadfrf.simulate_drive(car, road, road_length_m=240.0,
    ...                                       speed_m_s=10.0, seed=12)
    >>> frf = roadfrf.calibrate(drive, wheelbase_m=car.wheelbase_m, source="reference",
    ...                         reference_profile=(truth.distance_m, truth.elevation_m))
    >>> frf.info.verdict["accepted"]
    True
    """
    check_option("source", source, SOURCES)
    if source == "humps":
        for name, value in (("reference_profile", reference_profile), ("speed_m_s", speed_m_s)):
            if value is not None:
                raise InputError(
                    f"{name} is for a drive (source='drive' or 'reference'); hump tests carry "
                    "their speed and lie on the hump.",
                    parameter=name,
                )
        return dispatch.calibrate(
            recordings,
            wheelbase_m=wheelbase_m,
            hump_height_m=hump_height_m,
            hump_length_m=hump_length_m,
            method=method,
            sensors=sensors,
            hump_shape=hump_shape,
            force=force,
        )
    from .drive_fit import calibrate_drive  # imported here: most users calibrate on humps
    from .reference import calibrate_reference

    drives = [recordings] if isinstance(recordings, Recording) else list(recordings)
    if len(drives) != 1:
        raise InputError(
            f"source={source!r} takes one drive; {len(drives)} recordings were given.",
            parameter="recordings",
        )
    options = dict(
        wheelbase_m=wheelbase_m, method=method, sensors=sensors, speed_m_s=speed_m_s, force=force
    )
    if source == "drive":
        if reference_profile is not None:
            raise InputError(
                "reference_profile is for source='reference'; a drive's humps are of a known "
                "shape instead.",
                parameter="reference_profile",
            )
        shape = _the_shape(hump_shape, hump_height_m=hump_height_m, hump_length_m=hump_length_m)
        frf, _ = calibrate_drive(drives[0], hump_shape=shape, **options)
        return frf
    if reference_profile is None:
        raise InputError(
            "source='reference' needs reference_profile=(distance_m, elevation_m), the "
            "measured road the drive went over.",
            parameter="reference_profile",
        )
    distance_m, elevation_m = reference_profile
    return calibrate_reference(drives[0], distance_m, elevation_m, **options)
