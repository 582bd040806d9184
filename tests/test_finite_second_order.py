"""Direct tests of the branch confirmations of :mod:`mobilitylab.analysis.finite._second_order`:
``_cone_branch`` (a branch along a second-order flex) and ``_confirm_hit`` (an ordinary slice hit), on
two-variable stand-ins for the scaled model whose assembled configurations are known curves, and with
the corrector and the continuation replaced by scripted ones where a rule is checked at its exact bound
(written for the mutation run of 2026-12-23)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from finite_mechanisms import TwoVariableModel

from mobilitylab.analysis.finite import _second_order
from mobilitylab.analysis.finite._second_order import _cone_branch, _confirm_hit

H, RTOL, TOL = 0.05, 1e-9, 1e-8
E0 = np.array([1.0, 0.0])
M0 = E0[:, None]                    # the slice x0 = b
FAILED = {"ok", "x", "residual", "distance", "path", "why"}       # the keys the search reads (why with .get)
PASSED = {"ok", "x", "residual", "distance", "path"}


def parabola(c, e=0.0):
    """``x1 = c x0^2 + e x0^3``."""
    return lambda x: ([x[1] - c * x[0] ** 2 - e * x[0] ** 3], [[-2 * c * x[0] - 3 * e * x[0] ** 2, 1.0]])


def _called_at(sm, point):
    return any(np.allclose(x, point, rtol=1e-12, atol=1e-15) for x in sm.calls)


# ---- _cone_branch on known curves (the real corrector and continuation) -----------------------------

def test_cone_branch_starts_each_slice_at_the_second_order_predictor_and_follows_the_parabola():
    """On x1 = 2 x0^2 (in x; joint units q = (2 x0, x1)) along v = (1, 0): H(v, v) = d^2/dt^2 r(t v) of
    r = x1 - 2 x0^2 is -4, computed by the model from v in joint units (2, 0); J0 = [0, 1], so J0 u = 4 gives
    u = (0, 4) and the predictor d v + d^2 / 2 u = (d, 2 d^2) lies on the curve: (0.05, 0.005) for d = h and
    (0.025, 0.00125) for d = h / 2 are the first configurations of the two corrections."""
    sm = TwoVariableModel(parabola(2.0), g2=4.0, vs=(2.0, 1.0))
    out = _cone_branch(sm, np.array([[0.0, 1.0]]), E0, H, RTOL, TOL, 3)
    np.testing.assert_allclose(sm.calls[0], [0.05, 0.005], rtol=1e-12)
    assert _called_at(sm, [0.025, 0.00125])
    assert not _called_at(sm, [0.1, 0.02]) and not _called_at(sm, [H / 3, 2 * H * H / 9])
    assert set(out) == PASSED and out["ok"] is True
    np.testing.assert_allclose(out["x"], [0.05, 0.005], rtol=1e-12)
    assert out["residual"] <= TOL and out["distance"] == pytest.approx(np.hypot(0.05, 0.005), rel=1e-12)
    xs, ranks, residuals = out["path"]
    assert len(xs) == 4 and ranks == [1, 1, 1, 1] and len(residuals) == 4
    assert all(abs(x[1] - 2 * x[0] ** 2) <= TOL for x in xs)
    assert np.linalg.norm(xs[-1]) > out["distance"] + 3 * H / 2 and xs[-1][0] > 0.05


def test_cone_branch_gives_up_at_once_when_the_predictor_is_beyond_four_steps():
    """x1 = 80 x0^2 - 400 x0^3: u = (0, 160), the predictor at d = 0.05 is (0.05, 0.2), at distance
    0.2062 > 4 d = 0.2 and off the curve (residual 0.2 - 0.15 = 0.05): the corrector stops there (a larger
    radius would reach (0.05, 0.15), at distance 0.158)."""
    sm = TwoVariableModel(parabola(80.0, -400.0), g2=160.0)
    out = _cone_branch(sm, np.array([[0.0, 1.0]]), E0, H, RTOL, TOL, 3)
    assert set(out) == FAILED and out["ok"] is False and out["path"] is None
    assert out["why"] == "no assembled configuration on the slice at distance 0.05"
    assert len(sm.calls) == 1
    np.testing.assert_allclose(out["x"], [0.05, 0.2], rtol=1e-12)
    assert out["residual"] == pytest.approx(0.05, rel=1e-12)
    assert out["distance"] == pytest.approx(np.hypot(0.05, 0.2), rel=1e-12)


def test_cone_branch_rejects_a_configuration_found_beyond_four_steps():
    """x1 = 40 x0^2 + 960 x0^3: the predictor (0.05, 0.1) is inside 4 d = 0.2, the corrector converges to
    (0.05, 0.22), at distance 0.2256 (above 4 d, below 5 d): rejected, with its residual and distance."""
    sm = TwoVariableModel(parabola(40.0, 960.0), g2=80.0)
    out = _cone_branch(sm, np.array([[0.0, 1.0]]), E0, H, RTOL, TOL, 3)
    assert set(out) == FAILED and out["ok"] is False and out["path"] is None
    assert out["why"] == "no assembled configuration on the slice at distance 0.05"
    np.testing.assert_allclose(sm.calls[0], [0.05, 0.1], rtol=1e-12)
    np.testing.assert_allclose(out["x"], [0.05, 0.22], rtol=1e-12)
    assert out["residual"] <= TOL and out["distance"] == pytest.approx(np.hypot(0.05, 0.22), rel=1e-12)


def test_cone_branch_rejects_a_slice_where_the_corrector_stagnates_close_by():
    """A second residual row that is the constant 1e-3 (an obstruction): on the slice the corrector cannot
    lower it and stagnates at the predictor (0.05, 0.005), well inside 4 d: still no configuration."""
    sm = TwoVariableModel(lambda x: ([x[1] - 2 * x[0] ** 2, 1e-3], [[-4 * x[0], 1.0], [0.0, 0.0]]),
                          g2=4.0, extra=(0.0,))
    out = _cone_branch(sm, np.array([[0.0, 1.0], [0.0, 0.0]]), E0, H, RTOL, TOL, 3)
    assert set(out) == FAILED and out["ok"] is False and out["path"] is None
    assert out["why"] == "no assembled configuration on the slice at distance 0.05"
    np.testing.assert_allclose(out["x"], [0.05, 0.005], rtol=1e-12)
    assert out["residual"] == pytest.approx(1e-3, rel=1e-9) and out["distance"] < 4 * H


def isolated(s=1.0):
    """Assembled only on x1 = 2 x0^2 at x0 = 0.05 and x0 = 0.025 (a second row s (x0 - h)(x0 - h/2)); at
    those points the Jacobian has rank 2, so the continuation has no first-order motion to follow."""
    return TwoVariableModel(lambda x: ([x[1] - 2 * x[0] ** 2, s * (x[0] - H) * (x[0] - H / 2)],
                                       [[-4 * x[0], 1.0], [s * (2 * x[0] - 1.5 * H), 0.0]]),
                            g2=4.0, extra=(2 * s,))


def test_cone_branch_whose_continuation_stops_says_so_and_keeps_the_path():
    sm = isolated()
    out = _cone_branch(sm, sm.eval(np.zeros(2))[1], E0, H, RTOL, TOL, 3)
    assert set(out) == FAILED and out["ok"] is False
    assert out["why"] == "the continuation from it stopped: no first-order motion at this configuration"
    np.testing.assert_allclose(out["x"], [0.05, 0.005], rtol=1e-9)
    assert out["residual"] <= TOL and out["distance"] == pytest.approx(np.hypot(0.05, 0.005), rel=1e-9)
    xs, ranks, residuals = out["path"]
    assert len(xs) == 1 and ranks == [2] and residuals == [pytest.approx(out["residual"], abs=1e-15)]
    np.testing.assert_allclose(xs[0], out["x"], rtol=0, atol=0)


def test_cone_branch_reports_a_missing_configuration_at_half_the_step():
    """Assembled at x0 = 0.05 (the row x0 - 0.05 vanishes there, with a rank-1 Jacobian once it is squared)
    but nowhere on the slice x0 = 0.025 (the row is 0.025^2 there): the second slice fails, the first one's
    configuration is kept."""
    sm = TwoVariableModel(lambda x: ([x[1] - 2 * x[0] ** 2, (x[0] - H) ** 2],
                                     [[-4 * x[0], 1.0], [2 * (x[0] - H), 0.0]]), g2=4.0, extra=(2.0,))
    out = _cone_branch(sm, np.array([[0.0, 1.0], [-2 * H, 0.0]]), E0, H, RTOL, TOL, 3)
    assert set(out) == FAILED and out["ok"] is False and out["path"] is None
    assert out["why"] == "no assembled configuration on the slice at distance 0.025"
    np.testing.assert_allclose(out["x"], [0.05, 0.005], rtol=1e-9)
    assert out["residual"] <= TOL


# ---- _cone_branch's rules at their bounds (scripted corrector and continuation) ---------------------

def _scripted(monkeypatch, hits, path):
    """Replace the corrector by ``hits[d]`` (converged, that configuration) and the continuation by ``path``
    (the points, then ``stopped``); record the corrector's calls."""
    seen = []

    def correct(sm, x, M, b, tol, radius):
        seen.append((float(b[0]), radius))
        return True, np.array(hits[float(b[0])], float), 0.0, 1

    def cont(sm, x0, t0, steps, h, rtol, tol):
        xs = [np.array(p, float) for p in path[0]]
        return xs, [1] * len(xs), [0.0] * len(xs), path[1]

    monkeypatch.setattr(_second_order, "_correct", correct)
    monkeypatch.setattr(_second_order, "_continue", cont)
    return seen


