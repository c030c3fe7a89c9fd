"""The half car identified from ordinary drives: no hump, no profile.

**The cost.** The ``q >= 2`` channels of a drive (a phone's ``body`` and
``pitch_rate``, or ``body`` and the axles) see one road, the front wheel's
met by the rear wheel ``L / v`` later; the car's own filters applied
crosswise to two channels cancel it, and what is left over moving
stretches of the drive, whitened by the channels' noise, is the residual
``r(theta)`` (:mod:`roadfrf.calibration.drive_residual`, the
cross-relation of Xu, Liu and Tong, IEEE Trans. Signal Process. 43, 1995;
Xue, Nagayama and Zhao, Mech. Syst. Signal Process. 2020, for a car), ``q
- 1`` standard complex normal numbers per bin of the band for the right
car: ``Q(theta) = |r|^2`` is what the road under the rear wheel does not
explain of the road under the front one, moved on by the wheelbase.

**What drives identify.** ``Q`` sees only the direction of ``h`` in each bin
and at each speed: the ratios between the channels. The scale comes from
the physics: the half car follows the road quasi-statically, ``Hur(0) =
K^-1 Kt`` (bounce ``(e2 r1 + e1 r2) / L``), so a car with the right ratios
has the right gain. As with hump tests the FRF depends only on ratios of
stiffness, damping and mass (:mod:`roadfrf.calibration.halfcar_fit`): the
drives identify ``k1/m1, k2/m1, c1/m1, c2/m1`` (the body's bounce and pitch
modes), ``J/m1``, ``e1/L``, the phone's place ``x`` ahead of the centre of
mass (the body channel is ``u1'' - x u2''``) and, weakly, the axles'
``m3/m1, m4/m1, k3/m1, k4/m1`` (wheel hop, a few percent of the body's
response); the tyres' damping is held at none. What they leave open comes
from the prior of the car's class (:mod:`roadfrf.calibration.car_classes`):
the estimate is the maximum a posteriori

.. math::

    \\hat\\theta = \\arg\\min \\tfrac12 Q(\\theta) + \\tfrac12 (\\theta - \\theta_0)^T
    P^{-1} (\\theta - \\theta_0),

by Levenberg-Marquardt, alternated with the channels' noise ``sigma_c``
(:func:`roadfrf.calibration.drive_residual.channel_noise`), then scaled
by one factor so that each of the residual's numbers averages 1. The
parameters' covariance is the Laplace posterior ``(J^T J + P^-1)^-1``, ``J`` the
whitened residual's Jacobian; a parameter whose posterior standard
deviation is under :data:`FIXED_BY_DRIVES` of its prior's was fixed by the
drives, the others by the prior.

**Refusals**, each one sentence: less than :data:`MIN_SECONDS` of usable
driving (too short), stretches all at one speed (within
:data:`MIN_SPEED_SPREAD` of each other: one speed cannot tell the front
wheel's road from the rear's, every bin's ``e^{j w L / v}`` being the same
function), or an FRF still uncertain by more than :data:`MAX_FRF_STD`
over the band (too smooth a road for the noise).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.optimize

from ..errors import InputError
from ..model.frf import FRF, ModelResponse
from ..records import Recording
from .car_classes import class_prior
from .drive_residual import (
    EDGE_S,
    MAX_DELAY_RATE,
    MIN_STRETCH_S,
    channel_noise,
    cross_relations,
    drive_stretches,
    interior_freq_hz,
    stretch_residual,
)
from .halfcar_fit import THETA_INDEX, halfcar_from_theta
from .uncertainty import ParameterCovariance, phone_car

__all__ = ["BAND_HZ", "calibrate_from_drives"]

#: Band of the cost (Hz); its top is lowered to 0.4 fs for a slow rate.
BAND_HZ = (0.5, 20.0)
#: Least driving a calibration needs, in the stretches' interiors (s).
MIN_SECONDS = 60.0
#: Smallest ratio of the fastest window's speed to the slowest's.
MIN_SPEED_SPREAD = 1.2
#: Largest relative standard deviation of the FRF (body channel, rear
#: contact's track at the median speed, RMS over the band) that is accepted.
MAX_FRF_STD = 0.05
#: Posterior over prior standard deviation below which a parameter counts as
#: fixed by the drives.
FIXED_BY_DRIVES = 0.5
#: Prior standard deviation of the phone's place ahead of the centre of mass (m).
PLACE_PRIOR_STD_M = 1.0
#: Rounds of the alternation between the car and the channels' noise.
NOISE_ROUNDS = 3
#: Parameters held at the prior's centre: the tyres' damping.
HELD = ("rear_tyre_damping_n_s_m", "front_tyre_damping_n_s_m")
#: Names of the 13 parameters, for what stderr says.
PARAMETER_NAMES = (*THETA_INDEX, "rear_distance_m", "sensor_ahead_m")


def _car(theta: np.ndarray, wheelbase_m: float):
    """The phone car of the 13 parameters (halfcar's 12 and the phone's place)."""
    return phone_car(halfcar_from_theta(theta[:12], wheelbase_m), float(theta[12]))


def calibrate_from_drives(
    recordings: Sequence[Recording],
    *,
    wheelbase_m: float,
    car_class: str = "sedan",
    sensors: Sequence[str] | None = None,
    update: FRF | None = None,
) -> tuple[FRF, dict]:
    """The half car of ordinary drives (module docstring).

    With ``update``, an FRF this function made before, its parameters and
    their covariance are the prior instead of the class's: in the Laplace
    approximation the posterior of the drives it came from, so that the new
    drives pool with them, ``p(theta | old, new) ~ p(new | theta)
    N(theta; theta_old, C_old)``; the summary's ``updates`` lists every
    calibration the car went through, each with its verdict.

    Parameters
    ----------
    recordings : sequence of Recording
        Drives with a speed column; with ``body`` and ``pitch_rate`` (a
        phone) or ``body`` and the axles.
    wheelbase_m : float
        Distance between the axles (m).
    car_class : str
        Key of :data:`roadfrf.calibration.car_classes.CAR_CLASSES`, the prior.
    sensors : sequence of str, optional
        The channels; ``body`` and whichever of ``pitch_rate``,
        ``rear_axle``, ``front_axle`` every drive has when omitted (those
        of ``update`` when given).
    update : FRF, optional
        A previous calibration from drives of this car (method ``"drives"``,
        the same wheelbase), refined by the new drives; its class is kept.

    Returns
    -------
    frf : FRF
        Method ``"drives"``, the identified phone car's exact FRF with its
        ``"phone"`` covariance.
    summary : dict
        ``fixed_by_drives`` and ``from_prior`` (parameter names),
        ``frf_std`` (the FRF's relative standard deviation), ``windows``,
        ``speeds_m_s`` (range), ``noise`` per sensor.

    Raises
    ------
    InputError
        When the drives cannot identify the car (module docstring).
    """
    recs = list(recordings)
    if not recs:
        raise InputError("no drive was given; --from-drives needs at least one.")
    L = float(wheelbase_m)
    previous = None if update is None else _previous(update, L)
    if previous is not None:
        car_class = previous["car_class"]
        if sensors is None:
            sensors = tuple(previous["sensors"])
    if sensors is None:
        extra = ("pitch_rate", "rear_axle", "front_axle")
        sensors = ("body",) + tuple(s for s in extra if all(s in r.channels for r in recs))
    names = tuple(sensors)
    if len(names) < 2:
        raise InputError(
            f"{recs[0].source}: the drives carry {', '.join(names)} alone; calibration from "
            "drives needs two channels that see the road differently (body and pitch_rate "
            "from a phone's gyroscope, or body and the axles)."
        )
    # the reference of the cross-relations: an axle when there is one (its FRF has no
    # notch where the two contacts cancel, as the body's has; there the noise of the
    # relations against the body would be nearly singular)
    axles = [s for s in ("rear_axle", "front_axle") if s in names]
    if len(names) > 2 and axles:
        names = (axles[0], *(s for s in names if s != axles[0]))
    stretches = drive_stretches(recs, names, L)
    seconds = float(sum((st.interior.stop - st.interior.start) / st.fs_hz for st in stretches))
    if seconds < MIN_SECONDS:
        raise InputError(
            f"{recs[0].source}: the drives hold {seconds:.0f} s of usable driving (moving "
            f"stretches of at least {MIN_STRETCH_S:g} s whose front-rear delay changes by less "
            f"than {100 * MAX_DELAY_RATE:g} % a second, {EDGE_S:g} s at each end left out); at "
            f"least {MIN_SECONDS:g} s are needed: too short to identify the car."
        )
    v = np.array([st.speed_m_s for st in stretches])
    if v.max() < MIN_SPEED_SPREAD * v.min():
        raise InputError(
            f"{recs[0].source}: the drives were driven at one speed ({v.min():.1f}-"
            f"{v.max():.1f} m/s); speeds at least {MIN_SPEED_SPREAD:g} times apart are needed "
            "to tell the front wheel's road from the rear's."
        )
    band = (BAND_HZ[0], min(BAND_HZ[1], 0.4 * min(st.fs_hz for st in stretches)))
    if update is None:
        mean12, cov12 = class_prior(car_class, L)
        theta0 = np.concatenate([mean12, [0.0]])
        prior = np.zeros((13, 13))
        prior[:12, :12] = cov12
        prior[12, 12] = PLACE_PRIOR_STD_M**2
    else:  # the previous drives' posterior (held parameters at its values)
        theta0 = np.asarray(update.covariance.theta, dtype=float).copy()
        prior = np.asarray(update.covariance.covariance, dtype=float)
    held = [THETA_INDEX[h] for h in HELD]
    free = [i for i in range(13) if i not in held]
    chol = np.linalg.cholesky(prior[np.ix_(free, free)])

    def _full(x):
        """The 13 parameters with ``x`` in the free ones."""
        theta = theta0.copy()
        theta[free] = x
        return theta

    def _responses(x):
        """The FRF of the free parameters ``x`` on every stretch's two grids."""
        model = ModelResponse(_car(_full(x), L).matrices(), names)
        return [(model.response(st.freq_hz), model.response(interior_freq_hz(st)))
                for st in stretches]  # fmt: skip

    def _relations(x):
        """Every stretch's cross-relations, for the noise."""
        return [cross_relations(H, Hi, st, band)
                for (H, Hi), st in zip(_responses(x), stretches, strict=True)]  # fmt: skip

    def _data_residual(x, sigma):
        """Every stretch's whitened cross-relations, one complex vector."""
        return np.concatenate(
            [
                stretch_residual(H, Hi, st, sigma, band).ravel()
                for (H, Hi), st in zip(_responses(x), stretches, strict=True)
            ]
        )

    def _residuals(x, sigma):
        """The data's residual (real, imaginary) and the prior's."""
        r = _data_residual(x, sigma)
        p = np.linalg.solve(chol, x - theta0[free])
        return np.concatenate([r.real, r.imag, p])

    x = theta0[free].copy()
    sigma = np.sqrt(np.mean(np.abs(np.hstack([st.Y for st in stretches])) ** 2, axis=1))
    sigma = channel_noise(_relations(x), sigma)
    for _ in range(NOISE_ROUNDS):
        x = scipy.optimize.least_squares(_residuals, x, args=(sigma,), method="lm").x
        sigma = channel_noise(_relations(x), sigma)
    r = _data_residual(x, sigma)
    sigma = sigma * np.sqrt(np.sum(np.abs(r) ** 2) / r.size)  # each number's mean 1
    fit = scipy.optimize.least_squares(_residuals, x, args=(sigma,), method="lm")
    x = fit.x
    J = fit.jac
    post_free = np.linalg.inv(J.T @ J)
    theta = _full(x)
    post = np.zeros((13, 13))
    post[np.ix_(free, free)] = 0.5 * (post_free + post_free.T)
    ratio = np.sqrt(np.diag(post)[free] / np.diag(prior)[free])
    fixed = [PARAMETER_NAMES[i] for i, r in zip(free, ratio, strict=True) if r < FIXED_BY_DRIVES]
    from_prior = [PARAMETER_NAMES[i] for i in range(13) if PARAMETER_NAMES[i] not in fixed]
    cov = ParameterCovariance("phone", theta, post)
    car = _car(theta, L)
    frf_sensors = tuple(sorted(names, key=lambda c: c != "body"))  # body first
    frf = FRF(
        sensors=frf_sensors,
        wheelbase_m=L,
        method="drives",
        band_hz=band,
        model=ModelResponse(car.matrices(), frf_sensors),
        covariance=cov,
    )
    std = _frf_std(frf, float(np.median([st.speed_m_s for st in stretches])))
    summary = {
        "car_class": car_class,
        "sensors": list(frf_sensors),
        "stretches": len(stretches),
        "seconds": seconds,
        "speeds_m_s": [float(v.min()), float(v.max())],
        "noise": {c: float(sigma[names.index(c)]) for c in frf_sensors},
        "fixed_by_drives": fixed,
        "from_prior": from_prior,
        "frf_std": std,
        "sensor_ahead_m": float(car.sensor_ahead_m),
    }
    # every calibration the car went through, each with its verdict
    this = {
        "seconds": seconds,
        "stretches": len(stretches),
        "speeds_m_s": summary["speeds_m_s"],
        "frf_std": std,
        "accepted": bool(std <= MAX_FRF_STD),
        "sources": [r.source for r in recs],
    }
    summary["updates"] = [*(previous or {}).get("updates", []), this]
    summary["seconds_pooled"] = float(sum(u["seconds"] for u in summary["updates"]))
    frf = FRF(
        sensors=frf.sensors,
        wheelbase_m=frf.wheelbase_m,
        method=frf.method,
        band_hz=frf.band_hz,
        model=frf.model,
        noise_std_m_s2=summary["noise"],
        info={"from_drives": summary},
        covariance=cov,
    )
    if not std <= MAX_FRF_STD:
        raise InputError(
            f"{recs[0].source}: the drives leave the car's FRF uncertain by {100 * std:.1f} % "
            f"(at most {100 * MAX_FRF_STD:g} % is accepted): too smooth a road for the noise, "
            "or too little driving."
        )
    return frf, summary


def _previous(frf: FRF, wheelbase_m: float) -> dict:
    """The summary of a calibration from drives to update, checked against this one."""
    summary = frf.info.from_drives
    if frf.method != "drives" or summary is None or frf.covariance is None:
        raise InputError(
            f"the FRF to update was made by {frf.method!r}; only a calibration from drives "
            "(--from-drives) carries the parameters and covariance an update pools with."
        )
    if abs(frf.wheelbase_m - wheelbase_m) > 1e-9 * wheelbase_m:
        raise InputError(
            f"the FRF to update has a wheelbase of {frf.wheelbase_m:g} m, not the "
            f"{wheelbase_m:g} m given: it is another car's.",
            parameter="wheelbase_m",
        )
    summary = dict(summary)
    if "updates" not in summary:  # a first calibration: its own record
        first = {k: summary[k] for k in ("seconds", "stretches", "speeds_m_s", "frf_std")}
        summary["updates"] = [{**first, "accepted": True}]
    return summary


def _frf_std(frf: FRF, speed_m_s: float) -> float:
    """Relative standard deviation of the body channel's track FRF, RMS over the band.

    ``sqrt(sum_k |dH_k|^2) / |H|`` per bin, ``dH_k`` the change along the
    covariance's principal directions, at ``speed_m_s``.
    """
    f = np.geomspace(max(frf.band_hz[0], 0.5), frf.band_hz[1], 40)
    dH = frf.covariance.sensitivity(f, ("body",), frf.wheelbase_m)  # (m, 1, 2, nf)
    shift = np.exp(1j * 2 * np.pi * f * frf.wheelbase_m / speed_m_s)
    d1 = dH[:, 0, 0, :] + dH[:, 0, 1, :] * shift
    h1 = frf.track_response(f, speed_m_s, ("body",))[0]
    rel = np.sqrt(np.sum(np.abs(d1) ** 2, axis=0)) / np.abs(h1)
    return float(np.sqrt(np.mean(rel**2)))
