"""Mutation testing of the core and analysis layers with mutmut 3, one module at a time.

Each module is mutated alone and checked only by its own fast unit tests (the
tests that mirror it; no notebooks, no browser tests, no doctests), in a
staging copy of the repository under ``--work`` (default
``/tmp/mobilitylab-mutation``), so nothing is written into the checkout but the
records under ``benchmarks/mutation/`` (scores, verdicts, survivors).

    python benchmarks/mutation/run.py core/linalg.py analysis/grubler.py   # some modules
    python benchmarks/mutation/run.py --all                                   # every module below
    python benchmarks/mutation/run.py --list
    python benchmarks/mutation/run.py core/io.py --mutants 'mobilitylab.core.io.x_loads*'   # a part
    python benchmarks/mutation/run.py core/io.py --survivors    # after new tests: the survivors again
    python benchmarks/mutation/run.py core/io.py --collect      # record what an interrupted run left in --work

Every mutant's verdict is kept in ``benchmarks/mutation/verdicts/<module>.json`` and
restored before a run, so a plain run resumes an interrupted one and runs only the
mutants of functions changed since; ``--mutants`` and ``--survivors`` run those mutants
again, ``--fresh`` ignores the kept verdicts, ``--minutes`` stops a run and keeps what was
judged.  The score counts every mutant (those never run are "not checked" and make the
run partial).

One mutant runs at a time by default (``--jobs N`` for more): the machine is shared.

Needs ``pip install -r requirements-dev.txt`` (mutmut).  Scores go to
``benchmarks/mutation/scores.json`` (merged per module, with the date and the
mutmut version); the surviving mutants of each module are listed in
``benchmarks/mutation/survivors/<module>.txt`` for review.  The report with the
explanation of the survivors is ``benchmarks/mutation/README.md``.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import fnmatch
import json
import os
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent

#: the finite package's tests: every tests/test_finite*.py (the test writers add one file per module part)
FINITE_TESTS = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "tests").glob("test_finite*.py"))

#: module (under mobilitylab/) -> its own unit tests
MODULES: dict[str, list[str]] = {
    "core/linalg.py": ["tests/test_linalg.py", *(f"tests/test_instantaneous.py::test_{t}" for t in (  # its sparse tests
        "sparse_factor_rank_and_null_space_match_the_svd",
        "supernodes_merge_chains_of_the_elimination_tree_and_keep_the_results",
        "sparse_motions_that_contradict_the_rank_are_refused", "sparse_self_stresses_and_dependent_rows_are_right"))],
    "core/checks.py": ["tests/test_checks.py"],
    "core/kinematics.py": ["tests/test_kinematics.py"],
    "core/screws.py": ["tests/test_screws.py"],
    "core/joints.py": ["tests/test_joints.py", "tests/test_freedoms.py"],
    "core/model.py": ["tests/test_model.py", "tests/test_freedoms.py"],
    "core/io.py": ["tests/test_io.py", "tests/test_hostile_files.py"],
    "analysis/grubler.py": ["tests/test_grubler.py"],
    "analysis/generic.py": ["tests/test_generic.py", "tests/test_generic_laman.py",
                            *(t for t in ["tests/test_generic_modular.py", "tests/test_generic_pebble.py",
                                           "tests/test_generic_elimination.py"]
                              if (ROOT / t).exists())],
    "analysis/instantaneous.py": ["tests/test_instantaneous.py", "tests/test_instantaneous_tolerance.py",
                                  *(t for t in ["tests/test_instantaneous_equations.py",
                                                "tests/test_instantaneous_sparse_path.py"] if (ROOT / t).exists())],
    "analysis/report.py": ["tests/test_report.py", "tests/test_analysis.py", "tests/test_cli.py"],
    "analysis/framework.py": ["tests/test_truss.py"],
    "analysis/poles.py": ["tests/test_poles.py"],
    "analysis/finite/__init__.py": FINITE_TESTS,
    "analysis/finite/_batch.py": FINITE_TESTS,
    "analysis/finite/_decide.py": FINITE_TESTS,
    "analysis/finite/_model.py": FINITE_TESTS,
    "analysis/finite/_motion.py": FINITE_TESTS,
    "analysis/finite/_numerics.py": FINITE_TESTS,
    "analysis/finite/_second_order.py": FINITE_TESTS,
    "analysis/finite/_sparse.py": FINITE_TESTS,
}

PYPROJECT = """[tool.mutmut]
source_paths = ["mobilitylab/"]
only_mutate = ["mobilitylab/{module}"]
pytest_add_cli_args_test_selection = {tests}
pytest_add_cli_args = ["-p", "no:cacheprovider", "-p", "no:nbval", "-o", "addopts=", "-x", "-q"]
also_copy = ["conftest.py", "tests/"]
timeout_multiplier = {timeout_multiplier}
"""


def _mutmut() -> str:
    """The mutmut of this interpreter's environment (so the venv need not be activated), else the PATH's."""
    here = Path(sys.executable).with_name("mutmut")
    found = str(here) if here.exists() else shutil.which("mutmut")
    if found is None:
        raise SystemExit("mutmut is not installed: python -m pip install -r requirements-dev.txt")
    return found


def _stage(module: str, work: Path, timeout_multiplier: float = 5.0) -> Path:
    stage = work / module.replace("/", "_").removesuffix(".py")
    if stage.exists():
        shutil.rmtree(stage)
    stage.mkdir(parents=True)
    shutil.copytree(ROOT / "mobilitylab", stage / "mobilitylab",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    shutil.copytree(ROOT / "tests", stage / "tests", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy2(ROOT / "conftest.py", stage / "conftest.py")
    (stage / "pytest.ini").write_text("[pytest]\n")
    (stage / "pyproject.toml").write_text(PYPROJECT.format(
        module=module, tests=json.dumps(MODULES[module]), timeout_multiplier=float(timeout_multiplier)))
    return stage


def _results(stage: Path, env: dict) -> dict[str, str]:
    out = subprocess.run([_mutmut(), "results", "--all", "true"], cwd=stage, env=env, capture_output=True,
                         text=True)
    status: dict[str, str] = {}
    for line in out.stdout.splitlines():
        m = re.match(r"\s*(\S+): (.+)$", line)
        if m:
            status[m.group(1)] = m.group(2).strip()
    return status


VERDICTS = HERE / "verdicts"


def _meta_path(stage: Path, module: str) -> Path:
    """Where mutmut keeps the verdicts of ``module`` in a staging copy."""
    return stage / "mutants" / "mobilitylab" / (module + ".meta")


def _verdicts_file(module: str) -> Path:
    return VERDICTS / (module.replace("/", "_").removesuffix(".py") + ".json")


def save_verdicts(stage: Path, module: str) -> int:
    """Write the verdict of every mutant of ``module`` (and the hash of each function) to ``verdicts/``.

    mutmut's exit codes, one list per function in mutant order (``null``: not run). Returns the number
    of mutants with a verdict.
    """
    meta = json.loads(_meta_path(stage, module).read_text())
    by_function: dict[str, dict[int, int | None]] = {}
    for key, code in meta["exit_code_by_key"].items():
        function, _, number = key.rpartition("__mutmut_")
        by_function.setdefault(function, {})[int(number)] = code
    exit_codes = {f: [codes.get(i) for i in range(1, max(codes) + 1)] for f, codes in sorted(by_function.items())}
    VERDICTS.mkdir(exist_ok=True)

    def lines(d: dict) -> str:  # one function a line
        return ",\n".join(f" {json.dumps(k, ensure_ascii=False)}: {json.dumps(v, separators=(',', ':'))}"
                           for k, v in d.items())

    _verdicts_file(module).write_text(
        f'{{"module": "mobilitylab/{module}", "mutmut": "{_version()}",\n"hash_by_function_name": {{\n'
        f'{lines(dict(sorted(meta["hash_by_function_name"].items())))}\n}},\n"exit_codes": {{\n'
        f'{lines(exit_codes)}\n}}}}\n', encoding="utf-8")
    return sum(c is not None for codes in exit_codes.values() for c in codes)


def restore_verdicts(stage: Path, module: str) -> tuple[dict[str, int | None], dict[str, str]]:
    """Put the verdicts kept in ``verdicts/`` where mutmut reads them.

    mutmut keeps a verdict only for a function whose code (its hash) is unchanged, and runs
    the mutants of every changed or new function again; so a plain run resumes an
    interrupted one, and after an edit re-runs what the edit touched.  Returns the
    restored exit codes (by mutant name) and function hashes (empty if none are kept).
    """
    saved_file = _verdicts_file(module)
    if not saved_file.exists():
        return {}, {}
    saved = json.loads(saved_file.read_text(encoding="utf-8"))
    exit_codes = {f"{function}__mutmut_{i}": code for function, codes in saved["exit_codes"].items()
                  for i, code in enumerate(codes, start=1)}
    meta = _meta_path(stage, module)
    meta.parent.mkdir(parents=True, exist_ok=True)
    meta.write_text(json.dumps({"exit_code_by_key": exit_codes,
                                "hash_by_function_name": saved["hash_by_function_name"],
                                "durations_by_key": {}, "estimated_durations_by_key": {}}), encoding="utf-8")
    return exit_codes, saved["hash_by_function_name"]


SURVIVED = (0, 35)  # mutmut's exit codes of a survivor: tests passed, or "suspicious" (slower than expected)
NO_TESTS = (5, 33)  # no test reached the mutated function (run again by --survivors: new tests may reach it)


def run_module(module: str, work: Path, max_children: int, show: int = 40,
               mutants: list[str] | None = None, survivors_only: bool = False,
               timeout_multiplier: float = 5.0, fresh: bool = False, minutes: float | None = None,
               collect: bool = False) -> dict:
    """Stage ``module``, run mutmut on it, collect the verdicts.

    The verdicts kept in ``verdicts/`` are restored first (unless ``fresh``), so a plain
    run runs only the mutants without a verdict: those never run, and those of
    functions changed since.  ``mutants`` (names or globs) and ``survivors_only`` (the
    survivors in ``verdicts/``, and the mutants no test reached) run those mutants again, whatever their verdict.
    ``minutes`` stops the run after that long (SIGINT to mutmut); what was judged is kept.
    ``collect`` runs nothing: it records the verdicts of the staging copy a run left behind
    (a run whose recording was interrupted), as they are, without the kept ones merged.
    """
    if collect:
        stage = work / module.replace("/", "_").removesuffix(".py")
        if not _meta_path(stage, module).exists():
            raise SystemExit(f"no verdicts of {module} in {stage}")
        return _record(module, stage, show, {}, {}, [], False, _dt.datetime.now(_dt.timezone.utc), None,
                       timeout_multiplier, collected=True)
    stage = _stage(module, work, timeout_multiplier)
    saved, saved_hashes = ({}, {}) if fresh else restore_verdicts(stage, module)
    patterns = list(mutants or [])
    if survivors_only:
        if not saved:
            raise SystemExit(f"--survivors: no verdicts of {module} in {_verdicts_file(module)} (run it first)")
        survivors_before = sorted(k for k, c in saved.items() if c in SURVIVED + NO_TESTS)
        if not survivors_before:
            raise SystemExit(f"--survivors: {module} has no survivors")
        patterns += survivors_before
    env = dict(os.environ, PYTHONPATH=str(stage), MOBILITYLAB_NO_LIVE="1")
    started = _dt.datetime.now(_dt.timezone.utc)
    log_file = work / (module.replace("/", "_").removesuffix(".py") + ".log")
    stopped = False
    with log_file.open("w") as log:
        proc = subprocess.Popen([_mutmut(), "run", "--max-children", str(max_children), *patterns],
                                cwd=stage, env=env, stdout=log, stderr=subprocess.STDOUT, text=True)
        try:
            proc.wait(timeout=None if minutes is None else 60 * minutes)
        except subprocess.TimeoutExpired:  # the time budget is spent: stop, keep what was judged
            stopped = True
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=120)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
    if not _meta_path(stage, module).exists():
        raise SystemExit(f"mutmut wrote no verdicts for {module}: see {log_file}")
    return _record(module, stage, show, saved, saved_hashes, patterns, stopped, started, proc.returncode,
                   timeout_multiplier)


def _record(module: str, stage: Path, show: int, saved: dict, saved_hashes: dict, patterns: list[str],
            stopped: bool, started: _dt.datetime, exit_code: int | None, timeout_multiplier: float,
            collected: bool = False) -> dict:
    """Keep the verdicts of ``stage`` in ``verdicts/``, list its survivors, and return the score record."""
    env = dict(os.environ, PYTHONPATH=str(stage), MOBILITYLAB_NO_LIVE="1")
    save_verdicts(stage, module)
    meta = json.loads(_meta_path(stage, module).read_text())
    codes, hashes = meta["exit_code_by_key"], meta["hash_by_function_name"]
    changed = {f for f, h in hashes.items() if saved_hashes.get(f) != h}
    ran = {k for k, c in codes.items() if c is not None and (
        saved.get(k) is None or k.rpartition("__mutmut_")[0].rpartition(".")[2] in changed
        or any(fnmatch.fnmatchcase(k, p) for p in patterns))}
    status = _results(stage, env)
    counts: dict[str, int] = {}
    for v in status.values():
        counts[v] = counts.get(v, 0) + 1
    killed = counts.get("killed", 0) + counts.get("timeout", 0)
    judged = killed + counts.get("survived", 0) + counts.get("suspicious", 0)
    survivors = sorted(k for k, v in status.items() if v in ("survived", "suspicious"))
    lines = []
    for k, name in enumerate(survivors):
        if k < show:
            diff = subprocess.run([_mutmut(), "show", name], cwd=stage, env=env, capture_output=True, text=True)
            lines.append(f"# {name}: {status[name]}\n" + diff.stdout.rstrip())
        else:
            lines.append(f"# {name}: {status[name]} (diff: mutmut show {name}, in {stage})")
    sdir = HERE / "survivors"
    sdir.mkdir(exist_ok=True)
    (sdir / (module.replace("/", "_").removesuffix(".py") + ".txt")).write_text("\n\n".join(lines) + "\n")
    seconds = (_dt.datetime.now(_dt.timezone.utc) - started).total_seconds()
    not_checked = counts.get("not checked", 0)
    return {"module": f"mobilitylab/{module}", "tests": MODULES[module], "date": started.date().isoformat(),
            "mutants": len(status), "killed": killed, "survived": counts.get("survived", 0),
            "survivors_digest": survivors_digest(survivors),
            "timeouts": counts.get("timeout", 0),
            "no_tests": counts.get("no tests", 0), "not_checked": not_checked, "partial": bool(not_checked),
            "other": {k: v for k, v in counts.items()
                      if k not in ("killed", "timeout", "survived", "no tests", "not checked")},
            "score": round(killed / judged, 4) if judged else None, "seconds": round(seconds),
            "this_run": {"mutants_run": len(ran), "seconds": round(seconds), "load": os.getloadavg()[0],
                         "merged_with_earlier_runs": bool(saved), "stopped_at_time_limit": stopped,
                         **({"collected_from_an_interrupted_run": True} if collected else {})},
            "mutmut_exit": exit_code, "mutmut": _version(), "timeout_multiplier": timeout_multiplier}


def _version() -> str:
    from importlib.metadata import version
    return version("mutmut")


def survivors_digest(names: list[str]) -> str:
    """A short digest of the survivors' names (order-free), to tell whether a run left the same survivors.

    >>> survivors_digest(["b", "a"]) == survivors_digest(["a", "b"]) != survivors_digest(["a"])
    True
    """
    import hashlib

    return hashlib.sha256("\n".join(sorted(names)).encode()).hexdigest()[:16]


HAND_FIELDS = ("equivalent", "left", "note")
"""Fields of a module's record written by hand after examining its survivors (see the README)."""


