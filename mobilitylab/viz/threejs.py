"""Posed 3-D scenes for the browser: meshes once, one rigid pose per body and frame, compactly packed.

A :class:`PosedScene` holds what a three.js viewer needs to show a mechanism that
the reader poses with sliders and turns with the mouse
(:func:`mobilitylab.notebook.viewer3d.show` draws it):

* the bodies (:class:`Body3D`): triangle meshes in body coordinates, split into
  coloured :class:`Part` s (plates, joint axes, balls), with labels
  (:class:`Label`: body numbers, joint names) fixed to the body;
* the frames: for every combination of the slider values (:class:`Control`,
  row-major: the first control varies slowest) a rotation and a translation of
  every body, ``world = R @ body + t``;
* a readout of angles per frame (:class:`Readout`) and a plot of a curve with
  markers that follow the sliders (:class:`Plot`).

:meth:`PosedScene.to_json` packs it: vertices as float32, faces as uint16 or
uint32, poses as int16 unit quaternions and int16 translations (scaled to the
largest translation), readouts and curves as float32, all base64.  The
largest error of a packed pose is about ``3e-5`` of the scene's size (checked by
:func:`unpack_poses`).

The scenes of the book: :func:`trihedral_view` (Sect. 4.2.4),
:func:`line_bricard_view` (Sect. 4.2.5) and :func:`coupling_view`
(Sect. 4.2.6, next to Hooke's joint).

Examples
--------
>>> view = trihedral_view(step_deg=10.0)
>>> view.n_frames, len(view.bodies), [c.key for c in view.controls]
(50, 6, ['branch', 'phi1'])
>>> 0 < view.nbytes() < 60_000
True
"""

from __future__ import annotations

import base64
import json
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.mechanisms.chains import ChainConfiguration, body_plates, flap_lengths
from mobilitylab.viz.chains import BODY_COLORS, _axis_segments

__all__ = [
    "Part", "Label", "Body3D", "Control", "Readout", "Curve", "Plot", "PosedScene",
    "quaternion_xyzw", "pack", "unpack", "unpack_poses", "tube", "ball", "slab", "merge_parts",
    "chain_bodies", "chain_poses", "trihedral_view", "line_bricard_view", "coupling_view",
    "AXIS_COLOR", "POSE_SCALE",
]

AXIS_COLOR = "#222222"
"""Colour of the joint axes (dark rods)."""

POSE_SCALE = 32767
"""int16 full scale used for packed quaternions and translations."""


# --------------------------------------------------------------------------- data classes
@dataclass
class Part:
    """One coloured triangle mesh of a body, in body coordinates.

    Parameters
    ----------
    vertices
        Shape ``(V, 3)``.
    faces
        Shape ``(F, 3)``, vertex indices, counter-clockwise seen from outside.
    color
        ``"#rrggbb"``.
    opacity
        1 for opaque, less for a see-through part (e.g. a plane of symmetry).
    """

    vertices: np.ndarray
    faces: np.ndarray
    color: str
    opacity: float = 1.0

    def __post_init__(self) -> None:
        self.vertices = np.asarray(self.vertices, float).reshape(-1, 3)
        self.faces = np.asarray(self.faces, np.int64).reshape(-1, 3)
        if not np.all(np.isfinite(self.vertices)):
            raise MechanismError("part: vertices must be finite numbers")
        if self.faces.size and (self.faces.min() < 0 or self.faces.max() >= len(self.vertices)):
            raise MechanismError(f"part: face indices must lie in 0 .. {len(self.vertices) - 1}")
        if not 0 < self.opacity <= 1:
            raise MechanismError(f"part: opacity must lie in (0, 1], got {self.opacity!r}")


@dataclass
class Label:
    """A text fixed to a body: ``kind`` ``"body"`` (a number on a disc) or ``"joint"`` (plain text)."""

    text: str
    point: Sequence[float]
    kind: str = "body"

    def __post_init__(self) -> None:
        self.point = np.asarray(self.point, float).reshape(3)
        if self.kind not in ("body", "joint", "note"):
            raise MechanismError(f"label {self.text!r}: kind must be 'body', 'joint' or 'note', got {self.kind!r}")


@dataclass
class Body3D:
    """A rigid body of a scene: its parts and labels (body coordinates) and the colour of its label."""

    name: str
    parts: list[Part]
    labels: list[Label] = field(default_factory=list)
    color: str = "#7f7f7f"


@dataclass
class Control:
    """A slider (``kind="range"``) or a choice (``kind="select"``) over ``values``.

    ``label`` names the value in the readout and for assistive technology
    (``aria-valuetext`` is ``"<label> = <value><unit>"``); ``initial`` is the
    index of the value shown first.
    """

    key: str
    label: str
    values: Sequence[float]
    unit: str = "°"
    decimals: int = 0
    kind: str = "range"
    initial: int = 0

    def __post_init__(self) -> None:
        self.values = [float(v) for v in self.values]
        if not self.values:
            raise MechanismError(f"control {self.key!r} has no values")
        if self.kind not in ("range", "select"):
            raise MechanismError(f"control {self.key!r}: kind must be 'range' or 'select', got {self.kind!r}")
        if not 0 <= self.initial < len(self.values):
            raise MechanismError(f"control {self.key!r}: initial index {self.initial} outside 0 .. "
                                 f"{len(self.values) - 1}")


