"""How sure a Wiener estimate of the road is: its posterior, per sample and per IRI segment.

At each bin the whitened drive is ``y = h R1 + n`` with ``E |n_c|^2 = n``
(the recorded samples, :mod:`roadfrf.estimation.kernel`) and the road's spectrum
``S = E |R1|^2`` estimated from the data. For a Gaussian road and noise the
posterior of ``R1`` given ``y`` is Gaussian, centred on the Wiener estimate
``S / (S + n / g) z``, with the variance

.. math::

    S_e = \\left(S^{-1} + \\frac{h^H h}{n}\\right)^{-1}
        = \\frac{S\\,n / g}{S + n / g}, \\qquad g = h^H h,

the scalar form of ``(S_r^{-1} + H^H S_n^{-1} H)^{-1}`` for one track: the
noise bound ``n / g`` where the data determine the road (``S g >> n``), the
road's own spectrum where they do not. An ``n``-sample block's bin holds
``n`` times the power per sample, so the error's one-sided spatial PSD at
``f / |v|`` cycles/m is ``G_e = 2 |v| S_e / (n f_s)`` (m^2 per cycle/m), as
:func:`roadfrf.estimation.blocks.block_road_spectrum` converts ``S``.

**The band.** The estimate covers the waves of its band
(:data:`roadfrf.estimation.kernel.EVALUATION_BAND_M`, 0.7 to 50 m, narrowed to what
the sampling rate resolves) and nothing outside; so does this posterior. Its
figures are for the road within that band: the golden car of the IRI
responds mostly to waves of 1.3 to 30 m, inside it, and an ISO 8608 road as
roadfrf simulates it (0.71 to 45 m) lies wholly in it. Waves shorter than the
band on a real road add to its IRI and are in neither the estimate nor its
interval.

A :class:`Posterior` draws profiles from this posterior (the estimate plus
stationary Gaussian noise of spectrum ``G_e``, by one inverse FFT of complex
Gaussian coefficients per draw, seeded) and gives the per-sample standard
deviation ``sqrt(integral G_e dn)``; :mod:`roadfrf.assessment.intervals`
turns draws into IRI intervals per segment.

**Several tracks.** ``p`` tracks estimated together (a full car's two wheel
paths, :mod:`roadfrf.estimation.tracks`) have per bin the ``p x p`` error
covariance ``P = n (S G + n I)^{-1} S`` and ``G_e = 2 |v| P / (n f_s)``: each
track's error spectrum on the diagonal, their cross-spectra off it. The same
class holds them, its mean ``(p, n)`` and its spectrum ``(p, p, nf)``, and
draws the tracks jointly (:func:`roadfrf.estimation.posterior_draws.correlated_errors`),
so that the mean of a draw's paths' IRI (MRI) has the right spread. A
one-track posterior (mean ``(n,)``) keeps its scalar draws.

**The calibration's error.** ``S_e`` takes the FRF as exact. A calibrated
FRF that carries its parameters' covariance (:mod:`roadfrf.calibration.uncertainty`)
adds to each draw the first-order change of the estimate under one drawn
parameter error, shared by every segment and frequency of the drive:

.. math::

    e = e_{noise} + \\sum_k z_k\\, \\Delta r_k, \\qquad z \\sim N(0, I), \\qquad
    \\Delta R_k(f) = -\\sum_c K_c(f)\\, dH_{1,c}(f; d_k)\\, \\hat R(f),

``d_k`` the covariance's principal directions, ``K_c`` the Wiener gain of
channel ``c`` (:func:`roadfrf.calibration.uncertainty.calibration_modes`). Without a
covariance (an exact model, an older FRF file) the draws are those of the
noise alone.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import numpy as np
import scipy.fft

from ..errors import InputError
from ..model.frf import FRF, time_shift_frf
from .calibration_modes import calibration_modes
from .posterior_compat import WheelPathsViews
from .posterior_draws import (
    DEFAULT_DRAWS,
    DEFAULT_LEVEL,
    MAX_DRAWS,
    _count,
    _draw_grid,
    _on_draw_grid,
    _report_mismatch,
    block_drawer,
    block_rows,
    calibration_shift,
    check_draws,
    correlated_errors,
    positioned_streams,
    stream_sizes,
)
from .posterior_joined import JoinedPosterior, joined_posterior

__all__ = [
    "DEFAULT_DRAWS",
    "DEFAULT_LEVEL",
    "MAX_DRAWS",
    "check_draws",
    "Posterior",
    "JoinedPosterior",
    "joined_posterior",
    "error_spectrum",
    "posterior_from_inversion",
]

_MOVED = (_report_mismatch,)  # its former home, still imported from here


class _ModesOnFirstUse:
    """The ``calibration_modes_m`` field of a :class:`Posterior`: made the first time it is read.

    A data descriptor, which a dataclass field may be: given an array or
    ``None`` it holds it, as any field; given a function of no arguments
    (returning the modes or ``None``) it calls it once, on the first read,
    checks the result and keeps it in its place. An estimate whose FRF
    carries a covariance so pays for its modes (an inverse FFT of the
    record per principal direction, two FRF evaluations per direction)
    only when draws, ``elevation_std_m`` or an interval are asked for.
    """

    def __set_name__(self, owner, name: str) -> None:
        self._slot = "_" + name

    def __get__(self, instance, owner=None):
        if instance is None:
            return None  # the field's default
        value = instance.__dict__[self._slot]
        if callable(value):
            value = _checked_modes(value(), instance.mean_m.shape)
            instance.__dict__[self._slot] = value  # once: later reads take these
        return value

    def __set__(self, instance, value) -> None:
        if value is not None and not callable(value):
            value = _checked_modes(value, np.shape(instance.mean_m))
        instance.__dict__[self._slot] = value


def _checked_modes(modes, shape: tuple[int, ...]) -> np.ndarray | None:
    """Calibration modes as a read-only ``(m,) + shape`` float array, or ``None``.

    Parameters
    ----------
    modes : array_like, shape (m,) + shape, or None
        ``Delta r_k`` (m).
    shape : tuple of int
        Shape of the estimate, ``(n,)`` or ``(p, n)``.

    Returns
    -------
    ndarray, shape (m,) + shape, or None
        A read-only copy.
    """
    if modes is None:
        return None
    out = np.array(modes, dtype=float)
    if out.ndim != len(shape) + 1 or out.shape[1:] != tuple(shape):
        raise InputError("A posterior needs its calibration modes on the estimate's samples.")
    out.setflags(write=False)
    return out


def error_spectrum(g: np.ndarray, road_psd: np.ndarray, n_samples: float) -> np.ndarray:
    """Posterior variance per bin of the Wiener estimate, ``S_e = S (n / g) / (S + n / g)``.

    Written as ``S n / (n + S g)``, finite for ``g = 0`` (``S_e = S``: no
    information, the prior) and ``S = 0`` (``S_e = 0``).

    Parameters
    ----------
    g : ndarray, shape (nf,)
        ``h^H h`` per bin, the whitened FRF's information (>= 0).
    road_psd : ndarray, shape (nf,)
        ``S = E |R1|^2`` per bin (unnormalised rfft units), >= 0.
    n_samples : float
        Whitened noise power per bin.

    Returns
    -------
    ndarray, shape (nf,)
        ``S_e`` per bin, in the units of ``S``.
    """
    S = np.asarray(road_psd, dtype=float)
    return S * n_samples / (n_samples + S * np.asarray(g, dtype=float))


@dataclass(frozen=True, eq=False)
class Posterior(WheelPathsViews):
    """Posterior of a uniformly spaced road estimate of one track or ``p``: mean and error spectrum.

    Attributes
    ----------
    mean_m : ndarray, shape (n,) or (p, n)
        The estimate, the posterior mean (m): one track, or ``p`` tracks
        estimated together, one per row.
    spacing_m : float
        Distance between its samples (m), > 0.
    wavenumber_cyc_m : ndarray, shape (nf,)
        Ascending spatial frequencies the error spectrum is given at (cycles/m).
    error_psd_m2_cyc_m : ndarray, shape (nf,) or (p, p, nf)
        One-sided spatial PSD of the estimate's error there, ``G_e``
        (m^2 per cycle/m), zero outside ``wavenumber_cyc_m``: real for one
        track; for ``p`` tracks the Hermitian cross-spectral matrix of their
        errors (complex), each track's spectrum on its diagonal.
    band_m : (float, float) or None
        The band of waves estimated (m), which the figures refer to.
    calibration_modes_m : ndarray, shape (m,) + mean_m.shape, or None
        The estimate's change along each principal direction of the FRF's
        calibration error (m), ``Delta r_k`` of the module docstring;
        ``None`` when the FRF carries no covariance. It may be given as a
        function of no arguments that returns them: it is called the first
        time they are read, and its result kept.
    """

    mean_m: np.ndarray
    spacing_m: float
    wavenumber_cyc_m: np.ndarray
    error_psd_m2_cyc_m: np.ndarray
    band_m: tuple[float, float] | None = None
    calibration_modes_m: np.ndarray | Callable[[], np.ndarray | None] | None = _ModesOnFirstUse()

    #: A draw is a filtered white noise, not a solve: a report draws by default.
    solves_per_draw = False

    def __post_init__(self) -> None:
        mean = np.array(self.mean_m, dtype=float)
        psd = np.array(self.error_psd_m2_cyc_m, dtype=float if mean.ndim == 1 else complex)
        for name, a in (("mean_m", mean), ("error_psd_m2_cyc_m", psd)):
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        k = np.array(self.wavenumber_cyc_m, dtype=float)
        k.setflags(write=False)
        object.__setattr__(self, "wavenumber_cyc_m", k)
        if mean.ndim not in (1, 2) or (mean.ndim == 2 and mean.shape[0] < 1):
            raise InputError("A posterior needs a mean of one track (n,) or of p tracks (p, n).")
        want = k.shape if mean.ndim == 1 else (mean.shape[0], mean.shape[0], k.size)
        if psd.shape != want:
            raise InputError(
                "A posterior needs one error PSD value per wavenumber"
                + ("." if mean.ndim == 1 else ", a p x p matrix of them for p tracks.")
            )
        if not (np.isfinite(self.spacing_m) and self.spacing_m > 0):
            raise InputError(f"spacing_m = {self.spacing_m!r}; a spacing > 0 m is required.")

    @property
    def n_tracks(self) -> int:
        """Number of tracks ``p`` (1 for a one-track mean of shape ``(n,)``)."""
        return 1 if self.mean_m.ndim == 1 else self.mean_m.shape[0]

    @property
    def tracks_m(self) -> np.ndarray:
        """The mean as ``(p, n)``, one track per row (m)."""
        return self.mean_m.reshape(self.n_tracks, -1)

    def track(self, i: int) -> Posterior:
        """The marginal posterior of track ``i``: its mean and the ``i``-th diagonal spectrum.

        Parameters
        ----------
        i : int
            The track, ``0 <= i < p``.

        Returns
        -------
        Posterior
            A one-track posterior (itself for a one-track posterior and ``i = 0``).
        """
        if self.mean_m.ndim == 1 and i == 0:
            return self
        modes = self.calibration_modes_m
        return Posterior(
            mean_m=self.mean_m[i],
            spacing_m=self.spacing_m,
            wavenumber_cyc_m=self.wavenumber_cyc_m,
            error_psd_m2_cyc_m=np.real(self.error_psd_m2_cyc_m[i, i]),
            band_m=self.band_m,
            calibration_modes_m=None if modes is None else modes[:, i],
        )

    def averaged(self) -> Posterior:
        """The posterior of the mean of the tracks (a full car's ``elevation_m``).

        The mean ``(1 / p) sum_i r_i`` has the error spectrum
        ``(sum_i G_ii + 2 sum_{i<j} Re G_ij) / p^2``.

        Returns
        -------
        Posterior
            A one-track posterior (itself for one track).
        """
        if self.mean_m.ndim == 1:
            return self
        G, p = self.error_psd_m2_cyc_m, self.n_tracks
        total = np.real(G[0, 0])
        for i in range(1, p):
            total = total + np.real(G[i, i])
        for i in range(p):
            for j in range(i + 1, p):
                total = total + 2.0 * np.real(G[i, j])
        modes = self.calibration_modes_m
        return Posterior(
            mean_m=np.mean(self.mean_m, axis=0),
            spacing_m=self.spacing_m,
            wavenumber_cyc_m=self.wavenumber_cyc_m,
            error_psd_m2_cyc_m=np.clip(total / p**2, 0.0, None),
            band_m=self.band_m,
            calibration_modes_m=None if modes is None else np.mean(modes, axis=1),
        )

    @property
    def std_m(self) -> float | np.ndarray:
        """Stationary standard deviation of the error, ``sqrt(integral G_e dn)`` (m).

        A float for one track, one value per track ``(p,)`` for ``p``.
        """
        n = self.wavenumber_cyc_m
        if self.mean_m.ndim == 2:
            return np.array([self.track(i).std_m for i in range(self.n_tracks)])
        if n.size < 2:
            return 0.0
        return float(np.sqrt(np.trapezoid(self.error_psd_m2_cyc_m, n)))

    @property
    def elevation_std_m(self) -> np.ndarray:
        """Standard deviation of the error at each sample (m), of the shape of ``mean_m``.

        :attr:`std_m` everywhere, with the calibration's part
        ``sum_k Delta r_k^2`` added in quadrature when there is one. The
        noise's part is taken as stationary over the record; at the record's
        ends, where the data stop, the actual error is larger.
        """
        if self.mean_m.ndim == 2:
            return np.stack([self.track(i).elevation_std_m for i in range(self.n_tracks)])
        var = np.full(self.mean_m.size, self.std_m**2)
        if self.calibration_modes_m is not None:
            var += np.sum(self.calibration_modes_m**2, axis=0)
        return np.sqrt(var)

    def draw_errors(self, n_draws: int, seed, calibration_z=None) -> np.ndarray:
        """Stationary Gaussian errors of spectrum ``G_e`` on the estimate's samples.

        One track: per draw, complex Gaussian coefficients ``X_k`` with
        ``E |X_k|^2 = N G_e(n_k) / (2 dx)`` on the ``N``-point grid
        ``n_k = k / (N dx)`` (``N`` the record padded by a quarter, fast for
        the FFT), and ``e = irfft(X)[:n]``: the discrete process whose power
        per sample is ``G_e / (2 dx)``, variance ``integral G_e dn``. ``p``
        tracks: ``X = L z`` per bin, ``L L^H = N G_e / (2 dx)``
        (:func:`roadfrf.estimation.posterior_draws.correlated_errors`). With
        calibration modes, ``z @ calibration_modes_m`` is added, ``z`` one
        standard normal vector per draw (drawn after ``X``), draw by draw
        (:func:`roadfrf.estimation.posterior_draws.calibration_shift`).

        Parameters
        ----------
        n_draws : int
            Number of draws, >= 1.
        seed : int or numpy.random.Generator
            Source of the random numbers: the same seed, the same draws.
        calibration_z : ndarray, shape (n_draws, >= m), optional
            The calibration's standard normal coefficients to use (the first
            ``m`` columns), such as one set shared by a drive's stretches;
            drawn from ``seed`` when omitted. Unused without modes.

        Returns
        -------
        ndarray, shape (n_draws,) + mean_m.shape
            Errors (m).
        """
        count = _count(n_draws)
        rng = np.random.default_rng(seed)
        n = self.mean_m.shape[-1]
        if self.n_tracks > 1:  # p tracks drawn jointly
            errors = correlated_errors(
                count, rng, n, self.spacing_m, self.wavenumber_cyc_m, self.error_psd_m2_cyc_m
            )
        else:  # the scalar form of one track, whether its mean is (n,) or (1, n)
            g_e = self.error_psd_m2_cyc_m
            g_e = g_e if g_e.ndim == 1 else np.real(g_e[0, 0])
            n_fft, k_cyc_m = _draw_grid(n, self.spacing_m)
            psd = _on_draw_grid(k_cyc_m, self.wavenumber_cyc_m, g_e, n_fft)
            scale = np.sqrt(n_fft * psd / (2.0 * self.spacing_m) / 2.0)
            shape = (count, k_cyc_m.size)
            X = scale * (rng.standard_normal(shape) + 1j * rng.standard_normal(shape))
            errors = scipy.fft.irfft(X, n=n_fft, axis=-1)[:, :n].reshape(count, *self.mean_m.shape)
        modes = self.calibration_modes_m
        if modes is not None and modes.shape[0]:  # one calibration error per draw
            m = modes.shape[0]
            z = rng.standard_normal((count, m)) if calibration_z is None else calibration_z
            errors += calibration_shift(z, modes).reshape(errors.shape)
        return errors

    def draw(self, n_draws: int = DEFAULT_DRAWS, seed=0, calibration_z=None) -> np.ndarray:
        """Profiles drawn from the posterior: the estimate plus :meth:`draw_errors`.

        Parameters
        ----------
        n_draws : int
            Number of draws, >= 1.
        seed : int or numpy.random.Generator
            Source of the random numbers: the same seed, the same draws.
        calibration_z : ndarray, shape (n_draws, >= m), optional
            The calibration's coefficients, as in :meth:`draw_errors`.

        Returns
        -------
        ndarray, shape (n_draws,) + mean_m.shape
            Elevations (m): ``(n_draws, n)`` for one track, ``(n_draws, p, n)``
            for ``p``.
        """
        return self.mean_m + self.draw_errors(n_draws, seed, calibration_z)

    def draw_tracks(self, n_draws: int = DEFAULT_DRAWS, seed=0, calibration_z=None) -> np.ndarray:
        """Draws as ``(n_draws, p, n)`` whatever the mean's shape (:meth:`draw`).

        Parameters
        ----------
        n_draws : int
            Number of draws, >= 1.
        seed : int or numpy.random.Generator
            Source of the random numbers: the same seed, the same draws.
        calibration_z : ndarray, shape (n_draws, >= m), optional
            The calibration's coefficients, as in :meth:`draw_errors`.

        Returns
        -------
        ndarray, shape (n_draws, p, n)
            Elevations (m); for one track the draws of :meth:`draw`, bit for bit.
        """
        draws = self.draw(n_draws, seed, calibration_z)
        return draws.reshape(draws.shape[0], self.n_tracks, -1)

    def draw_blocks(self, n_draws: int = DEFAULT_DRAWS, seed=0, calibration_z=None, rows=None):
        """The draws of :meth:`draw_tracks`, the same numbers, a block of draws at a time.

        Each block holds ``rows`` consecutive draws (by default
        :func:`roadfrf.estimation.posterior_draws.block_rows`, a budget of
        ``DRAW_BLOCK_ELEMENTS`` values), so that the memory in use is a
        block's, not all the draws': the random numbers of each draw are
        taken where :meth:`draw_errors` takes them
        (:func:`roadfrf.estimation.posterior_draws.positioned_streams`).

        Parameters
        ----------
        n_draws : int
            Number of draws, >= 1.
        seed : int or numpy.random.Generator
            Source of the random numbers: the same seed, the same draws.
        calibration_z : ndarray, shape (n_draws, >= m), optional
            The calibration's coefficients, as in :meth:`draw_errors`.
        rows : int, optional
            Draws per block.

        Yields
        ------
        ndarray, shape (rows, p, n)
            The next block of draws (m); the last may hold fewer.
        """
        count = _count(n_draws)
        rng = np.random.default_rng(seed)
        streams = positioned_streams(rng, self.stream_sizes(count, calibration_z is not None))
        draw = self.block_drawer(streams)
        step = block_rows(self) if rows is None else max(1, int(rows))
        for first in range(0, count, step):
            b = min(step, count - first)
            z = None if calibration_z is None else calibration_z[first : first + b]
            yield draw(b, z)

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
            The runs' sizes, in the order they are drawn.
        """
        return stream_sizes(self, n_draws, calibration_z_given)

    def block_drawer(self, streams) -> Callable:
        """Blocks of consecutive draws on the runs' streams (``posterior_draws.block_drawer``).

        Parameters
        ----------
        streams : list of numpy.random.Generator
            At the start of the runs of :meth:`stream_sizes`.

        Returns
        -------
        callable
            ``draw(rows, calibration_z=None)``: the next ``rows`` draws.
        """
        return block_drawer(self, streams)

    def draw_grid_size(self, n: int) -> int:
        """Values one draw of ``n`` samples takes on its transform's grid.

        Parameters
        ----------
        n : int
            Samples drawn.

        Returns
        -------
        int
            The grid's size.
        """
        return _draw_grid(n, self.spacing_m)[0]


