"""roadfrf survey: passes on one reference line, per-segment IRI, outputs, engines, bad input.

A small simulated survey (roadfrf.survey.synthetic, roadfrf's own simulator):
four passes of about 600 m over one road with bends by three cars at
different speeds and start points, 3 m of wandering GPS error, one pass with
a stop, at 100 Hz. The heavier accuracy figures (twenty passes over 3 km) are
in benchmarks/bench_survey.py.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("dask")
pytest.importorskip("distributed")
pytest.importorskip("folium")
pytest.importorskip("pyproj")

from roadfrf.cli.main import main  # noqa: E402
from roadfrf.errors import InputError  # noqa: E402
from roadfrf.io.tables import read_recording, write_recording  # noqa: E402
from roadfrf.records import Recording, travel_m  # noqa: E402
from roadfrf.survey import run_survey, write_survey_files  # noqa: E402
from roadfrf.survey.aggregate import (  # noqa: E402
    pass_segment_iri,
    repeatability,
    segment_edges,
    segment_statistics,
)
from roadfrf.survey.align import GRID_STEP_M, band_pass, refine_by_profile  # noqa: E402
from roadfrf.survey.geometry import (  # noqa: E402
    LocalPlane,
    read_centreline,
    reference_from_centreline,
    reference_from_pass,
)
from roadfrf.survey.outputs import survey_inputs  # noqa: E402
from roadfrf.survey.synthetic import simulate_survey  # noqa: E402

OUTPUTS = (
    "segments.geojson",
    "segments.csv",
    "segments.parquet",
    "segments.kml",
    "segments.gpkg",
    "passes.csv",
    "repeatability.csv",
    "survey.json",
    "map.html",
    "map.png",
)

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("survey")


def _inputs(result, files) -> dict:
    return survey_inputs(result, frf_map=files["frf_map"])


@pytest.fixture(scope="module")
def survey(tmp_path_factory):
    """The simulated survey, its files, and its serial result and outputs."""
    folder = tmp_path_factory.mktemp("survey")
    sim = simulate_survey(4, length_m=600.0, stop_every=4, fs_hz=100.0, seed=7)
    files = sim.write(folder)
    result = run_survey(files["drives"], frf_map=files["frf_map"], scheduler="serial")
    out = folder / "serial"
    write_survey_files(result, out, inputs=_inputs(result, files), road="test road")
    return {"sim": sim, "files": files, "result": result, "out": out, "folder": folder}


def test_mean_iri_per_segment_close_to_the_true_roads(survey):
    sim, result = survey["sim"], survey["result"]
    edges = result.reference.edges_m
    start = sim.passes[0].start_m  # the reference line's chainage 0 on the true road
    n = int(round(result.reference.line.length_m / GRID_STEP_M)) + 1
    truth, _ = pass_segment_iri(0, sim.road.elevation_grid(start, GRID_STEP_M, n), edges)
    seg = result.segments
    rated = seg["passes"] >= 2
    assert rated.sum() >= 3  # the segments most passes cover whole
    # The target: the mean over passes within 3 % of the true road's IRI.
    np.testing.assert_allclose(seg["iri"][rated], truth[rated], rtol=0.03)
    assert set(seg["iso8608_class"][rated]) == {"B"}  # the simulated road's class


def test_every_pass_aligned_within_a_metre(survey):
    sim, result = survey["sim"], survey["result"]
    start = sim.passes[0].start_m
    for p, truth in zip(result.passes, sim.passes, strict=True):
        rec = read_recording(p.drive)
        d = travel_m(rec.time_s, rec.speed_m_s)
        error = p.alignment.chainage(d) - (truth.chainage_m - start)
        assert np.max(np.abs(error)) < 1.0, (p.drive, np.max(np.abs(error)))
    assert all(p.alignment.refined for p in result.passes[1:])


def test_geojson_is_valid_and_matches_the_csv(survey):
    import pandas as pd
    import pyarrow.parquet as pq

    doc = json.loads((survey["out"] / "segments.geojson").read_text(encoding="utf-8"))
    assert doc["type"] == "FeatureCollection"
    table = pd.read_csv(survey["out"] / "segments.csv")
    assert len(doc["features"]) == len(table) == survey["result"].segments["iri"].size
    keys = {"start_m", "end_m", "iri", "iri_low", "iri_high", "passes", "iso8608_class"}
    lat0, lon0 = survey["sim"].road.origin_deg
    previous_end = None
    for feature, (_, row) in zip(doc["features"], table.iterrows(), strict=True):
        assert feature["type"] == "Feature"
        geometry = feature["geometry"]
        assert geometry["type"] == "LineString" and len(geometry["coordinates"]) >= 2
        lon, lat = np.array(geometry["coordinates"]).T  # RFC 7946: [lon, lat]
        assert np.all(np.abs(lat - lat0) < 0.05) and np.all(np.abs(lon - lon0) < 0.05)
        if previous_end is not None:  # consecutive segments meet
            np.testing.assert_allclose(geometry["coordinates"][0], previous_end, atol=1e-7)
        previous_end = geometry["coordinates"][-1]
        props = feature["properties"]
        assert keys <= set(props)
        assert props["start_m"] == pytest.approx(row["start_m"], abs=1e-3)
        assert props["passes"] == row["passes"] == len(props["iri_passes"])
        if props["iri"] is None:
            assert np.isnan(row["iri"])
        else:
            assert props["iri"] == pytest.approx(row["iri"], abs=1e-4)
            assert props["iri_low"] is None or props["iri_low"] <= props["iri"]
    parquet = pq.read_table(survey["out"] / "segments.parquet").to_pandas()
    np.testing.assert_allclose(parquet["iri"], table["iri"], atol=1e-4, equal_nan=True)
    assert set(parquet["road"]) == {"test_road"}


def test_kml_and_geopackage_hold_the_segments_of_the_csv(survey):
    """Read back by GDAL's own KML and GeoPackage readers (pyogrio)."""
    import csv

    pyogrio = pytest.importorskip("pyogrio")
    from roadfrf.survey.gis import kml_colour
    from roadfrf.survey.webmap import iri_colour

    out = survey["out"]
    with open(out / "segments.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    doc = json.loads((out / "segments.geojson").read_text(encoding="utf-8"))
    for name in ("segments.kml", "segments.gpkg"):
        meta, _, geometry, fields = pyogrio.raw.read(out / name)
        table = dict(zip(meta["fields"], fields, strict=True))
        assert len(geometry) == len(rows), name
        for key in ("road", "direction", "iri", "passes", "iso8608_class"):
            read = ["" if v is None else str(v) for v in table[key]]
            if key == "iri":  # a number each file writes in its own digits
                read = ["" if v in ("", "nan") else f"{float(v):.4f}" for v in read]
            assert read == [r[key] for r in rows], (name, key)
        assert meta["crs"] == "EPSG:4326"
    import shapely

    lines = shapely.from_wkb(pyogrio.raw.read(out / "segments.gpkg")[2])
    for line, feature in zip(lines, doc["features"], strict=True):
        np.testing.assert_allclose(
            shapely.get_coordinates(line), feature["geometry"]["coordinates"], atol=1e-9
        )
    kml = (out / "segments.kml").read_text(encoding="utf-8")
    for r in rows:  # each segment's colour is the web map's for its IRI
        colour = kml_colour(iri_colour(float(r["iri"]) if r["iri"] else np.nan))
        assert f"<color>{colour}</color>" in kml
    assert kml.count("<Placemark") == len(rows) and "IRI per pass" in kml


def test_a_half_car_survey_has_no_wheel_path_columns(survey):
    """Half cars give one track: the pass's IRI is its IRI, no path or MRI column anywhere."""
    import pyarrow.parquet as pq

    from roadfrf.survey.core import WHEEL_PATH_COLUMNS

    result, out = survey["result"], survey["out"]
    assert all(p.paths_iri_m_km is None for p in result.passes)
    paths = set(WHEEL_PATH_COLUMNS)
    assert not paths & set(result.segments)
    header = (out / "segments.csv").read_text(encoding="utf-8").splitlines()[0].split(",")
    assert not paths & set(header)
    assert not paths & set(pq.read_schema(out / "segments.parquet").names)
    doc = json.loads((out / "segments.geojson").read_text(encoding="utf-8"))
    assert not any(paths & set(f["properties"]) for f in doc["features"])
    assert "MRI" not in (out / "map.html").read_text(encoding="utf-8")


def test_segments_lie_where_their_chainage_is_on_the_road(survey):
    sim = survey["sim"]
    plane = LocalPlane(*sim.road.origin_deg)  # the road's own plane
    start = sim.passes[0].start_m
    doc = json.loads((survey["out"] / "segments.geojson").read_text(encoding="utf-8"))
    for feature in doc["features"]:
        lon, lat = feature["geometry"]["coordinates"][0]
        x, y = plane.to_xy(lat, lon)
        tx, ty = sim.road.position(feature["properties"]["start_m"] + start)
        # the line from the first pass is as good as its GPS (3 m per coordinate,
        # smoothed over 15 m): within 3.5 standard deviations of the distance
        assert np.hypot(x - tx, y - ty) < 3.5 * 3.0 * np.sqrt(2), feature["properties"]


def test_a_cluster_gives_the_serial_files_byte_for_byte(survey, tmp_path, capsys):
    """``roadfrf survey --scheduler tcp://...`` on a 2-worker LocalCluster == the serial survey."""
    from distributed import LocalCluster

    files = survey["files"]
    out = tmp_path / "cluster"
    argv = ["survey", *map(str, files["drives"]), "--frf-map", str(files["frf_map"])]
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, protocol="tcp", dashboard_address=None
    ) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://")
        status = main([*argv, "--scheduler", address, "--road", "test road", "--out-dir", str(out)])
    assert status == 0
    printed = capsys.readouterr().out
    assert "segments.geojson" in printed and "4 passes" in printed
    for name in OUTPUTS:
        assert (out / name).read_bytes() == (survey["out"] / name).read_bytes(), name
    summary = json.loads((out / "survey.json").read_text(encoding="utf-8"))
    assert [p["drive"] for p in summary["passes"]] == [Path(d).name for d in files["drives"]]


