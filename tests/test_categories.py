"""One table of IRI categories for report, map and plots; an ISO 8608 class agreeing with the IRI.

Roads from roadfrf's simulator (ISO 8608 series, :func:`roadfrf.model.roads.iso8608_road`).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import roadfrf
from roadfrf.assessment.categories import (
    RIDE_CATEGORIES,
    gd_n0_of_iri,
    iri_per_root_gd,
    iso8608_class_of_iri,
    legend_entries,
    ride_category,
    ride_colour,
)
from roadfrf.errors import InputError
from roadfrf.model.roads import ISO8608_GD_N0_M3, iso8608_road
from roadfrf.survey.aggregate import few_passes_warning, mean_interval, segment_statistics

IN_MI = 0.0254 / 1.609344  # m/km per in/mi


def test_the_map_colours_the_category_the_report_names():
    # Every IRI gets the colour of the category its report row names: at
    # 3 m/km both say "poor" (the map said "fair" beside a "poor" row).
    values = np.r_[np.linspace(0.0, 12.0, 1201), 95 * IN_MI, 170 * IN_MI, np.nan]
    colour_of = {name: colour for name, _, colour in RIDE_CATEGORIES}
    colour_of["no data"] = legend_entries()[-1][1]
    from roadfrf.survey.webmap import iri_colour

    for v, name in zip(values, ride_category(values), strict=True):
        assert iri_colour(v) == ride_colour(v) == colour_of[name], (v, name)
    assert ride_category([3.0]) == ("poor",)


def test_legend_names_the_scheme_bounds():
    from roadfrf.survey.webmap import _legend_html

    page = _legend_html()
    assert "FHWA" in page
    for name, _, span in legend_entries():
        assert name in page and span in page
    assert [e[2] for e in legend_entries()[:3]] == ["below 1.50", "1.50 to 2.68", "above 2.68"]


def test_the_plot_draws_the_categories():
    pytest.importorskip("matplotlib")
    x = np.arange(0.0, 400.0, 0.25)
    road = iso8608_road("B", road_length_m=400.0, seed=3)
    ax = roadfrf.iri(x, road.evaluate(x)).plot()
    labels = ax.get_legend_handles_labels()[1]
    for name, _, span in legend_entries()[:3]:
        assert f"{name} ({span})" in labels


def test_iri_of_an_iso_road_follows_the_correspondence():
    # A 4 km ISO 8608 road of each of classes A-D with waves of 0.35-90 m
    # (0.011-2.83 cycles/m, ISO's band), rated at 0.05 m: its IRI is c
    # sqrt(Gd(n0)) with c = 543.1 m/km per m^1.5 (measured -0.14 % to
    # +0.02 % over classes A-D, seeds 21-24: the series' amplitudes are the
    # PSD's own, only its phases are random). Tolerance 1 %.
    assert_allclose(iri_per_root_gd(), 543.1, rtol=2e-4)
    for seed, letter in enumerate("ABCD", start=21):
        road = iso8608_road(letter, road_length_m=4000.0, n_lower_cycles_m=0.011,
                            n_upper_cycles_m=2.83, seed=seed)  # fmt: skip
        x = np.arange(80_000) * 0.05  # the 4 km at 0.05 m, by one FFT
        measured = roadfrf.iri(x, road.sample(0.0, 0.05, x.size), iso_classes=False)
        expected = iri_per_root_gd() * np.sqrt(ISO8608_GD_N0_M3[letter])
        assert_allclose(measured.overall_iri_m_km, expected, rtol=0.01)


def test_class_of_an_iri():
    # class bounds: the class means' IRIs (2.17, 4.35, 8.69, 17.4 m/km) times sqrt(2) apart
    c = iri_per_root_gd()
    bounds = c * np.sqrt(2 * np.array([16e-6, 64e-6, 256e-6]))
    assert iso8608_class_of_iri(bounds * 0.999) == ("A", "B", "C")
    assert iso8608_class_of_iri(bounds * 1.001) == ("B", "C", "D")
    assert iso8608_class_of_iri([10.0, 15.0, 20.0, np.nan]) == ("C", "D", "D", "")
    assert_allclose(gd_n0_of_iri([c * np.sqrt(64e-6)]), [64e-6])
    with pytest.raises(InputError):
        iso8608_class_of_iri([-1.0])


def test_every_row_classes_as_its_iri_says(tmp_path):
    # An "estimate" that shrinks the short waves (a moving average over 1 m,
    # as an inverse's gain below 1 does): its PSD fitted over 0.7-50 m puts
    # it a class or two below the class of its IRI. By default the class is
    # that of the IRI, in every row, and the CSV says so.
    x = np.arange(0.0, 1000.0, 0.05)
    z = iso8608_road("D", road_length_m=1000.0, n_upper_cycles_m=2.83, seed=9).evaluate(x)
    shrunk = np.convolve(z, np.full(20, 1 / 20), mode="same")
    report = roadfrf.iri(x, shrunk)
    assert report.iso_class == iso8608_class_of_iri(report.iri_m_km)
    assert report.iso_class_from == "iri"
    assert_allclose(report.gd_n0_m3, gd_n0_of_iri(report.iri_m_km))
    psd = roadfrf.iri(x, shrunk, iso_class_from="psd")
    assert psd.iso_class_from == "psd" and psd.iso_class != report.iso_class
    assert np.all(psd.gd_n0_m3 < report.gd_n0_m3)  # the fitted spectrum reads low
    cols = report.columns()
    assert cols["iso8608_from"] == ["iri"] * len(report)
    assert list(cols)[list(cols).index("iso8608_class") + 1] == "iso8608_from"
    path = tmp_path / "iri.csv"
    roadfrf.io.write_iri(path, report)
    header = path.read_text().splitlines()[0].split(",")
    assert "iso8608_from" in header


def test_two_wheel_paths_class_their_mri():
    x = np.arange(0.0, 600.0, 0.05)
    left = iso8608_road("C", road_length_m=600.0, seed=1).evaluate(x)
    right = iso8608_road("C", road_length_m=600.0, seed=2).evaluate(x)
    from roadfrf.assessment.iri_paths import iri_wheel_paths

    report = iri_wheel_paths(x, left, right)
    assert report.iso_class == iso8608_class_of_iri(report.mri_m_km)
    assert report.iso_class_from == "iri"


def test_survey_segments_class_their_mean_iri_and_two_passes_are_said():
    # Three segments: two passes that agree closely, two far apart, three.
    iri = np.array([[8.0, 4.0, 10.0], [8.1, 9.0, 11.0], [np.nan, np.nan, 10.5]])
    stats = segment_statistics(iri, np.full(iri.shape, 1e-6))
    assert list(stats["iso8608_class"]) == list(iso8608_class_of_iri(stats["iri"]))
    low, high = mean_interval(iri)
    assert np.all(low > 0) and np.all(high > low)
    said = few_passes_warning(stats["passes"], low, high)
    assert len(said) == 1 and said[0].startswith("2 of 3 segments rest on two passes")
    assert "t = 12.7" in said[0]
    assert few_passes_warning(np.array([3, 4]), low[:2], high[:2]) == ()
