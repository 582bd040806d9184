"""Direct tests of the numerics of :mod:`mobilitylab.analysis.finite` on small hand-made problems."""

from __future__ import annotations

import numpy as np

from mobilitylab.analysis.finite import MAX_NEWTON
from mobilitylab.analysis.finite._numerics import _continue, _correct, _lstsq, _Scaled, _svd_rank


class _Model:
    """A stand-in for :class:`LoopModel`: residual and Jacobian given as functions of ``q``."""

    def __init__(self, res, jac, var_scale=None, nvars=2):
        self.res, self.jac, self.nvars = res, jac, nvars
        self.var_scale = np.ones(nvars) if var_scale is None else np.asarray(var_scale, float)

    def _evaluate(self, q):
        return np.atleast_1d(self.res(q)), np.atleast_2d(self.jac(q)), None, None

    def second_order_forms(self, V):
        return V  # echo, so the scaling done by _Scaled.forms is visible


def _circle(var_scale=None):
    """The unit circle ``x^2 + y^2 - 1 = 0``."""
    return _Scaled(_Model(lambda q: q @ q - 1.0, lambda q: 2.0 * q, var_scale))


NO_M = np.zeros((2, 0))
NO_B = np.zeros(0)


# ---- _svd_rank -------------------------------------------------------------------------------------

def test_svd_rank_of_an_empty_jacobian_is_zero():
    rank, _, s, Vt = _svd_rank(np.zeros((0, 3)), 1e-10)
    assert rank == 0 and s.size == 0 and Vt.shape == (3, 3)


def test_svd_rank_cut_off_is_relative_to_the_largest_singular_value():
    # singular values 1e3 and 1e-8: relative 1e-11, below the cut 1e-10 (an absolute cut would keep it)
    J = 1e3 * np.diag([1.0, 1e-11])
    assert _svd_rank(J, 1e-10)[0] == 1
    # just above the cut it counts
    assert _svd_rank(1e3 * np.diag([1.0, 2e-10]), 1e-10)[0] == 2
    assert _svd_rank(np.zeros((2, 2)), 1e-10)[0] == 0


# ---- _lstsq ----------------------------------------------------------------------------------------

def test_lstsq_solves_a_square_system_and_gives_the_minimum_norm_step():
    np.testing.assert_allclose(_lstsq(np.array([[2.0, 1.0], [1.0, 3.0]]), np.array([3.0, 5.0])),
                               [0.8, 1.4], atol=1e-14)
    # one equation x + y = 2 in two unknowns: the minimum-norm solution is (1, 1)
    np.testing.assert_allclose(_lstsq(np.array([[1.0, 1.0]]), np.array([2.0])), [1.0, 1.0], atol=1e-14)
    # overdetermined 3x2: x = 1, y = 2, x + y = 4 -> least squares (4/3, 7/3)
    G = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    np.testing.assert_allclose(_lstsq(G, np.array([1.0, 2.0, 4.0])), [4 / 3, 7 / 3], atol=1e-14)


def test_lstsq_passes_non_finite_input_through_without_raising():
    out = _lstsq(np.array([[np.nan, 1.0], [0.0, 1.0]]), np.array([1.0, 1.0]))
    assert not np.all(np.isfinite(out))


def test_correct_gives_up_on_a_nan_residual_instead_of_raising():
    sm = _Scaled(_Model(lambda q: np.sqrt(q[0] - 5.0) + 0 * q[1], lambda q: np.array([1.0, 0.0])))
    with np.errstate(invalid="ignore"):
        ok, x, nr, it = _correct(sm, np.array([1.0, 0.0]), NO_M, NO_B, 1e-10, radius=np.inf)
    assert not ok and it == 1 and not np.all(np.isfinite(x))


# ---- _Scaled ---------------------------------------------------------------------------------------

def test_scaled_forms_multiply_by_the_variable_scale():
    sm = _circle(var_scale=[2.0, 3.0])
    np.testing.assert_array_equal(sm.forms(np.array([[1.0], [1.0]])), [[2.0], [3.0]])


def test_scaled_rank_uses_the_given_tolerance():
    J = np.diag([1.0, 1e-6])
    assert _circle().rank(J, 1e-3) == 1
    assert _circle().rank(J, 1e-9) == 2


# ---- _correct --------------------------------------------------------------------------------------

def test_correct_from_outside_the_circle_converges_radially_with_a_polish_step():
    # Gauss-Newton on the circle from (3, 4) moves along the ray to (0.6, 0.8)
    ok, x, nr, it = _correct(_circle(), np.array([3.0, 4.0]), NO_M, NO_B, 1e-12, radius=5.0)
    assert ok and nr <= 1e-15
    np.testing.assert_allclose(x, [0.6, 0.8], atol=1e-15)
    assert it == 7  # 6 Newton steps to 1e-12, then the polish step counts


