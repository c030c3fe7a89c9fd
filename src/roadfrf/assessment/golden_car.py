"""The golden quarter car of the IRI (ASTM E1926): its state space, steps and rectified slope.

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
250 mm (the tyre footprint; ``k = max(1, NINT(0.25 / dx))`` samples, so none
from 1/6 m spacing up, as in Sayers' program), and the car starts with both masses on
the profile, moving with the slope of its first 11 m, ``Z0 = [s0, 0, s0, 0]``
with ``s0 = (y(11 m) - y(0)) / 11 m``, as the standard prescribes; a profile
shorter than 11 m starts with the slope over what exists,
``s0 = (y(L) - y(0)) / L`` (TP46 tabulates the IRI of its test profile from
5 m on; :data:`MIN_LENGTH_M`). The recursion is linear, so it runs as four
first-order recursions in the eigenbasis of ``S`` (:func:`first_order_recursion`,
whole arrays at a time) rather than a Python loop over samples.

An irregularly spaced profile is stepped exactly too, each step with its own
``S_i = e^{A dx_i / v}`` and ``P_i = A^{-1} (S_i - I) B``: in the eigenbasis of
``A = V diag(lambda) V^-1`` the modes decouple into
``w_{i+1} = e^{lambda dt_i} w_i + (e^{lambda dt_i} - 1) / lambda * q s_i``, a
first-order recursion with varying coefficients solved in closed form by
cumulative sums (:func:`rectified_slope_irregular`). The rectified slope of a
step then counts with the step's length, ``IRI = sum |Z1 - Z3|_i dx_i / sum
dx_i``, as in the exact integration of Sroubek, Sorel and Zak (2021).

:func:`rectified_slope` is the car's response to a uniform profile; the IRI
of a profile in segments, with its gaps, is :func:`roadfrf.assessment.roughness.iri`.

References
----------
M. W. Sayers, "On the calculation of International Roughness Index from
longitudinal road profile", Transportation Research Record 1501 (1995) 1-12.

M. W. Sayers, T. D. Gillespie, W. D. O. Paterson, "Guidelines for conducting
and calibrating road roughness measurements", World Bank Technical Paper 46
(1986): the golden car and the ``ST`` / ``PR`` tables for 0.25 m and 0.05 m.

ASTM E1926, "Standard practice for computing International Roughness Index of
roads from longitudinal profile measurements".

F. Sroubek, M. Sorel, J. Zak, "Precise International Roughness Index
calculation", Int. J. Pavement Res. Technol. (2021),
doi 10.1007/s42947-021-00097-z: the exact solution for a profile linear
between irregularly spaced samples.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import scipy.linalg

from ..errors import InputError
from ..limits import float_array, real
from ..model.golden_quarter import (
    GOLDEN_CAR_C_PER_S,
    GOLDEN_CAR_K1_PER_S2,
    GOLDEN_CAR_K2_PER_S2,
    GOLDEN_CAR_MU,
    IRI_SPEED_M_S,
    golden_car_state_space,
)

__all__ = [
    "GOLDEN_CAR_K1_PER_S2",
    "GOLDEN_CAR_K2_PER_S2",
    "GOLDEN_CAR_C_PER_S",
    "GOLDEN_CAR_MU",
    "IRI_SPEED_M_S",
    "TYRE_BASE_M",
    "INIT_LENGTH_M",
    "MIN_LENGTH_M",
    "golden_car_state_space",
    "transition_matrices",
    "rectified_slope",
    "rectified_slope_irregular",
    "first_order_recursion",
]

#: Base length of the moving average standing for the tyre footprint (m).
TYRE_BASE_M = 0.25
#: Length of profile whose slope initialises the quarter car (m).
INIT_LENGTH_M = 11.0
#: Shortest profile an IRI is computed from (m): the shortest length of
#: TP46's test table; below 11 m the car starts with the slope of the whole
#: profile.
MIN_LENGTH_M = 5.0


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


def _smoothing_count(spacing_m: float, smooth_250mm: bool = True) -> int:
    """Samples in the 250 mm moving average: ``k = max(1, NINT(0.25 / dx))``.

    The rule of the standard's program (ASTM E1926; Sayers 1995:
    ``IBASE = MAX(1, NINT(BASE / DX))`` with ``BASE = 0.25``): the nearest
    integer, halves rounded up as Fortran's ``NINT`` rounds them, so 0.025 m
    -> 10, 0.05 m -> 5, 0.1 m -> 3 (0.25 / 0.1 is exactly 2.5 in single and
    in double precision), 0.125 m -> 2 and none (1) from 1/6 m up. A spacing
    within 1e-9 of giving a half counts as the half. ``smooth_250mm=False``
    gives 1: the raw profile.
    """
    if not smooth_250mm:
        return 1
    return max(1, int(np.floor(TYRE_BASE_M / spacing_m + 0.5 + 1e-9)))


def _as_profile(name: str, values) -> np.ndarray:
    return float_array(values, name)


def _init_index(n_smoothed: int, spacing_m: float) -> int:
    """Index of the smoothed sample nearest 11 m from the start (clipped to the end)."""
    return int(min(np.floor(INIT_LENGTH_M / spacing_m + 0.5), n_smoothed - 1))


#: Samples per piece of :func:`first_order_recursion` (each piece in the processor's cache).
RECURSION_PIECE = 2**13


def first_order_recursion(m: complex, rhs: np.ndarray, start=0.0) -> np.ndarray:
    """``w_i = m w_{i-1} + rhs_i`` along the last axis, with ``w_{-1} = start / m``.

    That is the first-order IIR filter ``1 / (1 - m z^-1)`` of ``rhs`` whose
    first output is ``rhs_0 + start`` (``start`` per row, or one for all).
    With ``|m| < 1`` the recursion is stable, and it is evaluated by
    recursive doubling (Hillis and Steele): after the pass of stride ``s``
    each sample holds ``sum_{j < 2 s} m^j rhs_{i-j}``, so
    ``w_i += m^s w_{i-s}`` for ``s = 1, 2, 4, ...`` gives the recursion in
    ``log2`` passes over whole arrays, on pieces of :data:`RECURSION_PIECE`
    samples, each piece started from the last sample of the one before. The
    sums are those of the recursion in another order: equal to rounding.

    Parameters
    ----------
    m : complex
        The pole, ``|m| < 1``.
    rhs : ndarray, shape (..., n)
        The input of each step.
    start : complex or ndarray, shape (...,)
        Added to the first sample (``m`` times the state before it).

    Returns
    -------
    ndarray, shape (..., n), complex
        ``w``.
    """
    w = np.array(rhs, dtype=complex)  # a copy, written in place
    n = w.shape[-1]
    if n == 0:
        return w
    w[..., 0] += start
    for first in range(0, n, RECURSION_PIECE):  # pieces of the record, not samples
        piece = w[..., first : first + RECURSION_PIECE]
        if first:
            piece[..., 0] += m * w[..., first - 1]
        power, stride = m, 1
        while stride < piece.shape[-1]:  # log2 passes of recursive doubling
            piece[..., stride:] += power * piece[..., :-stride]
            power, stride = power * power, 2 * stride
    return w


def _modal_response(ST: np.ndarray, PR: np.ndarray, z0: np.ndarray, slope: np.ndarray):
    """Relative slope ``Z1 - Z3`` after each step of ``Z' = ST Z + PR u``, no loop over samples.

    In the eigenbasis of ``ST = V diag(m) V^-1`` the four modes decouple,
    ``w_k[i+1] = m_k w_k[i] + q_k u_i`` with ``q = V^-1 PR``, and each is a
    first-order recursion (:func:`first_order_recursion`, initial condition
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
        w = first_order_recursion(m[k], q[k] * u, m[k] * w0[k])
        rel += g[k] * w
    return rel.real


@lru_cache(maxsize=16)
def _modes(dx: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(m, V, q, g)`` of :func:`_modal_response` at one spacing, computed once (read-only)."""
    ST, PR = transition_matrices(dx)
    m, V = np.linalg.eig(ST)
    q = np.linalg.solve(V, PR.astype(complex))
    g = V[0, :] - V[2, :]
    for a in (m, V, q, g):
        a.setflags(write=False)
    return m, V, q, g


def _rectified_slopes(Y: np.ndarray, dx: float, smooth_250mm: bool = True) -> np.ndarray:
    """:func:`_rectified_slope` of several uniform profiles at once, rows of ``Y`` (m, n).

    The same recursion, the moving average by cumulative sums and the four
    modal recursions along the rows, each row with its own start.
    For many rows, call it on blocks of :data:`BLOCK_ELEMENTS` samples (as
    :func:`roadfrf.assessment.roughness._batch_segment_iri` does): its complex
    temporaries then stay in the processor's cache.
    """
    k = _smoothing_count(dx, smooth_250mm)
    Y0 = Y - Y[:, :1]
    if k > 1:
        c = np.concatenate([np.zeros((Y.shape[0], 1)), np.cumsum(Y0, axis=1)], axis=1)
        Y0 = (c[:, k:] - c[:, :-k]) / k
    slope = np.diff(Y0, axis=1) / dx
    i11 = _init_index(Y0.shape[1], dx)
    s0 = (Y0[:, i11] - Y0[:, 0]) / (i11 * dx)
    m, V, q, g = _modes(float(dx))
    z0 = np.zeros((4, Y.shape[0]))
    z0[0], z0[2] = s0, s0
    w0 = np.linalg.solve(V, z0.astype(complex))  # (4, rows)
    # The modes come in complex-conjugate pairs and the input is real: one
    # mode of each pair, its real part doubled, gives the pair's output.
    upper = np.flatnonzero(m.imag > 0)
    pairs = upper.size == 2
    rel = np.zeros(slope.shape)
    u = slope.astype(complex)
    for j in upper if pairs else range(4):
        w = first_order_recursion(m[j], q[j] * u, m[j] * w0[j])
        rel += (2.0 if pairs else 1.0) * (g[j] * w).real
    return np.abs(rel)


#: Samples (rows x steps) per block of profiles whose rectified slopes are computed at once.
BLOCK_ELEMENTS = 2**16


def _rectified_slope(y: np.ndarray, dx: float, smooth_250mm: bool = True) -> tuple[np.ndarray, int]:
    """Kernel: checked uniform profile -> rectified slope per step, and the smoothing count."""
    k = _smoothing_count(dx, smooth_250mm)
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
    if span_m < MIN_LENGTH_M * (1 - 1e-9):
        raise InputError(
            f"The profile is {span_m:.6g} m long; at least {MIN_LENGTH_M:g} m is required "
            "for an IRI."
        )


def rectified_slope(elevation_m, spacing_m: float, *, smooth_250mm: bool = True) -> np.ndarray:
    """Rectified suspension slope of the golden car over a uniform profile.

    The profile is smoothed by a moving average of ``k`` samples, ``0.25 /
    spacing_m`` to the nearest integer with halves rounded up and at least
    1 (so 5 at 0.05 m, 3 at 0.1 m, none from 1/6 m up), the car is initialised
    with the slope of the first 11 m of the smoothed profile,
    ``Z0 = [s0, 0, s0, 0]``, and stepped exactly with
    ``Z_{i+1} = ST Z_i + PR (y_{i+1} - y_i) / dx`` (see
    :func:`transition_matrices`).

    Parameters
    ----------
    elevation_m : array_like, shape (n,)
        Elevation (m) at uniform spacing; it must span at least
        :data:`MIN_LENGTH_M` (5 m); below 11 m the car starts with the slope of
        the whole profile.
    spacing_m : float
        Sample spacing (m), > 0.
    smooth_250mm : bool, keyword-only
        The 250 mm moving average of ASTM E1926 (default); ``False`` runs
        the car over the raw profile (``k = 1``).

    Returns
    -------
    rs : ndarray, shape (n - k,)
        ``|Z1 - Z3|`` (m/m) after each step of the smoothed profile; its
        mean times 1000 is the IRI in m/km.
    """
    y = _as_profile("elevation_m", elevation_m)
    dx = _check_spacing(spacing_m)
    _check_length((y.size - 1) * dx)
    return _rectified_slope(y, dx, bool(smooth_250mm))[0]


#: Largest decay (nepers) of a mode within one block of the irregular-step
#: scan: ``e^200`` is far inside a double's range, so the block's
#: cumulative products neither overflow nor underflow.
_MAX_BLOCK_DECAY = 200.0


def _first_order_scan(log_a: np.ndarray, b: np.ndarray, w0: complex) -> np.ndarray:
    """``w_{i+1} = e^{log_a_i} w_i + b_i`` for every step, without a loop over samples.

    With ``L_i = sum_{m <= i} log_a_m`` within a block, the recursion's closed
    form is ``w_{i+1} = e^{L_i} (w_start + sum_{m <= i} b_m e^{-L_m})``: two
    cumulative sums. The blocks end where the mode has decayed by
    :data:`_MAX_BLOCK_DECAY`, so ``e^{-L}`` stays finite.
    """
    n = log_a.size
    out = np.empty(n, dtype=complex)
    decay = np.cumsum(-log_a.real)  # non-decreasing: every mode of the golden car is damped
    start, w = 0, complex(w0)
    while start < n:
        base = decay[start - 1] if start else 0.0
        stop = max(int(np.searchsorted(decay, base + _MAX_BLOCK_DECAY, side="right")), start + 1)
        L = np.cumsum(log_a[start:stop])
        block = np.exp(L) * (w + np.cumsum(b[start:stop] * np.exp(-L)))
        out[start:stop] = block
        w = block[-1]
        start = stop
    return out


def _box_smoothed(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Mean of the samples within half the tyre base of each sample, relative to ``y[0]``.

    The box filter of Sroubek, Sorel and Zak (2021) for irregular samples:
    ``ys_i = mean(y_j : |x_j - x_i| <= 0.125 m)``, by one cumulative sum.
    """
    c = np.concatenate([[0.0], np.cumsum(y - y[0])])
    half = 0.5 * TYRE_BASE_M
    lo = np.searchsorted(x, x - half * (1 + 1e-12), side="left")
    hi = np.searchsorted(x, x + half * (1 + 1e-12), side="right")
    return (c[hi] - c[lo]) / (hi - lo)


def _rectified_slope_irregular(
    x: np.ndarray, y: np.ndarray, smooth_250mm: bool = True
) -> np.ndarray:
    """Kernel: checked ascending profile at any spacing -> rectified slope after each step.

    Each step ``dx_i`` is the exact transition of the golden car for a slope
    constant over it (module docstring), run mode by mode by
    :func:`_first_order_scan`. When the median step is below 1/6 m (where the
    uniform rule smooths), the profile is first box-smoothed over the 250 mm
    tyre base (:func:`_box_smoothed`). The car starts with the slope over the
    first ``min(11 m, length)``, interpolated linearly.
    """
    step = np.diff(x)
    smooth = _smoothing_count(float(np.median(step)), smooth_250mm) > 1
    ys = _box_smoothed(x, y) if smooth else y - y[0]
    init_m = min(INIT_LENGTH_M, float(x[-1] - x[0]))
    s0 = (np.interp(x[0] + init_m, x, ys) - ys[0]) / init_m
    z0 = np.array([s0, 0.0, s0, 0.0])
    A, B = golden_car_state_space()
    lam, V = np.linalg.eig(A)
    q = np.linalg.solve(V, B.astype(complex))
    w0 = np.linalg.solve(V, z0.astype(complex))
    g = V[0, :] - V[2, :]  # output row c V, c = [1, 0, -1, 0]
    dt = step / IRI_SPEED_M_S
    slope = np.diff(ys) / step  # constant slope of the linear profile over each step (m/m)
    rel = np.zeros(step.size, dtype=complex)
    for k in range(4):
        log_a = lam[k] * dt
        # P_i in the eigenbasis: (e^{lambda dt_i} - 1) / lambda * q, times the slope
        b = np.expm1(log_a) / lam[k] * q[k] * slope
        rel += g[k] * _first_order_scan(log_a, b, w0[k])
    return np.abs(rel.real)


def rectified_slope_irregular(distance_m, elevation_m, *, smooth_250mm: bool = True) -> np.ndarray:
    """Rectified suspension slope of the golden car over a profile at any spacing.

    Each step between samples is integrated exactly for the profile linear
    between them, ``Z_{i+1} = e^{A dx_i / v} Z_i + A^{-1} (e^{A dx_i / v} - I) B
    (y_{i+1} - y_i) / dx_i``, with no resampling; the car starts with
    ``Z0 = [s0, 0, s0, 0]``, ``s0`` the slope over the first 11 m (or over the
    whole profile when shorter). A profile whose median step is below 1/6 m
    is first averaged over the 250 mm tyre base (the samples within 0.125 m
    of each sample).

    Parameters
    ----------
    distance_m : array_like, shape (n,)
        Strictly increasing distance (m), spanning at least
        :data:`MIN_LENGTH_M`.
    elevation_m : array_like, shape (n,)
        Elevation (m).
    smooth_250mm : bool, keyword-only
        Average over the 250 mm tyre base below 1/6 m median step (ASTM
        E1926, default); ``False`` runs the car over the raw profile.

    Returns
    -------
    rs : ndarray, shape (n - 1,)
        ``|Z1 - Z3|`` (m/m) after each step; the IRI over steps ``dx_i`` is
        ``1000 * sum(rs_i dx_i) / sum(dx_i)`` (m/km).
    """
    x = _as_profile("distance_m", distance_m)
    y = _as_profile("elevation_m", elevation_m)
    if x.size != y.size or x.size < 2 or not np.all(np.diff(x) > 0):
        raise InputError(
            "distance_m and elevation_m must have equal lengths of at least 2 samples, the "
            "distance strictly increasing; such a profile is required.",
            parameter="distance_m",
        )
    _check_length(float(x[-1] - x[0]))
    return _rectified_slope_irregular(x, y, bool(smooth_250mm))
