"""The paper's numerical study (Section 4), end to end: what ``roadfrf reproduce`` runs.

One :class:`Scenario` (defaults: the paper's) fixes the car, the sampling,
the noise, the hump tests and their grouping into hump cases (Table 3), the
sensor cases A-D, the class A road and the online drive. :func:`run_study`
computes, each thing once:

- Table 2: the undamped natural frequencies of the car;
- the hump recordings, one per speed (a fixed seed per speed), shared by
  every hump case that uses that speed;
- per hump case the paper's direct and shape-updated FRFs, roadfrf's own
  (the modal fit, and every further method of :mod:`roadfrf.identify`, such
  as the grey-box half car), and the exact FRF of the model;
- one 1600 m drive, estimated with every FRF and every sensor case: the
  relative error of Eq. 33 over the whole record (Tables 4-6, the paper's
  form) and judged in the road's band of waves (method.md section 6);
- the Wiener bound per sensor case: exact FRF, true noise, true road
  spectrum, the best any linear estimator can do on this drive;
- the online study: a 4000 m drive estimated by :mod:`roadfrf.online`
  (streaming and the paper's windows) with the reference case's modal FRF.

:func:`reproduce` writes the results: ``tables.md``, ``tables.json``
(method.md section 9), ``report.md`` and, with ``figures=True``, the PNG
figures of :mod:`roadfrf.plot`.

The package's modules: :mod:`~roadfrf.study.paper` (the paper's numbers),
:mod:`~roadfrf.study.scenario` (the scenario, its random streams and its
simulated records), :mod:`~roadfrf.study.run` (identification, estimation,
errors, the Wiener bound and the online study), :mod:`~roadfrf.study.tables`
(JSON and Markdown) and :mod:`~roadfrf.study.figures` (the PNG figures).
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

from ..errors import InputError, RoadFRFError
from ..files import OutputSet, atomic_write, check_folder, check_target
from .figures import draw_figures
from .paper import PAPER_EPS, PAPER_HUMP_CASES, PAPER_METHODS, PAPER_NATURAL_FREQ_HZ, SENSOR_CASES
from .run import Progress, StudyResult, run_study, wiener_bound
from .scenario import STUDY_METHODS, Drive, Scenario
from .tables import JSON_DIGITS, report_markdown, tables_json, tables_markdown

__all__ = [
    "PAPER_NATURAL_FREQ_HZ",
    "PAPER_HUMP_CASES",
    "SENSOR_CASES",
    "PAPER_EPS",
    "PAPER_METHODS",
    "STUDY_METHODS",
    "JSON_DIGITS",
    "Scenario",
    "Drive",
    "StudyResult",
    "run_study",
    "wiener_bound",
    "tables_json",
    "tables_markdown",
    "draw_figures",
    "reproduce",
]


def reproduce(
    out_dir: Path, *, figures: bool = True, progress: bool = True, scenario: Scenario | None = None
) -> dict:
    """Run the paper's study and write its tables, figures and report into ``out_dir``.

    Writes ``tables.md``, ``tables.json`` (method.md section 9; sorted keys,
    6 significant digits), ``report.md`` and, with ``figures``, the PNG
    figures, all as one transaction. Prints the tables and the report's path
    on stdout; progress on stderr when ``progress``.

    Parameters
    ----------
    out_dir : str or os.PathLike
        Created when missing; the files (and the folder, when new) appear
        together once all are written, or not at all (old files kept).
    figures : bool
        Draw the figures (needs matplotlib).
    progress : bool
        Progress lines on stderr.
    scenario : Scenario, optional
        The paper's by default.

    Returns
    -------
    dict
        The content of ``tables.json``.
    """
    if not isinstance(figures, bool):
        raise InputError(f"figures = {figures!r}; True or False is required.", parameter="figures")
    if not isinstance(progress, bool):
        raise InputError(
            f"progress = {progress!r}; True or False is required.", parameter="progress"
        )
    if scenario is not None and not isinstance(scenario, Scenario):
        raise InputError(
            f"scenario is a {type(scenario).__name__}; a roadfrf.study.Scenario or None is "
            "required.",
            parameter="scenario",
        )
    out = check_folder(out_dir)
    if out.is_dir():  # the files it will replace, checked before the long computation
        for name in ("tables.json", "tables.md", "report.md"):
            check_target(out / name)
    if figures and importlib.util.find_spec("matplotlib") is None:
        # fail before the long computation, not after it
        raise RoadFRFError(
            "The figures need matplotlib (pip install 'roadfrf[plot]'); "
            "without it, ask for the tables only (roadfrf reproduce --no-figures)."
        )
    say = Progress(progress)
    result = run_study(scenario, progress=say)
    tables = tables_json(result)
    md = tables_markdown(result)
    # Every file (and the folder, when new) is one transaction: all appear
    # together, or none does and old files stay as they were.
    with OutputSet() as outputs:
        out = outputs.folder(out)
        made: list[tuple[str, str]] = []
        if figures:
            say("drawing the figures...")
            made = draw_figures(result, out)
        with atomic_write(out / "tables.json") as fh:
            fh.write(json.dumps(tables, sort_keys=True, indent=2) + "\n")
        with atomic_write(out / "tables.md") as fh:
            fh.write(md + "\n")
        with atomic_write(out / "report.md") as fh:
            fh.write(report_markdown(md, made))
    print(md)
    print(out / "report.md")
    return tables
