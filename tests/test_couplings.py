"""Tests of mobilitylab.mechanisms.couplings: the plane-symmetric homokinetic coupling and Hooke's joint."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.analysis.report import analyze
from mobilitylab.core.errors import MechanismError
from mobilitylab.mechanisms.couplings import (
    HomokineticCoupling,
    hooke_mechanism,
    hooke_output_angle,
    hooke_ratio,
    hooke_symbolic,
    sigma_normal,
)
from mobilitylab.viz.couplings import CouplingRenderer

CP = HomokineticCoupling()
PHI = np.linspace(0.0, 2 * np.pi, 97)


@pytest.fixture(scope="module", params=[0.0, 10.0, 20.0, 30.0, 40.0])
def traced(request):
    beta = np.radians(request.param)
    return beta, CP.trace(PHI, beta)


def test_closure_solved_everywhere(traced):
    beta, sol = traced
    res = max(np.linalg.norm(CP.residual(p, beta, x)) for p, x in zip(PHI, sol))
    assert res < 1e-13


def test_chain_stays_symmetric_and_homokinetic(traced):
    beta, sol = traced
    assert max(CP.symmetry_error(p, beta, x) for p, x in zip(PHI, sol)) < 1e-12
    assert np.max(np.abs(sol[:, 0] - PHI)) < 1e-12                       # phi2 = phi1
    assert max(abs(CP.ratio(p, beta, x) - 1.0) for p, x in zip(PHI, sol)) < 1e-12
    assert min(CP.condition(p, beta, x) for p, x in zip(PHI, sol)) > 0.1  # never near a branch point


def test_point_A_lies_in_sigma():
    beta = np.radians(25)
    sol = CP.trace([0.0, 0.7, 1.9], beta)
    for p, x in zip([0.0, 0.7, 1.9], sol):
        A = CP.point_A(p, beta, x)
        assert abs(sigma_normal(beta) @ A) < 1e-12


@settings(max_examples=25)
@given(st.floats(0.0, 2 * np.pi), st.floats(0.0, np.radians(40)),
       st.lists(st.floats(-0.05, 0.05), min_size=3, max_size=3))
def test_newton_from_a_perturbed_guess_finds_the_symmetric_solution(phi1, beta, noise):
    guess = np.array([phi1, 0.0, 0.0])
    x_sym = CP.trace([phi1], beta, guess=guess)[0]
    x = CP.solve(phi1, beta, x_sym + np.array(noise))
    assert CP.symmetry_error(phi1, beta, x) < 1e-12


def test_jacobian_is_the_derivative_of_the_residual():
    rng = np.random.default_rng(4)
    for _ in range(5):
        phi1, beta = rng.uniform(0, 6), rng.uniform(0, 0.7)
        x = rng.normal(size=3)
        J, d1 = CP.jacobian(phi1, beta, x)
        h = 1e-6
        num = np.column_stack([(CP.residual(phi1, beta, x + h * e) - CP.residual(phi1, beta, x - h * e)) / (2 * h)
                               for e in np.eye(3)])
        assert np.allclose(J, num, atol=1e-8)
        assert np.allclose(d1, (CP.residual(phi1 + h, beta, x) - CP.residual(phi1 - h, beta, x)) / (2 * h),
                           atol=1e-8)


def test_beyond_the_design_range_the_branch_point_is_reached():
    """At 50 degrees the closure Jacobian becomes (nearly) singular somewhere in the turn."""
    beta = np.radians(50)
    grid = np.linspace(0, 2 * np.pi, 181)
    sol = CP.trace(grid, beta)                        # the trace itself still succeeds at 50 degrees
    assert len(sol) == len(grid)
    assert min(CP.condition(p, beta, x) for p, x in zip(grid, sol)) < 0.01
    # inside the design range (30 and 40 degrees) it stays well conditioned
    for deg in (30, 40):
        b30 = np.radians(deg)
        assert min(CP.condition(p, b30, x) for p, x in zip(grid, CP.trace(grid, b30))) > 0.1


@pytest.mark.parametrize("held, F, d", [(None, 3, 0), ("bearing", 1, 3), ("bearing only", 1, 0)])
def test_rank_and_finite_mobility(held, F, d):
    beta = np.radians(30)
    x = CP.trace([0.0, 2.0], beta)[-1]
    m = CP.mechanism(2.0, beta, x, held=held)
    assert m.n == 5
    r = analyze(m)
    assert (r["instantaneous"], r["defect"]) == (F, d)
    assert r["finite"] == F


def test_rank_motion_has_equal_shaft_rates():
    beta = np.radians(35)
    x = CP.trace([0.0, 1.2], beta)[-1]
    m = CP.mechanism(1.2, beta, x, held="bearing only")
    r = instantaneous_mobility(m)
    cols = {m.pairs[k].label: c for c, (k, _) in enumerate(r.system.columns)}
    q = r.motions[:, 0]
    rate3 = q[cols["joint 'R3' (#1)"]]
    rate4 = [q[c] for lab, c in cols.items() if "R4" in lab][0]
    assert abs(rate4 / rate3 - 1.0) < 1e-10


def test_bad_geometry_is_rejected():
    with pytest.raises(MechanismError, match="s0"):
        HomokineticCoupling(s0=(0.1, 2.0, 0.6))
    with pytest.raises(MechanismError, match="held"):
        CP.mechanism(0.0, 0.0, np.zeros(3), held="glued")


# --------------------------------------------------------------------------- Hooke
@settings(max_examples=40)
@given(st.floats(-10, 10), st.floats(0.01, 1.4))
def test_hooke_angle_relation_and_ratio(phi1, beta):
    phi2 = float(hooke_output_angle(phi1, beta))
    assert abs(np.sin(phi2) * np.cos(phi1) - np.cos(beta) * np.sin(phi1) * np.cos(phi2)) < 1e-12
    assert abs(phi2 - phi1) < np.pi / 2
    h = 1e-6
    num = (hooke_output_angle(phi1 + h, beta) - hooke_output_angle(phi1 - h, beta)) / (2 * h)
    assert abs(num - hooke_ratio(phi1, beta)) < 1e-6
    r = float(hooke_ratio(phi1, beta))
    assert np.cos(beta) - 1e-12 <= r <= 1 / np.cos(beta) + 1e-12
    assert abs(r - float(hooke_ratio(phi1 + np.pi, beta))) < 1e-12


def test_hooke_mean_ratio_is_one():
    beta = np.radians(30)
    phi = np.linspace(0, 2 * np.pi, 400, endpoint=False)     # periodic: the plain mean is spectrally exact
    assert abs(np.mean(hooke_ratio(phi, beta)) - 1.0) < 1e-12
    assert abs(hooke_output_angle(2 * np.pi, beta) - 2 * np.pi) < 1e-15


def test_hooke_symbolic_matches_numbers():
    import sympy as sp

    d = hooke_symbolic()
    phi1, phi2, beta = d["symbols"]
    assert d["mean"] == 1
    f = sp.lambdify((phi1, beta), d["ratio"], "numpy")
    rng = np.random.default_rng(2)
    for p, b in rng.uniform([-3, 0], [3, 1.2], size=(10, 2)):
        assert abs(f(p, b) - hooke_ratio(p, b)) < 1e-12
        assert abs(float(d["tan_phi2"].subs({phi1: p, beta: b})) - np.cos(b) * np.tan(p)) < 1e-9


def test_hooke_mechanism_rate_matches_the_formula():
    beta, phi1 = np.radians(40), 0.8
    m = hooke_mechanism(phi1, beta)
    r = instantaneous_mobility(m)
    assert (r.mobility, r.defect) == (1, 3)
    q = r.motions[:, 0]
    assert abs(-q[3] / q[0] - hooke_ratio(phi1, beta)) < 1e-10   # bearing 2 joins shaft 2 to the frame


def test_renderer_draws_both_couplings():
    import matplotlib

    matplotlib.use("Agg")
    ren = CouplingRenderer(phi1_grid=(0.0, 90.0, 180.0, 270.0))
    fig = ren(phi1=90.0, beta=30.0)
    assert len(fig.axes) == 2
    assert fig.axes[0].get_title().endswith(" 90.0°")
    assert "φ2" in fig.axes[0].get_title()
