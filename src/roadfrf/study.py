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
"""

from __future__ import annotations

import functools
import json
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import scipy.fft

from .assess import EVALUATION_BAND_M, process_spectrum, relative_error
from .assess import wiener_bound as estimate_wiener_bound
from .errors import InputError, RoadFRFError
from .frf import FRF, model_frf
from .identify import METHODS as IDENTIFY_METHODS
from .identify import calibrate
from .inversion import pad_length as _pad_length
from .io import atomic_write
from .pipeline import estimate, estimate_profile
from .records import Profile, Recording
from .roads import RoadSeries, hump_contacts, iso8608_road, profile_psd
from .simulate import simulate_drive, simulate_hump
from .vehicle import HalfCar, modes

__all__ = [
    "PAPER_NATURAL_FREQ_HZ",
    "PAPER_HUMP_CASES",
    "SENSOR_CASES",
    "PAPER_EPS",
    "Scenario",
    "StudyResult",
    "run_study",
    "tables_json",
    "tables_markdown",
    "reproduce",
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

#: FRF identification methods of the study: the paper's two, roadfrf's modal
#: fit, then any further method of :mod:`roadfrf.identify` (under its name).
PAPER_METHODS = ("direct", "shape")
STUDY_METHODS = (*PAPER_METHODS, "modal") + tuple(
    m for m in IDENTIFY_METHODS if m not in (*PAPER_METHODS, "modal")
)

#: Significant digits of every number in tables.json (reproducible bytes).
JSON_DIGITS = 6


@dataclass(frozen=True)
class Scenario:
    """Everything the study depends on; the defaults are the paper's Section 4.

    Attributes
    ----------
    vehicle : HalfCar
        The car (Table 1).
    fs_hz, noise : float
        Sampling rate (Hz) and sensor noise level (0.05 = 5 % of each clean
        channel's standard deviation).
    hump_height_m, hump_length_m, hump_decay_s : float
        Hump of Eq. 18 and the settling time recorded after it (s).
    hump_cases : tuple of (name, speeds)
        Table 3; speeds in m/s, signed.
    sensor_cases : tuple of (name, sensors)
        Section 4.4.2.
    road_class, road_length_m, speed_m_s : str, float, float
        The offline drive (class A, 1600 m, 10 m/s).
    online_length_m : float or None
        Length of the online drive (4000 m, i.e. 400 s at 10 m/s); ``None``
        leaves the online study out.
    reference_case : str
        Hump case whose FRFs the figures 19-25 and the online study use.
    seed : int
        Root of every random draw (hump noise per speed, road phases, drive
        noise): the study is a deterministic function of the scenario.
    drop_s : float
        Seconds dropped at each end in the band form of the error.
    zoom_m, online_zoom_m : (float, float)
        Distance ranges of the zoomed figures (m).
    spectra_speeds_m_s : tuple of float
        Hump speeds shown in the spectra figures (the paper's 20, 15, -3).
    methods : tuple of str
        FRF identification methods (:data:`STUDY_METHODS`); ``"direct"``,
        ``"shape"`` and ``"modal"`` are required.
    """

    vehicle: HalfCar = field(default_factory=HalfCar.paper)
    fs_hz: float = 400.0
    noise: float = 0.05
    hump_height_m: float = 0.02
    hump_length_m: float = 0.5
    hump_decay_s: float = 8.0
    hump_cases: tuple = PAPER_HUMP_CASES
    sensor_cases: tuple = SENSOR_CASES
    road_class: str = "A"
    road_length_m: float = 1600.0
    speed_m_s: float = 10.0
    online_length_m: float | None = 4000.0
    reference_case: str = "Case 1"
    seed: int = 2021
    drop_s: float = 10.0
    zoom_m: tuple = (500.0, 540.0)
    online_zoom_m: tuple = (2000.0, 2050.0)
    spectra_speeds_m_s: tuple = (20.0, 15.0, -3.0)
    methods: tuple = STUDY_METHODS

    def __post_init__(self) -> None:
        unknown = [m for m in self.methods if m not in IDENTIFY_METHODS]
        if unknown or not {"direct", "shape", "modal"} <= set(self.methods):
            raise InputError(
                f"Scenario: methods {', '.join(self.methods)}; direct, shape and modal are "
                f"required, each from {', '.join(IDENTIFY_METHODS)}."
            )
        names = [name for name, _ in self.hump_cases]
        if not names or len(set(names)) != len(names):
            raise InputError("Scenario: hump cases need distinct names, at least one case.")
        if self.reference_case not in names:
            raise InputError(
                f"Scenario: reference case {self.reference_case!r} is not one of "
                f"{', '.join(names)}."
            )
        for name, speeds in self.hump_cases:
            if len({float(v) for v in speeds}) < 2 or any(float(v) == 0 for v in speeds):
                raise InputError(f"Scenario: {name} needs two or more distinct non-zero speeds.")
        if not self.sensor_cases:
            raise InputError("Scenario: at least one sensor case is required.")
        if self.speed_m_s == 0 or self.road_length_m <= 0:
            raise InputError("Scenario: the drive needs a non-zero speed and a length > 0.")
        if 2 * self.drop_s >= self.road_length_m / abs(self.speed_m_s):
            raise InputError("Scenario: drop_s leaves nothing of the drive to judge.")

    @property
    def speeds_m_s(self) -> tuple[float, ...]:
        """Every hump speed of every case, once, in order of first appearance."""
        seen: dict[float, None] = {}
        for _, speeds in self.hump_cases:
            for v in speeds:
                seen.setdefault(float(v), None)
        return tuple(seen)

    def describe(self) -> dict:
        """The scenario as JSON-able values (for tables.json)."""
        out = asdict(self)
        out["vehicle"] = asdict(self.vehicle)
        out["hump_cases"] = {name: [float(v) for v in speeds] for name, speeds in self.hump_cases}
        out["sensor_cases"] = {name: list(s) for name, s in self.sensor_cases}
        return out


def _rng(scenario: Scenario, *key: int) -> np.random.Generator:
    """An independent generator for one purpose, derived from the scenario's seed."""
    return np.random.default_rng(np.random.SeedSequence([int(scenario.seed), *key]))


# Purposes of the random streams (first key after the seed).
_HUMP, _ROAD, _DRIVE, _ONLINE_ROAD, _ONLINE_DRIVE = range(1, 6)


def _hump_rng(scenario: Scenario, speed_m_s: float) -> np.random.Generator:
    """The noise of one hump test depends on its speed only, not on the cases."""
    return _rng(scenario, _HUMP, int(round(abs(speed_m_s) * 1000)), int(speed_m_s < 0))


class _Progress:
    """Progress lines on stderr, each with the time since the start."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.start = time.perf_counter()

    def __call__(self, message: str) -> None:
        if self.enabled:
            print(
                f"[{time.perf_counter() - self.start:6.1f} s] {message}",
                file=sys.stderr,
                flush=True,
            )


# --------------------------------------------------------------------------
# The study


@dataclass(frozen=True, eq=False)
class Drive:
    """One simulated drive: the noisy recording, the truth and the true noise."""

    recording: Recording
    truth: Profile
    road: RoadSeries
    noise_std_m_s2: dict


@dataclass(frozen=True, eq=False)
class StudyResult:
    """Everything the study computed (numbers for the tables, arrays for the figures).

    Attributes
    ----------
    scenario : Scenario
    natural_freq_hz : ndarray, shape (4,)
    humps : dict of float to Recording
        One hump test per speed.
    frfs : dict of (case, method) to FRF
        ``method`` one of ``scenario.methods``; ``("exact", "exact")`` holds
        the model's FRF.
    drive : Drive
        The offline drive.
    eps, eps_band : dict
        ``eps[method][case][sensor_case]`` (``eps["exact"][sensor_case]``):
        Eq. 33 over the whole record, and in the road's band of waves.
    wiener : dict
        ``{"record": {sensor_case: eps}, "band": {...}}``.
    estimates : dict of (method, sensor_case) to ndarray
        Estimated rear track (m) with the reference case's FRFs, per method
        (and ``"exact"``, ``"wiener"``).
    online : dict or None
        Online errors, delays and profiles (``None`` when not run).
    """

    scenario: Scenario
    natural_freq_hz: np.ndarray
    humps: dict
    frfs: dict
    drive: Drive
    eps: dict
    eps_band: dict
    wiener: dict
    estimates: dict
    online: dict | None


def _simulate_drive(
    scenario: Scenario, road_length_m: float, road_key: int, drive_key: int
) -> Drive:
    car = scenario.vehicle
    road = iso8608_road(
        scenario.road_class,
        road_length_m=road_length_m + car.wheelbase_m,
        seed=_rng(scenario, road_key),
    )
    common = dict(road_length_m=road_length_m, speed_m_s=scenario.speed_m_s, fs_hz=scenario.fs_hz)
    rec, truth = simulate_drive(
        car, road, noise=scenario.noise, seed=_rng(scenario, drive_key), **common
    )
    # The same drive without noise: the true noise is the difference (for the Wiener bound).
    clean, _ = simulate_drive(car, road, noise=0.0, seed=0, **common)
    noise = {s: float(np.std(rec.channels[s] - clean.channels[s])) for s in rec.sensors}
    return Drive(rec, truth, road, noise)


def _errors(elevation_m: np.ndarray, drive: Drive, scenario: Scenario) -> tuple[float, float]:
    """Eq. 33 over the whole record, and in the road's band of waves with ends dropped."""
    truth = drive.truth.elevation_m
    whole = relative_error(elevation_m, truth)
    band = relative_error(
        elevation_m,
        truth,
        fs_hz=scenario.fs_hz,
        speed_m_s=scenario.speed_m_s,
        band_m=EVALUATION_BAND_M,
        drop_s=scenario.drop_s,
    )
    return whole, band


@functools.lru_cache(maxsize=4)
def _road_spectrum(drive: Drive, fs_hz: float, speed_m_s: float) -> np.ndarray:
    """The road process' spectrum through the drive's record, once per drive."""
    n = drive.recording.time_s.size
    f = scipy.fft.rfftfreq(_pad_length(n, fs_hz), 1.0 / fs_hz)[1:]
    return process_spectrum(f, n, fs_hz, drive.road, speed_m_s)


def wiener_bound(drive: Drive, exact: FRF, sensors, scenario: Scenario) -> np.ndarray:
    """Rear track estimated by the Wiener filter with everything true (m).

    Exact FRF, the true noise of each channel and the road's true spectrum:
    the PSD of the road process the drive's road was drawn from, seen
    through the record (:func:`roadfrf.estimate.process_spectrum`, leakage
    of the finite record included), then :func:`roadfrf.estimate.wiener_bound`.
    """
    accel = drive.recording.matrix(sensors)
    fs, v = scenario.fs_hz, scenario.speed_m_s
    sigma = np.array([drive.noise_std_m_s2[s] for s in sensors])
    return estimate_wiener_bound(accel, sigma, _road_spectrum(drive, fs, v), fs, v, exact, sensors)


def _lag_s(
    estimate_m: np.ndarray, truth_m: np.ndarray, fs_hz: float, max_lag_s: float = 10.0
) -> float:
    """Shift (s) that best aligns an estimate with the truth; > 0: the estimate is late."""
    n = estimate_m.size
    n_fft = scipy.fft.next_fast_len(2 * n, real=True)
    xc = scipy.fft.irfft(
        scipy.fft.rfft(estimate_m, n_fft) * np.conj(scipy.fft.rfft(truth_m, n_fft)), n_fft
    )
    k = int(max_lag_s * fs_hz)
    lags = np.concatenate([np.arange(0, k + 1), np.arange(-k, 0)])
    vals = np.concatenate([xc[: k + 1], xc[n_fft - k :]])
    return float(lags[int(np.argmax(vals))] / fs_hz)


def _delay_from(profile: Profile, key: str = "delay_s") -> float | None:
    """A latency the online estimator reports in its diagnostics (s), if any."""
    value = getattr(profile.diagnostics, key, None)
    if isinstance(value, (int, float)) and np.isfinite(value):
        return float(value)
    return None


ONLINE_SCHEMES = ("stream", "paper")


def _online_study(scenario: Scenario, frf: FRF, sensors, say: _Progress) -> dict | None:
    say(f"simulating the online drive ({scenario.online_length_m:g} m)...")
    drive = _simulate_drive(scenario, scenario.online_length_m, _ONLINE_ROAD, _ONLINE_DRIVE)
    rec, truth = drive.recording, drive.truth.elevation_m
    say("estimating the online drive offline...")
    offline = estimate(rec, frf, sensors=sensors).elevation_m
    out = {"sensors": list(sensors), "profiles": {"offline": offline}, "drive": drive}
    whole, band = _errors(offline, drive, scenario)
    out["offline"] = {"record": whole, "band": band}
    for scheme in ONLINE_SCHEMES:
        say(f"estimating the online drive ({scheme})...")
        prof = estimate_profile(
            rec.matrix(sensors),
            rec.time_s,
            rec.speed_m_s,
            frf,
            tuple(sensors),
            online=True,
            online_method=scheme,
        )
        est = np.asarray(prof.elevation_m, dtype=float)
        if est.shape != truth.shape:
            raise RoadFRFError(
                f"estimate_profile (online {scheme}) returned {est.size} samples for a drive of "
                f"{truth.size}."
            )
        whole, band = _errors(est, drive, scenario)
        out["profiles"][scheme] = est
        out[scheme] = {
            "record": whole,
            "band": band,
            "vs_offline": float(np.linalg.norm(est - offline) / np.linalg.norm(offline)),
            "delay_s": _delay_from(prof),
            "max_delay_s": _delay_from(prof, "max_delay_s") or _delay_from(prof),
            "alignment_lag_s": _lag_s(est, truth, scenario.fs_hz),
        }
    return out


def run_study(scenario: Scenario | None = None, *, progress: bool = True) -> StudyResult:
    """Compute the whole study for a scenario (see the module docstring)."""
    return _run(Scenario() if scenario is None else scenario, _Progress(progress))


def _run(sc: Scenario, say: _Progress) -> StudyResult:
    car = sc.vehicle
    mat = car.matrices()
    natural = modes(mat).natural_freq_hz

    say(f"simulating {len(sc.speeds_m_s)} hump tests...")
    humps = {
        v: simulate_hump(
            car,
            v,
            fs_hz=sc.fs_hz,
            hump_height_m=sc.hump_height_m,
            hump_length_m=sc.hump_length_m,
            decay_s=sc.hump_decay_s,
            noise=sc.noise,
            seed=_hump_rng(sc, v),
        )
        for v in sc.speeds_m_s
    }
    frfs: dict = {("exact", "exact"): model_frf(mat, car.wheelbase_m)}
    geometry = dict(
        wheelbase_m=car.wheelbase_m, hump_height_m=sc.hump_height_m, hump_length_m=sc.hump_length_m
    )
    for case, speeds in sc.hump_cases:
        recs = [humps[float(v)] for v in speeds]
        for method in sc.methods:
            say(f"calibrating {case} ({method})...")
            frfs[case, method] = calibrate(recs, method=method, **geometry)

    say(f"simulating the drive ({sc.road_length_m:g} m at {sc.speed_m_s:g} m/s)...")
    drive = _simulate_drive(sc, sc.road_length_m, _ROAD, _DRIVE)
    eps: dict = {m: {} for m in sc.methods}
    eps_band: dict = {m: {} for m in sc.methods}
    estimates: dict = {}

    def run(frf: FRF, sensors) -> tuple[np.ndarray, float, float]:
        elevation = estimate(drive.recording, frf, sensors=sensors).elevation_m
        return (elevation, *_errors(elevation, drive, sc))

    for case, _ in sc.hump_cases:
        say(f"estimating the road with the FRFs of {case}...")
        for method in sc.methods:
            eps[method][case], eps_band[method][case] = {}, {}
            for name, sensors in sc.sensor_cases:
                elevation, whole, band = run(frfs[case, method], sensors)
                eps[method][case][name], eps_band[method][case][name] = whole, band
                if case == sc.reference_case:
                    estimates[method, name] = elevation
    say("estimating the road with the exact FRF and the Wiener bound...")
    eps["exact"], eps_band["exact"] = {}, {}
    wiener: dict = {"record": {}, "band": {}}
    exact = frfs["exact", "exact"]
    for name, sensors in sc.sensor_cases:
        elevation, eps["exact"][name], eps_band["exact"][name] = run(exact, sensors)
        estimates["exact", name] = elevation
        bound = wiener_bound(drive, exact, sensors, sc)
        estimates["wiener", name] = bound
        wiener["record"][name], wiener["band"][name] = _errors(bound, drive, sc)

    online = None
    if sc.online_length_m is not None:
        online = _online_study(sc, frfs[sc.reference_case, "modal"], sc.sensor_cases[0][1], say)
    say("study computed")
    return StudyResult(sc, natural, humps, frfs, drive, eps, eps_band, wiener, estimates, online)


# --------------------------------------------------------------------------
# Tables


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

    ``direct``, ``shape``, ``modal`` (and every further method of the
    scenario, under its name): ``{case: {sensor_case: eps}}``;
    ``exact``: ``{sensor_case: eps}``; eps as fractions, Eq. 33 over the
    whole record. ``band``: the same judged in the road's band of waves;
    ``frf_model_kept``; ``wiener_bound``; ``online``;
    ``natural_frequencies_hz``; ``paper``: the paper's values in the same
    layout; ``scenario``.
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


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.2f}"


def _md_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def tables_markdown(result: StudyResult) -> str:
    """The tables as Markdown, the paper's numbers beside roadfrf's."""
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
        head = "roadfrf (paper)" if paper else "roadfrf"
        rows = []
        for case in cases:
            cells = []
            for s in sensor_names:
                ours = _pct(result.eps[method][case][s])
                ref = paper.get(case, {}).get(s) if paper else None
                cells.append(f"{ours} ({_pct(ref)})" if ref is not None else ours)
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
                f"{_pct(result.eps['exact'][s])} ({_pct(PAPER_EPS['exact'].get(s))})"
                for s in sensor_names
            ],
        ],
        ["Wiener bound", *[_pct(result.wiener["record"][s]) for s in sensor_names]],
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
                [method, case, *[_pct(result.eps_band[method][case][s]) for s in sensor_names]]
            )
    band_rows.append(["exact", "-", *[_pct(result.eps_band["exact"][s]) for s in sensor_names]])
    band_rows.append(["Wiener bound", "-", *[_pct(result.wiener["band"][s]) for s in sensor_names]])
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
            ["offline", _pct(on["offline"]["record"]), _pct(on["offline"]["band"]), "-", "-", "-"]
        ]
        for scheme in ONLINE_SCHEMES:
            r = on[scheme]
            delay = "-" if r["delay_s"] is None else f"{r['delay_s']:.2f}"
            if r["max_delay_s"] is not None and r["max_delay_s"] != r["delay_s"]:
                delay += f" to {r['max_delay_s']:.2f}"
            rows.append(
                [
                    scheme,
                    _pct(r["record"]),
                    _pct(r["band"]),
                    _pct(r["vs_offline"]),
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
    elif sc.online_length_m is not None:
        parts += ["## Online estimation", "", "Not run: `roadfrf.online` is not available.", ""]
    return "\n".join(parts)


# --------------------------------------------------------------------------
# Figures and report


#: The paper's figure of each hump case's FRF (Figs. 12-16).
_PAPER_CASE_FIGURE = {name: 12 + i for i, (name, _) in enumerate(PAPER_HUMP_CASES)}


def _figures(result: StudyResult, out_dir: Path) -> list[tuple[str, str]]:
    """Draw every figure; returns (file name, explanation) in report order."""
    from . import plot

    sc = result.scenario
    car = sc.vehicle
    ref = sc.reference_case
    made: list[tuple[str, str]] = []

    # Figs. 10-11: spectra of the hump and of the body acceleration.
    speeds = [v for v in sc.spectra_speeds_m_s if v in result.humps] or list(result.humps)[:3]
    hump_curves, accel_curves = {}, {}
    for v in speeds:
        rec = result.humps[v]
        n_fft = scipy.fft.next_fast_len(rec.time_s.size, real=True)
        f = scipy.fft.rfftfreq(n_fft, 1.0 / sc.fs_hz)
        r = hump_contacts(rec.time_s, v, car.wheelbase_m, sc.hump_height_m, sc.hump_length_m)
        hump_curves[f"{v:g} m/s"] = (f, np.abs(scipy.fft.rfft(r[0], n_fft)) / sc.fs_hz)
        accel_curves[f"{v:g} m/s"] = (
            f,
            np.abs(scipy.fft.rfft(rec.channels["body"], n_fft)) / sc.fs_hz,
        )
    plot.spectra(
        out_dir / "fig10_hump_spectra.png",
        hump_curves,
        title="Hump under the rear wheel (Fig. 10)",
        ylabel="|R1(f)| (m s)",
    )
    made.append(
        (
            "fig10_hump_spectra.png",
            "Spectrum of the hump under the rear wheel at three speeds: faster crossings spread "
            "the excitation to higher frequencies, with zeros at multiples of v / l.",
        )
    )
    plot.spectra(
        out_dir / "fig11_accel_spectra.png",
        accel_curves,
        title="Body acceleration over the hump (Fig. 11)",
        ylabel="|Y_body(f)| (m/s)",
    )
    made.append(
        (
            "fig11_accel_spectra.png",
            "Spectrum of the measured body acceleration for the same tests, noise included.",
        )
    )

    # Figs. 12-16: FRF amplitudes per hump case.
    f_log = np.geomspace(0.1, 50.0, 800)
    exact = result.frfs["exact", "exact"]
    for case, _ in sc.hump_cases:
        curves = {}
        direct = result.frfs[case, "direct"]
        fd = direct.model.freq_hz
        keep = (fd >= 0.1) & (fd <= 50.0)
        curves["direct"] = (fd[keep], direct.response(fd[keep], ("body",))[0])
        shape = result.frfs[case, "shape"]
        fs_ = f_log[(f_log >= shape.band_hz[0]) & (f_log <= shape.band_hz[1])]
        curves["shape"] = (fs_, shape.response(fs_, ("body",))[0])
        for method in sc.methods:
            if method not in PAPER_METHODS:
                curves[method] = (f_log, result.frfs[case, method].response(f_log, ("body",))[0])
        curves["exact"] = (f_log, exact.response(f_log, ("body",))[0])
        slug = case.lower().replace(" ", "")
        paper_no = _PAPER_CASE_FIGURE.get(case)
        name = f"fig{paper_no}_frf_{slug}.png" if paper_no else f"frf_{slug}.png"
        fig_no = f" (Fig. {paper_no})" if paper_no else ""
        plot.frf_amplitudes(
            out_dir / name,
            curves,
            title=f"Body sensor FRF, {case}: "
            f"{', '.join(f'{v:g}' for v in dict(sc.hump_cases)[case])} m/s{fig_no}",
        )
        made.append(
            (
                name,
                f"|Hyr| of the body sensor to the rear and front contact identified from the "
                f"{case} hump tests ({', '.join(sc.methods)}) against the exact FRF.",
            )
        )

    # Fig. 19: road and estimates, with a zoom.
    x = result.drive.truth.distance_m
    truth = result.drive.truth.elevation_m
    first = sc.sensor_cases[0][0]
    est = {m: result.estimates[m, first] for m in (*sc.methods, "exact")}
    plot.road_with_zoom(
        out_dir / "fig19_road_estimate.png",
        x,
        truth,
        {"modal": est["modal"], "exact": est["exact"]},
        zoom_m=sc.zoom_m,
        zoom_extra={"direct": est["direct"], "shape": est["shape"]},
        title=f"Road and its estimates, sensors {first}, FRFs of {ref} (Fig. 19)",
    )
    made.append(
        (
            "fig19_road_estimate.png",
            f"The simulated road and its estimates (sensor case {first}, FRFs of {ref}) over the "
            f"whole drive and zoomed to {sc.zoom_m[0]:g}-{sc.zoom_m[1]:g} m.",
        )
    )

    # Fig. 20: errors of each FRF, sensor case A; Figs. 22-23 (and roadfrf's own): per sensor case.
    eps_first = {m: result.eps[m][ref][first] for m in sc.methods} | {
        "exact": result.eps["exact"][first]
    }
    plot.error_curves(
        out_dir / "fig20_errors_by_frf.png",
        x,
        {f"{m} ({_pct(eps_first[m])} %)": est[m] - truth for m in est},
        title=f"Estimate - truth, sensors {first}, FRFs of {ref} (Fig. 20)",
    )
    made.append(
        (
            "fig20_errors_by_frf.png",
            f"Error (estimate - truth) with each FRF for sensor case {first}; "
            "the legend gives eps.",
        )
    )
    own = [(f"errors_{m}.png", m, "") for m in sc.methods if m not in PAPER_METHODS]
    for fig_name, method, paper_fig in (
        ("fig22_errors_direct.png", "direct", " (Fig. 22)"),
        ("fig23_errors_shape.png", "shape", " (Fig. 23)"),
        *own,
    ):
        curves = {
            f"{s} ({_pct(result.eps[method][ref][s])} %)": result.estimates[method, s] - truth
            for s, _ in sc.sensor_cases
        }
        plot.error_curves(
            out_dir / fig_name,
            x,
            curves,
            title=f"Estimate - truth, {method} FRF of {ref}, sensor cases{paper_fig}",
        )
        made.append((fig_name, f"Error per sensor case with the {method} FRF of {ref}."))

    # Fig. 21: profile PSDs on the ISO 8608 chart.
    psd = {"truth": profile_psd(x, truth)}
    for m in est:
        psd[m] = profile_psd(x, est[m])
    plot.iso_psd(
        out_dir / "fig21_profile_psd.png",
        psd,
        title=f"Profile PSD, sensors {first}, FRFs of {ref} (Fig. 21)",
    )
    made.append(
        (
            "fig21_profile_psd.png",
            "Displacement PSD of the road and of the estimates on the ISO 8608 chart (lines: "
            "class boundaries); estimates fall off outside the band of waves they are judged in.",
        )
    )

    # Figs. 24-25: the online estimate.
    on = result.online
    if on is not None:
        xo = on["drive"].truth.distance_m
        to = on["drive"].truth.elevation_m
        prof = on["profiles"]
        plot.profiles(
            out_dir / "fig24_online.png",
            xo,
            {"truth": to, "online (stream)": prof["stream"]},
            title=f"Online estimate, {sc.online_length_m:g} m (Fig. 24)",
        )
        made.append(("fig24_online.png", "The online drive's road and its streaming estimate."))
        lo, hi = sc.online_zoom_m
        plot.profiles(
            out_dir / "fig25_online_zoom.png",
            xo,
            {
                "truth": to,
                "offline": prof["offline"],
                "online (stream)": prof["stream"],
                "online (paper)": prof["paper"],
            },
            xlim=(lo, hi),
            title=f"Online estimates, {lo:g}-{hi:g} m (Fig. 25)",
        )
        made.append(
            (
                "fig25_online_zoom.png",
                f"Zoom to {lo:g}-{hi:g} m: truth, offline, streaming and the paper's windowed "
                "online estimate.",
            )
        )
    return made


def _report(tables_md: str, figures: list[tuple[str, str]]) -> str:
    lines = [tables_md, ""]
    if figures:
        lines += ["## Figures", ""]
        for name, note in figures:
            lines += [f"### {name}", "", f"![{name}]({name})", "", note, ""]
    return "\n".join(lines)


def reproduce(
    out_dir: Path, *, figures: bool = True, progress: bool = True, scenario: Scenario | None = None
) -> dict:
    """Run the paper's study and write its tables, figures and report into ``out_dir``.

    Writes ``tables.md``, ``tables.json`` (method.md section 9; sorted keys,
    6 significant digits), ``report.md`` and, with ``figures``, the PNG
    figures; every file atomically. Prints the tables and the report's path
    on stdout; progress on stderr when ``progress``.

    Parameters
    ----------
    out_dir : Path
        Created when missing.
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
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"{out}: exists and is not a folder.")
    if figures:  # fail before the long computation, not after it
        try:
            import matplotlib  # noqa: F401
        except ImportError as exc:
            raise RoadFRFError(
                "The figures need matplotlib (pip install 'roadfrf[plot]'); "
                "without it, ask for the tables only (roadfrf reproduce --no-figures)."
            ) from exc
    out.mkdir(parents=True, exist_ok=True)
    say = _Progress(progress)
    result = _run(Scenario() if scenario is None else scenario, say)
    tables = tables_json(result)
    md = tables_markdown(result)
    made: list[tuple[str, str]] = []
    if figures:
        say("drawing the figures...")
        made = _figures(result, out)
    with atomic_write(out / "tables.json") as fh:
        fh.write(json.dumps(tables, sort_keys=True, indent=2) + "\n")
    with atomic_write(out / "tables.md") as fh:
        fh.write(md + "\n")
    with atomic_write(out / "report.md") as fh:
        fh.write(_report(md, made))
    print(md)
    print(out / "report.md")
    return tables
