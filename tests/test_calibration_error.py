"""Tests of roadfrf.calibration.uncertainty: a half-car fit's covariance and its effect."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drives import road_drive
from roadfrf.assessment.intervals import iri_interval
from roadfrf.calibration.halfcar_fit import fit_halfcar, halfcar_from_theta
from roadfrf.calibration.passes import hump_data, quiet_noise_power
from roadfrf.calibration.uncertainty import ParameterCovariance, halfcar_covariance, halfcar_theta
from roadfrf.errors import FileFormatError, InputError
from roadfrf.estimation.blocks import invert_block
from roadfrf.estimation.calibration_modes import calibration_modes
from roadfrf.estimation.pipeline import estimate
from roadfrf.io.frffile import frf_to_json, load_frf, save_frf
from roadfrf.model.frf import FRF, ModelResponse
from roadfrf.model.vehicle import HalfCar
from roadfrf.simulation.recordings import simulate_hump

SENSORS = ("body", "rear_axle", "front_axle")
#: The paper's car per kg of body mass, as theta (the tyres' damping, zero, left out).
WELL_DETERMINED = [0, 1, 2, 3, 4, 5, 6, 7, 8, 11]

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("calibration_error")


@pytest.fixture(scope="module")
def car():
    return HalfCar.paper()


def _params(car: HalfCar) -> dict:
    return {name: float(getattr(car, name)) for name in car.__dataclass_fields__}


def _hump_tests(car: HalfCar, speeds_m_s, noise, seed) -> list:
    """Passes of a 2 cm x 0.5 m hump at 200 Hz, one per speed, settling 3 s."""
    return [
        simulate_hump(
            car,
            v,
            fs_hz=200.0,
            hump_height_m=0.02,
            hump_length_m=0.5,
            noise=noise,
            seed=seed,
            decay_s=3.0,
        )
        for v in speeds_m_s
    ]


def _halfcar_frf(theta, cov, wheelbase_m, sensors=SENSORS) -> FRF:
    """The half car of ``theta`` as a calibrated FRF carrying ``cov``."""
    model = ModelResponse(halfcar_from_theta(theta, wheelbase_m).matrices(), tuple(sensors))
    covariance = None if cov is None else ParameterCovariance("halfcar", theta, cov)
    return FRF(sensors, wheelbase_m, "halfcar", (0.05, 50.0), model, covariance=covariance)


def test_theta_of_a_half_car_gives_it_back(car):
    theta = halfcar_theta(_params(car), car.wheelbase_m)
    back = halfcar_from_theta(theta, car.wheelbase_m)
    for name in ("pitch_inertia_kg_m2", "rear_spring_n_m", "front_tyre_n_m", "rear_damper_n_s_m"):
        assert_allclose(getattr(back, name), getattr(car, name) / car.body_mass_kg, rtol=1e-12)
    assert_allclose(back.rear_distance_m, car.rear_distance_m, rtol=1e-12)


def test_covariance_matches_the_spread_of_fits_over_noise_seeds(car):
    """Six noise seeds of three hump passes: the fits' errors against the true car.

    Over the ten well-determined parameters the squared Mahalanobis distance
    of each fit from the truth, by the covariance of that fit, is chi^2 with
    10 degrees of freedom when the covariance is right; summed over 6 seeds,
    chi^2 with 60, whose 99.9 % range is 0.51 to 1.71 times 60. The test
    allows 0.5 to 2 (a covariance off by a factor 2 in variance fails it).
    The fits start from the true car's natural frequencies (the modal fit
    that would give them is slow and not what is tested).
    """
    truth = halfcar_theta(_params(car), car.wheelbase_m)[WELL_DETERMINED]
    poles_hz, damping = [0.78, 0.97, 7.4, 9.0], [0.4, 0.5, 0.3, 0.35]
    d2, sds = [], []
    for seed in range(6):
        rng = np.random.default_rng(100 + seed)
        tests = _hump_tests(car, (15.0, 11.0, 5.0), 0.05, rng)
        data = hump_data(tests, wheelbase_m=car.wheelbase_m, hump_height_m=0.02, hump_length_m=0.5)
        sigma = np.sqrt(quiet_noise_power(tests, data, 0.5).mean(axis=0)[:, 0] / data.n_fft)
        band = (data.freq_hz > 0.05) & (data.freq_hz <= 50.0)
        _, info = fit_halfcar(data, band, sigma, poles_hz, damping)
        cov = halfcar_covariance(data, band, sigma, info)
        err = cov.theta[WELL_DETERMINED] - truth
        sub = cov.covariance[np.ix_(WELL_DETERMINED, WELL_DETERMINED)]
        d2.append(float(err @ np.linalg.solve(sub, err)))
        sds.append(np.sqrt(np.diag(sub)))
    ratio = np.sum(d2) / (6 * len(WELL_DETERMINED))
    assert 0.5 < ratio < 2.0, (ratio, d2)
    assert np.all(np.std(sds, axis=0) < 0.3 * np.mean(sds, axis=0))  # each fit says the same


def test_halfcar_covariance_scales_with_the_noise_left(car):
    """Doubling the noise doubles each standard deviation (the residual scales the covariance)."""
    rng = np.random.default_rng(7)
    clean = _hump_tests(car, (15.0, 5.0), 0.0, 0)
    data0 = hump_data(clean, wheelbase_m=car.wheelbase_m, hump_height_m=0.02, hump_length_m=0.5)
    H = ModelResponse(car.matrices(), SENSORS).response(data0.freq_hz)
    data0 = dataclasses.replace(data0, Y=np.einsum("qcf,tcf->tqf", H, data0.R))  # exact, no noise
    noise = 1e-3 * (rng.standard_normal(data0.Y.shape) + 1j * rng.standard_normal(data0.Y.shape))
    band = (data0.freq_hz > 0.05) & (data0.freq_hz <= 50.0)
    info = {"half_car_per_unit_body_mass": _params(car)}
    sigma = np.ones(3)
    one = halfcar_covariance(dataclasses.replace(data0, Y=data0.Y + noise), band, sigma, info)
    two = halfcar_covariance(dataclasses.replace(data0, Y=data0.Y + 2 * noise), band, sigma, info)
    top = np.max(np.abs(one.covariance))  # the tyres' damping, none, has rounding only
    assert_allclose(two.covariance, 4 * one.covariance, rtol=1e-6, atol=1e-9 * top)
    held = halfcar_covariance(
        dataclasses.replace(data0, Y=data0.Y + noise),
        band,
        sigma,
        {**info, "fixed": {"rear_tyre_n_m": 300.0}},
    )
    assert held.covariance[5, 5] == 0.0 and np.all(held.covariance[5] == 0.0)


def test_parameter_covariance_refuses_what_is_no_covariance():
    theta = np.zeros(12)
    with pytest.raises(InputError, match="semi-definite"):
        ParameterCovariance("halfcar", theta, -np.eye(12))
    with pytest.raises(InputError, match="symmetric"):
        ParameterCovariance("halfcar", theta, np.triu(np.ones((12, 12))))
    with pytest.raises(InputError, match="12 parameters"):
        ParameterCovariance("halfcar", np.zeros(3), np.eye(3))
    with pytest.raises(InputError, match="unknown"):
        ParameterCovariance("quartercar", theta, np.eye(12))
    cov = np.diag([4.0, 1.0] + [0.0] * 10)
    d = ParameterCovariance("halfcar", theta, cov).directions()
    assert d.shape == (2, 12)
    assert_allclose(d.T @ d, cov, atol=1e-15)


@pytest.fixture(scope="module")
def drive(car):
    d = road_drive(car, "B", 400.0, road_seed=3, seed=4, noise=0.05)
    return d.recording, d.truth


@pytest.fixture(scope="module")
def calibrated(car):
    """The true car as a calibrated FRF with a covariance of 1 % per parameter."""
    theta = halfcar_theta(_params(car), car.wheelbase_m)
    theta[9:11] = np.log(1e-3)  # tyres' damping: none to speak of, but a derivative
    cov = np.diag(np.full(12, 0.01**2))
    return _halfcar_frf(theta, cov, car.wheelbase_m), _halfcar_frf(theta, None, car.wheelbase_m)


def test_modes_are_the_change_of_the_estimate_under_a_changed_frf(drive, calibrated, car):
    """``Delta r_k`` against the estimate made with the FRF moved along ``d_k`` (finite difference).

    The estimate with ``H + e dH_k`` differs from the one with ``H`` by
    ``-e K dH_k R`` to first order, ``e`` times the mode; away from the
    record's ends they agree to a few percent.
    """
    rec, _ = drive
    frf, _ = calibrated
    y = rec.matrix(SENSORS)
    elevation, inv = invert_block(y, rec.fs_hz, 10.0, frf, SENSORS)
    modes = calibration_modes(inv, frf, SENSORS, 10.0, rec.fs_hz, y.shape[1])
    d = frf.covariance.directions()
    assert modes.shape == (d.shape[0], y.shape[1])
    e = 0.05
    for k in (0, 5):
        moved = _halfcar_frf(frf.covariance.theta + e * d[k], None, car.wheelbase_m)
        changed, _ = invert_block(
            y, rec.fs_hz, 10.0, moved, SENSORS, noise_std_m_s2=inv.noise_std_m_s2
        )
        diff = (changed - elevation) / e
        mid = slice(y.shape[1] // 5, -y.shape[1] // 5)
        corr = np.corrcoef(diff[mid], modes[k, mid])[0, 1]
        assert corr > 0.95, (k, corr)
        assert_allclose(np.std(modes[k, mid]), np.std(diff[mid]), rtol=0.1)


def test_posterior_with_a_covariance_is_wider_than_without(drive, calibrated):
    rec, _ = drive
    with_cov, without = calibrated
    p1 = estimate(rec, with_cov, sensors=SENSORS)
    p0 = estimate(rec, without, sensors=SENSORS)
    assert p0.posterior.calibration_modes_m is None
    assert p1.posterior.calibration_modes_m.shape[0] == 12
    assert_allclose(p1.elevation_m, p0.elevation_m, rtol=0, atol=0)  # the estimate is the same
    assert np.all(p1.elevation_std_m > p0.elevation_std_m)
    lo1, hi1, v1 = iri_interval(p1.distance_m, p1.posterior, n_draws=100, seed=2)
    lo0, hi0, v0 = iri_interval(p0.distance_m, p0.posterior, n_draws=100, seed=2)
    assert np.all(np.std(v1, axis=0) > 1.2 * np.std(v0, axis=0))
    assert np.all(hi1 - lo1 > hi0 - lo0)
    # Without modes the draws are the noise's alone, to the bit.
    bare = dataclasses.replace(p1.posterior, calibration_modes_m=None)
    assert np.array_equal(bare.draw(5, 1), p0.posterior.draw(5, 1))


def test_a_zero_covariance_changes_nothing(drive, car):
    rec, _ = drive
    theta = halfcar_theta(_params(car), car.wheelbase_m)
    zero = _halfcar_frf(theta, np.zeros((12, 12)), car.wheelbase_m)
    none = _halfcar_frf(theta, None, car.wheelbase_m)
    a = estimate(rec, zero, sensors=SENSORS).posterior
    b = estimate(rec, none, sensors=SENSORS).posterior
    assert a.calibration_modes_m is None
    assert np.array_equal(a.draw(4, 3), b.draw(4, 3))


def test_frf_file_keeps_the_covariance_and_reads_old_files(calibrated, tmp_path):
    frf, bare = calibrated
    path = tmp_path / "car.frf"
    save_frf(path, frf)
    back = load_frf(path)
    assert np.array_equal(back.covariance.covariance, frf.covariance.covariance)
    assert np.array_equal(back.covariance.theta, frf.covariance.theta)
    doc = json.loads(path.read_text())
    assert doc["version"] == 1 and doc["calibration_covariance"]["parametrisation"] == "halfcar"
    old = tmp_path / "old.frf"
    old.write_text(frf_to_json(bare))
    assert "calibration_covariance" not in json.loads(old.read_text())
    assert load_frf(old).covariance is None


def test_frf_file_refuses_a_bad_or_foreign_covariance(calibrated, tmp_path):
    frf, _ = calibrated
    doc = json.loads(frf_to_json(frf))
    bad = json.loads(json.dumps(doc))
    bad["calibration_covariance"]["covariance"]["values"][0] = -1.0
    (tmp_path / "bad.frf").write_text(json.dumps(bad))
    with pytest.raises(FileFormatError, match="bad.frf: corrupt FRF file"):
        load_frf(tmp_path / "bad.frf")
    foreign = json.loads(json.dumps(doc))
    foreign["calibration_covariance"]["theta"][3] += 0.1  # another car's springs
    (tmp_path / "foreign.frf").write_text(json.dumps(foreign))
    with pytest.raises(FileFormatError, match="do not give its model's response"):
        load_frf(tmp_path / "foreign.frf")


def test_estimate_report_from_a_file_with_a_covariance_is_wider(
    drive, calibrated, tmp_path, capsys
):
    """``roadfrf estimate --report`` reads the covariance from the FRF file: wider intervals."""
    from roadfrf.cli.main import main
    from roadfrf.io.tables import write_recording

    rec, _ = drive
    path = tmp_path / "drive.csv"
    write_recording(path, rec)
    widths = []
    for name, frf in zip(("with", "without"), calibrated, strict=True):
        frf_path, report = tmp_path / f"{name}.frf", tmp_path / f"{name}_iri.csv"
        save_frf(frf_path, frf)
        argv = ["estimate", str(path), "--frf", str(frf_path), "--out", str(tmp_path / "p.csv")]
        assert main([*argv, "--report", str(report), "--draws", "50"]) == 0
        table = np.genfromtxt(report, delimiter=",", names=True, dtype=None, encoding="utf-8")
        widths.append(table["iri_high"] - table["iri_low"])
    capsys.readouterr()
    assert np.all(widths[0] > widths[1])


def test_calibrate_gives_the_half_car_its_covariance(car, tmp_path):
    """The default method's FRF carries its fit's covariance, through the FRF file."""
    from roadfrf.calibration.dispatch import calibrate

    rng = np.random.default_rng(11)
    tests = _hump_tests(car, (15.0, 11.0, 5.0), 0.05, rng)
    frf = calibrate(tests, wheelbase_m=car.wheelbase_m, hump_height_m=0.02, hump_length_m=0.5)
    assert frf.method == "halfcar" and frf.covariance is not None
    sd = np.sqrt(np.diag(frf.covariance.covariance))[WELL_DETERMINED]
    assert np.all((sd > 1e-4) & (sd < 0.1))  # the per-mille to per-cent a 5 % noise leaves
    save_frf(tmp_path / "car.frf", frf)
    back = load_frf(tmp_path / "car.frf").covariance
    assert np.array_equal(back.covariance, frf.covariance.covariance)
    modal = calibrate(
        tests, wheelbase_m=car.wheelbase_m, hump_height_m=0.02, hump_length_m=0.5, method="modal"
    )
    assert modal.covariance is None  # only the half car's fit gives one
