"""Whittle's likelihood of one channel's periodogram, fitted by Newton's method.

The one-channel noise fit (:func:`roadfrf.estimation.noise.single_channel_noise`)
models a periodogram ``p_k`` as white noise plus a power-law road seen
through the car, ``lambda_k = e^{x_0} + s_k e^{x_1 - (x_2 - 2) L_k}``, and
minimises Whittle's negative log-likelihood

    l(x) = sum_k log lambda_k + p_k / lambda_k

over ``x = (log sigma^2, log C, w)`` with ``w`` in a closed interval. Three
parameters and a likelihood whose derivatives are sums over the bins: each
step of Newton's method is a 3 x 3 solve, made for every candidate fit at
once (the road's cut and the start of ``w``), so a drive's many short
blocks cost a few array operations each instead of a general optimiser's
thousands of small calls.
"""

from __future__ import annotations

import numpy as np

__all__ = ["NEWTON_DECREMENT", "MAX_NEWTON_STEPS", "whittle_nll", "fit_whittle"]

#: Newton's decrement ``-g . step`` per bin below which a fit has converged:
#: the parameters are then within about ``1e-6`` of the minimum.
NEWTON_DECREMENT = 1e-12
#: Newton steps at most (the fits converge in 5 to 20).
MAX_NEWTON_STEPS = 100
#: Step halvings at most in one line search.
MAX_HALVINGS = 40
#: Largest change of any parameter in one step (an e-fold of a power, or of
#: the exponent): a step far from the minimum, where the Hessian says
#: little, is shortened to it before the line search.
MAX_STEP = 2.0
#: Armijo's constant: a step is taken when it lowers ``l`` by this fraction
#: of what the gradient promises.
ARMIJO = 1e-4


def _model(x: np.ndarray, shape: np.ndarray, log_n: np.ndarray):
    """``(e^{x_0}, r)``: the noise floor ``(m, 1)`` and the road's power ``(m, nf)``."""
    floor = np.exp(x[:, :1])
    road = shape * np.exp(x[:, 1:2] - (x[:, 2:3] - 2.0) * log_n)
    return floor, road


def whittle_nll(
    x: np.ndarray, shape: np.ndarray, log_n: np.ndarray, periodogram: np.ndarray
) -> np.ndarray:
    """Whittle's negative log-likelihood of each fit, ``sum_k log lambda_k + p_k / lambda_k``.

    Parameters
    ----------
    x : ndarray, shape (m, 3)
        ``(log sigma^2, log C, w)`` of each of ``m`` fits.
    shape : ndarray, shape (m, nf)
        Each fit's road power at ``C = 1, w = 2``, zero above its cut.
    log_n : ndarray, shape (nf,) or (m, nf)
        ``log(n_k / n_0)`` of the bins' spatial frequencies.
    periodogram : ndarray, shape (nf,) or (m, nf)
        ``p_k = |Y_k|^2 / n``.

    Returns
    -------
    ndarray, shape (m,)
        ``l(x)``; ``inf`` where a trial point overflows or vanishes (a step
        the line search refuses), with numpy not let to warn of it.
    """
    with np.errstate(over="ignore", under="ignore", divide="ignore", invalid="ignore"):
        floor, road = _model(x, shape, log_n)
        lam = floor + road
        value = np.sum(np.log(lam) + periodogram / lam, axis=1)
    return np.where(np.isfinite(value), value, np.inf)


