"""The second-order helpers of the finite analysis, ``_prestress`` and ``_tangent_cone``, on small forms whose answer
is known by hand (written for the surviving mutants of the mutation run of 2026-12-23).

``_prestress(Qs, rng)`` looks for the unit ``w`` that makes the smallest eigenvalue of ``sum_j w_j Q_j`` largest;
``_tangent_cone(Qs, size, rng)`` for the unit ``a`` with ``Q_j(a, a) = 0`` for every ``j``, accepted when
``sqrt(sum_j Q_j(a, a)^2) / size <= CONE_TOL``, distinct up to sign.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mobilitylab.analysis.finite import CONE_STARTS, CONE_TOL
from mobilitylab.analysis.finite._second_order import _prestress, _tangent_cone
from mobilitylab.core.linalg import single_threaded_blas


def _smallest_eigenvalue_on_circle(Qs: np.ndarray, n: int = 20000) -> float:
    """Second method for two forms: the largest smallest eigenvalue of ``cos t Q_0 + sin t Q_1`` on a grid of ``t``."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    M = np.cos(t)[:, None, None] * Qs[0] + np.sin(t)[:, None, None] * Qs[1]
    return float(np.linalg.eigvalsh(M)[:, 0].max())


# --- _prestress ----------------------------------------------------------------------------------------------


def test_prestress_finds_a_kink_maximum_at_minus_a_coordinate_direction():
    # w0 (-I) + w1 diag(1, -1) = diag(-w0 + w1, -w0 - w1): smallest eigenvalue -w0 - |w1|, largest (1) at w = (-1, 0),
    # a kink (the two eigenvalues cross there), where an ascent only creeps; -e0 is a start, so it is found exactly
    Qs = np.array([-np.eye(2), np.diag([1.0, -1.0])])
    val, w = _prestress(Qs, np.random.default_rng(0))
    assert val == pytest.approx(1.0, abs=1e-12)
    assert np.allclose(w, [-1.0, 0.0], atol=1e-12)
    assert _smallest_eigenvalue_on_circle(Qs) == pytest.approx(1.0, abs=1e-12)        # the grid agrees


@pytest.mark.parametrize("scale", [1e-3, 1e3])
def test_prestress_scales_with_the_forms(scale):
    # diag(w0 - w1, 3 w1 - w0): the smallest eigenvalue is largest where both are equal, w = (2, 1) / sqrt(5), with
    # value 1 / sqrt(5) (test_finite.py, at scale 1); the eigenvalues are homogeneous in the forms, so scale / sqrt(5)
    Qs = scale * np.array([np.diag([1.0, -1.0]), np.diag([-1.0, 3.0])])
    best = scale / np.sqrt(5)
    assert _smallest_eigenvalue_on_circle(Qs) == pytest.approx(best, rel=1e-3)        # a grid, at a kink
    val, w = _prestress(Qs, np.random.default_rng(0))
    assert best * (1 - 3e-3) < val <= best * (1 + 1e-12)              # the ascent ends within 0.3 % of the kink
    assert np.allclose(w, np.array([2.0, 1.0]) / np.sqrt(5), atol=1e-2)


def test_prestress_agrees_with_a_grid_on_random_forms():
    rng = np.random.default_rng(11)
    B = rng.normal(size=(2, 3, 3))
    Qs = B + B.transpose(0, 2, 1)
    grid = _smallest_eigenvalue_on_circle(Qs)
    val, w = _prestress(Qs, np.random.default_rng(0))
    assert abs(np.linalg.norm(w) - 1) < 1e-12
    assert val == pytest.approx(float(np.linalg.eigvalsh(np.tensordot(w, Qs, axes=1))[0]), abs=1e-12)
    assert grid - 1e-3 * abs(grid) < val <= grid + 1e-6


