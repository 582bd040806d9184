"""Rank-based (instantaneous) mobility, defect, dependent rows, self-stresses, idle freedoms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from random_mechanisms import random_body_bar

from mobilitylab.analysis.instantaneous import instantaneous_mobility, loop_system
from mobilitylab.core.linalg import DEFAULT_RTOL, numerical_rank
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build


def test_planar_fourbar_as_spatial_dependent_rows_are_the_out_of_plane_ones():
    r = instantaneous_mobility(build("planar four-bar as spatial"))
    assert [row.split(": ")[1] for row in r.dependent_rows] == ["wx", "wy", "vz"]
    assert r.grubler == -2 and r.defect == 3


def test_self_stress_is_reciprocal_to_every_joint_and_balances_every_body():
    m = build("parallelogram with a redundant link")
    r = instantaneous_mobility(m)
    assert r.defect == 1 and len(r.self_stresses) == 1
    stress = r.self_stresses[0]
    for p in m.pairs:
        fx, fy, mz = stress[p.label]
        # planar pairing with twists (w, vx, vy): moment*w + fx*vx + fy*vy = 0
        for t in p.twists:
            assert abs(mz * t[0] + fx * t[1] + fy * t[2]) < 1e-9
    # body equilibrium: sum of the wrenches of the joints at each body vanishes (with signs)
    for body in m.bodies:
        total = np.zeros(3)
        for p in m.pairs:
            if p.b == body:
                total += stress[p.label]
            elif p.a == body:
                total -= stress[p.label]
        assert np.allclose(total, 0, atol=1e-9)


def test_loop_matrix_rows_and_columns():
    m = build("two systems sharing the fixed body")
    s = loop_system(m)
    assert s.A.shape == (3 * m.loops, m.sum_f)
    assert len(s.row_names) == s.A.shape[0]


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
def test_rank_decisions_do_not_depend_on_units(scale):
    pts = [(0, 0), (0.4, 0.8), (2.1, 1.3), (2.5, 0)]
    names = ["f", "c", "k", "r"]
    m = Mechanism([Joint("R", (names[i], names[(i + 1) % 4]), point=(*np.multiply(pts[i], scale), 0.0),
                         axis=(0, 0, 1)) for i in range(4)])
    r = instantaneous_mobility(m)
    assert (r.mobility, r.defect) == (1, 3)


def test_collinear_bars_are_infinitesimally_mobile():
    m = Mechanism([Joint("R", ("0", "1"), point=(0, 0)), Joint("R", ("1", "2"), point=(1, 0)),
                   Joint("R", ("2", "0"), point=(2, 0))], motion="planar")
    assert instantaneous_mobility(m).mobility == 1
    bent = Mechanism([Joint("R", ("0", "1"), point=(0, 0)), Joint("R", ("1", "2"), point=(1, 0.1)),
                      Joint("R", ("2", "0"), point=(2, 0))], motion="planar")
    assert instantaneous_mobility(bent).mobility == 0


def test_five_lines_through_a_point_and_generic_lines():
    assert instantaneous_mobility(build("five-point contact")).mobility == 1
    r = instantaneous_mobility(build("five lines through one point"))
    assert (r.mobility, r.defect) == (3, 2)


def test_rod_between_two_balls_spins_idly():
    m = Mechanism([Joint("S", ("frame", "rod"), point=(0, 0, 0)),
                   Joint("S", ("rod", "frame2"), point=(1, 0, 0)),
                   Joint("R", ("frame2", "frame"), point=(0, 5, 0), axis=(0, 0, 1))])
    r = instantaneous_mobility(m)
    assert r.idle == 1 and r.idle_bodies == {"rod": 1}


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from(["spatial", "planar"]))
def test_mobility_does_not_depend_on_which_body_is_fixed(seed, motion):
    # the book (Sect. 4.1): F is independent of the choice of the fixed body
    rng = np.random.default_rng(seed)
    m = random_body_bar(rng, int(rng.integers(2, 7)), int(rng.integers(0, 6)), motion)
    values = {instantaneous_mobility(m.with_ground(b)).mobility for b in m.bodies}
    assert len(values) == 1


def test_numerical_rank_tolerance_is_relative():
    M = np.diag([1.0, 1e-6, 1e-12])
    assert numerical_rank(M) == 2
    assert numerical_rank(M * 1e8) == 2
    assert numerical_rank(M, rtol=1e-3) == 1
    assert DEFAULT_RTOL == 1e-9


def test_self_stress_of_a_shared_pin_keeps_both_pairs():
    # a pin shared by three bodies is two joints; each carries its own force
    m = Mechanism([Joint("R", ("0", "1"), point=(0, 0)), Joint("R", ("1", "2", "3"), name="P", point=(1, 0)),
                   Joint("R", ("2", "0"), point=(2, 0.5)), Joint("R", ("3", "0"), point=(2, -0.5)),
                   Joint("R", ("2", "3"), point=(2.5, 0))], motion="planar")
    r = instantaneous_mobility(m)
    assert r.grubler == -3 and r.mobility == 0 and len(r.self_stresses) == 3
    assert len({p.key for p in m.pairs}) == m.m
    for stress in r.self_stresses:
        assert {"joint 'P' (#2) [1-2]", "joint 'P' (#2) [1-3]"} <= set(stress)
        # body 1 is held by two joints only (to 0 and the pin): its two wrenches balance, and
        # body 2's pin force differs from body 3's in general
        assert np.allclose(stress["joint #1"], stress["joint 'P' (#2) [1-2]"] + stress["joint 'P' (#2) [1-3]"])
