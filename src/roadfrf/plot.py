"""Figures of roadfrf as PNG files (matplotlib, imported only here).

Each function draws one figure from arrays computed elsewhere and writes it
atomically; nothing here computes what a figure shows. Figures are built on
:class:`matplotlib.figure.Figure` with the Agg canvas, so no global pyplot
state or interactive backend is touched, and they are saved without the
software tag or a date, so the same data give the same PNG bytes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.stats
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .io.atomic import atomic_write
from .model.roads import ISO8608_GD_N0_M3, REFERENCE_CYCLES_M

__all__ = [
    "spectra",
    "frf_amplitudes",
    "road_with_zoom",
    "error_curves",
    "iso_psd",
    "profiles",
]

#: Resolution of every figure (dots per inch).
DPI = 110

#: One look per curve label, the same in every figure.
STYLES = {
    "truth": dict(color="black", lw=1.2),
    "direct": dict(color="tab:orange", lw=0.8),
    "shape": dict(color="tab:green", lw=1.0),
    "modal": dict(color="tab:blue", lw=1.0),
    "halfcar": dict(color="tab:cyan", lw=1.0, ls="-."),
    "exact": dict(color="tab:red", lw=1.0, ls="--"),
    "offline": dict(color="tab:purple", lw=1.0),
    "online (stream)": dict(color="tab:blue", lw=1.0),
    "online (paper)": dict(color="tab:orange", lw=1.0, ls="--"),
}


def _style(label: str, i: int) -> dict:
    key = label.split(" (")[0] if label not in STYLES else label
    return dict(STYLES.get(key, dict(color=f"C{i % 10}", lw=1.0)))


def _figure(width_in: float, height_in: float) -> Figure:
    fig = Figure(figsize=(width_in, height_in), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path) -> None:
    with atomic_write(Path(path), "wb") as fh:
        fig.savefig(fh, format="png", dpi=DPI, metadata={"Software": None})


def spectra(path, curves: dict, *, title: str, ylabel: str, xlim_hz=(0.1, 50.0)) -> None:
    """Amplitude spectra on log-log axes.

    Parameters
    ----------
    path : str or os.PathLike
        PNG file to write (atomically).
    curves : dict
        Label to ``(freq_hz, amplitude)``; zero amplitudes are not drawn.
    title : str
        Figure title.
    ylabel : str
        Label of the amplitude axis, with its unit.
    xlim_hz : (float, float)
        Frequency range shown (Hz).
    """
    fig = _figure(7.0, 4.0)
    ax = fig.add_subplot()
    for i, (label, (f, a)) in enumerate(curves.items()):
        keep = (f >= xlim_hz[0]) & (f <= xlim_hz[1]) & (a > 0)
        ax.loglog(f[keep], a[keep], label=label, **dict(color=f"C{i}", lw=1.0))
    ax.set(xlim=xlim_hz, xlabel="frequency (Hz)", ylabel=ylabel, title=title)
    ax.grid(True, which="both", lw=0.3)
    ax.legend()
    _save(fig, path)


def frf_amplitudes(path, curves: dict, *, title: str, xlim_hz=(0.1, 50.0)) -> None:
    """``|Hyr|`` of one sensor to the rear and front contact, log-log (paper Figs. 12-16).

    Parameters
    ----------
    path : str or os.PathLike
        PNG file to write (atomically).
    curves : dict
        Label to ``(freq_hz, H)`` with ``H`` of shape (2, nf), complex, s^-2.
    title : str
        Figure title.
    xlim_hz : (float, float)
        Frequency range shown (Hz).
    """
    fig = _figure(10.0, 4.2)
    axes = fig.subplots(1, 2, sharey=True)
    for i, (label, (f, H)) in enumerate(curves.items()):
        style = _style(label, i)
        if label == "direct":
            style.update(lw=0.6, alpha=0.8)
        for ax, h in zip(axes, np.abs(H), strict=True):
            keep = (f >= xlim_hz[0]) & (f <= xlim_hz[1]) & (h > 0)
            ax.loglog(f[keep], h[keep], label=label, **style)
    for ax, contact in zip(axes, ("rear", "front"), strict=True):
        ax.set(xlim=xlim_hz, xlabel="frequency (Hz)", title=f"to the {contact} contact")
        ax.grid(True, which="both", lw=0.3)
    axes[0].set_ylabel("|Hyr| (m/s² per m)")
    axes[0].legend()
    fig.suptitle(title)
    _save(fig, path)


def _draw_profiles(ax, x, curves: dict, xlim=None) -> None:
    for i, (label, y) in enumerate(curves.items()):
        if xlim is not None:
            keep = (x >= xlim[0]) & (x <= xlim[1])
            ax.plot(x[keep], 1000 * y[keep], label=label, **_style(label, i))
        else:
            ax.plot(x, 1000 * y, label=label, **_style(label, i))
    ax.set(xlabel="distance (m)", ylabel="elevation (mm)")
    if xlim is not None:
        ax.set_xlim(xlim)
    ax.grid(True, lw=0.3)
    # A zoom shows few samples, so the least crowded corner is cheap to find.
    ax.legend(loc="upper right" if xlim is None else "best", fontsize="small")


def road_with_zoom(
    path,
    distance_m,
    truth_m,
    estimates: dict,
    *,
    zoom_m,
    title: str,
    zoom_extra: dict | None = None,
) -> None:
    """The road and its estimates over the whole drive and zoomed (paper Fig. 19).

    Parameters
    ----------
    path : str or os.PathLike
        PNG file to write (atomically).
    distance_m : array_like
        Distance of each sample (m).
    truth_m : array_like
        True elevation (m).
    estimates : dict
        Label to elevation (m), drawn in both panels.
    zoom_m : (float, float)
        Distance range of the zoom (m).
    title : str
        Figure title.
    zoom_extra : dict, optional
        Label to elevation (m), drawn in the zoom only.
    """
    fig = _figure(10.0, 6.5)
    top, bottom = fig.subplots(2, 1)
    _draw_profiles(top, distance_m, {"truth": truth_m, **estimates})
    top.set_title("whole drive")
    _draw_profiles(
        bottom, distance_m, {"truth": truth_m, **(zoom_extra or {}), **estimates}, xlim=zoom_m
    )
    bottom.set_title(f"{zoom_m[0]:g}-{zoom_m[1]:g} m")
    fig.suptitle(title)
    _save(fig, path)


def error_curves(path, distance_m, errors: dict, *, title: str) -> None:
    """Estimate minus truth, one panel per curve, common axes (paper Figs. 20, 22-23).

    Parameters
    ----------
    path : str or os.PathLike
        PNG file to write (atomically).
    distance_m : array_like
        Distance of each sample (m).
    errors : dict
        Label to estimate minus truth (m).
    title : str
        Figure title.
    """
    n = len(errors)
    fig = _figure(10.0, 1.6 + 1.5 * n)
    axes = np.atleast_1d(fig.subplots(n, 1, sharex=True, sharey=True))
    for i, (ax, (label, e)) in enumerate(zip(axes, errors.items(), strict=True)):
        ax.plot(distance_m, 1000 * e, **{**_style(label, i), "ls": "-", "lw": 0.6})
        ax.set_ylabel("error (mm)")
        ax.text(
            0.01,
            0.92,
            label,
            transform=ax.transAxes,
            va="top",
            fontsize="small",
            bbox=dict(facecolor="white", edgecolor="none", alpha=0.8),
        )
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("distance (m)")
    fig.suptitle(title)
    _save(fig, path)


def iso_psd(path, psd: dict, *, title: str, band_cycles_m=(0.011, 2.83)) -> None:
    """Displacement PSDs on the ISO 8608 class chart (paper Fig. 21).

    ``psd``: label to ``(n_cycles_m, Gd_m3)``. The grey lines are the class
    boundaries ``Gd(n) = b (n / n0)^-2``, ``b`` a factor 2 either side of the
    class means (:data:`roadfrf.model.roads.ISO8608_GD_N0_M3`).

    Parameters
    ----------
    path : str or os.PathLike
        PNG file to write (atomically).
    psd : dict
        Label to ``(n_cycles_m, Gd_m3)``.
    title : str
        Figure title.
    band_cycles_m : (float, float)
        Spatial-frequency range shown (cycles/m).
    """
    fig = _figure(7.5, 5.0)
    ax = fig.add_subplot()
    n_line = np.geomspace(*band_cycles_m, 50)
    means = list(ISO8608_GD_N0_M3.items())
    bounds = [means[0][1] / 2] + [gd * 2 for _, gd in means]
    for b in bounds:
        ax.loglog(n_line, b * (n_line / REFERENCE_CYCLES_M) ** -2, color="0.6", lw=0.6)
    truth_n, truth_g = psd.get("truth", next(iter(psd.values())))
    core = (truth_n >= 0.03) & (truth_n <= 1.4) & (truth_g > 0)
    lo = 0.2 * truth_g[core].min() if core.any() else 1e-10
    hi = 5.0 * truth_g[core].max() if core.any() else 1e-2
    for i, (label, (n, g)) in enumerate(psd.items()):
        keep = (n >= band_cycles_m[0]) & (n <= band_cycles_m[1]) & (g > 0)
        ax.loglog(n[keep], g[keep], label=label, **_style(label, i))
    x_text = 1.8
    for letter, gd in means:
        y = gd * (x_text / REFERENCE_CYCLES_M) ** -2
        if lo < y < hi:
            ax.text(x_text, y, letter, color="0.4", ha="center", va="center", fontsize="small")
    ax.set(
        xlim=band_cycles_m,
        ylim=(lo, hi),
        xlabel="spatial frequency n (cycles/m)",
        ylabel="Gd(n) (m³)",
        title=title,
    )
    ax.grid(True, which="both", lw=0.3)
    ax.legend(loc="upper right")
    _save(fig, path)


def profiles(path, distance_m, curves: dict, *, title: str, xlim=None) -> None:
    """Elevation profiles against distance, optionally within ``xlim`` (paper Figs. 24-25).

    Parameters
    ----------
    path : str or os.PathLike
        PNG file to write (atomically).
    distance_m : array_like
        Distance of each sample (m).
    curves : dict
        Label to elevation (m).
    title : str
        Figure title.
    xlim : (float, float), optional
        Distance range shown (m).
    """
    fig = _figure(10.0, 4.0)
    ax = fig.add_subplot()
    _draw_profiles(ax, np.asarray(distance_m), curves, xlim=xlim)
    ax.set_title(title)
    _save(fig, path)


def plot_profile(profile, ax=None, *, truth=None):
    """Draw a profile's elevation (mm) against distance (m), and a reference beside it.

    Parameters
    ----------
    profile : roadfrf.records.Profile
        The estimate.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure's when omitted.
    truth : roadfrf.records.Profile, optional
        A reference drawn with it.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn in; with the profile's posterior band (a central 90 %,
        ``elevation_m -+ 1.645 elevation_std_m``) shaded when it has one.
    """
    if ax is None:
        ax = _figure(10.0, 4.0).add_subplot()
    curves = {"estimate": profile.elevation_m}
    if truth is not None:
        curves = {
            "truth": np.interp(profile.distance_m, truth.distance_m, truth.elevation_m),
            **curves,
        }
    x = np.asarray(profile.distance_m)
    std = getattr(profile, "elevation_std_m", None)
    if std is not None:  # the posterior's band: +-z sigma for a central 90 %
        z = scipy.stats.norm.ppf(0.95)
        low, high = profile.elevation_m - z * std, profile.elevation_m + z * std
        ax.fill_between(x, 1000 * low, 1000 * high, color="0.8", lw=0, label="90 % band")
    _draw_profiles(ax, x, curves)
    return ax


def plot_iri(report, ax=None):
    """Draw an IRI report: each segment's IRI as a step over its extent, and the overall IRI.

    Behind them, the bands of the ride categories
    (:data:`roadfrf.assessment.categories.RIDE_CATEGORIES`, FHWA's), named
    in the legend with their bounds.

    Parameters
    ----------
    report : roadfrf.assessment.roughness.IRIReport
        Segments' start and end (m) and IRI (m/km), and the overall IRI.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure's when omitted.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn in.
    """
    from .assessment.categories import RIDE_CATEGORIES, legend_entries

    if ax is None:
        ax = _figure(10.0, 4.0).add_subplot()
    edges = np.append(report.start_m, report.end_m[-1:])
    finite = np.asarray(report.iri_m_km)[np.isfinite(report.iri_m_km)]
    top = max(1.1 * float(np.max(finite)) if finite.size else 0.0, RIDE_CATEGORIES[-2][1])
    lower = 0.0
    for (_, upper, _), (name, colour, span) in zip(RIDE_CATEGORIES, legend_entries()[:-1],
                                                   strict=True):  # fmt: skip
        # the ride categories' bands behind the segments, from the one table
        ax.axhspan(lower, min(upper, top), color=colour, alpha=0.15, lw=0, label=f"{name} ({span})")
        lower = upper
    ax.stairs(report.iri_m_km, edges, label="segments", color="tab:blue", lw=1.2)
    overall = report.overall_iri_m_km
    ax.axhline(overall, color="black", lw=0.8, ls="--", label=f"overall {overall:.2f} m/km")
    ax.set(xlabel="distance (m)", ylabel="IRI (m/km)")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, lw=0.3)
    ax.legend(loc="upper right", fontsize="small")
    return ax
