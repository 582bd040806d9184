"""Drawings and cardboard models of the line-symmetric Bricard mechanism (Sect. 4.2.5).

The poses come from :mod:`mobilitylab.mechanisms.bricard_line`;
:class:`LineBricardRenderer` draws them for the chapter's slider explorer and
:func:`body_meshes` / :func:`export_meshes` build and write the 3-D model.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.mechanisms.bricard_line import (
    EDGE_TERMS,
    PHI1_MAX,
    PHI1_MIN,
    body_plates,
    solve,
)
from mobilitylab.mechanisms.chains import ChainConfiguration
from mobilitylab.viz.chains import BODY_COLORS
from mobilitylab.viz.meshes import thick_triangle, write_meshes
from mobilitylab.viz.renderer import FrameRenderer, set_cube_limits


def body_meshes(config: ChainConfiguration, leg: float = 0.5, thickness: float = 0.02,
                rod: float = 0.025) -> list[Any]:
    """One ``trimesh.Trimesh`` per body: its plate plus two rods along its two joint axes.

    >>> from mobilitylab.mechanisms.bricard_line import configuration
    >>> ms = body_meshes(configuration(np.zeros(6)))
    >>> len(ms), all(m.is_volume for m in ms)
    (6, True)
    """
    import trimesh

    if not (thickness > 0 and rod > 0):
        raise MechanismError("thickness and rod radius must be positive")
    plates = body_plates(config, leg)
    meshes = []
    for b in range(6):
        v, f = thick_triangle(plates[b], thickness)
        parts = [trimesh.Trimesh(v, f, process=True)]
        for end in (1, 2):
            seg = np.array([plates[b][0], plates[b][end]])
            parts.append(trimesh.creation.cylinder(radius=rod, segment=seg, sections=12))
        mesh = trimesh.util.concatenate(parts)
        rgb = np.array([int(BODY_COLORS[b][i:i + 2], 16) for i in (1, 3, 5)])
        mesh.visual.face_colors = np.append(rgb, 255).astype(np.uint8)
        mesh.metadata["name"] = f"body {b}"
        meshes.append(mesh)
    return meshes


def export_meshes(path: str | Path, config: ChainConfiguration, leg: float = 0.5) -> Path:
    """Write the six body meshes: ``.stl`` (one mesh) or ``.glb``/``.gltf``/``.ply``/``.obj`` (a scene).

    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d:
    ...     export_meshes(os.path.join(d, "b.glb"), solve(0.2)).stat().st_size > 0
    True
    """
    return write_meshes(path, body_meshes(config, leg))


class LineBricardRenderer(FrameRenderer):
    """Fast frame renderer: ``renderer(phi1=deg, branch=k)`` returns a reused matplotlib Figure.

    The 3-D view shows the six plates, the joint axes (dash-dotted, numbered)
    and a readout of all joint angles; outside the real range the frame says
    "cannot be assembled here".  Artists are made once and then only moved.
    One figure (not managed by pyplot) is reused, so closing it is harmless
    (:class:`~mobilitylab.viz.renderer.FrameRenderer`).
    """

    def __init__(self, figsize: tuple[float, float] = (6.0, 3.6), elev: float = 24.0,
                 azim: float = -58.0, leg: float = 0.5, extra: float = 0.35) -> None:
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        super().__init__(figsize, [[-0.06, -0.08, 0.76, 1.06]], view=(elev, azim), readout_x=0.7,
                         heading_y=0.96, warning_x=0.32)
        self.leg, self.extra = leg, extra
        ax = self.ax
        # the corners and plates stay in [-0.37, 1.37] x [-1.37, 0.37] x [-1.23, 1.23] on the whole loop
        set_cube_limits(ax, (0.5, -0.5, 0.0), 1.25, zoom=1.4)
        self.polys = []
        for b in range(6):
            col = Poly3DCollection([np.zeros((3, 3))], facecolor=BODY_COLORS[b], edgecolor="k",
                                   linewidths=0.6, alpha=0.8)
            ax.add_collection3d(col)
            self.polys.append(col)
        self.lines = [ax.plot([0, 0], [0, 0], [0, 0], color="k", lw=1.4, ls="-.")[0] for _ in range(6)]
        self.labels = [ax.text(0, 0, 0, str(k + 1), fontsize=8) for k in range(6)]
        self.moving = [*self.polys, *self.lines, *self.labels]

    def draw(self, config: ChainConfiguration | None, heading: str = "", reason: str = "") -> Any:
        """Draw ``config`` (or the "cannot be assembled" notice, with ``reason``, if it is None)."""
        self.set_heading(heading)
        if config is None:
            return self.cannot_assemble(reason)
        plates = body_plates(config, self.leg)
        for b in range(6):
            self.polys[b].set_verts([plates[b]])
        for k in range(6):
            p = config.points[k]
            # joint k+1 runs from Q_k along the body-k edge; draw the unit hinge lengthened both ways
            a, s = EDGE_TERMS[k]
            e = s * config.rotations[k][:, a]
            seg = np.array([p - self.extra * e, p + (1 + self.extra) * e])
            self.lines[k].set_data_3d(*seg.T)
            self.labels[k].set_position_3d(seg[1])
        rows = [f"φ{k + 1} = {d:8.2f}°" for k, d in enumerate(config.degrees())]
        return self.show("joint angles\n" + "\n".join(rows))

    def __call__(self, phi1: float, branch: int = 2) -> Any:
        """Solve at ``phi1`` (degrees) on ``branch`` and draw."""
        head = f"φ1 = {float(phi1):.1f}°, branch k = {branch}"
        try:
            config = solve(np.radians(phi1), branch)
        except MechanismError:
            return self.draw(None, head, f"φ1 outside [{np.degrees(PHI1_MIN):.1f}°, "
                                         f"{np.degrees(PHI1_MAX):.1f}°]")
        return self.draw(config, head)
