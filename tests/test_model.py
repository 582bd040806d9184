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
