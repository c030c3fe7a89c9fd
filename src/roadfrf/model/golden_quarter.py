"""The golden quarter car of the IRI (ASTM E1926): its parameters and its response to a profile.

Per unit sprung mass,

.. math::

    \\ddot z_s = -k_2 (z_s - z_u) - c (\\dot z_s - \\dot z_u), \\qquad
    \\mu \\ddot z_u = k_2 (z_s - z_u) + c (\\dot z_s - \\dot z_u) - k_1 (z_u - y),

driven at 80 km/h; :mod:`roadfrf.assessment.golden_car` steps it along a
profile. :func:`slope_response` is its frequency response: the suspension's
rate over the speed (the rectified slope before rectifying) per metre of a
profile's sinusoid,

.. math::

    H(n) = (e_1 - e_3)^T (i \\omega I - A)^{-1} B \\,/\\, V,
    \\qquad \\omega = 2 \\pi n V,

so that a profile of one-sided PSD ``G_d(n)`` gives the slope a variance
``int |H(n)|^2 G_d(n) dn``, to which a Gaussian profile's IRI is
proportional (``E|x| = sqrt(2 / pi) sigma``).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "GOLDEN_CAR_K1_PER_S2",
    "GOLDEN_CAR_K2_PER_S2",
    "GOLDEN_CAR_C_PER_S",
    "GOLDEN_CAR_MU",
    "IRI_SPEED_M_S",
    "golden_car_state_space",
    "slope_response",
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


def slope_response(n_cycles_m) -> np.ndarray:
    """The golden car's rectified-slope response ``H(n)`` to a profile's sinusoid (m/m per m).

    Parameters
    ----------
    n_cycles_m : array_like
        Spatial frequencies (cycles/m).

    Returns
    -------
    ndarray, complex
        ``H(n)`` (1/m).
    """
    A, B = golden_car_state_space()
    n = np.asarray(n_cycles_m, dtype=float)
    w = 2 * np.pi * n.ravel() * IRI_SPEED_M_S
    eye = np.eye(4)
    states = np.linalg.solve(
        1j * w[:, None, None] * eye - A, np.broadcast_to(B, (w.size, 4))[..., None]
    )
    h = (states[:, 1, 0] - states[:, 3, 0]) / IRI_SPEED_M_S  # (z_s' - z_u') / V
    return h.reshape(n.shape)