def stub(n):
    """A model with ``n`` variables and no second derivative, for the scripted corrector."""
    return SimpleNamespace(model=SimpleNamespace(second_derivative=lambda w: np.zeros(1)), vs=np.ones(n),
                           min_norm=lambda J, Z, rhs: np.zeros(n))


def test_cone_branch_accepts_a_configuration_at_exactly_four_steps(monkeypatch):
    """d (1, 3, 2, 1, 1) is on the slice x0 = d at distance exactly 4 d (1 + 9 + 4 + 1 + 1 = 16): within 4 d."""
    p = np.array([1.0, 3, 2, 1, 1])
    seen = _scripted(monkeypatch, {0.25: 0.25 * p, 0.125: 0.125 * p}, ([0.25 * p, p], None))
    out = _cone_branch(stub(5), np.zeros((1, 5)), np.eye(5)[0], 0.25, RTOL, TOL, 3)
    assert seen == [(0.25, 1.0), (0.125, 0.5)]                        # the slices h, h / 2, radius 4 d
    assert set(out) == PASSED and out["ok"] is True and out["distance"] == 1.0
    np.testing.assert_array_equal(out["x"], 0.25 * p)


def test_cone_branch_moves_away_by_half_a_step_per_step_judged_at_the_last_point(monkeypatch):
    """From (0.5, 0) (distance 0.5), 4 steps of 0.5: moving away means ending at distance >= 0.5 + 4 * 0.5 / 2
    = 1.5; exactly 1.5 counts (the point before it, at 0.8, is not what is judged), 1.25 does not."""
    _scripted(monkeypatch, {0.5: [0.5, 0], 0.25: [0.25, 0]}, ([[0.5, 0], [0.6, 0], [0.7, 0], [0.8, 0], [1.5, 0]], None))
    out = _cone_branch(stub(2), np.zeros((1, 2)), E0, 0.5, RTOL, TOL, 4)
    assert set(out) == PASSED and out["ok"] is True and out["distance"] == 0.5
    assert [list(x) for x in out["path"][0]] == [[0.5, 0], [0.6, 0], [0.7, 0], [0.8, 0], [1.5, 0]]
    _scripted(monkeypatch, {0.5: [0.5, 0], 0.25: [0.25, 0]}, ([[0.5, 0], [0.8, 0], [1.0, 0], [1.2, 0], [1.25, 0]],
                                                             None))
    out = _cone_branch(stub(2), np.zeros((1, 2)), E0, 0.5, RTOL, TOL, 4)
    assert set(out) == FAILED and out["ok"] is False and len(out["path"][0]) == 5
    assert out["why"] == "the continuation from it does not move away from the configuration"