def test_a_dataset_takes_one_file_per_survey(survey, tmp_path):
    import pyarrow.dataset as ds

    result, files = survey["result"], survey["files"]
    for road in ("north road", "south road"):
        write_survey_files(
            result,
            tmp_path / road,
            inputs=_inputs(result, files),
            road=road,
            dataset=tmp_path / "year",
            figures=False,
        )
    table = ds.dataset(tmp_path / "year", partitioning="hive").to_table().to_pandas()
    assert sorted(set(table["road"])) == ["north_road", "south_road"]
    assert len(table) == 2 * result.segments["iri"].size


def _argv(files, *drives, extra=()):
    return ["survey", *map(str, drives), "--frf-map", str(files["frf_map"]), *extra]


def test_bad_input_is_refused_in_one_sentence(survey, tmp_path, capsys):
    files = survey["files"]
    drives = files["drives"]
    out = ["--out-dir", str(tmp_path / "never")]

    rec = read_recording(drives[1])
    no_gps = tmp_path / "no_gps.csv"
    write_recording(no_gps, Recording(rec.time_s, rec.channels, rec.speed_m_s))
    elsewhere = tmp_path / "elsewhere.csv"  # the same drive 2 km to the north
    write_recording(
        elsewhere,
        Recording(rec.time_s, rec.channels, rec.speed_m_s, lat_deg=rec.lat_deg + 0.018,
                  lon_deg=rec.lon_deg),
    )  # fmt: skip
    cases = [
        (["survey", "--frf", str(files["frfs"]["paper"]), *out], "no DRIVE.csv"),
        (["survey", str(no_gps), "--frf", str(files["frfs"]["paper"]), *out], "no_gps.csv"),
        (
            [
                "survey",
                str(drives[0]),
                str(elsewhere),
                "--frf",
                str(files["frfs"]["paper"]),
                "--strict",
                *out,
            ],
            "elsewhere.csv",
        ),  # fmt: skip
        # A closed port: refused once its timeout is out (1 s here, not the default 30 s;
        # test_survey_inputs.py checks the timeout itself).
        (
            _argv(
                files,
                *drives,
                extra=["--scheduler", "tcp://127.0.0.1:1", "--scheduler-timeout", "1", *out],
            ),
            "--scheduler",
        ),  # fmt: skip
        (_argv(files, *drives, extra=["--scheduler", "cluster", *out]), "--scheduler"),
        (_argv(files, *drives, tmp_path / "missing.csv", extra=out), "missing.csv"),
        (["survey", str(drives[0]), *out], "--frf"),
    ]
    for argv, named in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert err.startswith("roadfrf: error:") and named in err, err
        assert "\n" not in err and "Traceback" not in err
    assert not (tmp_path / "never").exists()


