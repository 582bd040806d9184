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


def _mutation_runner():
    spec = importlib.util.spec_from_file_location("mutation_run", ROOT / "benchmarks" / "mutation" / "run.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_mutation_verdicts_survive_a_save_and_a_restore(tmp_path, monkeypatch):
    run = _mutation_runner()
    monkeypatch.setattr(run, "VERDICTS", tmp_path / "verdicts")
    monkeypatch.setattr(run, "_version", lambda: "3.10.0")
    stage, restored_stage = tmp_path / "stage", tmp_path / "again"
    prefix = "mobilitylab.core.checks."
    codes = {prefix + "x_f__mutmut_1": 1, prefix + "x_f__mutmut_2": 0, prefix + "x_f__mutmut_3": None,
             prefix + "xǁAǁg__mutmut_1": -24, prefix + "xǁAǁg__mutmut_2": 33}
    hashes = {"x_f": "abc", "xǁAǁg": "def"}
    meta = run._meta_path(stage, "core/checks.py")
    meta.parent.mkdir(parents=True)
    meta.write_text(json.dumps({"exit_code_by_key": codes, "hash_by_function_name": hashes}))
    assert run.save_verdicts(stage, "core/checks.py") == 4  # the mutant not run has no verdict
    saved = json.loads((tmp_path / "verdicts" / "core_checks.json").read_text(encoding="utf-8"))
    assert saved["exit_codes"] == {prefix + "x_f": [1, 0, None], prefix + "xǁAǁg": [-24, 33]}
    assert run.restore_verdicts(restored_stage, "core/checks.py") == (codes, hashes)
    back = json.loads(run._meta_path(restored_stage, "core/checks.py").read_text(encoding="utf-8"))
    assert back["exit_code_by_key"] == codes and back["hash_by_function_name"] == hashes
    assert run.restore_verdicts(tmp_path / "elsewhere", "core/io.py") == ({}, {})  # nothing kept for io


def test_collect_records_the_verdicts_an_interrupted_run_left_without_running_mutmut(tmp_path, monkeypatch):
    run = _mutation_runner()
    monkeypatch.setattr(run, "VERDICTS", tmp_path / "verdicts")
    monkeypatch.setattr(run, "HERE", tmp_path)
    monkeypatch.setattr(run, "_version", lambda: "3.10.0")
    monkeypatch.setattr(run.subprocess, "Popen", None)                  # nothing may be started
    prefix = "mobilitylab.core.checks.x_f__mutmut_"
    status = {prefix + "1": "killed", prefix + "2": "survived", prefix + "3": "not checked",
              prefix + "4": "timeout"}
    monkeypatch.setattr(run, "_results", lambda stage, env: status)
    stage = tmp_path / "work" / "core_checks"
    meta = run._meta_path(stage, "core/checks.py")
    meta.parent.mkdir(parents=True)
    meta.write_text(json.dumps({"exit_code_by_key": {prefix + "1": 1, prefix + "2": 0, prefix + "3": None,
                                                     prefix + "4": -24},
                                "hash_by_function_name": {"x_f": "abc"}}))
    r = run.run_module("core/checks.py", tmp_path / "work", 1, show=0, collect=True)
    assert (r["mutants"], r["killed"], r["survived"], r["timeouts"], r["not_checked"]) == (4, 2, 1, 1, 1)
    assert r["partial"] is True and r["score"] == round(2 / 3, 4) and r["mutmut_exit"] is None
    assert r["this_run"]["collected_from_an_interrupted_run"] is True and r["this_run"]["mutants_run"] == 3
    saved = json.loads((tmp_path / "verdicts" / "core_checks.json").read_text(encoding="utf-8"))
    assert saved["exit_codes"] == {"mobilitylab.core.checks.x_f": [1, 0, None, -24]}
    listed = (tmp_path / "survivors" / "core_checks.txt").read_text(encoding="utf-8")
    assert prefix + "2: survived" in listed and prefix + "1:" not in listed
    with pytest.raises(SystemExit, match="no verdicts of core/io.py"):
        run.run_module("core/io.py", tmp_path / "work", 1, collect=True)


def test_a_rerun_keeps_the_hand_written_fields_only_while_the_survivors_are_the_same():
    run = _mutation_runner()
    same = run.survivors_digest(["m.x_f__mutmut_2", "m.x_f__mutmut_1"])
    other = run.survivors_digest(["m.x_f__mutmut_1"])
    assert same == run.survivors_digest(["m.x_f__mutmut_1", "m.x_f__mutmut_2"]) and same != other
    previous = {"module": "mobilitylab/core/checks.py", "survived": 2, "survivors_digest": same, "equivalent": 2,
                "left": 0, "note": "examined", "runs": [{"date": "2026-12-22", "mutants_run": 81}]}

    def new(digest, merged=True):
        return {"module": "mobilitylab/core/checks.py", "date": "2026-12-23", "survived": 2, "survivors_digest": digest,
                "this_run": {"mutants_run": 5, "merged_with_earlier_runs": merged}}

    kept = run.merge_record(previous, new(same))
    assert (kept["equivalent"], kept["left"], kept["note"]) == (2, 0, "examined")
    assert [x["date"] for x in kept["runs"]] == ["2026-12-22", "2026-12-23"] and "this_run" not in kept
    dropped = run.merge_record(previous, new(other))          # as many survivors, but other ones
    assert not {"equivalent", "left", "note"} & dropped.keys() and len(dropped["runs"]) == 2
    fresh = run.merge_record(previous, new(same, merged=False))   # --fresh: the earlier runs are not merged
    assert not {"equivalent", "left", "note"} & fresh.keys() and [x["date"] for x in fresh["runs"]] == ["2026-12-23"]
