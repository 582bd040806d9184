"""A 3-D sketch of any spatial or spherical mechanism from its file: joints and their axes.

Each joint is drawn at its ``point`` (a spherical mechanism's revolutes, which
have only an axis, at the centre; a joint without a point at the centroid of
its bodies' other joint points), each body as lines between its joint points,
the fixed body grey and dashed.  Axes are drawn as segments through the joint:
revolutes, helicals and cylindricals solid, prismatic joints dotted, the two
axes of a universal joint both; ball joints as open circles; constraint lines
(``lines`` joints) as thin lines through their points.

>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from mobilitylab.mechanisms.catalogue import build
>>> ax = draw_spatial_mechanism(build("Bennett linkage"))
>>> ax.name, len(ax.lines) >= 8
('3d', True)
>>> close_figure(ax.figure)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Mechanism
from mobilitylab.viz.renderer import close_figure

__all__ = ["draw_spatial_mechanism", "joint_anchors", "save_drawing", "close_figure"]


def _as3(v: Any) -> np.ndarray:
    a = np.asarray(v, float).ravel()
    return np.concatenate([a, np.zeros(3 - a.size)]) if a.size < 3 else a[:3]


def joint_anchors(mechanism: Mechanism) -> list[np.ndarray]:
    """Where each joint is drawn in 3-D (one 3-vector per joint).

    A joint's ``point`` (planar points get ``z = 0``); for a spherical
    mechanism's joints without one, the centre; for any other joint without a
    point, the centroid of the points of its bodies' other joints (the origin if
    there are none).

    Examples
    --------
    >>> from mobilitylab.mechanisms.catalogue import build
    >>> [p.tolist() for p in joint_anchors(build("spherical four-bar"))][0]
    [0.0, 0.0, 0.0]
    """
    pos: list[np.ndarray | None] = []
    for j in mechanism.joints:
        if j.point is not None:
            pos.append(_as3(j.point))
        elif j.type == "lines" and j.lines:
            pos.append(np.mean([_as3(line["point"] if isinstance(line, dict) else line[0]) for line in j.lines],
                               axis=0))
        elif mechanism.motion == "spherical":
            pos.append(_as3(mechanism.center))
        else:
            pos.append(None)
    body_pts: dict[str, list[np.ndarray]] = {b: [] for b in mechanism.bodies}
    for j, p in zip(mechanism.joints, pos):
        if p is not None:
            for b in j.bodies:
                body_pts[b].append(p)
    out = []
    for j, p in zip(mechanism.joints, pos):
        if p is None:
            pts = [q for b in j.bodies for q in body_pts[b]]
            p = np.mean(pts, axis=0) if pts else np.zeros(3)
        out.append(p)
    return out


def _directions(joint: Any, motion: str) -> list[tuple[np.ndarray, str]]:
    """The axis directions of a joint and how to draw each (``"-"`` turning, ``":"`` sliding)."""
    out = []
    if joint.axes is not None:
        out += [(_as3(a), "-") for a in joint.axes]
    if joint.axis is not None:
        a = _as3(joint.axis)
        if motion == "planar" and joint.type == "R":
            a = np.array([0.0, 0.0, 1.0])
        out.append((a, ":" if joint.type == "P" else "-"))
    elif motion == "planar" and joint.type == "R":
        out.append((np.array([0.0, 0.0, 1.0]), "-"))
    if joint.normal is not None:
        out.append((_as3(joint.normal), "--"))
    return [(d / np.linalg.norm(d), style) for d, style in out if np.linalg.norm(d) > 0]


def draw_spatial_mechanism(mechanism: Mechanism, ax: Any = None, *, labels: bool = True,
                           axis_length: float | None = None) -> Any:
    """Draw a mechanism in 3-D: bodies between their joints, joint axes through them.

    Parameters
    ----------
    mechanism
        Any mechanism whose joints have their geometry (planar ones are drawn in
        the plane ``z = 0`` with their revolute axes along ``z``).
    ax
        Matplotlib 3-D axes to draw in; default a new figure's.
    labels
        Write the body names at the centroids of their joint points, and the
        names of named joints.
    axis_length
        Length of the drawn axis segments; default 40 % of the mechanism's size.

    Returns
    -------
    mpl_toolkits.mplot3d.axes3d.Axes3D
        The axes.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from mobilitylab.mechanisms.catalogue import build
    >>> ax = draw_spatial_mechanism(build("Stewart platform (SPS legs)"), labels=False)
    >>> len(ax.lines) > 18
    True
    >>> close_figure(ax.figure)
    """
    import matplotlib.pyplot as plt

    if ax is None:
        fig = plt.figure(figsize=(6.5, 5.5))
        ax = fig.add_subplot(projection="3d")
    anchors = joint_anchors(mechanism)
    pts = np.array(anchors) if anchors else np.zeros((1, 3))
    size = float(np.max(np.ptp(pts, axis=0))) or 1.0
    length = axis_length if axis_length is not None else 0.4 * size
    # bodies: a polyline through their joint points, in joint order (closed for three or more)
    body_pts: dict[str, list[np.ndarray]] = {b: [] for b in mechanism.bodies}
    for j, p in zip(mechanism.joints, anchors):
        for b in j.bodies:
            body_pts[b].append(p)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (body, bp) in enumerate(body_pts.items()):
        if not bp:
            continue
        poly = np.array(bp + ([bp[0]] if len(bp) > 2 else []))
        fixed = body == mechanism.ground
        ax.plot(poly[:, 0], poly[:, 1], poly[:, 2], color="0.55" if fixed else colours[k % len(colours)],
                lw=1.5 if fixed else 2.5, ls="--" if fixed else "-")
        if labels:
            c = np.mean(bp, axis=0)
            ax.text(c[0], c[1], c[2], f" {body}", color="0.4" if fixed else "k", fontsize=8)
    # joints: axes through the anchor, balls as circles, constraint lines
    for i, (j, p) in enumerate(zip(mechanism.joints, anchors)):
        for d, style in _directions(j, mechanism.motion):
            seg = np.array([p - 0.5 * length * d, p + 0.5 * length * d])
            ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color="k", lw=1.2, ls=style)
        if j.type in ("S", "E") or j.point is not None:
            ax.plot([p[0]], [p[1]], [p[2]], marker="o", ms=6 if j.type == "S" else 4,
                    mfc="white" if j.type == "S" else "k", mec="k", ls="none")
        for line in (j.lines or []):
            q = _as3(line["point"] if isinstance(line, dict) else line[0])
            d = _as3(line["direction"] if isinstance(line, dict) else line[1])
            d = d / (np.linalg.norm(d) or 1.0)
            seg = np.array([q - 0.5 * length * d, q + 0.5 * length * d])
            ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color="tab:red", lw=1.0)
        if labels and j.name:
            ax.text(p[0], p[1], p[2], f"  {j.name}", color="0.25", fontsize=7)
    lo, hi = pts.min(axis=0) - 0.3 * length, pts.max(axis=0) + 0.3 * length
    mid, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo))
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    if mechanism.name:
        ax.set_title(mechanism.name, fontsize=10)
    return ax


def save_drawing(mechanism: Mechanism, path: str | Path, *, three_d: bool = False) -> Path:
    """Draw ``mechanism`` into the picture file ``path`` (``.svg``, ``.png`` or ``.pdf``).

    A planar mechanism is drawn as the chapters sketch it
    (:func:`~mobilitylab.viz.planar.draw_planar_mechanism`), any other (or a
    planar one with ``three_d=True``) with :func:`draw_spatial_mechanism`.  No
    pyplot figure is opened, so this works without a display and leaves a
    notebook's figures alone.

    Raises
    ------
    MechanismError
        If the file name has another ending, or the file cannot be written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from mobilitylab.mechanisms.catalogue import build
    >>> out = save_drawing(build("planar four-bar"), pathlib.Path(tempfile.mkdtemp()) / "fourbar.svg")
    >>> out.read_text()[:5]
    '<?xml'
    """
    from matplotlib.figure import Figure

    out = Path(path)
    if out.suffix.lower() not in (".svg", ".png", ".pdf"):
        raise MechanismError(f"{out}: the picture must end in .svg, .png or .pdf")
    if mechanism.motion == "planar" and not three_d:
        from mobilitylab.viz.planar import draw_planar_mechanism

        fig = Figure(figsize=(6.5, 5.0))
        draw_planar_mechanism(mechanism, fig.add_subplot())
    else:
        fig = Figure(figsize=(6.5, 5.5))
        draw_spatial_mechanism(mechanism, fig.add_subplot(projection="3d"))
    try:
        fig.savefig(out, bbox_inches="tight")
    except OSError as err:
        raise MechanismError(f"{out}: cannot write the picture ({err.strerror or err})") from None
    return out
