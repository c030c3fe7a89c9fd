"""A full car's estimate: the left and right wheel paths from one drive.

:func:`roadfrf.estimate` hands a drive to :func:`estimate_wheel_paths` when
its FRF is a full car's (:func:`roadfrf.estimation.tracks.is_full_car`).
The two paths are inverted jointly, bin by bin, by the multichannel Wiener
filter of :mod:`roadfrf.estimation.tracks`; each path carries its own
front-rear time shift. The blocks are the one-track estimate's
(:func:`roadfrf.estimation.blocks.invert_block`: its bins, noise band, ends,
long waves and single FFT at rest): at constant speed the whole record is
one inversion, at varying speed the drive is inverted in windows with
context, each at its own mean speed, and blended
(:func:`roadfrf.estimation.windows.varying_speed`).

A profile of two paths has ``left_m`` and ``right_m``; its ``elevation_m``
is their mean (:meth:`roadfrf.records.Profile.two_track`).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..limits import check_option
from ..model.contacts import WHEEL_PATHS
from ..model.frf import FRF
from ..records import Diagnostics
from .blocks import invert_block
from .ends import TAPERED_WARNING
from .kernel import EVALUATION_BAND_M
from .posterior_paths import wheel_paths_posterior
from .tracks import COHERENCES
from .windows import SPEED_VARIATION, varying_speed

__all__ = ["MIN_SENSORS", "SPEED_VARIATION", "estimate_wheel_paths"]

#: Channels a two-path estimate needs: two unknown paths, and at least one
#: channel more to show the noise.
MIN_SENSORS = 3


def _check(frf: FRF, sensors, coherence) -> None:
    """The prior and the channels of a two-path estimate (its options: estimation.options)."""
    check_option("coherence", coherence, COHERENCES)
    if len(sensors) < MIN_SENSORS:
        raise InputError(
            f"channels {', '.join(sensors)}: a full car's FRF needs at least {MIN_SENSORS} of "
            f"its channels ({', '.join(frf.sensors)}) to estimate two wheel paths and their "
            f"noise, and a drive recorded with a half car's channels has fewer; "
            f"{len(sensors)} {'is' if len(sensors) == 1 else 'are'} given.",
            parameter="sensors",
        )


def estimate_wheel_paths(
    accel: np.ndarray,
    fs_hz: float,
    speed_m_s: np.ndarray,
    frf: FRF,
    sensors: tuple[str, ...],
    *,
    band_m: tuple[float, float] | None = EVALUATION_BAND_M,
    coherence: str = "independent",
    warnings=(),
) -> tuple[np.ndarray, Diagnostics, object | None]:
    """The left and right rear wheel paths of a full car's drive.

    Parameters
    ----------
    accel : ndarray, shape (q, n)
        Accelerations (m/s^2), ``q >= 3`` of the FRF's sensors.
    fs_hz : float
        Sampling rate (Hz).
    speed_m_s : ndarray, shape (n,)
        Signed speed per sample (m/s), one sign, non-zero.
    frf : FRF
        A full car's FRF.
    sensors : tuple of str
        Names of the rows of ``accel``.
    band_m : (float, float) or None
        Road's band of waves (m).
    coherence : {"independent", "estimated"}
        Prior on the left-right cross-spectrum
        (:func:`roadfrf.estimation.tracks.road_spectra_from_data`).
    warnings : sequence of str
        Warnings found before, carried into the diagnostics.

    Returns
    -------
    paths_m : ndarray, shape (2, n)
        Left and right rear wheel paths (m).
    diagnostics : Diagnostics
        ``form="wheel-paths"``; ``settings`` name the paths and the prior.
    posterior : roadfrf.estimation.posterior.Posterior or None
        The two paths' joint posterior at constant speed (mean ``(2, n)``); ``None`` for the
        windows of a varying speed (no interval rather than a wrong one).
    """
    _check(frf, sensors, coherence)
    v = np.asarray(speed_m_s, dtype=float)
    common = dict(
        sensors=sensors,
        frf_method=frf.method,
        frf_band_hz=frf.band_hz,
        regularization="wiener",
        form="wheel-paths",
        warnings=list(warnings),
    )
    settings = {"paths": list(WHEEL_PATHS), "coherence": coherence}
    if np.ptp(v) <= SPEED_VARIATION * abs(float(np.mean(v))):
        mean_v = float(np.mean(v))
        paths, inv = invert_block(
            accel,
            fs_hz,
            mean_v,
            frf,
            sensors,
            band_m=band_m,
            long_waves=True,  # a whole record: cut from a drive, its longest waves estimated
            coherence=coherence,
        )
        if any(inv.tapered_ends):
            common["warnings"].append(TAPERED_WARNING)
        diag = Diagnostics(
            method="offline",
            noise_std_m_s2=dict(zip(sensors, inv.noise_std_m_s2, strict=True)),
            band_m=inv.band_m,
            speeds_m_s=[mean_v],
            settings=settings,
            **common,
        )
        return paths, diag, wheel_paths_posterior(paths, inv, mean_v, fs_hz)
    # Varying speed: windows with context, the noise once from the whole drive.
    win = varying_speed(accel, fs_hz, v, frf, sensors, band_m=band_m, coherence=coherence)
    diag = Diagnostics(
        method="windows",
        noise_std_m_s2=dict(zip(sensors, win.noise_std_m_s2, strict=True)),
        band_m=win.band_m,
        speeds_m_s=win.speeds_m_s,
        windows=len(win.speeds_m_s),
        settings={**settings, "window_s": win.window_s, "context_s": win.context_s},
        **common,
    )
    return win.elevation_m, diag, None