def test_a_drive_off_the_road_is_skipped_with_one_warning(survey, tmp_path, capsys):
    files = survey["files"]
    rec = read_recording(files["drives"][3])  # the paper car's, as --frf says
    elsewhere = tmp_path / "elsewhere.csv"  # the same drive 2 km to the north
    write_recording(
        elsewhere,
        Recording(rec.time_s, rec.channels, rec.speed_m_s, lat_deg=rec.lat_deg + 0.018,
                  lon_deg=rec.lon_deg),
    )  # fmt: skip
    argv = ["survey", str(files["drives"][0]), str(elsewhere), "--frf",
            str(files["frfs"]["paper"]), "--out-dir", str(tmp_path / "out")]  # fmt: skip
    assert main(argv) == 0
    err = capsys.readouterr().err
    skipped = [line for line in err.splitlines() if "elsewhere.csv" in line]
    assert len(skipped) == 1 and "skipped" in skipped[0] and "off the reference line" in skipped[0]
    summary = json.loads((tmp_path / "out" / "survey.json").read_text(encoding="utf-8"))
    assert [s["drive"] for s in summary["skipped"]] == ["elsewhere.csv"]
    assert [p["drive"] for p in summary["passes"]] == ["drive_01.csv"]


def test_a_drive_the_other_way_is_the_backward_lane(survey, tmp_path):
    files = survey["files"]
    rec = read_recording(files["drives"][3])  # the paper car's, as frf= says
    flipped = tmp_path / "other_way.csv"  # positions of the drive run backwards in time
    write_recording(
        flipped,
        Recording(rec.time_s, rec.channels, rec.speed_m_s, lat_deg=rec.lat_deg[::-1],
                  lon_deg=rec.lon_deg[::-1]),
    )  # fmt: skip
    result = run_survey([files["drives"][0], flipped], frf=files["frfs"]["paper"],
                        scheduler="serial")  # fmt: skip
    assert [(p.name, p.direction) for p in result.passes] == [
        ("drive_01.csv", "forward"),
        ("other_way.csv", "backward"),
    ]
    seg = result.segments
    n = result.reference.edges_m.size - 1
    assert list(seg["direction"]) == ["forward"] * n + ["backward"] * n
    assert list(seg["segment"]) == [*range(n), *range(n)]
    assert result.pairs == []  # passes of two lanes are not compared
    assert not any("skipped" in w for w in result.warnings)


