"""Tests of mobilitylab.mechanisms.truss: the shaky truss of Sect. 4.2.2 and Maxwell's count."""

import json
import subprocess
import sys

import numpy as np
import pytest

from mobilitylab.analysis.framework import (
    Framework,
    framework_from_mechanism,
    framework_mobility,
    maxwell_count,
    rigidity_matrix,
    rod_forces,
)
from mobilitylab.analysis.grubler import grubler_of
from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.analysis.poles import instant_centres
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.io import dumps
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build
from mobilitylab.mechanisms.truss import TRUSS_P36_X, TRUSS_POINTS, shaky_truss, truss_poles


def test_book_counts():
    m = shaky_truss()
    assert (m.n, m.m) == (7, 9)                      # "n = 7 bodies ... m = 9 revolute joints"
    assert grubler_of(m) == 0                        # (4.2): F = d
    assert grubler_of(shaky_truss(rod6=False)) == 1  # Fig. 4.4b: F = 1
    r = instantaneous_mobility(m)
    assert (r.mobility, r.defect) == (1, 1)
    r = instantaneous_mobility(shaky_truss(offset=0.3))
    assert (r.mobility, r.defect) == (0, 0)


def _p13_from_velocities() -> np.ndarray:
    """P13 of the truss without rod 6 from its motion, not from lines: bodies 1 and 3 turn about
    P10 and P30 with rates w1, w3, so their common point has w1 (p - P10) = w3 (p - P30)."""
    m = shaky_truss(rod6=False)
    r = instantaneous_mobility(m)
    assert r.mobility == 1
    q = r.motions[:, 0]
    rate = {m.pairs[k].label: q[c] for c, (k, _) in enumerate(r.system.columns) if not m.pairs[k].shared}
    w1, w3 = rate["joint 'P10' (#1)"], rate["joint 'P30' (#3)"]
    P10, P30 = np.array(TRUSS_POINTS["P10"]), np.array(TRUSS_POINTS["P30"])
    return (w1 * P10 - w3 * P30) / (w1 - w3)


def test_p13_on_rod6_line():
    """The book's shakiness condition with P13 found independently of the construction that placed P36."""
    p13 = _p13_from_velocities()
    P = truss_poles()
    assert np.allclose(p13, P["P13"][:2] / P["P13"][2], rtol=1e-9)          # the three-centre construction
    assert np.allclose(instant_centres(shaky_truss(rod6=False)).pole("1", "3").xy, p13, rtol=1e-9)
    p16 = np.array(TRUSS_POINTS["P16"])
    p36 = np.array(shaky_truss().joints[-1].point)
    assert p36[0] == TRUSS_P36_X
    d1, d2 = p36 - p16, p13 - p16
    assert abs(d1[0] * d2[1] - d1[1] * d2[0]) < 1e-9 * np.linalg.norm(d1) * np.linalg.norm(d2)
    # moved off the line, P36 is no longer collinear, and the truss is rigid
    q36 = np.array(shaky_truss(offset=0.3).joints[-1].point)
    d1 = q36 - p16
    assert abs(d1[0] * d2[1] - d1[1] * d2[0]) == pytest.approx(0.3 * np.linalg.norm(d2), rel=1e-9)


def test_p13_by_hand():
    """P13 lies on the ground line P10 P30 (y = 0), at x = -3.789, worked by hand from TRUSS_POINTS:
    P12 = (y = -x/5.2) meets (y = x + 1) = (-0.8387, 0.1613); P23 = (slope 5/24 through P20) meets
    (slope -1/2.2 through P245) = (8.1268, 0.6514);
    the line P12 P23 (slope 0.05467) meets y = 0 at x = -0.8387 - 0.1613 / 0.05467 = -3.789."""
    assert np.allclose(_p13_from_velocities(), [-3.789, 0.0], atol=5e-4)


def test_small_offsets_still_rigid():
    for off in (1e-3, -0.05, 0.3):
        assert instantaneous_mobility(shaky_truss(offset=off)).mobility == 0


def test_maxwell_equals_grubler():
    for m in [shaky_truss(), shaky_truss(rod6=False), shaky_truss(offset=0.3), build("planar four-bar"),
              build("Stephenson six-bar"), build("two systems sharing the fixed body")]:
        fw = framework_from_mechanism(m)
        assert maxwell_count(fw) == grubler_of(m), m.name
        fr = framework_mobility(fw)
        r = instantaneous_mobility(m)
        assert fr.mechanisms == r.mobility and fr.self_stresses == r.rows - r.rank, m.name
        # Maxwell's count by hand (2 j - 3 - b), against the loop-matrix ranks (Maxwell-Calladine)
        j, b = fw.nodes.shape[0], len(fw.bars)
        assert fr.maxwell == 2 * j - 3 - b == r.mobility - (r.rows - r.rank), m.name


