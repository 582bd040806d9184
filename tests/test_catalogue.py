"""The catalogue: every claim of every entry, and every provider module's entries found.

One test runs per (entry, expected key): the value the book (or classical
kinematics) states is compared with what :func:`mobilitylab.analysis.report.analyze`
computes.  Another proves that :func:`entries` finds the entries of every module
of ``mobilitylab/mechanisms`` (in a fresh interpreter, so that modules other
tests imported cannot hide a lost one).
"""

from __future__ import annotations

import ast
import json
import pathlib
import subprocess
import sys
from functools import lru_cache
from typing import Any

import pytest

from mobilitylab.analysis.report import analyze
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Mechanism
from mobilitylab.mechanisms.catalogue import Entry, build, entries, provider_modules, register

MECHANISMS = pathlib.Path(__file__).resolve().parents[1] / "mobilitylab" / "mechanisms"

#: The analysis of :func:`analyze` that gives each expected key.
ANALYSIS = {"grubler": "grubler", "generic": "generic", "rigid_subsystems": "generic",
            "instantaneous": "instantaneous", "defect": "instantaneous", "idle": "idle", "finite": "finite"}

CLAIMS = [(name, key) for name, e in sorted(entries().items()) for key in e.expected]


@lru_cache(maxsize=None)
def _analysis(name: str, analysis: str) -> dict[str, Any]:
    return analyze(build(name), only=[analysis])


def test_every_expected_key_is_known() -> None:
    unknown = {key for _, key in CLAIMS} - set(ANALYSIS)
    assert not unknown, f"expected keys the catalogue test cannot check: {unknown}"


@pytest.mark.parametrize("name, key", CLAIMS, ids=[f"{n}: {k}" for n, k in CLAIMS])
def test_claim(name: str, key: str) -> None:
    expected = entries()[name].expected[key]
    got = _analysis(name, ANALYSIS[key])[key]
    if key == "rigid_subsystems":
        got, expected = sorted(map(sorted, got)), sorted(map(sorted, expected))
    assert got == expected, f"{name}: {key} is {got}, the source says {expected}"


@pytest.mark.parametrize("name", sorted(entries()))
def test_entry_builds_and_is_described(name: str) -> None:
    e = entries()[name]
    assert isinstance(e, Entry) and e.name == name
    assert e.description and e.source, f"{name}: the catalogue page shows a description and a source"
    assert isinstance(build(name), Mechanism)


def _calls_register(path: pathlib.Path) -> bool:
    """Whether a module's source calls ``register(...)`` (as a decorator or directly)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return any(isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "register"
               for node in ast.walk(tree))


def _fresh(code: str) -> Any:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=MECHANISMS.parents[1], check=True)
    return json.loads(done.stdout)


def test_every_module_entries_are_found() -> None:
    files = sorted(p for p in MECHANISMS.glob("*.py") if p.stem not in ("__init__", "catalogue"))
    modules = [f"mobilitylab.mechanisms.{p.stem}" for p in files]
    assert sorted(provider_modules()) == sorted(m for m in modules if not m.split(".")[-1].startswith("_"))
    # import every module file by itself: which entries does each register?
    per_module = _fresh(
        "import importlib, json\n"
        "from mobilitylab.mechanisms import catalogue\n"
        f"for m in {modules!r}: importlib.import_module(m)\n"
        "print(json.dumps({n: e.builder.__module__ for n, e in catalogue.CATALOGUE.items()}))")
    for path, module in zip(files, modules):
        mine = [n for n, m in per_module.items() if m == module]
        assert bool(mine) == _calls_register(path), f"{module}: its register(...) calls gave {mine}"
    # and a fresh interpreter's entries() finds all of them, with nothing imported before
    found = _fresh("import json\nfrom mobilitylab.mechanisms.catalogue import entries\n"
                   "print(json.dumps(sorted(entries())))")
    assert found == sorted(per_module)


def test_unknown_name_lists_the_known_ones() -> None:
    with pytest.raises(MechanismError, match="no catalogue mechanism is named 'nope'; known: .*planar four-bar"):
        build("nope")


def test_register_adds_an_entry() -> None:
    from mobilitylab.mechanisms import catalogue

    @register("test: one revolute", "a probe", {"grubler": 1}, "this test")
    def probe() -> Mechanism:
        return build("serial arm (tree)")

    try:
        assert entries()["test: one revolute"].builder is probe
    finally:
        del catalogue.CATALOGUE["test: one revolute"]
