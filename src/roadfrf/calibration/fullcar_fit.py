"""Calibration of a full car from hump passes across the full width and under one wheel path.

A hump across both wheel paths excites bounce, pitch and the axles in phase
left and right; roll (and the left-right difference of the axles) only
responds to a hump under one path. Passes of both kinds, each file saying
where its hump lay (``# hump-under: left``, ``right`` or ``both``, method.md
section 9; :func:`roadfrf.io.hump_under.hump_under`), identify the full car's FRF to its four
contacts.

The FRF is searched among full cars (:class:`roadfrf.model.vehicle.FullCar`, with
tyre damping), which carry every physical constraint at once (the static
limit ``K^-1 Kt``, the ``-w^2`` asymptote, left-right symmetry). As for the
half car (:mod:`roadfrf.calibration.halfcar_fit`) the FRF does not change when M, C, K,
Kt and Ct are scaled together, so the parameters are per unit body mass;
nor does it change when the track is scaled by ``s`` and the roll inertia by
``s^2`` (the roll angle scales by ``1 / s``, every body point's motion
stays), so the track is given (``track_m``) and the roll inertia fitted:

``theta = log [J_pitch, J_roll, m_rear, m_front, k_rear, k_front, kt_rear,
kt_front, c_rear, c_front, ct_rear, ct_front] / m_body`` and ``logit(e1 /
L)``; 13 unknowns, found by Levenberg-Marquardt on the noise-weighted output
error

.. math::

    \\min_\\theta \\sum_{t,c,\\omega} \\frac{|Y_{tc}(\\omega)
    - \\sum_i H_{ci}(\\omega; \\theta) R_{ti}(\\omega)|^2}{n\\,\\sigma_{tc}^2},

``R_t`` the hump under the contacts of pass ``t`` (zero under the wheel path
it did not lie under) and ``sigma_tc`` each pass's channel noise, first from
its settled end, then from the fit's residual.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.optimize

from ..errors import InputError
from ..model.frf import FRF, model_frf, output_frf
from ..model.vehicle import FullCar
from ..records import Recording
from ..simulation.fullcar import FULL_CAR_CONTACTS, HUMP_UNDER
from .hump_height import HumpScale, judge_height, raise_height, step_scale
from .passes import hump_data, quiet_noise_power
from .progress import stage
from .verdict import UnexplainedData, judge_fit

__all__ = [
    "FULL_CAR_SENSORS",
    "FIT_BAND_HZ",
    "FULLCAR_BAND_HZ",
    "is_full_car_recording",
    "fullcar_from_theta",
    "calibrate_full_car",
]

#: Sensor names the full-car model knows where to place.
FULL_CAR_SENSORS = tuple(FullCar().matrices().sensors)
#: Band the full car is fitted on (Hz).
FIT_BAND_HZ = (0.3, 30.0)
#: Band its FRF is trusted on (Hz), that of the modal fit: a physical car
#: keeps its static limit and its high-frequency asymptote outside the
#: fitted band, where a road's longest waves lie (0.2 Hz at 10 m/s).
FULLCAR_BAND_HZ = (0.05, 50.0)
#: Closest the centre of mass may come to an axle, as a fraction of the wheelbase.
MIN_AXLE_FRACTION = 0.02
#: Seconds at a pass's end its first noise estimate comes from.
SETTLED_END_S = 0.5
#: Contacts of each wheel path under a hump.
_UNDER = {
    "both": FULL_CAR_CONTACTS,
    "left": ("rear_left", "front_left"),
    "right": ("rear_right", "front_right"),
}


def is_full_car_recording(recording: Recording) -> bool:
    """Whether a recording carries a full car's own sensors (left or right ones).

    Parameters
    ----------
    recording : Recording
        Any recording.

    Returns
    -------
    bool
        True when a channel is one of the full car's sensors that a half
        car does not have.
    """
    own = set(FULL_CAR_SENSORS) - {"body"}
    return bool(own & set(recording.sensors))


def fullcar_from_theta(theta: np.ndarray, wheelbase_m: float, track_m: float) -> FullCar:
    """The full car (per unit body mass) of a parameter vector (module docstring).

    Parameters
    ----------
    theta : ndarray, shape (13,)
        Logarithms of the pitch and roll inertia, axle masses, spring and
        tyre stiffnesses and damping coefficients, each per unit body mass,
        then the logit of ``e1 / L``.
    wheelbase_m : float
        Distance between the axles (m).
    track_m : float
        Distance between the left and right wheels (m).

    Returns
    -------
    FullCar
        Body mass 1 kg; the rest in SI units per kg of body mass.
    """
    p = np.exp(np.clip(theta[:12], -30.0, 30.0))
    frac = np.clip(1.0 / (1.0 + np.exp(-theta[12])), MIN_AXLE_FRACTION, 1 - MIN_AXLE_FRACTION)
    e1 = wheelbase_m * frac
    return FullCar(
        body_mass_kg=1.0,
        pitch_inertia_kg_m2=p[0],
        roll_inertia_kg_m2=p[1],
        rear_axle_mass_kg=p[2],
        front_axle_mass_kg=p[3],
        rear_spring_n_m=p[4],
        front_spring_n_m=p[5],
        rear_tyre_n_m=p[6],
        front_tyre_n_m=p[7],
        rear_damper_n_s_m=p[8],
        front_damper_n_s_m=p[9],
        rear_tyre_damping_n_s_m=p[10],
        front_tyre_damping_n_s_m=p[11],
        rear_distance_m=e1,
        front_distance_m=wheelbase_m - e1,
        track_m=track_m,
    )


def _starts(wheelbase_m: float, track_m: float) -> list[np.ndarray]:
    """Starting cars: a 1.2 Hz body on its springs, axles of 4 % and 8 % on 12 Hz tyres."""
    w_body = 2 * np.pi * 1.2
    w_hop = 2 * np.pi * 12.0
    starts = []
    for axle_ratio in (0.04, 0.08):
        k = 0.25 * w_body**2  # four springs carry the unit body mass
        kt = max(axle_ratio * w_hop**2 - k, 5 * k)
        c = 0.3 * w_body / 2  # 2 zeta w m over four dampers
        J_pitch = 0.25 * wheelbase_m**2 * 1.2
        J_roll = 0.25 * track_m**2 * 1.0
        theta = np.log([J_pitch, J_roll, axle_ratio, axle_ratio, k, k, kt, kt, c, c])
        starts.append(np.concatenate([theta, np.log([1e-3 * c, 1e-3 * c]), [0.0]]))
    return starts


def _contact_spectra(R2: np.ndarray, under: list[str]) -> np.ndarray:
    """The hump under the four contacts ``(k, 4, nf)`` from each pass's rear and front spectra."""
    R4 = np.zeros((R2.shape[0], 4, R2.shape[-1]), dtype=complex)
    for t, where in enumerate(under):
        for i, name in enumerate(FULL_CAR_CONTACTS):
            if name in _UNDER[where]:
                R4[t, i] = R2[t, 0 if name.startswith("rear") else 1]
    return R4


