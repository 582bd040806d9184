"""Drawing the rod forces of a self-stress on a planar truss (the shaky truss of Sect. 4.2.2).
"""

from __future__ import annotations

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Mechanism


def draw_rod_forces(mechanism: Mechanism, forces: dict[str, float], ax=None, *, mechanism_drawing: bool = True,
                    width: float = 6.0):
    """Draw the axial forces of :func:`~mobilitylab.analysis.framework.rod_forces` on the mechanism.

    Red for tension, blue for compression.

    Line widths are proportional to ``|force|`` (the largest gets ``width``
    points); every rod is labelled with its force.  Returns the axes; the
    force lines have ``gid`` ``'force:<rod>'``.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 5))
    if mechanism_drawing:
        from mobilitylab.viz.planar import draw_planar_mechanism
        draw_planar_mechanism(mechanism, ax=ax, labels=False)
    big = max((abs(f) for f in forces.values()), default=1.0) or 1.0
    pins: dict[str, list[np.ndarray]] = {}
    for j in mechanism.joints:
        for b in j.bodies:
            pins.setdefault(b, []).append(np.asarray(j.point, float))
    for rod, f in forces.items():
        if len(pins.get(rod, [])) != 2:
            raise MechanismError(f"body {rod!r} is not a rod with two pins")
        a, b = pins[rod]
        colour = "#D55E00" if f > 0 else "#0072B2"
        ax.plot([a[0], b[0]], [a[1], b[1]], color=colour, lw=max(1.0, width * abs(f) / big), alpha=0.8,
                solid_capstyle="round", gid=f"force:{rod}", zorder=4)
        mid = 0.5 * (a + b)
        kind = "tension" if f > 0 else "compression"
        normal = np.array([a[1] - b[1], b[0] - a[0]]) / np.linalg.norm(b - a)
        ax.annotate(f"{rod}: {f:+.2f} ({kind})", mid, textcoords="offset points", xytext=tuple(14 * normal),
                    fontsize=8, color=colour, ha="center", va="center",
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
    ax.set_aspect("equal")
    return ax


