"""tools/site_weight.py: what counts towards a page's weight."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("site_weight", ROOT / "tools" / "site_weight.py")
sw = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sw)


def _site(tmp_path: Path) -> Path:
    (tmp_path / "book").mkdir()
    (tmp_path / "_images").mkdir()
    (tmp_path / "_static" / "three").mkdir(parents=True)
    (tmp_path / "_images" / "fig.png").write_bytes(b"x" * 1000)
    (tmp_path / "_static" / "logo.png").write_bytes(b"y" * 5000)
    (tmp_path / "_static" / "three" / "lib.js").write_bytes(b"z" * 700)
    data = '{"frames": 1}'
    html = (f'<img src="../_images/fig.png"><img src="../_static/logo.png"><img src="data:image/png;base64,AA">'
            f'<img src="https://example.org/x.png"><script type="application/json" class="mlab3d-data">{data}</script>')
    (tmp_path / "book" / "page.html").write_text(html, encoding="utf-8")
    return tmp_path


def test_page_counts_its_own_files_not_the_shared_ones(tmp_path):
    site = _site(tmp_path)
    w = sw.page_weight(site, "book/page")
    html = (site / "book" / "page.html").stat().st_size
    assert w == {"html": html, "own_files": 1000, "files": 1, "total": html + 1000, "view_data": 13}


def test_shared_and_site(tmp_path):
    site = _site(tmp_path)
    s = sw.shared_weight(site)
    assert (s["static"], s["three"], s["files"]) == (5700, 700, 2)
    w = sw.site_weight(site, ["book/page"])
    assert w["heaviest"] == "book/page" and w["site_bytes"] == 6700 + w["pages"]["book/page"]["html"]
