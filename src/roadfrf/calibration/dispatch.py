"""FRF identification from hump tests (method.md section 5).

Four methods, chosen by name (:data:`METHODS`):

``"direct"``
    The paper's least squares per frequency (Eq. 19-20),
    ``H = Y R^H (R R^H)^-1``, vectorised over frequency.
``"shape"``
    The paper's shape-function update (Eq. 21-27): the real and imaginary
    parts of each direct FRF entry fitted by cubic Hermite elements, 80
    segments over :data:`SHAPE_BAND_HZ`, with 0/1 weights whose threshold
    starts at ``max |h|`` and halves each pass, 4 passes.
``"modal"``
    A common-pole modal model fitted to the hump data themselves (output
    error, maximum likelihood for white sensor noise), subject to the
    quasi-static limit ``sum_contacts Hur(0) = 1`` and, unless the data
    reject it, the spring-only tyre limit (:mod:`roadfrf.calibration.modal_fit`).
``"halfcar"`` (default)
    The modal fit, then the half car's own parameters fitted to the same
    data (:mod:`roadfrf.calibration.halfcar_fit`; all physical constraints at once); the
    half car is kept unless the modal model fits significantly better or
    the sensors are not the half car's. From two speeds it is within 0.1 %
    of the exact FRF (benchmarks/bench_identify.py).

All methods work on the hump tests zero-padded to one common FFT length
(each record starts at rest and ends settled, so padding adds nothing), so
tests of different durations share one frequency grid: the tests are
checked and brought to it by :func:`roadfrf.calibration.passes.hump_data`. The paper's
two methods are in :mod:`roadfrf.calibration.paper_fit`, the modal fit in
:mod:`roadfrf.calibration.modal_fit`.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from ..errors import InputError
from ..limits import check_option
from ..model.frf import FRF, TabulatedResponse
from ..records import Recording
from ..vocabulary import METHODS, Method
from .hump_height import modal_scale
from .modal_fit import MODAL_BAND_HZ, ModalFit, fit_modal
from .paper_fit import SHAPE_BAND_HZ, SHAPE_SEGMENTS, direct_frf, shape_update
from .passes import HumpData, _fit_coherence, _noise_std, hump_data, quiet_noise_power
from .progress import stage

__all__ = [
    "METHODS",
    "SHAPE_BAND_HZ",
    "SHAPE_SEGMENTS",
    "MODAL_BAND_HZ",
    "HumpData",
    "hump_data",
    "direct_frf",
    "shape_update",
    "ModalFit",
    "fit_modal",
    "calibrate",
    "fit_passes",
]


def _need_two_speeds(data: HumpData, method: str) -> None:
    """An error unless the tests hold two or more distinct speeds (R R^H is rank one otherwise)."""
    if np.unique(data.speeds_m_s).size < 2:
        raise InputError(
            f"Method {method!r} needs hump tests at two or more distinct speeds; "
            f"got {', '.join(f'{v:g}' for v in np.unique(data.speeds_m_s))} m/s.",
            parameter="recordings",
        )


def _shape_info(shape) -> dict:
    """The hump's description for the FRF file: its kind and sizes (m)."""
    from ..model.hump_shapes import CosineHump, TrapezoidHump

    if isinstance(shape, CosineHump):
        return {"hump_height_m": shape.height_m, "hump_length_m": shape.length_m}
    if isinstance(shape, TrapezoidHump):
        return {
            "hump_height_m": shape.height_m,
            "hump_length_m": shape.length_m,
            "hump_ramp_m": shape.ramp_m,
        }
    return {"hump_height_m": shape.peak_m, "hump_length_m": shape.length_m}


#: Cost margin per parameter the half car may lose against the modal model
#: and still be preferred (units of half the noise variance, as the cost).
HALFCAR_TOLERANCE = 5.0


