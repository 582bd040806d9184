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


# ----------------------------------------------------------------- supernodes: the merge rules by hand
# ``_amalgamate(parent, fcols, width)``: a child c joins its parent p's step when the merged step has at most
# ``_MAX_WIDTH`` = 100 columns and the zeros it adds, ``fcols[p] + width[p] - fcols[c]``, are at most
# ``_RELAX_COLUMNS`` = 24 or at most ``_RELAX`` = 0.5 times ``merged + fcols[p]``.  Each case below is a
# chain 0 -> 1 -> 2 (or a forest) whose first merge sits just inside or just outside one of these limits;
# the expected tops are worked out by hand from that rule.
@pytest.mark.parametrize("parent, fcols, width, top", [
    # a root first, then a chain: the loop goes on past a root
    ([-1, 2, -1], [0, 1, 0], [1, 1, 1], [0, 2, 2]),
    # _MAX_WIDTH: 50 + 50 = 100 columns merge, 60 + 60 = 120 do not (no zeros either way)
    ([1, -1], [50, 0], [50, 50], [1, 1]),
    ([1, -1], [60, 0], [60, 60], [0, 1]),
    # zeros = 40 + 10 - 10 = 40 > 24 and > 0.5 * (11 + 40): 0 stays alone; 1 -> 2 adds no zeros
    ([1, 2, -1], [10, 40, 0], [1, 10, 40], [0, 2, 2]),
    # _RELAX_COLUMNS: zeros = 24 merge (0.5 * (2 + 24) = 13 would not), zeros = 25 do not
    ([1, 2, -1], [1, 24, 0], [1, 1, 24], [2, 2, 2]),
    ([1, 2, -1], [1, 25, 0], [1, 1, 25], [0, 2, 2]),
    # zeros = 20 <= 24 merge although 20 > 0.5 * (2 + 20) = 11 (the two limits are alternatives)
    ([1, 2, -1], [1, 20, 0], [1, 1, 20], [2, 2, 2]),
    # _RELAX: zeros = 30 = 0.5 * (30 + 30) merge; with one column less 30 > 0.5 * (29 + 30) do not
    ([1, 2, -1], [1, 30, 0], [29, 1, 30], [2, 2, 2]),
    ([1, 2, -1], [1, 30, 0], [28, 1, 30], [0, 2, 2]),
])
def test_amalgamate_merges_on_each_side_of_its_limits(parent, fcols, width, top):
    from mobilitylab.core.linalg import _MAX_WIDTH, _RELAX, _RELAX_COLUMNS, _amalgamate

    assert (_MAX_WIDTH, _RELAX, _RELAX_COLUMNS) == (100, 0.5, 24)      # the values the cases are built on
    out = _amalgamate(parent, fcols, width)
    assert out.tolist() == top and out.dtype.kind == "i"


def test_symbolic_elimination_tree_by_hand():
    """Positions 0..3 of widths 1, 1, 2, 3; the rows of 0 reach {0, 2, 3}, of 1 {1, 2}, of 2 {2}, of 3 {3}.

    0's front is {2, 3} (parent 2, 2 + 3 = 5 columns), 1's is {2} (parent 2, 2 columns), 2 inherits both
    fronts and keeps {3} (parent 3, 3 columns), 3 is the root (no front: 0 columns).
    """
    import scipy.sparse as sps

    from mobilitylab.core.linalg import _symbolic

    S0 = sps.csr_matrix(np.array([[1, 0, 1, 1], [0, 1, 1, 0], [0, 0, 1, 0], [0, 0, 0, 1]], float))
    parent, fcols = _symbolic(S0, [1, 1, 2, 3])
    assert parent == [2, 2, 3, -1] and fcols == [5, 2, 3, 0]


def test_supernodes_of_two_groups_and_of_a_matrix_without_entries():
    import scipy.sparse as sps

    from mobilitylab.core.linalg import supernodes

    g, o = supernodes(sps.csr_matrix(np.array([[1.0, 1.0]])), np.arange(2))     # 0's parent is 1: one step
    assert g.tolist() == [0, 0] and o.tolist() == [0]
    g, o = supernodes(sps.csr_matrix((3, 3)), np.arange(3), order=np.array([2, 0, 1]))   # nothing to merge
    assert g.tolist() == [0, 1, 2] and o.tolist() == [2, 0, 1]                          # the order is kept


