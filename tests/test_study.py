"""The paper's study (roadfrf.study) on the paper's drive: accuracy, format, reproducibility."""

from __future__ import annotations

import json

import pytest

from roadfrf.errors import InputError
from roadfrf.study import (
    PAPER_EPS,
    PAPER_HUMP_CASES,
    PAPER_NATURAL_FREQ_HZ,
    SENSOR_CASES,
    Scenario,
    reproduce,
)

# The paper's scenario (method.md section 7) with its smallest hump case
# (Case 5, two speeds), 2.5 s of settling per hump test and a 400 m online
# drive. The offline drive is the paper's own: 1600 m of class A road at
# 10 m/s from the same seed, so its Wiener bound and its errors with the
# exact FRF are those of the full study.
# The study's two runs are one module fixture: its tests share one worker.
pytestmark = pytest.mark.xdist_group("study")

STUDY = Scenario(
    hump_cases=(("Case 5", (15.0, 11.0)),),
    reference_case="Case 5",
    hump_decay_s=2.5,
    online_length_m=400.0,
    online_zoom_m=(150.0, 160.0),
)
CASE = "Case 5"
SENSORS = [name for name, _ in SENSOR_CASES]
FORMS = ("record", "band")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The study run twice: tables only, then with figures."""
    plain = tmp_path_factory.mktemp("plain")
    drawn = tmp_path_factory.mktemp("drawn")
    tables = reproduce(plain, figures=False, progress=False, scenario=STUDY)
    reproduce(drawn, figures=True, progress=False, scenario=STUDY)
    return plain, drawn, tables


def eps_of(tables: dict, form: str, method: str) -> dict:
    """``{sensor_case: eps}`` of one FRF, over the whole record or in the band."""
    table = tables if form == "record" else tables["band"]
    return table["exact"] if method == "exact" else table[method][CASE]


def _floats(value):
    if isinstance(value, dict):
        for v in value.values():
            yield from _floats(v)
    elif isinstance(value, list):
        for v in value:
            yield from _floats(v)
    elif isinstance(value, float):
        yield value


# --------------------------------------------------------------------------
# Accuracy: each number against the physics that bounds it


def test_wiener_bound_is_the_floor_method_md_states(runs):
    # method.md section 6: judged in the road's band of waves, the Wiener
    # bound on the paper's scenario is about 4 % for sensor case A.
    _, _, tables = runs
    assert 0.03 < tables["wiener_bound"]["band"]["A"] < 0.055
    # More sensors never make the bound worse; the body alone (D) is the worst case.
    for form in FORMS:
        bound = tables["wiener_bound"][form]
        assert bound["A"] <= min(bound["B"], bound["C"]) * 1.001
        assert bound["D"] == max(bound.values())


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize(
    "method, ratio",
    # Largest eps / bound allowed. Measured on this drive: exact 1.04-1.10,
    # halfcar 1.07-1.12, modal 1.05-1.16.
    [("exact", 1.15), ("halfcar", 1.20), ("modal", 1.20)],
)
def test_good_frfs_come_within_a_few_percent_of_the_wiener_bound(runs, form, method, ratio):
    # The bound has the exact FRF, the true noise and the true road spectrum:
    # no linear estimator does better on this drive (1 % left for the chance
    # of one realisation), and the exact FRF, like a parametric fit from only
    # two hump speeds, should come close (method.md section 8).
    _, _, tables = runs
    bound = tables["wiener_bound"][form]
    eps = eps_of(tables, form, method)
    for s in SENSORS:
        assert 0.99 * bound[s] <= eps[s] <= ratio * bound[s], (s, eps[s], bound[s])


@pytest.mark.parametrize("method", ["exact", "halfcar"])
def test_the_exact_and_the_grey_box_frf_beat_the_papers_table_6(runs, method):
    # Paper Table 6 (method.md section 7): eps over the whole record with the
    # exact FRF, 8.55 / 8.75 / 8.88 / 16.39 %, "the numbers to beat".
    _, _, tables = runs
    eps = eps_of(tables, "record", method)
    for s in SENSORS:
        assert eps[s] <= PAPER_EPS["exact"][s], (s, eps[s])


def test_the_papers_frfs_from_two_humps_stay_far_from_the_floor(runs):
    # Paper Tables 4-5, Case 5: from two hump speeds the direct and the
    # shape-updated FRF give 3 to 7 times the exact FRF's error. The direct
    # FRF, computed as the paper computes it, gives errors like the paper's.
    _, _, tables = runs
    exact = eps_of(tables, "record", "exact")
    for method in ("direct", "shape"):
        eps = eps_of(tables, "record", method)
        for s in SENSORS:
            assert eps[s] > 3 * exact[s], (method, s)
    direct = eps_of(tables, "record", "direct")
    for s in SENSORS:
        assert 0.5 < direct[s] / PAPER_EPS["direct"][CASE][s] < 1.5, s


def test_online_estimates_keep_the_offline_accuracy(runs):
    _, _, tables = runs
    online = tables["online"]
    stream, paper, offline = online["stream"], online["paper"], online["offline"]
    assert stream["band"] <= 1.25 * offline["band"]
    assert stream["vs_offline"] < 0.15
    # The paper's untapered 10.24 s windows lose accuracy at their edges (method.md section 8).
    assert paper["band"] > stream["band"]
    for scheme in (stream, paper):
        assert scheme["delay_s"] > 0 and scheme["max_delay_s"] >= scheme["delay_s"]
        # Time-stamped output is placed where it belongs: no residual shift.
        assert abs(scheme["alignment_lag_s"]) <= 1.0 / STUDY.fs_hz


# --------------------------------------------------------------------------
# Format and reproducibility


def test_tables_json_has_the_format_of_method_md_section_9(runs):
    plain, _, returned = runs
    tables = json.loads((plain / "tables.json").read_text(encoding="utf-8"))
    assert tables == returned
    own = [m for m in STUDY.methods if m not in ("direct", "shape")]
    assert "modal" in own and "halfcar" in own
    # {"direct": {"Case 1": {"A": eps, ...}, ...}, "shape": {...}, "exact": {"A": ...}},
    # plus the project's own methods under their names.
    for method in STUDY.methods:
        assert set(tables[method]) == {CASE}
        assert set(tables[method][CASE]) == set(SENSORS)
    assert set(tables["exact"]) == set(SENSORS)
    extras = {"band", "band_definition", "frf_model_kept", "wiener_bound", "online"}
    extras |= {"natural_frequencies_hz", "paper", "scenario"}
    assert set(tables) == {*STUDY.methods, "exact", *extras}
    # eps as fractions (0.1026, not 10.26): every method's errors lie below 1.5.
    eps = [eps_of(tables, f, m)[s] for f in FORMS for m in STUDY.methods for s in SENSORS]
    eps += [eps_of(tables, f, "exact")[s] for f in FORMS for s in SENSORS]
    assert all(isinstance(e, float) and 0 < e < 1.5 for e in eps), eps
    assert set(tables["band"]) == {*STUDY.methods, "exact"}
    assert tables["band_definition"] == {"wavelength_m": [0.7, 50.0], "drop_s": 10.0}
    for form in FORMS:
        assert set(tables["wiener_bound"][form]) == set(SENSORS)
    assert tables["frf_model_kept"]["direct"] == {CASE: "direct"}
    assert tables["paper"]["exact"] == pytest.approx(PAPER_EPS["exact"], rel=1e-12)
    assert tables["paper"]["shape"]["Case 1"]["A"] == 0.1026
    # Table 2, printed to three decimals.
    assert tables["natural_frequencies_hz"] == pytest.approx(PAPER_NATURAL_FREQ_HZ, abs=5e-4)
    assert tables["scenario"]["road_length_m"] == 1600.0
    assert set(tables["online"]) == {"sensors", "offline", "stream", "paper"}
    # Six significant digits everywhere: the bytes do not depend on the last bits.
    assert all(float(f"{x:.6g}") == x for x in _floats(tables))


def test_two_runs_give_identical_tables(runs):
    plain, drawn, _ = runs
    assert (plain / "tables.json").read_bytes() == (drawn / "tables.json").read_bytes()
    assert (plain / "tables.md").read_bytes() == (drawn / "tables.md").read_bytes()


def test_figures_exist_and_the_report_links_each(runs):
    plain, drawn, _ = runs
    assert not list(plain.glob("*.png"))
    pngs = sorted(drawn.glob("*.png"))
    names = {p.name for p in pngs}
    expected = {
        "fig10_hump_spectra.png",
        "fig11_accel_spectra.png",
        "fig16_frf_case5.png",
        "fig19_road_estimate.png",
        "fig20_errors_by_frf.png",
        "fig21_profile_psd.png",
        "fig22_errors_direct.png",
        "fig23_errors_shape.png",
        "fig24_online.png",
        "fig25_online_zoom.png",
    } | {f"errors_{m}.png" for m in STUDY.methods if m not in ("direct", "shape")}
    assert names == expected
    for p in pngs:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 1000
    report = (drawn / "report.md").read_text(encoding="utf-8")
    for name in names:
        assert f"]({name})" in report
    assert not list(drawn.glob(".*.tmp"))  # atomic writes leave no temporary files


def test_paper_cases_and_numbers_are_the_papers():
    # Paper Table 3 (Case 4 read as 20, 15, 11) and Tables 4-6 (method.md section 7).
    assert dict(PAPER_HUMP_CASES)["Case 4"] == (20.0, 15.0, 11.0)
    assert PAPER_EPS["shape"]["Case 1"]["A"] == pytest.approx(0.1026)
    assert PAPER_EPS["exact"]["D"] == pytest.approx(0.1639)
    assert Scenario().speeds_m_s == (20.0, 17.0, 15.0, 13.0, 11.0, 7.0, 5.0, -3.0)


def test_scenario_rejects_an_unknown_reference_case():
    with pytest.raises(InputError, match="reference case"):
        Scenario(reference_case="Case 9")
