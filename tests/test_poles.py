"""Tests of mobilitylab.analysis.poles: instant centres by the three-centre theorem, against actual velocities."""

import numpy as np
import pytest

from mobilitylab.analysis.poles import (
    body_twists,
    instant_centres,
    joint_poles,
    pole_label,
    pole_of_twist,
    velocity_poles,
)
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build
from mobilitylab.mechanisms.truss import shaky_truss
from mobilitylab.viz.poles import draw_poles


def same_point(h1, h2, tol=1e-9):
    a = np.asarray(h1, float) / np.linalg.norm(h1)
    b = np.asarray(h2, float) / np.linalg.norm(h2)
    return np.linalg.norm(np.cross(a, b)) < tol


def slider_crank():
    return Mechanism([Joint("R", ("frame", "crank"), name="A", point=(0, 0)),
                      Joint("R", ("crank", "rod"), name="B", point=(0.5, 0.8)),
                      Joint("R", ("rod", "slider"), name="C", point=(2.0, 0.2)),
                      Joint("P", ("slider", "frame"), name="D", axis=(1, 0.1))],
                     motion="planar", name="slider crank")


@pytest.mark.parametrize("make", [lambda: build("planar four-bar"), lambda: build("Stephenson six-bar"),
                                  slider_crank, lambda: shaky_truss(rod6=False)])
def test_constructed_poles_are_velocity_poles(make):
    m = make()
    r = instant_centres(m)
    assert r.violations == []
    v = velocity_poles(m)
    for key, pole in r.poles.items():
        assert v[key] is not None
        assert same_point(pole.h, v[key]), (key, pole.h, v[key])


def test_four_bar_has_all_poles():
    r = instant_centres(build("planar four-bar"))
    assert r.undetermined == [] and len(r.poles) == 6


def test_prismatic_pole_at_infinity():
    m = slider_crank()
    p = instant_centres(m).pole("slider", "frame")
    assert p.at_infinity and p.source == "prismatic"
    assert np.isclose(abs(p.direction @ np.array([1, 0.1]) / np.hypot(1, 0.1)), 0)  # perpendicular to the slide
    with pytest.raises(MechanismError, match="at infinity"):
        p.xy
    # the crank's pole relative to the slider is found through the pole at infinity
    assert instant_centres(m).pole("crank", "slider").source == "three-centre"


def test_parallel_lines_give_pole_at_infinity():
    # a parallelogram: the coupler translates, so P(frame, coupler) is at infinity
    m = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "c"), point=(0.5, 1)),
                   Joint("R", ("c", "b"), point=(2.5, 1)), Joint("R", ("b", "f"), point=(2, 0))], motion="planar")
    p = instant_centres(m).pole("f", "c")
    assert p.at_infinity
    assert np.allclose(abs(p.direction @ np.array([0.5, 1]) / np.hypot(0.5, 1)), 1)
    assert same_point(p.h, velocity_poles(m)[frozenset(("f", "c"))])


def test_shared_pin_gives_poles_between_all_its_bodies():
    poles = joint_poles(shaky_truss())
    for pair in [("2", "4"), ("2", "5"), ("4", "5")]:
        assert np.allclose(poles[frozenset(pair)].h, [2.3, 3.3, 1.0])


def test_two_degree_of_freedom_chain_leaves_poles_undetermined():
    # a five-bar (F = 2): poles of non-adjacent bodies depend on the motion
    pts = [(0, 0), (0.3, 1), (1.5, 1.6), (2.6, 1.0), (3, 0)]
    names = ["f", "a", "b", "c", "d"]
    m = Mechanism([Joint("R", (names[i], names[(i + 1) % 5]), point=pts[i]) for i in range(5)], motion="planar")
    r = instant_centres(m)
    assert len(r.undetermined) > 0
    assert ("f", "b") in r.undetermined or ("b", "f") in r.undetermined


def test_truss_violation_when_moved():
    assert instant_centres(shaky_truss()).violations == []
    assert instant_centres(shaky_truss(offset=0.3)).violations != []
    assert instant_centres(shaky_truss()).collinear("1", "6", "3")


def test_pole_of_twist():
    assert np.allclose(pole_of_twist([2.0, 2.0, -4.0]), [2, 1, 1])
    assert pole_of_twist([0, 0, 1])[2] == 0
    with pytest.raises(MechanismError, match="zero twist"):
        pole_of_twist([0, 0, 0])