def merge_record(previous: dict, r: dict) -> dict:
    """The module's new record: ``r`` with its run appended to the earlier ones when it was merged with them.

    The hand-written fields (:data:`HAND_FIELDS`) of ``previous`` are kept when the run left the same survivors
    (the same ``survivors_digest``: their examination still applies, as after re-running kills), and dropped
    otherwise: the new survivors must be examined again.
    """
    r = dict(r)
    this_run = r.pop("this_run")
    merged = this_run["merged_with_earlier_runs"]
    run = {"date": r["date"], **this_run}
    r["runs"] = [*previous.get("runs", []), run] if merged else [run]
    if merged and previous.get("survivors_digest") == r["survivors_digest"]:
        r.update({k: previous[k] for k in HAND_FIELDS if k in previous})
    return r


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("modules", nargs="*", help="modules under mobilitylab/, e.g. core/linalg.py")
    ap.add_argument("--all", action="store_true")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--work", default="/tmp/mobilitylab-mutation")
    ap.add_argument("--jobs", "--max-children", dest="max_children", type=int, default=1,
                    help="mutants run at once (mutmut's --max-children; default 1: the machine is shared)")
    ap.add_argument("--mutants", nargs="+", metavar="NAME",
                    help="run only these mutant names or globs (one module), merged into the earlier verdicts")
    ap.add_argument("--survivors", action="store_true",
                    help="run only the survivors of the earlier runs, and the mutants no test reached (one "
                         "module), merged into their verdicts")
    ap.add_argument("--timeout-multiplier", type=float, default=5.0,
                    help="a mutant is stopped (and counted killed, as a timeout) after 2 x this x (1 s + the "
                         "CPU time its tests took unmutated); mutmut's default is 15, which lets a mutant that "
                         "loops forever in the pebble game run for minutes (default: 5)")
    ap.add_argument("--fresh", action="store_true",
                    help="ignore the verdicts kept in benchmarks/mutation/verdicts/ and run every mutant")
    ap.add_argument("--minutes", type=float, metavar="M",
                    help="stop each module's run after M minutes, keeping (and recording) what was judged")
    ap.add_argument("--collect", action="store_true",
                    help="run nothing: record the verdicts a run left in its staging copy under --work (when "
                         "the run was interrupted before it recorded them)")
    ap.add_argument("--show", type=int, default=40, help="survivors listed with their diff (the rest by name)")
    args = ap.parse_args(argv)
    if args.list:
        for m, t in MODULES.items():
            print(f"{m:28} {' '.join(t)}")
        return 0
    modules = list(MODULES) if args.all else args.modules
    bad = [m for m in modules if m not in MODULES]
    if bad or not modules:
        ap.error(f"unknown module {bad[0]!r} (see --list)" if bad else "name modules or use --all")
    if (args.mutants or args.survivors) and len(modules) != 1:
        ap.error("--mutants and --survivors need exactly one module")
    scores_file = HERE / "scores.json"
    for module in modules:
        r = run_module(module, Path(args.work), args.max_children, args.show, args.mutants, args.survivors,
                       args.timeout_multiplier, args.fresh, args.minutes, args.collect)
        # read the record only now: a run takes long, and the file may have changed meanwhile (a rebase
        # bringing other modules' entries); only this module's entry is replaced
        scores = json.loads(scores_file.read_text()) if scores_file.exists() else {}
        scores[r["module"]] = merge_record(scores.get(r["module"], {}), r)
        scores_file.write_text(json.dumps(dict(sorted(scores.items())), indent=1) + "\n")
        print(f"{r['module']:40} {r['killed']:4}/{r['killed'] + r['survived']:<4} killed "
              f"score {r['score']}  (no tests {r['no_tests']}, not checked {r['not_checked']}, {r['seconds']} s)",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
