"""The data roadfrf passes between its stages: recordings and profiles.

Plain containers with their invariants checked on construction; reading and
writing them is :mod:`roadfrf.io`'s concern.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal

import numpy as np

from .errors import InputError

__all__ = ["Recording", "Profile", "Diagnostics", "travel_m"]


def _float_array(value, name: str, source: str) -> np.ndarray:
    """``value`` as a float array, or an InputError naming it."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(
            f"{source}: {name} is not numeric ({type(value).__name__}); numbers are required.",
            parameter=name.split()[0],
        ) from None


@dataclass(frozen=True, eq=False)
class Recording:
    """Accelerations of one drive or one hump test.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
        Uniformly sampled, strictly increasing sample times (s).
    channels : dict of str to ndarray, shape (n,)
        One acceleration per sensor (m/s^2), named by the sensor.
    speed_m_s : ndarray, shape (n,), or None
        Signed vehicle speed (m/s) when the record carries it.
    source : str
        Where it came from (a file name), for messages.
    distance_m : ndarray, shape (n,), or None
        Distance along the track since the record's start (m), when a GPS
        track gave it (``roadfrf import``).
    lat_deg, lon_deg : ndarray, shape (n,), or None
        WGS 84 latitude and longitude of each sample (degrees), when known.
    hump_under : {"both", "left", "right"} or None
        Which wheel paths the hump of a full car's hump test lay under, from
        its file's ``# hump-under:`` line (method.md section 9); ``None``
        when the file says nothing (``"both"`` for a full car).
    bridged_s : tuple of (float, float)
        Time intervals (s, on ``time_s``'s axis) across which samples were
        dropped and the channels interpolated (``roadfrf import``): there
        they hold no measurement.
    """

    time_s: np.ndarray
    channels: dict
    speed_m_s: np.ndarray | None = None
    source: str = "<memory>"
    distance_m: np.ndarray | None = None
    lat_deg: np.ndarray | None = None
    lon_deg: np.ndarray | None = None
    hump_under: str | None = None
    bridged_s: tuple = ()

    def __post_init__(self) -> None:
        t = _float_array(self.time_s, "time_s", self.source)
        if t.ndim != 1:
            raise InputError(
                f"{self.source}: time_s has shape {t.shape}; one time per sample is required.",
                parameter="time_s",
            )
        object.__setattr__(self, "time_s", t)
        if not isinstance(self.channels, Mapping):
            raise InputError(
                f"{self.source}: channels is a {type(self.channels).__name__}; a mapping of "
                "sensor name to accelerations (m/s^2) is required.",
                parameter="channels",
            )
        chans = {
            str(k): _float_array(v, f"channel {k!r}", self.source) for k, v in self.channels.items()
        }
        for name, v in chans.items():
            if v.shape != t.shape:
                raise InputError(
                    f"{self.source}: channel {name!r} has {v.size} samples but time has {t.size}."
                )
        object.__setattr__(self, "channels", chans)
        if self.speed_m_s is not None:
            v = _float_array(self.speed_m_s, "speed_m_s", self.source)
            try:
                v = np.broadcast_to(v, t.shape).copy()
            except ValueError:
                raise InputError(
                    f"{self.source}: speed_m_s has {v.size} values but time has {t.size}.",
                    parameter="speed_m_s",
                ) from None
            object.__setattr__(self, "speed_m_s", v)
        _optional_columns(self, ("distance_m", "lat_deg", "lon_deg"), t.shape, self.source)
        if self.hump_under not in (None, "both", "left", "right"):
            raise InputError(
                f"{self.source}: hump_under={self.hump_under!r} names no wheel path; "
                "'both', 'left', 'right' or None is required.",
                parameter="hump_under",
            )
        spans = np.asarray(self.bridged_s, dtype=float).reshape(-1, 2)
        if np.any(~np.isfinite(spans)) or np.any(spans[:, 1] < spans[:, 0]):
            raise InputError(
                f"{self.source}: bridged_s holds an interval that is not two finite times in "
                "order (s).",
                parameter="bridged_s",
            )
        object.__setattr__(self, "bridged_s", tuple(map(tuple, spans.tolist())))

    def measured(self, margin_s: float = 0.0) -> np.ndarray:
        """Which samples are measurements: outside every bridged interval widened by ``margin_s``.

        Parameters
        ----------
        margin_s : float
            Widening of each interval on both sides (s): the resampling filter
            spreads an interpolated stretch over its length.

        Returns
        -------
        ndarray of bool, shape (n,)
            ``True`` where the sample was measured.
        """
        keep = np.ones(self.time_s.shape, dtype=bool)
        for start, end in self.bridged_s:  # loop over bridged intervals
            keep &= (self.time_s < start - margin_s) | (self.time_s > end + margin_s)
        return keep

    @property
    def fs_hz(self) -> float:
        """Sampling rate from the mean time step (Hz)."""
        return (self.time_s.size - 1) / (self.time_s[-1] - self.time_s[0])

    @property
    def sensors(self) -> tuple[str, ...]:
        """Channel names in file order."""
        return tuple(self.channels)

    def matrix(self, sensors=None) -> np.ndarray:
        """Channels stacked as an array of shape (q, n) in the order asked.

        Parameters
        ----------
        sensors : sequence of str, optional
            Channel names; all of them, in file order, when omitted.

        Returns
        -------
        ndarray, shape (q, n)
            Accelerations (m/s^2).
        """
        names = self.sensors if sensors is None else tuple(sensors)
        missing = [s for s in names if s not in self.channels]
        if missing:
            raise InputError(
                f"{self.source}: sensor {missing[0]!r} is not in the recording; "
                f"it has {', '.join(self.sensors)}."
            )
        return np.stack([self.channels[s] for s in names])


