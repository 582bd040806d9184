"""mobilitylab.core.linalg: the one numerical rank, its tolerance on both sides, unit()."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mobilitylab.core.linalg import DEFAULT_RTOL, numerical_rank, unit


def _with_singular_values(s, seed=0, shape=None):
    """A matrix with exactly the singular values ``s`` (random orthogonal factors)."""
    rng = np.random.default_rng(seed)
    k = len(s)
    rows, cols = shape or (k + 2, k + 1)
    U = np.linalg.qr(rng.normal(size=(rows, rows)))[0][:, :k]
    V = np.linalg.qr(rng.normal(size=(cols, cols)))[0][:, :k]
    return U @ np.diag(s) @ V.T


@pytest.mark.parametrize("scale", [1e-200, 1e-8, 1.0, 1e8, 1e200])
def test_default_cut_off_on_both_sides_and_relative(scale):
    """Singular value ratios 3e-9 (kept) and 3e-10 (dropped) around rtol = 1e-9, at any scale."""
    assert numerical_rank(scale * _with_singular_values([1.0, 0.5, 3e-9])) == 3
    assert numerical_rank(scale * _with_singular_values([1.0, 0.5, 3e-10])) == 2
    assert numerical_rank(scale * _with_singular_values([1.0, 0.5, 3e-9]), rtol=1e-8) == 2
    assert numerical_rank(scale * _with_singular_values([1.0, 0.5, 3e-10]), rtol=1e-10) == 3


def test_the_default_tolerance_decides_like_the_documented_value():
    """Not only the constant: a ratio of 1e-6 (well-typed six-digit geometry) is a real rank."""
    assert DEFAULT_RTOL == 1e-9
    assert numerical_rank(np.diag([1.0, 1e-6])) == 2          # DEFAULT_RTOL = 1e-3 would drop it
    assert numerical_rank(np.diag([1.0, 1e-12])) == 1         # DEFAULT_RTOL = 1e-15 would keep it
    assert numerical_rank(np.diag([1.0, 1e-6]), DEFAULT_RTOL) == numerical_rank(np.diag([1.0, 1e-6]))


def test_a_value_at_the_cut_off_is_dropped():
    """``s > rtol * s_max``: equality does not count."""
    assert numerical_rank(np.diag([1.0, 0.25]), rtol=0.25) == 1
    assert numerical_rank(np.diag([1.0, 0.25]), rtol=0.2499) == 2
    assert numerical_rank(np.diag([4.0, 1.0]), rtol=0.25) == 1


def test_empty_and_zero_matrices():
    assert numerical_rank(np.zeros((0, 4))) == 0
    assert numerical_rank(np.zeros((4, 0))) == 0
    assert numerical_rank(np.zeros((3, 2))) == 0
    assert numerical_rank([[0.0]]) == 0
    assert numerical_rank([[2.0]]) == 1
    assert numerical_rank([[1, 2], [2, 4]]) == 1               # lists of ints are accepted
    assert isinstance(numerical_rank(np.eye(3)), int)


@given(st.integers(1, 6), st.integers(1, 6), st.integers(0, 6), st.integers(0, 10_000))
def test_rank_of_a_product_of_known_rank(rows, cols, r, seed):
    """A random rows x r times r x cols product has rank min(r, rows, cols) (second method: the factors)."""
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(rows, r)) @ rng.normal(size=(r, cols))
    assert numerical_rank(M) == min(r, rows, cols)
    assert numerical_rank(M.T) == min(r, rows, cols)


@pytest.mark.parametrize("v, expected", [([3.0, 4.0], [0.6, 0.8]), ([0.0, 0.0, -2.0], [0.0, 0.0, -1.0]),
                                         ([1e-100, 0.0], [1.0, 0.0]), ([1e100, 1e100], [2 ** -0.5, 2 ** -0.5])])
def test_unit(v, expected):
    u = unit(np.array(v))
    assert np.allclose(u, expected, rtol=1e-15, atol=0)
    assert np.linalg.norm(u) == pytest.approx(1.0, abs=1e-15)
