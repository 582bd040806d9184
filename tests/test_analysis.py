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


def test_generic_method_in_the_json_and_the_report():
    r = analyze(build("Stewart platform (SPS legs)"))
    assert r["generic_method"].startswith("exact rank mod p at random realisations (Schwartz-Zippel, error <= ")
    assert f"generic method: {r['generic_method']}" in report(r)
    assert analyze(build("planar four-bar"))["generic_method"] == "pebble game (Tay)"


def test_report_prints_one_line_of_evidence():
    text = report(analyze(build("Bennett linkage")))
    evidence = [line for line in text.splitlines() if line.strip().startswith("evidence:")]
    assert len(evidence) == 1 and "traced arc: length" in evidence[0]


def test_analyze_of_the_four_bar_from_the_command_line_loads_no_scipy():
    import subprocess
    import sys

    from mobilitylab.mechanisms.examples import path

    code = ("import sys; from mobilitylab.cli import main; rc = main(['analyze', sys.argv[1]]); "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'scipy'))")
    proc = subprocess.run([sys.executable, "-c", code, str(path("planar_fourbar"))], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "[]", proc.stdout[-300:]
