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


# The report text, from hand-made result dicts (each expected line written out from the documented format:
# these tests need no analysis, so a change to the wording, a branch or a plural is caught in milliseconds).

from mobilitylab.analysis.report import _and, _idle_words, _plural, _why, evidence_line, headline, report  # noqa: E402


def _result(**changes):
    """A result dict with every key of analyze(), all analyses missing, then ``changes``."""
    r = {k: None for k in KEYS}
    r.update(name="", motion="planar", ground="g", bodies=4, joints=4, sum_f=4, loops=1, topology="single loop",
             rtol=1e-9, notes=[])
    r.update(changes)
    return r


def test_plural_and_and():
    assert [_plural(k, "freedom") for k in (0, 1, 2)] == ["0 freedoms", "1 freedom", "2 freedoms"]
    assert _and(["a"]) == "a"
    assert _and(["a", "b"]) == "a and b"
    assert _and(["1", "3", "12"]) == "1, 3 and 12"


ROW1 = "loop 1 (closed by A): omega_z"
ROW3 = "loop 3 (closed by C): v_x"
ROW12 = "loop 12 (closed by D): v_y"


@pytest.mark.parametrize("changes, expected", [
    ({}, ""),
    ({"defect": 0}, ""),                                             # no Grübler count: nothing to compare
    ({"grubler": 1}, "Grübler says 1"),
    ({"grubler": 1, "generic": 1}, "Grübler says 1"),
    ({"grubler": 1, "generic": 2}, "Grübler says 1, generic geometry of these joints gives 2"),
    ({"grubler": 1, "generic": 2, "defect": 0}, "Grübler's count is right: no dependent constraints"),
    ({"grubler": -2, "defect": 3}, "Grübler says -2, the defect d = 3 (dependent constraints not listed)"),
    ({"grubler": -1, "defect": 2, "dependent_constraints": [ROW1, "loop 1 (closed by A): v_x"]},
     "Grübler says -1, the defect d = 2 comes from 2 dependent constraints in loop 1"),
    ({"grubler": -1, "defect": 1, "dependent_constraints": [ROW3]},
     "Grübler says -1, the defect d = 1 comes from 1 dependent constraint in loop 3"),
    ({"grubler": 0, "defect": 4, "dependent_constraints": [ROW1, ROW3, ROW12, ROW3]},
     "Grübler says 0, the defect d = 4 comes from 4 dependent constraints in loops 1, 3 and 12"),
    ({"grubler": 0, "defect": 2, "dependent_constraints": [ROW12, ROW1]},
     "Grübler says 0, the defect d = 2 comes from 2 dependent constraints in loops 12 and 1"),
    ({"grubler": 0, "defect": 1, "dependent_constraints": ["joint A: omega_z"]},       # a row of no loop
     "Grübler says 0, the defect d = 1 comes from 1 dependent constraint"),
    ({"grubler": 0, "defect": 1, "dependent_constraints": ["joint A: see loop 2"]},    # 'loop' not at the start
     "Grübler says 0, the defect d = 1 comes from 1 dependent constraint"),
    ({"grubler": -2, "defect": 3, "dependent_constraints": [ROW3]},
     "Grübler says -2, the defect d = 3 comes from 1 dependent constraint in loop 3 and 2 dependent constraints "
     "within joints (their freedom exceeds the nominal f)"),
    ({"grubler": 0, "defect": 1, "dependent_constraints": []},
     "Grübler says 0, the defect d = 1 comes from 1 dependent constraint within joints (their freedom exceeds "
     "the nominal f)"),
])
def test_why(changes, expected):
    assert _why(_result(**changes)) == expected


@pytest.mark.parametrize("changes, expected", [
    ({}, ""),
    ({"idle": 0, "idle_bodies": {"b": 1}, "finite_without_idle": 1}, ""),
    ({"idle": 1, "idle_bodies": {"b": 1}, "finite_without_idle": 3, "finite": 4},
     "1 idle freedom (b turns alone), 3 without it"),
    ({"idle": 2, "idle_bodies": {"b": 1, "c": 1}, "finite_without_idle": 0, "finite": 2},
     "2 idle freedoms (b and c each turn alone), 0 without them"),
    ({"idle": 2, "idle_bodies": {"b-c": 2}, "finite_without_idle": 1, "finite": 3},
     "2 idle freedoms (b-c turns alone), 1 without them"),
    ({"idle": 2, "instantaneous": 5}, "2 idle freedoms, 3 without them"),          # from the rank count
    ({"idle": 1, "idle_bodies": {}, "instantaneous": 5}, "1 idle freedom, 4 without it"),
    ({"idle": 1, "instantaneous": 5, "finite": 4}, "1 idle freedom"),          # finite known, without-idle not
    ({"idle": 1}, "1 idle freedom"),
])
def test_idle_words(changes, expected):
    assert _idle_words(_result(**changes)) == expected


