"""Run every benchmark (``benchmarks/bench_*.py``) and record the figures.

    python benchmarks/run.py            # full sizes; writes mobilitylab/notebook/benchmark_results/<name>.json
    python benchmarks/run.py --quick    # small sizes, a smoke run (nothing written)
    python benchmarks/run.py core sliders   # only some of them

Each ``bench_<name>.py`` has ``run(quick: bool = False) -> dict``.  Timings are
measured, never asserted: compare them with the targets stated in each file.
"""

from __future__ import annotations

import importlib.util
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
RESULTS = HERE.parent / "mobilitylab" / "notebook" / "benchmark_results"   # package data (the book reads it)


def load(name: str):
    spec = importlib.util.spec_from_file_location(f"bench_{name}", HERE / f"bench_{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def main(argv: list[str]) -> int:
    """The command line: ``--help``, an unknown option or an unknown benchmark exits before anything runs."""
    import argparse
    known = sorted(p.stem[len("bench_"):] for p in HERE.glob("bench_*.py"))
    ap = argparse.ArgumentParser(description="Run the benchmarks and record their figures (package data).")
    ap.add_argument("names", nargs="*", metavar="NAME", help=f"only these benchmarks: {', '.join(known)}")
    ap.add_argument("--quick", action="store_true", help="small sizes, a smoke run (nothing written)")
    args = ap.parse_args(argv)
    bad = [n for n in args.names if n not in known]
    if bad:
        ap.error(f"unknown benchmark {bad[0]!r} (benchmarks: {', '.join(known)})")
    quick, names = args.quick, args.names or known
    RESULTS.mkdir(exist_ok=True)
    failed = []
    for name in names:
        t = time.perf_counter()
        print(f"== {name}", flush=True)
        try:
            result = load(name).run(quick=quick)
        except Exception as err:  # report and go on with the others
            print(f"   failed: {type(err).__name__}: {err}", flush=True)
            failed.append(name)
            continue
        print(json.dumps(result, indent=1, default=str))
        print(f"   ({time.perf_counter() - t:.1f} s)", flush=True)
        if not quick:
            (RESULTS / f"{name}.json").write_text(json.dumps(result, indent=1, default=str) + "\n")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
