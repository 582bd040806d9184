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