@dataclass
class Readout:
    """One number per frame, shown as ``"<label> = <value><unit>"``."""

    label: str
    values: np.ndarray
    unit: str = "°"
    decimals: int = 1


@dataclass
class Curve:
    """A polyline of the plot."""

    label: str
    x: np.ndarray
    y: np.ndarray
    color: str = "#1f77b4"
    dashed: bool = False


@dataclass
class Plot:
    """A plot of curves with markers that follow the sliders.

    Parameters
    ----------
    xlabel, ylabel
        Axis labels.
    xlim, ylim
        Axis ranges.
    xticks, yticks
        Tick positions.
    groups
        Lists of curves; frame ``f`` shows ``groups[frame_group[f]]``.
    frame_group
        Shape ``(frames,)``.
    markers
        Shape ``(frames, M, 2)``: the ``(x, y)`` of ``M`` markers per frame.
    marker_colors
        ``M`` colours.
    """

    xlabel: str
    ylabel: str
    xlim: tuple[float, float]
    ylim: tuple[float, float]
    xticks: Sequence[float]
    yticks: Sequence[float]
    groups: list[list[Curve]]
    frame_group: np.ndarray
    markers: np.ndarray
    marker_colors: Sequence[str]


@dataclass
class PosedScene:
    """Bodies, their poses in every frame, the sliders, the readout and the plot of one 3-D view.

    Parameters
    ----------
    title
        Shown above the view.
    bodies
        The bodies.
    rotations, translations
        Shapes ``(frames, bodies, 3, 3)`` and ``(frames, bodies, 3)``.
    controls
        The sliders; ``frames`` must be the product of their lengths.
    readouts
        Numbers shown per frame.
    plot
        The curve plot, or None.
    view
        Initial camera direction ``(azimuth, elevation)`` in degrees about the
        ``z`` axis, which points up on the screen.
    zoom
        Magnification of the first view (1: the bounding sphere of the first
        pose just fits).
    notes
        Lines of text shown under the readout.
    """

    title: str
    bodies: list[Body3D]
    rotations: np.ndarray
    translations: np.ndarray
    controls: list[Control]
    readouts: list[Readout] = field(default_factory=list)
    plot: Plot | None = None
    view: tuple[float, float] = (-60.0, 25.0)
    notes: list[str] = field(default_factory=list)
    zoom: float = 1.3

    def __post_init__(self) -> None:
        self.rotations = np.asarray(self.rotations, float)
        self.translations = np.asarray(self.translations, float)
        F = int(np.prod([len(c.values) for c in self.controls])) if self.controls else 1
        B = len(self.bodies)
        if self.rotations.shape != (F, B, 3, 3) or self.translations.shape != (F, B, 3):
            raise MechanismError(f"posed scene {self.title!r}: need rotations of shape {(F, B, 3, 3)} and "
                                 f"translations {(F, B, 3)} for {F} frames of {B} bodies, got "
                                 f"{self.rotations.shape} and {self.translations.shape}")
        for r in self.readouts:
            if np.shape(r.values) != (F,):
                raise MechanismError(f"readout {r.label!r} needs {F} values, got shape {np.shape(r.values)}")
        if self.plot is not None:
            if np.shape(self.plot.frame_group) != (F,) or np.shape(self.plot.markers)[:1] != (F,):
                raise MechanismError(f"plot: frame_group and markers need {F} rows")

    @property
    def n_frames(self) -> int:
        """Number of frames (product of the controls' lengths)."""
        return int(self.rotations.shape[0])

    def frame_index(self, **values: float) -> int:
        """The frame showing the given control values (nearest value of each control).

        >>> v = trihedral_view(step_deg=10.0)
        >>> v.frame_index(branch=2, phi1=-210.0)
        25
        """
        index = 0
        for c in self.controls:
            if c.key not in values:
                raise MechanismError(f"frame_index: no value for control {c.key!r}")
            i = int(np.argmin(np.abs(np.asarray(c.values) - float(values[c.key]))))
            index = index * len(c.values) + i
        return index

    def to_json(self) -> dict[str, Any]:
        """The packed scene (base64 arrays), as read by the viewer's JavaScript."""
        bodies = []
        for b in self.bodies:
            parts = []
            for p in b.parts:
                big = len(p.vertices) > 65535
                parts.append({"color": p.color, "opacity": p.opacity, "pos": pack(p.vertices, "<f4"),
                              "idx": pack(p.faces, "<u4" if big else "<u2"), "idx32": big})
            labels = [[lab.text, *np.round(lab.point, 5).tolist(), lab.kind] for lab in b.labels]
            bodies.append({"name": b.name, "color": b.color, "parts": parts, "labels": labels})
        q, t, tscale = _pack_poses(self.rotations, self.translations)
        out: dict[str, Any] = {
            "title": self.title, "bodies": bodies, "frames": self.n_frames, "q": q, "t": t, "tscale": tscale,
            "view": list(self.view), "zoom": float(self.zoom), "notes": list(self.notes),
            "controls": [{"key": c.key, "label": c.label, "values": [round(v, 6) for v in c.values],
                          "unit": c.unit, "decimals": c.decimals, "kind": c.kind, "initial": c.initial}
                         for c in self.controls],
            "readouts": [{"label": r.label, "values": pack(r.values, "<f4"), "unit": r.unit,
                          "decimals": r.decimals} for r in self.readouts],
        }
        if self.plot is not None:
            p = self.plot
            out["plot"] = {
                "xlabel": p.xlabel, "ylabel": p.ylabel, "xlim": [float(v) for v in p.xlim],
                "ylim": [float(v) for v in p.ylim], "xticks": [float(v) for v in p.xticks],
                "yticks": [float(v) for v in p.yticks],
                "groups": [[{"label": c.label, "color": c.color, "dashed": c.dashed,
                             "xy": pack(np.column_stack([c.x, c.y]), "<f4")} for c in g] for g in p.groups],
                "frameGroup": pack(p.frame_group, "<u2"), "markers": pack(p.markers, "<f4"),
                "markerColors": list(p.marker_colors), "nMarkers": int(np.shape(p.markers)[1]),
            }
        return out

    def json_text(self) -> str:
        """:meth:`to_json` as compact JSON text, safe inside an HTML ``<script>`` element."""
        return json.dumps(self.to_json(), separators=(",", ":"), ensure_ascii=False).replace("</", "<\\/")

    def nbytes(self) -> int:
        """Size in bytes (UTF-8) of :meth:`json_text`: what the view adds to a page besides its code."""
        return len(self.json_text().encode("utf-8"))