def _optional_columns(obj, names, shape, source: str) -> None:
    """Optional per-sample columns (positions, distance): ``None`` or float arrays of ``shape``."""
    for name in names:
        value = getattr(obj, name)
        if value is None:
            continue
        a = np.asarray(value, dtype=float)
        if a.shape != shape:
            raise InputError(
                f"{source}: {name} has {a.size} samples but time has {int(np.prod(shape))}."
            )
        object.__setattr__(obj, name, a)


#: The tracks' names of a profile of one or two tracks.
_PATH_NAMES = {1: ("rear",), 2: ("left", "right")}


def travel_m(time_s: np.ndarray, speed_m_s: np.ndarray) -> np.ndarray:
    """Distance travelled since the first sample: the trapezoidal integral of the speed.

    ``x_k = sum_{i<k} (v_i + v_{i+1}) (t_{i+1} - t_i) / 2``.

    Parameters
    ----------
    time_s : ndarray, shape (n,)
        Sample times (s).
    speed_m_s : ndarray, shape (n,)
        Signed speed per sample (m/s).

    Returns
    -------
    ndarray, shape (n,)
        Signed distance (m), zero at the first sample.
    """
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(speed_m_s, dtype=float)
    step = v[1:] + v[:-1]  # then 0.5 (v_i + v_(i+1)) (t_(i+1) - t_i), in place
    step *= 0.5
    step *= np.diff(t)
    x = np.empty(v.size)
    x[:1] = 0.0
    np.cumsum(step, out=x[1:])
    return x


EstimateMethod = Literal["offline", "windows", "stream", "paper", "truth"]


@dataclass(frozen=True)
class Diagnostics:
    """How a profile was obtained: frozen, typed, the same fields for every estimator.

    Attributes
    ----------
    method : {"offline", "windows", "stream", "paper", "truth"}
        One inversion of the whole record, windows at varying speed, the
        streaming filter, the paper's Eq. 28, or a simulated truth.
    sensors : tuple of str
        Channels used.
    frf_method : str
        How the FRF was identified (``FRF.method``).
    frf_band_hz : (float, float)
        Band the FRF is trusted on (Hz).
    regularization : str
        ``"wiener"``, ``"tikhonov"`` or ``"tsvd"``.
    parameter_choice : str or None
        ``"gcv"`` or ``"discrepancy"`` for a single-parameter regulariser.
    form : str
        ``"track"`` (Eq. 16) or ``"two-track"`` (Eq. 11).
    parameter : float or None
        The regularisation parameter chosen, when there is one.
    noise_std_m_s2 : mapping of str to float
        Noise of each channel (m/s^2), as estimated from the drive.
    band_m : (float, float) or None
        Band of road waves the estimate is limited to (m).
    speeds_m_s : tuple of float
        Speed of each inversion (m/s): one, or one per window.
    delay_s : float
        Lag of a causal estimate behind its input (s); 0 offline.
    max_delay_s : float
        Longest such lag (s).
    flushed_s : float
        Seconds at the record's end completed without the future input.
    windows : int
        Inversions blended (1 for one inversion of the record).
    settings : mapping of str to object
        The estimator's own settings (window lengths, filter design, ...).
    warnings : tuple of str
        One sentence for everything done that the user should know of.
    """

    method: EstimateMethod
    sensors: tuple[str, ...] = ()
    frf_method: str = ""
    frf_band_hz: tuple[float, float] | None = None
    regularization: str = "wiener"
    parameter_choice: str | None = None
    form: str = "track"
    parameter: float | None = None
    noise_std_m_s2: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    band_m: tuple[float, float] | None = None
    speeds_m_s: tuple[float, ...] = ()
    delay_s: float = 0.0
    max_delay_s: float = 0.0
    flushed_s: float = 0.0
    windows: int = 1
    settings: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    warnings: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "sensors", tuple(self.sensors))
        noise = {str(k): float(v) for k, v in dict(self.noise_std_m_s2).items()}
        object.__setattr__(self, "noise_std_m_s2", MappingProxyType(noise))
        object.__setattr__(self, "settings", MappingProxyType(dict(self.settings)))
        object.__setattr__(self, "speeds_m_s", tuple(float(v) for v in self.speeds_m_s))
        object.__setattr__(self, "warnings", tuple(self.warnings))
        for name in ("frf_band_hz", "band_m"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, (float(value[0]), float(value[1])))

    def as_dict(self) -> dict:
        """Plain JSON-able dict of every field."""
        out = {}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, MappingProxyType):
                value = dict(value)
            elif isinstance(value, tuple):
                value = list(value)
            out[name] = value
        return out


