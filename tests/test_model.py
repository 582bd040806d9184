"""The mechanism model: counts, joint twists, validation messages."""

from __future__ import annotations

import numpy as np
import pytest

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.core.screws import twist_from_line, twists_reciprocal_to, wrench_from_line


def R(a, b, point=None, axis=None, **kw):
    return Joint("R", (a, b), point=point, axis=axis, **kw)


def test_counts_of_shared_pin():
    # one pin shared by three bodies counts as two joints (book, Ch. 4 intro)
    m = Mechanism([Joint("R", ("0", "1"), point=(0, 0)), Joint("R", ("1", "2", "3"), point=(1, 0)),
                   Joint("R", ("2", "0"), point=(2, 0)), Joint("R", ("3", "0"), point=(1, -1))],
                  motion="planar")
    assert (m.n, m.m, m.sum_f, m.loops, m.topology) == (4, 5, 5, 2, "multiloop")
    assert [(p.a, p.b) for p in m.pairs[1:3]] == [("1", "2"), ("1", "3")]


@pytest.mark.parametrize("loops, topology", [(0, "tree"), (1, "single loop"), (2, "multiloop")])
def test_topology_names(loops, topology):
    joints = [Joint("S", ("g", "a")), Joint("S", ("a", "b")), Joint("S", ("b", "c"))]
    extra = [Joint("S", ("c", "g")), Joint("S", ("a", "c"))][:loops]
    m = Mechanism(joints + extra)
    assert m.loops == loops and m.topology == topology


def test_revolute_twist_moves_points_about_axis():
    t = twist_from_line([1.0, 2.0, 0.0], [0, 0, 1])
    w, v = t[:3], t[3:]
    for p in ([1.0, 2.0, 5.0], [3.0, 2.0, 0.0]):
        vel = v + np.cross(w, p)
        expected = np.cross([0, 0, 1], np.subtract(p, [1.0, 2.0, 0.0]))
        assert np.allclose(vel, expected)


def test_helical_twist_has_pitch():
    m = Mechanism([Joint("H", ("a", "b"), point=(0, 0, 0), axis=(0, 0, 2), pitch=0.3)])
    t = m.pairs[0].twists[0]
    assert np.allclose(t, [0, 0, 1, 0, 0, 0.3])


def test_reciprocal_twists_of_lines():
    rng = np.random.default_rng(3)
    W = np.array([wrench_from_line(rng.normal(size=3), rng.normal(size=3)) for _ in range(4)])
    T = twists_reciprocal_to(W)
    assert T.shape == (2, 6)
    recip = T[:, :3] @ W[:, 3:].T + T[:, 3:] @ W[:, :3].T
    assert np.allclose(recip, 0, atol=1e-12)


def test_with_ground_keeps_everything_else():
    m = Mechanism([R("a", "b", (0, 0)), R("b", "c", (1, 0)), R("c", "a", (0, 1))], motion="planar")
    g = m.with_ground("c")
    assert g.ground == "c" and g.bodies == m.bodies and g.m == m.m


def test_no_geometry_is_allowed_for_counts():
    m = Mechanism([Joint("R", ("a", "b")), Joint("U", ("b", "c"))])
    assert not m.has_geometry and m.sum_f == 3


