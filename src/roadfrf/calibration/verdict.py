"""Does an identified FRF explain its data? The residual against what the noise allows.

An FRF fitted to hump passes (or to a profiled road) predicts each pass's
accelerations, ``Y_hat = H R``. What it leaves, ``E = Y - H R``, is sensor
noise (and, in a drive, the response to the road around the hump) when the
model, the hump, the wheelbase and the speeds are right; anything else
shows as a residual well above that noise. The verdict compares, in the
fitted band,

.. math::

    \\rho = \\frac{\\sum |Y - H R|^2}{\\sum E|N|^2},

the residual power with the noise power expected in the same bins
(``E |N_m|^2 = n sigma^2`` for white noise of variance ``sigma^2`` over
``n`` samples; ``n fs S(f) / 2`` for a one-sided PSD ``S``), for all passes
together and pass by pass. ``rho`` is about 1 for a right model (a little
less: the fit absorbs a few degrees of freedom); the FRF is refused above
:data:`MAX_RESIDUAL_RATIO`. The fit's coherence ``1 - sum|E|^2 / sum|Y|^2``
is reported beside the best the noise allows, ``1 - sum E|N|^2 / sum|Y|^2``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError
from ..model.frf_info import CalibrationInfo

__all__ = [
    "MAX_BODY_LOG_STD",
    "MAX_BODY_PLACE_STD",
    "MAX_RESIDUAL_RATIO",
    "Verdict",
    "UnexplainedData",
    "RefusedFRF",
    "RefusedFRFWarning",
    "judge_body_modes",
    "judge_fit",
    "refused",
    "refusal_of",
    "check_refused",
]

#: Largest residual-to-noise power ratio of an FRF that explains its data:
#: a right model leaves about 1 (measured 0.9 to 1.3 on simulated passes
#: with 5 % noise), a wrong hump or wheelbase leaves 5 to 1000.
MAX_RESIDUAL_RATIO = 2.0
#: Largest standard deviation of the logarithm of a body parameter (pitch
#: inertia, springs, dampers) a calibration from the body channel alone may
#: leave: the body-only estimate rests on the track response near the body's
#: modes and its zero at ``f = v / (2 L)``, where 30 % on one spring cost 3.7
#: times the Wiener bound's error and 8 % cost 1.5 times (the paper's car, 10
#: m/s). The paper's hump tests on a level road leave 0.01 to 0.025.
MAX_BODY_LOG_STD = 0.05
#: The same for the centre of mass's place ``e1 / L``, as a fraction of the
#: wheelbase: 1 % of it off cost 1.6 times the bound; the hump tests leave 0.004.
MAX_BODY_PLACE_STD = 0.01
#: The body's fitted parameters (:class:`~roadfrf.model.vehicle.HalfCar` field
#: names), in words.
_BODY_PARAMETERS = {
    "pitch_inertia_kg_m2": "the pitch inertia",
    "rear_spring_n_m": "the rear spring",
    "front_spring_n_m": "the front spring",
    "rear_damper_n_s_m": "the rear damper",
    "front_damper_n_s_m": "the front damper",
}


@dataclass(frozen=True)
class Verdict:
    """The verdict on one FRF (module docstring).

    Attributes
    ----------
    accepted : bool
        Whether the residual is within :data:`MAX_RESIDUAL_RATIO` of the noise.
    residual_ratio : float
        ``rho`` over every pass.
    pass_ratios : tuple of float
        ``rho`` pass by pass.
    coherence : float
        The fit's multiple coherence over the band, ``1 - sum|E|^2 / sum|Y|^2``.
    best_coherence : float
        The coherence the noise allows, ``1 - sum E|N|^2 / sum|Y|^2``.
    band_hz : tuple of float
        The band judged (Hz).
    reason : str
        One sentence: why the FRF is accepted or refused.
    """

    accepted: bool
    residual_ratio: float
    pass_ratios: tuple[float, ...]
    coherence: float
    best_coherence: float
    band_hz: tuple[float, float]
    reason: str

    @classmethod
    def from_info(cls, info: dict) -> Verdict:
        """The verdict :meth:`as_info` wrote.

        Parameters
        ----------
        info : dict
            As :meth:`as_info` returns it.

        Returns
        -------
        Verdict
            The same verdict.
        """
        return cls(
            accepted=bool(info["accepted"]),
            residual_ratio=float(info["residual_ratio"]),
            pass_ratios=tuple(float(r) for r in info["pass_ratios"]),
            coherence=float(info["coherence"]),
            best_coherence=float(info["best_coherence"]),
            band_hz=tuple(float(b) for b in info["band_hz"]),
            reason=str(info["reason"]),
        )

    def as_info(self) -> dict:
        """The verdict as JSON-able values, for the FRF file.

        Returns
        -------
        dict
            Every attribute by name.
        """
        return {
            "accepted": bool(self.accepted),
            "residual_ratio": float(self.residual_ratio),
            "pass_ratios": [float(r) for r in self.pass_ratios],
            "coherence": float(self.coherence),
            "best_coherence": float(self.best_coherence),
            "band_hz": [float(b) for b in self.band_hz],
            "max_residual_ratio": MAX_RESIDUAL_RATIO,
            "reason": self.reason,
        }


class UnexplainedData(InputError):
    """The identified FRF does not explain its data; ``verdict`` says by how much.

    Parameters
    ----------
    message : str
        The sentence.
    verdict : Verdict
        The verdict that refused the FRF.
    """

    def __init__(self, message: str, verdict: Verdict):
        super().__init__(message)
        self.verdict = verdict


class RefusedFRF(InputError):
    """An FRF its calibration's verdict refused, offered for use without ``force``."""


