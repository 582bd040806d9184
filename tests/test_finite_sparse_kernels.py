"""Kernels of the sparse path (:mod:`mobilitylab.analysis.finite._sparse`) on small matrices built by hand.

``SparseJacobian`` is built with no body velocities (``nxi = 0``): the incidence form is then ``J`` itself
(no tree rows), the weighted normal matrix is ``J^T J`` and the bordered factorisation solves
``(J^T J + Mt^T Mt) y = g`` exactly, so every result has a dense reference (``numpy.linalg``).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from finite_mechanisms import hand_jacobian

from mobilitylab.analysis.finite._sparse import (
    _Permuted,
    min_norm_lstsq,
    smallest_singular_estimate,
)


def _sample(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A sparse 5 x 4 ``J`` (full column rank) and a 2 x 4 border with entries larger than ``J^T J``'s."""
    rng = np.random.default_rng(seed)
    Jd = np.zeros((5, 4))
    Jd[[0, 1, 2, 3, 4, 0], [0, 1, 2, 3, 0, 3]] = rng.uniform(1.0, 2.0, 6)
    Mt = 10.0 * rng.uniform(1.0, 2.0, (2, 4))
    return Jd, Mt


def _normal_solve(Jd: np.ndarray, Mt: np.ndarray, g: np.ndarray) -> np.ndarray:
    return np.linalg.solve(Jd.T @ Jd + Mt.T @ Mt, g)


def test_factor_is_cached_for_the_same_border_and_renewed_for_another():
    Jd, Mt = _sample(1)
    J = hand_jacobian(Jd)
    lu = J.factor(Mt)
    assert J.factor(Mt) is lu
    Mt2 = Mt[::-1] * 0.5                      # another border of as many rows
    g = np.array([1.0, -2.0, 0.5, 3.0])
    got = J.normal_inverse(Mt2, g)
    assert J.factor(Mt2) is not lu
    np.testing.assert_allclose(got, _normal_solve(Jd, Mt2, g), rtol=1e-10, atol=0)
    assert not np.allclose(got, _normal_solve(Jd, Mt, g), rtol=1e-3)


def test_factor_without_border_is_the_normal_matrix():
    Jd, _ = _sample(2)
    J = hand_jacobian(Jd)
    Mt = np.zeros((0, 4))
    lu = J.factor(Mt)
    assert lu.shape == (4, 4)
    g = np.array([0.3, 1.0, -1.0, 2.0])
    np.testing.assert_allclose(J.normal_inverse(Mt, g), np.linalg.solve(Jd.T @ Jd, g), rtol=1e-10, atol=0)


def test_lstsq_matches_dense_lstsq_of_the_stacked_system():
    Jd, Mt = _sample(3)
    J = hand_jacobian(Jd)
    a = np.array([1.0, 0.0, -1.0, 2.0, 0.5])
    c = np.array([0.25, -0.75])
    want = np.linalg.lstsq(np.vstack([Jd, Mt]), np.concatenate([a, c]), rcond=None)[0]
    np.testing.assert_allclose(J.lstsq(Mt, a, c), want, rtol=1e-9, atol=1e-12)


def test_factor_ordering_is_symmetric_and_stored_per_pattern():
    Jd, Mt = _sample(4)
    owner = SimpleNamespace(_perm={}, _power=None)
    J = hand_jacobian(Jd, owner)
    J.factor(Mt)
    assert list(owner._perm) == [(6, 24)]      # K is 6 x 6: 16 entries of J^T J, 2 x 8 of the border, 2 of -I
    ir, ic = owner._perm[(6, 24)]
    assert sorted(ir) == list(range(6))
    np.testing.assert_array_equal(ir, ic)      # diagonal pivots in the minimum-degree order: K[ir][:, ir]
    # the same pattern with other values reuses the stored ordering, refactored in natural order
    J2 = hand_jacobian(2.0 * Jd, owner)
    lu2 = J2.factor(Mt)
    assert isinstance(lu2, _Permuted)
    assert lu2.ir is ir and lu2.ic is ic
    np.testing.assert_array_equal(lu2.lu.perm_c, np.arange(6))
    np.testing.assert_array_equal(lu2.lu.perm_r, np.arange(6))
    g = np.array([1.0, 2.0, 3.0, 4.0])
    np.testing.assert_allclose(J2.normal_inverse(Mt, g), _normal_solve(2.0 * Jd, Mt, g), rtol=1e-10, atol=0)


