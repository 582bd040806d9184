"""Drawing the platform on five rods (Fig. 4.2) and the five-point wheel suspension (Fig. 4.3).

The geometry comes from :mod:`mobilitylab.mechanisms.platform`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mobilitylab.core.screws import ScrewAxis, linear_complex
from mobilitylab.mechanisms.platform import check_rod_ends, wheel_suspension_geometry
from mobilitylab.viz.renderer import set_cube_limits
from mobilitylab.viz.screws import draw_screw


def draw_platform(base: np.ndarray, top: np.ndarray, ax: Any = None, *, screw: ScrewAxis | None = None,
                  title: str | None = None, rod_colour: str = "C0") -> Any:
    """3-D drawing of the frame balls, the platform (outline of its balls), the rods and, optionally, a screw axis.

    Returns the matplotlib 3-D axes.
    """
    import matplotlib.pyplot as plt

    base, top = check_rod_ends(base, top)
    if ax is None:
        fig = plt.figure(figsize=(6.5, 6))
        ax = fig.add_subplot(projection="3d")
    for i, (b, t) in enumerate(zip(base, top), start=1):
        ax.plot(*np.array([b, t]).T, color=rod_colour, lw=2.5, label="rods" if i == 1 else None)
        ax.text(*(0.5 * (b + t)), f" {i}", fontsize=8)
    ax.scatter(*base.T, color="k", s=25, depthshade=False, label="frame balls")
    ax.scatter(*top.T, color="C1", s=25, depthshade=False, label="platform balls")
    centre = top.mean(axis=0)
    ang = np.arctan2(top[:, 1] - centre[1], top[:, 0] - centre[0])
    ring = top[np.argsort(ang)]
    ring = np.vstack([ring, ring[:1]])
    ax.plot(*ring.T, color="C1", lw=1.5)
    if screw is not None:
        draw_screw(screw, ax, center=centre, half_length=2.0, radius=0.4)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    pts = np.vstack([base, top])
    mid = pts.mean(axis=0)
    r = 0.6 * np.ptp(pts, axis=0).max()
    set_cube_limits(ax, mid, r)
    if title:
        ax.set_title(title)
    ax.legend(loc="upper left", fontsize=8)
    return ax


def draw_wheel_suspension(ax: Any = None, *, screw: bool = True) -> Any:
    """Schematic 3-D drawing of the five-link suspension.

    The geometry is :func:`~mobilitylab.mechanisms.platform.wheel_suspension_geometry`.

    With ``screw=True`` the carrier's screw axis of (4.6)–(4.7) is drawn as well.
    """
    import matplotlib.pyplot as plt

    g = wheel_suspension_geometry()
    if ax is None:
        fig = plt.figure(figsize=(7, 6))
        ax = fig.add_subplot(projection="3d")
    body, carrier = g["body"], g["carrier"]
    colours = ["C0", "C0", "C2", "C2", "C4"]
    for i, (b, c) in enumerate(zip(body, carrier)):
        ax.plot(*np.array([b, c]).T, color=colours[i], lw=3, label=g["names"][i])
    ax.scatter(*body.T, color="k", s=30, depthshade=False)
    ax.scatter(*carrier.T, color="C1", s=30, depthshade=False)
    # the carrier: lines from every ball to the hub
    hub = g["hub"]
    for c in carrier:
        ax.plot(*np.array([c, hub]).T, color="C1", lw=4, alpha=0.7)
    # the wheel: a tyre circle in the plane normal to the wheel axis, and its axle
    t = np.linspace(0, 2 * np.pi, 100)
    R = g["wheel_radius"]
    for dy in (-0.05, 0.05):
        ax.plot(hub[0] + R * np.cos(t), np.full_like(t, hub[1] + 0.08 + dy), hub[2] + R * np.sin(t),
                color="0.2", lw=2)
    ax.plot([hub[0]] * 2, [hub[1], hub[1] + 0.08], [hub[2]] * 2, color="0.2", lw=2)
    # a strip of car body
    xs = np.array([-0.5, 0.5])
    for z in (0.0, 0.6):
        ax.plot(xs, [0.15, 0.15], [z, z], color="0.5", lw=1)
    ax.plot([-0.5, -0.5], [0.15, 0.15], [0, 0.6], color="0.5", lw=1)
    ax.plot([0.5, 0.5], [0.15, 0.15], [0, 0.6], color="0.5", lw=1, label="car body (frame)")
    lo, hi = np.array([-0.6, 0.0, -0.3]), np.array([0.6, 1.2, 0.9])
    if screw:
        lc = linear_complex([(b, c - b) for b, c in zip(body, carrier)])
        ax_s = lc.screw_axis()
        foot = ax_s.point + ((hub - ax_s.point) @ ax_s.direction) * ax_s.direction
        draw_screw(ax_s, ax, center=hub, half_length=0.4, radius=0.06, turns=1.5)
        ends = np.array([foot - 0.45 * ax_s.direction, foot + 0.45 * ax_s.direction])
        lo, hi = np.minimum(lo, ends.min(axis=0)), np.maximum(hi, ends.max(axis=0))
    set_cube_limits(ax, 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)))
    ax.set_xlabel("x (forward)")
    ax.set_ylabel("y (outboard)")
    ax.set_zlabel("z (up)")
    ax.legend(loc="upper left", fontsize=7)
    return ax


