"""The survey as a web map (``map.html``): Leaflet through folium, a colour per ride category.

Each segment is a line along the reference line coloured by its mean IRI's
ride category (:data:`roadfrf.assessment.categories.RIDE_CATEGORIES`, the
one table of the IRI report's ``ride`` column and of every legend; a full
car's pass counts with its MRI), with a
popup of its figures (with full cars' passes, a line of the left and right
wheel path's IRI and the MRI over them) and of every pass's IRI there, and
a legend. The page works offline: Leaflet 1.9.4 (BSD-2-Clause,
its licence in ``static/LEAFLET_LICENSE``) is inlined from the copy shipped
with roadfrf instead of loaded from a CDN, and folium's other default
scripts (jQuery, Bootstrap, Awesome Markers), which the page does not use,
are left out. Only the OpenStreetMap background tiles need the network;
without it the segments show on a blank background.

A road driven both ways has its two lanes drawn side by side, each
:data:`LANE_DRAWN_APART_M` / 2 to the right of its direction of travel (the
files keep them on the line). Element names are numbered in order instead
of folium's random ones, so the same survey gives the same bytes.
"""

from __future__ import annotations

import html
from importlib import resources

import numpy as np

from ..assessment.categories import NO_DATA_COLOUR, RIDE_CATEGORIES, legend_entries, ride_colour
from ..io.atomic import atomic_write
from .features import segment_features

__all__ = [
    "IRI_CLASSES_M_KM",
    "NO_DATA_COLOUR",
    "iri_colour",
    "map_document",
    "popup_html",
    "write_map_html",
]

#: Upper bounds of the map's IRI categories (m/km), their colours and names:
#: :data:`roadfrf.assessment.categories.RIDE_CATEGORIES`, read from there.
IRI_CLASSES_M_KM = tuple((upper, colour, name) for name, upper, colour in RIDE_CATEGORIES)


def iri_colour(iri_m_km: float) -> str:
    """The map's colour for an IRI: its ride category's.

    Parameters
    ----------
    iri_m_km : float
        IRI (m/km); NaN for none.

    Returns
    -------
    str
        A CSS colour (:func:`roadfrf.assessment.categories.ride_colour`).
    """
    return ride_colour(iri_m_km)


def _static(name: str) -> str:
    return resources.files("roadfrf.survey").joinpath("static", name).read_text(encoding="utf-8")


def _fmt(value, unit: str = "") -> str:
    v = float(value)
    return f"{v:.2f}{unit}" if np.isfinite(v) else "no data"


def popup_html(result, j: int, road_names: dict | None = None) -> str:
    """A segment row's popup: its lane, figures and every pass's IRI, as HTML.

    Parameters
    ----------
    result : SurveyResult
        The survey.
    j : int
        The row.
    road_names : dict of str to str, optional
        Each road's name as written; the reference's own by default.

    Returns
    -------
    str
        The popup's HTML, text escaped.
    """
    seg = result.segments
    road = seg["road"][j] if road_names is None else road_names[seg["road"][j]]
    lane = f"{html.escape(str(road))}, {seg['direction'][j]}"
    rows = [
        f"<b>Segment {int(seg['segment'][j])}</b> ({lane}): {seg['start_m'][j]:.0f} to "
        f"{seg['end_m'][j]:.0f} m",
        f"IRI {_fmt(seg['iri'][j], ' m/km')} (95 % interval {_fmt(seg['iri_low'][j])} to "
        f"{_fmt(seg['iri_high'][j])})",
        f"spread between passes {_fmt(seg['iri_std'][j], ' m/km')}",
        f"passes {int(seg['passes'][j])}, ISO 8608 class {seg['iso8608_class'][j] or '-'}",
    ]
    if int(seg["passes_needed"][j]):
        share = next((x["precision"] for x in result.lanes), 0.05)
        rows.append(f"passes for a {100 * share:g} % interval: {int(seg['passes_needed'][j])}")
    if "mri" in seg:  # full cars' passes: each wheel path and their mean
        rows.insert(
            2,
            f"left {_fmt(seg['iri_left'][j])}, right {_fmt(seg['iri_right'][j])}, "
            f"MRI {_fmt(seg['mri'][j], ' m/km')}",
        )
    passes = [
        f"{html.escape(p.name)}: {p.iri_m_km[j]:.2f}"
        for p in result.passes
        if np.isfinite(p.iri_m_km[j])
    ]
    body = "<br>".join(rows)
    if passes:
        body += "<br><i>IRI per pass (m/km)</i><br>" + "<br>".join(passes)
    return f"<div style='font: 12px sans-serif; min-width: 220px'>{body}</div>"


def _legend_html() -> str:
    items = []
    for name, colour, span in legend_entries():
        label = f"{name} ({span} m/km)" if span else name
        items.append(
            f"<div><span style='display:inline-block;width:18px;height:4px;background:{colour};"
            f"vertical-align:middle;margin-right:6px'></span>{label}</div>"
        )
    return (
        "<div id='roadfrf-legend' style='position:fixed;bottom:28px;right:12px;z-index:1000;"
        "background:white;padding:6px 10px;border:1px solid #999;font:12px sans-serif'>"
        "<b>IRI (m/km), FHWA ride quality</b>" + "".join(items) + "</div>"
    )


