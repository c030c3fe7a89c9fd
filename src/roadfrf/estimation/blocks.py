"""A constant-speed block of accelerations: its spectra, noise, road spectrum and inverse.

A block is detrended, zero-padded to
:func:`roadfrf.estimation.kernel.pad_length` and transformed twice: plain,
for the inversion, and tapered where the car moves at an end
(:mod:`roadfrf.estimation.ends`), for the noise and the road's spectrum.
The bins used are those of the FRF's trusted band and the road's band of
waves at the block's speed, below what the record resolves
(:data:`USABLE_NYQUIST_FRACTION` of the rate, :func:`narrowed_band_m`),
and a regular subset of the trusted band for the noise.

The noise ``sigma_c`` of each channel is estimated from the drive itself:
with two or more channels from what no road can explain (the part of ``y``
orthogonal to ``h`` at every frequency, a robust median over frequencies),
with one channel from the white floor of its spectrum above ``fs / 4``.

:func:`invert_block` inverts the block by the per-frequency inverses of
:mod:`roadfrf.estimation.kernel` (:func:`~roadfrf.estimation.kernel.invert_track`,
:func:`~roadfrf.estimation.kernel.invert_two_track`); :func:`block_noise`
and :func:`block_road_spectrum` are its first steps alone.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.fft

from ..errors import InputError
from ..model.contacts import tracks_frf
from ..model.frf import FRF
from .end_states import free_ends_track
from .ends import detrend, edge_taper, moving_ends, statistics_window
from .kernel import (
    EVALUATION_BAND_M,
    NOISE_BAND_HZ,
    Form,
    Inversion,
    ParameterChoice,
    Regularization,
    bands,
    invert_track,
    invert_two_track,
    pad_length,
    weighted_least_squares,
)
from .noise import (
    WhittleProblem,
    noise_from_data,
    resolved_road_psd,
    road_psd_from_data,
    single_channel_noises,
    whittle_problem,
)
from .tracks import (
    Coherence,
    TracksInversion,
    invert_tracks,
    noise_from_tracks,
    road_spectra_from_data,
    whitened_normal_equations,
)

__all__ = [
    "LONG_WAVE_FACTOR",
    "narrowed_band_m",
    "block_noise",
    "block_road_spectrum",
    "invert_block",
]

#: Most bins the noise estimate looks at: a regular subset keeps its
#: medians exact to a fraction of a percent at a fixed cost.
NOISE_MAX_BINS = 32768
#: Fraction of Nyquist a record is used to, where anti-alias filters start.
USABLE_NYQUIST_FRACTION = 0.4
#: How far past the band's longest wave a record cut from a drive is
#: inverted (where the FRF is trusted). Its FFT sees the record's ends as a
#: step, through which waves longer than the band leak into the band's
#: longest bins; inverted there at the band's FRF (about ``(f_in /
#: f_out)^2`` too strong at the body), they become error. Estimated
#: themselves, they leak as the truth does. On ISO 8608 roads with waves to
#: 90 m (class B, 15 m/s, ``benchmarks/bench_cut.py``) the error against the
#: Wiener bound went 1.91 -> 1.13; with :func:`roadfrf.estimation.noise.resolved_road_psd`
#: roads that stop at 45 m lose nothing. A record at rest at both ends has no
#: step and is inverted in the band alone.
LONG_WAVE_FACTOR = 2.0


def _thin(indices: np.ndarray, most: int = NOISE_MAX_BINS) -> np.ndarray:
    """Every k-th index, so that at most ``most`` remain."""
    step = max(1, int(np.ceil(indices.size / most)))
    return indices[::step]


@dataclass(frozen=True, eq=False)
class _BlockSpectra:
    """A block's spectra on the bins an inversion needs, and where they lie."""

    Y: np.ndarray  # (q, n_fft // 2 + 1): rfft of the detrended block, for the inversion
    Yw: np.ndarray  # the same, tapered (Tukey): for the noise and the road spectrum
    n_eff: float  # sum of the taper's squares: the white noise power per bin of Yw
    freq_hz: np.ndarray  # rfftfreq of the padded length
    n_samples: int
    n_fft: int
    idx: np.ndarray  # bins used: the road's band and the thinned noise bins
    inband: np.ndarray  # of idx: which are inverted
    noise: np.ndarray  # of idx: which the noise is estimated on
    Hyr: np.ndarray  # (q, contacts, idx.size)
    A: np.ndarray  # (q, p, idx.size): the FRF of each road the car meets (model.contacts.track_map)
    band_m: tuple[float, float] | None  # the band of waves inverted, narrowed to the rate
    tapered_ends: tuple[bool, bool] = (False, False)  # start, end: tapered (the car moving)
    long_waves: bool = False  # waves to LONG_WAVE_FACTOR x the band's longest, resolved spectrum

    @property
    def H1(self) -> np.ndarray:
        """``(q, idx.size)``: the one road's FRF, a car of one track."""
        return self.A[:, 0, :]

    @property
    def tracks(self) -> int:
        """Roads the car meets: 1 for a half car, 2 (its wheel paths) for a full car."""
        return self.A.shape[1]


