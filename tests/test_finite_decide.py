"""How ``finite_mobility`` reports what it found (``_Search.finish``, ``second_order``, ``_stress_span``,
``_has_lines`` in ``mobilitylab.analysis.finite._decide``): the evidence fields, the ranks along the path,
the notes, and the sparse path's projected forms, on small planar mechanisms whose answers are worked by hand.

The mechanisms (planar, revolute and prismatic joints):

* the elliptic trammel (a bar sliding with its ends on the two axes) with its midpoint pinned to a rod from
  the origin: the midpoint traces a circle about the origin, so the rod is redundant: one self-stress, one
  flex, mobile (6 joint variables, 3 loop rows per loop, 2 loops, rank 5);
* the same with the rod from the centre of curvature of the ellipse of a point off the middle (the
  osculating trammel): the flex is second order but a third-order obstruction stops it: shaky;
* two bars pinned end to end between two fixed points, straight: shaky;
* the change-point four-bar folded flat (ground 2, crank 1, coupler 2, rocker 1): two first-order flexes,
  two one-dimensional branches cross there: singular, finite mobility 1.
"""

from __future__ import annotations

import types

import numpy as np
import pytest
from finite_mechanisms import change_point_fourbar, osculating_trammel, two_bars

from mobilitylab.analysis.finite import DEFAULT_STEP, finite_mobility
from mobilitylab.analysis.finite import _decide as decide
from mobilitylab.analysis.finite import _second_order as second_order_mod
from mobilitylab.analysis.finite._decide import SPAN_TOL, _Search
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build

H = DEFAULT_STEP


def circle_trammel(theta=0.3, length=2.0):
    """Sliders on the x and y axes carry the ends of a bar of ``length``; its midpoint is pinned to a rod from
    the origin (the midpoint is at distance length / 2 from the origin at every bar angle)."""
    A, B = (length * np.cos(theta), 0.0), (0.0, length * np.sin(theta))
    C = (A[0] / 2, B[1] / 2)
    return Mechanism([Joint("P", ("frame", "s1"), axis=(1, 0)), Joint("R", ("s1", "bar"), point=A),
                      Joint("P", ("frame", "s2"), axis=(0, 1)), Joint("R", ("s2", "bar"), point=B),
                      Joint("R", ("bar", "rod"), point=C), Joint("R", ("rod", "frame"), point=(0.0, 0.0))],
                     motion="planar")


# --------------------------------------------------------------------------- _has_lines: the note of "unavailable"
def test_point_contacts_are_unavailable_with_the_note_on_rods():
    r = finite_mobility(build("five-point contact"))
    assert r.mobility is None and r.verdict.startswith("unavailable: 'lines'")
    assert r.notes == ["model rods with two ball joints as bodies instead"]


def test_twists_joints_are_unavailable_without_the_note_on_rods():
    """A twists joint and two revolutes: no point contact, so no advice about rods."""
    m = Mechanism([Joint("twists", ("frame", "bar"), twists=[[1, 0, 0]]), Joint("R", ("bar", "link"), point=(1, 0)),
                   Joint("R", ("link", "frame"), point=(2, 1))], motion="planar")
    r = finite_mobility(m)
    assert r.mobility is None and r.verdict.startswith("unavailable: 'twists'")
    assert r.notes == [] and r.evidence["argument"] == "none"


# --------------------------------------------------------------------------- finish: a traced arc
@pytest.mark.parametrize("steps", [1, 4])
def test_traced_arc_evidence_counts_the_steps_and_their_length(steps):
    """Every continuation step moves ``h`` along the tangent and corrects across it by ``O(h^2)`` on this
    smooth curve, so the arc length lies between ``steps h`` and ``steps h (1 + 1e-4)``."""
    h = 0.025
    r = finite_mobility(circle_trammel(), step=h, path_steps=steps)
    assert (r.instantaneous, r.mobility, r.verdict, r.rank) == (1, 1, "mobile", 5)
    e = r.evidence
    assert set(e) == {"argument", "length", "steps", "largest_residual", "step"}
    assert e["argument"] == "traced arc" and e["steps"] == steps and e["step"] == h
    assert steps * h <= e["length"] <= steps * h * (1 + 1e-4)
    assert len(r.path_residuals) == steps + 1 and e["largest_residual"] == max(r.path_residuals) < 1e-12
    # the start, the confirmed slice hit, and one rank per continuation step: the rank 5 everywhere
    assert r.path_ranks == [5] * (steps + 2)
    assert r.notes == []