class RefusedFRFWarning(UserWarning):
    """An FRF its calibration's verdict refused, used because ``force`` was given."""


def refusal_of(info: dict) -> str | None:
    """Why the verdict stored in an FRF's ``info`` refuses it, or ``None`` when it does not.

    A verdict refuses when it says so (``accepted`` false: written with
    ``force``), and when it says it accepts a residual above the largest it
    accepts, ``residual_ratio > max_residual_ratio`` (an edited file). An
    FRF with no verdict (a model's exact FRF) is not refused.

    Parameters
    ----------
    info : roadfrf.model.frf_info.CalibrationInfo or dict
        The FRF's ``info``; its ``verdict`` as :meth:`Verdict.as_info` wrote it.

    Returns
    -------
    str or None
        The verdict's reason (one phrase), or ``None``.
    """
    if isinstance(info, CalibrationInfo):
        verdict = info.verdict
    else:
        verdict = info.get("verdict") if isinstance(info, dict) else None
    if not isinstance(verdict, dict) or "accepted" not in verdict:
        return None
    reason = str(verdict.get("reason", "its calibration was refused"))
    if verdict["accepted"] is not True:
        return reason
    try:
        ratio = float(verdict.get("residual_ratio", 0.0))
        limit = float(verdict.get("max_residual_ratio", MAX_RESIDUAL_RATIO))
    except (TypeError, ValueError):
        return "its verdict holds figures that are not numbers"
    if not ratio <= limit:
        return (
            f"its verdict says accepted with a residual {ratio:.3g} times the noise, above "
            f"the {limit:g} accepted"
        )
    return None


def check_refused(frf, force: bool, name: str = "the FRF", flag: str = "force=True") -> None:
    """Refuse to use an FRF its verdict refused, unless ``force``; then warn in one line.

    Parameters
    ----------
    frf : FRF
        The FRF about to be used.
    force : bool
        Use it anyway, with a :class:`RefusedFRFWarning`.
    name : str
        The FRF's name in the sentence (its file).
    flag : str
        How the caller forces it, for the sentence.

    Raises
    ------
    RefusedFRF
        When its verdict refuses it (:func:`refusal_of`) and ``force`` is not set.
    """
    import warnings

    reason = refusal_of(getattr(frf, "info", None) or {})
    if reason is None:
        return
    if not force:
        raise RefusedFRF(
            f"{name}: its calibration was refused ({reason}), so its estimates would not be "
            f"trusted; calibrate again, or use it anyway with {flag}.",
            parameter="frf",
        )
    warnings.warn(
        f"{name}: used with {flag} although its calibration was refused ({reason})",
        RefusedFRFWarning,
        stacklevel=3,
    )