def test_truss_counts():
    fw = framework_from_mechanism(shaky_truss())
    assert (fw.nodes.shape[0], len(fw.bars)) == (8, 13)
    assert maxwell_count(pins=3, bars=3) == 0 and maxwell_count(pins=5, bars=7) == 0
    with pytest.raises(MechanismError, match="needs a framework"):
        maxwell_count()


def test_self_stress_rod_forces_agree_with_framework():
    m = shaky_truss()
    r = instantaneous_mobility(m)
    assert len(r.self_stresses) == 1
    forces = rod_forces(m, r.self_stresses[0])
    assert set(forces) == {"2", "4", "5", "6"}
    fw = framework_from_mechanism(m)
    fr = framework_mobility(fw)
    bar = {b: fr.stresses[0][k] for k, b in enumerate(fw.bar_bodies) if b in forces}
    ratio = forces["6"] / bar["6"]
    for rod in forces:
        assert np.isclose(forces[rod], ratio * bar[rod], rtol=1e-8), rod
    assert all(abs(f) > 1e-3 for f in forces.values())


def test_self_stress_is_in_equilibrium():
    """With the load of pair (a, b) acting on b, every moving body is in equilibrium (shared pin included)."""
    m = shaky_truss()
    s = instantaneous_mobility(m).self_stresses[0]
    assert set(s) == {p.key for p in m.pairs}
    for body in ["1", "2", "3", "4", "5", "6"]:
        total = np.zeros(3)
        touching = 0
        for p in m.pairs:
            if p.b == body:
                total += s[p.key]
                touching += 1
            elif p.a == body:
                total -= s[p.key]
                touching += 1
        assert touching >= 2, body
        assert np.allclose(total, 0, atol=1e-9), body
    # and the stress is not zero: the rods 2, 4, 5, 6 carry it
    assert max(np.max(np.abs(v)) for v in s.values()) == pytest.approx(1.0)


def test_framework_rejects():
    with pytest.raises(MechanismError, match="planar"):
        framework_from_mechanism(build("Bennett linkage"))
    m = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("P", ("a", "b"), axis=(1, 0)),
                   Joint("R", ("b", "f"), point=(1, 1))], motion="planar")
    with pytest.raises(MechanismError, match="only revolute"):
        framework_from_mechanism(m)
    with pytest.raises(MechanismError, match="collinear"):
        framework_from_mechanism(build("parallelogram with a redundant link"))
    with pytest.raises(MechanismError, match="missing"):
        shaky_truss(points={"P10": (0, 0)})


def test_triangle_framework():
    F = Framework(np.array([[0, 0], [1, 0], [0, 1.0]]), list("abc"), [(0, 1), (1, 2), (0, 2)], ["t"] * 3)
    r = framework_mobility(F)
    assert (r.mechanisms, r.self_stresses) == (0, 0)
    F = Framework(np.array([[0, 0], [1, 0], [2, 0.0]]), list("abc"), [(0, 1), (1, 2), (0, 2)], ["t"] * 3)
    r = framework_mobility(F)                  # collinear: shaky
    assert (r.mechanisms, r.self_stresses) == (1, 1)


def test_cli_json_finite(tmp_path):
    path = tmp_path / "truss.json"
    path.write_text(dumps(shaky_truss()))
    out = subprocess.run([sys.executable, "-m", "mobilitylab", "analyze", str(path), "--json"],
                         capture_output=True, text=True, check=True)
    r = json.loads(out.stdout)
    assert (r["grubler"], r["instantaneous"], r["defect"], r["finite"]) == (0, 1, 1, 0)
    assert "shaky" in r["verdict"]


# Maxwell's count with supports, the bracing, the rigidity matrix and rod forces by hand, every error message.

def _collinear_pair():
    """Two rods on one line, pinned to the frame at both ends: shaky, with one self-stress."""
    return Mechanism([Joint("R", ("f", "r1"), name="A", point=(0, 0)), Joint("R", ("r1", "r2"), name="B", point=(1, 0)),
                      Joint("R", ("r2", "f"), name="C", point=(2, 0))], motion="planar")


