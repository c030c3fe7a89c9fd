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

__all__ = [
    "GOLDEN_CAR_K1_PER_S2",
    "GOLDEN_CAR_K2_PER_S2",
    "GOLDEN_CAR_C_PER_S",
    "GOLDEN_CAR_MU",
    "IRI_SPEED_M_S",
    "TYRE_BASE_M",
    "INIT_LENGTH_M",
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

# A distance step within this fraction of the mean step counts as uniform.
_UNIFORM_RTOL = 1e-4

# FHWA ride-quality bands, 23 CFR 490.313 (and HPMS): IRI < 95 in/mi good,
# 95 to 170 in/mi fair, > 170 in/mi poor. 1 in/mi = 0.0254 m / 1.609344 km.
_M_KM_PER_IN_MI = 0.0254 / 1.609344
_FHWA_GOOD_BELOW_M_KM = 95.0 * _M_KM_PER_IN_MI  # 1.4994 m/km
_FHWA_POOR_ABOVE_M_KM = 170.0 * _M_KM_PER_IN_MI  # 2.6831 m/km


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
    dx = float(spacing_m)
    if not (np.isfinite(dx) and dx > 0):
        raise InputError(f"spacing_m = {spacing_m!r}; a finite sample spacing > 0 m is required.")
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
    a = np.asarray(values, dtype=float)
    if a.ndim != 1:
        raise InputError(f"{name} has shape {a.shape}; a one-dimensional array is required.")
    if not np.all(np.isfinite(a)):
        i = int(np.flatnonzero(~np.isfinite(a))[0])
        raise InputError(f"{name}[{i}] is {a[i]}; finite numbers are required.")
    return a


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


def _uniform_profile(distance_m, elevation_m) -> tuple[np.ndarray, np.ndarray, float, bool]:
    """Check, orient and (if needed) resample a profile to uniform spacing.

    Returns ``(x, y, dx, resampled)`` with ``x`` ascending and uniform.
    """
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
    step = np.diff(x)
    if np.all(step < 0):  # recorded in reverse: drive it in ascending distance
        x, y, step = x[::-1], y[::-1], -step[::-1]
    elif not np.all(step > 0):
        i = int(np.flatnonzero(step <= 0)[0])
        raise InputError(
            f"distance_m is not strictly monotonic at sample {i + 1} ({x[i]} m then {x[i + 1]} m); "
            "strictly increasing distances (or strictly decreasing, for a reversed record) "
            "are required."
        )
    span = x[-1] - x[0]
    _check_length(span)
    mean_step = span / (x.size - 1)
    if np.max(np.abs(step - mean_step)) <= _UNIFORM_RTOL * mean_step:
        return x, y, mean_step, False
    dx = min(float(np.median(step)), TYRE_BASE_M)
    n = int(np.floor(span / dx + 1e-9)) + 1
    xu = x[0] + dx * np.arange(n)
    return xu, np.interp(xu, x, y), dx, True


def iri_overall(distance_m, elevation_m) -> float:
    """IRI of a whole profile (m/km).

    Parameters
    ----------
    distance_m, elevation_m : array_like, shape (n,)
        Distance along the road and elevation (m); see :func:`iri` for
        ordering and irregular spacing.

    Returns
    -------
    iri_m_km : float
        ``1000 * mean(|Z1 - Z3|)`` over the profile, m/km (= mm/m).
    """
    _, y, dx, _ = _uniform_profile(distance_m, elevation_m)
    return float(1000.0 * np.mean(_rectified_slope(y, dx)[0]))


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
        One per value (flattened).
    """
    v = np.atleast_1d(np.asarray(iri_m_km, dtype=float)).ravel()
    labels = np.where(
        v < _FHWA_GOOD_BELOW_M_KM, "good", np.where(v <= _FHWA_POOR_ABOVE_M_KM, "fair", "poor")
    )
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
            ``segment_m``, ``spacing_m`` and ``resampled``.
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


def iri(distance_m, elevation_m, *, segment_m: float = 100.0) -> IRIReport:
    """IRI of a profile in segments, with ISO 8608 class and ride quality.

    The quarter car runs once over the whole profile (continuous across
    segment boundaries); the IRI of a segment is ``1000 * mean(|Z1 - Z3|)``
    over the steps whose midpoints fall in it, so the step-weighted mean of
    the segments equals the IRI of the whole profile.

    Parameters
    ----------
    distance_m : array_like, shape (n,)
        Distance along the road (m). Strictly increasing, or strictly
        decreasing (a record made in reverse, which is then reversed so the
        car drives in ascending distance). Steps equal within 0.01 % are
        taken as uniform; otherwise the profile is resampled by linear
        interpolation to a uniform spacing equal to the median step, at most
        0.25 m, starting at the first sample.
    elevation_m : array_like, shape (n,)
        Elevation (m), finite. The profile must span at least 11 m.
    segment_m : float, keyword-only
        Nominal segment length (m), > 0. Segments start at the first sample.
        A last partial segment is kept when it is at least half of
        ``segment_m`` long, otherwise merged into the segment before it (a
        profile shorter than one segment is one segment).

    Returns
    -------
    IRIReport
        Nominal segment extents (from the first sample, every ``segment_m``,
        the last ending at the profile's end), IRI (m/km), ISO 8608 class and Gd(n0) from
        ``roadfrf.roads.profile_psd`` / ``iso8608_class`` of the (uniform)
        profile within each segment, FHWA ride category, overall IRI.

    Raises
    ------
    InputError
        For NaN, mismatched lengths, non-monotonic distance, a profile
        shorter than 11 m, or ``segment_m`` not finite and > 0 (or so short
        that a segment holds no profile step).
    """
    seg = float(segment_m)
    if not (np.isfinite(seg) and seg > 0):
        raise InputError(f"segment_m = {segment_m!r}; a finite segment length > 0 m is required.")
    x, y, dx, resampled = _uniform_profile(distance_m, elevation_m)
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
            "are required."
        )
    total = np.bincount(index, weights=rs, minlength=n_segment)
    first = np.searchsorted(index, np.arange(n_segment))  # index is non-decreasing
    x_smooth0 = x[0] + 0.5 * (k - 1) * dx  # position of smoothed sample 0
    start = x_smooth0 + first * dx
    end = start + count * dx
    iri_m_km = 1000.0 * total / count

    iso, gd = _iso_classes(x, y, start, end)
    # Reported extents are the nominal segments (x0 + i segment_m, the last
    # one ending with the profile), as road agencies tabulate them; the
    # steps averaged in each are those whose midpoints fall inside it.
    start = x[0] + np.arange(n_segment) * seg
    end = np.append(start[1:], x[-1])
    return IRIReport(
        start_m=_readonly(start),
        end_m=_readonly(end),
        iri_m_km=_readonly(iri_m_km),
        iso_class=iso,
        gd_n0_m3=_readonly(gd),
        ride_category=ride_category(iri_m_km),
        overall_iri_m_km=float(1000.0 * np.mean(rs)),
        segment_m=seg,
        spacing_m=float(dx),
        resampled=bool(resampled),
    )