BAD = [
    (dict(joints=[Joint("Q", ("a", "b"))]), "joint #1: unknown joint type 'Q'"),
    (dict(joints=[Joint("R", ("a", "b"), name="A", point=(0, 0, 0))]), "joint 'A' (#1): missing field 'axis'"),
    (dict(joints=[Joint("R", ("a", "b"), point=(0, 0, np.nan), axis=(0, 0, 1))]),
     "joint #1: field 'point' has a non-finite value"),
    (dict(joints=[Joint("R", ("a", "b"), point=(0, 0, 0), axis=(0, 0, 0))]),
     "joint #1: field 'axis' must not be the zero vector"),
    (dict(joints=[Joint("R", ("a", "a"))]), "joint #1: field 'bodies' names body 'a' twice"),
    (dict(joints=[Joint("R", ("a", "b")), Joint("P", ("b", "a"), name="X")]),
     "joint 'X' (#2): bodies 'b' and 'a' are already joined by joint #1"),
    (dict(joints=[Joint("R", ("a", "b")), Joint("R", ("c", "d"))]), "the mechanism is disconnected"),
    (dict(joints=[Joint("R", ("a", "b"))], ground="z"), "field 'ground' names 'z'"),
    (dict(joints=[Joint("R", ("a", "b"), point=(0, 0, 0))], motion="planar"),
     "joint #1: field 'point' must have 2 coordinates, got 3 coordinates"),
    (dict(joints=[Joint("S", ("a", "b"))], motion="planar"), "unknown joint type 'S' for a planar mechanism"),
    (dict(joints=[Joint("U", ("a", "b"), point=(0, 0, 0), axes=[(1, 0, 0), (2, 0, 0)])]),
     "must not be parallel"),
    (dict(joints=[Joint("R", ("a", "b"), axis=(1, 0, 0), point=(0, 1, 0))], motion="spherical"),
     "must pass through the centre"),
    (dict(joints=[Joint("twists", ("a", "b"), twists=[[1, 0, 0, 0, 0, 0], [2, 0, 0, 0, 0, 0]])]),
     "linearly dependent"),
    (dict(joints=[Joint("lines", ("a", "b"), lines=[{"point": [0, 0, 0]}])]), "is missing 'direction'"),
    (dict(joints=[Joint("R", ("a", "b"), point=(0, 0, 0), axis=(0, 0, 1), normal=(1, 0, 0))]),
     "field 'normal' is not used by a spatial 'R' joint"),
    (dict(joints=[Joint("R", ("a", "b"))], motion="cosmic"), "field 'motion' must be one of"),
]


@pytest.mark.parametrize("kwargs, message", BAD, ids=[m for _, m in BAD])
def test_bad_mechanisms_are_refused_with_a_message(kwargs, message):
    joints = kwargs.pop("joints")
    with pytest.raises(MechanismError) as err:
        Mechanism(joints, **kwargs)
    assert message in str(err.value)
    assert isinstance(err.value, ValueError)
    assert "\n" not in str(err.value)


def test_length_scale_is_scale_covariant():
    pts = [(0, 0), (0.4, 0.8), (2.1, 1.3), (2.5, 0)]
    def fourbar(s):
        names = ["f", "c", "k", "r"]
        return Mechanism([Joint("R", (names[i], names[(i + 1) % 4]), point=np.multiply(pts[i], s))
                          for i in range(4)], motion="planar")
    assert fourbar(10).length_scale() == pytest.approx(10 * fourbar(1).length_scale())


# Every decision of the Mechanism constructor and its helpers, with literal expectations.

def _triangle(**kw):
    return Mechanism([R("a", "b", (0, 0)), R("b", "c", (1, 0)), R("c", "a", (0, 1))], motion="planar", **kw)


@pytest.mark.parametrize("joints, kwargs, message", [
    ([], {}, "a mechanism needs at least one joint (field 'joints' is empty)"),
    ([Joint("S", ("a", "b")), "R"], {}, "joint #2: not a Joint (got str)"),
    ([Joint("R", ("a",))], {}, "joint #1: field 'bodies' must name at least two bodies"),
    ([Joint("R", ("a", ""))], {}, "joint #1: field 'bodies' must hold non-empty body names"),
    ([Joint("R", ("a", 3))], {}, "joint #1: field 'bodies' must hold non-empty body names"),
    ([Joint("R", ("a", "b", "a"), name="P")], {}, "joint 'P' (#1): field 'bodies' names body 'a' twice"),
    ([Joint("R", ("a", "b")), Joint("R", ("b", "c"))], {"bodies": ["a", "b"]},
     "joint #2: body 'c' is not in field 'bodies'"),
    ([Joint("R", ("a", "b"))], {"bodies": ["a", "b", "a"]}, "field 'bodies' lists a body twice"),
    ([Joint("R", ("a", "b"))], {"ground": "z"},
     "field 'ground' names 'z', which is not a body of any joint (bodies: a, b)"),
    ([Joint("R", ("a", "b"))], {"motion": "cosmic"},
     "field 'motion' must be one of 'spatial', 'planar', 'spherical', got 'cosmic'"),
    ([Joint("R", ("a", "b")), Joint("R", ("c", "d"))], {},
     "the mechanism is disconnected: bodies 'c', 'd' cannot be reached from the fixed body 'a'"),
    ([Joint("R", ("a", "b")), Joint("R", ("b", "c")), Joint("R", ("d", "c"))], {"bodies": ["a", "b", "c", "d", "e"]},
     "the mechanism is disconnected: body 'e' cannot be reached from the fixed body 'a'"),
    ([Joint("R", ("a", "b", "c")), Joint("S", ("c", "a"), name="X")], {},
     "joint 'X' (#2): bodies 'c' and 'a' are already joined by joint #1; two bodies can have only one joint, "
     "so describe them as one joint (for example type 'twists' or 'lines')"),
])
def test_constructor_messages(joints, kwargs, message):
    with pytest.raises(MechanismError) as err:
        Mechanism(joints, **kwargs)
    assert str(err.value) == message


