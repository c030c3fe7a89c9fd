"""The paper's FRF estimates from hump tests: direct least squares and shape-function update.

``direct_frf``
    The least squares per frequency (Eq. 19-20), ``H = Y R^H (R R^H)^-1``,
    vectorised over frequency.
``shape_update``
    The shape-function update (Eq. 21-27): the real and imaginary parts of
    each direct FRF entry fitted by cubic Hermite elements, 80 segments over
    :data:`SHAPE_BAND_HZ`, with 0/1 weights whose threshold starts at
    ``max |h|`` and halves each pass, 4 passes.

:func:`roadfrf.calibration.dispatch.calibrate` runs them as its ``"direct"`` and
``"shape"`` methods.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..limits import check_option
from ..model.frf import HermiteResponse, _element_coordinates, hermite_basis

__all__ = [
    "SHAPE_BAND_HZ",
    "SHAPE_SEGMENTS",
    "SHAPE_PASSES",
    "DIRECT_WEIGHTINGS",
    "SHAPE_BASES",
    "SHAPE_THRESHOLDS",
    "direct_frf",
    "shape_basis",
    "shape_update",
    "ShapeResponse",
]

#: Readings of how Eq. 19-20 weights the tests (see :func:`direct_frf`).
DIRECT_WEIGHTINGS = ("ls", "transpose", "normalised", "noise")
#: Readings of the slope functions of Eq. 22 (see :func:`shape_basis`).
SHAPE_BASES = ("c1", "printed", "swapped")
#: Readings of the thresholds of Eq. 27 (see :func:`shape_update`).
SHAPE_THRESHOLDS = ("part", "joint", "complex")
DirectWeighting = Literal["ls", "transpose", "normalised", "noise"]
ShapeBasis = Literal["c1", "printed", "swapped"]
ShapeThreshold = Literal["part", "joint", "complex"]

#: Band of the shape-function update (Hz): the paper's figures show the
#: direct estimate meaningful up to about 40 Hz ("the estimation error is
#: obvious in the frequency band range larger than 40 Hz").
SHAPE_BAND_HZ = (0.0, 40.0)
#: Number of Hermite elements (the paper: 80).
SHAPE_SEGMENTS = 80
#: Passes of the threshold iteration (the paper: 4).
SHAPE_PASSES = 4


def direct_frf(
    Y: np.ndarray,
    R: np.ndarray,
    *,
    weighting: DirectWeighting = "ls",
    noise_std: np.ndarray | None = None,
) -> np.ndarray:
    """Least-squares FRF per frequency (Eq. 19-20): ``H = Y R^H (R R^H)^-1``.

    At each frequency the ``k`` tests stack into ``Y`` (q x k) and ``R``
    (2 x k), and ``H`` (q x 2) minimises ``||Y - H R||`` (Frobenius norm).
    The paper leaves open how the tests are weighted; ``weighting`` picks a
    reading:

    - ``"ls"`` (default): every test as it is, Eq. 20 with the conjugate
      transpose ``R^H`` (the least-squares solution for complex spectra);
    - ``"transpose"``: Eq. 20 as printed, ``H = Y R^T (R R^T)^-1`` with the
      plain transpose (equal to ``"ls"`` for exactly two tests);
    - ``"normalised"``: each test's column of ``Y`` and ``R`` divided by
      ``||R_i(w)||``, so that every speed counts equally at every frequency;
    - ``"noise"``: each test and sensor weighted by ``1 / noise_std[i, c]``
      (generalised least squares for white noise of known level).

    Parameters
    ----------
    Y : ndarray, shape (k, q, nf), complex
        Spectra of the accelerations (m/s^2 summed over samples), test by
        test, as :attr:`HumpData.Y`.
    R : ndarray, shape (k, 2, nf), complex
        Spectra of the road under the rear and front contact (m summed over
        samples) in the same tests, as :attr:`HumpData.R`.
    weighting : {"ls", "transpose", "normalised", "noise"}
        The reading of Eq. 19-20 (above).
    noise_std : ndarray, shape (k, q), optional
        Noise standard deviation of each test and sensor (m/s^2); required
        with ``weighting="noise"``.

    Returns
    -------
    ndarray, shape (q, 2, nf), complex
        The FRF from road displacement at each contact to each sensor's
        acceleration (s^-2). Computed as the minimum-norm least-squares
        solution (``pinv``), which equals Eq. 20 where ``R R^H`` is
        invertible (two or more distinct speeds).
    """
    check_option("weighting", weighting, DIRECT_WEIGHTINGS)
    Yf = np.moveaxis(Y, -1, 0)  # (nf, k, q): rows are tests
    Rf = np.moveaxis(R, -1, 0)  # (nf, k, 2)
    if weighting == "transpose":
        # H^T = (R R^T)^-1 R Y^T with the tests as rows: (Rf^T Rf)^+ Rf^T Yf, no conjugate
        Ht = np.linalg.pinv(np.swapaxes(Rf, 1, 2) @ Rf) @ (np.swapaxes(Rf, 1, 2) @ Yf)
    elif weighting == "noise":
        if noise_std is None:
            raise ValueError('weighting="noise" needs noise_std, shape (k, q).')
        w = 1.0 / np.asarray(noise_std, dtype=float)  # (k, q)
        # one weighted least squares per sensor: rows of test i scaled by w[i, c]
        Ht = np.stack(
            [
                (
                    np.linalg.pinv(Rf * w[None, :, c, None])
                    @ (Yf[..., c] * w[None, :, c])[..., None]
                )[..., 0]
                for c in range(Yf.shape[-1])
            ],
            axis=-1,
        )
    else:
        if weighting == "normalised":
            norm = np.linalg.norm(Rf, axis=-1, keepdims=True)  # (nf, k, 1)
            scale = np.divide(1.0, norm, out=np.zeros_like(norm), where=norm > 0)
            Rf, Yf = Rf * scale, Yf * scale
        Ht = np.linalg.pinv(Rf) @ Yf  # (nf, 2, q) solves Rf @ Ht = Yf
    return np.moveaxis(Ht.transpose(0, 2, 1), 0, -1)


def shape_basis(freq_hz, nodes_hz: np.ndarray, basis: ShapeBasis = "c1") -> np.ndarray:
    """The shape functions of Eq. 21-22 under one reading of Eq. 22's slope functions.

    With ``xi`` running from 0 at an element's left node to 1 at its right
    node, the value functions are Eq. 21's in every reading; the slope
    function of a node takes, on the element to its right and on the
    element to its left:

    - ``"c1"`` (roadfrf's, :func:`roadfrf.model.frf.hermite_basis`):
      ``xi (1 - xi)^2`` and ``-xi^2 (1 - xi)``, the C1 cubic Hermite basis;
    - ``"printed"``: Eq. 22 as printed, ``-xi (1 - xi)^2`` and
      ``-xi^2 (1 - xi)`` (the slope jumps from +1 to -1 at the node);
    - ``"swapped"``: the two pieces of Eq. 22 on the other sides,
      ``-xi^2 (1 - xi)`` and ``-xi (1 - xi)^2``.

    Parameters
    ----------
    freq_hz : array_like, shape (n_freq,)
        Frequencies (Hz).
    nodes_hz : array_like, shape (n_nodes,)
        The nodes (Hz), at least two, strictly increasing.
    basis : {"c1", "printed", "swapped"}
        The reading (above).

    Returns
    -------
    N : ndarray, shape (n_freq, 2 * n_nodes)
        Value and slope function of each node, zero outside the nodes.
    """
    check_option("basis", basis, SHAPE_BASES)
    N = hermite_basis(freq_hz, nodes_hz)
    if basis == "c1":
        return N
    f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    rows, e, xi, scale = _element_coordinates(f, np.asarray(nodes_hz, dtype=float))
    right_of_node, left_of_node = -xi * (1 - xi) ** 2, -(xi**2) * (1 - xi)  # printed Eq. 22
    if basis == "swapped":
        right_of_node, left_of_node = left_of_node, right_of_node
    N[rows, 2 * e + 1] = scale * right_of_node
    N[rows, 2 * (e + 1) + 1] = scale * left_of_node
    return N


def shape_update(
    freq_hz: np.ndarray,
    h: np.ndarray,
    *,
    band_hz: tuple[float, float] = SHAPE_BAND_HZ,
    n_segments: int = SHAPE_SEGMENTS,
    n_passes: int = SHAPE_PASSES,
    basis: ShapeBasis = "c1",
    threshold: ShapeThreshold = "part",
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
    basis : {"c1", "printed", "swapped"}
        Reading of Eq. 22's slope functions (:func:`shape_basis`); ``"c1"``
        is roadfrf's.
    threshold : {"part", "joint", "complex"}
        Reading of Eq. 27: ``"part"`` (roadfrf's) gives the real and the
        imaginary part each its own ``beta^1 = max |part|`` and its own
        residual; ``"joint"`` starts both from the larger of the two maxima
        ("the maximum value of the imaginary or real part"); ``"complex"``
        weights each frequency once, by the modulus of the complex residual
        against ``beta^1 = max |h|``.

    Returns
    -------
    HermiteResponse
        The smoothed FRF (s^-2), nodes evenly spaced over ``band_hz``,
        zero outside it (evaluated with the chosen ``basis``).
    """
    check_option("threshold", threshold, SHAPE_THRESHOLDS)
    nodes = np.linspace(band_hz[0], band_hz[1], n_segments + 1)
    # Zero frequency is left out: an acceleration FRF vanishes there and the
    # direct estimate (noise over the hump's area) is meaningless.
    inside = (freq_hz >= band_hz[0]) & (freq_hz <= band_hz[1]) & (freq_hz > 0)
    N = shape_basis(freq_hz[inside], nodes, basis)  # (nf_in, 2 n_nodes)
    curves = np.concatenate([h[..., inside].real, h[..., inside].imag]).reshape(-1, inside.sum())
    half = curves.shape[0] // 2  # rows: the real parts of every entry, then the imaginary parts
    alpha = np.zeros((curves.shape[0], N.shape[1]))
    beta = np.max(np.abs(curves), axis=1)
    if threshold == "joint":
        beta = np.tile(np.maximum(beta[:half], beta[half:]), 2)
    elif threshold == "complex":
        beta = np.tile(np.max(np.hypot(curves[:half], curves[half:]), axis=1), 2)
    ridge = 1e-12 * np.trace(N.T @ N) / N.shape[1]  # keeps empty elements solvable
    for _ in range(n_passes):
        resid = np.abs(curves - alpha @ N.T)
        if threshold == "complex":
            resid = np.tile(np.hypot(resid[:half], resid[half:]), (2, 1))
        q = (resid <= beta[:, None]).astype(float)  # Eq. 27
        NtQN = N.T @ (q[:, :, None] * N) + ridge * np.eye(N.shape[1])  # N^T Q N per curve
        NtQh = (q * curves) @ N  # N^T Q h per curve
        alpha = np.linalg.solve(NtQN, NtQh[..., None])[..., 0]  # Eq. 26
        beta = beta / 2
    coef = (alpha[:half] + 1j * alpha[half:]).reshape(h.shape[:-1] + (N.shape[1],))
    if basis == "c1":
        return HermiteResponse(nodes, coef)
    return ShapeResponse(nodes, coef, basis)


@dataclass(frozen=True, eq=False)
class ShapeResponse:
    """FRF as shape functions over nodes (Eq. 23) under a reading of Eq. 22 other than C1.

    Attributes
    ----------
    nodes_hz : ndarray, shape (n_nodes,)
        The nodes (Hz).
    coefficients : ndarray, shape (q, 2, 2 * n_nodes), complex
        As :class:`roadfrf.model.frf.HermiteResponse`'s.
    basis : {"printed", "swapped"}
        The reading of :func:`shape_basis`.
    """

    nodes_hz: np.ndarray
    coefficients: np.ndarray
    basis: str
    kind: str = field(default="shape-reading", init=False)

    def response(self, freq_hz) -> np.ndarray:
        """The shape functions times their coefficients at ``freq_hz`` (Eq. 23).

        Parameters
        ----------
        freq_hz : array_like, shape (n_freq,)
            Frequencies (Hz).

        Returns
        -------
        ndarray, shape (q, 2, n_freq), complex
            The FRF (s^-2), zero outside the nodes.
        """
        N = shape_basis(freq_hz, self.nodes_hz, self.basis)
        return np.einsum("qcj,fj->qcf", self.coefficients, N)
