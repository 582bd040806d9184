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


def test_numbers_convertible_to_float_are_accepted():
    from fractions import Fraction

    assert numerical_rank([[Fraction(1, 2), Fraction(1)], [Fraction(1), Fraction(2)]]) == 1
    assert numerical_rank([[True, False], [False, True]]) == 2


@pytest.mark.parametrize("scale", [1e-100, 1.0, 1e100])
def test_rank_and_null_space_on_both_sides_of_the_cut_off(scale):
    from mobilitylab.core.linalg import null_space, rank_and_null_space

    for small, rank in ((3e-9, 3), (3e-10, 2)):
        M = scale * _with_singular_values([1.0, 0.5, small], seed=2, shape=(5, 4))
        r, N, s = rank_and_null_space(M)
        assert r == rank == numerical_rank(M)
        assert N.shape == (4 - rank, 4)
        assert np.allclose(N @ N.T, np.eye(4 - rank), atol=1e-12)
        assert np.linalg.norm(M @ N.T) <= 1e-9 * scale
        assert np.allclose(s, scale * np.array([1.0, 0.5, small, 0.0]), rtol=1e-6, atol=1e-15 * scale)
        assert np.allclose(null_space(M), N)
    assert rank_and_null_space(np.zeros((2, 3)))[0] == 0 and rank_and_null_space(np.zeros((2, 3)))[1].shape == (3, 3)
    assert rank_and_null_space(np.eye(3), rtol=2.0)[0] == 0
    assert rank_and_null_space([1.0, 2.0])[1].shape == (1, 2)       # a vector is one row


@pytest.mark.parametrize("scale", [1e-30, 1.0, 1e30, 1e100])   # 1e100: the norm estimate must not overflow
def test_sparse_rank_on_both_sides_of_the_cut_off(scale):
    import scipy.sparse as sps

    from mobilitylab.core.linalg import sparse_factor, sparse_norm_estimate, sparse_numerical_rank

    for small, rank in ((3e-9, 3), (3e-10, 2)):
        M = sps.csr_matrix(scale * _with_singular_values([1.0, 0.5, small], seed=3, shape=(6, 5)))
        assert sparse_numerical_rank(M) == rank == numerical_rank(M.toarray())
        f = sparse_factor(M)
        assert f.rank == rank and f.nullity == 5 - rank and f.shape == (6, 5)
        assert f.tol == pytest.approx(1e-9 * sparse_norm_estimate(M))
        Z = f.null_space()
        assert Z.shape == (5, 5 - rank) and np.linalg.norm(M @ Z) <= 1e-8 * scale * np.linalg.norm(Z)
    M = sps.csr_matrix(scale * _with_singular_values([1.0, 0.5, 3e-9], seed=3, shape=(6, 5)))
    assert sparse_numerical_rank(M, rtol=1e-8) == 2 and sparse_numerical_rank(M, rtol=1e-10) == 3


def test_sparse_norm_estimate_is_close_to_the_largest_singular_value():
    import scipy.sparse as sps

    from mobilitylab.core.linalg import sparse_norm_estimate

    rng = np.random.default_rng(1)
    for _ in range(5):
        A = sps.random(30, 20, density=0.2, random_state=rng)
        smax = np.linalg.svd(A.toarray(), compute_uv=False)[0]
        est = sparse_norm_estimate(A)
        assert 0.95 * smax <= est <= smax * (1 + 1e-12)
    assert sparse_norm_estimate(sps.csr_matrix((3, 3))) == 0.0


def test_rank_and_null_space_edges():
    from fractions import Fraction

    from mobilitylab.core.linalg import null_space, rank_and_null_space

    r, N, s = rank_and_null_space(np.zeros((0, 3)))           # no equations: everything is free
    assert r == 0 and np.allclose(N, np.eye(3)) and s.size == 0
    assert rank_and_null_space(np.diag([1.0, 0.25]), rtol=0.25)[0] == 1      # equality does not count
    assert rank_and_null_space(np.diag([1.0, 0.25]), rtol=0.2499)[0] == 2
    assert rank_and_null_space([[Fraction(1), Fraction(2)], [Fraction(2), Fraction(4)]])[0] == 1
    M = np.diag([1.0, 3e-9])
    assert null_space(M).shape == (0, 2) and null_space(M, rtol=1e-8).shape == (1, 2)


def test_unit_of_fractions_is_a_float_vector():
    from fractions import Fraction

    u = unit([Fraction(3), Fraction(4)])
    assert u.dtype == np.float64 and u.tolist() == [0.6, 0.8]


def test_sparse_zero_column_is_not_a_pivot_even_at_rtol_zero():
    """rtol = 0: a singular value exactly 0 (a column of zeros in a group) is not counted (``>``, not ``>=``)."""
    import scipy.sparse as sps

    from mobilitylab.core.linalg import sparse_factor

    M = sps.csr_matrix(np.array([[1.0, 0.0], [2.0, 0.0], [0.0, 0.0]]))
    for pivot in (False, True):
        f = sparse_factor(M, np.array([0, 0]), rtol=0.0, pivot_columns=pivot)
        assert (f.rank, f.tol) == (1, 0.0)
        assert np.allclose(np.abs(f.null_space().ravel()), [0.0, 1.0])


def test_sparse_factor_follows_the_given_order():
    import scipy.sparse as sps

    from mobilitylab.core.linalg import sparse_factor

    f = sparse_factor(sps.csr_matrix(np.eye(4)), order=np.array([3, 1, 0, 2]))
    assert [st[0].tolist() for st in f.steps] == [[3], [1], [0], [2]] and f.rank == 4


def test_null_vectors_are_the_chosen_columns_of_the_null_space():
    """All ids at once and one at a time, on random sparse matrices; the basis checked against the SVD's rank."""
    import scipy.sparse as sps

    from mobilitylab.core.linalg import sparse_factor

    checked = 0
    for seed in range(6):
        rng = np.random.default_rng(seed)
        A = sps.random(12, 18, density=0.2, random_state=rng).toarray()
        A[:, -1] = A[:, 0] + A[:, 1]
        f = sparse_factor(sps.csr_matrix(A), rng.integers(0, 6, size=18), pivot_columns=bool(seed % 2),
                          supernodal=seed >= 3)
        k = 18 - numerical_rank(A)
        assert f.nullity == k
        N = f.null_vectors(np.arange(k))
        assert np.abs(A @ N).max() < 1e-10 and numerical_rank(N) == k
        assert np.allclose(N, f.null_space())
        for i in (0, k - 1):
            assert np.allclose(f.null_vectors([i])[:, 0], N[:, i])
        checked += 1
    assert checked == 6


def test_elimination_order_and_supernodes_edges():
    """No columns at all; a matrix whose last row is empty (the row count must come from the matrix)."""
    import scipy.sparse as sps

    from mobilitylab.core.linalg import elimination_order, supernodes

    empty = sps.csr_matrix((0, 0))
    assert elimination_order(empty, np.zeros(0, int)).tolist() == []
    g, o = supernodes(empty, np.zeros(0, int))
    assert g.tolist() == [] and o.tolist() == []
    path = sps.csr_matrix(np.vstack([np.eye(6) + np.eye(6, k=1), np.zeros(6)]))
    g, o = supernodes(path, np.arange(6))
    assert g.tolist() == [0] * 6 and o.tolist() == [0]