def test_one_group_finds_the_tiny_singular_value_that_restricted_pivoting_misses():
    """The 40 x 40 upper triangle with 1 on the diagonal and -1 above it has s_min / s_max = 1.1e-13.

    Column by column (one group each) every pivot is 1, so the elimination says rank 40, the limitation the
    docstring of ``sparse_factor`` names; one group for all columns takes the SVD of the whole block and finds
    rank 39, like the dense SVD (the second method).
    """
    import scipy.sparse as sps

    from mobilitylab.core.linalg import sparse_numerical_rank

    n = 40
    T = np.eye(n) - np.triu(np.ones((n, n)), 1)
    s = np.linalg.svd(T, compute_uv=False)
    assert s[-1] / s[0] < 1e-12 < s[-2] / s[0]
    assert numerical_rank(T) == 39
    M = sps.csr_matrix(T)
    assert sparse_numerical_rank(M, groups=np.zeros(n, int)) == 39
    assert sparse_numerical_rank(M) == 40


def test_whole_float_group_labels_and_orders_are_read_as_integers():
    """Groups and orders are converted to integers (as read from a file, ``2.0`` is group 2)."""
    import scipy.sparse as sps

    from mobilitylab.core.linalg import sparse_factor, supernodes

    path = sps.csr_matrix(np.eye(6) + np.eye(6, k=1))
    for g, o in (supernodes(path, np.arange(6.0)), supernodes(path, np.arange(6), order=np.arange(6.0))):
        assert g.tolist() == [0] * 6 and o.tolist() == [0]
    f = sparse_factor(path, order=np.arange(6.0)[::-1].copy())
    assert [st[0].tolist() for st in f.steps] == [[5], [4], [3], [2], [1], [0]] and f.rank == 6


def test_elimination_order_puts_the_centre_of_a_star_last():
    """Minimum degree: the leaves (degree 1) go before the centre (group 0), for 3 groups and for 6."""
    import scipy.sparse as sps

    from mobilitylab.core.linalg import elimination_order

    for leaves in (2, 5):
        S = np.zeros((leaves, leaves + 1))
        S[:, 0] = 1.0
        S[np.arange(leaves), np.arange(1, leaves + 1)] = 1.0
        o = elimination_order(sps.csr_matrix(S), np.arange(leaves + 1))
        assert sorted(o.tolist()) == list(range(leaves + 1)) and o[-1] == 0


