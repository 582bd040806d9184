"""The book's sources are consistent: every notebook is in the toc, stored clean, titled."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml
from book_toc import toc_files

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"




def notebooks() -> list[Path]:
    return sorted(
        p
        for p in BOOK.rglob("*.ipynb")
        if not {"_build", ".ipynb_checkpoints"} & set(p.relative_to(ROOT).parts)
    )


def _markdown_without_code(text: str) -> str:
    return re.sub(r"(?ms)^(\s*)(```|~~~).*?^\1\2", "", text)


NOTEBOOKS = notebooks()
IDS = [p.relative_to(ROOT).as_posix() for p in NOTEBOOKS]


def test_toc_format_and_entries_exist():
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text(encoding="utf-8"))
    assert toc["format"] == "jb-book" and toc["root"] == "book/intro"
    files = toc_files()
    assert len(files) == len(set(files)), "a page is listed twice in _toc.yml"
    for f in files:
        assert (ROOT / f"{f}.md").exists() or (ROOT / f"{f}.ipynb").exists(), f"_toc.yml lists missing {f}"
    assert files[-1] == "book/bibliography", "the bibliography page comes last"


def test_one_global_bibliography():
    """A second {bibliography} directive would duplicate citations (warnings under -W)."""
    hits = []
    for p in [p for p in list(BOOK.rglob("*.md")) + NOTEBOOKS if "_build" not in p.parts]:
        if re.search(r"[`:]{3,}\s*\{bibliography\}", p.read_text(encoding="utf-8")):
            hits.append(p.relative_to(ROOT).as_posix())
    assert hits == ["book/bibliography.md"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_notebook_in_toc(path: Path):
    docname = path.relative_to(ROOT).with_suffix("").as_posix()
    assert docname in toc_files(), f"{docname} is missing from _toc.yml (add `- file: {docname}`)"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_notebook_stored_without_outputs(path: Path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    dirty = [
        i
        for i, cell in enumerate(nb["cells"])
        if cell["cell_type"] == "code" and (cell.get("outputs") or cell.get("execution_count") is not None)
    ]
    assert not dirty, (
        f"cells {dirty} are stored with outputs or execution counts; clear them with "
        f"`jupyter nbconvert --clear-output --inplace {path.relative_to(ROOT)}`"
    )
    assert "widgets" not in nb.get("metadata", {}), "stored widget state: clear the notebook's metadata.widgets"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_notebook_starts_with_one_title(path: Path):
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    assert cells, "empty notebook"
    first = cells[0]
    source = "".join(first["source"]) if isinstance(first["source"], list) else first["source"]
    assert first["cell_type"] == "markdown" and re.match(r"# \S", source.lstrip()), (
        "the first cell must be markdown starting with a `# Title`"
    )
    titles = []
    for cell in cells:
        if cell["cell_type"] == "markdown":
            text = "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]
            titles += re.findall(r"(?m)^# .*$", _markdown_without_code(text))
    assert len(titles) == 1, f"exactly one `# ` title per notebook, found {titles}"


def _public_modules() -> list[str]:
    """Every public module of mobilitylab (no leading underscore, not __main__), layer packages included."""
    package = ROOT / "mobilitylab"
    out = []
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(p.startswith("_") for p in parts):
            continue
        out.append(".".join(parts))
    return out


def test_api_page_lists_every_public_module():
    text = (BOOK / "api.md").read_text(encoding="utf-8")
    listed = re.findall(r"^\.\. automodule:: (\S+)", text, flags=re.M)
    assert len(listed) == len(set(listed)), "a module is listed twice in book/api.md"
    missing = sorted(set(_public_modules()) - set(listed))
    assert not missing, f"book/api.md lacks `.. automodule::` lines for {missing}"
    unknown = sorted(set(listed) - set(_public_modules()))
    assert not unknown, f"book/api.md lists modules that do not exist: {unknown}"
    layers = [m.split(".")[1] for m in listed if m.count(".") == 1 and m != "mobilitylab.cli"]
    assert layers == ["core", "analysis", "mechanisms", "viz", "notebook"], "one section per layer, in order"