def test_permuted_factor_uses_its_row_and_column_orders():
    Jd, Mt = _sample(5)
    owner = SimpleNamespace(_perm={}, _power=None)
    rng = np.random.default_rng(5)
    ir, ic = rng.permutation(6), rng.permutation(6)
    assert not np.array_equal(ir, ic)
    owner._perm[(6, 24)] = (ir, ic)            # a stored (unsymmetric) ordering for the pattern
    J = hand_jacobian(Jd, owner)
    g = np.array([-1.0, 0.5, 2.0, 1.0])
    np.testing.assert_allclose(J.normal_inverse(Mt, g), _normal_solve(Jd, Mt, g), rtol=1e-9, atol=0)


def _svd_min(G: np.ndarray) -> float:
    return float(np.linalg.svd(G, compute_uv=False)[-1])


def test_smallest_singular_estimate_is_from_above_and_close():
    # s = 0.5, 3, 4 and the border row 0.5 e_1: [J; Zt] has s_min = sqrt(0.25 + 0.25); |J v| < 1 < ...
    Jd = np.diag([0.5, 3.0, 4.0])
    Zt = np.array([[0.5, 0.0, 0.0]])
    s = _svd_min(np.vstack([Jd, Zt]))
    assert s == pytest.approx(np.sqrt(0.5), rel=1e-12)
    est = smallest_singular_estimate(hand_jacobian(Jd), Zt, seed=3)
    assert s * (1 - 1e-12) <= est <= s * (1 + 1e-3)


def test_smallest_singular_estimate_without_border():
    Jd = np.array([[0.5, 0.0], [0.0, 3.0], [0.0, 0.0]])
    est = smallest_singular_estimate(hand_jacobian(Jd), np.zeros((0, 2)), seed=0)
    assert 0.5 * (1 - 1e-12) <= est <= 0.5 * (1 + 1e-3)


def test_smallest_singular_estimate_finds_a_vector_orthogonal_to_the_constant_start():
    # the smallest singular vector (1, -1)/sqrt(2) is orthogonal to (1, 1): a random start sees it
    Q = np.array([[1.0, 1.0], [1.0, -1.0]]) / np.sqrt(2.0)
    Jd = np.diag([3.0, 0.2]) @ Q.T
    s = _svd_min(Jd)
    assert s == pytest.approx(0.2, rel=1e-12)
    est = smallest_singular_estimate(hand_jacobian(Jd), np.zeros((0, 2)), seed=0)
    assert s * (1 - 1e-12) <= est <= s * (1 + 1e-3)


def test_smallest_singular_estimate_is_reproducible_for_a_seed():
    # close singular values: four steps do not converge, so the estimate depends on the start
    rng = np.random.default_rng(11)
    Jd = np.diag([1.0, 1.05, 1.1, 1.15, 1.2, 1.25]) @ np.linalg.qr(rng.standard_normal((6, 6)))[0]
    Zt = np.zeros((0, 6))
    e1 = smallest_singular_estimate(hand_jacobian(Jd), Zt, seed=2)
    e2 = smallest_singular_estimate(hand_jacobian(Jd), Zt, seed=2)
    assert 1.0 <= e1 <= 1.25
    assert e1 == e2


