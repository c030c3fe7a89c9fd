"""The sensor as it is: where each channel carries road, and the least noise it can hold.

An accelerometer is not the white-noise sensor of the simulator: a MEMS
part or a logger low-passes its channel, the phone's mount rings, the
converter rounds every value to its resolution and clips at its range. On
each channel :func:`sensor_band` looks at its spectrum (Welch, averaged in
bands of 1/12 octave, ``L(f)`` in dB), relative to its response to a road
of ISO 8608's slope when the FRF is given,
``L(f) - 10 log10(sum_c |H_c(f)|^2 f^-2)``, and at its values:

- **a low-pass roll-off**: the spectrum falls faster than
  :data:`ROLL_OFF_DB_PER_OCTAVE` over a quarter octave, measured over half
  an octave, ``2 (L(sqrt(2) f) - L(f)) <= -24 dB/octave``, goes on falling
  that fast over the next half octave, stays :data:`ROLL_OFF_DEPTH_DB` below
  ``L(f)`` up to the record's top, and falls gradually (no drop between
  neighbouring bands over :data:`ROLL_OFF_MAX_STEP_DB`: a generated road that
  stops at its shortest wave drops at once, onto the sensor's white floor or,
  noise-free, onto rounding). A 6th-order Butterworth at ``f_c`` falls so
  from about ``0.85 f_c``; the channel is trusted up to
  :data:`TRUST_BELOW_OCTAVES` below where the fall starts;
- **a resonance** (of the mount, a vibration at one frequency): a narrow
  peak, :data:`RESONANCE_DB` above the spectrum's running median over one
  octave and :data:`RESONANCE_PROMINENCE_DB` above it a sixth of an octave to
  either side, that the spectrum comes back from, and not where the
  front-rear delay's comb lifts the road's response (at a steady speed),
  and a peak of the channel's own spectrum too (above its neighbours a
  sixth of an octave away: a dip of an FRF calibrated bin by bin from noisy
  passes lifts the relative spectrum only);
  the channel is trusted below the peak's flank, where it stands less than
  3 dB above that median;
- **a quantisation**: every difference between the channel's distinct
  values a whole multiple of the smallest, ``q``; its noise is at least
  that of the rounding, ``q^2 / 12``. A channel whose values show no step
  is taken to have that of a 16-bit converter over its range,
  ``q = (max - min) / 2^16``;
- **a saturation**: values piled up at the channel's extreme, more than
  :data:`CLIP_PILE` times as many at it as just below it.

:func:`sensor_band` returns a :class:`SensorBand`: the highest frequency
where every channel carries road, each channel's noise floor ``q /
sqrt(12)`` and what was seen, in words for one warning line. Numerics only;
the estimate (:mod:`roadfrf.estimation.pipeline`) narrows its band and its
FRF's trusted band (so its noise is estimated there too) and bounds its
noise by it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..model.contacts import tracks_frf
from ..model.frf import FRF
from ..spectra import welch
from .blocks import USABLE_NYQUIST_FRACTION
from .rates import LONGEST_SHORTEST_WAVE_M

__all__ = [
    "ROLL_OFF_DB_PER_OCTAVE",
    "RESONANCE_DB",
    "ChannelBand",
    "SensorBand",
    "channel_band",
    "sensor_band",
]

#: Steepest fall (dB per octave) a car's body and a sensor's floor show; a
#: spectrum falling faster is a filter's.
ROLL_OFF_DB_PER_OCTAVE = -24.0
#: How far below the level where it starts a roll-off's spectrum stays (dB).
ROLL_OFF_DEPTH_DB = 12.0
#: The channel is trusted this far (octaves) below where its roll-off starts:
#: the fall is found from 0.8 to 0.9 of a 6th-order Butterworth's corner, so
#: the filter passes more than 0.99 of the amplitude there.
TRUST_BELOW_OCTAVES = 0.25
#: Height (dB) above the spectrum's running median over one octave that
#: makes a peak a resonance.
RESONANCE_DB = 6.0
#: Height (dB) of a resonance above the channel's own spectrum a sixth of an
#: octave to either side (not relative to the road's response).
OWN_PEAK_DB = 2.0
#: Height (dB) above the spectrum a sixth of an octave to either side that makes
#: the peak narrow.
RESONANCE_PROMINENCE_DB = 4.0
#: Lowest frequency (Hz) a roll-off or a resonance is looked for at: below, the
#: body's own bounce and pitch.
LOWEST_HZ = 3.0
#: Fraction of the Nyquist frequency the spectrum is looked at up to.
TOP_NYQUIST_FRACTION = 0.96
#: Bits of the converter assumed for a channel whose values show no step.
DEFAULT_BITS = 16
#: Times more samples at a channel's extreme than just below it that make a
#: saturation (and at least :data:`CLIP_MIN_SAMPLES`).
CLIP_PILE = 3.0
CLIP_MIN_SAMPLES = 4
#: Largest drop (dB) between neighbouring bands of a filter's fall: a road
#: that stops at its shortest wave (a generated one) drops at once.
ROLL_OFF_MAX_STEP_DB = 14.0
#: The drops looked at for a cliff start this close (dB) to the fall's start.
CLIFF_WITHIN_DB = 40.0
#: Ratio of the road response with the wheelbase's delay to the contacts' sum
#: above which a peak may be the comb's, not a resonance (:func:`channel_band`).
COMB_PEAK_RATIO = 1.4
#: Speeds the road response is averaged over (:func:`sensor_band`).
SPEED_QUANTILES = 8
#: Bands per octave of the smoothed spectrum.
BANDS_PER_OCTAVE = 12


@dataclass(frozen=True)
class ChannelBand:
    """What one channel's spectrum and values show.

    Attributes
    ----------
    sensor : str
        The channel.
    top_hz : float or None
        Highest frequency (Hz) where it carries road; ``None``: up to the
        record's usable top.
    roll_off_hz : float or None
        Where a low-pass roll-off starts (Hz).
    resonance_hz : float or None
        Peak of a resonance (Hz).
    resolution_m_s2 : float
        Step of its values (m/s^2); the 16-bit step over its range when its
        values show none.
    quantised : bool
        Whether its values show that step.
    clipped_at_m_s2 : float or None
        Level its values are clipped at (m/s^2, signed).
    clipped_fraction : float
        Share of its samples at that level.
    corner_hz, order : float or None, int or None
        The Butterworth-like gain ``|B(f)|^2 = 1 / (1 + (f / f_c)^(2 N))``
        fitted to the roll-off (:func:`fit_roll_off`).
    """

    sensor: str
    top_hz: float | None
    roll_off_hz: float | None
    resonance_hz: float | None
    resolution_m_s2: float
    quantised: bool
    clipped_at_m_s2: float | None = None
    clipped_fraction: float = 0.0
    corner_hz: float | None = None
    order: int | None = None

    @property
    def noise_floor_m_s2(self) -> float:
        """The least noise the channel can hold (m/s^2): its rounding's, ``q / sqrt(12)``."""
        return self.resolution_m_s2 / np.sqrt(12.0)

    def seen(self) -> list[str]:
        """What was seen, in words, the band's limit first."""
        out = []
        if self.roll_off_hz is not None:
            out.append(f"falls off above {self.roll_off_hz:.3g} Hz (a low-pass filter)")
        if self.resonance_hz is not None:
            out.append(f"has a resonance at {self.resonance_hz:.3g} Hz")
        if self.clipped_at_m_s2 is not None:
            out.append(
                f"is clipped at {self.clipped_at_m_s2:.4g} m/s^2 in "
                f"{100 * self.clipped_fraction:.2g} % of its samples"
            )
        return out