# ---- _confirm_hit on known curves ------------------------------------------------------------------

def test_confirm_hit_corrects_from_the_middle_of_the_half_slice_and_confirms_the_parabola():
    """Hit (0.05, 0.005) on x1 = 2 x0^2, slice x0 = 0.05: the half slice x0 = 0.025 is corrected from
    M b / 2 = (0.025, 0) to (0.025, 0.00125), then the continuation moves away: confirmed (None)."""
    sm = TwoVariableModel(parabola(2.0))
    assert _confirm_hit(sm, np.array([0.05, 0.005]), M0, np.array([H]), H, RTOL, TOL, 3) is None
    np.testing.assert_array_equal(sm.calls[0], [0.025, 0.0])
    assert _called_at(sm, [0.025, 0.00125]) and not _called_at(sm, [H / 3, 2 * H * H / 9])


def test_confirm_hit_gives_up_when_the_half_slice_corrector_leaves_two_steps():
    """0.05 (exp(x1 / 0.05) - 1) = 5 x0: from (0.025, 0) Newton overshoots to (0.025, 0.125), at distance
    0.1275 > 2 h = 0.1, and stops there (it would have come back to x1 = 0.05 ln 3.5 = 0.063)."""
    w = H
    sm = TwoVariableModel(lambda x: ([w * np.expm1(x[1] / w) - 5 * x[0]], [[-5.0, np.exp(x[1] / w)]]))
    hit = np.array([H, w * np.log(6.0)])
    why = _confirm_hit(sm, hit, M0, np.array([H]), H, RTOL, TOL, 3)
    assert why == "no assembled configuration on the same slice direction at distance 0.025"
    assert len(sm.calls) == 2
    np.testing.assert_allclose(sm.calls[1], [0.025, 0.125], rtol=1e-12)


