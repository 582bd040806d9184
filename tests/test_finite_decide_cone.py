"""The tangent-cone step of the finite analysis (module notes of :mod:`mobilitylab.analysis.finite`, step 5):
``_Search.along_cone``, the search for a branch along the second-order flexes before ``k = 1`` is rejected.

Three real cases: the flat quadrilateral tiling of the book (seed 1: the random slices of dimension 1 miss, the
cone finds the folding branch), the osculating trammel (the cone is the flex line, neither half of it extends) and
two bars stretched straight with the prestress test switched off (the cone is empty).  The rules of the step
themselves (both signs of at most ``MAX_CONE_DIRECTIONS`` directions, the recorded slices, the notes, the scale
handed to the cone search) are checked on a ``_Search`` whose ``_second_order._tangent_cone`` and
``_cone_branch`` are replaced by scripted ones (written for the mutation run of 2026-12-23).
"""

from __future__ import annotations

import numpy as np
import pytest
from finite_mechanisms import osculating_trammel, two_bars

from mobilitylab.analysis.finite import MAX_CONE_DIRECTIONS, _second_order, finite_mobility
from mobilitylab.analysis.finite._decide import FiniteResult, _Search
from mobilitylab.mechanisms import tilings as T

SLICE_KEYS = {"k", "found", "residual", "distance", "tangent_cone", "why"}
MISSED = "the random slices of dimension 1 missed; a branch was found along a second-order flex (tangent cone) " \
         "and followed for {} steps"
NONE_EXTENDS = "{} second-order flex direction(s) found; {} tried, none extends to a curve of assembled configurations"
EMPTY = "no second-order flex found: the tangent cone is {0} to the search's tolerance"


def cone_slices(r):
    return [s for s in r.slices if s.get("tangent_cone")]


# ---- the three real cases ----------------------------------------------------------------------------------

def test_flat_tiling_branch_is_found_along_the_cone_and_followed_for_three_steps_when_path_steps_is_two():
    # the book's example (module notes): seed 1, the random slices of dimension 1 miss; path_steps = 2 is
    # raised to the 3 steps of continuation the notes require of a cone branch
    r = finite_mobility(T.patch_mechanism(T.flat_patch(T.DEFAULT_QUAD, 3, 3)), seed=1, path_steps=2)
    assert (r.instantaneous, r.mobility, r.verdict) == (4, 1, "singular")
    assert r.notes == [MISSED.format(3)]
    cone = cone_slices(r)
    assert len(cone) == 1 and r.slices[-1] is cone[0]                 # the first direction, + sign, extends
    assert set(cone[0]) == SLICE_KEYS
    assert (cone[0]["k"], cone[0]["found"], cone[0]["why"]) == (1, True, None)
    assert cone[0]["residual"] < 1e-12 and 0.02 <= cone[0]["distance"] < 0.03
    # the start, the point found at distance h, then the 3 continuation steps
    assert len(r.path_ranks) == 5 and r.path_ranks[0] == r.rank and len(set(r.path_ranks[1:])) == 1
    assert r.path_ranks[1] > r.rank
    assert r.evidence["argument"] == "traced arc" and r.evidence["steps"] == 3


def test_osculating_trammel_tries_both_halves_of_its_one_cone_direction_and_says_so():
    r = finite_mobility(osculating_trammel())
    assert (r.mobility, r.verdict, r.method) == (0, "shaky", "slicing and continuation")
    assert r.notes == [NONE_EXTENDS.format(1, 2)]
    cone = cone_slices(r)
    assert len(cone) == 2                                             # +v and -v
    for s in cone:
        assert set(s) == SLICE_KEYS and (s["k"], s["found"]) == (1, False)
        assert s["why"] == "no assembled configuration on the slice at distance 0.02"
    # a cone that is not empty: the answer 0 is not "second-order rigidity"
    assert r.evidence["argument"].startswith("no assembled configuration found")


