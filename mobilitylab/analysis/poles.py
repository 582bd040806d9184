"""Instant centres (relative poles) of planar mechanisms, by the theorem of Kennedy and Aronhold.

For two bodies ``i`` and ``j`` of a planar mechanism moving with one degree of
freedom, the *relative pole* ``P_ij`` is the point about which ``i`` turns
relative to ``j`` at this instant.  A revolute joint between ``i`` and ``j`` is
their pole; a prismatic joint puts the pole at infinity, perpendicular to the
sliding direction.  The remaining poles follow from the three-centre theorem
(Kennedy–Aronhold, Theorem 15.3 of Wittenburg's *Kinematics*, used in
Sect. 4.2.2): *for any three bodies the poles* ``P_ij``, ``P_jk`` *and*
``P_ik`` *lie on one line*.  So ``P_ik`` is the intersection of the line
``P_ij P_jk`` with a second line ``P_il P_lk`` (:func:`instant_centres`).

Poles are kept in homogeneous coordinates ``(x, y, w)``: ``w = 1`` for a
point, ``w = 0`` for the point at infinity in the direction ``(x, y)``.  The
line through two points and the intersection of two lines are both cross
products, so poles at infinity need no special cases.

Not every pole can be found this way.  When for a pair no two *distinct*
lines are available (for example when all the known poles involved are
collinear), the pair is reported in ``undetermined`` rather than guessed.
When all three poles of a triple are known but not collinear, the triple is
reported in ``violations``: the relative motions cannot all be non-zero, which
is how the book shows that the truss of Fig. 4.4 can move only in special
positions.

The poles of an actual first-order motion (from the rank analysis) are given
by :func:`velocity_poles`, to check the construction.

Pole tolerances
---------------
Coordinates are divided by the mechanism's length scale and homogeneous
vectors normalised to unit length; two points (or lines) count as equal, and
three points as collinear, when the norm of the cross product (or the
determinant) is at most ``tol = 1e-9`` (:data:`DEFAULT_TOL`).

Examples
--------
The four-bar: the coupler's pole relative to the frame is where the crank and
rocker lines meet.

>>> from mobilitylab.mechanisms.catalogue import build
>>> r = instant_centres(build("planar four-bar"))
>>> r.pole("frame", "coupler").source
'three-centre'
>>> np.round(r.pole("frame", "coupler").xy, 6).tolist()
[1.547619, 3.095238]
>>> r.undetermined
[]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import combinations
from typing import Sequence

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.joints import joint_type
from mobilitylab.core.model import Mechanism

DEFAULT_TOL = 1e-9
"""Tolerance for coincident points, equal lines and collinear triples (scaled, normalised coordinates)."""

Pair = tuple[str, str]


def _normalise(h: np.ndarray) -> np.ndarray:
    h = np.asarray(h, float)
    n = np.linalg.norm(h)
    if n == 0:
        raise MechanismError("zero homogeneous vector")
    h = h / n
    # a fixed sign: w > 0, or the first non-zero coordinate > 0 at infinity
    k = 2 if abs(h[2]) > 1e-15 else int(np.argmax(np.abs(h[:2]) > 1e-15))
    return -h if h[k] < 0 else h


def pole_of_twist(twist: Sequence[float]) -> np.ndarray:
    """Homogeneous pole ``(-vy, vx, w)`` of a planar twist ``(w, vx, vy)``: the point with zero velocity.

    >>> pole_of_twist([1.0, 1.0, -2.0])          # rotation about (2, 1)
    array([2., 1., 1.])
    >>> pole_of_twist([0.0, 1.0, 0.0])           # translation along x: pole at infinity along y
    array([-0.,  1.,  0.])
    """
    w, vx, vy = (float(c) for c in twist)
    if w == 0 and vx == 0 and vy == 0:
        raise MechanismError("the zero twist has no pole")
    h = np.array([-vy, vx, w])
    return h / w if w != 0 else h / np.hypot(vx, vy)


@dataclass
class Pole:
    """One relative pole.

    Attributes
    ----------
    bodies
        The two bodies ``(i, j)``.
    h
        Homogeneous coordinates ``(x, y, w)`` in the mechanism's frame
        (``w = 1`` for a finite pole, ``0`` at infinity).
    source
        ``'joint'`` (a revolute pin), ``'prismatic'`` (at infinity),
        ``'twist'`` (a one-twist joint), ``'three-centre'`` (constructed) or
        ``'coincident'`` (``P_ij = P_jk`` so ``P_ik`` is the same point).
    via
        For constructed poles, the two pairs of pole pairs whose lines were
        intersected: ``((i, l), (l, k)), ((i, m), (m, k))``.
    joint
        Label of the joint that gives the pole, if any.
    """

    bodies: Pair
    h: np.ndarray
    source: str
    via: tuple[tuple[Pair, Pair], ...] = ()
    joint: str | None = None

    @property
    def at_infinity(self) -> bool:
        """True for a pole at infinity (a relative translation)."""
        return abs(self.h[2]) < 1e-12 * max(1.0, float(np.linalg.norm(self.h[:2])))

    @property
    def xy(self) -> np.ndarray:
        """Cartesian coordinates (raises for a pole at infinity)."""
        if self.at_infinity:
            raise MechanismError(f"pole P({self.bodies[0]},{self.bodies[1]}) is at infinity "
                                 f"(direction {self.direction.tolist()})")
        return self.h[:2] / self.h[2]

    @property
    def direction(self) -> np.ndarray:
        """For a pole at infinity, the unit direction in which it lies."""
        d = self.h[:2]
        return d / np.linalg.norm(d)


@dataclass
class PoleResult:
    """Result of :func:`instant_centres`.

    Attributes
    ----------
    bodies
        The bodies, in the mechanism's order.
    poles
        The poles found, keyed by ``frozenset({i, j})``.
    undetermined
        Pairs ``(i, j)`` whose pole the three-centre theorem cannot give.
    violations
        Triples ``(i, j, k, residual)`` whose three known poles are not
        collinear (``residual`` is the determinant of the normalised points).
    order
        The pairs in the order they were found.
    scale
        Length scale used for the tolerances.
    """

    bodies: list[str]
    poles: dict[frozenset, Pole]
    undetermined: list[Pair]
    violations: list[tuple[str, str, str, float]]
    order: list[Pair]
    scale: float = 1.0
    conflicts: list[Pair] = field(default_factory=list)

    def pole(self, i: str, j: str) -> Pole | None:
        """The pole ``P_ij`` or ``None`` if it was not determined."""
        if i == j:
            raise MechanismError("a pole needs two different bodies")
        for b in (i, j):
            if b not in self.bodies:
                raise MechanismError(f"{b!r} is not a body of this mechanism")
        return self.poles.get(frozenset((i, j)))

    def collinear(self, i: str, j: str, k: str, tol: float = DEFAULT_TOL) -> bool:
        """Whether ``P_ij``, ``P_jk``, ``P_ik`` are collinear (all three must be known)."""
        return abs(self._det(i, j, k)) <= tol

    def _det(self, i: str, j: str, k: str) -> float:
        ps = [self.pole(a, b) for a, b in ((i, j), (j, k), (i, k))]
        if any(p is None for p in ps):
            raise MechanismError(f"not all of P({i},{j}), P({j},{k}), P({i},{k}) are known")
        return float(np.linalg.det(np.array([_scaled(p.h, self.scale) for p in ps])))


def _scaled(h: np.ndarray, L: float) -> np.ndarray:
    return _normalise(np.array([h[0] / L, h[1] / L, h[2]]))


def _unscaled(h: np.ndarray, L: float) -> np.ndarray:
    out = np.array([h[0] * L, h[1] * L, h[2]])
    if abs(out[2]) > 1e-14 * np.linalg.norm(out):
        return out / out[2]
    return out / np.linalg.norm(out[:2])


def joint_poles(mechanism: Mechanism) -> dict[frozenset, Pole]:
    """Poles given directly by the joints: revolute pins (also between every two bodies on a shared pin),
    prismatic joints (at infinity) and one-twist joints.  Pin-in-slot joints give none.

    >>> from mobilitylab.mechanisms.catalogue import build
    >>> sorted("".join(sorted(k)) for k in joint_poles(build("planar four-bar")))
    ['couplercrank', 'couplerrocker', 'crankframe', 'framerocker']
    """
    if mechanism.motion != "planar":
        raise MechanismError(f"instant centres need a planar mechanism, this one is {mechanism.motion}")
    out: dict[frozenset, Pole] = {}
    for pair in mechanism.pairs:
        j = mechanism.joints[pair.index]
        if pair.twists is None or pair.f != 1 or pair.a != j.bodies[0] or pair.b != j.bodies[1]:
            continue        # no geometry, more than one freedom, or a later pair of a shared pin
        h, source, label = pole_of_twist(pair.twists[0]), joint_type("planar", j.type).pole, pair.label
        for a, b in combinations(j.bodies, 2):
            out[frozenset((a, b))] = Pole((a, b), h, source, joint=label)
    return out


def instant_centres(mechanism: Mechanism, tol: float = DEFAULT_TOL) -> PoleResult:
    """All relative poles that the joints and the three-centre theorem determine.

    Parameters
    ----------
    mechanism
        A planar mechanism at the configuration given by its joint geometry.
    tol
        See the module notes.

    Returns
    -------
    PoleResult
        Poles found, pairs left undetermined and non-collinear triples.

    Notes
    -----
    The construction repeats until nothing changes: for an unknown pair
    ``(i, k)`` every third body ``j`` with known ``P_ij`` and ``P_jk`` gives a
    line through them (or, if they coincide, the pole itself); the first two
    distinct lines, in body order, are intersected.  The theorem presumes that
    the relative motions are not zero; a mechanism with ``F > 1`` has poles
    that depend on the motion, and those the theorem leaves undetermined.
    """
    known = joint_poles(mechanism)
    L = mechanism.length_scale()
    bodies = list(mechanism.bodies)
    H: dict[frozenset, np.ndarray] = {k: _scaled(p.h, L) for k, p in known.items()}
    order: list[Pair] = [p.bodies for p in known.values()]
    changed = True
    while changed:
        changed = False
        for i, k in combinations(bodies, 2):
            key = frozenset((i, k))
            if key in H:
                continue
            lines: list[tuple[np.ndarray, tuple[Pair, Pair]]] = []
            found = None
            for j in bodies:
                if j in (i, k):
                    continue
                a, b = H.get(frozenset((i, j))), H.get(frozenset((j, k)))
                if a is None or b is None:
                    continue
                ln = np.cross(a, b)
                if np.linalg.norm(ln) <= tol:            # P_ij = P_jk: P_ik is the same point
                    found = (a, "coincident", (((i, j), (j, k)),))
                    break
                ln = ln / np.linalg.norm(ln)
                if any(np.linalg.norm(np.cross(ln, other)) <= tol for other, _ in lines):
                    continue                                # the same line again
                lines.append((ln, ((i, j), (j, k))))
                if len(lines) == 2:
                    x = np.cross(lines[0][0], lines[1][0])
                    found = (_normalise(x), "three-centre", (lines[0][1], lines[1][1]))
                    break
            if found is not None:
                h, source, via = found
                H[key] = _normalise(h)
                known[key] = Pole((i, k), _unscaled(H[key], L), source, via)
                order.append((i, k))
                changed = True
    undetermined = [(i, k) for i, k in combinations(bodies, 2) if frozenset((i, k)) not in H]
    violations = []
    for i, j, k in combinations(bodies, 3):
        keys = [frozenset((i, j)), frozenset((j, k)), frozenset((i, k))]
        if all(x in H for x in keys):
            det = float(np.linalg.det(np.array([H[x] for x in keys])))
            if abs(det) > tol:
                violations.append((i, j, k, det))
    return PoleResult(bodies=bodies, poles=known, undetermined=undetermined, violations=violations,
                      order=order, scale=L)


def body_twists(mechanism: Mechanism, rates: Sequence[float]) -> dict[str, np.ndarray]:
    """Twist of every body relative to the fixed body for the given joint rates.

    ``rates`` has one entry per column of the loop matrix (per pair joint
    twist, as in :func:`mobilitylab.analysis.instantaneous.loop_system`); the twists are
    summed along the spanning tree from the fixed body.
    """
    from mobilitylab.analysis.instantaneous import loop_system

    system = loop_system(mechanism)
    q = np.asarray(rates, float)
    if q.shape != (len(system.columns),):
        raise MechanismError(f"rates must have {len(system.columns)} entries, got {q.shape}")
    col = {}
    for c, (k, t) in enumerate(system.columns):
        col.setdefault(k, []).append(c)
    out = {mechanism.ground: np.zeros(mechanism.D)}
    pending = [b for b in mechanism.bodies if b != mechanism.ground]
    while pending:
        rest = []
        for body in pending:
            parent, k = system.parent[body]
            if parent not in out:
                rest.append(body)
                continue
            p = mechanism.pairs[k]
            rel = p.twists.T @ q[col[k]]
            out[body] = out[parent] + (rel if p.b == body else -rel)
        pending = rest
    return out


def velocity_poles(mechanism: Mechanism, motion: int = 0, rtol: float = 1e-9) -> dict[frozenset, np.ndarray | None]:
    """Poles of an actual first-order motion: for every pair, the homogeneous pole of the relative twist.

    Parameters
    ----------
    mechanism
        A planar mechanism.
    motion
        Which basis motion of :func:`~mobilitylab.analysis.instantaneous.instantaneous_mobility` to use.
    rtol
        Rank tolerance, and the size below which a relative twist counts as zero
        (then the pole is ``None``: the two bodies move as one).

    Returns
    -------
    dict
        ``frozenset({i, j})`` -> homogeneous pole, or ``None``.

    Examples
    --------
    >>> from mobilitylab.mechanisms.catalogue import build
    >>> P = velocity_poles(build("planar four-bar"))
    >>> np.round(P[frozenset(("frame", "coupler"))], 6).tolist()
    [1.547619, 3.095238, 1.0]
    """
    from mobilitylab.analysis.instantaneous import instantaneous_mobility

    if mechanism.motion != "planar":
        raise MechanismError(f"instant centres need a planar mechanism, this one is {mechanism.motion}")
    r = instantaneous_mobility(mechanism, rtol=rtol)
    if r.motions.shape[1] == 0:
        raise MechanismError("the mechanism cannot move at first order: it has no poles")
    if not 0 <= motion < r.motions.shape[1]:
        raise MechanismError(f"motion must be between 0 and {r.motions.shape[1] - 1}, got {motion}")
    T = body_twists(mechanism, r.motions[:, motion])
    L = mechanism.length_scale()
    big = max(np.linalg.norm(t * [1, 1 / L, 1 / L]) for t in T.values())
    out: dict[frozenset, np.ndarray | None] = {}
    for i, j in combinations(mechanism.bodies, 2):
        rel = T[i] - T[j]
        out[frozenset((i, j))] = None if np.linalg.norm(rel * [1, 1 / L, 1 / L]) <= rtol * big \
            else _unscaled(_scaled(pole_of_twist(rel), L), L)
    return out


def pole_label(i: str, j: str) -> str:
    """``'P12'`` for one-character body names, else ``'P(crank,frame)'``."""
    return f"P{i}{j}" if len(i) == 1 and len(j) == 1 else f"P({i},{j})"


