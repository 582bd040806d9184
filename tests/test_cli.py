"""The command line: the headline, reports, JSON, --only, catalogue, examples, draw, clean errors (exit 2)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from mobilitylab.analysis.report import analyze
from mobilitylab.cli import main
from mobilitylab.core.io import dumps
from mobilitylab.mechanisms import examples
from mobilitylab.mechanisms.catalogue import build, entries

ROOT = Path(__file__).resolve().parents[1]
KEYS = ["bodies", "joints", "sum_f", "loops", "topology", "grubler", "generic", "rigid_subsystems",
        "instantaneous", "defect", "idle", "finite"]


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mobilitylab", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)


def test_example_file_report_and_json():
    fourbar = str(examples.path("planar_fourbar.json"))
    p = run_cli("analyze", fourbar)
    assert p.returncode == 0 and "Grübler count (no defect)" in p.stdout
    j = json.loads(run_cli("analyze", fourbar, "--json").stdout)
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
    expected = entries()[name].expected
    assert expected
    for key, value in expected.items():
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


@pytest.mark.parametrize("name", list(entries()))
def test_headline_states_F_and_which_mobility(name, tmp_path, capsys):
    """`catalogue show NAME > file.json`, then `analyze file.json`: the first line is `F = ...`, with
    the finite mobility where it is known, else the instantaneous one, and it says which."""
    assert main(["catalogue", "show", name]) == 0
    f = tmp_path / "m.json"
    f.write_text(capsys.readouterr().out)
    assert main(["analyze", str(f), "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert main(["analyze", str(f)]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    if j["finite"] is not None:
        assert first.startswith(f"F = {j['finite']} (finite mobility: "), first
    else:
        assert j["instantaneous"] is not None
        assert first.startswith(f"F = {j['instantaneous']} (instantaneous (first-order) mobility; "), first
        assert "finite mobility unavailable" in first
    if j["defect"]:
        assert f"Grübler says {j['grubler']}, the defect d = {j['defect']} comes from" in first, first
        loops = {row.split(" (")[0] for row in j["dependent_constraints"]}
        for loop in loops:
            assert loop.split()[1] in first
    else:
        assert "Grübler's count is right" in first
    if j["idle"]:
        assert f"{j['idle']} idle freedom" in first
        for group in j["idle_bodies"]:
            assert group in first
        if j["finite_without_idle"] is not None:
            assert f", {j['finite_without_idle']} without " in first
    else:
        assert "idle" not in first
    if j["verdict"] and j["verdict"].startswith("shaky"):
        k = j["instantaneous"] - j["finite"]
        assert f"shaky, {k} first-order motion" in first and "not extend" in first
    # the file written by `catalogue show` gives what the catalogue's builder gives
    direct = analyze(build(name))
    for key in ("bodies", "joints", "grubler", "generic", "instantaneous", "defect", "idle", "finite"):
        assert j[key] == direct[key], key


def test_headline_without_geometry_uses_the_generic_count(tmp_path, capsys):
    f = tmp_path / "m.json"
    f.write_text(json.dumps({"motion": "planar", "joints": [
        {"type": "R", "bodies": [f"b{i}", f"b{(i + 1) % 4}"]} for i in range(4)]}))
    assert main(["analyze", str(f)]) == 0
    assert capsys.readouterr().out.splitlines()[0].startswith("F = 1 (generic count; no geometry given")


def test_analyse_is_accepted_and_the_usage_names_what_was_typed(tmp_path):
    f = tmp_path / "m.json"
    f.write_text(dumps(build("planar four-bar")))
    british, american = run_cli("analyse", str(f)), run_cli("analyze", str(f))
    assert british.returncode == 0 and british.stdout == american.stdout
    for word in ("analyse", "analyze"):
        p = run_cli(word)
        assert p.returncode == 2 and p.stderr.startswith(f"usage: python -m mobilitylab {word} ")


def test_catalogue_lists_every_mechanism_with_its_counts(capsys):
    assert main(["catalogue"]) == 0
    out = capsys.readouterr().out
    for name in entries():
        assert name in out
    assert main(["catalogue", "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    assert sorted(rows) == sorted(entries())
    for name, entry in entries().items():
        for key, value in entry.expected.items():
            if key in rows[name]:
                assert rows[name][key] == value, (name, key)
    line = [ln for ln in out.splitlines() if ln.startswith("planar four-bar as spatial ")][0]
    assert line.split()[-5:] == ["-2", "0", "1", "0", "1"]


def test_catalogue_show_unknown_name_is_one_line(capsys):
    assert main(["catalogue", "show", "Benett linkage"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("mobilitylab: error: no mechanism named 'Benett linkage' in the catalogue; "
                          "did you mean 'Bennett linkage'") and len(err.splitlines()) == 1


def test_examples_command_copies_a_shipped_file(tmp_path, capsys):
    assert main(["examples"]) == 0
    listing = capsys.readouterr().out
    assert all(n in listing for n in examples.names())
    assert main(["examples", "spatial_rssr"]) == 0
    copy = tmp_path / "rssr.json"
    copy.write_text(capsys.readouterr().out)
    assert copy.read_text() == examples.read_text("spatial_rssr.json")
    assert main(["examples", "nope"]) == 2 and "no example file 'nope'" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["planar four-bar", "Stephenson six-bar", "Bennett linkage",
                                  "spherical four-bar", "Stewart platform (SPS legs)", "five-point contact"])
def test_draw_writes_a_picture(name, tmp_path):
    f = tmp_path / "m.json"
    f.write_text(dumps(build(name)))
    out = tmp_path / "picture.svg"
    p = run_cli("draw", str(f), "-o", str(out))
    assert p.returncode == 0, p.stderr
    svg = out.read_text()
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    # planar ones are sketched in the plane, the others in 3-D (an Axes3D has a z axis)
    assert ("zaxis" in svg or "z" in svg) if build(name).motion != "planar" else "<svg" in svg
    assert p.stdout.strip() == f"wrote {out}"


def test_draw_picks_the_planar_sketch_or_3d(tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.figure

    seen = []
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", lambda fig, *a, **k: seen.append(fig.axes[0].name))
    for name in ("planar four-bar", "spherical four-bar"):
        f = tmp_path / "m.json"
        f.write_text(dumps(build(name)))
        assert main(["draw", str(f), "-o", str(tmp_path / "x.png")]) == 0
    assert seen == ["rectilinear", "3d"]


def test_draw_bad_output_is_one_line(tmp_path):
    f = tmp_path / "m.json"
    f.write_text(dumps(build("planar four-bar")))
    p = run_cli("draw", str(f), "-o", str(tmp_path / "x.txt"))
    assert p.returncode == 2 and "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1


def test_analyze_imports_no_plotting_library(tmp_path):
    f = tmp_path / "m.json"
    f.write_text(dumps(build("planar four-bar")))
    code = ("import sys; from mobilitylab.cli import main; main(['analyze', sys.argv[1]]); "
            "print(sorted(m for m in ('matplotlib', 'trimesh', 'IPython') if m in sys.modules))")
    p = subprocess.run([sys.executable, "-c", code, str(f)], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert p.returncode == 0 and p.stdout.strip().endswith("[]"), p.stdout + p.stderr