def test_correct_far_start_is_not_mistaken_for_stagnation():
    # r = |x|^2 - 1 from (1000, 0): the norm roughly quarters each step, ~10 steps
    ok, x, nr, it = _correct(_circle(), np.array([1000.0, 0.0]), NO_M, NO_B, 1e-12, radius=np.inf)
    assert ok
    np.testing.assert_allclose(x, [1.0, 0.0], atol=1e-15)
    assert it == 15


def test_correct_on_the_curve_with_zero_tolerance_returns_at_once():
    # exactly on the circle and on the slice: residual and constraint are 0 <= tol = 0
    M = np.array([[0.0], [1.0]])
    ok, x, nr, it = _correct(_circle(), np.array([1.0, 0.0]), M, np.array([0.0]), 0.0, radius=np.inf)
    assert ok and it == 0 and nr == 0.0
    np.testing.assert_array_equal(x, [1.0, 0.0])


def test_correct_with_negative_tolerance_runs_all_steps_when_the_norm_stays_zero():
    # norm 0 never exceeds half of an earlier 0: no stagnation verdict, all MAX_NEWTON steps
    ok, x, nr, it = _correct(_circle(), np.array([1.0, 0.0]), NO_M, NO_B, -1.0, radius=np.inf)
    assert not ok and it == MAX_NEWTON and nr == 0.0


def test_correct_detects_stagnation_without_real_root():
    # r = x^2 + 3 has no real root; the Newton iterates wander, and the norm at step 9 is above half of step 6
    sm = _Scaled(_Model(lambda q: q @ q + 3.0, lambda q: 2.0 * q, nvars=1))
    ok, x, nr, it = _correct(sm, np.array([100.0]), np.zeros((1, 0)), NO_B, 1e-10, radius=np.inf)
    assert not ok and it == 9


def test_correct_reports_the_final_residual_at_tolerance_after_all_steps():
    # scripted: the residual sits exactly at tol while the linear constraint halves each step
    class SM:
        def eval(self, x):
            return np.array([1e-13]), np.array([[1.0]])

        def step(self, J, M, rhs):
            return np.array([rhs[1] / 2])  # rhs[1] = -lin = -x, so x halves

    ok, x, nr, it = _correct(SM(), np.array([1.0]), np.array([[1.0]]), np.array([0.0]), 1e-13, np.inf)
    assert it == MAX_NEWTON and nr == 1e-13 and ok
    assert x[0] == 2.0 ** -MAX_NEWTON


def test_correct_stops_only_beyond_the_radius():
    ok, x, nr, it = _correct(_circle(), np.array([3.0, 4.0]), NO_M, NO_B, 1e-12, radius=5.0)
    assert ok and it > 0
    ok, x, nr, it = _correct(_circle(), np.array([3.0, 4.0]), NO_M, NO_B, 1e-12, radius=4.999)
    assert not ok and it == 0 and nr == 24.0


# ---- _continue -------------------------------------------------------------------------------------

def _angles(xs):
    return np.unwrap([np.arctan2(x[1], x[0]) for x in xs])


def test_continue_along_the_circle_advances_by_arcsin_h():
    # pseudo-arclength: the corrector lands where the tangent hyperplane at distance h cuts the circle
    h = 0.5
    xs, ranks, res, stopped = _continue(_circle(), np.array([1.0, 0.0]), np.array([0.0, 1.0]), 4, h,
                                        1e-10, 1e-13)
    assert stopped is None and len(xs) == 5 and ranks == [1] * 5 and len(res) == 5
    np.testing.assert_allclose(_angles(xs), np.arange(5) * np.arcsin(h), atol=1e-12)
    np.testing.assert_allclose([x @ x for x in xs], 1.0, atol=1e-14)


def test_continue_with_tiny_steps_still_moves():
    h = 1e-6
    xs, ranks, res, stopped = _continue(_circle(), np.array([1.0, 0.0]), np.array([0.0, 1.0]), 3, h,
                                        1e-10, 1e-14)
    assert stopped is None and len(xs) == 4 and len(ranks) == 4
    np.testing.assert_allclose(_angles(xs), np.arange(4) * np.arcsin(h), atol=1e-12)


def test_continue_gives_up_after_five_halvings():
    # h = 20 halves to 1.25 in five attempts: no tangent hyperplane that far cuts the circle
    xs, ranks, _, stopped = _continue(_circle(), np.array([1.0, 0.0]), np.array([0.0, 1.0]), 3, 20.0,
                                      1e-10, 1e-12)
    assert stopped == "the corrector found no assembled configuration ahead"
    assert len(xs) == 1 and ranks == [1]
    # h = 10 succeeds at the fifth attempt (0.625)
    xs, _, _, stopped = _continue(_circle(), np.array([1.0, 0.0]), np.array([0.0, 1.0]), 1, 10.0,
                                  1e-10, 1e-12)
    assert stopped is None
    np.testing.assert_allclose(_angles(xs), [0.0, np.arcsin(0.625)], atol=1e-12)


