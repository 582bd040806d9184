"""Closed chains of revolute bodies in 3-D: poses, cardboard plates and their collisions.

Shared toolkit of the chapters on the Bricard mechanisms and the homokinetic
couplings (Sects. 4.2.4-4.2.6 of Wittenburg's *Kinematics*).  A single closed
loop of ``N`` bodies ``0 .. N-1`` and ``N`` revolute joints is described at one
configuration by a :class:`ChainConfiguration`:

* joint ``k`` (0-based; the book's joint ``k + 1``) joins body ``k`` to body
  ``k + 1`` (mod ``N``), so body ``b`` carries the joints ``b - 1`` and ``b``;
* ``axes[k]`` is the unit direction of joint ``k`` in the fixed frame (body 0)
  and ``points[k]`` a point of that axis.  Where it is possible, choose
  ``points[k]`` at the foot of the common perpendiculars (then the cardboard
  plates below look right), but any point of the axis gives the same mechanism;
* ``rotations[b]`` is the rotation matrix of body ``b`` relative to body 0: its
  columns are the body-fixed basis vectors of body ``b`` in the fixed frame.
  In the book's notation, with ``e^i = A_i e^(i-1)``, this is
  ``rotations[i] = (A_i ... A_1)^T`` (:func:`rotations_from_book`);
* ``angles[k]`` is the joint angle of joint ``k`` (radians), the rotation of body
  ``k + 1`` relative to body ``k``, right-handed about ``axes[k]``
  (:func:`consistency_error` checks this against ``rotations``).

:func:`to_mechanism` turns a configuration into a :class:`~mobilitylab.core.model.Mechanism`
of ``R`` joints that ``mobilitylab.analyze`` accepts;
:func:`body_plates` gives the "cardboard" plates of the bodies (drawn by
:mod:`mobilitylab.viz.chains`, built and written as meshes by
:mod:`mobilitylab.viz.meshes`), and :func:`plate_collisions` tests the plates
of different bodies for interpenetration exactly.

Cardboard plates
----------------
Body ``b`` carries the axes ``a = b - 1`` and ``c = b``.  Let ``F_a`` and
``F_c`` be the feet of their common perpendicular (the body's edge).  The body
is drawn as two triangular flaps folded along this edge: one flap has the
vertices ``F_a + s_a u_a, F_a, F_c`` (it lies on the hinge ``a``), the other
``F_a, F_c, F_c + s_c u_c``.  ``s_k`` (argument ``flap``, one number or one
per joint) is the signed length of the hinge along ``axes[k]``.  Both bodies
at a joint get flaps on the same hinge segment when their feet on that axis
coincide, as in the Bricard mechanisms.

Examples
--------
>>> import numpy as np
>>> from mobilitylab.analysis.report import analyze
>>> cfg = ChainConfiguration.from_axes(
...     axes=[[0, 0, 1]] * 4, points=[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
>>> cfg.n_bodies, cfg.body_names
(4, ('0', '1', '2', '3'))
>>> r = analyze(to_mechanism(cfg), only=["grubler", "instantaneous"])
>>> r["grubler"], r["instantaneous"], r["defect"]
(-2, 1, 3)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.kinematics import rotation
from mobilitylab.core.model import Joint, Mechanism

__all__ = [
    "ChainConfiguration", "rotations_from_book", "consistency_error", "to_mechanism",
    "common_perpendicular", "body_plates", "triangle_intersection", "triangle_distance", "plate_collisions",
    "GEOMETRY_TOL", "CONTACT_TOL",
]

GEOMETRY_TOL = 1e-9
"""Absolute tolerance (in lengths of the chain, which are of order 1) for
"parallel", "on the line" and "coplanar" decisions in this module."""

CONTACT_TOL = 1e-7
"""Absolute tolerance of the contact and collision tests (:func:`triangle_intersection`,
:func:`triangle_distance`, :func:`plate_collisions`): poses computed near a
square-root turning point carry errors of about ``1e-8``, so "touching" and
"coplanar" are decided at ``1e-7`` lengths."""



def rotations_from_book(matrices: Sequence[np.ndarray]) -> np.ndarray:
    """Body rotations relative to body 0 from the book's transformation matrices.

    Parameters
    ----------
    matrices
        ``A_1, ..., A_{N-1}`` with ``e^i = A_i e^(i-1)`` (Wittenburg's
        convention: row ``k`` of ``A_i`` holds the coordinates of ``e^i_k`` in
        the basis ``e^(i-1)``).

    Returns
    -------
    numpy.ndarray
        Shape ``(N, 3, 3)``; entry ``i`` is ``(A_i ... A_1)^T`` (the identity for
        ``i = 0``), whose columns are the basis vectors of body ``i`` in the
        fixed frame.

    Examples
    --------
    >>> A1 = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0.]])   # +90 deg about e1
    >>> rotations_from_book([A1])[1] @ [0, 1, 0]               # e^1_2 in the fixed frame
    array([0., 0., 1.])
    """
    out = [np.eye(3)]
    for A in matrices:
        out.append(out[-1] @ np.asarray(A, float).T)
    return np.array(out)


@dataclass(frozen=True, eq=False)
class ChainConfiguration:
    """One configuration of a closed chain of ``N`` bodies and ``N`` revolute joints.

    Parameters
    ----------
    angles
        Joint angles (radians), shape ``(N,)``; ``angles[k]`` is the
        right-handed rotation of body ``k + 1`` relative to body ``k`` about
        ``axes[k]`` (mod ``N``), measured from a reference configuration.
    rotations
        Shape ``(N, 3, 3)``: rotation of every body relative to body 0
        (``rotations[0]`` is the identity).
    axes
        Shape ``(N, 3)``: unit joint axes in the fixed frame.
    points
        Shape ``(N, 3)``: one point of every joint axis in the fixed frame.
    body_names, joint_names
        Names (default ``"0", "1", ...`` and ``"1", "2", ...`` as in the book).
    name
        Name of the mechanism.
    info
        Free-form extra data (for example the assembly branch).

    Raises
    ------
    MechanismError
        If the arrays have inconsistent shapes, non-finite entries, a zero
        axis or a ``rotations`` entry that is not a rotation matrix.
    """

    angles: np.ndarray
    rotations: np.ndarray
    axes: np.ndarray
    points: np.ndarray
    body_names: tuple[str, ...] = ()
    joint_names: tuple[str, ...] = ()
    name: str = "closed chain"
    info: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        angles = np.asarray(self.angles, float).reshape(-1)
        n = angles.size
        if n < 2:
            raise MechanismError(f"a closed chain needs at least 2 joints, got {n}")
        rot = np.asarray(self.rotations, float)
        axes = np.asarray(self.axes, float)
        pts = np.asarray(self.points, float)
        for label, arr, shape in (("rotations", rot, (n, 3, 3)), ("axes", axes, (n, 3)),
                                  ("points", pts, (n, 3))):
            if arr.shape != shape:
                raise MechanismError(f"chain configuration: {label!r} must have shape {shape} "
                                     f"for {n} joint angles, got {arr.shape}")
        for label, arr in (("angles", angles), ("rotations", rot), ("axes", axes), ("points", pts)):
            if not np.all(np.isfinite(arr)):
                raise MechanismError(f"chain configuration: {label!r} has a non-finite entry")
        norms = np.linalg.norm(axes, axis=1)
        if np.any(norms < GEOMETRY_TOL):
            k = int(np.argmin(norms))
            raise MechanismError(f"chain configuration: axis of joint {k + 1} is the zero vector")
        axes = axes / norms[:, None]
        err = np.abs(np.einsum("bij,bik->bjk", rot, rot) - np.eye(3)).max(axis=(1, 2))
        if np.any(err > 1e-8) or np.any(np.linalg.det(rot) < 0):
            b = int(np.argmax(err))
            raise MechanismError(f"chain configuration: rotations[{b}] is not a rotation matrix")
        bodies = tuple(self.body_names) or tuple(str(i) for i in range(n))
        joints = tuple(self.joint_names) or tuple(str(i + 1) for i in range(n))
        if len(bodies) != n or len(joints) != n:
            raise MechanismError(f"chain configuration: need {n} body names and {n} joint names, "
                                 f"got {len(bodies)} and {len(joints)}")
        if len(set(bodies)) != n:
            raise MechanismError("chain configuration: body names must be distinct")
        for key, value in (("angles", angles), ("rotations", rot), ("axes", axes), ("points", pts),
                           ("body_names", bodies), ("joint_names", joints)):
            object.__setattr__(self, key, value)

    @classmethod
    def from_axes(cls, axes: Sequence[Sequence[float]], points: Sequence[Sequence[float]],
                  **kwargs: Any) -> "ChainConfiguration":
        """A configuration known only by its axes: zero angles, identity rotations (the reference pose)."""
        n = len(axes)
        return cls(np.zeros(n), np.repeat(np.eye(3)[None], n, axis=0), np.asarray(axes, float),
                   np.asarray(points, float), **kwargs)

    @property
    def n_bodies(self) -> int:
        """Number of bodies (= number of joints)."""
        return int(self.angles.size)

    def body_joints(self, b: int) -> tuple[int, int]:
        """The two joints ``(b - 1 mod N, b)`` carried by body ``b``."""
        return ((b - 1) % self.n_bodies, b)

    def degrees(self) -> np.ndarray:
        """The joint angles in degrees."""
        return np.degrees(self.angles)


def consistency_error(config: ChainConfiguration) -> float:
    """Largest deviation of ``rotations[k+1] rotations[k]^T`` from a rotation by ``angles[k]`` about ``axes[k]``.

    Zero (to rounding) for a consistent closed configuration: it also checks
    the closing joint, from the last body back to body 0.

    >>> cfg = ChainConfiguration.from_axes([[0, 0, 1]] * 3, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> consistency_error(cfg)
    0.0
    """
    n = config.n_bodies
    worst = 0.0
    for k in range(n):
        rel = config.rotations[(k + 1) % n] @ config.rotations[k].T
        worst = max(worst, float(np.abs(rel - rotation(config.axes[k], config.angles[k])).max()))
    return worst


def to_mechanism(config: ChainConfiguration) -> Mechanism:
    """The configuration as a spatial :class:`~mobilitylab.core.model.Mechanism` of ``R`` joints (body 0 fixed).

    >>> cfg = ChainConfiguration.from_axes([[0, 0, 1], [1, 0, 0], [0, 1, 0]], [[0, 0, 0]] * 3)
    >>> m = to_mechanism(cfg)
    >>> m.n, m.m, m.ground
    (3, 3, '0')
    """
    n = config.n_bodies
    joints = [Joint("R", (config.body_names[k], config.body_names[(k + 1) % n]),
                    name=config.joint_names[k], point=config.points[k].copy(), axis=config.axes[k].copy())
              for k in range(n)]
    return Mechanism(joints, ground=config.body_names[0], name=config.name)


def common_perpendicular(p1: np.ndarray, u1: np.ndarray, p2: np.ndarray,
                         u2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Feet ``(F1, F2)`` of the common perpendicular of the lines ``p1 + t u1`` and ``p2 + t u2``.

    For parallel lines (within :data:`GEOMETRY_TOL`) the perpendicular is not
    unique; ``F1 = p1`` and ``F2`` its projection on line 2.

    >>> F1, F2 = common_perpendicular(np.zeros(3), np.array([1., 0, 0]),
    ...                               np.array([0., 0, 1]), np.array([0., 1, 0]))
    >>> F1.tolist(), F2.tolist()
    ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    """
    p1, u1, p2, u2 = (np.asarray(x, float) for x in (p1, u1, p2, u2))
    u1 = u1 / np.linalg.norm(u1)
    u2 = u2 / np.linalg.norm(u2)
    w = p1 - p2
    b = float(u1 @ u2)
    den = 1.0 - b * b
    if den < GEOMETRY_TOL:
        return p1.copy(), p2 + float((p1 - p2) @ u2) * u2
    d, e = float(u1 @ w), float(u2 @ w)
    t1 = (b * e - d) / den
    t2 = (e - b * d) / den
    return p1 + t1 * u1, p2 + t2 * u2


def flap_lengths(config: ChainConfiguration, flap: float | Sequence[float]) -> np.ndarray:
    s = np.broadcast_to(np.asarray(flap, float), (config.n_bodies,))
    if not np.all(np.isfinite(s)):
        raise MechanismError("flap lengths must be finite numbers")
    return s


def body_plates(config: ChainConfiguration, flap: float | Sequence[float] = 0.5) -> np.ndarray:
    """The two triangular flaps of every body, in the fixed frame.

    Parameters
    ----------
    config
        The configuration.
    flap
        Signed hinge length along each joint axis: one number for all joints
        or one per joint (see the module notes).

    Returns
    -------
    numpy.ndarray
        Shape ``(N, 2, 3, 3)``: body, flap (0: on the hinge of joint ``b - 1``,
        1: on the hinge of joint ``b``), vertex, coordinate.  Flap vertex 1 of
        flap 0 and vertex 0 of flap 1 lie on the respective joint axis; the
        hinge edge of flap 0 is vertices 0-1, that of flap 1 vertices 1-2.

    Examples
    --------
    >>> cfg = ChainConfiguration.from_axes([[1, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 0, 1]])
    >>> body_plates(cfg, 0.5).shape
    (2, 2, 3, 3)
    """
    s = flap_lengths(config, flap)
    n = config.n_bodies
    out = np.empty((n, 2, 3, 3))
    for b in range(n):
        a, c = config.body_joints(b)
        Fa, Fc = common_perpendicular(config.points[a], config.axes[a], config.points[c], config.axes[c])
        out[b, 0] = [Fa + s[a] * config.axes[a], Fa, Fc]
        out[b, 1] = [Fa, Fc, Fc + s[c] * config.axes[c]]
    return out


# --------------------------------------------------------------------------- drawing








# --------------------------------------------------------------------------- meshes












# --------------------------------------------------------------------------- collisions
def _segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray) -> float:
    """Distance between the segments p1-q1 and p2-q2 (Ericson, Real-Time Collision Detection 5.1.9)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    if a <= 1e-30 and e <= 1e-30:
        return float(np.linalg.norm(r))
    if a <= 1e-30:
        s, t = 0.0, float(np.clip(f / e, 0, 1))
    else:
        c = d1 @ r
        if e <= 1e-30:
            s, t = float(np.clip(-c / a, 0, 1)), 0.0
        else:
            b = d1 @ d2
            den = a * e - b * b
            s = float(np.clip((b * f - c * e) / den, 0, 1)) if den > 1e-30 else 0.0
            t = (b * s + f) / e
            if t < 0:
                s, t = float(np.clip(-c / a, 0, 1)), 0.0
            elif t > 1:
                s, t = float(np.clip((b - c) / a, 0, 1)), 1.0
    return float(np.linalg.norm(p1 + s * d1 - (p2 + t * d2)))


def _point_triangle_distance(p: np.ndarray, tri: np.ndarray) -> float:
    a, b, c = tri
    n = np.cross(b - a, c - a)
    nn = n @ n
    if nn > 1e-30:
        proj = p - ((p - a) @ n) / nn * n
        # barycentric test
        inside = all(np.cross(y - x, proj - x) @ n >= 0 for x, y in ((a, b), (b, c), (c, a)))
        if inside:
            return float(abs((p - a) @ n) / np.sqrt(nn))
    return min(_segment_distance(p, p, x, y) for x, y in ((a, b), (b, c), (c, a)))


def triangle_intersection(t1: np.ndarray, t2: np.ndarray,
                          tol: float = CONTACT_TOL) -> tuple[np.ndarray, np.ndarray] | None:
    """The common points of two (non-coplanar) triangles: a segment ``(P, Q)``, or ``None``.

    A single common point gives ``P == Q``.  Coplanar triangles (all
    vertices within ``tol`` of the other plane) that overlap are reported by the segment joining two common
    points found on their edges (enough to tell "overlap beyond a shared
    edge" from "touching").

    >>> t1 = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0.]])
    >>> t2 = np.array([[0.5, 0.5, -1], [0.5, 0.5, 1], [3, 3, 0.]])
    >>> P, Q = triangle_intersection(t1, t2)
    >>> round(float(np.linalg.norm(Q - P)), 6)   # from (0.5, 0.5, 0) to (1, 1, 0)
    0.707107
    """
    t1, t2 = np.asarray(t1, float), np.asarray(t2, float)
    n1 = np.cross(t1[1] - t1[0], t1[2] - t1[0])
    n2 = np.cross(t2[1] - t2[0], t2[2] - t2[0])
    n1 = n1 / np.linalg.norm(n1)
    n2 = n2 / np.linalg.norm(n2)
    d2 = (t1 - t2[0]) @ n2     # vertices of t1 against the plane of t2
    d1 = (t2 - t1[0]) @ n1
    if np.all(d2 > tol) or np.all(d2 < -tol) or np.all(d1 > tol) or np.all(d1 < -tol):
        return None
    line = np.cross(n1, n2)
    if np.linalg.norm(line) < tol or max(np.abs(d1).max(), np.abs(d2).max()) <= tol:   # coplanar
        return _coplanar_overlap(t1, t2, n1, tol)
    line /= np.linalg.norm(line)

    def cut(tri: np.ndarray, d: np.ndarray) -> np.ndarray:
        pts = [tri[i] for i in range(3) if abs(d[i]) <= tol]
        for i, j in ((0, 1), (1, 2), (2, 0)):
            if (d[i] > tol and d[j] < -tol) or (d[i] < -tol and d[j] > tol):
                pts.append(tri[i] + d[i] / (d[i] - d[j]) * (tri[j] - tri[i]))
        return np.array(pts)

    c1, c2 = cut(t1, d2), cut(t2, d1)
    if len(c1) == 0 or len(c2) == 0:
        return None
    s1, s2 = c1 @ line, c2 @ line
    lo = max(s1.min(), s2.min())
    hi = min(s1.max(), s2.max())
    if hi < lo - tol:
        return None
    base = c1[int(np.argmin(s1))]
    P = base + (lo - s1.min()) * line
    Q = base + (max(hi, lo) - s1.min()) * line
    return P, Q


def _coplanar_overlap(t1: np.ndarray, t2: np.ndarray, n: np.ndarray,
                      tol: float) -> tuple[np.ndarray, np.ndarray] | None:
    pts = []
    for A, B in ((t1, t2), (t2, t1)):
        for v in A:
            if _point_triangle_distance(v, B) <= tol:
                pts.append(v)
    for i in range(3):
        for j in range(3):
            p, q = t1[i], t1[(i + 1) % 3]
            r, s = t2[j], t2[(j + 1) % 3]
            dpq, drs = q - p, s - r
            m = np.array([dpq, -drs]).T
            sol, *_ = np.linalg.lstsq(m, r - p, rcond=None)
            if -tol <= sol[0] <= 1 + tol and -tol <= sol[1] <= 1 + tol and \
                    np.linalg.norm(p + sol[0] * dpq - (r + sol[1] * drs)) <= tol:
                pts.append(p + sol[0] * dpq)
    if not pts:
        return None
    pts = np.array(pts)
    dist = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    i, j = np.unravel_index(int(np.argmax(dist)), dist.shape)
    return pts[i], pts[j]


def triangle_distance(t1: np.ndarray, t2: np.ndarray, tol: float = CONTACT_TOL) -> float:
    """Exact distance between two triangles (0 if they touch or intersect).

    >>> t1 = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.]])
    >>> round(triangle_distance(t1, t1 + [0, 0, 0.3]), 12)
    0.3
    """
    t1, t2 = np.asarray(t1, float), np.asarray(t2, float)
    if triangle_intersection(t1, t2, tol) is not None:
        return 0.0
    best = min(_segment_distance(t1[i], t1[(i + 1) % 3], t2[j], t2[(j + 1) % 3])
               for i in range(3) for j in range(3))
    best = min(best, *(_point_triangle_distance(v, t2) for v in t1),
               *(_point_triangle_distance(v, t1) for v in t2))
    return float(best)


def _on_line(x: np.ndarray, p: np.ndarray, u: np.ndarray, tol: float) -> bool:
    return float(np.linalg.norm(np.cross(x - p, u))) <= tol


def plate_collisions(config: ChainConfiguration, flap: float | Sequence[float] = 0.5,
                     tol: float = CONTACT_TOL, plates: np.ndarray | None = None) -> list[dict[str, Any]]:
    """Pairs of bodies whose cardboard flaps interpenetrate (zero-thickness plates).

    The flaps are those of :func:`body_plates` with hinge lengths ``flap``, or
    the given ``plates`` (shape ``(bodies, flaps, 3, 3)``: any triangles fixed
    to the bodies, such as the one plate per body of
    :func:`mobilitylab.mechanisms.bricard_line.body_plates`).

    Two flaps of different bodies *collide* if they have a common segment
    longer than ``tol`` that does not lie on a joint axis the two bodies share
    (neighbouring bodies always share their hinge segment and the feet of the
    perpendiculars on it; that contact is allowed), or, for bodies that share
    no joint, any common point.

    Returns
    -------
    list of dict
        One dict per colliding flap pair: ``bodies`` (names), ``flaps``
        (indices as in :func:`body_plates`), ``length`` of the common segment.
        Empty if nothing collides.
    """
    plates = body_plates(config, flap) if plates is None else np.asarray(plates, float)
    n = config.n_bodies
    out = []
    for a in range(n):
        for b in range(a + 1, n):
            shared = set(config.body_joints(a)) & set(config.body_joints(b))
            for fa in range(plates.shape[1]):
                for fb in range(plates.shape[1]):
                    seg = triangle_intersection(plates[a, fa], plates[b, fb], tol)
                    if seg is None:
                        continue
                    P, Q = seg
                    length = float(np.linalg.norm(Q - P))
                    if shared:
                        if length <= tol:
                            continue
                        if any(_on_line(P, config.points[k], config.axes[k], 10 * tol) and
                               _on_line(Q, config.points[k], config.axes[k], 10 * tol) for k in shared):
                            continue
                    out.append({"bodies": (config.body_names[a], config.body_names[b]),
                                "flaps": (fa, fb), "length": length})
    return out
