"""roadfrf survey of drives as they are driven: out and back, the other lane, a detour, a
broken drive; each part placed in its lane, the rest left out and listed.

Simulated by roadfrf's own simulator (roadfrf.survey.synthetic_routes): a 700 m road with
a bend and its other lane (its own profile, 3.5 m to the left), five drives by the fleet's
three cars at 100 Hz with 3 m of wandering GPS error, and a file that is not a drive.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

pytest.importorskip("dask")
pytest.importorskip("folium")
pytest.importorskip("pyproj")

from roadfrf.cli.main import main  # noqa: E402
from roadfrf.io.frffile import save_frf  # noqa: E402
from roadfrf.io.tables import write_recording  # noqa: E402
from roadfrf.model.frf import model_frf  # noqa: E402
from roadfrf.records import Recording  # noqa: E402
from roadfrf.survey import run_survey  # noqa: E402
from roadfrf.survey.aggregate import pass_segment_iri  # noqa: E402
from roadfrf.survey.align import GRID_STEP_M  # noqa: E402
from roadfrf.survey.lanes import first_leg  # noqa: E402
from roadfrf.survey.synthetic import fleet, simulate_pass  # noqa: E402
from roadfrf.survey.synthetic_road import synthetic_road  # noqa: E402
from roadfrf.survey.synthetic_routes import Route, other_lane  # noqa: E402

LENGTH_M = 700.0
TURN_M = LENGTH_M - 20.0
#: name, car, route ("road", "out and back", "backward"), start and length along it (m), speed
PLANS = (
    ("forward.csv", "paper", "road", 5.0, LENGTH_M - 25.0, 12.0),
    ("out_and_back.csv", "heavy", "out and back", 15.0, 2 * TURN_M - 45.0 + 12.0, 11.0),
    ("backward.csv", "light", "backward", 10.0, LENGTH_M - 40.0, 13.0),
    ("detour.csv", "paper", "road", 12.0, LENGTH_M - 40.0, 10.0),
)
DETOUR_M = (300.0, 420.0)  # its positions 150 m off the road between these chainages

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("survey_directions")


def _simulate(folder) -> dict:
    road = synthetic_road(LENGTH_M, bends=((200.0, 150.0, 200.0, 1),), seed=3)
    back = other_lane(road, seed=4)
    routes = {
        "road": road,
        "out and back": Route(road, back, turn_m=TURN_M),
        "backward": Route(road, back, backward_from_m=LENGTH_M),
    }
    cars, rng = fleet(), np.random.default_rng(5)
    lines = ["drive,frf"]
    for name, car in cars.items():
        save_frf(folder / f"{name}.frf", model_frf(car.matrices(), car.wheelbase_m))
    for name, car, route, start, length, speed in PLANS:
        sp = simulate_pass(routes[route], cars[car], start_m=start, length_m=length,
                           speed_m_s=speed, fs_hz=100.0, seed=rng, source=name)  # fmt: skip
        rec = sp.recording
        if name == "detour.csv":
            lat = rec.lat_deg.copy()
            lat[(sp.chainage_m > DETOUR_M[0]) & (sp.chainage_m < DETOUR_M[1])] += 150.0 / 111_000
            rec = Recording(rec.time_s, rec.channels, rec.speed_m_s, lat_deg=lat,
                            lon_deg=rec.lon_deg)  # fmt: skip
        write_recording(folder / name, rec)
        lines.append(f"{name},{car}.frf")
    (folder / "broken.csv").write_text("time,body\n0,nan\n", encoding="utf-8")
    lines.append("broken.csv,paper.frf")
    (folder / "map.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    (folder / "road.geojson").write_text(json.dumps(road.centreline_geojson()), encoding="utf-8")
    drives = [folder / p[0] for p in PLANS] + [folder / "broken.csv"]
    return {"road": road, "back": back, "drives": drives, "folder": folder}


@pytest.fixture(scope="module")
def driven(tmp_path_factory):
    sim = _simulate(tmp_path_factory.mktemp("directions"))
    folder = sim["folder"]
    result = run_survey(sim["drives"], frf_map=folder / "map.csv",
                        centreline=folder / "road.geojson", scheduler="serial")  # fmt: skip
    return {**sim, "result": result}


def test_each_part_is_placed_in_its_lane_and_the_rest_is_left_out(driven):
    result = driven["result"]
    assert [(p.name, p.direction) for p in result.passes] == [
        ("forward.csv", "forward"),
        ("out_and_back.csv#1", "forward"),
        ("out_and_back.csv#2", "backward"),
        ("backward.csv", "backward"),
        ("detour.csv#1", "forward"),
        ("detour.csv#2", "forward"),
    ]
    drives = {d.name: d for d in result.drives}
    assert [x.reason for x in drives["out_and_back.csv"].left_out] == [
        "turning (neither way along the line)"
    ]
    assert [x.reason for x in drives["detour.csv"].left_out] == ["off the reference line"]
    gap = drives["detour.csv"].left_out[0]
    detour = [p for p in result.passes if p.name.startswith("detour")]
    assert detour[0].distance_m[1] <= gap.start_m < gap.end_m <= detour[1].distance_m[0]
    assert "broken.csv" in drives["broken.csv"].skipped
    assert [w for w in result.warnings if "skipped" in w] == [
        f"skipped {drives['broken.csv'].skipped}"
    ]


def _truth(driven) -> dict:
    """Each lane's true IRI per segment as drawn: the backward lane rated the way it is driven."""
    result = driven["result"]
    line, edges = result.reference.line, result.reference.edges_m
    n = int(round(line.length_m / GRID_STEP_M)) + 1
    forward, _ = pass_segment_iri(0, driven["road"].elevation_grid(0.0, GRID_STEP_M, n), edges)
    start = line.length_m - (n - 1) * GRID_STEP_M
    reversed_back = driven["back"].elevation_grid(start, GRID_STEP_M, n)[::-1]
    backward, _ = pass_segment_iri(0, reversed_back, line.length_m - edges[::-1])
    return {"forward": forward, "backward": backward[::-1]}


