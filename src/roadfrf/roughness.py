"""International Roughness Index (IRI) of a longitudinal road profile.

The IRI (ASTM E1926; Sayers 1995) is the average rectified slope of the
suspension of the *golden quarter car* driven over the profile at 80 km/h.
Per unit sprung mass the golden car is

.. math::

    \\ddot z_s = -k_2 (z_s - z_u) - c (\\dot z_s - \\dot z_u), \\qquad
    \\mu \\ddot z_u = k_2 (z_s - z_u) + c (\\dot z_s - \\dot z_u) - k_1 (z_u - y),

with ``k1 = 653 s^-2`` (tyre), ``k2 = 63.3 s^-2`` (suspension),
``c = 6.0 s^-1`` (damper) and ``mu = 0.15`` (unsprung / sprung mass). Written
as ``x' = A x + B y`` with ``x = [z_s, z_s', z_u, z_u']`` and differentiated
once, the state ``Z = x' / v`` (slopes of the masses and their rates) is
driven by the profile slope ``y' / v = dy/dx``. Between two samples the
profile is taken as linear (first-order hold on the elevation), so its slope is
constant and the exact step over ``dt = dx / v`` is

.. math::

    Z_{i+1} = S\\,Z_i + P\\,\\frac{y_{i+1} - y_i}{dx}, \\qquad
    S = e^{A\\,dt}, \\qquad P = \\int_0^{dt} e^{A\\tau}\\,d\\tau\\;B
      = A^{-1} (S - I) B,

Sayers' ``ST`` and ``PR`` matrices, here computed with the matrix exponential
for any spacing. The rectified slope of sample ``i`` is
``|Z_1 - Z_3|`` (m/m) and the IRI over an interval is its mean times 1000
(m/km, equal to mm/m).

Before the quarter car, the profile is smoothed with a moving average of
250 mm (the tyre footprint; ``0.25 / dx`` samples, so none from about 0.17 m
spacing up, as in Sayers' program), and the car starts with both masses on
the profile, moving with the slope of its first 11 m, ``Z0 = [s0, 0, s0, 0]``
with ``s0 = (y(11 m) - y(0)) / 11 m``, as the standard prescribes. The
recursion is linear, so it runs as four first-order ``lfilter`` passes in the
eigenbasis of ``S`` rather than a Python loop over samples.

:func:`iri` reports per segment the IRI, the ISO 8608 class of the profile
(from :mod:`roadfrf.roads`) and the FHWA ride category; :func:`iri_overall`
and :func:`rectified_slope` are the plain numbers.

References
----------
M. W. Sayers, "On the calculation of International Roughness Index from
longitudinal road profile", Transportation Research Record 1501 (1995) 1-12.

M. W. Sayers, T. D. Gillespie, W. D. O. Paterson, "Guidelines for conducting
and calibrating road roughness measurements", World Bank Technical Paper 46
(1986): the golden car and the ``ST`` / ``PR`` tables for 0.25 m and 0.05 m.

ASTM E1926, "Standard practice for computing International Roughness Index of
roads from longitudinal profile measurements".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.signal

from .errors import InputError
from .limits import float_array, real

__all__ = [
    "GOLDEN_CAR_K1_PER_S2",
    "GOLDEN_CAR_K2_PER_S2",
    "GOLDEN_CAR_C_PER_S",
    "GOLDEN_CAR_MU",
    "IRI_SPEED_M_S",
    "TYRE_BASE_M",
    "INIT_LENGTH_M",
    "MAX_GAP_M",
    "MAX_SPACING_M",
    "MAX_RMS_SLOPE",
    "NO_DATA",
    "golden_car_state_space",
    "transition_matrices",
    "rectified_slope",
    "iri_overall",
    "iri",
    "IRIReport",
    "ride_category",
]

#: Golden car tyre stiffness over sprung mass, k1 (s^-2).
GOLDEN_CAR_K1_PER_S2 = 653.0
#: Golden car suspension stiffness over sprung mass, k2 (s^-2).
GOLDEN_CAR_K2_PER_S2 = 63.3
#: Golden car suspension damping over sprung mass, c (s^-1).
GOLDEN_CAR_C_PER_S = 6.0
#: Golden car unsprung over sprung mass, mu (-).
GOLDEN_CAR_MU = 0.15
#: Simulated speed, 80 km/h (m/s).
IRI_SPEED_M_S = 80.0 / 3.6
#: Base length of the moving average standing for the tyre footprint (m).
TYRE_BASE_M = 0.25
#: Length of profile whose slope initialises the quarter car (m).
INIT_LENGTH_M = 11.0

#: Longest step between two profile samples that is bridged by linear
#: interpolation (m); a longer one is a gap: the report is split there, the
#: stretch marked "no data", and the quarter car starts afresh after it.
MAX_GAP_M = 2.0
#: Largest median sample spacing an IRI is computed from (m). Up to 1 m the
#: IRI of a measured profile stays within about 10 % of its value at 0.25 m;
#: coarser sampling misses the waves the golden car responds to.
MAX_SPACING_M = 1.0
#: Largest RMS slope of a road profile (m/m, 45 degrees). Elevations written
#: in millimetres give a thousand times a road's slope.
MAX_RMS_SLOPE = 1.0

# A distance step within this fraction of the mean step counts as uniform.
_UNIFORM_RTOL = 1e-4

# FHWA ride-quality bands, 23 CFR 490.313 (and HPMS): IRI < 95 in/mi good,
# 95 to 170 in/mi fair, > 170 in/mi poor. 1 in/mi = 0.0254 m / 1.609344 km.
_M_KM_PER_IN_MI = 0.0254 / 1.609344
_FHWA_GOOD_BELOW_M_KM = 95.0 * _M_KM_PER_IN_MI  # 1.4994 m/km
_FHWA_POOR_ABOVE_M_KM = 170.0 * _M_KM_PER_IN_MI  # 2.6831 m/km
#: Ride category of a segment without profile (a gap).
NO_DATA = "no data"


def golden_car_state_space() -> tuple[np.ndarray, np.ndarray]:
    """Continuous state-space matrices of the golden quarter car.

    ``x' = A x + B y`` with ``x = [z_s, z_s', z_u, z_u']`` (m, m/s) and the
    profile elevation ``y`` (m) under the tyre; the equations are those in the
    module docstring (per unit sprung mass).

    Returns
    -------
    A : ndarray, shape (4, 4)
        System matrix (s^-1, s^-2).
    B : ndarray, shape (4,)
        Input vector (s^-2): only the unsprung acceleration, ``k1 / mu``.
    """
    k1, k2 = GOLDEN_CAR_K1_PER_S2, GOLDEN_CAR_K2_PER_S2
    c, mu = GOLDEN_CAR_C_PER_S, GOLDEN_CAR_MU
    A = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-k2, -c, k2, c],
            [0.0, 0.0, 0.0, 1.0],
            [k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu],
        ]
    )
    B = np.array([0.0, 0.0, 0.0, k1 / mu])
    return A, B


def _check_spacing(spacing_m) -> float:
    dx = real(spacing_m, "spacing_m", what="a finite sample spacing > 0 m")
    if not dx > 0:
        raise InputError(
            f"spacing_m = {spacing_m!r}; a finite sample spacing > 0 m is required.",
            parameter="spacing_m",
        )
    return dx


def transition_matrices(spacing_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Sayers' ``ST`` and ``PR`` for one profile step of ``spacing_m``.

    With ``dt = spacing_m / v`` (``v = 80 km/h``), the augmented exponential

    .. math::

        \\exp\\left(\\begin{bmatrix} A & B \\\\ 0 & 0 \\end{bmatrix} dt\\right)
        = \\begin{bmatrix} S & P \\\\ 0 & 1 \\end{bmatrix}

    gives ``S = e^{A dt}`` and ``P = A^-1 (S - I) B`` (exact for a profile
    linear between samples, i.e. a slope constant over the step) without
    inverting ``A``. At 0.25 m these are the published matrices of Sayers.

    Parameters
    ----------
    spacing_m : float
        Sample spacing (m), > 0.

    Returns
    -------
    ST : ndarray, shape (4, 4)
        State transition (dimensionless and s^-1, s).
    PR : ndarray, shape (4,)
        Response to the profile slope over the step.
    """
    dx = _check_spacing(spacing_m)
    A, B = golden_car_state_space()
    M = np.zeros((5, 5))
    M[:4, :4] = A
    M[:4, 4] = B
    E = scipy.linalg.expm(M * (dx / IRI_SPEED_M_S))
    return E[:4, :4].copy(), E[:4, 4].copy()


