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

Joint types and their freedom ``f`` (:data:`JOINT_TYPES`, read from the registry
:data:`mobilitylab.core.joints.JOINTS`, which also holds their fields and twists):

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
from typing import Any, Iterable, NamedTuple, Sequence

import numpy as np

from mobilitylab.core.checks import check_vector
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.joints import GEOMETRY_FIELDS, JOINTS, MOTIONS, descriptions, joint_type, names

JOINT_TYPES: dict[str, dict[str, int | str]] = {
    motion: {kind: JOINTS[(motion, kind)].freedom_text for kind in names(motion)} for motion in MOTIONS}
"""Joint types allowed for each motion type, with their freedom ``f`` (from :data:`~mobilitylab.core.joints.JOINTS`)."""

JOINT_DESCRIPTIONS: dict[str, str] = descriptions()
"""One-line description of each joint type (read from :data:`~mobilitylab.core.joints.JOINTS`)."""


@dataclass(frozen=True, eq=False)
class Joint:
    """One joint: its type, the bodies it joins and its geometry.

    Parameters
    ----------
    type
        Joint type, a key of :data:`JOINT_TYPES` for the mechanism's motion
        (an entry of the registry :data:`mobilitylab.core.joints.JOINTS`).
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

    def __init__(self, type: str, bodies: Iterable[str], name: str | None = None, point: Any = None,
                 axis: Any = None, pitch: Any = None, axes: Any = None, normal: Any = None, lines: Any = None,
                 twists: Any = None) -> None:
        # the fields in one update of the instance dict, not one frozen-dataclass setattr each (a
        # mechanism can have 10^4 joints); ``bodies`` as a tuple
        self.__dict__.update(type=type, bodies=tuple(bodies), name=name, point=point, axis=axis, pitch=pitch,
                             axes=axes, normal=normal, lines=lines, twists=twists)

    def geometry(self) -> dict[str, Any]:
        """The geometry fields that are set, as a dict."""
        return {k: getattr(self, k) for k in GEOMETRY_FIELDS if getattr(self, k) is not None}


class PairJoint(NamedTuple):
    """A joint between exactly two bodies, after shared pins are expanded.

    ``twists`` (shape ``(f, D)``, or ``None`` without geometry) are the freedom
    twists of body ``b`` relative to body ``a``.  An immutable record (a named
    tuple: a mechanism of 10^4 bodies holds as many, and a tuple is built about
    five times faster than a frozen dataclass).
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
        pair_owner: dict[tuple[str, str], str] = {}    # (first, second) in sorted order -> the joint's label
        append, center, D = pairs.append, self.center, self.D
        new_pair = tuple.__new__                       # the named tuple without its Python-level __new__
        has_geometry = True
        for i, joint in enumerate(self.joints):
            if not isinstance(joint, Joint):      # before joint_label, which reads joint.name
                raise MechanismError(f"joint #{i + 1}: not a Joint (got {type(joint).__name__})")
            where = joint_label(joint, i)
            spec = joint_type(motion, joint.type, where)
            members = joint.bodies
            if len(members) < 2:
                raise MechanismError(f"{where}: field 'bodies' must name at least two bodies")
            for b in members:
                if not isinstance(b, str) or not b:
                    raise MechanismError(f"{where}: field 'bodies' must hold non-empty body names")
            if len(set(members)) != len(members):
                dup = next(b for b in members if members.count(b) > 1)
                raise MechanismError(f"{where}: field 'bodies' names body {dup!r} twice")
            f = spec.nominal_freedom(joint, where)
            twists = spec.twist_basis(joint, where, center)
            if twists is None:
                has_geometry = False
            for b in members:
                if b not in seen:
                    if bodies is not None:
                        raise MechanismError(f"{where}: body {b!r} is not in field 'bodies'")
                    seen.add(b)
                    order.append(b)
            hub, shared = members[0], len(members) > 2
            for other in members[1:]:
                key = (hub, other) if hub < other else (other, hub)
                if key in pair_owner:
                    raise MechanismError(
                        f"{where}: bodies {hub!r} and {other!r} are already joined by {pair_owner[key]}; "
                        f"two bodies can have only one joint, so describe them as one joint "
                        f"(for example type 'twists' or 'lines')")
                pair_owner[key] = where
                append(new_pair(PairJoint, (i, hub, other, f, D - f, twists, where, shared)))
        self.bodies: list[str] = order
        self._index = {b: k for k, b in enumerate(order)}
        self.pairs: list[PairJoint] = pairs
        self.has_geometry = has_geometry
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
        """Every body reached from the ground, through the joints (a shared pin joins all its bodies)."""
        joints = self.joints
        at: dict[str, list[int]] = {b: [] for b in self.bodies}
        for k, joint in enumerate(joints):
            for b in joint.bodies:
                at[b].append(k)
        seen = {self.ground}
        queue = [self.ground]
        used = [False] * len(joints)
        for x in queue:                           # the list grows while it is walked: breadth first
            for k in at[x]:
                if not used[k]:
                    used[k] = True
                    for y in joints[k].bodies:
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
                pts.append([*(float(c) for c in j.point), *[0.0] * (3 - len(j.point))])
            if j.lines is not None:
                for item in j.lines:
                    p = item["point"] if isinstance(item, dict) else item[0]
                    pts.append([float(c) for c in p])
        if not pts:
            return 1.0
        P = np.array(pts, float)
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