@pytest.mark.parametrize("changes, expected", [
    ({"grubler": 1}, "F = 1 (Grübler count only)"),
    ({"grubler": 1, "generic": 1, "defect": None},
     "F = 1 (generic count; no geometry given, so no rank or finite analysis)"),
    ({"grubler": 1, "generic": 2},
     "F = 2 (generic count; no geometry given, so no rank or finite analysis; Grübler says 1, generic geometry "
     "of these joints gives 2)"),
    ({"grubler": 0, "generic": 0, "instantaneous": 1, "defect": 1, "dependent_constraints": [ROW3], "finite": 0,
      "verdict": "shaky (second-order test)"},
     "F = 0 (finite mobility: shaky, 1 first-order motion that does not extend; Grübler says 0, the defect "
     "d = 1 comes from 1 dependent constraint in loop 3)"),
    ({"grubler": 0, "instantaneous": 3, "defect": 0, "finite": 1, "verdict": "shaky"},
     "F = 1 (finite mobility: shaky, 2 first-order motions that do not extend; Grübler's count is right: no "
     "dependent constraints)"),
    ({"instantaneous": 2, "finite": 1, "verdict": "shaky"},
     "F = 1 (finite mobility: shaky, 1 first-order motion that does not extend)"),
    ({"instantaneous": 1, "finite": 1, "verdict": "shaky (x)"}, "F = 1 (finite mobility: shaky)"),
    ({"finite": 1, "verdict": "shaky (x)"}, "F = 1 (finite mobility: shaky)"),
    ({"instantaneous": 2, "finite": 1, "verdict": "singular (rank drops)"},
     "F = 1 (finite mobility: singular, the rank changes here: 2 first-order, 1 finite)"),
    ({"finite": 1, "verdict": "singular (rank drops)"}, "F = 1 (finite mobility: singular)"),
    ({"instantaneous": 1, "finite": 1, "verdict": "mobile (constant rank)"}, "F = 1 (finite mobility: mobile)"),
    ({"instantaneous": 1, "finite": 1, "verdict": "mobile"}, "F = 1 (finite mobility: mobile)"),
    ({"finite": 0, "verdict": "rigid"}, "F = 0 (finite mobility: rigid)"),
    ({"finite": 2}, "F = 2 (finite mobility: finite)"),
    ({"finite": 0, "instantaneous": 0, "verdict": ""}, "F = 0 (finite mobility: finite)"),
    ({"instantaneous": 2, "verdict": "unavailable: the system is too large; split it"},
     "F = 2 (instantaneous (first-order) mobility; finite mobility unavailable: the system is too large)"),
    ({"instantaneous": 2, "verdict": "too large (x)"},
     "F = 2 (instantaneous (first-order) mobility; finite mobility unavailable: too large (x))"),
    ({"instantaneous": 2, "generic": 5}, "F = 2 (instantaneous (first-order) mobility; finite mobility "
                                         "unavailable: not computed)"),
    ({"grubler": 1, "defect": 0, "instantaneous": 2, "idle": 1, "finite": 2, "finite_without_idle": 1,
      "verdict": "mobile"},
     "F = 2 (finite mobility: mobile; 1 idle freedom, 1 without it; Grübler's count is right: no dependent "
     "constraints)"),
])
def test_headline(changes, expected):
    assert headline(_result(**changes)) == expected


def test_report_of_a_full_result():
    r = _result(name="test rig", motion="spatial", ground="frame", bodies=5, joints=6, sum_f=8, loops=2,
                topology="two loops", grubler=-4, generic=0, generic_method="pebble game (Tay)",
                rigid_subsystems=[["frame", "a"], ["b", "c", "d"]], instantaneous=2, defect=6,
                dependent_constraints=[ROW1, ROW3], idle=1, idle_bodies={"d": 1}, finite=2, finite_idle=1,
                finite_without_idle=1, verdict="mobile",
                finite_evidence={"argument": "constant rank (implicit function theorem)"},
                notes=["first note", "second note"])
    assert report(r).splitlines() == [
        "F = 2 (finite mobility: mobile; 1 idle freedom (d turns alone), 1 without it; Grübler says -4, the "
        "defect d = 6 comes from 2 dependent constraints in loops 1 and 3 and 4 dependent constraints within "
        "joints (their freedom exceeds the nominal f))",
        "test rig (spatial, fixed body 'frame')",
        "  bodies n = 5, joints m = 6, sum of joint freedoms = 8",
        "  loops = m - n + 1 = 2 (two loops)",
        "  Grübler count (no defect):               -4",
        "  generic count (rigid subsystems merged): 0",
        "    generic method: pebble game (Tay)",
        "    rigid subsystem: frame, a",
        "    rigid subsystem: b, c, d",
        "  instantaneous mobility (rank):           2",
        "  defect d (rank count - Grübler count):   6",
        "    dependent constraints:",
        f"      {ROW1}",
        f"      {ROW3}",
        "  idle freedoms:                           1",
        "    d: 1",
        "  finite (local) mobility:                 2 (mobile; 1 without the 1 idle)",
        "    evidence: constant rank (implicit function theorem)",
        "  note: first note",
        "  note: second note",
    ]