def _smoothing_count(spacing_m: float) -> int:
    """Samples in the 250 mm moving average: ``0.25 / dx`` to the nearest integer.

    As ``NINT(0.25 / DX)`` in Sayers' program, at least 1 (no smoothing, the
    case for every spacing above 0.167 m). Halves round down, which is what
    double-precision ``NINT`` does at 0.1 m (0.25 / 0.1 falls just below 2.5)
    and keeps the base at or under 0.25 m there: 0.05 m -> 5, 0.1 m -> 2.
    """
    return max(1, int(np.ceil(TYRE_BASE_M / spacing_m - 0.5 - 1e-9)))


def _as_profile(name: str, values) -> np.ndarray:
    return float_array(values, name)


def _init_index(n_smoothed: int, spacing_m: float) -> int:
    """Index of the smoothed sample nearest 11 m from the start (clipped to the end)."""
    return int(min(np.floor(INIT_LENGTH_M / spacing_m + 0.5), n_smoothed - 1))


def _modal_response(ST: np.ndarray, PR: np.ndarray, z0: np.ndarray, slope: np.ndarray):
    """Relative slope ``Z1 - Z3`` after each step of ``Z' = ST Z + PR u``, no loop over samples.

    In the eigenbasis of ``ST = V diag(m) V^-1`` the four modes decouple,
    ``w_k[i+1] = m_k w_k[i] + q_k u_i`` with ``q = V^-1 PR``, and each is a
    first-order IIR filter run by ``lfilter`` (initial condition
    ``m_k w_k[0]``). The modal form is preferred over a transfer function
    (``ss2tf``), whose polynomial coefficients lose accuracy as the poles
    crowd towards ``z = 1`` at fine spacing; ``V`` of the golden car has a
    condition number of about 76.
    """
    m, V = np.linalg.eig(ST)
    q = np.linalg.solve(V, PR.astype(complex))
    w0 = np.linalg.solve(V, z0.astype(complex))
    g = V[0, :] - V[2, :]  # output row c V, c = [1, 0, -1, 0]
    rel = np.zeros(slope.shape, dtype=complex)
    u = slope.astype(complex)
    for k in range(4):
        w, _ = scipy.signal.lfilter([q[k]], [1.0, -m[k]], u, zi=[m[k] * w0[k]])
        rel += g[k] * w
    return rel.real


