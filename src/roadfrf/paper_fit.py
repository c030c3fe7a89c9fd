"""The paper's FRF estimates from hump tests: direct least squares and shape-function update.

``direct_frf``
    The least squares per frequency (Eq. 19-20), ``H = Y R^H (R R^H)^-1``,
    vectorised over frequency.
``shape_update``
    The shape-function update (Eq. 21-27): the real and imaginary parts of
    each direct FRF entry fitted by cubic Hermite elements, 80 segments over
    :data:`SHAPE_BAND_HZ`, with 0/1 weights whose threshold starts at
    ``max |h|`` and halves each pass, 4 passes.

:func:`roadfrf.identify.calibrate` runs them as its ``"direct"`` and
``"shape"`` methods.
"""

from __future__ import annotations

import numpy as np

from .frf import HermiteResponse, hermite_basis

__all__ = ["SHAPE_BAND_HZ", "SHAPE_SEGMENTS", "SHAPE_PASSES", "direct_frf", "shape_update"]

#: Band of the shape-function update (Hz): the paper's figures show the
#: direct estimate meaningful up to about 40 Hz ("the estimation error is
#: obvious in the frequency band range larger than 40 Hz").
SHAPE_BAND_HZ = (0.0, 40.0)
#: Number of Hermite elements (the paper: 80).
SHAPE_SEGMENTS = 80
#: Passes of the threshold iteration (the paper: 4).
SHAPE_PASSES = 4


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
