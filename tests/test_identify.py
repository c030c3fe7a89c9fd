"""FRF identification from hump tests (roadfrf.calibration: dispatch, halfcar_fit)."""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np
import pytest
from numpy.testing import assert_allclose

import roadfrf
from drives import road_drive
from roadfrf.calibration.dispatch import (
    ModalFit,
    calibrate,
    direct_frf,
    fit_modal,
    hump_data,
    shape_update,
)
from roadfrf.errors import InputError
from roadfrf.io.frffile import load_frf, save_frf
from roadfrf.model.frf import hermite_basis, output_frf
from roadfrf.model.vehicle import HalfCar
from roadfrf.simulation.recordings import simulate_hump

# The tests share the module's fixtures (the hump tests and the half car's fit):
# one xdist group, one worker computes them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("identify")

GEOMETRY = dict(wheelbase_m=3.2, hump_height_m=0.02, hump_length_m=0.5)
#: method.md section 2: damped poles |s| / 2 pi (Hz) and damping ratios of the paper's car.
REFERENCE_POLES_HZ = [0.8043, 1.0263, 7.0503, 8.6425]
REFERENCE_DAMPING = [0.4714, 0.5998, 0.3048, 0.3709]


def _humps(car, speeds, noise, seed=3):
    seeds = np.random.SeedSequence(seed).spawn(len(speeds))
    return [
        simulate_hump(car, v, noise=noise, seed=np.random.default_rng(s))
        for v, s in zip(speeds, seeds, strict=True)
    ]


@pytest.fixture(scope="module")
def clean_humps():
    return _humps(HalfCar.paper(), (20, 11, -3), noise=0.0)


@pytest.fixture(scope="module")
def noisy_two_speeds():
    return _humps(HalfCar.paper(), (15, 11), noise=0.05)


@pytest.fixture(scope="module")
def halfcar_frf(noisy_two_speeds):
    return calibrate(noisy_two_speeds, **GEOMETRY)


def _rel(H, ref):
    return np.linalg.norm(H - ref) / np.linalg.norm(ref)


def test_direct_frf_recovers_the_exact_frf_from_clean_humps(clean_humps, paper_car):
    # Noise-free tests at three speeds determine H wherever the humps carry
    # energy: 1-20 Hz here (a 0.5 m hump at 20 m/s has its first null at 40 Hz).
    data = hump_data(clean_humps, **GEOMETRY)
    H = direct_frf(data.Y, data.R)
    band = (data.freq_hz > 1) & (data.freq_hz < 20)
    exact = output_frf(paper_car, data.freq_hz[band])
    assert _rel(H[..., band], exact) < 1e-3


def test_direct_frf_is_equation_20_where_r_rh_is_invertible():
    rng = np.random.default_rng(0)
    Y = rng.normal(size=(4, 3, 5)) + 1j * rng.normal(size=(4, 3, 5))
    R = rng.normal(size=(4, 2, 5)) + 1j * rng.normal(size=(4, 2, 5))
    H = direct_frf(Y, R)
    for k in range(5):
        Yk, Rk = Y[..., k].T, R[..., k].T  # (q, tests), (2, tests)
        eq20 = Yk @ Rk.conj().T @ np.linalg.inv(Rk @ Rk.conj().T)
        assert_allclose(H[..., k], eq20, rtol=1e-12, atol=1e-12)


def test_shape_update_fits_a_smooth_curve_and_drops_singular_data():
    # A C1 cubic spline on the nodes is reproduced exactly; a few wild points
    # (the paper's "singular data") are rejected by the halving threshold.
    f = np.linspace(0.0, 40.0, 801)
    nodes = np.linspace(0.0, 40.0, 81)
    truth = np.sin(f / 6.0) * 100 + 1j * np.cos(f / 9.0) * 50
    h = truth.copy()
    h[[100, 300, 500]] += 5e3
    fitted = shape_update(f, h.reshape(1, 1, -1), band_hz=(0.0, 40.0), n_segments=80)
    out = fitted.response(f)[0, 0]
    assert np.max(np.abs(out - truth)[f > 0]) < 0.5  # of curves of amplitude 50-100
    assert hermite_basis(f, nodes).shape == (f.size, 2 * nodes.size)


def test_halfcar_from_two_noisy_speeds_is_within_two_percent(halfcar_frf, paper_car):
    # Case 5 of the paper's Table 3 (15 and 11 m/s), 5 % noise.
    assert halfcar_frf.method == "halfcar"
    f = np.linspace(0.2, 30.0, 2000)
    assert _rel(halfcar_frf.response(f), output_frf(paper_car, f)) < 0.02


