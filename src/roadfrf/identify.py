"""FRF identification from hump tests (method.md section 5).

Four methods, chosen by name (:data:`METHODS`):

``"direct"``
    The paper's least squares per frequency (Eq. 19-20),
    ``H = Y R^H (R R^H)^-1``, vectorised over frequency.
``"shape"``
    The paper's shape-function update (Eq. 21-27): the real and imaginary
    parts of each direct FRF entry fitted by cubic Hermite elements, 80
    segments over :data:`SHAPE_BAND_HZ`, with 0/1 weights whose threshold
    starts at ``max |h|`` and halves each pass, 4 passes.
``"modal"``
    A common-pole modal model fitted to the hump data themselves (output
    error, maximum likelihood for white sensor noise):

    .. math::

        H_{yr}(s) = s^2 \\sum_{k=1}^{n} \\frac{R_k}{s - p_k} + \\frac{\\bar R_k}{s - \\bar p_k},
        \\qquad \\min_{p, R} \\sum_{c,i,\\omega} \\frac{|Y_{ci}(\\omega)
        - H_{yr,c}(\\omega) R_i(\\omega)|^2}{n \\sigma_c^2},

    subject to the quasi-static limit ``sum_contacts Hur(0) = 1`` for every
    sensor (the whole car rises with a uniformly raised road). Its form
    enforces the ``-w^2 Hur(0)`` asymptote of an acceleration FRF. Three
    stages: free residues (variable projection: residues linear, the
    ``2 n`` pole parameters searched from several starting points), then
    rank-one residues ``R_k = c_k l_k^T`` (sensor shape times contact
    participation, as for every linear car), then the spring-only tyre
    limit (no ``1/s`` term), kept unless the data reject it. The channel
    weights are the noise variances the fit's own residuals leave.
``"halfcar"`` (default)
    The modal fit, then the half car's own parameters fitted to the same
    data (:mod:`roadfrf.halfcar_fit`; all physical constraints at once); the
    half car is kept unless the modal model fits significantly better or
    the sensors are not the half car's. From two speeds it is within 0.1 %
    of the exact FRF (benchmarks/bench_identify.py).

All methods work on the hump tests zero-padded to one common FFT length
(each record starts at rest and ends settled, so padding adds nothing), so
tests of different durations share one frequency grid.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.fft
import scipy.linalg
import scipy.optimize

from .errors import InputError
from .frf import FRF, HermiteResponse, ModalResponse, TabulatedResponse, hermite_basis
from .limits import (
    HUMP_FS_MIN_HZ,
    HUMP_HEIGHT_RANGE_M,
    HUMP_LENGTH_RANGE_M,
    HUMP_SPEED_MAX_M_S,
    WHEELBASE_RANGE_M,
    check_acceleration,
    check_rate,
    check_speed,
    dead_channel,
    real,
)
from .records import Recording
from .roads import hump_contacts

__all__ = [
    "METHODS",
    "SHAPE_BAND_HZ",
    "SHAPE_SEGMENTS",
    "MODAL_BAND_HZ",
    "HumpData",
    "hump_data",
    "direct_frf",
    "shape_update",
    "ModalFit",
    "fit_modal",
    "calibrate",
]

Method = Literal["direct", "shape", "modal", "halfcar"]
METHODS = ("halfcar", "modal", "shape", "direct")

#: Band of the shape-function update (Hz): the paper's figures show the
#: direct estimate meaningful up to about 40 Hz ("the estimation error is
#: obvious in the frequency band range larger than 40 Hz").
SHAPE_BAND_HZ = (0.0, 40.0)
#: Number of Hermite elements (the paper: 80).
SHAPE_SEGMENTS = 80
#: Passes of the threshold iteration (the paper: 4).
SHAPE_PASSES = 4
#: Band of the modal fit (Hz): where a 0.5 m hump at 3-20 m/s puts energy.
MODAL_BAND_HZ = (0.05, 50.0)
#: Settling time a hump record must hold after the trailing wheel leaves the hump (s).
MIN_DECAY_S = 2.0
#: Largest RMS of a hump record after its settling time, as a fraction of
#: its RMS while the wheels cross the hump: a single pass settles to the
#: noise (2 to 10 % measured with 5 to 20 % noise), a drive over a road
#: keeps moving (over 100 %).
MAX_SETTLED_RATIO = 0.5


@dataclass(frozen=True, eq=False)
class HumpData:
    """Hump tests on one frequency grid, as :func:`hump_data` makes them.

    Spectra are unnormalised real FFTs of the records zero-padded to
    ``n_fft`` samples, ``X[m] = sum_n x[n] exp(-2 pi j m n / n_fft)``
    (numpy's sign convention), so that ``Y = H R`` bin by bin for an FRF
    ``H`` in s^-2.

    Attributes
    ----------
    freq_hz : ndarray, shape (nf,)
        Frequencies of the bins (Hz), ``m fs_hz / n_fft`` for
        ``m = 0 .. n_fft // 2``.
    Y : ndarray, shape (k, q, nf), complex
        Spectra of the measured accelerations (m/s^2 summed over samples),
        test by test, sensor by sensor in the order of ``sensors``.
    R : ndarray, shape (k, 2, nf), complex
        Spectra of the hump under the rear and front contact (m summed over
        samples), rebuilt from the speed, wheelbase and hump shape.
    speeds_m_s : ndarray, shape (k,)
        Speed of each test (m/s, signed: negative when reversing).
    sensors : tuple of str
        Names of the ``q`` sensors.
    n_fft : int
        Common FFT length (samples), at least the longest record.
    fs_hz : float
        Sampling rate (Hz), the same for every test.
    wheelbase_m : float
        Distance between the rear and front contacts (m).
    """

    freq_hz: np.ndarray
    Y: np.ndarray
    R: np.ndarray
    speeds_m_s: np.ndarray
    sensors: tuple[str, ...]
    n_fft: int
    fs_hz: float
    wheelbase_m: float


def _constant_speed(rec: Recording) -> float:
    """The recording's one speed (m/s, signed); an error unless it is constant and non-zero."""
    if rec.speed_m_s is None:
        raise InputError(f"{rec.source}: no 'speed' column; every hump test needs its speed.")
    v = rec.speed_m_s
    if np.any(v == 0):
        raise InputError(f"{rec.source}: column 'speed' is 0; a hump test needs a non-zero speed.")
    if np.ptp(v) > 1e-6 * np.abs(v).max():
        raise InputError(
            f"{rec.source}: column 'speed' changes; a hump test needs a constant speed."
        )
    return float(v[0])


def hump_data(
    recordings: list[Recording],
    *,
    wheelbase_m: float,
    hump_height_m: float,
    hump_length_m: float,
    sensors: Sequence[str] | None = None,
) -> HumpData:
    """Check hump recordings and bring them to one frequency grid.

    The hump under each contact is rebuilt from the speed, wheelbase and
    hump shape at the recording's own time stamps (t = 0 when the leading
    wheel reaches the hump, method.md section 4): the contact that meets
    the hump at distance ``z`` from its start sees (Eq. 18)

    .. math::

        r(z) = \\frac{h}{2} \\left(1 - \\cos \\frac{2 \\pi z}{l}\\right),
        \\qquad 0 \\le z \\le l,

    zero elsewhere, with ``z = |v| t`` for the leading contact and
    ``z = |v| t - L`` for the trailing one.

    Parameters
    ----------
    recordings : list of Recording
        Hump tests, each at a constant non-zero speed (its ``speed``
        column, m/s), starting by t = 0 (s) and running on for the hump to
        pass both contacts plus ``MIN_DECAY_S`` (s) of settling, all at one
        sampling rate (Hz).
    wheelbase_m : float
        Distance between the rear and front contacts ``L`` (m), > 0.
    hump_height_m : float
        Height of the hump ``h`` (m), > 0.
    hump_length_m : float
        Length of the hump along the road ``l`` (m), > 0.
    sensors : sequence of str, optional
        Channels to use, in this order; every recording must have them. By
        default all channels of the first recording, which every other
        recording must have too (no more, no fewer).

    Returns
    -------
    HumpData
        The spectra of the accelerations and of the hump under each contact
        on the common grid.

    Raises
    ------
    InputError
        When a geometry value is not finite and > 0 (its ``parameter`` names
        it), a recording lacks a sensor or its speed, a speed is zero or
        changes, the rates differ, a channel is constant, or a record is too
        short or starts after t = 0.
    """
    recordings = _recording_list(recordings)
    for name, value, (low, high) in (
        ("wheelbase_m", wheelbase_m, WHEELBASE_RANGE_M),
        ("hump_height_m", hump_height_m, HUMP_HEIGHT_RANGE_M),
        ("hump_length_m", hump_length_m, HUMP_LENGTH_RANGE_M),
    ):
        number = real(value, name, what="a finite length > 0 m")
        if not number > 0:
            raise InputError(
                f"{name} = {value!r} is not usable; a finite length > 0 m is required.",
                parameter=name,
            )
        if not low <= number <= high:
            raise InputError(
                f"{name} = {number:g} m is outside the {low:g} to {high:g} m expected of "
                f"{'a road vehicle' if name == 'wheelbase_m' else 'a calibration hump'}; "
                "a length in metres is required.",
                parameter=name,
            )
    names = tuple(recordings[0].sensors) if sensors is None else _sensor_names(sensors)
    if not names:
        raise InputError(
            "sensors is empty; name at least one channel of the recordings.", parameter="sensors"
        )
    for rec in recordings:
        if sensors is None and set(rec.sensors) != set(names):
            raise InputError(
                f"{rec.source}: sensors {', '.join(rec.sensors)} differ from "
                f"{recordings[0].source}'s {', '.join(names)}; "
                "all hump tests need the same sensors."
            )
        missing = [c for c in names if c not in rec.channels]
        if missing:
            raise InputError(
                f"{rec.source}: no channel {missing[0]!r}; sensors may name only channels "
                f"every hump test has ({', '.join(rec.sensors)} here).",
                parameter="sensors",
            )
    fs = recordings[0].fs_hz
    speeds = []
    for rec in recordings:
        check_rate(rec.fs_hz, rec.source, low_hz=HUMP_FS_MIN_HZ)
        if abs(rec.fs_hz - fs) > 1e-6 * fs:
            raise InputError(
                f"{rec.source}: sampled at {rec.fs_hz:g} Hz, {recordings[0].source} at {fs:g} Hz; "
                "all hump tests need the same rate."
            )
        v = _constant_speed(rec)
        check_speed(v, f"{rec.source}, column 'speed'", limit_m_s=HUMP_SPEED_MAX_M_S)
        for c in names:
            check_acceleration(rec.channels[c], f"{rec.source}: channel {c!r}")
            why = dead_channel(rec.channels[c])
            if why is not None:
                raise InputError(
                    f"{rec.source}: channel {c!r} {why}; a working sensor is required."
                )
        need = (wheelbase_m + hump_length_m) / abs(v) + MIN_DECAY_S
        if rec.time_s[-1] < need:
            raise InputError(
                f"{rec.source}: ends at t = {rec.time_s[-1]:g} s; at {v:g} m/s it must run "
                f"to at least {need:g} s to hold the hump and {MIN_DECAY_S:g} s of settling "
                "after it."
            )
        if rec.time_s[0] > 0:
            raise InputError(
                f"{rec.source}: starts at t = {rec.time_s[0]:g} s; a hump test must start "
                "by t = 0, when the leading wheel reaches the hump."
            )
        _check_single_pass(rec, v, names, wheelbase_m, hump_length_m)
        speeds.append(v)
    n_fft = scipy.fft.next_fast_len(max(r.time_s.size for r in recordings), real=True)
    Y = np.stack([scipy.fft.rfft(rec.matrix(names), n=n_fft, axis=-1) for rec in recordings])
    R = np.stack(
        [
            scipy.fft.rfft(
                hump_contacts(rec.time_s, v, wheelbase_m, hump_height_m, hump_length_m),
                n=n_fft,
                axis=-1,
            )
            for rec, v in zip(recordings, speeds, strict=True)
        ]
    )
    return HumpData(
        freq_hz=scipy.fft.rfftfreq(n_fft, 1.0 / fs),
        Y=Y,
        R=R,
        speeds_m_s=np.array(speeds),
        sensors=names,
        n_fft=n_fft,
        fs_hz=fs,
        wheelbase_m=float(wheelbase_m),
    )


def _recording_list(recordings) -> list[Recording]:
    """``recordings`` as a list of Recording, or an InputError naming the parameter."""
    if isinstance(recordings, Recording):
        raise InputError(
            "recordings is one Recording; a list of hump tests at two or more distinct speeds "
            "is required, such as [hump_20, hump_11].",
            parameter="recordings",
        )
    if isinstance(recordings, (str, bytes, dict)) or not hasattr(recordings, "__iter__"):
        raise InputError(
            f"recordings is a {type(recordings).__name__}; a list of Recording (hump tests at "
            "two or more distinct speeds) is required.",
            parameter="recordings",
        )
    recordings = list(recordings)
    if not recordings:
        raise InputError(
            "recordings is empty; hump tests at two or more distinct speeds are required.",
            parameter="recordings",
        )
    for i, rec in enumerate(recordings):
        if not isinstance(rec, Recording):
            raise InputError(
                f"recordings[{i}] is a {type(rec).__name__}; a Recording (from "
                "roadfrf.read_recording) is required.",
                parameter="recordings",
            )
    return recordings


def _sensor_names(sensors) -> tuple[str, ...]:
    """``sensors`` as a tuple of names; a single string is refused, not read letter by letter."""
    if isinstance(sensors, str):
        raise InputError(
            f"sensors = {sensors!r} is one string; a list of names such as [{sensors!r}] is "
            "required.",
            parameter="sensors",
        )
    try:
        names = tuple(sensors)
    except TypeError:
        raise InputError(
            f"sensors is a {type(sensors).__name__}; a list of channel names is required.",
            parameter="sensors",
        ) from None
    bad = next((n for n in names if not isinstance(n, str)), None)
    if bad is not None:
        raise InputError(
            f"sensors holds {bad!r}; channel names (strings) are required.", parameter="sensors"
        )
    return names


def _check_single_pass(
    rec: Recording, v: float, names, wheelbase_m: float, hump_length_m: float
) -> None:
    """An error unless the record is one crossing of the hump with the car settling after it.

    The accelerations' RMS after both wheels have left the hump and
    ``MIN_DECAY_S`` has passed must stay below :data:`MAX_SETTLED_RATIO` of
    their RMS during the crossing (and 1 s after it), in the median over the
    channels; a long drive given as a hump test keeps moving.
    """
    t = rec.time_s
    crossed = (wheelbase_m + hump_length_m) / abs(v)
    during = (t >= 0) & (t <= crossed + 1.0)
    after = t > crossed + MIN_DECAY_S
    if after.sum() < 10 or during.sum() < 2:
        return
    ratios = []
    for c in names:
        a = rec.channels[c] - np.median(rec.channels[c])
        with np.errstate(all="ignore"):
            ratios.append(np.sqrt(np.mean(a[after] ** 2) / np.mean(a[during] ** 2)))
    ratio = float(np.median(ratios))
    if not ratio <= MAX_SETTLED_RATIO:
        settled_s = t[-1] - crossed - MIN_DECAY_S
        raise InputError(
            f"{rec.source}: not one pass over the hump, since {settled_s:.3g} s "
            f"after both wheels crossed it at {v:g} m/s and settled (from t = "
            f"{crossed + MIN_DECAY_S:.3g} s) the accelerations keep {ratio:.0%} of their level "
            f"during the crossing; a hump test that settles to under {MAX_SETTLED_RATIO:.0%} "
            "is required (a drive over a road is not one)."
        )


def _need_two_speeds(data: HumpData, method: str) -> None:
    """An error unless the tests hold two or more distinct speeds (R R^H is rank one otherwise)."""
    if np.unique(data.speeds_m_s).size < 2:
        raise InputError(
            f"Method {method!r} needs hump tests at two or more distinct speeds; "
            f"got {', '.join(f'{v:g}' for v in np.unique(data.speeds_m_s))} m/s.",
            parameter="recordings",
        )


def direct_frf(Y: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Least-squares FRF per frequency (Eq. 19-20): ``H = Y R^H (R R^H)^-1``.

    At each frequency the ``k`` tests stack into ``Y`` (q x k) and ``R``
    (2 x k), and ``H`` (q x 2) minimises ``||Y - H R||`` (Frobenius norm).

    Parameters
    ----------
    Y : ndarray, shape (k, q, nf), complex
        Spectra of the accelerations (m/s^2 summed over samples), test by
        test, as :attr:`HumpData.Y`.
    R : ndarray, shape (k, 2, nf), complex
        Spectra of the road under the rear and front contact (m summed over
        samples) in the same tests, as :attr:`HumpData.R`.

    Returns
    -------
    ndarray, shape (q, 2, nf), complex
        The FRF from road displacement at each contact to each sensor's
        acceleration (s^-2). Computed as the minimum-norm least-squares
        solution (``pinv``), which equals Eq. 20 where ``R R^H`` is
        invertible (two or more distinct speeds).
    """
    Yf = np.moveaxis(Y, -1, 0)  # (nf, k, q): rows are tests
    Rf = np.moveaxis(R, -1, 0)  # (nf, k, 2)
    Ht = np.linalg.pinv(Rf) @ Yf  # (nf, 2, q) solves Rf @ Ht = Yf
    return np.moveaxis(Ht.transpose(0, 2, 1), 0, -1)


def _fit_coherence(data: HumpData, H: np.ndarray) -> np.ndarray:
    """Per-frequency fit quality ``1 - sum|Y - H R|^2 / sum|Y|^2`` over sensors and tests."""
    pred = np.einsum("qcf,kcf->kqf", H, data.R)
    num = np.sum(np.abs(data.Y - pred) ** 2, axis=(0, 1))
    den = np.sum(np.abs(data.Y) ** 2, axis=(0, 1))
    return 1.0 - num / np.where(den > 0, den, 1.0)


def _noise_std(data: HumpData, H: np.ndarray, band: np.ndarray) -> np.ndarray:
    """Per-sensor noise standard deviation (m/s^2) from the fit residuals in ``band``.

    For white noise of variance ``s^2`` an unnormalised rfft bin has
    ``E |N|^2 = n_fft s^2``.
    """
    resid = data.Y[..., band] - np.einsum("qcf,kcf->kqf", H[..., band], data.R[..., band])
    return np.sqrt(np.mean(np.abs(resid) ** 2, axis=(0, 2)) / data.n_fft)


def shape_update(
    freq_hz: np.ndarray,
    h: np.ndarray,
    *,
    band_hz: tuple[float, float] = SHAPE_BAND_HZ,
    n_segments: int = SHAPE_SEGMENTS,
    n_passes: int = SHAPE_PASSES,
) -> HermiteResponse:
    """The paper's shape-function update of FRF curves (Eq. 21-27).

    Each curve is ``h(w) ~ N(w) alpha``, ``N`` the cubic Hermite basis
    (value and slope at each node). For each entry and for its real and
    imaginary part separately: ``alpha^1 = 0``, ``beta^1 = max |h|``; each
    pass sets the 0/1 weights ``q(w) = [|h(w) - N(w) alpha^b| <= beta^b]``
    (Eq. 27), solves ``alpha^{b+1} = (N^T Q N)^-1 N^T Q h`` (Eq. 26) and
    halves ``beta``. All curves are solved together: one weighted
    normal-equation system per curve, batched. Bins at 0 Hz and outside
    ``band_hz`` are left out.

    Parameters
    ----------
    freq_hz : ndarray, shape (nf,)
        Frequencies of the curves' bins (Hz).
    h : ndarray, shape (q, 2, nf), complex
        Directly estimated FRF (s^-2), as :func:`direct_frf` gives it.
    band_hz : tuple of float, default :data:`SHAPE_BAND_HZ`
        Lowest and highest frequency the elements cover (Hz).
    n_segments : int, default :data:`SHAPE_SEGMENTS`
        Number of Hermite elements, evenly spaced over ``band_hz`` (the
        paper: 80).
    n_passes : int, default :data:`SHAPE_PASSES`
        Passes of the halving threshold (the paper: 4).

    Returns
    -------
    HermiteResponse
        The smoothed FRF (s^-2), nodes evenly spaced over ``band_hz``,
        zero outside it.
    """
    nodes = np.linspace(band_hz[0], band_hz[1], n_segments + 1)
    # Zero frequency is left out: an acceleration FRF vanishes there and the
    # direct estimate (noise over the hump's area) is meaningless.
    inside = (freq_hz >= band_hz[0]) & (freq_hz <= band_hz[1]) & (freq_hz > 0)
    N = hermite_basis(freq_hz[inside], nodes)  # (nf_in, 2 n_nodes)
    curves = np.concatenate([h[..., inside].real, h[..., inside].imag]).reshape(-1, inside.sum())
    alpha = np.zeros((curves.shape[0], N.shape[1]))
    beta = np.max(np.abs(curves), axis=1)
    ridge = 1e-12 * np.trace(N.T @ N) / N.shape[1]  # keeps empty elements solvable
    for _ in range(n_passes):
        resid = np.abs(curves - alpha @ N.T)
        q = (resid <= beta[:, None]).astype(float)  # Eq. 27
        NtQN = np.einsum("fj,cf,fl->cjl", N, q, N) + ridge * np.eye(N.shape[1])
        NtQh = np.einsum("fj,cf->cj", N, q * curves)
        alpha = np.linalg.solve(NtQN, NtQh[..., None])[..., 0]  # Eq. 26
        beta = beta / 2
    half = alpha.shape[0] // 2
    coef = (alpha[:half] + 1j * alpha[half:]).reshape(h.shape[:-1] + (N.shape[1],))
    return HermiteResponse(nodes, coef)


# --------------------------------------------------------------------------
# Modal fit


#: Smallest damping ratio a fitted mode may have: car modes are well damped
#: (0.2 to 0.7), and a lightly damped pole would only fit a noise peak.
MIN_DAMPING = 0.05


def _poles(theta: np.ndarray, n: int) -> np.ndarray:
    """Poles from ``theta[:2n] = [log omega_n (n), logit zeta' (n)]`` (upper half plane).

    ``zeta = MIN_DAMPING + (1 - 2 MIN_DAMPING) sigmoid(zeta')`` keeps every
    mode between lightly and critically damped without bounds in the search.
    """
    wn = np.exp(np.clip(theta[:n], -30.0, 30.0))
    zeta = MIN_DAMPING + (1 - 2 * MIN_DAMPING) / (
        1.0 + np.exp(-np.clip(theta[n : 2 * n], -30.0, 30.0))
    )
    return wn * (-zeta + 1j * np.sqrt(1.0 - zeta**2))


def _theta(freq_hz, zeta) -> np.ndarray:
    z = (np.asarray(zeta, dtype=float) - MIN_DAMPING) / (1 - 2 * MIN_DAMPING)
    return np.concatenate(
        [np.log(2 * np.pi * np.asarray(freq_hz, dtype=float)), np.log(z / (1 - z))]
    )


def _participation(theta: np.ndarray, n: int) -> np.ndarray:
    """Contact participation of each mode, ``l_k = [cos a_k, sin a_k exp(j phi_k)]``, (n, 2)."""
    alpha, phase = theta[2 * n : 3 * n], theta[3 * n : 4 * n]
    return np.stack([np.cos(alpha), np.sin(alpha) * np.exp(1j * phase)], axis=1)


class _ModalProblem:
    """Variable-projection pieces of the modal output-error fit.

    The model spectrum of sensor ``c`` in test ``t`` is
    ``Y_c = sum_k (a_ck phi_k + b_ck psi_k)`` with, for mode ``k`` and its
    contact combination ``u_k = l_k . R_t`` (``ubar_k`` with ``conj l_k``),
    ``phi_k = s^2 (u_k / (s - p_k) + ubar_k / (s - conj p_k))`` and
    ``psi_k = j s^2 (u_k / (s - p_k) - ubar_k / (s - conj p_k))``: the
    residue of mode ``k`` is the rank-one ``R_k = (a_k + j b_k) l_k^T``, as
    for every linear car (sensor mode shape times contact participation).
    ``rank_one=False`` frees every contact instead (``l_k`` = unit vectors,
    ``2 n`` columns per contact), which needs no participation parameters
    and serves as the starting point.

    The static constraint ``sum_i Hur_{c,i}(0) = 1`` is ``g^T x_c = 1`` with
    ``g = [-2 Re(w_k), 2 Im(w_k)]``, ``w_k = (l_k1 + l_k2) / p_k``, eliminated
    through the null space of ``g^T``.
    """

    def __init__(
        self,
        data: HumpData,
        band: np.ndarray,
        weights: np.ndarray,
        n_modes: int,
        rank_one: bool,
        proper: bool = False,
    ):
        self.s = 2j * np.pi * data.freq_hz[band]
        self.R = data.R[..., band]  # (k, 2, nf)
        self.Y = data.Y[..., band]  # (k, q, nf)
        self.n_modes = n_modes
        self.rank_one = rank_one
        self.proper = proper
        self.sqrt_w = np.sqrt(weights)  # (q,)
        y = np.concatenate([self.Y.real, self.Y.imag], axis=-1)  # (k, q, 2nf)
        self.y = np.moveaxis(y, 1, 0).reshape(self.Y.shape[1], -1).T  # (rows, q)

    def _combinations(self, theta: np.ndarray):
        """Participation vectors, shape (n_groups, 2), and the mode of each group."""
        n = self.n_modes
        if self.rank_one:
            return _participation(theta, n), np.arange(n)
        eye = np.eye(self.R.shape[1])
        l = np.repeat(eye, n, axis=0)  # contact-major: (contact i, mode k)
        return l.astype(complex), np.tile(np.arange(n), self.R.shape[1])

    def design(self, theta: np.ndarray) -> np.ndarray:
        p = _poles(theta, self.n_modes)
        l, mode = self._combinations(theta)
        s = self.s
        g1 = 1.0 / (s[None, :] - p[mode, None])  # (groups, nf)
        g2 = 1.0 / (s[None, :] - np.conj(p)[mode, None])
        u = np.einsum("gi,tif->tgf", l, self.R)  # (k, groups, nf)
        ubar = np.einsum("gi,tif->tgf", np.conj(l), self.R)
        phi = s**2 * (g1 * u + g2 * ubar)
        psi = 1j * s**2 * (g1 * u - g2 * ubar)
        cols = np.concatenate([phi, psi], axis=1)  # (k, 2 groups, nf): a-columns then b-columns
        A = np.concatenate([cols.real, cols.imag], axis=-1)  # (k, n_x, 2nf)
        return np.moveaxis(A, 1, -1).reshape(-1, cols.shape[1])  # (rows, n_x)

    def constraint(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Linear constraints ``G x_c = e`` shared by every sensor.

        Row 0, the static limit: ``sum_i Hur_i(0) = 1``. With ``proper``, one
        row per contact more: no ``1/s`` term in ``Hur`` at high frequency,
        ``sum_k 2 Re(R_{k,i}) = 0``, which holds whenever the tyres have no
        damping (the road then acts on the car through springs only).
        """
        p = _poles(theta, self.n_modes)
        l, mode = self._combinations(theta)
        w = l.sum(axis=1) / p[mode]
        rows = [np.concatenate([-2 * w.real, 2 * w.imag])]
        if self.proper:
            for i in range(l.shape[1]):
                rows.append(np.concatenate([2 * l[:, i].real, -2 * l[:, i].imag]))
        G = np.array(rows)
        e = np.zeros(G.shape[0])
        e[0] = 1.0
        return G, e

    def solve(self, theta: np.ndarray):
        """Best coefficients for ``theta``; returns (x (n_x, q), weighted residual)."""
        A = self.design(theta)
        G, e = self.constraint(theta)
        x0 = np.linalg.lstsq(G, e, rcond=None)[0]
        Nsp = scipy.linalg.null_space(G)
        AN = A @ Nsp
        # Normal equations on equilibrated columns: a few unknowns against
        # thousands of rows, so this is the cheap and (after scaling) safe form.
        scale = np.sqrt(np.sum(AN**2, axis=0))
        scale[scale == 0] = 1.0
        ANs = AN / scale
        rhs = self.y - (A @ x0)[:, None]
        try:
            z = scipy.linalg.solve(ANs.T @ ANs, ANs.T @ rhs, assume_a="pos") / scale[:, None]
        except (np.linalg.LinAlgError, ValueError):  # coincident poles: rank-deficient basis
            z = np.linalg.lstsq(ANs, rhs, rcond=None)[0] / scale[:, None]
        x = x0[:, None] + Nsp @ z
        resid = (self.y - A @ x) * self.sqrt_w
        return x, resid

    def residual(self, theta: np.ndarray) -> np.ndarray:
        return self.solve(theta)[1].ravel()

    def model(self, theta: np.ndarray) -> ModalResponse:
        """The fitted :class:`ModalResponse` for ``theta``."""
        x, _ = self.solve(theta)
        l, mode = self._combinations(theta)
        n_groups = l.shape[0]
        c = (x[:n_groups] + 1j * x[n_groups:]).T  # (q, groups)
        residues = np.zeros((x.shape[1], self.R.shape[1], self.n_modes), dtype=complex)
        for gi in range(n_groups):  # a handful of groups, not frequency bins
            residues[:, :, mode[gi]] += c[:, gi, None] * l[gi][None, :]
        return ModalResponse(_poles(theta, self.n_modes), residues)


def _rank_one_start(theta_full: np.ndarray, model: ModalResponse) -> np.ndarray:
    """Participation angles from the leading singular vector of each free residue."""
    alphas, phases = [], []
    for k in range(model.poles_rad_s.size):
        _, _, vh = np.linalg.svd(model.residues[..., k])
        v = np.conj(vh[0])  # R_k ~ sigma u v^H -> row vector conj(v)
        v = v * np.exp(-1j * np.angle(v[0]))
        alphas.append(np.arctan2(abs(v[1]), abs(v[0])))
        phases.append(np.angle(v[1]))
    return np.concatenate([theta_full, alphas, phases])


#: Cost increase per constraint (in units of half the noise variance) below
#: which the spring-only-tyre limit is kept: a constraint that holds costs
#: about 0.5 on average, one that does not costs far more.
PROPER_TOLERANCE = 5.0

#: Starting points of the pole search (Hz, damping ratio): body bounce and
#: pitch below 3 Hz, wheel hop between 5 and 20 Hz, as in passenger cars.
MODAL_STARTS = tuple(
    (body + wheel, (0.3, 0.3, 0.3, 0.3))
    for body in ((0.8, 1.1), (1.2, 1.7), (1.6, 2.4))
    for wheel in ((6.0, 8.0), (9.0, 12.0), (13.0, 17.0))
)


@dataclass(frozen=True, eq=False)
class ModalFit:
    """Result of :func:`fit_modal`.

    Attributes
    ----------
    model : ModalResponse
        The fitted FRF from road displacement to acceleration (s^-2), poles
        sorted by ``|p_k|`` (rad/s).
    noise_std_m_s2 : ndarray, shape (q,)
        Standard deviation of each sensor's noise (m/s^2), in the order of
        :attr:`HumpData.sensors`, from the residuals the fit leaves in band.
    in_band : ndarray of bool, shape (nf,)
        The bins of :attr:`HumpData.freq_hz` that were fitted.
    cost : float
        Half the weighted residual sum of squares at the optimum,
        ``1/2 sum |Y - H R|^2 / (n_fft sigma_c^2)`` (dimensionless: a bin of
        white noise contributes 1 on average).
    spring_only_tyres : bool
        Whether the spring-only tyre limit (no ``1/s`` term in ``Hur`` at
        high frequency) was kept.
    poles_hz : tuple of float
        Natural frequency of each mode ``|p_k| / 2 pi`` (Hz), ascending.
    damping_ratio : tuple of float
        Damping ratio of each mode ``-Re(p_k) / |p_k|``, in the same order.
    """

    model: ModalResponse
    noise_std_m_s2: np.ndarray
    in_band: np.ndarray
    cost: float
    spring_only_tyres: bool
    poles_hz: tuple[float, ...]
    damping_ratio: tuple[float, ...]


def fit_modal(
    data: HumpData,
    *,
    band_hz: tuple[float, float] = MODAL_BAND_HZ,
    n_modes: int = 4,
    starts: Sequence[tuple[Sequence[float], Sequence[float]]] | None = None,
    rounds: int = 2,
) -> ModalFit:
    """Common-pole modal fit of the hump data, output error (module docstring).

    The model of the acceleration FRF of sensor ``c`` to contact ``i`` is

    .. math::

        H_{ci}(s) = s^2 \\sum_{k=1}^{n} \\frac{R_{k,ci}}{s - p_k}
        + \\frac{\\bar R_{k,ci}}{s - \\bar p_k}, \\qquad s = 2 \\pi j f,

    subject to ``sum_i H_ci(s) / s^2 -> 1`` as ``s -> 0`` (the static
    limit), and the fit minimises the noise-weighted output error over the
    bins of ``band_hz``,

    .. math::

        \\frac12 \\sum_{t,c,f} \\frac{|Y_{tc}(f) - \\sum_i H_{ci}(f) R_{ti}(f)|^2}
        {n_{fft} \\sigma_c^2}.

    Three stages: free residues from every start (the residues solved
    linearly for each trial of the ``2 n`` pole parameters, variable
    projection); then ``rounds`` refits with rank-one residues
    ``R_k = c_k l_k^T`` and the channel weights ``1 / (n_fft sigma_c^2)``
    from the previous fit's residuals; then the spring-only tyre limit
    ``sum_k 2 Re(R_k,ci) = 0``, kept unless it raises the cost by more than
    ``PROPER_TOLERANCE`` per constraint.

    Parameters
    ----------
    data : HumpData
        The hump tests on one frequency grid.
    band_hz : tuple of float, default :data:`MODAL_BAND_HZ`
        The bins fitted: ``low < f <= high`` (Hz).
    n_modes : int, default 4
        Number of complex pole pairs ``n`` (a half car has 4).
    starts : sequence of (freqs_hz, damping_ratios), optional
        Starting poles of the search, each pair holding ``n_modes``
        natural frequencies (Hz) and ``n_modes`` damping ratios. By default
        :data:`MODAL_STARTS` (for 4 modes) or poles spread from 0.8 to 15 Hz.
    rounds : int, default 2
        Refits with rank-one residues and updated channel weights.

    Returns
    -------
    ModalFit
        The fitted model, the noise it leaves, the fitted bins, the cost and
        the modes.

    Raises
    ------
    InputError
        When ``n_modes`` or ``rounds`` is not a whole number >= 1, or
        ``band_hz`` holds fewer than ``4 n_modes`` bins (records too short
        for the fit).
    """
    for name, value in (("n_modes", n_modes), ("rounds", rounds)):
        if not (isinstance(value, (int, np.integer)) and value >= 1):
            raise InputError(
                f"{name} = {value!r} is not usable; a whole number >= 1 is required.",
                parameter=name,
            )
    band = (data.freq_hz > band_hz[0]) & (data.freq_hz <= band_hz[1])
    if band.sum() < 4 * n_modes:
        raise InputError(
            "The hump records are too short for the modal fit; record at least 5 s each."
        )
    if starts is None:
        starts = [s for s in MODAL_STARTS if len(s[0]) == n_modes] or [
            (tuple(np.geomspace(0.8, 15.0, n_modes)), (0.3,) * n_modes)
        ]
    # Stage 1, free residues: round 0 weights are each channel's own spectral
    # power, so no channel dominates by its scale; a short search from every
    # start, the two best refined.
    weights = 1.0 / np.mean(np.abs(data.Y[..., band]) ** 2, axis=(0, 2))
    free = _ModalProblem(data, band, weights, n_modes, rank_one=False)
    trials = [
        scipy.optimize.least_squares(
            free.residual, _theta(f, z), method="lm", max_nfev=40 * n_modes
        )
        for f, z in starts
    ]
    refined = [
        scipy.optimize.least_squares(free.residual, t.x, method="lm", xtol=1e-8, ftol=1e-10)
        for t in sorted(trials, key=lambda t: t.cost)[:2]
    ]
    best = min(refined, key=lambda t: t.cost)
    theta = _rank_one_start(best.x, free.model(best.x))
    # Stage 2, rank-one residues, weighted by the noise the previous fit leaves.
    model = free.model(best.x)
    for _ in range(rounds):
        noise = _noise_std(data, model.response(data.freq_hz), band)
        # Weights 1 / (n_fft sigma^2): a bin of white noise then has unit variance.
        problem = _ModalProblem(data, band, 1.0 / (data.n_fft * noise**2), n_modes, rank_one=True)
        best = scipy.optimize.least_squares(
            problem.residual, theta, method="lm", xtol=1e-8, ftol=1e-10
        )
        theta = best.x
        model = problem.model(theta)
    # Stage 3, the high-frequency limit of spring-only tyres, kept unless the
    # data reject it: the cost rises by about half a chi-square with one
    # degree of freedom per constraint when it holds (units of noise variance).
    proper = _ModalProblem(
        data, band, 1.0 / (data.n_fft * noise**2), n_modes, rank_one=True, proper=True
    )
    constrained = scipy.optimize.least_squares(
        proper.residual, theta, method="lm", xtol=1e-8, ftol=1e-10
    )
    n_constraints = 2 * data.Y.shape[1]
    accepted = constrained.cost - best.cost < PROPER_TOLERANCE * n_constraints
    if accepted:
        best, theta, model = constrained, constrained.x, proper.model(constrained.x)
    noise = _noise_std(data, model.response(data.freq_hz), band)
    order = np.argsort(np.abs(model.poles_rad_s))
    model = ModalResponse(model.poles_rad_s[order], model.residues[..., order])
    p = model.poles_rad_s
    return ModalFit(
        model=model,
        noise_std_m_s2=noise,
        in_band=band,
        cost=float(best.cost),
        spring_only_tyres=bool(accepted),
        poles_hz=tuple(float(v) for v in np.abs(p) / (2 * np.pi)),
        damping_ratio=tuple(float(v) for v in -p.real / np.abs(p)),
    )


#: Cost margin per parameter the half car may lose against the modal model
#: and still be preferred (units of half the noise variance, as the cost).
HALFCAR_TOLERANCE = 5.0


def _prefer_halfcar(data: HumpData, fit: ModalFit):
    """The grey-box half car when the sensors allow it and the data do not reject it.

    Both models are compared on the same noise-weighted cost; the half car
    (12 parameters) is kept unless the modal model (poles, participations and
    per-sensor residues) fits better by more than ``HALFCAR_TOLERANCE`` per
    extra parameter. Returns the model kept, its method name and what to
    record of the comparison.
    """
    from .halfcar_fit import HALF_CAR_SENSORS, fit_halfcar

    modal, band, sigma = fit.model, fit.in_band, fit.noise_std_m_s2
    if not set(data.sensors) <= set(HALF_CAR_SENSORS):
        return modal, "modal", {"used": False, "reason": "sensors unknown to the half-car model"}
    weights = 1.0 / (data.n_fft * sigma**2)
    pred = np.einsum("qcf,tcf->tqf", modal.response(data.freq_hz[band]), data.R[..., band])
    modal_cost = 0.5 * float(np.sum(np.abs(data.Y[..., band] - pred) ** 2 * weights[None, :, None]))
    model, info = fit_halfcar(data, band, sigma, fit.poles_hz, fit.damping_ratio)
    n_modal = 4 * modal.poles_rad_s.size + data.Y.shape[1] * (2 * modal.poles_rad_s.size - 1)
    margin = HALFCAR_TOLERANCE * max(n_modal - 12, 1)
    used = info["cost"] - modal_cost < margin
    info.update({"used": bool(used), "modal_cost": modal_cost, "margin": margin})
    return (model, "halfcar", info) if used else (modal, "modal", info)


def calibrate(
    recordings: list[Recording],
    *,
    wheelbase_m: float,
    hump_height_m: float,
    hump_length_m: float,
    method: Method = "halfcar",
    sensors: Sequence[str] | None = None,
) -> FRF:
    """Identify the car's FRF from hump tests.

    The FRF ``H`` (q x 2 at each frequency) maps road displacement under the
    rear and front contact to the sensors' accelerations, ``Y = H R``
    (method.md section 3); it is found from the tests' spectra by the
    chosen method (module docstring): the direct least squares of Eq. 20,
    its shape-function update (Eq. 21-27), a common-pole modal fit, or the
    half car's own parameters.

    Parameters
    ----------
    recordings : list of Recording
        Hump tests: a constant ``speed`` column each (m/s, signed), at two
        or more distinct speeds, t = 0 (s) when the leading wheel reaches
        the hump, the same sensors (m/s^2) and sampling rate (Hz) in all.
    wheelbase_m : float
        Distance between the rear and front contacts (m), > 0.
    hump_height_m : float
        Height of the hump (m), > 0.
    hump_length_m : float
        Length of the hump along the road (m), > 0.
    method : {"halfcar", "modal", "shape", "direct"}
        See the module docstring. ``"halfcar"`` (default) fits the modal
        model, then the half car's own parameters, and keeps the half car
        unless the data reject it (or the sensors are not the half car's);
        the returned FRF's ``method`` says which was kept.
    sensors : sequence of str, optional
        Channels to use, in this order; all (the same in every file) by
        default.

    Returns
    -------
    FRF
        The identified FRF (s^-2), trusted in its ``band_hz`` (Hz), with the
        per-sensor noise its fit leaves (m/s^2) and, in ``info``, the
        tests' speeds (m/s), the FFT length and rate (Hz), the hump's size
        (m) and, for the modal and half-car fits, their cost and modes.

    Raises
    ------
    InputError
        When ``method`` is not one of :data:`METHODS`, a geometry value is
        not > 0, the tests are not at two or more distinct speeds, or a
        recording is unusable (see :func:`hump_data`); ``parameter`` names
        the argument at fault where one is.
    """
    if not isinstance(method, str) or method not in METHODS:
        raise InputError(
            f"Unknown method {method!r}; allowed: {', '.join(METHODS)}.", parameter="method"
        )
    data = hump_data(
        recordings,
        wheelbase_m=wheelbase_m,
        hump_height_m=hump_height_m,
        hump_length_m=hump_length_m,
        sensors=sensors,
    )
    _need_two_speeds(data, method)
    common = {
        "speeds_m_s": [float(v) for v in data.speeds_m_s],
        "n_fft": int(data.n_fft),
        "fs_hz": float(data.fs_hz),
        "hump_height_m": float(hump_height_m),
        "hump_length_m": float(hump_length_m),
    }
    f = data.freq_hz
    if method in ("modal", "halfcar"):
        fit = fit_modal(data)
        model, band = fit.model, MODAL_BAND_HZ
        noise = dict(zip(data.sensors, map(float, fit.noise_std_m_s2), strict=True))
        common.update(
            cost=fit.cost,
            spring_only_tyres=fit.spring_only_tyres,
            poles_hz=list(fit.poles_hz),
            damping_ratio=list(fit.damping_ratio),
        )
        if method == "halfcar":
            model, method, common["halfcar"] = _prefer_halfcar(data, fit)
        H = model.response(f)
    else:
        H_direct = direct_frf(data.Y, data.R)
        H_direct[..., f == 0] = 0.0  # an acceleration FRF is zero at 0 Hz; Eq. 20 cannot tell
        if method == "direct":
            keep = f <= data.fs_hz / 2
            model = TabulatedResponse(f[keep], H_direct[..., keep])
            band = (0.0, float(f[-1]))
        else:
            model = shape_update(f, H_direct)
            band = SHAPE_BAND_HZ
        H = model.response(f)
        inband = (f > 0) & (f <= band[1])
        noise = dict(zip(data.sensors, map(float, _noise_std(data, H, inband)), strict=True))
    return FRF(
        sensors=data.sensors,
        wheelbase_m=float(wheelbase_m),
        method=method,
        band_hz=band,
        model=model,
        quality_freq_hz=f,
        quality=_fit_coherence(data, H),
        noise_std_m_s2=noise,
        info=common,
    )