def narrowed_band_m(
    band_m: tuple[float, float] | None, speed_m_s: float, top_hz: float
) -> tuple[float, float] | None:
    """The band of waves with its short end moved to what ``top_hz`` resolves at this speed.

    Parameters
    ----------
    band_m : (float, float) or None
        Shortest and longest wave wanted (m).
    speed_m_s : float
        Signed speed (m/s).
    top_hz : float
        Highest usable frequency of the record (Hz).

    Returns
    -------
    (float, float) or None
        ``(max(shortest, |v| / top_hz), longest)``.
    """
    if band_m is None:
        return None
    return (max(band_m[0], abs(speed_m_s) / top_hz), band_m[1])


def _spectra(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: float,
    frf: FRF,
    sensors: tuple[str, ...],
    band_m: tuple[float, float] | None,
    taper_ends: bool = True,
    long_waves: bool = False,
) -> _BlockSpectra:
    """Spectra of a detrended block, plain and tapered, and the FRF on the bins used.

    With ``long_waves`` and an end where the car moves, the bins reach
    :data:`LONG_WAVE_FACTOR` times the band's longest wave (see there).
    """
    n = accel.shape[1]
    n_fft = pad_length(n, fs_hz)
    f = scipy.fft.rfftfreq(n_fft, 1.0 / fs_hz)
    padded = np.zeros((accel.shape[0], n_fft))  # the record, then zeros: the FFT copies nothing
    y = detrend(accel, out=padded[:, :n])
    ends = moving_ends(y, fs_hz) if taper_ends else (False, False)
    if any(ends):
        w = statistics_window(y, fs_hz, ends=ends)
        taper = edge_taper(y, fs_hz, ends=ends)
        Yw = scipy.fft.rfft(y * w, n=n_fft, axis=-1)
        n_eff = float(np.sum(w**2))
        tapered = ends if np.any(taper < 1) else (False, False)
        y *= taper  # the padded record tapered in place
        Y = scipy.fft.rfft(padded, axis=-1)
    else:  # at rest at both ends neither copy is tapered: one transform serves both
        Y = Yw = scipy.fft.rfft(padded, axis=-1)
        n_eff = float(n)
        tapered = (False, False)
    del y, padded  # the record's size: not kept while the spectra are used
    top = USABLE_NYQUIST_FRACTION * fs_hz
    longer = long_waves and any(ends) and band_m is not None
    factor = LONG_WAVE_FACTOR if longer else 1.0
    sp = _select(Y, Yw, n_eff, f, n, n_fft, fs_hz, speed_m_s, frf, sensors, band_m, top, factor)
    return dataclasses.replace(sp, tapered_ends=tapered, long_waves=longer)


