"""Frequency response functions: analytic ones from a model, and FRF objects.

Analytic FRFs (method.md section 3), all vectorised over frequency with
batched solves and shaped like pyFRF, ``(response, input, frequency)``:

.. math::

    H_{uu}(\\omega) = (K - \\omega^2 M + j\\omega C)^{-1}, \\qquad
    H_{ur}(\\omega) = H_{uu}(\\omega)\\,(K_t + j\\omega C_t), \\qquad
    H_{yr}(\\omega) = (j\\omega)^n C_0 H_{ur}(\\omega),

``n = 0, 1, 2`` for displacement, velocity and acceleration outputs. The
time-shift combination for one wheel track (front wheel ahead by ``L / v``)
with numpy's FFT sign is

.. math::

    H_{yr1}(\\omega, v) = H_{yr}[:, 0](\\omega) + H_{yr}[:, 1](\\omega)\\,e^{j\\omega L / v}.

An :class:`FRF` is what calibration produces and estimation consumes: a
continuous function of frequency (sensors x 2 contacts) with its sensor
names, wheelbase, method, fitted band and a per-frequency quality measure.
Three representations share one interface ``response(freq_hz)``:
:class:`TabulatedResponse` (values on a grid, interpolated),
:class:`HermiteResponse` (the paper's cubic shape functions) and
:class:`ModalResponse` (common poles and residues, evaluated exactly).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .frf_info import CalibrationInfo
from .state_space import state_space
from .vehicle import DERIVATIVE_ORDER, Quantity, VehicleMatrices, derivative_order

__all__ = [
    "receptance",
    "contact_frf",
    "output_frf",
    "time_shift_frf",
    "FRF",
    "TabulatedResponse",
    "HermiteResponse",
    "ModalResponse",
    "model_frf",
]


#: The output quantity of each derivative order.
_QUANTITY_OF = {v: k for k, v in DERIVATIVE_ORDER.items()}


def _omega(freq_hz) -> np.ndarray:
    return 2 * np.pi * np.atleast_1d(np.asarray(freq_hz, dtype=float))


def _dynamic_stiffness(matrices: VehicleMatrices, freq_hz) -> tuple[np.ndarray, np.ndarray]:
    """The dynamic stiffness ``Z(w) = K - w^2 M + j w C`` at each frequency.

    Parameters
    ----------
    matrices : VehicleMatrices
        The vehicle.
    freq_hz : array_like, shape (n_freq,)
        Frequencies (Hz).

    Returns
    -------
    w : ndarray, shape (n_freq, 1, 1)
        The angular frequencies (rad/s), shaped to broadcast over matrices.
    Z : ndarray, shape (n_freq, n_dof, n_dof), complex
        ``Z`` per frequency (N/m).
    """
    w = _omega(freq_hz)[:, None, None]
    return w, matrices.K - w**2 * matrices.M + 1j * w * matrices.C


def receptance(matrices: VehicleMatrices, freq_hz) -> np.ndarray:
    """Receptance ``Huu = (K - w^2 M + j w C)^-1`` (m/N, rad/N).

    Parameters
    ----------
    matrices : VehicleMatrices
        The vehicle.
    freq_hz : array_like, shape (n_freq,)
        Frequencies (Hz).

    Returns
    -------
    Huu : ndarray, shape (n_dof, n_dof, n_freq), complex
        Response of each DOF to a unit force on each DOF.
    """
    _, Z = _dynamic_stiffness(matrices, freq_hz)  # (nf, n, n)
    eye = np.broadcast_to(np.eye(matrices.n_dof), Z.shape)
    return np.moveaxis(np.linalg.solve(Z, eye), 0, -1)


def contact_frf(matrices: VehicleMatrices, freq_hz) -> np.ndarray:
    """Displacement of every DOF per unit road displacement at each contact.

    ``Hur(w) = (K - w^2 M + j w C)^-1 (Kt + j w Ct)``, one batched solve.

    Parameters
    ----------
    matrices : VehicleMatrices
        The vehicle.
    freq_hz : array_like, shape (n_freq,)
        Frequencies (Hz).

    Returns
    -------
    Hur : ndarray, shape (n_dof, n_contact, n_freq), complex
        At ``w = 0`` this is the static gain ``K^-1 Kt``.
    """
    w, Z = _dynamic_stiffness(matrices, freq_hz)
    F = matrices.Kt + 1j * w * matrices.Ct
    return np.moveaxis(np.linalg.solve(Z, F), 0, -1)


def output_frf(
    matrices: VehicleMatrices,
    freq_hz,
    sensors: tuple[str, ...] | list[str] | None = None,
    quantity: Quantity = "acceleration",
) -> np.ndarray:
    """Sensor response per unit road displacement, ``Hyr = (j w)^n C0 Hur``.

    Parameters
    ----------
    matrices : VehicleMatrices
        The vehicle.
    freq_hz : array_like, shape (n_freq,)
        Frequencies (Hz).
    sensors : sequence of str, optional
        Sensor names (rows of ``C0``); all of the vehicle's when omitted.
    quantity : {"displacement", "velocity", "acceleration"}
        Output quantity; the acceleration FRF is in s^-2 (m/s^2 per m). A
        sensor with a quantity of its own (``VehicleMatrices.quantities``,
        a gyroscope's rate: ``n = 1``, rad/s per m) keeps it.

    Returns
    -------
    Hyr : ndarray, shape (q, n_contact, n_freq), complex
        Response of each sensor per metre of road at each contact.
    """
    derivative_order(quantity)
    names = tuple(matrices.sensors) if sensors is None else tuple(sensors)
    C0 = matrices.output_matrix(names)
    orders = matrices.derivative_orders(names, quantity)
    Hur = contact_frf(matrices, freq_hz)
    jw = 1j * _omega(freq_hz)
    if orders.size == 0 or np.all(orders == orders[0]):  # one quantity: the scalar power
        return np.einsum("qd,dcf->qcf", C0, Hur) * jw ** derivative_order(
            quantity if orders.size == 0 else _QUANTITY_OF[int(orders[0])]
        )
    return np.einsum("qd,dcf->qcf", C0, Hur) * jw ** orders[:, None, None]


def time_shift_frf(Hyr: np.ndarray, freq_hz, wheelbase_m: float, speed_m_s: float) -> np.ndarray:
    """Combine the two contacts into one wheel track: ``Hyr1(w, v)``.

    ``Hyr1 = Hyr[:, 0] + Hyr[:, 1] exp(j w L / v)`` (method.md section 3):
    the front wheel meets a road point ``t0 = L / v`` before the rear one,
    so ``R2 = exp(j w t0) R1``. ``v`` is signed; reversing makes ``t0 < 0``.

    Parameters
    ----------
    Hyr : ndarray, shape (q, 2, n_freq)
        Response per unit road at the rear and the front contact.
    freq_hz : array_like, shape (n_freq,)
        Frequencies (Hz).
    wheelbase_m : float
        Distance ``L`` between the contacts (m).
    speed_m_s : float
        Signed, non-zero (m/s).

    Returns
    -------
    Hyr1 : ndarray, shape (q, n_freq), complex
        Response per unit road of the rear wheel's track.
    """
    if not np.isfinite(speed_m_s) or speed_m_s == 0:
        raise InputError(
            f"Speed {speed_m_s!r} m/s cannot be used; a finite non-zero speed is required.",
            parameter="speed_m_s",
        )
    t0_s = wheelbase_m / speed_m_s
    return Hyr[:, 0, :] + Hyr[:, 1, :] * np.exp(1j * _omega(freq_hz) * t0_s)


# --------------------------------------------------------------------------
# FRF representations


@dataclass(frozen=True, eq=False)
class TabulatedResponse:
    """FRF values on a frequency grid, interpolated linearly in real and imaginary parts.

    Outside the grid the response is zero (unknown). ``values`` has shape
    (q, 2, n_freq).
    """

    freq_hz: np.ndarray
    values: np.ndarray
    kind: str = field(default="tabulated", init=False)

    def response(self, freq_hz) -> np.ndarray:
        """The tabulated values interpolated to ``freq_hz`` (zero outside the grid).

        Parameters
        ----------
        freq_hz : array_like, shape (n_freq,)
            Frequencies (Hz).

        Returns
        -------
        ndarray, shape (q, 2, n_freq), complex
            The FRF (s^-2).
        """
        f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
        flat = self.values.reshape(-1, self.values.shape[-1])
        out = np.empty((flat.shape[0], f.size), dtype=complex)
        for i, row in enumerate(flat):  # q * 2 rows, each a vectorised np.interp
            out[i] = np.interp(f, self.freq_hz, row.real, left=0, right=0) + 1j * np.interp(
                f, self.freq_hz, row.imag, left=0, right=0
            )
        return out.reshape(self.values.shape[:-1] + (f.size,))


def hermite_basis(freq_hz, nodes_hz: np.ndarray) -> np.ndarray:
    """The paper's shape functions (Eq. 21-22) evaluated at ``freq_hz``.

    Node ``i`` carries a value function ``N_{2i-1}`` and a slope function
    ``N_{2i}``: the cubic Hermite basis of a beam element. With the local
    coordinate ``xi`` of an element running from its left to its right node,

    - value, left node: ``1 - 3 xi^2 + 2 xi^3``; right node: ``xi^2 (3 - 2 xi)`` (Eq. 21);
    - slope, left node: ``xi (1 - xi)^2``; right node: ``-xi^2 (1 - xi)``.

    Eq. 22 as printed gives both slope pieces a minus sign, which makes the
    slope at a node jump from +1 to -1 (a kink the paper's beam analogy does
    not have); the consistent signs above span the C1 cubic splines the
    method describes. Slope functions are dimensionless, as Eq. 22 writes
    them, in units of the mean element length ``(nodes[-1] - nodes[0]) /
    (n_nodes - 1)``: on an element of length ``d`` both slope pieces are
    scaled by ``d / mean``, so that a slope coefficient means the same slope
    on both sides of its node. With equal elements (the paper's) the factor
    is 1 and the functions are Eq. 22's; without it, unequal neighbouring
    elements would put a kink at the node and a cubic could not be fitted
    exactly.

    Parameters
    ----------
    freq_hz : array_like, shape (n_freq,)
        Frequencies (Hz).
    nodes_hz : array_like, shape (n_nodes,)
        The nodes (Hz), at least two, strictly increasing.

    Returns
    -------
    N : ndarray, shape (n_freq, 2 * n_nodes)
        Zero outside ``[nodes_hz[0], nodes_hz[-1]]``.
    """
    f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    nodes = np.asarray(nodes_hz, dtype=float)
    n_nodes = nodes.size
    if nodes.ndim != 1 or n_nodes < 2 or not np.all(np.diff(nodes) > 0):
        raise InputError("Hermite nodes must be at least 2 strictly increasing frequencies (Hz).")
    N = np.zeros((f.size, 2 * n_nodes))
    rows, e, xi, scale = _element_coordinates(f, nodes)
    N[rows, 2 * e] = 1 - 3 * xi**2 + 2 * xi**3  # Eq. 21, right of node e
    N[rows, 2 * e + 1] = scale * xi * (1 - xi) ** 2  # Eq. 22, right of node e
    N[rows, 2 * (e + 1)] = xi**2 * (3 - 2 * xi)  # Eq. 21, left of node e+1
    N[rows, 2 * (e + 1) + 1] = -scale * xi**2 * (1 - xi)  # Eq. 22, left of node e+1
    return N


def _element_coordinates(
    freq_hz: np.ndarray, nodes_hz: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Where each frequency inside the nodes lies: its element and local coordinate.

    For ``f`` in element ``e`` (``nodes[e] <= f < nodes[e + 1]``, the last
    node in the last element), ``xi = (f - nodes[e]) / d_e`` with
    ``d_e = nodes[e + 1] - nodes[e]``, and the slope functions' scale
    ``d_e / mean(d)`` (see :func:`hermite_basis`).

    Parameters
    ----------
    freq_hz : ndarray, shape (n_freq,)
        Frequencies (Hz).
    nodes_hz : ndarray, shape (n_nodes,)
        The nodes (Hz), at least two, strictly increasing (checked by the caller).

    Returns
    -------
    rows : ndarray of int, shape (n_inside,)
        Indices of the frequencies in ``[nodes[0], nodes[-1]]``.
    e : ndarray of int, shape (n_inside,)
        Their elements.
    xi : ndarray, shape (n_inside,)
        Their local coordinates, in [0, 1].
    scale : ndarray, shape (n_inside,)
        Their elements' length over the mean element length.
    """
    f, nodes = freq_hz, nodes_hz
    n_nodes = nodes.size
    inside = (f >= nodes[0]) & (f <= nodes[-1])
    e = np.clip(np.searchsorted(nodes, f, side="right") - 1, 0, n_nodes - 2)[inside]
    width = nodes[e + 1] - nodes[e]
    xi = (f[inside] - nodes[e]) / width
    scale = width / ((nodes[-1] - nodes[0]) / (n_nodes - 1))  # slope unit: the mean element
    return np.nonzero(inside)[0], e, xi, scale


@dataclass(frozen=True, eq=False)
class HermiteResponse:
    """FRF as cubic Hermite shape functions over nodes (paper Eq. 23).

    ``coefficients`` has shape (q, 2, 2 * n_nodes), complex: the real part
    holds the coefficients fitted to the real part of the FRF, the
    imaginary part those of the imaginary part. Zero outside the nodes.
    """

    nodes_hz: np.ndarray
    coefficients: np.ndarray
    kind: str = field(default="hermite", init=False)

    def response(self, freq_hz) -> np.ndarray:
        """The shape functions times their coefficients at ``freq_hz`` (Eq. 23).

        Parameters
        ----------
        freq_hz : array_like, shape (n_freq,)
            Frequencies (Hz).

        Returns
        -------
        ndarray, shape (q, 2, n_freq), complex
            The FRF (s^-2), zero outside the nodes.
        """
        N = hermite_basis(freq_hz, self.nodes_hz)
        return np.einsum("qcj,fj->qcf", self.coefficients, N)


@dataclass(frozen=True, eq=False)
class ModalResponse:
    """FRF as common poles with residues: a rational function of frequency.

    .. math::

        H_{ur}(s) = \\sum_k \\frac{R_k}{s - p_k} + \\frac{\\bar R_k}{s - \\bar p_k},
        \\qquad H_{yr}(s) = s^n H_{ur}(s), \\quad s = j\\omega,

    with ``n`` = 2 for accelerations. ``poles_rad_s`` (n_modes,) are the
    poles in the upper half plane, ``residues`` (q, 2, n_modes) complex.
    """

    poles_rad_s: np.ndarray
    residues: np.ndarray
    derivative_order: int = 2
    kind: str = field(default="modal", init=False)

    def response(self, freq_hz) -> np.ndarray:
        """The pole-residue sum at ``freq_hz``.

        Parameters
        ----------
        freq_hz : array_like, shape (n_freq,)
            Frequencies (Hz).

        Returns
        -------
        ndarray, shape (q, 2, n_freq), complex
            The FRF (s^-2 for accelerations).
        """
        s = 1j * _omega(freq_hz)
        p = self.poles_rad_s[:, None]
        g = 1.0 / (s - p)  # (n_modes, nf)
        gc = 1.0 / (s - np.conj(p))
        H = np.einsum("qck,kf->qcf", self.residues, g) + np.einsum(
            "qck,kf->qcf", np.conj(self.residues), gc
        )
        return H * s**self.derivative_order

    def static_gain(self) -> np.ndarray:
        """Displacement FRF at zero frequency, ``Hur(0) = -sum 2 Re(R_k / p_k)``."""
        return -2.0 * np.real(self.residues / self.poles_rad_s).sum(axis=-1)


@dataclass(frozen=True, eq=False)
class ModelResponse:
    """FRF computed exactly from a vehicle's matrices (the 'exact' FRF)."""

    matrices: VehicleMatrices
    sensors: tuple[str, ...]
    kind: str = field(default="model", init=False)

    def response(self, freq_hz) -> np.ndarray:
        """``Hyr`` by the modal expansion of the state-space form (exact, cheap per bin).

        With ``A = [[0, I], [-M^-1 K, -M^-1 C]] = V diag(lambda) V^-1``,
        ``Hur(s) = sum_j V[:n, j] (V^-1 [j, n:] M^-1 (Kt + s Ct)) / (s - lambda_j)``;
        one eigen-decomposition instead of a linear solve per bin.

        Parameters
        ----------
        freq_hz : array_like, shape (n_freq,)
            Frequencies (Hz).

        Returns
        -------
        ndarray, shape (q, 2, n_freq), complex
            The acceleration FRF (s^-2); a rate sensor's row ``s Hur`` (s^-1 rad/m).
        """
        s = 1j * _omega(freq_hz)
        right_k, right_c, lam = self._modes()
        g = 1.0 / (s[None, :] - lam[:, None])  # (2n, nf)
        H = np.einsum("qjc,jf->qcf", right_k, g) + np.einsum("qjc,jf->qcf", right_c, g * s)
        orders = self.matrices.derivative_orders(self.sensors)
        if np.all(orders == 2):
            return H * s**2
        return H * s ** orders[:, None, None]

    def _modes(self):
        cached = self.__dict__.get("_mode_cache")
        if cached is None:
            m = self.matrices
            n = m.n_dof
            system = state_space(m)
            lam, V = np.linalg.eig(system.A)
            W = np.linalg.inv(V)[:, n:] @ system.mass_inv  # (2n, n_dof)
            C0 = m.output_matrix(self.sensors)
            left = C0 @ V[:n, :]  # (q, 2n)
            right_k = left[:, :, None] * (W @ m.Kt)[None, :, :]  # (q, 2n, n_c)
            right_c = left[:, :, None] * (W @ m.Ct)[None, :, :]
            cached = (right_k, right_c, lam)
            object.__setattr__(self, "_mode_cache", cached)
        return cached


@dataclass(frozen=True, eq=False)
class FRF:
    """An acceleration FRF from road displacement at two contacts.

    Attributes
    ----------
    sensors : tuple of str
        Names of the q responses, in the order of the first axis.
    wheelbase_m : float
        Distance between the two contacts (m).
    method : str
        How it was obtained (``"direct"``, ``"shape"``, ``"modal"``, ``"exact"``).
    band_hz : tuple of float
        Band over which it was fitted and is trusted; estimation uses it no
        further.
    model : TabulatedResponse, HermiteResponse, ModalResponse or ModelResponse
        The representation; any object with ``response(freq_hz)``.
    quality_freq_hz, quality : ndarray
        A per-frequency quality measure on a grid: the multiple coherence
        ``1 - |residual|^2 / |Y|^2`` of the fit, summed over sensors and
        tests (1 = perfect).
    noise_std_m_s2 : dict of str to float
        Sensor noise estimated during calibration (m/s^2), when known.
    info : roadfrf.model.frf_info.CalibrationInfo
        What the calibration recorded (speeds used, the hump, the fit, its
        verdict, ...), one typed field each; given as a dict (a .frf file's
        ``info``), it is made one.
    contacts : tuple of str
        Names of the road inputs, in the order of the second axis:
        ``("rear", "front")`` for a half car; a full car's
        ``("rear_left", "rear_right", "front_left", "front_right")``
        (:mod:`roadfrf.estimation.tracks` inverts it for two wheel paths).
    covariance : roadfrf.calibration.uncertainty.ParameterCovariance or None
        The calibrated model's parameters and their covariance, when the
        calibration gives one (the half car's fit); ``None`` for an exact
        model or a calibration without one. An estimate's posterior carries
        it into its intervals (:mod:`roadfrf.calibration.uncertainty`).
    """

    sensors: tuple[str, ...]
    wheelbase_m: float
    method: str
    band_hz: tuple[float, float]
    model: object
    quality_freq_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    quality: np.ndarray = field(default_factory=lambda: np.zeros(0))
    noise_std_m_s2: dict = field(default_factory=dict)
    info: CalibrationInfo = field(default_factory=CalibrationInfo)
    contacts: tuple[str, ...] = ("rear", "front")
    covariance: object | None = None

    def __post_init__(self) -> None:
        if not (np.isfinite(self.wheelbase_m) and self.wheelbase_m > 0):
            raise InputError(
                f"Wheelbase {self.wheelbase_m!r} m is not usable; a value > 0 is required."
            )
        object.__setattr__(self, "sensors", tuple(self.sensors))
        object.__setattr__(self, "contacts", tuple(str(c) for c in self.contacts))
        object.__setattr__(self, "band_hz", (float(self.band_hz[0]), float(self.band_hz[1])))
        object.__setattr__(self, "info", CalibrationInfo.of(self.info))

    def response(self, freq_hz, sensors: tuple[str, ...] | list[str] | None = None) -> np.ndarray:
        """``Hyr`` at ``freq_hz`` for the named sensors (all when ``None``).

        Parameters
        ----------
        freq_hz : array_like, shape (n_freq,)
            Frequencies (Hz).
        sensors : sequence of str, optional
            Which sensors, in the order wanted; all of the FRF's by default.

        Returns
        -------
        ndarray, shape (q, 2, n_freq), complex
            The acceleration FRF (s^-2) per unit road at the rear and front contact.
        """
        H = self.model.response(freq_hz)
        if sensors is None:
            return H
        return H[self.sensor_index(sensors)]

    def sensor_index(self, sensors) -> list[int]:
        """Positions of the named sensors; unknown names raise InputError.

        Parameters
        ----------
        sensors : sequence of str
            Sensor names.

        Returns
        -------
        list of int
            Their indices along the FRF's first axis.
        """
        missing = [s for s in sensors if s not in self.sensors]
        if missing:
            raise InputError(
                f"Sensor {missing[0]!r} is not in the FRF; it has {', '.join(self.sensors)}."
            )
        return [self.sensors.index(s) for s in sensors]

    def track_response(self, freq_hz, speed_m_s: float, sensors=None) -> np.ndarray:
        """``Hyr1(w, v)`` for one wheel track at a signed speed (:func:`time_shift_frf`).

        Parameters
        ----------
        freq_hz : array_like, shape (n_freq,)
            Frequencies (Hz).
        speed_m_s : float
            Signed, non-zero speed (m/s).
        sensors : sequence of str, optional
            Which sensors; all of the FRF's by default.

        Returns
        -------
        ndarray, shape (q, n_freq), complex
            Response per unit road of the rear wheel's track (s^-2).
        """
        return time_shift_frf(self.response(freq_hz, sensors), freq_hz, self.wheelbase_m, speed_m_s)


def model_frf(matrices: VehicleMatrices, wheelbase_m: float, sensors=None) -> FRF:
    """The exact FRF of a known vehicle wrapped as an :class:`FRF` (method ``"exact"``).

    Parameters
    ----------
    matrices : VehicleMatrices
        The vehicle.
    wheelbase_m : float
        Distance between the two contacts (m).
    sensors : sequence of str, optional
        Which sensors; all of the vehicle's by default.

    Returns
    -------
    FRF
        Evaluated exactly at any frequency (:class:`ModelResponse`).
    """
    names = tuple(matrices.sensors) if sensors is None else tuple(sensors)
    matrices.output_matrix(names)
    contacts = ("rear", "front") if matrices.n_contact == 2 else matrices.contact_names
    return FRF(
        sensors=names,
        wheelbase_m=wheelbase_m,
        method="exact",
        band_hz=(0.0, np.inf),
        model=ModelResponse(matrices, names),
        contacts=contacts,
    )
