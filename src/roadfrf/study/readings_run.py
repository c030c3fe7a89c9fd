"""The readings experiment: every reading's Tables 4-5, judged against the paper's.

:func:`run_readings` computes, for each reading of
:data:`~roadfrf.study.readings.READINGS`, the paper's direct and
shape-updated FRFs of every hump case and the exact FRF, estimates the
study's drive with each, and judges it by Eq. 33 in every form
(:func:`error_forms`); :func:`agreement` counts the cells within
:data:`~roadfrf.study.readings.AGREEMENT` of the paper's figures.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..model.frf import FRF, model_frf
from .paper import PAPER_EPS, PAPER_METHODS
from .readings import AGREEMENT, READINGS
from .readings_records import hump_spectra, noisy_drive, noisy_humps, paper_frfs
from .run import EVALUATION_BAND_M, Progress, estimate, relative_error
from .scenario import Scenario

__all__ = ["error_forms", "agreement", "run_readings"]


def error_forms(elevation_m: np.ndarray, truth_m: np.ndarray, scenario: Scenario) -> dict:
    """Eq. 33 in each of :data:`ERROR_FORMS`.

    Parameters
    ----------
    elevation_m, truth_m : ndarray, shape (n,)
        Estimated and true rear track (m).
    scenario : Scenario
        Sampling rate, speed and ``drop_s``.

    Returns
    -------
    dict of str to float
        ``eps`` (fractions) by form.
    """
    sc = scenario
    common = dict(fs_hz=sc.fs_hz, speed_m_s=sc.speed_m_s)
    return {
        "record": relative_error(elevation_m, truth_m),
        "trimmed": relative_error(elevation_m, truth_m, **common, drop_s=sc.drop_s),
        "band": relative_error(
            elevation_m, truth_m, **common, band_m=EVALUATION_BAND_M, drop_s=sc.drop_s
        ),
        "band-untrimmed": relative_error(elevation_m, truth_m, **common, band_m=EVALUATION_BAND_M),
    }


def agreement(tables: dict, form: str) -> dict:
    """How close one reading's Tables 4-5 are to the paper's.

    Parameters
    ----------
    tables : dict
        ``tables[method][case][sensor_case][form]`` for the paper's methods.
    form : str
        The form of Eq. 33 compared.

    Returns
    -------
    dict
        ``within`` (cells within :data:`AGREEMENT` of the paper's figure),
        ``cells`` (cells compared), ``median_ratio`` (median of ours over
        the paper's).
    """
    ratios = [
        tables[m][case][s][form] / PAPER_EPS[m][case][s]
        for m in PAPER_METHODS
        for case in tables.get(m, {})
        if case in PAPER_EPS[m]
        for s in tables[m][case]
    ]
    ratios = np.asarray(ratios, dtype=float)
    return {
        "within": int(np.sum(np.abs(ratios - 1) <= AGREEMENT)),
        "cells": int(ratios.size),
        "median_ratio": float(np.median(ratios)) if ratios.size else float("nan"),
    }


def run_readings(
    scenario: Scenario | None = None,
    readings=READINGS,
    *,
    cases=None,
    sensor_cases=None,
    progress: bool | Progress = True,
) -> dict:
    """Tables 4-5 (and the exact FRF's Table 6) under each reading.

    Parameters
    ----------
    scenario : Scenario, optional
        The paper's by default (its online drive is not used).
    readings : sequence of Reading
        :data:`READINGS` by default; names must be distinct.
    cases : sequence of str, optional
        Hump cases to compute (all of the scenario's by default).
    sensor_cases : sequence of str, optional
        Sensor cases to compute (all by default).
    progress : bool or Progress
        Progress lines on stderr.

    Returns
    -------
    dict
        Per reading name: ``what``, ``changes`` (fields against the study's
        reading), ``error`` (its form), ``direct`` and ``shape``
        (``[case][sensor_case][form] -> eps``), ``exact``
        (``[sensor_case][form]``), ``hump_noise_std_m_s2`` and
        ``drive_noise_std_m_s2`` (per speed and sensor; per sensor) and
        ``agreement`` (:func:`agreement`).
    """
    sc = Scenario() if scenario is None else scenario
    say = progress if isinstance(progress, Progress) else Progress(progress)
    names = [r.name for r in readings]
    if not names or len(set(names)) != len(names):
        raise InputError("readings need distinct names, at least one.", parameter="readings")
    hump_cases = [(c, s) for c, s in sc.hump_cases if cases is None or c in cases]
    sensors = [(n, s) for n, s in sc.sensor_cases if sensor_cases is None or n in sensor_cases]
    for asked, known, what in (
        (cases, [c for c, _ in sc.hump_cases], "hump case"),
        (sensor_cases, [n for n, _ in sc.sensor_cases], "sensor case"),
    ):
        unknown = [x for x in (asked or ()) if x not in known]
        if unknown:
            raise InputError(f"Unknown {what} {unknown[0]!r}; known: {', '.join(known)}.")
    exact_frf = model_frf(sc.vehicle.matrices(), sc.vehicle.wheelbase_m)
    clean = None
    computed: dict = {}
    exact: dict = {}
    out: dict = {}
    for reading in readings:
        key = reading.computation()
        if key not in computed:
            say(f"reading {reading.name!r}...")
            tests = noisy_humps(sc, reading)
            rec, truth, clean = noisy_drive(sc, reading, clean)

            def judge(frf: FRF, sensor_names, _rec=rec, _truth=truth, _reg=reading.regularization):
                """Eq. 33 in every form for one FRF and sensor case (:func:`error_forms`).

                Parameters
                ----------
                frf : FRF
                    The FRF inverted.
                sensor_names : sequence of str
                    The sensor case.
                _rec, _truth, _reg : Recording, Profile, str
                    The drive, its truth and the regularisation (bound here).

                Returns
                -------
                dict of str to float
                    eps by form.
                """
                est = estimate(_rec, frf, sensors=sensor_names, regularization=_reg)
                return error_forms(est.elevation_m, _truth.elevation_m, sc)

            tables = {m: {} for m in PAPER_METHODS}
            for case, speeds in hump_cases:
                recs = [tests[float(v)][0] for v in speeds]
                noise = np.stack([tests[float(v)][1] for v in speeds])
                frfs = paper_frfs(hump_spectra(recs, sc, reading), reading, noise)
                for m in PAPER_METHODS:
                    tables[m][case] = {n: judge(frfs[m], s) for n, s in sensors}
            drive_key = (reading.drive_noise, reading.noise_colour, reading.regularization)
            if drive_key not in exact:
                exact[drive_key] = {n: judge(exact_frf, s) for n, s in sensors}
            tables["exact"] = exact[drive_key]
            tables["hump_noise_std_m_s2"] = {
                f"{v:g}": dict(zip(rec.sensors, map(float, sd), strict=True))
                for v, (_, sd) in tests.items()
            }
            y = clean[0].matrix(rec.sensors)
            tables["drive_noise_std_m_s2"] = {
                s: float(np.std(rec.channels[s] - y[i])) for i, s in enumerate(rec.sensors)
            }
            computed[key] = tables
        tables = computed[key]
        out[reading.name] = {
            "what": reading.what,
            "changes": reading.changes(),
            "error": reading.error,
            **tables,
            "agreement": agreement(tables, reading.error),
        }
    say("readings computed")
    return out