def test_body_twists_close_the_loops():
    m = build("planar four-bar")
    from mobilitylab.analysis.instantaneous import instantaneous_mobility
    q = instantaneous_mobility(m).motions[:, 0]
    T = body_twists(m, q)
    assert np.allclose(T["frame"], 0)
    # the rocker turns about D relative to the frame: velocity of D is zero
    w, vx, vy = T["rocker"]
    x, y = 2.5, 0.0
    assert np.allclose([vx - w * y, vy + w * x], 0, atol=1e-12)


def test_errors_and_labels():
    with pytest.raises(MechanismError, match="planar"):
        instant_centres(build("Bennett linkage"))
    r = instant_centres(build("planar four-bar"))
    with pytest.raises(MechanismError, match="not a body"):
        r.pole("frame", "nobody")
    assert pole_label("1", "3") == "P13" and pole_label("crank", "frame") == "P(crank,frame)"


def test_draw_poles():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    m = shaky_truss(rod6=False)
    ax = draw_poles(m, pairs=[("1", "2"), ("2", "3"), ("1", "3")])
    gids = [a.get_gid() for a in ax.lines]
    assert {"pole:P12", "pole:P23", "pole:P13"} <= set(gids)
    assert gids.count("pole-line") == 6
    with pytest.raises(MechanismError, match="not determined"):
        draw_poles(Mechanism([Joint("R", (n, o), point=p) for n, o, p in
                              [("f", "a", (0, 0)), ("a", "b", (0.3, 1)), ("b", "c", (1.5, 1.6)),
                               ("c", "d", (2.6, 1.0)), ("d", "f", (3, 0))]], motion="planar"),
                   pairs=[("f", "b")], mechanism_drawing=False)
    plt.close("all")


# Literal poles, the sign and tolerance conventions, every error, and the branches of the construction.

def _h(p):
    return np.round(np.asarray(p.h if hasattr(p, "h") else p, float), 12).tolist()


def test_pole_of_twist_and_normalise_by_hand():
    from mobilitylab.analysis.poles import _normalise

    assert pole_of_twist([2.0, 2.0, -4.0]).tolist() == [2, 1, 1]
    assert pole_of_twist([-2.0, -2.0, 4.0]).tolist() == [2, 1, 1]            # the same point for the reverse turn
    assert pole_of_twist([0.0, 3.0, 4.0]).tolist() == [-0.8, 0.6, 0]         # translation: unit direction
    with pytest.raises(MechanismError, match="^the zero twist has no pole$"):
        pole_of_twist([0, 0, 0])
    assert _normalise([0, 0, -2]).tolist() == [0, 0, 1]
    assert _normalise([-3, 4, 0]).tolist() == [0.6, -0.8, 0]                 # at infinity: first coordinate > 0
    assert _normalise([0, -4, 0]).tolist() == [0, 1, 0]
    assert _normalise([3, 0, -4]).tolist() == [-0.6, 0, 0.8]                 # finite: w > 0
    with pytest.raises(MechanismError, match="^zero homogeneous vector$"):
        _normalise([0, 0, 0])


def test_pole_properties():
    from mobilitylab.analysis.poles import Pole

    finite = Pole(("a", "b"), np.array([4.0, 2.0, 2.0]), "joint")
    assert not finite.at_infinity and finite.xy.tolist() == [2, 1]
    far = Pole(("a", "b"), np.array([3.0, 4.0, 1e-13]), "twist")          # w below 1e-12 * |(x, y)| = 5e-12
    assert far.at_infinity and far.direction.tolist() == [0.6, 0.8]
    with pytest.raises(MechanismError, match=r"^pole P\(a,b\) is at infinity \(direction \[0.6, 0.8\]\)$"):
        far.xy
    near = Pole(("a", "b"), np.array([3.0, 4.0, 1e-11]), "twist")
    assert not near.at_infinity
    small = Pole(("a", "b"), np.array([0.0, 0.0, 0.5e-12]), "twist")     # the cut-off is at least 1e-12
    assert small.at_infinity
    assert not Pole(("a", "b"), np.array([0.0, 0.0, 2e-12]), "twist").at_infinity


