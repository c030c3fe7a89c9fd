"""Least squares of two non-negative coefficients, in closed form.

The aliasing check (a road's level and a noise floor) and the two-channel
noise (two variances) fit two coefficients that cannot be negative. With
two, the non-negative least-squares solution is the unconstrained one
when both are >= 0, and otherwise the best of the fits on one column
alone (clipped at zero): the optimum of a convex problem lies inside or
on a face of the quadrant, and the faces are these. No general solver
(and no import of :mod:`scipy.optimize`) is needed.
"""

from __future__ import annotations

import numpy as np

__all__ = ["nonnegative_lstsq_2"]


def nonnegative_lstsq_2(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, float]:
    """``argmin ||A x - b||`` over ``x >= 0`` for a matrix of two columns.

    Parameters
    ----------
    A : ndarray, shape (m, 2)
        The design.
    b : ndarray, shape (m,)
        The data.

    Returns
    -------
    x : ndarray, shape (2,)
        The coefficients, both >= 0.
    residual : float
        ``||A x - b||``, as :func:`scipy.optimize.nnls` returns it.
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    x, *_ = np.linalg.lstsq(A, b, rcond=None)
    if np.all(x >= 0):
        return x, float(np.linalg.norm(A @ x - b))
    candidates = [np.zeros(2)]
    for j in range(2):  # one column alone, the other's coefficient zero
        norm2 = float(A[:, j] @ A[:, j])
        if norm2 > 0:
            one = np.zeros(2)
            one[j] = max(0.0, float(A[:, j] @ b) / norm2)
            candidates.append(one)
    residuals = [float(np.linalg.norm(A @ c - b)) for c in candidates]
    best = int(np.argmin(residuals))
    return candidates[best], residuals[best]