def test_halfcar_respects_the_quasi_static_limit(halfcar_frf):
    # As w -> 0 the acceleration FRF tends to -w^2 K^-1 Kt: bounce (e2, e1)/L,
    # each axle on its own contact (method.md section 8).
    f = np.array([1e-3])
    w2 = (2 * np.pi * f) ** 2
    static = -halfcar_frf.response(f)[..., 0] / w2
    assert_allclose(static[1:], [[1, 0], [0, 1]], atol=1e-6)
    assert_allclose(static[0].sum(), 1.0, atol=1e-6)
    assert_allclose(static[0], [0.5, 0.5], atol=0.02)  # e1 = e2 on the paper's car


def test_modal_fit_from_clean_humps_is_exact(clean_humps, paper_car):
    frf = calibrate(clean_humps, **GEOMETRY, method="modal")
    f = np.linspace(0.2, 30.0, 2000)
    assert _rel(frf.response(f), output_frf(paper_car, f)) < 2e-3
    # method.md's reference poles; the bounce mode (damping 0.47) is so broad
    # that the simulator's 1e-4 discretisation error moves it by 0.4 %.
    assert_allclose(sorted(frf.info.poles_hz), REFERENCE_POLES_HZ, rtol=5e-3)


def test_fit_modal_returns_a_frozen_result_with_the_modes(clean_humps):
    # One start near the truth and one refit keep this fast; clean data make it exact.
    data = hump_data(clean_humps, **GEOMETRY)
    fit = fit_modal(data, starts=[((0.8, 1.0, 7.0, 8.6), (0.4, 0.5, 0.3, 0.3))], rounds=1)
    assert isinstance(fit, ModalFit)
    with pytest.raises(dataclasses.FrozenInstanceError):
        fit.cost = 0.0
    assert fit.noise_std_m_s2.shape == (len(data.sensors),)
    assert fit.in_band.shape == data.freq_hz.shape and fit.in_band.dtype == bool
    assert list(fit.poles_hz) == sorted(fit.poles_hz)
    assert_allclose(fit.poles_hz, np.abs(fit.model.poles_rad_s) / (2 * np.pi), rtol=1e-15)
    # The simulator's discretisation moves the broad bounce mode by 0.41 % in
    # frequency and 0.40 % in damping (measured); the others are within 1e-4.
    assert_allclose(fit.poles_hz, REFERENCE_POLES_HZ, rtol=6e-3)
    assert_allclose(fit.damping_ratio, REFERENCE_DAMPING, rtol=6e-3)


@pytest.mark.parametrize("name", ["n_modes", "rounds"])
def test_fit_modal_refuses_a_count_below_one(clean_humps, name):
    data = hump_data(clean_humps, **GEOMETRY)
    with pytest.raises(InputError, match=f"^{name} = 0 ") as info:
        fit_modal(data, **{name: 0})
    assert info.value.parameter == name


def test_calibrated_frf_round_trips_through_its_file(halfcar_frf, tmp_path):
    path = tmp_path / "car.frf"
    save_frf(path, halfcar_frf)
    again = load_frf(path)
    f = np.linspace(0.1, 40.0, 50)
    assert again.method == halfcar_frf.method and again.sensors == halfcar_frf.sensors
    assert np.array_equal(again.response(f), halfcar_frf.response(f))


def test_every_method_needs_two_distinct_speeds(clean_humps):
    for method in ("direct", "shape", "modal", "halfcar"):
        with pytest.raises(InputError, match="two or more distinct speeds"):
            calibrate([clean_humps[0], clean_humps[0]], **GEOMETRY, method=method)


@pytest.mark.parametrize("name", ["wheelbase_m", "hump_height_m", "hump_length_m"])
@pytest.mark.parametrize("value", [0.0, -1.0, np.nan, np.inf])
def test_bad_geometry_names_the_parameter(clean_humps, name, value):
    # The message names the Python parameter, never a command-line option;
    # ``parameter`` lets the command line show its own option name instead.
    with pytest.raises(InputError, match=f"^{name} = ") as info:
        calibrate(clean_humps, **{**GEOMETRY, name: value})
    assert info.value.parameter == name
    assert "--" not in str(info.value)


def test_mismatched_sensors_unknown_method_and_no_recordings_are_input_errors(clean_humps):
    other = simulate_hump(HalfCar.paper(), 7.0, noise=0.0, sensors=("body", "rear_axle"))
    with pytest.raises(InputError, match="same sensors") as info:
        calibrate(clean_humps + [other], **GEOMETRY)
    assert info.value.parameter is None  # the files disagree; no one argument is at fault
    with pytest.raises(InputError, match="method='magic' is unknown; allowed: halfcar") as info:
        calibrate(clean_humps, **GEOMETRY, method="magic")
    assert info.value.parameter == "method"
    with pytest.raises(InputError, match="^recordings is empty") as info:
        calibrate([], **GEOMETRY)
    assert info.value.parameter == "recordings"


