"""The categories a report puts IRI values in: ride quality, and the ISO 8608 class of an IRI.

**Ride quality** is that of one scheme, FHWA's pavement condition measure
(23 CFR 490.313, also the HPMS ride-quality criteria): *good* below 95 in/mi
(1.499 m/km), *fair* from 95 to 170 in/mi (2.683 m/km) inclusive, *poor*
above 170 in/mi (1 in/mi = 0.0254 m / 1.609344 km = 0.015783 m/km).
:data:`RIDE_CATEGORIES` is the one table of names, bounds and colours: the
IRI report's ``ride`` column (:func:`ride_category`), the survey's map and
its PNG (:func:`ride_colour`, :func:`legend_entries`) and the IRI plot read
it, and nothing else defines a category.

**ISO 8608 class of an IRI.** A road whose displacement PSD is ISO 8608's
``Gd(n) = Gd(n0) (n / n0)^-2`` has a white slope spectrum, and the golden
car's rectified slope is then Gaussian with a standard deviation
proportional to ``sqrt(Gd(n0))``; with ``E|x| = sqrt(2 / pi) sigma``,

.. math::

    \\mathrm{IRI} = 1000 \\sqrt{2 / \\pi}\\,\\sigma, \\qquad
    \\sigma^2 = \\int_0^\\infty |H(n)|^2\\, G_d(n_0) (n / n_0)^{-2}\\, dn
    = \\left(\\frac{\\mathrm{IRI\\_PER\\_ROOT\\_GD}}{1000 \\sqrt{2/\\pi}}\\right)^2 G_d(n_0),

``H(n)`` the golden car's suspension velocity over the speed per unit
elevation at ``f = 80 km/h n``, times the 250 mm tyre base's moving
average ``sinc(0.25 n)``: ``IRI = c sqrt(Gd(n0))`` with ``c`` =
:func:`iri_per_root_gd` = 543.1 m/km per m^(3/2), so a class-mean road has
an IRI of 2.17 m/km in class A, 4.35 in B, 8.69 in C, 17.4 in D, doubling
with each class, and the class bounds (geometric midpoints, factors of 2
in ``Gd(n0)``) are IRI factors of sqrt(2) from these. This is the random
vibration relation between ISO 8608's ``Gd(n0)`` and the IRI used in the
literature (e.g. "Exploring the relationship between the International
Roughness Index (IRI) and the ISO 8608 roughness coefficient (Gd(n0))",
Int. J. Pavement Eng. (2024), doi 10.1080/10298436.2024.2359530, which
derives it in closed form from random vibration theory; P. Mucka,
"Simulated road profiles according to ISO 8608 in vibration analysis",
J. Test. Eval. 46 (2018) 405-418). :func:`iso8608_class_of_iri` classes a
segment by its IRI, so that its class never contradicts its IRI, whatever
the estimate does to the profile's spectrum.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..errors import InputError

__all__ = [
    "NO_DATA",
    "NO_DATA_COLOUR",
    "RIDE_CATEGORIES",
    "RIDE_SCHEME",
    "gd_n0_of_iri",
    "iri_per_root_gd",
    "iso8608_class_of_iri",
    "legend_entries",
    "ride_category",
    "ride_colour",
]

#: The scheme the ride categories are FHWA's.
RIDE_SCHEME = "FHWA (23 CFR 490.313): good below 95 in/mi, fair to 170 in/mi, poor above"
_M_KM_PER_IN_MI = 0.0254 / 1.609344
#: Ride categories in order: name, upper bound (m/km; the last open) and the colour of
#: maps and plots. "good" is below its bound, "fair" up to and including its bound.
RIDE_CATEGORIES = (
    ("good", 95.0 * _M_KM_PER_IN_MI, "#1a9850"),  # 1.4994 m/km
    ("fair", 170.0 * _M_KM_PER_IN_MI, "#fee08b"),  # 2.6831 m/km
    ("poor", np.inf, "#d73027"),
)
#: Ride category of a segment without profile (a gap).
NO_DATA = "no data"
#: Colour of a segment without data.
NO_DATA_COLOUR = "#888888"


def _iri_values(iri_m_km) -> np.ndarray:
    """IRI values as a flat float array, refusing what is not an IRI."""
    if isinstance(iri_m_km, (str, bytes)) or iri_m_km is None:
        raise InputError(
            f"iri_m_km is {iri_m_km!r:.40}; IRI values (m/km) are required.", parameter="iri_m_km"
        )
    try:
        v = np.atleast_1d(np.asarray(iri_m_km, dtype=float)).ravel()
    except (TypeError, ValueError):
        raise InputError(
            "iri_m_km holds values that are not numbers; IRI values (m/km) are required.",
            parameter="iri_m_km",
        ) from None
    bad = np.isinf(v) | (v < 0)
    if bad.any():
        raise InputError(
            f"iri_m_km holds {v[bad][0]}; IRI values >= 0 m/km (NaN where there is no data) "
            "are required.",
            parameter="iri_m_km",
        )
    return v


def _category_index(v: np.ndarray) -> np.ndarray:
    """Index into :data:`RIDE_CATEGORIES` of each finite value (-1 for NaN)."""
    good, fair = RIDE_CATEGORIES[0][1], RIDE_CATEGORIES[1][1]
    index = np.where(v < good, 0, np.where(v <= fair, 1, 2))
    return np.where(np.isnan(v), -1, index)


def ride_category(iri_m_km) -> tuple[str, ...]:
    """Ride quality of IRI values by :data:`RIDE_CATEGORIES`: ``"good"``, ``"fair"``, ``"poor"``.

    Good below 95 in/mi (1.499 m/km), fair from 95 to 170 in/mi (2.683
    m/km) inclusive, poor above 170 in/mi (FHWA, 23 CFR 490.313).

    Parameters
    ----------
    iri_m_km : array_like
        IRI (m/km).

    Returns
    -------
    categories : tuple of str
        One per value (flattened); ``"no data"`` for a NaN (a segment
        without profile).
    """
    index = _category_index(_iri_values(iri_m_km))
    names = np.array([name for name, _, _ in RIDE_CATEGORIES] + [NO_DATA])
    return tuple(str(s) for s in names[index])


def ride_colour(iri_m_km: float) -> str:
    """The colour of an IRI's ride category (:data:`RIDE_CATEGORIES`), for maps and plots.

    Parameters
    ----------
    iri_m_km : float
        IRI (m/km); NaN for none.

    Returns
    -------
    str
        A CSS colour; :data:`NO_DATA_COLOUR` for NaN.
    """
    v = float(iri_m_km)
    if not np.isfinite(v):
        return NO_DATA_COLOUR
    return RIDE_CATEGORIES[int(_category_index(np.array([max(v, 0.0)]))[0])][2]


def legend_entries() -> list[tuple[str, str, str]]:
    """The legend of every map and plot: each category's name, colour and IRI span.

    Returns
    -------
    list of (str, str, str)
        ``(name, colour, span)``, the span in m/km as ``"below 1.50"``,
        ``"1.50 to 2.68"``, ``"above 2.68"``; then ``("no data", colour, "")``.
    """
    out, lower = [], None
    for name, upper, colour in RIDE_CATEGORIES:
        if lower is None:
            span = f"below {upper:.2f}"
        elif np.isfinite(upper):
            span = f"{lower:.2f} to {upper:.2f}"
        else:
            span = f"above {lower:.2f}"
        out.append((name, colour, span))
        lower = upper
    out.append((NO_DATA, NO_DATA_COLOUR, ""))
    return out


@lru_cache(maxsize=1)
def iri_per_root_gd() -> float:
    """``c`` of ``IRI = c sqrt(Gd(n0))`` (m/km per m^(3/2)) for an ISO 8608 road (w = 2).

    ``c = 1000 sqrt(2 / pi) sqrt(integral |H(n)|^2 (n / n0)^-2 dn)`` over
    ``10^-3`` to ``10^2`` cycles/m (outside, the integrand is below 1e-9 of
    its total), ``H`` the golden car's suspension velocity over the speed
    per unit elevation times ``sinc(0.25 n)`` (module docstring).

    Returns
    -------
    float
        543.1 m/km per m^(3/2).
    """
    from ..model.roads import REFERENCE_CYCLES_M
    from .golden_car import IRI_SPEED_M_S, TYRE_BASE_M, golden_car_state_space

    a, b = golden_car_state_space()
    n = np.geomspace(1e-3, 1e2, 20001)
    omega = 2 * np.pi * IRI_SPEED_M_S * n
    state = np.linalg.solve(
        1j * omega[:, None, None] * np.eye(4) - a, np.broadcast_to(b, (n.size, 4))[..., None]
    )
    h = (state[:, 1, 0] - state[:, 3, 0]) / IRI_SPEED_M_S * np.sinc(n * TYRE_BASE_M)
    integrand = np.abs(h) ** 2 * (n / REFERENCE_CYCLES_M) ** -2.0
    return float(1000.0 * np.sqrt(2.0 / np.pi) * np.sqrt(np.trapezoid(integrand, n)))


def gd_n0_of_iri(iri_m_km) -> np.ndarray:
    """``Gd(n0)`` (m^3) of the ISO 8608 road with a given IRI: ``(IRI / c)^2``.

    Parameters
    ----------
    iri_m_km : array_like
        IRI (m/km), NaN where none.

    Returns
    -------
    ndarray
        ``(IRI / iri_per_root_gd())^2`` (m^3), NaN where the IRI is.
    """
    return (_iri_values(iri_m_km) / iri_per_root_gd()) ** 2


def iso8608_class_of_iri(iri_m_km) -> tuple[str, ...]:
    """ISO 8608 class of IRI values: that of the class mean nearest ``Gd(n0) = (IRI / c)^2``.

    Class A for IRI below 3.07 m/km, B to 6.15, C to 12.3, D to 24.6, E to
    49.2, ... (the class means' IRIs times ``sqrt(2)``; module docstring).

    Parameters
    ----------
    iri_m_km : array_like
        IRI (m/km), NaN where none.

    Returns
    -------
    tuple of str
        ``"A"`` .. ``"H"``, ``""`` for NaN or 0.
    """
    from ..model.roads import ISO8608_GD_N0_M3

    gd = gd_n0_of_iri(iri_m_km)
    letters = np.array([*ISO8608_GD_N0_M3, ""])
    log_means = np.log(np.fromiter(ISO8608_GD_N0_M3.values(), dtype=float))
    have = np.isfinite(gd) & (gd > 0)
    log_gd = np.log(np.where(have, gd, 1.0))
    nearest = np.argmin(np.abs(log_gd[:, None] - log_means[None, :]), axis=1)
    return tuple(str(c) for c in letters[np.where(have, nearest, -1)])