def test_explicit_body_order_and_ground():
    m = Mechanism([Joint("R", ("a", "b")), Joint("R", ("b", "c"))], bodies=["c", "a", "b"])
    assert m.bodies == ["c", "a", "b"] and [m.index(b) for b in "abc"] == [1, 2, 0]
    assert m.ground == "a"                                   # the first body of the first joint, not bodies[0]
    assert Mechanism([Joint("R", ("a", "b"))], ground="b").ground == "b"
    with pytest.raises(MechanismError, match="^'z' is not a body of this mechanism$"):
        m.index("z")


def test_pairs_of_a_shared_pin_and_their_keys():
    m = Mechanism([Joint("R", ("0", "1", "2"), name="P", point=(1, 2))], motion="planar")
    assert [(p.index, p.a, p.b, p.f, p.constraints, p.shared) for p in m.pairs] == [
        (0, "0", "1", 1, 2, True), (0, "0", "2", 1, 2, True)]
    assert [p.key for p in m.pairs] == ["joint 'P' (#1) [0-1]", "joint 'P' (#1) [0-2]"]
    single = _triangle().pairs[0]
    assert not single.shared and single.key == single.label == "joint #1"
    assert (single.f, single.constraints) == (1, 2)
    s = Mechanism([Joint("S", ("a", "b"))]).pairs[0]
    assert (s.f, s.constraints) == (3, 3)


def test_center_dimension_and_geometry_flags():
    m = _triangle()
    assert m.D == 3 and Mechanism([Joint("S", ("a", "b"))]).D == 6
    assert m.center.tolist() == [0.0, 0.0, 0.0] and m.has_geometry
    c = Mechanism([Joint("R", ("a", "b"), axis=(0, 0, 1))], motion="spherical", center=(1, 2, 3)).center
    assert c.tolist() == [1.0, 2.0, 3.0]
    half = Mechanism([R("a", "b", (0, 0)), Joint("R", ("b", "c"))], motion="planar")
    assert not half.has_geometry                             # one joint without geometry is enough


def test_with_ground_without_and_relabel():
    from mobilitylab.core.model import relabel, with_geometry

    m = _triangle(name="tri")
    g = m.with_ground("c")
    assert (g.ground, g.name, g.motion, g.bodies) == ("c", "tri", "planar", ["a", "b", "c"])
    named = Mechanism([R("a", "b", (0, 0), name="A"), R("b", "c", (1, 0), name="B"), R("c", "a", (0, 1), name="A")],
                      motion="planar", ground="b", name="x")
    w = named.without("A")                                   # both joints named A
    assert (w.m, w.ground, w.name, w.motion) == (1, "b", "x", "planar") and w.joints[0].name == "B"
    assert named.without(1).m == 2 and [j.name for j in named.without(0, 2).joints] == ["B"]
    with pytest.raises(MechanismError, match="^no joint is named 'Z'$"):
        named.without("Z")
    r = relabel(named, name="y")
    assert (r.name, r.ground, r.motion, r.m) == ("y", "b", "planar", 3)
    r = relabel(named, joints=named.joints[1:], ground="c")
    assert (r.m, r.ground, r.name) == (2, "c", "x")
    j = with_geometry(named.joints[0], point=(5, 6))
    assert j.point == (5, 6) and named.joints[0].point == (0, 0) and j.name == "A"


