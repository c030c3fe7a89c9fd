"""The least sampling rate an estimate needs at a record's speed."""

from __future__ import annotations

from ..errors import InputError
from .blocks import USABLE_NYQUIST_FRACTION, narrowed_band_m

__all__ = ["LONGEST_SHORTEST_WAVE_M", "check_rate"]

#: Shortest wave a record must resolve for an estimate to be made (m): the
#: golden car of IRI responds most to waves of about 2.4 m and 15 m, so a
#: profile without waves shorter than this misses much of its IRI.
LONGEST_SHORTEST_WAVE_M = 2.5


def check_rate(fs_hz: float, top_speed_m_s: float, band_m: tuple[float, float]) -> None:
    """Refuse a record whose rate resolves no road waves shorter than 2.5 m at its speed.

    The shortest wave resolved is ``|v|max / (USABLE_NYQUIST_FRACTION fs)``
    (:func:`roadfrf.estimation.blocks.narrowed_band_m`); above
    :data:`LONGEST_SHORTEST_WAVE_M` the record is refused.

    Parameters
    ----------
    fs_hz : float
        Sampling rate (Hz).
    top_speed_m_s : float
        The record's greatest speed (m/s).
    band_m : (float, float)
        Road's band of waves asked for (m).

    Raises
    ------
    InputError
        Naming the rate required.
    """
    shortest = narrowed_band_m(band_m, top_speed_m_s, USABLE_NYQUIST_FRACTION * fs_hz)[0]
    if shortest > LONGEST_SHORTEST_WAVE_M:
        lowest = top_speed_m_s / (USABLE_NYQUIST_FRACTION * LONGEST_SHORTEST_WAVE_M)
        full = top_speed_m_s / (USABLE_NYQUIST_FRACTION * band_m[0])
        raise InputError(
            f"a sampling rate of {fs_hz:.3g} Hz resolves road waves down to {shortest:.3g} m "
            f"at {top_speed_m_s:g} m/s; at least {lowest:.3g} Hz is required "
            f"({full:.3g} Hz for waves down to {band_m[0]:g} m).",
            parameter="accel",
        )
