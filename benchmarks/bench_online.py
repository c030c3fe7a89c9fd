"""Online road estimation on the paper's online scenario: accuracy, delay, speed.

Scenario (paper section 4.4.4): the Table 1 car, class A road of 4000 m at
10 m/s (400 s), fs = 400 Hz, 5 % noise, sensors body, rear axle, front axle;
the FRF calibrated by the default method from the hump tests of Case 1
(20, 17, 15, 13, 11, 7, 5, -3 m/s), seeds fixed.

Figures, each against its reference measured in the same run:

- the streaming estimator (default settings, pushed block by block through
  :class:`~roadfrf.estimation.online.StreamingEstimator`) over the offline estimate
  of the same record, as the paper measures (whole record) and in the
  road's band of waves (0.7-50 m, 10 s ends dropped). Goal 1.2;
- the paper's Eq. 28 scheme over the offline estimate (reported);
- the stream over the Wiener bound (exact FRF, true noise and road
  spectra, the whole record at once; reported);
- the stream pushed in blocks equals the batch function (goal 1e-12 m);
- the delay (goal <= 5.12 s), against the paper scheme's worst lag 3T;
- the real-time factor, seconds of data per second of compute of the
  stream (goal >= 1), against that of the paper scheme;
- the stream's start-up, CPU from its construction to its first released
  sample (goal < 0.2 s), and its real-time factor after that, CPU per
  second of data once running (goal >= 1e4: ten vehicles on one small
  board).
"""

from __future__ import annotations

import sys
import time

import numpy as np

from roadfrf.estimation.online import StreamingEstimator
from roadfrf.estimation.pipeline import estimate_profile
from roadfrf.model.vehicle import HalfCar

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _scenario import (  # noqa: E402
    FS_HZ,
    SENSOR_CASES,
    best_time,
    bound,
    calibrated,
    drive,
    errors,
    table,
)

LENGTH_M = 4000.0
SPEED_M_S = 10.0
SENSORS = SENSOR_CASES["A"]


def _row(name, value, baseline, goal=None, unit=""):
    ratio = None if baseline in (None, 0) else value / baseline
    passed = None if goal is None else bool(ratio <= goal)
    return {
        "name": name,
        "value": float(value),
        "unit": unit,
        "baseline": None if baseline is None else float(baseline),
        "ratio": ratio,
        "goal": "reported" if goal is None else f"<= {goal}",
        "passed": passed,
    }


def _stream(frf, accel) -> tuple[np.ndarray, StreamingEstimator]:
    """The streaming estimator fed one 2.56 s block at a time, then flushed."""
    est = StreamingEstimator(FS_HZ, SPEED_M_S, frf, SENSORS)
    step = est.plan.block_n
    out = [est.push(accel[:, a : a + step]) for a in range(0, accel.shape[1], step)]
    out.append(est.flush())
    return np.concatenate(out), est


def _start_and_steady(frf, accel) -> tuple[float, float, float]:
    """CPU seconds from construction to the first sample released, then for the rest.

    Also the seconds of data the rest held: the stream's start-up (its
    first statistics and filter) and its pace once running, as a phone or
    a small board would meet them.
    """
    start = time.process_time()
    est = StreamingEstimator(FS_HZ, SPEED_M_S, frf, SENSORS)
    step = est.plan.block_n
    first, a = None, 0
    while a < accel.shape[1]:
        released = est.push(accel[:, a : a + step]).size
        a += step
        if released and first is None:
            first, first_at = time.process_time(), a
    est.flush()
    end = time.process_time()
    return first - start, end - first, (accel.shape[1] - first_at) / FS_HZ


def run() -> list[dict]:
    car = HalfCar.paper()
    frf = calibrated(car)
    rec, truth, clean, road = drive(car, "A", LENGTH_M, SPEED_M_S, seed=4)
    accel = rec.matrix(SENSORS)
    t, v = rec.time_s, rec.speed_m_s
    duration_s = t[-1] - t[0] + 1.0 / FS_HZ

    offline = errors(estimate_profile(accel, t, v, frf, SENSORS).elevation_m, truth, SPEED_M_S)
    streamed, est = _stream(frf, accel)
    stream = errors(streamed, truth, SPEED_M_S)
    batch = estimate_profile(accel, t, v, frf, SENSORS, online=True)
    same = float(np.max(np.abs(streamed - batch.elevation_m)))
    paper_profile = estimate_profile(accel, t, v, frf, SENSORS, online=True, online_method="paper")
    paper = errors(paper_profile.elevation_m, truth, SPEED_M_S)
    wiener = errors(bound(car, rec, clean, road, SENSORS, SPEED_M_S), truth, SPEED_M_S)

    t_stream = best_time(lambda: _stream(frf, accel), repeats=3)
    t_paper = best_time(
        lambda: estimate_profile(accel, t, v, frf, SENSORS, online=True, online_method="paper"),
        repeats=3,
    )
    runs = [_start_and_steady(frf, accel) for _ in range(3)]
    start_up_s = min(r[0] for r in runs)
    steady = max(r[2] / r[1] for r in runs)
    delay_s = batch.diagnostics.delay_s
    paper_lag_s = paper_profile.diagnostics.max_delay_s
    return [
        _row("stream / offline, whole record (paper's eps)", stream[0], offline[0], 1.2),
        _row("stream / offline, band of waves", stream[1], offline[1], 1.2),
        _row("paper Eq. 28 / offline, whole record", paper[0], offline[0]),
        _row("paper Eq. 28 / offline, band of waves", paper[1], offline[1]),
        _row("stream / Wiener bound, whole record", stream[0], wiener[0]),
        _row("stream / Wiener bound, band of waves", stream[1], wiener[1]),
        {
            "name": "stream pushed in 2.56 s blocks vs batch, max |diff|",
            "value": same,
            "unit": "m",
            "baseline": None,
            "ratio": None,
            "goal": "<= 1e-12 m",
            "passed": same <= 1e-12,
        },
        {
            "name": "stream delay (paper Eq. 28: worst lag 3T)",
            "value": delay_s,
            "unit": "s",
            "baseline": paper_lag_s,
            "ratio": delay_s / paper_lag_s,
            "goal": "<= 5.12 s",
            "passed": delay_s <= 5.12 + 1e-9,
        },
        {
            "name": "stream start-up: nothing released before",
            "value": est.plan.window_n / FS_HZ,
            "unit": "s",
            "baseline": None,
            "ratio": None,
            "goal": "reported",
            "passed": None,
        },
        {
            "name": "stream start-up: CPU until its first sample released",
            "value": start_up_s,
            "unit": "s",
            "baseline": None,
            "ratio": None,
            "goal": "< 0.2 s",
            "passed": start_up_s < 0.2,
        },
        {
            "name": "stream real-time factor once running, data s / CPU s",
            "value": steady,
            "unit": "x",
            "baseline": None,
            "ratio": None,
            "goal": ">= 1e4",
            "passed": steady >= 1e4,
        },
        {
            "name": "stream real-time factor, data s / compute s (Eq. 28)",
            "value": duration_s / t_stream,
            "unit": "x",
            "baseline": duration_s / t_paper,
            "ratio": t_paper / t_stream,
            "goal": ">= 1",
            "passed": duration_s / t_stream >= 1.0,
        },
    ]


if __name__ == "__main__":
    start = time.perf_counter()
    rows = run()
    print(table(rows))
    print(f"({time.perf_counter() - start:.0f} s; FRF calibrated by the default method)")
