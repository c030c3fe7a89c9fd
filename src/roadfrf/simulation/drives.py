"""A drive over any road, at any speed profile: for calibration drives and their tests.

:func:`roadfrf.simulation.recordings.simulate_drive` drives an ISO 8608 series at a
constant or linearly changing speed; calibration needs more: a road with
humps laid on it, passed at speeds that vary along the drive, and a
stretch of measured road. :func:`simulate_road_drive` takes the road as a
function of position and the speed as a function of time, integrates the
travel ``s(t) = int v dt`` on a grid ``oversample`` times finer than the
record (a hump lasts a few samples at speed), puts ``r(s)`` under the rear
and ``r(s + L)`` under the front contact and computes the response from
rest (:func:`roadfrf.simulation.response.simulate_response`); noise per
:func:`roadfrf.simulation.response.add_noise`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import InputError
from ..records import Recording
from .response import add_noise, simulate_response

__all__ = ["simulate_road_drive"]


def simulate_road_drive(
    vehicle,
    road_m: Callable[[np.ndarray], np.ndarray],
    speed_m_s: Callable[[np.ndarray], np.ndarray],
    *,
    duration_s: float,
    fs_hz: float = 400.0,
    noise: float = 0.05,
    seed: int | np.random.Generator = 0,
    sensors=None,
    oversample: int = 8,
) -> tuple[Recording, Recording, np.ndarray]:
    """A forward drive over ``road_m`` at ``speed_m_s(t)``, from rest on level road.

    Parameters
    ----------
    vehicle : HalfCar
        The car (parameters with ``matrices()`` and ``wheelbase_m``).
    road_m : callable
        Road elevation at positions (m -> m), vectorised; zero at and
        before the start (the car starts at rest), position 0 the rear
        wheel's start.
    speed_m_s : callable
        Forward speed at times (s -> m/s), vectorised, > 0.
    duration_s : float
        Length of the record (s).
    fs_hz : float
        Sampling rate of the record (Hz).
    noise : float
        Noise level, a fraction of each channel's standard deviation.
    seed : int or numpy.random.Generator
        Source of the noise.
    sensors : sequence of str, optional
        Which sensors; all of the vehicle's by default.
    oversample : int
        Refinement of the grid the response is computed on.

    Returns
    -------
    recording : Recording
        Noisy accelerations (m/s^2) and the ``speed`` column (m/s).
    clean : Recording
        The same without noise.
    travel_m : ndarray, shape (n,)
        Position of the rear wheel at each sample (m).
    """
    if not (np.isfinite(duration_s) and duration_s > 0):
        raise InputError(
            f"duration_s = {duration_s!r} is not usable; a time > 0 s is required.",
            parameter="duration_s",
        )
    mat, wheelbase = vehicle.matrices(), float(vehicle.wheelbase_m)
    n = int(round(duration_s * fs_hz))
    fine_fs = fs_hz * oversample
    tf = np.arange(oversample * (n - 1) + 1) / fine_fs
    vf = np.asarray(speed_m_s(tf), dtype=float)
    if np.any(vf <= 0) or not np.all(np.isfinite(vf)):
        raise InputError(
            "speed_m_s gives a speed that is not > 0; a forward drive is required.",
            parameter="speed_m_s",
        )
    sf = np.concatenate([[0.0], np.cumsum(0.5 * (vf[1:] + vf[:-1]) / fine_fs)])
    contacts = np.vstack([road_m(sf), road_m(sf + wheelbase)])
    clean = simulate_response(mat, contacts, fine_fs, sensors=sensors)[:, ::oversample]
    noisy = add_noise(clean, noise, seed)
    names = tuple(mat.sensors) if sensors is None else tuple(sensors)
    t = tf[::oversample]
    v = vf[::oversample]
    rec = Recording(t, dict(zip(names, noisy, strict=True)), v, source="simulated drive")
    ref = Recording(t, dict(zip(names, clean, strict=True)), v, source="simulated drive")
    return rec, ref, sf[::oversample]
