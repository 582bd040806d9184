"""Tests of mobilitylab.mechanisms.fourbars: four-bar output angle (4.9)-(4.10) and the chain of four four-bars."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize

from mobilitylab.analysis.grubler import grubler
from mobilitylab.analysis.report import analyze
from mobilitylab.core.errors import MechanismError
from mobilitylab.mechanisms.fourbars import (
    FourFourBars,
    output_angle,
    output_angle_symbolic,
)

GENERIC = FourFourBars.generic()
PARA = FourFourBars.parallelograms()
PHI1 = np.radians(np.arange(-180, 180, 3))


@settings(max_examples=60)
@given(st.floats(0.5, 3), st.floats(0.5, 3), st.floats(0.5, 3), st.floats(0.5, 3), st.floats(-np.pi, np.pi),
       st.sampled_from([1, 2]))
def test_output_angle_closes_the_loop(l, r1, a, r2, phi, k):
    psi = float(output_angle(phi, l, r1, a, r2, k))
    assume(np.isfinite(psi))
    coupler = np.hypot(l + r2 * np.cos(psi) - r1 * np.cos(phi), r2 * np.sin(psi) - r1 * np.sin(phi))
    assert abs(coupler - a) < 1e-9


def test_two_modes_differ_and_impossible_inputs_give_nan():
    p1 = output_angle(0.3, 2.0, 1.0, 1.8, 1.5, 1)
    p2 = output_angle(0.3, 2.0, 1.0, 1.8, 1.5, 2)
    assert abs(p1 - p2) > 0.1
    assert np.isnan(output_angle(0.0, 5.0, 1.0, 1.0, 1.0, 1))
    with pytest.raises(MechanismError, match="mode"):
        output_angle(0.0, 1, 1, 1, 1, 3)


def test_symbolic_derivation_gives_the_book_formulas():
    import sympy as sp

    d = output_angle_symbolic()
    s = d["symbols"]
    l, r1, a, r2, phi = s["l"], s["r1"], s["a"], s["r2"], s["phi"]
    assert sp.simplify(d["A"] - 2 * r2 * (l - r1 * sp.cos(phi))) == 0
    assert sp.simplify(d["B"] + 2 * r1 * r2 * sp.sin(phi)) == 0
    assert sp.simplify(d["C"] - (2 * r1 * l * sp.cos(phi) - (r1**2 + l**2 + r2**2 - a**2))) == 0
    # SymPy's two roots are the book's two roots (as a set), checked at random numbers
    rng = np.random.default_rng(0)
    for _ in range(5):
        A, B = rng.normal(size=2)
        C = 0.5 * np.hypot(A, B) * rng.uniform(-1, 1)
        sub = {s["A"]: A, s["B"]: B, s["C"]: C}
        mine = sorted((float(c.subs(sub)), float(v.subs(sub))) for c, v in d["solutions"])
        book = sorted((float(c.subs(sub)), float(v.subs(sub))) for c, v in d["book"])
        assert np.allclose(mine, book, atol=1e-12)


def test_counts_both_ways():
    assert grubler(n=12, joint_freedoms=[1] * 16, D=3) == 1
    assert grubler(n=4, joint_freedoms=[1] * 4, D=3) == 1
    ref = GENERIC.reference()
    m12 = GENERIC.mechanism(ref["phi1"], ref["phi2"], ref["phi3"], ref["modes"])
    m4 = GENERIC.joint_mechanism(ref["phi1"], ref["phi2"], ref["phi3"], ref["modes"])
    assert (m12.n, m12.m, m4.n, m4.m) == (12, 16, 4, 4)
    for m in (m12, m4):
        r = analyze(m)
        assert (r["grubler"], r["instantaneous"], r["defect"]) == (1, 1, 0)


def test_points_depend_on_the_right_angles():
    modes = (1, 1, 2)
    a = GENERIC.points(0.5, 1.0, -0.9, modes)
    b = GENERIC.points(0.6, 1.0, -0.8, modes)
    c = GENERIC.points(0.5, 1.1, -0.9, modes)
    for key in ("P1", "P3"):
        assert not np.allclose(a[key], b[key]) and not np.allclose(a[key], c[key])
    for key in ("P2", "P4"):                 # body 4 hangs on body 1 by four-bar 3 alone
        assert np.allclose(a[key], c[key]) and not np.allclose(a[key], b[key])


@pytest.fixture(scope="module")
def generic_solutions():
    return {m: GENERIC.solve(m, PHI1, grid=90) for m in GENERIC.combinations()}


def test_generic_classification(generic_solutions):
    with_solutions = {m for m, s in generic_solutions.items() if len(s["points"])}
    assert with_solutions == set(GENERIC.combinations()) - {(1, 2, 1)}
    for m, s in generic_solutions.items():
        assert not s["identical"].any()
        for p in s["points"]:
            assert max(abs(v) for v in GENERIC.constraints(*p, m)) < 1e-10
            assert GENERIC.local_mobility(*p, m) == 1


def test_combination_without_solutions_is_certified():
    """No real solution at all for modes (1, 2, 1): the residual stays far from zero."""
    m = (1, 2, 1)
    g = np.linspace(-np.pi, np.pi, 40, endpoint=False)
    A, B, C = np.meshgrid(g, g, g, indexing="ij")
    f1, f2 = GENERIC.constraints(A, B, C, m)
    v = f1**2 + f2**2
    assert np.nanmin(v) > 0.5
    order = np.argsort(np.where(np.isfinite(v), v, np.inf).ravel())[:10]
    for i in order:
        x0 = [A.ravel()[i], B.ravel()[i], C.ravel()[i]]
        r = minimize(lambda x: np.nan_to_num(sum(np.array(GENERIC.constraints(*x, m)) ** 2), nan=1e3), x0,
                     method="Nelder-Mead")
        assert r.fun > 0.5


def test_rank_and_finite_agree_with_the_classification(generic_solutions):
    rng = np.random.default_rng(1)
    for m, s in generic_solutions.items():
        pts = s["points"]
        for p in pts[rng.choice(len(pts), size=min(3, len(pts)), replace=False)] if len(pts) else []:
            r = analyze(GENERIC.mechanism(*p, m))
            assert (r["instantaneous"], r["defect"]) == (1, 0)
            assert r["finite"] == 1


def test_parallelograms_make_the_constraints_identical():
    # phi in (0, pi) is the parallelogram branch k = 1 of each four-bar
    g = np.linspace(0.2, 2.9, 25)
    A, B, C = np.meshgrid(g, g, g, indexing="ij")
    f1, f2 = PARA.constraints(A, B, C, (1, 1, 1))
    assert np.nanmax(np.abs(f1 - f2)) < 1e-12
    for fb in PARA.fourbars:
        L = fb.lengths
        assert np.allclose(output_angle(g, L["l"], L["r1"], L["a"], L["r2"], 1), g)
    s = PARA.solve((1, 1, 1), np.radians([40.0, 90.0]), grid=60)
    assert s["identical"].any()
    p = s["points"][s["identical"]][0]
    assert PARA.local_mobility(*p, (1, 1, 1)) == 2
    r = analyze(PARA.mechanism(*p, (1, 1, 1)))
    assert (r["instantaneous"], r["defect"]) == (2, 1)
    r4 = analyze(PARA.joint_mechanism(*p, (1, 1, 1)))
    assert (r4["grubler"], r4["instantaneous"], r4["defect"]) == (1, 2, 1)


def test_anti_parallelogram_mode_is_not_identical():
    s = PARA.solve((2, 1, 1), np.radians([60.0]), grid=60)
    assert len(s["points"]) > 0 and not s["identical"].any()          # isolated roots only: F = 1
    for p in s["points"]:
        f1, f2 = PARA.constraints(*p, (2, 1, 1))
        assert abs(f1) < 1e-8 and abs(f2) < 1e-8
    f1, f2 = PARA.constraints(np.radians(60.0), 1.0, 1.0, (2, 1, 1))
    assert abs(f1 - f2) > 1e-3


def test_mechanism_refuses_an_open_configuration():
    with pytest.raises(MechanismError, match="does not close"):
        GENERIC.mechanism(0.5, 0.5, 0.5, (1, 1, 1))