def test_two_straight_bars_without_the_prestress_test_have_an_empty_cone(monkeypatch):
    # the prestress test would decide (the form is definite); switched off, the cone search must find nothing
    monkeypatch.setattr(_second_order, "_prestress", lambda Qs, rng: (-1.0, np.ones(Qs.shape[0])))
    r = finite_mobility(two_bars())
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 0, "shaky")
    assert r.notes == [EMPTY]
    assert cone_slices(r) == [] and len(r.slices) == 3               # the 3 random slices of k = 1 only
    assert r.evidence["argument"].startswith("second-order rigidity")


# ---- the rules of the step, on scripted cone searches and branches -------------------------------------------

def search(path_steps=4, seed=0):
    """A ``_Search`` of the two straight bars (F = 1) up to step 3, and its empty result."""
    s = _Search(two_bars(), 1e-9, 0.02, 3, path_steps, seed)
    out = FiniteResult(0, "rigid", s.F)
    s.second_order(out)
    return s, out


def scripted(monkeypatch, cone, results):
    """``_tangent_cone`` returns ``cone`` (and records its arguments); ``_cone_branch`` returns the next of
    ``results`` (and records its arguments)."""
    calls = {"cone": [], "branch": []}

    def tangent_cone(Qs, size, rng):
        calls["cone"].append((Qs, size, rng))
        return cone

    def cone_branch(sm, J0, v, h, rtol, tol, steps):
        calls["branch"].append(dict(v=np.array(v), h=h, rtol=rtol, tol=tol, steps=steps))
        return results[len(calls["branch"]) - 1]

    monkeypatch.setattr(_second_order, "_tangent_cone", tangent_cone)
    monkeypatch.setattr(_second_order, "_cone_branch", cone_branch)
    return calls


def failed(why, residual=1e-3, distance=0.05):
    return {"ok": False, "x": None, "residual": residual, "distance": distance, "path": None, "why": why}


def test_every_direction_is_tried_with_both_signs_as_a_unit_flex(monkeypatch):
    s, out = search()
    calls = scripted(monkeypatch, [(np.array([1.0]), 0.0), (np.array([-1.0]), 1e-9)],
                     [failed(f"scripted {i}") for i in range(4)])
    assert s.along_cone(out) is False
    vs = [c["v"] for c in calls["branch"]]
    # the tangents handed over are the flexes V a and -V a: unit vectors in the flex space, coordinates +-a
    assert [float((s.V.T @ v)[0]) for v in vs] == pytest.approx([1.0, -1.0, -1.0, 1.0], abs=1e-12)
    assert [float(np.linalg.norm(v)) for v in vs] == pytest.approx([1.0] * 4, abs=1e-12)
    assert all((c["h"], c["rtol"], c["tol"], c["steps"]) == (0.02, 1e-9, 1e-8, 4) for c in calls["branch"])


def test_each_try_is_recorded_as_a_tangent_cone_slice_with_the_reason_it_failed(monkeypatch):
    s, out = search()
    results = [failed("scripted: no point", 1e-3, 0.05), failed("scripted: stopped", 2e-4, 0.07)]
    scripted(monkeypatch, [(np.array([1.0]), 0.0)], results)
    assert s.along_cone(out) is False
    assert out.slices == [
        {"k": 1, "found": False, "residual": 1e-3, "distance": 0.05, "tangent_cone": True,
         "why": "scripted: no point"},
        {"k": 1, "found": False, "residual": 2e-4, "distance": 0.07, "tangent_cone": True,
         "why": "scripted: stopped"}]
    assert out.notes == [NONE_EXTENDS.format(1, 2)]
    assert s.found == {} and s.cone_path == [] and s.cone_empty is False


def test_three_directions_none_extending_are_six_tries(monkeypatch):
    s, out = search()
    cone = [(np.array([1.0]), 0.0), (np.array([1.0]), 0.0), (np.array([-1.0]), 0.0)]
    scripted(monkeypatch, cone, [failed("scripted") for _ in range(6)])
    assert s.along_cone(out) is False
    assert len(out.slices) == 6
    assert out.notes == ["3 second-order flex direction(s) found; 6 tried, none extends to a curve of assembled "
                         "configurations"]


