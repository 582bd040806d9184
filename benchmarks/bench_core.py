"""Benchmark of the core analyses against the foundation issue's targets.

* ``generic`` on a mechanism of 10,000 bodies and 20,000 joints: under 2 s;
* ``instantaneous`` on a mechanism of 500 bodies: under 2 s.

Run ``python benchmarks/bench_core.py`` (or ``run(quick=True)`` for a smoke
run).  Results go to ``mobilitylab/notebook/benchmark_results/core.json`` when run as a script.
The mechanisms are random (seeded): a random spanning tree plus random extra
joints, joint types drawn from R, U and S (spatial) with random geometry.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from datetime import date
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from mobilitylab.analysis.generic import generic_mobility  # noqa: E402
from mobilitylab.analysis.grubler import grubler_of  # noqa: E402
from mobilitylab.analysis.instantaneous import instantaneous_mobility  # noqa: E402
from mobilitylab.core.model import Joint, Mechanism  # noqa: E402


def random_spatial_mechanism(n: int, m: int, seed: int = 0, geometry: bool = True) -> Mechanism:
    """``n`` bodies, ``m`` joints (a random tree plus ``m - n + 1`` random extra joints)."""
    rng = np.random.default_rng(seed)
    pairs = [(int(rng.integers(0, k)), k) for k in range(1, n)]
    have = {(min(a, b), max(a, b)) for a, b in pairs}
    while len(pairs) < m:
        a, b = (int(x) for x in rng.integers(0, n, size=2))
        key = (min(a, b), max(a, b))
        if a != b and key not in have:
            have.add(key)
            pairs.append((a, b))
    kinds = rng.choice(["R", "U", "S"], size=m, p=[0.5, 0.25, 0.25])
    joints = []
    for (a, b), kind in zip(pairs, kinds):
        geo = {}
        if geometry:
            p = rng.normal(size=3)
            if kind == "R":
                geo = dict(point=p, axis=rng.normal(size=3))
            elif kind == "U":
                geo = dict(point=p, axes=[rng.normal(size=3), rng.normal(size=3)])
            else:
                geo = dict(point=p)
        joints.append(Joint(str(kind), (f"b{a}", f"b{b}"), **geo))
    return Mechanism(joints, ground="b0")


def _time(fn, repeat: int = 3) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def run(quick: bool = False) -> dict:
    """Measure; returns a dict of figures (seconds are best of three)."""
    n_big, m_big = (1000, 2000) if quick else (10_000, 20_000)
    n_inst = 60 if quick else 500
    t0 = time.perf_counter()
    big = random_spatial_mechanism(n_big, m_big, seed=1, geometry=False)
    build_big = time.perf_counter() - t0
    g = generic_mobility(big)
    t_generic = _time(lambda: generic_mobility(big))
    t_grubler = _time(lambda: grubler_of(big))
    # a sparser mechanism for the rank: 500 bodies, 600 joints (101 loops)
    mid = random_spatial_mechanism(n_inst, int(n_inst * 1.2), seed=2)
    r = instantaneous_mobility(mid, self_stress=False)
    t_inst = _time(lambda: instantaneous_mobility(mid, self_stress=False), repeat=2)
    return {
        "date": date.today().isoformat(), "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "python": platform.python_version(),
        "generic": {"bodies": big.n, "joints": big.m, "seconds": round(t_generic, 3),
                    "build_seconds": round(build_big, 3), "mobility": g.mobility, "target_seconds": 2.0},
        "grubler": {"bodies": big.n, "joints": big.m, "seconds": round(t_grubler, 4)},
        "instantaneous": {"bodies": mid.n, "joints": mid.m, "loop_rows": r.rows, "columns": r.sum_f,
                          "seconds": round(t_inst, 3), "mobility": r.mobility, "target_seconds": 2.0},
    }


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    result = run(quick=quick)
    print(json.dumps(result, indent=1))
    if not quick:
        out = Path(__file__).resolve().parents[1] / "mobilitylab" / "notebook" / "benchmark_results" / "core.json"
        out.write_text(json.dumps(result, indent=1) + "\n")
        print(f"written to {out}")
