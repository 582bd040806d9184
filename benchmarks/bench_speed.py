"""Speed goals of issue 14, measured as whole processes, with the peer (PyRigi) in the same run.

Every figure is the wall time of a fresh ``python`` process (start-up, imports, building the
mechanism and the analysis), the best of ``repeat`` runs, so that a loaded machine inflates it as
little as possible.  PyRigi is a benchmark-only dependency (``pip install -r benchmarks/requirements.txt``);
without it the peer runs are skipped with a printed note.

Goals (never asserted in the tests; each record says whether it holds):

* ``instantaneous`` with dependent rows and self-stresses on the triangulated 20 x 20 bar framework
  (bars as bodies, pins shared by up to six bars, perturbed coordinates): at least 50 x faster than
  PyRigi's ``Framework.is_inf_rigid`` (its numerical mode; the symbolic default takes minutes and,
  with floating-point coordinates, answers wrongly); the 40 x 40 one under 2 s; the flat 100 x 100
  revolute quad patch (10^4 bodies, answer 198) under 10 s;
* ``generic`` on the 40 x 40 framework at least 30 x faster than PyRigi's ``Graph.is_rigid``; a
  10^5-body revolute patch under 5 s (the analysis alone); the exact modular rank for point and
  slider joints under 2 s for 10^3 bodies (the analysis alone);
* start-up: ``python -m mobilitylab analyze examples/planar_fourbar.json`` within 2 x the time of
  ``python -c "import numpy"``;
* ``finite`` on the 32 x 32 folded tiling patch (1,024 bodies) under 10 s (whole process, with its
  peak memory).

    python benchmarks/bench_speed.py            # full sizes, writes the recorded results
    python benchmarks/bench_speed.py --quick    # tiny sizes, a smoke run (nothing written)
    python benchmarks/bench_speed.py --profile generic 40   # one script's whole process under cProfile and
                                                            # -X importtime (nothing written)
"""

from __future__ import annotations

import importlib.util
import json
import os
import platform
import subprocess
import sys
import time
from datetime import date
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

FRAMEWORK = '''
import numpy as np
from mobilitylab.core.model import Joint, Mechanism

def triangulated(N, seed=0, amp=0.1):
    """N x N pins on a perturbed grid, bars along rows, columns and one diagonal per cell."""
    rng = np.random.default_rng(seed)
    P = {(i, j): (i + amp * rng.uniform(-1, 1), j + amp * rng.uniform(-1, 1)) for i in range(N) for j in range(N)}
    bars = []
    for i in range(N):
        for j in range(N):
            if i + 1 < N: bars.append(((i, j), (i + 1, j)))
            if j + 1 < N: bars.append(((i, j), (i, j + 1)))
            if i + 1 < N and j + 1 < N: bars.append(((i, j), (i + 1, j + 1)))
    return P, bars

def as_mechanism(P, bars):
    """Bars as bodies; every pin one revolute joint shared by the bars that meet there."""
    at = {}
    for k, (u, v) in enumerate(bars):
        at.setdefault(u, []).append(f"bar{k}")
        at.setdefault(v, []).append(f"bar{k}")
    return Mechanism([Joint("R", tuple(bs), name=f"pin{u[0]}_{u[1]}", point=P[u]) for u, bs in at.items()],
                     motion="planar")
'''

