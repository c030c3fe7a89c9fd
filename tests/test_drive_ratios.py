"""Road-free channel ratios of a drive, and hump passes timed with the half car."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drives import road_drive
from roadfrf.calibration.dispatch import fit_passes
from roadfrf.calibration.drive_ratios import RATIO_WINDOW_S, channel_ratios
from roadfrf.calibration.passes import HumpPass, pass_data, quiet_noise_power
from roadfrf.model.frf import output_frf
from roadfrf.model.hump_shapes import CosineHump
from roadfrf.model.vehicle import HalfCar
from roadfrf.simulation.recordings import simulate_hump

CAR = HalfCar.paper()


def _drive(road_class: str, noise: float):
    """800 m at 10 m/s over a road of ``road_class`` drawn from seed 11, noise's seed 12."""
    return road_drive(CAR, road_class, 800.0, road_seed=11, seed=12, noise=noise).recording


@pytest.fixture(scope="module")
def drive():
    return _drive("A", noise=0.05)


def _ratios(rec):
    return channel_ratios(rec, rec.sensors, wheelbase_m=CAR.wheelbase_m, speeds_m_s=rec.speed_m_s)


def _chi2(ratios, car) -> float:
    """Mean squared normalised residual per complex bin of ``car``'s FRF on ``ratios``."""
    e = ratios.residual(output_frf(car.matrices(), ratios.freq_hz, ratios.sensors))
    return float(np.sum(e**2) / (e.size / 2))


def test_the_exact_car_explains_the_ratios_and_a_wrong_one_does_not(drive):
    ratios = _ratios(drive)
    assert ratios is not None
    assert_allclose(ratios.speeds_m_s, [10.0], rtol=1e-9)
    exact = _chi2(ratios, CAR)
    # Each bin's residual is a cross-spectrum over its standard error: about
    # one per complex bin for the true car (overlapping windows add a little).
    assert 0.5 < exact < 3.0
    softer = replace(CAR, rear_damper_n_s_m=0.7 * CAR.rear_damper_n_s_m)
    assert _chi2(ratios, softer) > 3 * exact


def test_the_ratios_do_not_depend_on_the_road():
    """Class A and class C roads (a rougher road, another draw) give the same ratios."""
    smooth, rough = _ratios(_drive("A", noise=0.0)), _ratios(_drive("C", noise=0.0))
    used = (smooth.scale > 0) & (rough.scale > 0)
    rho_smooth = smooth.S_ik[used] / smooth.S_jk[used]
    rho_rough = rough.S_ik[used] / rough.S_jk[used]
    # Noise-free records: only the windows' leakage separates them.
    assert np.median(np.abs(rho_rough / rho_smooth - 1)) < 0.01


def test_ratios_need_the_three_channels_and_a_steady_speed(drive):
    short = {c: drive.channels[c] for c in ("body", "front_axle")}
    assert (
        channel_ratios(
            replace(drive, channels=short),
            ["body", "front_axle"],
            wheelbase_m=CAR.wheelbase_m,
            speeds_m_s=drive.speed_m_s,
        )
        is None
    )
    # A speed changing by 10 % per window: no window holds the front-rear delay.
    n = drive.time_s.size
    ramp = 10.0 * np.exp(np.arange(n) / (RATIO_WINDOW_S * drive.fs_hz) * np.log(1.1))
    assert (
        channel_ratios(drive, drive.sensors, wheelbase_m=CAR.wheelbase_m, speeds_m_s=ramp) is None
    )


def test_the_half_car_times_the_passes_it_is_fitted_to():
    """Hump tests said to start 1.3 ms late, 0.4 ms early: the joint fit finds both."""
    hump = CosineHump(0.02, 0.5)
    speeds = (15.0, 7.0)
    recs = [simulate_hump(CAR, v, decay_s=3.0, noise=0.05, seed=k) for k, v in enumerate(speeds)]
    wrong_s = np.array([1.3e-3, -0.4e-3])
    passes = [
        HumpPass(r, dt, v, CAR.wheelbase_m / v, v)
        for r, v, dt in zip(recs, speeds, wrong_s, strict=True)
    ]
    data = pass_data(passes, wheelbase_m=CAR.wheelbase_m, shape=hump, sensors=recs[0].sensors)
    noise = quiet_noise_power(recs, data, hump.length_m)
    frf = fit_passes(
        data, noise, method="halfcar", shape=hump, names=["a", "b"], delays=True, force=True
    )
    assert frf.method == "halfcar"
    # The record is earlier than said by the error: a negative delay.
    assert_allclose(frf.info.halfcar["delays_s"], -wrong_s, atol=5e-5)
    f = np.linspace(0.2, 30.0, 600)
    exact = output_frf(CAR.matrices(), f)
    assert np.linalg.norm(frf.response(f) - exact) / np.linalg.norm(exact) < 0.01
    assert frf.info.verdict["accepted"]
