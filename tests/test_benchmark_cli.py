"""The benchmark command lines: asking for help or a typo never runs (and never writes) a measurement."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _bench():
    spec = importlib.util.spec_from_file_location("bench_speed", ROOT / "benchmarks" / "bench_speed.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("argv", [["--help"], ["--bogus"], ["generic_framework_4"], ["--profile", "nope", "4"]])
def test_help_and_bad_arguments_exit_before_measuring(argv, monkeypatch):
    bench = _bench()
    ran = []
    monkeypatch.setattr(bench, "run", lambda **kw: ran.append(kw) or {})
    monkeypatch.setattr(bench, "profile", lambda *a: ran.append(a))
    with pytest.raises(SystemExit) as exit_:
        bench.main(argv)
    assert exit_.value.code == (0 if argv == ["--help"] else 2)
    assert ran == []


def test_the_record_names_are_those_of_the_recorded_results():
    bench = _bench()
    recorded = json.loads((ROOT / "mobilitylab" / "notebook" / "benchmark_results" / "speed.json").read_text())
    assert set(bench.RECORDS) == set(recorded["records"])


def test_named_records_are_passed_on(monkeypatch):
    bench = _bench()
    seen = []
    monkeypatch.setattr(bench, "run", lambda quick, only: seen.append((quick, only)) or {})
    assert bench.main(["--quick", "startup", "generic_framework_40"]) == 0
    assert seen == [(True, {"startup", "generic_framework_40"})]


@pytest.mark.parametrize("argv", [["--help"], ["--bogus"], ["scalling"]])
def test_the_benchmark_runner_exits_before_running_on_help_or_a_typo(argv, monkeypatch):
    spec = importlib.util.spec_from_file_location("bench_run", ROOT / "benchmarks" / "run.py")
    runner = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(runner)
    loaded = []
    monkeypatch.setattr(runner, "load", lambda name: loaded.append(name))
    with pytest.raises(SystemExit) as exit_:
        runner.main(argv)
    assert exit_.value.code == (0 if argv == ["--help"] else 2)
    assert loaded == []
