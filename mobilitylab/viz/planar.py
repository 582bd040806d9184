"""Drawings of planar mechanisms from their file geometry.

:func:`draw_planar_mechanism` turns a planar :class:`~mobilitylab.core.model.Mechanism`
into a kinematic sketch with the usual symbols: bars and plates for the bodies,
circles for revolute pins, a block on a guide for prismatic joints, a slot for
pin-in-slot joints and hatched ground symbols for the fixed body.  Rigid
subsystems (for example those found by
:func:`~mobilitylab.analysis.generic.generic_mobility`) can be shaded in distinct
colours.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from mobilitylab.mechanisms.catalogue import build
>>> ax = draw_planar_mechanism(build("planar four-bar"))
>>> len(artists(ax, "pin"))
4
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.joints import joint_type
from mobilitylab.core.linalg import unit
from mobilitylab.core.model import Mechanism, joint_label

#: Colours of highlighted groups, in order (colour-blind friendly, Okabe–Ito).
HIGHLIGHT_COLOURS = ["#E69F00", "#56B4E9", "#009E73", "#CC79A7", "#D55E00", "#0072B2", "#F0E442"]


def artists(ax: Any, kind: str) -> list[Any]:
    """The artists of a drawing whose ``gid`` is ``kind`` or starts with ``kind + ':'``.

    Every artist :func:`draw_planar_mechanism` adds carries a ``gid`` such as
    ``'pin'``, ``'ground'``, ``'slider'``, ``'slot'``, ``'body:crank'``,
    ``'stub:crank'`` or ``'highlight:1'``; this helper finds them (for tests
    and for restyling a drawing).

    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from mobilitylab.mechanisms.catalogue import build
    >>> ax = draw_planar_mechanism(build("planar four-bar"))
    >>> sorted(a.get_gid() for a in artists(ax, "body"))
    ['body:coupler', 'body:crank', 'body:rocker']
    """
    found = []
    for a in [*ax.patches, *ax.lines, *ax.collections, *ax.texts]:
        gid = a.get_gid() or ""
        if gid == kind or gid.startswith(kind + ":"):
            found.append(a)
    return found


def joint_positions(mechanism: Mechanism) -> list[np.ndarray]:
    """Where each joint of a planar mechanism is drawn (one 2-vector per joint).

    A joint with a ``point`` (revolute and slot joints) is drawn there.  A prismatic joint
    has only a direction, so it is drawn at the centroid of the points of its
    moving body (the points of that body's other joints): a slider block then
    sits on the pin that drives it.  If both bodies move, at the midpoint of
    their two centroids; if the moving bodies have no other point, at the
    centroid of the fixed body's points; failing that, at the centroid of all
    points.

    Raises
    ------
    MechanismError
        If the mechanism is not planar or a joint lacks the geometry to draw it.

    Examples
    --------
    >>> from mobilitylab.core.io import load
    >>> from mobilitylab.mechanisms.examples import path
    >>> slider_crank = load(path("slider_crank"))
    >>> [j.type for j in slider_crank.joints], joint_positions(slider_crank)[3].tolist()
    (['R', 'R', 'R', 'P'], [2.8, 0.0])
    """
    if mechanism.motion != "planar":
        raise MechanismError(f"only planar mechanisms can be drawn; this one is {mechanism.motion}")
    pos: list[np.ndarray | None] = []
    for i, j in enumerate(mechanism.joints):
        where = joint_label(j, i)
        if j.type not in JOINT_SYMBOLS:
            drawn = ", ".join(map(repr, JOINT_SYMBOLS))
            raise MechanismError(f"{where}: a planar {j.type!r} joint cannot be drawn "
                                 f"(only {drawn} joints have a symbol)")
        for name in joint_type("planar", j.type).required:
            if getattr(j, name) is None:
                raise MechanismError(f"{where}: field {name!r} is needed to draw the joint")
        pos.append(None if j.point is None else np.asarray(j.point, float))
    body_pts: dict[str, list[np.ndarray]] = {b: [] for b in mechanism.bodies}
    for j, p in zip(mechanism.joints, pos):
        if p is not None:
            for b in j.bodies:
                body_pts[b].append(p)
    known = [p for p in pos if p is not None]
    everything = np.mean(known, axis=0) if known else np.zeros(2)
    out = []
    for j, p in zip(mechanism.joints, pos):
        if p is None:
            moving = [np.mean(body_pts[b], axis=0) for b in j.bodies
                      if body_pts[b] and b != mechanism.ground]
            fixed = [np.mean(body_pts[b], axis=0) for b in j.bodies
                     if body_pts[b] and b == mechanism.ground]
            cents = moving or fixed
            p = np.mean(cents, axis=0) if cents else everything
        out.append(np.asarray(p, float))
    return out



def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (counter-clockwise) of 2-D points, by the monotone chain."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def _area(poly: np.ndarray) -> float:
    """Area of a simple polygon (shoelace formula); 0 for fewer than three vertices."""
    if len(poly) < 3:
        return 0.0
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def draw_planar_mechanism(mechanism: Mechanism, ax: Any = None, *,
                          highlight: Sequence[Sequence[str]] | None = None,
                          labels: bool = True) -> Any:
    """Draw a planar mechanism as a kinematic sketch.

    Parameters
    ----------
    mechanism
        A planar mechanism with the geometry of every joint (``R``, ``P`` and
        ``slot`` joints).
    ax
        Matplotlib axes to draw in; default a new figure's axes.
    highlight
        Groups of body names (for example ``generic_mobility(m).rigid_subsystems``)
        to shade, one colour per group, with a legend entry per group.
    labels
        Write the body names (and the names of named joints).

    Returns
    -------
    matplotlib.axes.Axes
        The axes, with equal aspect ratio and no frame.

    Notes
    -----
    The drawing uses only the joint geometry of the file, at the analysed
    configuration; body positions are never invented except where the file
    has none:

    * a revolute (``R``) or ``slot`` joint sits at its ``point``; a pin shared
      by several bodies (one joint with three or more bodies, or several joints
      at the same point) is drawn once;
    * a prismatic (``P``) joint has only a direction, so its slider block is
      placed at the centroid of its moving body's other joint points (see
      :func:`joint_positions`) and drawn along its ``axis``;
    * a moving body is drawn between its joint points: a bar for two points, a
      lightly filled plate (convex hull) for three or more (a bar if they are
      collinear), and a short stub
      pointing away from the centre of the drawing when it has a single joint
      point (the rest of such a body is not known from the file);
    * the fixed body is not drawn as one piece (its pivots may lie far apart):
      each of its joint points gets a hatched ground symbol.

    Every artist carries a ``gid`` (see :func:`artists`).

    Raises
    ------
    MechanismError
        If the mechanism is not planar, a joint cannot be drawn, or a
        highlighted body does not exist.
    """
    import matplotlib.pyplot as plt

    positions = joint_positions(mechanism)
    groups, colour_of = _highlight_colours(mechanism, highlight)
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    P = np.array(positions)
    lo, hi = P.min(axis=0), P.max(axis=0)
    sketch = _Sketch(ax, float(np.linalg.norm(hi - lo)) or 1.0, P.mean(axis=0))
    # attachment points of every body (a shared pin attaches all its bodies)
    attach: dict[str, list[np.ndarray]] = {b: [] for b in mechanism.bodies}
    for j, p in zip(mechanism.joints, positions):
        for b in j.bodies:
            attach[b].append(p)
    for b in mechanism.bodies:
        if b != mechanism.ground:
            _draw_body(sketch, b, np.array(list({sketch.key(p): p for p in attach[b]}.values())),
                       colour_of.get(b), labels)
    _draw_ground(sketch, mechanism.ground, attach[mechanism.ground], colour_of.get(mechanism.ground), labels)
    for i, (j, p) in enumerate(zip(mechanism.joints, positions)):
        JOINT_SYMBOLS[j.type](sketch, j, p)
        if labels and j.name:
            L = sketch.L
            ax.text(p[0] - 0.03 * L, p[1] + 0.03 * L, j.name, fontsize=8, color="tab:blue",
                    ha="right", zorder=6, gid=f"label:joint:{i}")
    if groups:
        _draw_legend(ax, groups)
    pad = 0.15 * sketch.L
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_axis_off()
    if mechanism.name:
        ax.set_title(mechanism.name, fontsize=10)
    return ax


def _highlight_colours(mechanism: Mechanism, highlight: Sequence[Sequence[str]] | None
                       ) -> tuple[list[list[str]], dict[str, str]]:
    """The highlighted groups and the colour of every highlighted body (the first group naming it wins)."""
    groups = [list(g) for g in (highlight or [])]
    colour_of: dict[str, str] = {}
    for k, g in enumerate(groups):
        for b in g:
            if b not in mechanism.bodies:
                raise MechanismError(f"highlight group {k + 1} names {b!r}, which is not a body of the mechanism")
            colour_of.setdefault(b, HIGHLIGHT_COLOURS[k % len(HIGHLIGHT_COLOURS)])
    return groups, colour_of


@dataclass
class _Sketch:
    """What every drawing step needs: the axes, the drawing's size ``L``, its centre, the pins drawn so far."""

    ax: Any
    L: float
    centre: np.ndarray
    pins: set[tuple[float, float]] = field(default_factory=set)

    @property
    def r_pin(self) -> float:
        return 0.018 * self.L

    def key(self, p: np.ndarray) -> tuple[float, float]:
        """Points closer than ``1e-6 L`` get the same key (one pin, one attachment)."""
        return (round(float(p[0]) / (1e-6 * self.L)), round(float(p[1]) / (1e-6 * self.L)))