def test_maxwell_count_by_hand():
    assert maxwell_count(pins=4, bars=5, supports=3) == 0
    assert maxwell_count(pins=4, bars=4, supports=3) == 1
    assert maxwell_count(pins=4, bars=4, supports=4) == 0
    assert maxwell_count(pins=4, bars=6) == -1
    F = Framework(np.zeros((5, 2)), list("abcde"), [(0, 1)] * 3, ["x"] * 3)
    assert maxwell_count(F) == 4 and maxwell_count(F, pins=100, bars=0) == 4     # the framework's counts win
    with pytest.raises(MechanismError, match="^maxwell_count needs a framework, or pins and bars$"):
        maxwell_count(pins=3)
    with pytest.raises(MechanismError, match="needs a framework"):
        maxwell_count(bars=3)


def test_rigidity_matrix_and_collinear_self_stress_by_hand():
    F = Framework(np.array([[0, 0], [2, 0], [4, 0.0]]), list("abc"), [(0, 1), (1, 2), (0, 2)], ["t"] * 3)
    assert rigidity_matrix(F).tolist() == [[-2, 0, 2, 0, 0, 0], [0, 0, -2, 0, 2, 0], [-4, 0, 0, 0, 4, 0]]
    r = framework_mobility(F)
    assert (r.maxwell, r.rank, r.mechanisms, r.self_stresses) == (0, 2, 1, 1)
    # equilibrium of the middle node: the two short bars carry equal forces, the long one the opposite
    (s,) = r.stresses
    assert np.allclose(s * np.sign(s[0]), [1, 1, -1])
    F = Framework(np.array([[0, 0], [1, 0], [0, 1.0]]), list("abc"), [(0, 1), (1, 2), (0, 2)], ["t"] * 3)
    r = framework_mobility(F)
    assert (r.rank, r.mechanisms, r.self_stresses, r.stresses) == (3, 0, 0, [])


def test_framework_rank_is_relative_to_the_size():
    for scale in (1e-4, 1.0, 1e4):
        F = Framework(scale * np.array([[0, 0], [1, 0], [2, 1e-7]]), list("abc"), [(0, 1), (1, 2), (0, 2)], ["t"] * 3)
        assert framework_mobility(F).mechanisms == 0, scale                       # 1e-7 off the line: rigid
        assert framework_mobility(F, rtol=1e-6).mechanisms == 1, scale            # ...unless rtol is loose
        F = Framework(scale * np.array([[0, 0], [1, 0], [2, 1e-12]]), list("abc"), [(0, 1), (1, 2), (0, 2)],
                      ["t"] * 3)
        assert framework_mobility(F).mechanisms == 1, scale                       # 1e-12 off: shaky


def test_framework_of_a_mechanism_by_hand():
    fw = framework_from_mechanism(build("planar four-bar"))
    assert fw.node_names == ["A", "B", "C", "D"]
    assert fw.nodes.tolist() == [[0, 0], [0.4, 0.8], [2.1, 1.3], [2.5, 0]]
    assert sorted(zip(fw.bar_bodies, fw.bars)) == [("coupler", (1, 2)), ("crank", (0, 1)), ("frame", (0, 3)),
                                                   ("rocker", (2, 3))]
    unnamed = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(1, 0)),
                         Joint("R", ("b", "f"), point=(0, 1))], motion="planar")
    assert framework_from_mechanism(unnamed).node_names == ["#1", "#2", "#3"]


def test_bracing_of_a_body_with_four_and_five_pins():
    from mobilitylab.analysis.framework import _bracing

    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    bars = _bracing(square)
    assert len(bars) == 5 and len(set(map(frozenset, bars))) == 5
    F = Framework(square, list("abcd"), bars, ["b"] * 5)
    assert framework_mobility(F).mechanisms == 0                                   # braced rigidly
    # the largest triangle of a thin kite is the one with the far corner
    kite = np.array([[0, 0], [10, 0], [5, 0.1], [5, 3.0]])
    assert set(map(frozenset, _bracing(kite)[:3])) == {frozenset((0, 1)), frozenset((1, 3)), frozenset((0, 3))}
    five = np.array([[0, 0], [4, 0], [4, 3], [0, 3], [2, 1.0]])
    bars = _bracing(five)
    assert len(bars) == 7 and framework_mobility(Framework(five, list("abcde"), bars, ["b"] * 7)).mechanisms == 0
    assert _bracing(np.array([[0, 0], [1, 0.0]])) == [(0, 1)]