def test_single_threaded_blas_limits_blas_to_one_thread_inside_only():
    threadpoolctl = pytest.importorskip("threadpoolctl")

    from mobilitylab.core.linalg import single_threaded_blas

    def blas_threads():
        return {i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"}

    with threadpoolctl.threadpool_limits(limits=2, user_api="blas"):
        if not blas_threads():
            pytest.skip("no BLAS known to threadpoolctl")
        assert blas_threads() == {2}
        with single_threaded_blas():
            assert blas_threads() == {1}
        assert blas_threads() == {2}


def test_sparse_factor_defaults_no_columns_and_a_group_without_columns():
    import scipy.sparse as sps

    from mobilitylab.core.linalg import sparse_factor

    M = sps.csr_matrix(np.array([[1.0, 2.0, 0.0], [0.0, 0.0, 1.0]]))
    assert sparse_factor(M).pivots == []                                 # pivot_columns is off by default
    assert sorted(sparse_factor(M, pivot_columns=True).pivots) in ([0, 2], [1, 2])
    f = sparse_factor(sps.csr_matrix((3, 0)))                            # no columns: no steps, rank 0
    assert (f.rank, f.nullity, f.steps) == (0, 0, []) and f.null_space().shape == (0, 0)
    # group 1 has no columns and comes last in the order: it still makes its (empty) step
    f = sparse_factor(M, groups=np.array([0, 0, 2]), order=np.array([0, 2, 1]))
    assert [st[0].tolist() for st in f.steps] == [[0, 1], [2], []] and f.rank == 2


@pytest.mark.parametrize("rows, kept", [(5, 2), (4, 3), (3, 2)])
def test_reduce_compresses_the_carried_rows_only_above_one_and_a_half_times_their_columns(rows, kept):
    """A front of ``rows`` x 3 reduced on its first column: ``rows - 1`` rows are carried on 2 columns.

    4 > 1.5 * 2 are compressed to a 2-row triangle; 3 = 1.5 * 2 and 2 are not.  Either way the carried rows
    keep their Gram matrix, which by hand is ``C^T (I - q q^T) C`` (C the later columns, q the unit first
    column): the part of the later columns orthogonal to the eliminated one.
    """
    from mobilitylab.core.linalg import _COMPRESS, _reduce

    assert _COMPRESS == 1.5
    F = np.asfortranarray(np.random.default_rng(rows).normal(size=(rows, 3)))
    for pivot in (False, True):
        (solve, X, free, piv, vals), gen = _reduce(F.copy(order="F"), 1, 1e-12, pivot)
        assert gen.shape == (kept, 2) and free.shape == (1, 0) and vals.shape == (1,)
        q = F[:, 0] / np.linalg.norm(F[:, 0])
        C = F[:, 1:]
        assert np.allclose(gen.T @ gen, C.T @ C - np.outer(C.T @ q, C.T @ q), atol=1e-12)
        assert vals[0] == pytest.approx(np.linalg.norm(F[:, 0]), rel=1e-14)


def test_reduce_without_later_columns_carries_empty_rows_uncompressed():
    from mobilitylab.core.linalg import _reduce

    F = np.asfortranarray([[1.0], [2.0], [2.0]])
    (solve, X, free, piv, vals), gen = _reduce(F, 1, 1e-12, False)
    assert gen.shape == (2, 0) and X.shape == (1, 0)
    assert vals.tolist() == pytest.approx([3.0], rel=1e-15) and solve.shape == (1, 1)


def test_supernodal_factor_follows_the_given_order_of_two_components():
    """Two separate chains of 3 columns: each becomes one step, in the order given."""
    import scipy.sparse as sps

    from mobilitylab.core.linalg import sparse_factor

    M = sps.csr_matrix(np.kron(np.eye(2), np.eye(3) + np.eye(3, k=1)))
    for order, steps in (([0, 1, 2, 3, 4, 5], [[0, 1, 2], [3, 4, 5]]), ([3, 4, 5, 0, 1, 2], [[3, 4, 5], [0, 1, 2]])):
        f = sparse_factor(M, supernodal=True, order=np.array(order))
        assert [st[0].tolist() for st in f.steps] == steps and f.rank == 6
    f = sparse_factor(M, groups=np.arange(6.0))                       # whole float labels are read as ints
    assert f.rank == 6 and len(f.steps) == 6


@pytest.mark.parametrize("scale", [1e-10, 1.0, 1e10])
def test_pass_on_drops_rows_at_the_tolerance_and_empty_columns(scale):
    """Carried rows of norm <= tol are dropped (the row (3, 4) has norm 5: dropped at tol = 5, kept at
    4.999, at any scale), and so are the columns where no row is left; the rows go to the step of the
    first column that still has an entry."""
    from mobilitylab.core.linalg import _pass_on, _Plan

    empty = np.zeros(0, int)
    plan = _Plan(col_of_rank=np.arange(4), pos_of_rank=np.array([0, 1, 2, 3]), start=empty, bounds=empty,
                 indptr=empty, ranks=empty, data=np.zeros(0))
    later = np.array([1, 2, 3])
    gen = scale * np.array([[0.0, 3.0, 4.0]])
    pending: dict = {}
    _pass_on(gen, later, 5.0 * scale, plan, pending)
    assert pending == {}
    _pass_on(gen, later, 4.999 * scale, plan, pending)
    assert list(pending) == [2]                       # column rank 1 is empty: the rows go to position 2
    (cols, rows), = pending[2]
    assert cols.tolist() == [2, 3] and rows.tolist() == [[3.0 * scale, 4.0 * scale]]
    pending = {}
    _pass_on(np.vstack([np.zeros(3), gen[0]]), later, 0.0, plan, pending)     # tol = 0: a zero row is dropped
    (cols, rows), = pending[2]
    assert cols.tolist() == [2, 3] and rows.shape == (1, 2)
    pending = {}
    _pass_on(np.zeros((2, 3)), later, 0.0, plan, pending)                     # nothing left to pass on
    assert pending == {}


def test_norm_estimate_of_matrices_without_rows_or_columns_is_zero():
    import scipy.sparse as sps

    from mobilitylab.core.linalg import sparse_norm_estimate

    assert sparse_norm_estimate(sps.csr_matrix((3, 0))) == 0.0
    assert sparse_norm_estimate(sps.csr_matrix((0, 3))) == 0.0


def test_power_iteration_by_hand():
    """No step: estimate 0 and the start; one step from (2, 0) on diag(3, 1): M^T M x = (18, 0), so the
    estimate is sqrt(18 / 2) = 3 and the vector (1, 0); a start in the null space: the product vanishes, 0."""
    import scipy.sparse as sps

    from mobilitylab.core.linalg import power_iteration

    D = sps.diags([3.0, 1.0]).tocsr()
    est, x = power_iteration(D, np.array([2.0, 0.0]), 0)
    assert est == 0.0 and x.tolist() == [2.0, 0.0]
    est, x = power_iteration(D, np.array([2.0, 0.0]), 1)
    assert est == 3.0 and x.tolist() == [1.0, 0.0]
    est, x = power_iteration(sps.eye(2, format="csr"), np.array([1.0, 0.0]), 5)    # |M^T M x| = 1 each step
    assert est == 1.0 and x.tolist() == [1.0, 0.0]
    est, x = power_iteration(sps.csr_matrix(np.array([[1.0, -1.0]])), np.array([1.0, 1.0]), 5)
    assert est == 0.0 and x.tolist() == [1.0, 1.0]


def test_supernodes_keep_a_group_without_columns_as_its_own_step():
    """Groups 0 and 2 hold the columns, group 1 none and last in the order: three steps, the last empty."""
    import scipy.sparse as sps

    from mobilitylab.core.linalg import supernodes

    M = sps.csr_matrix(np.array([[1.0, 2.0, 0.0], [0.0, 0.0, 1.0]]))
    g, o = supernodes(M, np.array([0, 0, 2]), order=np.array([0, 2, 1]))
    assert g.tolist() == [0, 0, 1] and o.tolist() == [0, 1, 2]


def test_sparse_norm_estimate_is_seeded_and_a_lower_bound_when_the_power_steps_have_not_converged():
    """s = (1, 0.99, 0.5): 40 power steps leave a visible error (0.99^80 = 0.45), so the estimate depends on
    the start; the seeded start makes it the same on every call, between 0.99 and s_max = 1."""
    import scipy.sparse as sps

    from mobilitylab.core.linalg import sparse_norm_estimate

    M = sps.csr_matrix(_with_singular_values([1.0, 0.99, 0.5], seed=5, shape=(6, 5)))
    cols = np.sqrt((M.toarray() ** 2).sum(axis=0)).max()
    est = sparse_norm_estimate(M)
    assert cols < 0.99 <= est <= 1.0 + 1e-15 and est < 1.0 - 1e-9     # the power steps, not converged
    assert all(sparse_norm_estimate(M) == est for _ in range(3))


def test_elimination_order_keeps_one_or_two_groups_as_given():
    """Up to two groups no order makes fill, so none is computed (SuperLU would put the pair (0, 1) as 1, 0)."""
    import scipy.sparse as sps

    from mobilitylab.core.linalg import elimination_order

    pair = sps.csr_matrix(np.array([[1.0, 1.0], [0.0, 1.0]]))
    assert elimination_order(pair, np.arange(2)).tolist() == [0, 1]
    assert elimination_order(pair, np.zeros(2, int)).tolist() == [0]
