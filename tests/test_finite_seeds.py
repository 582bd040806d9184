"""The finite verdict of the six-rod platform in a linear complex (Wittenburg, Kinematics, Sect. 4.2.1, last
paragraph: shaky, F = 7 with the six idle spins of the rods, finite 6) for several seeds, and the rule of
``_confirm_hit`` that fixed it: a slice hit of dimension ``k`` needs ``k`` first-order motions there.

Along the platform's flex the obstruction is small (a scaled residual of about ``0.008 t^2`` for a platform
coordinate ``t``), so a point slice (``k = F = 7``) at distance ``h = 0.02`` whose platform part is below
about ``1.1e-3`` meets configurations within ``10 rtol``: the rods spun, the platform moved by ``t``.  That
happened for the seeds 2, 11, 12, 13 and 15 of 0-19 (seed 2: ``t = 1.9e-6``); the half slice and the
continuation (along the spins) confirmed it and the answer was 7, "singular" (the rank 30 there, 29 at
``x = 0``).  The loop Jacobian at such a hit has 6 first-order motions, fewer than 7: rejected."""

from __future__ import annotations

import numpy as np
import pytest
from finite_mechanisms import TwoVariableModel

from mobilitylab.analysis.finite import finite_mobility
from mobilitylab.analysis.finite._second_order import _confirm_hit
from mobilitylab.mechanisms.catalogue import build

SIX = "six-rod platform in a linear complex"


@pytest.fixture(scope="module")
def six_rod():
    return build(SIX)


@pytest.mark.parametrize("seed, method", [(2, "dense"), (12, "dense"), (2, "sparse")])
def test_six_rod_platform_in_a_linear_complex_is_shaky_for_seeds_whose_point_slice_met_the_spun_rods(
        six_rod, seed, method):
    r = finite_mobility(six_rod, seed=seed, method=method)
    assert (r.instantaneous, r.idle, r.rank) == (7, 6, 29)
    assert (r.mobility, r.mobility_without_idle, r.verdict) == (6, 0, "shaky")
    sevens = [s for s in r.slices if s["k"] == 7]
    assert sevens and not any(s["found"] for s in sevens)
    assert any("6 first-order motion(s), fewer than the dimension 7" in (s.get("why") or "") for s in sevens)


def test_a_count_below_the_idle_freedoms_says_that_the_slices_failed(six_rod):
    """Sparse path, seed 13: the three k = 6 slices do not converge and the search answers 5, one fewer than
    the six idle spins (finite motions): a known failure of the slices, which the result must say.  With the
    seed 0 the count is 6, the idle freedoms, and there is no such note."""
    r = finite_mobility(six_rod, seed=13, method="sparse")
    assert (r.mobility, r.idle, r.verdict) == (5, 6, "shaky")
    assert not any(s["found"] for s in r.slices if s["k"] == 6)
    assert ("finite mobility 5 is below the 6 idle freedom(s): no slice of dimension 6 met a confirmed configuration; "
            "an idle freedom of lower pairs (every joint type but U and slot) is a finite motion, so unless a U or "
            "slot joint carries one this is a failure of the slices, not a result (run again with another seed)"
            in r.notes)
    r0 = finite_mobility(six_rod, seed=0, method="sparse")
    assert (r0.mobility, r0.idle) == (6, 6)
    assert not any("idle freedom" in n for n in r0.notes)


H, RTOL, TOL = 0.05, 1e-9, 1e-8


def test_confirm_hit_rejects_a_point_slice_next_to_a_line_with_a_small_obstruction():
    """Residual 1e-3 x1^2: assembled on the line x1 = 0 only (dimension 1).  The point slice x = (0.05,
    0.002) (k = 2) has the residual 4e-9 < 1e-8, so does the half slice, and the continuation runs along the
    line; but the Jacobian (0, 4e-6) has rank 1: one first-order motion, fewer than 2."""
    sm = TwoVariableModel(lambda x: ([1e-3 * x[1] ** 2], [[0.0, 2e-3 * x[1]]]))
    hit = np.array([H, 0.002])
    why = _confirm_hit(sm, hit, np.eye(2), hit, H, RTOL, TOL, 3)
    assert why == "the loop Jacobian at it has 1 first-order motion(s), fewer than the dimension 2 tested"


def test_confirm_hit_accepts_a_point_slice_where_every_direction_is_a_motion():
    """Residual identically 0 (every configuration assembled, dimension 2): Jacobian rank 0, two
    first-order motions for k = 2: confirmed."""
    sm = TwoVariableModel(lambda x: ([0.0], [[0.0, 0.0]]))
    hit = np.array([H, 0.002])
    assert _confirm_hit(sm, hit, np.eye(2), hit, H, RTOL, TOL, 3) is None


def test_confirm_hit_takes_the_rank_at_the_hit_not_along_the_continuation():
    """Residual x1 (x2 - 0.1): assembled on the lines x1 = 0 and x2 = 0.1 (dimension 1), which cross at
    (0, 0.1).  The point slice x = (0, 0.05) (k = 2) lies on the line x1 = 0, with the Jacobian
    (x2 - 0.1, x1) = (-0.05, 0): rank 1, one first-order motion, fewer than 2.  The continuation along the
    line reaches the crossing, where the Jacobian vanishes (two first-order motions): the rank that decides
    is the hit's own."""
    sm = TwoVariableModel(lambda x: ([x[0] * (x[1] - 0.1)], [[x[1] - 0.1, x[0]]]))
    hit = np.array([0.0, H])
    why = _confirm_hit(sm, hit, np.eye(2), hit, H, RTOL, TOL, 3)
    assert why == "the loop Jacobian at it has 1 first-order motion(s), fewer than the dimension 2 tested"
