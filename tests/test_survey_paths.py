"""roadfrf survey with a full car: each wheel path rated, the pass's IRI their mean (MRI).

A small simulated survey of known truth: a left and a right ISO 8608 class B
path (independent, so that the IRI of their mean falls well short of the
MRI), three passes of about 600 m by a full car (roadfrf's FullCar, its
exact model FRF) at 10 to 15 m/s with a few per cent of speed change, each
from its own start within the first 20 m, at 100 Hz
(:func:`roadfrf.simulation.fullcar.simulate_fullcar_drive` on the paths shifted
to the pass's start); positions along a 500 m radius bend, fixes at 1 Hz
with 2 m of error per coordinate.
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("dask")
pytest.importorskip("folium")
pytest.importorskip("pyarrow")
pytest.importorskip("pyproj")

from roadfrf import FullCar, Recording, model_frf, save_frf  # noqa: E402
from roadfrf.io.tables import write_recording  # noqa: E402
from roadfrf.model.roads import RoadSeries  # noqa: E402
from roadfrf.simulation.fullcar import simulate_fullcar_drive, two_track_roads  # noqa: E402
from roadfrf.survey import run_survey, write_survey_files  # noqa: E402
from roadfrf.survey.aggregate import pass_segment_iri  # noqa: E402
from roadfrf.survey.align import GRID_STEP_M  # noqa: E402
from roadfrf.survey.core import WHEEL_PATH_COLUMNS, aggregate_passes  # noqa: E402
from roadfrf.survey.geometry import LocalPlane  # noqa: E402
from roadfrf.survey.outputs import survey_inputs  # noqa: E402

LENGTH_M = 600.0
RADIUS_M = 500.0

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("survey_paths")


def _shifted(road: RoadSeries, x0_m: float) -> RoadSeries:
    """The road seen from ``x0_m`` on: ``r'(x) = r(x + x0)``."""
    phase = road.phase_rad + 2 * np.pi * road.n_cycles_m * x0_m
    return RoadSeries(road.n_cycles_m, road.amplitude_m, phase)


def _full_car_survey(folder, *, n_passes: int = 3, seed: int = 5) -> dict:
    """Write a full car's drives with positions and its FRF; the true paths."""
    rng = np.random.default_rng(seed)
    car = FullCar()
    frf = folder / "fullcar.frf"
    save_frf(frf, model_frf(car.matrices(), car.wheelbase_m))
    left, right = two_track_roads("B", road_length_m=LENGTH_M + 100.0, seed=rng)
    plane = LocalPlane(47.0, 15.0)
    drives = []
    for k in range(n_passes):
        x0 = 0.0 if k == 0 else float(rng.uniform(0.0, 20.0))  # the first is the reference
        end = LENGTH_M - (0.0 if k == 0 else float(rng.uniform(0.0, 20.0)))
        speed = float(rng.uniform(10.0, 15.0))
        rec, truth = simulate_fullcar_drive(
            car,
            _shifted(left, x0),
            _shifted(right, x0),
            road_length_m=end - x0,
            speed_m_s=speed,
            end_speed_m_s=speed * float(rng.uniform(0.9, 1.1)),
            fs_hz=100.0,
            seed=rng,
        )
        chainage = x0 + truth.distance_m  # on the reference pass's, the line's, chainage
        t_fix = np.arange(0.0, rec.time_s[-1] + 1.0, 1.0)  # 1 Hz fixes
        c_fix = np.interp(t_fix, rec.time_s, chainage)
        x = RADIUS_M * np.sin(c_fix / RADIUS_M) + rng.normal(0.0, 2.0, t_fix.size)
        y = RADIUS_M * (1 - np.cos(c_fix / RADIUS_M)) + rng.normal(0.0, 2.0, t_fix.size)
        lon, lat = plane.to_lonlat(x, y)
        path = folder / f"full_{k + 1}.csv"
        write_recording(
            path,
            Recording(
                rec.time_s,
                rec.channels,
                rec.speed_m_s,
                source=f"full car pass {k + 1}",
                lat_deg=np.interp(rec.time_s, t_fix, lat),
                lon_deg=np.interp(rec.time_s, t_fix, lon),
            ),
        )
        drives.append(path)
    return {"drives": drives, "frf": frf, "left": left, "right": right}


@pytest.fixture(scope="module")
def full_survey(tmp_path_factory):
    """The full car's survey, its outputs and the true paths' IRI per segment."""
    folder = tmp_path_factory.mktemp("full_survey")
    sim = _full_car_survey(folder)
    result = run_survey(sim["drives"], frf=sim["frf"], scheduler="serial")
    out = folder / "out"
    write_survey_files(result, out, inputs=survey_inputs(result), road="two paths")
    edges = result.reference.edges_m
    c = np.arange(int(round(result.reference.line.length_m / GRID_STEP_M)) + 1) * GRID_STEP_M
    left, right = sim["left"].evaluate(c), sim["right"].evaluate(c)
    truth = {
        "left": pass_segment_iri(0, left, edges)[0],
        "right": pass_segment_iri(0, right, edges)[0],
        "mean profile": pass_segment_iri(0, 0.5 * (left + right), edges)[0],
    }
    return {"sim": sim, "result": result, "out": out, "truth": truth}


def test_a_full_car_pass_is_rated_per_wheel_path_and_its_iri_is_the_mri(full_survey):
    result = full_survey["result"]
    assert len(result.passes) == 3
    for p in result.passes:
        left, right = p.paths_iri_m_km["left"], p.paths_iri_m_km["right"]
        assert np.isfinite(left).sum() >= 3
        np.testing.assert_array_equal(np.isfinite(left), np.isfinite(right))
        # the pass's IRI is the MRI, (IRI_left + IRI_right) / 2, to the bit
        np.testing.assert_array_equal(p.iri_m_km, 0.5 * (left + right))
        assert np.all(np.isfinite(p.gd_n0_m3[np.isfinite(p.iri_m_km)]))