def _prefer_halfcar(
    data: HumpData,
    fit: ModalFit,
    noise_power=None,
    ratios=None,
    delays: bool = False,
    start: dict | None = None,
):
    """The grey-box half car when the sensors allow it and the data do not reject it.

    Both models are compared on the same noise-weighted cost; the half car
    (12 parameters) is kept unless the modal model (poles, participations and
    per-sensor residues) fits better by more than ``HALFCAR_TOLERANCE`` per
    extra parameter. Returns the model kept, its method name and what to
    record of the comparison. ``ratios`` (a drive's road-free channel
    ratios, :mod:`roadfrf.calibration.drive_ratios`) join the half car's fit; the
    comparison is on the passes' cost alone. With ``delays`` the half car
    is fitted with a time shift of each pass (kept only with the half car);
    ``start``, a previous half car per unit body mass, is one more start.
    """
    from .halfcar_fit import BODY_ONLY_FIXED, HALF_CAR_SENSORS, fit_halfcar

    modal, band, sigma = fit.model, fit.in_band, fit.noise_std_m_s2
    if not set(data.sensors) <= set(HALF_CAR_SENSORS):
        return modal, "modal", {"used": False, "reason": "sensors unknown to the half-car model"}
    weights = (1.0 / (data.n_fft * sigma**2))[None, :, None]
    if noise_power is not None:  # coloured noise (a drive's road): weights bin by bin
        weights = 1.0 / np.broadcast_to(noise_power, data.Y.shape)[..., band]
    pred = np.einsum("qcf,tcf->tqf", modal.response(data.freq_hz[band]), data.R[..., band])
    modal_cost = 0.5 * float(np.sum(np.abs(data.Y[..., band] - pred) ** 2 * weights))
    fixed = BODY_ONLY_FIXED if tuple(data.sensors) == ("body",) else None
    model, info = fit_halfcar(
        data,
        band,
        sigma,
        fit.poles_hz,
        fit.damping_ratio,
        noise_power,
        fixed,
        ratios,
        delays,
        start,
    )
    n_modal = 4 * modal.poles_rad_s.size + data.Y.shape[1] * (2 * modal.poles_rad_s.size - 1)
    margin = HALFCAR_TOLERANCE * max(n_modal - 12 + len(fixed or ()), 1)
    used = info["cost"] - modal_cost < margin
    info.update({"used": bool(used), "modal_cost": modal_cost, "margin": margin})
    return (model, "halfcar", info) if used else (modal, "modal", info)


class FitReplaced(UserWarning):
    """The fit asked for was replaced by another (the half car by the modal fit)."""


def _replaced(halfcar: dict) -> dict:
    """What the FRF's info says of a half car replaced by the modal fit, and a warning."""
    reason = (
        f"the half car fitted the passes worse than the modal model by "
        f"{halfcar['cost'] - halfcar['modal_cost']:.4g} (at most {halfcar['margin']:.4g} "
        "allowed, units of half the noise variance)"
    )
    warnings.warn(
        f"calibration: the half car was replaced by the modal fit: {reason}",
        FitReplaced,
        stacklevel=4,
    )
    return {"fit": "halfcar", "by": "modal", "reason": reason}


def _halfcar_scale(data: HumpData, fit: ModalFit, halfcar: dict):
    """The data's hump scale from the half car's fit, one Gauss-Newton step in the scale."""
    from .hump_height import step_scale
    from .uncertainty import halfcar_jacobian

    _, _, r0, J, predicted = halfcar_jacobian(data, fit.in_band, fit.noise_std_m_s2, halfcar)

    def rows(a):
        a = a.reshape(-1, *a.shape[3:]) if a.ndim > 3 else a.ravel()
        return np.concatenate([a.real, a.imag])

    return step_scale(rows(r0), rows(J), -rows(predicted), "halfcar")


def _judge_height(verdict, scale, height_m: float, force: bool = False):
    """``verdict`` judged on the hump's height; raise when it refuses and ``force`` is not set."""
    from .hump_height import judge_height, raise_height

    judged = judge_height(verdict, scale, height_m)
    if judged is not verdict and not force:
        raise_height(judged, scale, height_m)
    return judged