#: How far apart a road's two lanes are drawn on the map (m), each on its side of the line.
LANE_DRAWN_APART_M = 8.0


def _to_the_right(coordinates: list, plane, metres: float) -> list:
    """A line's ``[lon, lat]`` points moved ``metres`` to the right of its direction."""
    lon, lat = np.array(coordinates, dtype=float).T
    x, y = plane.to_xy(lat, lon)
    dx, dy = np.gradient(x), np.gradient(y)
    norm = np.maximum(np.hypot(dx, dy), 1e-9)
    lon2, lat2 = plane.to_lonlat(x + metres * dy / norm, y - metres * dx / norm)
    return [[round(float(a), 7), round(float(b), 7)] for a, b in zip(lon2, lat2, strict=True)]


def _style(feature) -> dict:
    return {"color": feature["properties"]["colour"], "weight": 6, "opacity": 0.9}


def _highlight(feature) -> dict:
    return {"weight": 9}


def _numbered(element, counter=None) -> None:
    """Every element's id replaced by its number in the tree, depth first."""
    counter = counter if counter is not None else [0]
    counter[0] += 1
    element._id = f"{counter[0]:08d}"
    for child in list(element._children.values()):
        _numbered(child, counter)


def map_document(result, *, tiles: bool = True, road_names: dict | None = None):
    """The survey's map as a folium Map, ready to render.

    Parameters
    ----------
    result : SurveyResult
        The survey.
    tiles : bool
        Add the OpenStreetMap background.
    road_names : dict of str to str, optional
        Each road's name as written; the reference's own by default.

    Returns
    -------
    folium.Map
        The map.
    """
    import folium

    roads = list(result.reference.roads.values())
    lon, lat = roads[0].plane.to_lonlat(
        np.concatenate([r.x_m for r in roads]), np.concatenate([r.y_m for r in roads])
    )
    fmap = folium.Map(
        location=[float(np.mean(lat)), float(np.mean(lon))],
        tiles="OpenStreetMap" if tiles else None,
        zoom_start=14,
        control_scale=True,
    )
    fmap.default_js = []  # Leaflet is inlined below; nothing else is used
    fmap.default_css = []
    fmap.glyphicons_css = ""  # for markers, which the map has none of
    root = fmap.get_root()
    root.header.add_child(folium.Element('<link rel="icon" href="data:,">'), name="no_icon")
    root.header.add_child(
        folium.Element(f"<style>{_static('leaflet.css')}</style>"), name="leaflet_css"
    )
    root.header.add_child(
        folium.Element(f"<script>{_static('leaflet.js')}</script>"), name="leaflet_js"
    )
    seg = result.segments
    doc = segment_features(result, road_names)
    both = {
        r for r in seg["road"] if {"forward", "backward"} <= set(seg["direction"][seg["road"] == r])
    }
    for j, feature in enumerate(doc["features"]):  # a road's two lanes drawn side by side
        if seg["road"][j] in both:
            plane = result.reference.roads[seg["road"][j]].plane
            feature["geometry"]["coordinates"] = _to_the_right(
                feature["geometry"]["coordinates"], plane, LANE_DRAWN_APART_M / 2
            )
    for j, feature in enumerate(doc["features"]):  # what the popup and the tooltip show
        props = feature["properties"]
        props["colour"] = iri_colour(seg["iri"][j])
        props["popup"] = popup_html(result, j, road_names)
        props["tooltip"] = (
            f"{seg['start_m'][j]:.0f}-{seg['end_m'][j]:.0f} m: IRI {_fmt(seg['iri'][j])}"
        )
    folium.GeoJson(
        doc,
        name="segments",
        style_function=_style,
        highlight_function=_highlight,
        popup=folium.GeoJsonPopup(fields=["popup"], labels=False, max_width=360),
        tooltip=folium.GeoJsonTooltip(fields=["tooltip"], labels=False),
    ).add_to(fmap)
    fmap.fit_bounds(
        [[float(np.min(lat)), float(np.min(lon))], [float(np.max(lat)), float(np.max(lon))]]
    )
    root.html.add_child(folium.Element(_legend_html()), name="legend")
    _numbered(root)
    return fmap


def write_map_html(result, path, *, tiles: bool = True, road_names: dict | None = None) -> None:
    """Write the survey's map as one self-contained HTML file, atomically.

    Parameters
    ----------
    result : SurveyResult
        The survey.
    path : str or os.PathLike
        The file (``map.html``).
    tiles : bool
        Add the OpenStreetMap background (the only part that needs the network).
    road_names : dict of str to str, optional
        Each road's name as written; the reference's own by default.
    """
    text = map_document(result, tiles=tiles, road_names=road_names).get_root().render()
    with atomic_write(path) as fh:
        fh.write(text)
