"""The first-order (state-space) form of a vehicle, and its modes.

:func:`state_space` is the one place the first-order form ``x' = A x + B w``
of ``M u'' + C u' + K u = Kt r + Ct r'`` is built, in one of the
realisations of :data:`STATES` (the modes, the exact FRF and the simulators
use it); :class:`StateSpace` holds it with the output rows of sensors
measuring a displacement, velocity or acceleration. :func:`modes` gives the
undamped modes of ``K phi = omega^2 M phi`` and the damped poles, the
eigenvalues of the state matrix.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.linalg

from ..limits import check_option
from .vehicle import Quantity, VehicleMatrices, derivative_order

__all__ = [
    "STATES",
    "StateSpace",
    "state_space",
    "Modes",
    "modes",
]


State = Literal["velocity", "momentum"]

#: Realisations :func:`state_space` can build.
STATES = ("velocity", "momentum")


@dataclass(frozen=True, eq=False)
class StateSpace:
    """First-order form ``x' = A x + B w`` of ``M u'' + C u' + K u = Kt r + Ct r'``.

    The input ``w = [r, r']`` stacks the road displacement at the contacts
    and its rate (``2 n_contact`` rows). :func:`state_space` builds one of
    two realisations of the same system:

    ``"velocity"``
        ``x = [u, u']``; ``A = [[0, I], [-M^-1 K, -M^-1 C]]``,
        ``B = [[0, 0], [M^-1 Kt, M^-1 Ct]]``.
    ``"momentum"``
        ``x = [u, p]`` with ``p = M u' - Ct r``, which keeps ``r'`` out of
        the state equation: ``u' = M^-1 p + M^-1 Ct r``,
        ``p' = -K u - C M^-1 p + (Kt - C M^-1 Ct) r``, so
        ``A = [[0, M^-1], [-K, -C M^-1]]``,
        ``B = [[M^-1 Ct, 0], [Kt - C M^-1 Ct, 0]]``.

    Attributes
    ----------
    A : ndarray, shape (2 n_dof, 2 n_dof)
        State matrix (read-only).
    B : ndarray, shape (2 n_dof, 2 n_contact)
        Input matrix for ``w = [r, r']`` (read-only).
    velocity_x, velocity_w : ndarray, shapes (n_dof, 2 n_dof) and (n_dof, 2 n_contact)
        The DOF velocities ``u' = velocity_x x + velocity_w w`` (read-only).
    mass_inv : ndarray, shape (n_dof, n_dof)
        ``M^-1`` (read-only), the one inverse every block above is built from.
    matrices : VehicleMatrices
        The system it was built from.
    state : {"velocity", "momentum"}
        Which realisation.
    """

    A: np.ndarray
    B: np.ndarray
    velocity_x: np.ndarray
    velocity_w: np.ndarray
    mass_inv: np.ndarray
    matrices: VehicleMatrices
    state: State

    def output(self, C0, quantity: Quantity = "acceleration") -> tuple[np.ndarray, np.ndarray]:
        """Output rows ``y = Cy x + Dy w`` of sensors ``C0`` measuring a quantity.

        ``y = C0 u``, ``C0 u'`` or ``C0 u''`` with the acceleration from
        equilibrium, ``u'' = M^-1 (Kt r + Ct r' - C u' - K u)``.

        Parameters
        ----------
        C0 : array_like, shape (q, n_dof)
            Sensor rows, as :meth:`VehicleMatrices.output_matrix` gives them.
        quantity : {"displacement", "velocity", "acceleration"}
            What the sensors measure.

        Returns
        -------
        Cy : ndarray, shape (q, 2 n_dof)
            Rows on the state.
        Dy : ndarray, shape (q, 2 n_contact)
            Direct rows on the input ``w = [r, r']``.
        """
        order = derivative_order(quantity)
        C0 = np.asarray(C0, dtype=float)
        mat = self.matrices
        n = mat.n_dof
        displacement_x = np.hstack([np.eye(n), np.zeros((n, n))])
        if order == 0:
            return C0 @ displacement_x, np.zeros((C0.shape[0], self.B.shape[1]))
        if order == 1:
            return C0 @ self.velocity_x, C0 @ self.velocity_w
        acc_x = -self.mass_inv @ (mat.K @ displacement_x + mat.C @ self.velocity_x)
        acc_w = self.mass_inv @ (np.hstack([mat.Kt, mat.Ct]) - mat.C @ self.velocity_w)
        return C0 @ acc_x, C0 @ acc_w


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def state_space(matrices: VehicleMatrices, state: State = "velocity") -> StateSpace:
    """First-order form of a vehicle's equations of motion (see :class:`StateSpace`).

    Parameters
    ----------
    matrices : VehicleMatrices
        The second-order system.
    state : {"velocity", "momentum"}
        ``x = [u, u']`` (the modes, the exact FRF and Newmark use it) or
        ``x = [u, M u' - Ct r]`` (the first-order hold, whose input then has
        no rate in the state equation).

    Returns
    -------
    StateSpace
        Read-only ``A``, ``B`` and the velocity map, for input ``w = [r, r']``.

    Raises
    ------
    InputError
        For an unknown ``state``; the message lists the allowed ones.
    """
    check_option("state", state, STATES)
    n, nc = matrices.n_dof, matrices.n_contact
    M_inv = np.linalg.inv(matrices.M)
    zeros, eye = np.zeros((n, n)), np.eye(n)
    if state == "velocity":
        A = np.block([[zeros, eye], [-M_inv @ matrices.K, -M_inv @ matrices.C]])
        B = np.vstack([np.zeros((n, 2 * nc)), M_inv @ np.hstack([matrices.Kt, matrices.Ct])])
        velocity_x = np.hstack([zeros, eye])
        velocity_w = np.zeros((n, 2 * nc))
    else:
        A = np.block([[zeros, M_inv], [-matrices.K, -matrices.C @ M_inv]])
        B_r = np.vstack([M_inv @ matrices.Ct, matrices.Kt - matrices.C @ M_inv @ matrices.Ct])
        B = np.hstack([B_r, np.zeros((2 * n, nc))])  # the state does not see r'
        velocity_x = np.hstack([zeros, M_inv])
        velocity_w = np.hstack([M_inv @ matrices.Ct, np.zeros((n, nc))])
    return StateSpace(
        A=_frozen(A),
        B=_frozen(B),
        velocity_x=_frozen(velocity_x),
        velocity_w=_frozen(velocity_w),
        mass_inv=_frozen(M_inv),
        matrices=matrices,
        state=state,
    )


@dataclass(frozen=True, eq=False)
class Modes:
    """Modal properties of a vehicle.

    Attributes
    ----------
    natural_freq_hz : ndarray, shape (n_dof,)
        Undamped natural frequencies, from ``K phi = omega^2 M phi``.
    shapes : ndarray, shape (n_dof, n_dof)
        Undamped mode shapes as columns, mass normalised (``phi^T M phi = I``).
    damped_freq_hz : ndarray, shape (n_dof,)
        ``|s| / 2 pi`` of the damped poles ``s`` (upper half plane), sorted.
    damping_ratio : ndarray, shape (n_dof,)
        ``-Re(s) / |s|`` of the same poles.
    poles_rad_s : ndarray, shape (n_dof,)
        The damped poles with positive imaginary part (rad/s).
    """

    natural_freq_hz: np.ndarray
    shapes: np.ndarray
    damped_freq_hz: np.ndarray
    damping_ratio: np.ndarray
    poles_rad_s: np.ndarray


def modes(matrices: VehicleMatrices) -> Modes:
    """Undamped and damped modes of ``M u'' + C u' + K u = 0``.

    Undamped: the generalized symmetric eigenproblem ``K phi = omega^2 M phi``.
    Damped: eigenvalues ``s`` of the state matrix
    ``A = [[0, I], [-M^-1 K, -M^-1 C]]`` of :func:`state_space`; natural
    frequency ``|s| / 2 pi`` and damping ratio ``-Re(s) / |s|``. Overdamped
    modes (real poles) are reported with their ``|s|`` and a damping ratio
    of 1, each pair once.

    Parameters
    ----------
    matrices : VehicleMatrices
        The vehicle.

    Returns
    -------
    Modes
        Frequencies (Hz), mass-normalised shapes, damping ratios and poles.
    """
    omega2, phi = scipy.linalg.eigh(matrices.K, matrices.M)
    s = np.linalg.eigvals(state_space(matrices).A)
    upper = s[s.imag > 1e-9 * np.abs(s).max()]
    real = np.sort(s[np.abs(s.imag) <= 1e-9 * np.abs(s).max()].real)
    # A real pair (overdamped mode) is reported once, by its geometric mean |s|.
    pairs = [complex(-np.sqrt(real[i] * real[i + 1]), 0.0) for i in range(0, len(real) - 1, 2)]
    poles = np.concatenate([upper, np.array(pairs, dtype=complex)])
    poles = poles[np.argsort(np.abs(poles))]
    return Modes(
        natural_freq_hz=np.sqrt(np.clip(omega2, 0.0, None)) / (2 * np.pi),
        shapes=phi,
        damped_freq_hz=np.abs(poles) / (2 * np.pi),
        damping_ratio=np.clip(-poles.real / np.abs(poles), 0.0, 1.0),
        poles_rad_s=poles,
    )
