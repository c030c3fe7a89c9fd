"""Running the study: identification, estimation, errors, the Wiener bound, the online study.

:func:`run_study` computes every number of the tables and every array of
the figures once, into a :class:`StudyResult`.
"""

from __future__ import annotations

import functools
import sys
import time
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.fft

from ..calibration.dispatch import calibrate
from ..calibration.verdict import RefusedFRFWarning
from ..errors import RoadFRFError
from ..model.frf import FRF, model_frf
from ..model.state_space import modes
from ..records import Profile
from .scenario import Drive, Scenario, hump_tests, offline_drive, online_drive

# isort: split
# The estimation core, imported here and nowhere else in the study.
from ..assessment.accuracy import EVALUATION_BAND_M, process_spectrum, relative_error
from ..assessment.accuracy import wiener_bound as estimate_wiener_bound
from ..estimation.kernel import pad_length
from ..estimation.pipeline import estimate as _estimate
from ..estimation.pipeline import estimate_profile
from ..progress import active, stage

__all__ = [
    "EVALUATION_BAND_M",
    "ONLINE_SCHEMES",
    "Progress",
    "StudyResult",
    "errors",
    "wiener_bound",
    "run_study",
]

ONLINE_SCHEMES = ("stream", "paper")


class Progress:
    """Progress lines on stderr, each with the time since the start.

    Parameters
    ----------
    enabled : bool
        Print the lines; a disabled one stays silent.
    """

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.start = time.perf_counter()

    def __call__(self, message: str) -> None:
        """Print ``message`` after the seconds elapsed, when enabled.

        Parameters
        ----------
        message : str
            One line of progress.
        """
        stage(message)  # the command's progress line, on a terminal
        if self.enabled and not active():
            print(
                f"[{time.perf_counter() - self.start:6.1f} s] {message}",
                file=sys.stderr,
                flush=True,
            )


@dataclass(frozen=True, eq=False)
class StudyResult:
    """Everything the study computed (numbers for the tables, arrays for the figures).

    Attributes
    ----------
    scenario : Scenario
        What was computed.
    natural_freq_hz : ndarray, shape (4,)
        Undamped natural frequencies of the car (Hz), Table 2.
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


def estimate(recording, frf: FRF, **options) -> Profile:
    """:func:`roadfrf.estimation.pipeline.estimate` with an FRF its verdict may refuse.

    The study measures the paper's methods as they are, refused or not (its
    tables say which), so their FRFs are used without the warning.

    Parameters
    ----------
    recording : Recording
        The drive.
    frf : FRF
        The FRF inverted.
    **options
        The estimate's options.

    Returns
    -------
    Profile
        The estimate.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RefusedFRFWarning)
        return _estimate(recording, frf, force=True, **options)


def errors(elevation_m: np.ndarray, drive: Drive, scenario: Scenario) -> tuple[float, float]:
    """Eq. 33 over the whole record, and in the road's band of waves with ends dropped.

    Parameters
    ----------
    elevation_m : ndarray, shape (n,)
        An estimate of the drive's rear track (m), at its sample times.
    drive : Drive
        The drive, with the truth.
    scenario : Scenario
        Its sampling rate, speed and ``drop_s``.

    Returns
    -------
    whole : float
        ``||r_est - r|| / ||r||`` over the whole record (the paper's form).
    band : float
        The same with both band-passed to :data:`EVALUATION_BAND_M` and
        ``drop_s`` dropped at each end (method.md section 6).
    """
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
    f = scipy.fft.rfftfreq(pad_length(n, fs_hz), 1.0 / fs_hz)[1:]
    return process_spectrum(f, n, fs_hz, drive.road, speed_m_s)


