"""How ``finite_mobility`` cuts a mechanism into its loop parts and sets up one search
(``_loop_parts``, ``_canonical_basis`` and ``_Search.__init__`` in ``mobilitylab.analysis.finite._decide``),
on small mechanisms whose parts, ranks and flexes are worked by hand.

The mechanisms:

* planar: a four-bar (frame, crank, coupler, rocker) and a triangle (x, y, z) joined by a tree chain rocker - link - x
  (a revolute and a prismatic joint, on no loop): two loop parts and 2 freedoms of bridges;
* spherical (centre (1, 2, 3), every axis through it): the same layout, a spherical four-bar and a spherical triangle
  joined by one revolute;
* a triangle frame - a - b whose pin between a and b also carries a tail t (a pin shared by three bodies);
* for the search: the four-bar (4 joint variables, 3 loop rows, rank 3, one flex), the rigid triangle (rank 3, no flex)
  and a five-bar (5 variables, rank 3, two flexes).
"""

from __future__ import annotations

import numpy as np
import pytest

from mobilitylab.analysis.finite import RESIDUAL_FACTOR
from mobilitylab.analysis.finite._decide import FiniteResult, _canonical_basis, _loop_parts, _Search
from mobilitylab.analysis.finite._numerics import _Scaled
from mobilitylab.analysis.finite._sparse import SparseScaled
from mobilitylab.core.model import Joint, Mechanism

FOURBAR = [Joint("R", ("frame", "crank"), point=(0, 0)), Joint("R", ("crank", "coupler"), point=(0.4, 0.8)),
           Joint("R", ("coupler", "rocker"), point=(2.1, 1.3)), Joint("R", ("rocker", "frame"), point=(2.5, 0))]
TRIANGLE = [Joint("R", ("y", "z"), point=(4.0, 1.0)), Joint("R", ("z", "x"), point=(4.5, 2.0)),
            Joint("R", ("x", "y"), point=(3.5, 1.5))]
CHAIN = [Joint("R", ("rocker", "link"), point=(2.5, 0.5)), Joint("P", ("link", "x"), axis=(1, 0))]


def fourbar():
    return Mechanism(FOURBAR, motion="planar")


def five_bar():
    P = [(0, 0), (0.3, 1.0), (1.4, 1.6), (2.6, 1.1), (3.0, 0)]
    names = ("frame", "a", "b", "c", "d")
    return Mechanism([Joint("R", (names[i], names[(i + 1) % 5]), point=P[i]) for i in range(5)], motion="planar")


def rigid_triangle():
    return Mechanism([Joint("R", ("frame", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(1, 0)),
                      Joint("R", ("b", "frame"), point=(0.3, 1))], motion="planar")


# --------------------------------------------------------------------------- _loop_parts
def test_two_loop_parts_joined_by_a_tree_chain():
    """The four-bar and the triangle are the parts (their own joints, in order); the chain's R and P are bridges
    (1 + 1 freedoms); the part that holds the fixed body keeps it (the crank, not the first body of its first
    joint), the other is fixed at the first body of its first joint (y); the name and the centre are kept."""
    m = Mechanism(FOURBAR + CHAIN + TRIANGLE, motion="planar", ground="crank", name="two parts",
                  center=(0.5, -1.0, 2.0))
    parts, free = _loop_parts(m)
    assert free == 2
    assert len(parts) == 2
    a, b = parts
    assert a.joints == FOURBAR and b.joints == TRIANGLE
    assert set(a.bodies) == {"frame", "crank", "coupler", "rocker"} and set(b.bodies) == {"x", "y", "z"}
    assert (a.ground, b.ground) == ("crank", "y")
    assert (a.loops, b.loops) == (1, 1) and (a.motion, b.motion) == ("planar", "planar")
    assert (a.name, b.name) == ("two parts", "two parts")
    assert a.center.tolist() == [0.5, -1.0, 2.0] and b.center.tolist() == [0.5, -1.0, 2.0]


def test_the_fixed_body_in_the_second_part():
    """Fixed at z: the triangle keeps z, the four-bar takes the first body of its first joint (frame)."""
    parts, free = _loop_parts(Mechanism(FOURBAR + CHAIN + TRIANGLE, motion="planar", ground="z"))
    assert free == 2 and [p.ground for p in parts] == ["frame", "z"]
    assert [p.name for p in parts] == ["", ""]


def test_spherical_parts_keep_the_centre():
    """Spherical revolutes must have their axes through the centre (1, 2, 3): the parts are only valid with it, and
    their joints keep the axes of the whole (one freedom of the bridge)."""
    c = np.array([1.0, 2.0, 3.0])
    ax = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (0, 1, 1), (1, 0, 1), (1, -1, 1), (1, 1, 1)]

    def R(a, b, u):
        return Joint("R", (a, b), axis=u, point=tuple(c + np.array(u, float)))

    loop1 = [R("frame", "p", ax[0]), R("p", "q", ax[1]), R("q", "r", ax[2]), R("r", "frame", ax[3])]
    loop2 = [R("s", "t", ax[4]), R("t", "u", ax[5]), R("u", "s", ax[6])]
    m = Mechanism(loop1 + [R("q", "s", ax[7])] + loop2, motion="spherical", center=tuple(c), name="spheres")
    parts, free = _loop_parts(m)
    assert free == 1 and [p.joints for p in parts] == [loop1, loop2]
    for p in parts:
        assert p.motion == "spherical" and p.center.tolist() == [1.0, 2.0, 3.0]
    units = [np.array(u, float) / np.linalg.norm(u) for u in ax[:7]]
    got = [pj.twists[0] for p in parts for pj in p.pairs]
    assert np.allclose(got, units, atol=1e-12)


