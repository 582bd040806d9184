"""Every chapter runs outside the repository, with only the wheel of mobilitylab installed.

The wheel is built from a copy of the package (``pip wheel --no-deps``) and installed into a fresh virtual
environment; that environment sees the third-party packages of the one running the tests through a ``.pth``
file, but not its mobilitylab (an editable install or this checkout: neither a ``.pth`` file of another
environment nor ``PYTHONPATH`` reaches it). Each chapter is copied alone into an empty folder and executed
there with a kernel of that environment, and a last cell checks that the kernel imported the wheel's
mobilitylab.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHAPTERS = sorted((ROOT / "book").glob("*.ipynb"))

DRIVER = r'''
import json, sys
from pathlib import Path

import nbformat
from jupyter_client.manager import KernelManager
from nbclient import NotebookClient

path = Path(sys.argv[1])
nb = nbformat.read(path, as_version=4)
nb.cells.append(nbformat.v4.new_code_cell("import mobilitylab\nprint(mobilitylab.__file__)"))
km = KernelManager(kernel_name="wheel-env")
if hasattr(km, "transport_encryption"):
    try:
        km.transport_encryption = "auto"     # no "running over TCP without encryption" warning
    except Exception:
        pass
client = NotebookClient(nb, km=km, timeout=600, allow_errors=False,
                        resources={"metadata": {"path": str(path.parent)}})
try:
    client.execute()
except Exception as err:  # the cell's error, in one JSON line for the test
    print(json.dumps({"ok": False, "error": f"{type(err).__name__}: {err}"[-3000:]}))
    sys.exit(0)
where = "".join(o.get("text", "") for o in nb.cells[-1].outputs).strip()
print(json.dumps({"ok": True, "mobilitylab": where}))
'''


def _clean_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP")}
    env["MOBILITYLAB_NO_LIVE"] = "1"
    env["PYDEVD_DISABLE_FILE_VALIDATION"] = "1"
    return env


def _run(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    proc = subprocess.run(cmd, capture_output=True, text=True, env=_clean_env(), **kw)
    assert proc.returncode == 0, f"{' '.join(cmd)}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return proc


@pytest.fixture(scope="module")
def wheel_env(tmp_path_factory) -> Path:
    """A virtual environment with the freshly built wheel of mobilitylab (and a kernel spec of its own)."""
    tmp = tmp_path_factory.mktemp("outside")
    src = tmp / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    shutil.copytree(ROOT / "mobilitylab", src / "mobilitylab",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info"))
    try:
        import setuptools
        isolation = [] if int(setuptools.__version__.split(".")[0]) < 64 else ["--no-build-isolation"]
    except ImportError:
        isolation = []
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", *isolation, "-q", str(src), "-w", str(tmp / "dist")],
         cwd=tmp, timeout=600)
    wheels = list((tmp / "dist").glob("mobilitylab-*.whl"))
    assert len(wheels) == 1, wheels
    env = tmp / "env"
    _run([sys.executable, "-m", "venv", str(env)], timeout=600)
    python = env / "bin" / "python"
    site = Path(_run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).stdout.strip())
    # the third-party packages of this environment, after the venv's own (not this checkout, not .pth files)
    outer = [p for p in sys.path if p.rstrip("/").endswith(("site-packages", "dist-packages")) and Path(p).is_dir()]
    (site / "outer-packages.pth").write_text("\n".join(outer) + "\n", encoding="utf-8")
    _run([str(python), "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheels[0])], cwd=tmp, timeout=600)
    spec = env / "share" / "jupyter" / "kernels" / "wheel-env"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [str(python), "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "mobilitylab wheel", "language": "python",
        "metadata": {"supported_encryption": ["curve"]}}), encoding="utf-8")
    (tmp / "driver.py").write_text(DRIVER, encoding="utf-8")
    return env


def test_the_wheel_is_what_the_environment_imports(wheel_env, tmp_path):
    python = wheel_env / "bin" / "python"
    code = ("import mobilitylab, mobilitylab.mechanisms.examples as ex; print(mobilitylab.__file__); "
            "print(len(ex.names()), len(ex.names(bad=True)))")
    out = _run([str(python), "-c", code], cwd=tmp_path).stdout.split("\n")
    assert Path(out[0]).resolve().is_relative_to(wheel_env.resolve()), out[0]
    assert out[1] == "8 7", "the example files are in the wheel"
    # the command line works from an empty folder, on a file copied out of the package
    copied = _run([str(python), "-m", "mobilitylab", "examples", "spatial_rssr.json"], cwd=tmp_path).stdout
    (tmp_path / "rssr.json").write_text(copied, encoding="utf-8")
    report = _run([str(python), "-m", "mobilitylab", "analyze", "rssr.json"], cwd=tmp_path).stdout
    assert report.startswith("F = 2 (finite mobility: ")


def _reaches_into_the_repository(chapter: Path) -> bool:
    """Whether a chapter still reads benchmarks/ beside the package (issue 14 ships those results in the package)."""
    text = chapter.read_text(encoding="utf-8")
    return 'ROOT / \\"benchmarks\\"' in text or "sys.path.insert(0, str(ROOT" in text


CASES = [pytest.param(c, id=c.stem, marks=pytest.mark.xfail(
    _reaches_into_the_repository(c), strict=False,
    reason="the chapter reads benchmarks/ of the repository: it must fail outside it (issue 14)")) for c in CHAPTERS]


@pytest.mark.parametrize("chapter", CASES)
def test_chapter_runs_outside_the_repository(wheel_env, chapter, tmp_path):
    folder = tmp_path / "student"
    folder.mkdir()
    shutil.copy(chapter, folder / chapter.name)
    python = wheel_env / "bin" / "python"
    proc = _run([str(python), str(wheel_env.parent / "driver.py"), str(folder / chapter.name)], cwd=folder,
                timeout=900)
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result["ok"], f"{chapter.name} fails outside the repository: {result['error']}"
    assert Path(result["mobilitylab"]).resolve().is_relative_to(wheel_env.resolve()), result["mobilitylab"]
