"""roadfrf survey of a road network: five roads with junctions in one GeoJSON, each pass
matched to the road it drives (shapely's STRtree), a drive that turns from one road onto
another split at the junction, segments of every road and direction on one map and table.

Simulated by roadfrf's own simulator (roadfrf.survey.synthetic_routes.network_road): the
roads share one plane; each has its own ISO 8608 profile.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

pytest.importorskip("dask")
pytest.importorskip("folium")
pytest.importorskip("pyproj")
pytest.importorskip("shapely")

from roadfrf.cli.main import main  # noqa: E402
from roadfrf.io.frffile import save_frf  # noqa: E402
from roadfrf.io.tables import write_recording  # noqa: E402
from roadfrf.model.frf import model_frf  # noqa: E402
from roadfrf.survey import run_survey  # noqa: E402
from roadfrf.survey.aggregate import pass_segment_iri  # noqa: E402
from roadfrf.survey.align import GRID_STEP_M  # noqa: E402
from roadfrf.survey.network import read_roads  # noqa: E402
from roadfrf.survey.synthetic import fleet, simulate_pass  # noqa: E402
from roadfrf.survey.synthetic_routes import Route, Turn, network_road, other_lane  # noqa: E402

#: name: (start east, north (m), heading (degrees), length (m)); B leaves A at 250 m,
#: D crosses A at 200 m, C leaves from A's start, E from A's end
ROADS = {
    "A": ((0.0, 0.0), 90.0, 500.0),
    "B": ((250.0, 0.0), 0.0, 450.0),
    "C": ((0.0, 0.0), 200.0, 400.0),
    "D": ((200.0, -200.0), 0.0, 450.0),
    "E": ((500.0, 0.0), 135.0, 400.0),
}

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("survey_network")


def _network(folder) -> dict:
    roads = {
        name: network_road(length, start_m=start, heading_deg=heading, seed=k + 1)
        for k, (name, (start, heading, length)) in enumerate(ROADS.items())
    }
    back_c = other_lane(roads["C"], seed=9)
    cars, rng = fleet(), np.random.default_rng(2)
    for name, car in cars.items():
        save_frf(folder / f"{name}.frf", model_frf(car.matrices(), car.wheelbase_m))
    plans = []  # file, car, route, start, length, expected (road, direction) of each part
    for k, (name, road) in enumerate(roads.items()):
        for j in range(2):
            plans.append((f"{name}_{j + 1}.csv", list(cars)[(k + j) % 3], road, 5.0 + 10 * j,
                          road.length_m - 20.0 - 10 * j, [(name, "forward")]))  # fmt: skip
    plans.append(("A_then_B.csv", "heavy", Turn(roads["A"], roads["B"], at_m=250.0), 5.0,
                  245.0 + 400.0, [("A", "forward"), ("B", "forward")]))  # fmt: skip
    plans.append(("C_back.csv", "light", Route(roads["C"], back_c, backward_from_m=400.0), 10.0,
                  370.0, [("C", "backward")]))  # fmt: skip
    lines = ["drive,frf"]
    for name, car, route, start, length, _ in plans:
        sp = simulate_pass(route, cars[car], start_m=start, length_m=length, speed_m_s=11.0,
                           fs_hz=100.0, seed=rng, source=name)  # fmt: skip
        write_recording(folder / name, sp.recording)
        lines.append(f"{name},{car}.frf")
    (folder / "map.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    features = []
    for name, road in roads.items():
        feature = road.centreline_geojson()
        feature["properties"] = {"name": name}
        features.append(feature)
    network = folder / "roads.geojson"
    network.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    return {"roads": roads, "back_c": back_c, "plans": plans, "network": network,
            "drives": [folder / p[0] for p in plans], "folder": folder}  # fmt: skip


@pytest.fixture(scope="module")
def network(tmp_path_factory):
    sim = _network(tmp_path_factory.mktemp("network"))
    result = run_survey(sim["drives"], frf_map=sim["folder"] / "map.csv",
                        centreline=sim["network"], scheduler="serial")  # fmt: skip
    return {**sim, "result": result}


def test_the_roads_are_read_by_their_names(network):
    roads = read_roads(network["network"])
    assert [name for name, _, _ in roads] == list(ROADS)
    assert set(network["result"].reference.roads) == set(ROADS)


def test_every_pass_is_matched_to_the_road_it_drives(network):
    result = network["result"]
    got = {}
    for p in result.passes:
        got.setdefault(p.name.split("#")[0], []).append((p.road, p.direction))
    expected = {name: parts for name, _, _, _, _, parts in network["plans"]}
    assert got == expected
    assert not any(d.skipped for d in result.drives)


def test_segments_of_every_road_are_rated_near_their_truth(network):
    result, roads = network["result"], network["roads"]
    seg = result.segments
    assert {(r, d) for r, d in zip(seg["road"], seg["direction"], strict=True)} == {
        *((name, "forward") for name in ROADS),
        ("C", "backward"),
    }
    errors = []
    for name, road in roads.items():
        line, edges = result.reference.roads[name], result.reference.road_edges[name]
        n = int(round(line.length_m / GRID_STEP_M)) + 1
        truth, _ = pass_segment_iri(0, road.elevation_grid(0.0, GRID_STEP_M, n), edges)
        rows = (seg["road"] == name) & (seg["direction"] == "forward") & (seg["passes"] >= 2)
        assert rows.sum() >= 2, name
        errors += list(seg["iri"][rows] / truth[seg["segment"][rows].astype(int)] - 1)
    assert np.max(np.abs(errors)) < 0.03, np.round(errors, 3)


def test_one_map_and_one_table_for_the_network(network, tmp_path):
    argv = ["survey", *map(str, network["drives"]), "--frf-map",
            str(network["folder"] / "map.csv"), "--centreline", str(network["network"]),
            "--out-dir", str(tmp_path / "out")]  # fmt: skip
    assert main(argv) == 0
    out = tmp_path / "out"
    with open(out / "segments.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["road"] for r in rows} == set(ROADS)
    doc = json.loads((out / "segments.geojson").read_text(encoding="utf-8"))
    assert {f["properties"]["road"] for f in doc["features"]} == set(ROADS)
    page = (out / "map.html").read_text(encoding="utf-8")
    for name in ROADS:  # every road's segments in the map's popups
        assert f"({name}, forward)" in page
    assert "(C, backward)" in page
    kml = (out / "segments.kml").read_text(encoding="utf-8")
    assert kml.count("<Placemark") == len(rows)


def test_a_turn_leaves_out_only_what_no_road_holds(network):
    drives = {d.name: d for d in network["result"].drives}
    for name, drive in drives.items():
        assert all(x.reason != "off every road of the network" for x in drive.left_out), name
    turn = drives["A_then_B.csv"]
    parts = [p for p in network["result"].passes if p.name.startswith("A_then_B")]
    assert len(turn.left_out) <= 1  # at most the junction between its two parts
    for x in turn.left_out:
        assert parts[0].distance_m[1] <= x.start_m <= x.end_m <= parts[1].distance_m[0]


def test_a_first_drive_that_turns_at_a_junction_is_one_line_with_a_bend(network):
    """Without a centreline: a turn is no turn back; the first drive's track is one road."""
    folder = network["folder"]
    drives = [folder / "A_then_B.csv", folder / "B_2.csv", folder / "A_1.csv"]
    car = {plan[0]: plan[1] for plan in network["plans"]}  # each drive with its own car's FRF
    rows = ["drive,frf", *(f"{d.name},{car[d.name]}.frf" for d in drives)]
    (folder / "turn_map.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    result = run_survey(drives, frf_map=folder / "turn_map.csv", scheduler="serial")
    assert list(result.reference.roads) == ["A_then_B"]
    along = {p.name: p for p in result.passes}
    assert set(along) == {"A_then_B.csv", "B_2.csv", "A_1.csv"}
    assert all(p.direction == "forward" for p in result.passes)
    # B's drive on the bend's second leg, A's on its first: A's beyond the junction left out
    assert along["B_2.csv"].start_m > 200.0 and along["A_1.csv"].end_m < 300.0
    assert [x.reason for d in result.drives if d.name == "A_1.csv" for x in d.left_out] == [
        "off the reference line"
    ]