def test_coincident_poles_give_the_third():
    # f-a and a-b pinned at the same point (0, 0), then the four-bar f, b, c, d: P(f, b) is that point too
    m = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(0, 0)),
                   Joint("R", ("b", "c"), point=(0.4, 0.8)), Joint("R", ("c", "d"), point=(2.1, 1.3)),
                   Joint("R", ("d", "f"), point=(2.5, 0))], motion="planar")
    p = instant_centres(m).pole("f", "b")
    assert p.source == "coincident" and _h(p) == [0, 0, 1] and p.via == ((("f", "a"), ("a", "b")),)


def test_the_construction_records_how_and_in_which_order():
    m = build("planar four-bar")
    r = instant_centres(m)
    assert r.order[:4] == [("frame", "crank"), ("crank", "coupler"), ("coupler", "rocker"), ("rocker", "frame")]
    assert sorted(r.order[4:]) == [("crank", "rocker"), ("frame", "coupler")]
    p = r.pole("frame", "coupler")
    assert p.source == "three-centre" and p.joint is None
    assert sorted(p.via) == sorted(((("frame", "crank"), ("crank", "coupler")),
                                    (("frame", "rocker"), ("rocker", "coupler"))))
    # P(frame, coupler) by hand: the crank line through (0, 0), (0.4, 0.8) meets the rocker line through
    # (2.5, 0), (2.1, 1.3) at t (0.4, 0.8) = (2.5, 0) + s (-0.4, 1.3): t = 1.625 s, 0.65 s = 2.5 - 0.4 s
    t = 1.625 * 2.5 / 1.05
    assert np.allclose(p.xy, [0.4 * t, 0.8 * t])
    assert r.scale == pytest.approx(m.length_scale())
    j = r.pole("frame", "crank")
    assert j.source == "joint" and j.joint == "joint 'A' (#1)" and _h(j) == [0, 0, 1]
    with pytest.raises(MechanismError, match="^a pole needs two different bodies$"):
        r.pole("crank", "crank")
    with pytest.raises(MechanismError, match="^'nobody' is not a body of this mechanism$"):
        r.pole("nobody", "crank")


def test_collinear_and_its_tolerance():
    r = instant_centres(build("planar four-bar"))
    assert r.collinear("frame", "crank", "coupler")
    assert r.collinear("frame", "crank", "coupler", tol=0.0) is (abs(r._det("frame", "crank", "coupler")) == 0)
    m = Mechanism([Joint("R", (f"b{i}", f"b{(i + 1) % 5}"), point=p) for i, p in
                   enumerate([(0, 0), (0.3, 1), (1.5, 1.6), (2.6, 1.0), (3, 0)])], motion="planar")
    five = instant_centres(m)
    with pytest.raises(MechanismError, match=r"^not all of P\(b0,b2\), P\(b2,b4\), P\(b0,b4\) are known$"):
        five.collinear("b0", "b2", "b4")
    assert not r.collinear("frame", "crank", "rocker", tol=-1.0)


def test_a_moved_truss_reports_its_violations_with_the_determinant():
    r = instant_centres(shaky_truss(offset=0.3))
    assert r.violations and all(abs(det) > 1e-9 for *_, det in r.violations)
    for i, j, k, det in r.violations:
        assert det == pytest.approx(r._det(i, j, k)) and not r.collinear(i, j, k)
    assert instant_centres(shaky_truss(offset=0.3), tol=1.0).violations == []   # every determinant is below 1


def test_joint_poles_of_each_kind():
    m = Mechanism([Joint("R", ("f", "a"), point=(1, 2), name="A"), Joint("slot", ("a", "b"), point=(2, 2), axis=(1, 0)),
                   Joint("P", ("b", "c"), axis=(0, 2)), Joint("twists", ("c", "f"), twists=[[2, 2, -4]])],
                  motion="planar")
    poles = joint_poles(m)
    assert set(poles) == {frozenset(("f", "a")), frozenset(("b", "c")), frozenset(("c", "f"))}   # no slot pole
    assert _h(poles[frozenset(("f", "a"))]) == [1, 2, 1] and poles[frozenset(("f", "a"))].joint == "joint 'A' (#1)"
    assert poles[frozenset(("b", "c"))].source == "prismatic" and _h(poles[frozenset(("b", "c"))]) == [-1, 0, 0]
    assert poles[frozenset(("c", "f"))].source == "twist" and _h(poles[frozenset(("c", "f"))]) == [2, 1, 1]
    bare = Mechanism([Joint("R", ("f", "a"))], motion="planar")
    assert joint_poles(bare) == {}
    with pytest.raises(MechanismError, match="^instant centres need a planar mechanism, this one is spatial$"):
        joint_poles(Mechanism([Joint("S", ("a", "b"))]))


