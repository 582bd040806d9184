"""Drawing instant centres (poles) of a planar mechanism, with the lines of the three-centre theorem.

The poles are computed by :mod:`mobilitylab.analysis.poles`.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from mobilitylab.analysis.poles import (
    Pair,
    Pole,
    PoleResult,
    instant_centres,
    pole_label,
)
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Mechanism


def draw_poles(mechanism: Mechanism, result: PoleResult | None = None, ax: Any = None, *,
               pairs: Sequence[Pair] | None = None, construction: bool = True, mechanism_drawing: bool = True,
               extra_lines: Sequence[Pair] = ()) -> Any:
    """Draw a planar mechanism with its relative poles and the lines used to construct them.

    Parameters
    ----------
    mechanism
        A planar mechanism.
    result
        From :func:`~mobilitylab.analysis.poles.instant_centres` (computed when ``None``).
    ax
        Matplotlib axes (a new figure when ``None``).
    pairs
        Only these poles (default: every pole found).  Constructed poles in the
        list show the two lines they were found from.
    construction
        Draw the construction lines.
    mechanism_drawing
        Draw the mechanism itself with :func:`mobilitylab.viz.planar.draw_planar_mechanism`.
    extra_lines
        Further lines to draw, each through two poles, given as a pair of pole pairs
        flattened: ``((i, j), (k, l))``.

    Returns
    -------
    The axes.  Poles are markers with ``gid`` ``'pole:<label>'``, construction
    lines have ``gid`` ``'pole-line'``; poles at infinity are listed in a note.
    """
    import matplotlib.pyplot as plt

    if result is None:
        result = instant_centres(mechanism)
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 6))
    if mechanism_drawing:
        from mobilitylab.viz.planar import draw_planar_mechanism
        draw_planar_mechanism(mechanism, ax=ax)
    wanted = [p.bodies for p in result.poles.values()] if pairs is None else [tuple(p) for p in pairs]
    shown = []
    for i, j in wanted:
        p = result.pole(i, j)
        if p is None:
            raise MechanismError(f"pole {pole_label(i, j)} was not determined")
        shown.append(p)
    finite_pts = [p.xy for p in shown if not p.at_infinity]
    span = np.ptp(np.array(finite_pts), axis=0).max() if len(finite_pts) > 1 else 1.0
    reach = 2.0 * max(span, result.scale)

    def line_through(*poles: Pole) -> None:
        """Draw the line through collinear poles, long enough to reach all the finite ones."""
        pts = [p.xy for p in poles if not p.at_infinity]
        dirs = [p.direction for p in poles if p.at_infinity]
        if not pts:
            return
        a = pts[0]
        if dirs:
            d = dirs[0]
        else:
            far = max(pts, key=lambda x: np.linalg.norm(x - a))
            if np.linalg.norm(far - a) == 0:
                return
            d = (far - a) / np.linalg.norm(far - a)
        t = [float((x - a) @ d) for x in pts]
        lo, hi = min(t), max(t)
        pad = 0.15 * max(hi - lo, result.scale)
        if dirs:
            lo, hi = lo - reach / 2, hi + reach / 2
        seg = np.array([a + (lo - pad) * d, a + (hi + pad) * d])
        ax.plot(seg[:, 0], seg[:, 1], ls="--", lw=0.9, color="0.45", gid="pole-line")

    if construction:
        for p in shown:
            for (a1, a2) in p.via:
                line_through(result.pole(*a1), result.pole(*a2), p)
        for a1, a2 in extra_lines:
            line_through(result.pole(*a1), result.pole(*a2))
    infinite = []
    for p in shown:
        label = pole_label(*p.bodies)
        if p.at_infinity:
            infinite.append(f"{label} at infinity, direction ({p.direction[0]:.2f}, {p.direction[1]:.2f})")
            continue
        x, y = p.xy
        colour = "C3" if p.source in ("three-centre", "coincident") else "C0"
        ax.plot([x], [y], marker="o", ms=7, mfc="white", mec=colour, mew=2, ls="none", gid=f"pole:{label}",
                zorder=5)
        ax.annotate(label, (x, y), textcoords="offset points", xytext=(6, 6), color=colour, fontsize=9)
    if infinite:
        ax.text(0.01, 0.01, "\n".join(infinite), transform=ax.transAxes, fontsize=8, va="bottom")
    ax.set_aspect("equal")
    # make room for every finite pole shown (the mechanism drawing sets tight limits)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    if finite_pts:
        P = np.array(finite_pts)
        pad = 0.08 * max(np.ptp(np.r_[P[:, 0], x0, x1]), np.ptp(np.r_[P[:, 1], y0, y1]))
        ax.set_xlim(min(x0, P[:, 0].min() - pad), max(x1, P[:, 0].max() + pad))
        ax.set_ylim(min(y0, P[:, 1].min() - pad), max(y1, P[:, 1].max() + pad))
    return ax


