"""Weight of the website: every page with its own images and data, the shared files, the 3-D scenes.

Measures a built site: ``MOBILITYLAB_HTML`` if set, else ``_build/html`` of this
checkout (``jupyter-book build .`` first; CI measures its strict build).  Target:
no page over 3 MB with its own images and data (``tests/test_browser.py`` asserts
that limit; here the weights are only recorded).  Also records the packed size of
each 3-D view (:mod:`mobilitylab.viz.threejs`) and how long it takes to compute.

Run ``python benchmarks/bench_site.py`` (``--quick``: the 3-D views at coarse steps,
and the site only if one is built).
"""

from __future__ import annotations

import importlib.util
import json
import os
import platform
import sys
import time
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

TARGET_BYTES = 3_000_000


def _site_weight():
    spec = importlib.util.spec_from_file_location("site_weight", ROOT / "tools" / "site_weight.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def views(quick: bool = False) -> dict:
    """Packed size (bytes), frames and compute time (s) of each 3-D view of the book."""
    from mobilitylab.viz import threejs

    makers = {"trihedral Bricard": lambda: threejs.trihedral_view(step_deg=10.0 if quick else 2.0),
              "line-symmetric Bricard": lambda: threejs.line_bricard_view(step_deg=10.0 if quick else 2.0),
              "homokinetic coupling": lambda: threejs.coupling_view(betas_deg=(0, 40) if quick else
                                                                    (0, 10, 20, 30, 40),
                                                                    step_deg=10.0 if quick else 1.5)}
    out = {}
    for name, make in makers.items():
        t = time.perf_counter()
        view = make()
        out[name] = {"frames": view.n_frames, "bytes": view.nbytes(), "seconds": round(time.perf_counter() - t, 2)}
    return out


def run(quick: bool = False) -> dict:
    from book_toc import toc_files

    html_dir = Path(os.environ.get("MOBILITYLAB_HTML", ROOT / "_build" / "html"))
    result: dict = {"date": date.today().isoformat(), "machine": f"{platform.machine()}, {os.cpu_count()} cores",
                    "target_bytes": TARGET_BYTES, "views": views(quick)}
    if (html_dir / "index.html").exists():
        w = _site_weight().site_weight(html_dir, toc_files(ROOT))
        result.update(site=str(html_dir), pages=w["pages"], shared=w["shared"], site_bytes=w["site_bytes"],
                      heaviest=w["heaviest"], heaviest_bytes=w["heaviest_bytes"],
                      over_target=[d for d, p in w["pages"].items() if p["total"] > TARGET_BYTES])
    elif not quick:
        raise FileNotFoundError(f"no built site at {html_dir}: run jupyter-book build . (or set MOBILITYLAB_HTML)")
    return result


if __name__ == "__main__":
    res = run(quick="--quick" in sys.argv)
    print(json.dumps(res, indent=1))
    if "--quick" not in sys.argv:
        results = ROOT / "mobilitylab" / "notebook" / "benchmark_results"
        results.mkdir(exist_ok=True)
        (results / "site.json").write_text(json.dumps(res, indent=1) + "\n")
