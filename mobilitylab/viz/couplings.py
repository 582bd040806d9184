"""Drawing the homokinetic shaft coupling next to Hooke's joint (Sect. 4.2.6).

:class:`CouplingRenderer` draws both couplings for one ``(beta, phi1)`` with
their transmission ratios; the poses come from :mod:`mobilitylab.mechanisms.couplings`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from mobilitylab.core.kinematics import rotation
from mobilitylab.mechanisms.couplings import (
    E1,
    E3,
    HomokineticCoupling,
    hooke_output_angle,
    shaft2_axis,
    sigma_normal,
)
from mobilitylab.viz.chains import BODY_COLORS
from mobilitylab.viz.renderer import FrameRenderer, set_cube_limits


@dataclass
class CouplingRenderer(FrameRenderer):
    """Side-by-side 3-D view of the homokinetic coupling and Hooke's joint.

    For :func:`~mobilitylab.notebook.explorer.frame_explorer`:

    ``renderer(phi1=..., beta=...)`` (angles in degrees) returns one reused
    matplotlib figure: left the plane-symmetric coupling (closure solved by
    :meth:`~mobilitylab.mechanisms.couplings.HomokineticCoupling.trace`, cached per shaft angle along
    ``phi1_grid``), right Hooke's joint, each with a flag on both shafts and
    the output angle ``phi2`` printed.

    Parameters
    ----------
    coupling
        The homokinetic coupling.
    phi1_grid
        Input angles (degrees) the explorer will ask for; other values are
        solved from the nearest grid point.
    figsize
        Figure size in inches.
    """

    coupling: HomokineticCoupling = field(default_factory=HomokineticCoupling)
    phi1_grid: Sequence[float] = tuple(np.arange(0, 360, 22.5))
    figsize: tuple[float, float] = (8.0, 3.6)

    def __post_init__(self) -> None:
        FrameRenderer.__init__(self, self.figsize, [[0.0, 0.06, 0.5, 0.84], [0.5, 0.06, 0.5, 0.84]],
                               view=(24, -62))
        self._cache: dict[float, np.ndarray] = {}
        self.caption = self.figure.text(0.5, 0.02, "", ha="center", fontsize=10)
        for ax in self.axes:
            set_cube_limits(ax, (0.0, 0.0, 0.0), 2.1, zoom=1.0)

    def solution(self, phi1_deg: float, beta_deg: float) -> np.ndarray:
        """Closure solution ``(phi2, theta3, theta4)`` at the given angles (degrees)."""
        key = float(beta_deg)
        grid = np.radians(np.asarray(self.phi1_grid, float))
        if key not in self._cache:
            self._cache[key] = self.coupling.trace(grid, np.radians(beta_deg))
        sols = self._cache[key]
        i = int(np.argmin(np.abs(np.angle(np.exp(1j * (grid - np.radians(phi1_deg)))))))
        return self.coupling.solve(np.radians(phi1_deg), np.radians(beta_deg), sols[i])

    def segments(self, phi1: float, beta: float) -> tuple[list, list, float, float]:
        """What to draw at ``phi1, beta`` (degrees): two lists of ``(points, style)`` and both ``phi2``.

        The lists (left: homokinetic coupling, right: Hooke's joint) always have
        the same length and order, so a renderer can make its artists once and
        then only move them.
        """
        cp = self.coupling
        b = np.radians(beta)
        p1 = np.radians(phi1)
        x = self.solution(phi1, beta)
        T = cp.transforms(p1, b, x)
        pts = cp.body_points()
        e2 = shaft2_axis(b)
        L = cp.bearing

        def world(body: str, y: np.ndarray) -> np.ndarray:
            R, t = T[body]
            return y @ R.T + t

        left: list = []
        for body in ("1", "2"):
            w = world(body, pts[body])
            col = BODY_COLORS[int(body)]
            left += [(w[:2], dict(color=col, lw=4)),                   # the shaft
                     (w[[2, 3]], dict(color=col, lw=2)),               # arm to the revolute
                     (w[[4, 5]], dict(color="k", lw=1.5))]             # revolute axis
        for body in ("3", "4"):
            left.append((world(body, pts[body])[:2], dict(color=BODY_COLORS[int(body)], lw=2.5)))
        ball = cp.ball_from_shaft1(p1, x[1])
        left.append((np.array([[0.0, 0.0, 0.0], ball]), dict(color="k", marker="o", ms=5, ls="")))
        n = sigma_normal(b)
        t1 = np.array([0.0, 0.0, 1.0])
        t2 = np.cross(n, t1)
        sq = np.array([u * 2.0 * t1 + v * 2.0 * t2 for u, v in ((-1, -1), (-1, 1), (1, 1), (1, -1), (-1, -1))])
        left.append((sq, dict(color="0.6", lw=0.8, ls="--")))
        left += self._flags(p1, float(x[0]), b)

        phi2h = float(hooke_output_angle(p1, b))
        a = rotation(E1, p1) @ np.array([0.0, 0.0, 0.9])
        bb = 0.9 * (np.cos(phi2h) * np.array([-np.sin(b), np.cos(b), 0.0]) + np.sin(phi2h) * np.array([0, 0, 1.0]))
        right: list = [(np.array([[-L, 0, 0], [-0.8, 0, 0]]), dict(color=BODY_COLORS[1], lw=4)),
                       (np.array([0.8 * e2, L * e2]), dict(color=BODY_COLORS[2], lw=4))]
        for arm, base, col in ((a, np.array([-0.8, 0, 0]), BODY_COLORS[1]), (bb, 0.8 * e2, BODY_COLORS[2])):
            right.append((np.array([base + arm, arm, -arm, base - arm]), dict(color=col, lw=2)))   # the yoke
        right.append((np.array([a, -a]), dict(color=BODY_COLORS[3], lw=3)))                        # the cross
        right.append((np.array([bb, -bb]), dict(color=BODY_COLORS[3], lw=3)))
        right += self._flags(p1, phi2h, b)
        return left, right, float(x[0]), phi2h

    def __call__(self, phi1: float, beta: float) -> Any:
        left, right, phi2, phi2h = self.segments(phi1, beta)
        if not hasattr(self, "_artists"):
            self._artists = [[ax.plot(*P.T, **style)[0] for P, style in items]
                             for ax, items in zip(self.axes, (left, right))]
        else:
            for artists, items in zip(self._artists, (left, right)):
                for artist, (P, _) in zip(artists, items):
                    artist.set_data_3d(*P.T)
        self.axes[0].set_title(f"plane-symmetric coupling\nφ2 = {np.degrees(phi2) % 360:6.1f}°", fontsize=9)
        self.axes[1].set_title(f"Hooke's joint\nφ2 = {np.degrees(phi2h) % 360:6.1f}°", fontsize=9)
        self.caption.set_text(f"φ1 = {phi1:.1f}°, shaft angle β = {beta:.0f}°")
        return self.figure

    def _flags(self, phi1: float, phi2: float, beta: float) -> list:
        """A radial flag near each bearing (line and tip) showing the shaft's turning angle."""
        L = self.coupling.bearing
        base1 = np.array([-0.75 * L, 0, 0])
        tip1 = base1 + rotation(E1, phi1) @ np.array([0.0, 0.0, 0.8])
        base2 = 0.75 * L * shaft2_axis(beta)
        tip2 = base2 + rotation(E3, beta) @ rotation(E1, phi2) @ np.array([0.0, 0.0, 0.8])
        out = []
        for base, tip, col in ((base1, tip1, BODY_COLORS[1]), (base2, tip2, BODY_COLORS[2])):
            out.append((np.array([base, tip]), dict(color=col, lw=3)))
            out.append((tip[None, :], dict(color=col, marker="o", ms=4, ls="")))
        return out


