"""The package is layered: core <- analysis <- mechanisms <- viz <- notebook.

Every import inside ``mobilitylab`` (module level or lazy, inside a function)
must point down or stay in its own layer; matplotlib and trimesh are imported
only under ``viz/``, ipywidgets and IPython only under ``notebook/``.  The
top-level modules (``__init__``, ``cli``, ``__main__``) form the application
layer above all others, and nothing inside the layers imports them.
"""

from __future__ import annotations

import ast
import pathlib
import subprocess
import sys

import pytest

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "mobilitylab"
LAYERS = ("core", "analysis", "mechanisms", "viz", "notebook")
TOP = len(LAYERS)  # __init__, cli, __main__
#: Third-party packages allowed only from the given layer upwards (and only there).
ONLY_UNDER = {"matplotlib": "viz", "mpl_toolkits": "viz", "trimesh": "viz",
              "ipywidgets": "notebook", "IPython": "notebook"}


def layer_of(module: str) -> int:
    """Layer index of a ``mobilitylab`` module name (``TOP`` for the application modules)."""
    parts = module.split(".")
    if len(parts) >= 2 and parts[1] in LAYERS:
        return LAYERS.index(parts[1])
    return TOP


def module_name(path: pathlib.Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports(path: pathlib.Path) -> list[tuple[int, str]]:
    """Every imported module name in ``path`` (absolute), with its line, lazy imports included."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = module_name(path).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.append((node.lineno, target))
            # `from mobilitylab.layer import module` imports that module too
            for alias in node.names:
                found.append((node.lineno, f"{target}.{alias.name}"))
    return found


MODULES = sorted(p for p in PACKAGE.rglob("*.py"))


def test_every_layer_exists() -> None:
    for layer in LAYERS:
        assert (PACKAGE / layer / "__init__.py").is_file(), f"missing layer package mobilitylab/{layer}"
    flat = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert flat == ["__init__.py", "__main__.py", "cli.py"], f"modules outside the layers: {flat}"


@pytest.mark.parametrize("path", MODULES, ids=[module_name(p) for p in MODULES])
def test_imports_point_down(path: pathlib.Path) -> None:
    name = module_name(path)
    mine = layer_of(name)
    bad = []
    for line, target in imports(path):
        top = target.split(".")[0]
        if top == "mobilitylab":
            if not any(target == m or target.startswith(m + ".") for m in _KNOWN):
                continue  # `from mobilitylab.x import name` also lists x.name; names are not modules
            theirs = layer_of(target)
            if theirs > mine:
                bad.append(f"line {line}: {name} ({_layer_word(mine)}) imports {target} ({_layer_word(theirs)})")
        elif top in ONLY_UNDER and (mine == TOP or LAYERS[mine] != ONLY_UNDER[top]):
            bad.append(f"line {line}: {name} imports {top}, allowed only under mobilitylab/{ONLY_UNDER[top]}/")
    assert not bad, "imports against the layers:\n" + "\n".join(bad)


def _layer_word(index: int) -> str:
    return LAYERS[index] if index < TOP else "application"


_KNOWN = {module_name(p) for p in MODULES}


def test_the_checker_sees_violations(tmp_path: pathlib.Path) -> None:
    """The walk finds lazy and relative imports (so the test above can fail)."""
    fake = PACKAGE / "core" / "_layer_probe.py"
    source = "def f():\n    from ..viz import planar\n    import matplotlib.pyplot\n"
    tree_imports = []
    try:
        fake.write_text(source, encoding="utf-8")
        tree_imports = [t for _, t in imports(fake)]
    finally:
        fake.unlink()
    assert "mobilitylab.viz" in tree_imports and "mobilitylab.viz.planar" in tree_imports
    assert "matplotlib.pyplot" in tree_imports


def test_import_mobilitylab_is_light() -> None:
    code = ("import sys, mobilitylab; heavy = [m for m in ('matplotlib', 'trimesh', 'ipywidgets', 'sympy', "
            "'scipy', 'IPython') if m in sys.modules]; print(heavy); assert not heavy, heavy")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=PACKAGE.parent)
    assert done.returncode == 0, done.stdout + done.stderr


PUBLIC = sorted(m for m in _KNOWN if not m.endswith("__main__") and not any(p.startswith("_") for p in m.split(".")))


@pytest.mark.parametrize("name", PUBLIC)
def test_all_names_exist(name: str) -> None:
    """Every name a module lists in ``__all__`` is defined there (none left behind by a move)."""
    import importlib

    module = importlib.import_module(name)
    missing = [n for n in getattr(module, "__all__", []) if not hasattr(module, n)]
    assert not missing, f"{name}.__all__ lists names it does not define: {missing}"


#: Import names of the distributions in pyproject.toml that differ from them.
_IMPORT_NAME = {"PyYAML": "yaml", "ipython": "IPython", "myst-nb": "myst_nb"}
_STDLIB = set(sys.stdlib_module_names) | {"__future__"}


def _declared(groups: list[str]) -> set[str]:
    """Import names of the base dependencies and the given extras of pyproject.toml."""
    import re
    import tomllib

    project = tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    specs = list(project["dependencies"])
    for group in groups:
        specs += project["optional-dependencies"][group]
    names = {re.match(r"[A-Za-z0-9_.-]+", spec).group(0) for spec in specs}
    out = {_IMPORT_NAME.get(n, n) for n in names if n != "mobilitylab"}
    return out | ({"mpl_toolkits"} if "matplotlib" in out else set())   # mpl_toolkits ships with matplotlib


@pytest.mark.parametrize("layer, groups", [("core", []), ("analysis", []), ("mechanisms", []),
                                           ("viz", ["viz"]), ("notebook", ["viz", "notebook"])])
def test_dependencies_follow_the_layers(layer: str, groups: list[str]) -> None:
    """A layer imports only the base dependencies and the extras named after it and the layers below."""
    allowed = _declared(groups)
    paths = [p for p in MODULES if layer_of(module_name(p)) == LAYERS.index(layer)]
    if layer == "core":
        paths += [PACKAGE / "cli.py", PACKAGE / "__init__.py", PACKAGE / "__main__.py"]
    bad = sorted({f"{module_name(p)} imports {target.split('.')[0]}" for p in paths for _, target in imports(p)
                  if target and target.split(".")[0] not in _STDLIB | {"mobilitylab"} | allowed})
    assert not bad, "imports of packages that pyproject.toml does not declare for this layer:\n" + "\n".join(bad)
