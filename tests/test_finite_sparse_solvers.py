"""The rank decision and the solvers of the sparse path (:mod:`mobilitylab.analysis.finite._sparse`).

``rank_null`` on small matrices with a known spectrum, a singular value just below or just above the
cut-off ``rtol * s_max`` (the reference: numpy's SVD and its rule ``s > rtol * s_max``); the ``s_max``
estimate and its warm start; the preconditioned conjugate gradients ``_pcg`` on 2 x 2 systems solved by
hand; and the methods of ``SparseScaled`` (rank, forms, steps, ``prime``) on small mechanisms, against
numpy's dense ``lstsq`` on ``J.J.toarray()`` and finite differences.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
import scipy.sparse as sps
from finite_mechanisms import change_point_fourbar, generic_fourbar, hand_jacobian

import mobilitylab.analysis.finite as finite
from mobilitylab.analysis.finite import LoopModel
from mobilitylab.analysis.finite import _sparse as sp
from mobilitylab.analysis.finite._sparse import SparseJacobian, SparseScaled, _pcg, _smax_estimate, rank_null
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.linalg import sparse_norm_estimate
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build


def _spectrum(s: list[float], seed: int, m: int = 5, columns: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """An ``m x n`` matrix with the singular values ``s`` (``n = len(s)``) and its right singular vectors
    (random, or with ``columns`` a permutation: orthogonal columns of the norms ``s``, which the
    column-by-column elimination of ``sparse_factor`` separates exactly)."""
    rng = np.random.default_rng(seed)
    n = len(s)
    U = np.linalg.qr(rng.standard_normal((m, m)))[0][:, :n]
    V = np.eye(n)[:, rng.permutation(n)] if columns else np.linalg.qr(rng.standard_normal((n, n)))[0]
    return U @ np.diag(s) @ V.T, V


def _svd_rank(Jd: np.ndarray, rtol: float) -> int:
    s = np.linalg.svd(Jd, compute_uv=False)
    return int(np.sum(s > rtol * s[0]))


def _check_null(Jd: np.ndarray, N: np.ndarray, bound: float) -> None:
    np.testing.assert_allclose(N.T @ N, np.eye(N.shape[1]), rtol=0, atol=1e-12)
    if N.shape[1]:
        assert np.linalg.norm(Jd @ N, 2) <= bound


# ---------------------------------------------------------------- rank_null


@pytest.mark.parametrize("scale", [1e3, 0.25])
@pytest.mark.parametrize("side, want", [(0.9, 3), (1.1, 4)])
def test_rank_near_the_cut_off_matches_the_svd_at_any_scale(scale, side, want):
    # singular values scale * (2, 1.5, 1, sigma), sigma just below or above the cut-off rtol * s_max
    rtol = 1e-6
    cut = rtol * 2.0 * scale
    Jd, V = _spectrum([2.0 * scale, 1.5 * scale, scale, side * cut], seed=1, columns=True)
    assert _svd_rank(Jd, rtol) == want
    rng = np.random.default_rng(2)
    # the right guess (the smallest direction, if it is below the cut-off): the two bordered tests decide
    hint = V[:, want:]
    rank, N, how = rank_null(hand_jacobian(Jd), hint, rtol)
    assert (rank, how) == (want, "bordered")
    assert N.shape == (4, 4 - want)
    _check_null(Jd, N, cut)
    # no flex guessed
    rank, N, how = rank_null(hand_jacobian(Jd), np.zeros((4, 0)), rtol)
    assert (rank, how) == (want, "bordered" if want == 4 else "elimination")
    _check_null(Jd, N, cut)
    # one flex too many: the elimination decides, with the same rtol
    hint = np.linalg.qr(rng.standard_normal((4, 5 - want)))[0]
    rank, N, how = rank_null(hand_jacobian(Jd), hint, rtol)
    assert (rank, how) == (want, "elimination")
    assert N.shape == (4, 4 - want)
    _check_null(Jd, N, cut)


def test_the_bordered_test_bounds_the_spectral_norm_of_J_Z_not_its_frobenius_norm():
    # two singular values at 0.8 of the cut-off: |J Z|_2 = 0.8 tol passes, |J Z|_F = 1.13 tol would not
    rtol = 1e-3
    c = 0.8 * rtol * 2.0
    Jd, V = _spectrum([2.0, 1.5, c, c], seed=3)
    assert _svd_rank(Jd, rtol) == 2
    R = np.array([[0.6, -0.8], [0.8, 0.6]])          # any frame of the two small directions
    rank, N, how = rank_null(hand_jacobian(Jd), V[:, 2:] @ R, rtol)
    assert (rank, how) == (2, "bordered")
    assert np.linalg.norm(Jd @ N, 2) == pytest.approx(c, rel=1e-6)
    assert np.linalg.norm(Jd @ N) > rtol * 2.0


def test_a_flex_exactly_at_the_cut_off_counts_as_a_flex():
    # J = diag(1, 1/2), rtol = 1/2: s_2 = rtol * s_max exactly, which the dense rule (s > tol) does not count
    Jd = np.diag([1.0, 0.5])
    assert _svd_rank(Jd, 0.5) == 1
    rank, N, how = rank_null(hand_jacobian(Jd), np.array([[0.0], [1.0]]), 0.5)
    assert (rank, how) == (1, "bordered")            # |J Z| = 1/2 <= tol = 1/2
    np.testing.assert_allclose(np.abs(N[:, 0]), [0.0, 1.0], rtol=0, atol=1e-15)
    # just above the cut-off it is rank 2, decided with no flex
    assert _svd_rank(Jd, 0.49) == 2
    assert rank_null(hand_jacobian(Jd), np.zeros((2, 0)), 0.49)[::2] == (2, "bordered")


def test_a_smallest_singular_value_exactly_at_the_cut_off_is_not_above_it():
    # J = (3, 4)^T: s = 5 = s_max; at rtol = 1 the cut-off is 5 and nothing exceeds it, the rank is 0
    Jd = np.array([[3.0], [4.0]])
    assert _svd_rank(Jd, 1.0) == 0
    rank, N, how = rank_null(hand_jacobian(Jd), np.zeros((1, 0)), 1.0)
    assert (rank, how) == (0, "elimination")          # the estimate 5 is not > 5
    np.testing.assert_allclose(np.abs(N), [[1.0]], rtol=0, atol=0)
    assert rank_null(hand_jacobian(Jd), np.zeros((1, 0)), 0.99)[::2] == (1, "bordered")


def test_rank_null_passes_its_seed_to_the_smallest_singular_estimate(monkeypatch):
    seeds = []
    real = sp.smallest_singular_estimate

    def spy(J, Zt, seed=0):
        seeds.append(seed)
        return real(J, Zt, seed)

    monkeypatch.setattr(sp, "smallest_singular_estimate", spy)
    Jd, V = _spectrum([2.0, 1.0, 0.5, 0.0], seed=4)
    assert rank_null(hand_jacobian(Jd), V[:, 3:], 1e-9, seed=5)[::2] == (3, "bordered")
    assert seeds == [5]


# ---------------------------------------------------------------- _smax_estimate

ROW = np.array([[1.0, 1.0], [0.0, 0.0]])    # s_max = sqrt 2 along (1, 1); column norms 1, row norms sqrt 2, 0


def test_smax_estimate_starts_from_the_previous_dominant_vector():
    J = hand_jacobian(ROW, power=np.array([1.0, 1.0]) / np.sqrt(2.0))
    assert _smax_estimate(J) == pytest.approx(np.sqrt(2.0), rel=1e-15)
    v = J.owner._power                                # the last power iterate is kept for the next estimate
    assert v.shape == (2,)
    np.testing.assert_allclose(np.abs(v), [2 ** -0.5, 2 ** -0.5], rtol=1e-15)


def test_smax_estimate_from_a_null_vector_falls_back_to_the_largest_column_norm():
    # the warm power step vanishes (J v = 0): no seeded estimate is redone, the bound is the column norm 1
    J = hand_jacobian(ROW, power=np.array([1.0, -1.0]) / np.sqrt(2.0))
    assert _smax_estimate(J) == 1.0
    # without a warm vector (or with one of another length) the seeded estimate finds sqrt 2
    assert _smax_estimate(hand_jacobian(ROW)) == pytest.approx(np.sqrt(2.0), rel=1e-15)
    assert _smax_estimate(hand_jacobian(ROW, power=np.ones(3))) == pytest.approx(np.sqrt(2.0), rel=1e-15)


def test_smax_estimate_of_a_small_matrix_is_not_lifted_to_one():
    assert _smax_estimate(hand_jacobian(np.diag([0.5, 0.25]))) == 0.5
    assert _smax_estimate(hand_jacobian(np.diag([0.5, 0.25]), power=np.array([0.0, 1.0]))) == 0.5   # column norm


def test_the_first_smax_estimate_is_the_seeded_forty_step_one():
    # close top singular values: eight power steps reach 0.988, the seeded estimate 0.9996
    Jd, _ = _spectrum([1.0, 0.97, 0.94, 0.5, 0.3, 0.1], seed=0, m=6)
    J = hand_jacobian(Jd)
    est = _smax_estimate(J)
    assert est >= sparse_norm_estimate(sps.csr_matrix(Jd))
    assert 0.999 <= est <= 1.0


def test_smax_estimate_is_reproducible_with_its_warm_vector():
    Jd, _ = _spectrum([1.0, 0.97, 0.94, 0.5, 0.3, 0.1], seed=0, m=6)
    J1, J2 = hand_jacobian(Jd), hand_jacobian(Jd)
    assert _smax_estimate(J1) == _smax_estimate(J2)
    np.testing.assert_array_equal(J1.owner._power, J2.owner._power)


def test_a_jacobian_without_variables_has_rank_zero():
    J = hand_jacobian(np.zeros((3, 0)))
    assert _smax_estimate(J) == 0.0
    rank, N, how = rank_null(J, np.zeros((0, 0)), 1e-9)
    assert (rank, N.shape, how) == (0, (0, 0), "elimination")


# ---------------------------------------------------------------- _pcg

A2 = np.array([[2.0, 1.0], [1.0, 2.0]])


def ONE(g: np.ndarray) -> np.ndarray:
    """The identity (as operator or preconditioner)."""
    return g


def test_pcg_solves_a_right_hand_side_of_norm_one():
    x = _pcg(lambda y: A2 @ y, np.array([1.0, 0.0]), ONE, np.zeros(2), 1e-13, 10)
    np.testing.assert_allclose(x, [2.0 / 3.0, -1.0 / 3.0], rtol=1e-13)


def test_pcg_returns_the_start_when_its_residual_is_within_rtol_b():
    # A = I, b = e1, start e1 / 2: |r| = 1/2 = rtol |b| exactly at rtol = 1/2
    eye = ONE
    b = np.array([1.0, 0.0])
    np.testing.assert_array_equal(_pcg(eye, b, ONE, 0.5 * b, 0.5, 10), 0.5 * b)
    np.testing.assert_allclose(_pcg(eye, b, ONE, 0.5 * b, 0.49, 10), b, rtol=1e-15)
    # the bound is relative to |b| = 4: |r| = 0.1 <= 0.05 * 4
    b = np.array([4.0, 0.0])
    np.testing.assert_array_equal(_pcg(eye, b, ONE, np.array([3.9, 0.0]), 0.05, 10), [3.9, 0.0])
    np.testing.assert_allclose(_pcg(eye, b, ONE, np.array([3.9, 0.0]), 0.02, 10), b, rtol=1e-15)


def test_pcg_stops_when_an_iterate_reaches_rtol_b():
    # one step from 0: x = (1/2, 0), r = (0, -1/2), |r| = 1/2 = rtol |b| at rtol = 1/2
    b = np.array([1.0, 0.0])
    np.testing.assert_array_equal(_pcg(lambda y: A2 @ y, b, ONE, np.zeros(2), 0.5, 10), [0.5, 0.0])
    np.testing.assert_allclose(_pcg(lambda y: A2 @ y, b, ONE, np.zeros(2), 0.49, 10), [2 / 3, -1 / 3], rtol=1e-14)


def test_pcg_stops_on_a_direction_without_curvature():
    # op = diag(1, 0), b = e2 in its null space: p = e2, p^T A p = 0, the start is returned
    def op(y: np.ndarray) -> np.ndarray:
        return np.array([y[0], 0.0])

    x = _pcg(op, np.array([0.0, 1.0]), ONE, np.zeros(2), 1e-13, 10)
    np.testing.assert_array_equal(x, [0.0, 0.0])
    # b = (1, 1): one step to (2, 2), then the direction (0, 2) has no curvature
    np.testing.assert_allclose(_pcg(op, np.array([1.0, 1.0]), ONE, np.zeros(2), 1e-13, 10), [2.0, 2.0],
                               rtol=1e-15)


# ---------------------------------------------------------------- SparseScaled

RTOL = 1e-9


def _scaled(mechanism: Mechanism) -> tuple[SparseScaled, SparseJacobian, np.ndarray]:
    sm = SparseScaled(LoopModel(mechanism))
    J0 = sm.eval(np.zeros(sm.model.nvars))[1]
    return sm, J0, J0.J.toarray()


def _svd_null(Jd: np.ndarray) -> np.ndarray:
    return np.linalg.svd(Jd)[2][_svd_rank(Jd, RTOL):].T


def test_scaled_rank_uses_the_given_hint_and_keeps_the_nullity():
    sm, J0, Jd = _scaled(generic_fourbar())
    assert sm.flexes0 is None and sm.nullity == 0
    hint = np.linalg.qr(np.random.default_rng(6).standard_normal((4, 1)))[0]
    assert sm.rank(J0, RTOL, hint=hint) == _svd_rank(Jd, RTOL) == 3
    assert sm.how == ["bordered"]
    assert sm.nullity == 0


def test_scaled_rank_null_without_a_hint_uses_the_flexes_at_zero():
    sm, J0, Jd = _scaled(generic_fourbar())
    sm.flexes0 = _svd_null(Jd)
    rank, N = sm.rank_null(J0, RTOL)
    assert rank == 3 and N.shape == (4, 1)
    assert np.abs(Jd @ N).max() < 1e-12
    assert sm.how == ["bordered"] and sm.nullity == 1


def test_scaled_forms_are_the_second_derivatives_of_the_scaled_residual():
    # a slider-crank: the slide's variable is scaled by the length scale (about 2.69)
    m = Mechanism([Joint("R", ("frame", "crank"), point=(0, 0)), Joint("R", ("crank", "rod"), point=(2, 1)),
                   Joint("R", ("rod", "slider"), point=(5, 0)), Joint("P", ("slider", "frame"), axis=(1, 0))],
                  motion="planar")
    sm = SparseScaled(LoopModel(m))
    assert sm.vs[3] == pytest.approx(2.6874192494, rel=1e-9) and np.all(sm.vs[:3] == 1.0)
    S = sm.forms(np.eye(4))
    rng = np.random.default_rng(7)
    h = 1e-4
    for _ in range(3):
        v = rng.standard_normal(4)
        fd = (sm.eval(h * v)[0] + sm.eval(-h * v)[0] - 2.0 * sm.eval(np.zeros(4))[0]) / h ** 2
        np.testing.assert_allclose(np.einsum("rab,a,b->r", S, v, v), fd, rtol=0, atol=1e-6)


def _slice_step(sm: SparseScaled, x: np.ndarray, M: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                                         SparseJacobian]:
    """A Gauss-Newton step at ``x`` for the slice ``M^T x = 0.04``: the sparse step, numpy's ``lstsq`` of
    ``[J; M^T]`` and the Jacobian."""
    r, J = sm.eval(x)
    rhs = -np.concatenate([r, M.T @ x - 0.04])
    want = np.linalg.lstsq(np.vstack([J.J.toarray(), M.T]), rhs, rcond=None)[0]
    return sm.step(J, M, rhs), want, J


def test_prime_lets_the_steps_of_the_slice_use_the_rank_factorisation():
    sm, J0, Jd = _scaled(generic_fourbar())
    hint = np.linalg.qr(np.random.default_rng(8).standard_normal((4, 1)))[0]
    rank, N = sm.rank_null(J0, RTOL, hint)
    assert (rank, sm.how) == (3, ["bordered"])
    border, lu = J0._lu
    assert border.shape == (1, 4)                  # factored once, bordered by the hint's frame
    t = N[:, 0]
    M = t[:, None]
    sm.prime(M, J0)
    for s in (0.05, 0.045):                        # two corrector steps on the slice of M
        dx, want, J = _slice_step(sm, s * t, M, t)
        np.testing.assert_allclose(dx, want, rtol=0, atol=1e-12)
        assert J._lu is None                       # preconditioned by J0's factorisation: no new one
    assert J0._lu[0] is border and J0._lu[1] is lu


def test_prime_ignores_a_factorisation_bordered_by_other_rows():
    sm, J0, Jd = _scaled(generic_fourbar())
    t = sm.rank_null(J0, RTOL, np.linalg.qr(np.random.default_rng(8).standard_normal((4, 1)))[0])[1][:, 0]
    M = t[:, None]
    J0.factor(np.eye(4)[:2])                        # the last factorisation of J0 has two border rows
    sm.prime(M, J0)
    dx, want, J = _slice_step(sm, 0.05 * t, M, t)
    np.testing.assert_allclose(dx, want, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(J._lu[0], M.T)    # the step factored its own Jacobian, bordered by M^T


def test_the_steps_of_a_slice_reuse_its_first_jacobian_and_a_new_slice_does_not():
    sm, J0, Jd = _scaled(generic_fourbar())
    sm.rank_null(J0, RTOL, np.linalg.qr(np.random.default_rng(8).standard_normal((4, 1)))[0])
    t = _svd_null(Jd)[:, 0]
    M1 = t[:, None]
    dx, want, J1 = _slice_step(sm, 0.05 * t, M1, t)
    np.testing.assert_allclose(dx, want, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(J1._lu[0], M1.T)
    dx, want, J2 = _slice_step(sm, 0.045 * t, M1, t)     # the same slice: J1's factorisation
    np.testing.assert_allclose(dx, want, rtol=0, atol=1e-12)
    assert J2._lu is None
    M2 = np.array(M1)                                    # a new slice (another array)
    dx, want, J3 = _slice_step(sm, 0.045 * t, M2, t)
    np.testing.assert_allclose(dx, want, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(J3._lu[0], M2.T)


def test_a_slice_of_positive_dimension_takes_the_dense_minimum_norm_step(monkeypatch):
    sm, J0, Jd = _scaled(change_point_fourbar())          # two flexes at x = 0
    rank, N = sm.rank_null(J0, RTOL, np.linalg.qr(np.random.default_rng(9).standard_normal((4, 2)))[0])
    assert (rank, sm.nullity) == (2, 2) == (_svd_rank(Jd, RTOL), 2)
    M = N[:, :1]                                           # one direction fixed: a slice of dimension 1
    rhs = np.random.default_rng(10).standard_normal(4)
    want = np.linalg.lstsq(np.vstack([Jd, M.T]), rhs, rcond=None)[0]
    assert np.linalg.matrix_rank(np.vstack([Jd, M.T])) == 3     # the minimum-norm solution is the one
    np.testing.assert_allclose(sm.step(J0, M, rhs), want, rtol=0, atol=1e-12)
    assert J0.size == 12
    monkeypatch.setattr(finite, "MAX_DENSE_ENTRIES", 12)   # at the limit: still dense
    np.testing.assert_allclose(sm.step(J0, M, rhs), want, rtol=0, atol=1e-12)
    monkeypatch.setattr(finite, "MAX_DENSE_ENTRIES", 11)
    msg = "a slice of dimension 1 needs a minimum-norm step, whose dense least squares would exceed 11 numbers"
    with pytest.raises(MechanismError, match=re.escape(msg)):
        sm.step(J0, M, rhs)


def test_a_slice_with_as_many_directions_as_flexes_is_stepped_sparsely_at_any_size(monkeypatch):
    sm, J0, Jd = _scaled(generic_fourbar())
    rank, N = sm.rank_null(J0, RTOL, np.linalg.qr(np.random.default_rng(8).standard_normal((4, 1)))[0])
    assert sm.nullity == 1
    monkeypatch.setattr(finite, "MAX_DENSE_ENTRIES", 1)    # the dense step would be refused
    t = N[:, 0]
    dx, want, _ = _slice_step(sm, 0.05 * t, N[:, :1], t)
    np.testing.assert_allclose(dx, want, rtol=0, atol=1e-12)


def test_the_six_rod_platform_in_a_linear_complex_is_shaky_with_the_books_finite_mobility_on_the_sparse_path():
    # seed 1: a path through rank decisions whose bordered flexes take exactly two refinement steps
    r = finite.finite_mobility(build("six-rod platform in a linear complex"), method="sparse", seed=1)
    assert (r.mobility, r.verdict, r.instantaneous, r.rank) == (6, "shaky", 7, 29)    # Sect. 4.2.1: finite 6
    assert r.path_ranks == [29, 30, 30, 30]
