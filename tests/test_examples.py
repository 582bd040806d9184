"""Every shipped example file, analysed through the command line exactly as a reader would.

The files are package data (``mobilitylab/mechanisms/example_files``, read through
:mod:`mobilitylab.mechanisms.examples`). ``python -m mobilitylab analyze FILE --json`` for each good
one (key results asserted), and for each ``bad/*.json`` exit status 2 with one line naming the joint
and the field.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from mobilitylab.mechanisms import examples

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = examples.path("planar_fourbar.json").parent

# What each example must give (through the command line, --json).
EXPECTED: dict[str, dict] = {
    "planar_fourbar.json": {"motion": "planar", "bodies": 4, "joints": 4, "loops": 1, "grubler": 1,
                            "generic": 1, "instantaneous": 1, "defect": 0, "idle": 0, "finite": 1},
    "slider_crank.json": {"motion": "planar", "bodies": 4, "joints": 4, "loops": 1, "grubler": 1, "generic": 1,
                          "instantaneous": 1, "defect": 0, "idle": 0, "finite": 1},
    "watt_shared_pin.json": {"motion": "planar", "bodies": 6, "joints": 7, "loops": 2, "grubler": 1,
                             "generic": 1, "instantaneous": 1, "defect": 0, "finite": 1},
    "two_systems.json": {"motion": "planar", "bodies": 7, "joints": 9, "loops": 3, "grubler": 0,
                         "generic": 1, "instantaneous": 1, "defect": 1, "finite": 1,
                         "rigid_subsystems": [["0", "a", "b", "c"]]},
    "fourbar_parallel_axes.json": {"motion": "spatial", "bodies": 4, "joints": 4, "loops": 1, "grubler": -2,
                                   "generic": 0, "instantaneous": 1, "defect": 3, "finite": 1,
                                   "dependent_constraints": ["loop 1 (closed by joint 'C' (#3)): wx",
                                                             "loop 1 (closed by joint 'C' (#3)): wy",
                                                             "loop 1 (closed by joint 'C' (#3)): vz"]},
    "spherical_fourbar.json": {"motion": "spherical", "bodies": 4, "joints": 4, "loops": 1, "grubler": 1,
                               "generic": 1, "instantaneous": 1, "defect": 0, "finite": 1},
    "spatial_rssr.json": {"motion": "spatial", "bodies": 4, "joints": 4, "loops": 1, "sum_f": 8, "grubler": 2,
                          "generic": 2, "instantaneous": 2, "defect": 0, "idle": 1, "idle_bodies": {"coupler": 1},
                          "finite": 2},
    "five_point_contact.json": {"motion": "spatial", "bodies": 2, "joints": 1, "loops": 0, "sum_f": 1, "grubler": 1,
                                "instantaneous": 1, "defect": 0, "finite": None},   # point contacts: see verdict
}

# Bad files: the joint and the field the one-line message must name.
BAD: dict[str, tuple[str, str]] = {
    "unknown_field.json": ("joint 'B' (#2)", "'pont'"),
    "missing_axis.json": ("joint 'B' (#2)", "field 'axis'"),
    "wrong_dimension.json": ("joint 'C' (#3)", "field 'point' must have 2 coordinates"),
    "unknown_type.json": ("joint 'B' (#2)", "field 'type'"),
    "zero_axis.json": ("joint #2", "field 'axis' must not be the zero vector"),
    "one_body.json": ("joint 'B' (#2)", "field 'bodies'"),
    "line_without_direction.json": ("joint 'contacts' (#1)", "field 'lines[1]' is missing 'direction'"),
}


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mobilitylab", "analyze", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=120)


def test_every_example_file_has_expectations():
    assert sorted(p.name for p in EXAMPLES.glob("*.json")) == sorted(EXPECTED) == examples.names()
    assert sorted(p.name for p in (EXAMPLES / "bad").glob("*.json")) == sorted(BAD)
    assert examples.names(bad=True) == [f"bad/{n}" for n in sorted(BAD)]


def test_the_examples_are_package_data():
    """The wheel ships them: pyproject.toml lists them as package data of mobilitylab.mechanisms."""
    import tomllib

    data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    patterns = data["tool"]["setuptools"]["package-data"]["mobilitylab.mechanisms"]
    rel = EXAMPLES.relative_to(ROOT / "mobilitylab" / "mechanisms").as_posix()
    assert f"{rel}/*.json" in patterns and f"{rel}/bad/*.json" in patterns


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_results(name):
    proc = run_cli(str(EXAMPLES / name), "--json")
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    result = json.loads(proc.stdout)
    for key, value in EXPECTED[name].items():
        assert result[key] == value, f"{name}: {key} = {result[key]!r}, expected {value!r}"
    if result["finite"] is None:
        assert result["verdict"].startswith("unavailable: 'lines'"), result["verdict"]
    # counts by hand for every file (not the definition loops = m - n + 1 again)
    assert {"bodies", "joints", "loops", "grubler", "defect"} <= set(EXPECTED[name]), name
    # the defect (mobility - Grübler) against a second method: the dependent rows named by QR
    assert result["defect"] == len(result["dependent_constraints"])


@pytest.mark.parametrize("name", ["planar_fourbar.json", "two_systems.json"])
def test_report_text_matches_json(name):
    text = run_cli(str(EXAMPLES / name)).stdout
    result = json.loads(run_cli(str(EXAMPLES / name), "--json").stdout)
    assert text.splitlines()[0].startswith(f"F = {result['finite']} (finite mobility: ")
    assert f"Grübler count (no defect):               {result['grubler']}\n" in text
    assert f"generic count (rigid subsystems merged): {result['generic']}\n" in text
    assert f"instantaneous mobility (rank):           {result['instantaneous']}\n" in text


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_examples_fail_with_one_line(name):
    proc = run_cli(str(EXAMPLES / "bad" / name), "--json")
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    joint, field = BAD[name]
    assert lines[0].startswith("mobilitylab: error: ")
    assert joint in lines[0] and field in lines[0], lines[0]


def test_every_planar_example_can_be_drawn():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mobilitylab.core.io import load
    from mobilitylab.viz.planar import artists, draw_planar_mechanism

    planar = [name for name, exp in EXPECTED.items() if exp["motion"] == "planar"]
    assert len(planar) == 4
    for name in planar:
        m = load(EXAMPLES / name)
        ax = draw_planar_mechanism(m)
        assert artists(ax, "pin"), name
        plt.close(ax.figure)
