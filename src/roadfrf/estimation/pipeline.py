"""The road estimate as users call it: check once at the boundary, then dispatch.

:func:`estimate` takes a :class:`~roadfrf.records.Recording`,
:func:`estimate_profile` the same data as arrays. Both resolve every option
once (:func:`roadfrf.estimation.options.resolve_options`) and hand the
resolved value to the estimator that fits the drive:

- constant speed, offline: one inversion of the whole record by the kernel
  (:func:`roadfrf.estimation.blocks.invert_block`);
- varying speed, offline, Wiener and one track: the road in distance as
  one inverse problem (:func:`roadfrf.estimation.spatial.invert_spatial`), its
  posterior drawn by perturbation; else windows at their own speeds
  (:func:`roadfrf.estimation.windows.varying_speed`);
- online, ``online_method="stream"``: the streaming finite-lag Wiener
  filter (:func:`roadfrf.estimation.online.stream_batch`);
- online, ``online_method="paper"``: the paper's Eq. 28
  (:func:`roadfrf.estimation.windows.paper_windows`).

Every path returns a :class:`~roadfrf.records.Profile` whose
:class:`~roadfrf.records.Diagnostics` say how it was obtained. Messages
name the Python parameter (``speed_m_s``, ``sensors``); the command line
translates them into its flags.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..calibration.verdict import check_refused
from ..errors import InputError
from ..limits import dead_channel
from ..model.frf import FRF
from ..progress import stage
from ..records import Diagnostics, Profile, Recording, travel_m
from .blocks import invert_block
from .consistency import check_drive, check_form, frf_fit, with_checks
from .ends import TAPERED_WARNING, detrend, edge_taper
from .kernel import EVALUATION_BAND_M, Form, ParameterChoice, Regularization
from .online import stream_batch
from .options import ONLINE_METHODS, EstimateOptions, OnlineMethod, resolve_options
from .posterior import joined_posterior, posterior_from_inversion
from .posterior_spatial import SpatialPosterior
from .rates import check_rate, with_narrowing
from .sensor_band import sensor_band
from .sensor_noise import equalised_noise
from .spatial import invert_spatial
from .speed_check import SpeedCheck
from .stretches import MIN_SPEED_M_S, join_profiles, moving_stretches, sub_recording
from .tracks import is_full_car
from .wheel_paths import estimate_wheel_paths
from .windows import PAPER_STEP_S, SPEED_VARIATION, paper_windows, varying_speed

__all__ = ["ONLINE_METHODS", "SPEED_VARIATION", "estimate", "estimate_profile"]

#: Samples this close to a bridged interval are not taken as measured (s): the
#: resampling filter spreads the interpolated stretch over its length.
BRIDGE_MARGIN_S = 0.1


def estimate_profile(
    accel: np.ndarray,
    time_s: np.ndarray,
    speed_m_s,
    frf: FRF,
    sensors,
    *,
    online: bool = False,
    online_method: OnlineMethod = "stream",
    regularization: Regularization | None = None,
    parameter_choice: ParameterChoice | None = None,
    form: Form = "track",
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
    measured: np.ndarray | None = None,
    options: EstimateOptions | None = None,
    **settings,
) -> Profile:
    """Road profile under the rear wheel from accelerations given as arrays.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2), one row per sensor.
    time_s : ndarray, shape (n,)
        Uniform sample times (s).
    speed_m_s : float or ndarray, shape (n,)
        Signed speed per sample (m/s), finite, non-zero, of one sign.
    frf : FRF
        Calibrated FRF.
    sensors : sequence of str
        Names of the rows of ``accel``, all in ``frf``.
    online : bool
        Compute causally (the stream or Eq. 28), delay compensated.
    online_method : {"stream", "paper"}
        The online estimator.
    regularization : {"wiener", "tikhonov", "tsvd"}, optional
        Default ``"wiener"`` (``"tikhonov"`` for the two-track form).
    parameter_choice : {"gcv", "discrepancy"}, optional
        For ``"tikhonov"`` and ``"tsvd"``; default ``"gcv"``.
    form : {"track", "two-track"}
        Eq. 16 with the time-shift constraint, or Eq. 11.
    band_m : (float, float) or None
        Road's band of waves the estimate covers (m); by default
        :data:`roadfrf.estimation.kernel.EVALUATION_BAND_M`, narrowed at its short
        end to what the sampling rate resolves (the diagnostics say so).
    measured : ndarray of bool, shape (n,), optional
        Which samples are measurements (``Recording.measured``); the
        varying-speed inversion leaves the others out, the other forms use
        them as they are and say so.
    options : EstimateOptions, optional
        The options already resolved (:func:`~roadfrf.estimation.options.resolve_options`),
        in place of ``online`` .. ``form`` and ``settings``, which are then left out.
    **settings
        Settings of the online estimator: those of
        :class:`roadfrf.estimation.online.StreamingEstimator` for the stream,
        ``step_s`` for Eq. 28.

    Returns
    -------
    Profile
        ``elevation_m[k]`` is the road at ``time_s[k]``; ``distance_m`` the
        integral of the speed.
    """
    given = (regularization, parameter_choice, form, online, online_method, settings)
    options = resolve_options(*given, tracks=2 if is_full_car(frf) else 1, resolved=options)
    regularization, parameter_choice = options.regularization, options.parameter_choice
    form, online, online_method = options.form, options.online, options.online_method
    settings = dict(options.settings)
    y = np.atleast_2d(np.asarray(accel, dtype=float))
    t = np.asarray(time_s, dtype=float)
    names = tuple(sensors)
    frf.sensor_index(names)
    q, n = y.shape
    if q != len(names) or t.shape != (n,):
        raise InputError(
            f"accel has shape {y.shape} and time_s {t.shape}; ({len(names)}, n) and (n,) are "
            "required.",
            parameter="accel",
        )
    v = np.broadcast_to(np.asarray(speed_m_s, dtype=float), (n,))
    v_min, v_max = float(np.min(v)), float(np.max(v))  # every figure of the speed below
    if not (np.isfinite(v_min) and np.isfinite(v_max) and (v_min > 0 or v_max < 0)):
        raise InputError(
            "speed_m_s must be finite, non-zero and of one sign (m/s).", parameter="speed_m_s"
        )
    if measured is not None and np.shape(measured) != (n,):
        raise InputError(
            f"measured has shape {np.shape(measured)}; one flag per sample, ({n},), is required.",
            parameter="measured",
        )
    fs = float((n - 1) / (t[-1] - t[0]))
    frf_band_hz = frf.band_hz
    warnings = []
    top_v = max(-v_min, v_max)
    sensor = sensor_band(y, fs, names, frf, v) if np.all(np.isfinite(y)) else None
    wanted = band_m
    if band_m is not None:
        check_rate(fs, top_v, band_m)  # the one rate rule (estimation.rates)
        if sensor is not None:  # the sensor as it is (estimation.sensor_band)
            band_m = sensor.narrowed(band_m, top_v)
    calibrated = frf
    if sensor is not None:
        frf = sensor.within(frf)  # no bin above where the channels carry road
        said = sensor.warning(top_v, wanted)
        if said:
            warnings.append(said)
    floor = None if sensor is None else sensor.noise_floor_m_s2
    common = dict(
        sensors=names,
        frf_method=frf.method,
        frf_band_hz=frf_band_hz,
        regularization=regularization,
        parameter_choice=parameter_choice,
        form=form,
        band_m=band_m,
    )
    mean_v = float(np.mean(v))
    varying = v_max - v_min > SPEED_VARIATION * abs(mean_v)
    spatial_path = (
        not online
        and not is_full_car(frf)
        and varying
        and regularization == "wiener"
        and form == "track"
    )  # it models the ends (roadfrf.estimation.spatial) and tapers nothing
    block_path = not online and not varying  # says if it tapered
    noise = sensor and equalised_noise(  # a channel its filter cut: with the filter undone
        sensor, y, fs, v, calibrated, names, band_m=band_m, varying=varying, measured=measured
    )
    if not (online or spatial_path or block_path) and np.any(edge_taper(detrend(y), fs) < 1):
        warnings.append(TAPERED_WARNING)
    posterior = None  # only the Wiener estimates have one (not windows, Tikhonov, online)
    if is_full_car(frf):  # two wheel paths, jointly (roadfrf.estimation.wheel_paths)
        # Their joint posterior at constant speed (posterior_paths); None in windows.
        paths, diag, posterior = estimate_wheel_paths(
            y,
            fs,
            v,
            frf,
            names,
            band_m=band_m,
            warnings=warnings,
        )
        if band_m is not None:
            diag = with_narrowing(diag, band_m, diag.band_m, fs, max(-v_min, v_max))
        return Profile.two_track(
            t, travel_m(t, v), paths[0], paths[1], diagnostics=diag, posterior=posterior
        )
    if online and online_method == "stream":
        elevation, info = stream_batch(y, fs, v, frf, names, band_m=band_m, **settings)
        noise = info.pop("noise_std_m_s2")
        diag = Diagnostics(
            method="stream",
            noise_std_m_s2=noise,
            speeds_m_s=[d["speed_m_s"] for d in info["designs"]],
            delay_s=info["delay_s"],
            max_delay_s=info["delay_s"],
            flushed_s=info["delay_s"],
            windows=info["filters_designed"],
            settings=info,
            warnings=warnings,
            **common,
        )
    elif online:
        step_s = settings.get("step_s", PAPER_STEP_S)
        win = paper_windows(
            y,
            fs,
            v,
            frf,
            names,
            step_s=step_s,
            regularization=regularization,
            parameter_choice=parameter_choice or "gcv",
            band_m=band_m,
        )
        T = int(round(step_s * fs))
        extra = n - ((n - 4 * T) // T * T + 4 * T)
        diag = Diagnostics(
            method="paper",
            noise_std_m_s2=dict(zip(names, win.noise_std_m_s2, strict=True)),
            speeds_m_s=win.speeds_m_s,
            delay_s=2 * T / fs,
            max_delay_s=3 * T / fs,
            flushed_s=(2 * T + extra) / fs,  # the last window's provisional part, kept
            windows=len(win.speeds_m_s),
            settings={"step_s": T / fs, "window_s": win.window_s},
            warnings=warnings,
            **common,
        )
        elevation = win.elevation_m
        resolved = win.band_m
    elif spatial_path:
        spatial = invert_spatial(
            y, fs, v, frf, names, band_m=band_m, measured=measured, noise_floor_m_s2=floor,
            noise_std_m_s2=noise, start_s=t[0])  # fmt: skip
        measured = None  # used
        elevation = spatial.elevation_m
        resolved = spatial.band_m
        posterior = SpatialPosterior(elevation, spatial.solver, resolved)  # by perturbation
        diag = Diagnostics(
            method="spatial",
            noise_std_m_s2=dict(zip(names, spatial.noise_std_m_s2, strict=True)),
            speeds_m_s=[v_min, v_max],
            settings={
                "grid_step_m": spatial.grid_step_m,
                "iterations": spatial.iterations,
                "road_psd_m3": spatial.prior.psd_m3,
                "road_psd_exponent": spatial.prior.exponent,
                "noise_changes_s": spatial.noise_changes_s,  # the noise is each sample's
                "noise_range_m_s2": dict(
                    zip(names, spatial.noise_range_m_s2.tolist(), strict=True)
                ),
            },
            warnings=warnings,
            **common,
        )
    elif varying:
        win = varying_speed(
            y,
            fs,
            v,
            frf,
            names,
            regularization=regularization,
            parameter_choice=parameter_choice or "gcv",
            form=form,
            band_m=band_m,
        )
        elevation = win.elevation_m
        resolved = win.band_m
        diag = Diagnostics(
            method="windows",
            noise_std_m_s2=dict(zip(names, win.noise_std_m_s2, strict=True)),
            speeds_m_s=win.speeds_m_s,
            windows=len(win.speeds_m_s),
            settings={"window_s": win.window_s, "context_s": win.context_s},
            warnings=warnings,
            **common,
        )
    else:
        elevation, inv = invert_block(
            y,
            fs,
            mean_v,
            frf,
            names,
            regularization=regularization,
            parameter_choice=parameter_choice or "gcv",
            form=form,
            band_m=band_m,
            long_waves=True,  # a whole record: cut from a drive, its longest waves estimated
            noise_floor_m_s2=floor,
            noise_std_m_s2=noise,
        )
        if any(inv.tapered_ends):
            warnings.append(TAPERED_WARNING)
        diag = Diagnostics(
            method="offline",
            noise_std_m_s2=dict(zip(names, inv.noise_std_m_s2, strict=True)),
            parameter=inv.parameter,
            speeds_m_s=[mean_v],
            warnings=warnings,
            **common,
        )
        resolved = inv.band_m
        if form == "track":  # the Wiener estimate's posterior (roadfrf.estimation.posterior)
            posterior = posterior_from_inversion(elevation, inv, frf, names, mean_v, fs, n)
    if not (online and online_method == "stream") and band_m is not None:
        diag = with_narrowing(diag, band_m, resolved, fs, max(-v_min, v_max))
    if measured is not None and not np.all(measured):
        bridged_s = float(np.sum(~np.asarray(measured, dtype=bool))) / fs
        diag = dataclasses.replace(
            diag,
            warnings=(
                *diag.warnings,
                f"{bridged_s:.3g} s of samples bridged across dropped ones were used as "
                f"measured: the {diag.method} inversion needs every sample.",
            ),
        )
    return Profile(t, travel_m(t, v), elevation, diagnostics=diag, posterior=posterior)


def _by_stretches(recording: Recording, frf: FRF, names, **options) -> Profile:
    """A drive with stops: each moving stretch estimated, all on one distance axis.

    The stretches are where the speed stays above
    :data:`roadfrf.estimation.stretches.MIN_SPEED_M_S` in one direction for long enough
    for the band (:func:`roadfrf.estimation.stretches.moving_stretches`); the profile
    has no elevation (NaN) where the car stood or crawled.
    """
    v = recording.speed_m_s
    stretches = moving_stretches(recording.time_s, v)
    if not stretches:
        raise InputError(
            f"{recording.source}: column 'speed' is zero or under {MIN_SPEED_M_S:g} m/s, or "
            "moves too briefly, all along; a moving stretch long enough for the band is required."
        )
    profiles = []
    for k, piece in enumerate(stretches):  # loop over stretches of the drive
        stage(f"moving stretch {k + 1} of {len(stretches)}")
        profiles.append(
            estimate(sub_recording(recording, piece), frf, sensors=names, force=True, **options)
        )
    joined = join_profiles(recording, stretches, profiles, speed_m_s=v)
    posterior = joined_posterior(v.size, stretches, profiles)  # None unless every stretch has one
    return dataclasses.replace(joined, posterior=posterior)


def estimate(
    recording: Recording,
    frf: FRF,
    *,
    speed_m_s: float | None = None,
    sensors=None,
    online: bool = False,
    online_method: OnlineMethod = "stream",
    regularization: Regularization | None = None,
    parameter_choice: ParameterChoice | None = None,
    form: Form = "track",
    speed_check: SpeedCheck | None = "refuse",
    force: bool = False,
    options: EstimateOptions | None = None,
    strict: bool = False,
) -> Profile:
    """Road profile under the rear wheel from a drive's accelerations.

    Parameters
    ----------
    recording : Recording
        The drive: accelerations and, unless ``speed_m_s`` is given, speed.
    frf : FRF
        From :func:`roadfrf.calibrate`.
    speed_m_s : float, optional
        Signed speed (m/s); overrides the recording's ``speed`` column. A
        drive with neither is an error.
    sensors : sequence of str, optional
        Which channels to use; by default every FRF sensor the recording has.
    online : bool
        Use an online estimator, output computed causally (its delay
        compensated in the profile returned).
    online_method : {"stream", "paper"}
        The streaming finite-lag Wiener filter, or the paper's Eq. 28.
    regularization : {"wiener", "tikhonov", "tsvd"}, optional
        Default ``"wiener"`` (``"tikhonov"`` for the two-track form).
    parameter_choice : {"gcv", "discrepancy"}, optional
        For ``"tikhonov"`` and ``"tsvd"``: generalised cross validation
        (default) or the discrepancy principle.
    form : {"track", "two-track"}
        Eq. 16 with the time-shift constraint, or Eq. 11.
    speed_check : {"refuse", "correct", "off"} or None
        What a speed that the front-rear axle delay contradicts does
        (:mod:`roadfrf.estimation.speed_check`): refused (default),
        corrected to the data's with a warning, or not checked; ``None``
        skips every check of the drive against the FRF
        (:mod:`roadfrf.estimation.consistency`).
    force : bool, default False
        Use an FRF its calibration's verdict refused, with a warning
        (:func:`roadfrf.calibration.verdict.check_refused`); such an FRF is
        refused otherwise.
    options : EstimateOptions, optional
        The options already resolved (:func:`~roadfrf.estimation.options.resolve_options`),
        in place of ``online`` .. ``form``, which are then left out; every
        stretch and estimator of the drive takes this one value.
    strict : bool, default False
        Refuse a drive the FRF does not fit
        (:func:`roadfrf.estimation.consistency.frf_fit`) instead of warning.

    Returns
    -------
    Profile
        ``time``, ``distance`` (integral of the speed) and ``elevation`` of
        the rear track, with ``diagnostics``. A drive with stops (a speed
        under :data:`roadfrf.estimation.stretches.MIN_SPEED_M_S`, or a change of
        direction) is estimated stretch by moving stretch, on one distance
        axis, with no elevation (NaN) where the car did not move. With
        positions in the recording (``lat``, ``lon``), the profile has them
        at its samples.

    Examples
    --------
    >>> import roadfrf
    >>> from roadfrf.model.roads import iso8608_road
    >>> from roadfrf.simulation import simulate_drive
    >>> car = roadfrf.HalfCar.paper()
    >>> frf = roadfrf.model_frf(car.matrices(), car.wheelbase_m)
    >>> road = iso8608_road("A", road_length_m=420.0, seed=1)
    >>> drive, truth = simulate_drive(car, road, road_length_m=400.0, speed_m_s=10.0, seed=2)
    >>> profile = roadfrf.estimate(drive, frf)
    >>> profile.elevation_m.shape == drive.time_s.shape
    True
    """
    tracks = 2 if isinstance(frf, FRF) and is_full_car(frf) else 1
    given = (regularization, parameter_choice, form, online, online_method)
    options = resolve_options(*given, tracks=tracks, resolved=options)  # once, for the drive
    if not isinstance(recording, Recording):
        raise InputError(
            f"recording is a {type(recording).__name__}; a roadfrf.Recording is required "
            "(roadfrf.read_recording reads one; estimate one recording per call).",
            parameter="recording",
        )
    if not isinstance(frf, FRF):
        raise InputError(
            f"frf is a {type(frf).__name__}; a roadfrf.FRF is required "
            "(roadfrf.load_frf reads a .frf file).",
            parameter="frf",
        )
    check_refused(frf, force)
    if isinstance(sensors, str):
        raise InputError(
            f"sensors={sensors!r} is one string; a sequence of sensor names such as "
            f"({sensors!r},) is required.",
            parameter="sensors",
        )
    if speed_m_s is not None and not isinstance(speed_m_s, int | float | np.number):
        raise InputError(
            f"speed_m_s={speed_m_s!r} is a {type(speed_m_s).__name__}; a number (m/s) is required.",
            parameter="speed_m_s",
        )
    src = recording.source
    if sensors is None:
        names = tuple(s for s in frf.sensors if s in recording.channels)
        if not names:
            raise InputError(
                f"{src}: none of the FRF's sensors ({', '.join(frf.sensors)}) is in the recording "
                f"(it has {', '.join(recording.sensors)})."
            )
    else:
        names = tuple(sensors)
        if not names:
            raise InputError(
                "sensors: the list is empty; name at least one sensor.", parameter="sensors"
            )
        frf.sensor_index(names)
        recording.matrix(names)
    if speed_m_s is not None:
        if not np.isfinite(speed_m_s) or speed_m_s == 0:
            raise InputError(
                f"speed_m_s={speed_m_s!r}: a finite non-zero speed (m/s) is required.",
                parameter="speed_m_s",
            )
        v = np.full(recording.time_s.size, float(speed_m_s))
        slowest_m_s = abs(float(speed_m_s))
    elif recording.speed_m_s is not None:
        v = recording.speed_m_s
        v_min, v_max = float(np.min(v)), float(np.max(v))
        if not (np.isfinite(v_min) and np.isfinite(v_max)):
            raise InputError(f"{src}: column 'speed' has values that are not finite.")
        slowest_m_s = min(abs(v_min), abs(v_max))  # of one sign, as it is past the checks
        if not (v_min >= MIN_SPEED_M_S or v_max <= -MIN_SPEED_M_S):  # a stop, or both ways
            slow = np.abs(v) < MIN_SPEED_M_S
            flips = np.nonzero((np.sign(v[1:]) != np.sign(v[:-1])) & ~slow[1:] & ~slow[:-1])[0]
        else:
            slow = flips = np.zeros(0, dtype=int)
        if flips.size:
            t_flip = recording.time_s[flips[0]]
            raise InputError(
                f"{src}: column 'speed' changes sign at t = {t_flip:g} s without slowing "
                f"below {MIN_SPEED_M_S:g} m/s; a car reverses through a stop, so the speed "
                "column is wrong there."
            )
    else:
        raise InputError(
            f"{src}: no 'speed' column and no speed_m_s given; the speed is required.",
            parameter="speed_m_s",
        )
    if recording.time_s.size > 1 and np.all(np.isfinite(v)):  # the rule import warns by
        check_rate(recording.fs_hz, float(np.max(np.abs(v))), EVALUATION_BAND_M, source=src)
    accel = recording.matrix(names)  # the channels, built once
    for name, row in zip(names, accel, strict=True):
        dead = dead_channel(row)  # the one rule of a dead channel (roadfrf.limits)
        if dead is not None:
            raise InputError(
                f"{src}: channel {name!r} {dead}; a working accelerometer is required."
            )
    if speed_check is not None:  # the drive against its FRF, once (estimation.consistency)
        check_form(frf, recording.channels, names, source=src)
        if np.all(np.isfinite(accel)):
            checked = check_drive(
                accel,
                recording.time_s,
                v,
                frf,
                names,
                speed_check=speed_check,
                speed_given=speed_m_s is not None,
                source=src,
            )
            profile = estimate(
                dataclasses.replace(recording, speed_m_s=checked.speed_m_s),
                frf,
                speed_m_s=None if speed_m_s is None else float(checked.speed_m_s[0]),
                sensors=names,
                speed_check=None,
                force=True,  # judged above
                options=options,
            )
            noise = profile.diagnostics.noise_std_m_s2  # what no road explains through this FRF
            t, v = recording.time_s, checked.speed_m_s
            said, fit = frf_fit(accel, t, v, frf, names, noise, strict=strict, source=src)
            fits = {**checked.figures, "frf_fit": fit}
            checked = dataclasses.replace(
                checked, warnings=(*checked.warnings, *said), figures=fits
            )
            return with_checks(profile, checked)
    if speed_m_s is None and np.any(slow):
        # speed_check=None: checked above, on the whole drive
        return _by_stretches(recording, frf, names, speed_check=None, options=options)
    t = recording.time_s
    longest_s = EVALUATION_BAND_M[0] / slowest_m_s
    if t[-1] - t[0] < max(10.0, 20 * longest_s):
        raise InputError(
            f"{src}: {t[-1] - t[0]:g} s of record is too short to estimate a road; at least "
            f"{max(10.0, 20 * longest_s):g} s are required."
        )
    for name, row in zip(names, accel, strict=True):
        finite = np.isfinite(row)
        if not finite.all():
            bad = np.flatnonzero(~finite)
            raise InputError(
                f"{src}: channel {name!r} has {bad.size} value(s) that are not finite, the "
                f"first at t = {t[bad[0]]:g} s; finite accelerations are required."
            )
    profile = estimate_profile(
        accel,
        t,
        v,
        frf,
        names,
        measured=recording.measured(BRIDGE_MARGIN_S) if recording.bridged_s else None,
        options=options,
    )
    if recording.lat_deg is not None and recording.lon_deg is not None:  # the drive's positions
        profile = dataclasses.replace(profile, lat_deg=recording.lat_deg, lon_deg=recording.lon_deg)
    return profile
