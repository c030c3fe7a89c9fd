"""The study's tables: ``tables.json`` (method.md section 9) and Markdown.

:func:`tables_json` gives the errors in the layout of method.md section 9
(fractions, six significant digits, so the bytes do not depend on the last
bits of a float); :func:`tables_markdown` the same as Markdown, the paper's
numbers beside roadfrf's; :func:`report_markdown` adds the figures.
"""

from __future__ import annotations

import numpy as np

from .paper import PAPER_EPS, PAPER_METHODS, PAPER_NATURAL_FREQ_HZ
from .run import EVALUATION_BAND_M, ONLINE_SCHEMES, StudyResult

__all__ = [
    "JSON_DIGITS",
    "tables_json",
    "tables_markdown",
    "report_markdown",
    "percent",
]

#: Significant digits of every number in tables.json (reproducible bytes).
JSON_DIGITS = 6


def _round(value, digits: int = JSON_DIGITS):
    """Floats to ``digits`` significant digits, recursively (reproducible JSON bytes)."""
    if isinstance(value, dict):
        return {str(k): _round(v, digits) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_round(v, digits) for v in value]
    if isinstance(value, (bool, str)) or value is None:
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    x = float(value)
    return float(f"{x:.{digits}g}") if np.isfinite(x) else None


def tables_json(result: StudyResult) -> dict:
    """The tables in the format of method.md section 9, plus the study's extras.

    Parameters
    ----------
    result : StudyResult
        What :func:`roadfrf.study.run_study` computed.

    Returns
    -------
    dict
        ``direct``, ``shape``, ``modal`` (and every further method of the
        scenario, under its name): ``{case: {sensor_case: eps}}``;
        ``exact``: ``{sensor_case: eps}``; eps as fractions, Eq. 33 over
        the whole record. ``band``: the same judged in the road's band of
        waves; ``band_definition``; ``frf_model_kept``; ``wiener_bound``;
        ``online``; ``natural_frequencies_hz``; ``paper``: the paper's
        values in the same layout; ``scenario``. Every float rounded to
        :data:`JSON_DIGITS` significant digits.
    """
    sc = result.scenario
    methods = (*sc.methods, "exact")
    out = {m: result.eps[m] for m in methods}
    out["band"] = {m: result.eps_band[m] for m in methods}
    # What each identification kept (a method may fall back to a simpler model).
    out["frf_model_kept"] = {
        m: {case: result.frfs[case, m].method for case, _ in sc.hump_cases} for m in sc.methods
    }
    out["band_definition"] = {"wavelength_m": list(EVALUATION_BAND_M), "drop_s": sc.drop_s}
    out["wiener_bound"] = result.wiener
    out["natural_frequencies_hz"] = [float(f) for f in result.natural_freq_hz]
    out["paper"] = {**PAPER_EPS, "natural_frequencies_hz": list(PAPER_NATURAL_FREQ_HZ)}
    out["scenario"] = sc.describe()
    if result.online is not None:
        out["online"] = {k: v for k, v in result.online.items() if k not in ("profiles", "drive")}
    return _round(out)


def percent(x: float | None) -> str:
    """A fraction as a percentage with two decimals, ``"-"`` for none.

    Parameters
    ----------
    x : float or None
        A fraction (0.1026 for 10.26 %).

    Returns
    -------
    str
        ``"10.26"``, or ``"-"``.
    """
    return "-" if x is None else f"{100 * x:.2f}"


