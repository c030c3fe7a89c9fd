"""Simulated recordings on one wheel path: hump passes and drives, with noise.

:func:`simulate_hump` passes a car over the hump of method.md Eq. 18 at a
constant signed speed, its response computed on a grid finer than the
recording's; :func:`simulate_drive` drives it over a levelled road at a
constant or linearly changing speed and returns the true profile with the
recording. The responses come from
:func:`roadfrf.simulation.response.simulate_response`, the sensor noise
from :func:`roadfrf.simulation.response.add_noise`. The private helpers
(a pass over a hump, a drive over one or more wheel paths, the checks of
the speeds) serve the full car's scenarios of
:mod:`roadfrf.simulation.fullcar` too.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import InputError
from ..model.roads import RoadSeries, hump_contacts, hump_duration_s, level_ends
from ..model.vehicle import VehicleMatrices
from ..records import Diagnostics, Profile, Recording
from .response import Scheme, _check_oversample, add_noise, oversampled, simulate_response

__all__ = [
    "DRIVE_OVERSAMPLE",
    "simulate_hump",
    "simulate_drive",
]

#: Factor of the finer grid a full car's drive is computed on. At the
#: recording's own rate the ``"foh"`` scheme's one error, the road's
#: curvature between samples, reaches the axles' accelerations through the
#: tyre directly: ``k_t / m_u h^2 / 12`` of them at every frequency, 0.27 %
#: too little for :class:`roadfrf.model.vehicle.FullCar` at 400 Hz, which biased
#: the IRI of its estimated wheel paths by 0.1 %, as much as their 90 %
#: intervals are wide. Eight times finer it is 0.004 % (0.003 % at 2 Hz,
#: measured against the exact FRF).
DRIVE_OVERSAMPLE = 8


def _vehicle_matrices(vehicle) -> tuple[VehicleMatrices, float]:
    """Matrices and wheelbase of a vehicle given as parameters or as (matrices, wheelbase)."""
    if isinstance(vehicle, tuple):
        return vehicle[0], float(vehicle[1])
    return vehicle.matrices(), float(vehicle.wheelbase_m)


def _check_speed(speed_m_s: float, what: str = "Speed", parameter: str = "speed_m_s") -> float:
    v = float(speed_m_s)
    if not np.isfinite(v) or v == 0:
        raise InputError(
            f"{what} {speed_m_s!r} m/s is not usable; a finite non-zero speed is required.",
            parameter=parameter,
        )
    return v


def _check_drive_speeds(speed_m_s: float, end_speed_m_s: float | None) -> tuple[float, float]:
    """Start and end speed of a drive, checked: finite, non-zero, of one sign.

    Parameters
    ----------
    speed_m_s : float
        Signed speed at the start (m/s).
    end_speed_m_s : float or None
        Signed speed at the end (m/s); ``None`` for a constant speed.

    Returns
    -------
    v0_m_s, v1_m_s : float
        The start and end speeds (m/s), ``v1 = v0`` when no end speed is given.
    """
    v0 = _check_speed(speed_m_s)
    v1 = v0 if end_speed_m_s is None else _check_speed(end_speed_m_s, "End speed", "end_speed_m_s")
    if np.sign(v0) != np.sign(v1):
        raise InputError(
            "Speed and end speed must have the same sign; a drive cannot stop and turn.",
            parameter="end_speed_m_s",
        )
    return v0, v1


def _noisy_recording(
    mat: VehicleMatrices,
    clean_m_s2: np.ndarray,
    time_s: np.ndarray,
    speed_m_s: np.ndarray,
    *,
    noise: float,
    seed: int | np.random.Generator,
    sensors,
    source: str,
    **fields,
) -> Recording:
    """A recording of clean responses with noise added per :func:`.add_noise`.

    Parameters
    ----------
    mat : VehicleMatrices
        The vehicle, whose sensor names label the channels by default.
    clean_m_s2 : ndarray, shape (n_sensor, n)
        Noise-free responses (m/s^2), one row per sensor.
    time_s : ndarray, shape (n,)
        Sample times (s).
    speed_m_s : ndarray, shape (n,)
        Signed speed at each sample (m/s).
    noise : float
        Noise level, a fraction of each channel's standard deviation.
    seed : int or numpy.random.Generator
        Source of the noise.
    sensors : sequence of str or None
        The rows' sensor names; all of the vehicle's when ``None``.
    source : str
        The recording's ``source``.
    **fields
        Further fields of :class:`roadfrf.records.Recording`.

    Returns
    -------
    Recording
        One noisy channel per sensor.
    """
    noisy = add_noise(clean_m_s2, noise, seed)
    names = tuple(mat.sensors) if sensors is None else tuple(sensors)
    return Recording(
        time_s, dict(zip(names, noisy, strict=True)), speed_m_s, source=source, **fields
    )


def _hump_pass(
    mat: VehicleMatrices,
    wheelbase_m: float,
    v_m_s: float,
    contacts_of_time: Callable[[np.ndarray], np.ndarray],
    *,
    fs_hz: float,
    hump_length_m: float,
    decay_s: float,
    noise: float,
    seed: int | np.random.Generator,
    sensors,
    scheme: Scheme,
    oversample: int,
    source: str,
    **fields,
) -> Recording:
    """One pass over a hump at a constant speed, computed on an oversampled grid.

    ``n = round(T fs) + 1`` samples ``t_k = k / fs``, ``T`` from
    :func:`roadfrf.model.roads.hump_duration_s`; the response to
    ``contacts_of_time`` is computed ``oversample`` times finer
    (:func:`roadfrf.simulation.response.oversampled`), every
    ``oversample``-th sample kept, and noise added (:func:`_noisy_recording`).

    Parameters
    ----------
    mat : VehicleMatrices
        The vehicle.
    wheelbase_m : float
        Distance between the axles (m).
    v_m_s : float
        Signed, checked, non-zero speed (m/s).
    contacts_of_time : callable
        Road under the contacts at given times, ``(n,) -> (n_contact, n)`` (m).
    fs_hz : float
        Sampling rate of the recording (Hz).
    hump_length_m : float
        ``l`` of the hump (m).
    decay_s : float
        Time recorded after the trailing wheels have left the hump (s).
    noise : float
        Noise level, a fraction of each channel's standard deviation.
    seed : int or numpy.random.Generator
        Source of the noise.
    sensors : sequence of str or None
        Which sensors; all of the vehicle's when ``None``.
    scheme : {"newmark", "foh"}
        Integration scheme.
    oversample : int
        Factor of the finer grid the response is computed on.
    source : str
        The recording's ``source``.
    **fields
        Further fields of :class:`roadfrf.records.Recording`.

    Returns
    -------
    Recording
        ``time_s`` from 0, one channel per sensor, constant speed ``v_m_s``.
    """
    n = int(round(hump_duration_s(v_m_s, wheelbase_m, hump_length_m, decay_s) * fs_hz)) + 1
    t = np.arange(n) / fs_hz
    fine, fine_fs = oversampled(contacts_of_time, t, oversample)
    clean = simulate_response(mat, fine, fine_fs, sensors=sensors, scheme=scheme)[:, ::oversample]
    return _noisy_recording(
        mat,
        clean,
        t,
        np.full(n, v_m_s),
        noise=noise,
        seed=seed,
        sensors=sensors,
        source=source,
        **fields,
    )


def _drive_over_tracks(
    mat: VehicleMatrices,
    wheelbase_m: float,
    tracks,
    *,
    road_length_m: float,
    v0_m_s: float,
    v1_m_s: float,
    fs_hz: float,
    noise: float,
    seed: int | np.random.Generator,
    sensors,
    scheme: Scheme,
    taper_m: float,
    oversample: int = 1,
) -> tuple[Recording, np.ndarray, np.ndarray]:
    """A drive whose axles follow one or more levelled roads (wheel paths).

    The speed changes linearly in time over ``T = 2 L / |v0 + v1|``, the
    rear wheels' signed travel is ``s(t) = v0 t + (v1 - v0) t^2 / (2 T)``
    and their speed ``ds/dt = v0 + (v1 - v0) t / T``; each road is sampled
    every ``min(0.05, 1 / (16 n_max))`` m, levelled at both ends
    (:func:`roadfrf.model.roads.level_ends`), and a cubic spline of it gives the
    rear and front contacts (a wheelbase ahead) and their rates
    ``dr/dt = dr/dx ds/dt``. The response is computed ``oversample`` times
    finer (:data:`DRIVE_OVERSAMPLE`) and every ``oversample``-th sample kept.

    Parameters
    ----------
    mat : VehicleMatrices
        The vehicle.
    wheelbase_m : float
        Distance between the axles (m).
    tracks : sequence of (RoadSeries, (int, int))
        Each road with the rows of its rear and front contacts in the
        vehicle's input matrix; together they cover every contact.
    road_length_m : float
        Distance the rear wheels travel (m), checked by the caller.
    v0_m_s, v1_m_s : float
        Checked start and end speeds (m/s).
    fs_hz : float
        Sampling rate (Hz).
    noise : float
        Noise level, a fraction of each channel's standard deviation.
    seed : int or numpy.random.Generator
        Source of the noise.
    sensors : sequence of str or None
        Which sensors; all of the vehicle's when ``None``.
    scheme : {"newmark", "foh"}
        Integration scheme.
    taper_m : float
        Length of the ramps that level the roads at each end (m).
    oversample : int
        Factor of the finer grid the response is computed on, >= 1.

    Returns
    -------
    recording : Recording
        Noisy accelerations and the speed column.
    distance_m : ndarray, shape (n,)
        ``s(t)``, the rear wheels' signed travel (m).
    contacts_m : ndarray, shape (n_contact, n)
        The road under each contact at the sample times (m).
    """
    from scipy.interpolate import CubicSpline

    v0, v1 = v0_m_s, v1_m_s
    duration = 2 * road_length_m / abs(v0 + v1)
    n = int(round(duration * fs_hz))
    _check_oversample(oversample)
    t = np.arange(n) / fs_hz
    fine = np.arange((n - 1) * oversample + 1) / (fs_hz * oversample)  # t on the finer grid

    def _travel(time_s):  # signed travel of the rear wheels and its exact rate ds/dt
        return (
            v0 * time_s + (v1 - v0) * time_s**2 / (2 * duration),
            v0 + (v1 - v0) * time_s / duration,  # a difference quotient errs at the ends
        )

    s, speed = _travel(t)
    s_fine, speed_fine = _travel(fine)
    top = max(road.n_cycles_m[-1] for road, _ in tracks)
    spacing = min(0.05, 1.0 / (16 * top))
    n_grid = int(np.ceil((road_length_m + wheelbase_m) / spacing)) + 1
    grid = np.arange(n_grid) * spacing
    window = level_ends(grid, road_length_m, wheelbase_m, taper_m)
    shift = 0.0 if v0 > 0 else road_length_m
    contacts = np.empty((2 * len(tracks), n))
    fine_contacts = np.empty((2 * len(tracks), fine.size))
    fine_rates = np.empty((2 * len(tracks), fine.size))
    for road, rows in tracks:
        spline = CubicSpline(grid, road.sample(0.0, spacing, n_grid) * window)
        for i, x_m in zip(rows, (shift + s_fine, shift + s_fine + wheelbase_m), strict=True):
            fine_contacts[i] = spline(x_m)  # rear, front
            fine_rates[i] = spline(x_m, 1) * speed_fine
        contacts[list(rows)] = spline(np.vstack([shift + s, shift + s + wheelbase_m]))
    clean = simulate_response(
        mat,
        fine_contacts,
        fs_hz * oversample,
        sensors=sensors,
        scheme=scheme,
        road_rate_m_s=fine_rates,
    )[:, ::oversample]
    recording = _noisy_recording(
        mat, clean, t, speed, noise=noise, seed=seed, sensors=sensors, source="simulated drive"
    )
    return recording, s, contacts


def simulate_hump(
    vehicle,
    speed_m_s: float,
    *,
    fs_hz: float = 400.0,
    hump_height_m: float = 0.02,
    hump_length_m: float = 0.5,
    decay_s: float = 8.0,
    noise: float = 0.05,
    seed: int | np.random.Generator = 0,
    sensors=None,
    scheme: Scheme = "foh",
    oversample: int = 8,
) -> Recording:
    """One hump test at a constant signed speed, from rest (method.md section 4).

    The response is computed on a grid ``oversample`` times finer than the
    output (the hump lasts only ``l / |v|``, a few samples at 20 m/s) and
    every ``oversample``-th sample is kept; noise per
    :func:`roadfrf.simulation.response.add_noise`.

    Parameters
    ----------
    vehicle : HalfCar or tuple of (VehicleMatrices, float)
        Parameters with ``matrices()`` and ``wheelbase_m``, or the matrices
        and the wheelbase (m).
    speed_m_s : float
        Signed, non-zero (m/s); negative when reversing.
    fs_hz : float
        Sampling rate of the recording (Hz).
    hump_height_m, hump_length_m : float
        ``h`` and ``l`` of the hump of Eq. 18 (m).
    decay_s : float
        Time recorded after the trailing wheel has left the hump (s).
    noise : float
        Noise level, a fraction of each channel's standard deviation.
    seed : int or numpy.random.Generator
        Source of the noise.
    sensors : sequence of str, optional
        Which sensors; all of the vehicle's by default.
    scheme : {"newmark", "foh"}
        Integration scheme (see :mod:`roadfrf.simulation.response`).
    oversample : int
        Factor of the finer grid the response is computed on.

    Returns
    -------
    Recording
        ``time_s`` from 0, one channel per sensor, constant ``speed_m_s``.
    """
    mat, wheelbase = _vehicle_matrices(vehicle)
    v = _check_speed(speed_m_s)
    return _hump_pass(
        mat,
        wheelbase,
        v,
        lambda tt: hump_contacts(tt, v, wheelbase, hump_height_m, hump_length_m),
        fs_hz=fs_hz,
        hump_length_m=hump_length_m,
        decay_s=decay_s,
        noise=noise,
        seed=seed,
        sensors=sensors,
        scheme=scheme,
        oversample=oversample,
        source="simulated hump",
    )


def simulate_drive(
    vehicle,
    road: RoadSeries,
    *,
    road_length_m: float,
    speed_m_s: float,
    end_speed_m_s: float | None = None,
    fs_hz: float = 400.0,
    noise: float = 0.05,
    seed: int | np.random.Generator = 0,
    sensors=None,
    scheme: Scheme = "foh",
    taper_m: float = 10.0,
) -> tuple[Recording, Profile]:
    """A drive over ``road_length_m`` of road at a constant or linearly changing speed.

    The rear wheel covers ``[0, road_length_m]`` (from ``road_length_m``
    back to 0 when reversing), the front wheel the same shifted by the
    wheelbase; the road is levelled at both ends
    (:func:`roadfrf.model.roads.level_ends`) so the car starts at rest. With
    ``end_speed_m_s`` the speed changes linearly in time from ``speed_m_s``
    to it (same sign), and the rear wheel's position is the integral
    ``s(t) = v0 t + (v1 - v0) t^2 / (2 T)``.

    Parameters
    ----------
    vehicle : HalfCar or tuple of (VehicleMatrices, float)
        Parameters with ``matrices()`` and ``wheelbase_m``, or the matrices
        and the wheelbase (m).
    road : RoadSeries
        The road, covering at least ``road_length_m`` plus the wheelbase.
    road_length_m : float
        Distance the rear wheel travels (m), more than the wheelbase and
        the two ramps of ``taper_m``.
    speed_m_s : float
        Signed, non-zero speed at the start (m/s).
    end_speed_m_s : float, optional
        Speed at the end (m/s), of the same sign; constant speed when omitted.
    fs_hz : float
        Sampling rate (Hz).
    noise : float
        Noise level, a fraction of each channel's standard deviation.
    seed : int or numpy.random.Generator
        Source of the noise.
    sensors : sequence of str, optional
        Which sensors; all of the vehicle's by default.
    scheme : {"newmark", "foh"}
        Integration scheme (see :mod:`roadfrf.simulation.response`).
    taper_m : float
        Length of the ramps that level the road at each end (m).

    Returns
    -------
    recording : Recording
        Noisy accelerations and the speed column.
    truth : Profile
        The rear-track road at the sample times: ``distance_m`` is ``s(t)``
        (signed), ``elevation_m`` the road the rear wheel met.
    """
    mat, wheelbase = _vehicle_matrices(vehicle)
    if not (np.isfinite(road_length_m) and road_length_m > 0):
        raise InputError(
            f"Road length {road_length_m!r} m is not usable; a length > 0 is required.",
            parameter="road_length_m",
        )
    v0, v1 = _check_drive_speeds(speed_m_s, end_speed_m_s)
    if road_length_m <= 2 * taper_m + wheelbase:
        raise InputError(
            f"Road length {road_length_m} m is too short; more than "
            f"{2 * taper_m + wheelbase:g} m is needed.",
            parameter="road_length_m",
        )
    recording, s, contacts = _drive_over_tracks(
        mat,
        wheelbase,
        [(road, (0, 1))],
        road_length_m=road_length_m,
        v0_m_s=v0,
        v1_m_s=v1,
        fs_hz=fs_hz,
        noise=noise,
        seed=seed,
        sensors=sensors,
        scheme=scheme,
        taper_m=taper_m,
    )
    truth = Profile(
        recording.time_s,
        s,
        contacts[0],
        diagnostics=Diagnostics(method="truth", settings={"road": "ISO 8608, levelled ends"}),
    )
    return recording, truth