@pytest.mark.parametrize("offset, collinear", [(0.5e-9, True), (2e-9, False)])
def test_collinear_pins_tolerance_is_relative(offset, collinear):
    for size in (1.0, 1e3):
        # a frame body with three pins: (0, 0), (size, 0) and one near the middle of that line
        m = Mechanism([Joint("R", ("f", "a"), name="A", point=(0, 0)),
                       Joint("R", ("a", "b"), name="B", point=(0.3 * size, size)),
                       Joint("R", ("b", "f"), name="C", point=(size, 0)),
                       Joint("R", ("f", "c"), name="D", point=(0.5 * size, offset * size)),
                       Joint("R", ("c", "a"), name="E", point=(0.2 * size, 0.5 * size))], motion="planar")
        if collinear:
            with pytest.raises(MechanismError) as err:
                framework_from_mechanism(m)
            assert str(err.value) == ("body 'f': its 3 pins are collinear, so bars between them cannot brace it "
                                      "(the truss would be flexible where the body is not)")
        else:
            assert len(framework_from_mechanism(m).bars) == 3 + 3 + 1 + 1        # f: 3, a: 3, b: 1, c: 1


def test_framework_messages():
    m = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("P", ("a", "b"), name="S", axis=(1, 0)),
                   Joint("R", ("b", "f"), point=(1, 1))], motion="planar")
    with pytest.raises(MechanismError, match="^joint 'S': a truss has only revolute pins with a 'point'$"):
        framework_from_mechanism(m)
    bare = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "b")),
                      Joint("R", ("b", "f"), point=(1, 0))], motion="planar")
    with pytest.raises(MechanismError, match="^joint 2: a truss has only revolute pins with a 'point'$"):
        framework_from_mechanism(bare)
    dangling = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(1, 0)),
                          Joint("R", ("b", "f"), point=(0, 1)), Joint("R", ("b", "tip"), point=(2, 2))],
                         motion="planar")
    with pytest.raises(MechanismError, match="^body 'tip' has 1 pin\\(s\\); a truss member needs at least 2$"):
        framework_from_mechanism(dangling)
    with pytest.raises(MechanismError, match="^a truss needs a planar mechanism, this one is spatial$"):
        framework_from_mechanism(build("Bennett linkage"))


def test_rod_forces_of_a_hand_made_self_stress():
    """Both rods in tension T = 1: at A the frame pulls r1 towards -x, at B r1 pulls r2 towards -x, at C r2
    pulls the frame towards -x; the wrench of pair (a, b) is the load on b (moments about the origin are 0)."""
    m = _collinear_pair()
    stress = {"joint 'A' (#1)": np.array([-1.0, 0, 0]), "joint 'B' (#2)": np.array([-1.0, 0, 0]),
              "joint 'C' (#3)": np.array([-1.0, 0, 0])}
    assert rod_forces(m, stress) == {"r1": 1.0, "r2": 1.0}
    assert rod_forces(m, {k: -v for k, v in stress.items()}, rods=["r2"]) == {"r2": -1.0}       # compression
    # the rank analysis finds this stress (up to its sign)
    (s,) = instantaneous_mobility(m).self_stresses
    forces = rod_forces(m, s)
    assert np.allclose(np.abs(list(forces.values())), 1.0) and forces["r1"] == pytest.approx(forces["r2"])
    ternary = Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("a", "b"), point=(1, 0)),
                         Joint("R", ("b", "f"), point=(0, 1)), Joint("R", ("a", "c"), point=(1, 1)),
                         Joint("R", ("c", "f"), point=(2, 2))], motion="planar")
    with pytest.raises(MechanismError, match="^body 'a' is not a rod with two pins$"):
        rod_forces(ternary, {}, rods=["a"])
    assert set(rod_forces(ternary, {k: np.zeros(3) for k in ("joint #2", "joint #3", "joint #4", "joint #5")})) == {
        "b", "c"}                                      # by default the rods: two pins, not the fixed body
    # the rods of a shared pin at both ends cannot be read from a stress keyed by joint label
    shared = Mechanism([Joint("R", ("f", "a", "b"), name="P", point=(0, 0)),
                        Joint("R", ("a", "c", "d"), name="Q", point=(1, 0))], motion="planar")
    with pytest.raises(MechanismError, match="^rod 'a': both pins are shared by three or more bodies, so the "
                                             "self-stress \\(keyed by joint label\\) does not tell its pairs apart$"):
        rod_forces(shared, {}, rods=["a"])


# Tests written for the survivors of the mutation run of 2026-12-18: the pin-triangle areas, the bracing rule for
# each edge, the collinear-pin cut-off on both sides away from the origin, and a rod read at its pair's first body.

def test_area2_is_twice_the_triangle_area_by_hand():
    from mobilitylab.analysis.framework import _area2

    # shoelace: (4 - 1)(7 - 2) - (3 - 2)(3 - 1) = 15 - 2 = 13, whatever the order of the corners
    a, b, c = np.array([1.0, 2]), np.array([4.0, 3]), np.array([3.0, 7])
    assert _area2(a, b, c) == 13 and _area2(b, a, c) == 13 and _area2(c, b, a) == 13
    assert _area2(a, b, a + 2 * (b - a)) == 0                                    # collinear