SCRIPTS = {
    "instantaneous": FRAMEWORK + '''
from mobilitylab.analysis.instantaneous import instantaneous_mobility
P, bars = triangulated(__N__)
m = as_mechanism(P, bars)
r = instantaneous_mobility(m, self_stress=True)
out = dict(value=r.mobility, rank=r.rank, defect=r.defect, self_stresses=len(r.self_stresses),
           dependent_rows=len(r.dependent_rows), method=r.method, bars=len(bars), pins=len(P), bodies=m.n, joints=m.m)
''',
    "pyrigi_inf": FRAMEWORK + '''
from pyrigi import Framework, Graph
Framework.silence_numerical_coord_warns = True
P, bars = triangulated(__N__)
name = lambda u: f"{u[0]}_{u[1]}"
F = Framework(Graph([(name(u), name(v)) for u, v in bars]), {name(u): list(P[u]) for u in P})
out = dict(value=bool(F.is_inf_rigid(numerical=True)), bars=len(bars), pins=len(P))
''',
    "generic": FRAMEWORK + '''
from mobilitylab.analysis.generic import generic_mobility
P, bars = triangulated(__N__)
g = generic_mobility(as_mechanism(P, bars))
out = dict(value=g.mobility, method=g.method, bars=len(bars), pins=len(P))
''',
    "pyrigi_generic": FRAMEWORK + '''
from pyrigi import Graph
P, bars = triangulated(__N__)
name = lambda u: f"{u[0]}_{u[1]}"
out = dict(value=bool(Graph([(name(u), name(v)) for u, v in bars]).is_rigid()), bars=len(bars), pins=len(P))
''',
    "quad_patch": '''
from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.mechanisms import tilings as T
m = T.patch_mechanism(T.flat_patch(T.DEFAULT_QUAD, __N__, __N__))
r = instantaneous_mobility(m, self_stress=True)
out = dict(value=r.mobility, rank=r.rank, defect=r.defect, self_stresses=len(r.self_stresses),
           dependent_rows=len(r.dependent_rows), method=r.method, bodies=m.n, joints=m.m)
''',
    "generic_patch": '''
import time
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.analysis.generic import generic_mobility
N = __N__
name = lambda i, j: f"t{i}_{j}"
joints = [Joint("R", (name(i, j), name(i + 1, j))) for i in range(N - 1) for j in range(N)]
joints += [Joint("R", (name(i, j), name(i, j + 1))) for i in range(N) for j in range(N - 1)]
m = Mechanism(joints, ground=name(0, 0))
t = time.perf_counter()
g = generic_mobility(m)
out = dict(value=g.mobility, method=g.method, bodies=m.n, joints=m.m, analysis_seconds=time.perf_counter() - t)
''',
    "modular": '''
import time
import numpy as np
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.analysis.generic import generic_mobility
rng = np.random.default_rng(0)
N = round(__N__ ** 0.5)
name = lambda i, j: f"b{i}_{j}"
pairs = ([((i, j), (i + 1, j)) for i in range(N - 1) for j in range(N)]
         + [((i, j), (i, j + 1)) for i in range(N) for j in range(N - 1)])
kinds = rng.choice(["S", "P", "R"], size=len(pairs), p=[0.4, 0.3, 0.3])
m = Mechanism([Joint(str(k), (name(*a), name(*b))) for (a, b), k in zip(pairs, kinds)], ground=name(0, 0))
t = time.perf_counter()
g = generic_mobility(m)
out = dict(value=g.mobility, method=g.method, bodies=m.n, joints=m.m, analysis_seconds=time.perf_counter() - t)
''',
    "finite": '''
from mobilitylab.analysis.finite import finite_mobility
from mobilitylab.mechanisms import tilings as T
m = T.patch_mechanism(T.folded_patch(T.DEFAULT_QUAD, __N__, __N__, 0.6).vertices)
r = finite_mobility(m)
out = dict(value=r.mobility, instantaneous=r.instantaneous, verdict=r.verdict, bodies=m.n, joints=m.m)
''',
}

TAIL = '''
import json, resource
out["max_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print("RESULT " + json.dumps(out, default=str))
'''


BLAS_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
"""Every process, ours and the peer's, runs with one BLAS thread (faster for both on a shared
two-core machine; ``mobilitylab`` sets the same default when it is imported before numpy)."""


def have_pyrigi() -> bool:
    """True when the peer is installed (``pip install -r benchmarks/requirements.txt``)."""
    return importlib.util.find_spec("pyrigi") is not None


def compile_sources() -> None:
    """Write the bytecode of ``mobilitylab`` once, as an installation does (``pip`` compiles what it installs).

    Every measured process then reads the cached bytecode, like the peer's installed package, instead of
    compiling the checkout's sources again (which costs about 0.1 s per process where
    ``PYTHONDONTWRITEBYTECODE`` is set, as in some sandboxes and CI images).
    """
    import compileall

    compileall.compile_dir(str(ROOT / "mobilitylab"), quiet=1)


def process(code: str, repeat: int = 3, timeout: float = 900.0, argv: list[str] | None = None) -> dict[str, Any]:
    """Best wall time of ``repeat`` fresh processes running ``code`` (or ``argv``), with what it printed.

    The processes get one BLAS thread (:data:`BLAS_ENV`) and use cached bytecode (:func:`compile_sources`;
    ``PYTHONDONTWRITEBYTECODE`` is removed from their environment).
    """
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), **BLAS_ENV)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    cmd = argv if argv is not None else [sys.executable, "-c", code + TAIL]
    best, out = float("inf"), {}
    for _ in range(repeat):
        t = time.perf_counter()
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env, cwd=ROOT)
        except subprocess.TimeoutExpired:
            return {"seconds": round(time.perf_counter() - t, 1), "timed_out": True}
        seconds = time.perf_counter() - t
        if proc.returncode != 0:
            raise RuntimeError(f"{cmd[:3]} failed: {proc.stderr.strip().splitlines()[-1:]}")
        best = min(best, seconds)
        for line in proc.stdout.splitlines():
            if line.startswith("RESULT "):
                out = json.loads(line[len("RESULT "):])
    return {"seconds": round(best, 3), **out}


