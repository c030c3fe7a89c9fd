"""Common-pole modal fit of hump tests, output error (method.md section 5).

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

:func:`roadfrf.calibration.dispatch.calibrate` runs it as its ``"modal"`` method and as
the start of the half-car fit (:mod:`roadfrf.calibration.halfcar_fit`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize

from ..errors import InputError
from ..model.frf import ModalResponse
from .passes import HumpData, _noise_std
from .progress import stage

__all__ = ["MODAL_BAND_HZ", "MODAL_STARTS", "ModalFit", "fit_modal"]

#: Band of the modal fit (Hz): where a 0.5 m hump at 3-20 m/s puts energy.
MODAL_BAND_HZ = (0.05, 50.0)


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
        self._s2 = self.s**2
        self._js2 = 1j * self._s2
        # Free residues: the contact combinations do not depend on the poles.
        self._u = None if rank_one else self._contact_sums(self._combinations(None)[0])

    def _contact_sums(self, l: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``u = l . R_t`` and ``ubar = conj(l) . R_t`` of every group, each (k, groups, nf)."""
        return np.einsum("gi,tif->tgf", l, self.R), np.einsum("gi,tif->tgf", np.conj(l), self.R)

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
        u, ubar = self._contact_sums(l) if self._u is None else self._u  # (k, groups, nf)
        a, b = g1 * u, g2 * ubar
        phi = self._s2 * (a + b)
        psi = self._js2 * (a - b)
        # Rows: test, then real parts of the bins, then imaginary parts; columns: the
        # a-columns (phi) then the b-columns (psi).
        k, groups, nf = phi.shape
        A = np.empty((k, 2 * nf, 2 * groups))
        for rows, part in ((slice(None, nf), np.real), (slice(nf, None), np.imag)):
            A[:, rows, :groups] = part(phi).transpose(0, 2, 1)
            A[:, rows, groups:] = part(psi).transpose(0, 2, 1)
        return A.reshape(-1, 2 * groups)  # (rows, n_x)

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
    trials = []
    for k, (f, z) in enumerate(starts):
        stage(f"modal fit, start {k + 1} of {len(starts)}")
        trials.append(
            scipy.optimize.least_squares(
                free.residual, _theta(f, z), method="lm", max_nfev=40 * n_modes
            )
        )
    stage("modal fit, refining")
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