def test_sensors_must_be_channels_of_every_recording(clean_humps):
    data = hump_data(clean_humps, **GEOMETRY, sensors=["rear_axle", "body"])
    assert data.sensors == ("rear_axle", "body") and data.Y.shape[1] == 2
    with pytest.raises(InputError, match="no channel 'roof'") as info:
        hump_data(clean_humps, **GEOMETRY, sensors=["body", "roof"])
    assert info.value.parameter == "sensors"
    with pytest.raises(InputError, match="^sensors is empty") as info:
        hump_data(clean_humps, **GEOMETRY, sensors=[])
    assert info.value.parameter == "sensors"


def _handed_to(monkeypatch, module, name: str):
    """``module.name``, and the list of its calls from now on as (bound arguments, what it
    returned)."""
    real = getattr(module, name)
    signature = inspect.signature(real)
    calls = []

    def spy(*args, **kwargs):
        out = real(*args, **kwargs)
        bound = signature.bind(*args, **kwargs)
        bound.apply_defaults()
        calls.append((bound.arguments, out))
        return out

    monkeypatch.setattr(module, name, spy)
    return real, calls


def _bound(function, *args, **kwargs) -> dict:
    bound = inspect.signature(function).bind(*args, **kwargs)
    bound.apply_defaults()
    return bound.arguments


def _same_arguments(got: dict, expected: dict) -> None:
    assert got.keys() == expected.keys()
    for key, value in expected.items():
        if isinstance(value, (list, tuple)):
            assert len(got[key]) == len(value) and all(
                a is b for a, b in zip(got[key], value, strict=True)
            ), key
        elif isinstance(value, (float, str, bool, type(None))):
            assert got[key] == value and type(got[key]) is type(value), key
        else:
            assert got[key] is value, key


def test_one_calibrate_for_every_source(monkeypatch):
    # roadfrf.calibrate hands hump tests, a drive over humps and a drive over a
    # profiled road to the calibration that fits each: the same FRF as the
    # specific function gives, and options of another source refused. Two hump
    # tests, the fewest a fit takes: the dispatch does not depend on how many.
    # The specific function is not run a second time on the same input: it is
    # deterministic, so its FRF is the one roadfrf.calibrate returns when it was
    # handed the same arguments (every one, defaults included) and that FRF came
    # back unchanged.
    from roadfrf.calibration import dispatch, reference

    car = HalfCar.paper()
    humps = [simulate_hump(car, v, fs_hz=200.0, seed=k) for k, v in enumerate((20.0, 11.0))]
    geometry = dict(wheelbase_m=car.wheelbase_m, hump_height_m=0.02, hump_length_m=0.5)
    specific, calls = _handed_to(monkeypatch, dispatch, "calibrate")
    a = roadfrf.calibrate(humps, **geometry)
    assert len(calls) == 1 and calls[0][1] is a
    _same_arguments(calls[0][0], _bound(specific, humps, **geometry))
    f = np.linspace(0.2, 30.0, 200)
    assert a.info.verdict["accepted"] and a.response(f).shape == (3, 2, f.size)
    drive, truth, _ = road_drive(car, "A", 240.0, road_length_m=250.0, road_seed=11, seed=12)
    profile = (truth.distance_m, truth.elevation_m)
    specific, calls = _handed_to(monkeypatch, reference, "calibrate_reference")
    got = roadfrf.calibrate(
        drive, wheelbase_m=car.wheelbase_m, source="reference", reference_profile=profile
    )
    assert len(calls) == 1 and calls[0][1] is got
    _same_arguments(
        calls[0][0],
        _bound(specific, drive, *profile, wheelbase_m=car.wheelbase_m),
    )
    with pytest.raises(InputError, match="source='bump' is unknown; allowed: humps, drive"):
        roadfrf.calibrate(humps, source="bump", **geometry)
    with pytest.raises(InputError, match="reference_profile is for a drive"):
        roadfrf.calibrate(humps, reference_profile=profile, **geometry)
    with pytest.raises(InputError, match="needs reference_profile"):
        roadfrf.calibrate(drive, wheelbase_m=car.wheelbase_m, source="reference")
    with pytest.raises(InputError, match="takes one drive; 2 recordings"):
        roadfrf.calibrate(humps, source="drive", **geometry)