def run(quick: bool = False, repeat: int | None = None, only: set[str] | None = None) -> dict[str, Any]:
    """Measure every goal (or the records named in ``only``); returns a JSON-ready dict (``goal_met`` per record)."""
    rep = repeat or (1 if quick else 2)
    compile_sources()
    size = (lambda full, small: small) if quick else (lambda full, small: full)
    peer = have_pyrigi()
    if not peer:
        print("   note: PyRigi is not installed (pip install -r benchmarks/requirements.txt); peer runs skipped",
              flush=True)
    res: dict[str, Any] = {
        "date": date.today().isoformat(),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
        "load_average_before": os.getloadavg()[0],
        "method": f"whole processes, best of {rep} (the peer: one run), environment {BLAS_ENV}, cached bytecode",
        "records": {},
    }
    rec = res["records"]

    def vs_peer(key: str, ours: str, theirs: str, N: int, factor: float, what: str, peer_what: str) -> None:
        if only and key not in only:
            return
        mine = process(SCRIPTS[ours].replace('__N__', str(N)), rep)
        entry = {"what": what, "size": f"{N} x {N} pins", "ours": mine, "target": f">= {factor:g} x faster"}
        if peer:
            other = process(SCRIPTS[theirs].replace('__N__', str(N)), 1 if not quick else rep)
            entry["peer"] = {"name": peer_what, **other}
            entry["ratio"] = round(other["seconds"] / mine["seconds"], 1)
            entry["goal_met"] = entry["ratio"] >= factor
        else:
            entry["peer"] = None
            entry["goal_met"] = None
        rec[key] = entry
        print(f"   {key}: {json.dumps(entry, default=str)}", flush=True)

    def alone(key: str, script: str, N: int, limit: float, what: str, field: str = "seconds",
              timeout: float = 900.0) -> None:
        if only and key not in only:
            return
        mine = process(SCRIPTS[script].replace('__N__', str(N)), rep, timeout=timeout)
        entry = {"what": what, "ours": mine, "target": f"< {limit:g} s ({field.replace('_', ' ')})",
                 "goal_met": (not mine.get("timed_out")) and mine.get(field, float("inf")) < limit}
        rec[key] = entry
        print(f"   {key}: {json.dumps(entry, default=str)}", flush=True)

    vs_peer("instantaneous_framework_20", "instantaneous", "pyrigi_inf", size(20, 5), 50,
            "instantaneous (rank, defect, dependent rows, self-stresses), triangulated framework, bars as bodies",
            "PyRigi Framework.is_inf_rigid(numerical=True)")
    alone("instantaneous_framework_40", "instantaneous", size(40, 6), 2.0,
          "instantaneous with dependent rows and self-stresses, 40 x 40 triangulated framework")
    alone("instantaneous_quad_patch_100", "quad_patch", size(100, 8), 10.0,
          "instantaneous with dependent rows and self-stresses, flat revolute quad patch")
    vs_peer("generic_framework_40", "generic", "pyrigi_generic", size(40, 6), 30,
            "generic (pebble game), triangulated framework, bars as bodies", "PyRigi Graph.is_rigid()")
    alone("generic_patch_1e5", "generic_patch", size(317, 20), 5.0,
          "generic on a revolute quad patch (analysis only; building 10^5 bodies is not counted)",
          "analysis_seconds")
    alone("generic_modular_1e3", "modular", size(1024, 64), 2.0,
          "generic by the exact rank mod p (grid of random S, P, R joints; analysis only)",
          "analysis_seconds")
    alone("finite_folded_32", "finite", size(32, 4), 10.0, "finite on the folded tiling patch (whole process)",
          timeout=120.0)
    if only and "startup" not in only:
        res["load_average_after"] = os.getloadavg()[0]
        return res
    # start-up: the CLI on the four-bar against importing numpy, interleaved, best of 7 each
    example = str(ROOT / "mobilitylab" / "mechanisms" / "example_files" / "planar_fourbar.json")
    n_rep = 2 if quick else 7
    numpy_t, cli_t = float("inf"), float("inf")
    for _ in range(n_rep):
        numpy_t = min(numpy_t, process("", 1, argv=[sys.executable, "-c", "import numpy"])["seconds"])
        cli_t = min(cli_t, process("", 1, argv=[sys.executable, "-m", "mobilitylab", "analyze", example])["seconds"])
    rec["startup"] = {"what": "python -m mobilitylab analyze examples/planar_fourbar.json",
                      "ours": {"seconds": cli_t}, "peer": {"name": 'python -c "import numpy"', "seconds": numpy_t},
                      "ratio": round(cli_t / numpy_t, 2), "target": "<= 2 x import numpy",
                      "goal_met": cli_t <= 2 * numpy_t}
    print(f"   startup: {json.dumps(rec['startup'])}", flush=True)
    res["load_average_after"] = os.getloadavg()[0]
    return res