@pytest.mark.parametrize("P, edge", [
    # the largest triangle is (0, 1, 2) each time; pin 3 makes twice-areas 13, 8, 12 with the edges 01, 12, 02
    ([[2, 6], [3, 0], [5, 5], [5, 1]], (0, 1)),
    ([[5, 2], [2, 6], [1, 1], [4, 4]], (1, 2)),                                  # 2, 12, 9
    ([[0, 0], [5, 2], [5, 4], [6, 3]], (0, 2)),                                  # 3, 2, 9
])
def test_a_further_pin_is_braced_to_the_edge_of_the_largest_triangle(P, edge):
    from mobilitylab.analysis.framework import _bracing

    bars = _bracing(np.array(P, float))
    assert bars == [(0, 1), (1, 2), (0, 2), (edge[0], 3), (edge[1], 3)]
    F = Framework(np.array(P, float), list("abcd"), bars, ["b"] * 5)
    assert framework_mobility(F).mechanisms == 0


@pytest.mark.parametrize("offset, collinear", [(1.1e-9, True), (1.15e-9, False)])
@pytest.mark.parametrize("shift", [(0.0, 0.0), (7.0, -3.0)])
def test_collinear_pin_cut_off_is_the_second_singular_value_of_the_spread(offset, collinear, shift):
    """Pins (0, 0), (s, 0) and (s/2, offset s), moved by shift s: the spread rows (s, 0), (s/2, offset s) have
    sigma_2 = offset s / sqrt(1.25) to 1e-9 relative, and the cut-off is 1e-9 s (the longest spread row), so the
    pins count as collinear up to offset = 1.118e-9."""
    for size in (1.0, 1e3):
        sx, sy = shift[0] * size, shift[1] * size
        m = Mechanism([Joint("R", ("f", "a"), name="A", point=(sx, sy)),
                       Joint("R", ("a", "b"), name="B", point=(0.3 * size + sx, size + sy)),
                       Joint("R", ("b", "f"), name="C", point=(size + sx, sy)),
                       Joint("R", ("f", "c"), name="D", point=(0.5 * size + sx, offset * size + sy)),
                       Joint("R", ("c", "a"), name="E", point=(0.2 * size + sx, 0.5 * size + sy))], motion="planar")
        if collinear:
            with pytest.raises(MechanismError, match="^body 'f': its 3 pins are collinear"):
                framework_from_mechanism(m)
        else:
            assert len(framework_from_mechanism(m).bars) == 8, (size, shift)


def test_collinear_pin_cut_off_is_inclusive():
    # spread rows (1, 0) and (0, d): the singular values are 1 and d exactly, the cut-off 1e-9 * 1
    def body(d):
        return Mechanism([Joint("R", ("f", "a"), point=(0, 0)), Joint("R", ("f", "b"), point=(1, 0)),
                          Joint("R", ("f", "c"), point=(0, d)), Joint("R", ("a", "b"), point=(2, 1)),
                          Joint("R", ("c", "a"), point=(-1, 1))], motion="planar")
    with pytest.raises(MechanismError, match="^body 'f': its 3 pins are collinear"):
        framework_from_mechanism(body(1e-9))
    assert len(framework_from_mechanism(body(1.01e-9)).bars) == 3 + 3 + 1 + 1      # f, a, b, c


def test_rod_forces_read_a_pair_whose_first_body_is_the_rod():
    """As the collinear pair, but joint A names (r1, f): its wrench is the load on f, +x for a tension T = 1."""
    m = Mechanism([Joint("R", ("r1", "f"), name="A", point=(0, 0)), Joint("R", ("r1", "r2"), name="B", point=(1, 0)),
                   Joint("R", ("r2", "f"), name="C", point=(2, 0))], motion="planar", ground="f")
    assert m.pairs[0].a == "r1" and m.pairs[0].b == "f"
    stress = {"joint 'A' (#1)": np.array([1.0, 0, 0]), "joint 'B' (#2)": np.array([-1.0, 0, 0]),
              "joint 'C' (#3)": np.array([-1.0, 0, 0])}
    assert rod_forces(m, stress) == {"r1": 1.0, "r2": 1.0}
    assert rod_forces(m, {k: -v for k, v in stress.items()}) == {"r1": -1.0, "r2": -1.0}
    (s,) = instantaneous_mobility(m).self_stresses
    forces = rod_forces(m, s)
    assert np.allclose(np.abs(list(forces.values())), 1.0) and forces["r1"] == pytest.approx(forces["r2"])