def test_report_of_counts_only_and_of_an_unavailable_finite_mobility():
    assert report(_result(grubler=1, notes=["no geometry"])).splitlines() == [
        "F = 1 (Grübler count only)",
        "mechanism (planar, fixed body 'g')",
        "  bodies n = 4, joints m = 4, sum of joint freedoms = 4",
        "  loops = m - n + 1 = 1 (single loop)",
        "  Grübler count (no defect):               1",
        "  note: no geometry",
    ]
    text = report(_result(grubler=0, defect=0, instantaneous=0, idle=0, finite=0, finite_idle=0,
                          finite_without_idle=0, verdict="rigid", dependent_constraints=[], idle_bodies={},
                          rigid_subsystems=[], generic_method=""))
    assert text.splitlines()[4:] == [
        "  Grübler count (no defect):               0",
        "  instantaneous mobility (rank):           0",
        "  defect d (rank count - Grübler count):   0",
        "  idle freedoms:                           0",
        "  finite (local) mobility:                 0 (rigid)",
    ]
    text = report(_result(instantaneous=2, verdict="unavailable: too large"))
    assert text.splitlines()[-1] == "  finite (local) mobility:                 unavailable: too large"


@pytest.mark.parametrize("evidence, expected", [
    ({"argument": "traced arc", "length": 0.0812345, "steps": 12, "largest_residual": 3.4e-15},
     "traced arc: length 0.0812, steps 12, largest residual 3e-15"),
    ({"argument": "prestress stability", "smallest_eigenvalue": 0.123456},
     "prestress stability: smallest eigenvalue 0.123 of the stress form"),
    ({"argument": "second order", "branches": [1, 2]}, "second order (2 branch(es) found)"),
    ({"argument": "loop parts", "parts": [1, 2, 3], "free_joint_freedoms": 4},
     "loop parts (3 loop part(s) and 4 free joint freedom(s))"),
    ({"argument": "x", "branches": [], "parts": [1], "free_joint_freedoms": 0, "reason": "because"},
     "x (0 branch(es) found; 1 loop part(s) and 0 free joint freedom(s); because)"),
    ({"argument": "constant rank", "reason": "rank 3 all round"}, "constant rank (rank 3 all round)"),
    ({"argument": "constant rank"}, "constant rank"),
    ({"reason": "no argument"}, " (no argument)"),
    ({}, ""),
])
def test_evidence_line(evidence, expected):
    assert evidence_line(evidence) == expected


def test_plain_evidence_is_json_ready():
    import numpy as np

    from mobilitylab.analysis.report import _plain_evidence

    plain = _plain_evidence({"a": np.float64(0.5), "b": [np.int64(2), (np.bool_(True), np.array([1.0, 2.0]))],
                             "c": {"d": np.array([[1, 2]])}, "e": "text"})
    assert plain == {"a": 0.5, "b": [2, [True, [1.0, 2.0]]], "c": {"d": [[1, 2]]}, "e": "text"}
    assert type(plain["a"]) is float and type(plain["b"][0]) is int and type(plain["b"][1][0]) is bool
    assert json.loads(json.dumps(plain)) == plain


def test_self_stresses_not_computed_are_noted(monkeypatch):
    """A system too large for the self-stresses (instantaneous gives None): analyze says so and gives None."""
    import dataclasses

    import mobilitylab.analysis.instantaneous as inst

    real = inst.instantaneous_mobility
    monkeypatch.setattr(inst, "instantaneous_mobility",
                        lambda *a, **k: dataclasses.replace(real(*a, **k), self_stresses=None))
    r = analyze(build("parallelogram with a redundant link"), only=["instantaneous"])
    assert r["self_stresses"] is None and r["defect"] == 1
    assert r["notes"] == ["self-stresses not computed (system too large)"]


def test_idle_freedoms_of_the_sps_platform_by_name():
    r = analyze(build("Stewart platform (SPS legs)"), only=["idle"])
    assert r["idle"] == 6 and r["instantaneous"] is None and r["finite"] is None
    assert sum(r["idle_bodies"].values()) == 6 and len(r["idle_bodies"]) == 6


def test_unknown_analysis_message_in_full():
    with pytest.raises(MechanismError) as err:
        analyze(build("planar four-bar"), only=["rank"])
    assert str(err.value) == ("unknown analysis 'rank' in --only (choose from counts, grubler, generic, "
                              "instantaneous, idle, finite)")


def test_self_stresses_keep_twelve_digits():
    """The shaky truss carries one self-stress with forces of many sizes: analyze gives them to 1e-12."""
    from mobilitylab.mechanisms.truss import shaky_truss

    m = shaky_truss()
    (raw,) = instantaneous_mobility(m).self_stresses
    (given,) = analyze(m, only=["instantaneous"])["self_stresses"]
    assert set(given) <= set(raw)
    for key, v in raw.items():
        if key in given:
            assert max(abs(a - b) for a, b in zip(given[key], v)) <= 5e-13, key
        else:
            assert max(abs(x) for x in v) <= 1e-9, key              # a joint that carries nothing is left out
    assert any(abs(x) not in (0.0, 1.0) for v in given.values() for x in v)     # not all zeros and ones