def _select(Y, Yw, n_eff, f, n, n_fft, fs_hz, speed_m_s, frf, sensors, band_m, top, factor=1.0):
    """The bins a block's inversion and noise estimate use, below ``top`` Hz.

    The inverted bins reach ``factor`` times the band's longest wave.
    """
    band = narrowed_band_m(band_m, speed_m_s, top)
    # No bin above the trusted band's top or ``top`` is used: the masks stop there.
    m = int(np.searchsorted(f, min(frf.band_hz[1], NOISE_BAND_HZ, top), side="right"))
    inverted = band if band is None or factor == 1.0 else (band[0], band[1] * factor)
    trusted, inband = bands(f[:m], frf, speed_m_s, inverted)
    trusted &= f[:m] <= top
    inband &= f[:m] <= top
    if not np.any(inband):
        raise InputError(
            f"No frequency of the record lies both in the FRF's band {frf.band_hz[0]:g}-"
            f"{frf.band_hz[1]:g} Hz and in the road's band of waves at {speed_m_s:g} m/s "
            f"below {top:.3g} Hz, what the record resolves; check speed_m_s and the sampling rate."
        )
    noise = np.zeros(m, dtype=bool)
    noise[_thin(np.flatnonzero(trusted))] = True
    idx = np.flatnonzero(inband | noise)  # ascending, as their union
    Hyr = frf.response(f[idx], sensors)
    A = tracks_frf(Hyr, f[idx], frf.wheelbase_m, speed_m_s, frf.contacts)
    return _BlockSpectra(Y, Yw, n_eff, f, n, n_fft, idx, inband[idx], noise[idx], Hyr, A, band)


def _noise(sp: _BlockSpectra, fs_hz: float, speed_m_s: float) -> np.ndarray:
    """The block's noise from its tapered spectrum: :func:`noise_from_data`, or Whittle's fit.

    With several roads, what none of them explains (:func:`noise_from_tracks`).
    """
    return _solved(_noise_or_problem(sp, fs_hz, speed_m_s))


def _noise_or_problem(sp: _BlockSpectra, fs_hz: float, speed_m_s: float):
    """:func:`_noise`, but one channel's Whittle fit returned as its problem, not yet run."""
    cols = sp.idx[sp.noise]
    if sp.tracks > 1:
        return noise_from_tracks(sp.Yw[:, cols], sp.A[:, :, sp.noise], sp.n_eff)
    if sp.Yw.shape[0] == 1:
        return whittle_problem(
            sp.Yw[0, cols], sp.H1[0, sp.noise], sp.freq_hz[cols], sp.n_eff, fs_hz, speed_m_s
        )
    return noise_from_data(sp.Yw[:, cols], sp.H1[:, sp.noise], sp.n_eff)


def _solved(noise: np.ndarray | WhittleProblem) -> np.ndarray:
    """The noise of :func:`_noise_or_problem`, its Whittle problem fitted if it is one."""
    if isinstance(noise, WhittleProblem):
        return single_channel_noises([noise])
    return noise


def _road_psd(sp: _BlockSpectra, sigma: np.ndarray, coherence: Coherence = "independent"):
    """The road's spectrum on a block's inverted bins, in the plain block's units.

    Taken from the tapered block: power per sample ``P = S_w / n_eff``, so
    ``S = P n`` (see :mod:`roadfrf.estimation.kernel`); at each bin's own resolution
    (:func:`roadfrf.estimation.noise.resolved_road_psd`) when the block's bins reach the
    long waves. With several roads the ``(p, p)`` matrix per bin
    (:func:`roadfrf.estimation.tracks.road_spectra_from_data`, its cross-spectrum
    as ``coherence`` says).
    """
    cols = sp.idx[sp.inband]
    if sp.tracks > 1:
        Gw, bw = whitened_normal_equations(sp.Yw[:, cols], sp.A[:, :, sp.inband], sigma)
        freq = sp.freq_hz[cols] if sp.long_waves else None
        S = road_spectra_from_data(Gw, bw, sp.n_eff, coherence=coherence, freq_hz=freq)
        return S * (sp.n_samples / sp.n_eff)
    z_w, g, _ = weighted_least_squares(sp.Yw[:, cols], sp.H1[:, sp.inband], sigma)
    road_psd = np.zeros(g.size)
    active = g > 0
    if sp.long_waves:
        f_active = sp.freq_hz[cols][active]
        road_psd[active] = resolved_road_psd(z_w[active], g[active], sp.n_eff, f_active)
    else:
        road_psd[active] = road_psd_from_data(z_w[active], g[active], sp.n_eff)
    return road_psd * (sp.n_samples / sp.n_eff)


