"""analyze() of mobilitylab.analysis.report: what it runs, what it forwards, what it leaves out.

(``tests/test_analysis.py`` checks the keys and the report text.)
"""

from __future__ import annotations

import json

import pytest
from test_instantaneous_tolerance import ABOVE, triangle

from mobilitylab.analysis.finite import finite_mobility
from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.analysis.report import ANALYSES, analyze
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build


@pytest.mark.parametrize("only", [None, ["instantaneous", "finite"], ["finite"], ["defect", "finite"]])
def test_rtol_is_forwarded_to_every_geometric_analysis(only):
    """The nearly straight triangle is rigid at rtol 1e-9 and shaky at 1e-7: analyze must say both."""
    m = triangle(ABOVE)
    strict = analyze(m, only=only)
    loose = analyze(m, only=only, rtol=1e-7)
    assert strict["rtol"] == 1e-9 and loose["rtol"] == 1e-7
    f_strict, f_loose = finite_mobility(m), finite_mobility(m, rtol=1e-7)
    assert f_strict.verdict != f_loose.verdict            # the premise: the answer depends on rtol
    assert (strict["finite"], strict["verdict"]) == (f_strict.mobility, f_strict.verdict) == (0, "rigid")
    assert (loose["finite"], loose["verdict"]) == (f_loose.mobility, f_loose.verdict)
    if only == ["finite"]:
        assert strict["instantaneous"] is None and loose["instantaneous"] is None
    else:
        assert (strict["instantaneous"], strict["defect"], strict["rank"]) == (0, 0, 3)
        assert (loose["instantaneous"], loose["defect"], loose["rank"]) == (1, 1, 2)
        assert loose["dependent_constraints"] == instantaneous_mobility(m, rtol=1e-7).dependent_rows
        assert len(loose["dependent_constraints"]) == 1 and strict["dependent_constraints"] == []


def test_rtol_is_forwarded_to_the_idle_count():
    from test_instantaneous_tolerance import spin

    assert analyze(spin(1e-8), only=["idle"])["idle"] == 0
    loose = analyze(spin(1e-8), only=["idle"], rtol=1e-6)
    assert loose["idle"] == 1 and loose["idle_bodies"] == {"b": 1}


def test_only_runs_what_is_asked():
    m = build("parallelogram with a redundant link")
    full = analyze(m)
    assert set(full) >= {"grubler", "generic", "instantaneous", "idle", "finite"}
    assert set(ANALYSES) == {"counts", "grubler", "generic", "instantaneous", "idle", "finite"}
    counts = analyze(m, only=["counts"])
    for key in ("grubler", "generic", "rigid_subsystems", "instantaneous", "defect", "idle", "finite", "verdict"):
        assert counts[key] is None, key
    assert (counts["bodies"], counts["joints"], counts["sum_f"]) == (full["bodies"], full["joints"], full["sum_f"])
    g = analyze(m, only=["grubler"])
    assert g["grubler"] == full["grubler"] and g["generic"] is None and g["instantaneous"] is None
    d = analyze(m, only=["defect"])
    assert d["defect"] == full["defect"] == 1 and d["instantaneous"] == full["instantaneous"]
    assert d["finite"] is None and d["idle"] is None
    i = analyze(m, only=["idle"])
    assert i["idle"] == full["idle"] and i["instantaneous"] is None


def test_unknown_analysis_is_named():
    with pytest.raises(MechanismError, match="unknown analysis 'rank'"):
        analyze(build("planar four-bar"), only=["grubler", "rank"])


def test_without_geometry_the_note_says_so_and_counts_stay():
    m = Mechanism([Joint("R", (f"b{i}", f"b{(i + 1) % 4}")) for i in range(4)], motion="planar")
    r = analyze(m, only=["grubler", "finite"])
    assert r["grubler"] == 1 and r["finite"] is None and r["verdict"] is None
    assert r["notes"] == ["no geometry (or not for every joint): only the counts are given"]
    assert analyze(m, only=["grubler", "generic"])["notes"] == []


def test_self_stresses_are_json_ready_and_drop_zero_joints():
    """The parallelogram with a redundant link carries one self-stress; its wrenches are lists."""
    r = analyze(build("parallelogram with a redundant link"))
    json.dumps(r)
    (stress,) = r["self_stresses"]
    assert stress and all(isinstance(v, list) and len(v) == 3 for v in stress.values())
    assert max(abs(x) for v in stress.values() for x in v) == pytest.approx(1.0)
    # the straight triangle's stress is a pure tension along x: the y force is dropped to 0 by rounding
    loose = analyze(triangle(ABOVE), rtol=1e-7, only=["instantaneous"])
    for fx, fy, _ in loose["self_stresses"][0].values():
        assert abs(fx) == 1.0 and fy == 0.0


KEYS = {"name", "motion", "ground", "bodies", "joints", "sum_f", "loops", "topology", "grubler", "generic",
        "generic_method", "rigid_subsystems", "instantaneous", "defect", "rank", "dependent_constraints",
        "self_stresses", "idle", "idle_bodies", "finite", "finite_idle", "finite_without_idle", "verdict",
        "finite_evidence", "rtol", "notes"}


def test_every_key_is_always_there():
    m = build("planar four-bar")
    counts = analyze(m, only=["counts"])
    assert set(counts) == KEYS
    assert all(counts[k] is None for k in KEYS - {"name", "motion", "ground", "bodies", "joints", "sum_f",
                                                 "loops", "topology", "rtol", "notes"})
    assert set(analyze(m)) == KEYS


@pytest.mark.parametrize("only", [["instantaneous"], ["idle"], ["finite"], ["defect"]])
def test_each_geometric_analysis_needs_the_geometry(only):
    m = Mechanism([Joint("R", (f"b{i}", f"b{(i + 1) % 4}")) for i in range(4)], motion="planar")
    r = analyze(m, only=only)
    assert r["notes"] == ["no geometry (or not for every joint): only the counts are given"]
    assert r["instantaneous"] is None and r["idle"] is None and r["finite"] is None


def test_finite_idle_counts():
    """Stewart platform with SPS legs: 12 finite freedoms, 6 of them idle leg spins (Sect. 4.2.5)."""
    r = analyze(build("Stewart platform (SPS legs)"), only=["finite"])
    assert (r["finite"], r["finite_idle"], r["finite_without_idle"], r["verdict"]) == (12, 6, 6, "mobile")
    assert r["finite_evidence"]["argument"] == "constant rank (implicit function theorem)"
