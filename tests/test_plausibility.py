"""Warnings for suspicious input (roadfrf.field.plausibility).

References: 1 g = 9.80665 m/s^2; 1 km/h = 1/3.6 m/s; Nyquist: a road wave of
0.7 m at v m/s needs a sampling rate of 2 v / 0.7 Hz (method.md section 6's
band of road waves).
"""

from __future__ import annotations

import numpy as np

from roadfrf.field.plausibility import recording_warnings
from roadfrf.records import Recording


def _rec(accel, speed, fs=100.0):
    t = np.arange(accel.size) / fs
    return Recording(t, {"body": accel}, speed, source="drive.csv")


rng = np.random.default_rng(0)
VIB = rng.normal(0, 0.5, 3000)


def test_a_clean_recording_has_no_warning():
    assert recording_warnings(_rec(VIB, np.full(3000, 12.0))) == []


def test_speed_in_km_h():
    (w,) = recording_warnings(_rec(VIB, np.full(3000, 50.0), fs=200.0))
    assert "km/h" in w and "'speed'" in w and "drive.csv" in w


def test_gravity_left_in_and_g_units():
    (w,) = recording_warnings(_rec(9.81 + VIB, np.full(3000, 12.0)))
    assert "gravity" in w and "'body'" in w
    (w,) = recording_warnings(_rec(1.0 + VIB / 9.81, np.full(3000, 12.0)))
    assert "in g" in w


def test_a_rate_low_for_the_speed():
    (w,) = recording_warnings(_rec(VIB[:500], np.full(500, 12.0), fs=16.7))
    assert "16.7 Hz" in w and "42.9 Hz" in w  # the estimate's rule: 12 / (0.4 x 0.7)
    assert recording_warnings(_rec(VIB, np.full(3000, 12.0), fs=43.0)) == []