def block_road_spectrum(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: float,
    frf: FRF,
    sensors: tuple[str, ...],
    noise_std_m_s2: np.ndarray,
    *,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
) -> tuple[np.ndarray, np.ndarray]:
    """The road's one-sided spatial PSD of a block, as the Wiener filter takes it.

    ``S = E |R1|^2`` per bin (:func:`roadfrf.estimation.noise.road_psd_from_data`) of a
    block of ``n`` samples is ``n fs S_t(f)`` with ``S_t`` the two-sided PSD
    of the rear track in time; at speed ``v`` the road's one-sided PSD in
    space is ``G_d(f / |v|) = 2 |v| S / (n fs)`` (m^2 per cycle/m).

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : float
        Signed speed of the block (m/s).
    frf : FRF
        Calibrated FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.
    noise_std_m_s2 : ndarray, shape (q,)
        Noise of each channel (m/s^2).
    band_m : (float, float) or None
        Road's band of waves (m).

    Returns
    -------
    wavenumber_cyc_m : ndarray
        Spatial frequencies of the inverted bins (cycles/m).
    psd_m2_cyc_m : ndarray
        ``G_d`` there (m^2 per cycle/m); zero where the data show no road.
    """
    sp = _spectra(accel, fs_hz, speed_m_s, frf, sensors, band_m)
    sigma = np.asarray(noise_std_m_s2, dtype=float)
    psd = _road_psd(sp, sigma) * (2.0 * abs(speed_m_s) / (sp.n_samples * fs_hz))
    return sp.freq_hz[sp.idx[sp.inband]] / abs(speed_m_s), psd


def block_noise(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: float,
    frf: FRF,
    sensors: tuple[str, ...],
    *,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
) -> np.ndarray:
    """Noise of each channel of a block (m/s^2), the first step of :func:`invert_block`.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : float
        Signed speed the FRF is combined at (m/s).
    frf : FRF
        Calibrated FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.
    band_m : (float, float) or None
        Road's band of waves (m).

    Returns
    -------
    ndarray, shape (q,)
        ``sigma_c`` (m/s^2).
    """
    return _solved(block_noise_problem(accel, fs_hz, speed_m_s, frf, sensors, band_m=band_m))


def block_noise_problem(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: float,
    frf: FRF,
    sensors: tuple[str, ...],
    *,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
) -> np.ndarray | WhittleProblem:
    """:func:`block_noise`, with one channel's fit left to run with other blocks' at once.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : float
        Signed speed the FRF is combined at (m/s).
    frf : FRF
        Calibrated FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.
    band_m : (float, float) or None
        Road's band of waves (m).

    Returns
    -------
    ndarray, shape (q,), or WhittleProblem
        ``sigma_c`` (m/s^2); for one channel of one road, the Whittle
        problem whose fit gives it
        (:func:`roadfrf.estimation.noise.single_channel_noises`).
    """
    sp = _spectra(accel, fs_hz, speed_m_s, frf, sensors, band_m)
    return _noise_or_problem(sp, fs_hz, speed_m_s)