def test_a_pin_shared_by_three_bodies_keeps_the_mechanism_whole():
    """The tail t hangs on the pin of a and b, a pin of three bodies: the mechanism itself is the one part, no
    freedom counted apart; the same tail on a pin of its own is a bridge (1 freedom) and the triangle the part."""
    shared = Mechanism([Joint("R", ("frame", "a"), point=(0, 0)), Joint("R", ("a", "b", "t"), point=(1, 0)),
                        Joint("R", ("b", "frame"), point=(0.3, 1))], motion="planar")
    parts, free = _loop_parts(shared)
    assert free == 0 and len(parts) == 1 and parts[0] is shared
    tri = [Joint("R", ("frame", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(1, 0)),
           Joint("R", ("b", "frame"), point=(0.3, 1))]
    parts, free = _loop_parts(Mechanism(tri + [Joint("R", ("a", "t"), point=(1, 0))], motion="planar"))
    assert free == 1 and len(parts) == 1 and parts[0].joints == tri and set(parts[0].bodies) == {"frame", "a", "b"}


# --------------------------------------------------------------------------- _canonical_basis
def test_canonical_basis_of_one_column_ignores_its_sign():
    """One column: the basis is the column or its negative, the same for v and -v."""
    v = np.array([[0.6], [0.0], [-0.8]])
    for seed in range(4):
        q = _canonical_basis(v, seed)
        assert q.shape == (3, 1)
        assert np.allclose(q, v) or np.allclose(q, -v)
        assert np.array_equal(_canonical_basis(-v, seed), q)


def test_canonical_basis_of_a_plane_by_gram_schmidt():
    """The plane of the first two coordinates in R^3: the projection of the frame E (seeded stream [seed, 5]) is E
    with its last row zeroed; Gram-Schmidt on its two columns (signs so that R has a positive diagonal) gives the
    basis, whatever orthonormal basis of the plane is passed in."""
    seed = 11
    E = np.random.default_rng([seed, 5]).standard_normal((3, 2))
    e1, e2 = np.array([E[0, 0], E[1, 0], 0.0]), np.array([E[0, 1], E[1, 1], 0.0])
    q1 = e1 / np.linalg.norm(e1)
    w = e2 - (q1 @ e2) * q1
    q2 = w / np.linalg.norm(w)
    c, s = np.cos(0.7), np.sin(0.7)
    for B in ([[1, 0], [0, 1], [0, 0]], [[c, s], [s, -c], [0, 0]], [[0, -1], [1, 0], [0, 0]]):
        Q = _canonical_basis(np.array(B, float), seed)
        assert np.allclose(Q, np.column_stack([q1, q2]), atol=1e-12)
        R = Q.T @ np.column_stack([e1, e2])
        assert abs(R[1, 0]) < 1e-12 and R[0, 0] > 0 and R[1, 1] > 0


def test_canonical_basis_of_no_columns_is_empty():
    Q = _canonical_basis(np.zeros((4, 0)), 3)
    assert Q.shape == (4, 0)


# --------------------------------------------------------------------------- _Search.__init__
def test_search_is_dense_by_default():
    """Without ``sparse`` the search takes the dense SVD: the four-bar has rank 3 of 3 rows, one flex, its left
    singular vectors (3 x 3) kept; the residual tolerance is RESIDUAL_FACTOR times rtol."""
    s = _Search(fourbar(), 1e-9, 0.02, 3, 4, 7)
    assert s.sparse is False and type(s.sm) is _Scaled
    assert (s.r0, s.F, s.n, s.V.shape, s.U.shape) == (3, 1, 4, (4, 1), (3, 3))
    assert s.tol == pytest.approx(RESIDUAL_FACTOR * 1e-9, rel=1e-15) and s.tol == pytest.approx(1e-8, rel=1e-15)
    assert s.found == {} and s.cone_path == []


def test_a_fresh_search_has_not_found_the_cone_empty():
    """Before any slice or cone search, a search that ends rigid claims no second-order rigidity."""
    s = _Search(fourbar(), 1e-9, 0.02, 3, 4, 7)
    assert not s.cone_empty
    out = FiniteResult(0, "rigid", 1)
    s.finish(out, 0, 0)
    assert out.evidence["argument"].startswith("no assembled configuration found")


@pytest.mark.parametrize("expected", [None, 0, -2])
def test_sparse_bordering_without_expected_flexes(expected):
    """No (or no positive) expected flexes: the border has no columns.  The rigid triangle (rank 3, 3 variables) is
    then decided by the bordered test; the four-bar (one flex) is not (its J alone is rank deficient) and falls to
    the elimination, with the same rank."""
    s = _Search(rigid_triangle(), 1e-9, 0.02, 3, 4, 7, sparse=True, expected=expected)
    assert (s.r0, s.F, s.V.shape, s.sm.how) == (3, 0, (3, 0), ["bordered"])
    s = _Search(fourbar(), 1e-9, 0.02, 3, 4, 7, sparse=True, expected=expected)
    assert (s.r0, s.F, s.sm.how) == (3, 1, ["elimination"])


@pytest.mark.parametrize("expected, how", [(1, "bordered"), (2, "elimination"), (9, "elimination")])
def test_sparse_bordering_with_expected_flexes(expected, how):
    """The four-bar's one flex expected: the bordered test decides; two or more (clipped at the 4 variables): it
    cannot, and the elimination gives the same rank and flex (the dense path's flex, as the basis is canonical)."""
    dense = _Search(fourbar(), 1e-9, 0.02, 3, 4, 7)
    s = _Search(fourbar(), 1e-9, 0.02, 3, 4, 7, sparse=True, expected=expected)
    assert s.sparse is True and type(s.sm) is SparseScaled
    assert (s.r0, s.F, s.V.shape, s.sm.how) == (3, 1, (4, 1), [how])
    assert np.allclose(s.V, dense.V, atol=1e-10)
    assert s.sm.flexes0 is s.V


def test_sparse_search_is_reproducible():
    """The five-bar's two flexes: two sparse searches with one seed give bitwise the same flexes and the same
    first draw of the slice stream; they agree with the dense path to round-off."""
    a = _Search(five_bar(), 1e-9, 0.02, 3, 4, 5, sparse=True, expected=2)
    b = _Search(five_bar(), 1e-9, 0.02, 3, 4, 5, sparse=True, expected=2)
    d = _Search(five_bar(), 1e-9, 0.02, 3, 4, 5)
    assert (a.r0, a.F, a.sm.how) == (3, 2, ["bordered"])
    assert np.array_equal(a.V, b.V)
    assert np.allclose(a.V, d.V, atol=1e-10)
    assert a.rng.normal() == b.rng.normal() == np.random.default_rng(5).normal()
