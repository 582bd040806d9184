"""Drawing closed chains of revolute bodies in 3-D with matplotlib.

:func:`draw_chain` draws a :class:`~mobilitylab.mechanisms.chains.ChainConfiguration`
as cardboard plates with their joint axes; :func:`update_chain` moves the same
artists to another configuration, and :class:`ChainRenderer` reuses one figure
for every frame of a slider explorer (:func:`~mobilitylab.notebook.explorer.frame_explorer`).
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.mechanisms.chains import ChainConfiguration, body_plates, flap_lengths
from mobilitylab.viz.renderer import FrameRenderer, bounding_cube, set_cube_limits

BODY_COLORS = ["#7f7f7f", "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
               "#8c564b", "#e377c2", "#bcbd22", "#17becf"]
"""Colours of bodies 0, 1, ... (body 0, the fixed body, is grey)."""


def _axis_segments(config: ChainConfiguration, flap: np.ndarray, extra: float) -> np.ndarray:
    """End points of the drawn joint axes: the hinge segment lengthened by ``extra`` on both sides."""
    segs = np.empty((config.n_bodies, 2, 3))
    for k in range(config.n_bodies):
        p, u = config.points[k], config.axes[k]
        lo, hi = min(0.0, flap[k]), max(0.0, flap[k])
        segs[k] = [p + (lo - extra) * u, p + (hi + extra) * u]
    return segs


def draw_chain(ax: Any, config: ChainConfiguration, *, flap: float | Sequence[float] = 0.5,
               axis_extra: float = 0.4, colors: Sequence[str] | None = None, alpha: float = 0.75,
               labels: bool = True) -> dict[str, Any]:
    """Draw the bodies (cardboard flaps) and the joint axes on a 3-D matplotlib axes.

    Parameters
    ----------
    ax
        A ``projection="3d"`` axes.
    config
        The configuration.
    flap
        Hinge lengths, as in :func:`~mobilitylab.mechanisms.chains.body_plates`.
    axis_extra
        How far each drawn joint axis reaches beyond its hinge, on both sides.
    colors
        Body colours (default :data:`BODY_COLORS`).
    alpha
        Opacity of the flaps.
    labels
        Write the joint numbers next to the axes.

    Returns
    -------
    dict
        The artists: ``"bodies"`` (one ``Poly3DCollection`` per body),
        ``"axes"`` (one line per joint) and ``"labels"`` (texts); pass them to
        :func:`update_chain` to move the drawing without rebuilding it.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    colors = list(colors or BODY_COLORS)
    s = flap_lengths(config, flap)
    plates = body_plates(config, s)
    segs = _axis_segments(config, s, axis_extra)
    bodies = []
    for b in range(config.n_bodies):
        col = Poly3DCollection(list(plates[b]), facecolor=colors[b % len(colors)], edgecolor="k",
                               linewidths=0.6, alpha=alpha)
        ax.add_collection3d(col)
        bodies.append(col)
    lines = [ax.plot(*seg.T, color="k", lw=1.6, ls="-.")[0] for seg in segs]
    texts = []
    if labels:
        for k, seg in enumerate(segs):
            texts.append(ax.text(*seg[1], config.joint_names[k], fontsize=8, color="k"))
    return {"bodies": bodies, "axes": lines, "labels": texts, "flap": s, "axis_extra": axis_extra}


def update_chain(artists: dict[str, Any], config: ChainConfiguration) -> None:
    """Move the artists made by :func:`draw_chain` to a new configuration of the same chain."""
    plates = body_plates(config, artists["flap"])
    segs = _axis_segments(config, artists["flap"], artists["axis_extra"])
    for b, col in enumerate(artists["bodies"]):
        col.set_verts(list(plates[b]))
    for k, line in enumerate(artists["axes"]):
        line.set_data_3d(*segs[k].T)
    for k, text in enumerate(artists["labels"]):
        text.set_position_3d(segs[k][1])


class ChainRenderer(FrameRenderer):
    """A fast figure renderer for :func:`~mobilitylab.notebook.explorer.frame_explorer` and live sliders.

    ``renderer(**values)`` calls ``solve(**values)``; a
    :class:`~mobilitylab.mechanisms.chains.ChainConfiguration` is drawn (the first time the artists are
    made, later only moved), together with a readout of all joint angles.  If
    ``solve`` returns ``None`` or raises :class:`~mobilitylab.core.errors.MechanismError`,
    the frame shows ``"cannot be assembled here"`` (with the error message)
    instead.  One figure, not managed by pyplot, is reused for every call
    (:class:`~mobilitylab.viz.renderer.FrameRenderer`), so closing it (as
    ``frame_explorer`` does) is harmless; the figure returned is therefore
    only valid until the next call.

    Parameters
    ----------
    solve
        ``solve(**values) -> ChainConfiguration | None``.
    flap
        Hinge lengths, as in :func:`~mobilitylab.mechanisms.chains.body_plates`.
    limits
        Half-width of the cubic plot box and its centre, ``(half, centre)``;
        by default it is fitted to the first configuration drawn.
    figsize, elev, azim
        Figure size (inches) and view angles (degrees).
    axis_extra
        How far the drawn axes reach beyond the hinges (:func:`draw_chain`).
    zoom
        Magnification of the 3-D box inside its axes.
    title
        Callable ``title(values, config) -> str`` or a fixed string.
    """

    def __init__(self, solve: Callable[..., ChainConfiguration | None], *,
                 flap: float | Sequence[float] = 0.5, limits: tuple[float, Sequence[float]] | None = None,
                 figsize: tuple[float, float] = (6.4, 4.0), elev: float = 22.0, azim: float = -60.0,
                 title: Callable[[dict[str, Any], ChainConfiguration | None], str] | str | None = None,
                 axis_extra: float = 0.4, zoom: float = 1.25) -> None:
        super().__init__(figsize, [[-0.04, -0.06, 0.74, 1.08]], view=(elev, azim), readout_x=0.67,
                         heading_y=0.95, warning_x=0.33, wrap_warning=True)
        self.solve = solve
        self.flap = flap
        self.limits = limits
        self.title = title
        self.axis_extra = axis_extra
        self.zoom = zoom
        self.artists: dict[str, Any] | None = None

    def _fit(self, config: ChainConfiguration) -> None:
        if self.limits is None:
            pts = np.concatenate([body_plates(config, self.flap).reshape(-1, 3), config.points])
            self.limits = bounding_cube(pts, margin=self.axis_extra)
        half, centre = self.limits
        set_cube_limits(self.ax, centre, half, zoom=self.zoom)

    def __call__(self, **values: Any) -> Any:
        try:
            config, reason = self.solve(**values), ""
        except MechanismError as exc:
            config, reason = None, str(exc)
        if callable(self.title):
            self.set_heading(self.title(values, config))
        elif self.title is not None:
            self.set_heading(self.title)
        if config is None:
            return self.cannot_assemble(reason)
        if self.artists is None:
            self._fit(config)
            self.artists = draw_chain(self.ax, config, flap=self.flap, axis_extra=self.axis_extra)
            self.moving = [*self.artists["bodies"], *self.artists["axes"], *self.artists["labels"]]
        else:
            update_chain(self.artists, config)
        rows = [f"φ{name:<2}= {deg:8.2f}°" for name, deg in zip(config.joint_names, config.degrees())]
        return self.show("joint angles\n" + "\n".join(rows))