def _derivatives(x, shape, log_n, periodogram, powers=None):
    """Gradient ``(m, 3)``, Hessian and Fisher information ``(m, 3, 3)`` of :func:`whittle_nll`.

    With ``J_ik = d lambda_k / d x_i = (e^{x_0}, r_k, -r_k L_k)``,
    ``dl/dx_i = sum_k (1 - p_k / lambda_k) J_ik / lambda_k``,
    ``d2l/dx_i dx_j = sum_k (2 p_k / lambda_k - 1) J_ik J_jk / lambda_k^2
    + (1 - p_k / lambda_k) (d2 lambda_k / dx_i dx_j) / lambda_k``
    (``d2 lambda / dx_0^2 = e^{x_0}``, ``/dx_1^2 = r``, ``/dx_2^2 = r L^2``,
    ``/dx_1 dx_2 = -r L``), and the Fisher information
    ``sum_k J_ik J_jk / lambda_k^2`` (the Hessian's mean, ``E p_k = lambda_k``);
    all from the shares ``e^{x_0} / lambda`` and ``r / lambda``, which lie in
    [0, 1], so that a point far from the minimum with a finite likelihood
    has finite derivatives too. ``powers``, ``(m, nf, 3)``, holds
    ``L^0, L^1, L^2`` when the caller has them.
    """
    if powers is None:
        log_n = np.broadcast_to(log_n, shape.shape)
        powers = np.stack([np.ones_like(log_n), log_n, log_n**2], axis=-1)
    floor, road = _model(x, shape, log_n)
    inverse = 1.0 / (floor + road)
    phi, rho, share = floor * inverse, road * inverse, periodogram * inverse
    u = 1.0 - share  # the gradient's weight
    t = 2.0 * share - 1.0  # the Hessian's
    terms = np.empty((8, *shape.shape))
    np.multiply(u, phi, out=terms[0])
    np.multiply(u, rho, out=terms[1])
    np.multiply(phi, phi, out=terms[5])  # the Gram kinds: J_0 J_0, J_0 J_1, J_1 J_1
    np.multiply(phi, rho, out=terms[6])
    np.multiply(rho, rho, out=terms[7])
    np.multiply(t, terms[5:8], out=terms[2:5])
    sums = (terms[:, :, None, :] @ powers)[:, :, 0, :]  # (8 terms, m, L^i)
    grad = np.stack([sums[0, :, 0], sums[1, :, 0], -sums[1, :, 1]], axis=1)
    hess, fisher = _gram(sums[2:5]), _gram(sums[5:8])
    hess[:, 0, 0] += sums[0, :, 0]
    hess[:, 1, 1] += sums[1, :, 0]
    hess[:, 2, 2] += sums[1, :, 2]
    hess[:, 1, 2] -= sums[1, :, 1]
    hess[:, 2, 1] -= sums[1, :, 1]
    return grad, hess, fisher


def _gram(sums: np.ndarray) -> np.ndarray:
    """``sum_k c_k J_ik J_jk / lambda_k^2`` from the sums of the three kinds times ``L^0..L^2``.

    ``sums[kind, m, i]`` for the kinds ``(phi^2, phi rho, rho^2)``
    (``J / lambda = (phi, rho, -rho L)``).
    """
    gram = np.empty((sums.shape[1], 3, 3))
    gram[:, 0, 0] = sums[0, :, 0]
    gram[:, 0, 1] = gram[:, 1, 0] = sums[1, :, 0]
    gram[:, 0, 2] = gram[:, 2, 0] = -sums[1, :, 1]
    gram[:, 1, 1] = sums[2, :, 0]
    gram[:, 1, 2] = gram[:, 2, 1] = -sums[2, :, 1]
    gram[:, 2, 2] = sums[2, :, 2]
    return gram


def _newton_steps(grad, hess, fisher, fixed):
    """Each fit's step ``-M^-1 g``: ``M`` the Hessian where it is positive definite, else Fisher's.

    A fit whose ``w`` sits at a bound its gradient pushes against keeps
    ``w`` (its row and column of ``M`` made the identity, its gradient
    zero), the projected Newton method; a step is shortened to
    :data:`MAX_STEP` in its largest parameter; a parameter the data do not
    decide (a road of zero power everywhere) gets a unit ridge and no step.
    """
    positive = np.all(np.linalg.eigvalsh(hess) > 0, axis=1)
    matrix = np.where(positive[:, None, None], hess, fisher)
    g = grad.copy()
    g[fixed, 2] = 0.0
    matrix[fixed, 2, :] = 0.0
    matrix[fixed, :, 2] = 0.0
    matrix[fixed, 2, 2] = 1.0
    diagonal = np.diagonal(matrix, axis1=1, axis2=2)
    ridge = np.where(diagonal > 0, 1e-12 * diagonal, 1.0)
    matrix = matrix + ridge[:, :, None] * np.eye(3)
    step = -np.linalg.solve(matrix, g[:, :, None])[:, :, 0]
    longest = np.max(np.abs(step), axis=1, keepdims=True)
    return step * np.minimum(1.0, MAX_STEP / np.where(longest > 0, longest, 1.0)), g