@dataclass(frozen=True, eq=False, init=False)
class Profile:
    """A longitudinal road profile under the rear wheels: one track, or a full car's two paths.

    ``Profile(time_s, distance_m, elevation_m)`` is one track;
    ``Profile(time_s, distance_m, tracks_m=paths)`` with ``paths`` of shape
    ``(p, n)`` holds ``p`` tracks (:meth:`two_track` for a full car's left
    and right wheel paths).

    Parameters
    ----------
    time_s, distance_m : array_like, shape (n,)
        Sample times (s) and distance travelled (m).
    elevation_m : array_like, shape (n,), optional
        The one track (m); or give ``tracks_m``.
    diagnostics : Diagnostics, optional
        How it was obtained.
    lat_deg, lon_deg : array_like, shape (n,), optional
        Positions of the samples (degrees).
    posterior : object, optional
        The estimate's posterior.
    tracks_m : array_like, shape (p, n), optional
        The tracks (m), one per row; or give ``elevation_m``.
    paths : tuple of str, optional
        The tracks' names; ``("rear",)`` or ``("left", "right")`` by default.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
        Sample times (s).
    distance_m : ndarray, shape (n,)
        Distance travelled by the rear wheels since the record's start, the
        integral of the signed speed (m).
    tracks_m : ndarray, shape (p, n)
        Road elevation of each track (m): ``p = 1``, the rear wheel's track;
        ``p = 2``, a full car's left and right rear wheel paths.
    diagnostics : Diagnostics or None
        How it was obtained.
    lat_deg, lon_deg : ndarray, shape (n,), or None
        WGS 84 latitude and longitude of each sample (degrees), when the
        recording carried positions.
    posterior : roadfrf.estimation.posterior.Posterior or None
        The estimate's posterior (its error spectrum, and draws from it) when
        the estimator has one (the offline Wiener estimate of one track, or
        of two wheel paths at constant speed, drawn jointly); ``None``
        otherwise: no interval rather than a wrong one.
    paths : tuple of str
        The tracks' names: ``("rear",)``, or ``("left", "right")``.

    Notes
    -----
    ``elevation_m`` is the one track, or the mean of a full car's two
    paths, the road under the middle of the rear axle (what a half car's
    single track stands for); the profile file of two paths holds ``left``
    and ``right`` instead (method.md section 9).
    """

    time_s: np.ndarray
    distance_m: np.ndarray
    tracks_m: np.ndarray
    diagnostics: Diagnostics | None = None
    lat_deg: np.ndarray | None = None
    lon_deg: np.ndarray | None = None
    posterior: object | None = None
    paths: tuple[str, ...] = ("rear",)

    def __init__(
        self,
        time_s,
        distance_m,
        elevation_m=None,
        diagnostics: Diagnostics | None = None,
        lat_deg=None,
        lon_deg=None,
        posterior: object | None = None,
        *,
        tracks_m=None,
        paths: tuple[str, ...] | None = None,
    ) -> None:
        if (elevation_m is None) == (tracks_m is None):
            raise InputError("A profile needs elevation_m (one track) or tracks_m, not both.")
        tracks = np.atleast_2d(np.asarray(elevation_m if tracks_m is None else tracks_m, float))
        time = np.asarray(time_s, dtype=float)
        distance = np.asarray(distance_m, dtype=float)
        if tracks.ndim != 2 or not (time.shape == distance.shape == tracks.shape[1:]):
            raise InputError("A profile needs time, distance and elevation of the same length.")
        names = tuple(paths) if paths is not None else _PATH_NAMES.get(tracks.shape[0])
        if names is None or len(names) != tracks.shape[0]:
            raise InputError(f"A profile of {tracks.shape[0]} tracks needs their names (paths).")
        if diagnostics is not None and not isinstance(diagnostics, Diagnostics):
            raise InputError("diagnostics must be a roadfrf.records.Diagnostics or None.")
        fields = dict(time_s=time, distance_m=distance, tracks_m=tracks, diagnostics=diagnostics)
        fields.update(lat_deg=lat_deg, lon_deg=lon_deg, posterior=posterior, paths=names)
        for name, value in fields.items():
            object.__setattr__(self, name, value)
        _optional_columns(self, ("lat_deg", "lon_deg"), time.shape, "profile")
        mean = tracks[0] if tracks.shape[0] == 1 else np.mean(tracks, axis=0)
        object.__setattr__(self, "_elevation_m", mean)

    @classmethod
    def two_track(cls, time_s, distance_m, left_m, right_m, **fields) -> Profile:
        """A two-track profile; its ``elevation_m`` is the mean of the two paths.

        Parameters
        ----------
        time_s, distance_m : array_like, shape (n,)
            Sample times (s) and the rear wheels' distance travelled (m).
        left_m, right_m : array_like, shape (n,)
            Left and right rear wheel paths (m).
        **fields
            ``diagnostics``, ``lat_deg``, ``lon_deg``, ``posterior``.

        Returns
        -------
        Profile
            With ``tracks_m = [left_m, right_m]``.
        """
        left = np.asarray(left_m, dtype=float)
        right = np.asarray(right_m, dtype=float)
        if left.shape != right.shape:
            raise InputError("A two-track profile needs both left_m and right_m, of one length.")
        return cls(time_s, distance_m, tracks_m=np.stack([left, right]), **fields)

    @property
    def elevation_m(self) -> np.ndarray:
        """The one track's elevation, or the mean of the paths ``(n,)`` (m)."""
        return self._elevation_m

    @property
    def left_m(self) -> np.ndarray | None:
        """The left rear wheel path (m) of a two-track profile; ``None`` for one track."""
        return self.tracks_m[0] if self.is_two_track else None

    @property
    def right_m(self) -> np.ndarray | None:
        """The right rear wheel path (m) of a two-track profile; ``None`` for one track."""
        return self.tracks_m[1] if self.is_two_track else None

    @property
    def elevation_std_m(self) -> np.ndarray | None:
        """Posterior standard deviation of ``elevation_m`` per sample (m), or None without one."""
        if self.posterior is None:
            return None
        return self.posterior.averaged().elevation_std_m  # of the mean of the tracks

    @property
    def is_two_track(self) -> bool:
        """Whether the profile holds a left and a right wheel path."""
        return self.tracks_m.shape[0] == 2

    def plot(self, ax=None, *, truth=None):
        """Elevation against distance (matplotlib), the truth beside it when given.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw in; a new figure's when omitted.
        truth : Profile, optional
            A reference profile drawn with it.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn in.
        """
        from .plot import plot_profile  # matplotlib only when a plot is asked for

        return plot_profile(self, ax=ax, truth=truth)

    def to_pandas(self):
        """The profile as a :class:`pandas.DataFrame` (columns of the profile CSV).

        Returns
        -------
        pandas.DataFrame
            ``time``, ``distance`` and ``elevation`` (``left`` and ``right``
            instead for two tracks; ``lat``, ``lon`` when known); the diagnostics in
            ``DataFrame.attrs["diagnostics"]``.
        """
        import pandas as pd  # an optional dependency, imported when asked for

        frame = pd.DataFrame(
            {"time": self.time_s, "distance": self.distance_m, "elevation": self.elevation_m}
            if not self.is_two_track
            else {
                "time": self.time_s,
                "distance": self.distance_m,
                "left": self.left_m,
                "right": self.right_m,
            }
        )
        if self.lat_deg is not None and self.lon_deg is not None:
            frame["lat"], frame["lon"] = self.lat_deg, self.lon_deg
        if self.diagnostics is not None:
            frame.attrs["diagnostics"] = self.diagnostics.as_dict()
        return frame