def _bar(sketch: _Sketch, pts: np.ndarray, colour: str | None, gid: str, body: str) -> None:
    """A black bar through ``pts``, shaded underneath in ``colour`` if the body is highlighted."""
    from matplotlib.lines import Line2D

    sketch.ax.add_line(Line2D(pts[:, 0], pts[:, 1], color="black", lw=3, solid_capstyle="round", zorder=2,
                              gid=f"{gid}:{body}"))
    if colour:
        sketch.ax.add_line(Line2D(pts[:, 0], pts[:, 1], color=colour, lw=12, alpha=0.5,
                                  solid_capstyle="round", zorder=1, gid=f"shade:{body}"))


def _draw_body(sketch: _Sketch, b: str, pts: np.ndarray, colour: str | None, labels: bool) -> None:
    """A moving body: a stub (one point), a bar (two or collinear points) or a plate (convex hull)."""
    from matplotlib.patches import Polygon

    L = sketch.L
    if len(pts) == 1:
        away = pts[0] - sketch.centre
        away = away / np.linalg.norm(away) if np.linalg.norm(away) > 1e-9 * L else np.array([0.0, 1.0])
        tip = pts[0] + 0.12 * L * away
        _bar(sketch, np.array([pts[0], tip]), colour, "stub", b)
    elif len(pts) == 2 or _area(_hull(pts)) < 1e-6 * L * L:
        if len(pts) > 2:        # collinear points: a bar between the two farthest apart
            far = max(((a, c) for a in range(len(pts)) for c in range(a)),
                      key=lambda ac: np.linalg.norm(pts[ac[0]] - pts[ac[1]]))
            pts = pts[list(far)]
        _bar(sketch, pts, colour, "body", b)
        tip = pts.mean(axis=0)
    else:
        sketch.ax.add_patch(Polygon(_hull(pts), closed=True, facecolor=colour or "0.85",
                                    alpha=0.6 if colour else 1.0, edgecolor="black", lw=2, zorder=1.5,
                                    gid=f"body:{b}"))
        tip = pts.mean(axis=0)
    if labels:
        sketch.ax.text(tip[0] + 0.02 * L, tip[1] + 0.02 * L, b, fontsize=9, color="0.2", zorder=6,
                       gid=f"label:{b}")


