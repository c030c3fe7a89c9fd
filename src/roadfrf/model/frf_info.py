"""What a calibration records beside an FRF's model: typed fields, in the .frf file's ``info``.

:class:`CalibrationInfo` names each record a calibration keeps (the speeds
of the passes, the hump, the fit's cost and modes, the half car's
parameters, the verdict, the passes found in a drive, ...), one field each,
``None`` when this calibration has none. Nested records (a verdict, the half
car's fit) stay the JSON objects the file holds. What a file holds beyond
these fields is kept in :attr:`CalibrationInfo.extra`, and the order of the
file's keys is kept too, so that a file read and written again is the same
text and a file written is read by earlier versions as before.

For one release a :class:`CalibrationInfo` is also a read-only mapping of
the former ``FRF.info`` dict (``frf.info["verdict"]``), with a deprecation
warning; its fields (``frf.info.verdict``) replace it.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, fields
from types import MappingProxyType

from ..errors import InputError

__all__ = ["CalibrationInfo"]


@dataclass(frozen=True, eq=False, init=False)
class CalibrationInfo(Mapping):
    """The records of an FRF's calibration, by name (module docstring).

    Parameters
    ----------
    **records
        The records by name, as a .frf file's ``info`` holds them; names that
        are not fields go to :attr:`extra`.

    Attributes
    ----------
    speeds_m_s : sequence of float or None
        Signed speeds of the passes the FRF was fitted from (m/s).
    n_fft : int or None
        FFT length of the passes' spectra.
    fs_hz : float or None
        Their sampling rate (Hz).
    hump : mapping or None
        The hump's shape as it describes itself.
    hump_height_m, hump_length_m, hump_ramp_m : float or None
        The hump's height, length and ramp (m).
    hump_under : sequence or None
        Which wheels each full-car pass met the hump with.
    track_m : float or None
        A full car's track width (m).
    cost : float or None
        The fit's least-squares cost.
    spring_only_tyres : bool or None
        Whether the modal fit held the tyres' damping at none.
    poles_hz, damping_ratio : sequence of float or None
        The modal fit's natural frequencies (Hz) and damping ratios.
    halfcar : mapping or None
        The half car's fit: its parameters, cost, delays, tyre test.
    full_car_per_unit_body_mass : mapping or None
        A full car's fitted parameters per unit body mass.
    replaced : mapping or None
        What a half car the modal fit replaced said.
    hump_height_from_data : mapping or None
        The hump's height the data say, and its standard deviation.
    verdict : mapping or None
        The calibration's verdict, as
        :meth:`roadfrf.calibration.verdict.Verdict.as_info` writes it.
    passes : sequence of mapping or None
        The passes found in a drive, used or left out and why.
    drive_ratios : mapping or None
        The steady driving the channels' ratios were taken over.
    reference : mapping or None
        A profiled road's alignment.
    from_drives : mapping or None
        A calibration from ordinary drives: what it used.
    sources : sequence of str or None
        The files a full car's passes came from.
    extra : mapping of str to object
        Records of no field (read-only), such as a newer version writes.
    """

    speeds_m_s: Sequence[float] | None
    n_fft: int | None
    fs_hz: float | None
    hump: Mapping | None
    hump_height_m: float | None
    hump_length_m: float | None
    hump_ramp_m: float | None
    hump_under: Sequence | None
    track_m: float | None
    cost: float | None
    spring_only_tyres: bool | None
    poles_hz: Sequence[float] | None
    damping_ratio: Sequence[float] | None
    halfcar: Mapping | None
    full_car_per_unit_body_mass: Mapping | None
    replaced: Mapping | None
    hump_height_from_data: Mapping | None
    verdict: Mapping | None
    passes: Sequence[Mapping] | None
    drive_ratios: Mapping | None
    reference: Mapping | None
    from_drives: Mapping | None
    sources: Sequence[str] | None
    extra: Mapping

    def __init__(self, **records) -> None:
        names = _field_names()
        for name in names:
            object.__setattr__(self, name, records.get(name))
        extra = {k: v for k, v in records.items() if k not in names}
        object.__setattr__(self, "extra", MappingProxyType(extra))
        object.__setattr__(self, "_order", tuple(records))

    @classmethod
    def of(cls, info) -> CalibrationInfo:
        """A :class:`CalibrationInfo` of a dict (a .frf file's ``info``), or itself.

        Parameters
        ----------
        info : CalibrationInfo, mapping or None
            The records.

        Returns
        -------
        CalibrationInfo
            Them, typed.
        """
        if isinstance(info, CalibrationInfo):
            return info
        if info is None:
            return cls()
        if not isinstance(info, Mapping) or not all(isinstance(k, str) for k in info):
            raise InputError("An FRF's info is a mapping of names to records.")
        return cls(**dict(info))

    def as_dict(self) -> dict:
        """The records as the .frf file's ``info`` holds them, in their order.

        Returns
        -------
        dict
            Name to record, every record given (``None`` ones too).
        """
        names = _field_names()
        return {k: getattr(self, k) if k in names else self.extra[k] for k in self._order}

    def replace(self, **records) -> CalibrationInfo:
        """These records with some set anew (a new name comes last, as in a dict).

        Parameters
        ----------
        **records
            The records to set.

        Returns
        -------
        CalibrationInfo
            A new record; this one is unchanged.
        """
        return CalibrationInfo(**{**self.as_dict(), **records})

    def __getitem__(self, name: str):
        if name not in self._order:
            raise KeyError(name)
        warnings.warn(
            f"frf.info[{name!r}] is deprecated; use frf.info.{name}"
            if name in _field_names()
            else f"frf.info[{name!r}] is deprecated; use frf.info.extra[{name!r}]",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.as_dict()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._order)

    def __len__(self) -> int:
        return len(self._order)

    def __contains__(self, name) -> bool:
        return name in self._order

    def __eq__(self, other) -> bool:
        if isinstance(other, CalibrationInfo):
            return self.as_dict() == other.as_dict()
        return isinstance(other, Mapping) and self.as_dict() == dict(other)

    __hash__ = None

    def __repr__(self) -> str:
        return f"CalibrationInfo({', '.join(f'{k}={v!r}' for k, v in self.as_dict().items())})"


def _field_names() -> frozenset[str]:
    """The records that are fields (all but ``extra``).

    Returns
    -------
    frozenset of str
        Their names.
    """
    return _NAMES


_NAMES = frozenset(f.name for f in fields(CalibrationInfo) if f.name != "extra")
