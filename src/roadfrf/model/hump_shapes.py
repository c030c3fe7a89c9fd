"""Calibration hump shapes: elevation along the road and its exact spectrum.

Three shapes, one interface (``length_m``, ``height_m``, ``elevation(z)``,
``spectrum(n)``, ``describe()``):

- :class:`CosineHump`, the paper's Eq. 18, ``r(z) = h (1 - cos(2 pi z / l)) / 2``
  on ``0 <= z <= l``;
- :class:`TrapezoidHump`, the common road hump: a ramp up over ``a``, a flat
  top, a ramp down over ``a``, ``l`` long in all;
- :class:`MeasuredHump`, a measured bump or cushion, linear between its
  measured points (:func:`read_hump_profile` reads one).

The spectrum is the continuous Fourier transform along the road,

.. math::

    Z(n) = \\int r(z) e^{-2 \\pi j n z} dz \\qquad (\\mathrm{m^2}),

in closed form, so that a hump crossed at any speed and at any time (not
only on a sample) has an exact input spectrum (:mod:`roadfrf.calibration.passes`). A
piecewise-linear profile has ``r'' = sum_i ds_i delta(z - z_i)`` (``ds_i``
the change of slope at vertex ``z_i``), hence
``Z(n) = -sum_i ds_i exp(-j w z_i) / w^2`` with ``w = 2 pi n``; at small
``w l`` its Taylor series (``sum ds_i = sum ds_i z_i = 0``) avoids the
cancellation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..limits import HUMP_HEIGHT_RANGE_M, HUMP_LENGTH_RANGE_M, real

__all__ = [
    "CosineHump",
    "TrapezoidHump",
    "MeasuredHump",
    "HumpShape",
    "MAX_END_FRACTION",
    "hump_shape",
]

#: Largest end height of a measured hump, as a fraction of its peak, that
#: is taken as level road (set to zero with a warning); more is refused.
MAX_END_FRACTION = 0.05


def _size(value, name: str, bounds: tuple[float, float], what: str) -> float:
    """A hump dimension (m) checked finite, > 0 and within ``bounds``."""
    number = real(value, name, what="a finite length > 0 m")
    if not number > 0:
        raise InputError(
            f"{name} = {value!r} is not usable; a finite length > 0 m is required.",
            parameter=name,
        )
    if not bounds[0] <= number <= bounds[1]:
        raise InputError(
            f"{name} = {number:g} m is outside the {bounds[0]:g} to {bounds[1]:g} m expected of "
            f"{what}; a length in metres is required.",
            parameter=name,
        )
    return number


@dataclass(frozen=True)
class CosineHump:
    """The paper's cosine hump (Eq. 18).

    Attributes
    ----------
    height_m : float
        Height ``h`` (m).
    length_m : float
        Length ``l`` along the road (m).
    """

    height_m: float
    length_m: float

    def __post_init__(self) -> None:
        h = _size(self.height_m, "hump_height_m", HUMP_HEIGHT_RANGE_M, "a calibration hump")
        length = _size(self.length_m, "hump_length_m", HUMP_LENGTH_RANGE_M, "a calibration hump")
        object.__setattr__(self, "height_m", h)
        object.__setattr__(self, "length_m", length)

    def elevation(self, z_m) -> np.ndarray:
        """Elevation ``h (1 - cos(2 pi z / l)) / 2`` on ``[0, l]``, 0 elsewhere.

        Parameters
        ----------
        z_m : array_like
            Position from the hump's start (m).

        Returns
        -------
        ndarray
            Elevation (m), shaped like ``z_m``.
        """
        z = np.asarray(z_m, dtype=float)
        inside = (z >= 0) & (z <= self.length_m)
        return np.where(
            inside, 0.5 * self.height_m * (1 - np.cos(2 * np.pi * z / self.length_m)), 0.0
        )

    def spectrum(self, n_cycles_m) -> np.ndarray:
        """Exact Fourier transform along the road.

        With ``x = pi n l``,
        ``Z(n) = (h l / 2) exp(-j x) sin(x) / (x (1 - x^2 / pi^2))``,
        whose limits are ``h l / 2`` at ``x = 0`` and ``-h l / 4`` at ``x = pi``.

        Parameters
        ----------
        n_cycles_m : array_like
            Spatial frequency (cycles/m).

        Returns
        -------
        ndarray, complex
            ``Z(n)`` (m^2), shaped like ``n_cycles_m``.
        """
        x = np.pi * np.asarray(n_cycles_m, dtype=float) * self.length_m
        near = np.abs(np.abs(x) - np.pi) < 1e-6
        xs = np.where(near, 0.5, x)
        g = np.sinc(xs / np.pi) / (1.0 - xs**2 / np.pi**2)
        g = np.where(near, 0.5, g)  # sin(x) / (x (1 - x^2/pi^2)) -> 1/2 at x = +-pi
        return 0.5 * self.height_m * self.length_m * np.exp(-1j * x) * g

    def describe(self) -> str:
        """One phrase naming the shape and its size, for messages and files.

        Returns
        -------
        str
            Such as ``"cosine hump 0.02 m x 0.5 m"``.
        """
        return f"cosine hump {self.height_m:g} m x {self.length_m:g} m"


@dataclass(frozen=True, eq=False)
class MeasuredHump:
    """A hump linear between measured points, level road before and after.

    Attributes
    ----------
    distance_m : array_like, shape (n,)
        Positions along the road (m), strictly increasing; shifted so the
        first is 0.
    height_m : array_like, shape (n,)
        Elevation above the level road (m), zero at both ends.
    source : str
        Where it came from (a file name), for messages.
    """

    distance_m: np.ndarray
    height_m: np.ndarray
    source: str = "hump profile"

    def __post_init__(self) -> None:
        z = np.asarray(self.distance_m, dtype=float)
        r = np.asarray(self.height_m, dtype=float)
        where = self.source
        if z.ndim != 1 or z.shape != r.shape or z.size < 3:
            raise InputError(
                f"{where}: {z.size} points; a hump profile needs 3 or more (distance, height) "
                "rows.",
                parameter="hump_profile",
            )
        if not (np.all(np.isfinite(z)) and np.all(np.isfinite(r))):
            raise InputError(
                f"{where}: holds a value that is not a finite number; finite distances and "
                "heights (m) are required.",
                parameter="hump_profile",
            )
        if np.any(np.diff(z) <= 0):
            k = int(np.argmax(np.diff(z) <= 0))
            raise InputError(
                f"{where}: distance {z[k + 1]:g} m follows {z[k]:g} m; the distances must "
                "increase strictly along the hump.",
                parameter="hump_profile",
            )
        peak = float(np.max(np.abs(r)))
        if not peak > 0:
            raise InputError(
                f"{where}: every height is 0; a hump profile needs its height above the road.",
                parameter="hump_profile",
            )
        ends = max(abs(r[0]), abs(r[-1]))
        if ends > MAX_END_FRACTION * peak:
            raise InputError(
                f"{where}: the hump starts at {r[0]:.4g} m and ends at {r[-1]:.4g} m of its "
                f"{peak:.4g} m height; a measured hump must start and end on the level road "
                f"(height 0, within {MAX_END_FRACTION:.0%} of its peak).",
                parameter="hump_profile",
            )
        _size(z[-1] - z[0], "hump profile length", HUMP_LENGTH_RANGE_M, "a calibration hump")
        _size(peak, "hump profile height", HUMP_HEIGHT_RANGE_M, "a calibration hump")
        r = r.copy()
        r[0] = r[-1] = 0.0
        object.__setattr__(self, "distance_m", z - z[0])
        object.__setattr__(self, "height_m", r)
        object.__setattr__(self, "_ends_m", float(ends))

    @property
    def length_m(self) -> float:
        """Length along the road (m)."""
        return float(self.distance_m[-1])

    @property
    def peak_m(self) -> float:
        """Largest height (m)."""
        return float(np.max(self.height_m))

    @property
    def levelled_ends_m(self) -> float:
        """Largest end height set to zero when the profile was read (m)."""
        return self._ends_m

    def elevation(self, z_m) -> np.ndarray:
        """Elevation linear between the points, 0 outside.

        Parameters
        ----------
        z_m : array_like
            Position from the hump's start (m).

        Returns
        -------
        ndarray
            Elevation (m), shaped like ``z_m``.
        """
        return np.interp(np.asarray(z_m, dtype=float), self.distance_m, self.height_m, 0.0, 0.0)

    def spectrum(self, n_cycles_m) -> np.ndarray:
        """Exact Fourier transform of the piecewise-linear profile (module docstring).

        Parameters
        ----------
        n_cycles_m : array_like
            Spatial frequency (cycles/m).

        Returns
        -------
        ndarray, complex
            ``Z(n)`` (m^2), shaped like ``n_cycles_m``.
        """
        return _piecewise_linear_spectrum(self.distance_m, self.height_m, n_cycles_m)

    def describe(self) -> str:
        """One phrase naming the shape and its size, for messages and files.

        Returns
        -------
        str
            Such as ``"measured hump (bump.csv) 0.06 m x 3.7 m"``.
        """
        return f"measured hump ({self.source}) {self.peak_m:.3g} m x {self.length_m:.3g} m"


def _piecewise_linear_spectrum(z: np.ndarray, r: np.ndarray, n_cycles_m) -> np.ndarray:
    """``Z(n)`` of the profile linear between ``(z_i, r_i)``, zero outside (module docstring)."""
    slopes = np.concatenate([[0.0], np.diff(r) / np.diff(z), [0.0]])
    ds = np.diff(slopes)  # change of slope at each vertex (1/m... dimensionless)
    n = np.asarray(n_cycles_m, dtype=float)
    w = 2 * np.pi * n
    wl = np.abs(w) * (z[-1] - z[0])
    small = wl < 1e-2
    ws = np.where(small, 1.0, w)
    phase = np.exp(-1j * np.multiply.outer(ws, z))  # (..., n_vertices)
    exact = -(phase @ ds) / ws**2
    # Taylor: sum ds (z^2/2 - j w z^3/6 - w^2 z^4/24 + j w^3 z^5/120)
    m = [float(np.sum(ds * z**k)) for k in (2, 3, 4, 5)]
    taylor = m[0] / 2 - 1j * w * m[1] / 6 - w**2 * m[2] / 24 + 1j * w**3 * m[3] / 120
    return np.where(small, taylor, exact)


@dataclass(frozen=True)
class TrapezoidHump:
    """A trapezoidal road hump: ramp up, flat top, ramp down.

    Attributes
    ----------
    height_m : float
        Height of the flat top ``h`` (m).
    length_m : float
        Length along the road ``l`` (m), ramps included.
    ramp_m : float
        Length of each ramp ``a`` (m), ``0 < a <= l / 2`` (``a = l / 2``: a
        triangle).
    """

    height_m: float
    length_m: float
    ramp_m: float

    def __post_init__(self) -> None:
        h = _size(self.height_m, "hump_height_m", HUMP_HEIGHT_RANGE_M, "a calibration hump")
        length = _size(self.length_m, "hump_length_m", HUMP_LENGTH_RANGE_M, "a calibration hump")
        ramp = real(self.ramp_m, "hump_ramp_m", what="a ramp length > 0 m")
        if not 0 < ramp <= length / 2:
            raise InputError(
                f"hump_ramp_m = {ramp:g} m is not usable for a hump {length:g} m long; a ramp "
                f"over 0 and up to half the length ({length / 2:g} m) is required.",
                parameter="hump_ramp_m",
            )
        object.__setattr__(self, "height_m", h)
        object.__setattr__(self, "length_m", length)
        object.__setattr__(self, "ramp_m", ramp)

    def _points(self) -> tuple[np.ndarray, np.ndarray]:
        a, length, h = self.ramp_m, self.length_m, self.height_m
        if np.isclose(2 * a, length):
            return np.array([0.0, a, length]), np.array([0.0, h, 0.0])
        return np.array([0.0, a, length - a, length]), np.array([0.0, h, h, 0.0])

    def elevation(self, z_m) -> np.ndarray:
        """Elevation: ``h z / a`` up the ramp, ``h`` on the top, down again; 0 outside.

        Parameters
        ----------
        z_m : array_like
            Position from the hump's start (m).

        Returns
        -------
        ndarray
            Elevation (m), shaped like ``z_m``.
        """
        z, r = self._points()
        return np.interp(np.asarray(z_m, dtype=float), z, r, 0.0, 0.0)

    def spectrum(self, n_cycles_m) -> np.ndarray:
        """Exact Fourier transform (the piecewise-linear form of the module docstring).

        Parameters
        ----------
        n_cycles_m : array_like
            Spatial frequency (cycles/m).

        Returns
        -------
        ndarray, complex
            ``Z(n)`` (m^2), shaped like ``n_cycles_m``.
        """
        z, r = self._points()
        return _piecewise_linear_spectrum(z, r, n_cycles_m)

    def describe(self) -> str:
        """One phrase naming the shape and its size, for messages and files.

        Returns
        -------
        str
            Such as ``"trapezoid hump 0.07 m x 3.7 m, ramps 0.9 m"``.
        """
        return f"trapezoid hump {self.height_m:g} m x {self.length_m:g} m, ramps {self.ramp_m:g} m"


HumpShape = CosineHump | TrapezoidHump | MeasuredHump


def hump_shape(
    shape: HumpShape | None = None,
    *,
    hump_height_m: float | None = None,
    hump_length_m: float | None = None,
) -> HumpShape:
    """The hump a calibration uses: ``shape`` when given, else the cosine of the given size.

    Parameters
    ----------
    shape : CosineHump, TrapezoidHump or MeasuredHump, optional
        The hump's shape.
    hump_height_m, hump_length_m : float, optional
        Height and length of a cosine hump (m), when ``shape`` is omitted.

    Returns
    -------
    CosineHump, TrapezoidHump or MeasuredHump
        The shape.

    Raises
    ------
    InputError
        When neither a shape nor both sizes are given, or ``shape`` is not a hump shape.
    """
    if shape is not None:
        if not isinstance(shape, (CosineHump, TrapezoidHump, MeasuredHump)):
            raise InputError(
                f"hump_shape is a {type(shape).__name__}; a CosineHump, TrapezoidHump or "
                "MeasuredHump is required.",
                parameter="hump_shape",
            )
        return shape
    if hump_height_m is None or hump_length_m is None:
        raise InputError(
            "The hump is not described; give its height and length (a cosine hump) or its shape.",
            parameter="hump_height_m" if hump_height_m is None else "hump_length_m",
        )
    return CosineHump(hump_height_m, hump_length_m)
