"""The freedom f of every joint type, seen from four sides (mobilitylab.core.model).

The book's values (Wittenburg, Sect. 4.1): R, P, H 1; C, U 2; S, E 3 (spatial);
R, P 1 and the pin in a slot 2 (planar); R 1 (spherical).  Each is checked as
the nominal freedom Grübler's formula counts (``sum_f``), as the constraint
count ``D - f``, as the number of independent freedom twists the geometry
gives, and as the mobility of the one-joint tree and of a hand-counted loop.
"""

from __future__ import annotations

import numpy as np
import pytest

from mobilitylab.analysis.grubler import grubler_of
from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.linalg import numerical_rank
from mobilitylab.core.model import Joint, Mechanism

SPATIAL = {
    "R": (1, dict(point=(0, 0, 0), axis=(0, 0, 1))),
    "P": (1, dict(axis=(1, 0, 0))),
    "H": (1, dict(point=(0, 0, 0), axis=(0, 0, 1), pitch=0.2)),
    "C": (2, dict(point=(0, 0, 0), axis=(0, 0, 1))),
    "U": (2, dict(point=(0, 0, 0), axes=[(1, 0, 0), (0, 1, 0)])),
    "S": (3, dict(point=(0, 0, 0))),
    "E": (3, dict(normal=(0, 0, 1))),
}
PLANAR = {"R": (1, dict(point=(0, 0))), "P": (1, dict(axis=(1, 0))), "slot": (2, dict(point=(0, 0), axis=(1, 0)))}


def cases():
    for kind, (f, geom) in SPATIAL.items():
        yield pytest.param("spatial", kind, f, geom, id=f"spatial-{kind}")
    for kind, (f, geom) in PLANAR.items():
        yield pytest.param("planar", kind, f, geom, id=f"planar-{kind}")
    yield pytest.param("spherical", "R", 1, dict(axis=(0, 0, 1)), id="spherical-R")


@pytest.mark.parametrize("motion, kind, f, geom", list(cases()))
def test_freedom_of_every_joint_type(motion, kind, f, geom):
    D = 6 if motion == "spatial" else 3
    one = Mechanism([Joint(kind, ("a", "b"), **geom)], motion=motion)
    (pair,) = one.pairs
    assert one.sum_f == pair.f == f
    assert pair.constraints == D - f
    assert pair.twists.shape == (f, D) and numerical_rank(pair.twists) == f
    assert grubler_of(one) == f                                   # a tree: F = sum f (4.3)
    assert instantaneous_mobility(one).mobility == f
    # without geometry the count is the same
    assert Mechanism([Joint(kind, ("a", "b"))], motion=motion).sum_f == f


def test_a_ups_leg_counted_by_hand():
    """Frame -U- cylinder -P- piston -S- platform, closed by a second identical leg.

    n = 6 bodies, m = 6 joints, sum f = 2 (2 + 1 + 3) = 12:
    F = 6 (6 - 1 - 6) + 12 = 6.  With a 3-freedom U it would be 8.
    """
    joints = []
    for k, x in enumerate((0.0, 2.0)):
        cyl, pis = f"cylinder{k}", f"piston{k}"
        joints += [Joint("U", ("frame", cyl), point=(x, 0, 0), axes=[(1, 0, 0), (0, 1, 0)]),
                   Joint("P", (cyl, pis), axis=(0.1 * k, 0.2, 1)),
                   Joint("S", (pis, "platform"), point=(x, 0.3, 1.0))]
    m = Mechanism(joints)
    assert (m.n, m.m, m.sum_f) == (6, 6, 12)
    assert grubler_of(m) == 6
    r = instantaneous_mobility(m)
    assert r.sum_f == 12 and r.grubler == 6 and r.defect == r.mobility - 6


def test_a_u_joint_needs_two_independent_axes():
    with pytest.raises(MechanismError, match="axes"):
        Mechanism([Joint("U", ("a", "b"), point=(0, 0, 0), axes=[(1, 0, 0), (2, 0, 0)])])
    with pytest.raises(MechanismError, match="axes"):
        Mechanism([Joint("U", ("a", "b"), point=(0, 0, 0), axes=[(1, 0, 0)])])
    with pytest.raises(MechanismError, match="axes"):
        Mechanism([Joint("U", ("a", "b"), point=(0, 0, 0), axes=[(1, 0, 0), (0, 1, 0), (0, 0, 1)])])


def test_u_joint_twists_are_the_two_axes_through_the_point():
    (pair,) = Mechanism([Joint("U", ("a", "b"), point=(1, 2, 3), axes=[(0, 0, 2), (0, 3, 0)])]).pairs
    p = np.array([1.0, 2.0, 3.0])
    expected = np.array([np.r_[u, np.cross(p, u)] for u in ((0, 0, 1), (0, 1, 0))])
    # the same span (the basis may be any)
    assert numerical_rank(np.vstack([pair.twists, expected])) == 2
