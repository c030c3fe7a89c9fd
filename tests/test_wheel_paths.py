"""Two wheel paths with a full car: the q x p kernel, the estimate, its files and its IRI.

The kernel (roadfrf.estimation.tracks) is checked against the one-track
kernel it generalises (p = 1 gives roadfrf.estimation.kernel's Wiener filter to
rounding) and against a decoupled closed form; the estimate on a short
simulated drive must recover two different roads, each path closer to its
own truth than to the other's. Tolerances of the estimate are 1.5 times the
worst band error over five seeds (measured 0.042 to 0.105 on 300 m of
class B at 10 m/s, 200 Hz, exact FRF); the test runs seed 1.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import roadfrf
from roadfrf.assessment.accuracy import EVALUATION_BAND_M, relative_error
from roadfrf.assessment.iri_paths import INTERVAL_COLUMNS, iri_wheel_paths
from roadfrf.cli.main import main
from roadfrf.errors import FileFormatError, InputError
from roadfrf.estimation.blocks import invert_block
from roadfrf.estimation.kernel import invert_track
from roadfrf.estimation.stretches import join_profiles
from roadfrf.estimation.tracks import (
    invert_tracks,
    multichannel_wiener,
    noise_from_tracks,
    wheel_path_frf,
)
from roadfrf.io.frffile import load_frf, save_frf
from roadfrf.io.tables import write_recording
from roadfrf.model.contacts import track_map, tracks_frf
from roadfrf.model.frf import model_frf, time_shift_frf
from roadfrf.model.roads import iso8608_road
from roadfrf.model.vehicle import FullCar, HalfCar
from roadfrf.records import Profile, Recording
from roadfrf.simulation.fullcar import simulate_fullcar_drive, two_track_roads
from roadfrf.simulation.recordings import simulate_drive

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("wheel_paths")

CAR = FullCar()
FS_HZ = 200.0
SPEED_M_S = 10.0
FRF_FULL = model_frf(CAR.matrices(), CAR.wheelbase_m)
PROFILE_HEADER = "time,distance,left,right"
IRI_HEADER = "start,end,iri_left,iri_right,mri,iso8608_class,iso8608_from,gd_n0,ride"


@pytest.fixture(scope="module")
def drive():
    left, right = two_track_roads("B", road_length_m=320.0, seed=1)
    rec, truth = simulate_fullcar_drive(
        CAR, left, right, road_length_m=300.0, speed_m_s=SPEED_M_S, fs_hz=FS_HZ, seed=11
    )
    return rec, truth


def _band_error(est, truth):
    return relative_error(
        est, truth, fs_hz=FS_HZ, speed_m_s=SPEED_M_S, band_m=EVALUATION_BAND_M, drop_s=10.0
    )


# --------------------------------------------------------------------------
# the kernel


def test_one_track_is_the_one_track_kernel():
    rng = np.random.default_rng(0)
    q, nf, n = 3, 64, 5000.0
    H1 = rng.standard_normal((q, nf)) + 1j * rng.standard_normal((q, nf))
    Y = rng.standard_normal((q, nf)) + 1j * rng.standard_normal((q, nf))
    sigma = np.array([0.5, 1.0, 2.0])
    S = rng.uniform(0.1, 10.0, nf) * n
    f = np.arange(1, nf + 1) * 0.1
    one = invert_track(Y, H1, f, n, sigma, road_psd=S)
    multi = invert_tracks(Y, H1[:, None, :], f, n, sigma, road_psd=S[None, None, :])
    assert_allclose(multi.R[0], one.R1, rtol=1e-12, atol=1e-12 * np.abs(one.R1).max())


def test_multichannel_wiener_decouples_for_diagonal_information():
    # G and S diagonal: each track is its own scalar Wiener filter,
    # R_k = S_k b_k / (S_k g_k + n), P_k = n S_k / (S_k g_k + n).
    g = np.array([[2.0, 5.0], [0.5, 1.0]])  # (nf, p)
    S_diag = np.array([[3.0, 0.0], [7.0, 1.0]])
    b = np.array([[1.0 + 1j, -2.0], [0.3j, 4.0]])
    n = 10.0
    G = np.stack([np.diag(x) for x in g]).astype(complex)
    S = np.moveaxis(np.stack([np.diag(x) for x in S_diag]), 0, -1)
    R, P = multichannel_wiener(G, b, S, n)
    assert_allclose(R.T, S_diag * b / (S_diag * g + n), rtol=1e-13)
    assert_allclose(np.einsum("kkf->fk", P).real, n * S_diag / (S_diag * g + n), rtol=1e-13)


def test_noise_from_tracks_finds_each_channels_noise():
    rng = np.random.default_rng(3)
    f = np.linspace(0.5, 30.0, 4000)
    sensors = FRF_FULL.sensors
    A = wheel_path_frf(FRF_FULL.response(f, sensors), f, CAR.wheelbase_m, SPEED_M_S)
    n = 8000.0
    R = (rng.standard_normal((2, f.size)) + 1j * rng.standard_normal((2, f.size))) * 1e-3
    sigma = np.linspace(0.02, 0.5, len(sensors))
    noise = (
        (
            rng.standard_normal((len(sensors), f.size))
            + 1j * rng.standard_normal((len(sensors), f.size))
        )
        * np.sqrt(n / 2)
        * sigma[:, None]
    )
    Y = np.einsum("qpf,pf->qf", A, R) + noise
    assert_allclose(noise_from_tracks(Y, A, n), sigma, rtol=0.05)
    with pytest.raises(InputError, match="more channels than tracks"):
        noise_from_tracks(Y[:2], A[:2], n)


# --------------------------------------------------------------------------
# the estimate


def test_estimate_recovers_two_different_roads(drive):
    rec, truth = drive
    profile = roadfrf.estimate(rec, FRF_FULL)
    assert profile.is_two_track and profile.diagnostics.form == "wheel-paths"
    assert_allclose(profile.elevation_m, 0.5 * (profile.left_m + profile.right_m), rtol=1e-15)
    eps_left = _band_error(profile.left_m, truth.left_m)
    eps_right = _band_error(profile.right_m, truth.right_m)
    assert eps_left < 0.16 and eps_right < 0.16
    # Each estimate belongs to its own path, not the other one.
    assert _band_error(profile.left_m, truth.right_m) > 5 * eps_left
    assert _band_error(profile.right_m, truth.left_m) > 5 * eps_right
    noise = profile.diagnostics.noise_std_m_s2
    assert set(noise) == set(rec.sensors)


def test_estimate_of_a_cut_record_tapers_its_moving_ends(drive):
    rec, truth = drive
    sl = slice(int(5 * FS_HZ), int(28 * FS_HZ))
    cut = Recording(
        rec.time_s[sl] - rec.time_s[sl][0],
        {k: v[sl] for k, v in rec.channels.items()},
        rec.speed_m_s[sl],
    )
    profile = roadfrf.estimate(cut, FRF_FULL)
    assert any("tapered" in w for w in profile.diagnostics.warnings)
    # Judged in the middle, away from the tapers: each path near its own truth.
    for est, true in ((profile.left_m, truth.left_m[sl]), (profile.right_m, truth.right_m[sl])):
        assert _band_error(est[200:-200], true[200:-200]) < 0.3


def test_stretches_join_two_paths():
    t = np.arange(10.0)
    rec = Recording(t, {"body": np.zeros(10)}, np.full(10, 2.0))
    parts = [slice(0, 4), slice(6, 10)]
    profiles = [Profile.two_track(t[sl], 2 * t[sl], t[sl], -t[sl]) for sl in parts]
    joined = join_profiles(rec, parts, profiles)
    assert joined.is_two_track
    assert_allclose(joined.left_m[[0, 3, 6, 9]], [0, 3, 6, 9])
    assert np.all(np.isnan(joined.right_m[4:6])) and joined.right_m[9] == -9


# --------------------------------------------------------------------------
# files and the command line


def test_full_car_frf_file_round_trip(tmp_path):
    path = tmp_path / "full.frf"
    save_frf(path, FRF_FULL)
    doc = json.loads(path.read_text(encoding="utf-8"))
    assert doc["version"] == 2 and doc["contacts"] == list(FRF_FULL.contacts)
    back = load_frf(path)
    f = np.linspace(0.3, 40.0, 50)
    assert back.contacts == FRF_FULL.contacts and back.sensors == FRF_FULL.sensors
    assert np.array_equal(back.response(f), FRF_FULL.response(f))
    doc["contacts"] = ["rear", "front"]  # the matrices have four contacts
    path.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(FileFormatError, match="corrupt FRF file"):
        load_frf(path)


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory, drive):
    tmp = tmp_path_factory.mktemp("wheel_paths")
    rec, _ = drive
    paths = {k: tmp / k for k in ("drive.csv", "car.frf", "profile.csv", "iri.csv", "iri2.csv")}
    write_recording(paths["drive.csv"], rec)
    save_frf(paths["car.frf"], FRF_FULL)
    argv = ["estimate", str(paths["drive.csv"]), "--frf", str(paths["car.frf"])]
    assert main([*argv, "--out", str(paths["profile.csv"]), "--report", str(paths["iri.csv"])]) == 0
    assert main(["iri", str(paths["profile.csv"]), "--out", str(paths["iri2.csv"])]) == 0
    return paths


def test_cli_profile_and_iri_columns(cli_run):
    profile = cli_run["profile.csv"].read_text().splitlines()
    assert profile[0] == PROFILE_HEADER
    report = cli_run["iri2.csv"].read_text().splitlines()  # roadfrf iri: no posterior
    assert report[0] == IRI_HEADER
    # roadfrf iri of the two-path profile gives the report estimate wrote (to the CSV's digits).
    a = np.genfromtxt(cli_run["iri.csv"], delimiter=",", names=True, dtype=None, encoding="utf-8")
    b = np.genfromtxt(cli_run["iri2.csv"], delimiter=",", names=True, dtype=None, encoding="utf-8")
    for name in ("start", "end", "iri_left", "iri_right", "mri"):
        assert_allclose(a[name], b[name], rtol=1e-8)
    assert list(a["ride"]) == list(b["ride"])
    assert_allclose(a["mri"], 0.5 * (a["iri_left"] + a["iri_right"]), rtol=1e-9)


def test_iri_of_two_paths_is_the_one_track_iri_of_each():
    x = np.arange(0.0, 250.0, 0.05)
    left = iso8608_road("B", road_length_m=260.0, seed=2).sample(0.0, 0.05, x.size)
    right = iso8608_road("C", road_length_m=260.0, seed=3).sample(0.0, 0.05, x.size)
    report = iri_wheel_paths(x, left, right, segment_m=100.0)
    one_l, one_r = roadfrf.iri(x, left), roadfrf.iri(x, right)
    assert_allclose(report.iri_left_m_km, one_l.iri_m_km, rtol=0, atol=0)
    assert_allclose(report.iri_right_m_km, one_r.iri_m_km, rtol=0, atol=0)
    assert_allclose(report.mri_m_km, 0.5 * (one_l.iri_m_km + one_r.iri_m_km), rtol=1e-15)
    assert report.ride_category == roadfrf.assessment.roughness.ride_category(report.mri_m_km)
    assert list(report.columns()) == IRI_HEADER.split(",")
    with pytest.raises(InputError, match="different samples"):
        iri_wheel_paths(x, np.where(x < 50, np.nan, left), right)


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("roadfrf: error:"), err
    assert "Traceback" not in err[0]
    return err[0]


def test_cli_full_car_frf_with_half_car_sensors(cli_run, tmp_path, capsys):
    road = iso8608_road("A", road_length_m=320.0, seed=4)
    rec, _ = simulate_drive(
        HalfCar(), road, road_length_m=300.0, speed_m_s=SPEED_M_S, fs_hz=FS_HZ, seed=5
    )
    write_recording(tmp_path / "half.csv", rec)
    out = tmp_path / "p.csv"
    argv = ["estimate", str(tmp_path / "half.csv"), "--frf", str(cli_run["car.frf"])]
    assert main([*argv, "--out", str(out)]) == 2
    assert "half car" in _one_error_line(capsys)
    assert not out.exists()


@pytest.mark.parametrize(
    "extra, word",
    [
        (["--sensors", "body,body_left"], "at least 3"),
        (["--online"], "offline"),
        (["--form", "two-track"], "--form"),
        (["--regularization", "tikhonov"], "Wiener"),
    ],
)
def test_cli_full_car_bad_options(cli_run, tmp_path, capsys, extra, word):
    out = tmp_path / "p.csv"
    argv = ["estimate", str(cli_run["drive.csv"]), "--frf", str(cli_run["car.frf"]), *extra]
    assert main([*argv, "--out", str(out)]) == 2
    assert word in _one_error_line(capsys)
    assert not out.exists()


def test_missing_sensor_column(drive, tmp_path, capsys):
    rec, _ = drive
    kept = {k: v for k, v in rec.channels.items() if k != "front_left_axle"}
    write_recording(tmp_path / "d.csv", Recording(rec.time_s, kept, rec.speed_m_s))
    save_frf(tmp_path / "car.frf", FRF_FULL)
    argv = ["estimate", str(tmp_path / "d.csv"), "--frf", str(tmp_path / "car.frf")]
    assert (
        main(
            [
                *argv,
                "--sensors",
                "body,front_left_axle,rear_left_axle",
                "--out",
                str(tmp_path / "p.csv"),
            ]
        )
        == 2
    )
    assert "front_left_axle" in _one_error_line(capsys)


def test_varying_speed_in_windows():
    # Measured 0.057 to 0.094 over five seeds (500 m of class B, 8 to 14 m/s, 200 Hz).
    left, right = two_track_roads("B", road_length_m=520.0, seed=1)
    rec, truth = simulate_fullcar_drive(
        CAR,
        left,
        right,
        road_length_m=500.0,
        speed_m_s=8.0,
        end_speed_m_s=14.0,
        fs_hz=FS_HZ,
        seed=11,
    )
    profile = roadfrf.estimate(rec, FRF_FULL)
    assert profile.diagnostics.method == "windows" and profile.diagnostics.windows > 2
    for est, true in ((profile.left_m, truth.left_m), (profile.right_m, truth.right_m)):
        eps = relative_error(
            est,
            true,
            fs_hz=FS_HZ,
            band_m=EVALUATION_BAND_M,
            drop_s=10.0,
            distance_m=truth.distance_m,
        )
        assert eps < 0.14


def test_half_car_recording_with_a_full_car_frf_is_refused(drive):
    rec, _ = drive
    half = Recording(rec.time_s, {"body": rec.channels["body"]}, rec.speed_m_s)
    with pytest.raises(InputError, match="half car"):
        roadfrf.estimate(half, FRF_FULL)


def test_two_path_profile_to_pandas(drive):
    pytest.importorskip("pandas")
    rec, truth = drive
    assert list(truth.to_pandas().columns) == PROFILE_HEADER.split(",")
    x = truth.distance_m
    report = iri_wheel_paths(x, truth.left_m, truth.right_m)
    assert list(report.to_pandas().columns) == IRI_HEADER.split(",")


def test_drive_with_a_stop_is_estimated_stretch_by_stretch(tmp_path):
    left, right = two_track_roads("B", road_length_m=320.0, seed=1)
    kwargs = dict(road_length_m=300.0, speed_m_s=SPEED_M_S, fs_hz=FS_HZ)
    a, _ = simulate_fullcar_drive(CAR, left, right, seed=2, **kwargs)
    b, _ = simulate_fullcar_drive(CAR, right, left, seed=3, **kwargs)
    stop = int(10 * FS_HZ)
    rng = np.random.default_rng(0)
    channels = {
        k: np.concatenate([a.channels[k], 0.01 * rng.standard_normal(stop), b.channels[k]])
        for k in a.sensors
    }
    speed = np.concatenate([a.speed_m_s, np.zeros(stop), b.speed_m_s])
    rec = Recording(np.arange(speed.size) / FS_HZ, channels, speed)
    profile = roadfrf.estimate(rec, FRF_FULL)
    assert profile.is_two_track
    still = speed == 0
    assert np.all(np.isnan(profile.left_m[still])) and np.all(np.isnan(profile.right_m[still]))
    assert np.all(np.isfinite(profile.left_m[~still]))
    report = iri_wheel_paths(profile.distance_m, profile.left_m, profile.right_m)
    assert np.sum(np.isnan(report.mri_m_km)) == 1  # the row over the stop
    assert "no data" in report.ride_category


def _two_track_posterior(n=4000, dx=0.05):
    """Two paths of flat error spectra 2e-7 and 1e-7 with a cross-spectrum -1e-7."""
    from roadfrf.estimation.posterior import Posterior

    k = np.linspace(0.02, 1.4, 200)
    g_l, g_r, g_lr = np.full(k.size, 2e-7), np.full(k.size, 1e-7), np.full(k.size, -1e-7 + 0j)
    G = np.array([[g_l, g_lr], [np.conj(g_lr), g_r]])
    return Posterior(np.zeros((2, n)), dx, k, G), k, (g_l, g_r, g_lr)


def test_joint_draws_have_the_posterior_covariance():
    # Draws of two paths from a flat error spectrum with a given cross-spectrum:
    # each path's variance integral G dn, and their correlation Re G_lr / sqrt(G_ll G_rr).
    post, k, (g_l, g_r, _) = _two_track_posterior()
    d = post.draw(400, seed=3)
    assert d.shape == (400, 2, 4000) and post.n_tracks == 2
    var = np.trapezoid(g_l, k), np.trapezoid(g_r, k)
    assert_allclose(d[:, 0].var(), var[0], rtol=0.05)
    assert_allclose(d[:, 1].var(), var[1], rtol=0.05)
    corr = np.mean(d[:, 0] * d[:, 1]) / np.sqrt(d[:, 0].var() * d[:, 1].var())
    assert_allclose(corr, -1e-7 / np.sqrt(2e-7 * 1e-7), atol=0.03)
    assert_allclose(post.std_m**2, var, rtol=1e-12)
    # The mean of the two paths: its own error spectrum (G_ll + G_rr + 2 Re G_lr) / 4.
    mean = post.averaged()
    assert_allclose(mean.std_m**2, 0.25 * (var[0] + var[1] - 2 * 1e-7 * 1.38), rtol=1e-9)
    assert np.array_equal(post.draw(5, seed=9), post.draw(5, seed=9))
    # Each path's marginal is a one-track posterior of its diagonal spectrum.
    assert_allclose(post.track(1).error_psd_m2_cyc_m, g_r, rtol=0)


def test_wheel_paths_posterior_is_a_deprecated_alias():
    # The former two-path class builds the one posterior, warns, and still
    # answers its former names the former way.
    from roadfrf.estimation.posterior import Posterior
    from roadfrf.estimation.posterior_paths import WheelPathsPosterior

    post, k, (g_l, g_r, g_lr) = _two_track_posterior()
    with pytest.warns(DeprecationWarning, match="WheelPathsPosterior"):
        old = WheelPathsPosterior(
            left=Posterior(np.zeros(4000), 0.05, k, g_l),
            right=Posterior(np.zeros(4000), 0.05, k, g_r),
            cross_psd_m2_cyc_m=g_lr,
        )
    assert isinstance(old, Posterior) and isinstance(post, WheelPathsPosterior)
    assert not isinstance(post.track(0), WheelPathsPosterior)
    assert np.array_equal(old.draw(4, seed=2), post.draw(4, seed=2))
    with pytest.warns(DeprecationWarning, match="draw_paths"):
        paths = old.draw_paths(4, seed=2)
    assert np.array_equal(paths, np.moveaxis(post.draw(4, seed=2), 1, 0))
    with pytest.warns(DeprecationWarning, match="averaged"):
        assert old.mean.std_m == post.averaged().std_m


def test_three_tracks_draw_with_their_covariance():
    # p = 3: the column-by-column Cholesky gives each pair its correlation,
    # and a track the data tie to another (a singular G) draws without failing.
    from roadfrf.estimation.posterior import Posterior

    k = np.linspace(0.02, 1.4, 100)
    A = np.array([[1.0, 1.0], [1.0, 0.0], [1.0, 0.5]])
    C = A @ A.T * 1e-7  # rank 2: the third track is a mix of the other two
    G = C[:, :, None] * np.ones(k.size)
    post = Posterior(np.zeros((3, 3000)), 0.05, k, G.astype(complex))
    d = post.draw(300, seed=5)
    cov = np.einsum("din,djn->ij", d, d) / (d.shape[0] * d.shape[2])
    assert np.all(np.isfinite(d))
    assert_allclose(cov, C * np.trapezoid(np.ones(k.size), k), rtol=0.06, atol=3e-10)


def test_cli_report_has_ordered_two_path_intervals(cli_run):
    # roadfrf estimate --report: each path's and MRI's 90 % interval beside its value.
    header = cli_run["iri.csv"].read_text().splitlines()[0].split(",")
    assert header == [*IRI_HEADER.split(",")[:5], *INTERVAL_COLUMNS, *IRI_HEADER.split(",")[5:]]
    a = np.genfromtxt(cli_run["iri.csv"], delimiter=",", names=True, dtype=None, encoding="utf-8")
    for name in ("iri_left", "iri_right", "mri"):
        low, value, high = a[f"{name}_low"], a[name], a[f"{name}_high"]
        assert np.all(np.isfinite(low)) and np.all(low <= value) and np.all(value <= high)
        assert np.all(low < high)


def test_two_path_interval_columns(drive):
    from roadfrf.assessment.intervals import with_wheel_paths_interval
    from roadfrf.estimation.wheel_paths import estimate_wheel_paths

    rec, truth = drive
    paths, _, posterior = estimate_wheel_paths(
        rec.matrix(), FS_HZ, rec.speed_m_s, FRF_FULL, rec.sensors
    )
    attached = roadfrf.estimate(rec, FRF_FULL).posterior  # the profile carries the same
    assert np.array_equal(attached.draw(3, seed=4), posterior.draw(3, seed=4))
    report = iri_wheel_paths(truth.distance_m, paths[0], paths[1])
    report = with_wheel_paths_interval(report, truth.distance_m, posterior, n_draws=20)
    names = list(report.columns())
    assert names == [
        "start",
        "end",
        "iri_left",
        "iri_right",
        "mri",
        "iri_left_low",
        "iri_left_high",
        "iri_right_low",
        "iri_right_high",
        "mri_low",
        "mri_high",
        "iso8608_class",
        "iso8608_from",
        "gd_n0",
        "ride",
    ]
    cols = report.columns()
    for name in ("iri_left", "iri_right", "mri"):
        assert np.all(np.array(cols[f"{name}_low"]) < np.array(cols[f"{name}_high"]))
    assert np.all(report.left.iri_low_m_km < report.left.iri_high_m_km)
    assert_allclose(report.iri_low_m_km, cols["mri_low"], rtol=0)


def test_noise_from_tracks_takes_a_bin_whose_sensors_do_not_tell_the_tracks_apart():
    # The body's three sensors alone (sensor case D) can see both wheel paths alike at
    # a frequency: that bin's normal matrix is singular. It then counts by its
    # pseudo-inverse, and the noise is what the other bins say (one of 4000 in a median).
    rng = np.random.default_rng(3)
    f = np.linspace(0.5, 30.0, 4000)
    sensors = ("body", "body_left", "body_right")
    A = wheel_path_frf(FRF_FULL.response(f, sensors), f, CAR.wheelbase_m, SPEED_M_S)
    A[:, 1, 1234] = A[:, 0, 1234]  # one bin: the two paths' columns equal
    n = 8000.0
    R = (rng.standard_normal((2, f.size)) + 1j * rng.standard_normal((2, f.size))) * 1e-3
    sigma = np.array([0.02, 0.05, 0.08])
    white = rng.standard_normal((3, f.size)) + 1j * rng.standard_normal((3, f.size))
    Y = np.einsum("qpf,pf->qf", A, R) + white * np.sqrt(n / 2) * sigma[:, None]
    found = noise_from_tracks(Y, A, n)
    keep = np.arange(f.size) != 1234
    assert_allclose(found, noise_from_tracks(Y[:, keep], A[..., keep], n), rtol=2e-3)


# --------------------------------------------------------------------------
# one estimate for any number of tracks


def test_the_track_map_of_one_road_is_the_time_shift_frf():
    car = HalfCar()
    frf = model_frf(car.matrices(), car.wheelbase_m)
    f = np.linspace(0.5, 30.0, 50)
    Hyr = frf.response(f)
    assert track_map(frf.contacts) == (("rear", (0, 1)),)
    A = tracks_frf(Hyr, f, frf.wheelbase_m, 12.0, frf.contacts)
    assert A.shape == (len(frf.sensors), 1, f.size)
    np.testing.assert_array_equal(A[:, 0], time_shift_frf(Hyr, f, frf.wheelbase_m, 12.0))
    full = tracks_frf(FRF_FULL.response(f), f, CAR.wheelbase_m, 12.0, FRF_FULL.contacts)
    np.testing.assert_array_equal(
        full, wheel_path_frf(FRF_FULL.response(f), f, CAR.wheelbase_m, 12.0)
    )
    assert [name for name, _ in track_map(FRF_FULL.contacts)] == ["left", "right"]


def test_a_full_car_block_is_the_one_track_block_with_two_roads(drive):
    # The same block preparation as one track: ends, bins, noise band, one FFT at rest.
    rec, _ = drive
    names = tuple(rec.sensors)
    paths, inv = invert_block(rec.matrix(names), FS_HZ, SPEED_M_S, FRF_FULL, names)
    assert paths.shape == (2, rec.time_s.size) and inv.R.shape[0] == 2
    assert inv.tapered_ends == (False, False)  # the simulated drive starts and ends at rest
    profile = roadfrf.estimate(rec, FRF_FULL)
    np.testing.assert_array_equal(profile.tracks_m, paths)
    sl = slice(int(5 * FS_HZ), int(28 * FS_HZ))
    _, cut = invert_block(rec.matrix(names)[:, sl], FS_HZ, SPEED_M_S, FRF_FULL, names)
    assert cut.tapered_ends == (True, True)


def test_a_profile_holds_its_tracks():
    t = np.arange(6.0)
    one = Profile(t, t, np.sin(t))
    assert one.tracks_m.shape == (1, 6) and one.paths == ("rear",) and not one.is_two_track
    assert one.left_m is None and one.right_m is None
    np.testing.assert_array_equal(one.elevation_m, np.sin(t))
    two = Profile(t, t, tracks_m=np.stack([t, -3 * t]))
    assert two.is_two_track and two.paths == ("left", "right")
    np.testing.assert_array_equal(two.elevation_m, -t)
    np.testing.assert_array_equal(two.right_m, -3 * t)
    moved = dataclasses.replace(two, lat_deg=t, lon_deg=t)
    np.testing.assert_array_equal(moved.tracks_m, two.tracks_m)
    with pytest.raises(InputError, match="not both"):
        Profile(t, t, t, tracks_m=np.stack([t, t]))
    with pytest.raises(InputError, match="same length"):
        Profile(t, t, tracks_m=np.zeros((2, 5)))
    with pytest.raises(InputError, match="3 tracks"):
        Profile(t, t, tracks_m=np.zeros((3, 6)))