def calibrate_full_car(
    recordings: list[Recording],
    under,
    *,
    wheelbase_m: float,
    hump_height_m: float,
    hump_length_m: float,
    track_m: float = FullCar().track_m,
    force: bool = False,
) -> FRF:
    """Identify a full car's FRF from hump passes under both wheel paths and under one.

    The fitted car is judged as every calibration is
    (:func:`roadfrf.calibration.verdict.judge_fit`): the passes' residual
    power ``|Y - H R|^2`` on the fit's band against the noise the still
    parts of the passes hold (:func:`roadfrf.calibration.passes.quiet_noise_power`).

    Parameters
    ----------
    recordings : list of Recording
        Hump passes (constant speed, t = 0 when the leading wheels reach the
        hump), with full-car sensors (:data:`FULL_CAR_SENSORS`), the same in all.
    under : sequence of {"both", "left", "right"}
        Where each pass's hump lay (:func:`roadfrf.io.hump_under.hump_under` of its file).
    wheelbase_m : float
        Distance between the axles (m).
    hump_height_m, hump_length_m : float
        The hump's height and length (m).
    track_m : float
        Distance between the left and right wheels (m); not identifiable
        from accelerations (module docstring), so it is given.
    force : bool, default False
        Return an FRF the verdict refuses instead of raising; the verdict is
        in its ``info.verdict`` either way.

    Returns
    -------
    FRF
        Method ``"fullcar"``: the fitted full car's exact FRF to the four
        contacts, fitted on :data:`FIT_BAND_HZ` and trusted on
        :data:`FULLCAR_BAND_HZ`; ``info`` holds the
        fitted parameters per unit body mass, the cost, the speeds, where
        each hump lay and the verdict.

    Raises
    ------
    InputError
        Unknown sensors, ``under`` not one entry per recording, no pass
        under one wheel path only (roll is then not excited), or fewer than
        two distinct speeds among the full-width passes;
        :class:`~roadfrf.calibration.verdict.UnexplainedData` when the fitted
        car does not explain the passes and ``force`` is not set.
    """
    under = [str(u) for u in under]
    if len(under) != len(recordings):
        raise InputError(
            f"{len(under)} hump positions for {len(recordings)} recordings; one each is required.",
            parameter="under",
        )
    bad = next((u for u in under if u not in HUMP_UNDER), None)
    if bad is not None:
        raise InputError(
            f"hump under {bad!r} names no wheel path; allowed: {', '.join(HUMP_UNDER)}.",
            parameter="under",
        )
    data = hump_data(
        recordings,
        wheelbase_m=wheelbase_m,
        hump_height_m=hump_height_m,
        hump_length_m=hump_length_m,
    )
    sources = [r.source for r in recordings]
    unknown = [s for s in data.sensors if s not in FULL_CAR_SENSORS]
    if unknown:
        raise InputError(
            f"{sources[0]}: channel {unknown[0]!r} is not a full car's sensor; "
            f"allowed: {', '.join(FULL_CAR_SENSORS)}."
        )
    if not any(u != "both" for u in under):
        raise InputError(
            "every hump lay under both wheel paths, which leaves roll unexcited; a full car's "
            "calibration needs passes with '# hump-under: left' or 'right' as well."
        )
    full = {abs(float(v)) for v, u in zip(data.speeds_m_s, under, strict=True) if u == "both"}
    if len(full) < 2:
        raise InputError(
            f"the full-width passes are at {len(full)} distinct speed(s); at least two are "
            "required to separate the front and rear contacts."
        )
    f = data.freq_hz
    band = (f >= FIT_BAND_HZ[0]) & (f <= min(FIT_BAND_HZ[1], 0.4 * data.fs_hz))
    Y = data.Y[..., band]
    R = _contact_spectra(data.R, under)[..., band]
    fb = f[band]
    sensors = data.sensors
    tail = max(2, int(SETTLED_END_S * data.fs_hz))
    sigma = np.array([[np.std(r.channels[s][-tail:]) for s in sensors] for r in recordings])
    sigma = np.where(sigma > 0, sigma, np.finfo(float).tiny)

    def _model(theta):
        return fullcar_from_theta(theta, wheelbase_m, track_m).matrices()

    def _frf_of(theta):
        return output_frf(_model(theta), fb, sensors)  # (q, 4, nf)

    def _residual(theta, sqrt_w, scale=1.0):
        r = (Y - scale * np.einsum("qcf,tcf->tqf", _frf_of(theta), R)) * sqrt_w
        return np.concatenate([r.real.ravel(), r.imag.ravel()])

    best = None
    for _ in range(2):  # the noise from the settled ends, then from the residual
        sqrt_w = 1.0 / (np.sqrt(data.n_fft) * sigma)[..., None]
        starts = _starts(wheelbase_m, track_m) if best is None else [best.x]
        fits = []
        for k, x0 in enumerate(starts):
            stage(f"full car fit, start {k + 1} of {len(starts)}")
            fits.append(
                scipy.optimize.least_squares(
                    _residual, x0, args=(sqrt_w,), method="lm", max_nfev=4000
                )
            )
        best = min(fits, key=lambda r: r.cost)
        H = output_frf(_model(best.x), fb, sensors)
        resid = Y - np.einsum("qcf,tcf->tqf", H, R)
        sigma = np.sqrt(np.mean(np.abs(resid) ** 2, axis=-1) / data.n_fft)
        sigma = np.where(sigma > 0, sigma, np.finfo(float).tiny)
    noise_power = quiet_noise_power(recordings, data, hump_length_m)
    names = [Path(s).name for s in sources]
    verdict = judge_fit(Y, R, H, noise_power, np.ones(fb.size, dtype=bool), fb, names)
    scale = _scale(best, H, R, sqrt_w)
    judged = judge_height(verdict, scale, hump_height_m)
    if judged is not verdict or not verdict.accepted:  # the height the data say, refitted
        scale = _scale_refit(_residual, _frf_of, best, scale, R, sqrt_w)
        judged = judge_height(verdict, scale, hump_height_m)
    if judged is not verdict and not force:
        raise_height(judged, scale, hump_height_m)
    verdict = judged
    if not verdict.accepted and not force:
        raise UnexplainedData(f"Calibration refused: {verdict.reason}.", verdict)
    car = fullcar_from_theta(best.x, wheelbase_m, track_m)
    frf = model_frf(car.matrices(), wheelbase_m, sensors)
    per_mass = {
        name: float(getattr(car, name)) for name in car.__dataclass_fields__ if name != "track_m"
    }
    both = [t for t, u in enumerate(under) if u == "both"]
    noise = np.median(sigma[both], axis=0)
    return FRF(
        sensors=sensors,
        wheelbase_m=float(wheelbase_m),
        method="fullcar",
        band_hz=FULLCAR_BAND_HZ,
        model=frf.model,
        noise_std_m_s2=dict(zip(sensors, map(float, noise), strict=True)),
        info={
            "cost": float(best.cost),
            "speeds_m_s": [float(v) for v in data.speeds_m_s],
            "hump_under": under,
            "track_m": float(track_m),
            "hump_height_m": float(hump_height_m),
            "hump_length_m": float(hump_length_m),
            "full_car_per_unit_body_mass": per_mass,
            "sources": names,
            "hump_height_from_data": scale.as_info(hump_height_m),
            "verdict": verdict.as_info(),
        },
        contacts=FULL_CAR_CONTACTS,
    )