def posterior_from_inversion(
    elevation_m: np.ndarray,
    inversion,
    frf: FRF,
    sensors: tuple[str, ...],
    speed_m_s: float,
    fs_hz: float,
    n_samples: int,
) -> Posterior | None:
    """The posterior of a constant-speed Wiener estimate, from its inversion.

    ``g = sum_c |Hyr1_c / sigma_c|^2`` on the inverted bins with the noise and
    road spectrum the inversion estimated from the data (``g`` as the
    inversion kept it, when it did: the FRF is not evaluated twice), ``S_e`` by
    :func:`error_spectrum`, converted to ``G_e = 2 |v| S_e / (n f_s)`` at
    ``f / |v|`` cycles/m. When the FRF carries a covariance, the
    calibration modes (:func:`roadfrf.calibration.uncertainty.calibration_modes`)
    are left to be made from the inversion and the FRF the first time they
    are read (by draws, ``elevation_std_m`` or an interval): the estimate
    alone does not pay for them.

    Parameters
    ----------
    elevation_m : ndarray, shape (n,)
        The estimate (m).
    inversion : roadfrf.estimation.kernel.Inversion
        What :func:`roadfrf.estimation.blocks.invert_block` returned with it.
    frf : FRF
        The FRF it inverted.
    sensors : tuple of str
        Its channels.
    speed_m_s : float
        Signed speed of the block (m/s).
    fs_hz : float
        Sampling rate (Hz).
    n_samples : int
        Samples of the block.

    Returns
    -------
    Posterior or None
        ``None`` when the inversion has no road spectrum (not a Wiener
        estimate): no interval rather than a wrong one.
    """
    if inversion.road_psd is None:
        return None
    f = np.asarray(inversion.freq_hz, dtype=float)
    g = inversion.information  # kept by the track form's inversion
    if g is None:
        H1 = time_shift_frf(frf.response(f, sensors), f, frf.wheelbase_m, speed_m_s)
        sigma = np.asarray(inversion.noise_std_m_s2, dtype=float)
        g = np.sum(np.abs(H1 / sigma[:, None]) ** 2, axis=0)
    s_e = error_spectrum(g, inversion.road_psd, float(n_samples))
    v = abs(float(speed_m_s))
    order = np.argsort(f)
    modes = None  # made on first use: the inversion and the FRF are all they need
    if getattr(frf, "covariance", None) is not None:
        modes = partial(calibration_modes, inversion, frf, sensors, speed_m_s, fs_hz, n_samples)
    return Posterior(
        mean_m=elevation_m,
        spacing_m=v / fs_hz,
        wavenumber_cyc_m=f[order] / v,
        error_psd_m2_cyc_m=(2.0 * v * s_e / (n_samples * fs_hz))[order],
        band_m=inversion.band_m,
        calibration_modes_m=modes,
    )