def fit_whittle(
    shape: np.ndarray,
    log_n: np.ndarray,
    periodogram: np.ndarray,
    x0: np.ndarray,
    w_bounds: tuple[float, float] = (1.0, 4.0),
) -> tuple[np.ndarray, np.ndarray]:
    """Minimise :func:`whittle_nll` of ``m`` fits at once by projected Newton with a line search.

    Each step is Newton's (:func:`_newton_steps`) from the exact gradient
    and Hessian of ``l``, halved until ``l`` falls by at least
    :data:`ARMIJO` of ``g . step`` (``w`` clipped into ``w_bounds``);
    a fit stops when Newton's decrement ``-g . step`` is under
    :data:`NEWTON_DECREMENT` per bin, or after :data:`MAX_NEWTON_STEPS`.

    Parameters
    ----------
    shape : ndarray, shape (m, nf)
        Each fit's road power at ``C = 1, w = 2`` (see :func:`whittle_nll`).
    log_n : ndarray, shape (nf,) or (m, nf)
        ``log(n_k / n_0)``, the same for every fit or each fit's own.
    periodogram : ndarray, shape (nf,) or (m, nf)
        ``p_k``, the same for every fit or each fit's own.
    x0 : ndarray, shape (m, 3)
        Starting points, ``w`` within ``w_bounds``.
    w_bounds : (float, float)
        The interval of the power law's exponent ``w``.

    Returns
    -------
    x : ndarray, shape (m, 3)
        Each fit's minimiser.
    value : ndarray, shape (m,)
        ``l`` there.
    """
    low, high = w_bounds
    x = np.array(x0, dtype=float)
    x[:, 2] = np.clip(x[:, 2], low, high)
    shape, log_n, periodogram = np.broadcast_arrays(shape, log_n, periodogram)
    value = whittle_nll(x, shape, log_n, periodogram)
    tolerance = NEWTON_DECREMENT * shape.shape[1]
    idx = np.flatnonzero(np.isfinite(value))  # the fits still running, and their data
    ss, ls, ps = shape[idx], log_n[idx], periodogram[idx]
    powers = np.stack([np.ones_like(ls), ls, ls**2], axis=-1)
    xs, vs = x[idx], value[idx]
    # a road's power far from the data, its square or a ridge on it may vanish: harmless
    with np.errstate(under="ignore"):
        for _ in range(MAX_NEWTON_STEPS):
            if not idx.size:
                break
            grad, hess, fisher = _derivatives(xs, ss, ls, ps, powers)
            fixed = ((xs[:, 2] <= low) & (grad[:, 2] > 0)) | ((xs[:, 2] >= high) & (grad[:, 2] < 0))
            step, g = _newton_steps(grad, hess, fisher, fixed)
            decrement = -np.sum(g * step, axis=1)
            done = ~(decrement > tolerance)  # NaN (a singular fit) stops too
            t = np.where(done, 0.0, 1.0)
            searching = ~done
            for _ in range(MAX_HALVINGS):
                if not np.any(searching):
                    break
                where = np.flatnonzero(searching)
                trial = xs[where] + t[where, None] * step[where]
                trial[:, 2] = np.clip(trial[:, 2], low, high)
                if where.size == idx.size:  # every fit: no copy of the data
                    new = whittle_nll(trial, ss, ls, ps)
                else:
                    new = whittle_nll(trial, ss[where], ls[where], ps[where])
                ok = new <= vs[where] - ARMIJO * t[where] * decrement[where]
                xs[where[ok]] = trial[ok]
                vs[where[ok]] = new[ok]
                searching[where[ok]] = False
                t[where[~ok]] *= 0.5
            stop = done | searching  # converged, or no step lowered l: at the minimum to rounding
            if np.any(stop):  # their results out, the others' data kept together
                x[idx[stop]], value[idx[stop]] = xs[stop], vs[stop]
                keep = ~stop
                idx, xs, vs = idx[keep], xs[keep], vs[keep]
                ss, ls, ps, powers = ss[keep], ls[keep], ps[keep], powers[keep]
    x[idx], value[idx] = xs, vs
    return x, value