class _Spy(_Scaled):
    """The circle, recording the hints handed to the rank routines (the sparse path reads them)."""

    def __init__(self, flexes0):
        super().__init__(_circle().model)
        self.flexes0 = flexes0
        self.hints = []

    def rank_null(self, J, rtol, hint=None):
        self.hints.append(("rank_null", None if hint is None else hint.copy()))
        return super().rank_null(J, rtol, hint)

    def rank(self, J, rtol, hint=None):
        self.hints.append(("rank", None if hint is None else hint.copy()))
        return super().rank(J, rtol, hint)


def test_continue_hints_the_current_direction_when_there_are_no_stored_flexes():
    sm = _Spy(np.zeros((2, 0)))
    _continue(sm, np.array([1.0, 0.0]), np.array([0.0, 2.0]), 2, 0.1, 1e-10, 1e-13)
    kind, hint = sm.hints[0]
    assert kind == "rank_null" and hint.shape == (2, 1)
    np.testing.assert_array_equal(hint[:, 0], [0.0, 1.0])
    assert sm.hints[1][0] == "rank_null" and sm.hints[1][1].shape == (2, 1)


def test_continue_without_steps_hints_the_direction_to_the_final_rank():
    sm = _Spy(np.zeros((2, 0)))
    xs, ranks, _, stopped = _continue(sm, np.array([1.0, 0.0]), np.array([0.0, 3.0]), 0, 0.1, 1e-10, 1e-13)
    assert len(xs) == 1 and ranks == [1] and stopped is None
    kind, hint = sm.hints[-1]
    assert kind == "rank"
    np.testing.assert_array_equal(hint, [[0.0], [1.0]])


def test_continue_hints_the_stored_flexes_first():
    F = np.array([[0.0], [1.0]])
    sm = _Spy(F)
    _continue(sm, np.array([1.0, 0.0]), np.array([0.0, 1.0]), 0, 0.1, 1e-10, 1e-13)
    np.testing.assert_array_equal(sm.hints[-1][1], F)


def test_correct_counts_linear_convergence_slower_than_halving_in_three_steps_as_stagnation():
    # scripted: r = x and each step only shrinks x by 0.82; 0.82^3 = 0.551 > 0.5, so the verdict comes at
    # step 6 (0.82^4 = 0.452 would pass a four-step rule)
    class SM:
        def eval(self, x):
            return x.copy(), np.eye(1)

        def step(self, J, M, rhs):
            return 0.18 * rhs  # rhs = -r = -x

    ok, x, nr, it = _correct(SM(), np.array([1.0]), np.zeros((1, 0)), NO_B, 1e-3, radius=np.inf)
    assert not ok and it == 6
    np.testing.assert_allclose(x, [0.82 ** 6], rtol=1e-12)


def test_continue_keeps_a_direction_whose_projection_is_exactly_the_threshold():
    # a projection of norm exactly 1e-6 is still a motion (the cut is strict): t0 = (a, 1) normalised has
    # first component 1e-6 to the last bit, and the spy's null space is e1 (the tangent at (0, 1))
    class E1(_Scaled):
        def rank_null(self, J, rtol, hint=None):
            return 1, np.array([[1.0], [0.0]])

    t0 = np.array([1.0000000000005e-06, 1.0])
    assert np.linalg.norm((t0 / np.linalg.norm(t0))[:1]) == 1e-6
    xs, ranks, _, stopped = _continue(E1(_circle().model), np.array([0.0, 1.0]), t0, 1, 0.1, 1e-10, 1e-13)
    assert stopped is None and len(xs) == 2
    np.testing.assert_allclose(xs[1], [0.1, np.sqrt(0.99)], atol=1e-14)


def test_continue_rejects_a_correction_of_exactly_half_the_step():
    # the line y = 0, with a spy null space tilted by atan(1/2): the corrector moves the predictor
    # hh * tan(a) = hh / 2 (exactly, for every halving, as powers of two scale exactly), which is not
    # accepted (the cut is strict); a tilt of atan(1/3) gives hh / 3 and is accepted
    line = _Model(lambda q: q[1], lambda q: np.array([0.0, 1.0]))

    def tilted(d):
        class Tilted(_Scaled):
            def rank_null(self, J, rtol, hint=None):
                return 1, (d / np.linalg.norm(d))[:, None]
        return Tilted(line)

    xs, _, _, stopped = _continue(tilted(np.array([2.0, 1.0])), np.zeros(2), np.array([2.0, 1.0]), 1, 0.5,
                                  1e-10, 1e-13)
    assert stopped == "the corrector found no assembled configuration ahead" and len(xs) == 1
    xs, _, _, stopped = _continue(tilted(np.array([3.0, 1.0])), np.zeros(2), np.array([3.0, 1.0]), 1, 0.5,
                                  1e-10, 1e-13)
    assert stopped is None
    np.testing.assert_allclose(xs[1], [0.5 * np.sqrt(10) / 3, 0.0], atol=1e-14)
