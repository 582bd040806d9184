"""Grübler's formula (4.1)-(4.5)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from mobilitylab.analysis.grubler import (
    grubler,
    mobility_one_joint_count,
    simple_loop_freedom,
    tree_freedom,
)
from mobilitylab.core.errors import MechanismError


@given(st.lists(st.integers(1, 5), min_size=1, max_size=12))
def test_tree_formula_is_grubler_with_m_equal_n_minus_1(fs):
    assert grubler(len(fs) + 1, fs, 6) == tree_freedom(fs) == sum(fs)


@given(st.lists(st.integers(1, 2), min_size=2, max_size=12), st.integers(0, 3))
def test_simple_loop_formula(fs, d):
    assert simple_loop_freedom(fs, D=3, defect=d) == -3 + d + sum(fs) == grubler(len(fs), fs, 3, d)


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
