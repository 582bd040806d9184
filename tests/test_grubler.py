"""Grübler's formula (4.1)-(4.5)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from mobilitylab.analysis.grubler import (
    grubler,
    grubler_of,
    mobility_one_joint_count,
    simple_loop_freedom,
    tree_freedom,
)
from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism


@given(st.lists(st.integers(1, 5), min_size=1, max_size=12), st.sampled_from([3, 6]))
def test_tree_formula_is_grubler_with_m_equal_n_minus_1(fs, D):
    """(4.3) from (4.1)/(4.2): with m = n - 1 the D terms cancel, in the plane and in space."""
    assert tree_freedom(fs) == grubler(len(fs) + 1, fs, D)


def test_tree_formula_by_hand_and_by_rank():
    assert tree_freedom([1] * 6) == 6                       # the six-axis robot arm of Sect. 4.1
    assert tree_freedom([3, 2, 1]) == 6 and tree_freedom([1]) == 1
    # a real tree R - U - S - C: the rank analysis (no loops) gives the same 1 + 2 + 3 + 2 = 8
    m = Mechanism([Joint("R", ("0", "1"), point=(0, 0, 0), axis=(0, 0, 1)),
                   Joint("U", ("1", "2"), point=(1, 0, 0), axes=[(1, 0, 0), (0, 1, 0)]),
                   Joint("S", ("2", "3"), point=(1, 1, 0)),
                   Joint("C", ("1", "4"), point=(0, 2, 0), axis=(0, 1, 0))])
    assert tree_freedom([p.f for p in m.pairs]) == 8 == instantaneous_mobility(m).mobility


@given(st.lists(st.integers(1, 2), min_size=2, max_size=12), st.integers(0, 3))
def test_simple_loop_formula(fs, d):
    """(4.4) is (4.2) with m = n."""
    assert simple_loop_freedom(fs, D=3, defect=d) == grubler(len(fs), fs, 3, d)


def test_simple_loop_formula_by_hand():
    assert simple_loop_freedom([1, 1, 2], D=3) == 1           # a slider in a slot closing two pins: -3 + 4
    assert simple_loop_freedom([1] * 6) == 0 and simple_loop_freedom([3, 3], D=6, defect=1) == 1
    assert simple_loop_freedom([1] * 4, D=6) == -2            # the planar four-bar counted as spatial


def test_grubler_by_hand():
    """F = D (n - 1 - m) + d + sum f, each term moved on its own."""
    assert grubler(4, [1] * 4, 3) == 1
    assert grubler(5, [1] * 4, 3) == 4                        # one more free body: +3
    assert grubler(4, [1] * 5, 3) == -1                       # one more joint of f = 1: -3 + 1
    assert grubler(4, [1, 1, 1, 2], 3) == 2
    assert grubler(4, [1] * 4, 3, defect=2) == 3
    assert grubler(1, [], 6) == 0 and grubler(2, [], 6) == 6
    assert grubler(4, [1] * 4) == -2                          # D = 6 is the default
    assert isinstance(grubler(4, [1] * 4, 3, defect=1.0), int)
    with pytest.raises(MechanismError, match="at least one body, got n = 0"):
        grubler(0, [], 6)
    with pytest.raises(MechanismError, match="D must be 6 or 3, got 2"):
        mobility_one_joint_count(2)


def test_theorem_4_1():
    assert mobility_one_joint_count(6) == 7 and mobility_one_joint_count(3) == 4
    assert simple_loop_freedom([1] * 7) == 1 and simple_loop_freedom([1] * 4, D=3) == 1
    # the planar four-bar as a spatial loop needs d = 3 (remark after Theorem 4.1)
    assert simple_loop_freedom([1] * 4, D=6, defect=3) == 1


def test_five_rod_platform_count():
    # Sect. 4.2.1: n = 7, m = 10 spherical joints, F' = 6 + d
    assert grubler(7, [3] * 10, 6) == 6


def test_bad_dimension():
    with pytest.raises(MechanismError, match="D must be 6"):
        grubler(3, [1, 1], D=4)


def test_grubler_of_a_mechanism_counts_its_pairs():
    """(4.2) for the planar four-bar (book: F = 1) and (4.1) for it counted as spatial (F = -2, d = 3)."""
    from mobilitylab.mechanisms.catalogue import build

    assert grubler_of(build("planar four-bar")) == 1
    spatial = build("planar four-bar as spatial")
    assert grubler_of(spatial) == -2 and grubler_of(spatial, defect=3) == 1
    assert grubler_of(build("two systems sharing the fixed body")) == 0      # shared pins expanded
    assert mobility_one_joint_count() == 7                                     # D = 6 by default