def test_without_continuation_steps_the_confirmed_slice_is_the_evidence():
    r = finite_mobility(circle_trammel(), path_steps=0)
    assert (r.mobility, r.verdict) == (1, "mobile")
    assert r.evidence == {"argument": "confirmed slices (each continued away from the configuration)", "step": H}
    assert r.path_ranks == [5, 5] and r.path_residuals == []


def _stopping_continuation(keep):
    """The real continuation, cut after ``keep`` steps and reported as stopped."""
    real = decide._continue

    def cont(sm, x0, t0, steps, h, rtol, tol):
        xs, ranks, res, _ = real(sm, x0, t0, keep, h, rtol, tol)
        return xs, ranks, res, "a test stop"
    return cont


@pytest.mark.parametrize("keep", [0, 2])
def test_a_stopped_continuation_is_noted_with_its_steps(monkeypatch, keep):
    monkeypatch.setattr(decide, "_continue", _stopping_continuation(keep))
    r = finite_mobility(circle_trammel(), path_steps=4)
    assert r.notes == [f"continuation stopped after {keep} steps: a test stop"]
    if keep == 0:      # no arc beyond the start: the confirmed slice decided
        assert r.evidence == {"argument": "confirmed slices (each continued away from the configuration)",
                              "step": H}
    else:
        assert r.evidence["argument"] == "traced arc" and r.evidence["steps"] == keep
        assert keep * H <= r.evidence["length"] <= keep * H * (1 + 1e-4)


# --------------------------------------------------------------------------- finish: singular, shaky
def test_singular_evidence_lists_the_branches_without_why():
    r = finite_mobility(change_point_fourbar())
    assert (r.instantaneous, r.mobility, r.verdict) == (2, 1, "singular")
    e = r.evidence
    assert e["argument"] == "confirmed slices (each continued away from the configuration)" and e["step"] == H
    hits = [s for s in r.slices if s["found"]]
    assert len(hits) == 1 and hits[0]["why"] is None
    assert len(e["branches"]) == 1
    branch = e["branches"][0]
    assert set(branch) == {"k", "found", "residual", "distance"}
    assert branch["k"] == 1 and branch["found"] is True and branch["residual"] < 1e-12
    assert H <= branch["distance"] <= 4 * H


def test_no_assembled_configuration_when_the_second_order_flex_does_not_extend():
    """The osculating trammel: 3 random slices of dimension 1, then the one second-order flex with both
    signs: 5 slices, none found."""
    r = finite_mobility(osculating_trammel())
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 0, "shaky")
    assert r.evidence == {"argument": "no assembled configuration found: no slice met them and no second-order "
                                      "flex extends", "slices": 5}
    assert len(r.slices) == 5 and not any(s["found"] for s in r.slices)


def test_second_order_rigidity_when_the_tangent_cone_is_empty(monkeypatch):
    """Two straight bars with the prestress test switched off: the one flex has ``Q != 0``, so the tangent
    cone is empty, and the 3 random slices of dimension 1 are the only ones."""
    monkeypatch.setattr(second_order_mod, "_prestress", lambda Qs, rng: (-1.0, None))
    r = finite_mobility(two_bars())
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 0, "shaky")
    assert set(r.evidence) == {"argument", "slices"}
    assert r.evidence["argument"].startswith("second-order rigidity") and r.evidence["slices"] == 3
    assert len(r.slices) == 3 and not any(s["found"] for s in r.slices)


# --------------------------------------------------------------------------- _stress_span on hand-made forms
class _NoSolve:
    """A stand-in sparse model whose minimum-norm solve returns zero (the forms are their own projections)."""

    def min_norm(self, J, Z, s):
        return np.zeros(J.J.shape[1])


def _span_of(S2):
    nrows, F, _ = S2.shape
    fake = types.SimpleNamespace(S2=S2, F=F, J0=types.SimpleNamespace(J=np.zeros((nrows, 1))), V=None,
                                 sm=_NoSolve(), model=types.SimpleNamespace(nrows=nrows))
    return _Search._stress_span(fake)


