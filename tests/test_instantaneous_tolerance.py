"""Both sides of every rank tolerance of mobilitylab.analysis.instantaneous.

The fixture is a planar triangle of three bars whose middle pin is lifted by
``eps`` (lengths relative to the span): straight (``eps = 0``) it is
infinitesimally mobile, otherwise rigid.  The smallest singular value of its
(scaled) loop matrix is about ``0.3 eps`` times the largest, so the default
cut-off ``rtol = 1e-9`` sits between ``eps = 6.5e-9`` (a singular value ratio
of about ``2e-9``: counted, rigid) and ``eps = 1.6e-9`` (about ``5e-10``:
dropped, mobile).  A cut-off 2.5 times larger or smaller than ``rtol * s_max`` fails
these tests; so does an absolute cut-off (the twists are scaled by ``1e-8`` and
``1e8``), and so does a length scale that does not follow the mechanism (the
geometry is scaled by ``1e-6`` and ``1e6``).
"""

from __future__ import annotations

import numpy as np
import pytest

from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.core.linalg import DEFAULT_RTOL
from mobilitylab.core.model import Joint, Mechanism

ABOVE = 6.5e-9   # singular-value ratio ~2e-9 > 1e-9: full rank, rigid
BELOW = 1.6e-9   # ratio ~5e-10 < 1e-9: rank drops, mobile
METHODS = ["dense", "sparse"]


def triangle(eps: float, L: float = 1.0, motion: str = "planar") -> Mechanism:
    """Three bars frame-bar1-bar2-frame; pins at (0, 0), (L, eps L), (2 L, 0)."""
    pts = [(0.0, 0.0), (L, eps * L), (2 * L, 0.0)]
    pairs = [("frame", "bar1"), ("bar1", "bar2"), ("bar2", "frame")]
    if motion == "planar":
        return Mechanism([Joint("R", ab, point=p) for ab, p in zip(pairs, pts)], motion="planar")
    return Mechanism([Joint("R", ab, point=(*p, 0.0), axis=(0, 0, 1)) for ab, p in zip(pairs, pts)])


def triangle_twists(eps: float, c: float) -> Mechanism:
    """The planar triangle with its pins given as twists ``c (1, y, -x)`` (length scale 1)."""
    pts = [(0.0, 0.0), (1.0, eps), (2.0, 0.0)]
    pairs = [("frame", "bar1"), ("bar1", "bar2"), ("bar2", "frame")]
    return Mechanism([Joint("twists", ab, twists=[[c, c * y, -c * x]]) for ab, (x, y) in zip(pairs, pts)],
                     motion="planar")


def test_the_fixture_straddles_the_default_cut_off():
    """The singular values themselves: the premise of every test below."""
    for eps, lo, hi in ((ABOVE, 1.8e-9, 2.2e-9), (BELOW, 4.5e-10, 5.5e-10)):
        s = instantaneous_mobility(triangle(eps), method="dense").singular_values
        assert s.shape == (3,) and lo < s[-1] / s[0] < hi
    assert DEFAULT_RTOL == 1e-9


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("motion", ["planar", "spatial"])
@pytest.mark.parametrize("L", [1e-6, 1.0, 1e6])
def test_rank_drops_just_below_the_cut_off_and_not_just_above(method, motion, L):
    above = instantaneous_mobility(triangle(ABOVE, L, motion), method=method)
    below = instantaneous_mobility(triangle(BELOW, L, motion), method=method)
    D = 3 if motion == "planar" else 6
    # Grübler: D (n - 1 - m) + sum f = D (3 - 1 - 3) + 3
    assert above.grubler == below.grubler == 3 - D
    assert (above.rank, above.mobility, above.defect) == (3, 0, D - 3)
    assert (below.rank, below.mobility, below.defect) == (2, 1, D - 2)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("c", [1e-8, 1.0, 1e8])
def test_the_cut_off_is_relative_to_the_largest_singular_value(method, c):
    """Twists scaled by ``c`` scale every singular value by ``c``: no decision may change."""
    assert instantaneous_mobility(triangle_twists(ABOVE, c), method=method).mobility == 0
    assert instantaneous_mobility(triangle_twists(BELOW, c), method=method).mobility == 1
    assert instantaneous_mobility(triangle_twists(0.0, c), method=method).mobility == 1
    assert instantaneous_mobility(triangle_twists(1.0, c), method=method).mobility == 0


@pytest.mark.parametrize("method", METHODS)
def test_rtol_moves_the_cut_off(method):
    """A larger rtol drops the ABOVE singular value, a smaller one keeps the BELOW one."""
    assert instantaneous_mobility(triangle(ABOVE), rtol=1e-7, method=method).mobility == 1
    assert instantaneous_mobility(triangle(ABOVE), rtol=1e-9, method=method).mobility == 0
    assert instantaneous_mobility(triangle(BELOW), rtol=1e-11, method=method).mobility == 0
    assert instantaneous_mobility(triangle(BELOW), rtol=1e-9, method=method).mobility == 1
    r = instantaneous_mobility(triangle(ABOVE), rtol=1e-7, method=method)
    assert r.rtol == 1e-7


def test_a_dropped_singular_value_names_a_dependent_row_and_a_self_stress():
    """Below the cut-off the dense path also reports one dependent row and one self-stress."""
    above = instantaneous_mobility(triangle(ABOVE), method="dense")
    below = instantaneous_mobility(triangle(BELOW), method="dense")
    assert above.dependent_rows == [] and above.self_stresses == []
    assert len(below.dependent_rows) == 1 and len(below.self_stresses) == 1
    stress = below.self_stresses[0]
    # A straight triangle carries a tension along its line (the x axis): no y force, no moment.
    for wrench in stress.values():
        fx, fy, moment = wrench
        assert abs(fx) == pytest.approx(1.0) and abs(fy) < 1e-6 and abs(moment) < 1e-6


def spin(eps: float, L: float = 1.0) -> Mechanism:
    """Body ``b`` between two revolutes whose axes meet at angle ``eps`` (coaxial at 0: b spins idly)."""
    u = (np.sin(eps), 0.0, np.cos(eps))
    return Mechanism([Joint("R", ("frame", "b"), point=(0, 0, 0), axis=(0, 0, 1)),
                      Joint("R", ("b", "c"), point=(0, 0, L), axis=u),
                      Joint("S", ("c", "frame"), point=(L, 0, 0))])


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("L", [1e-3, 1.0, 1e3])
def test_idle_freedom_on_both_sides_of_its_cut_off(method, L):
    assert instantaneous_mobility(spin(0.0, L), method=method).idle_bodies == {"b": 1}
    assert instantaneous_mobility(spin(1e-10, L), method=method).idle_bodies == {"b": 1}
    assert instantaneous_mobility(spin(1e-8, L), method=method).idle == 0
    assert instantaneous_mobility(spin(1e-3, L), method=method).idle == 0
    assert instantaneous_mobility(spin(1e-8, L), rtol=1e-6, method=method).idle == 1
    assert instantaneous_mobility(spin(1e-10, L), rtol=1e-12, method=method).idle == 0
