"""Two non-negative least-squares coefficients in closed form, against scipy's solver."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from roadfrf.estimation.nonnegative import nonnegative_lstsq_2

#: Entries of the size the callers hand it (designs scaled by their columns' largest).
finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False).filter(
    lambda v: v == 0 or abs(v) > 1e-6
)


@settings(max_examples=300, deadline=None)
@given(
    st.integers(2, 30).flatmap(
        lambda m: st.tuples(
            arrays(float, (m, 2), elements=finite), arrays(float, m, elements=finite)
        )
    )
)
def test_the_closed_form_is_scipys_solution(data):
    A, b = data
    x, residual = nonnegative_lstsq_2(A, b)
    expected, expected_residual = scipy.optimize.nnls(A, b)
    assert np.all(x >= 0)
    scale = 1.0 + np.linalg.norm(b)
    # the same least residual; the coefficients agree where the fit decides them
    assert residual == pytest.approx(expected_residual, abs=1e-9 * scale)
    if np.linalg.cond(A) < 1e6:
        assert np.allclose(x, expected, atol=1e-8 * scale * (1 + np.abs(expected).max()))


def test_a_column_of_zeros_gets_no_weight():
    A = np.column_stack([np.arange(1.0, 6.0), np.zeros(5)])
    x, residual = nonnegative_lstsq_2(A, 2.0 * np.arange(1.0, 6.0))
    assert x[0] == pytest.approx(2.0) and x[1] == 0.0 and residual == pytest.approx(0.0, abs=1e-12)


def test_data_against_both_columns_give_zero():
    A = np.abs(np.random.default_rng(1).normal(size=(10, 2)))
    x, residual = nonnegative_lstsq_2(A, -np.ones(10))
    assert np.all(x == 0) and residual == pytest.approx(np.sqrt(10))
