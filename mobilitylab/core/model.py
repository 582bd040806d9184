"""The mechanism model: bodies, joints and their geometry.

A mechanism is a set of bodies, one of them held fixed (the *ground*), and
joints, each of which joins two bodies (Wittenburg, Kinematics, Ch. 4).  A joint
whose ``bodies`` lists ``p > 2`` bodies stands for one shaft or pin shared by
``p`` bodies; as the book says, it counts as ``p - 1`` joints.  Here they join
the first listed body to each of the others (a star), each with the same
geometry.

Motion types and their dimension ``D`` (freedoms of one free body):

========== === ==========================================================
motion      D  twist coordinates
========== === ==========================================================
spatial     6  ``(wx, wy, wz, vx, vy, vz)``
planar      3  ``(w, vx, vy)``
spherical   3  ``(wx, wy, wz)``  (rotations about the common centre)
========== === ==========================================================

A twist ``(w, v)`` is the angular velocity ``w`` of a body and the velocity
``v`` of the body point that passes through the origin of the fixed frame, so
the velocity of the body point at ``r`` is ``v + w x r``.  A revolute joint
with unit axis ``u`` through the point ``r`` therefore has the twist
``(u, r x u)``, the Plücker coordinates of its axis (Sect. 4.2.1 of the book).

Joint types and their freedom ``f`` (:data:`JOINT_TYPES`):

* spatial: ``R`` (1), ``P`` (1), ``H`` helical with ``pitch`` (1), ``C`` (2),
  ``U`` (2), ``S`` (3), ``E`` planar contact (3), ``lines`` (``6 - k`` for
  ``k`` constraint lines, nominally), ``twists`` (as many as given);
* planar: ``R`` (1), ``P`` (1), ``slot`` pin in a slot (2), ``twists``;
* spherical: ``R`` (1) with the axis through the common centre, ``twists``.

Examples
--------
>>> from mobilitylab.core.model import Joint, Mechanism
>>> fourbar = Mechanism([
...     Joint("R", ("frame", "crank"), point=(0, 0)),
...     Joint("R", ("crank", "coupler"), point=(0.4, 0.8)),
...     Joint("R", ("coupler", "rocker"), point=(2.1, 1.3)),
...     Joint("R", ("rocker", "frame"), point=(2.5, 0))], motion="planar")
>>> fourbar.n, fourbar.m, fourbar.sum_f, fourbar.loops, fourbar.topology
(4, 4, 4, 1, 'single loop')
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, replace
from typing import Any, Iterable, Sequence

import numpy as np

from mobilitylab.core.checks import check_list, check_number, check_unit, check_vector
from mobilitylab.core.errors import MechanismError

MOTIONS: dict[str, int] = {"spatial": 6, "planar": 3, "spherical": 3}
"""Motion types and the number of freedoms ``D`` of one unconstrained body."""

JOINT_TYPES: dict[str, dict[str, Any]] = {
    "spatial": {
        "R": 1, "P": 1, "H": 1, "C": 2, "U": 2, "S": 3, "E": 3,
        "lines": "6 - number of lines", "twists": "number of twists",
    },
    "planar": {"R": 1, "P": 1, "slot": 2, "twists": "number of twists"},
    "spherical": {"R": 1, "twists": "number of twists"},
}
"""Joint types allowed for each motion type, with their freedom ``f``."""

JOINT_DESCRIPTIONS: dict[str, str] = {
    "R": "revolute (hinge) about an axis",
    "P": "prismatic (slider) along a direction",
    "H": "helical (screw) about an axis with a pitch",
    "C": "cylindrical: turns about and slides along one axis",
    "U": "universal (Hooke's) joint: two intersecting axes",
    "S": "spherical (ball) joint about a point",
    "E": "planar contact: slides on a plane and turns about its normal",
    "lines": "point contacts or two-ball rods: one constraint line each",
    "twists": "general joint given by a basis of its freedom twists",
    "slot": "planar pin in a slot: turns about the pin and slides along the slot",
}
"""One-line description of each joint type."""

# The geometry fields each joint type needs (per motion), in the order checked.
_REQUIRED: dict[tuple[str, str], tuple[str, ...]] = {
    ("spatial", "R"): ("point", "axis"),
    ("spatial", "P"): ("axis",),
    ("spatial", "H"): ("point", "axis", "pitch"),
    ("spatial", "C"): ("point", "axis"),
    ("spatial", "U"): ("point", "axes"),
    ("spatial", "S"): ("point",),
    ("spatial", "E"): ("normal",),
    ("spatial", "lines"): ("lines",),
    ("spatial", "twists"): ("twists",),
    ("planar", "R"): ("point",),
    ("planar", "P"): ("axis",),
    ("planar", "slot"): ("point", "axis"),
    ("planar", "twists"): ("twists",),
    ("spherical", "R"): ("axis",),
    ("spherical", "twists"): ("twists",),
}
_GEOMETRY_FIELDS = ("point", "axis", "pitch", "axes", "normal", "lines", "twists")
_COUNT_FIELDS = {"lines", "twists"}  # these also fix f, so they are never optional

_PARALLEL_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class Joint:
    """One joint: its type, the bodies it joins and its geometry.

    Parameters
    ----------
    type
        Joint type, a key of :data:`JOINT_TYPES` for the mechanism's motion.
    bodies
        Names of the joined bodies.  More than two bodies means one shaft or pin
        shared by all of them; it counts as ``len(bodies) - 1`` joints.
    name
        Optional name used in reports and error messages.
    point, axis, pitch, axes, normal, lines, twists
        Geometry in the fixed body's frame at the analysed configuration.
        ``lines`` is a sequence of ``(point, direction)`` pairs (or dicts with
        those keys); ``twists`` a sequence of ``D``-vectors ``(w, v)``.
        All geometry may be left out; then only counts that need no geometry
        can be computed.
    """

    type: str
    bodies: tuple[str, ...]
    name: str | None = None
    point: Any = None
    axis: Any = None
    pitch: Any = None
    axes: Any = None
    normal: Any = None
    lines: Any = None
    twists: Any = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "bodies", tuple(self.bodies))

    def geometry(self) -> dict[str, Any]:
        """The geometry fields that are set, as a dict."""
        return {k: getattr(self, k) for k in _GEOMETRY_FIELDS if getattr(self, k) is not None}


@dataclass(frozen=True)
class PairJoint:
    """A joint between exactly two bodies, after shared pins are expanded.

    ``twists`` (shape ``(f, D)``, or ``None`` without geometry) are the freedom
    twists of body ``b`` relative to body ``a``.
    """

    index: int          # index of the joint in Mechanism.joints
    a: str
    b: str
    f: int              # nominal freedom used by Grübler's formula
    constraints: int    # nominal number of constraints D - f
    twists: np.ndarray | None
    label: str
    shared: bool = False   # part of a pin shared by more than two bodies

    @property
    def key(self) -> str:
        """A name unique among the pairs (the joint's label, plus the two bodies for a shared pin).

        >>> PairJoint(0, "2", "4", 1, 2, None, "joint 'P245' (#5)", shared=True).key
        "joint 'P245' (#5) [2-4]"
        """
        return f"{self.label} [{self.a}-{self.b}]" if self.shared else self.label


def joint_label(joint: Joint, index: int) -> str:
    """How messages name a joint: ``joint 'A' (#1)`` or ``joint #3`` (1-based).

    >>> joint_label(Joint("R", ("a", "b"), name="A"), 0)
    "joint 'A' (#1)"
    >>> joint_label(Joint("R", ("a", "b")), 2)
    'joint #3'
    """
    return f"joint {joint.name!r} (#{index + 1})" if joint.name else f"joint #{index + 1}"










def revolute_twist(point: Sequence[float], axis: Sequence[float]) -> np.ndarray:
    """Unit twist ``(u, r x u)`` of a rotation about the line through ``point`` along ``axis``.

    >>> revolute_twist([1, 0, 0], [0, 0, 1])
    array([ 0.,  0.,  1.,  0., -1.,  0.])
    """
    u = np.asarray(axis, float)
    u = u / np.linalg.norm(u)
    return np.concatenate([u, np.cross(np.asarray(point, float), u)])


def planar_revolute_twist(point: Sequence[float]) -> np.ndarray:
    """Planar twist ``(1, y, -x)`` of a unit rotation about the point ``(x, y)``.

    >>> planar_revolute_twist([2.0, 1.0])
    array([ 1.,  1., -2.])
    """
    x, y = (float(c) for c in point)
    return np.array([1.0, y, -x])


def constraint_wrench(point: Sequence[float], direction: Sequence[float]) -> np.ndarray:
    """Unit wrench ``(n, r x n)`` (force, moment about the origin) along a constraint line."""
    n = np.asarray(direction, float)
    n = n / np.linalg.norm(n)
    return np.concatenate([n, np.cross(np.asarray(point, float), n)])


def twists_reciprocal_to(wrenches: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Basis (rows) of the twists ``t = (w, v)`` with ``w . m + v . f = 0`` for every wrench ``(f, m)``.

    The number of rows is ``6 - rank(wrenches)``: this is how the book's
    five-point-contact joint gets ``f = 1 + d`` (Sect. 4.2.1).

    >>> w = np.array([constraint_wrench([0, 0, 0], [1, 0, 0])])
    >>> twists_reciprocal_to(w).shape
    (5, 6)
    """
    W = np.atleast_2d(np.asarray(wrenches, float))
    # reciprocal product as a plain dot product with (m, f)
    M = np.hstack([W[:, 3:], W[:, :3]])
    _, s, vt = np.linalg.svd(M)
    smax = s[0] if s.size else 0.0
    rank = int(np.sum(s > tol * max(smax, 1.0)))
    return vt[rank:].copy()


def _twist_basis(joint: Joint, motion: str, center: np.ndarray, where: str) -> np.ndarray | None:
    """Validate the geometry of ``joint`` and return its freedom twists (rows)."""
    D = MOTIONS[motion]
    kind = joint.type
    given = joint.geometry()
    required = _REQUIRED[(motion, kind)]
    if not given and kind not in _COUNT_FIELDS:
        return None
    for key in given:
        if key not in required and not (motion == "spherical" and key == "point"):
            raise MechanismError(f"{where}: field {key!r} is not used by a {motion} {kind!r} joint "
                                 f"(it takes {', '.join(map(repr, required))})")
    for key in required:
        if key not in given:
            raise MechanismError(f"{where}: missing field {key!r} (a {motion} {kind!r} joint needs "
                                 f"{', '.join(map(repr, required))})")
    if motion == "spatial":
        if kind in ("R", "H", "C"):
            p = check_vector(joint.point, 3, where, "point")
            u = check_unit(joint.axis, 3, where, "axis")
            t = revolute_twist(p, u)
            if kind == "H":
                t[3:] += check_number(joint.pitch, where, "pitch") * u
                return t[None, :]
            if kind == "C":
                return np.vstack([t, np.concatenate([np.zeros(3), u])])
            return t[None, :]
        if kind == "P":
            u = check_unit(joint.axis, 3, where, "axis")
            return np.concatenate([np.zeros(3), u])[None, :]
        if kind == "U":
            p = check_vector(joint.point, 3, where, "point")
            axes = check_list(joint.axes, where, "axes")
            if len(axes) != 2:
                raise MechanismError(f"{where}: field 'axes' must hold exactly 2 axes, got {len(axes)}")
            u1 = check_unit(axes[0], 3, where, "axes[0]")
            u2 = check_unit(axes[1], 3, where, "axes[1]")
            if np.linalg.norm(np.cross(u1, u2)) < _PARALLEL_TOL:
                raise MechanismError(f"{where}: the two 'axes' of a universal joint must not be parallel")
            return np.vstack([revolute_twist(p, u1), revolute_twist(p, u2)])
        if kind == "S":
            p = check_vector(joint.point, 3, where, "point")
            return np.vstack([revolute_twist(p, e) for e in np.eye(3)])
        if kind == "E":
            n = check_unit(joint.normal, 3, where, "normal")
            # two directions in the contact plane
            helper = np.eye(3)[int(np.argmin(np.abs(n)))]
            e1 = np.cross(n, helper)
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(n, e1)
            rows = [np.concatenate([n, np.zeros(3)]),
                    np.concatenate([np.zeros(3), e1]), np.concatenate([np.zeros(3), e2])]
            return np.vstack(rows)
        if kind == "lines":
            wrenches = [constraint_wrench(*_line(item, k, where)) for k, item in
                        enumerate(check_list(joint.lines, where, "lines"))]
            return twists_reciprocal_to(np.array(wrenches))
    elif motion == "planar":
        if kind == "R":
            return planar_revolute_twist(check_vector(joint.point, 2, where, "point"))[None, :]
        if kind in ("P", "slot"):
            u = check_unit(joint.axis, 2, where, "axis")
            slide = np.array([0.0, u[0], u[1]])
            if kind == "P":
                return slide[None, :]
            return np.vstack([planar_revolute_twist(check_vector(joint.point, 2, where, "point")), slide])
    elif motion == "spherical":
        if kind == "R":
            u = check_unit(joint.axis, 3, where, "axis")
            if joint.point is not None:
                p = check_vector(joint.point, 3, where, "point")
                off = np.linalg.norm(np.cross(p - center, u))
                if off > 1e-9 * max(1.0, float(np.linalg.norm(p - center))):
                    raise MechanismError(f"{where}: the axis of a spherical R joint must pass through the "
                                         f"centre {center.tolist()} (field 'point' is {off:.3g} off it)")
            return u[None, :]
    if kind == "twists":
        rows = [check_vector(t, D, where, f"twists[{k}]") for k, t in
                enumerate(check_list(joint.twists, where, "twists"))]
        T = np.array(rows)
        if len(rows) > D:
            raise MechanismError(f"{where}: field 'twists' holds {len(rows)} twists, at most {D} are possible")
        s = np.linalg.svd(T, compute_uv=False)
        if np.sum(s > 1e-9 * s[0]) < len(rows):
            raise MechanismError(f"{where}: field 'twists' holds linearly dependent twists; "
                                 f"give a basis of the joint's freedoms")
        return T
    raise AssertionError((motion, kind))  # pragma: no cover - guarded by validation


def _line(item: Any, k: int, where: str) -> tuple[np.ndarray, np.ndarray]:
    name = f"lines[{k}]"
    if isinstance(item, dict):
        unknown = set(item) - {"point", "direction"}
        if unknown:
            raise MechanismError(f"{where}: field {name!r} has unknown key {sorted(unknown)[0]!r} "
                                 f"(a line has 'point' and 'direction')")
        for key in ("point", "direction"):
            if key not in item:
                raise MechanismError(f"{where}: field {name!r} is missing {key!r}")
        point, direction = item["point"], item["direction"]
    elif isinstance(item, (list, tuple)) and len(item) == 2:
        point, direction = item
    else:
        raise MechanismError(f"{where}: field {name!r} must be {{'point': [...], 'direction': [...]}}")
    return check_vector(point, 3, where, f"{name}.point"), check_unit(direction, 3, where, f"{name}.direction")


def _nominal_freedom(joint: Joint, motion: str, where: str) -> int:
    D = MOTIONS[motion]
    spec = JOINT_TYPES[motion][joint.type]
    if isinstance(spec, int):
        return spec
    if joint.type == "lines":
        k = len(check_list(joint.lines, where, "lines"))
        if k > 6:
            raise MechanismError(f"{where}: field 'lines' holds {k} lines, at most 6 are possible")
        return 6 - k
    k = len(check_list(joint.twists, where, "twists"))
    if k > D:
        raise MechanismError(f"{where}: field 'twists' holds {k} twists, at most {D} are possible")
    return k


class Mechanism:
    """A mechanism: bodies, joints between them, and the body held fixed.

    Parameters
    ----------
    joints
        The joints.  Bodies are named by the joints; every body must be reached.
    motion
        ``"spatial"`` (default), ``"planar"`` or ``"spherical"``.
    ground
        The body held fixed; default the first body of the first joint.
    name
        A name for reports.
    center
        Common fixed point of a spherical mechanism (default the origin).
    bodies
        Optional explicit list of bodies (fixes their order); each must be used
        by a joint.

    Attributes
    ----------
    bodies : list of str
        Body names in order of first appearance (or as given).
    joints : list of Joint
        The joints as given.
    pairs : list of PairJoint
        The joints between exactly two bodies, shared pins expanded.
    ground : str
        The fixed body.
    D : int
        Freedoms of one free body: 6 (spatial) or 3 (planar, spherical).
    has_geometry : bool
        True if every joint has its geometry.

    Raises
    ------
    MechanismError
        With a message that names the joint and field at fault.

    Notes
    -----
    The counts follow Sect. 4.1 of the book: ``n`` bodies (the fixed one
    included), ``m`` joints after shared pins are expanded, ``loops = m - n + 1``
    independent closed chains.
    """

    def __init__(self, joints: Iterable[Joint], *, motion: str = "spatial", ground: str | None = None,
                 name: str = "", center: Sequence[float] | None = None,
                 bodies: Sequence[str] | None = None) -> None:
        if motion not in MOTIONS:
            raise MechanismError(f"field 'motion' must be one of {', '.join(map(repr, MOTIONS))}, got {motion!r}")
        self.motion = motion
        self.name = name
        self.joints: list[Joint] = list(joints)
        if not self.joints:
            raise MechanismError("a mechanism needs at least one joint (field 'joints' is empty)")
        self.center = (np.zeros(3) if center is None else check_vector(center, 3, "mechanism", "center"))
        self.D = MOTIONS[motion]
        order: list[str] = [] if bodies is None else [str(b) for b in bodies]
        seen = set(order)
        if len(seen) != len(order):
            raise MechanismError("field 'bodies' lists a body twice")
        pairs: list[PairJoint] = []
        pair_owner: dict[frozenset, str] = {}
        geometry_flags = []
        for i, joint in enumerate(self.joints):
            where = joint_label(joint, i)
            if not isinstance(joint, Joint):
                raise MechanismError(f"{where}: not a Joint")
            if joint.type not in JOINT_TYPES[motion]:
                allowed = ", ".join(map(repr, JOINT_TYPES[motion]))
                raise MechanismError(f"{where}: unknown joint type {joint.type!r} for a {motion} mechanism "
                                     f"(field 'type' must be one of {allowed})")
            if len(joint.bodies) < 2:
                raise MechanismError(f"{where}: field 'bodies' must name at least two bodies")
            for b in joint.bodies:
                if not isinstance(b, str) or not b:
                    raise MechanismError(f"{where}: field 'bodies' must hold non-empty body names")
            if len(set(joint.bodies)) != len(joint.bodies):
                dup = next(b for b in joint.bodies if joint.bodies.count(b) > 1)
                raise MechanismError(f"{where}: field 'bodies' names body {dup!r} twice")
            f = _nominal_freedom(joint, motion, where)
            twists = _twist_basis(joint, motion, self.center, where)
            geometry_flags.append(twists is not None)
            for b in joint.bodies:
                if b not in seen:
                    if bodies is not None:
                        raise MechanismError(f"{where}: body {b!r} is not in field 'bodies'")
                    seen.add(b)
                    order.append(b)
            hub = joint.bodies[0]
            for other in joint.bodies[1:]:
                key = frozenset((hub, other))
                if key in pair_owner:
                    raise MechanismError(
                        f"{where}: bodies {hub!r} and {other!r} are already joined by {pair_owner[key]}; "
                        f"two bodies can have only one joint, so describe them as one joint "
                        f"(for example type 'twists' or 'lines')")
                pair_owner[key] = where
                pairs.append(PairJoint(i, hub, other, f, self.D - f, twists, where,
                                       shared=len(joint.bodies) > 2))
        self.bodies: list[str] = order
        self._index = {b: k for k, b in enumerate(order)}
        self.pairs: list[PairJoint] = pairs
        self.has_geometry = all(geometry_flags)
        if ground is None:
            ground = self.joints[0].bodies[0]
        if ground not in self._index:
            raise MechanismError(f"field 'ground' names {ground!r}, which is not a body of any joint "
                                 f"(bodies: {', '.join(order)})")
        self.ground = ground
        self._check_connected()

    # ------------------------------------------------------------------ counts
    @property
    def n(self) -> int:
        """Number of bodies, the fixed one included."""
        return len(self.bodies)

    @property
    def m(self) -> int:
        """Number of joints after shared pins are expanded."""
        return len(self.pairs)

    @property
    def sum_f(self) -> int:
        """Sum of the (nominal) joint freedoms."""
        return sum(p.f for p in self.pairs)

    @property
    def loops(self) -> int:
        """Number of independent closed chains ``m - n + 1``."""
        return self.m - self.n + 1

    @property
    def topology(self) -> str:
        """``'tree'``, ``'single loop'`` or ``'multiloop'``."""
        return {0: "tree", 1: "single loop"}.get(self.loops, "multiloop")

    def index(self, body: str) -> int:
        """Position of ``body`` in :attr:`bodies`."""
        try:
            return self._index[body]
        except KeyError:
            raise MechanismError(f"{body!r} is not a body of this mechanism") from None

    def with_ground(self, body: str) -> "Mechanism":
        """The same mechanism with another body held fixed (geometry unchanged)."""
        return Mechanism(self.joints, motion=self.motion, ground=body, name=self.name,
                         center=self.center, bodies=self.bodies)

    def without(self, *joint_names_or_indices: str | int) -> "Mechanism":
        """The mechanism with some joints removed (by name or index)."""
        drop = set()
        for key in joint_names_or_indices:
            if isinstance(key, int):
                drop.add(key)
            else:
                hits = [i for i, j in enumerate(self.joints) if j.name == key]
                if not hits:
                    raise MechanismError(f"no joint is named {key!r}")
                drop.update(hits)
        kept = [j for i, j in enumerate(self.joints) if i not in drop]
        return Mechanism(kept, motion=self.motion, ground=self.ground, name=self.name, center=self.center)

    # ------------------------------------------------------------------ graph
    def _check_connected(self) -> None:
        adj: dict[str, list[str]] = {b: [] for b in self.bodies}
        for p in self.pairs:
            adj[p.a].append(p.b)
            adj[p.b].append(p.a)
        seen = {self.ground}
        queue = deque([self.ground])
        while queue:
            x = queue.popleft()
            for y in adj[x]:
                if y not in seen:
                    seen.add(y)
                    queue.append(y)
        if len(seen) != self.n:
            lost = [b for b in self.bodies if b not in seen]
            raise MechanismError(
                f"the mechanism is disconnected: bod{'y' if len(lost) == 1 else 'ies'} "
                f"{', '.join(map(repr, lost))} cannot be reached from the fixed body {self.ground!r}")

    def spanning_tree(self) -> tuple[list[int], list[int], dict[str, tuple[str | None, int | None]]]:
        """Breadth-first spanning tree from the ground.

        Returns
        -------
        tree, chords, parent
            Indices into :attr:`pairs` of the tree joints and of the chords (each
            chord closes one loop of the cycle basis), and for every body its
            parent body and the joint to it (``None`` for the ground).
        """
        adj: dict[str, list[int]] = {b: [] for b in self.bodies}
        for k, p in enumerate(self.pairs):
            adj[p.a].append(k)
            adj[p.b].append(k)
        parent: dict[str, tuple[str | None, int | None]] = {self.ground: (None, None)}
        tree: list[int] = []
        queue = deque([self.ground])
        while queue:
            x = queue.popleft()
            for k in adj[x]:
                p = self.pairs[k]
                y = p.b if p.a == x else p.a
                if y not in parent:
                    parent[y] = (x, k)
                    tree.append(k)
                    queue.append(y)
        in_tree = set(tree)
        chords = [k for k in range(self.m) if k not in in_tree]
        return tree, chords, parent

    def length_scale(self) -> float:
        """A characteristic length of the geometry (for scale-aware rank tolerances).

        The largest distance of a joint point (or line point) from their
        centroid; 1 when the geometry has no points or they all coincide.
        """
        pts = []
        for j in self.joints:
            if j.point is not None:
                pts.append(np.pad(np.asarray(j.point, float), (0, 3 - len(j.point))))
            if j.lines is not None:
                for item in j.lines:
                    p = item["point"] if isinstance(item, dict) else item[0]
                    pts.append(np.asarray(p, float))
        if not pts:
            return 1.0
        P = np.array(pts)
        r = float(np.max(np.linalg.norm(P - P.mean(axis=0), axis=1)))
        return r if r > 0 else 1.0

    def __repr__(self) -> str:
        label = f"{self.name!r}, " if self.name else ""
        return (f"Mechanism({label}{self.motion}, n={self.n}, m={self.m}, sum_f={self.sum_f}, "
                f"ground={self.ground!r})")


def relabel(mechanism: Mechanism, **changes: Any) -> Mechanism:
    """A copy of ``mechanism`` with some constructor arguments changed."""
    kw = dict(motion=mechanism.motion, ground=mechanism.ground, name=mechanism.name,
              center=mechanism.center)
    kw.update(changes)
    joints = kw.pop("joints", mechanism.joints)
    return Mechanism(joints, **kw)


def with_geometry(joint: Joint, **geometry: Any) -> Joint:
    """A copy of ``joint`` with geometry fields replaced."""
    return replace(joint, **geometry)