def calibrate(
    recordings: list[Recording],
    *,
    wheelbase_m: float,
    hump_height_m: float | None = None,
    hump_length_m: float | None = None,
    method: Method = "halfcar",
    sensors: Sequence[str] | None = None,
    hump_shape=None,
    force: bool = False,
) -> FRF:
    """Identify the car's FRF from hump tests.

    The FRF ``H`` (q x 2 at each frequency) maps road displacement under the
    rear and front contact to the sensors' accelerations, ``Y = H R``
    (method.md section 3); it is found from the tests' spectra by the
    chosen method (module docstring): the direct least squares of Eq. 20,
    its shape-function update (Eq. 21-27), a common-pole modal fit, or the
    half car's own parameters.

    Parameters
    ----------
    recordings : list of Recording
        Hump tests: a constant ``speed`` column each (m/s, signed), at two
        or more distinct speeds, t = 0 (s) when the leading wheel reaches
        the hump, the same sensors (m/s^2) and sampling rate (Hz) in all.
    wheelbase_m : float
        Distance between the rear and front contacts (m), > 0.
    hump_height_m : float, optional
        Height of the cosine hump (m), > 0; unused with ``hump_shape``.
    hump_length_m : float, optional
        Length of the cosine hump along the road (m), > 0; unused with
        ``hump_shape``.
    method : {"halfcar", "modal", "shape", "direct"}
        See the module docstring. ``"halfcar"`` (default) fits the modal
        model, then the half car's own parameters, and keeps the half car
        unless the data reject it (or the sensors are not the half car's);
        the returned FRF's ``method`` says which was kept.
    sensors : sequence of str, optional
        Channels to use, in this order; all (the same in every file) by
        default.
    hump_shape : CosineHump, TrapezoidHump or MeasuredHump, optional
        The hump's shape (:mod:`roadfrf.model.hump_shapes`); the cosine of
        ``hump_height_m`` and ``hump_length_m`` when omitted.
    force : bool, default False
        Return an FRF that does not explain its data (:mod:`roadfrf.calibration.verdict`)
        instead of raising; the verdict is in its ``info.verdict``.

    Returns
    -------
    FRF
        The identified FRF (s^-2), trusted in its ``band_hz`` (Hz), with the
        per-sensor noise its fit leaves (m/s^2) and, in ``info``, the
        tests' speeds (m/s), the FFT length and rate (Hz), the hump, the
        verdict on the fit and, for the modal and half-car fits, their cost
        and modes, the hump's height the data say
        (``hump_height_from_data``, :mod:`roadfrf.calibration.hump_height`)
        and, when the half car was replaced by the modal fit, ``replaced``
        (said in a :class:`FitReplaced` warning too).

    Raises
    ------
    InputError
        When ``method`` is not one of :data:`METHODS`, a geometry value is
        not > 0, the tests are not at two or more distinct speeds, or a
        recording is unusable (see :func:`hump_data`); ``parameter`` names
        the argument at fault where one is. An
        :class:`~roadfrf.calibration.verdict.UnexplainedData` (an InputError) when the
        FRF does not explain the tests and ``force`` is not set, a
        :class:`~roadfrf.calibration.hump_height.HumpHeightContradicted`
        when the hump's height contradicts the data's.

    Examples
    --------
    >>> import roadfrf
    >>> car = roadfrf.HalfCar.paper()
    >>> humps = [roadfrf.simulate_hump(car, v, fs_hz=200.0, seed=k)
    ...          for k, v in enumerate((20.0, 11.0, 5.0))]
    >>> frf = roadfrf.calibrate(humps, wheelbase_m=car.wheelbase_m,
    ...                         hump_height_m=0.02, hump_length_m=0.5)
    >>> frf.method, frf.info.verdict["accepted"]
    ('halfcar', True)
    """
    check_option("method", method, METHODS)
    from .fullcar_fit import calibrate_full_car, is_full_car_recording

    if isinstance(recordings, list | tuple) and any(
        isinstance(r, Recording) and is_full_car_recording(r) for r in recordings
    ):  # a full car's passes: its own parameters fitted (roadfrf.calibration.fullcar_fit)
        if method != "halfcar" or sensors is not None or hump_shape is not None:
            raise InputError(
                "a full car's hump passes are fitted by the full car's own parameters; "
                "method, sensors and hump_shape do not apply.",
                parameter="method",
            )
        return calibrate_full_car(
            list(recordings),
            [r.hump_under or "both" for r in recordings],
            wheelbase_m=wheelbase_m,
            hump_height_m=hump_height_m,
            hump_length_m=hump_length_m,
            force=force,
        )
    from ..model.hump_shapes import hump_shape as _the_shape

    shape = _the_shape(hump_shape, hump_height_m=hump_height_m, hump_length_m=hump_length_m)
    data = hump_data(recordings, wheelbase_m=wheelbase_m, sensors=sensors, hump_shape=shape)
    noise = quiet_noise_power(recordings, data, shape.length_m)
    return fit_passes(
        data,
        noise,
        method=method,
        shape=shape,
        names=[r.source for r in recordings],
        force=force,
    )


