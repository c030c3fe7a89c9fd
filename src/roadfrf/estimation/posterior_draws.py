"""Draws of stationary Gaussian road errors of a given spectrum, for one track or ``p``.

One track: per draw, complex Gaussian coefficients ``X_k`` with
``E |X_k|^2 = N G_e(n_k) / (2 dx)`` on the ``N``-point grid
``n_k = k / (N dx)`` and ``e = irfft(X)[:n]``, the discrete process whose
power per sample is ``G_e / (2 dx)``, variance ``integral G_e dn``.

``p`` tracks estimated together: their errors have per bin the ``p x p``
cross-spectral matrix ``G`` (Hermitian, positive semidefinite), and the
coefficients are ``X = L z`` with

.. math::

    L L^H = \\frac{N}{2\\,dx}\\,G, \\qquad z_j = a_j + i\\,b_j,\\quad a_j, b_j \\sim N(0, 1),

``L`` the lower Cholesky factor, taken column by column so that a singular
``G`` (a track the data do not tell from another) gives a zero column
instead of a failure.
"""

from __future__ import annotations

import numpy as np
import scipy.fft

from ..errors import InputError

__all__ = [
    "DEFAULT_DRAWS",
    "DEFAULT_LEVEL",
    "MAX_DRAWS",
    "check_draws",
    "correlated_errors",
]

#: Profiles drawn from the posterior for an IRI interval.
DEFAULT_DRAWS = 200
#: Most profiles drawn for an interval: each is a whole profile, and a 90 %
#: interval's quantiles are settled to a fraction of a percent long before.
MAX_DRAWS = 10_000
#: Probability of the central IRI interval.
DEFAULT_LEVEL = 0.9


def check_draws(n_draws) -> int:
    """``n_draws`` as an int from 1 to :data:`MAX_DRAWS`, or an :class:`InputError` naming it.

    Parameters
    ----------
    n_draws : int
        Profiles to draw.

    Returns
    -------
    int
        The same number.
    """
    if isinstance(n_draws, bool) or not isinstance(n_draws, int | np.integer) or n_draws < 1:
        raise InputError(
            f"n_draws = {n_draws!r}; a whole number of draws >= 1 is required.",
            parameter="n_draws",
        )
    if n_draws > MAX_DRAWS:
        raise InputError(
            f"n_draws = {n_draws}; at most {MAX_DRAWS:,} profiles are drawn for an interval "
            "(its quantiles are settled long before).",
            parameter="n_draws",
        )
    return int(n_draws)


_count = check_draws


