"""A drive with stops: its moving stretches' posteriors on the drive's samples.

Each stretch was estimated on its own, so its errors are drawn on their
own, with one calibration error per draw shared by all stretches (one FRF
made them all); outside the stretches there is no estimate and the draws
are NaN, as the profile is. The stretches' posteriors are of one track or
of ``p`` (:class:`roadfrf.estimation.posterior.Posterior`), the same for all;
a stretch at varying speed has one track's drawn by perturbation
(:class:`roadfrf.estimation.posterior_spatial.SpatialPosterior`), its
random numbers a run of their own in the same generator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .posterior_draws import (
    DEFAULT_DRAWS,
    DRAW_BLOCK_ELEMENTS,
    _count,
    positioned_streams,
)

__all__ = ["JoinedPosterior", "joined_posterior"]


@dataclass(frozen=True, eq=False)
class JoinedPosterior:
    """Posteriors of the moving stretches of a drive with stops, on the drive's samples.

    Each stretch was estimated on its own (:func:`roadfrf.estimation.stretches.join_profiles`);
    the module docstring says how they are drawn.

    Attributes
    ----------
    n_samples : int
        Samples of the drive.
    pieces : tuple of (int, int, Posterior)
        ``(start, stop, posterior)`` of each stretch, samples ``start:stop``.
    """

    n_samples: int
    pieces: tuple

    @property
    def solves_per_draw(self) -> bool:
        """Whether a stretch's draws are solves (a varying-speed stretch's)."""
        return any(q.solves_per_draw for _, _, q in self.pieces)

    @property
    def n_tracks(self) -> int:
        """Number of tracks ``p`` of the stretches' posteriors."""
        return self.pieces[0][2].n_tracks if self.pieces else 1

    def _lead(self) -> tuple[int, ...]:
        """``()`` for one-track stretches, ``(p,)`` for ``p`` tracks."""
        return self.pieces[0][2].mean_m.shape[:-1] if self.pieces else ()

    def averaged(self) -> JoinedPosterior:
        """The posterior of the mean of the tracks, stretch by stretch.

        Returns
        -------
        JoinedPosterior
            Each stretch's :meth:`~roadfrf.estimation.posterior.Posterior.averaged`.
        """
        pieces = tuple((a, b, q.averaged()) for a, b, q in self.pieces)
        return JoinedPosterior(self.n_samples, pieces)

    @property
    def band_m(self) -> tuple[float, float] | None:
        """The narrowest band of waves over the stretches (m)."""
        bands = [q.band_m for _, _, q in self.pieces if q.band_m is not None]
        return (max(b[0] for b in bands), min(b[1] for b in bands)) if bands else None

    @property
    def elevation_std_m(self) -> np.ndarray:
        """Standard deviation per sample (m): each stretch's, NaN between them."""
        out = np.full((*self._lead(), self.n_samples), np.nan)
        for start, stop, q in self.pieces:
            out[..., start:stop] = q.elevation_std_m
        return out

    def _calibration_draws(self, count: int, rng: np.random.Generator) -> np.ndarray | None:
        """One calibration for the whole drive: each draw's coefficients of the modes, or None."""
        modes = [q.calibration_modes_m for _, _, q in self.pieces]
        m = max((0 if c is None else c.shape[0] for c in modes), default=0)
        return rng.standard_normal((count, m)) if m else None

    def draw(self, n_draws: int = DEFAULT_DRAWS, seed=0) -> np.ndarray:
        """Profiles drawn from each stretch's posterior, NaN between the stretches.

        Parameters
        ----------
        n_draws : int
            Number of draws, >= 1.
        seed : int or numpy.random.Generator
            Source of the random numbers: the same seed, the same draws.

        Returns
        -------
        ndarray, shape (n_draws, n_samples) or (n_draws, p, n_samples)
            Elevations (m), of the stretches' shape.
        """
        count = _count(n_draws)
        rng = np.random.default_rng(seed)
        out = np.full((count, *self._lead(), self.n_samples), np.nan)
        z = self._calibration_draws(count, rng)
        for start, stop, q in self.pieces:  # one stretch after the other, one generator
            out[..., start:stop] = q.draw(count, rng, z)
        return out

    def draw_blocks(self, n_draws: int = DEFAULT_DRAWS, seed=0, rows=None):
        """The draws of :meth:`draw_tracks`, the same numbers, a block of draws at a time.

        Each stretch's random numbers are taken where :meth:`draw` takes
        them (:func:`roadfrf.estimation.posterior_draws.positioned_streams`),
        so that the memory in use is a block's, not all the draws'.

        Parameters
        ----------
        n_draws : int
            Number of draws, >= 1.
        seed : int or numpy.random.Generator
            Source of the random numbers: the same seed, the same draws.
        rows : int, optional
            Draws per block; by default ``DRAW_BLOCK_ELEMENTS`` values over
            the stretches' draw grids, at least one draw.

        Yields
        ------
        ndarray, shape (rows, p, n_samples)
            The next block of draws (m), NaN between the stretches; the last
            block may hold fewer.
        """
        count = _count(n_draws)
        rng = np.random.default_rng(seed)
        z = self._calibration_draws(count, rng)
        sizes = [q.stream_sizes(count, z is not None) for _, _, q in self.pieces]
        streams = positioned_streams(rng, [size for piece in sizes for size in piece])
        drawers, used = [], 0
        for (_, _, q), piece in zip(self.pieces, sizes, strict=True):
            drawers.append(q.block_drawer(streams[used : used + len(piece)]))
            used += len(piece)
        if rows is None:
            grid = sum(q.draw_grid_size(b - a) for a, b, q in self.pieces)
            rows = DRAW_BLOCK_ELEMENTS // max(self.n_tracks * grid, 1)
        step = max(1, int(rows))
        for first in range(0, count, step):
            b = min(step, count - first)
            out = np.full((b, self.n_tracks, self.n_samples), np.nan)
            zb = None if z is None else z[first : first + b]
            for (start, stop, _), draw in zip(self.pieces, drawers, strict=True):
                out[..., start:stop] = draw(b, zb)
            yield out

    def draw_tracks(self, n_draws: int = DEFAULT_DRAWS, seed=0) -> np.ndarray:
        """Draws as ``(n_draws, p, n_samples)`` whatever the tracks (:meth:`draw`).

        Parameters
        ----------
        n_draws : int
            Number of draws, >= 1.
        seed : int or numpy.random.Generator
            Source of the random numbers: the same seed, the same draws.

        Returns
        -------
        ndarray, shape (n_draws, p, n_samples)
            Elevations (m).
        """
        draws = self.draw(n_draws, seed)
        return draws.reshape(draws.shape[0], self.n_tracks, -1)


def joined_posterior(n_samples: int, stretches, profiles) -> JoinedPosterior | None:
    """Every stretch's posterior on a drive's samples, when each stretch has one; else None.

    Parameters
    ----------
    n_samples : int
        Samples of the drive.
    stretches : sequence of slice
        Each stretch's samples of the drive.
    profiles : sequence of roadfrf.records.Profile
        Each stretch's estimate.

    Returns
    -------
    JoinedPosterior or None
        None when a stretch has no posterior: no interval rather than a wrong one.
    """
    if not profiles or any(p.posterior is None for p in profiles):
        return None
    index = np.arange(n_samples)
    pieces = []
    for sl, p in zip(stretches, profiles, strict=True):
        idx = index[sl]
        pieces.append((int(idx[0]), int(idx[-1]) + 1, p.posterior))
    return JoinedPosterior(int(n_samples), tuple(pieces))
