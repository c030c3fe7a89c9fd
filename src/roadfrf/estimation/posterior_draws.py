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

from collections.abc import Callable

import numpy as np
import scipy.fft

from ..errors import InputError

__all__ = [
    "DEFAULT_DRAWS",
    "DEFAULT_LEVEL",
    "DRAW_BLOCK_ELEMENTS",
    "MAX_DRAWS",
    "check_draws",
    "correlated_errors",
    "positioned_streams",
    "calibration_shift",
    "block_rows",
    "stream_sizes",
    "block_drawer",
]

#: Profiles drawn from the posterior for an IRI interval.
DEFAULT_DRAWS = 200
#: Most profiles drawn for an interval: each is a whole profile, and a 90 %
#: interval's quantiles are settled to a fraction of a percent long before.
MAX_DRAWS = 10_000
#: Probability of the central IRI interval.
DEFAULT_LEVEL = 0.9
#: Values (draws x tracks x FFT bins) of one block of draws: an interval's
#: draws are made and rated a block at a time, at least one draw per block.
DRAW_BLOCK_ELEMENTS = 2**21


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
    L, n_fft = _cholesky_factor(n, spacing_m, wavenumber_cyc_m, cross_psd_m2_cyc_m)
    shape = (count, n_fft // 2 + 1)
    z = [rng.standard_normal(shape) + 1j * rng.standard_normal(shape) for _ in range(len(L))]
    return _correlated(L, z, n_fft, n)


def _cholesky_factor(
    n: int, spacing_m: float, wavenumber_cyc_m: np.ndarray, cross_psd_m2_cyc_m: np.ndarray
) -> tuple[list, int]:
    """``L`` of :func:`correlated_errors` on the draw grid, row by row, and the grid's ``N``.

    Parameters
    ----------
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
    L : list of list of ndarray
        ``L[i][j]``, shape ``(N // 2 + 1,)``, for ``j <= i``.
    n_fft : int
        ``N``.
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
    return L, n_fft


def _correlated(L: list, z: list, n_fft: int, n: int) -> np.ndarray:
    """Errors ``irfft(L z)[:n]`` of ``p`` tracks from their standard coefficients.

    Parameters
    ----------
    L : list of list of ndarray
        From :func:`_cholesky_factor`.
    z : list of ndarray, shape (count, N // 2 + 1)
        ``z_j`` of each track, complex.
    n_fft : int
        ``N``.
    n : int
        Samples of each track.

    Returns
    -------
    ndarray, shape (count, p, n)
        Errors (m).
    """
    X = np.stack([_lower_row(L[i], z, i) for i in range(len(L))], axis=1)
    return scipy.fft.irfft(X, n=n_fft, axis=-1)[..., :n]


def calibration_shift(z, modes: np.ndarray) -> np.ndarray:
    """Each draw's calibration error ``sum_k z_k Delta r_k``, one draw at a time.

    A product of a vector and a matrix per draw: a matrix product over many
    draws rounds each draw's sum differently with the number of draws it is
    given, and a block of draws must be the same numbers as all of them.

    Parameters
    ----------
    z : array_like, shape (count, >= m)
        The standard normal coefficients, one row per draw (the first ``m``
        columns used).
    modes : ndarray, shape (m, ...)
        ``Delta r_k`` (m).

    Returns
    -------
    ndarray, shape (count, modes[0].size)
        The draws' shifts (m), flattened.
    """
    m = modes.shape[0]
    flat = modes.reshape(m, -1)
    coefficients = np.asarray(z, dtype=float)[:, :m]
    out = np.empty((coefficients.shape[0], flat.shape[1]))
    for i, row in enumerate(coefficients):
        np.matmul(row, flat, out=out[i])
    return out


#: Standard normals skipped at a time while the streams of :func:`positioned_streams` are placed.
_SKIP_CHUNK = 2**20


def positioned_streams(rng: np.random.Generator, sizes) -> list[np.random.Generator]:
    """Generators placed where consecutive runs of standard normals of ``rng`` begin.

    Run ``j`` holds ``sizes[j]`` values; stream ``j`` gives, value after
    value, the numbers ``rng.standard_normal`` would give for that run had
    the runs been drawn one after the other in one call each (its
    generator's values do not depend on how they are grouped into calls).
    ``rng`` is left where the last run ends, as if it had drawn them all.
    Placing them draws every run once, ``_SKIP_CHUNK`` values at a time:
    twice the random numbers, and memory for a chunk, not a run.

    Parameters
    ----------
    rng : numpy.random.Generator
        The source, at the start of the first run.
    sizes : sequence of int
        Values in each run.

    Returns
    -------
    list of numpy.random.Generator
        One per run, at its start.
    """
    streams = []
    for size in sizes:
        stream = np.random.Generator(type(rng.bit_generator)())
        stream.bit_generator.state = rng.bit_generator.state
        streams.append(stream)
        left = int(size)
        while left > 0:
            rng.standard_normal(min(left, _SKIP_CHUNK))
            left -= _SKIP_CHUNK
    return streams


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


def block_rows(posterior) -> int:
    """Draws per block of ``Posterior.draw_blocks``: ``DRAW_BLOCK_ELEMENTS // (p N)``, at least 1.

    Parameters
    ----------
    posterior : roadfrf.estimation.posterior.Posterior
        The posterior drawn from.

    Returns
    -------
    int
        ``max(1, DRAW_BLOCK_ELEMENTS // (p N))``, ``N`` the draw grid's length.
    """
    n_fft, _ = _draw_grid(posterior.mean_m.shape[-1], posterior.spacing_m)
    return max(1, DRAW_BLOCK_ELEMENTS // (posterior.n_tracks * n_fft))


def stream_sizes(posterior, n_draws: int, calibration_z_given: bool) -> list[int]:
    """How many standard normals ``Posterior.draw_errors`` takes, run by run, for ``n_draws``.

    The real then the imaginary parts of each track's coefficients,
    ``n_draws (N // 2 + 1)`` each, and the calibration's coefficients,
    ``n_draws m``, when there are modes and they are not given.

    Parameters
    ----------
    posterior : roadfrf.estimation.posterior.Posterior
        The posterior drawn from.
    n_draws : int
        Number of draws.
    calibration_z_given : bool
        Whether the calibration's coefficients are given.

    Returns
    -------
    list of int
        The runs' sizes, in the order they are drawn.
    """
    n_fft, _ = _draw_grid(posterior.mean_m.shape[-1], posterior.spacing_m)
    sizes = [n_draws * (n_fft // 2 + 1)] * (2 * posterior.n_tracks)
    modes = posterior.calibration_modes_m
    if modes is not None and modes.shape[0] and not calibration_z_given:
        sizes.append(n_draws * modes.shape[0])
    return sizes


def block_drawer(posterior, streams) -> Callable:
    """The draws of ``Posterior.draw_tracks``, a block of consecutive draws per call.

    One track: ``X = scale (a + i b)`` and ``e = irfft(X)[:n]`` as
    ``Posterior.draw_errors`` makes them; ``p`` tracks: ``X = L z``
    (:func:`correlated_errors`); with calibration modes ``z_c @ Delta r``
    added; the estimate added to each.

    Parameters
    ----------
    posterior : roadfrf.estimation.posterior.Posterior
        The posterior drawn from.
    streams : list of numpy.random.Generator
        At the start of the runs of :func:`stream_sizes`
        (:func:`roadfrf.estimation.posterior_draws.positioned_streams`).

    Returns
    -------
    callable
        ``draw(rows, calibration_z=None)``: the next ``rows`` draws,
        ``(rows, p, n)`` (m), the numbers ``Posterior.draw_tracks`` gives
        those draws; ``calibration_z`` their rows of the given coefficients.
    """
    n = posterior.mean_m.shape[-1]
    p = posterior.n_tracks
    n_fft, k_cyc_m = _draw_grid(n, posterior.spacing_m)
    if p > 1:
        L, _ = _cholesky_factor(
            n, posterior.spacing_m, posterior.wavenumber_cyc_m, posterior.error_psd_m2_cyc_m
        )
    else:
        g_e = posterior.error_psd_m2_cyc_m
        g_e = g_e if g_e.ndim == 1 else np.real(g_e[0, 0])
        psd = _on_draw_grid(k_cyc_m, posterior.wavenumber_cyc_m, g_e, n_fft)
        scale = np.sqrt(n_fft * psd / (2.0 * posterior.spacing_m) / 2.0)
    modes = posterior.calibration_modes_m
    m = 0 if modes is None else modes.shape[0]

    def draw(rows: int, calibration_z=None) -> np.ndarray:
        """The next ``rows`` draws, ``(rows, p, n)`` (m).

        Parameters
        ----------
        rows : int
            Draws in the block.
        calibration_z : ndarray, shape (rows, >= m), optional
            Their calibration's coefficients; taken from the last stream when
            omitted.

        Returns
        -------
        ndarray, shape (rows, p, n)
            The draws (m).
        """
        shape = (rows, k_cyc_m.size)
        if p > 1:
            z = [
                streams[2 * j].standard_normal(shape)
                + 1j * streams[2 * j + 1].standard_normal(shape)
                for j in range(p)
            ]
            errors = _correlated(L, z, n_fft, n)
        else:
            X = scale * (streams[0].standard_normal(shape) + 1j * streams[1].standard_normal(shape))
            errors = scipy.fft.irfft(X, n=n_fft, axis=-1)[:, :n].reshape(
                rows, *posterior.mean_m.shape
            )
        if m:
            zc = (
                calibration_z
                if calibration_z is not None
                else streams[2 * p].standard_normal((rows, m))
            )
            errors += calibration_shift(zc, modes).reshape(errors.shape)
        return (posterior.mean_m + errors).reshape(rows, p, n)

    return draw