# --------------------------------------------------------------------------- packing
def pack(array: Any, dtype: str) -> str:
    """Base64 of the array's bytes as ``dtype`` (little-endian, C order).

    >>> pack([1.0, 2.0], "<f4")
    'AACAPwAAAEA='
    >>> unpack('AACAPwAAAEA=', "<f4").tolist()
    [1.0, 2.0]
    """
    return base64.b64encode(np.ascontiguousarray(np.asarray(array), dtype=dtype).tobytes()).decode("ascii")


def unpack(text: str, dtype: str) -> np.ndarray:
    """Inverse of :func:`pack` (a flat array)."""
    return np.frombuffer(base64.b64decode(text), dtype=dtype)


def quaternion_xyzw(R: Any) -> np.ndarray:
    """Unit quaternions ``(x, y, z, w)`` of rotation matrices (shape ``(..., 3, 3)``), with ``w >= 0``.

    >>> from mobilitylab.core.kinematics import rotation
    >>> np.round(quaternion_xyzw(rotation([0, 0, 1], np.pi / 2)), 6).tolist()
    [0.0, 0.0, 0.707107, 0.707107]
    """
    R = np.asarray(R, float)
    shape = R.shape[:-2]
    R = R.reshape(-1, 3, 3)
    q = np.empty((len(R), 4))
    for k, m in enumerate(R):
        # Shepperd: start from the largest of w^2, x^2, y^2, z^2 (stable for every rotation)
        d = np.array([m[0, 0] + m[1, 1] + m[2, 2], m[0, 0], m[1, 1], m[2, 2]])
        i = int(np.argmax(d))
        if i == 0:
            w = 0.5 * np.sqrt(max(1.0 + d[0], 0.0))
            x, y, z = (m[2, 1] - m[1, 2]) / (4 * w), (m[0, 2] - m[2, 0]) / (4 * w), (m[1, 0] - m[0, 1]) / (4 * w)
        elif i == 1:
            x = 0.5 * np.sqrt(max(1.0 + m[0, 0] - m[1, 1] - m[2, 2], 0.0))
            w, y, z = (m[2, 1] - m[1, 2]) / (4 * x), (m[0, 1] + m[1, 0]) / (4 * x), (m[0, 2] + m[2, 0]) / (4 * x)
        elif i == 2:
            y = 0.5 * np.sqrt(max(1.0 - m[0, 0] + m[1, 1] - m[2, 2], 0.0))
            w, x, z = (m[0, 2] - m[2, 0]) / (4 * y), (m[0, 1] + m[1, 0]) / (4 * y), (m[1, 2] + m[2, 1]) / (4 * y)
        else:
            z = 0.5 * np.sqrt(max(1.0 - m[0, 0] - m[1, 1] + m[2, 2], 0.0))
            w, x, y = (m[1, 0] - m[0, 1]) / (4 * z), (m[0, 2] + m[2, 0]) / (4 * z), (m[1, 2] + m[2, 1]) / (4 * z)
        v = np.array([x, y, z, w])
        v /= np.linalg.norm(v)
        q[k] = v if v[3] >= 0 else -v
    return q.reshape(*shape, 4)


def _pack_poses(rotations: np.ndarray, translations: np.ndarray) -> tuple[str, str, float]:
    q = quaternion_xyzw(rotations)
    tscale = float(max(np.abs(translations).max(), 1e-12))
    qi = np.round(q * POSE_SCALE).astype("<i2")
    ti = np.round(translations / tscale * POSE_SCALE).astype("<i2")
    return pack(qi, "<i2"), pack(ti, "<i2"), tscale


def unpack_poses(scene: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """Rotations and translations back from :meth:`PosedScene.to_json` (as the viewer reads them).

    >>> v = trihedral_view(step_deg=30.0)
    >>> R, t = unpack_poses(v.to_json())
    >>> bool(np.abs(R - v.rotations).max() < 1e-4 and np.abs(t - v.translations).max() < 1e-4)
    True
    """
    F, B = scene["frames"], len(scene["bodies"])
    q = unpack(scene["q"], "<i2").astype(float).reshape(F, B, 4) / POSE_SCALE
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = np.moveaxis(q, -1, 0)
    R = np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                  np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                  np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)
    t = unpack(scene["t"], "<i2").astype(float).reshape(F, B, 3) / POSE_SCALE * scene["tscale"]
    return R, t


