"""Strict-build one chapter on its own, for authors (the full book is built by CI).

    python tools/build_chapter.py book/grubler.ipynb [--out /tmp/jb-grubler]

Copies the book configuration, the title page, the bibliography and the chapter
into a temporary book, then runs ``jupyter-book build -W -n --keep-going``.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("chapter", nargs="+", help="chapter files, e.g. book/grubler.ipynb")
    ap.add_argument("--out", default=None, help="where to put the temporary book (default: a temp dir)")
    args = ap.parse_args()
    tmp = Path(args.out or tempfile.mkdtemp(prefix="jb-chapter-"))
    if tmp.exists():
        shutil.rmtree(tmp / "book", ignore_errors=True)
    (tmp / "book").mkdir(parents=True, exist_ok=True)
    for name in ["_config.yml", "_vendor", "_ext", "mobilitylab/notebook/static"]:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, tmp / name, dirs_exist_ok=True)
        elif src.exists():
            shutil.copy(src, tmp / name)
    extras = ["book/intro.md", "book/references.bib", "book/bibliography.md"]
    for rel in extras:
        if (ROOT / rel).exists():
            shutil.copy(ROOT / rel, tmp / rel)
    for data_dir in ["book/data"]:
        if (ROOT / data_dir).exists():
            shutil.copytree(ROOT / data_dir, tmp / data_dir, dirs_exist_ok=True)
    chapters = []
    for ch in args.chapter:
        p = Path(ch)
        shutil.copy(ROOT / p, tmp / p)
        chapters.append(p.with_suffix("").as_posix())
    toc = ["format: jb-book", "root: book/intro", "chapters:"]
    toc += [f"- file: {c}" for c in chapters]
    if (ROOT / "book/bibliography.md").exists():
        toc.append("- file: book/bibliography")
    (tmp / "_toc.yml").write_text("\n".join(toc) + "\n")
    print(f"building {', '.join(chapters)} in {tmp}", flush=True)
    cmd = ["jupyter-book", "build", str(tmp), "-W", "-n", "--keep-going"]
    return subprocess.call(cmd, cwd=tmp)


if __name__ == "__main__":
    sys.exit(main())
