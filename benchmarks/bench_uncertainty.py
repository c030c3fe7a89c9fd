"""How honest the IRI intervals are, and how exact the IRI is.

Coverage: for sensor cases A (body, rear and front axle) and D (body only),
drives of 1000 m at 10 m/s on ISO 8608 roads of classes A, B and C (seven
seeds each, 5 % noise), estimated with an FRF calibrated from the Case 1
hump tests (the scenario's default method, the half car's parameters);
each class its own seeds (with the noise relative to each channel's signal,
one seed in every class would give the same drive scaled). Each 100 m
segment's nominal 90 % interval (``roadfrf.estimation.posterior``, 200 draws from the
posterior built on the noise and road spectrum estimated from the drive,
and on the calibration's parameter covariance,
``roadfrf.calibration.uncertainty``) is checked against the IRI of the true
profile: the share covered, beside the 85-95 % target.

A calibration's error is one draw shared by every drive it serves, so a
coverage over many segments of one calibration measures that one draw
(the interval's calibration part is right on average over calibrations,
not for each). The seven drive seeds therefore have seven calibrations,
from hump tests of their own noise seeds (1 to 7), each serving that seed's
drive in every class; the rows give the coverage over all of them, the
lowest and highest of one calibration's 30 segments, and, for case A, the
coverage when hump seed 1's FRF serves every drive (one draw of the
calibration's error; the benchmark's former setting). Beside
them, for case A, the same with the exact FRF (no calibration error), the
mean error of the estimate's own IRI and its spread (what the interval has
to reach) and the interval's mean width.

Varying speed: drives of 800 m whose speed changes linearly from one
drawn speed to another (6-16 m/s, at least 30 % apart), and drives that
slow to a crawl for 10 s on the way (a stop: two moving stretches, one of
them at a varying speed), on classes A-C, case A, with the exact FRF and
with the hump-calibrated ones (drive seed ``i`` served by calibration
``i``, its parameter covariance in the interval): the same share covered,
the intervals from :data:`VARYING_DRAWS` perturbation draws
(:class:`roadfrf.estimation.posterior_spatial.SpatialPosterior`), and the
CPU time of a draw against the estimate's own.

IRI: the lengths of TP46's test table (5 to 30 m at 0.25 m) of a simulated
road, and a 200 m irregularly spaced one, against an independent numerical
integration of the golden car (``solve_ivp``, DOP853, rtol 1e-12) over the
profile linear between samples; beside them what resampling to the median
step (roadfrf's former rule) was off by. Speed: the IRI of 200 drawn
profiles at once against one call per profile, in CPU time (goal: 0.2x,
issue 27's).
"""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from roadfrf.assessment.golden_car import IRI_SPEED_M_S, golden_car_state_space
from roadfrf.assessment.intervals import central_interval, iri_draws
from roadfrf.assessment.roughness import iri
from roadfrf.assessment.stretches import stretch_iri
from roadfrf.estimation.pipeline import estimate
from roadfrf.model.frf import model_frf
from roadfrf.model.roads import iso8608_road

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _scenario import PAPER_CAR, SENSOR_CASES, calibrated, drive  # noqa: E402

CLASSES = ("A", "B", "C")
SEEDS = tuple(range(40, 47))
#: Hump-test noise seed of the calibration serving each drive seed.
CALIBRATION_SEEDS = tuple(range(1, 1 + len(SEEDS)))
LENGTH_M = 1000.0
LEVEL = 0.9
N_DRAWS = 200


