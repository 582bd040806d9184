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
