"""The FRF from the hump passes found in a drive, refitted as the passes are re-timed.

The passes are found, cut and checked by
:func:`roadfrf.calibration.find_humps.find_humps` (steps 1-3 of
:mod:`roadfrf.calibration.find_humps`), each with the drive's background at
its speed for noise (:meth:`roadfrf.calibration.find_humps.HumpSearch.noise_power`).
Then, step 4, **fit and refine.** The FRF is fitted to the passes kept
(:func:`roadfrf.calibration.dispatch.fit_passes`, the hump's exact spectrum
delayed to each wheel's crossing); each pass is then re-timed by the
cross-correlation of its record with the response the FRF predicts
(weighted by the background noise, peak refined by a parabola on an
8-times finer lag grid), and the FRF refitted, :data:`REFINE_ROUNDS`
times, with the maximum-likelihood weights of the background road.
With an axle channel the half car is fitted with a time shift of each
pass (the body alone is re-timed, :data:`BODY_REFINE_ROUNDS`; a re-timing
against the fitted FRF would drift: a common shift of every pass and
the tyres' damping are nearly the same phase lead, and alternating
the two walked 1 ms off, 12 % of the FRF at 20 Hz), and with the
ratios between the channels over the whole drive's steady stretches
(:mod:`roadfrf.calibration.drive_ratios`), which do not depend on the road: the
passes alone, in the road's own response, left the body modes 20 %
off below 2 Hz. A pass whose residual stays far above the noise while
the others fit (:data:`MISMATCH_RATIO`) is not this hump (an
obstacle, a pothole, another bump) and is left out; so is one in which
the hump looks larger or smaller than in the others (the least-squares
gain of its predicted response, :data:`MAX_GAIN_SPREAD`), and the FRF is
refitted without it: over a rough road a residual can stay within the
road's while the FRF's scale follows the odd pass.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
import scipy.fft

from ..errors import InputError
from ..records import Recording
from .drive_ratios import channel_ratios
from .find_humps import HumpSearch, PassReport, drive_speeds, find_humps, parabola
from .passes import HumpData, HumpPass, hump_spectra, pass_data

__all__ = [
    "MISMATCH_RATIO",
    "REFINE_ROUNDS",
    "BODY_REFINE_ROUNDS",
    "calibrate_drive",
    "retime",
    "modes",
]

#: A pass whose residual exceeds this many times the noise, while the fit
#: as a whole explains its data, is not a pass of this hump.
MISMATCH_RATIO = 4.0
#: Largest relative departure of a pass's hump gain from the median's
#: (:func:`_pass_gains`): the same hump's passes agree within 1.4 % at 5 %
#: noise on a class A road; a 3 cm x 0.4 m bump among 2 cm x 0.5 m passes
#: stands 49 % off.
MAX_GAIN_SPREAD = 0.05
#: Largest change of a pass's timing at the first re-timing (s).
FIRST_LAG_S = 0.5
#: How long past a pass's record its predicted response is taken out (s).
PREDICTION_TAIL_S = 10.0
#: Re-timing and refitting rounds after the first fit. Each round takes the
#: channel ratios from the drive less the passes as the last FRF predicts
#: them; a second round took what the first FRF's error had left of the
#: humps there (a 7 cm road hump's, heavy car: FRF error 2.5 % -> 1.4 %).
REFINE_ROUNDS = 2
#: The same without an axle channel: the body alone times a pass too
#: loosely for its shift to be fitted with the car, so each round re-times
#: the passes against the FRF and refits it, the last with the background
#: road's weights.
BODY_REFINE_ROUNDS = 3


def retime(
    data: HumpData, H: np.ndarray, noise: np.ndarray, band: np.ndarray, max_lag_s: float = 0.05
) -> np.ndarray:
    """Time correction of each pass (s): the peak of the noise-weighted cross-correlation.

    ``c(tau) = sum_f Re[Y conj(H R) / E|N|^2 exp(2 pi j f tau)]`` over the
    band, on a lag grid 8 times finer than the samples, peak refined by a
    parabola; positive when the pass's record is later than assumed.

    Parameters
    ----------
    data : HumpData
        The passes' spectra (:func:`roadfrf.calibration.passes.pass_data`).
    H : ndarray, shape (q, 2, nf)
        The FRF on ``data.freq_hz``.
    noise : ndarray
        Expected noise power per bin ``E |N|^2``, broadcast against
        ``data.Y`` (k, q, nf).
    band : ndarray of bool, shape (nf,)
        The bins the correlation is taken over.
    max_lag_s : float, default 0.05
        Largest correction sought (s).

    Returns
    -------
    ndarray, shape (k,)
        The correction of each pass (s).
    """
    P = np.einsum("qcf,kcf->kqf", H, data.R)
    C = np.sum(data.Y * np.conj(P) / noise, axis=1) * band  # (k, nf)
    up = 8
    n_fine = data.n_fft * up
    c = scipy.fft.irfft(C, n=n_fine, axis=-1)  # c[m] at lag m / (fs up)
    max_lag = int(max_lag_s * data.fs_hz * up)
    lags = np.concatenate([np.arange(0, max_lag + 1), np.arange(-max_lag, 0)])
    cc = c[:, lags]
    out = np.empty(cc.shape[0])
    order = np.argsort(lags)
    for k in range(cc.shape[0]):  # a handful of passes
        row = cc[k, order]
        j = int(np.argmax(row))
        out[k] = (lags[order][j] + parabola(row, j)) / (data.fs_hz * up)
    return out


def calibrate_drive(
    recording: Recording,
    *,
    wheelbase_m: float,
    hump_shape,
    method: str = "halfcar",
    sensors: Sequence[str] | None = None,
    speed_m_s: float | None = None,
    force: bool = False,
):
    """The FRF from the hump passes of a drive, found by :func:`find_humps` (module docstring).

    Parameters
    ----------
    recording : Recording
        The drive: accelerations (m/s^2) and its ``speed`` column (m/s).
    wheelbase_m : float
        Distance between the contacts (m).
    hump_shape : CosineHump, TrapezoidHump or MeasuredHump
        The hump (:mod:`roadfrf.model.hump_shapes`).
    method : {"halfcar", "modal", "shape", "direct"}
        The identification method (:mod:`roadfrf.calibration.dispatch`).
    sensors : sequence of str, optional
        Channels to use; all by default.
    speed_m_s : float, optional
        One speed for the whole drive (m/s), instead of its column.
    force : bool, default False
        Return an FRF the verdict refuses instead of raising.

    Returns
    -------
    frf : FRF
        The identified FRF; ``info.passes`` lists every candidate pass.
    search : HumpSearch
        The passes, as finally timed and kept.

    Raises
    ------
    InputError
        As :func:`find_humps`; when fewer than two passes at distinct speeds
        remain, or the FRF does not explain them (unless ``force``).
    """
    from .verdict import UnexplainedData, Verdict, refused

    search = find_humps(
        recording,
        wheelbase_m=wheelbase_m,
        hump_shape=hump_shape,
        sensors=sensors,
        speed_m_s=speed_m_s,
    )
    reports = list(search.reports)
    passes = list(search.passes)
    if len(passes) < 2:
        raise InputError(
            f"{recording.source}: {len(passes)} usable pass over the hump "
            f"({_summary(reports)}); at least two at different speeds are required."
        )
    names = tuple(search.sensors)
    speeds = drive_speeds(recording, speed_m_s)
    road_free = channel_ratios(recording, names, wheelbase_m=wheelbase_m, speeds_m_s=speeds)
    initial_ratios = road_free
    fit = dict(
        search=search,
        recording=recording,
        names=names,
        speeds=speeds,
        hump_shape=hump_shape,
        wheelbase_m=wheelbase_m,
        method=method,
    )
    frf, passes, reports, data, road_free = _fit_rounds(passes, reports, road_free, **fit)
    while len(passes) >= 3:  # one at a time: an odd pass pulls the FRF, and so the others' gains
        gains, gain_sd = _pass_gains(search, passes, frf, hump_shape, wheelbase_m)
        others = np.array([np.median(np.delete(gains, k)) for k in range(gains.size)])
        departure = np.abs(gains / others - 1)
        k = int(np.argmax(departure))
        if departure[k] <= max(MAX_GAIN_SPREAD, 5 * gain_sd[k] / others[k]):
            break
        reports = _drop(
            reports,
            passes[k],
            f"the hump looks {gains[k] / others[k]:.3g} times as large in it as "
            "in the others (not this hump, or disturbed)",
        )
        # Refitted from the passes as found: the timing fitted with the odd pass is its.
        kept = [
            p
            for p in search.passes
            if abs(p.lead_time_s - passes[k].lead_time_s) > 0.5
            and any(abs(p.lead_time_s - q.lead_time_s) < 0.5 for q in passes)
        ]
        frf, passes, reports, data, road_free = _fit_rounds(kept, reports, initial_ratios, **fit)
    if np.unique(np.round(data.speeds_m_s, 1)).size < 2:
        raise InputError(
            f"{recording.source}: the passes used are all at {data.speeds_m_s[0]:.3g} m/s; "
            "passes at two or more different speeds are required."
        )
    verdict = Verdict.from_info(frf.info.verdict)
    if names == ("body",) and frf.method != "halfcar" and verdict.accepted:
        verdict = refused(
            verdict,
            "the body channel alone does not determine the car's body from these passes: no "
            "half car explains them, and a free modal model of one channel is not checked "
            "against the physics; calibrate with the axle channels too, or over humps on a "
            "smooth road",
        )
        frf = dataclasses.replace(frf, info=frf.info.replace(verdict=verdict.as_info()))
    if road_free is not None and frf.method == "halfcar":
        frf = dataclasses.replace(frf, info=frf.info.replace(drive_ratios=road_free.as_info()))
    found = [
        {
            "time_s": r.time_s,
            "speed_m_s": r.speed_m_s,
            "level": r.level,
            "used": r.used,
            "reason": r.reason,
        }
        for r in reports
    ]
    frf = dataclasses.replace(frf, info=frf.info.replace(passes=found))
    if not verdict.accepted and not force:
        raise UnexplainedData(f"Calibration refused: {verdict.reason}.", verdict)
    final = HumpSearch(
        passes,
        reports,
        search.background_psd,
        search.psd_freq_hz,
        names,
        search.background_speeds_m_s,
    )
    return frf, final


def _pass_gains(search, passes, frf, shape, wheelbase_m: float):
    """How large the hump looks in each pass under the FRF: the weighted LS gain and its error.

    ``a_k = sum Re(conj(P) Y) / E|N|^2 / sum |P|^2 / E|N|^2`` over the fitted
    band, ``P = H R_k`` the pass's predicted response as finally timed and
    ``E |N|^2`` its background. The same hump gives the same ``a`` in every
    pass (within a percent at 5 % noise); the shape of the FRF comes from the
    passes and the drive's channel ratios together, its scale from the
    passes alone, so one pass of another bump among four moved the FRF by 40 %
    while every residual stayed within the background's. Its standard error
    is ``sqrt(1 / (2 sum |P|^2 / E|N|^2))`` (real part of a complex Gaussian).
    """
    data = pass_data(passes, wheelbase_m=wheelbase_m, shape=shape, sensors=search.sensors)
    noise = _searched(search, passes).noise_power(data)
    band = (data.freq_hz > 0.2) & (data.freq_hz <= min(40.0, data.fs_hz / 2.2))
    P = np.einsum("qcf,kcf->kqf", frf.response(data.freq_hz[band]), data.R[..., band])
    w = 1.0 / noise[..., band]
    num = np.sum(np.real(np.conj(P) * data.Y[..., band]) * w, axis=(1, 2))
    den = np.sum(np.abs(P) ** 2 * w, axis=(1, 2))
    return num / den, np.sqrt(0.5 / den)


def _fit_rounds(
    passes, reports, road_free, *, search, recording, names, speeds, hump_shape, wheelbase_m, method
):
    """Fit, drop passes that are not this hump's, re-time, refit (module docstring).

    Returns the FRF, the passes kept as finally timed, the reports, the
    passes' data and the channel ratios the last fit used.
    """
    from .dispatch import fit_passes

    frf = None
    timed = any(c in ("rear_axle", "front_axle") for c in names)  # shifts fitted with the car
    rounds = REFINE_ROUNDS if timed else BODY_REFINE_ROUNDS
    for round_ in range(rounds + 1):
        data = pass_data(passes, wheelbase_m=wheelbase_m, shape=hump_shape, sensors=names)
        noise = _searched(search, passes).noise_power(data)
        last = round_ == rounds
        if frf is not None and road_free is not None:  # the ratios of the road alone
            road_free = channel_ratios(
                _without_humps(recording, names, passes, hump_shape, frf),
                names,
                wheelbase_m=wheelbase_m,
                speeds_m_s=speeds,
            )
        frf = fit_passes(
            data,
            noise,
            method=method,
            shape=hump_shape,
            names=[p.recording.source for p in passes],
            force=True,
            # coarse timing by the white fit, then ML weights (with the shifts fitted,
            # or once the re-timing is done: a coloured fit can absorb a delay)
            coloured=round_ > 0 if timed else last,
            starts=None if frf is None else [modes(frf)],
            ratios=road_free,
            delays=timed,
            car_start=_car(frf),
            check_height=last,  # the hump's height judged on the passes as finally timed
        )
        ratios = np.array(frf.info.verdict["pass_ratios"])
        if last:
            fitted = (frf.info.halfcar or {}).get("delays_s")
            if frf.method == "halfcar" and fitted is not None:  # the timing the FRF was fitted with
                passes = _shifted(passes, fitted)
            break
        bad = (ratios > MISMATCH_RATIO) & (ratios > 3 * np.median(ratios))
        if bad.any() and (~bad).sum() >= 2:
            for k in np.flatnonzero(bad):
                reports = _drop(
                    reports,
                    passes[k],
                    f"its residual is {ratios[k]:.3g} times the "
                    "noise where the others fit (not this hump's shape)",
                )
            passes = [p for k, p in enumerate(passes) if not bad[k]]
            continue
        band = (data.freq_hz > 0.2) & (data.freq_hz <= min(40.0, data.fs_hz / 2.2))
        H = frf.response(data.freq_hz)
        # The first re-timing may move a pass by up to half a second: a body
        # channel alone times a pass no better than its slow response.
        fitted = (frf.info.halfcar or {}).get("delays_s") if frf.method == "halfcar" else None
        if round_ > 0 and fitted is not None:  # timed with the car, not against it
            shift = np.asarray(fitted)
        else:
            shift = retime(data, H, noise, band, FIRST_LAG_S if round_ == 0 else 0.05)
        passes = _shifted(passes, shift)
    return frf, passes, reports, data, road_free


def _without_humps(recording: Recording, names, passes, shape, frf) -> Recording:
    """The drive less each pass's predicted hump response: the road alone, for the channel ratios.

    ``y(t) - irfft(H R_k)`` from the start of pass ``k``'s record over its
    length and :data:`PREDICTION_TAIL_S` more (the body's slow response
    outlasts the record: on the record's own grid it would wrap). Left in,
    a hump's transient cut by a ratio window's edges biases the ratios: the
    front and rear wheels' responses, a wheelbase apart, fall under
    different parts of the window. Below 4 Hz that had put the centre of
    mass 2 % of the wheelbase off behind a 7 cm road hump; at wheel hop it
    read as the tyres' damping (a 0.6 ms lead fitted to a car with none,
    6.6 % of its FRF). The passes are in the fit once, as passes.
    """
    fs = recording.fs_hz
    longest = max(p.recording.time_s.size for p in passes)
    n = scipy.fft.next_fast_len(longest + int(PREDICTION_TAIL_S * fs), real=True)
    f = scipy.fft.rfftfreq(n, 1.0 / fs)
    H = frf.response(f, names)
    R = hump_spectra(passes, shape=shape, freq_hz=f)
    predicted = scipy.fft.irfft(np.einsum("qcf,kcf->kqf", H, R), n=n, axis=-1)
    t = recording.time_s
    a = recording.matrix(list(names)).copy()
    for k, p in enumerate(passes):  # a handful of passes
        i0 = int(np.searchsorted(t, p.recording.time_s[0]))
        m = min(n, t.size - i0)
        a[:, i0 : i0 + m] -= predicted[k, :, :m]
    return Recording(t, dict(zip(names, a, strict=True)), None, source=recording.source)


def _shifted(passes, shift_s) -> list:
    """``passes`` with their lead times moved by ``shift_s`` (s, one per pass)."""
    return [
        HumpPass(p.recording, p.lead_time_s + dt, p.speed_m_s, p.trail_delay_s, p.trail_speed_m_s)
        for p, dt in zip(passes, shift_s, strict=True)
    ]


def modes(frf) -> tuple:
    """A fitted FRF's modes as a start of the next modal search (frequencies, damping).

    Parameters
    ----------
    frf : FRF
        A fitted FRF whose ``info`` holds ``"poles_hz"`` and ``"damping_ratio"``.

    Returns
    -------
    tuple
        ``(natural frequencies (Hz), damping ratios)``, each a tuple.
    """
    return tuple(frf.info.poles_hz), tuple(frf.info.damping_ratio)


def _car(frf) -> dict | None:
    """A fitted half car's parameters per kg of body mass, as the next search's start."""
    if frf is None or frf.method != "halfcar":
        return None
    return frf.info.halfcar["half_car_per_unit_body_mass"]


def _searched(search: HumpSearch, passes) -> HumpSearch:
    return HumpSearch(
        passes,
        search.reports,
        search.background_psd,
        search.psd_freq_hz,
        search.sensors,
        search.background_speeds_m_s,
    )


def _drop(reports, p: HumpPass, reason: str):
    """``reports`` with the pass of ``p`` marked unused for ``reason``."""
    out = []
    for r in reports:
        if r.used and abs(r.time_s - p.lead_time_s) < 0.5:
            r = PassReport(r.time_s, r.speed_m_s, r.level, False, reason)
        out.append(r)
    return out


def _summary(reports) -> str:
    """Why candidates were left out, in a phrase."""
    left = [f"t = {r.time_s:.1f} s: {r.reason}" for r in reports if not r.used]
    return "; ".join(left) if left else "no other candidate"