def test_the_mean_iri_per_segment_is_within_3_percent_of_the_truth_in_each_direction(driven):
    seg, truth = driven["result"].segments, _truth(driven)
    for direction in ("forward", "backward"):
        rows = (seg["direction"] == direction) & (seg["passes"] >= 2)
        assert rows.sum() >= 4, direction
        expected = truth[direction][seg["segment"][rows].astype(int)]
        np.testing.assert_allclose(seg["iri"][rows], expected, rtol=0.03, err_msg=direction)
    # the two lanes are two roads: their truths differ by more than the tolerance somewhere
    assert np.max(np.abs(truth["forward"] / truth["backward"] - 1)) > 0.03


def test_the_command_goes_on_past_a_broken_drive_and_strict_stops(driven, tmp_path, capsys):
    folder = driven["folder"]
    argv = ["survey", *map(str, driven["drives"]), "--frf-map", str(folder / "map.csv"),
            "--centreline", str(folder / "road.geojson"), "--segment", "200"]  # fmt: skip
    assert main([*argv, "--out-dir", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len([line for line in err if "broken.csv" in line]) == 1
    with open(tmp_path / "out" / "segments.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["direction"] for r in rows} == {"forward", "backward"}
    assert {r["road"] for r in rows} == {"road"}
    doc = json.loads((tmp_path / "out" / "segments.geojson").read_text(encoding="utf-8"))
    assert [f["properties"]["direction"] for f in doc["features"]] == [r["direction"] for r in rows]
    summary = json.loads((tmp_path / "out" / "survey.json").read_text(encoding="utf-8"))
    assert [s["drive"] for s in summary["skipped"]] == ["broken.csv"]
    assert {x["drive"] for x in summary["left_out"]} == {"out_and_back.csv", "detour.csv"}
    assert main([*argv, "--strict", "--out-dir", str(tmp_path / "strict")]) == 2
    err = capsys.readouterr().err.strip()
    assert "broken.csv" in err and "strict" in err and "\n" not in err
    assert not (tmp_path / "strict").exists()


def test_an_out_and_back_first_drive_gives_a_line_of_the_way_out(driven):
    two = driven["folder"] / "two_map.csv"  # each drive with its own car's FRF
    two.write_text("drive,frf\nout_and_back.csv,heavy.frf\nbackward.csv,light.frf\n")
    result = run_survey(driven["drives"][1:3], frf_map=two, scheduler="serial")
    line = result.reference.line
    assert list(result.reference.roads) == ["out_and_back"]  # the way back is no road of its own
    assert line.length_m == pytest.approx(TURN_M - 15.0, abs=15.0)  # cut at the turn
    assert [p.direction for p in result.passes] == ["forward", "backward", "backward"]
    assert first_leg(line) is line  # the way out alone does not turn back


def test_the_pairs_agreement_measures_the_passes_errors_against_the_truth(driven):
    """``iri_diff_pct`` of two passes of a lane against their IRI errors from the known road."""
    result, truth = driven["result"], _truth(driven)
    seg = result.segments
    by_name = {p.name: p for p in result.passes}
    checked = 0
    for pair in result.pairs:
        a, b = by_name[pair["pass_a"]], by_name[pair["pass_b"]]
        rows = np.isfinite(a.iri_m_km) & np.isfinite(b.iri_m_km)
        if rows.sum() < 3:
            continue
        true = np.array(
            [truth[d][int(k)] for d, k in zip(seg["direction"], seg["segment"], strict=True)]
        )
        e_a, e_b = a.iri_m_km[rows] / true[rows] - 1, b.iri_m_km[rows] / true[rows] - 1
        assert pair["segments"] == rows.sum()
        # D is the RMS of the difference of the two passes' relative errors
        expected = 100 * np.sqrt(np.mean((e_a - e_b) ** 2))
        assert pair["iri_diff_pct"] == pytest.approx(expected, rel=0.05, abs=0.05)
        checked += 1
    assert checked >= 2  # a pair in each lane


def test_a_track_that_turns_back_and_then_leaves_gives_two_roads():
    """Out 500 m east, back 200 m on the other lane, then 400 m north: two roads."""
    from roadfrf.survey.geometry import LocalPlane, ReferenceLine
    from roadfrf.survey.lanes import track_roads

    out = np.column_stack([np.arange(0.0, 500.0, 5.0), np.zeros(100)])
    back = np.column_stack([np.arange(500.0, 300.0, -5.0), np.full(40, 3.0)])
    north = np.column_stack([np.full(80, 300.0), 3.0 + np.arange(5.0, 405.0, 5.0)])
    xy = np.vstack([out, back, north])
    c = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    roads = track_roads(ReferenceLine(LocalPlane(47.0, 15.0), xy[:, 0], xy[:, 1], c))
    assert len(roads) == 2
    assert roads[0].length_m == pytest.approx(500.0, abs=10.0)  # cut at the turn
    assert roads[0].x_m.max() == pytest.approx(500.0, abs=10.0)
    assert roads[1].length_m == pytest.approx(400.0 - 30.0, abs=10.0)  # the way north
    assert np.all(roads[1].x_m == 300.0) and roads[1].chainage_m[0] == 0.0


def test_every_drive_given_is_an_input_of_the_survey_once(driven):
    from roadfrf.survey.outputs import survey_inputs

    inputs = survey_inputs(driven["result"], frf_map=driven["folder"] / "map.csv")
    drives = [v["name"] for k, v in inputs.items() if k.startswith("drive ")]
    assert drives == [str(p) for p in driven["drives"]]  # broken.csv too, out_and_back once


def _split_straight(scale: float, error_m: float, span_m: float, seed: int = 0):
    """A drive along a straight 2 km line whose distance is ``scale`` times its chainage, its
    positions ``error_m`` off along the road in a random walk correlated over 20 s at 10 m/s."""
    from roadfrf.survey.geometry import LocalPlane, ReferenceLine
    from roadfrf.survey.split import split_drive

    x = np.arange(0.0, 2001.0, 1.0)
    line = ReferenceLine(LocalPlane(47.0, 15.0), x, np.zeros_like(x), x)
    chainage = 300.0 + np.linspace(0.0, span_m, 2001)
    rng = np.random.default_rng(seed)
    walk = np.cumsum(rng.standard_normal(chainage.size)) / np.sqrt(200.0)  # 200 m: 20 s
    walk = error_m * (walk - walk.mean()) / walk.std()
    distance = scale * (chainage - chainage[0])
    return split_drive(distance, chainage + walk, np.zeros_like(chainage), line, max_offset_m=20.0)


def test_a_short_parts_length_is_judged_within_what_its_positions_tell():
    """3 m of wandering GPS error over 250 m is 1.7 % of its length at each end: a 5.2 %
    disagreement of speed and positions there is the positions', not the speed's, but 30 %
    is refused, and so is 10 % on 1.5 km, where the positions tell 0.3 %."""
    parts, _, refused = _split_straight(1.052, 3.0, 250.0)
    assert len(parts) == 1 and not refused
    parts, _, refused = _split_straight(1.3, 3.0, 250.0)
    assert not parts and "disagree" in refused[0] and "positions' error" in refused[0]
    parts, _, refused = _split_straight(1.10, 3.0, 1500.0)
    assert not parts and "disagree by 9" in refused[0]
    parts, _, refused = _split_straight(1.03, 3.0, 1500.0)
    assert len(parts) == 1 and not refused