def fit_passes(
    data: HumpData,
    noise_power: np.ndarray,
    *,
    method: Method,
    shape,
    names: Sequence[str],
    force: bool = False,
    info: dict | None = None,
    coloured: bool = False,
    two_speeds: bool = True,
    starts=None,
    ratios=None,
    delays: bool = False,
    car_start: dict | None = None,
    check_height: bool = True,
) -> FRF:
    """The FRF of hump passes on one grid by ``method``, judged against the noise.

    Parameters
    ----------
    data : HumpData
        The passes' spectra (:func:`hump_data` or :func:`roadfrf.calibration.passes.pass_data`).
    noise_power : ndarray, broadcastable to (k, q, nf)
        The noise each bin should hold ((m/s^2)^2, unnormalised FFT units),
        for the verdict (:mod:`roadfrf.calibration.verdict`).
    method : {"halfcar", "modal", "shape", "direct"}
        See the module docstring.
    shape : CosineHump, TrapezoidHump, MeasuredHump or None
        The hump, recorded in ``info`` (``None``: a known road, no hump).
    names : sequence of str
        A name for each pass, for the verdict's sentence.
    force : bool, default False
        Return an FRF the verdict refuses instead of raising.
    info : dict, optional
        More to record in the FRF's ``info`` (JSON-able).
    coloured : bool, default False
        Weight the half-car fit by ``1 / noise_power`` bin by bin (the
        maximum-likelihood weights of a noise that is not white, such as a
        drive's road around the hump) instead of by the white noise its
        residual leaves.
    two_speeds : bool, default True
        Require passes at two or more distinct speeds (a known road at one
        speed, fitted by a physical model, does not need them).
    starts : sequence of (freqs_hz, damping_ratios), optional
        Starting poles of the modal search (:func:`fit_modal`), such as a
        previous fit's modes when only the passes' timing has changed.
    ratios : roadfrf.calibration.drive_ratios.ChannelRatios, optional
        The road-free channel ratios of the drive the passes were cut from,
        fitted with them by the half car (:func:`roadfrf.calibration.halfcar_fit.fit_halfcar`).
    delays : bool, default False
        Fit a time shift of each pass with the half car; when the half car
        is kept, ``info.halfcar["delays_s"]`` holds them (s, positive when
        a pass's record is later than its timing said) and the verdict
        judges the passes so shifted.
    car_start : dict, optional
        A previous fit's ``half_car_per_unit_body_mass``: one more start of
        the half car's search (:func:`roadfrf.calibration.halfcar_fit.fit_halfcar`).
    check_height : bool, default True
        Judge the hump's height against the data's (with a ``shape``):
        by every method, the half car by its own step in the scale when its
        weights are white, else by the modal model's free static gain
        (:mod:`roadfrf.calibration.hump_height`).

    Returns
    -------
    FRF
        As :func:`calibrate`.

    Raises
    ------
    InputError
        When the passes are not at two distinct speeds for a method that
        needs them; :class:`~roadfrf.calibration.verdict.UnexplainedData` when the FRF
        does not explain them and ``force`` is not set.
    """
    from .verdict import MAX_RESIDUAL_RATIO, UnexplainedData, judge_body_modes, judge_fit

    check_option("method", method, METHODS)
    if two_speeds:
        _need_two_speeds(data, method)
    common = {
        "speeds_m_s": [float(v) for v in data.speeds_m_s],
        "n_fft": int(data.n_fft),
        "fs_hz": float(data.fs_hz),
        **({} if shape is None else {"hump": shape.describe(), **_shape_info(shape)}),
        **(info or {}),
    }
    f = data.freq_hz
    covariance = None  # only the half car's fit gives one
    # The hump's height is checked against the data's (roadfrf.calibration.hump_height)
    # by every fit of a hump: the half car's own step where its weights are white, the
    # modal model's free static gain otherwise (the shape and direct fits have no
    # static limit of their own: the modal model of the same passes measures it).
    height = None if shape is None or not check_height else _shape_info(shape)["hump_height_m"]
    if method in ("modal", "halfcar"):
        fit = fit_modal(data, starts=starts)
        model, band = fit.model, MODAL_BAND_HZ
        noise = dict(zip(data.sensors, map(float, fit.noise_std_m_s2), strict=True))
        common.update(
            cost=fit.cost,
            spring_only_tyres=fit.spring_only_tyres,
            poles_hz=list(fit.poles_hz),
            damping_ratio=list(fit.damping_ratio),
        )
        if method == "halfcar" and not force:
            # The modal model is the freer one: when it does not explain the
            # data, no half car will; refuse before the slower half-car search.
            early = judge_fit(
                data.Y, data.R, model.response(f), noise_power, fit.in_band, f, list(names)
            )
            if early.residual_ratio > 2 * MAX_RESIDUAL_RATIO:
                if height is not None:
                    _judge_height(early, modal_scale(data, fit), height)
                raise UnexplainedData(f"Calibration refused: {early.reason}.", early)
        if method == "halfcar":
            model, method, common["halfcar"] = _prefer_halfcar(
                data, fit, noise_power if coloured else None, ratios, delays, car_start
            )
            if method == "modal" and "cost" in common["halfcar"]:
                common["replaced"] = _replaced(common["halfcar"])
            if method == "halfcar" and "delays_s" in common["halfcar"]:
                tau = np.array(common["halfcar"]["delays_s"])[:, None, None]
                data = replace(data, R=data.R * np.exp(-2j * np.pi * f[None, None, :] * tau))
            if method == "halfcar":  # its parameters' covariance (roadfrf.calibration.uncertainty)
                from .uncertainty import halfcar_covariance

                covariance = halfcar_covariance(
                    data,
                    fit.in_band,
                    fit.noise_std_m_s2,
                    common["halfcar"],
                    noise_power if coloured else None,
                )
        H = model.response(f)
    else:
        H_direct = direct_frf(data.Y, data.R)
        H_direct[..., f == 0] = 0.0  # an acceleration FRF is zero at 0 Hz; Eq. 20 cannot tell
        if method == "direct":
            keep = f <= data.fs_hz / 2
            model = TabulatedResponse(f[keep], H_direct[..., keep])
            band = (0.0, float(f[-1]))
        else:
            model = shape_update(f, H_direct)
            band = SHAPE_BAND_HZ
        H = model.response(f)
        inband = (f > 0) & (f <= band[1])
        noise = dict(zip(data.sensors, map(float, _noise_std(data, H, inband)), strict=True))
    judged = (f > max(band[0], 0.0)) & (f <= min(band[1], MODAL_BAND_HZ[1], data.fs_hz / 2))
    verdict = judge_fit(data.Y, data.R, H, noise_power, judged, f, list(names))
    if method == "halfcar" and tuple(data.sensors) == ("body",) and covariance is not None:
        verdict = judge_body_modes(verdict, covariance)
    if height is not None:
        stage("the hump's height from the data")
        if method == "halfcar" and not coloured:
            scale = _halfcar_scale(data, fit, common["halfcar"])
        else:
            scale = modal_scale(data, fit if method in ("halfcar", "modal") else fit_modal(data))
        common["hump_height_from_data"] = scale.as_info(height)
        verdict = _judge_height(verdict, scale, height, force)
    common["verdict"] = verdict.as_info()
    if not verdict.accepted and not force:
        raise UnexplainedData(f"Calibration refused: {verdict.reason}.", verdict)
    return FRF(
        sensors=data.sensors,
        wheelbase_m=float(data.wheelbase_m),
        method=method,
        band_hz=band,
        model=model,
        quality_freq_hz=f,
        quality=_fit_coherence(data, H),
        noise_std_m_s2=noise,
        info=common,
        covariance=covariance,
    )