def test_smallest_singular_estimate_of_the_identity_is_one():
    # every iterate has norm exactly 1: no early exit
    assert smallest_singular_estimate(hand_jacobian(np.eye(1)), np.zeros((0, 1))) == pytest.approx(1.0, rel=1e-14)


def test_smallest_singular_estimate_is_zero_when_the_inverse_overflows():
    # J^T J = 1e-320 (subnormal): its inverse is inf, the system is numerically singular
    est = smallest_singular_estimate(hand_jacobian(np.array([[1e-160]])), np.zeros((0, 1)))
    assert est == 0.0


def _rank_deficient() -> tuple[np.ndarray, np.ndarray]:
    """A 4 x 5 sparse ``J`` of rank 3 (row 4 = row 1 + row 2) and an orthonormal basis of its null space."""
    Jd = np.array([
        [1.0, 2.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, -1.0, 0.0, 3.0],
        [0.0, 0.0, 0.0, 2.0, 1.0],
        [1.0, 3.0, -1.0, 0.0, 3.0],
    ])
    U, S, Vt = np.linalg.svd(Jd)
    assert S[2] > 0.5 and S[3] < 1e-12
    return Jd, Vt[3:].T


def test_min_norm_lstsq_on_a_fresh_jacobian_matches_dense_lstsq():
    Jd, Z = _rank_deficient()
    s = np.array([1.0, -1.0, 2.0, 0.5])
    want = np.linalg.lstsq(Jd, s, rcond=None)[0]
    J = hand_jacobian(Jd)
    got = min_norm_lstsq(J, Z, s)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-10)
    assert np.abs(Z.T @ got).max() < 1e-10
    assert J._lu[0].shape == (2, 5)             # factored with the border Z^T


def test_min_norm_lstsq_reuses_a_factorisation_with_as_many_border_rows():
    Jd, Z = _rank_deficient()
    s = np.array([0.0, 2.0, 1.0, -1.0])
    want = np.linalg.lstsq(Jd, s, rcond=None)[0]
    J = hand_jacobian(Jd)
    B = np.array([[1.0, 0.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 1.0, 0.0]])   # 2 rows, as Z^T
    lu = J.factor(B)
    got = min_norm_lstsq(J, Z, s)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-10)
    assert J._lu[0] is B and J._lu[1] is lu


def test_min_norm_lstsq_refactors_when_the_border_has_other_rows():
    Jd, Z = _rank_deficient()
    s = np.array([1.0, 1.0, 1.0, 1.0])
    want = np.linalg.lstsq(Jd, s, rcond=None)[0]
    J = hand_jacobian(Jd)
    B = np.array([[1.0, 0.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 1.0, 0.0], [0.0, 0.0, 1.0, 0.0, 0.0]])  # 3 rows
    J.factor(B)
    got = min_norm_lstsq(J, Z, s)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-10)
    assert J._lu[0].shape == (2, 5)


def test_factor_of_a_tree_pattern_has_no_fill():
    # rows e_0 and (e_i, e_parent(i)) of a binary tree: J^T J has the tree's graph, and a minimum-degree
    # order eliminates leaves first, so L + U hold exactly the entries of K plus the unit diagonal of L
    rng = np.random.default_rng(8)
    n = 12
    Jd = np.zeros((n, n))
    Jd[0, 0] = 1.0
    for i in range(1, n):
        Jd[i, i], Jd[i, (i - 1) // 2] = rng.uniform(1.0, 2.0, 2)
    J = hand_jacobian(Jd)
    lu = J.factor(np.zeros((0, n)))
    nnz_K = n + 2 * (n - 1)
    assert lu.L.nnz + lu.U.nnz == nnz_K + n
    assert lu.nnz == nnz_K + n                  # and no padded (relaxed) supernodes
    g = np.arange(1.0, n + 1)
    np.testing.assert_allclose(J.normal_inverse(np.zeros((0, n)), g), np.linalg.solve(Jd.T @ Jd, g),
                               rtol=1e-9, atol=0)