def _coverage(frfs, sensors) -> dict:
    """Share of 100 m segments whose interval holds the true IRI: overall, per class, per FRF.

    ``frfs`` holds the FRF for each drive seed of :data:`SEEDS` (one FRF
    repeated: that FRF for all).
    """
    covered, errors, widths, per_class = [], [], [], {}
    per_frf = [[] for _ in SEEDS]
    for k, road_class in enumerate(CLASSES):
        hits = []
        # Seeds of their own per class: with the noise relative to each
        # channel, one seed in every class gives the same drive scaled.
        for j, seed in enumerate(s + 100 * k for s in SEEDS):
            frf = frfs[j]
            rec, truth, _, _ = drive(road_class=road_class, length_m=LENGTH_M, seed=seed)
            profile = estimate(rec, frf, sensors=sensors)
            true_iri = iri(truth.distance_m, truth.elevation_m, iso_classes=False).iri_m_km
            est_iri = iri(profile.distance_m, profile.elevation_m, iso_classes=False).iri_m_km
            draws = profile.posterior.draw(N_DRAWS, seed)
            low, high = central_interval(iri_draws(profile.distance_m, draws), LEVEL)
            hits.append((low <= true_iri) & (true_iri <= high))
            per_frf[j].append(hits[-1])
            errors.append(est_iri / true_iri - 1)
            widths.append((high - low) / true_iri)
        per_class[road_class] = float(np.mean(np.concatenate(hits)))
        covered.extend(hits)
    covered = np.concatenate(covered)
    return {
        "coverage": float(np.mean(covered)),
        "segments": int(covered.size),
        "per_class": per_class,
        "per_frf": [float(np.mean(np.concatenate(h))) for h in per_frf],
        "bias": float(np.mean(np.concatenate(errors))),
        "spread": float(np.std(np.concatenate(errors))),
        "width": float(np.mean(np.concatenate(widths))),
    }


#: Draws of a varying-speed interval, and the drives of its coverage per class.
VARYING_DRAWS = 100
VARYING_SEEDS = tuple(range(60, 64))


def _crawling_drive(road_class: str, seed: int):
    """800 m slowing to 0.3 m/s for 10 s half-way, then speeding up: a drive with a stop."""
    from roadfrf.simulation.drives import simulate_road_drive

    rng = np.random.default_rng(seed)
    road = iso8608_road(road_class, road_length_m=900.0, seed=rng, psd_convention="paper")
    x = np.arange(0.0, 900.0, 0.05)
    z = road.evaluate(x) * np.clip(x / 20.0, 0.0, 1.0)  # eased in from level
    v0, v1 = rng.uniform(8.0, 14.0, size=2)
    knots_t = [0.0, 5.0, 35.0, 40.0, 50.0, 55.0, 90.0]
    knots_v = [v0, v0, 0.5 * v0, 0.3, 0.3, 0.5 * v1, v1]
    rec, _, _ = simulate_road_drive(
        PAPER_CAR,
        lambda s: np.interp(s, x, z - z[0], left=0.0),
        lambda t: np.interp(t, knots_t, knots_v),
        duration_s=90.0,
        fs_hz=200.0,
        seed=rng,
    )
    return rec, (x, z - z[0])


def _coverage_varying(frfs, sensors) -> dict:
    """Share of 100 m segments of varying-speed drives whose interval holds the true IRI.

    ``frfs[i]`` serves the ``i``-th seed of every class.
    """
    from roadfrf.assessment.stretches import stretch_iri

    covered, draw_s, estimate_s = {"varying": [], "with a stop": []}, [], []
    for k, road_class in enumerate(CLASSES):
        for i, seed in enumerate(s + 100 * k for s in VARYING_SEEDS):
            frf = frfs[i]
            rng = np.random.default_rng(seed)
            v0 = float(rng.uniform(6.0, 16.0))
            v1 = float(rng.choice([v0 / 1.3 - rng.uniform(0, 2), v0 * 1.3 + rng.uniform(0, 2)]))
            v1 = float(np.clip(v1, 5.0, 20.0))
            rec, truth, _, _ = drive(
                road_class=road_class, length_m=800.0, speed_m_s=v0, end_speed_m_s=v1, seed=seed
            )
            truth_xz = (truth.distance_m, truth.elevation_m)
            for kind, (r, (tx, tz)) in (("varying", (rec, truth_xz)),
                                        ("with a stop", _crawling_drive(road_class, seed))):
                t0 = time.process_time()
                profile = estimate(r, frf, sensors=sensors)
                t1 = time.process_time()
                draws = profile.posterior.draw(VARYING_DRAWS, seed)
                t2 = time.process_time()
                estimate_s.append(t1 - t0)
                draw_s.append((t2 - t1) / VARYING_DRAWS)
                low, high = central_interval(iri_draws(profile.distance_m, draws), LEVEL)
                # the true road where the estimate is, rated in the estimate's segments
                d = profile.distance_m
                true_z = np.where(np.isfinite(profile.elevation_m), np.interp(d, tx, tz), np.nan)
                true_iri = stretch_iri(d, true_z, iso_classes=False).iri_m_km
                ok = np.isfinite(true_iri)
                covered[kind].append((low[ok] <= true_iri[ok]) & (true_iri[ok] <= high[ok]))
    return {
        kind: (float(np.mean(np.concatenate(h))), int(np.concatenate(h).size))
        for kind, h in covered.items()
    } | {"draw_s": float(np.median(draw_s)), "estimate_s": float(np.median(estimate_s))}


