"""The notebooks and subprocesses of a test run import the checkout under test.

nbval starts every notebook's kernel in ``book/`` with the environment of this
process; ``conftest.py`` puts the checkout first on ``PYTHONPATH``.  Without
that, a kernel imports whatever ``mobilitylab`` is installed (an editable
install may point at another checkout), and a bug in this checkout would pass
the notebook tests.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from nbval.kernel import CURRENT_ENV_KERNEL_NAME, start_new_kernel

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "mobilitylab" / "__init__.py"


def test_pythonpath_starts_with_this_checkout():
    first = os.environ["PYTHONPATH"].split(os.pathsep)[0]
    assert Path(first).resolve() == ROOT


def test_a_notebook_kernel_imports_this_checkout():
    """Start a kernel exactly as nbval does (``--nbval-current-env``, cwd ``book/``) and ask it."""
    km, kc = start_new_kernel(startup_timeout=60, kernel_name=CURRENT_ENV_KERNEL_NAME,
                              cwd=str(ROOT / "book"), stderr=subprocess.DEVNULL)
    out: list[str] = []

    def hook(msg):
        if msg["msg_type"] == "stream":
            out.append(msg["content"]["text"])

    try:
        reply = kc.execute_interactive("import mobilitylab; print(mobilitylab.__file__)",
                                       output_hook=hook, timeout=60)
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)
    assert reply["content"]["status"] == "ok"
    printed = "".join(out).strip()
    assert printed, "the kernel printed nothing"
    assert Path(printed).resolve() == PACKAGE.resolve(), f"kernel imported {printed}, not {PACKAGE}"


def test_a_subprocess_imports_this_checkout(tmp_path):
    """A CLI subprocess started elsewhere (as the CLI tests do) imports this checkout too."""
    proc = subprocess.run([sys.executable, "-c", "import mobilitylab; print(mobilitylab.__file__)"],
                          capture_output=True, text=True, cwd=tmp_path, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert Path(proc.stdout.strip()).resolve() == PACKAGE.resolve()


def test_hypothesis_runs_the_ci_profile_without_a_database():
    from hypothesis import settings

    assert settings.get_current_profile_name() == os.environ.get("HYPOTHESIS_PROFILE", "ci")
    for name in ("ci", "dev"):
        profile = settings.get_profile(name)
        assert profile.database is None, f"profile {name!r} must not write an example database"
        assert profile.deadline is not None and profile.deadline.total_seconds() <= 10
    assert settings.get_profile("ci").derandomize
    assert ".hypothesis/" in (ROOT / ".gitignore").read_text().split()
