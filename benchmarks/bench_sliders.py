"""Time of one live slider update (solve + redraw) of the chapters' 3-D explorers.

A *live* update is what a reader with a kernel waits for when a slider moves:
solve the mechanism at the new value and redraw the figure (Agg canvas).  We
also time the PNG encoding that :func:`mobilitylab.notebook.explorer.frame_explorer`
adds for every precomputed frame.  Target: under 50 ms per live update.

Other chapters add their explorer to :data:`SLIDERS`: a name mapped to a
function ``make() -> (render, values)`` where ``render(**v)`` returns a
matplotlib Figure and ``values`` is a list of keyword dicts to cycle through.

Run ``python benchmarks/bench_sliders.py`` (add ``--quick`` for a short run).
"""

from __future__ import annotations

import io
import statistics
import sys
import time
from typing import Any, Callable

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402


def _trihedral_bricard() -> tuple[Callable[..., Any], list[dict[str, Any]]]:
    from mobilitylab.mechanisms import bricard_trihedral as bricard
    from mobilitylab.viz.chains import ChainRenderer

    def solve(phi1: float, branch: int):
        return bricard.configuration(np.radians(phi1), branch)

    render = ChainRenderer(solve, flap=bricard.flap_length(np.radians(30.0)),
                           limits=(2.0, (0.0, -0.5, 0.0)), axis_extra=0.3)
    values = [{"phi1": float(p), "branch": br} for br in (1, 2) for p in np.arange(-210, 31, 10)]
    return render, values


SLIDERS: dict[str, Callable[[], tuple[Callable[..., Any], list[dict[str, Any]]]]] = {
    "trihedral Bricard (Sect. 4.2.4)": _trihedral_bricard,
    "line-symmetric Bricard (Sect. 4.2.5)": lambda: (__import__("mobilitylab.viz.bricard_line", fromlist=["_"]).LineBricardRenderer(), [{"phi1": float(p), "branch": k} for k in (1, 2) for p in range(-30, 211, 10)]),  # noqa: E501
    "homokinetic coupling and Hooke's joint (Sect. 4.2.6)": lambda: (__import__("mobilitylab.viz.couplings", fromlist=["_"]).CouplingRenderer(), [{"phi1": float(p), "beta": b} for b in (0, 20, 40) for p in __import__("numpy").arange(0, 360, 22.5)]),  # noqa: E501
}
"""Named explorers to time: ``name -> make()`` returning ``(render, list of keyword dicts)``."""


def time_slider(render: Callable[..., Any], values: list[dict[str, Any]], repeats: int = 1,
                dpi: int = 80) -> dict[str, float]:
    """Median times (ms) of a live update (render + canvas draw) and of update + PNG encoding."""
    fig = render(**values[0])
    fig.canvas.draw()                        # warm-up: first call builds the artists
    live, frame = [], []
    for _ in range(repeats):
        for v in values:
            t0 = time.perf_counter()
            fig = render(**v)
            fig.canvas.draw()
            t1 = time.perf_counter()
            fig.savefig(io.BytesIO(), format="png", dpi=dpi)
            t2 = time.perf_counter()
            live.append(t1 - t0)
            frame.append(t2 - t0)
    return {"live_update_ms": 1e3 * statistics.median(live),
            "live_update_max_ms": 1e3 * max(live),
            "frame_with_png_ms": 1e3 * statistics.median(frame),
            "updates": len(live)}


def run(quick: bool = False) -> dict[str, dict[str, float]]:
    """Time every explorer in :data:`SLIDERS`; ``quick`` uses a few values only."""
    out = {}
    for name, make in SLIDERS.items():
        render, values = make()
        if quick:
            values = values[:: max(1, len(values) // 6)]
        out[name] = time_slider(render, values, repeats=1 if quick else 3)
    return out


if __name__ == "__main__":
    results = run(quick="--quick" in sys.argv)
    for name, r in results.items():
        print(f"{name}: live update {r['live_update_ms']:.1f} ms (median of {r['updates']}, "
              f"max {r['live_update_max_ms']:.1f} ms); with PNG encoding {r['frame_with_png_ms']:.1f} ms")
