"""Varying speed as one inverse problem in distance (roadfrf.estimation.spatial).

References: the simulated truth (roadfrf's simulator, the paper's half car on
ISO 8608 roads), its IRI per segment (roadfrf.iri), and the constant-speed
Wiener filter of roadfrf.estimation.kernel on the same record. Tolerances: the
issues' 10 % IRI per segment; at constant speed the two inversions solve
the same problem with different road spectra (a power law against the
smoothed data), so their band errors agree within 25 %.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drives import road_drive
from roadfrf.assessment.accuracy import EVALUATION_BAND_M, relative_error
from roadfrf.assessment.roughness import iri
from roadfrf.errors import InputError
from roadfrf.estimation.pipeline import estimate
from roadfrf.estimation.spatial import RoadPrior, invert_spatial, road_prior
from roadfrf.io.tables import read_recording, write_recording
from roadfrf.model.frf import model_frf
from roadfrf.model.vehicle import HalfCar
from roadfrf.records import Recording

FS = 100.0
SENSORS = ("body", "rear_axle", "front_axle")

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("spatial")


@pytest.fixture(scope="module")
def car():
    return HalfCar.paper()


@pytest.fixture(scope="module")
def exact(car):
    return model_frf(car.matrices(), car.wheelbase_m)


def _drive(car, speed, end_speed=None, length=300.0, seed=11):
    """Class C road drawn from ``seed``, 5 % noise drawn from ``seed + 1``."""
    d = road_drive(
        car, "C", length, road_seed=seed, seed=seed + 1,
        speed_m_s=speed, end_speed_m_s=end_speed, noise=0.05, fs_hz=FS,
    )  # fmt: skip
    return d.recording, d.truth


@pytest.fixture(scope="module")
def braking(car):
    return _drive(car, 12.0, 2.0)


def _iri_per_50_m(distance_m, elevation_m):
    return iri(distance_m, elevation_m, segment_m=50.0).iri_m_km


@pytest.mark.parametrize("sensors", [SENSORS, ("body",)], ids=["three sensors", "body only"])
def test_a_car_braking_to_2_m_s_gives_iri_per_50_m_within_10_percent(braking, exact, sensors):
    rec, truth = braking
    profile = estimate(rec, exact, sensors=sensors)
    assert profile.diagnostics.method == "spatial"
    ours = _iri_per_50_m(profile.distance_m, profile.elevation_m)
    true = _iri_per_50_m(truth.distance_m, truth.elevation_m)
    assert_allclose(ours, true, rtol=0.10)


def test_a_record_cut_mid_drive_is_not_said_to_be_tapered(braking, exact):
    """The ends are modelled, not tapered: the diagnostics must not claim a taper."""
    rec, _ = braking
    k = slice(500, 3500)  # moving at both ends
    cut = Recording(rec.time_s[k], {c: x[k] for c, x in rec.channels.items()}, rec.speed_m_s[k])
    profile = estimate(cut, exact)
    assert profile.diagnostics.method == "spatial"
    assert not any("tapered" in w for w in profile.diagnostics.warnings)
    offline = estimate(Recording(cut.time_s, cut.channels, np.full(3000, 8.0)), exact)
    assert any("tapered" in w for w in offline.diagnostics.warnings)  # the check still sees it


def test_at_constant_speed_it_matches_the_wiener_filter(car, exact):
    rec, truth = _drive(car, 10.0, length=400.0)
    a = rec.matrix(SENSORS)
    spatial = invert_spatial(a, FS, rec.speed_m_s, exact, SENSORS).elevation_m
    wiener = estimate(rec, exact).elevation_m
    band = dict(fs_hz=FS, speed_m_s=10.0, band_m=EVALUATION_BAND_M, drop_s=10.0)
    e_spatial = relative_error(spatial, truth.elevation_m, **band)
    e_wiener = relative_error(wiener, truth.elevation_m, **band)
    assert e_spatial < 1.25 * e_wiener and e_spatial < 0.1


def test_samples_not_measured_are_left_out(braking, exact):
    """Garbage marked as not measured changes nothing; used as data, it spoils the road."""
    rec, truth = braking
    a = rec.matrix(SENSORS)
    bridged = a.copy()
    k = slice(1500, 1530)  # 0.3 s bridged by straight lines, as an import does
    for row in bridged:
        row[k] = np.linspace(row[k.start - 1], row[k.stop], k.stop - k.start)
    measured = np.ones(a.shape[1], dtype=bool)
    measured[k.start - 10 : k.stop + 10] = False
    v = rec.speed_m_s
    kept = invert_spatial(bridged, FS, v, exact, SENSORS, measured=measured).elevation_m
    clean = invert_spatial(a, FS, v, exact, SENSORS, measured=measured).elevation_m
    used = invert_spatial(bridged, FS, v, exact, SENSORS).elevation_m
    assert_allclose(kept, clean, rtol=0, atol=1e-9)
    near = slice(k.start - 300, k.stop + 300)

    def _rms(x):
        return float(np.sqrt(np.mean(x[near] ** 2)))

    assert _rms(used - truth.elevation_m) > 1.5 * _rms(kept - truth.elevation_m)


def test_bridged_intervals_reach_the_estimate_through_the_file(tmp_path, braking, exact):
    rec, _ = braking
    marked = Recording(
        rec.time_s, rec.channels, rec.speed_m_s, source=rec.source, bridged_s=((15.0, 15.3),)
    )
    write_recording(tmp_path / "drive.csv", marked)
    back = read_recording(tmp_path / "drive.csv")
    assert back.bridged_s == ((15.0, 15.3),)
    assert not back.measured(0.1)[np.searchsorted(back.time_s, 15.35)]
    assert back.measured(0.1).sum() == back.time_s.size - 51  # 14.9 s to 15.4 s
    profile = estimate(back, exact)
    assert profile.diagnostics.method == "spatial" and not profile.diagnostics.warnings


def test_a_constant_speed_record_with_bridged_samples_says_it_used_them(car, exact):
    rec, _ = _drive(car, 10.0, length=300.0)
    marked = Recording(rec.time_s, rec.channels, rec.speed_m_s, bridged_s=((10.0, 10.2),))
    profile = estimate(marked, exact)
    assert profile.diagnostics.method == "offline"
    assert any("used as measured" in w for w in profile.diagnostics.warnings)


def test_a_malformed_bridged_comment_is_refused(tmp_path, braking):
    rec, _ = braking
    write_recording(tmp_path / "drive.csv", rec, comments=["bridged (s): 12.0 to 13.0"])
    with pytest.raises(InputError, match="drive.csv.*bridged.*start-end"):
        read_recording(tmp_path / "drive.csv")


def test_the_prior_is_the_roads_power_law(braking, exact):
    rec, _ = braking
    a = rec.matrix(SENSORS)
    prior = road_prior(a, FS, rec.speed_m_s, exact, SENSORS, np.full(3, 0.01))
    # ISO 8608 class C: G_d(0.1 cycles/m) = 256e-6 m^3 (a factor 2 either way), w = 2
    assert 128e-6 < prior.psd_m3 < 512e-6 and 1.6 < prior.exponent < 2.4
    assert RoadPrior(1e-4, 2.0).psd(0.0) == RoadPrior(1e-4, 2.0).psd(0.01)


def test_a_drive_without_road_is_refused(exact):
    n = 3000
    rng = np.random.default_rng(3)
    noise = 1e-3 * rng.standard_normal((3, n))
    with pytest.raises(InputError, match="no road above its noise"):
        road_prior(noise, FS, np.linspace(12, 3, n), exact, SENSORS, np.full(3, 1e-3))
