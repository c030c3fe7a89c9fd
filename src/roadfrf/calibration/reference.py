"""The FRF from a drive over a stretch of road whose profile was measured.

How agencies calibrate response-type systems: drive a stretch profiled by a
reference profiler, and fit the car's response to that known road.

1. **Align.** The drive's own distance ``s(t) = int |v| dt`` and the
   profile's distance differ by an unknown offset ``x0``. On a uniform
   distance grid the measured channels are cross-correlated with the
   response a generic half car (the paper's, on this wheelbase) would have
   to the profile at the drive's mean speed, each channel in units of its
   spread; the peak, refined by a parabola, gives ``x0``. The same
   prediction checks the profile's units: below a few hertz every car
   follows the road nearly as it is (the quasi-static limit, method.md
   section 8), so the accelerations' power against the prediction's is
   near 1 for any car on a profile in metres, and a profile whose ratio
   lies outside :data:`SCALE_RANGE` (one in centimetres or millimetres:
   0.01, 0.001) is refused (:func:`profile_scale`).
2. **Fit.** The road under the rear contact is the profile at ``s(t) + x0``,
   under the front at ``s(t) + x0 + L`` (a cubic spline through the
   profile, sampled at the drive's times); the drive and these two inputs
   are one "pass" of :mod:`roadfrf.calibration.passes`, fitted by the same physics-based
   methods as the hump passes (:func:`roadfrf.calibration.dispatch.fit_passes`), then
   re-aligned by the cross-correlation of the drive with the response the
   FRF predicts and refitted.
3. **Compare.** The H1 estimate of the track FRF (rear-track road to each
   sensor) by Welch's averages, ``H1 = S_ry / S_rr``
   (:func:`scipy.signal.csd`, :func:`scipy.signal.welch`; Bendat and
   Piersol, Random Data, section 9.1), is reported beside the fitted FRF's
   track response, where the coherence ``|S_ry|^2 / (S_rr S_yy)`` exceeds
   0.9. Its residual spectrum ``S_yy (1 - coherence)`` is the noise the
   verdict (:mod:`roadfrf.calibration.verdict`) judges the fit against.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
import scipy.fft
import scipy.signal
from scipy.interpolate import CubicSpline

from ..errors import InputError
from ..model.frf import output_frf, time_shift_frf
from ..records import Recording
from .drive_fit import modes
from .passes import HumpPass, pass_data

__all__ = ["ALIGN_SPACING_M", "WELCH_SEGMENT_S", "calibrate_reference", "profile_scale"]

#: Distance grid of the alignment (m).
ALIGN_SPACING_M = 0.02
#: Welch segment length of the H1 estimate and the noise spectrum (s).
WELCH_SEGMENT_S = 8.0
#: Shortest stretch of the drive over the profiled road (s).
MIN_ON_PROFILE_S = 20.0
#: Re-alignment and refitting rounds after the first fit.
REFINE_ROUNDS = 1
#: Band of the scale check (Hz): low, where every car's axles follow the road
#: and its body nearly does (method.md section 8, the quasi-static limit).
SCALE_BAND_HZ = (0.5, 5.0)
#: Ratios of the accelerations to a generic car's on the profile that any car's lie in.
SCALE_RANGE = (0.2, 5.0)
#: Units a profile may be written in by mistake, as the factor of their numbers to metres'.
PROFILE_UNITS = ((1.0, "metres"), (100.0, "centimetres"), (1000.0, "millimetres"))


class _Profile:
    """A measured profile as a function of position (cubic spline, NaN outside)."""

    def __init__(self, distance_m, elevation_m, source):
        d = np.asarray(distance_m, dtype=float)
        z = np.asarray(elevation_m, dtype=float)
        keep = np.isfinite(d) & np.isfinite(z)
        d, z = d[keep], z[keep]
        if d.size < 10 or np.any(np.diff(d) <= 0):
            raise InputError(
                f"{source}: the profile needs 10 or more rows with distances increasing "
                "strictly; it has "
                f"{d.size} usable rows{'' if np.all(np.diff(d) > 0) else ', not increasing'}.",
                parameter="reference_profile",
            )
        self.d0, self.d1 = float(d[0]), float(d[-1])
        self.spline = CubicSpline(d, z - np.mean(z))

    def __call__(self, x):
        return self.spline(x)


def profile_scale(
    recording: Recording, distance_m, elevation_m, *, wheelbase_m: float, sensors=None
) -> float:
    """The drive's accelerations against those a generic car would have on the profile.

    ``k = median_channels sqrt(P_measured / P_predicted)``: each channel's
    power per metre of travel in :data:`SCALE_BAND_HZ` against the power of
    the response the paper's half car (on this wheelbase, at the drive's
    mean speed) has to the profile, per metre of profile. At these low
    frequencies every car's axles follow the road and its body nearly
    does, so ``k`` is near 1 for a profile in metres whatever the car, and
    near 0.01 or 0.001 for one in centimetres or millimetres.

    Parameters
    ----------
    recording : Recording
        The drive over the profiled stretch, with its ``speed`` column (m/s,
        forward).
    distance_m, elevation_m : array_like
        The profile (m, as claimed).
    wheelbase_m : float
        Distance between the contacts (m).
    sensors : sequence of str, optional
        Channels to use; all by default.

    Returns
    -------
    float
        ``k``.
    """
    names = list(recording.sensors if sensors is None else sensors)
    v = np.asarray(recording.speed_m_s, dtype=float)
    travel = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) / recording.fs_hz)])
    road = _Profile(distance_m, elevation_m, recording.source)
    return _coarse_offset(recording, names, travel, road, wheelbase_m)[2]


def _check_scale(scale: float, drive: str, source: str) -> None:
    """Refuse a profile whose elevations the accelerations say are not in metres."""
    if not np.isfinite(scale) or SCALE_RANGE[0] <= scale <= SCALE_RANGE[1]:
        return
    unit = min(PROFILE_UNITS, key=lambda fu: abs(np.log(scale * fu[0])))
    said = (
        f"; the elevations look like {unit[1]}"
        if abs(np.log10(scale * unit[0])) < 0.5 and unit[0] != 1.0
        else ""
    )
    raise InputError(
        f"{source}: the accelerations of {drive} are {scale:.3g} times those a car would have "
        f"on this profile read in metres (from {SCALE_BAND_HZ[0]:g} to {SCALE_BAND_HZ[1]:g} Hz, "
        f"where a car follows the road nearly as it is){said}; elevations in metres are "
        "required.",
        parameter="reference_profile",
    )


def _coarse_offset(rec, names, travel, road, wheelbase_m):
    """``x0`` by the cross-correlation on the distance axis (module docstring, step 1)."""
    from ..model.vehicle import HalfCar

    v_mean = float(np.mean(np.abs(rec.speed_m_s)))
    dx = ALIGN_SPACING_M
    u = np.arange(travel[0], travel[-1], dx)
    a = np.stack([np.interp(u, travel, rec.channels[c]) for c in names])
    a -= a.mean(axis=1, keepdims=True)
    p = np.arange(road.d0, road.d1 - wheelbase_m, dx)
    rr = road(p)
    n_fft = scipy.fft.next_fast_len(u.size + p.size, real=True)
    n = scipy.fft.rfftfreq(n_fft, dx)  # cycles/m
    car = HalfCar(rear_distance_m=wheelbase_m / 2, front_distance_m=wheelbase_m / 2)
    known = [c for c in names if c in ("body", "rear_axle", "front_axle")] or list(names)
    f = n * v_mean
    H1 = time_shift_frf(output_frf(car.matrices(), f, known), f, wheelbase_m, v_mean)  # (q, nf)
    P = H1 * scipy.fft.rfft(rr, n=n_fft)[None, :]  # predicted response, on p's grid
    A = scipy.fft.rfft(a[[names.index(c) for c in known]], n=n_fft)
    band = (f > 0.5) & (f < 30.0)
    corr = scipy.fft.irfft(A * np.conj(P) * band, n=n_fft)  # corr[m]: a[k + m] ~ pred[k]
    corr /= np.sqrt(np.sum(corr**2, axis=1, keepdims=True))
    total = corr.sum(axis=0)
    # a lag m puts drive position u[0] + m dx (wrapped) on profile position p[0]
    m = int(np.argmax(total))
    from .find_humps import parabola

    lag = (m + parabola(total, m)) * dx
    lag = lag if lag < n_fft * dx / 2 else lag - n_fft * dx
    # the accelerations' power per metre against the prediction's (Parseval, same FFT length)
    low = band & (f <= SCALE_BAND_HZ[1]) & (f >= SCALE_BAND_HZ[0])
    power = np.sum(np.abs(A[:, low]) ** 2, axis=1) / u.size
    predicted = np.sum(np.abs(P[:, low]) ** 2, axis=1) / p.size
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = float(np.median(np.sqrt(power / predicted)))
    return p[0] - (u[0] + lag), float(total[m] / np.median(np.abs(total))), scale


def calibrate_reference(
    recording: Recording,
    distance_m,
    elevation_m,
    *,
    wheelbase_m: float,
    method: str = "halfcar",
    sensors: Sequence[str] | None = None,
    speed_m_s: float | None = None,
    source: str = "reference profile",
    force: bool = False,
):
    """The FRF from a drive over a measured profile (module docstring).

    Parameters
    ----------
    recording : Recording
        The drive over the profiled stretch: accelerations (m/s^2) and its
        ``speed`` column (m/s, forward).
    distance_m, elevation_m : array_like
        The measured profile of the rear wheel's track (m), distances
        increasing; any origin.
    wheelbase_m : float
        Distance between the contacts (m).
    method : {"halfcar", "modal"}
        The physics-based fit (:mod:`roadfrf.calibration.dispatch`).
    sensors : sequence of str, optional
        Channels to use; all by default.
    speed_m_s : float, optional
        One speed for the whole drive (m/s), instead of its column.
    source : str
        The profile's name, for messages.
    force : bool, default False
        Return an FRF the verdict refuses instead of raising.

    Returns
    -------
    FRF
        The identified FRF; ``info.reference`` holds the offset found,
        the alignment's peak, and the H1 comparison.

    Raises
    ------
    InputError
        When the speed is unknown, the method is not physics-based, the
        drive does not lie on the profile, or the FRF does not explain the
        drive (unless ``force``).
    """
    from .dispatch import fit_passes
    from .verdict import UnexplainedData

    if method not in ("halfcar", "modal"):
        raise InputError(
            f"method {method!r} cannot calibrate from a profiled road (one speed leaves the "
            "paper's per-frequency solve singular); use halfcar or modal.",
            parameter="method",
        )
    rec = recording
    names = list(rec.sensors if sensors is None else sensors)
    missing = [c for c in names if c not in rec.channels]
    if missing:
        raise InputError(
            f"{rec.source}: no channel {missing[0]!r}; it has {', '.join(rec.sensors)}.",
            parameter="sensors",
        )
    if speed_m_s is not None:
        v = np.full(rec.time_s.size, float(speed_m_s))
    elif rec.speed_m_s is None:
        raise InputError(
            f"{rec.source}: no 'speed' column and no speed given; the drive cannot be placed "
            "on the profile without its speed.",
            parameter="speed_m_s",
        )
    else:
        v = np.asarray(rec.speed_m_s, dtype=float)
    if np.any(v <= 0):
        raise InputError(
            f"{rec.source}: the speed is not > 0 throughout; a forward drive over the profiled "
            "stretch is required.",
            parameter="speed_m_s",
        )
    rec = Recording(rec.time_s, {c: rec.channels[c] for c in names}, v, source=rec.source)
    road = _Profile(distance_m, elevation_m, source)
    fs = rec.fs_hz
    travel = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) / fs)])
    if road.d1 - road.d0 < 0.5 * travel[-1]:
        raise InputError(
            f"{source}: {road.d1 - road.d0:.4g} m of profile for {travel[-1]:.4g} m of drive; "
            "the profile must cover most of the drive.",
            parameter="reference_profile",
        )
    x0, peak, scale = _coarse_offset(rec, names, travel, road, wheelbase_m)
    _check_scale(scale, rec.source, source)
    frf = None
    for round_ in range(REFINE_ROUNDS + 1):
        x = travel + x0
        on = (x >= road.d0) & (x + wheelbase_m <= road.d1)
        if on.sum() < MIN_ON_PROFILE_S * fs:
            raise InputError(
                f"{rec.source}: only {on.sum() / fs:.3g} s of the drive lie on {source} (offset "
                f"{x0:.4g} m found); at least {MIN_ON_PROFILE_S:g} s over the profiled road are "
                "required."
            )
        idx = np.flatnonzero(on)
        seg = slice(idx[0], idx[-1] + 1)
        cut = Recording(
            rec.time_s[seg], {c: rec.channels[c][seg] for c in names}, v[seg], source=rec.source
        )
        data = pass_data(
            [HumpPass(cut, 0.0, 1.0, 0.0, 1.0)],
            wheelbase_m=wheelbase_m,
            shape=None,
            sensors=tuple(names),
            road=(road(x[seg]), road(x[seg] + wheelbase_m)),
        )
        noise, h1 = _welch(cut, names, road(x[seg]), data)
        last = round_ == REFINE_ROUNDS
        frf = fit_passes(
            data,
            noise,
            method=method,
            shape=None,
            names=[rec.source],
            force=True,
            coloured=last,
            two_speeds=False,
            starts=None if frf is None else [modes(frf)],
        )
        if last:
            break
        from .drive_fit import retime

        band = (data.freq_hz > 0.5) & (data.freq_hz <= 30.0)
        dt = float(retime(data, frf.response(data.freq_hz), noise, band)[0])
        x0 -= dt * float(np.mean(v[seg]))
    reference = {
        "profile": source,
        "offset_m": float(x0),
        "alignment_peak": peak,
        "seconds_used": float(data.Y.shape[-1] and cut.time_s.size / fs),
        **_h1_comparison(frf, h1, float(np.mean(v[seg])), names),
    }
    frf = dataclasses.replace(frf, info=frf.info.replace(reference=reference))
    verdict = frf.info.verdict
    if not verdict["accepted"] and not force:
        from .verdict import Verdict

        raise UnexplainedData(
            f"Calibration refused: {verdict['reason']}.",
            Verdict(
                False,
                verdict["residual_ratio"],
                tuple(verdict["pass_ratios"]),
                verdict["coherence"],
                verdict["best_coherence"],
                tuple(verdict["band_hz"]),
                verdict["reason"],
            ),
        )
    return frf


def _welch(cut: Recording, names, r_rear: np.ndarray, data):
    """Noise power per bin from the H1 residual spectrum, and the H1 estimate itself."""
    fs = cut.fs_hz
    nper = int(min(WELCH_SEGMENT_S * fs, cut.time_s.size // 4))
    # Both sides first-differenced (the same filter on input and output leaves
    # H1 unchanged): the road's n^-2 spectrum whitened, so the window's leakage
    # from the long waves does not swamp the short ones.
    y = np.diff(cut.matrix(names), axis=-1)
    r_rear = np.diff(r_rear)
    f, Srr = scipy.signal.welch(r_rear, fs=fs, nperseg=nper)
    _, Syy = scipy.signal.welch(y, fs=fs, nperseg=nper, axis=-1)
    _, Sry = scipy.signal.csd(r_rear[None, :], y, fs=fs, nperseg=nper, axis=-1)
    with np.errstate(all="ignore"):
        H1 = Sry / Srr[None, :]
        coh = np.abs(Sry) ** 2 / (Srr[None, :] * Syy)
    resid = Syy * np.clip(1.0 - np.nan_to_num(coh), 1e-6, 1.0)
    with np.errstate(all="ignore"):  # undo the difference's gain |2 sin(pi f / fs)|^2
        resid = resid / np.maximum(4 * np.sin(np.pi * f / fs) ** 2, 1e-12)
    resid[:, 0] = resid[:, 1]
    S = np.stack([np.interp(data.freq_hz, f, s) for s in resid])
    return cut.time_s.size * fs * S[None] / 2.0, (f, H1, coh)


def _h1_comparison(frf, h1, v_mean: float, names) -> dict:
    """Relative difference of the H1 estimate and the fitted track FRF where coherent."""
    f, H1, coh = h1
    fitted = frf.track_response(f, v_mean, tuple(names))
    use = (coh > 0.9) & (f > 0.5) & (f <= 30.0)
    if not use.any():
        return {"h1_difference": None, "h1_coherent_fraction": 0.0}
    diff = float(np.linalg.norm((H1 - fitted)[use]) / np.linalg.norm(fitted[use]))
    return {"h1_difference": diff, "h1_coherent_fraction": float(use.mean())}