def test_velocity_poles_of_bodies_that_move_as_one():
    # a rigid triangle a, b, c pinned to the frame at the origin: all of it turns about (0, 0)
    m = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(1, 0)),
                   Joint("R", ("b", "c"), point=(1, 1)), Joint("R", ("c", "a"), point=(0, 1))], motion="planar")
    v = velocity_poles(m)
    assert v[frozenset(("a", "b"))] is None and v[frozenset(("b", "c"))] is None
    for body in "abc":
        assert np.allclose(v[frozenset(("f", body))], [0, 0, 1], atol=1e-9)
    with pytest.raises(MechanismError, match="^motion must be between 0 and 0, got 1$"):
        velocity_poles(m, motion=1)
    with pytest.raises(MechanismError, match="^motion must be between 0 and 0, got -1$"):
        velocity_poles(m, motion=-1)
    with pytest.raises(MechanismError, match="^the mechanism cannot move at first order: it has no poles$"):
        velocity_poles(shaky_truss(offset=0.3))
    with pytest.raises(MechanismError, match="^instant centres need a planar mechanism, this one is spatial$"):
        velocity_poles(build("Bennett linkage"))


def test_velocity_poles_of_a_two_freedom_chain_follow_the_motion():
    # five-bar: each basis motion has its own poles, and each is a point of zero relative velocity
    m = Mechanism([Joint("R", (f"b{i}", f"b{(i + 1) % 5}"), point=p) for i, p in
                   enumerate([(0, 0), (0.3, 1), (1.5, 1.6), (2.6, 1.0), (3, 0)])], motion="planar")
    from mobilitylab.analysis.instantaneous import instantaneous_mobility

    r = instantaneous_mobility(m)
    assert r.motions.shape[1] == 2
    for k in (0, 1):
        T = body_twists(m, r.motions[:, k])
        v = velocity_poles(m, motion=k)
        h = v[frozenset(("b0", "b2"))]
        w, vx, vy = T["b2"] - T["b0"]
        x, y, z = h
        assert np.allclose([vx * z - w * y, vy * z + w * x], 0, atol=1e-9)
    assert not same_point(velocity_poles(m, 0)[frozenset(("b0", "b2"))], velocity_poles(m, 1)[frozenset(("b0", "b2"))])


def test_body_twists_check_the_rates():
    m = build("planar four-bar")
    with pytest.raises(MechanismError, match=r"^rates must have 4 entries, got \(3,\)$"):
        body_twists(m, [1, 2, 3])
    T = body_twists(m, [1.0, 0, 0, 0])                       # only the first pair joint turns (not a loop motion)
    assert T["frame"].tolist() == [0, 0, 0] and np.allclose(T["crank"], [1, 0, 0])


def test_pole_labels():
    assert pole_label("1", "3") == "P13"
    assert pole_label("1", "crank") == "P(1,crank)" and pole_label("crank", "1") == "P(crank,1)"


# Both sides of every cut-off, the scale of the homogeneous results, and the construction's line bookkeeping
# (tests written for the survivors of the mutation run of 2026-12-18).

def test_normalise_sign_cut_offs_on_both_sides():
    from mobilitylab.analysis.poles import _normalise

    # |w| <= 1e-15 counts as at infinity (sign from the first coordinate), above it w > 0 decides
    assert _normalise([1, 0, -1e-15]).tolist() == [1, 0, -1e-15]
    assert _normalise([1, 0, -2e-15]).tolist() == [-1, 0, 2e-15]
    # at infinity a first coordinate of at most 1e-15 is skipped: the second one decides the sign
    assert _normalise([1e-15, -1, 0]).tolist() == [-1e-15, 1, 0]
    assert _normalise([2e-15, -1, 0]).tolist() == [2e-15, -1, 0]


