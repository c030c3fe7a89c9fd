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

from dataclasses import dataclass

import numpy as np

from .errors import InputError

__all__ = ["MAX_RESIDUAL_RATIO", "Verdict", "UnexplainedData", "judge_fit"]

#: Largest residual-to-noise power ratio of an FRF that explains its data:
#: a right model leaves about 1 (measured 0.9 to 1.3 on simulated passes
#: with 5 % noise), a wrong hump or wheelbase leaves 5 to 1000.
MAX_RESIDUAL_RATIO = 2.0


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
