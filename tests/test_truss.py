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
from mobilitylab.mechanisms.truss import shaky_p36, shaky_truss, truss_poles


def test_book_counts():
    m = shaky_truss()
    assert (m.n, m.m) == (7, 9)                      # "n = 7 bodies ... m = 9 revolute joints"
    assert grubler_of(m) == 0                        # (4.2): F = d
    assert grubler_of(shaky_truss(rod6=False)) == 1  # Fig. 4.4b: F = 1
    r = instantaneous_mobility(m)
    assert (r.mobility, r.defect) == (1, 1)
    r = instantaneous_mobility(shaky_truss(offset=0.3))
    assert (r.mobility, r.defect) == (0, 0)


def test_p13_on_rod6_line():
    P = truss_poles()
    p13 = P["P13"][:2] / P["P13"][2]
    p16, p36 = np.array([1.4, 0.8]), shaky_p36()
    d1, d2 = p36 - p16, p13 - p16
    assert abs(d1[0] * d2[1] - d1[1] * d2[0]) < 1e-12
    # and the same pole by the general construction on the truss without rod 6
    q = instant_centres(shaky_truss(rod6=False)).pole("1", "3")
    assert np.allclose(q.xy, p13)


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
        assert fr.mechanisms - fr.self_stresses == fr.maxwell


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
    """With the load of pair (a, b) acting on b, every body is in equilibrium."""
    m = shaky_truss()
    s = instantaneous_mobility(m).self_stresses[0]
    for body in ["1", "3", "6", "4"]:
        total = np.zeros(3)
        for p in m.pairs:
            if len(m.joints[p.index].bodies) > 2:
                continue                       # label shared by two pairs
            if p.b == body:
                total += s[p.label]
            elif p.a == body:
                total -= s[p.label]
        if body == "4":
            continue                           # rod 4 touches the shared pin
        assert np.allclose(total, 0, atol=1e-9), body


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