def _rectified_slope(y: np.ndarray, dx: float) -> tuple[np.ndarray, int]:
    """Kernel: checked uniform profile -> rectified slope per step, and the smoothing count."""
    k = _smoothing_count(dx)
    # 250 mm moving average; subtracting y[0] first keeps absolute elevations
    # (hundreds of metres) from eating the digits of millimetre roughness.
    ys = np.convolve(y - y[0], np.full(k, 1.0 / k), mode="valid")
    slope = np.diff(ys) / dx  # constant slope of the linear profile over each step (m/m)
    i11 = _init_index(ys.size, dx)
    s0 = (ys[i11] - ys[0]) / (i11 * dx)  # slope of the first 11 m
    z0 = np.array([s0, 0.0, s0, 0.0])  # both masses on the profile, moving with it
    ST, PR = transition_matrices(dx)
    return np.abs(_modal_response(ST, PR, z0, slope)), k


def _check_length(span_m: float) -> None:
    if span_m < INIT_LENGTH_M * (1 - 1e-9):
        raise InputError(
            f"The profile is {span_m:.6g} m long; at least {INIT_LENGTH_M:g} m is required "
            "to initialise the quarter car."
        )


def rectified_slope(elevation_m, spacing_m: float) -> np.ndarray:
    """Rectified suspension slope of the golden car over a uniform profile.

    The profile is smoothed by a moving average of ``k`` samples, ``0.25 /
    spacing_m`` to the nearest integer with halves rounded down and at least
    1 (so 5 at 0.05 m, 2 at 0.1 m, none from 1/6 m up), the car is initialised
    with the slope of the first 11 m of the smoothed profile,
    ``Z0 = [s0, 0, s0, 0]``, and stepped exactly with
    ``Z_{i+1} = ST Z_i + PR (y_{i+1} - y_i) / dx`` (see
    :func:`transition_matrices`).

    Parameters
    ----------
    elevation_m : array_like, shape (n,)
        Elevation (m) at uniform spacing; it must span at least 11 m.
    spacing_m : float
        Sample spacing (m), > 0.

    Returns
    -------
    rs : ndarray, shape (n - k,)
        ``|Z1 - Z3|`` (m/m) after each step of the smoothed profile; its
        mean times 1000 is the IRI in m/km.
    """
    y = _as_profile("elevation_m", elevation_m)
    dx = _check_spacing(spacing_m)
    _check_length((y.size - 1) * dx)
    return _rectified_slope(y, dx)[0]