def judge_fit(
    Y: np.ndarray,
    R: np.ndarray,
    H: np.ndarray,
    noise_power: np.ndarray,
    in_band: np.ndarray,
    freq_hz: np.ndarray,
    names: list[str] | tuple[str, ...],
) -> Verdict:
    """The verdict on ``H`` given the passes' spectra and the noise they should leave.

    Parameters
    ----------
    Y : ndarray, shape (k, q, nf), complex
        Spectra of the accelerations (m/s^2 summed over samples).
    R : ndarray, shape (k, 2, nf), complex
        Spectra of the road under the two contacts (m summed over samples).
    H : ndarray, shape (q, 2, nf), complex
        The FRF (s^-2) on the same bins.
    noise_power : ndarray, broadcastable to (k, q, nf)
        Expected ``|N|^2`` of the noise in each bin ((m/s^2)^2).
    in_band : ndarray of bool, shape (nf,)
        The bins judged.
    freq_hz : ndarray, shape (nf,)
        Frequencies of the bins (Hz).
    names : sequence of str
        A name for each pass (a file, a time in a drive), for the reason.

    Returns
    -------
    Verdict
        Accepted when ``rho <= MAX_RESIDUAL_RATIO``.
    """
    Yb, Rb = Y[..., in_band], R[..., in_band]
    Nb = np.broadcast_to(noise_power, Y.shape)[..., in_band]
    E = np.abs(Yb - np.einsum("qcf,kcf->kqf", H[..., in_band], Rb)) ** 2
    signal = float(np.sum(np.abs(Yb) ** 2))
    per_pass = np.sum(E, axis=(1, 2)) / np.sum(Nb, axis=(1, 2))
    rho = float(np.sum(E) / np.sum(Nb))
    coherence = 1.0 - float(np.sum(E)) / signal
    best = 1.0 - float(np.sum(Nb)) / signal
    f = freq_hz[in_band]
    band = (float(f[0]), float(f[-1]))
    worst = int(np.argmax(per_pass))
    if rho <= MAX_RESIDUAL_RATIO:
        reason = (
            f"the FRF explains its data: the residual is {rho:.2f} times the noise in "
            f"{band[0]:.3g}-{band[1]:.3g} Hz (at most {MAX_RESIDUAL_RATIO:g} accepted), "
            f"coherence {coherence:.3f} of the {best:.3f} the noise allows"
        )
    else:
        which = (
            f" (the worst, {names[worst]}, {per_pass[worst]:.3g} times)" if len(names) > 1 else ""
        )
        reason = (
            f"the FRF does not explain its data: the residual is {rho:.3g} times the noise in "
            f"{band[0]:.3g}-{band[1]:.3g} Hz{which}, at most {MAX_RESIDUAL_RATIO:g} being "
            f"accepted (coherence {coherence:.3f} where the noise allows {best:.3f}), so the "
            "hump's shape or size, the wheelbase, the speeds or the timing are not those of "
            "the data"
        )
    return Verdict(
        accepted=rho <= MAX_RESIDUAL_RATIO,
        residual_ratio=rho,
        pass_ratios=tuple(float(r) for r in per_pass),
        coherence=coherence,
        best_coherence=best,
        band_hz=band,
        reason=reason,
    )


def refused(verdict: Verdict, reason: str) -> Verdict:
    """``verdict`` refused for ``reason`` (one phrase), its figures kept.

    Parameters
    ----------
    verdict : Verdict
        The verdict of the residual (:func:`judge_fit`).
    reason : str
        Why the FRF is refused anyway.

    Returns
    -------
    Verdict
        Not accepted, with ``reason``.
    """
    return replace(verdict, accepted=False, reason=reason)


def judge_body_modes(verdict: Verdict, covariance) -> Verdict:
    """Refuse a body-only half car whose passes do not determine the body's modes.

    From the body channel alone the passes must fix the body's parameters:
    the standard deviation of each fitted ``ln p`` (pitch inertia, springs,
    dampers) at most :data:`MAX_BODY_LOG_STD`, and that of the centre of
    mass's place ``u = e1 / L`` at most :data:`MAX_BODY_PLACE_STD`, where
    ``sigma_u = u (1 - u) sigma_logit`` (the logit's derivative). Passes
    over a rough road drown the body's bounce in the road's response: the
    residual is then as low for a car with its centre of mass on an axle as
    for the true one.

    Parameters
    ----------
    verdict : Verdict
        The residual's verdict (:func:`judge_fit`).
    covariance : roadfrf.calibration.uncertainty.ParameterCovariance
        The half car's parameters and their covariance.

    Returns
    -------
    Verdict
        ``verdict`` when the body's modes are determined (or it is already
        refused), else refused with a sentence naming what is not.
    """
    from .halfcar_fit import THETA_INDEX

    if not verdict.accepted:
        return verdict
    sd = np.sqrt(np.maximum(np.diag(covariance.covariance), 0.0))
    loose = [(w, sd[THETA_INDEX[k]]) for k, w in _BODY_PARAMETERS.items()]
    loose = [(w, s) for w, s in loose if s > MAX_BODY_LOG_STD]
    place = len(THETA_INDEX)  # the logit of e1 / L follows the logarithms
    u = 1.0 / (1.0 + np.exp(-covariance.theta[place]))
    place_sd = u * (1 - u) * sd[place]
    what = [f"{name} to +-{100 * min(s, 9.99):.0f} %" for name, s in loose]
    if place_sd > MAX_BODY_PLACE_STD:
        what.insert(
            0,
            f"the centre of mass's place only to +-{100 * min(place_sd, 1):.0f} % of the wheelbase",
        )
    if not what:
        return verdict
    return refused(
        verdict,
        "the body channel alone does not determine the car's body from these passes: they fix "
        + ", ".join(what)
        + f", where an estimate near its best needs {100 * MAX_BODY_LOG_STD:g} % and "
        f"{100 * MAX_BODY_PLACE_STD:g} % of the wheelbase (the road around the humps drowns the "
        "body's bounce); calibrate with the axle channels too, or over humps on a smooth road",
    )