def _reference_steps(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Rectified slope after each step by numerical integration (displacement form)."""
    A, B = golden_car_state_space()
    v = IRI_SPEED_M_S
    y = y - y[0]
    init_m = min(11.0, x[-1] - x[0])
    s0 = (np.interp(x[0] + init_m, x, y) - y[0]) / init_m
    state = np.array([0.0, v * s0, 0.0, v * s0])
    rs = np.empty(x.size - 1)
    for i in range(x.size - 1):  # one smooth piece per step
        dt = (x[i + 1] - x[i]) / v
        rate = (y[i + 1] - y[i]) / dt

        def _rhs(t, z, i=i, rate=rate):
            return A @ z + B * (y[i] + rate * t)

        state = solve_ivp(_rhs, (0.0, dt), state, method="DOP853", rtol=1e-12, atol=1e-15).y[:, -1]
        rs[i] = abs(state[1] - state[3]) / v
    return rs


def _iri_exactness() -> list[dict]:
    road = iso8608_road("C", road_length_m=300.0, seed=5, psd_convention="paper")
    x = np.arange(121) * 0.25
    y = road.evaluate(x)
    whole = np.cumsum(_reference_steps(x, y)) * 0.25
    worst = 0.0
    for length in 5.0 + 0.25 * np.arange(101):
        n = int(round(length / 0.25)) + 1
        ours = iri(x[:n], y[:n]).iri_m_km[0]
        ref = (
            1000.0 * np.sum(_reference_steps(x[:n], y[:n]) * 0.25) / length
            if length < 11.0
            else 1000.0 * whole[n - 2] / length
        )
        worst = max(worst, abs(ours / ref - 1))
    rng = np.random.default_rng(8)
    xi = np.concatenate([[0.0], np.cumsum(rng.uniform(0.17, 0.33, 800))])
    yi = road.evaluate(xi)
    rs = _reference_steps(xi, yi)
    step = np.diff(xi)
    seg = np.minimum(((0.5 * (xi[1:] + xi[:-1])) // 20.0).astype(int), int(xi[-1] // 20.0) - 1)
    ref20 = 1000.0 * np.bincount(seg, rs * step) / np.bincount(seg, step)
    ours20 = iri(xi, yi, segment_m=20.0).iri_m_km
    xu = np.arange(0.0, xi[-1], np.median(step))
    resampled = iri(xu, np.interp(xu, xi, yi), segment_m=20.0).iri_m_km
    n = min(ref20.size, ours20.size, resampled.size) - 1  # whole segments only
    irregular = float(np.max(np.abs(ours20[:n] / ref20[:n] - 1)))
    former = float(np.max(np.abs(resampled[:n] / ref20[:n] - 1)))
    return [
        {
            "name": "IRI, TP46 lengths 5-30 m at 0.25 m, vs reference",
            "value": worst,
            "goal": "<= 1e-4 rel",
            "passed": worst <= 1e-4,
        },
        {
            "name": "IRI per 20 m, irregular steps 0.17-0.33 m, vs ref",
            "value": irregular,
            "baseline": former,
            "ratio": irregular / former,
            "goal": "<= 1e-6 rel (baseline: resampled)",
            "passed": irregular <= 1e-6,
        },
    ]


def _batch_speed() -> dict:
    x = np.arange(0.0, LENGTH_M, 0.025)
    rng = np.random.default_rng(0)
    draws = np.cumsum(rng.standard_normal((N_DRAWS, x.size)), axis=1) * 1e-5
    # CPU time (neither uses more than one thread): a busy machine's waits are not counted
    start = time.process_time()
    iri_draws(x, draws)
    batch = time.process_time() - start
    start = time.process_time()
    for z in draws:
        stretch_iri(x, z, iso_classes=False)
    single = time.process_time() - start
    return {
        "name": f"IRI of {N_DRAWS} draws of 1 km at 0.025 m, batch, CPU",
        "value": batch,
        "unit": "s",
        "baseline": single,
        "ratio": batch / single,
        "goal": "<= 0.2 (baseline: one call each)",
        "passed": batch <= 0.2 * single,
    }


def run() -> list[dict]:
    """The benchmark's rows (see the module docstring)."""
    rows = []
    fitted = [calibrated(seed=s) for s in CALIBRATION_SEEDS]
    for case in ("A", "D"):
        c = _coverage(fitted, SENSOR_CASES[case])
        rows.append(
            {
                "name": f"90 % IRI interval coverage, case {case}, {c['segments']} segments",
                "value": c["coverage"],
                "goal": "0.85-0.95",
                "passed": 0.85 <= c["coverage"] <= 0.95,
            }
        )
        for road_class, share in c["per_class"].items():
            rows.append({"name": f"  class {road_class}", "value": share})
        rows.append(
            {
                "name": f"  case {case}: one calibration's coverage, lowest (highest)",
                "value": min(c["per_frf"]),
                "baseline": max(c["per_frf"]),
            }
        )
        rows.append(
            {
                "name": f"  case {case}: estimate's IRI error, mean (spread)",
                "value": c["bias"],
                "baseline": c["spread"],
            }
        )
        rows.append({"name": f"  case {case}: mean interval width / IRI", "value": c["width"]})
    c = _coverage([fitted[0]] * len(SEEDS), SENSOR_CASES["A"])
    rows.append(
        {
            "name": f"  case A, hump seed 1's FRF for all, {c['segments']} segments",
            "value": c["coverage"],
            "baseline": c["bias"],
        }
    )
    exact = model_frf(PAPER_CAR.matrices(), PAPER_CAR.wheelbase_m)
    c = _coverage([exact] * len(SEEDS), SENSOR_CASES["A"])
    rows.append(
        {
            "name": f"  case A with the exact FRF, {c['segments']} segments",
            "value": c["coverage"],
            "baseline": c["bias"],
        }
    )
    for label, frfs in (("exact FRF", [exact] * len(VARYING_SEEDS)), ("calibrated", fitted)):
        v = _coverage_varying(frfs, SENSOR_CASES["A"])
        for kind in ("varying", "with a stop"):
            share, segments = v[kind]
            rows.append(
                {
                    "name": f"90 % IRI interval coverage, speed {kind}, case A, {label}, "
                    f"{segments} segments",
                    "value": share,
                    "goal": "0.85-0.95",
                    "passed": 0.85 <= share <= 0.95,
                }
            )
    rows.append(
        {
            "name": "  CPU of one varying-speed draw (vs the estimate)",
            "value": v["draw_s"],
            "unit": "s",
            "baseline": v["estimate_s"],
            "ratio": v["draw_s"] / v["estimate_s"],
        }
    )
    rows.extend(_iri_exactness())
    rows.append(_batch_speed())
    return rows


if __name__ == "__main__":
    from _scenario import table

    print(table(run()))
