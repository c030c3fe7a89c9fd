"""The survey's map as a PNG for reports (matplotlib, no background tiles).

The same segments and colours as :mod:`roadfrf.survey.webmap`, drawn in the
survey's local plane (metres east and north, equal scale), with the
chainage marked every kilometre and the legend of the ride categories
(:func:`roadfrf.assessment.categories.legend_entries`). Written
without the PNG's software and date fields, so the same survey gives the
same bytes.
"""

from __future__ import annotations

import numpy as np

from ..assessment.categories import legend_entries
from ..io.atomic import atomic_write
from .webmap import iri_colour

__all__ = ["write_map_png"]


def write_map_png(result, path, *, dpi: int = 120) -> None:
    """Draw the segments coloured by IRI and write the PNG, atomically.

    Parameters
    ----------
    result : SurveyResult
        The survey.
    path : str or os.PathLike
        The file (``map.png``).
    dpi : int
        Resolution (dots per inch).
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    line = result.reference.line
    seg = result.segments
    fig = Figure(figsize=(8, 6), dpi=dpi)
    ax = fig.add_subplot()
    x0, y0 = float(np.mean(line.x_m)), float(np.mean(line.y_m))
    for j in range(seg["start_m"].size):  # one line per segment
        line = result.reference.roads[seg["road"][j]]
        inside = (line.chainage_m > seg["start_m"][j]) & (line.chainage_m < seg["end_m"][j])
        c = np.concatenate([[seg["start_m"][j]], line.chainage_m[inside], [seg["end_m"][j]]])
        x, y = line.point_at(c)
        ax.plot(x - x0, y - y0, color=iri_colour(seg["iri"][j]), linewidth=4, solid_capstyle="butt")
    for line in result.reference.roads.values():
        for km in np.arange(0.0, line.length_m + 1e-9, 1000.0):
            x, y = line.point_at(km)
            ax.plot([x - x0], [y - y0], "k|", markersize=10)
            ax.annotate(f"{km / 1000:g} km", (x - x0, y - y0), textcoords="offset points",
                        xytext=(4, 4), fontsize=8)  # fmt: skip
    handles = [
        Line2D([], [], color=colour, linewidth=4, label=f"{name} ({span})" if span else name)
        for name, colour, span in legend_entries()
    ]
    ax.legend(handles=handles, title="IRI (m/km), FHWA", fontsize=8, loc="best")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(
        f"{len(result.passes)} passes, {seg['start_m'].size} segments of {result.segment_m:g} m"
    )
    ax.grid(True, linewidth=0.3)
    fig.tight_layout()
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format="png", metadata={"Software": None})