def test_each_path_is_trimmed_and_put_on_the_grid_as_the_mean_is(full_survey):
    """A pass's path IRI is its trusted path on the grid with the pass's alignment."""
    from roadfrf.estimation.pipeline import estimate
    from roadfrf.io.frffile import load_frf
    from roadfrf.io.tables import read_recording
    from roadfrf.survey.align import on_grid
    from roadfrf.survey.passes import trusted_elevation

    result = full_survey["result"]
    p = result.passes[1]  # placed by its positions and refined by the mean profile
    assert p.alignment.refined
    profile = estimate(read_recording(p.drive), load_frf(p.frf))
    assert profile.is_two_track
    for side in ("left", "right"):
        path = trusted_elevation(profile.time_s, getattr(profile, f"{side}_m"))
        first, grid = on_grid(profile.distance_m, path, p.alignment)
        iri, _ = pass_segment_iri(first, grid, result.reference.edges_m)
        np.testing.assert_array_equal(p.paths_iri_m_km[side], iri)


def test_the_survey_reports_each_path_and_the_mri_close_to_the_truth(full_survey):
    seg, truth = full_survey["result"].segments, full_survey["truth"]
    rated = seg["passes"] == 3
    assert rated.sum() >= 3
    # the survey's iri of full cars' passes is their MRI, statistic and interval
    for a, b in (("iri", "mri"), ("iri_low", "mri_low"), ("iri_high", "mri_high")):
        np.testing.assert_array_equal(seg[a], seg[b])
    # the mean over passes is linear: the segment's MRI is the mean of its paths' IRI
    np.testing.assert_allclose(seg["mri"], 0.5 * (seg["iri_left"] + seg["iri_right"]), rtol=1e-12)
    # Each path's IRI (mean of three passes) within 2 % of the true path's. Measured
    # over 40 seeds of this survey (320 segment paths): at most 0.87 % off (median
    # 0.17 %), each pass alone at most 1.3 %; 2 % leaves room for another BLAS's bits.
    for side in ("left", "right"):
        np.testing.assert_allclose(seg[f"iri_{side}"][rated], truth[side][rated], rtol=0.02)
        lo, hi = seg[f"iri_{side}_low"][rated], seg[f"iri_{side}_high"][rated]
        assert np.all(lo < seg[f"iri_{side}"][rated]) and np.all(seg[f"iri_{side}"][rated] < hi)
    true_mri = 0.5 * (truth["left"] + truth["right"])
    np.testing.assert_allclose(seg["iri"][rated], true_mri[rated], rtol=0.02)
    # what the survey used to rate, the IRI of the mean of the two paths, is far below
    # the MRI on independent paths (0.59 to 0.80 of it over those 40 seeds)
    assert np.all(truth["mean profile"][rated] < 0.85 * true_mri[rated])


def test_the_files_hold_each_path_and_the_mri(full_survey):
    import csv

    import pandas as pd
    import pyarrow.parquet as pq

    out, seg = full_survey["out"], full_survey["result"].segments
    table = pd.read_csv(out / "segments.csv")
    names = list(table.columns)
    at = names.index("iri_std") + 1
    assert names[at : at + len(WHEEL_PATH_COLUMNS)] == list(WHEEL_PATH_COLUMNS)
    j = int(np.flatnonzero(seg["passes"] == 3)[0])
    with open(out / "segments.csv", newline="", encoding="utf-8") as fh:
        row = list(csv.DictReader(fh))[j]
    parquet = pq.read_table(out / "segments.parquet").to_pandas()
    doc = json.loads((out / "segments.geojson").read_text(encoding="utf-8"))
    for name in WHEEL_PATH_COLUMNS:
        assert len(row[name].split(".")[1]) == len(row["iri"].split(".")[1]) == 4, name
        np.testing.assert_allclose(table[name], np.round(seg[name], 4), atol=1e-9, equal_nan=True)
        np.testing.assert_array_equal(parquet[name], np.round(seg[name], 4))
        geo = [f["properties"][name] for f in doc["features"]]
        assert geo == [round(float(v), 4) if np.isfinite(v) else None for v in seg[name]], name
    html = (out / "map.html").read_text(encoding="utf-8")
    line = (
        f"left {seg['iri_left'][j]:.2f}, right {seg['iri_right'][j]:.2f}, "
        f"MRI {seg['mri'][j]:.2f} m/km"
    )
    assert line in html


def test_a_mixed_fleet_gives_the_paths_and_the_mri_over_its_full_cars_alone(full_survey):
    result = full_survey["result"]
    passes = list(result.passes)
    # the last pass as a one-track pass would give it: an IRI, no paths
    one_track = replace(passes[-1], paths_iri_m_km=None, iri_m_km=passes[-1].iri_m_km + 1.0)
    mixed = aggregate_passes(result.reference, [*passes[:-1], one_track], result.segment_m)
    alone = aggregate_passes(result.reference, passes[:-1], result.segment_m)
    for name in WHEEL_PATH_COLUMNS:
        np.testing.assert_array_equal(mixed.segments[name], alone.segments[name])
    # iri is over every pass: the one-track pass counts with its IRI
    rated = mixed.segments["passes"] == 3
    np.testing.assert_allclose(
        mixed.segments["iri"][rated], result.segments["mri"][rated] + 1.0 / 3.0, rtol=1e-12
    )
    only_one_track = aggregate_passes(result.reference, [one_track], result.segment_m)
    assert not set(WHEEL_PATH_COLUMNS) & set(only_one_track.segments)
