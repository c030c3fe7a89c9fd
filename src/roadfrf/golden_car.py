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
250 mm (the tyre footprint; ``0.25 / dx`` samples, so none from about 0.17 m
spacing up, as in Sayers' program), and the car starts with both masses on
the profile, moving with the slope of its first 11 m, ``Z0 = [s0, 0, s0, 0]``
with ``s0 = (y(11 m) - y(0)) / 11 m``, as the standard prescribes. The
recursion is linear, so it runs as four first-order ``lfilter`` passes in the
eigenbasis of ``S`` rather than a Python loop over samples.

:func:`rectified_slope` is the car's response to a uniform profile; the IRI
of a profile in segments, with its gaps, is :func:`roadfrf.roughness.iri`.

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
    "golden_car_state_space",
    "transition_matrices",
    "rectified_slope",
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