def test_confirm_hit_rejects_a_half_slice_configuration_beyond_two_steps():
    """On the line x1 = 5 x0 the half slice meets it at (0.025, 0.125), at distance 0.1275 > 2 h = 0.1."""
    sm = TwoVariableModel(lambda x: ([x[1] - 5 * x[0]], [[-5.0, 1.0]]))
    why = _confirm_hit(sm, np.array([H, 5 * H]), M0, np.array([H]), H, RTOL, TOL, 3)
    assert why == "no assembled configuration on the same slice direction at distance 0.025"
    assert _called_at(sm, [0.025, 0.125])


def test_confirm_hit_rejects_a_half_slice_where_the_corrector_stagnates():
    """The row x0 - 0.05 is -0.025 on the whole half slice: the corrector stagnates near (0.025, 0)."""
    sm = TwoVariableModel(lambda x: ([x[1] - 2 * x[0] ** 2, x[0] - H], [[-4 * x[0], 1.0], [1.0, 0.0]]))
    why = _confirm_hit(sm, np.array([0.05, 0.005]), M0, np.array([H]), H, RTOL, TOL, 3)
    assert why == "no assembled configuration on the same slice direction at distance 0.025"
    assert all(np.linalg.norm(x) < 2 * H for x in sm.calls)


def test_confirm_hit_checks_the_half_slice_then_the_continuation():
    """Assembled at x0 = 0.05 and 0.025 only (``isolated``): the half slice passes, the continuation has no
    first-order motion."""
    why = _confirm_hit(isolated(), np.array([0.05, 0.005]), M0, np.array([H]), H, RTOL, TOL, 3)
    assert why == "the continuation from it stopped: no first-order motion at this configuration"


# ---- _confirm_hit's rules at their bounds (scripted corrector and continuation) ---------------------

def test_confirm_hit_accepts_a_half_slice_configuration_at_exactly_two_steps(monkeypatch):
    seen = _scripted(monkeypatch, {0.25: [1.0, 0]}, ([[0.5, 0], [3.0, 0]], None))
    assert _confirm_hit(stub(2), np.array([0.5, 0]), M0, np.array([0.5]), 0.5, RTOL, TOL, 2) is None
    assert seen == [(0.25, 1.0)]                                       # the slice b / 2, radius 2 h


def test_confirm_hit_moves_away_by_half_a_step_per_step_judged_at_the_last_point(monkeypatch):
    """From (1, 0), 4 steps of 0.5: ending at distance 1 + 4 * 0.5 / 2 = 2 counts, 1.75 does not."""
    _scripted(monkeypatch, {0.25: [0.25, 0]}, ([[1.0, 0], [1.1, 0], [1.2, 0], [1.3, 0], [2.0, 0]], None))
    assert _confirm_hit(stub(2), np.array([1.0, 0]), M0, np.array([0.5]), 0.5, RTOL, TOL, 4) is None
    _scripted(monkeypatch, {0.25: [0.25, 0]}, ([[1.0, 0], [1.3, 0], [1.5, 0], [1.7, 0], [1.75, 0]], None))
    why = _confirm_hit(stub(2), np.array([1.0, 0]), M0, np.array([0.5]), 0.5, RTOL, TOL, 4)
    assert why == "the continuation from it does not move away from the configuration"
