"""Draws of a posterior a block at a time: the same numbers, and the memory of a block.

``roadfrf estimate --report`` rates its intervals from ``Posterior.draw_blocks``
(:mod:`roadfrf.assessment.intervals`): each block's draws must be the numbers
the whole-record draws give (the same seed, the same intervals), and the
report's memory must be that of a block, not of every draw.
"""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

import roadfrf
from roadfrf.estimation import posterior_draws
from roadfrf.estimation.posterior import Posterior
from roadfrf.estimation.posterior_joined import JoinedPosterior
from roadfrf.records import Profile


def _posterior(n: int, p: int = 1, modes: int = 0, spacing_m: float = 0.05, seed: int = 0):
    """A posterior of ``p`` tracks of ``n`` samples, coloured errors and ``modes`` modes."""
    rng = np.random.default_rng(seed)
    k = np.linspace(0.02, 1.4, 300)
    g = 1e-8 / (1.0 + (k / 0.1) ** 2)
    if p == 1:
        psd = g
    else:
        psd = np.zeros((p, p, k.size), dtype=complex)
        for i in range(p):
            psd[i, i] = g
        psd[0, 1] = 0.4 * g * np.exp(0.3j)
    shape = (n,) if p == 1 else (p, n)
    mean = 0.001 * rng.standard_normal(shape)
    calibration = 1e-4 * rng.standard_normal((modes, *shape)) if modes else None
    return Posterior(mean, spacing_m, k, psd, (0.7, 50.0), calibration)


@pytest.mark.parametrize("p, modes", [(1, 0), (1, 3), (2, 0), (2, 2)])
def test_blocks_of_draws_are_the_whole_records_draws(p, modes):
    post = _posterior(3000, p, modes)
    whole = post.draw_tracks(11, seed=5)
    for rows in (1, 4, 11, 20):
        blocks = list(post.draw_blocks(11, seed=5, rows=rows))
        assert [b.shape[0] for b in blocks][0] == min(rows, 11)
        assert np.array_equal(np.concatenate(blocks), whole)


def test_blocks_of_a_drive_with_stops_are_its_draws():
    first, second = _posterior(2000, 1, 2, seed=1), _posterior(1400, 1, 3, seed=2)
    joined = JoinedPosterior(4500, ((0, 2000, first), (2600, 4000, second)))
    whole = joined.draw_tracks(7, seed=3)
    for rows in (1, 3, 7):
        blocks = np.concatenate(list(joined.draw_blocks(7, 3, rows)))
        assert np.array_equal(blocks, whole, equal_nan=True)


def test_report_memory_is_a_blocks_not_every_draws(monkeypatch):
    # 100 draws of 100 000 samples are 80 MB; made a draw at a time (the block
    # budget set below one draw), the report's peak is a small part of it.
    n, n_draws = 100_000, 100
    monkeypatch.setattr(posterior_draws, "DRAW_BLOCK_ELEMENTS", 2**10)
    post = _posterior(n, spacing_m=0.05)
    x = np.arange(n) * post.spacing_m
    profile = Profile(x / 10.0, x, post.mean_m, posterior=post)
    tracemalloc.start()
    try:
        table = roadfrf.report(profile, n_draws=n_draws, seed=1)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert np.all(table.iri_low_m_km <= table.iri_high_m_km)
    every_draw_bytes = n_draws * n * 8
    assert peak < every_draw_bytes / 4
