"""The paper's numerical study (Section 4), end to end: what ``roadfrf reproduce`` runs.

One :class:`Scenario` (defaults: the paper's) fixes the car, the sampling,
the noise, the hump tests and their grouping into hump cases (Table 3), the
sensor cases A-D, the class A road and the online drive. :func:`run_study`
computes, each thing once:

- Table 2: the undamped natural frequencies of the car;
- the hump recordings, one per speed (a fixed seed per speed), shared by
  every hump case that uses that speed;
- per hump case the paper's direct and shape-updated FRFs, roadfrf's own
  (the modal fit, and every further method of :mod:`roadfrf.calibration.dispatch`, such
  as the grey-box half car), and the exact FRF of the model;
- one 1600 m drive, estimated with every FRF and every sensor case: the
  relative error of Eq. 33 over the whole record (Tables 4-6, the paper's
  form) and judged in the road's band of waves (method.md section 6);
- the Wiener bound per sensor case: exact FRF, true noise, true road
  spectrum, the best any linear estimator can do on this drive;
- the online study: a 4000 m drive estimated by :mod:`roadfrf.estimation.online`
  (streaming and the paper's windows) with the reference case's modal FRF.

:func:`reproduce` writes the results: ``tables.md``, ``tables.json``
(method.md section 9), ``report.md`` and, with ``figures=True``, the PNG
figures of :mod:`roadfrf.plot`. :func:`reproduce_readings` (``roadfrf
reproduce --readings``) runs the paper's direct and shape-updated methods
under each reading of what the paper leaves open
(:mod:`~roadfrf.study.readings`) and writes ``readings.md`` and
``readings.json``.

The package's modules: :mod:`~roadfrf.study.paper` (the paper's numbers),
:mod:`~roadfrf.study.scenario` (the scenario, its random streams and its
simulated records), :mod:`~roadfrf.study.run` (identification, estimation,
errors, the Wiener bound and the online study), :mod:`~roadfrf.study.tables`
(JSON and Markdown) and :mod:`~roadfrf.study.figures` (the PNG figures).
The readings experiment's: :mod:`~roadfrf.study.readings` (the readings),
:mod:`~roadfrf.study.readings_records` (a reading's records, spectra and
FRFs), :mod:`~roadfrf.study.readings_run` (the experiment) and
:mod:`~roadfrf.study.readings_tables` (JSON and Markdown).
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

from ..errors import InputError, RoadFRFError
from ..io.atomic import OutputSet, atomic_write
from ..io.targets import check_folder, check_target
from .figures import draw_figures
from .paper import PAPER_EPS, PAPER_HUMP_CASES, PAPER_METHODS, PAPER_NATURAL_FREQ_HZ, SENSOR_CASES
from .run import Progress, StudyResult, run_study, wiener_bound
from .scenario import STUDY_METHODS, Drive, Scenario
from .tables import JSON_DIGITS, report_markdown, tables_json, tables_markdown

# isort: split
from .readings import READINGS, Reading
from .readings_run import run_readings
from .readings_tables import readings_json, readings_markdown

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
    "READINGS",
    "Reading",
    "run_readings",
    "reproduce_readings",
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


def reproduce_readings(
    out_dir: Path,
    *,
    readings=None,
    cases=None,
    sensor_cases=None,
    progress: bool = True,
    scenario: Scenario | None = None,
) -> dict:
    """Run the paper's methods under each reading and write ``readings.md``, ``readings.json``.

    The experiment of :mod:`roadfrf.study.readings_run`: Tables 4-5 (and the
    exact FRF's Table 6) under every reading of :data:`READINGS`, beside
    the paper's. Both files appear together or not at all; the Markdown is
    printed on stdout, progress on stderr when ``progress``.

    Parameters
    ----------
    out_dir : str or os.PathLike
        Created when missing.
    readings : sequence of str or Reading, optional
        Names from :data:`READINGS`, or readings of one's own; all of
        :data:`READINGS` by default.
    cases : sequence of str, optional
        Hump cases (all by default).
    sensor_cases : sequence of str, optional
        Sensor cases (all by default).
    progress : bool
        Progress lines on stderr.
    scenario : Scenario, optional
        The paper's by default.

    Returns
    -------
    dict
        The content of ``readings.json``.
    """
    known = {r.name: r for r in READINGS}
    chosen = []
    for item in READINGS if readings is None else readings:
        if isinstance(item, Reading):
            chosen.append(item)
        elif item in known:
            chosen.append(known[item])
        else:
            raise InputError(
                f"Unknown reading {item!r}; known: {', '.join(known)}.", parameter="readings"
            )
    if not isinstance(progress, bool):
        raise InputError(
            f"progress = {progress!r}; True or False is required.", parameter="progress"
        )
    out = check_folder(out_dir)
    if out.is_dir():
        for name in ("readings.json", "readings.md"):
            check_target(out / name)
    results = run_readings(
        scenario, chosen, cases=cases, sensor_cases=sensor_cases, progress=progress
    )
    tables = readings_json(results)
    md = readings_markdown(results)
    with OutputSet() as outputs:
        out = outputs.folder(out)
        with atomic_write(out / "readings.json") as fh:
            fh.write(json.dumps(tables, sort_keys=True, indent=2) + "\n")
        with atomic_write(out / "readings.md") as fh:
            fh.write(md)
    print(md)
    return tables