def wiener_bound(drive: Drive, exact: FRF, sensors, scenario: Scenario) -> np.ndarray:
    """Rear track estimated by the Wiener filter with everything true (m).

    Exact FRF, the true noise of each channel and the road's true spectrum:
    the PSD of the road process the drive's road was drawn from, seen
    through the record (:func:`roadfrf.assessment.accuracy.process_spectrum`, leakage
    of the finite record included), then :func:`roadfrf.assessment.accuracy.wiener_bound`.

    Parameters
    ----------
    drive : Drive
        The drive, with its road and the noise actually added.
    exact : FRF
        The model's FRF.
    sensors : sequence of str
        The sensor case.
    scenario : Scenario
        Its sampling rate and speed.

    Returns
    -------
    ndarray, shape (n,)
        The bound's estimate of the rear track (m).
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


def _online_study(scenario: Scenario, frf: FRF, sensors, say: Progress) -> dict:
    """The online drive estimated offline and by each online scheme, with errors and delays."""
    say(f"simulating the online drive ({scenario.online_length_m:g} m)...")
    drive = online_drive(scenario)
    rec, truth = drive.recording, drive.truth.elevation_m
    say("estimating the online drive offline...")
    offline = estimate(rec, frf, sensors=sensors).elevation_m
    out = {"sensors": list(sensors), "profiles": {"offline": offline}, "drive": drive}
    whole, band = errors(offline, drive, scenario)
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
        whole, band = errors(est, drive, scenario)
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


def run_study(scenario: Scenario | None = None, *, progress: bool | Progress = True) -> StudyResult:
    """Compute the whole study for a scenario.

    Each thing once: Table 2's frequencies; the hump tests, one per speed;
    per hump case an FRF by every method of the scenario, and the exact
    FRF; the offline drive estimated with every FRF and sensor case, judged
    over the whole record and in the road's band of waves; the Wiener bound
    per sensor case; the online study, when the scenario has one.

    Parameters
    ----------
    scenario : Scenario, optional
        The paper's by default.
    progress : bool or Progress
        Progress lines on stderr (a :class:`Progress` to share its clock).

    Returns
    -------
    StudyResult
        Every number of the tables and every array of the figures.
    """
    sc = Scenario() if scenario is None else scenario
    say = progress if isinstance(progress, Progress) else Progress(progress)
    car = sc.vehicle
    mat = car.matrices()
    natural = modes(mat).natural_freq_hz

    say(f"simulating {len(sc.speeds_m_s)} hump tests...")
    humps = hump_tests(sc)
    frfs: dict = {("exact", "exact"): model_frf(mat, car.wheelbase_m)}
    geometry = dict(
        wheelbase_m=car.wheelbase_m, hump_height_m=sc.hump_height_m, hump_length_m=sc.hump_length_m
    )
    for case, speeds in sc.hump_cases:
        recs = [humps[float(v)] for v in speeds]
        for method in sc.methods:
            say(f"calibrating {case} ({method})...")
            frfs[case, method] = calibrate(recs, method=method, force=True, **geometry)

    say(f"simulating the drive ({sc.road_length_m:g} m at {sc.speed_m_s:g} m/s)...")
    drive = offline_drive(sc)
    eps: dict = {m: {} for m in sc.methods}
    eps_band: dict = {m: {} for m in sc.methods}
    estimates: dict = {}

    def run(frf: FRF, sensors) -> tuple[np.ndarray, float, float]:
        """Estimate the drive with one FRF and sensor case.

        Parameters
        ----------
        frf : FRF
            The FRF to invert.
        sensors : sequence of str
            The sensor case.

        Returns
        -------
        elevation : ndarray
            The estimated rear track (m).
        whole, band : float
            Its errors (:func:`errors`).
        """
        elevation = estimate(drive.recording, frf, sensors=sensors).elevation_m
        return (elevation, *errors(elevation, drive, sc))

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
        wiener["record"][name], wiener["band"][name] = errors(bound, drive, sc)

    online = None
    if sc.online_length_m is not None:
        online = _online_study(sc, frfs[sc.reference_case, "modal"], sc.sensor_cases[0][1], say)
    say("study computed")
    return StudyResult(sc, natural, humps, frfs, drive, eps, eps_band, wiener, estimates, online)