@pytest.mark.parametrize(("c", "rows"), [(2, 8), (9, 32)])
def test_prestress_draws_min_32_4c_rows_of_normals(c, rows):
    # the sparse path of the finite analysis draws exactly as many (min(32, 4 c) x c normals) from the stream of the
    # slices, so that both paths then try the same random slices (finite._decide, second_order)
    Qs = np.array([np.diag(np.arange(1.0, 4.0) * (j + 1)) for j in range(c)])
    rng = np.random.default_rng(5)
    _prestress(Qs, rng, iterations=3)
    other = np.random.default_rng(5)
    other.normal(size=(rows, c))
    assert rng.normal(size=4).tolist() == other.normal(size=4).tolist()


# --- _tangent_cone -------------------------------------------------------------------------------------------


def _quadrics(F: int, seed: int, weights: list[float]) -> tuple[np.ndarray, np.ndarray]:
    """``w_i (a_0^2 - a_i^2)``, i = 1 .. F-1, in coordinates turned by a seeded rotation ``R``: their common zeros
    on the unit sphere are ``R^T (1, +-1, ..., +-1) / sqrt(F)``, ``2^(F-1)`` directions up to sign."""
    R = np.linalg.qr(np.random.default_rng(seed).normal(size=(F, F)))[0]
    forms = []
    for i, wi in zip(range(1, F), weights):
        d = np.zeros(F)
        d[0], d[i] = 1.0, -1.0
        forms.append(wi * R.T @ np.diag(d) @ R)
    zeros = np.array([R.T @ np.array([1.0, *s]) / np.sqrt(F) for s in itertools.product([1.0, -1.0], repeat=F - 1)])
    return np.array(forms), zeros


@pytest.mark.parametrize(("seed", "weights"), [(0, [1, 1, 1]), (0, [1, 1e-2, 1e-4]), (2, [1, 1e-2, 1e-4]),
                                               (5, [1, 1e-2, 1e-4])])
def test_tangent_cone_finds_the_eight_common_zeros_of_three_quadrics_in_four_variables(seed, weights):
    # the search samples starts and is not sure to find every direction (for seed 1 with equal weights, or seeds 3
    # and 4 with the weights 1, 1e-2, 1e-4, it finds 7 of the 8);
    # for these seeds it finds all of them, each once, converged to round-off
    Qs, zeros = _quadrics(4, seed, weights)
    size = float(max(np.linalg.norm(Q) for Q in Qs))
    cone = _tangent_cone(Qs, size, np.random.default_rng(0))
    assert len(cone) == 8
    A = np.array([a for a, _ in cone])
    assert np.allclose(np.linalg.norm(A, axis=1), 1, atol=1e-12)
    assert np.all(np.abs(A @ zeros.T).max(axis=0) > 1 - 1e-9)            # every known zero is among them
    for a, res in cone:
        assert res < 1e-12
        assert res == pytest.approx(np.linalg.norm(np.einsum("jab,a,b->j", Qs, a, a)) / size, abs=1e-15)
    assert [res for _, res in cone] == sorted(res for _, res in cone)    # best first


@pytest.mark.parametrize("size", [1e5, 1e8 / 1.005])
def test_tangent_cone_converges_when_the_forms_are_small_against_size(size):
    # a0^2 - a1^2 with size 1e5 or 0.995e8: every objective is at most 1 / size (up to 1.005e-8, just above CONE_TOL),
    # yet only the two diagonals are minima (zeros); the others start near them and must be brought there
    cone = _tangent_cone(np.array([np.diag([1.0, -1.0])]), size, np.random.default_rng(0))
    assert len(cone) == 2
    for a, res in cone:
        assert abs(abs(a[0]) - np.sqrt(0.5)) < 1e-7 and abs(abs(a[1]) - np.sqrt(0.5)) < 1e-7
        assert res < 1e-15
    assert abs(float(cone[0][0] @ cone[1][0])) < 1e-7


