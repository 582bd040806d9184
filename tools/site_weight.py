"""Weight of the built website: each page with its own images and data, and the shared files.

    python tools/site_weight.py [_build/html]

A page's weight is its HTML (which holds its inline data: widget states, 3-D scenes,
data: images) plus the files it embeds that are its own (``<img src>`` and the like
outside ``_static/``).  The shared ``_static/`` folder (theme, MathJax, the vendored
widget manager and three.js) is loaded once for the whole site and reported apart.
Used by ``tests/test_browser.py`` (the 3 MB limit per page) and ``benchmarks/bench_site.py``.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

REFERENCE = re.compile(r"""<(?:img|source|video|audio|embed|iframe)\b[^>]*?\bsrc=["']([^"']+)["']""", re.I)
VIEW_DATA = re.compile(r'<script type="application/json" class="mlab3d-data">(.*?)</script>', re.S)


def page_weight(html_dir: Path, docname: str) -> dict:
    """Bytes of a page: ``html``, ``own_files`` (its embedded files outside ``_static/``), ``total``,
    ``files`` (how many own files) and ``view_data`` (the packed 3-D scenes inside its HTML)."""
    html_dir = Path(html_dir).resolve()
    page = html_dir / (docname + ".html")
    text = page.read_text(encoding="utf-8")
    own: dict[Path, int] = {}
    for src in REFERENCE.findall(text):
        if src.startswith(("data:", "http:", "https:", "//")):
            continue
        path = (page.parent / src.split("#")[0].split("?")[0]).resolve()
        if "_static" in path.relative_to(html_dir).parts:
            continue
        own[path] = path.stat().st_size if path.exists() else 0
    view = sum(len(m.encode("utf-8")) for m in VIEW_DATA.findall(text))
    size = page.stat().st_size
    return {"html": size, "own_files": sum(own.values()), "files": len(own), "total": size + sum(own.values()),
            "view_data": view}


def shared_weight(html_dir: Path) -> dict:
    """Bytes of the shared ``_static/`` folder, in all and for some of its parts."""
    static = Path(html_dir) / "_static"
    files = [p for p in static.rglob("*") if p.is_file()]
    part = lambda sub: sum(p.stat().st_size for p in files if sub in p.relative_to(static).parts[:1])  # noqa: E731
    return {"static": sum(p.stat().st_size for p in files), "three": part("three"), "widgets": part("widgets"),
            "files": len(files)}


def site_weight(html_dir: Path, docnames: list[str]) -> dict:
    """Every page's :func:`page_weight`, the shared files and the whole site (every file under ``html_dir``)."""
    html_dir = Path(html_dir)
    pages = {d: page_weight(html_dir, d) for d in docnames}
    everything = sum(p.stat().st_size for p in html_dir.rglob("*") if p.is_file())
    heaviest = max(pages, key=lambda d: pages[d]["total"])
    return {"pages": pages, "shared": shared_weight(html_dir), "site_bytes": everything,
            "heaviest": heaviest, "heaviest_bytes": pages[heaviest]["total"]}


def main(argv: list[str]) -> int:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from book_toc import toc_files

    html_dir = Path(argv[0] if argv else "_build/html")
    w = site_weight(html_dir, toc_files())
    print(f"{'page':<36}{'HTML KB':>9}{'own files KB':>14}{'3-D data KB':>13}{'total KB':>10}")
    for d, p in w["pages"].items():
        print(f"{d:<36}{p['html'] / 1024:>9.0f}{p['own_files'] / 1024:>14.0f}{p['view_data'] / 1024:>13.0f}"
              f"{p['total'] / 1024:>10.0f}")
    s = w["shared"]
    print(f"shared _static/: {s['static'] / 1e6:.2f} MB in {s['files']} files (three.js {s['three'] / 1024:.0f} KB, "
          f"widgets {s['widgets'] / 1024:.0f} KB); whole site {w['site_bytes'] / 1e6:.1f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
