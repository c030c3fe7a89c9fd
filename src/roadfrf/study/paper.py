"""The paper's numbers: its car's frequencies, hump and sensor cases, and errors.

From Actuators 2021, 10(5), 89 (doi 10.3390/act10050089), Section 4 (method.md
section 7): Table 2 (natural frequencies), Table 3 (hump speeds of each
case), Section 4.4.2 (sensor cases) and Tables 4-6 (the error of Eq. 33
with each FRF), as printed.
"""

from __future__ import annotations

__all__ = [
    "PAPER_NATURAL_FREQ_HZ",
    "PAPER_HUMP_CASES",
    "SENSOR_CASES",
    "PAPER_EPS",
    "PAPER_METHODS",
    "PAPER_CASE_FIGURE",
]

#: Paper, Table 2: undamped natural frequencies of the half car (Hz).
PAPER_NATURAL_FREQ_HZ = (0.779, 0.974, 7.355, 9.006)

#: Paper, Table 3: the hump speeds (m/s) of each case. The paper prints Case 4
#: as "20, 15, 1"; each case drops speeds from the one before, which reads as 11.
PAPER_HUMP_CASES = (
    ("Case 1", (20.0, 17.0, 15.0, 13.0, 11.0, 7.0, 5.0, -3.0)),
    ("Case 2", (20.0, 15.0, 11.0, 5.0, -3.0)),
    ("Case 3", (20.0, 15.0, 11.0, 5.0)),
    ("Case 4", (20.0, 15.0, 11.0)),
    ("Case 5", (15.0, 11.0)),
)

#: Paper, Section 4.4.2: the sensors of each estimation case.
SENSOR_CASES = (
    ("A", ("body", "rear_axle", "front_axle")),
    ("B", ("body", "front_axle")),
    ("C", ("body", "rear_axle")),
    ("D", ("body",)),
)


def _fractions(rows: dict) -> dict:
    return {k: {c: v / 100 for c, v in zip("ABCD", vals, strict=True)} for k, vals in rows.items()}


#: Paper, Tables 4-6 (method.md section 7): eps of Eq. 33 as fractions.
PAPER_EPS = {
    "direct": _fractions(
        {
            "Case 1": (17.02, 16.82, 16.07, 31.10),
            "Case 2": (24.67, 22.67, 20.17, 47.71),
            "Case 3": (23.21, 23.16, 16.73, 38.03),
            "Case 4": (54.33, 35.60, 53.53, 48.09),
            "Case 5": (54.85, 42.51, 53.49, 52.85),
        }
    ),
    "shape": _fractions(
        {
            "Case 1": (10.26, 10.43, 10.50, 28.76),
            "Case 2": (11.67, 11.63, 11.57, 45.66),
            "Case 3": (15.29, 12.68, 13.72, 33.36),
            "Case 4": (59.89, 41.05, 57.57, 36.70),
            "Case 5": (61.70, 46.58, 60.14, 42.95),
        }
    ),
    "exact": _fractions({"exact": (8.55, 8.75, 8.88, 16.39)})["exact"],
}

#: The paper's two FRF identification methods (direct, Section 3.1; shape-updated, 3.2).
PAPER_METHODS = ("direct", "shape")

#: The paper's figure of each hump case's FRF (Figs. 12-16).
PAPER_CASE_FIGURE = {name: 12 + i for i, (name, _) in enumerate(PAPER_HUMP_CASES)}
