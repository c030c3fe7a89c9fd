"""What a real car adds that no road explains: the engine's and the cabin's vibration."""

from __future__ import annotations

import numpy as np
import pytest

from roadfrf.errors import InputError
from roadfrf.simulation.car_noise import (
    HIGHEST_FRACTION,
    broadband_vibration,
    car_noise,
    engine_vibration,
)

FS_HZ = 100.0
T = np.arange(0.0, 120.0, 1.0 / FS_HZ)


def test_the_same_seed_gives_the_same_noise_and_another_seed_other():
    v = 10.0 + np.sin(T / 10.0)
    a, b, c = car_noise(T, v, seed=4), car_noise(T, v, seed=4), car_noise(T, v, seed=5)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


@pytest.mark.parametrize("speed_m_s", [6.0, 11.0])
def test_the_engine_fires_at_the_gear_ratio_times_the_speed(speed_m_s):
    ratio = 1.7
    e = engine_vibration(T, speed_m_s, hz_per_m_s=ratio, amplitudes_m_s2=(0.1,), seed=1)
    f = np.fft.rfftfreq(T.size, 1.0 / FS_HZ)
    peak = f[np.argmax(np.abs(np.fft.rfft(e * np.hanning(T.size))))]
    assert abs(peak - ratio * speed_m_s) <= 2 * (f[1] - f[0])
    assert np.std(e) == pytest.approx(0.1 / np.sqrt(2), rel=0.02)


def test_harmonics_the_rate_cannot_hold_are_left_out():
    speed = 12.0  # firing at 24 Hz: its second harmonic, 48 Hz, is above 0.45 fs
    assert 2 * 2.0 * speed >= HIGHEST_FRACTION * FS_HZ
    both = engine_vibration(T, speed, hz_per_m_s=2.0, amplitudes_m_s2=(0.1, 0.1), seed=2)
    one = engine_vibration(T, speed, hz_per_m_s=2.0, amplitudes_m_s2=(0.1,), seed=2)
    assert np.allclose(both, one)


def test_the_broadband_level_changes_from_stretch_to_stretch_within_its_range():
    b = broadband_vibration(T, level_m_s2=(0.02, 0.2), stretch_s=(15.0, 30.0), seed=3)
    levels = np.array([np.std(b[k : k + 500]) for k in range(0, T.size - 500, 500)])
    assert levels.min() > 0.02 * 0.8 and levels.max() < 0.2 * 1.2
    assert levels.max() / levels.min() > 1.5  # it does change along the drive


def test_a_backwards_clock_or_an_empty_range_is_refused():
    with pytest.raises(InputError, match="time_s"):
        engine_vibration(T[::-1], 10.0)
    with pytest.raises(InputError, match="level_m_s2"):
        broadband_vibration(T, level_m_s2=(0.2, 0.02))
