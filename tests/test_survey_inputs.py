"""roadfrf survey's inputs: the FRF map row by row, drives told apart by path, CSV cells
quoted and safe for spreadsheets, a scheduler that never answers.

A small simulated survey (roadfrf.survey.synthetic): three passes of 300 m by the
fleet's cars.
"""

from __future__ import annotations

import csv
import shutil
import socket
import threading

import pytest

pytest.importorskip("dask")
pytest.importorskip("distributed")
pytest.importorskip("folium")
pytest.importorskip("pyproj")

from roadfrf.cli.main import main  # noqa: E402
from roadfrf.errors import InputError  # noqa: E402
from roadfrf.survey.core import drive_labels, read_frf_map, run_survey  # noqa: E402
from roadfrf.survey.outputs import spreadsheet_safe  # noqa: E402
from roadfrf.survey.synthetic import simulate_survey  # noqa: E402

# The tests share the module's fixtures: one xdist group, one worker computes
# them once (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("survey_inputs")


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """Three simulated passes and their files."""
    folder = tmp_path_factory.mktemp("inputs")
    sim = simulate_survey(3, length_m=300.0, stop_every=0, fs_hz=100.0, seed=11)
    return sim.write(folder)


def _map(path, rows) -> str:
    path.write_text("drive,frf\n" + "".join(f"{d},{f}\n" for d, f in rows), encoding="utf-8")
    return str(path)


def _refused(argv, capsys, named) -> str:
    assert main(argv) == 2, argv
    err = capsys.readouterr().err.strip()
    assert err.startswith("roadfrf: error:") and named in err, err
    assert "\n" not in err and "Traceback" not in err
    return err


def test_a_map_row_that_matches_no_drive_and_a_drive_without_a_row_are_refused(
    small, tmp_path, capsys
):
    drives, frfs = small["drives"], small["frfs"]
    rows = [(str(d), str(small["frf_map"].parent / f"{car}.frf")) for d, car in
            zip(drives, ["paper", "heavy", "light"], strict=True)]  # fmt: skip
    out = ["--out-dir", str(tmp_path / "never")]
    typo = _map(tmp_path / "typo.csv", [rows[0], rows[1], ("drive_O3.csv", rows[2][1])])
    _refused(["survey", *map(str, drives), "--frf-map", typo, *out], capsys, "drive_03.csv")
    short = _map(tmp_path / "short.csv", rows[:2])
    _refused(["survey", *map(str, drives), "--frf-map", short, *out], capsys, "no row")
    extra = _map(tmp_path / "extra.csv", rows)
    err = _refused(["survey", *map(str, drives[:2]), "--frf-map", extra, *out], capsys, "matches")
    assert "drive_03.csv" in err
    twice = _map(tmp_path / "twice.csv", [*rows, rows[0]])
    _refused(["survey", *map(str, drives), "--frf-map", twice, *out], capsys, "two rows")
    both = ["--frf-map", str(small["frf_map"]), "--frf", str(frfs["paper"])]
    _refused(["survey", *map(str, drives), *both, *out], capsys, "both")
    assert not (tmp_path / "never").exists()
    assert len(read_frf_map(small["frf_map"])) == 3


def test_labels_tell_drives_of_one_name_apart_by_their_folders(tmp_path):
    paths = [tmp_path / "x" / "north" / "d.csv", tmp_path / "y" / "north" / "d.csv",
             tmp_path / "south" / "d.csv", tmp_path / "e.csv"]  # fmt: skip
    assert drive_labels(paths) == ["x/north/d.csv", "y/north/d.csv", "south/d.csv", "e.csv"]
    assert drive_labels([tmp_path / "a.csv", tmp_path / "b.csv"]) == ["a.csv", "b.csv"]


def test_two_drives_of_one_name_in_two_folders_are_two_passes(small, tmp_path):
    drives = small["drives"]
    copies = []
    for folder, source in (("north", drives[0]), ("south", drives[0])):  # the paper car: frf=
        (tmp_path / folder).mkdir()
        copies.append(tmp_path / folder / "d.csv")
        shutil.copyfile(source, copies[-1])
    result = run_survey(copies, frf=small["frfs"]["paper"], scheduler="serial")
    assert [p.name for p in result.passes] == ["north/d.csv", "south/d.csv"]
    assert int(result.segments["passes"].max()) == 2


def test_csv_cells_are_quoted_and_formulas_neutralised(small, tmp_path):
    drives = small["drives"]
    odd = [tmp_path / 'a,b"c.csv', tmp_path / "=HYPERLINK(1).csv", tmp_path / "-2+3.csv"]
    for source, target in zip(drives, odd, strict=True):
        shutil.copyfile(source, target)
    rows = [(p.name, str(small["frf_map"].parent / f"{car}.frf"))
            for p, car in zip(odd, ["paper", "heavy", "light"], strict=True)]  # fmt: skip
    frf_map = tmp_path / "map.csv"
    with open(frf_map, "w", newline="", encoding="utf-8") as fh:
        csv.writer(fh).writerows([("drive", "frf"), *rows])
    out = tmp_path / "out"
    assert main(["survey", *map(str, odd), "--frf-map", str(frf_map), "--out-dir", str(out)]) == 0
    with open(out / "passes.csv", newline="", encoding="utf-8") as fh:
        table = list(csv.reader(fh))
    header, body = table[0], table[1:]
    assert body and all(len(row) == len(header) for row in body)
    names = {row[header.index("drive")] for row in body}
    assert names == {'a,b"c.csv', "'=HYPERLINK(1).csv", "'-2+3.csv"}
    with open(out / "repeatability.csv", newline="", encoding="utf-8") as fh:
        pairs = list(csv.DictReader(fh))
    assert len(pairs) == 3 and {p["pass_a"] for p in pairs} <= names
    assert all(float(p["rho"]) <= 1.0 for p in pairs)  # numbers stay numbers
    assert spreadsheet_safe("@SUM(A1)") == "'@SUM(A1)" and spreadsheet_safe("d.csv") == "d.csv"


@pytest.fixture
def silent_port():
    """A TCP port that accepts connections and never says a word."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    held = []

    def _accept():
        while True:
            try:
                held.append(server.accept()[0])
            except OSError:
                return

    threading.Thread(target=_accept, daemon=True).start()
    yield server.getsockname()[1]
    server.close()
    for conn in held:
        conn.close()


def test_a_scheduler_that_never_answers_is_refused_after_its_timeout(
    small, tmp_path, capsys, silent_port
):
    address = f"tcp://127.0.0.1:{silent_port}"
    argv = ["survey", *map(str, small["drives"]), "--frf-map", str(small["frf_map"]),
            "--scheduler", address, "--scheduler-timeout", "1",
            "--out-dir", str(tmp_path / "o")]  # fmt: skip
    err = _refused(argv, capsys, "--scheduler")  # not distributed's own minutes of waiting
    assert "within 1 s" in err
    assert not (tmp_path / "o").exists()
    with pytest.raises(InputError, match="within 1 s"):
        run_survey(small["drives"], frf_map=small["frf_map"], scheduler=address,
                   scheduler_timeout_s=1.0)  # fmt: skip
