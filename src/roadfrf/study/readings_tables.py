"""The readings experiment as ``readings.json`` and ``readings.md``.

:func:`readings_json` rounds the results of
:func:`roadfrf.study.readings_run.run_readings` (fractions, six significant
digits) beside the paper's Tables 4-6; :func:`readings_markdown` gives a
summary (agreement with the paper per reading, and how far each factor
moves the figures from the study's reading) and the full Tables 4-5 of
every reading, each beside the paper's.
"""

from __future__ import annotations

import numpy as np

from .paper import PAPER_EPS, PAPER_METHODS
from .readings import AGREEMENT, ERROR_FORMS
from .tables import _round

__all__ = ["readings_json", "readings_markdown"]

_COMMAND = "roadfrf reproduce --readings --out-dir DIR"


def readings_json(results: dict, command: str = _COMMAND) -> dict:
    """The content of ``readings.json``.

    Parameters
    ----------
    results : dict
        From :func:`roadfrf.study.readings_run.run_readings`.
    command : str
        The command that computed them.

    Returns
    -------
    dict
        ``{"command", "agreement_within", "error_forms", "paper", "readings"}``;
        eps as fractions rounded to six significant digits.
    """
    return _round(
        {
            "command": command,
            "agreement_within": AGREEMENT,
            "error_forms": list(ERROR_FORMS),
            "paper": PAPER_EPS,
            "readings": results,
        }
    )


def _pct(x: float) -> str:
    return f"{100 * x:.1f}" if np.isfinite(x) else "-"


def _cell(value: float, paper: float) -> str:
    """A figure in percent, bold when within :data:`AGREEMENT` of the paper's."""
    text = _pct(value)
    return f"**{text}**" if abs(value / paper - 1) <= AGREEMENT else text


def _ratios(result: dict) -> np.ndarray:
    """Ours over the paper's, cell by cell, in the reading's own form of Eq. 33."""
    form = result["error"]
    return np.array(
        [
            result[m][case][s][form] / PAPER_EPS[m][case][s]
            for m in PAPER_METHODS
            for case in result[m]
            for s in result[m][case]
        ]
    )


def readings_markdown(results: dict, command: str = _COMMAND) -> str:
    """The readings experiment as Markdown.

    Parameters
    ----------
    results : dict
        From :func:`roadfrf.study.readings_run.run_readings`.
    command : str
        The command that computed them (named in the text).

    Returns
    -------
    str
        A summary table (one row per reading: what it changes, cells within
        :data:`AGREEMENT` of the paper's, median ratio to the paper's, the
        change of the median against the study's reading, Case 1 and Case
        5 with sensor case A, the exact FRF's A and D), then Tables 4-5 of
        every reading beside the paper's.
    """
    names = list(results)
    base = results.get("roadfrf")
    base_median = float(np.median(_ratios(base))) if base is not None else None
    first = results[names[0]]
    cases = list(first["direct"])
    sensors = list(first["direct"][cases[0]]) if cases else []
    lines = [
        "# The paper's methods under each reading of what it leaves open",
        "",
        f"Computed by `{command}`. Each reading changes what it names from the "
        "study's reading (`roadfrf`, the defaults of `roadfrf.study.readings.Reading`); "
        "the hump tests, the 1600 m drive and their noise come from the study's random "
        "streams. eps of Eq. 33 in percent, in the reading's form (`record`: whole "
        "record, the paper's words; `trimmed`: 10 s dropped at each end; `band`: "
        "0.7-50 m waves, ends dropped; `band-untrimmed`: 0.7-50 m waves, whole record). "
        f"Bold: within {AGREEMENT:.0%} of the paper's figure.",
        "",
        "## Summary",
        "",
        f"Cells: Tables 4 and 5, {len(cases)} hump cases x {len(sensors)} sensor cases. "
        "Median: median over the cells of ours / the paper's; shift: that median minus the "
        "study reading's.",
        "",
    ]
    show = [c for c in ("Case 1", "Case 5") if c in cases]
    lead = sensors[0] if sensors else None
    head = ["reading", "what it changes", "form", "within", "median", "shift"]
    for c in show:
        head += [f"{c} {lead} direct", f"{c} {lead} shape"]
    head += [f"exact {s}" for s in sensors if s in ("A", "D")]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    paper_row = ["paper", "Tables 4-6 as printed", "", "", "", ""]
    for c in show:
        paper_row += [_pct(PAPER_EPS[m][c][lead]) for m in PAPER_METHODS]
    paper_row += [_pct(PAPER_EPS["exact"][s]) for s in sensors if s in ("A", "D")]
    lines.append("| " + " | ".join(paper_row) + " |")
    for name in names:
        r = results[name]
        form = r["error"]
        median = float(np.median(_ratios(r)))
        shift = "" if base_median is None else f"{median - base_median:+.2f}"
        a = r["agreement"]
        what = r["what"].replace("|", "\\|")  # a bar would end the cell
        row = [name, what, form, f"{a['within']}/{a['cells']}", f"{median:.2f}", shift]
        for c in show:
            row += [_cell(r[m][c][lead][form], PAPER_EPS[m][c][lead]) for m in PAPER_METHODS]
        row += [
            _cell(r["exact"][s][form], PAPER_EPS["exact"][s]) for s in sensors if s in ("A", "D")
        ]
        lines.append("| " + " | ".join(row) + " |")
    lines += [
        "",
        "## Tables 4 and 5 under every reading",
        "",
        "Direct FRF (Table 4) and shape-updated FRF (Table 5), eps in percent; the paper's first.",
        "",
    ]
    head = ["reading", "case"]
    head += [f"direct {s}" for s in sensors] + [f"shape {s}" for s in sensors]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for case in cases:
        row = ["paper", case] + [
            _pct(PAPER_EPS[m][case][s]) for m in PAPER_METHODS for s in sensors
        ]
        lines.append("| " + " | ".join(row) + " |")
    for name in names:
        r = results[name]
        form = r["error"]
        for case in cases:
            row = [name, case] + [
                _cell(r[m][case][s][form], PAPER_EPS[m][case][s])
                for m in PAPER_METHODS
                for s in sensors
            ]
            lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"
