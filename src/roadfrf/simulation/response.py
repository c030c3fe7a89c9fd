"""Time responses of a vehicle to road inputs, and sensor noise.

Two schemes, chosen by name from :data:`SCHEMES`:

``"newmark"``
    Newmark-beta with average acceleration (gamma = 1/2, beta = 1/4), as the
    paper uses. On the state ``x = [u, u']`` it is exactly the trapezoidal
    rule ``x_{k+1} = x_k + h/2 (f_k + f_{k+1})``, i.e. the bilinear (Tustin)
    transform ``x_{k+1} = Ad x_k + B (F_k + F_{k+1})`` with
    ``Ad = (I - A h/2)^-1 (I + A h/2)``, ``B = (I - A h/2)^-1 B_c h/2``.
``"foh"``
    The exact discretisation for inputs linear between samples (first-order
    hold): ``x_{k+1} = Phi x_k + (G1 - G2) r_k + G2 r_{k+1}`` from one block
    matrix exponential. Its only error is the road's curvature between
    samples; with ``oversample`` the input is evaluated on a finer grid.

Both are linear recursions, run here at compiled speed: ``Ad`` is
diagonalised once, each complex mode ``xi_{k+1} = lambda xi_k + e_k`` is one
first-order :func:`scipy.signal.lfilter`, and the outputs are linear
combinations of the modes (one per conjugate pair). A plain step-by-step
Newmark (:func:`newmark_step_by_step`) is kept as the reference it is tested
against.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.linalg
import scipy.signal

from ..errors import InputError
from ..model.roads import RoadSeries, hump_contacts, hump_duration_s, level_ends
from ..model.vehicle import Quantity, VehicleMatrices, state_space
from ..records import Diagnostics, Profile, Recording

__all__ = [
    "SCHEMES",
    "NEWMARK",
    "simulate_response",
    "newmark_step_by_step",
    "add_noise",
    "simulate_hump",
    "simulate_drive",
]

Scheme = Literal["newmark", "foh"]

#: Newmark parameters (gamma, beta) by name; only the average-acceleration
#: member is unconditionally stable and second order, the paper's choice.
NEWMARK = {"average": (0.5, 0.25)}
SCHEMES = ("newmark", "foh")
#: Factor of the finer grid a full car's drive is computed on. At the
#: recording's own rate the ``"foh"`` scheme's one error, the road's
#: curvature between samples, reaches the axles' accelerations through the
#: tyre directly: ``k_t / m_u h^2 / 12`` of them at every frequency, 0.27 %
#: too little for :class:`roadfrf.model.vehicle.FullCar` at 400 Hz, which biased
#: the IRI of its estimated wheel paths by 0.1 %, as much as their 90 %
#: intervals are wide. Eight times finer it is 0.004 % (0.003 % at 2 Hz,
#: measured against the exact FRF).
DRIVE_OVERSAMPLE = 8


@dataclass(frozen=True, eq=False)
class _DiscreteSystem:
    """``x_{k+1} = Ad x_k + B0 w_k + B1 w_{k+1}``, ``y_k = Cy x_k + Dy w_k``."""

    Ad: np.ndarray
    B0: np.ndarray
    B1: np.ndarray
    Cy: np.ndarray
    Dy: np.ndarray

    def run(self, w: np.ndarray, *, block: int = 16384) -> np.ndarray:
        """Response to inputs ``w`` (m, n) from a zero state ``x_0 = 0``, shape (q, n).

        Modal form: ``Ad = V diag(lambda) V^-1``, and ``xi = V^-1 x`` obeys
        ``xi_k = lambda xi_{k-1} + b1 w_k + b0 w_{k-1}`` (``b = V^-1 B``)
        for ``k >= 1``, ``xi_0 = 0``. One mode of each conjugate pair is
        kept; its partner contributes the complex conjugate, hence
        ``y = Re(sum_j g_j c_j xi_j) + Dy w`` with ``c = Cy V``, ``g_j = 2``
        for a pair and 1 for a real mode.

        Each mode is one real recursion over the input rows, so no complex
        copy of the input is made: with ``D_j(z) = 1 + a1 z^-1 + a2 z^-2 =
        (1 - lambda z^-1)(1 - conj(lambda) z^-1)``,
        ``xi_j = (b1 + b0 z^-1)(1 - conj(lambda) z^-1) P_j`` and
        ``P_j = w / D_j`` (one :func:`scipy.signal.lfilter` call per mode).
        The tap ``P_j(k-2)`` is replaced using the recursion itself,
        ``a2 P(k-2) = w_k - P_k - a1 P(k-1)``, so the outputs are one matrix
        product over the stacked ``P`` plus a direct term. Filtering from
        rest gives ``xi_0 = b1 w_0``; that impulse, ``lambda^k b1 w_0``, is
        subtracted over the samples where it has not decayed below rounding.

        The record is processed in blocks of ``block`` samples, the filter
        states carried across: the working arrays then stay in cache and
        are reused instead of being allocated afresh at full length (which
        costs more than the arithmetic).
        """
        lam, V = np.linalg.eig(self.Ad)
        tol = 1e-12
        upper = lam.imag > tol
        sel = upper | (np.abs(lam.imag) <= tol)
        pair = upper[sel]
        lam = lam[sel]
        Vinv = np.linalg.inv(V)
        # Only the inputs that reach the state are filtered (r' is inert without tyre damping).
        drives = np.flatnonzero(np.any(self.B0 != 0, axis=0) | np.any(self.B1 != 0, axis=0))
        b0 = (Vinv @ self.B0)[sel][:, drives]
        b1 = (Vinv @ self.B1)[sel][:, drives]
        c = (self.Cy @ V)[:, sel] * np.where(pair, 2.0, 1.0)
        q, n = self.Cy.shape[0], w.shape[1]
        n_modes, m = lam.size, drives.size
        G0 = np.empty((q, n_modes * m))
        G1 = np.empty((q, n_modes * m))
        D = np.array(self.Dy, dtype=float)
        filters = []
        for j, lj in enumerate(lam):
            rows = slice(j * m, (j + 1) * m)
            cj = c[:, j, None]
            if pair[j]:
                a1, a2 = -2.0 * lj.real, abs(lj) ** 2
                lc = np.conj(lj)
                g2 = np.real(cj * (-lc * b0[j]))
                G0[:, rows] = np.real(cj * b1[j]) - g2 / a2
                G1[:, rows] = np.real(cj * (b0[j] - lc * b1[j])) - a1 * g2 / a2
                D[:, drives] += g2 / a2
                filters.append(np.array([1.0, a1, a2]))
            else:
                G0[:, rows] = np.real(cj * b1[j])
                G1[:, rows] = np.real(cj * b0[j])
                filters.append(np.array([1.0, -lj.real]))
        G = np.vstack([G0, G1])
        direct = np.flatnonzero(np.any(D != 0, axis=0))
        D = D[:, direct]
        states = [np.zeros((m, a.size - 1)) for a in filters]
        y = np.empty((q, n)) if m else np.zeros((q, n))
        carry = np.zeros(q)  # tap 1 at a block's first sample: G1 P(k-1) from the block before
        P = np.empty((n_modes * m, min(block, n)))
        for start in range(0, n if m else 0, block):
            stop = min(n, start + block)
            wb = w[drives, start:stop]
            Pb = P[:, : stop - start]
            for j, a in enumerate(filters):  # one compiled recursion per mode, over all input rows
                Pb[j * m : (j + 1) * m], states[j] = scipy.signal.lfilter(
                    [1.0], a, wb, axis=-1, zi=states[j]
                )
            taps = G @ Pb  # rows q of tap 0, then q of tap 1
            yb = y[:, start:stop]
            yb[...] = taps[:q]
            yb[:, 1:] += taps[q:, :-1]
            yb[:, 0] += carry
            carry = taps[q:, -1].copy()
            if direct.size:
                yb += D @ w[direct, start:stop]
        if not m and direct.size:  # no input reaches the state: a static map
            y += D @ w[direct]
        w0 = w[drives, 0] if n else np.zeros(m)
        if np.any(w0):  # remove the impulse lambda^k b1 w_0 of filtering from rest
            mag = max(float(np.abs(lam).max()), 1e-300)
            k_max = n if mag >= 1 else min(n, 1 + int(np.ceil(np.log(1e-18) / np.log(mag))))
            powers = lam[:, None] ** np.arange(k_max)
            y[:, :k_max] -= np.real((c * (b1 @ w0)) @ powers)
        return y


def _newmark_system(
    mat: VehicleMatrices, C0: np.ndarray, h: float, quantity: Quantity
) -> _DiscreteSystem:
    """Trapezoidal rule on ``x = [u, v]`` with the force ``F = Kt r + Ct r'`` as input.

    ``x_{k+1} = Ad x_k + B (w_k + w_{k+1})`` with ``Ad = (I - A h/2)^-1 (I + A h/2)``
    and ``B = (I - A h/2)^-1 B_c h/2`` for the input ``w = [r, r']``; the
    output gives ``C0 u``, ``C0 v`` or ``C0 a`` with ``a = M^-1 (F - C v - K u)``
    (equilibrium at every step, as Newmark enforces).
    """
    system = state_space(mat, "velocity")
    lhs = np.eye(system.A.shape[0]) - 0.5 * h * system.A
    Ad = np.linalg.solve(lhs, np.eye(system.A.shape[0]) + 0.5 * h * system.A)
    B = np.linalg.solve(lhs, 0.5 * h * system.B)
    Cy, Dy = system.output(C0, quantity)
    return _DiscreteSystem(Ad, B, B, Cy, Dy)


def _foh_system(
    mat: VehicleMatrices, C0: np.ndarray, h: float, quantity: Quantity
) -> _DiscreteSystem:
    """Exact discretisation for piecewise-linear ``r`` on the state ``z = [u, M u' - Ct r]``.

    In that realisation (:func:`roadfrf.model.vehicle.state_space`, ``"momentum"``)
    ``r'`` does not drive the state, ``z' = A z + B_r r``;
    ``expm([[A, B_r, 0], [0, 0, I/h], [0, 0, 0]] h)`` gives ``Phi``, ``G1``, ``G2``
    and ``z_{k+1} = Phi z_k + (G1 - G2) r_k + G2 r_{k+1}``.
    """
    system = state_space(mat, "momentum")
    n2, nc = system.A.shape[0], mat.n_contact
    big = np.zeros((n2 + 2 * nc, n2 + 2 * nc))
    big[:n2, :n2] = system.A * h
    big[:n2, n2 : n2 + nc] = system.B[:, :nc] * h
    big[n2 : n2 + nc, n2 + nc :] = np.eye(nc)
    E = scipy.linalg.expm(big)
    Phi = E[:n2, :n2]
    G1 = E[:n2, n2 : n2 + nc]
    G2 = E[:n2, n2 + nc :]
    pad = np.zeros((n2, nc))  # the state does not see r'
    Cy, Dy = system.output(C0, quantity)
    return _DiscreteSystem(Phi, np.hstack([G1 - G2, pad]), np.hstack([G2, pad]), Cy, Dy)


def simulate_response(
    matrices: VehicleMatrices,
    road_m,
    fs_hz: float,
    *,
    sensors=None,
    quantity: Quantity = "acceleration",
    scheme: Scheme = "foh",
    road_rate_m_s=None,
) -> np.ndarray:
    """Response of the sensors to road displacement at the contacts, from rest.

    The vehicle starts at rest in its equilibrium (zero state); the road
    should start at zero elevation for that to be the physical state.

    Parameters
    ----------
    matrices : VehicleMatrices
        The vehicle.
    road_m : array_like, shape (n_contact, n)
        Road displacement under each contact at the sample times (m).
    fs_hz : float
        Sampling rate (Hz).
    sensors : sequence of str, optional
        Which sensors; all of the vehicle's by default.
    quantity : {"displacement", "velocity", "acceleration"}
        What the sensors measure.
    scheme : {"newmark", "foh"}
        See the module docstring.
    road_rate_m_s : array_like, shape (n_contact, n), optional
        ``r'`` (m/s), only used when the tyres have damping; central
        differences of ``road_m`` when omitted.

    Returns
    -------
    ndarray, shape (q, n)
        The sensors' response (m, m/s or m/s^2).
    """
    if scheme not in SCHEMES:
        raise InputError(
            f"Unknown scheme {scheme!r}; allowed: {', '.join(SCHEMES)}.", parameter="scheme"
        )
    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise InputError(
            f"Sampling rate {fs_hz!r} Hz is not usable; a rate > 0 is required.", parameter="fs_hz"
        )
    r = np.atleast_2d(np.asarray(road_m, dtype=float))
    if r.shape[0] != matrices.n_contact:
        raise InputError(
            f"The road has {r.shape[0]} tracks; this vehicle has {matrices.n_contact} contacts."
        )
    h = 1.0 / fs_hz
    C0 = matrices.output_matrix(sensors)
    build = _newmark_system if scheme == "newmark" else _foh_system
    system = build(matrices, C0, h, quantity)
    nc = matrices.n_contact
    if not np.any(matrices.Ct):
        # Without tyre damping r' enters nowhere: run on r alone (no zero rows to build and filter).
        B0, B1, Dy = system.B0[:, :nc], system.B1[:, :nc], system.Dy[:, :nc]
        return _DiscreteSystem(system.Ad, B0, B1, system.Cy, Dy).run(r)
    if road_rate_m_s is None:
        rate = np.gradient(r, h, axis=1) if r.shape[1] > 1 else np.zeros_like(r)
    else:
        rate = np.atleast_2d(np.asarray(road_rate_m_s, dtype=float))
        if rate.shape != r.shape:
            raise InputError(
                f"road_rate_m_s has shape {rate.shape}; the road's shape {r.shape} is required."
            )
    return system.run(np.vstack([r, rate]))


def newmark_step_by_step(
    matrices: VehicleMatrices,
    road_m,
    fs_hz: float,
    *,
    sensors=None,
    road_rate_m_s=None,
    parameters: Literal["average"] = "average",
) -> np.ndarray:
    """Plain Newmark-beta, one Python step per sample: the textbook reference.

    ``u_{k+1} = u_k + h v_k + h^2 ((1/2 - beta) a_k + beta a_{k+1})``,
    ``v_{k+1} = v_k + h ((1 - gamma) a_k + gamma a_{k+1})``,
    ``M a_{k+1} + C v_{k+1} + K u_{k+1} = F_{k+1}``, solved for ``a_{k+1}``
    with the effective mass ``M + gamma h C + beta h^2 K``. Slow by design.

    Parameters
    ----------
    matrices : VehicleMatrices
        The vehicle.
    road_m : array_like, shape (n_contact, n)
        Road displacement under each contact at the sample times (m).
    fs_hz : float
        Sampling rate (Hz).
    sensors : sequence of str, optional
        Which sensors; all of the vehicle's by default.
    road_rate_m_s : array_like, shape (n_contact, n), optional
        ``r'`` (m/s); zero when omitted.
    parameters : {"average"}
        Name of the ``(gamma, beta)`` pair in :data:`NEWMARK`.

    Returns
    -------
    ndarray, shape (q, n)
        Sensor accelerations (m/s^2).

    Raises
    ------
    InputError
        For a name not in :data:`NEWMARK`.
    """
    if parameters not in NEWMARK:
        raise InputError(
            f"Unknown Newmark parameters {parameters!r}; allowed: {', '.join(NEWMARK)}.",
            parameter="parameters",
        )
    gamma, beta = NEWMARK[parameters]
    r = np.atleast_2d(np.asarray(road_m, dtype=float))
    h = 1.0 / fs_hz
    rate = np.zeros_like(r) if road_rate_m_s is None else np.atleast_2d(road_rate_m_s)
    M, C, K = matrices.M, matrices.C, matrices.K
    F = matrices.Kt @ r + matrices.Ct @ rate
    n_dof, n = M.shape[0], r.shape[1]
    lu = scipy.linalg.lu_factor(M + gamma * h * C + beta * h * h * K)
    u = np.zeros(n_dof)
    v = np.zeros(n_dof)
    a = np.linalg.solve(M, F[:, 0] - C @ v - K @ u)
    acc = np.empty((n_dof, n))
    acc[:, 0] = a
    for k in range(n - 1):
        u_pred = u + h * v + h * h * (0.5 - beta) * a
        v_pred = v + h * (1 - gamma) * a
        a = scipy.linalg.lu_solve(lu, F[:, k + 1] - C @ v_pred - K @ u_pred)
        u = u_pred + beta * h * h * a
        v = v_pred + gamma * h * a
        acc[:, k + 1] = a
    return matrices.output_matrix(sensors) @ acc


def add_noise(
    signals: np.ndarray,
    level: float,
    rng: np.random.Generator | int,
) -> np.ndarray:
    """Additive white Gaussian noise per channel (method.md section 4).

    ``y_noisy[c] = y[c] + level * std(y[c]) * N(0, 1)``: the standard
    deviation of each channel's noise is ``level`` times that of the clean
    channel (the paper's level is 0.05).

    Parameters
    ----------
    signals : ndarray, shape (q, n)
        The clean channels, one per row.
    level : float
        Noise standard deviation as a fraction of each channel's, >= 0.
    rng : numpy.random.Generator or int
        The source of the draws, or a seed for one.

    Returns
    -------
    ndarray, shape (q, n)
        The noisy channels.
    """
    if not (np.isfinite(level) and level >= 0):
        raise InputError(
            f"Noise level {level!r} is not usable; a fraction >= 0 is required (0.05 = 5 %).",
            parameter="level",
        )
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    y = np.atleast_2d(np.asarray(signals, dtype=float))
    std = y.std(axis=1, keepdims=True)
    return y + level * std * gen.standard_normal(y.shape)


def _check_oversample(factor) -> None:
    """Refuse an oversampling factor below 1."""
    if factor < 1:
        raise InputError(
            f"Oversampling factor {factor!r} must be an integer >= 1.", parameter="factor"
        )


def oversampled(
    road_of_time: Callable[[np.ndarray], np.ndarray],
    time_s: np.ndarray,
    factor: int,
) -> tuple[np.ndarray, float]:
    """Evaluate a road input on a grid ``factor`` times finer than ``time_s``.

    The caller keeps every ``factor``-th output sample.

    Parameters
    ----------
    road_of_time : callable
        Road under the contacts at given times, ``(n,) -> (n_contact, n)`` (m).
    time_s : ndarray, shape (n,)
        Uniform sample times (s).
    factor : int
        Refinement, >= 1.

    Returns
    -------
    road_m : ndarray, shape (n_contact, factor * (n - 1) + 1)
        The input on the fine grid (m).
    fs_hz : float
        The fine grid's sampling rate (Hz).
    """
    _check_oversample(factor)
    t = np.asarray(time_s, dtype=float)
    h = (t[-1] - t[0]) / (t.size - 1)
    fine_t = t[0] + np.arange(factor * (t.size - 1) + 1) * (h / factor)
    return np.atleast_2d(road_of_time(fine_t)), factor / h


# --------------------------------------------------------------------------
# Scenarios: hump tests and drives, as recordings


def _vehicle_matrices(vehicle) -> tuple[VehicleMatrices, float]:
    """Matrices and wheelbase of a vehicle given as parameters or as (matrices, wheelbase)."""
    if isinstance(vehicle, tuple):
        return vehicle[0], float(vehicle[1])
    return vehicle.matrices(), float(vehicle.wheelbase_m)


def _check_speed(speed_m_s: float, what: str = "Speed", parameter: str = "speed_m_s") -> float:
    v = float(speed_m_s)
    if not np.isfinite(v) or v == 0:
        raise InputError(
            f"{what} {speed_m_s!r} m/s is not usable; a finite non-zero speed is required.",
            parameter=parameter,
        )
    return v


def _check_drive_speeds(speed_m_s: float, end_speed_m_s: float | None) -> tuple[float, float]:
    """Start and end speed of a drive, checked: finite, non-zero, of one sign.

    Parameters
    ----------
    speed_m_s : float
        Signed speed at the start (m/s).
    end_speed_m_s : float or None
        Signed speed at the end (m/s); ``None`` for a constant speed.

    Returns
    -------
    v0_m_s, v1_m_s : float
        The start and end speeds (m/s), ``v1 = v0`` when no end speed is given.
    """
    v0 = _check_speed(speed_m_s)
    v1 = v0 if end_speed_m_s is None else _check_speed(end_speed_m_s, "End speed", "end_speed_m_s")
    if np.sign(v0) != np.sign(v1):
        raise InputError(
            "Speed and end speed must have the same sign; a drive cannot stop and turn.",
            parameter="end_speed_m_s",
        )
    return v0, v1


def _noisy_recording(
    mat: VehicleMatrices,
    clean_m_s2: np.ndarray,
    time_s: np.ndarray,
    speed_m_s: np.ndarray,
    *,
    noise: float,
    seed: int | np.random.Generator,
    sensors,
    source: str,
    **fields,
) -> Recording:
    """A recording of clean responses with noise added per :func:`add_noise`.

    Parameters
    ----------
    mat : VehicleMatrices
        The vehicle, whose sensor names label the channels by default.
    clean_m_s2 : ndarray, shape (n_sensor, n)
        Noise-free responses (m/s^2), one row per sensor.
    time_s : ndarray, shape (n,)
        Sample times (s).
    speed_m_s : ndarray, shape (n,)
        Signed speed at each sample (m/s).
    noise : float
        Noise level, a fraction of each channel's standard deviation.
    seed : int or numpy.random.Generator
        Source of the noise.
    sensors : sequence of str or None
        The rows' sensor names; all of the vehicle's when ``None``.
    source : str
        The recording's ``source``.
    **fields
        Further fields of :class:`roadfrf.records.Recording`.

    Returns
    -------
    Recording
        One noisy channel per sensor.
    """
    noisy = add_noise(clean_m_s2, noise, seed)
    names = tuple(mat.sensors) if sensors is None else tuple(sensors)
    return Recording(
        time_s, dict(zip(names, noisy, strict=True)), speed_m_s, source=source, **fields
    )


def _hump_pass(
    mat: VehicleMatrices,
    wheelbase_m: float,
    v_m_s: float,
    contacts_of_time: Callable[[np.ndarray], np.ndarray],
    *,
    fs_hz: float,
    hump_length_m: float,
    decay_s: float,
    noise: float,
    seed: int | np.random.Generator,
    sensors,
    scheme: Scheme,
    oversample: int,
    source: str,
    **fields,
) -> Recording:
    """One pass over a hump at a constant speed, computed on an oversampled grid.

    ``n = round(T fs) + 1`` samples ``t_k = k / fs``, ``T`` from
    :func:`roadfrf.model.roads.hump_duration_s`; the response to
    ``contacts_of_time`` is computed ``oversample`` times finer
    (:func:`oversampled`), every ``oversample``-th sample kept, and noise
    added (:func:`_noisy_recording`).

    Parameters
    ----------
    mat : VehicleMatrices
        The vehicle.
    wheelbase_m : float
        Distance between the axles (m).
    v_m_s : float
        Signed, checked, non-zero speed (m/s).
    contacts_of_time : callable
        Road under the contacts at given times, ``(n,) -> (n_contact, n)`` (m).
    fs_hz : float
        Sampling rate of the recording (Hz).
    hump_length_m : float
        ``l`` of the hump (m).
    decay_s : float
        Time recorded after the trailing wheels have left the hump (s).
    noise : float
        Noise level, a fraction of each channel's standard deviation.
    seed : int or numpy.random.Generator
        Source of the noise.
    sensors : sequence of str or None
        Which sensors; all of the vehicle's when ``None``.
    scheme : {"newmark", "foh"}
        Integration scheme.
    oversample : int
        Factor of the finer grid the response is computed on.
    source : str
        The recording's ``source``.
    **fields
        Further fields of :class:`roadfrf.records.Recording`.

    Returns
    -------
    Recording
        ``time_s`` from 0, one channel per sensor, constant speed ``v_m_s``.
    """
    n = int(round(hump_duration_s(v_m_s, wheelbase_m, hump_length_m, decay_s) * fs_hz)) + 1
    t = np.arange(n) / fs_hz
    fine, fine_fs = oversampled(contacts_of_time, t, oversample)
    clean = simulate_response(mat, fine, fine_fs, sensors=sensors, scheme=scheme)[:, ::oversample]
    return _noisy_recording(
        mat,
        clean,
        t,
        np.full(n, v_m_s),
        noise=noise,
        seed=seed,
        sensors=sensors,
        source=source,
        **fields,
    )


def _drive_over_tracks(
    mat: VehicleMatrices,
    wheelbase_m: float,
    tracks,
    *,
    road_length_m: float,
    v0_m_s: float,
    v1_m_s: float,
    fs_hz: float,
    noise: float,
    seed: int | np.random.Generator,
    sensors,
    scheme: Scheme,
    taper_m: float,
    oversample: int = 1,
) -> tuple[Recording, np.ndarray, np.ndarray]:
    """A drive whose axles follow one or more levelled roads (wheel paths).

    The speed changes linearly in time over ``T = 2 L / |v0 + v1|``, the
    rear wheels' signed travel is ``s(t) = v0 t + (v1 - v0) t^2 / (2 T)``
    and their speed ``ds/dt = v0 + (v1 - v0) t / T``; each road is sampled
    every ``min(0.05, 1 / (16 n_max))`` m, levelled at both ends
    (:func:`roadfrf.model.roads.level_ends`), and a cubic spline of it gives the
    rear and front contacts (a wheelbase ahead) and their rates
    ``dr/dt = dr/dx ds/dt``. The response is computed ``oversample`` times
    finer (:data:`DRIVE_OVERSAMPLE`) and every ``oversample``-th sample kept.

    Parameters
    ----------
    mat : VehicleMatrices
        The vehicle.
    wheelbase_m : float
        Distance between the axles (m).
    tracks : sequence of (RoadSeries, (int, int))
        Each road with the rows of its rear and front contacts in the
        vehicle's input matrix; together they cover every contact.
    road_length_m : float
        Distance the rear wheels travel (m), checked by the caller.
    v0_m_s, v1_m_s : float
        Checked start and end speeds (m/s).
    fs_hz : float
        Sampling rate (Hz).
    noise : float
        Noise level, a fraction of each channel's standard deviation.
    seed : int or numpy.random.Generator
        Source of the noise.
    sensors : sequence of str or None
        Which sensors; all of the vehicle's when ``None``.
    scheme : {"newmark", "foh"}
        Integration scheme.
    taper_m : float
        Length of the ramps that level the roads at each end (m).
    oversample : int
        Factor of the finer grid the response is computed on, >= 1.

    Returns
    -------
    recording : Recording
        Noisy accelerations and the speed column.
    distance_m : ndarray, shape (n,)
        ``s(t)``, the rear wheels' signed travel (m).
    contacts_m : ndarray, shape (n_contact, n)
        The road under each contact at the sample times (m).
    """
    from scipy.interpolate import CubicSpline

    v0, v1 = v0_m_s, v1_m_s
    duration = 2 * road_length_m / abs(v0 + v1)
    n = int(round(duration * fs_hz))
    _check_oversample(oversample)
    t = np.arange(n) / fs_hz
    fine = np.arange((n - 1) * oversample + 1) / (fs_hz * oversample)  # t on the finer grid

    def _travel(time_s):  # signed travel of the rear wheels and its exact rate ds/dt
        return (
            v0 * time_s + (v1 - v0) * time_s**2 / (2 * duration),
            v0 + (v1 - v0) * time_s / duration,  # a difference quotient errs at the ends
        )

    s, speed = _travel(t)
    s_fine, speed_fine = _travel(fine)
    top = max(road.n_cycles_m[-1] for road, _ in tracks)
    spacing = min(0.05, 1.0 / (16 * top))
    n_grid = int(np.ceil((road_length_m + wheelbase_m) / spacing)) + 1
    grid = np.arange(n_grid) * spacing
    window = level_ends(grid, road_length_m, wheelbase_m, taper_m)
    shift = 0.0 if v0 > 0 else road_length_m
    contacts = np.empty((2 * len(tracks), n))
    fine_contacts = np.empty((2 * len(tracks), fine.size))
    fine_rates = np.empty((2 * len(tracks), fine.size))
    for road, rows in tracks:
        spline = CubicSpline(grid, road.sample(0.0, spacing, n_grid) * window)
        for i, x_m in zip(rows, (shift + s_fine, shift + s_fine + wheelbase_m), strict=True):
            fine_contacts[i] = spline(x_m)  # rear, front
            fine_rates[i] = spline(x_m, 1) * speed_fine
        contacts[list(rows)] = spline(np.vstack([shift + s, shift + s + wheelbase_m]))
    clean = simulate_response(
        mat,
        fine_contacts,
        fs_hz * oversample,
        sensors=sensors,
        scheme=scheme,
        road_rate_m_s=fine_rates,
    )[:, ::oversample]
    recording = _noisy_recording(
        mat, clean, t, speed, noise=noise, seed=seed, sensors=sensors, source="simulated drive"
    )
    return recording, s, contacts


def simulate_hump(
    vehicle,
    speed_m_s: float,
    *,
    fs_hz: float = 400.0,
    hump_height_m: float = 0.02,
    hump_length_m: float = 0.5,
    decay_s: float = 8.0,
    noise: float = 0.05,
    seed: int | np.random.Generator = 0,
    sensors=None,
    scheme: Scheme = "foh",
    oversample: int = 8,
) -> Recording:
    """One hump test at a constant signed speed, from rest (method.md section 4).

    The response is computed on a grid ``oversample`` times finer than the
    output (the hump lasts only ``l / |v|``, a few samples at 20 m/s) and
    every ``oversample``-th sample is kept; noise per :func:`add_noise`.

    Parameters
    ----------
    vehicle : HalfCar or tuple of (VehicleMatrices, float)
        Parameters with ``matrices()`` and ``wheelbase_m``, or the matrices
        and the wheelbase (m).
    speed_m_s : float
        Signed, non-zero (m/s); negative when reversing.
    fs_hz : float
        Sampling rate of the recording (Hz).
    hump_height_m, hump_length_m : float
        ``h`` and ``l`` of the hump of Eq. 18 (m).
    decay_s : float
        Time recorded after the trailing wheel has left the hump (s).
    noise : float
        Noise level, a fraction of each channel's standard deviation.
    seed : int or numpy.random.Generator
        Source of the noise.
    sensors : sequence of str, optional
        Which sensors; all of the vehicle's by default.
    scheme : {"newmark", "foh"}
        Integration scheme (see the module docstring).
    oversample : int
        Factor of the finer grid the response is computed on.

    Returns
    -------
    Recording
        ``time_s`` from 0, one channel per sensor, constant ``speed_m_s``.
    """
    mat, wheelbase = _vehicle_matrices(vehicle)
    v = _check_speed(speed_m_s)
    return _hump_pass(
        mat,
        wheelbase,
        v,
        lambda tt: hump_contacts(tt, v, wheelbase, hump_height_m, hump_length_m),
        fs_hz=fs_hz,
        hump_length_m=hump_length_m,
        decay_s=decay_s,
        noise=noise,
        seed=seed,
        sensors=sensors,
        scheme=scheme,
        oversample=oversample,
        source="simulated hump",
    )


def simulate_drive(
    vehicle,
    road: RoadSeries,
    *,
    road_length_m: float,
    speed_m_s: float,
    end_speed_m_s: float | None = None,
    fs_hz: float = 400.0,
    noise: float = 0.05,
    seed: int | np.random.Generator = 0,
    sensors=None,
    scheme: Scheme = "foh",
    taper_m: float = 10.0,
) -> tuple[Recording, Profile]:
    """A drive over ``road_length_m`` of road at a constant or linearly changing speed.

    The rear wheel covers ``[0, road_length_m]`` (from ``road_length_m``
    back to 0 when reversing), the front wheel the same shifted by the
    wheelbase; the road is levelled at both ends
    (:func:`roadfrf.model.roads.level_ends`) so the car starts at rest. With
    ``end_speed_m_s`` the speed changes linearly in time from ``speed_m_s``
    to it (same sign), and the rear wheel's position is the integral
    ``s(t) = v0 t + (v1 - v0) t^2 / (2 T)``.

    Parameters
    ----------
    vehicle : HalfCar or tuple of (VehicleMatrices, float)
        Parameters with ``matrices()`` and ``wheelbase_m``, or the matrices
        and the wheelbase (m).
    road : RoadSeries
        The road, covering at least ``road_length_m`` plus the wheelbase.
    road_length_m : float
        Distance the rear wheel travels (m), more than the wheelbase and
        the two ramps of ``taper_m``.
    speed_m_s : float
        Signed, non-zero speed at the start (m/s).
    end_speed_m_s : float, optional
        Speed at the end (m/s), of the same sign; constant speed when omitted.
    fs_hz : float
        Sampling rate (Hz).
    noise : float
        Noise level, a fraction of each channel's standard deviation.
    seed : int or numpy.random.Generator
        Source of the noise.
    sensors : sequence of str, optional
        Which sensors; all of the vehicle's by default.
    scheme : {"newmark", "foh"}
        Integration scheme (see the module docstring).
    taper_m : float
        Length of the ramps that level the road at each end (m).

    Returns
    -------
    recording : Recording
        Noisy accelerations and the speed column.
    truth : Profile
        The rear-track road at the sample times: ``distance_m`` is ``s(t)``
        (signed), ``elevation_m`` the road the rear wheel met.
    """
    mat, wheelbase = _vehicle_matrices(vehicle)
    if not (np.isfinite(road_length_m) and road_length_m > 0):
        raise InputError(
            f"Road length {road_length_m!r} m is not usable; a length > 0 is required.",
            parameter="road_length_m",
        )
    v0, v1 = _check_drive_speeds(speed_m_s, end_speed_m_s)
    if road_length_m <= 2 * taper_m + wheelbase:
        raise InputError(
            f"Road length {road_length_m} m is too short; more than "
            f"{2 * taper_m + wheelbase:g} m is needed.",
            parameter="road_length_m",
        )
    recording, s, contacts = _drive_over_tracks(
        mat,
        wheelbase,
        [(road, (0, 1))],
        road_length_m=road_length_m,
        v0_m_s=v0,
        v1_m_s=v1,
        fs_hz=fs_hz,
        noise=noise,
        seed=seed,
        sensors=sensors,
        scheme=scheme,
        taper_m=taper_m,
    )
    truth = Profile(
        recording.time_s,
        s,
        contacts[0],
        diagnostics=Diagnostics(method="truth", settings={"road": "ISO 8608, levelled ends"}),
    )
    return recording, truth