def _rows(a: np.ndarray) -> np.ndarray:
    """A complex array's real and imaginary parts as one real vector (the fit's rows)."""
    return np.concatenate([a.real.ravel(), a.imag.ravel()])


def _scale(fit, H, R, sqrt_w, scale: float = 1.0) -> HumpScale:
    """The data's hump scale by one Gauss-Newton step from a fit at ``scale``.

    The fit's residual ``(Y - scale H R) sqrt(w)`` and its Jacobian, with
    the derivative in a relative change of the scale, ``-scale H R sqrt(w)``
    (:func:`roadfrf.calibration.hump_height.step_scale`).
    """
    predicted = scale * np.einsum("qcf,tcf->tqf", H, R) * sqrt_w
    step = step_scale(fit.fun, fit.jac, -_rows(predicted), "fullcar")
    return HumpScale(scale * step.scale, scale * step.std, "fullcar")


def _scale_refit(residual, frf_of, fit, start: HumpScale, R, sqrt_w) -> HumpScale:
    """The full car refitted with the hump's scale ``s`` free, from ``fit`` and ``start``.

    Minimises ``1/2 |(Y - s H(theta) R) sqrt(w)|^2`` over ``theta`` and ``ln s``
    (Levenberg-Marquardt), ``R`` the passes' contacts at the height given;
    ``residual(theta, sqrt_w, s)`` is that residual, ``frf_of(theta)`` the FRF.
    """
    s0 = start.scale if 0.01 < start.scale < 100 else 1.0
    refit = scipy.optimize.least_squares(
        lambda x: residual(x[:-1], sqrt_w, np.exp(x[-1])),
        np.append(fit.x, np.log(s0)),
        method="lm",
        max_nfev=4000,
    )
    s = float(np.exp(refit.x[-1]))
    at = scipy.optimize.OptimizeResult(fun=refit.fun, jac=refit.jac[:, :-1])
    return _scale(at, frf_of(refit.x[:-1]), R, sqrt_w, s)