def profile(script: str, N: int, top: int = 30) -> None:
    """Run one measured script (a key of :data:`SCRIPTS`, at size ``N``) once, as :func:`process` does, under
    cProfile and ``-X importtime``; print the functions by internal time and the slowest imports (nothing written)."""
    import tempfile

    compile_sources()
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), **BLAS_ENV)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as f:
        f.write(SCRIPTS[script].replace("__N__", str(N)) + TAIL)
    try:
        proc = subprocess.run([sys.executable, "-X", "importtime", "-m", "cProfile", "-s", "tottime", f.name],
                              capture_output=True, text=True, env=env, cwd=ROOT)
    finally:
        os.unlink(f.name)
    if proc.returncode != 0:
        raise RuntimeError(f"{script} failed: {proc.stderr.strip().splitlines()[-1:]}")
    lines = proc.stdout.splitlines()
    start = next((k for k, line in enumerate(lines) if "ncalls" in line), 0)
    print("\n".join(lines[max(start - 4, 0):start + top]))
    imports = [line.split("|") for line in proc.stderr.splitlines() if line.startswith("import time:")][1:]
    slow = sorted(imports, key=lambda r: -int(r[1]))[:15]
    print("slowest imports (cumulative microseconds):")
    print("\n".join(f"  {int(r[1]):>8} {r[2].rstrip()}" for r in slow))


def results_path() -> Path:
    """Where the recorded results live: package data of :mod:`mobilitylab.notebook` (read by the book)."""
    return ROOT / "mobilitylab" / "notebook" / "benchmark_results" / "speed.json"


RECORDS = ("instantaneous_framework_20", "instantaneous_framework_40", "instantaneous_quad_patch_100",
           "generic_framework_40", "generic_patch_1e5", "generic_modular_1e3", "finite_folded_32", "startup")


def main(argv: list[str] | None = None) -> int:
    """The command line: ``--help`` and unknown options or record names exit before anything is measured."""
    import argparse
    ap = argparse.ArgumentParser(description="Measure the speed goals of issue 14 (writes the recorded results).")
    ap.add_argument("records", nargs="*", metavar="RECORD",
                    help=f"re-measure only these records and keep the others: {', '.join(RECORDS)}")
    ap.add_argument("--quick", action="store_true", help="tiny sizes, a smoke run (nothing written)")
    ap.add_argument("--profile", nargs=2, metavar=("SCRIPT", "N"),
                    help=f"one script's whole process under cProfile and -X importtime: {', '.join(sorted(SCRIPTS))}")
    args = ap.parse_args(argv)
    if args.profile:
        script, n = args.profile
        if script not in SCRIPTS or not n.isdigit():
            ap.error(f"--profile needs one of {', '.join(sorted(SCRIPTS))} and a size N (got {script!r} {n!r})")
        profile(script, int(n))
        return 0
    bad = [r for r in args.records if r not in RECORDS]
    if bad:
        ap.error(f"unknown record {bad[0]!r} (records: {', '.join(RECORDS)})")
    only = set(args.records) or None
    result = run(quick=args.quick, only=only)
    if not args.quick:
        if only and results_path().exists():          # re-measure some records, keep the others
            old = json.loads(results_path().read_text())
            old["records"].update(result["records"])
            old["remeasured"] = {"date": result["date"], "records": sorted(only),
                                 "load_average_before": result["load_average_before"]}
            result = old
        results_path().write_text(json.dumps(result, indent=1, default=str) + "\n")
        print(f"written to {results_path()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
