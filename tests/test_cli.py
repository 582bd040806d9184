"""The command line: reports, JSON, --only, clean errors with exit status 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from mobilitylab.cli import main
from mobilitylab.core.io import dumps
from mobilitylab.mechanisms.catalogue import build, entries

ROOT = Path(__file__).resolve().parents[1]
KEYS = ["bodies", "joints", "sum_f", "loops", "topology", "grubler", "generic", "rigid_subsystems",
        "instantaneous", "defect", "idle", "finite"]


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mobilitylab", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)


def test_example_file_report_and_json():
    p = run_cli("analyze", "examples/planar_fourbar.json")
    assert p.returncode == 0 and "Grübler" in p.stdout
    j = json.loads(run_cli("analyze", "examples/planar_fourbar.json", "--json").stdout)
    for key in KEYS:
        assert key in j
    assert (j["bodies"], j["joints"], j["grubler"], j["generic"], j["instantaneous"], j["defect"]) == (4, 4, 1, 1, 1, 0)


@pytest.mark.parametrize("name", ["planar four-bar as spatial", "two systems sharing the fixed body",
                                  "five lines through one point", "Stewart platform (SPS legs)",
                                  "revolute loop", "serial arm (tree)"])
def test_known_results_through_the_command_line(name, tmp_path, capsys):
    f = tmp_path / "m.json"
    f.write_text(dumps(build(name)))
    assert main(["analyze", str(f), "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    for key, value in entries()[name].expected.items():
        if key in j and j[key] is not None:
            assert j[key] == value, key


def test_only_skips_the_rank(tmp_path, capsys):
    f = tmp_path / "m.json"
    f.write_text(dumps(build("two systems sharing the fixed body")))
    assert main(["analyze", str(f), "--json", "--only", "grubler,generic"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["generic"] == 1 and j["instantaneous"] is None and j["finite"] is None


@pytest.mark.parametrize("content, message", [
    ('{"joints": [', "malformed JSON at line 1"),
    ('{"joints": [{"type": "Q", "bodies": ["a", "b"]}]}', "joint #1: unknown joint type 'Q'"),
    ('{"joints": [{"name": "A", "type": "R", "bodies": ["a", "b"], "point": [0, 0, 0], "axis": [0, 0, 0]}]}',
     "joint 'A' (#1): field 'axis' must not be the zero vector"),
    ('{"joints": [{"type": "S", "bodies": ["a", "b"]}, {"type": "S", "bodies": ["c", "d"]}]}', "disconnected"),
])
def test_bad_input_one_line_exit_2_no_traceback(tmp_path, content, message):
    f = tmp_path / "bad.json"
    f.write_text(content)
    p = run_cli("analyze", str(f))
    assert p.returncode == 2
    assert message in p.stderr
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1


def test_bad_options_exit_2(tmp_path):
    f = tmp_path / "m.json"
    f.write_text(dumps(build("planar four-bar")))
    for args in (["--only", "nonsense"], ["--rtol", "2"]):
        p = run_cli("analyze", str(f), *args)
        assert p.returncode == 2 and "Traceback" not in p.stderr
    assert run_cli("analyze", str(f) + ".missing").returncode == 2
