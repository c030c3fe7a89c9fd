"""The one rate rule: which road waves a record resolves, and what the IRI loses without the rest.

A record sampled at ``f_s`` is used up to ``USABLE_NYQUIST_FRACTION f_s``
(:data:`roadfrf.estimation.blocks.USABLE_NYQUIST_FRACTION`, where anti-alias
filters start); at the drive's top speed ``v`` it resolves waves down to

.. math::

    \\lambda_{min} = \\frac{|v|}{0.4 f_s},

and a band of waves ``(lambda_0, lambda_1)`` needs ``f_s >= |v| / (0.4
lambda_0)``. ``roadfrf import`` warns with it and ``roadfrf estimate``
narrows its band by it and refuses a record that resolves no wave shorter
than :data:`LONGEST_SHORTEST_WAVE_M`: both through
:func:`resolved_wave_m` and :func:`rate_needed_hz`.

The IRI a band leaves out (:func:`iri_band_bias`) is that of the golden car
(:func:`roadfrf.model.golden_quarter.slope_response`) on a road of ISO
8608's slope, ``G_d(n) ~ n^-2``:

.. math::

    b = \\sqrt{\\frac{\\int_{1/\\lambda_1}^{1/\\lambda_{min}} |H(n)|^2 n^{-2} dn}
               {\\int_{1/\\lambda_1}^{1/\\lambda_0} |H(n)|^2 n^{-2} dn}} - 1,

the expected relative change of a Gaussian profile's IRI (proportional to
the slope's standard deviation).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InputError
from ..model.golden_quarter import slope_response
from .blocks import USABLE_NYQUIST_FRACTION

__all__ = [
    "LONGEST_SHORTEST_WAVE_M",
    "resolved_wave_m",
    "rate_needed_hz",
    "iri_band_bias",
    "check_rate",
    "narrowing_warning",
    "with_narrowing",
]

#: Shortest wave a record must resolve for an estimate to be made (m): the
#: golden car of IRI responds most to waves of about 2.4 m and 15 m, so a
#: profile without waves shorter than this misses much of its IRI (about 28 %
#: on a road of ISO 8608's slope, :func:`iri_band_bias`).
LONGEST_SHORTEST_WAVE_M = 2.5
#: Points of the integrals of :func:`iri_band_bias`, spaced evenly in log n.
_BIAS_POINTS = 2000


def resolved_wave_m(fs_hz: float, top_speed_m_s: float) -> float:
    """Shortest road wave a record at ``fs_hz`` resolves at ``top_speed_m_s`` (m).

    Parameters
    ----------
    fs_hz : float
        Sampling rate (Hz).
    top_speed_m_s : float
        Fastest speed of the drive (m/s, either sign).

    Returns
    -------
    float
        ``|v| / (USABLE_NYQUIST_FRACTION f_s)``.
    """
    return abs(top_speed_m_s) / (USABLE_NYQUIST_FRACTION * fs_hz)


def rate_needed_hz(top_speed_m_s: float, shortest_wave_m: float) -> float:
    """Sampling rate that resolves waves down to ``shortest_wave_m`` at ``top_speed_m_s`` (Hz).

    Parameters
    ----------
    top_speed_m_s : float
        Fastest speed of the drive (m/s, either sign).
    shortest_wave_m : float
        Shortest wave wanted (m).

    Returns
    -------
    float
        ``|v| / (USABLE_NYQUIST_FRACTION lambda)``.
    """
    return abs(top_speed_m_s) / (USABLE_NYQUIST_FRACTION * shortest_wave_m)


def iri_band_bias(shortest_m: float, band_m: tuple[float, float], exponent: float = 2.0) -> float:
    """Expected relative change of the IRI when waves below ``shortest_m`` are left out.

    Parameters
    ----------
    shortest_m : float
        Shortest wave estimated (m).
    band_m : (float, float)
        The band of waves a full estimate covers (m).
    exponent : float
        ``w`` of the road's PSD ``G_d ~ n^-w``: ISO 8608's 2, or the drive's
        own fit.

    Returns
    -------
    float
        ``b`` of the module's equation, <= 0 (0 when nothing is left out).
    """
    if shortest_m <= band_m[0]:
        return 0.0
    n = np.geomspace(1.0 / band_m[1], 1.0 / band_m[0], _BIAS_POINTS)
    weight = np.abs(slope_response(n)) ** 2 * n**-exponent * n  # per unit of log n
    kept = n <= 1.0 / shortest_m
    whole = float(np.sum(weight))
    return float(np.sqrt(np.sum(weight[kept]) / whole) - 1.0) if whole > 0 else 0.0


def check_rate(
    fs_hz: float, top_speed_m_s: float, band_m: tuple[float, float], source: str | None = None
) -> None:
    """Refuse a record whose rate resolves no road waves shorter than 2.5 m at its speed.

    Parameters
    ----------
    fs_hz : float
        Sampling rate (Hz).
    top_speed_m_s : float
        Fastest speed (m/s).
    band_m : (float, float)
        Band of waves wanted (m).
    source : str, optional
        The file, named first in the message.

    Raises
    ------
    InputError
        Naming the rate needed.
    """
    shortest = max(band_m[0], resolved_wave_m(fs_hz, top_speed_m_s))
    if shortest > LONGEST_SHORTEST_WAVE_M:
        v = abs(top_speed_m_s)
        raise InputError(
            f"{'' if source is None else source + ': '}a sampling rate of {fs_hz:.3g} Hz "
            f"resolves road waves down to {shortest:.3g} m at {v:.3g} m/s; at least "
            f"{rate_needed_hz(v, LONGEST_SHORTEST_WAVE_M):.3g} Hz is required "
            f"({rate_needed_hz(v, band_m[0]):.3g} Hz for waves down to {band_m[0]:g} m).",
            parameter="accel",
        )


def narrowing_warning(
    fs_hz: float,
    top_speed_m_s: float,
    shortest_m: float,
    band_m: tuple[float, float],
    exponent: float | None = None,
) -> str | None:
    """The warning of a band narrowed by the rate, with the IRI's expected bias; ``None``.

    Parameters
    ----------
    fs_hz : float
        Sampling rate (Hz).
    top_speed_m_s : float
        Fastest speed (m/s).
    shortest_m : float
        Shortest wave resolved (m).
    band_m : (float, float)
        Band of waves wanted (m).
    exponent : float, optional
        The road PSD's exponent the drive showed; ISO 8608's 2 when omitted.

    Returns
    -------
    str or None
        One sentence, or ``None`` when the band is whole.
    """
    if shortest_m <= band_m[0] * (1 + 1e-9):
        return None
    v = abs(top_speed_m_s)
    bias = iri_band_bias(shortest_m, band_m, 2.0 if exponent is None else exponent)
    road = "ISO 8608's slope"
    if exponent is not None:
        road = f"this drive's slope (G_d ~ n^-{exponent:.2g})"
    return (
        f"at {v:.3g} m/s and {fs_hz:.3g} Hz the record resolves road waves down to "
        f"{shortest_m:.3g} m, not {band_m[0]:g} m ({rate_needed_hz(v, band_m[0]):.3g} Hz "
        f"would): the profile lacks the shorter waves and its IRI is low, by about "
        f"{-100 * bias:.0f} % on a road of {road}."
    )


def with_narrowing(
    diag,
    band_m: tuple[float, float],
    resolved_m: tuple[float, float] | None,
    fs_hz: float,
    top_speed_m_s: float,
):
    """The diagnostics with the band actually estimated, and a warning when it was narrowed.

    Parameters
    ----------
    diag : roadfrf.records.Diagnostics
        An estimate's diagnostics.
    band_m : (float, float)
        Band of waves wanted (m).
    resolved_m : (float, float) or None
        Band estimated (m); ``None`` leaves ``diag`` as it is.
    fs_hz : float
        Sampling rate (Hz).
    top_speed_m_s : float
        Fastest speed (m/s).

    Returns
    -------
    roadfrf.records.Diagnostics
        With ``band_m`` the band estimated and :func:`narrowing_warning`'s sentence.
    """
    if resolved_m is None:
        return diag
    warnings = list(diag.warnings)
    exponent = (diag.settings or {}).get("road_psd_exponent")
    said = narrowing_warning(fs_hz, top_speed_m_s, resolved_m[0], band_m, exponent)
    if said is not None:
        warnings.append(said)
    return dataclasses.replace(diag, band_m=resolved_m, warnings=tuple(warnings))