def test_spanning_tree_is_breadth_first_from_the_ground():
    #   g - a - b - c - g  (a square) plus a chord a - c
    m = Mechanism([Joint("S", ("g", "a")), Joint("S", ("a", "b")), Joint("S", ("b", "c")), Joint("S", ("c", "g")),
                   Joint("S", ("a", "c"))])
    tree, chords, parent = m.spanning_tree()
    assert tree == [0, 3, 1] and chords == [2, 4]
    assert parent == {"g": (None, None), "a": ("g", 0), "c": ("g", 3), "b": ("a", 1)}
    tree, chords, parent = m.with_ground("b").spanning_tree()
    assert tree == [1, 2, 0] and chords == [3, 4] and parent["g"] == ("a", 0)


def test_length_scale_by_hand():
    square = Mechanism([R("a", "b", (0, 0)), R("b", "c", (2, 0)), R("c", "d", (2, 2)), R("d", "a", (0, 2))],
                       motion="planar")
    assert square.length_scale() == pytest.approx(np.sqrt(2))    # corners at sqrt(2) from the centre (1, 1)
    assert Mechanism([Joint("S", ("a", "b"))]).length_scale() == 1.0          # no points
    assert Mechanism([Joint("S", ("a", "b"), point=(3, 3, 3))]).length_scale() == 1.0   # one point: spread 0
    lines = Mechanism([Joint("lines", ("a", "b"), lines=[{"point": (0, 0, 4), "direction": (1, 0, 0)},
                                                          [(0, 0, -4), (0, 1, 0)]])])
    assert lines.length_scale() == pytest.approx(4.0)                 # dict and pair lines both counted
    mixed = Mechanism([Joint("S", ("a", "b"), point=(0, 0, 0)),
                       Joint("lines", ("b", "c"), lines=[[(6, 0, 0), (0, 0, 1)]])])
    assert mixed.length_scale() == pytest.approx(3.0)                 # a 3-D point and a line point


def test_repr_and_topology():
    assert repr(_triangle(name="tri")) == "Mechanism('tri', planar, n=3, m=3, sum_f=3, ground='a')"
    assert repr(_triangle()) == "Mechanism(planar, n=3, m=3, sum_f=3, ground='a')"
    assert Joint("R", ["a", "b"]).bodies == ("a", "b")
    assert Joint("R", ("a", "b"), point=(0, 0), pitch=0.0).geometry() == {"point": (0, 0), "pitch": 0.0}


def test_copies_keep_the_centre_the_ground_and_the_body_order():
    from mobilitylab.core.model import relabel

    c = (1.0, -2.0, 0.5)
    m = Mechanism([Joint("R", (f"b{i}", f"b{(i + 1) % 3}"), name=f"J{i}", axis=u, point=np.add(c, u))
                   for i, u in enumerate([(0, 0, 1), (1, 0, 1), (0, 1, 1)])], motion="spherical", center=c,
                  ground="b1", bodies=["b2", "b0", "b1"])
    for copy in (m.with_ground("b2"), m.without("J0"), relabel(m, name="x")):
        assert copy.center.tolist() == [1.0, -2.0, 0.5]
    assert m.with_ground("b2").bodies == ["b2", "b0", "b1"]
    assert m.without("J0").ground == "b1" and relabel(m, name="x").ground == "b1"


def test_length_scale_below_one_is_kept():
    small = Mechanism([R("a", "b", (0, 0)), R("b", "c", (0.2, 0)), R("c", "d", (0.2, 0.2)), R("d", "a", (0, 0.2))],
                      motion="planar")
    assert small.length_scale() == pytest.approx(0.1 * np.sqrt(2))


def test_every_joint_field_is_kept_and_without_keeps_a_ground_that_is_not_first():
    T = [[1.0, 0.0, 0.0]]
    j = Joint("twists", ["a", "b"], name="T", twists=T, lines=None)
    assert (j.type, j.bodies, j.name, j.twists) == ("twists", ("a", "b"), "T", T)
    assert Mechanism([j], motion="planar").pairs[0].twists.tolist() == T
    named = Mechanism([R("a", "b", (0, 0), name="A"), R("b", "c", (1, 0), name="B"), R("c", "a", (0, 1), name="A")],
                      motion="planar", ground="c")
    assert named.without("A").ground == "c"                  # the kept joint B lists b first
