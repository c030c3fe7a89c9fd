"""Speed and accuracy of the time simulation (roadfrf.simulation.response).

Speed: one hour at 400 Hz (1.44 M samples) of the paper's half car, three
acceleration outputs, both schemes, against

- ``scipy.signal.sosfilt`` running an 8th-order Butterworth over the same
  number of samples (one channel): the cost of a compiled recursion, the
  floor a simulator built on scipy's filters can hope for (goal: within 3x);
- the plain Python Newmark loop ``newmark_step_by_step`` (goal: at least 50x
  slower than the fast Newmark). The loop is timed on 1/40 of the record and
  scaled linearly (its cost per step does not depend on the record length).

Accuracy: a 20 m/s crossing of the paper's hump (h = 2 cm, l = 0.5 m)
against the exact response (FFT of the hump sampled 64 times finer, times
the model FRF), relative L2 error per channel, for each scheme at 400 Hz and
for ``simulate_hump`` as it makes truth data (first-order hold on a grid 8
times finer).

Every timing is the best of a few repeats of ``time.perf_counter``.
``run()`` returns one dict per figure: name, value, unit, baseline, ratio,
goal, passed (``None`` where a figure is reported without a goal).
"""

from __future__ import annotations

import sys

import numpy as np
import scipy.fft
import scipy.signal

from roadfrf.model.frf import output_frf
from roadfrf.model.roads import hump_contacts
from roadfrf.model.vehicle import HalfCar
from roadfrf.simulation.recordings import simulate_hump
from roadfrf.simulation.response import newmark_step_by_step, simulate_response

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _scenario import best_time  # noqa: E402

FS_HZ = 400.0
N_SAMPLES = 1_440_000  # one hour at 400 Hz
LOOP_FRACTION = 40  # the Python loop runs on N_SAMPLES / 40 and is scaled up
WHEELBASE_M, HUMP_H_M, HUMP_L_M = 3.2, 0.02, 0.5


def exact_hump_response(matrices, speed_m_s: float, n: int, oversample: int = 64) -> np.ndarray:
    """Exact accelerations at ``n`` samples of 400 Hz for a hump crossing.

    FFT of the contacts sampled ``oversample`` times finer (the hump's
    curvature jumps alias below 1e-8 at that rate), multiplied by the model
    FRF, zero-padded by 8 s so the response decays before wrapping round.
    """
    fs_fine = FS_HZ * oversample
    t = np.arange((n - 1) * oversample + 1) / fs_fine
    road = hump_contacts(t, speed_m_s, WHEELBASE_M, HUMP_H_M, HUMP_L_M)
    n_fft = scipy.fft.next_fast_len(t.size + int(8 * fs_fine), real=True)
    H = output_frf(matrices, scipy.fft.rfftfreq(n_fft, 1 / fs_fine))
    Y = np.einsum("qcf,cf->qf", H, scipy.fft.rfft(road, n_fft, axis=1))
    return scipy.fft.irfft(Y, n_fft, axis=1)[:, : t.size : oversample]


def relative_l2(y: np.ndarray, ref: np.ndarray) -> np.ndarray:
    return np.linalg.norm(y - ref, axis=1) / np.linalg.norm(ref, axis=1)


def entry(name, value, unit, baseline=None, goal=None, passed=None) -> dict:
    ratio = None if baseline is None else value / baseline
    return dict(
        name=name, value=value, unit=unit, baseline=baseline, ratio=ratio, goal=goal, passed=passed
    )


def speed_entries() -> list[dict]:
    car = HalfCar.paper().matrices()
    rng = np.random.default_rng(2021)
    road = np.cumsum(rng.standard_normal((2, N_SAMPLES)), axis=1) * 1e-5  # a rough, seeded road (m)
    road[:, 0] = 0.0
    sos = scipy.signal.butter(8, 0.1, output="sos")
    t_sos = best_time(lambda: scipy.signal.sosfilt(sos, road[0]))
    out = [entry("sosfilt, 8th order, 1 channel, 1.44 M samples", t_sos, "s")]
    t_fast = {}
    for scheme in ("newmark", "foh"):
        t_fast[scheme] = best_time(lambda s=scheme: simulate_response(car, road, FS_HZ, scheme=s))
        ratio = t_fast[scheme] / t_sos
        out.append(
            entry(
                f"simulate_response {scheme}, 1 h at 400 Hz, 3 outputs",
                t_fast[scheme],
                "s",
                baseline=t_sos,
                goal="ratio <= 3 (vs sosfilt)",
                passed=bool(ratio <= 3.0),
            )
        )
    n_loop = N_SAMPLES // LOOP_FRACTION
    t_loop = best_time(lambda: newmark_step_by_step(car, road[:, :n_loop], FS_HZ), repeats=3)
    t_loop_scaled = t_loop * LOOP_FRACTION
    out.append(
        entry(
            f"newmark_step_by_step, timed on 1/{LOOP_FRACTION} and scaled to 1.44 M",
            t_loop_scaled,
            "s",
            baseline=t_fast["newmark"],
            goal="ratio >= 50 (vs fast newmark)",
            passed=bool(t_loop_scaled / t_fast["newmark"] >= 50.0),
        )
    )
    return out


def accuracy_entries() -> list[dict]:
    car = HalfCar.paper()
    mat = car.matrices()
    speed = 20.0
    truth = simulate_hump(
        car, speed, noise=0.0, decay_s=4.0
    )  # foh, oversample 8: the truth-data path
    n = truth.time_s.size
    ref = exact_hump_response(mat, speed, n)
    road = hump_contacts(truth.time_s, speed, WHEELBASE_M, HUMP_H_M, HUMP_L_M)
    cases = [
        ("newmark at 400 Hz", simulate_response(mat, road, FS_HZ, scheme="newmark")),
        ("foh at 400 Hz", simulate_response(mat, road, FS_HZ, scheme="foh")),
        ("simulate_hump (foh, 8x finer grid)", truth.matrix()),
    ]
    out = []
    for label, y in cases:
        err = relative_l2(y, ref)
        for sensor, e in zip(truth.sensors, err, strict=True):
            out.append(entry(f"20 m/s hump, {label}, {sensor}", float(e), "rel. L2"))
    return out


def run() -> list[dict]:
    """All figures of this benchmark, speed first, then accuracy."""
    return speed_entries() + accuracy_entries()


def _fmt(x) -> str:
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "NO"
    if isinstance(x, float):
        return f"{x:.3g}"
    return str(x)


def print_table(rows: list[dict]) -> None:
    cols = ["name", "value", "unit", "baseline", "ratio", "goal", "passed"]
    cells = [[_fmt(r[c]) for c in cols] for r in rows]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
    print("  ".join(c.ljust(w) for c, w in zip(cols, widths, strict=True)))
    print("  ".join("-" * w for w in widths))
    for row in cells:
        print("  ".join(v.ljust(w) for v, w in zip(row, widths, strict=True)))


if __name__ == "__main__":
    results = run()
    print("roadfrf.simulation.response: speed (best of repeats, wall time) and accuracy")
    print(
        f"The Python loop was timed on {N_SAMPLES // LOOP_FRACTION} samples "
        f"(1/{LOOP_FRACTION} of the record) and its time scaled by {LOOP_FRACTION}.\n"
    )
    print_table(results)