def test_stress_span_cuts_at_span_tol_times_the_largest_row():
    """Three rows with one form each: row norms 1, 1, eps (so the largest row is 1, the Frobenius norm of all
    sqrt(2)); singular values 1, 1, eps.  eps = 1.2 SPAN_TOL is kept (relative to the largest row), 0.8 is not."""
    a = 1 / np.sqrt(2)
    for eps, kept in [(1.2 * SPAN_TOL, 3), (0.8 * SPAN_TOL, 2)]:
        S2 = np.zeros((3, 2, 2))
        S2[0, 0, 0] = 1.0
        S2[1, 0, 1] = S2[1, 1, 0] = a
        S2[2, 1, 1] = eps
        W, PS = _span_of(S2)
        assert W.shape == (3, kept)
        assert np.allclose(W.T @ W, np.eye(kept), atol=1e-12)
        assert np.array_equal(PS, S2)
    # the kept span: the first two rows always, the third only with eps above the cut
    assert np.allclose(np.abs(W), [[1, 0], [0, 1], [0, 0]], atol=1e-12) or \
        np.allclose(np.abs(W), [[0, 1], [1, 0], [0, 0]], atol=1e-12)


def test_stress_span_of_vanishing_forms_is_one_zero_column():
    W, PS = _span_of(np.zeros((3, 2, 2)))
    assert W.shape == (3, 1) and not W.any() and not PS.any()


# --------------------------------------------------------------------------- second_order: both paths, the same slices
def test_dense_and_sparse_paths_try_the_same_slices_after_the_prestress_search():
    """The change-point four-bar (one self-stress, two flexes): the sparse path draws as many numbers from the
    slices' stream as the dense prestress search does, so both try the same slices, in the same order, and meet
    the assembled configurations at the same points (to the solvers' accuracy)."""
    d = finite_mobility(change_point_fourbar(), method="dense")
    s = finite_mobility(change_point_fourbar(), method="sparse")
    assert (d.mobility, d.verdict) == (s.mobility, s.verdict) == (1, "singular")
    assert d.second_order_forms.shape == s.second_order_forms.shape == (1, 2, 2)
    assert d.prestress_margin < 0 and s.prestress_margin < 0        # an indefinite form: not prestress stable
    assert len(d.slices) == len(s.slices) == 4
    assert [(x["k"], x["found"]) for x in d.slices] == [(x["k"], x["found"]) for x in s.slices]
    assert np.allclose([x["distance"] for x in d.slices], [x["distance"] for x in s.slices], rtol=0, atol=1e-9)
    assert d.path_ranks == s.path_ranks == [2, 3]


def two_flat_fourbars():
    """Two change-point four-bars folded flat on the same frame (grounds 2, cranks 1 and 1.5): two self-stresses,
    four flexes, each loop's form indefinite."""
    def fourbar(P, names):
        return [Joint("R", (names[i], names[(i + 1) % 4]), point=P[i]) for i in range(4)]
    return Mechanism(fourbar([(0, 0), (1, 0), (3, 0), (2, 0)], ("frame", "c1", "k1", "r1"))
                     + fourbar([(0, 1), (1.5, 1), (3.5, 1), (2, 1)], ("frame", "c2", "k2", "r2")), motion="planar")


def _best_smallest_eigenvalue(Qs):
    """max over unit w = (cos t, sin t) of the smallest eigenvalue of w_0 Q_0 + w_1 Q_1, by a grid on the circle
    refined twice around its best point."""
    def lam(t):
        return np.linalg.eigvalsh(np.cos(t)[:, None, None] * Qs[0] + np.sin(t)[:, None, None] * Qs[1])[:, 0]
    t = np.linspace(0, 2 * np.pi, 3601)
    for width in (2 * np.pi / 3600, 1e-5):
        v = lam(t)
        best = t[np.argmax(v)]
        t = np.linspace(best - width, best + width, 2001)
    return float(lam(t).max())


def test_sparse_prestress_search_is_seeded_and_finds_the_best_stress():
    """The sparse path's prestress search draws its starts from a stream of ``seed``: the same seed gives the
    same margin, bit for bit; and the margin is (to 1e-4, never above) the best smallest eigenvalue over the
    unit stresses, found here by a grid on the circle of the two projected forms."""
    a = finite_mobility(two_flat_fourbars(), method="sparse", path_steps=1)
    b = finite_mobility(two_flat_fourbars(), method="sparse", path_steps=1)
    assert a.second_order_forms.shape == (2, 4, 4) and (a.instantaneous, a.mobility) == (4, 2)
    assert a.prestress_margin == b.prestress_margin
    best = _best_smallest_eigenvalue(a.second_order_forms)
    assert best < -0.1                                      # no stress makes both indefinite forms definite
    assert best - 1e-4 <= a.prestress_margin <= best + 1e-8