# --------------------------------------------------------------------------
# the pieces


def test_projection_onto_a_circle_gives_arc_length_and_offset():
    plane = LocalPlane(47.0, 15.0)
    radius, arc = 200.0, np.linspace(0.0, 0.5 * np.pi, 400)
    lon, lat = plane.to_lonlat(radius * np.sin(arc), radius * (1 - np.cos(arc)))
    line = reference_from_centreline(lat, lon, plane=plane)
    # a point 3 m outside the circle at angle 0.3 rad: chainage r * 0.3, offset -3 m (right)
    x, y = (radius + 3) * np.sin(0.3), radius - (radius + 3) * np.cos(0.3)
    chainage, offset = line.project(np.array([x]), np.array([y]))
    assert chainage[0] == pytest.approx(radius * 0.3, abs=0.01)  # chords of a few metres
    assert offset[0] == pytest.approx(-3.0, abs=0.01)


def test_reference_from_a_pass_keeps_the_pass_distance():
    plane = LocalPlane(47.0, 15.0)
    d = np.linspace(0.0, 800.0, 8001)
    lon, lat = plane.to_lonlat(d * np.sin(0.5), d * np.cos(0.5))
    line = reference_from_pass(d, lat, lon, plane=plane)
    assert line.length_m == pytest.approx(800.0)
    chainage, offset = line.project(*plane.to_xy(lat[::500], lon[::500]))
    np.testing.assert_allclose(chainage, d[::500], atol=1e-3)  # a millimetre
    np.testing.assert_allclose(offset, 0.0, atol=0.05)  # the last bin holds one sample more


def test_centrelines_from_geojson_and_gpx(tmp_path):
    coords = [[15.0, 47.0], [15.001, 47.001], [15.002, 47.0015]]
    (tmp_path / "c.geojson").write_text(
        json.dumps({"type": "FeatureCollection", "features": [
            {"type": "Feature", "properties": {},
             "geometry": {"type": "LineString", "coordinates": coords}}]}),
        encoding="utf-8",
    )  # fmt: skip
    points = "".join(f'<trkpt lat="{la}" lon="{lo}"/>' for lo, la in coords)
    (tmp_path / "c.gpx").write_text(
        '<?xml version="1.0"?><gpx xmlns="http://www.topografix.com/GPX/1/1">'
        f"<trk><trkseg>{points}</trkseg></trk></gpx>",
        encoding="utf-8",
    )
    for name in ("c.geojson", "c.gpx"):
        lat, lon = read_centreline(tmp_path / name)
        np.testing.assert_array_equal(np.column_stack([lon, lat]), coords)
    (tmp_path / "bad.geojson").write_text('{"type": "Point", "coordinates": [1, 2]}')
    with pytest.raises(InputError, match="no line"):
        read_centreline(tmp_path / "bad.geojson")