# --------------------------------------------------------------------------- mesh pieces
def tube(p: Sequence[float], q: Sequence[float], radius: float, sections: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of a closed cylinder from ``p`` to ``q``.

    >>> v, f = tube([0, 0, 0], [0, 0, 2], 0.1, sections=8)
    >>> v.shape, f.shape, float(v[:, 2].max())
    ((18, 3), (32, 3), 2.0)
    """
    p, q = np.asarray(p, float), np.asarray(q, float)
    axis = q - p
    length = float(np.linalg.norm(axis))
    if length == 0 or not radius > 0:
        raise MechanismError("tube: the end points must differ and the radius must be positive")
    u = axis / length
    a = np.cross(u, [1.0, 0, 0] if abs(u[0]) < 0.9 else [0, 1.0, 0])
    a /= np.linalg.norm(a)
    b = np.cross(u, a)
    ang = 2 * np.pi * np.arange(sections) / sections
    ring = radius * (np.cos(ang)[:, None] * a + np.sin(ang)[:, None] * b)
    verts = np.vstack([p + ring, q + ring, p, q])
    n = sections
    faces = []
    for i in range(n):
        j = (i + 1) % n
        faces += [[i, j, n + j], [i, n + j, n + i], [2 * n, j, i], [2 * n + 1, n + i, n + j]]
    return verts, np.array(faces)


def ball(center: Sequence[float], radius: float, subdivisions: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of a sphere (an icosphere).

    >>> v, f = ball([1, 0, 0], 0.5, subdivisions=1)
    >>> len(f), round(float(np.linalg.norm(v - [1, 0, 0], axis=1).max()), 6)
    (80, 0.5)
    """
    import trimesh

    s = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    return np.asarray(s.vertices) + np.asarray(center, float), np.asarray(s.faces)


def slab(origin: Sequence[float], a: Sequence[float], b: Sequence[float],
         thickness: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of a thin box: the parallelogram ``origin + s a + t b`` thickened along its normal.

    >>> v, f = slab([0, 0, 0], [1, 0, 0], [0, 1, 0], 0.1)
    >>> v.shape, f.shape
    ((8, 3), (12, 3))
    """
    import trimesh

    o, a, b = (np.asarray(x, float) for x in (origin, a, b))
    n = np.cross(a, b)
    n = thickness * n / np.linalg.norm(n)
    frame = np.eye(4)
    frame[:3, 0], frame[:3, 1], frame[:3, 2] = a, b, n
    frame[:3, 3] = o + 0.5 * (a + b)
    box = trimesh.creation.box(extents=[1.0, 1.0, 1.0])
    v = np.asarray(box.vertices) @ frame[:3, :3].T + frame[:3, 3]
    return v, np.asarray(box.faces)


def merge_parts(pieces: Sequence[tuple[np.ndarray, np.ndarray]], color: str) -> Part:
    """One :class:`Part` of several ``(vertices, faces)`` pieces.

    >>> merge_parts([tube([0, 0, 0], [1, 0, 0], 0.1, 8), tube([0, 0, 0], [0, 1, 0], 0.1, 8)], "#000000").faces.shape
    (64, 3)
    """
    verts, faces, offset = [], [], 0
    for v, f in pieces:
        verts.append(np.asarray(v, float))
        faces.append(np.asarray(f) + offset)
        offset += len(v)
    return Part(np.vstack(verts), np.vstack(faces), color)


# --------------------------------------------------------------------------- closed chains
def _color(b: int) -> str:
    return BODY_COLORS[b % len(BODY_COLORS)]


def chain_bodies(reference: ChainConfiguration, plates: np.ndarray, hinge: Sequence[float],
                 thickness: float = 0.02, rod: float = 0.018, axis_extra: float = 0.3) -> list[Body3D]:
    """Bodies of a closed chain at its ``reference`` pose (body coordinates = fixed frame there).

    Parameters
    ----------
    reference
        The configuration in which body coordinates are taken (its rotations
        should be the identity, as in the cube configurations of the book).
    plates
        Shape ``(N, K, 3, 3)`` or ``(N, 3, 3)``: the triangular plates of each
        body at ``reference``.
    hinge
        Signed length of each joint's hinge along ``reference.axes`` (joint
        ``k`` is drawn as a dark rod over its hinge, lengthened by
        ``axis_extra`` at both ends, and fixed to body ``k``).
    thickness, rod
        Plate thickness and axis radius.
    axis_extra
        How far the rods reach beyond the hinges.

    Examples
    --------
    >>> cfg = ChainConfiguration.from_axes([[1, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 0, 1]])
    >>> bodies = chain_bodies(cfg, body_plates(cfg, 0.5), [0.5, 0.5])
    >>> [b.name for b in bodies], [lab.text for lab in bodies[0].labels]
    (['0', '1'], ['0', '1'])
    """
    from mobilitylab.viz.meshes import thick_triangle

    n = reference.n_bodies
    plates = np.asarray(plates, float).reshape(n, -1, 3, 3)
    segs = _axis_segments(reference, flap_lengths(reference, hinge), axis_extra)
    bodies = []
    for b in range(n):
        col = _color(b)
        plate = merge_parts([thick_triangle(tri, thickness) for tri in plates[b]], col)
        axis = merge_parts([tube(segs[b][0], segs[b][1], rod, 12)], AXIS_COLOR)
        centre = plates[b].reshape(-1, 3).mean(axis=0)
        labels = [Label(reference.body_names[b], centre, "body"),
                  Label(reference.joint_names[b], segs[b][1], "joint")]
        bodies.append(Body3D(reference.body_names[b], [plate, axis], labels, col))
    return bodies


def chain_poses(reference: ChainConfiguration, reference_points: np.ndarray,
                frames: Sequence[ChainConfiguration], points: Callable[[ChainConfiguration], np.ndarray],
                tol: float = 1e-8) -> tuple[np.ndarray, np.ndarray]:
    """Rigid pose of every body in every frame, relative to ``reference``.

    The rotation of body ``b`` is ``frame.rotations[b] @ reference.rotations[b].T``;
    the translation moves the body's points (``points(config)[b]``, e.g. its
    plate corners) onto their place in the frame.  Raises if the points do
    not move rigidly (a mismatch above ``tol``): this checks that the meshes
    are fixed to their bodies.

    Returns
    -------
    tuple of numpy.ndarray
        Shapes ``(frames, N, 3, 3)`` and ``(frames, N, 3)``.

    Examples
    --------
    >>> from mobilitylab.mechanisms import bricard_trihedral as tri
    >>> ref = tri.configuration(0.0)
    >>> f = lambda c: body_plates(c, 0.5).reshape(6, -1, 3)
    >>> R, t = chain_poses(ref, f(ref), [tri.configuration(-0.5)], f)
    >>> R.shape, t.shape
    ((1, 6, 3, 3), (1, 6, 3))
    """
    n = reference.n_bodies
    P0 = np.asarray(reference_points, float).reshape(n, -1, 3)
    Rs = np.empty((len(frames), n, 3, 3))
    ts = np.empty((len(frames), n, 3))
    for f, cfg in enumerate(frames):
        P = np.asarray(points(cfg), float).reshape(n, -1, 3)
        for b in range(n):
            R = cfg.rotations[b] @ reference.rotations[b].T
            t = P[b].mean(axis=0) - R @ P0[b].mean(axis=0)
            err = float(np.abs(P0[b] @ R.T + t - P[b]).max())
            if err > tol:
                raise MechanismError(f"body {reference.body_names[b]} does not move rigidly between the "
                                     f"reference and frame {f} (mismatch {err:.3g})")
            Rs[f, b], ts[f, b] = R, t
    return Rs, ts


def _grid(lo: float, hi: float, step: float) -> np.ndarray:
    """``lo``, the multiples of ``step`` strictly inside, ``hi`` (no two closer than step / 8)."""
    inner = np.arange(np.ceil(lo / step) * step, hi, step)
    inner = inner[(inner - lo > step / 8) & (hi - inner > step / 8)]
    return np.concatenate([[lo], inner, [hi]])


def _ticks(lo: float, hi: float, step: float) -> list[float]:
    return [float(v) for v in np.arange(np.ceil(lo / step) * step, hi + 1e-9, step)]


def trihedral_view(step_deg: float = 2.0, gamma_deg: float = 28.0, initial_deg: float = -40.0) -> PosedScene:
    """The trihedral Bricard mechanism (Sect. 4.2.4) posed by ``phi_1`` and the assembly branch.

    ``phi_1`` runs over the whole range ``[-210, 30]`` degrees in steps of
    ``step_deg``; the plates are the cardboard flaps of angle ``gamma_deg``
    (collision-free below 30°).  The plot is ``phi_2`` against ``phi_1``
    (both branches, the closed curve of Fig. 4.7).
    """
    from mobilitylab.mechanisms import bricard_trihedral as tri

    lo, hi = tri.PHI1_RANGE_DEG
    phi1s = _grid(lo, hi, step_deg)
    flap = tri.flap_length(np.radians(gamma_deg))
    ref = tri.configuration(0.0)

    def pts(c: ChainConfiguration) -> np.ndarray:
        return body_plates(c, flap).reshape(6, -1, 3)

    frames, phi2 = [], []
    for branch in (1, 2):
        for p in phi1s:
            frames.append(tri.configuration(np.radians(p), branch))
            phi2.append(np.degrees(tri.phi2_of(np.radians(p), branch)))
    R, t = chain_poses(ref, pts(ref), frames, pts)
    bodies = chain_bodies(ref, body_plates(ref, flap), flap)
    phi2 = np.array(phi2)
    phi1_all = np.tile(phi1s, 2)
    controls = [Control("branch", "branch", [1, 2], unit="", kind="select"),
                Control("phi1", "φ1", phi1s, decimals=0, initial=int(np.argmin(np.abs(phi1s - initial_deg))))]
    fine = np.linspace(lo, hi, 481)
    curves = [Curve(f"branch {k}", fine, [np.degrees(tri.phi2_of(np.radians(p), k)) for p in fine],
                    color=c, dashed=k == 2) for k, c in ((1, "#0072B2"), (2, "#D55E00"))]
    plot = Plot("φ1 [°]", "φ2 [°]", (lo, hi), (-30.0, 210.0), _ticks(lo, hi, 30), _ticks(-30, 210, 30),
                [curves], np.zeros(len(frames), int), np.column_stack([phi1_all, phi2])[:, None, :], ["#111111"])
    readouts = [Readout("φ1 = φ3 = φ5", phi1_all), Readout("φ2 = φ4 = φ6", phi2)]
    return PosedScene("Trihedral Bricard mechanism (Sect. 4.2.4)", bodies, R, t, controls, readouts, plot,
                      view=(-55.0, 22.0),
                      notes=[f"cardboard flaps with γ = {gamma_deg:g}°; drag to turn, wheel or pinch to zoom"])


def line_bricard_view(step_deg: float = 2.0, leg: float = 0.5, initial_deg: float = 30.0) -> PosedScene:
    """The line-symmetric Bricard mechanism (Sect. 4.2.5) posed by ``phi_1`` and the branch ``k`` of (4.37).

    ``phi_1`` runs over ``[PHI1_MIN, PHI1_MAX]`` (about ``-21.47°`` to
    ``201.47°``, both ends included) in steps of at most ``step_deg``; the plot
    is ``phi_2`` against ``phi_1`` on both branches (Fig. 4.9).
    """
    from mobilitylab.mechanisms import bricard_line as bl

    lo, hi = np.degrees(bl.PHI1_MIN), np.degrees(bl.PHI1_MAX)
    phi1s = _grid(lo, hi, step_deg)
    ref = bl.configuration(np.zeros(6))

    def pts(c: ChainConfiguration) -> np.ndarray:
        return bl.body_plates(c, leg)

    frames, ang = [], []
    for branch in (1, 2):
        for p in phi1s:
            cfg = bl.solve(np.radians(p), branch)
            frames.append(cfg)
            ang.append(np.degrees(cfg.angles))
    R, t = chain_poses(ref, pts(ref), frames, pts)
    # joint k runs along the edge from corner Q_k to Q_(k+1)
    hinge = [float((ref.points[(k + 1) % 6] - ref.points[k]) @ ref.axes[k]) for k in range(6)]
    bodies = chain_bodies(ref, bl.body_plates(ref, leg), hinge, axis_extra=0.15)
    ang = np.array(ang)
    controls = [Control("branch", "branch k", [1, 2], unit="", kind="select", initial=1),
                Control("phi1", "φ1", phi1s, decimals=1, initial=int(np.argmin(np.abs(phi1s - initial_deg))))]
    fine = np.linspace(bl.PHI1_MIN, bl.PHI1_MAX, 481)
    curves = [Curve(f"k = {k}", np.degrees(fine), [np.degrees(bl.phi2_branch(p, k)) for p in fine],
                    color=c, dashed=k == 2) for k, c in ((1, "#0072B2"), (2, "#D55E00"))]
    plot = Plot("φ1 [°]", "φ2 [°]", (-30.0, 210.0), (-100.0, 100.0), _ticks(-30, 210, 30), _ticks(-90, 90, 45),
                [curves], np.zeros(len(frames), int), ang[:, None, :2][:, :, [0, 1]], ["#111111"])
    readouts = [Readout("φ1 = −φ4", ang[:, 0]), Readout("φ2 = φ5", ang[:, 1]), Readout("φ3 = −φ6", ang[:, 2])]
    return PosedScene("Line-symmetric Bricard mechanism (Sect. 4.2.5)", bodies, R, t, controls, readouts, plot,
                      view=(-50.0, 25.0), notes=["drag to turn, wheel or pinch to zoom"])


def _wrap(deg: np.ndarray) -> np.ndarray:
    """Angles in degrees mapped to ``[0, 360)`` (rounding just below 360 shown as 0)."""
    return np.mod(np.round(np.asarray(deg, float), 6), 360.0)


def _bearing(x: float) -> tuple[np.ndarray, np.ndarray]:
    """A bearing block of the frame around the point ``(x, 0, 0)`` of a shaft axis."""
    return slab([x - 0.1, -0.3, 0.0], [0.2, 0, 0], [0, 0.6, 0], 0.6)


def _yoke(direction: int, arm_axis: int, half: float, reach: float,
          radius: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """A fork in body coordinates: a bar across at ``x = direction * reach`` and two prongs to the cross."""
    e = np.zeros(3)
    e[arm_axis] = half
    base = np.array([direction * reach, 0.0, 0.0])
    return [tube(base - e, base + e, radius), tube(base + e, e, radius), tube(base - e, -e, radius)]


def _shaft_pieces(sign: float, L: float, r_shaft: float) -> list:
    """A shaft of the coupling from its bearing at ``x = sign * L`` to the centre, with a flag showing its angle."""
    flag_at = sign * 0.75 * L
    return [tube([sign * L, 0, 0], [0, 0, 0], r_shaft),
            slab([flag_at - 0.15, 0, 0], [0.3, 0, 0], [0, 0, 0.8], 0.04)]


def _coupling_bodies(cp: Any, r_shaft: float = 0.12, r_arm: float = 0.08, r_axis: float = 0.04) -> list[Body3D]:
    """The frame, shafts 1 and 2, links 3 and 4 and the plane Sigma of the homokinetic coupling, in body coordinates.

    Shaft 2 and link 4 are the mirror images (by ``M0``) of shaft 1 and link 3, as in :mod:`couplings`.
    """
    from mobilitylab.mechanisms.couplings import M0

    L = cp.bearing
    p, u, s = np.asarray(cp.p1, float), np.asarray(cp.u1, float), np.asarray(cp.s0, float)
    u = u / np.linalg.norm(u)
    q, v = M0 @ p, M0 @ u
    sh1 = _shaft_pieces(-1.0, L, r_shaft) + [tube([p[0], 0, 0], p, r_arm)]
    sh2 = _shaft_pieces(1.0, L, r_shaft) + [tube([q[0], 0, 0], q, r_arm)]
    return [
        Body3D("0", [merge_parts([_bearing(-L)], _color(0))],
               [Label("0", [-L, 0, 0.55]), Label("R3", [-L, 0, -0.6], "joint"),
                Label("plane-symmetric coupling", [-L - 0.3, 0, 1.05], "note")], _color(0)),
        Body3D("1", [merge_parts(sh1 + [ball([0, 0, 0], 0.22)], _color(1)),
                     merge_parts([tube(p - 0.45 * u, p + 0.45 * u, r_axis)], AXIS_COLOR)],
               [Label("1", [-0.5 * L, 0, 0.15]), Label("R1", p + 0.5 * u, "joint"),
                Label("S1", [0, 0, -0.3], "joint")], _color(1)),
        Body3D("2", [merge_parts(sh2, _color(2)), merge_parts([tube(q - 0.45 * v, q + 0.45 * v, r_axis)], AXIS_COLOR)],
               [Label("2", [0.5 * L, 0, 0.15]), Label("R2", q + 0.5 * v, "joint")], _color(2)),
        Body3D("3", [merge_parts([tube(p, s, r_arm), ball(s, 0.13)], _color(3))],
               [Label("3", 0.5 * (p + s)), Label("S2", s + [0, 0.25, 0], "joint")], _color(3)),
        Body3D("4", [merge_parts([tube(q, M0 @ s, r_arm)], _color(4))], [Label("4", 0.5 * (q + M0 @ s))], _color(4)),
        Body3D("0", [merge_parts([_bearing(L)], _color(0))], [], _color(0)),
        Body3D("Σ", [Part(*slab([0, -1.8, -1.8], [0, 3.6, 0], [0, 0, 3.6], 0.01), "#b8c4d0", opacity=0.15)],
               [Label("Σ", [0, -1.6, 1.6], "joint")], "#9aa0a6"),
    ]


def _hooke_bodies(L: float, r_shaft: float = 0.12, r_arm: float = 0.08) -> list[Body3D]:
    """Hooke's joint: shaft 1 (fork across z), shaft 2 (fork across y), the cross and the frame's two bearings."""
    h = 0.9
    hk1 = [tube([-L, 0, 0], [-0.9, 0, 0], r_shaft), slab([-0.75 * L - 0.15, 0, 0], [0.3, 0, 0], [0, 0, 0.8], 0.04)]
    hk1 += _yoke(-1, 2, h, 0.9, r_arm)
    hk2 = [tube([0.9, 0, 0], [L, 0, 0], r_shaft), slab([0.75 * L - 0.15, 0, 0], [0.3, 0, 0], [0, 0, 0.8], 0.04)]
    hk2 += _yoke(1, 1, h, 0.9, r_arm)
    cross = [tube([0, 0, -h], [0, 0, h], r_arm), tube([0, -h, 0], [0, h, 0], r_arm), ball([0, 0, 0], 0.14)]
    return [
        Body3D("1", [merge_parts(hk1, _color(1))], [Label("1", [-0.5 * L, 0, 0.15])], _color(1)),
        Body3D("2", [merge_parts(hk2, _color(2))], [Label("2", [0.5 * L, 0, 0.15])], _color(2)),
        Body3D("cross", [merge_parts(cross, _color(3))], [Label("cross", [0, 0.35, 0.35], "joint")], _color(3)),
        Body3D("0", [merge_parts([_bearing(-L)], _color(0))],
               [Label("0", [-L, 0, 0.5]), Label("Hooke's joint", [-L - 0.3, 0, 1.0], "note")], _color(0)),
        Body3D("0", [merge_parts([_bearing(L)], _color(0))], [], _color(0)),
    ]


def _hooke_pose(a: float, b: float) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """Hooke's joint at input angle ``a`` and bend ``b`` (radians): ``phi2`` and the rotations of shaft 1, shaft 2
    and the cross (shaft 1 ``Rx(phi1)``, shaft 2 ``Rz(beta) Rx(phi2)``, cross arms along the two forks)."""
    from mobilitylab.core.kinematics import rotation
    from mobilitylab.mechanisms.couplings import E1, E3, hooke_output_angle, shaft2_axis

    ph = float(hooke_output_angle(a, b))
    R1, R2 = rotation(E1, a), rotation(E3, b) @ rotation(E1, ph)
    arm_a, arm_b = R1 @ [0, 0, 1.0], R2 @ [0, 1.0, 0]
    if abs(arm_a @ arm_b) > 1e-9:
        raise MechanismError(f"Hooke's joint: the cross arms are not perpendicular at phi1 = {np.degrees(a)}")
    if not np.allclose(R2 @ [1.0, 0, 0], shaft2_axis(b)):
        raise MechanismError("Hooke's joint: shaft 2 is off its axis")
    return ph, R1, R2, np.column_stack([np.cross(arm_b, arm_a), arm_b, arm_a])


def coupling_view(betas_deg: Sequence[float] = (0.0, 10.0, 20.0, 30.0, 40.0), step_deg: float = 1.5,
                  initial: tuple[float, float] = (40.0, 67.5), offset: float = 6.0, coupling: Any = None) -> PosedScene:
    """The homokinetic coupling of Sect. 4.2.6 and, beside it, Hooke's joint, posed by ``beta`` and ``phi_1``.

    ``phi_1`` makes a full turn in steps of ``step_deg``; the view opens at
    ``initial = (beta, phi1)`` (degrees).  The see-through square is the
    bisecting plane ``Sigma``.  Hooke's joint stands ``offset``
    behind the coupling (along ``+y``, the side to which shaft 2 bends).  Body names: 0 the frame (bearings),
    1 shaft 1, 2 shaft 2, 3 and 4 the links of the coupling; Hooke's joint
    has shafts 1, 2 and the cross.  The plot shows both transmission ratios
    ``dphi_2/dphi_1`` at the chosen ``beta``.
    """
    from mobilitylab.core.kinematics import rotation
    from mobilitylab.mechanisms.couplings import E3, HomokineticCoupling, hooke_ratio

    cp = coupling or HomokineticCoupling()
    betas = np.asarray(betas_deg, float)
    phi1s = np.arange(0.0, 360.0 - 1e-9, step_deg)
    shift = np.array([0.0, offset, 0.0])
    bodies = _coupling_bodies(cp) + _hooke_bodies(cp.bearing)
    n_frames = len(betas) * len(phi1s)
    Rs = np.empty((n_frames, len(bodies), 3, 3))
    ts = np.zeros((n_frames, len(bodies), 3))
    phi2_sym, phi2_hk, ratio_sym, ratio_hk = (np.empty(n_frames) for _ in range(4))
    groups = []
    fine = np.radians(np.linspace(0, 360, 241))
    f = 0
    for bd in betas:
        b = np.radians(bd)
        sols = cp.trace(np.radians(np.append(phi1s, 360.0)), b, substeps=1)
        sym = [cp.ratio(a, b, x) for a, x in zip(np.radians(np.append(phi1s, 360.0)), sols)]
        groups.append([Curve("plane-symmetric coupling", np.append(phi1s, 360.0), sym, "#0072B2"),
                       Curve("Hooke's joint", np.degrees(fine), hooke_ratio(fine, b), "#D55E00", dashed=True)])
        for a_deg, x in zip(phi1s, sols[:-1]):
            a = np.radians(a_deg)
            T = cp.transforms(a, b, x)
            Rs[f, 0] = np.eye(3)
            for k in ("1", "2", "3", "4"):
                Rs[f, int(k)], ts[f, int(k)] = T[k]
            Rs[f, 5] = rotation(E3, b)                        # the frame's bearing of shaft 2
            Rs[f, 6] = rotation(E3, b / 2)                    # the bisecting plane Sigma
            ph, R1, R2, Rc = _hooke_pose(a, b)
            for k, Rk in ((7, R1), (8, R2), (9, Rc), (10, np.eye(3)), (11, rotation(E3, b))):
                Rs[f, k], ts[f, k] = Rk, shift
            phi2_sym[f], phi2_hk[f] = np.degrees(x[0]), np.degrees(ph)
            ratio_sym[f], ratio_hk[f] = cp.ratio(a, b, x), float(hooke_ratio(a, b))
            f += 1
    phi1_all = np.tile(phi1s, len(betas))
    controls = [Control("beta", "β", betas, initial=int(np.argmin(np.abs(betas - initial[0])))),
                Control("phi1", "φ1", phi1s, decimals=1, initial=int(np.argmin(np.abs(phi1s - initial[1]))))]
    readouts = [Readout("φ2 (plane-symmetric)", _wrap(phi2_sym)), Readout("φ2 (Hooke)", _wrap(phi2_hk)),
                Readout("dφ2/dφ1 (plane-symmetric)", ratio_sym, unit="", decimals=3),
                Readout("dφ2/dφ1 (Hooke)", ratio_hk, unit="", decimals=3)]
    markers = np.stack([np.column_stack([phi1_all, ratio_sym]), np.column_stack([phi1_all, ratio_hk])], axis=1)
    ymax = float(np.ceil(10 * max(ratio_hk.max(), 1.0) + 0.5)) / 10
    ymin = float(np.floor(10 * min(ratio_hk.min(), 1.0) - 0.5)) / 10
    plot = Plot("φ1 [°]", "dφ2/dφ1", (0.0, 360.0), (ymin, ymax), _ticks(0, 360, 45), _ticks(ymin, ymax, 0.1),
                groups, np.repeat(np.arange(len(betas)), len(phi1s)), markers, ["#0072B2", "#D55E00"])
    return PosedScene("Homokinetic coupling (Sect. 4.2.6, in front) and Hooke's joint (behind)", bodies, Rs, ts,
                      controls, readouts, plot, view=(-100.0, 42.0), zoom=1.45,
                      notes=["the flags on the shafts show their turning angles; drag to turn, wheel or pinch to zoom"])