def _draw_ground(sketch: _Sketch, ground: str, points: list[np.ndarray], colour: str | None,
                 labels: bool) -> None:
    """A hatched ground symbol at every point of the fixed body, and its label."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Polygon, Rectangle

    ax, L = sketch.ax, sketch.L
    for p in {sketch.key(p): p for p in points}.values():
        w, h = 0.09 * L, 0.035 * L
        ax.add_patch(Polygon([p, p + [-0.5 * w, -1.2 * h], p + [0.5 * w, -1.2 * h]], closed=True,
                             facecolor=colour or "white", edgecolor="black", lw=1.2, zorder=2.5, gid="ground"))
        ax.add_patch(Rectangle(p + [-0.75 * w, -1.2 * h - 0.6 * h], 1.5 * w, 0.6 * h, facecolor="none",
                               edgecolor=colour or "black", hatch="////", lw=0, zorder=2.5, gid="ground"))
        ax.add_line(Line2D([p[0] - 0.75 * w, p[0] + 0.75 * w], [p[1] - 1.2 * h] * 2, color="black", lw=1.5,
                           zorder=2.6, gid="ground"))
    if labels and points:
        gp = min(points, key=lambda p: (p[1], p[0]))
        ax.text(gp[0] + 0.06 * L, gp[1] - 0.07 * L, f"{ground} (fixed)", fontsize=8, color="0.3",
                zorder=6, gid=f"label:{ground}")


def _draw_pin(sketch: _Sketch, joint: Any, p: np.ndarray) -> None:
    """Revolute joint: a white circle at ``p``, drawn once per point."""
    from matplotlib.patches import Circle

    k = sketch.key(p)
    if k not in sketch.pins:
        sketch.pins.add(k)
        sketch.ax.add_patch(Circle(p, sketch.r_pin, facecolor="white", edgecolor="black", lw=1.5, zorder=4,
                                   gid="pin"))


def _rectangle(sketch: _Sketch, p: np.ndarray, axis: Any, half: float, width: float, gid: str) -> None:
    """A white rectangle centred at ``p``, ``2 half`` long along ``axis`` and ``2 width`` wide."""
    from matplotlib.patches import Polygon

    u = unit(axis)
    nrm = np.array([-u[1], u[0]])
    corners = [p - half * u - width * nrm, p + half * u - width * nrm,
               p + half * u + width * nrm, p - half * u + width * nrm]
    sketch.ax.add_patch(Polygon(corners, closed=True, facecolor="white", edgecolor="black", lw=1.5,
                                zorder=3, gid=gid))


def _draw_slot(sketch: _Sketch, joint: Any, p: np.ndarray) -> None:
    """Pin in a slot: a slot along the joint's ``axis`` and the pin."""
    _rectangle(sketch, p, joint.axis, 0.07 * sketch.L, 1.6 * sketch.r_pin, "slot")
    _draw_pin(sketch, joint, p)