@dataclass(frozen=True)
class SensorBand:
    """Every channel's :class:`ChannelBand`, and the band they share.

    Attributes
    ----------
    channels : tuple of ChannelBand
        One per channel, in the order given.
    """

    channels: tuple[ChannelBand, ...]

    @property
    def top_hz(self) -> float | None:
        """Highest frequency (Hz) where every channel carries road; ``None``: no limit seen."""
        tops = [c.top_hz for c in self.channels if c.top_hz is not None]
        return min(tops) if tops else None

    @property
    def noise_floor_m_s2(self) -> np.ndarray:
        """Each channel's noise floor (m/s^2), ``q / sqrt(12)``."""
        return np.array([c.noise_floor_m_s2 for c in self.channels])

    def within(self, frf: FRF) -> FRF:
        """``frf`` with its trusted band cut at :attr:`top_hz`: the bins any estimate uses.

        Parameters
        ----------
        frf : FRF
            The calibrated FRF.

        Returns
        -------
        FRF
            The same, its ``band_hz`` ending at :attr:`top_hz` when that is lower.
        """
        top = self.top_hz
        if top is None or top >= frf.band_hz[1]:
            return frf
        return dataclasses.replace(frf, band_hz=(frf.band_hz[0], max(top, frf.band_hz[0])))

    def narrowed(self, band_m: tuple[float, float], top_speed_m_s: float) -> tuple[float, float]:
        """``band_m`` with its short end at ``|v| / top_hz``; refused below 2.5 m.

        Parameters
        ----------
        band_m : (float, float)
            Band of waves wanted (m).
        top_speed_m_s : float
            Fastest speed of the drive (m/s).

        Returns
        -------
        (float, float)
            The band the channels carry at that speed (m).

        Raises
        ------
        InputError
            When the channels carry no wave shorter than
            :data:`roadfrf.estimation.rates.LONGEST_SHORTEST_WAVE_M`.
        """
        top = self.top_hz
        if top is None:
            return band_m
        shortest = max(band_m[0], abs(top_speed_m_s) / top)
        if shortest > LONGEST_SHORTEST_WAVE_M:
            raise InputError(
                f"{self.warning(top_speed_m_s)[:-1]}; the shortest wave estimated would be "
                f"{shortest:.3g} m, and at least waves down to {LONGEST_SHORTEST_WAVE_M:g} m "
                "are required.",
                parameter="accel",
            )
        return (shortest, band_m[1])

    def warning(
        self, top_speed_m_s: float, band_m: tuple[float, float] | None = None
    ) -> str | None:
        """One line saying what was seen and what the estimate leaves out; ``None`` if nothing.

        Parameters
        ----------
        top_speed_m_s : float
            Fastest speed of the drive (m/s): the band's short end,
            ``|v| / top_hz``, is set there.
        band_m : (float, float), optional
            The band of waves wanted (m): a limit above its shortest wave's
            frequency at the top speed changes nothing and is not said (a
            saturation always is).

        Returns
        -------
        str or None
            The warning.
        """
        top = self.top_hz
        matters = top is not None and (
            band_m is None or abs(top_speed_m_s) / top > band_m[0] * (1 + 1e-9)
        )
        parts = [
            f"the {c.sensor} channel {' and '.join(c.seen())}"
            for c in self.channels
            if c.seen() and (matters or c.clipped_at_m_s2 is not None)
        ]
        if not parts:
            return None
        line = "; ".join(parts)
        if matters:
            shortest = abs(top_speed_m_s) / top
            line += (
                f": waves shorter than {shortest:.3g} m at {abs(top_speed_m_s):.3g} m/s are not "
                f"estimated (the channels are used up to {top:.3g} Hz)"
            )
        return line + "."