def test_cross_correlation_finds_a_known_shift():
    rng = np.random.default_rng(3)
    n = int(600 / GRID_STEP_M)
    road = np.cumsum(rng.standard_normal(n + 400)) * 1e-4
    shift = 37  # grid steps: the pass's chainage is 1.85 m too large
    ref = band_pass(road[200 : 200 + n])
    moved = band_pass(road[200 - shift : 200 - shift + n])
    alpha, beta, windows, rho = refine_by_profile(0, moved, 0, ref)
    assert windows >= 3 and rho > 0.99
    assert alpha == pytest.approx(-shift * GRID_STEP_M, abs=0.01)
    assert beta == pytest.approx(0.0, abs=1e-4)


def test_segments_statistics_and_repeatability():
    edges = segment_edges(1030.0, 100.0)
    assert edges[-1] == 1030.0 and np.diff(edges)[-1] == 130.0  # 30 m joins the last
    assert segment_edges(1060.0, 100.0)[-2:].tolist() == [1000.0, 1060.0]
    iri = np.array([[2.0, 3.0, np.nan], [2.2, 3.0, np.nan], [1.8, 3.0, 4.0]])
    stats = segment_statistics(iri, np.full(iri.shape, 64e-6))
    np.testing.assert_array_equal(stats["passes"], [3, 3, 1])
    np.testing.assert_allclose(stats["iri"], [2.0, 3.0, 4.0])
    np.testing.assert_allclose(stats["iri_std"][:2], [0.2, 0.0])
    y = np.log([2.0, 2.2, 1.8])  # Cox's interval on the log scale, t(0.975, 2) from the tables
    var = np.var(y, ddof=1)
    half = 4.30265273 * np.sqrt(var / 3 + var**2 / 4)
    centre = np.mean(y) + var / 2
    np.testing.assert_allclose(stats["iri_low"][0], np.exp(centre - half), rtol=1e-8)
    np.testing.assert_allclose(stats["iri_high"][0], np.exp(centre + half), rtol=1e-8)
    np.testing.assert_allclose([stats["iri_low"][1], stats["iri_high"][1]], [3.0, 3.0])
    # the class of the mean IRI (IRI = 543.1 sqrt(Gd(n0)): A below 3.07 m/km), not of the
    # passes' fitted Gd(n0) (64e-6 m^3, class B)
    assert np.isnan(stats["iri_low"][2]) and list(stats["iso8608_class"]) == ["A", "A", "B"]
    p = np.sin(np.arange(400) / 7.0)
    assert repeatability((0, p), (0, p))[0] == pytest.approx(1.0)
    # half the amplitude: correlation 1, times the ratio of standard deviations 0.5
    assert repeatability((0, p), (0, 0.5 * p))[0] == pytest.approx(0.5)
    assert repeatability((0, p), (500, p)) == (pytest.approx(np.nan, nan_ok=True), 0.0)


def test_every_engine_returns_the_results_in_the_jobs_order():
    import operator

    from roadfrf.survey.engine import map_drives

    jobs = list(range(7))
    expected = [j + 10 for j in jobs]
    for scheduler in ("serial", "local", "processes"):
        assert map_drives(operator.add, jobs, 10, scheduler=scheduler, window=3) == expected
    with pytest.raises(InputError, match="at least 1"):
        map_drives(operator.add, jobs, 10, scheduler="local", window=0)