def test_unscaled_poles_are_finite_with_w_one_or_at_infinity_with_a_unit_direction():
    from mobilitylab.analysis.poles import _unscaled

    # the cut-off is |w| > 1e-14 |(L x, L y, w)|, relative to the unscaled size
    assert _unscaled(np.array([1.0, 0, 1e-14]), 1.0).tolist() == [1, 0, 1e-14]
    assert _unscaled(np.array([1.0, 0, 2e-14]), 1.0).tolist() == [5e13, 0, 1]
    assert _unscaled(np.array([0.6, 0.8, 5e-12]), 1e3).tolist() == pytest.approx([0.6, 0.8, 5e-15], rel=1e-12)
    assert _unscaled(np.array([0.6, 0.8, 2e-11]), 1e3).tolist() == pytest.approx([3e13, 4e13, 1], rel=1e-12)
    # constructed poles come back in the documented form: w = 1, or w = 0 with a unit direction
    p = instant_centres(build("planar four-bar")).pole("frame", "coupler")
    assert p.h[2] == 1 and np.allclose(p.h[:2], [1.547619048, 3.095238095], atol=1e-9)
    m = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "c"), point=(0.5, 1)),
                   Joint("R", ("c", "b"), point=(2.5, 1)), Joint("R", ("b", "f"), point=(2, 0))], motion="planar")
    assert m.length_scale() > 1.2                                          # so that L matters below
    far = instant_centres(m).pole("f", "c")
    assert np.allclose(far.h, [1 / np.sqrt(5), 2 / np.sqrt(5), 0], atol=1e-12)   # along the cranks (0.5, 1)
    v = velocity_poles(m)[frozenset(("f", "c"))]
    assert np.allclose(v, [1 / np.sqrt(5), 2 / np.sqrt(5), 0], atol=1e-9)


def test_tolerance_zero_keeps_exactly_coincident_poles_and_exactly_repeated_lines():
    m = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(0, 0)),
                   Joint("R", ("b", "c"), point=(0.4, 0.8)), Joint("R", ("c", "d"), point=(2.1, 1.3)),
                   Joint("R", ("d", "f"), point=(2.5, 0))], motion="planar")
    p = instant_centres(m, tol=0.0).pole("f", "b")                    # the two pins are the same point exactly
    assert p.source == "coincident" and _h(p) == [0, 0, 1]
    # x is joined to f by a and b with all four pins on the x-axis (the same line twice, exactly (0, 1, 0)),
    # and by c, pinned at (5, 5) and (4, 3): P(f, x) is where the line y = 2 x - 5 meets y = 0, (2.5, 0)
    m = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "x"), point=(1, 0)),
                   Joint("R", ("x", "b"), point=(2, 0)), Joint("R", ("b", "f"), point=(3, 0)),
                   Joint("R", ("f", "c"), point=(5, 5)), Joint("R", ("c", "x"), point=(4, 3))], motion="planar")
    assert m.bodies[:4] == ["f", "a", "x", "b"]                          # so b's repeated line comes before c's
    for tol in (1e-9, 0.0):
        r = instant_centres(m, tol=tol)
        p = r.pole("f", "x")
        assert p.source == "three-centre" and np.allclose(p.xy, [2.5, 0], atol=1e-12), tol
        assert p.via == ((("f", "a"), ("a", "x")), (("f", "c"), ("c", "x"))), tol
        assert r.undetermined == [], tol


def test_lines_through_close_poles_are_still_told_apart():
    # a four-bar with a crank and a rocker of length 1e-3: each line joins two poles 1e-3 apart, and the lines
    # x = 0 and y = x - 2.5 meet at (0, -2.5), where the velocities put P(f, c) too
    d = 1e-3
    m = Mechanism([Joint("R", ("f", "k"), point=(0, 0)), Joint("R", ("k", "c"), point=(0, d)),
                   Joint("R", ("c", "r"), point=(2.5 + d, d)), Joint("R", ("r", "f"), point=(2.5, 0))],
                  motion="planar")
    r = instant_centres(m)
    assert r.undetermined == [] and r.violations == []
    assert np.allclose(r.pole("f", "c").xy, [0, -2.5], atol=1e-9)
    assert same_point(velocity_poles(m)[frozenset(("f", "c"))], [0, -2.5, 1])


