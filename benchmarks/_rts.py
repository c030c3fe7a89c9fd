"""A Kalman filter and Rauch-Tung-Striebel smoother with the exact model, for the benchmarks.

The reference for a record's cut ends: the car's state space
(:func:`roadfrf.model.state_space.state_space`), the road a shaping filter
of white noise fitted to the road's PSD, the same measurement noise, and
the rear contact's road the front's delayed by ``D = L / (v dt)`` samples
(a whole number: the benchmark picks the speed). Unlike a stationary
(Wiener) filter of a zero-padded record, it models the car's unknown state
at the cut: its prior at the first sample is the stationary covariance of
the whole system, and beyond the last sample nothing is assumed.

Model, discretised at ``dt``:

- front road ``rho = [r2, r2']``: ``r2'' + (a + b) r2' + a b r2 = G xi``
  with ``a = 2 pi n_l |v|``, ``b = 2 pi n_u |v|`` and ``G`` fitted so that
  its one-sided PSD ``2 G^2 / ((w^2 + a^2)(w^2 + b^2))`` equals the road's
  ``G_d(f / |v|) / |v|`` at the band's geometric centre; discretised
  exactly (``rho[k+1] = F rho[k] + e[k]``, Van Loan's covariance);
- the car ``x' = A x + B w``, ``w = [r1, r2, r1', r2']``, first-order hold
  on ``w`` between samples: ``x[k+1] = Phi x[k] + Gamma0 w[k] + Gamma1 w[k+1]``;
- the state ``z[k] = [x[k], rho[k], rho[k-1], ..., rho[k-D]]``: the rear
  road ``[r1, r1'] = rho[k-D]``;
- measured ``y[k] = Cy x[k] + Dy w[k] + noise``, noise ``N(0, diag(sigma^2))``.

The forward filter's covariance reaches its steady state within seconds;
its gains and the smoother's are kept only until then, so the smoother
stores means of the record's length and covariances of its first seconds.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from roadfrf.model.state_space import state_space

#: Relative change of the filter's covariance below which it counts as steady.
STEADY_RTOL = 1e-9


def shaping_filter(road, speed_m_s: float, dt_s: float):
    """``F``, ``Q`` of the discretised second-order road filter, and its continuous form.

    ``rho' = Ac rho + [0, G]^T xi``, ``Ac = [[0, 1], [-a b, -(a + b)]]``;
    ``F = expm(Ac dt)``, ``Q = int_0^dt expm(Ac s) g g^T expm(Ac^T s) ds``
    (Van Loan).
    """
    v = abs(speed_m_s)
    n_l, n_u = float(road.n_cycles_m[0]), float(road.n_cycles_m[-1])
    a, b = 2 * np.pi * n_l * v, 2 * np.pi * n_u * v
    n_c = np.sqrt(n_l * n_u)
    w = 2 * np.pi * n_c * v
    target = float(road.psd(np.array([n_c]))[0]) / v  # one-sided, per Hz, in time
    G2 = target * (w**2 + a**2) * (w**2 + b**2) / 2.0
    Ac = np.array([[0.0, 1.0], [-a * b, -(a + b)]])
    gg = np.array([[0.0, 0.0], [0.0, G2]])
    big = np.block([[-Ac, gg], [np.zeros((2, 2)), Ac.T]]) * dt_s
    E = scipy.linalg.expm(big)
    F = E[2:, 2:].T
    Q = F @ E[:2, 2:]
    return F, 0.5 * (Q + Q.T)


def _first_order_hold(A: np.ndarray, B: np.ndarray, dt_s: float):
    """``Phi, Gamma0, Gamma1`` of ``x' = A x + B w`` with ``w`` linear between samples."""
    n, m = B.shape
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n] = A * dt_s
    big[:n, n : n + m] = B * dt_s
    big[n : n + m, n + m :] = np.eye(m)
    E = scipy.linalg.expm(big)
    Phi, g1, g2 = E[:n, :n], E[:n, n : n + m], E[:n, n + m :]
    return Phi, g1 - g2, g2


