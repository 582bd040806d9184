"""Benchmark of mobilitylab.analysis.finite: finite mobility of the catalogue and of large mechanisms.

Runs with one BLAS thread unless ``OPENBLAS_NUM_THREADS`` is set.

``python benchmarks/bench_finite.py [--quick]`` prints one line per mechanism
(seconds, instantaneous and finite mobility, verdict, method).  Timings are
measured here, never asserted in the tests.
"""

from __future__ import annotations

import os
import sys
import time

# One BLAS thread: on a shared two-core machine threaded LAPACK on these small matrices
# is many times slower (oversubscription); set the variables yourself to compare.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

from mobilitylab.analysis.finite import finite_mobility, finite_motion
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build, entries


def parallel_bars(count: int, equal: bool = True, seed: int = 0) -> Mechanism:
    """A fixed body and a top body joined by ``count`` parallel vertical bars (count + 2 bodies).

    With equal bars it moves (finite 1, overconstrained: count - 2 dependent loops);
    with bars of random lengths it is shaky.
    """
    rng = np.random.default_rng(seed)
    lengths = np.ones(count) if equal else 1.0 + rng.uniform(0, 1, count)
    joints = []
    for i in range(count):
        x = float(i)
        joints += [Joint("R", ("frame", f"bar{i}"), point=(x, 0.0)),
                   Joint("R", (f"bar{i}", "top"), point=(x, float(lengths[i])))]
    return Mechanism(joints, motion="planar", name=f"{count} parallel bars")


def sarrus_stack(levels: int) -> Mechanism:
    """``levels`` Sarrus linkages stacked on each other (7 bodies per level, minus shared plates)."""
    joints = []
    for k in range(levels):
        lo, hi = f"plate{k}", f"plate{k + 1}"
        z = 2.0 * k
        for j, (axis, pts) in enumerate([((1.0, 0.0, 0.0), [(0, 1, z), (0, 1.5, z + 0.8), (0, 1, z + 1.6)]),
                                         ((0.0, 1.0, 0.0), [(-1, 0, z), (-1.5, 0, z + 0.8), (-1, 0, z + 1.6)])]):
            a, b = f"arm{k}_{j}a", f"arm{k}_{j}b"
            joints += [Joint("R", (lo, a), point=pts[0], axis=axis), Joint("R", (a, b), point=pts[1], axis=axis),
                       Joint("R", (b, hi), point=pts[2], axis=axis)]
    return Mechanism(joints, ground="plate0", name=f"{levels} stacked Sarrus linkages")


def _time(fn, repeat: int = 1):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def run(quick: bool = False) -> dict:
    """Time :func:`finite_mobility` on every catalogue mechanism and on large ones.

    Returns
    -------
    dict
        ``{name: {"seconds", "bodies", "instantaneous", "finite", "verdict", "method"}}`` and
        ``"motion: <name>"`` entries for :func:`finite_motion` (20 steps).
    """
    results: dict[str, dict] = {}
    mechanisms = []
    for name in entries():
        m = build(name)
        if m.has_geometry:
            mechanisms.append((name, m))
    sizes = (10, 30) if quick else (10, 30, 98)
    for count in sizes:
        mechanisms.append((f"{count} equal parallel bars", parallel_bars(count)))
        mechanisms.append((f"{count} unequal parallel bars", parallel_bars(count, equal=False)))
    for levels in ((2,) if quick else (2, 8, 16)):
        mechanisms.append((f"{levels} stacked Sarrus", sarrus_stack(levels)))
    for name, m in mechanisms:
        seconds, r = _time(lambda: finite_mobility(m))
        results[name] = {"seconds": seconds, "bodies": m.n, "instantaneous": r.instantaneous,
                         "finite": r.mobility, "verdict": r.verdict, "method": r.method}
    for name in ("Bennett linkage", "planar four-bar"):
        seconds, p = _time(lambda: finite_motion(build(name), steps=20))
        results[f"motion: {name}"] = {"seconds": seconds, "steps": len(p) - 1, "stopped": p.stopped}
    return results


if __name__ == "__main__":
    res = run(quick="--quick" in sys.argv)
    for name, r in res.items():
        if "finite" in r:
            print(f"{r['seconds']:8.3f} s  n={r['bodies']:4d}  inst={r['instantaneous']:3d}  "
                  f"finite={str(r['finite']):>4}  {name}: {r['verdict'][:40]} ({r['method']})")
        else:
            print(f"{r['seconds']:8.3f} s  {name}: {r['steps']} steps, stopped: {r['stopped']}")
