"""The study's figures (the paper's Figs. 10-25 and roadfrf's own), drawn by roadfrf.plot.

Everything shown was computed by :func:`roadfrf.study.run_study`; this
module only chooses the curves and their labels. matplotlib is imported
(through :mod:`roadfrf.plot`) when :func:`draw_figures` runs, not before.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.fft

from ..model.roads import hump_contacts, profile_psd
from .paper import PAPER_CASE_FIGURE, PAPER_METHODS
from .run import StudyResult
from .tables import percent

__all__ = ["draw_figures"]


def draw_figures(result: StudyResult, out_dir: Path) -> list[tuple[str, str]]:
    """Draw every figure of the study as a PNG file in ``out_dir``.

    Figs. 10-11 (spectra of the hump and of the body acceleration), 12-16
    (each hump case's FRFs against the exact one), 19-23 (the road, its
    estimates and their errors), 21 (profile PSDs on the ISO 8608 chart)
    and 24-25 (the online estimates), and an error figure per method of
    roadfrf's own. matplotlib is needed (through :mod:`roadfrf.plot`).

    Parameters
    ----------
    result : StudyResult
        What :func:`roadfrf.study.run_study` computed.
    out_dir : Path
        An existing folder; each file is written atomically.

    Returns
    -------
    list of (str, str)
        File name and explanation of each figure, in the report's order.
    """
    from .. import plot  # matplotlib only when figures are asked for

    sc = result.scenario
    car = sc.vehicle
    ref = sc.reference_case
    made: list[tuple[str, str]] = []

    # Figs. 10-11: spectra of the hump and of the body acceleration.
    speeds = [v for v in sc.spectra_speeds_m_s if v in result.humps] or list(result.humps)[:3]
    hump_curves, accel_curves = {}, {}
    for v in speeds:
        rec = result.humps[v]
        n_fft = scipy.fft.next_fast_len(rec.time_s.size, real=True)
        f = scipy.fft.rfftfreq(n_fft, 1.0 / sc.fs_hz)
        r = hump_contacts(rec.time_s, v, car.wheelbase_m, sc.hump_height_m, sc.hump_length_m)
        hump_curves[f"{v:g} m/s"] = (f, np.abs(scipy.fft.rfft(r[0], n_fft)) / sc.fs_hz)
        accel_curves[f"{v:g} m/s"] = (
            f,
            np.abs(scipy.fft.rfft(rec.channels["body"], n_fft)) / sc.fs_hz,
        )
    plot.spectra(
        out_dir / "fig10_hump_spectra.png",
        hump_curves,
        title="Hump under the rear wheel (Fig. 10)",
        ylabel="|R1(f)| (m s)",
    )
    made.append(
        (
            "fig10_hump_spectra.png",
            "Spectrum of the hump under the rear wheel at three speeds: faster crossings spread "
            "the excitation to higher frequencies, with zeros at multiples of v / l.",
        )
    )
    plot.spectra(
        out_dir / "fig11_accel_spectra.png",
        accel_curves,
        title="Body acceleration over the hump (Fig. 11)",
        ylabel="|Y_body(f)| (m/s)",
    )
    made.append(
        (
            "fig11_accel_spectra.png",
            "Spectrum of the measured body acceleration for the same tests, noise included.",
        )
    )

    # Figs. 12-16: FRF amplitudes per hump case.
    f_log = np.geomspace(0.1, 50.0, 800)
    exact = result.frfs["exact", "exact"]
    for case, _ in sc.hump_cases:
        curves = {}
        direct = result.frfs[case, "direct"]
        fd = direct.model.freq_hz
        keep = (fd >= 0.1) & (fd <= 50.0)
        curves["direct"] = (fd[keep], direct.response(fd[keep], ("body",))[0])
        shape = result.frfs[case, "shape"]
        fs_ = f_log[(f_log >= shape.band_hz[0]) & (f_log <= shape.band_hz[1])]
        curves["shape"] = (fs_, shape.response(fs_, ("body",))[0])
        for method in sc.methods:
            if method not in PAPER_METHODS:
                curves[method] = (f_log, result.frfs[case, method].response(f_log, ("body",))[0])
        curves["exact"] = (f_log, exact.response(f_log, ("body",))[0])
        slug = case.lower().replace(" ", "")
        paper_no = PAPER_CASE_FIGURE.get(case)
        name = f"fig{paper_no}_frf_{slug}.png" if paper_no else f"frf_{slug}.png"
        fig_no = f" (Fig. {paper_no})" if paper_no else ""
        plot.frf_amplitudes(
            out_dir / name,
            curves,
            title=f"Body sensor FRF, {case}: "
            f"{', '.join(f'{v:g}' for v in dict(sc.hump_cases)[case])} m/s{fig_no}",
        )
        made.append(
            (
                name,
                f"|Hyr| of the body sensor to the rear and front contact identified from the "
                f"{case} hump tests ({', '.join(sc.methods)}) against the exact FRF.",
            )
        )

    # Fig. 19: road and estimates, with a zoom.
    x = result.drive.truth.distance_m
    truth = result.drive.truth.elevation_m
    first = sc.sensor_cases[0][0]
    est = {m: result.estimates[m, first] for m in (*sc.methods, "exact")}
    plot.road_with_zoom(
        out_dir / "fig19_road_estimate.png",
        x,
        truth,
        {"modal": est["modal"], "exact": est["exact"]},
        zoom_m=sc.zoom_m,
        zoom_extra={"direct": est["direct"], "shape": est["shape"]},
        title=f"Road and its estimates, sensors {first}, FRFs of {ref} (Fig. 19)",
    )
    made.append(
        (
            "fig19_road_estimate.png",
            f"The simulated road and its estimates (sensor case {first}, FRFs of {ref}) over the "
            f"whole drive and zoomed to {sc.zoom_m[0]:g}-{sc.zoom_m[1]:g} m.",
        )
    )

    # Fig. 20: errors of each FRF, sensor case A; Figs. 22-23 (and roadfrf's own): per sensor case.
    eps_first = {m: result.eps[m][ref][first] for m in sc.methods} | {
        "exact": result.eps["exact"][first]
    }
    plot.error_curves(
        out_dir / "fig20_errors_by_frf.png",
        x,
        {f"{m} ({percent(eps_first[m])} %)": est[m] - truth for m in est},
        title=f"Estimate - truth, sensors {first}, FRFs of {ref} (Fig. 20)",
    )
    made.append(
        (
            "fig20_errors_by_frf.png",
            f"Error (estimate - truth) with each FRF for sensor case {first}; "
            "the legend gives eps.",
        )
    )
    own = [(f"errors_{m}.png", m, "") for m in sc.methods if m not in PAPER_METHODS]
    for fig_name, method, paper_fig in (
        ("fig22_errors_direct.png", "direct", " (Fig. 22)"),
        ("fig23_errors_shape.png", "shape", " (Fig. 23)"),
        *own,
    ):
        curves = {
            f"{s} ({percent(result.eps[method][ref][s])} %)": result.estimates[method, s] - truth
            for s, _ in sc.sensor_cases
        }
        plot.error_curves(
            out_dir / fig_name,
            x,
            curves,
            title=f"Estimate - truth, {method} FRF of {ref}, sensor cases{paper_fig}",
        )
        made.append((fig_name, f"Error per sensor case with the {method} FRF of {ref}."))

    # Fig. 21: profile PSDs on the ISO 8608 chart.
    psd = {"truth": profile_psd(x, truth)}
    for m in est:
        psd[m] = profile_psd(x, est[m])
    plot.iso_psd(
        out_dir / "fig21_profile_psd.png",
        psd,
        title=f"Profile PSD, sensors {first}, FRFs of {ref} (Fig. 21)",
    )
    made.append(
        (
            "fig21_profile_psd.png",
            "Displacement PSD of the road and of the estimates on the ISO 8608 chart (lines: "
            "class boundaries); estimates fall off outside the band of waves they are judged in.",
        )
    )

    # Figs. 24-25: the online estimate.
    on = result.online
    if on is not None:
        xo = on["drive"].truth.distance_m
        to = on["drive"].truth.elevation_m
        prof = on["profiles"]
        plot.profiles(
            out_dir / "fig24_online.png",
            xo,
            {"truth": to, "online (stream)": prof["stream"]},
            title=f"Online estimate, {sc.online_length_m:g} m (Fig. 24)",
        )
        made.append(("fig24_online.png", "The online drive's road and its streaming estimate."))
        lo, hi = sc.online_zoom_m
        plot.profiles(
            out_dir / "fig25_online_zoom.png",
            xo,
            {
                "truth": to,
                "offline": prof["offline"],
                "online (stream)": prof["stream"],
                "online (paper)": prof["paper"],
            },
            xlim=(lo, hi),
            title=f"Online estimates, {lo:g}-{hi:g} m (Fig. 25)",
        )
        made.append(
            (
                "fig25_online_zoom.png",
                f"Zoom to {lo:g}-{hi:g} m: truth, offline, streaming and the paper's windowed "
                "online estimate.",
            )
        )
    return made
