"""Moving stretches of a drive with stops, and one profile over them (roadfrf.estimation.stretches).

References: the estimate's own length rule (max(10 s, 20 x 0.7 m / v),
roadfrf.estimate); the trapezoidal travel of roadfrf.records.travel_m; the
IRI of each stretch by roadfrf.iri. Exact comparisons where the result is
a rearrangement of its inputs.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from roadfrf.assessment.roughness import iri
from roadfrf.assessment.stretches import stretch_iri
from roadfrf.errors import InputError
from roadfrf.estimation.stretches import (
    MIN_SPEED_M_S,
    finite_runs,
    join_profiles,
    min_stretch_s,
    moving_stretches,
    sub_recording,
)
from roadfrf.records import Diagnostics, Profile, Recording, travel_m

FS = 100.0


def _speed():
    """30 s at 10 m/s, a stop of 20 s, 5 s at 3 m/s (too short), 40 s at 8 m/s, reversing 12 s."""
    parts = [(30, 10.0), (20, 0.0), (5, 3.0), (3, 0.0), (40, 8.0), (2, 0.0), (12, -1.5)]
    v = np.concatenate([np.full(int(d * FS), s) for d, s in parts])
    return np.arange(v.size) / FS, v


def test_moving_stretches_follow_the_speed():
    t, v = _speed()
    stretches = moving_stretches(t, v)
    assert stretches == [slice(0, 3000), slice(5800, 9800)]
    # reversing at 1.5 m/s for 12 s: too slow for 2 m/s, moving for 1 m/s (9.3 s needed)
    slow = moving_stretches(t, v, min_speed_m_s=1.0)
    assert slow[-1] == slice(10000, 11200) and np.all(v[slow[-1]] < 0)


def test_the_length_rule_is_the_estimates():
    assert min_stretch_s(10.0) == 10.0
    assert_allclose(min_stretch_s(1.0), 14.0)
    t = np.arange(0, 13.0, 0.01)
    crawl = np.full(t.size, 1.05)  # 20 * 0.7 / 1.05 = 13.3 s needed; 12.99 s there
    assert moving_stretches(t, crawl, min_speed_m_s=1.0) == []
    assert moving_stretches(t, np.full(t.size, 1.2), min_speed_m_s=1.0) == [slice(0, t.size)]
    assert moving_stretches(t, crawl, min_speed_m_s=1.0, min_duration_s=5.0) == [slice(0, t.size)]
    assert MIN_SPEED_M_S == 2.0
    with pytest.raises(InputError, match="min_speed_m_s"):
        moving_stretches(t, t, min_speed_m_s=0.0)


def _drive():
    t, v = _speed()
    rng = np.random.default_rng(0)
    lat = 48.0 + np.cumsum(np.abs(v)) * 1e-7
    rec = Recording(
        t, {"body": rng.normal(size=t.size)}, v, source="drive.csv", lat_deg=lat, lon_deg=lat * 0
    )
    return rec


def test_join_profiles_puts_stretches_on_one_distance_axis():
    rec = _drive()
    stretches = moving_stretches(rec.time_s, rec.speed_m_s)
    profiles = []
    for k, sl in enumerate(stretches):
        part = sub_recording(rec, sl)
        assert_array_equal(part.lat_deg, rec.lat_deg[sl])
        diag = Diagnostics(method="windows", speeds_m_s=[k + 1.0], windows=2, warnings=[f"w{k}"])
        profiles.append(
            Profile(
                part.time_s,
                travel_m(part.time_s, part.speed_m_s),
                np.full(part.time_s.size, k + 1.0),
                diagnostics=diag,
            )  # fmt: skip
        )
    joined = join_profiles(rec, stretches, profiles)
    assert_allclose(joined.distance_m, travel_m(rec.time_s, rec.speed_m_s))
    assert_array_equal(joined.elevation_m[stretches[1]], 2.0)
    assert np.isnan(joined.elevation_m[3000:5800]).all()
    assert_array_equal(joined.lat_deg, rec.lat_deg)
    d = joined.diagnostics
    assert d.speeds_m_s == (1.0, 2.0) and d.windows == 4
    assert d.settings["stretches_s"] == [[0.0, 29.99], [58.0, 97.99]]
    assert d.warnings[:2] == ("w0", "w1") and "2 stretches" in d.warnings[2]
    with pytest.raises(InputError, match="one each"):
        join_profiles(rec, stretches, profiles[:1])


def test_stretch_iri_never_straddles_a_stop():
    x = np.arange(0, 800, 0.05)
    rng = np.random.default_rng(1)
    z = np.cumsum(rng.normal(0, 2e-4, x.size))
    z_gap = z.copy()
    z_gap[(x > 330) & (x < 345)] = np.nan
    report = stretch_iri(x, z_gap, segment_m=100)
    assert np.isnan(report.iri_m_km).sum() == 1
    gap = int(np.flatnonzero(np.isnan(report.iri_m_km))[0])
    first, second = np.isfinite(z_gap) & (x < 340), np.isfinite(z_gap) & (x > 340)
    before, after = iri(x[first], z[first]), iri(x[second], z[second])
    assert_allclose(report.iri_m_km[:gap], before.iri_m_km, rtol=1e-12)
    assert_allclose(report.iri_m_km[gap + 1 :], after.iri_m_km, rtol=1e-12)
    assert report.ride_category[gap] == "no data"
    assert_allclose(report.start_m[gap + 1], x[second][0])
    whole = stretch_iri(x, z)  # no stop: exactly roadfrf.iri
    assert_allclose(whole.iri_m_km, iri(x, z).iri_m_km, rtol=0)


def test_finite_runs():
    assert finite_runs([np.nan, 1, 2, np.nan, 3, np.nan, 4, 5, 6]) == [slice(1, 3), slice(6, 9)]
