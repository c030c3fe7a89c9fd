"""The former two-path posterior's names on the one posterior, for one release.

A full car's estimate carried a ``WheelPathsPosterior`` with ``left``,
``right``, ``cross_psd_m2_cyc_m``, ``mean`` and ``draw_paths``; its
posterior is now a :class:`roadfrf.estimation.posterior.Posterior` of two
tracks, and these names read it the former way with a deprecation warning.
"""

from __future__ import annotations

import warnings

import numpy as np

__all__ = ["WheelPathsViews"]


def _deprecated(name: str, instead: str) -> None:
    """Warn that ``name`` of a two-track posterior is now ``instead``.

    Parameters
    ----------
    name : str
        The former name.
    instead : str
        What replaces it.
    """
    warnings.warn(
        f"Posterior.{name} is deprecated; use Posterior.{instead}.",
        DeprecationWarning,
        stacklevel=3,
    )


class WheelPathsViews:
    """``left``, ``right``, ``cross_psd_m2_cyc_m``, ``mean`` and ``draw_paths`` of two tracks."""

    __slots__ = ()

    def _two(self, name: str) -> None:
        """Refuse the former two-path names on a posterior of another number of tracks.

        Parameters
        ----------
        name : str
            The name asked for.
        """
        if self.n_tracks != 2:
            raise AttributeError(
                f"{name} is a two-track posterior's; this one has {self.n_tracks}."
            )

    @property
    def left(self):
        """The left path's marginal posterior, ``track(0)`` (deprecated)."""
        self._two("left")
        _deprecated("left", "track(0)")
        return self.track(0)

    @property
    def right(self):
        """The right path's marginal posterior, ``track(1)`` (deprecated)."""
        self._two("right")
        _deprecated("right", "track(1)")
        return self.track(1)

    @property
    def cross_psd_m2_cyc_m(self) -> np.ndarray:
        """``G_lr``, ``error_psd_m2_cyc_m[0, 1]`` (deprecated)."""
        self._two("cross_psd_m2_cyc_m")
        _deprecated("cross_psd_m2_cyc_m", "error_psd_m2_cyc_m[0, 1]")
        return self.error_psd_m2_cyc_m[0, 1]

    @property
    def mean(self):
        """The posterior of the mean of the two paths, ``averaged()`` (deprecated)."""
        self._two("mean")
        _deprecated("mean", "averaged()")
        return self.averaged()

    def draw_paths(self, n_draws: int = 200, seed=0) -> np.ndarray:
        """Both paths drawn jointly, paths first (deprecated: ``draw`` gives ``(n_draws, 2, n)``).

        Parameters
        ----------
        n_draws : int
            Number of draws, >= 1.
        seed : int or numpy.random.Generator
            Source of the random numbers.

        Returns
        -------
        ndarray, shape (2, n_draws, n)
            Left and right elevations (m).
        """
        self._two("draw_paths")
        _deprecated("draw_paths", "draw (draws first)")
        return np.moveaxis(self.draw(n_draws, seed), 1, 0)