def test_at_most_eight_directions_are_tried_of_a_larger_cone(monkeypatch):
    assert MAX_CONE_DIRECTIONS == 8                                   # the documented bound
    s, out = search(path_steps=1)                                     # raised to 3 continuation steps
    cone = [(np.array([1.0 if i % 2 else -1.0]), 0.0) for i in range(11)]
    calls = scripted(monkeypatch, cone, [failed("scripted") for _ in range(22)])
    assert s.along_cone(out) is False
    assert len(calls["branch"]) == 16 and len(cone_slices(out)) == 16
    assert {c["steps"] for c in calls["branch"]} == {3}
    assert out.notes == ["11 second-order flex direction(s) found; 16 tried, none extends to a curve of assembled "
                         "configurations"]


def test_the_first_branch_that_extends_ends_the_search(monkeypatch):
    s, out = search(path_steps=6)
    xs = [np.full(s.n, 0.01 * i) for i in range(1, 7)]               # the point at h and 5 steps
    x = xs[0]
    path = (xs, [2, 3, 3, 3, 3, 3], [0.0] * 6)
    ok = {"ok": True, "x": x, "residual": 3e-13, "distance": 0.021, "path": path}   # no "why": it passed
    calls = scripted(monkeypatch, [(np.array([1.0]), 0.0), (np.array([-1.0]), 0.0)],
                     [failed("scripted: first"), failed("scripted: second"), ok, failed("never asked")])
    assert s.along_cone(out) is True
    assert len(calls["branch"]) == 3 and calls["branch"][-1]["steps"] == 6
    assert [sl["why"] for sl in out.slices] == ["scripted: first", "scripted: second", None]
    assert out.slices[-1] == {"k": 1, "found": True, "residual": 3e-13, "distance": 0.021, "tangent_cone": True,
                              "why": None}
    assert out.notes == [MISSED.format(5)]
    assert list(s.found) == [1] and s.found[1] is x                   # found for k = 1
    assert s.cone_path == [path] and s.cone_empty is False


def test_an_empty_cone_is_recorded_with_no_slices(monkeypatch):
    s, out = search()
    calls = scripted(monkeypatch, [], [])
    assert s.along_cone(out) is False
    assert calls["branch"] == [] and out.slices == []
    assert out.notes == [EMPTY]
    assert s.cone_empty is True


def test_the_cone_search_is_scaled_by_the_largest_form_of_one_residual_row(monkeypatch):
    # the scale is the largest Frobenius norm of the forms S_i, one per residual row (module notes, step 5):
    # rows of norms 1, 2 and 0 give 2 (all of them together would be sqrt 5)
    s, out = search()
    s.S2 = np.array([[[1.0, 0.0], [0.0, 0.0]], [[0.0, 2.0], [0.0, 0.0]], [[0.0, 0.0], [0.0, 0.0]]])
    calls = scripted(monkeypatch, [], [])
    s.along_cone(out)
    (Qs, size, _), = calls["cone"]
    assert size == 2.0 and Qs is s.Qs


def test_the_cone_search_of_the_real_forms_gets_their_largest_row_norm(monkeypatch):
    # two straight bars, h = 1: the forms of the three residual rows, by a second method (sum of squares per row)
    s, out = search()
    calls = scripted(monkeypatch, [], [])
    s.along_cone(out)
    expected = max(float(np.sqrt(np.sum(row * row))) for row in s.S2)
    assert s.S2.shape[0] == 3 and expected > 0
    assert calls["cone"][0][1] == pytest.approx(expected, rel=1e-14)


def test_the_cone_search_is_seeded_the_same_on_every_run(monkeypatch):
    draws = []
    for _ in range(2):
        s, out = search(seed=7)
        calls = scripted(monkeypatch, [], [])
        s.along_cone(out)
        draws.append(calls["cone"][0][2].random(4))
    s, out = search(seed=8)
    calls = scripted(monkeypatch, [], [])
    s.along_cone(out)
    assert np.array_equal(draws[0], draws[1])                        # the same seed, the same starts
    assert not np.array_equal(draws[0], calls["cone"][0][2].random(4))   # another seed, other starts