def system(car, sensors, road, speed_m_s: float, fs_hz: float, noise_std_m_s2):
    """The discrete augmented system ``z[k+1] = T z[k] + e``, ``y = Hz z + noise``.

    Returns ``T``, ``Qz``, ``Hz``, ``R``, the stationary covariance ``P0``
    and the delay ``D`` (samples).
    """
    dt = 1.0 / fs_hz
    delay = car.wheelbase_m / abs(speed_m_s) * fs_hz
    D = int(round(delay))
    if D < 1 or abs(delay - D) > 1e-6:
        raise ValueError(f"the axle delay is {delay:g} samples; a whole number is needed")
    if speed_m_s < 0:
        raise ValueError("the smoother is written for forward driving")
    mat = car.matrices()
    ss = state_space(mat, "velocity")
    Cy, Dy = ss.output(mat.output_matrix(tuple(sensors)), "acceleration")
    Phi, G0, G1 = _first_order_hold(np.asarray(ss.A), np.asarray(ss.B), dt)
    F, Qr = shaping_filter(road, speed_m_s, dt)
    nx = Phi.shape[0]
    nz = nx + 2 * (D + 1)
    fr = slice(nx, nx + 2)  # rho[k]
    rr = slice(nz - 2, nz)  # rho[k - D]
    # w = [r1, r2, r1', r2']: the rear road from rho[k-D], the front from rho[k].
    rear_cols, front_cols = [0, 2], [1, 3]
    T = np.zeros((nz, nz))
    T[:nx, :nx] = Phi
    # Gamma0 w[k] + Gamma1 w[k+1]; rho_front[k+1] = F rho[k] + e, rho_rear[k+1] = rho[k-D+1].
    T[:nx, fr] = G0[:, front_cols] + G1[:, front_cols] @ F
    T[:nx, rr] = G0[:, rear_cols]
    T[:nx, rr.start - 2 : rr.start] = G1[:, rear_cols]  # rho[k-D+1]
    T[fr, fr] = F
    for i in range(D):  # the shift register: rho[k-i] -> slot i + 1
        s = nx + 2 * i
        T[s + 2 : s + 4, s : s + 2] = np.eye(2)
    Gn = np.zeros((nz, 2))
    Gn[:nx] = G1[:, front_cols]
    Gn[fr] = np.eye(2)
    Qz = Gn @ Qr @ Gn.T
    Hz = np.zeros((Cy.shape[0], nz))
    Hz[:, :nx] = Cy
    Hz[:, fr] = Dy[:, front_cols]
    Hz[:, rr] = Dy[:, rear_cols]
    R = np.diag(np.asarray(noise_std_m_s2, dtype=float) ** 2)
    P0 = scipy.linalg.solve_discrete_lyapunov(T, Qz)
    return T, 0.5 * (Qz + Qz.T), Hz, R, 0.5 * (P0 + P0.T), D


def rts_rear_road(accel, car, sensors, road, speed_m_s, fs_hz, noise_std_m_s2) -> np.ndarray:
    """The smoothed rear-track road (m) at each sample of ``accel`` (q, n).

    Kalman filter from the stationary prior, then the Rauch-Tung-Striebel
    pass ``z_s[k] = z_f[k] + J_k (z_s[k+1] - z_p[k+1])``,
    ``J_k = P_f[k] T^T P_p[k+1]^-1``; the gains are held once the filter's
    covariance is steady.
    """
    y = np.asarray(accel, dtype=float)
    T, Qz, Hz, R, P0, D = system(car, sensors, road, speed_m_s, fs_hz, noise_std_m_s2)
    nz, n = T.shape[0], y.shape[1]
    zf = np.empty((n, nz))
    zp = np.empty((n, nz))  # predicted mean of sample k from k - 1
    gains_K, gains_J = [], []
    z, P = np.zeros(nz), P0
    steady = None
    for k in range(n):  # the filter's recursion over samples
        if steady is None:
            S = Hz @ P @ Hz.T + R
            K = scipy.linalg.solve(S, Hz @ P, assume_a="pos").T
            Pf = P - K @ Hz @ P
            Pf = 0.5 * (Pf + Pf.T)
            Pn = T @ Pf @ T.T + Qz
            Pn = 0.5 * (Pn + Pn.T)
            J = np.linalg.solve(Pn, T @ Pf).T
            gains_K.append(K)
            gains_J.append(J)
            if np.linalg.norm(Pn - P) <= STEADY_RTOL * np.linalg.norm(Pn):
                steady = k
            P = Pn
            Kk = K
        zp[k] = z
        z = z + Kk @ (y[:, k] - Hz @ z)
        zf[k] = z
        z = T @ z
    zs = zf[-1].copy()
    out = np.empty(n)
    out[-1] = zs[-2]
    last = len(gains_J) - 1
    for k in range(n - 2, -1, -1):  # the smoother's recursion, backwards
        J = gains_J[min(k, last)]
        zs = zf[k] + J @ (zs - zp[k + 1])
        out[k] = zs[-2]
    return out
