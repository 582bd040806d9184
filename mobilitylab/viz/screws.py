"""Drawing a screw axis (with its helix and pitch) in 3-D with matplotlib.

The computation lives in :mod:`mobilitylab.core.screws`; this module only draws.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from mobilitylab.core.checks import check_vector3
from mobilitylab.core.screws import ScrewAxis, helix_points, screw_axis_from_twist


def draw_screw(axis: ScrewAxis | Sequence[float], ax: Any = None, *, center: Sequence[float] | None = None,
               half_length: float = 2.0, radius: float = 0.5, turns: float = 2.0, color: str = "C3",
               label: str | None = "screw axis") -> Any:
    """Draw a screw axis and a helix of its pitch on a matplotlib 3-D axes.

    Parameters
    ----------
    axis
        A :class:`~mobilitylab.core.screws.ScrewAxis` or a twist.
    ax
        A 3-D axes (``projection='3d'``); a new figure is made when ``None``.
    center
        Where along the axis to centre the drawing: the foot of this point on
        the axis (default the axis point nearest the origin).
    half_length
        Half the length of the drawn axis segment.
    radius, turns
        Radius and number of turns of the helix (it starts ``turns/2`` turns
        before the centre).
    color, label
        Matplotlib colour and legend label.

    Returns
    -------
    The axes.
    """
    import matplotlib.pyplot as plt

    if not isinstance(axis, ScrewAxis):
        axis = screw_axis_from_twist(axis)
    if ax is None:
        fig = plt.figure(figsize=(6, 6))
        ax = fig.add_subplot(projection="3d")
    n = axis.direction
    c = axis.point if center is None else axis.point + ((check_vector3(center, "center") - axis.point) @ n) * n
    seg = np.array([c - half_length * n, c + half_length * n])
    ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color=color, lw=2.5, label=label)
    if np.isinf(axis.pitch):
        return ax
    helper = np.eye(3)[int(np.argmin(np.abs(n)))]
    e1 = np.cross(n, helper)
    e1 /= np.linalg.norm(e1)
    angle = 2 * np.pi * turns
    # start half the helix before the centre
    start_axis = ScrewAxis(c, n, axis.pitch, 1.0)
    back = start_axis.pitch * angle / 2
    x0 = c - back * n + radius * e1
    pts = helix_points(start_axis, x0, angle=angle, samples=int(80 * turns) + 2)
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=color, lw=1.2, ls="--",
            label=None if label is None else f"helix, pitch {axis.pitch:.3g}")
    return ax