def _checked(distance_m, elevation_m) -> tuple[np.ndarray, np.ndarray]:
    """Profile arrays checked and oriented to ascending distance."""
    x = _as_profile("distance_m", distance_m)
    y = _as_profile("elevation_m", elevation_m)
    if x.size != y.size:
        raise InputError(
            f"distance_m has {x.size} samples and elevation_m {y.size}; equal lengths are required."
        )
    if x.size < 2:
        raise InputError(
            f"The profile has {x.size} sample; at least 2 samples spanning 11 m are required."
        )
    with np.errstate(over="ignore", invalid="ignore"):
        step = np.diff(x)
    if np.all(step < 0):  # recorded in reverse: drive it in ascending distance
        x, y, step = x[::-1], y[::-1], -step[::-1]
    elif not np.all(step > 0):
        i = int(np.flatnonzero(~(step > 0))[0])
        raise InputError(
            f"distance_m is not strictly monotonic at sample {i + 1} ({x[i]} m then {x[i + 1]} m); "
            "strictly increasing distances (or strictly decreasing, for a reversed record) "
            "are required.",
            parameter="distance_m",
        )
    if not np.all(np.isfinite(step)):
        raise InputError(
            f"distance_m spans {x[0]:g} to {x[-1]:g} m, beyond what a double holds in steps; "
            "distances in metres are required.",
            parameter="distance_m",
        )
    _check_spacing_and_units(x, y, step)
    return x, y


def _check_spacing_and_units(x: np.ndarray, y: np.ndarray, step: np.ndarray) -> None:
    """Refuse a profile too coarse for the IRI, and elevations that cannot be metres."""
    spacing = float(np.median(step))
    if spacing > MAX_SPACING_M:
        hint = (
            f" (or {spacing / 1000:.3g} m, if the distances are in millimetres)"
            if 20.0 <= spacing <= 1000 * MAX_SPACING_M
            else ""
        )
        raise InputError(
            f"distance_m has samples {spacing:.4g} m apart (median step){hint}; the IRI needs "
            f"samples at most {MAX_SPACING_M:g} m apart (0.25 m or closer is usual), so "
            "a finer profile is required.",
            parameter="distance_m",
        )
    bridged = step <= MAX_GAP_M
    if bridged.any():
        with np.errstate(over="ignore", invalid="ignore"):
            slope = np.diff(y)[bridged] / step[bridged]
            rms = float(np.sqrt(np.mean(slope**2)))
        if not rms <= MAX_RMS_SLOPE:
            raise InputError(
                f"elevation_m rises and falls by {rms:.3g} m per metre (RMS slope), where a road's "
                f"is far below {MAX_RMS_SLOPE:g} m/m (45 degrees); the elevations look like "
                "millimetres, and elevations in metres are required.",
                parameter="elevation_m",
            )


