"""analyze(): keys, counts without geometry, the report."""

from __future__ import annotations

import json

from mobilitylab.analysis.report import analyze, report
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build


def test_result_is_json_ready():
    r = analyze(build("parallelogram with a redundant link"))
    json.dumps(r)
    assert r["defect"] == 1 and r["self_stresses"] and r["dependent_constraints"]


def test_without_geometry_only_counts():
    m = Mechanism([Joint("R", (f"b{i}", f"b{(i + 1) % 4}")) for i in range(4)], motion="planar")
    r = analyze(m)
    assert r["grubler"] == 1 and r["generic"] == 1 and r["instantaneous"] is None
    assert any("no geometry" in n for n in r["notes"])


def test_report_mentions_rigid_subsystems():
    text = report(analyze(build("two systems sharing the fixed body")))
    assert "rigid subsystem: 0, a, b, c" in text


def test_report_says_why_finite_is_unavailable():
    text = report(analyze(build("five-point contact")))
    assert "finite (local) mobility:" in text and "unavailable" in text