def test_a_cluster_that_loses_the_common_data_is_sent_it_again_and_each_call_its_own(monkeypatch):
    """A drive whose scattered ``common`` was lost (its workers died) runs again with
    ``common`` sent anew; two calls with the same ``common`` scatter it under two keys,
    so the first's release does not take it from the second (a 500-drive survey on 4
    workers had stopped with "lost dependencies")."""
    import operator

    from distributed import Client

    from roadfrf.survey.engine import MAX_RESCATTERS, map_drives

    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None) as c:
        scatter, sent = c.scatter, []

        def losing(data, **kw):
            future = scatter(data, **kw)
            sent.append(future)
            if len(sent) == 1:
                c.cancel(future)  # as when the workers holding it are lost
            return future

        monkeypatch.setattr(c, "scatter", losing)
        assert map_drives(operator.add, [1, 2, 3], 10, scheduler=c) == [11, 12, 13]
        assert len(sent) == 2
        assert map_drives(operator.add, [4], 10, scheduler=c) == [14]
        assert len({f.key for f in sent}) == 3  # the same data, a key per scatter

        def always_losing(data, **kw):
            future = scatter(data, **kw)
            c.cancel(future)
            return future

        monkeypatch.setattr(c, "scatter", always_losing)
        with pytest.raises(InputError, match=f"lost the survey's common data {MAX_RESCATTERS + 1}"):
            map_drives(operator.add, [1], 10, scheduler=c)


def _blas_threads(job, common) -> int:
    """The most threads a BLAS library may use while a drive's work runs."""
    import threadpoolctl

    return max(p["num_threads"] for p in threadpoolctl.threadpool_info() if p["user_api"] == "blas")


def test_every_engine_runs_the_drives_with_blas_on_one_thread():
    """BLAS reductions split over threads sum in another order: a serial survey had
    differed from a cluster's (whose workers run one thread) in an IRI's last digit."""
    import threadpoolctl

    from roadfrf.survey.engine import map_drives

    before = threadpoolctl.threadpool_info()
    for scheduler in ("serial", "local", "processes"):
        assert map_drives(_blas_threads, [0, 1, 2], None, scheduler=scheduler) == [1, 1, 1]
    assert threadpoolctl.threadpool_info() == before  # this process's limit lifted after


def test_a_given_centreline_is_the_reference_line(survey):
    sim, files = survey["sim"], survey["files"]
    drives = files["drives"][:2]
    two = files["frf_map"].with_name("frf_map_two.csv")  # a map has a row per drive, no more
    lines = files["frf_map"].read_text(encoding="utf-8").splitlines()
    two.write_text("\n".join(lines[:3]) + "\n", encoding="utf-8")
    result = run_survey(drives, frf_map=two, centreline=files["centreline"], scheduler="serial")
    # chainage is the centreline's arc length (its points every 10 m, chords of bends)
    assert result.reference.line.length_m == pytest.approx(sim.road.length_m, rel=1e-3)
    errors = []
    for p, truth in zip(result.passes, sim.passes[:2], strict=True):
        rec = read_recording(p.drive)
        error = p.alignment.chainage(travel_m(rec.time_s, rec.speed_m_s)) - truth.chainage_m
        errors.append(error)
    # the first pass is placed by its positions alone: their error, averaged along the
    # road (3 m per coordinate, 20 s correlation, about 50 s of drive), some metres at most
    assert np.max(np.abs(errors[0])) < 3.0
    # the second is refined against the first: the same error, within a metre
    assert np.max(np.abs(errors[1] - np.median(errors[0]))) < 1.0


def test_resampling_keeps_short_waves_and_ends_of_stretches_are_dropped():
    from roadfrf.survey.align import Alignment, on_grid
    from roadfrf.survey.passes import trusted_elevation

    d = np.arange(0.0, 300.0, 0.12)  # 12 m/s at 100 Hz
    y = 0.01 * np.sin(2 * np.pi * d / 1.0)  # a 1 m wave
    first, grid = on_grid(d, y, Alignment(offset_m=5.0, scale=1.0, position_rms_m=0.0))
    c = (first + np.arange(grid.size)) * GRID_STEP_M
    inner = (c > 10) & (c < 290)
    # a cubic spline keeps the wave to 0.1 % of its amplitude (a straight line: 5 %)
    np.testing.assert_allclose(grid[inner], 0.01 * np.sin(2 * np.pi * (c[inner] - 5.0)), atol=1e-5)
    t = np.arange(0.0, 30.0, 0.01)
    z = np.where((t > 10) & (t < 12), np.nan, 1.0)  # a stop from 10 to 12 s
    kept = np.isfinite(trusted_elevation(t, z))
    first_end, second_start = t[t <= 10][-1], t[t >= 12][0]  # the stretches' ends
    expected = ((t >= 2) & (t <= first_end - 2)) | (
        (t >= second_start + 2) & (t <= t[-1] - 2)
    )  # 2 s of taper off each end of each stretch
    np.testing.assert_array_equal(kept, expected)