def _md_table(header: list[str], rows: list[list[str]]) -> str:
    """A Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def tables_markdown(result: StudyResult) -> str:
    """The tables as Markdown, the paper's numbers beside roadfrf's.

    Parameters
    ----------
    result : StudyResult
        What :func:`roadfrf.study.run_study` computed.

    Returns
    -------
    str
        Tables 2-6, roadfrf's own methods, the band form and the online
        study, with the scenario and the error's definition.
    """
    sc = result.scenario
    cases = [name for name, _ in sc.hump_cases]
    sensor_names = [name for name, _ in sc.sensor_cases]
    sensor_text = "; ".join(f"{n} = {', '.join(s)}" for n, s in sc.sensor_cases)
    parts = [
        "# The paper's numerical study, recomputed by roadfrf",
        "",
        f"Scenario: the Table 1 half car, fs = {sc.fs_hz:g} Hz, {100 * sc.noise:g} % sensor noise; "
        f"humps h = {sc.hump_height_m:g} m, l = {sc.hump_length_m:g} m (one recording per speed, "
        f"shared by the cases); road class {sc.road_class}, {sc.road_length_m:g} m at "
        f"{sc.speed_m_s:g} m/s; sensor cases {sensor_text}. Seed {sc.seed}.",
        "",
        'eps is Eq. 33, `||r_est - r|| / ||r||` on the rear track, in %. "Whole record" is the '
        "paper's form. \"Band\" judges estimate and truth in the road's band of waves "
        f"({EVALUATION_BAND_M[0]:g}-{EVALUATION_BAND_M[1]:g} m wavelength, FFT mask) with "
        f"{sc.drop_s:g} s dropped at each end. The Wiener bound uses the exact FRF, the true noise "
        "and the true road spectrum: no linear estimator does better on this drive.",
        "",
        "## Table 2. Natural frequencies (Hz)",
        "",
        _md_table(
            ["", *[str(i + 1) for i in range(len(result.natural_freq_hz))]],
            [
                ["roadfrf", *[f"{f:.3f}" for f in result.natural_freq_hz]],
                ["paper", *[f"{f:.3f}" for f in PAPER_NATURAL_FREQ_HZ]],
            ],
        ),
        "",
        "## Table 3. Hump tests per case (speeds in m/s)",
        "",
        _md_table(
            ["case", "speeds"], [[n, ", ".join(f"{v:g}" for v in s)] for n, s in sc.hump_cases]
        ),
        "",
        'The paper prints Case 4 as "20, 15, 1"; each case drops speeds from the one before, '
        "which reads as 20, 15, 11, used here.",
        "",
    ]

    def case_table(method: str, title: str, paper: dict | None) -> list[str]:
        """Lines of one method's table, hump cases by sensor cases.

        Parameters
        ----------
        method : str
            The FRF identification method.
        title : str
            The table's title.
        paper : dict or None
            The paper's values in the same layout, shown in brackets.

        Returns
        -------
        list of str
            The heading, the table and a blank line.
        """
        head = "roadfrf (paper)" if paper else "roadfrf"
        rows = []
        for case in cases:
            cells = []
            for s in sensor_names:
                ours = percent(result.eps[method][case][s])
                ref = paper.get(case, {}).get(s) if paper else None
                cells.append(f"{ours} ({percent(ref)})" if ref is not None else ours)
            rows.append([case, *cells])
        return [
            f"## {title}, eps whole record, % {head}",
            "",
            _md_table(["hump case", *sensor_names], rows),
            "",
        ]

    parts += case_table("direct", "Table 4. Direct FRF", PAPER_EPS["direct"])
    parts += case_table("shape", "Table 5. Shape-updated FRF", PAPER_EPS["shape"])
    exact_rows = [
        [
            "exact FRF, roadfrf (paper)",
            *[
                f"{percent(result.eps['exact'][s])} ({percent(PAPER_EPS['exact'].get(s))})"
                for s in sensor_names
            ],
        ],
        ["Wiener bound", *[percent(result.wiener["record"][s]) for s in sensor_names]],
    ]
    parts += [
        "## Table 6. Exact (model) FRF, eps whole record, %",
        "",
        _md_table(["", *sensor_names], exact_rows),
        "",
    ]
    parts += case_table("modal", "roadfrf's own FRF (modal fit)", None)
    for method in sc.methods:
        if method in (*PAPER_METHODS, "modal"):
            continue
        parts += case_table(method, f"roadfrf's own FRF ({method} fit)", None)
        kept = {case: result.frfs[case, method].method for case in cases}
        if any(k != method for k in kept.values()):
            parts += [
                "Model kept by the fit: " + ", ".join(f"{c}: {k}" for c, k in kept.items()) + ".",
                "",
            ]

    band_rows = []
    for method in sc.methods:
        for case in cases:
            band_rows.append(
                [
                    method,
                    case,
                    *[percent(result.eps_band[method][case][s]) for s in sensor_names],
                ]
            )
    band_rows.append(["exact", "-", *[percent(result.eps_band["exact"][s]) for s in sensor_names]])
    band_rows.append(
        ["Wiener bound", "-", *[percent(result.wiener["band"][s]) for s in sensor_names]]
    )
    parts += [
        f"## Band form: eps in the road's band of waves, {sc.drop_s:g} s dropped at each end, %",
        "",
        _md_table(["FRF", "hump case", *sensor_names], band_rows),
        "",
    ]

    on = result.online
    if on is not None:
        sc_len = sc.online_length_m
        rows = [
            [
                "offline",
                percent(on["offline"]["record"]),
                percent(on["offline"]["band"]),
                "-",
                "-",
                "-",
            ]
        ]
        for scheme in ONLINE_SCHEMES:
            r = on[scheme]
            delay = "-" if r["delay_s"] is None else f"{r['delay_s']:.2f}"
            if r["max_delay_s"] is not None and r["max_delay_s"] != r["delay_s"]:
                delay += f" to {r['max_delay_s']:.2f}"
            rows.append(
                [
                    scheme,
                    percent(r["record"]),
                    percent(r["band"]),
                    percent(r["vs_offline"]),
                    delay,
                    f"{r['alignment_lag_s']:.4f}",
                ]
            )
        parts += [
            f"## Online estimation ({sc_len:g} m at {sc.speed_m_s:g} m/s, sensors "
            f"{', '.join(on['sensors'])}, modal FRF of {sc.reference_case})",
            "",
            _md_table(
                [
                    "estimator",
                    "eps record %",
                    "eps band %",
                    "differs from offline %",
                    "delay (s)",
                    "residual misalignment (s)",
                ],
                rows,
            ),
            "",
            '"differs from offline" is `||r_online - r_offline|| / ||r_offline||`; the delay is '
            "the latency the estimator reports (how long after the wheel met a point its estimate "
            "is final); the residual misalignment is "
            "the shift that best aligns its time-stamped output with the truth (0 when the output "
            "is placed where it belongs).",
            "",
        ]
    return "\n".join(parts)


def report_markdown(tables_md: str, figures: list[tuple[str, str]]) -> str:
    """``report.md``: the tables, then each figure with what it shows.

    Parameters
    ----------
    tables_md : str
        :func:`tables_markdown` of the result.
    figures : list of (str, str)
        File name and explanation of each figure, in order; may be empty.

    Returns
    -------
    str
        The report (Markdown, figures linked by their file names).
    """
    lines = [tables_md, ""]
    if figures:
        lines += ["## Figures", ""]
        for name, note in figures:
            lines += [f"### {name}", "", f"![{name}]({name})", "", note, ""]
    return "\n".join(lines)