def test_tangent_cone_of_vanishing_forms_is_every_start():
    # size 0: the forms vanish (|Q_j| <= size) and every direction is a second-order flex, with objective 0; the
    # starts are CONE_STARTS random directions and the axes (the eigenvectors of the zero forms and of their sum of
    # squares, the same two), so CONE_STARTS + 2 distinct directions
    cone = _tangent_cone(np.zeros((1, 2, 2)), 0.0, np.random.default_rng(0))
    assert [res for _, res in cone] == [0.0] * (CONE_STARTS + 2)
    A = np.array([a for a, _ in cone])
    assert np.allclose(np.linalg.norm(A, axis=1), 1, atol=1e-12)
    for axis in np.eye(2):
        assert np.abs(A @ axis).max() == pytest.approx(1.0, abs=1e-12)


def test_tangent_cone_accepts_an_objective_of_exactly_cone_tol():
    # CONE_TOL I at size 1: every unit a has objective CONE_TOL up to rounding, and the axes (eigenvector starts,
    # where the search cannot move: the gradient of a constant) have exactly CONE_TOL, which is accepted (<=)
    cone = _tangent_cone(np.array([CONE_TOL * np.eye(2)]), 1.0, np.random.default_rng(0))
    assert all(res <= CONE_TOL for _, res in cone)
    A = np.array([a for a, _ in cone])
    for axis in np.eye(2):
        assert np.abs(A @ axis).max() == 1.0
    # ties keep the order of the starts (a stable sort, so that the seeded result does not depend on numpy's sort):
    # the axes, the last starts, with the largest accepted objective, come last, e0 before e1
    assert [np.abs(a).tolist() for a, _ in cone[-2:]] == [[1.0, 0.0], [0.0, 1.0]]


class _Starts:
    """A stand-in for the random generator that hands out chosen start directions."""

    def __init__(self, rows: np.ndarray):
        self.rows = rows

    def normal(self, size: tuple[int, int]) -> np.ndarray:
        assert size == self.rows.shape
        return self.rows.copy()


def test_tangent_cone_counts_directions_within_1e_6_as_one():
    # the module's rule: a is new when |a . b| < 1 - 1e-6 for every b kept; (1, 0) and (c, s) with c = 1 - 1e-6
    # (and c^2 + s^2 = 1 to rounding, so unit already) are one direction, (0, 1) another
    c = 1 - 1e-6
    s = np.sqrt(1 - c * c)
    assert np.hypot(c, s) == 1.0
    rows = np.array([[1.0, 0.0], [c, s]] + [[1.0, 0.0]] * (CONE_STARTS - 2))
    cone = _tangent_cone(np.zeros((1, 2, 2)), 0.0, _Starts(rows))
    assert [a.tolist() for a, _ in cone] == [[1.0, 0.0], [0.0, 1.0]]
    rows[1] = [c - 1e-12, np.sqrt(1 - (c - 1e-12) ** 2)]                  # a little further apart: a third one
    assert len(_tangent_cone(np.zeros((1, 2, 2)), 0.0, _Starts(rows))) == 3


@pytest.mark.parametrize(("c", "F", "sets"), [(20, 21, 400 // 21), (2, 201, 1)])
def test_tangent_cone_uses_at_most_400_eigenvector_starts_of_the_forms(c, F, sets):
    # forms negligible against size (objective <= sqrt(c) 1e-12 everywhere, below CONE_TOL / 100): the search stops
    # at once and keeps every distinct start: CONE_STARTS random ones, the eigenvectors of max(1, 400 // F) of the
    # c forms (a sample, when c F > 400, drawn without repetition) and those of sum_j Q_j^2
    rng = np.random.default_rng(5)
    B = rng.normal(size=(c, F, F))
    Qs = B + B.transpose(0, 2, 1)
    Qs /= np.linalg.norm(Qs, axis=(1, 2), keepdims=True)
    with single_threaded_blas():
        cone = _tangent_cone(Qs, 1e12, np.random.default_rng(0))
    assert len(cone) == CONE_STARTS + sets * F + F
    assert all(res <= 1e-10 for _, res in cone)
