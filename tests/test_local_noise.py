"""Each sample's noise from the data around it: a stretch's estimate not a property of its file."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import roadfrf
from roadfrf.assessment.roughness import iri_overall
from roadfrf.estimation.ends import detrend
from roadfrf.estimation.local_noise import (
    LOCAL_HOP_S,
    LOCAL_WINDOW_S,
    local_noise,
    noise_changes,
)
from roadfrf.estimation.stretches import sub_recording
from roadfrf.model.frf import model_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import HalfCar
from roadfrf.records import Recording
from roadfrf.simulation.car_noise import car_noise
from roadfrf.simulation.drives import simulate_road_drive

FS_HZ = 100.0
CAR = HalfCar(rear_distance_m=1.7, front_distance_m=1.2, body_mass_kg=1100.0)
SENSORS = ("body",)


def _drive(duration_s, speed, seed, noise):
    """The body channel at 100 Hz over a class B road, with ``noise(t, v)`` added."""
    length = 16.0 * duration_s + 50.0
    road = iso8608_road("B", road_length_m=length, seed=seed)
    x = np.arange(0.0, length, 0.05)
    z = road.sample(0.0, 0.05, x.size) * np.clip(x / 20.0, 0.0, 1.0)  # by one FFT
    rec, clean, _ = simulate_road_drive(
        CAR,
        lambda s: np.interp(s, x, z - z[0], left=0.0),
        speed,
        duration_s=duration_s,
        fs_hz=FS_HZ,
        noise=0.0,
        sensors=SENSORS,
    )
    body = clean.channels["body"] + noise(rec.time_s, rec.speed_m_s)
    return Recording(rec.time_s, {"body": body}, rec.speed_m_s, source="simulated drive")


@pytest.fixture(scope="module")
def frf():
    return model_frf(CAR.matrices(), CAR.wheelbase_m)


@pytest.fixture(scope="module")
def stepped():
    """120 s at 10 m/s, white noise 0.02 m/s^2 before t = 60 s and 0.1 after."""
    rng = np.random.default_rng(7)

    def noise(t, v):
        return np.where(t < 60.0, 0.02, 0.1) * rng.standard_normal(t.size)

    return _drive(120.0, lambda t: np.full(t.shape, 10.0), 8, noise)


def test_the_noise_follows_a_change_of_level_along_the_drive(stepped, frf):
    y = detrend(stepped.matrix(SENSORS))
    sigma, windows = local_noise(y, FS_HZ, stepped.speed_m_s, frf, SENSORS)
    t = stepped.time_s
    away = np.abs(t - 60.0) > LOCAL_WINDOW_S / 2 + LOCAL_HOP_S
    truth = np.where(t < 60.0, 0.02, 0.1)
    assert np.allclose(sigma[0, away], truth[away], rtol=0.2)
    changes = noise_changes(windows)
    assert len(changes) == 1 and abs(changes[0] - 60.0) <= LOCAL_WINDOW_S / 2


def test_a_cut_keeping_the_clock_has_the_same_noise_inside(stepped, frf):
    y = detrend(stepped.matrix(SENSORS))
    sigma, _ = local_noise(y, FS_HZ, stepped.speed_m_s, frf, SENSORS)
    k = slice(2537, 9013)  # anywhere, not on the hop's grid
    cut, _ = local_noise(
        y[:, k], FS_HZ, stepped.speed_m_s[k], frf, SENSORS, start_s=float(stepped.time_s[k][0])
    )
    margin = int((LOCAL_WINDOW_S / 2 + LOCAL_HOP_S) * FS_HZ)
    assert np.allclose(cut[:, margin:-margin], sigma[:, k][:, margin:-margin], rtol=1e-9)


@pytest.fixture(scope="module")
def real_drive():
    """150 s at a varying speed with an engine's and a changing cabin's vibration."""

    def speed(t):
        return 11.0 * (1 + 0.25 * np.sin(2 * np.pi * t / 60.0))

    return _drive(150.0, speed, 21, lambda t, v: car_noise(t, v, seed=22))


@pytest.mark.parametrize("rezero", [False, True], ids=["clock kept", "clock from 0"])
def test_a_stretch_has_the_same_iri_in_its_drive_and_in_a_cut(real_drive, frf, rezero):
    whole = roadfrf.estimate(real_drive, frf)
    assert whole.diagnostics.method == "spatial"
    assert "noise_changes_s" in whole.diagnostics.settings
    k = slice(3100, 11900)  # 88 s from 31 s on
    piece = sub_recording(real_drive, k)
    if rezero:
        piece = dataclasses.replace(piece, time_s=piece.time_s - piece.time_s[0])
    cut = roadfrf.estimate(piece, frf)
    x = whole.distance_m
    lo, hi = x[k.start + 1000], x[k.stop - 1 - 1000]  # 10 s from the cut's ends
    xc = cut.distance_m + x[k.start]
    ratios = []
    for a in np.arange(np.ceil(lo / 100.0) * 100.0, hi - 100.0, 100.0):  # 100 m segments
        mine = (xc >= a) & (xc < a + 100.0)
        theirs = (x >= a) & (x < a + 100.0)
        ratios.append(
            iri_overall(xc[mine], cut.elevation_m[mine])
            / iri_overall(x[theirs], whole.elevation_m[theirs])
        )
    assert len(ratios) >= 5
    assert np.max(np.abs(np.array(ratios) - 1.0)) < 0.02