def test_violation_and_collinear_cut_offs_are_inclusive():
    m = shaky_truss(offset=0.3)
    r = instant_centres(m)
    i, j, k, det = max(r.violations, key=lambda v: abs(v[3]))
    assert abs(det) == pytest.approx(0.0791847569, rel=1e-6)
    at = instant_centres(m, tol=abs(det))                  # a determinant equal to tol is not a violation
    assert sorted(at.poles) == sorted(r.poles) and all(np.array_equal(at.poles[x].h, r.poles[x].h) for x in r.poles)
    assert (i, j, k) not in [v[:3] for v in at.violations]
    assert (i, j, k) in [v[:3] for v in instant_centres(m, tol=abs(det) * (1 - 1e-9)).violations]
    assert r.collinear(i, j, k, tol=abs(r._det(i, j, k)))
    assert not r.collinear(i, j, k, tol=abs(r._det(i, j, k)) * (1 - 1e-9))


def test_body_twists_are_floats_for_exact_rates():
    from fractions import Fraction

    T = body_twists(build("planar four-bar"), [Fraction(1), Fraction(0), Fraction(0), Fraction(0)])
    assert all(t.dtype == float for t in T.values()) and T["crank"].tolist() == [1, 0, 0]


def test_velocity_poles_forward_rtol_to_the_rank():
    m = shaky_truss(offset=1e-3)                            # rigid at the default rtol, shaky at 1e-5
    with pytest.raises(MechanismError, match="cannot move at first order"):
        velocity_poles(m)
    v = velocity_poles(m, rtol=1e-5)
    assert same_point(v[frozenset(("0", "1"))], [*shaky_truss().joints[0].point, 1])   # body 1 turns about P10


def _near_one_piece(eps, s):
    # crank pin B at (0.5, eps) almost on the frame line A D: coupler and rocker then nearly turn as one;
    # moved by (3, 2) so that every moving body's twist has velocity components at the origin
    P = [(0, 0), (0.5, eps), (1.5, 1.2), (2.5, 0)]
    P = [(s * (x + 3), s * (y + 2)) for x, y in P]
    return Mechanism([Joint("R", ("f", "k"), point=P[0]), Joint("R", ("k", "c"), point=P[1]),
                      Joint("R", ("c", "r"), point=P[2]), Joint("R", ("r", "f"), point=P[3])], motion="planar")


@pytest.mark.parametrize("s", [1.0, 100.0])
def test_velocity_poles_zero_relative_twist_cut_off_is_relative_and_scale_free(s):
    """The relative twist (w, vx, vy) counts as zero when |(w, vx/L, vy/L)| <= rtol * the largest such norm of a
    body's twist; the ratio of the coupler-rocker pair is the same at every size of the mechanism."""
    exact = velocity_poles(_near_one_piece(0.0, s))           # A, B, D collinear: c and r turn together about D
    assert exact[frozenset(("c", "r"))] is None and same_point(exact[frozenset(("f", "c"))], [5.5 * s, 2 * s, 1])
    m = _near_one_piece(1e-4, s)
    from mobilitylab.analysis.instantaneous import instantaneous_mobility

    L = m.length_scale()
    assert L == pytest.approx(1.4073521239 * s, rel=1e-9)
    T = body_twists(m, instantaneous_mobility(m).motions[:, 0])
    w = np.array([1, 1 / L, 1 / L])
    ratio = np.linalg.norm((T["c"] - T["r"]) * w) / max(np.linalg.norm(t * w) for t in T.values())
    assert ratio == pytest.approx(1.5336530e-4, rel=1e-6)        # the same at s = 1 and s = 100
    for rtol in (1e-3, 1.001 * ratio, 1e-5):                     # the rank stays 3 over this range
        assert instantaneous_mobility(m, rtol=rtol).mobility == 1
    assert velocity_poles(m, rtol=ratio * 1.001)[frozenset(("c", "r"))] is None
    assert velocity_poles(m, rtol=ratio)[frozenset(("c", "r"))] is None             # the cut-off is inclusive
    near = velocity_poles(m, rtol=ratio * 0.999)[frozenset(("c", "r"))]
    assert same_point(near, [*m.joints[2].point, 1])                              # P(c, r) is the pin C
