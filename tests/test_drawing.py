"""Tests of mobilitylab.viz.planar: what is drawn, where, and the errors."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from mobilitylab.analysis.generic import generic_mobility
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build
from mobilitylab.viz.planar import artists, draw_planar_mechanism, joint_positions

PLANAR = ["planar four-bar", "two systems sharing the fixed body", "Stephenson six-bar",
          "parallelogram with a redundant link"]


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def slider_crank() -> Mechanism:
    return Mechanism([
        Joint("R", ("frame", "crank"), name="A", point=(0, 0)),
        Joint("R", ("crank", "rod", "arm"), name="B", point=(1, 1)),     # a pin shared by three bodies
        Joint("R", ("rod", "slider"), point=(3, 0)),
        Joint("P", ("slider", "frame"), axis=(1, 0)),
        Joint("slot", ("arm", "frame"), point=(0.5, 2), axis=(1, 1))], motion="planar", name="test")


@pytest.mark.parametrize("name", PLANAR)
def test_one_pin_per_distinct_point_and_a_body_per_moving_body(name):
    m = build(name)
    ax = draw_planar_mechanism(m)
    points = {tuple(np.round(j.point, 9)) for j in m.joints}
    assert len(artists(ax, "pin")) == len(points)
    drawn = {a.get_gid().split(":", 1)[1] for a in artists(ax, "body") + artists(ax, "stub")}
    assert drawn == set(m.bodies) - {m.ground}
    assert ax.get_aspect() == 1.0


def test_pin_centres_are_the_file_points():
    m = build("planar four-bar")
    ax = draw_planar_mechanism(m)
    centres = sorted(tuple(np.round(c.center, 9)) for c in artists(ax, "pin"))
    assert centres == sorted(tuple(map(float, j.point)) for j in m.joints)


def test_fixed_body_is_hatched_at_each_of_its_points():
    m = build("planar four-bar")
    ax = draw_planar_mechanism(m)
    hatched = [a for a in artists(ax, "ground") if getattr(a, "get_hatch", lambda: None)()]
    assert len(hatched) == 2          # pivots A and D
    assert not artists(ax, f"body:{m.ground}")


def test_shared_pin_is_drawn_once_and_attaches_all_its_bodies():
    m = slider_crank()
    ax = draw_planar_mechanism(m)
    centres = [tuple(np.round(c.center, 9)) for c in artists(ax, "pin")]
    assert centres.count((1.0, 1.0)) == 1
    assert len(centres) == len(set(centres)) == 4     # A, B, rod-slider, slot pin
    # rod, crank and arm all end at the shared pin
    for body in ("crank", "rod", "arm"):
        (line,) = artists(ax, f"body:{body}")
        xy = np.column_stack([line.get_xdata(), line.get_ydata()])
        assert np.any(np.all(np.isclose(xy, (1.0, 1.0)), axis=1)), body


def test_prismatic_and_slot_symbols_and_single_point_stub():
    m = slider_crank()
    ax = draw_planar_mechanism(m)
    assert artists(ax, "slider") and artists(ax, "slot")
    # the slider has one joint point (its pin with the rod); the prismatic joint sits there
    assert np.allclose(joint_positions(m)[3], (3.0, 0.0))
    (stub,) = artists(ax, "stub:slider")
    xs, ys = stub.get_xdata(), stub.get_ydata()
    assert (xs[0], ys[0]) == (3.0, 0.0)
    assert np.hypot(xs[1] - xs[0], ys[1] - ys[0]) > 0      # a real, short segment


def test_prismatic_between_two_moving_bodies_sits_between_them():
    m = Mechanism([Joint("R", ("frame", "a"), point=(0, 0)),
                   Joint("R", ("frame", "b"), point=(4, 0)),
                   Joint("P", ("a", "b"), axis=(1, 0))], motion="planar")
    assert np.allclose(joint_positions(m)[2], (2.0, 0.0))


def test_ternary_link_is_a_plate_and_collinear_one_a_bar():
    ax = draw_planar_mechanism(build("Stephenson six-bar"))
    (plate,) = artists(ax, "body:l1")
    assert plate.get_xy().shape[0] >= 3 and hasattr(plate, "get_closed")
    ax = draw_planar_mechanism(build("parallelogram with a redundant link"))
    (top,) = artists(ax, "body:top")           # B, F, C are collinear
    assert np.allclose(sorted(top.get_xdata()), [0.6, 2.6])


def test_highlight_shades_groups_with_a_legend():
    m = build("two systems sharing the fixed body")
    groups = generic_mobility(m).rigid_subsystems
    ax = draw_planar_mechanism(m, highlight=groups)
    legend = ax.get_legend()
    assert legend is not None
    assert [t.get_text() for t in legend.get_texts()] == ["0, a, b, c"]
    shaded = {a.get_gid() for a in ax.patches + ax.lines if a.get_gid()}
    assert "shade:a" in shaded and "shade:c" in shaded
    assert "shade:d" not in shaded                # the four-bar part is not highlighted
    (plate,) = artists(ax, "body:b")              # b is ternary: a shaded plate
    assert plate.get_facecolor()[:3] != matplotlib.colors.to_rgb("0.85")


def test_two_groups_get_distinct_colours():
    m = build("two systems sharing the fixed body")
    ax = draw_planar_mechanism(m, highlight=[["a"], ["d", "e"]])
    handles = ax.get_legend().legend_handles
    assert len(handles) == 2 and handles[0].get_facecolor() != handles[1].get_facecolor()


def test_labels_can_be_switched_off():
    ax = draw_planar_mechanism(build("planar four-bar"), labels=False)
    assert not artists(ax, "label")
    ax = draw_planar_mechanism(build("planar four-bar"), labels=True)
    assert {t.get_text() for t in artists(ax, "label")} >= {"crank", "coupler", "rocker", "A"}


def test_draws_into_given_axes():
    fig, ax = plt.subplots()
    assert draw_planar_mechanism(build("planar four-bar"), ax) is ax


def test_errors():
    with pytest.raises(MechanismError, match="only planar"):
        draw_planar_mechanism(build("planar four-bar as spatial"))
    with pytest.raises(MechanismError, match="not a body"):
        draw_planar_mechanism(build("planar four-bar"), highlight=[["nope"]])
    no_geometry = Mechanism([Joint("R", ("a", "b")), Joint("R", ("b", "c"))], motion="planar")
    with pytest.raises(MechanismError, match=r"joint #1: field 'point'"):
        draw_planar_mechanism(no_geometry)
    twists = Mechanism([Joint("twists", ("a", "b"), twists=[[1, 0, 0]])], motion="planar")
    with pytest.raises(MechanismError, match="cannot be drawn"):
        draw_planar_mechanism(twists)