def _draw_slider(sketch: _Sketch, joint: Any, p: np.ndarray) -> None:
    """Prismatic joint: a block on a guide line along the joint's ``axis``."""
    from matplotlib.lines import Line2D

    u, g = unit(joint.axis), 0.14 * sketch.L
    sketch.ax.add_line(Line2D([p[0] - g * u[0], p[0] + g * u[0]], [p[1] - g * u[1], p[1] + g * u[1]],
                              color="black", lw=1.5, zorder=2.8, gid="slider"))
    _rectangle(sketch, p, joint.axis, 0.05 * sketch.L, 0.03 * sketch.L, "slider")


JOINT_SYMBOLS: dict[str, Callable[..., None]] = {"R": _draw_pin, "slot": _draw_slot, "P": _draw_slider}
"""How each planar joint type is drawn, ``symbol(sketch, joint, point)`` (a new planar joint type adds one)."""


def _draw_legend(ax: Any, groups: list[list[str]]) -> None:
    """One legend entry (a colour patch and the body names) per highlighted group."""
    from matplotlib.patches import Rectangle

    handles = [Rectangle((0, 0), 1, 1, facecolor=HIGHLIGHT_COLOURS[k % len(HIGHLIGHT_COLOURS)], alpha=0.6,
                         gid=f"highlight:{k + 1}") for k in range(len(groups))]
    ax.legend(handles, [", ".join(g) for g in groups], loc="upper center", bbox_to_anchor=(0.5, 0.0),
              fontsize=8, title="highlighted", title_fontsize=8, frameon=False)
