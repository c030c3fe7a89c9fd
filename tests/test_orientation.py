"""The vertical of a tilted sensor, gravity removed (roadfrf.field.orientation).

Reference: a known rotation (scipy.spatial.transform) of a known specific
force ``(a_long, a_lat, g + a_up)``; 1 g = 9.80665 m/s^2. Tolerances from
the measured errors, times 1.5 or more.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from roadfrf.errors import InputError
from roadfrf.field.orientation import gravity, vertical_acceleration

G = 9.80665
FS = 100.0


def _vibration(n=12000, seed=0):
    """Band-limited vertical vibration (1-12 Hz) with a slow longitudinal acceleration."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    up = sum(rng.normal(0, 0.3) * np.sin(2 * np.pi * f * t + rng.uniform(0, 6))
             for f in np.linspace(1, 12, 23))  # fmt: skip
    longitudinal = 0.8 * np.sin(2 * np.pi * t / 40.0)  # braking and accelerating, 0.025 Hz
    return t, up, longitudinal


@pytest.mark.parametrize("angles", [(0, 0, 0), (25, -40, 70), (170, 10, 0), (0, 90, 0)])
def test_a_fixed_tilt_gives_the_vertical_acceleration(angles):
    t, up, longitudinal = _vibration()
    f_car = np.vstack([longitudinal, np.zeros_like(t), G + up])
    phone = Rotation.from_euler("xyz", angles, degrees=True).inv().apply(f_car.T).T
    vertical, note = vertical_acceleration(phone, FS)
    inner = slice(1000, -1000)  # away from the low-pass's ends
    err = np.linalg.norm(vertical[inner] - up[inner]) / np.linalg.norm(up[inner])
    assert err < 0.01, (err, note)
    assert "vertical found from gravity" in note


def test_a_slowly_turning_sensor_is_followed():
    t, up, _ = _vibration()
    turn = Rotation.from_euler("x", (30 * t / t[-1])[:, None], degrees=True)  # 30 deg in 2 min
    f_car = np.vstack([np.zeros_like(t), np.zeros_like(t), G + up])
    phone = turn.inv().apply(f_car.T).T
    vertical, note = vertical_acceleration(phone, FS)
    inner = slice(1000, -1000)
    assert np.linalg.norm(vertical[inner] - up[inner]) / np.linalg.norm(up[inner]) < 0.01
    assert "turning by up to" in note


def test_a_swinging_sensor_is_followed_with_its_gyroscope():
    """A sensor swinging by 30 deg every 6 s: gravity's low-pass lags, the gyroscope does not."""
    pytest.importorskip("ahrs")
    t, up, longitudinal = _vibration()
    axis = np.array([0.6, 0.8, 0.0])
    angle = np.radians(30.0) * np.sin(2 * np.pi * t / 6.0)
    rate = np.radians(30.0) * 2 * np.pi / 6.0 * np.cos(2 * np.pi * t / 6.0)
    phone = Rotation.from_euler("xyz", (25, -40, 70), degrees=True) * Rotation.from_rotvec(
        angle[:, None] * axis
    )
    f_car = np.vstack([longitudinal, np.zeros_like(t), G + up])
    reading = phone.inv().apply(f_car.T).T
    gyro = np.outer(axis, rate)  # the swing, in the sensor's own axes

    def _err(vertical):
        inner = slice(1000, -1000)
        return np.linalg.norm(vertical[inner] - up[inner]) / np.linalg.norm(up[inner])

    tracked, note = vertical_acceleration(reading, FS, gyro_rad_s=gyro)
    lagging, _ = vertical_acceleration(reading, FS)
    assert "gyroscope" in note
    assert _err(tracked) < 0.03 and _err(lagging) > 3 * _err(tracked)
    with pytest.raises(InputError, match="gyro_rad_s"):
        vertical_acceleration(reading, FS, gyro_rad_s=gyro[:2])


def test_without_gravity_the_axis_of_strongest_vibration_is_vertical():
    t, up, longitudinal = _vibration()
    f_car = np.vstack([longitudinal, np.zeros_like(t), up])  # a "linear acceleration"
    phone = Rotation.from_euler("xyz", (25, -40, 70), degrees=True).inv().apply(f_car.T).T
    vertical, note = vertical_acceleration(phone, FS)
    inner = slice(1000, -1000)
    assert np.linalg.norm(vertical[inner] - up[inner]) / np.linalg.norm(up[inner]) < 0.01
    assert "no gravity" in note


def test_a_single_column_pointing_down_is_turned():
    _, up, _ = _vibration()
    vertical, note = vertical_acceleration(-(G + up)[None], FS)
    assert_allclose(vertical[1000:-1000], up[1000:-1000], atol=0.02)
    assert "sign turned" in note


def test_gravity_is_the_low_passed_reading():
    t, up, _ = _vibration()
    g = gravity(np.vstack([up, G + up]), FS)
    assert_allclose(g[1, 1000:-1000], G, atol=0.02)
    with pytest.raises(InputError, match="cutoff_hz"):
        gravity(up[None], FS, cutoff_hz=60.0)
    with pytest.raises(InputError, match="three axes or one"):
        vertical_acceleration(np.ones((2, 100)), FS)