def _band_levels(x: np.ndarray, fs_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Welch's PSD of ``x`` averaged in bands of 1/12 octave: centres (Hz) and levels (dB)."""
    n = x.size
    nperseg = int(min(n, 2 ** int(np.ceil(np.log2(4.0 * fs_hz)))))
    f, p = welch(x, fs_hz, nperseg)
    top = TOP_NYQUIST_FRACTION * fs_hz / 2
    lo = max(f[1], 1.0)
    centres = lo * 2.0 ** (
        np.arange(int(np.log2(top / lo) * BANDS_PER_OCTAVE) + 1) / BANDS_PER_OCTAVE
    )
    half = 2.0 ** (0.5 / BANDS_PER_OCTAVE)
    edges = np.searchsorted(f, np.concatenate([centres / half, [centres[-1] * half]]))
    c = np.concatenate([[0.0], np.cumsum(p)])
    counts = np.maximum(np.diff(edges), 1)
    wide = np.diff(edges) > 0  # bands holding at least one bin
    power = (c[edges[1:]] - c[edges[:-1]]) / counts
    tiny = np.finfo(float).tiny
    return centres[wide], 10.0 * np.log10(np.maximum(power[wide], tiny))


def _roll_off(centres: np.ndarray, level_db: np.ndarray) -> float | None:
    """Where the spectrum starts falling faster than a car does, for good (Hz); ``None``."""
    step = BANDS_PER_OCTAVE // 2  # half an octave
    if centres.size <= step + 3:
        return None
    slope = 2.0 * (level_db[step:] - level_db[:-step])  # dB/octave over [f, sqrt(2) f]
    steep = (slope <= ROLL_OFF_DB_PER_OCTAVE) & (centres[:-step] >= LOWEST_HZ)
    run = BANDS_PER_OCTAVE // 4
    for i in np.flatnonzero(steep):  # the first quarter octave of steep fall that lasts
        if i + run > steep.size or not np.all(steep[i : i + run]):
            continue
        if np.max(level_db[i + step :]) > level_db[i] - ROLL_OFF_DEPTH_DB:
            continue  # it comes back: a notch, not a filter
        around = level_db[max(0, i - step) : i + 2 * step + 1]
        drops = -np.diff(around)[around[:-1] >= level_db[i] - CLIFF_WITHIN_DB]
        if drops.size and np.max(drops) > ROLL_OFF_MAX_STEP_DB:
            continue  # a cliff, or what follows one: the road stops (a generated one)
        # A filter goes on falling over the next half octave (or what the record has
        # of it, at least a sixth of an octave); a road that stops at its shortest wave
        # falls onto the sensor's white floor and stays there.
        j = i + step
        k = min(j + step, level_db.size - 1)
        if k - j < BANDS_PER_OCTAVE // 6:
            continue
        octaves = (k - j) / BANDS_PER_OCTAVE
        if (level_db[k] - level_db[j]) / octaves <= ROLL_OFF_DB_PER_OCTAVE:
            return float(centres[i])
    return None


def _prominence_db(level_db: np.ndarray) -> np.ndarray:
    """Height of each band above the higher of its neighbours a sixth of an octave away (dB)."""
    side = BANDS_PER_OCTAVE // 6
    padded = np.pad(level_db, side, mode="edge")
    return level_db - np.maximum(padded[: -2 * side], padded[2 * side :])


def _resonance(
    centres: np.ndarray, level_db: np.ndarray, allowed: np.ndarray
) -> tuple[float, float] | None:
    """A peak standing out of the spectrum, where ``allowed``: its frequency and low flank (Hz)."""
    half = BANDS_PER_OCTAVE // 2
    if centres.size <= 2 * half:
        return None
    padded = np.pad(level_db, half, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * half + 1)
    excess = level_db - np.median(windows, axis=1)
    # narrow: above its neighbours a sixth of an octave away (a road's comb of the
    # wheelbase and the wheel hop are wider)
    narrow = _prominence_db(level_db) >= RESONANCE_PROMINENCE_DB
    candidates = np.flatnonzero(
        (excess >= RESONANCE_DB) & narrow & allowed & (centres >= LOWEST_HZ)
    )
    if candidates.size == 0:
        return None
    third = BANDS_PER_OCTAVE // 3
    padded3 = np.pad(level_db, third, mode="edge")
    # a peak the spectrum comes back from, a third of an octave above it: not a cliff
    returns = padded3[2 * third :] >= padded3[: -2 * third] - RESONANCE_PROMINENCE_DB
    candidates = candidates[returns[candidates]]
    if candidates.size == 0:
        return None
    first = candidates[0]
    k = first + int(np.argmax(excess[first : first + half]))  # its peak within half an octave
    flank = k
    while flank > 0 and excess[flank] >= 3.0:
        flank -= 1
    return float(centres[k]), float(centres[flank])


#: Filter orders and corners (as multiples of where the fall starts) tried by
#: :func:`fit_roll_off`.
FIT_ORDERS = tuple(range(2, 11))
FIT_CORNERS = 2.0 ** np.linspace(-0.5, 1.0, 31)
#: Depth (dB) of the fall :func:`fit_roll_off` fits down to.
FIT_DEPTH_DB = 45.0


def fit_roll_off(centres: np.ndarray, level_db: np.ndarray, start_hz: float) -> tuple[float, int]:
    """The corner ``f_c`` and order ``N`` of the low-pass a channel's fall shows.

    Over the fall, from half an octave below ``start_hz`` to where the
    spectrum is :data:`FIT_DEPTH_DB` below its level there, least squares
    of ``L(f) - (a + b log2 f) + 10 log10(1 + (f / f_c)^(2 N))`` with the
    line ``a + b log2 f`` fitted to the octave below ``start_hz`` (the
    spectrum the filter fell from), over :data:`FIT_ORDERS` and
    :data:`FIT_CORNERS` times ``start_hz``.

    Parameters
    ----------
    centres, level_db : ndarray
        The spectrum's bands (Hz) and levels (dB), as measured.
    start_hz : float
        Where the fall starts (:func:`channel_band`).

    Returns
    -------
    corner_hz : float
        ``f_c`` (Hz).
    order : int
        ``N``.
    """
    below = (centres >= start_hz / 2) & (centres < start_hz)
    if np.count_nonzero(below) < 3:
        return start_hz, FIT_ORDERS[-1]
    line = np.polyfit(np.log2(centres[below]), level_db[below], 1)
    trend = np.polyval(line, np.log2(centres))
    deficit = level_db - trend
    lo = start_hz * 2.0**-0.5
    deep = np.flatnonzero((centres >= start_hz) & (deficit <= -FIT_DEPTH_DB))
    hi = centres[deep[0]] if deep.size else centres[-1]
    fit = (centres >= lo) & (centres <= hi)
    f = centres[fit][None, None, :]
    fc = (start_hz * FIT_CORNERS)[:, None, None]
    order = np.array(FIT_ORDERS)[None, :, None]
    model = -10.0 * np.log10(1.0 + (f / fc) ** (2 * order))
    cost = np.sum((deficit[fit][None, None, :] - model) ** 2, axis=-1)
    i, j = np.unravel_index(int(np.argmin(cost)), cost.shape)
    return float(start_hz * FIT_CORNERS[i]), int(FIT_ORDERS[j])


def _resolution(x: np.ndarray) -> tuple[float, bool]:
    """The step of the values (m/s^2) and whether they show one."""
    levels = np.unique(x)
    span = float(levels[-1] - levels[0])
    default = span / 2.0**DEFAULT_BITS
    if levels.size < 2:
        return default, False
    gaps = np.diff(levels)
    q = float(np.min(gaps))
    if q <= 0 or span / q > 2.0**24:
        return default, False
    multiples = gaps / q
    if np.max(np.abs(multiples - np.round(multiples))) > 1e-3:
        return default, False
    return q, True


def _clipping(x: np.ndarray, resolution: float) -> tuple[float | None, float]:
    """The level the values pile up at, at either extreme, and the share held there."""
    span = float(np.ptp(x))
    best, share = None, 0.0
    for level, sign in ((float(np.max(x)), 1.0), (float(np.min(x)), -1.0)):
        dist = sign * (level - x)  # >= 0: how far below the extreme
        tol = max(0.5 * resolution, 1e-9 * span)
        at = int(np.count_nonzero(dist <= tol))
        below = int(np.count_nonzero((dist > tol) & (dist <= tol + 0.005 * span)))
        if at >= CLIP_MIN_SAMPLES and at > CLIP_PILE * max(below, 1) and at / x.size > share:
            best, share = level, at / x.size
    return best, share


def channel_band(values, fs_hz: float, sensor: str = "channel", road_response=None) -> ChannelBand:
    """What one channel shows: roll-off, resonance, resolution, saturation.

    Parameters
    ----------
    values : array_like, shape (n,)
        The channel (m/s^2), finite, at a uniform rate.
    fs_hz : float
        Sampling rate (Hz).
    sensor : str
        Its name, for the words.
    road_response : callable, optional
        ``f -> (sum_c |H_c(f)|^2, comb(f))``: the channel's FRF from each
        road contact summed (s^-4), and the ratio to it of the response with
        the front-rear delay at the drive's speeds. The spectrum is looked at
        relative to the road's response ``sum_c |H_c|^2 f^-2`` (ISO 8608's
        slope), so that the car's own fall above its wheel hop and a road that
        stops at its shortest wave (onto the sensor's floor, which then rises
        against it) are not taken for a filter, nor its modes for
        resonances; a peak where the comb exceeds :data:`COMB_PEAK_RATIO` is
        the road's. Without it the spectrum as it is.

    Returns
    -------
    ChannelBand
        With ``top_hz`` the least of ``2^(-1/4)`` times the roll-off's start
        and the resonance's low flank.
    """
    x = np.asarray(values, dtype=float)
    resolution, quantised = _resolution(x)
    clipped_at, clipped_share = _clipping(x, resolution)
    centres, level_db = _band_levels(x - np.mean(x), fs_hz)
    comb = np.ones(centres.size)
    own_peak = np.ones(centres.size, dtype=bool)
    if road_response is not None:
        summed, _ = road_response(centres)
        expected = np.asarray(summed, dtype=float) * centres**-2.0
        known = np.isfinite(expected) & (expected > 0)
        # A mount's resonance is a peak of the channel's own spectrum too; a dip of
        # the FRF (one calibrated from noisy passes, bin by bin) is a peak of the
        # relative spectrum only.
        own_peak = _prominence_db(level_db)[known] >= OWN_PEAK_DB
        centres, level_db = centres[known], level_db[known] - 10.0 * np.log10(expected[known])
        edges = 2.0 ** (np.array([-1.0, 0.0, 1.0]) / (2 * BANDS_PER_OCTAVE))
        comb = np.max([road_response(centres * e)[1] for e in edges], axis=0)  # over the band
    usable = centres <= USABLE_NYQUIST_FRACTION * fs_hz  # the record is used up to there
    allowed = (comb <= COMB_PEAK_RATIO) & own_peak
    peak = _resonance(centres[usable], level_db[usable], allowed[usable])
    top = None
    if peak is not None:  # the roll-off is looked for below it: its flank falls too
        top = peak[1] * 2.0 ** (-1.0 / BANDS_PER_OCTAVE)
        below = centres < peak[1]
        roll = _roll_off(centres[below], level_db[below])
    else:
        roll = _roll_off(centres, level_db)
    if roll is not None and roll * 2.0**-TRUST_BELOW_OCTAVES < USABLE_NYQUIST_FRACTION * fs_hz:
        top = (
            roll * 2.0**-TRUST_BELOW_OCTAVES
            if top is None
            else min(top, roll * 2.0**-TRUST_BELOW_OCTAVES)
        )
    else:
        roll = None  # beyond what the record is used to anyway
    corner, order = (None, None) if roll is None else fit_roll_off(centres, level_db, roll)
    return ChannelBand(
        sensor=sensor,
        top_hz=top,
        roll_off_hz=roll,
        resonance_hz=None if peak is None else peak[0],
        resolution_m_s2=resolution,
        quantised=quantised,
        clipped_at_m_s2=clipped_at,
        clipped_fraction=clipped_share,
        corner_hz=corner,
        order=order,
    )


def sensor_band(
    accel: np.ndarray, fs_hz: float, sensors, frf: FRF | None = None, speed_m_s=None
) -> SensorBand:
    """Every channel's :func:`channel_band`, relative to its road response when ``frf`` is given.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2), finite.
    fs_hz : float
        Sampling rate (Hz).
    sensors : sequence of str
        Names of the rows.
    frf : FRF, optional
        The car's FRF: each channel's spectrum is judged against its response
        to a road (``road_response`` of :func:`channel_band`): the front and
        rear contacts combined at the drive's speeds, their mean over
        :data:`SPEED_QUANTILES` quantiles of ``|speed_m_s|`` (at a steady
        speed the comb of the wheelbase's delay is sharp, at a varying one
        smeared).
    speed_m_s : float or array_like, optional
        The speed (m/s); required with ``frf``.

    Returns
    -------
    SensorBand
        The channels' findings and the band they share.
    """
    y = np.atleast_2d(np.asarray(accel, dtype=float))
    names = tuple(sensors)

    speeds = None
    if frf is not None:
        v = np.abs(np.asarray(speed_m_s, dtype=float)).ravel()
        speeds = np.quantile(v, (np.arange(SPEED_QUANTILES) + 0.5) / SPEED_QUANTILES)

    def _response(index):
        if frf is None:
            return None

        def response(f):
            hyr = frf.response(f, (names[index],))
            power = [
                np.sum(np.abs(tracks_frf(hyr, f, frf.wheelbase_m, v, frf.contacts)[0]) ** 2, axis=0)
                for v in speeds  # a few speeds, each a vectorised FRF
            ]
            summed = np.sum(np.abs(hyr[0]) ** 2, axis=0)
            with np.errstate(divide="ignore", invalid="ignore"):
                return summed, np.mean(power, axis=0) / summed

        return response

    return SensorBand(
        tuple(
            channel_band(row, fs_hz, name, _response(i))
            for i, (row, name) in enumerate(zip(y, names, strict=True))
        )
    )