def _draw_grid(n: int, spacing_m: float) -> tuple[int, np.ndarray]:
    """The FFT grid errors of an ``n``-sample estimate are drawn on.

    ``N`` is the fast FFT length of at least ``n + max(n // 4, 16)``
    samples (the record padded by a quarter), its bins ``n_k = k / (N dx)``.

    Parameters
    ----------
    n : int
        Samples of the estimate.
    spacing_m : float
        Their spacing ``dx`` (m).

    Returns
    -------
    n_fft : int
        ``N``.
    k_cyc_m : ndarray, shape (N // 2 + 1,)
        The bins' spatial frequencies (cycles/m).
    """
    n_fft = scipy.fft.next_fast_len(n + max(n // 4, 16), real=True)
    return n_fft, np.arange(n_fft // 2 + 1) / (n_fft * spacing_m)


def _on_draw_grid(
    k_cyc_m: np.ndarray, wavenumber_cyc_m: np.ndarray, values: np.ndarray, n_fft: int
) -> np.ndarray:
    """A real spectrum interpolated onto the draw grid of :func:`_draw_grid`.

    Linear between ``wavenumber_cyc_m``, zero outside them, and zero in the
    mean (``k = 0``) bin and, for an even ``N``, the Nyquist bin (it would be
    real: left empty, as it is out of band).

    Parameters
    ----------
    k_cyc_m : ndarray, shape (N // 2 + 1,)
        The grid's spatial frequencies (cycles/m).
    wavenumber_cyc_m : ndarray, shape (nf,)
        Ascending spatial frequencies the spectrum is given at (cycles/m).
    values : ndarray, shape (nf,)
        The spectrum there.
    n_fft : int
        ``N``.

    Returns
    -------
    ndarray, shape (N // 2 + 1,)
        The spectrum on the grid.
    """
    out = np.interp(k_cyc_m, wavenumber_cyc_m, values, 0.0, 0.0)
    out[0] = 0.0
    if n_fft % 2 == 0:
        out[-1] = 0.0
    return out


def _report_mismatch(n_report: int, n_drawn: int) -> InputError:
    """The error for a report whose segments are not those of the draws.

    Parameters
    ----------
    n_report : int
        Segments of the report.
    n_drawn : int
        Segments of the draws' IRI.

    Returns
    -------
    InputError
        The error to raise, naming both counts.
    """
    return InputError(
        f"The report has {n_report} segments and the draws {n_drawn}; the "
        "report of this profile with the same last_segment rule is required.",
        parameter="report",
    )


def correlated_errors(
    count: int,
    rng: np.random.Generator,
    n: int,
    spacing_m: float,
    wavenumber_cyc_m: np.ndarray,
    cross_psd_m2_cyc_m: np.ndarray,
) -> np.ndarray:
    """Errors of ``p`` tracks drawn jointly, ``X = L z`` per bin (module docstring).

    Column ``j`` of ``L`` on the draw grid of :func:`_draw_grid`:
    ``L_jj = sqrt(max(c G_jj - sum_{k<j} |L_jk|^2, 0))`` and
    ``L_ij = (c G_ij - sum_{k<j} L_ik conj(L_jk)) / L_jj`` below it (zero
    where ``L_jj = 0``), ``c = N / (4 dx)`` for ``E |z|^2 = 2``; ``G_ij``
    below the diagonal is taken as ``conj(G_ji)``. The ``z_j`` are drawn one
    after the other, real then imaginary part, each for every draw.

    Parameters
    ----------
    count : int
        Number of draws.
    rng : numpy.random.Generator
        Source of the random numbers.
    n : int
        Samples of each track.
    spacing_m : float
        Their spacing ``dx`` (m).
    wavenumber_cyc_m : ndarray, shape (nf,)
        Ascending spatial frequencies ``G`` is given at (cycles/m).
    cross_psd_m2_cyc_m : ndarray, shape (p, p, nf)
        ``G`` (m^2 per cycle/m); only its diagonal and upper triangle are read.

    Returns
    -------
    ndarray, shape (count, p, n)
        Errors (m).
    """
    G = np.asarray(cross_psd_m2_cyc_m)
    p = G.shape[0]
    n_fft, k = _draw_grid(n, spacing_m)

    def _on_grid(values):
        return _on_draw_grid(k, wavenumber_cyc_m, values, n_fft)

    scale = n_fft / (2.0 * spacing_m) / 2.0  # E|z|^2 = 2 for z = a + j b, a, b standard normal
    L = [[None] * p for _ in range(p)]
    for j in range(p):
        g_jj = scale * _on_grid(np.real(G[j, j]))
        if j:
            g_jj = g_jj - sum(np.abs(L[j][m]) ** 2 for m in range(j))
        L[j][j] = np.sqrt(np.clip(g_jj, 0.0, None))
        positive = L[j][j] > 0
        divisor = np.where(positive, L[j][j], 1.0)
        for i in range(j + 1, p):
            g_ji = _on_grid(G[j, i].real) + 1j * _on_grid(G[j, i].imag)
            num = scale * np.conj(g_ji)
            if j:
                num = num - sum(L[i][m] * np.conj(L[j][m]) for m in range(j))
            L[i][j] = np.where(positive, num / divisor, 0.0)
    shape = (count, k.size)
    z = [rng.standard_normal(shape) + 1j * rng.standard_normal(shape) for _ in range(p)]
    X = np.stack([_lower_row(L[i], z, i) for i in range(p)], axis=1)
    return scipy.fft.irfft(X, n=n_fft, axis=-1)[..., :n]


def _lower_row(row, z, i: int) -> np.ndarray:
    """``sum_{j<=i} L_ij z_j``, summed from ``j = 0``.

    Parameters
    ----------
    row : list of ndarray
        Row ``i`` of ``L``.
    z : list of ndarray, shape (count, nk)
        The standard coefficients.
    i : int
        The row.

    Returns
    -------
    ndarray, shape (count, nk)
        The row's coefficients ``X_i``.
    """
    out = row[0] * z[0]
    for j in range(1, i + 1):
        out = out + row[j] * z[j]
    return out
