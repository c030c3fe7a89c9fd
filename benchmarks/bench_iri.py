"""IRI of estimated roads against IRI of the true roads, per 100 m segment.

The paper's scenario (class A, 10 m/s) and a rougher road (class C), the
default FRF from Case 1, all three sensors: the worst and the mean relative
difference of segment IRIs (goal: within 5 % per segment), with the
overall IRI of the truth as the reference.
"""

from __future__ import annotations

import sys

import numpy as np

from roadfrf.assessment.roughness import iri
from roadfrf.estimation.pipeline import estimate
from roadfrf.model.vehicle import HalfCar

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _scenario import calibrated, drive, table  # noqa: E402


def run() -> list[dict]:
    car = HalfCar.paper()
    frf = calibrated(car)
    rows = []
    for road_class in ("A", "C"):
        rec, truth, _, _ = drive(car, road_class, 1600.0, 10.0, seed=2 if road_class == "A" else 3)
        profile = estimate(rec, frf)
        true_iri = iri(truth.distance_m, truth.elevation_m, segment_m=100.0)
        est_iri = iri(profile.distance_m, profile.elevation_m, segment_m=100.0)
        rel = np.abs(est_iri.iri_m_km - true_iri.iri_m_km) / true_iri.iri_m_km
        worst = float(rel.max())
        rows.append(
            {
                "name": f"class {road_class}: worst segment |IRI est - IRI true| / IRI true",
                "value": worst,
                "unit": "",
                "baseline": float(true_iri.overall_iri_m_km),
                "ratio": None,
                "goal": "<= 0.05",
                "passed": worst <= 0.05,
            }
        )
        rows.append(
            {
                "name": f"class {road_class}: mean segment relative IRI difference",
                "value": float(rel.mean()),
                "unit": "",
                "baseline": None,
                "ratio": None,
                "goal": "",
                "passed": None,
            }
        )
    return rows


if __name__ == "__main__":
    print(table(run()))
