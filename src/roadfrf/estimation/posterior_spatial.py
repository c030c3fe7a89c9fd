"""The varying-speed estimate's posterior, drawn by perturbation through its own solver.

The spatial inversion (:mod:`roadfrf.estimation.spatial`) solves, in the
whitened road ``w`` (``r = C^{1/2} w``, prior ``w ~ N(0, I)``),

.. math::

    (I + \\Phi^T \\Phi)\\, \\hat w = \\Phi^T \\Sigma^{-1/2} y,

so the posterior of ``w`` is ``N(\\hat w, (I + \\Phi^T \\Phi)^{-1})``. Its
error is drawn by perturbing both the data and the prior with standard
normal vectors ``e_1`` (one per recorded sample and channel) and ``e_0``
(one per grid point) and solving the same system again,

.. math::

    \\delta = (I + \\Phi^T \\Phi)^{-1} (\\Phi^T e_1 + e_0), \\qquad
    \\operatorname{cov} \\delta = (I + \\Phi^T \\Phi)^{-1}
    (\\Phi^T \\Phi + I) (I + \\Phi^T \\Phi)^{-1} = (I + \\Phi^T \\Phi)^{-1},

exactly the posterior's covariance (perturbation-optimisation, Papandreou
and Yuille 2010; Orieux, Feron and Giovannelli 2012), whatever the speed
does along the drive: each draw is one preconditioned conjugate-gradient
solve of the estimate's own operator, to :data:`DRAW_RTOL`, the draws of
a block solved together (:func:`block_cg`). The error at
the samples is ``C^{1/2} delta`` through the estimate's band and its rear
contact's interpolation, as the estimate itself. The noise and the road
spectrum are the ones the estimate took from the drive (plugged in, as the
constant-speed posterior's are).

**The calibration's error.** A calibrated FRF that carries its parameters'
covariance changes ``Phi`` by ``d Phi_k`` along each principal direction
``d_k`` of that covariance (:mod:`roadfrf.estimation.calibration_modes`),
and the estimate to first order by

.. math::

    \\Delta w_k = -(I + \\Phi^T \\Phi)^{-1} \\Phi^T\\, d\\Phi_k\\, \\hat w,

the spatial form of the constant-speed ``-K dH R_hat``: one more solve
per direction, made once, the first time a draw asks for it. Each draw
adds ``sum_k z_k C^{1/2} Delta w_k`` with one standard normal ``z`` per
draw, drawn after its perturbations (and shared by a drive's stretches).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import InputError
from ..threads import one_blas_thread
from .posterior_draws import DEFAULT_DRAWS, _count, calibration_shift, positioned_streams

__all__ = ["DRAW_RTOL", "PerturbationSolver", "SpatialPosterior", "block_cg"]

#: Relative residual at which a draw's conjugate gradients stop: a draw's own
#: error is then a thousandth of its spread.
DRAW_RTOL = 1e-3
#: Most conjugate-gradient iterations of one draw.
DRAW_MAXITER = 2000
#: Draws made one after the other in one block of :meth:`SpatialPosterior.draw_blocks`.
BLOCK_DRAWS = 16
#: Draws the pointwise standard deviation is estimated from.
STD_DRAWS = 64


def block_cg(apply, precondition, rhs: np.ndarray, rtol: float, maxiter: int):
    """Preconditioned conjugate gradients for the rows of ``rhs`` at once, each on its own.

    The textbook recursion (Hestenes and Stiefel) with a step ``alpha`` and
    a direction update ``beta`` per row; a row that has reached
    ``|r| <= rtol |b|`` takes no further step, and ``A`` and ``M^-1`` are
    applied to the rows still going only. Every reduction is taken row by
    row (``np.sum`` along the row), so with ``apply`` and ``precondition``
    row by row too a row's solution is, bit for bit, the one its own run
    would give.

    Parameters
    ----------
    apply, precondition : callable
        ``A`` and ``M^-1``, each mapping ``(k, N)`` to ``(k, N)`` row by row
        (``A`` symmetric positive definite).
    rhs : ndarray, shape (k, N)
        The right-hand sides ``b``.
    rtol : float
        Relative residual at which a row stops.
    maxiter : int
        Most iterations.

    Returns
    -------
    x : ndarray, shape (k, N)
        The solutions.
    converged : bool
        Whether every row reached ``rtol``.
    """
    x = np.zeros_like(rhs)
    r = rhs.copy()
    z = precondition(r)
    p = z.copy()
    rz = np.sum(r * z, axis=1)
    goal = rtol * np.linalg.norm(rhs, axis=1)
    done = np.linalg.norm(r, axis=1) <= goal
    for _ in range(maxiter):
        live = np.flatnonzero(~done)
        if live.size == 0:
            return x, True
        pl = p[live]
        ap = apply(pl)
        alpha = rz[live] / np.sum(pl * ap, axis=1)
        x[live] += alpha[:, None] * pl
        r[live] -= alpha[:, None] * ap
        rl = r[live]
        done[live] = np.linalg.norm(rl, axis=1) <= goal[live]
        zl = precondition(rl)
        rz_next = np.sum(rl * zl, axis=1)
        p[live] = zl + (rz_next / rz[live])[:, None] * pl
        rz[live] = rz_next
    return x, bool(done.all())


@dataclass(frozen=True, eq=False)
class PerturbationSolver:
    """What the spatial inversion solved with, kept to draw its posterior's errors.

    Attributes
    ----------
    normal, precondition : callable
        ``I + Phi^T Phi`` and its preconditioner, each on the rows of a
        ``(k, n_x)`` array.
    adjoint : callable
        ``Phi^T``: ``(k, q, n)`` -> ``(k, n_x)``, the data's weights included.
    data_shape : (int, int)
        ``(q, n)``: channels and samples.
    size : int
        ``n_x``, the grid's values.
    at_samples : callable
        ``(k, n_x)`` whitened roads -> ``(k, n)`` elevations at the samples,
        in the estimate's band (m).
    frf_change : callable
        ``-Phi^T d Phi_k w_hat`` for each direction of the FRF's error,
        ``(m, n_x)``, or ``None`` without a covariance (module docstring).
    """

    normal: Callable[[np.ndarray], np.ndarray] = field(repr=False)
    precondition: Callable[[np.ndarray], np.ndarray] = field(repr=False)
    adjoint: Callable[[np.ndarray], np.ndarray] = field(repr=False)
    data_shape: tuple[int, int]
    size: int
    at_samples: Callable[[np.ndarray], np.ndarray] = field(repr=False)
    frf_change: Callable[[], np.ndarray | None] = field(default=lambda: None, repr=False)

    @property
    def draw_size(self) -> int:
        """Standard normals one draw takes: ``e_1`` then ``e_0``, ``q n + n_x``."""
        return int(np.prod(self.data_shape)) + self.size

    def calibration_modes(self) -> np.ndarray | None:
        """``C^{1/2} Delta w_k`` at the samples: the estimate's change along each direction.

        Returns
        -------
        ndarray, shape (m, n), or None
            ``Delta r_k`` (m); ``None`` when the FRF carries no covariance.
        """
        rhs = self.frf_change()
        if rhs is None:
            return None
        return self.at_samples(self._solve(rhs))

    def _solve(self, rhs: np.ndarray) -> np.ndarray:
        """``(I + Phi^T Phi)^{-1}`` of each row of ``rhs``, to :data:`DRAW_RTOL`."""
        with one_blas_thread():
            delta, converged = block_cg(
                self.normal, self.precondition, rhs, DRAW_RTOL, DRAW_MAXITER
            )
        if not converged:
            raise InputError(
                "The varying-speed estimate's posterior could not be drawn: its solver did "
                f"not reach {DRAW_RTOL:g} in {DRAW_MAXITER} iterations."
            )
        return delta

    def errors(self, count: int, rng: np.random.Generator) -> np.ndarray:
        """``count`` draws of the estimate's error at its samples (module docstring).

        The draws' systems are solved together (:func:`block_cg`), each to
        :data:`DRAW_RTOL` on its own.

        Parameters
        ----------
        count : int
            Draws, >= 0.
        rng : numpy.random.Generator
            Source of ``e_1`` then ``e_0``, draw after draw.

        Returns
        -------
        ndarray, shape (count, n)
            Errors (m), ``n`` the length of :attr:`at_samples`' rows.
        """
        if count == 0:
            return np.empty((0, self.data_shape[1]))
        e1, e0 = [], []
        for _ in range(count):  # each draw's numbers in turn
            e1.append(rng.standard_normal(self.data_shape))
            e0.append(rng.standard_normal(self.size))
        return self.at_samples(self._solve(self.adjoint(np.stack(e1)) + np.stack(e0)))


@dataclass(frozen=True, eq=False)
class SpatialPosterior:
    """Posterior of a varying-speed estimate of one track: its mean and its solver.

    The draws are :class:`PerturbationSolver`'s, each a solve; the interval
    code reads it as it reads :class:`~roadfrf.estimation.posterior.Posterior`.

    Attributes
    ----------
    mean_m : ndarray, shape (n,)
        The estimate (m).
    solver : PerturbationSolver
        The inversion's operator.
    band_m : (float, float) or None
        The band of waves estimated (m).
    """

    mean_m: np.ndarray
    solver: PerturbationSolver = field(repr=False)
    band_m: tuple[float, float] | None = None

    #: Each draw is a solve of the estimate's own system (about half an
    #: estimate's time): a report draws only when asked to.
    solves_per_draw = True

    @property
    def n_tracks(self) -> int:
        """Number of tracks: 1."""
        return 1

    @property
    def tracks_m(self) -> np.ndarray:
        """The mean as ``(1, n)`` (m)."""
        return self.mean_m.reshape(1, -1)

    def track(self, i: int) -> SpatialPosterior:
        """Track ``i``'s posterior: itself for ``i = 0``.

        Parameters
        ----------
        i : int
            0.

        Returns
        -------
        SpatialPosterior
            Itself.
        """
        if i != 0:
            raise InputError(f"track {i!r}: a one-track posterior has track 0 only.")
        return self

    def averaged(self) -> SpatialPosterior:
        """The posterior of the mean of the tracks: itself, for one track.

        Returns
        -------
        SpatialPosterior
            Itself.
        """
        return self

    @cached_property
    def calibration_modes_m(self) -> np.ndarray | None:
        """``Delta r_k`` (m), ``(m, n)``: the calibration's error, solved on first use; or None."""
        modes = self.solver.calibration_modes()
        if modes is not None:
            modes.setflags(write=False)
        return modes

    @cached_property
    def elevation_std_m(self) -> np.ndarray:
        """Standard deviation of the error at each sample (m).

        The perturbations' part from :data:`STD_DRAWS` draws, the
        calibration's exactly (``sum_k Delta r_k^2``).
        """
        var = np.var(self.solver.errors(STD_DRAWS, np.random.default_rng(0)), axis=0)
        if self.calibration_modes_m is not None:
            var += np.sum(self.calibration_modes_m**2, axis=0)
        return np.sqrt(var)

    def draw_grid_size(self, n: int) -> int:
        """Values one draw of ``n`` samples takes: ``n``, at the samples themselves.

        Parameters
        ----------
        n : int
            Samples drawn.

        Returns
        -------
        int
            ``n``.
        """
        return n

    def stream_sizes(self, n_draws: int, calibration_z_given: bool) -> list[int]:
        """The runs of standard normals ``n_draws`` draws take, in the order they are drawn.

        Parameters
        ----------
        n_draws : int
            Number of draws.
        calibration_z_given : bool
            Whether the calibration's coefficients are given.

        Returns
        -------
        list of int
            The perturbations' ``n_draws`` :attr:`PerturbationSolver.draw_size`,
            then the calibration's ``n_draws m`` when there are modes and
            they are not given.
        """
        sizes = [n_draws * self.solver.draw_size]
        modes = self.calibration_modes_m
        if modes is not None and not calibration_z_given:
            sizes.append(n_draws * modes.shape[0])
        return sizes

    def _errors(self, count: int, streams, calibration_z) -> np.ndarray:
        """``count`` errors: perturbations from ``streams[0]``, the calibration's added.

        The calibration's coefficients are ``calibration_z`` or, when it is
        None, drawn from ``streams[-1]``.
        """
        errors = self.solver.errors(count, streams[0])
        modes = self.calibration_modes_m
        if modes is not None:
            m = modes.shape[0]
            z = streams[-1].standard_normal((count, m)) if calibration_z is None else calibration_z
            errors += calibration_shift(z, modes)
        return errors

    def draw_errors(self, n_draws: int, seed, calibration_z=None) -> np.ndarray:
        """Errors drawn from the posterior at the estimate's samples.

        Parameters
        ----------
        n_draws : int
            Number of draws, >= 1.
        seed : int or numpy.random.Generator
            Source of the random numbers: the same seed, the same draws.
        calibration_z : ndarray, shape (n_draws, >= m), optional
            The calibration's standard normal coefficients (a drive's,
            shared by its stretches); drawn after the perturbations when
            omitted. Unused without modes.

        Returns
        -------
        ndarray, shape (n_draws, n)
            Errors (m).
        """
        rng = np.random.default_rng(seed)
        return self._errors(_count(n_draws), [rng], calibration_z)

    def draw(self, n_draws: int = DEFAULT_DRAWS, seed=0, calibration_z=None) -> np.ndarray:
        """Profiles drawn from the posterior: the estimate plus :meth:`draw_errors`.

        Parameters
        ----------
        n_draws : int
            Number of draws, >= 1.
        seed : int or numpy.random.Generator
            Source of the random numbers.
        calibration_z : ndarray, shape (n_draws, >= m), optional
            The calibration's coefficients, as in :meth:`draw_errors`.

        Returns
        -------
        ndarray, shape (n_draws, n)
            Elevations (m).
        """
        return self.mean_m + self.draw_errors(n_draws, seed, calibration_z)

    def draw_tracks(self, n_draws: int = DEFAULT_DRAWS, seed=0, calibration_z=None) -> np.ndarray:
        """Draws as ``(n_draws, 1, n)`` (:meth:`draw`).

        Parameters
        ----------
        n_draws : int
            Number of draws, >= 1.
        seed : int or numpy.random.Generator
            Source of the random numbers.
        calibration_z : ndarray, shape (n_draws, >= m), optional
            The calibration's coefficients, as in :meth:`draw_errors`.

        Returns
        -------
        ndarray, shape (n_draws, 1, n)
            Elevations (m).
        """
        return self.draw(n_draws, seed, calibration_z)[:, None, :]

    def block_drawer(self, streams) -> Callable:
        """The draws of one run of draws, a block of consecutive draws per call.

        Parameters
        ----------
        streams : list of numpy.random.Generator
            At the start of the runs of :meth:`stream_sizes`
            (:func:`roadfrf.estimation.posterior_draws.positioned_streams`).

        Returns
        -------
        callable
            ``draw(rows, calibration_z=None)``: the next ``rows`` draws,
            ``(rows, 1, n)`` (m), the numbers :meth:`draw_tracks` gives them.
        """

        def draw(rows: int, calibration_z=None) -> np.ndarray:
            """The next ``rows`` draws of the run.

            Parameters
            ----------
            rows : int
                Number of draws.
            calibration_z : ndarray, shape (rows, >= m), optional
                Their calibration's coefficients; taken from the last stream
                when omitted.

            Returns
            -------
            ndarray, shape (rows, 1, n)
                Elevations (m).
            """
            return (self.mean_m + self._errors(rows, streams, calibration_z))[:, None, :]

        return draw

    def draw_blocks(self, n_draws: int = DEFAULT_DRAWS, seed=0, calibration_z=None, rows=None):
        """The draws of :meth:`draw_tracks`, the same numbers, a block at a time.

        Parameters
        ----------
        n_draws : int
            Number of draws, >= 1.
        seed : int or numpy.random.Generator
            Source of the random numbers.
        calibration_z : ndarray, shape (n_draws, >= m), optional
            The calibration's coefficients, as in :meth:`draw_errors`.
        rows : int, optional
            Draws per block (:data:`BLOCK_DRAWS` by default).

        Yields
        ------
        ndarray, shape (rows, 1, n)
            The next block of draws (m); the last may hold fewer.
        """
        count = _count(n_draws)
        rng = np.random.default_rng(seed)
        sizes = self.stream_sizes(count, calibration_z is not None)
        draw = self.block_drawer(positioned_streams(rng, sizes) if len(sizes) > 1 else [rng])
        step = BLOCK_DRAWS if rows is None else max(1, int(rows))
        for first in range(0, count, step):
            z = None if calibration_z is None else calibration_z[first : first + step]
            yield draw(min(step, count - first), z)
