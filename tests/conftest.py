"""Shared set-up of the test suite: hypothesis profile, vehicles, exact references."""

from __future__ import annotations

import os

import numpy as np
import pytest
import scipy.fft
from hypothesis import settings

from roadfrf.model.frf import output_frf
from roadfrf.model.vehicle import HalfCar, VehicleMatrices

# Property tests draw their examples deterministically (no unseeded randomness,
# the same examples on every run) and have no per-example deadline, which a
# loaded CI machine would otherwise turn into spurious failures.
settings.register_profile("roadfrf", derandomize=True, deadline=None, print_blob=True)
settings.load_profile("roadfrf")

if os.environ.get("PYTEST_XDIST_WORKER"):
    # The suite runs in one worker per core (pytest-xdist, pyproject.toml): each
    # worker's BLAS on one thread, so that the workers do not fight over the cores.
    # Results do not depend on it: the tests hold with any thread count.
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)


@pytest.fixture(scope="session")
def paper_car() -> VehicleMatrices:
    """The half car of the paper's Table 1 (Actuators 2021, 10(5), 89)."""
    return HalfCar.paper().matrices()


def fft_response(
    matrices: VehicleMatrices,
    road_m: np.ndarray,
    fs_hz: float,
    *,
    sensors=None,
    quantity: str = "acceleration",
    settle_s: float = 20.0,
) -> np.ndarray:
    """Exact response to a sampled road by the FFT and the model's FRF.

    ``Y(w) = Hyr(w) R(w)`` on a record zero-padded by ``settle_s`` so that the
    response has decayed before the circular convolution wraps round. It is
    the continuous-time response at the sample instants when the road is
    band-limited well below ``fs_hz / 2`` (nothing aliased) and starts and
    ends at rest.
    """
    r = np.atleast_2d(np.asarray(road_m, dtype=float))
    n = r.shape[1]
    n_fft = scipy.fft.next_fast_len(n + int(settle_s * fs_hz), real=True)
    R = scipy.fft.rfft(r, n_fft, axis=1)
    H = output_frf(matrices, scipy.fft.rfftfreq(n_fft, 1.0 / fs_hz), sensors, quantity)
    return scipy.fft.irfft(np.einsum("qcf,cf->qf", H, R), n_fft, axis=1)[:, :n]


@pytest.fixture(scope="session")
def exact_response():
    """:func:`fft_response`, handed to the tests that need an exact reference."""
    return fft_response


def relative_l2(y: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """``||y - ref|| / ||ref||`` per channel (row)."""
    return np.linalg.norm(y - ref, axis=-1) / np.linalg.norm(ref, axis=-1)


@pytest.fixture(scope="session")
def rel_l2():
    """:func:`relative_l2` as a fixture."""
    return relative_l2
