"""How the analyses scale with the size of a mobile tiling patch (Sect. 4.2.7).

For folded ``K x K`` patches of the tiling (``n = K^2`` tiles, ``m = 2K(K-1)``
revolute joints) this measures the wall time of ``grubler``, ``generic``,
``instantaneous`` (dense SVD path and sparse elimination path) and ``finite``,
and the peak memory (``tracemalloc``) of each, and fits the growth exponent of
time against the number of bodies by log-log least squares.

Each analysis grows through the sizes until one run takes longer than
``limit`` seconds (default 2 s); ``generic`` and ``grubler`` go to 100 x 100.
No timing is asserted: run it by hand,

    python benchmarks/bench_scaling.py          # writes mobilitylab/notebook/benchmark_results/scaling.json

or as a smoke run with ``run(quick=True)`` (small sizes, nothing written).
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
import tracemalloc
from datetime import date
from pathlib import Path
from typing import Any, Callable

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from mobilitylab.analysis.finite import finite_mobility  # noqa: E402
from mobilitylab.analysis.generic import generic_mobility  # noqa: E402
from mobilitylab.analysis.grubler import grubler_of  # noqa: E402
from mobilitylab.analysis.instantaneous import instantaneous_mobility  # noqa: E402
from mobilitylab.mechanisms import tilings as T  # noqa: E402

SIZES = [2, 3, 4, 6, 8, 11, 16, 23, 32, 45, 64, 100]
QUICK_SIZES = [2, 3, 4, 6]

ANALYSES: dict[str, Callable[[Any], Any]] = {
    "grubler": grubler_of,
    "generic": lambda m: generic_mobility(m).mobility,
    "instantaneous (dense)": lambda m: instantaneous_mobility(m, method="dense").mobility,
    "instantaneous (sparse)": lambda m: instantaneous_mobility(m, method="sparse").mobility,
    "finite": lambda m: finite_mobility(m).mobility,
}


def patch(K: int):
    """The folded ``K x K`` tiling patch (phi1 = 0.6) as a mechanism."""
    return T.patch_mechanism(T.folded_patch(T.DEFAULT_QUAD, K, K, 0.6).vertices)


def measure(fn: Callable[[Any], Any], mech: Any, memory: bool = True) -> dict[str, Any]:
    """Time one call (best of one) and, separately, its peak traced memory."""
    t0 = time.perf_counter()
    value = fn(mech)
    seconds = time.perf_counter() - t0
    peak = None
    if memory:
        tracemalloc.start()
        fn(mech)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return {"seconds": seconds, "peak_bytes": peak, "value": value}


def fit_exponent(n: list[float], t: list[float], min_seconds: float = 0.02) -> float | None:
    """Slope of log t against log n (least squares), over the runs longer than ``min_seconds``."""
    pts = [(a, b) for a, b in zip(n, t) if b >= min_seconds]
    if len(pts) < 3:
        pts = list(zip(n, t))[-3:]
    if len(pts) < 2:
        return None
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def run(quick: bool = False, limit: float = 2.0, memory: bool = True) -> dict[str, Any]:
    """Run the benchmark and return the results (a JSON-ready dict)."""
    sizes = QUICK_SIZES if quick else SIZES
    results: dict[str, Any] = {
        "date": date.today().isoformat(),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(),
                    "python": platform.python_version()},
        "limit_seconds": limit, "mechanism": "folded K x K tiling patch, phi1 = 0.6",
        "analyses": {},
    }
    meches = {}
    for name, fn in ANALYSES.items():
        rows = []
        fn(patch(sizes[0]))          # warm-up: lazy imports (scipy.linalg) are not the analysis's growth
        for K in sizes:
            if K not in meches:
                meches[K] = patch(K)
            m = meches[K]
            r = measure(fn, m, memory=memory and (quick or K <= 64))
            rows.append({"K": K, "bodies": m.n, "joints": m.m, **r})
            if r["seconds"] > limit and name not in ("grubler", "generic"):
                break
        results["analyses"][name] = {
            "runs": rows,
            "exponent": fit_exponent([r["bodies"] for r in rows], [r["seconds"] for r in rows]),
        }
    return results


def main() -> None:
    res = run()
    out = Path(__file__).resolve().parents[1] / "mobilitylab" / "notebook" / "benchmark_results" / "scaling.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(res, indent=1, default=str))
    for name, a in res["analyses"].items():
        last = a["runs"][-1]
        print(f"{name:<24} up to {last['bodies']:>6} bodies ({last['seconds']:.2f} s), "
              f"exponent {a['exponent']}")


if __name__ == "__main__":
    main()