def _stretches(x: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges ``[i0, i1)`` between gaps (steps longer than :data:`MAX_GAP_M`)."""
    cuts = np.flatnonzero(np.diff(x) > MAX_GAP_M) + 1
    bounds = np.concatenate([[0], cuts, [x.size]])
    return [(int(i0), int(i1)) for i0, i1 in zip(bounds[:-1], bounds[1:], strict=True)]


def _spacing(pieces: list[tuple[np.ndarray, np.ndarray]]) -> tuple[float, bool]:
    """One spacing for every stretch: their common uniform step, or the median at most 0.25 m."""
    means = []
    uniform = True
    for x, _ in pieces:
        step = np.diff(x)
        mean = (x[-1] - x[0]) / (x.size - 1)
        means.append(mean)
        uniform &= bool(np.max(np.abs(step - mean)) <= _UNIFORM_RTOL * mean)
    if uniform and max(means) - min(means) <= _UNIFORM_RTOL * min(means):
        return float(np.mean(means)) if len(means) > 1 else means[0], False
    steps = np.concatenate([np.diff(x) for x, _ in pieces])
    return min(float(np.median(steps)), TYRE_BASE_M), True


def _resampled(x: np.ndarray, y: np.ndarray, dx: float, resample: bool):
    if not resample:
        return x, y
    n = int(np.floor((x[-1] - x[0]) / dx + 1e-9)) + 1
    xu = x[0] + dx * np.arange(n)
    return xu, np.interp(xu, x, y)


def _usable_stretches(x: np.ndarray, y: np.ndarray):
    """The stretches between gaps long enough for the IRI, uniform at one spacing.

    Returns the stretches (resampled distance and elevation, and the first
    and last distance sampled), the spacing, whether they were resampled,
    and the sentence on the gaps (``""`` when there are none).
    """
    ranges = _stretches(x)
    long_enough = [
        (x[i0:i1], y[i0:i1])
        for i0, i1 in ranges
        if i1 - i0 >= 2 and x[i1 - 1] - x[i0] >= INIT_LENGTH_M * (1 - 1e-9)
    ]
    if not long_enough:
        if len(ranges) == 1:
            _check_length(x[-1] - x[0])
        raise InputError(
            f"distance_m has gaps (steps over {MAX_GAP_M:g} m) and no stretch between them spans "
            f"the {INIT_LENGTH_M:g} m the quarter car needs; a profile without such gaps is "
            "required."
        )
    note = ""
    if len(ranges) > 1:
        gaps = [(x[i0 - 1], x[i0]) for i0, _ in ranges[1:]]
        widest = max(gaps, key=lambda g: g[1] - g[0])
        short = len(ranges) - len(long_enough)
        note = (
            f"the profile has {len(gaps)} gap{'s' if len(gaps) > 1 else ''} longer than "
            f"{MAX_GAP_M:g} m (the widest {widest[1] - widest[0]:.4g} m, from {widest[0]:.6g} m)"
            + (
                f" and {short} stretch{'es' if short > 1 else ''} shorter than "
                f"{INIT_LENGTH_M:g} m between them"
                if short
                else ""
            )
            + "; the report is split there, with no IRI where there is no profile"
        )
    dx, resample = _spacing(long_enough)
    pieces = [(*_resampled(xs, ys, dx, resample), xs[0], xs[-1]) for xs, ys in long_enough]
    return pieces, dx, resample, note


def iri_overall(distance_m, elevation_m) -> float:
    """IRI of a whole profile (m/km).

    Parameters
    ----------
    distance_m, elevation_m : array_like, shape (n,)
        Distance along the road and elevation (m); see :func:`iri` for
        ordering, irregular spacing and gaps.

    Returns
    -------
    iri_m_km : float
        ``1000 * mean(|Z1 - Z3|)`` over the profile's steps, m/km (= mm/m);
        over several stretches when the profile has gaps.
    """
    x, y = _checked(distance_m, elevation_m)
    pieces, dx, _, _ = _usable_stretches(x, y)
    rs = np.concatenate([_rectified_slope(ys, dx)[0] for _, ys, _, _ in pieces])
    return float(1000.0 * np.mean(rs))


def ride_category(iri_m_km) -> tuple[str, ...]:
    """FHWA ride quality of IRI values: ``"good"``, ``"fair"`` or ``"poor"``.

    Bands of 23 CFR 490.313 (FHWA pavement condition measures, also the HPMS
    ride-quality criteria): good below 95 in/mi (1.499 m/km), fair from 95 to
    170 in/mi (2.683 m/km) inclusive, poor above 170 in/mi.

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
    labels = np.where(
        v < _FHWA_GOOD_BELOW_M_KM, "good", np.where(v <= _FHWA_POOR_ABOVE_M_KM, "fair", "poor")
    )
    labels = np.where(np.isnan(v), NO_DATA, labels)
    return tuple(str(s) for s in labels)


def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class IRIReport:
    """IRI per segment of a profile, with its ISO 8608 class and ride quality.

    What :func:`iri` returns; read-only. ``plot()`` draws it (matplotlib),
    ``to_pandas()`` gives it as a table with the columns of the IRI CSV.

    Attributes
    ----------
    start_m, end_m : ndarray, shape (n_segment,)
        Nominal segment boundaries (m): ``x0 + i * segment_m`` from the first
        sample ``x0``, the last segment ending at the profile's end. The
        profile steps averaged in a segment are those whose midpoints fall
        inside it; with the tyre-footprint moving average of ``k`` samples
        (spacing below 1/6 m) the first and last segment thus average
        ``(k - 1) dx / 2`` less profile than their nominal extent.
    iri_m_km : ndarray, shape (n_segment,)
        IRI of each segment (m/km).
    iso_class : tuple of str
        ISO 8608 class letter ``"A"`` .. ``"H"`` of each segment, from
        ``roadfrf.roads``; ``""`` where the segment is too short for its PSD.
    gd_n0_m3 : ndarray, shape (n_segment,)
        Fitted displacement PSD at ``n0 = 0.1 cycle/m``, Gd(n0) (m^3); NaN
        where no class was given.
    ride_category : tuple of str
        FHWA ride quality of each segment (see :func:`ride_category`).
    overall_iri_m_km : float
        IRI of the whole profile (m/km), the mean rectified slope over every
        step: the mean of the segment values weighted by the number of steps
        each averages (proportional to ``length_m`` but for the smoothing's
        half-base at the two ends).
    segment_m : float
        Nominal segment length asked for (m).
    spacing_m : float
        Uniform spacing the quarter car ran at (m).
    resampled : bool
        Whether the input was irregular and resampled to ``spacing_m``.
    warnings : tuple of str
        One sentence for everything the user should know of the report
        (gaps in the profile, segments without data).

    Segments over a gap of the profile (a step longer than
    :data:`MAX_GAP_M`) have ``iri_m_km`` and ``gd_n0_m3`` NaN, no class and
    the ride category :data:`NO_DATA`.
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

    @property
    def length_m(self) -> np.ndarray:
        """Length of each segment, ``end_m - start_m`` (m)."""
        return self.end_m - self.start_m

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
        from .plot import plot_iri  # matplotlib only when a plot is asked for

        return plot_iri(self, ax=ax)

    def to_pandas(self):
        """The report as a :class:`pandas.DataFrame`, one row per segment.

        pandas is optional (the ``field`` extra); it is imported here, when
        asked for.

        Returns
        -------
        pandas.DataFrame
            The columns of the IRI CSV (method.md section 9): ``start``,
            ``end`` (m), ``iri`` (m/km), ``iso8608_class``, ``gd_n0`` (m^3)
            and ``ride``; ``DataFrame.attrs`` holds ``overall_iri_m_km``,
            ``segment_m``, ``spacing_m``, ``resampled`` and ``warnings``.
        """
        import pandas as pd  # an optional dependency, imported when asked for

        frame = pd.DataFrame(
            {
                "start": np.array(self.start_m),
                "end": np.array(self.end_m),
                "iri": np.array(self.iri_m_km),
                "iso8608_class": list(self.iso_class),
                "gd_n0": np.array(self.gd_n0_m3),
                "ride": list(self.ride_category),
            }
        )
        frame.attrs.update(
            overall_iri_m_km=self.overall_iri_m_km,
            segment_m=self.segment_m,
            spacing_m=self.spacing_m,
            resampled=self.resampled,
            warnings=list(self.warnings),
        )
        return frame


def _iso_classes(x, y, start_m, end_m) -> tuple[tuple[str, ...], np.ndarray]:
    """ISO 8608 class and Gd(n0) of the raw profile within each segment."""
    from .roads import iso8608_class, profile_psd  # imported here: roads is optional to IRI

    first = np.searchsorted(x, np.asarray(start_m) - 1e-9, side="left")  # x is ascending
    last = np.searchsorted(x, np.asarray(end_m) + 1e-9, side="right")
    letters, gd = [], []
    for i0, i1 in zip(first, last, strict=True):
        try:
            n_cycles_m, psd_m3 = profile_psd(x[i0:i1], y[i0:i1])
            letter, gd_n0 = iso8608_class(n_cycles_m, psd_m3)
        except InputError:  # segment too short for a PSD estimate
            letter, gd_n0 = "", np.nan
        letters.append(str(letter))
        gd.append(float(gd_n0))
    return tuple(letters), np.array(gd)


def _segments(x: np.ndarray, y: np.ndarray, dx: float, seg: float) -> dict:
    """IRI per nominal segment of one uniform stretch (see :func:`iri`)."""
    rs, k = _rectified_slope(y, dx)

    # Step i runs between smoothed samples i and i + 1, centred at
    # x0 + (i + k/2) dx. Assign it by that midpoint, in units of samples.
    n_steps = rs.size
    steps_per_segment = seg / dx
    n_whole = int(np.floor((x[-1] - x[0]) / seg + 1e-9))
    remainder_m = (x[-1] - x[0]) - n_whole * seg
    n_segment = n_whole + 1 if (n_whole == 0 or remainder_m >= 0.5 * seg) else n_whole
    mid = np.arange(n_steps) + 0.5 * k
    index = np.minimum(np.floor(mid / steps_per_segment + 1e-9).astype(int), n_segment - 1)

    count = np.bincount(index, minlength=n_segment)
    if np.any(count == 0):
        raise InputError(
            f"segment_m = {seg:g} m leaves segment {int(np.argmin(count))} without a profile step "
            f"at {dx:g} m spacing; segments of at least the {TYRE_BASE_M:g} m tyre base "
            "are required.",
            parameter="segment_m",
        )
    total = np.bincount(index, weights=rs, minlength=n_segment)
    first = np.searchsorted(index, np.arange(n_segment))  # index is non-decreasing
    x_smooth0 = x[0] + 0.5 * (k - 1) * dx  # position of smoothed sample 0
    iso, gd = _iso_classes(x, y, x_smooth0 + first * dx, x_smooth0 + (first + count) * dx)
    # Reported extents are the nominal segments (x0 + i segment_m, the last
    # one ending with the profile), as road agencies tabulate them; the
    # steps averaged in each are those whose midpoints fall inside it.
    start = x[0] + np.arange(n_segment) * seg
    return {
        "start": start,
        "end": np.append(start[1:], x[-1]),
        "iri": 1000.0 * total / count,
        "iso": list(iso),
        "gd": gd,
        "sum": float(np.sum(rs)),
        "steps": int(n_steps),
    }


def _no_data(start: float, end: float) -> dict:
    """The report row of a stretch without profile."""
    return {
        "start": np.array([start]),
        "end": np.array([end]),
        "iri": np.array([np.nan]),
        "iso": [""],
        "gd": np.array([np.nan]),
        "sum": 0.0,
        "steps": 0,
    }


def iri(distance_m, elevation_m, *, segment_m: float = 100.0) -> IRIReport:
    """IRI of a profile in segments, with ISO 8608 class and ride quality.

    The quarter car runs once over each stretch of the profile (continuous
    across segment boundaries); the IRI of a segment is
    ``1000 * mean(|Z1 - Z3|)`` over the steps whose midpoints fall in it, so
    the step-weighted mean of the segments equals the IRI of the whole
    profile.

    A step between samples longer than :data:`MAX_GAP_M` is a gap, never
    interpolated across: the profile is split there into stretches, each
    with its own quarter car (started on its first 11 m) and its own
    segments from its first sample, and the gap is one row of the report
    with no IRI (NaN), no class and the ride category ``"no data"``; a
    stretch shorter than 11 m between gaps joins the gap. The report's
    ``warnings`` say so.

    Parameters
    ----------
    distance_m : array_like, shape (n,)
        Distance along the road (m). Strictly increasing, or strictly
        decreasing (a record made in reverse, which is then reversed so the
        car drives in ascending distance); the median step at most
        :data:`MAX_SPACING_M`. Steps equal within 0.01 % are taken as
        uniform; otherwise the stretches are resampled by linear
        interpolation to a uniform spacing equal to the median step, at
        most 0.25 m, each starting at its first sample.
    elevation_m : array_like, shape (n,)
        Elevation (m), finite; its RMS slope below :data:`MAX_RMS_SLOPE`
        (elevations in millimetres are refused). The profile must span at
        least 11 m without a gap somewhere.
    segment_m : float, keyword-only
        Nominal segment length (m), > 0. Segments start at the first sample
        of each stretch. A last partial segment is kept when it is at least
        half of ``segment_m`` long, otherwise merged into the segment
        before it (a stretch shorter than one segment is one segment).

    Returns
    -------
    IRIReport
        Nominal segment extents, IRI (m/km), ISO 8608 class and Gd(n0) from
        ``roadfrf.roads.profile_psd`` / ``iso8608_class`` of the (uniform)
        profile within each segment, FHWA ride category, overall IRI, and
        warnings.

    Raises
    ------
    InputError
        For values that are not finite numbers, mismatched lengths,
        non-monotonic distance, samples further apart than
        :data:`MAX_SPACING_M`, elevations that look like millimetres, no
        stretch of 11 m, or ``segment_m`` not a finite number > 0 (or so
        short that a segment holds no profile step); ``parameter`` names the
        argument.
    """
    seg = real(segment_m, "segment_m", what="a finite segment length > 0 m")
    if not seg > 0:
        raise InputError(
            f"segment_m = {segment_m!r}; a finite segment length > 0 m is required.",
            parameter="segment_m",
        )
    x, y = _checked(distance_m, elevation_m)
    pieces, dx, resampled, note = _usable_stretches(x, y)
    rows: list[dict] = []
    position = x[0]
    for xs, ys, first, last in pieces:
        if first > position:  # a gap (and any stretch too short) before this stretch
            rows.append(_no_data(position, first))
        rows.append(_segments(xs, ys, dx, seg))
        position = last
    if x[-1] > position:
        rows.append(_no_data(position, x[-1]))

    def _cat(key):
        return np.concatenate([r[key] for r in rows])

    iri_m_km = _cat("iri")
    warnings = ()
    if note:
        empty = int(np.sum(np.isnan(iri_m_km)))
        warnings = (
            f"{note[0].upper()}{note[1:]}: {empty} row{'s' if empty != 1 else ''} of "
            f"{iri_m_km.size} marked {NO_DATA!r}.",
        )
    return IRIReport(
        start_m=_readonly(_cat("start")),
        end_m=_readonly(_cat("end")),
        iri_m_km=_readonly(iri_m_km),
        iso_class=tuple(c for r in rows for c in r["iso"]),
        gd_n0_m3=_readonly(_cat("gd")),
        ride_category=ride_category(iri_m_km),
        overall_iri_m_km=float(
            1000.0 * sum(r["sum"] for r in rows) / sum(r["steps"] for r in rows)
        ),
        segment_m=seg,
        spacing_m=float(dx),
        resampled=bool(resampled),
        warnings=warnings,
    )
