"""running_under_test() of mobilitylab.notebook.guard: both outcomes, each reason on its own.

Every case runs a fresh Python in a clean environment (``env -i``) below an
intermediate ``sh`` (so the parent process is a shell, not pytest); only the
variable or the parent word under test is added.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from mobilitylab.notebook import guard
from mobilitylab.notebook.guard import running_under_test

ROOT = Path(__file__).resolve().parents[1]
PROBE = ("from mobilitylab.notebook.guard import running_under_test as r, _parent_command_line as p; "
         "print(r()); print(p())")


def _probe(*env: str, shell_name: str = "sh", pre: str = "") -> tuple[bool, str]:
    """``running_under_test()`` and the parent command line seen by a Python below ``sh -c``."""
    # `; true` keeps the shell alive as the parent (a shell may exec its last command).
    script = f'"{sys.executable}" -c "{pre}{PROBE}"; true'
    proc = subprocess.run(["env", "-i", f"PYTHONPATH={ROOT}", f"PATH={os.environ.get('PATH', '')}",
                           "HOME=/nonexistent", *env, shutil.which("sh"), "-c", script, shell_name],
                          capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    verdict, parent = proc.stdout.splitlines()
    assert verdict in ("True", "False")
    return verdict == "True", parent


def test_false_for_a_reader():
    """No variable, pytest not imported, the parent a shell: a reader's kernel."""
    under_test, parent = _probe()
    assert parent.startswith(shutil.which("sh")) or parent.startswith("sh ")
    assert under_test is False


def test_true_under_pytest():
    assert running_under_test() is True
    assert "pytest" in sys.modules


@pytest.mark.parametrize("env, expected", [
    (["MOBILITYLAB_NO_LIVE=1"], True),
    (["MOBILITYLAB_NO_LIVE=0"], False),
    (["MOBILITYLAB_NO_LIVE="], False),
    (["PYTEST_CURRENT_TEST=tests/x.py::t (call)"], True),
])
def test_each_environment_variable_alone(env, expected):
    assert _probe(*env)[0] is expected


def test_pytest_imported_in_the_process():
    assert _probe(pre="import pytest; ")[0] is True


@pytest.mark.parametrize("word", guard._BATCH_PARENTS)
def test_each_batch_parent_word(word):
    under_test, parent = _probe(shell_name=f"/usr/bin/{word}")
    assert word in parent and under_test is True


def test_batch_words_are_the_documented_runners():
    assert set(guard._BATCH_PARENTS) == {"pytest", "nbval", "jupyter-book", "jupyter_book", "nbconvert",
                                         "nbclient", "papermill"}


def test_parent_command_line_reads_proc_and_is_empty_without_it(monkeypatch):
    with open(f"/proc/{os.getppid()}/cmdline", "rb") as f:
        expected = f.read().replace(b"\0", b" ").decode()
    assert guard._parent_command_line() == expected and expected
    monkeypatch.setattr(guard.os, "getppid", lambda: 2 ** 31 - 1)     # no such process
    assert guard._parent_command_line() == ""


def test_without_proc_and_variables_it_is_false(monkeypatch):
    """In this process: drop every reason one at a time; the last one decides."""
    monkeypatch.setattr(guard.os, "getppid", lambda: 2 ** 31 - 1)
    monkeypatch.delenv("MOBILITYLAB_NO_LIVE", raising=False)
    monkeypatch.delenv("PYTEST_CURRENT_TEST", raising=False)
    assert running_under_test() is True                  # pytest is imported here
    monkeypatch.delitem(sys.modules, "pytest")
    assert running_under_test() is False
    monkeypatch.setenv("PYTEST_CURRENT_TEST", "x")
    assert running_under_test() is True
