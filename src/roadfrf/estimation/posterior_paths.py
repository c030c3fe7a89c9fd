"""How sure a full car's estimate of its wheel paths is: their joint posterior.

The multichannel Wiener estimate (:mod:`roadfrf.estimation.tracks`) has per
bin the posterior error covariance of the ``p`` paths

.. math::

    P = E[(\\hat R - R)(\\hat R - R)^H] = n\\,(S G + n I)^{-1} S,

a ``p x p`` matrix: each path's error spectrum on its diagonal and their
cross-spectra off it (the paths' errors are correlated where the sensors
see their sum better than their difference). As for one track, an
``n``-sample block's bin holds ``n`` times the power per sample, so the
spatial error spectra are ``G = 2 |v| P / (n f_s)`` at ``f / |v|``
cycles/m: the :class:`roadfrf.estimation.posterior.Posterior` of ``p``
tracks, which draws them jointly.

**Honest at the stated level.** Over 240 simulated segments of 100 m
(classes A-C, five drives each, exact FRF, 5 % noise, the noise and the
road spectra from the data; ``benchmarks/bench_fullcar.py``) the nominal
90 % intervals hold the true IRI in 89.2, 87.9 and 86.7 % of the segments
(left path, right path, MRI) with all seven sensors, and in 88.8, 89.6 and
87.1 % with the body's three alone. The posterior is stationary: the first
and last segment of a record, where the data stop, hold the truth less
often than the others (70 to 90 % of the 30 end segments per figure, 88 to
90 % of the 210 others). It takes the FRF as exact: a calibrated FRF's own
error is not in it, and with the FRF the benchmark calibrates from
simulated hump passes the intervals hold the truth in 87.5, 85.4 and
83.3 % of the same segments (MRI short of 85 %).
"""

from __future__ import annotations

import warnings

import numpy as np

from .posterior import Posterior

__all__ = ["WheelPathsPosterior", "wheel_paths_posterior"]


def wheel_paths_posterior(paths_m: np.ndarray, inversion, speed_m_s: float, fs_hz: float):
    """The joint posterior of a constant-speed estimate of ``p`` paths, from its inversion.

    Parameters
    ----------
    paths_m : ndarray, shape (p, n)
        The estimated paths (m), left and right for a full car.
    inversion : roadfrf.estimation.tracks.TracksInversion
        What :func:`roadfrf.estimation.blocks.invert_block` returned with them.
    speed_m_s : float
        Signed speed of the block (m/s).
    fs_hz : float
        Sampling rate (Hz).

    Returns
    -------
    Posterior
        Of ``p`` tracks, ``G = 2 |v| P / (n f_s)`` of the inversion's posterior ``P``.
    """
    f = np.asarray(inversion.freq_hz, dtype=float)
    order = np.argsort(f)
    v = abs(float(speed_m_s))
    n = paths_m.shape[1]
    G = 2.0 * v * np.asarray(inversion.posterior)[..., order] / (n * fs_hz)
    return Posterior(
        mean_m=paths_m,
        spacing_m=v / fs_hz,
        wavenumber_cyc_m=f[order] / v,
        error_psd_m2_cyc_m=G,
        band_m=inversion.band_m,
    )


class _TwoTrackPosterior(type):
    """``isinstance(x, WheelPathsPosterior)``: a :class:`Posterior` of two tracks."""

    def __instancecheck__(cls, instance) -> bool:
        return isinstance(instance, Posterior) and instance.n_tracks == 2


class WheelPathsPosterior(metaclass=_TwoTrackPosterior):
    """The former two-path posterior: now a :class:`Posterior` of two tracks (deprecated).

    ``WheelPathsPosterior(left, right, cross_psd_m2_cyc_m)`` returns the
    :class:`Posterior` of mean ``(2, n)`` and error spectrum ``[[G_ll,
    G_lr], [conj(G_lr), G_rr]]``, with a deprecation warning; an estimate's
    two-path posterior is an instance of it.
    """

    def __new__(cls, left: Posterior, right: Posterior, cross_psd_m2_cyc_m) -> Posterior:
        """The :class:`Posterior` of both paths, with a deprecation warning.

        Parameters
        ----------
        left, right : Posterior
            Each path's marginal posterior, on the same samples and wavenumbers.
        cross_psd_m2_cyc_m : ndarray, shape (nf,), complex
            Cross-spectrum of the two paths' errors, ``G_lr`` (m^2 per cycle/m).

        Returns
        -------
        Posterior
            Of mean ``(2, n)``.
        """
        warnings.warn(
            "WheelPathsPosterior is deprecated; a Posterior of mean (2, n) and error "
            "spectrum (2, 2, nf) holds both paths.",
            DeprecationWarning,
            stacklevel=2,
        )
        g_lr = np.asarray(cross_psd_m2_cyc_m, dtype=complex)
        G = np.array(
            [
                [left.error_psd_m2_cyc_m, g_lr],
                [np.conj(g_lr), right.error_psd_m2_cyc_m],
            ],
            dtype=complex,
        )
        return Posterior(
            mean_m=np.stack([left.mean_m, right.mean_m]),
            spacing_m=left.spacing_m,
            wavenumber_cyc_m=left.wavenumber_cyc_m,
            error_psd_m2_cyc_m=G,
            band_m=left.band_m,
        )
