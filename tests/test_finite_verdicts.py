"""Every verdict branch of mobilitylab.analysis.finite, reached by a real mechanism and asserted.

One mechanism per branch of :func:`finite_mobility` (rigid at first order, rigid
but for idle spins, mobile by the implicit function theorem, mobile along a
traced arc, shaky by prestress stability, shaky but for idle spins, singular
by a missing branch, singular by a rank change, a tree, loop parts joined by
bridges, unavailable for point contacts and for twists joints), with the
verdict, both mobilities, the idle count and the argument of the evidence.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_instantaneous_tolerance import ABOVE, triangle

from mobilitylab.analysis.finite import VERDICTS, _verdict, finite_mobility
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build
from mobilitylab.mechanisms.platform import platform_geometry, platform_on_rods


def fourbar_joints(points, names=("frame", "crank", "coupler", "rocker")):
    return [Joint("R", (names[i], names[(i + 1) % 4]), point=points[i]) for i in range(4)]


def planar(joints):
    return Mechanism(joints, motion="planar")


FOURBAR = [(0, 0), (0.4, 0.8), (2.1, 1.3), (2.5, 0)]


def test_the_vocabulary():
    assert VERDICTS == ("rigid", "shaky", "mobile", "singular")


def test_rigid_at_first_order():
    r = finite_mobility(triangle(ABOVE))
    assert (r.instantaneous, r.mobility, r.idle, r.verdict) == (0, 0, 0, "rigid")
    assert r.evidence["argument"] == "first order" and r.path_ranks == [3]


def test_rigid_but_for_idle_spins():
    """A platform on six generic rods: six idle rod spins, nothing else moves (Sect. 4.2.1)."""
    r = finite_mobility(platform_on_rods(*platform_geometry("six generic")))
    assert (r.instantaneous, r.mobility, r.idle, r.verdict) == (6, 6, 6, "rigid")
    assert r.evidence["argument"].startswith("first order (idle freedoms only")


def test_mobile_by_the_implicit_function_theorem():
    r = finite_mobility(planar(fourbar_joints(FOURBAR)))
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 1, "mobile")
    assert r.evidence["argument"] == "constant rank (implicit function theorem)"


def test_mobile_with_idle_spins_by_constant_rank():
    r = finite_mobility(build("Stewart platform (SPS legs)"))
    assert (r.instantaneous, r.mobility, r.idle, r.verdict) == (12, 12, 6, "mobile")


@pytest.mark.parametrize("name", ["Bennett linkage", "parallelogram with a redundant link"])
def test_mobile_along_a_traced_arc(name):
    """Overconstrained (rank below the number of loop rows) and mobile: the arc is traced, its rank kept."""
    r = finite_mobility(build(name))
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 1, "mobile")
    assert r.evidence["argument"] == "traced arc" and r.evidence["steps"] >= 3
    assert len(r.path_ranks) >= 4 and len(set(r.path_ranks)) == 1


@pytest.mark.parametrize("m", [triangle(0.0), build("shaky truss")], ids=["straight triangle", "shaky truss"])
def test_shaky_by_prestress_stability(m):
    r = finite_mobility(m)
    assert (r.instantaneous, r.mobility, r.verdict) == (1, 0, "shaky")
    assert r.evidence["argument"] == "prestress stability" and r.prestress_margin > 0


def test_shaky_but_for_idle_spins():
    """Six rods in a linear complex: one first-order flex besides the six spins, which does not extend."""
    r = finite_mobility(build("six-rod platform in a linear complex"))
    assert (r.instantaneous, r.mobility, r.idle, r.verdict) == (7, 6, 6, "shaky")
    assert r.mobility_without_idle == 0


def test_singular_when_a_branch_is_missing():
    """The change-point four-bar (ground 2, crank 1, coupler 2, rocker 1) folded flat: F = 2 at first
    order, two one-dimensional branches cross there, so the finite mobility is 1."""
    r = finite_mobility(planar(fourbar_joints([(0, 0), (1, 0), (3, 0), (2, 0)])))
    assert (r.instantaneous, r.mobility, r.verdict) == (2, 1, "singular")
    assert r.evidence.get("branches")


def test_singular_when_the_rank_changes_nearby():
    """The flat parallelogram with a third crank: F = 2 (the top translates or turns), but with the three
    unit cranks at A, E, D = (0, 0), (1, 0), (2, 0) and the top's points B, F, C spaced 1 apart, the midpoint
    F of BC is at distance 1 from E only when the crank angles at A and D are equal: the one branch is the
    translation, f = 1, and the rank rises from 4 to 5 along it.  With a coarse rtol (residual tolerance
    1e-2) slices of dimension 2 meet configurations within the tolerance (the top's turn is obstructed at
    second order); the loop Jacobian there has one first-order motion, fewer than 2, and they are
    rejected (they used to be accepted, f = 2 and singular by the rank change only)."""
    P = {"A": (0, 0), "B": (1, 0), "C": (3, 0), "D": (2, 0), "E": (1, 0), "F": (2, 0)}
    J = [("A", "frame", "left"), ("B", "left", "top"), ("C", "top", "right"), ("D", "right", "frame"),
         ("E", "frame", "middle"), ("F", "middle", "top")]
    m = planar([Joint("R", (a, b), name=k, point=P[k]) for k, a, b in J])
    r = finite_mobility(m, rtol=1e-3)
    assert (r.instantaneous, r.mobility) == (2, 1)
    assert r.path_ranks[0] == 4 and max(r.path_ranks) > 4
    assert r.verdict == "singular"
    fewer = [s for s in r.slices if s["k"] == 2 and "fewer than the dimension 2" in (s.get("why") or "")]
    assert fewer and not any(s["found"] for s in r.slices if s["k"] == 2)


def test_verdict_rule_on_both_sides_of_each_condition():
    assert _verdict(1, 1, [3, 3, 3], 3) == "mobile"
    assert _verdict(1, 1, [3, 4, 3], 3) == "singular"        # the rank changes along the motion
    assert _verdict(1, 1, [3, 2], 3) == "singular"
    assert _verdict(1, 2, [3, 3], 3) == "singular"           # 0 < f < F
    assert _verdict(0, 2, [3], 3) == "shaky" and _verdict(0, 1, [3], 3) == "shaky"
    assert _verdict(0, 0, [3], 3) == "rigid"
    # idle freedoms are left out of every verdict
    assert _verdict(6, 6, [30], 30, idle=6) == "rigid"
    assert _verdict(6, 7, [30], 30, idle=6) == "shaky"
    assert _verdict(7, 7, [30], 30, idle=6) == "mobile"
    assert _verdict(7, 8, [30], 30, idle=6) == "singular"


def test_a_tree_has_no_loops():
    r = finite_mobility(build("serial arm (tree)"))
    assert (r.instantaneous, r.mobility, r.verdict) == (6, 6, "mobile")
    assert r.evidence["argument"] == "no loops" and r.evidence["free_joint_freedoms"] == 6


def test_loop_parts_joined_by_a_bridge_add_up():
    """A four-bar, a bridge revolute and a second part: mobile four-bar (1) + bridge (1) + part."""
    second_mobile = fourbar_joints([(3, 1), (3.4, 1.8), (5.1, 2.3), (5.5, 1)], names=("x", "y", "z", "w"))
    bridge = [Joint("R", ("rocker", "x"), point=(3, 1))]
    r = finite_mobility(planar(fourbar_joints(FOURBAR) + bridge + second_mobile))
    assert (r.instantaneous, r.mobility, r.verdict) == (3, 3, "mobile")
    assert r.evidence["argument"] == "loop parts" and r.evidence["free_joint_freedoms"] == 1
    assert [p["finite"] for p in r.evidence["parts"]] == [1, 1]
    # the second part a straight (shaky) triangle: 1 + 1 + 0 of 1 + 1 + 1
    straight = [Joint("R", ("x", "y"), point=(3.5, 1)), Joint("R", ("y", "z"), point=(4.5, 1)),
                Joint("R", ("z", "x"), point=(5.5, 1))]
    r = finite_mobility(planar(fourbar_joints(FOURBAR) + bridge + straight))
    assert (r.instantaneous, r.mobility, r.verdict) == (3, 2, "singular")
    assert sorted(p["finite"] for p in r.evidence["parts"]) == [0, 1]


def test_unavailable_for_point_contacts_and_twists():
    r = finite_mobility(build("five-point contact"))
    assert r.mobility is None and r.verdict.startswith("unavailable: 'lines'") and r.instantaneous == 1
    m = planar([Joint("twists", ("frame", "bar"), twists=[[1, 0, 0]]),
                Joint("R", ("bar", "link"), point=(1, 0)), Joint("R", ("link", "frame"), point=(2, 1))])
    r = finite_mobility(m)
    assert r.mobility is None and r.verdict.startswith("unavailable: 'twists'")
    assert np.isfinite(r.instantaneous)