def invert_block(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: float,
    frf: FRF,
    sensors: tuple[str, ...],
    *,
    regularization: Regularization = "wiener",
    parameter_choice: ParameterChoice = "gcv",
    form: Form = "track",
    noise_std_m_s2: np.ndarray | None = None,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
    taper_ends: bool = True,
    long_waves: bool = False,
    coherence: Coherence = "independent",
    noise_floor_m_s2: np.ndarray | None = None,
) -> tuple[np.ndarray, Inversion | TracksInversion]:
    """The road under the rear wheels (m) of one constant-speed block of accelerations.

    The block is zero-padded to :func:`pad_length`, its noise estimated on
    the FRF's trusted band (:func:`noise_from_data`) unless given, and its
    spectrum inverted (:func:`invert_track` or :func:`invert_two_track`) on
    the trusted band intersected with the road's band of waves at this speed.
    A full car's FRF meets ``p = 2`` roads, its wheel paths: they are
    inverted jointly per bin by the multichannel Wiener filter
    (:func:`roadfrf.estimation.tracks.invert_tracks`) from the same spectra,
    bins, ends and long waves; one road keeps the scalar kernel.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2).
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : float
        Signed speed (m/s).
    frf : FRF
        Calibrated FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.
    regularization : {"wiener", "tikhonov", "tsvd"}
        Filter of the track form.
    parameter_choice : {"gcv", "discrepancy"}
        Choice of Tikhonov's or TSVD's parameter, and of the two-track form's.
    form : {"track", "two-track"}
        Eq. 16 with the time-shift constraint, or Eq. 11.
    noise_std_m_s2 : ndarray, shape (q,), optional
        Known noise (m/s^2); estimated from the block when omitted.
    band_m : (float, float) or None
        Road's band of waves (m); ``None``: the FRF's band only.
    taper_ends : bool
        Taper the block where the car moves at an end (:mod:`roadfrf.estimation.ends`);
        ``False`` for the paper's untapered windows (Eq. 28).
    long_waves : bool
        A whole record: where the car moves at an end, the Wiener filter of
        the track form also inverts waves to :data:`LONG_WAVE_FACTOR` times
        the band's longest, with the road spectrum of
        :func:`roadfrf.estimation.noise.resolved_road_psd`.
    coherence : {"independent", "estimated"}
        Several roads: the prior on their cross-spectrum
        (:func:`roadfrf.estimation.tracks.road_spectra_from_data`).
    noise_floor_m_s2 : ndarray, shape (q,), optional
        Least noise of each channel (m/s^2, its resolution's,
        :mod:`roadfrf.estimation.sensor_band`) the estimated noise is bounded by.

    Returns
    -------
    elevation_m : ndarray, shape (n,), or (p, n) for several roads
        Rear-track elevation at the block's samples (m); a full car's left
        and right wheel paths.
    inversion : Inversion or TracksInversion
        Its spectrum on the inverted bins and how it was obtained.
    """
    wiener_track = regularization == "wiener" and form == "track"
    sp = _spectra(
        accel, fs_hz, speed_m_s, frf, sensors, band_m, taper_ends, long_waves and wiener_track
    )
    if noise_std_m_s2 is None:
        sigma = _noise(sp, fs_hz, speed_m_s)
        if noise_floor_m_s2 is not None:
            sigma = np.maximum(sigma, noise_floor_m_s2)
    else:
        sigma = np.asarray(noise_std_m_s2, dtype=float)
    cols = sp.idx[sp.inband]
    fb = sp.freq_hz[cols]
    Y_in = sp.Y[:, cols]
    if sp.tracks > 1:  # the wheel paths' Wiener estimate (options: estimation.options)
        road_psd = _road_psd(sp, sigma, coherence)
        inv = invert_tracks(Y_in, sp.A[:, :, sp.inband], fb, sp.n_samples, sigma, road_psd=road_psd)
        inv = dataclasses.replace(inv, band_m=sp.band_m, tapered_ends=sp.tapered_ends)
        spectra = np.zeros((sp.tracks, sp.freq_hz.size), dtype=complex)
        spectra[:, cols] = inv.R
        return scipy.fft.irfft(spectra, n=sp.n_fft, axis=-1)[:, : sp.n_samples], inv
    if form == "two-track":
        R1b, lam = invert_two_track(
            Y_in,
            sp.Hyr[..., sp.inband],
            sigma,
            sp.n_samples,
            parameter_choice=parameter_choice,
        )
        inv = Inversion(R1b, fb, sigma, lam, None, sp.band_m, sp.tapered_ends)
    else:
        # Untapered, the statistics' copy is the data: invert_track takes the road's
        # spectrum from the same least squares, computed once.
        own_psd = regularization == "wiener" and (sp.Yw is not sp.Y or sp.long_waves)
        road_psd = _road_psd(sp, sigma) if own_psd else None
        inv = invert_track(
            Y_in,
            sp.H1[:, sp.inband],
            fb,
            sp.n_samples,
            sigma,
            regularization=regularization,
            parameter_choice=parameter_choice,
            road_psd=road_psd,
        )
        if sp.long_waves and regularization == "wiener":  # a whole record, moving at an end
            R1b, _ = free_ends_track(
                accel,
                fs_hz,
                sp.n_fft,
                cols,
                sp.H1[:, sp.inband],
                inv.R1,
                inv.road_psd,
                sigma,
                sp.tapered_ends,
            )
            inv = dataclasses.replace(inv, R1=R1b)
        inv = dataclasses.replace(inv, band_m=sp.band_m, tapered_ends=sp.tapered_ends)
    R1 = np.zeros(sp.freq_hz.size, dtype=complex)
    R1[cols] = inv.R1
    return scipy.fft.irfft(R1, n=sp.n_fft)[: sp.n_samples], inv
