"""Generic mobility: the mobility for generic geometry of the given joint types and coincidences.

Wittenburg warns (Sect. 4.1) that (4.1) and (4.2) give the true degree of
freedom only if no subsystem has ``F <= 0``; every such subsystem must first be
counted as one rigid body.  :func:`generic_mobility` gives the degree of
freedom that the mechanism has for *generic* geometry: every joint keeps its
type and its coincidences (a pin shared by several bodies stays one point, the
two axes of a ``U`` joint still meet, a ``P`` joint stays a pure translation, an
``H`` joint keeps a pitch, a spherical mechanism keeps its centre), and
everything else is in general position.  It is the instantaneous mobility
(:mod:`mobilitylab.analysis.instantaneous`) of almost every realisation, idle
freedoms included, and it never exceeds the instantaneous mobility of any
realisation.  Two methods compute it, and :attr:`GenericResult.method` says
which one did.

Counting (the pebble game), only where a theorem makes it exact
-------------------------------------------------------------------
Replace every joint of freedom ``f`` by ``D - f`` bars (constraint lines)
between its two bodies.  The ``(D, D)`` pebble game of Lee and Streinu
:cite:`lee2008pebble` finds a largest set of bars with at most ``D (k - 1)``
bars on every ``k`` bodies, and the rigid components; ``D (n - 1)`` minus its
size is the *counted* mobility.  That count is the generic mobility exactly in
these cases, and only in these:

* ``lines`` joints only (body-bar frameworks with generic bars): Tay's theorem
  :cite:`tay1984`.
* planar ``R`` joints, or spherical ``R`` joints, each joining two bodies: two
  generic bars between two bodies of the plane meet in a point, so two bars
  per joint *are* a pin at a generic point, and Tay's theorem in the plane
  applies; the spherical case has the same loop matrix (generic vectors of
  ``R^3``; central projection).  Label ``"pebble game (Tay)"``.
* spatial ``R`` joints only, each joining two bodies (hinges on distinct, generic
  lines), a hinge counting as five bars: the body-hinge theorem of Tay and
  Whiteley (Tay 1989, Whiteley 1988), which also follows from the molecular
  theorem of Katoh and Tanigawa (2011, *A proof of the molecular conjecture*,
  Discrete Comput. Geom. 45); label ``"pebble game (molecular theorem)"``.
* planar ``R`` joints only, pins shared by any number of bodies: Laman's
  theorem through the pins, label :data:`METHOD_LAMAN` (next section).
* trees: no loops, so every joint's constraints are independent and the
  joint freedoms add up.

The count is wrong elsewhere, and not only for special geometry: sliders have
constraint moments at infinity (three planar sliders in a loop, a wedge,
always move), the bars of a pin shared by several bodies all pass through one
point, and ball joints give the double banana (every count satisfied, flexible
for every realisation).

Planar pins shared by several bodies: a bar-joint framework (Laman)
--------------------------------------------------------------------
Hypotheses: the motion is planar, every joint is a revolute pin (type ``R``;
each joint is one point, shared by all the bodies it lists), and the geometry
is generic: distinct joints are distinct points in general position (the
given coordinates are ignored, so two joints drawn at one point still count
as two points).  Then the mechanism is equivalent to a bar-joint framework on
its pins (:func:`pin_framework`): the pin velocities ``u_j`` determine the
body twists, since a body with two or more pins moves as the rigid motion of
its pins (two distinct points fix a planar twist), a body with ``k >= 2`` pins
being a rigid bar framework on them (a fan of ``2 k - 3`` bars; any rigid
choice spans the same matroid), and a body with a single pin keeps one free
spin about it.  (A body cannot hold one pin twice, so no body's pins
coincide; a body with no pin does not exist: every body is named by a joint.)
So, with ``V`` pins, ``r`` the generic rank of the bar framework and ``s``
the bodies with one pin (the fixed body included),

    ``F = 2 V - r + s - 3``

(the free system has ``2 V - r + s`` freedoms, and fixing one body takes away
three).  By Laman's theorem (Pollaczek-Geiringer 1927, Laman 1970) ``r`` is
the size of a largest set of bars with at most ``2 k - 3`` bars on every ``k``
pins, which the ``(2, 3)`` pebble game computes (Jacobs and Hendrickson :cite:`jacobs1997`,
Lee and Streinu :cite:`lee2008pebble`; :class:`LamanGame`).  Rigid subsystems:
two bodies with two or more pins are rigidly joined exactly when their pins lie
in one rigid component of the framework (generically, vertices are mutually
rigid exactly when they lie in one component); a body with one pin is rigidly
joined to no other body (its spin is free), so a fixed body with one pin makes
only itself immobile.

The exact rank at random realisations, everywhere else
-------------------------------------------------------
Every joint gets random integer data of its type (points, axes, pitch,
normal, line points and directions) and its freedom twists are formed from
it by polynomials of degree at most 2 (``R``: ``(u, p x u)``; ``H``:
``(u, p x u + h u)``; ``P``: ``(0, u)``; ``U``: two revolutes through one point;
``S``: three rotations about one point; ``E``: ``(n, 0), (0, n x a), (0, n x b)``;
``lines``: the constraint rows ``(p x d, d)``; ``twists``: random vectors; planar
``R``: ``(1, y, -x)``; a shared pin uses one draw for all its bodies).  The
constraint system ``t_b - t_a = S_j q_j`` (body twists ``t``, joint rates ``q``)
is then solved over the prime field ``GF(p)``, :data:`PRIME` ``= 2^50 - 27``,
exactly: each joint's rates are eliminated locally (its constraint rows
``W_j (t_b - t_a) = 0`` span the annihilator of ``S_j``), then the bodies are
eliminated one after another in breadth-first order (frontal Gauss-Jordan
elimination; only the band of bodies that the rows still reach is stored).
Every entry of the system is a polynomial of degree at most 2 in the random
data, so every minor of size ``r`` has degree at most ``2 r``, and by the
Schwartz-Zippel lemma the rank at one draw falls below the generic rank with
probability at most ``2 R / p`` (``R`` the number of rows).  :data:`DRAWS`
independent draws are taken and the largest rank kept: the error probability
is at most ``(2 R / p)^DRAWS``.  Rigid subsystems come from the same
computation: two bodies belong to one rigid subsystem when their twists agree
in two random null vectors of every draw of the largest rank (a pair that is
not generically rigid looks rigid in one such draw with probability at most
``2 (R + D) / p + 1 / p^2``), which adds ``n^2 / 2`` times that to the stated
bound.  :attr:`GenericResult.error_bound` is the total, and the method label
quotes it.

When the band of the elimination would exceed :data:`MAX_FRONT_ENTRIES`
numbers (about 160 MB), the exact rank is not attempted: the pebble-game
count is returned with a label that says it is only a lower bound of the
generic mobility (the count's rank is an upper bound of every realisation's).

The book's subsystem rule (:func:`contract_rigid_subsystems`): contracting each
rigid subsystem to one body and applying Grübler's formula to what remains
gives the counted mobility; it equals the generic mobility where counting is
exact (above).

Examples
--------
>>> import mobilitylab as ml
>>> g = ml.generic_mobility(ml.build("two systems sharing the fixed body"))
>>> g.mobility, g.redundant, g.method
(1, 1, 'pebble game (Tay)')

A wedge of three planar sliders moves for every choice of directions:

>>> from mobilitylab.core.model import Joint, Mechanism
>>> wedge = Mechanism([Joint("P", ("g", "w1")), Joint("P", ("w1", "w2")), Joint("P", ("w2", "g"))],
...                   motion="planar")
>>> g = generic_mobility(wedge)
>>> g.mobility, g.method.startswith("exact rank mod p")
(1, True)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Mechanism

PRIME = 2 ** 50 - 27
"""The prime ``p`` of the exact rank (the largest prime below ``2^50``)."""

DRAWS = 2
"""Independent random realisations of the exact rank (the largest rank is kept)."""

MAX_FRONT_ENTRIES = 20_000_000
"""Largest frontal block (numbers) of the exact elimination (about 160 MB)."""

MAX_FRONT_WORK = 200_000_000
"""Largest estimated work (multiply-adds, about 2 s) of the frontal elimination; above it (or above
:data:`MAX_FRONT_ENTRIES`) the count is returned, labelled as a lower bound."""

ROW_SLACK = 0.5
"""The frontal elimination carries up to ``(1 + ROW_SLACK)`` times as many rows as columns before it
reduces them to a basis (a full Gauss-Jordan elimination of the front): dependent rows cost a
little on every step, a reduction costs a whole front's elimination."""

METHOD_TAY = "pebble game (Tay)"
METHOD_MOLECULAR = "pebble game (molecular theorem)"
METHOD_TREE = "sum of joint freedoms (a tree: no loops)"
METHOD_LAMAN = ("pebble game (2,3) on the pins (Laman's theorem; planar, revolute pins only, each shared by any "
                "number of bodies, generic points: a bar-joint framework on the pins)")
"""Label of :func:`laman_generic`: the theorem and its hypotheses."""



def _move_pebble(peb: list[int], out: list[list[int]], parent: dict[int, int], x: int, z: int) -> None:
    """Move a free pebble of ``z`` to ``x`` along the directed path ``x -> ... -> z`` found by a search.

    ``parent`` maps every vertex of the path to its predecessor; the path's edges are reversed (the
    pebble game of both :class:`PebbleGame` and :class:`LamanGame`).
    """
    peb[z] -= 1
    w = z
    while w != x:
        p = parent[w]
        out[p].remove(w)
        out[w].append(p)
        w = p
    peb[x] += 1

@dataclass
class GenericResult:
    """Result of :func:`generic_mobility`.

    Attributes
    ----------
    mobility
        Generic degree of freedom ``D (n - 1) - rank`` (idle freedoms included).
    rank
        Number of independent constraints (generic rank of the body-twist constraints).
    constraints
        Total number of nominal constraints ``sum(D - f_i)``.
    redundant
        ``constraints - rank``: constraints that are dependent for every
        geometry of these joint types (the generic part of the defect).
    rigid_subsystems
        Rigid components with two or more bodies, as lists of body names (the
        component with the fixed body first, if it has one).
    immobile
        Bodies that cannot move relative to the fixed body (the fixed body's
        rigid component, the fixed body itself included).
    method
        How the value was found (module notes): ``"pebble game (Tay)"``,
        ``"pebble game (molecular theorem)"``, :data:`METHOD_LAMAN`, ``"sum of joint freedoms (a tree:
        no loops)"``, ``"exact rank mod p at random realisations
        (Schwartz-Zippel, error <= ...)"``, or a labelled lower bound.
    exact
        True unless the method is the labelled lower bound.
    error_bound
        Probability bound of a wrong answer of the random method (0 for the others).
    """

    mobility: int
    rank: int
    constraints: int
    redundant: int
    rigid_subsystems: list[list[str]] = field(default_factory=list)
    immobile: list[str] = field(default_factory=list)
    method: str = METHOD_TAY
    exact: bool = True
    error_bound: float = 0.0


def counting_theorem(mechanism: Mechanism) -> str | None:
    """The method label when a theorem makes the pebble-game count exact, else ``None``.

    >>> from mobilitylab.mechanisms.catalogue import build
    >>> counting_theorem(build("planar four-bar")), counting_theorem(build("Bennett linkage"))
    ('pebble game (Tay)', 'pebble game (molecular theorem)')
    >>> from mobilitylab.core.model import Joint, Mechanism
    >>> pin = Mechanism([Joint("R", ("B", "A", "C")), Joint("R", ("A", "C"))], motion="planar")
    >>> counting_theorem(pin) == METHOD_LAMAN
    True
    """
    if mechanism.loops == 0:
        return METHOD_TREE
    types = {j.type for j in mechanism.joints}
    shared = any(len(j.bodies) > 2 for j in mechanism.joints)
    if shared:
        return METHOD_LAMAN if mechanism.motion == "planar" and types == {"R"} else None
    if mechanism.motion == "spatial" and types == {"lines"}:
        return METHOD_TAY
    if types == {"R"}:
        return METHOD_MOLECULAR if mechanism.motion == "spatial" else METHOD_TAY
    return None


class PebbleGame:
    """The ``(k, k)`` pebble game with component detection and contraction.

    Vertices are ``0 .. n-1``; every vertex starts with ``k`` pebbles.  Use
    :meth:`add_edge`; it returns True if the edge is independent of those
    accepted before.

    For ``l = k`` rigid components never share a vertex, and a component
    behaves exactly like one vertex: contracting a tight set ``T`` (``k|T| - k``
    edges) leaves the independence of all other edges unchanged.  So every
    component found is contracted into one vertex that keeps the component's
    ``k`` free pebbles.  Edges inside a component are then rejected at once and
    searches never wander through a large rigid cluster; this keeps the game
    close to linear on large mechanisms.

    >>> game = PebbleGame(3, k=3)      # planar: a triangle of bars is rigid
    >>> [game.add_edge(0, 1) for _ in range(2)] + [game.add_edge(1, 2) for _ in range(2)]
    [True, True, True, True]
    >>> [game.add_edge(2, 0) for _ in range(2)]
    [True, True]
    >>> game.add_edge(0, 2), game.components()
    (False, [[0, 1, 2]])
    """

    def __init__(self, n: int, k: int) -> None:
        self.n = n
        self.k = k
        self.pebbles = [k] * n
        # out[v]: heads of the edges covered by v's pebbles (at most k of them); the heads
        # are stored as they were when the edge was directed and mapped through find()
        self.out: list[list[int]] = [[] for _ in range(n)]
        self.rep = list(range(n))                             # union-find over contracted components
        self.members: dict[int, list[int]] = {}               # contracted vertex -> its vertices
        self.accepted = 0
        self._expanded = True

    def find(self, v: int) -> int:
        """The vertex that currently stands for ``v`` (its contracted component)."""
        rep = self.rep
        root = v
        while rep[root] != root:
            root = rep[root]
        while rep[v] != root:
            rep[v], v = root, rep[v]
        return root

    def _heads(self, y: int) -> list[int]:
        """Heads of y's out-edges, brought up to date (representatives) in place."""
        out, rep = self.out[y], self.rep
        for i, z in enumerate(out):
            if rep[z] != z:
                out[i] = self.find(z)
        return out

    # -- pebble moves -------------------------------------------------------
    def _find_pebble(self, x: int, locked: int) -> bool:
        """Bring one free pebble to ``x`` along a directed path (never taking ``locked``'s)."""
        peb, out, rep, find = self.pebbles, self.out, self.rep, self.find
        seen = {x, locked}
        parent: dict[int, int] = {}
        stack = [x]
        while stack:
            y = stack.pop()
            heads = out[y]
            for i in range(len(heads)):
                z = heads[i]
                if rep[z] != z:
                    z = heads[i] = find(z)         # bring the head up to date in place
                if z in seen:
                    continue
                seen.add(z)
                parent[z] = y
                if peb[z] > 0:
                    _move_pebble(peb, out, parent, x, z)   # every head on the path is up to date
                    return True
                stack.append(z)
        return False

    def add_edge(self, u: int, v: int) -> bool:
        """Try to insert the edge ``u v``; True if accepted (independent)."""
        return self.add_edges(u, v, 1) == 1

    def add_edges(self, u: int, v: int, count: int) -> int:
        """Insert up to ``count`` parallel copies of the edge ``u v``; returns how many were accepted.

        The same as :meth:`add_edge` ``count`` times, stopping at the first rejection (a
        rejected copy leaves every later copy dependent): gather ``k`` pebbles on ``u``
        once, then one more pebble per copy (on ``v``, or on ``u`` if it lent one).

        >>> game = PebbleGame(2, k=3)
        >>> game.add_edges(0, 1, 2), game.add_edges(1, 0, 2), game.components()
        (2, 1, [[0, 1]])
        """
        u, v = self.find(u), self.find(v)
        if u == v:
            return 0
        k, peb = self.k, self.pebbles
        while peb[u] < k and self._find_pebble(u, v):
            pass
        done = 0
        if peb[u] == k and peb[v]:                 # v's own pebbles cover copies with no search
            done = min(count, peb[v])
            peb[v] -= done
            self.out[v].extend([u] * done)
        find_pebble = self._find_pebble
        while done < count:
            while peb[u] + peb[v] < k + 1:
                if not ((peb[u] < k and find_pebble(u, v)) or find_pebble(v, u)):
                    break
            if peb[u] + peb[v] < k + 1:          # neither end can get another pebble: dependent
                break
            x, y = (v, u) if peb[v] else (u, v)      # cover the copy with v's pebble while it has one
            peb[x] -= 1
            self.out[x].append(y)
            done += 1
        self.accepted += done
        if done and peb[u] + peb[v] == k:
            self._detect_component(u, v)
        return done

    def _detect_component(self, u: int, v: int) -> None:
        peb = self.pebbles
        reach = {u, v}
        stack = [u, v]
        while stack:
            y = stack.pop()
            for z in self._heads(y):
                if z not in reach:
                    if peb[z] > 0:
                        return          # a free pebble outside u, v: no new component
                    reach.add(z)
                    stack.append(z)
        # reach is closed under out-edges and holds exactly k free pebbles: it is tight.
        self._contract(reach)

    def _contract(self, vertices: set[int]) -> None:
        """Merge a tight, out-closed vertex set into one vertex with ``k`` free pebbles."""
        members = self.members
        r = max(vertices, key=lambda x: len(members.get(x, ())))
        group = members.setdefault(r, [r])
        for x in vertices:
            self.out[x] = []                 # every out-edge of the set is internal
            if x != r:
                group.extend(members.pop(x, [x]))
                self.pebbles[x] = 0
                self.rep[x] = r
        self.pebbles[r] = self.k
        self._expanded = False

    def _expand(self) -> None:
        """Complete every contracted component to its maximal tight set (done once, when asked for).

        For each contracted vertex ``r``: gather ``k`` pebbles on ``r`` (always possible
        for ``l = k``); then the maximal tight set ``T`` holding ``r`` has no other free
        pebble and no out-edge, and it is exactly the set of vertices whose reach holds
        no free pebble but ``r``'s (such a reach is closed with ``k`` pebbles, hence
        tight).  ``T`` is connected, so it is grown from ``r`` through neighbours: a
        neighbour ``w`` joins, with everything its search visited, when a search from
        ``w`` that does not enter ``T`` finds no free pebble.
        """
        if self._expanded:
            return
        rep, peb = self.rep, self.pebbles
        reps = [v for v in range(self.n) if rep[v] == v]
        nbr: dict[int, set[int]] = {}
        for y in reps:
            for z in self._heads(y):
                nbr.setdefault(y, set()).add(z)
                nbr.setdefault(z, set()).add(y)
        for r in [v for v in reps if v in self.members]:
            if rep[r] != r:
                continue                              # already inside a completed component
            while peb[r] < self.k and self._find_pebble(r, r):
                pass
            comp, free = {r}, set()
            queue = list(nbr.get(r, ()))
            while queue:
                w = self.find(queue.pop())
                if w in comp or w in free:
                    continue
                seen, parent, stack, hit = {w}, {}, [w], None
                while stack:
                    y = stack.pop()
                    if peb[y] or y in free:
                        hit = y
                        break
                    for z in self._heads(y):
                        if z not in comp and z not in seen:
                            seen.add(z)
                            parent[z] = y
                            stack.append(z)
                if hit is None:
                    comp |= seen
                    queue.extend(x for y in seen for x in nbr.get(y, ()))
                else:
                    while hit != w:
                        free.add(hit)
                        hit = parent[hit]
                    free.add(w)
            if len(comp) > 1:
                self._contract(comp)
        self._expanded = True

    def components(self) -> list[list[int]]:
        """Rigid components with two or more vertices (sorted vertex lists)."""
        self._expand()
        return sorted(sorted(g) for g in self.members.values() if len(g) > 1)


# --------------------------------------------------------------------------- planar pins shared by bodies: Laman
class LamanGame:
    """The ``(2, 3)`` pebble game of a planar bar-joint framework, with its rigid components.

    Vertices ``0 .. n-1`` (points of the plane), each with two pebbles; :meth:`add_edge`
    inserts a bar and returns True if it is independent of the bars accepted before
    (Jacobs and Hendrickson 1997; Lee and Streinu :cite:`lee2008pebble`).  By Laman's
    theorem (Pollaczek-Geiringer 1927, Laman 1970) the accepted bars are a basis of
    the generic rigidity matroid, so their number is the generic rank of the framework.

    Rigid components (maximal rigid vertex sets; two of them share at most one
    vertex; every accepted bar lies in exactly one) are kept up to date, and a bar
    whose ends lie in one component is rejected at once (Lee and Streinu, Sect. 5).
    Two shortcuts, each a theorem, avoid most pebble searches:

    * a bar at a vertex of degree 0 or 1 (not doubling its bar) is independent (its
      vertex was free); it is oriented away from that vertex, which holds a free pebble;
    * after it a vertex of degree 2 joined to ``a`` and ``b`` of one component ``C``
      makes ``C + v`` a component (a rigid set with a vertex of degree 2 stays rigid
      without it, so no larger rigid set appears); otherwise ``v b`` is a component of its own.

    Otherwise the pebbles are gathered (four on the two ends), and a new component
    is searched for after an accepted bar: the vertices that cannot reach a free
    pebble once three are held on its ends.

    >>> game = LamanGame(4)              # a triangle, then a fourth point on two bars
    >>> [game.add_edge(*e) for e in ((0, 1), (1, 2), (0, 2), (3, 0), (3, 1), (3, 2))]
    [True, True, True, True, True, False]
    >>> game.components()
    [[0, 1, 2, 3]]
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self.pebbles = [2] * n
        self.out: list[list[int]] = [[] for _ in range(n)]   # heads of the edges covered by v's pebbles
        self.nbr: list[list[int]] = [[] for _ in range(n)]   # accepted bars at v (either direction)
        self.comp_of: list[set[int]] = [set() for _ in range(n)]
        self.comps: dict[int, set[int]] = {}
        self._next = 0
        self.accepted = 0

    # -- components ---------------------------------------------------------
    def common(self, u: int, v: int) -> int | None:
        """The component holding both ``u`` and ``v``, or None."""
        both = self.comp_of[u] & self.comp_of[v]
        return next(iter(both)) if both else None

    def _new_component(self, vertices: set[int]) -> None:
        """Record a component; the old ones with two or more of its vertices lie inside it and go."""
        inside: dict[int, int] = {}
        for x in vertices:
            for c in self.comp_of[x]:
                inside[c] = inside.get(c, 0) + 1
        for c, k in inside.items():
            if k >= 2:
                for x in self.comps.pop(c):
                    self.comp_of[x].discard(c)
        cid = self._next
        self._next += 1
        self.comps[cid] = vertices
        for x in vertices:
            self.comp_of[x].add(cid)

    def _grow(self, cid: int, v: int, drop: int) -> None:
        """Add ``v`` to component ``cid``; ``drop``, the component of v's first bar, lies inside it."""
        for x in self.comps.pop(drop):
            self.comp_of[x].discard(drop)
        self.comps[cid].add(v)
        self.comp_of[v].add(cid)

    def components(self) -> list[list[int]]:
        """Rigid components (sorted vertex lists, two vertices or more)."""
        return sorted(sorted(c) for c in self.comps.values())

    # -- pebble moves -------------------------------------------------------
    def _find_pebble(self, x: int, locked: int) -> bool:
        """Bring one free pebble to ``x`` along a directed path (never through ``locked``)."""
        peb, out = self.pebbles, self.out
        seen = {x, locked}
        parent: dict[int, int] = {}
        stack = [x]
        while stack:
            y = stack.pop()
            for z in out[y]:
                if z in seen:
                    continue
                seen.add(z)
                parent[z] = y
                if peb[z]:
                    _move_pebble(peb, out, parent, x, z)
                    return True
                stack.append(z)
        return False

    def add_edge(self, u: int, v: int) -> bool:
        """Try to insert the bar ``u v``; True if accepted (independent)."""
        if u == v or self.common(u, v) is not None:
            return False
        nbr, peb = self.nbr, self.pebbles
        for x, y in ((u, v), (v, u)):
            if len(nbr[x]) <= 1:                      # x was free: the bar is independent
                self._insert(x, y)
                if len(nbr[x]) == 1:
                    self._new_component({x, y})
                else:
                    a = nbr[x][0]
                    cid, first = self.common(a, y), self.common(x, a)
                    if cid is not None and first is not None:
                        self._grow(cid, x, first)
                    else:
                        self._new_component({x, y})
                return True
        while peb[u] < 2 and self._find_pebble(u, v):
            pass
        while peb[u] + peb[v] < 4:
            if not self._find_pebble(v, u):
                raise AssertionError(f"bar {u}-{v} outside every component is dependent")  # pragma: no cover
        self._insert(u if peb[u] else v, v if peb[u] else u)
        self._detect(u, v)
        return True

    def _insert(self, x: int, y: int) -> None:
        """Accept the bar ``x y``, covered by a free pebble of ``x``."""
        self.pebbles[x] -= 1
        self.out[x].append(y)
        self.nbr[x].append(y)
        self.nbr[y].append(x)
        self.accepted += 1

    def _detect(self, u: int, v: int) -> None:
        """After ``u v`` was accepted (three free pebbles on u and v): record its component.

        :meth:`add_edge` held all four pebbles on u and v before one covered the bar, so the bar is
        the only out-edge of u and v: their reach is ``{u, v}``, holding only the three pebbles, and
        rigid.  Every vertex that cannot reach a free pebble outside it joins it (Lee and Streinu's
        component detection).
        """
        peb, out = self.pebbles, self.out
        comp = {u, v}
        free: set[int] = set()
        queue = [w for x in comp for w in self.nbr[x] if w not in comp]
        while queue:
            w = queue.pop()
            if w in comp or w in free:
                continue
            seen, parent, st, hit = {w}, {}, [w], None
            while st and hit is None:
                y = st.pop()
                if peb[y] or y in free:
                    hit = y
                    break
                for z in out[y]:
                    if z not in comp and z not in seen:
                        seen.add(z)
                        parent[z] = y
                        st.append(z)
            if hit is None:
                comp |= seen
                queue.extend(x for y in seen for x in self.nbr[y] if x not in comp)
            else:
                while hit != w:
                    free.add(hit)
                    hit = parent[hit]
                free.add(w)
        self._new_component(comp)


def pin_framework(mechanism: Mechanism) -> tuple[int, list[list[int]], list[list[int]]]:
    """The bar-joint framework on the pins of a planar mechanism of revolute pins (module notes).

    Every joint is one pin (a vertex); a body with ``k >= 2`` pins becomes ``2 k - 3`` bars
    on them, a fan ``q1 q2, q1 qi, q2 qi`` that is rigid for generic points.  Returns the
    number of pins, each body's pins (joint indices, in ``Mechanism.bodies`` order)
    and, per pin ``v`` in a breadth-first order, the other ends of the bars that join
    ``v`` to pins earlier in that order (grouped two by two where one body gave them).

    >>> from mobilitylab.core.model import Joint, Mechanism
    >>> pin = Mechanism([Joint("R", ("B", "A", "C")), Joint("R", ("A", "C"))], motion="planar", ground="A")
    >>> pin_framework(pin)
    (2, [[0], [0, 1], [0, 1]], [[], [0, 0]])
    """
    joints = mechanism.joints
    body_pins: dict[str, list[int]] = {b: [] for b in mechanism.bodies}
    for i, j in enumerate(joints):
        for b in j.bodies:
            body_pins[b].append(i)
    start = body_pins[mechanism.ground][0]
    pos = {start: 0}
    queue = [start]
    for x in queue:
        for b in joints[x].bodies:
            for y in body_pins[b]:
                if y not in pos:
                    pos[y] = len(queue)
                    queue.append(y)
    back: list[list[int]] = [[] for _ in queue]
    for b in mechanism.bodies:
        q = sorted(pos[x] for x in body_pins[b])
        if len(q) >= 2:
            back[q[1]].append(q[0])
            for qi in q[2:]:
                back[qi] += [q[0], q[1]]
    # vertices renumbered in breadth-first order; bodies' pins mapped to those numbers
    pins = [[pos[x] for x in body_pins[b]] for b in mechanism.bodies]
    return len(queue), pins, back


def laman_generic(mechanism: Mechanism) -> GenericResult:
    """Generic mobility of a planar mechanism whose joints are all revolute pins (shared or not).

    Exact by Laman's theorem through :func:`pin_framework` (module notes); raises
    :class:`~mobilitylab.core.errors.MechanismError` for any other mechanism.

    >>> from mobilitylab.core.model import Joint, Mechanism
    >>> pin = Mechanism([Joint("R", ("B", "A", "C")), Joint("R", ("A", "C"))], motion="planar", ground="A")
    >>> g = laman_generic(pin)
    >>> g.mobility, g.rigid_subsystems, g.immobile
    (1, [['A', 'C']], ['A', 'C'])
    """
    if mechanism.motion != "planar" or any(j.type != "R" for j in mechanism.joints):
        raise MechanismError("Laman's theorem needs a planar mechanism whose joints are all type 'R'")
    V, pins, back = pin_framework(mechanism)
    game = LamanGame(V)
    for v in range(V):
        ends = back[v]
        if len(ends) > 2 and game.common(ends[0], ends[1]) is None:
            pair = next(((a, b) for i, a in enumerate(ends) for b in ends[i + 1:] if game.common(a, b) is not None),
                        None)
            if pair is not None:                 # two ends in one component first: v joins it at once
                rest = list(ends)
                rest.remove(pair[0])
                rest.remove(pair[1])
                ends = [*pair, *rest]
        for a in ends:
            game.add_edge(v, a)
    spinning = sum(1 for p in pins if len(p) == 1)
    mobility = 2 * V - game.accepted + spinning - 3
    groups: dict[int, list[str]] = {}
    for b, p in zip(mechanism.bodies, pins):
        if len(p) >= 2:
            groups.setdefault(game.common(p[0], p[1]), []).append(b)
    ground = mechanism.ground
    comps = sorted((g for g in groups.values() if len(g) > 1),
                   key=lambda g: (ground not in g, mechanism.index(g[0])))
    immobile = next((g for g in comps if ground in g), [ground])
    D, n = mechanism.D, mechanism.n
    total = sum(max(p.constraints, 0) for p in mechanism.pairs)
    rank = D * (n - 1) - mobility
    return GenericResult(mobility=mobility, rank=rank, constraints=total, redundant=total - rank,
                         rigid_subsystems=comps, immobile=list(immobile), method=METHOD_LAMAN)


# --------------------------------------------------------------------------- arithmetic in GF(p)
_PF = float(PRIME)
_OR = np.bitwise_or.reduce          # of entries in [0, p): nonzero exactly where one of them is


def _mulmod(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a * b mod p`` elementwise for int64 arrays in ``[0, p)`` (float quotient, wrapping int64 product).

    >>> int(_mulmod(np.array([PRIME - 1]), np.array([PRIME - 1]))[0])
    1
    """
    a, b = np.asarray(a, np.int64), np.asarray(b, np.int64)
    q = np.floor(a.astype(np.float64) * b.astype(np.float64) / _PF).astype(np.int64)
    with np.errstate(over="ignore"):
        r = a * b - q * PRIME              # exact modulo 2^64; the true value lies in (-2p, 2p)
    return r % PRIME


def _matmul_mod(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A @ B mod p`` for small int64 matrices with entries in ``[0, p)`` (or stacks of them, leading axis).

    >>> _matmul_mod(np.array([[PRIME - 1, 2]]), np.array([[3], [4]])).tolist()
    [[5]]
    """
    out = np.zeros((*A.shape[:-1], B.shape[-1]), np.int64)
    for s in range(0, A.shape[-1], 4096):            # partial sums of < 2^12 terms below 2^62
        part = _mulmod(A[..., :, s:s + 4096, None], B[..., None, s:s + 4096, :]).sum(axis=-2)
        out = (out + part % PRIME) % PRIME
    return out


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product mod p of arrays of 3-vectors (last axis)."""
    def m(i: int, j: int) -> np.ndarray:
        return _mulmod(a[..., i], b[..., j])
    return np.stack([(m(1, 2) - m(2, 1)) % PRIME, (m(2, 0) - m(0, 2)) % PRIME,
                     (m(0, 1) - m(1, 0)) % PRIME], axis=-1)


class _Diverged(Exception):
    """The draws of a stacked elimination need different pivots (or would exceed the memory limit together)."""


def _gauss_jordan(M: np.ndarray, ncols: int, inplace: bool = False) -> tuple[np.ndarray, list[int], list[int]]:
    """Gauss-Jordan elimination mod p on the first ``ncols`` columns of ``M`` (all rows reduced; ``M`` itself
    if ``inplace``).

    Returns the reduced matrix, the pivot columns and the pivot rows (in pivot order).  Each
    pivot updates the rows that have a nonzero in its column, on the columns between the
    pivot row's first and last nonzero (a slice, no index grid), in place: the product
    ``f * row`` mod p is ``f * row - q p`` with ``q`` the float quotient (the difference is
    exact modulo ``2^64`` and lies in ``(-2p, 2p)``), then one reduction mod p.

    ``M`` may also be a stack (shape ``(d, rows, cols)``) of ``d`` matrices with one pattern
    (the draws of :func:`modular_generic`): they are eliminated together with one pivot
    sequence, a pivot row being one that is nonzero in every matrix (a row zero in some of
    them gets the factor 0 there).  When no such row exists although some matrix has a
    candidate (their ranks may differ: probability about ``rows / p`` for random draws),
    ``_Diverged`` is raised and the caller eliminates them one by one.

    >>> R, pcols, prows = _gauss_jordan(np.array([[2, 4, 1], [1, 2, 0], [0, 1, 5]], np.int64), 2)
    >>> pcols, prows, R[1, :2].tolist(), (2 * int(R[1, 2])) % PRIME == PRIME - 1, R[2].tolist()
    ([0, 1], [0, 2], [0, 0], True, [0, 1, 5])
    >>> S = np.stack([np.array([[2, 4, 1], [1, 2, 0], [0, 1, 5]], np.int64), np.array([[1, 1, 0], [0, 0, 1],
    ...                                                                                [0, 3, 1]], np.int64)])
    >>> RS, pcols, prows = _gauss_jordan(S, 2)
    >>> pcols, prows, RS[0].tolist() == R.tolist()
    ([0, 1], [0, 2], True)
    >>> _gauss_jordan(np.array([[[1, 0]], [[0, 1]]], np.int64), 2)
    Traceback (most recent call last):
    ...
    mobilitylab.analysis.generic._Diverged: column 0
    """
    if M.ndim == 2:
        R, pcols, prows = _gauss_jordan(M[None], ncols, inplace)
        return R[0], pcols, prows
    if not inplace:
        M = M.copy()
    d, nrows = M.shape[0], M.shape[1]
    used = np.zeros(nrows, bool)
    pcols: list[int] = []
    prows: list[int] = []
    inv_p = 1.0 / _PF
    for c in range(ncols):
        col = M[:, :, c]
        nz = (col[0] if d == 1 else _OR(col, axis=0)).nonzero()[0]     # entries are >= 0: OR is 'any'
        cand = nz[~used[nz]] if pcols else nz
        if cand.size == 0:
            continue
        i = int(cand[0])
        if d > 1 and not col[:, i].all():             # a row nonzero in every matrix, or none can pivot
            both = cand[col[:, cand].all(axis=0)]
            if both.size == 0:
                raise _Diverged(f"column {c}")
            i = int(both[0])
        live = (M[0, i] if d == 1 else _OR(M[:, i], axis=0)).nonzero()[0]   # scaling keeps its zeros
        lo, hi = int(live[0]), int(live[-1]) + 1
        row = M[:, i, lo:hi]
        inv = np.array([pow(v, -1, PRIME) for v in col[:, i].tolist()], np.int64)[:, None]
        q = (row * (inv / _PF)).astype(np.int64)
        row *= inv                                     # wraps modulo 2^64, like q * p
        q *= PRIME
        row -= q
        row %= PRIME                                   # the pivot row, scaled to a leading 1
        nz = nz[nz != i]
        if nz.size:
            whole = 2 * nz.size > nrows             # most rows take part: update them all in place
            if whole:
                fz = col.copy()                     # (a row with f = 0 gets q = 0 and stays)
                fz[:, i] = 0
            else:
                fz = M[:, nz, c]
            t = (fz * inv_p)[:, :, None] * row.astype(np.float64)[:, None, :]   # (the row cast once, not per entry)
            q = t.astype(np.int64)                    # truncation: the floor, as t >= 0
            q *= PRIME
            prod = fz[:, :, None] * row[:, None, :]   # wraps modulo 2^64, like q
            prod -= q                                  # now exactly f * row - q p, in (-2p, 2p)
            block = M[:, :, lo:hi] if whole else M[:, nz, lo:hi]
            block -= prod
            block %= PRIME
            if not whole:
                M[:, nz, lo:hi] = block
        used[i] = True
        pcols.append(c)
        prows.append(i)
    return M, pcols, prows


def _annihilator(S: np.ndarray) -> tuple[np.ndarray, int]:
    """Rows ``W`` spanning ``{w : S w = 0}`` mod p, and ``rank(S)``: the constraint rows of a twist basis."""
    f, D = S.shape
    R, pcols, prows = _gauss_jordan(S, D)
    free = [c for c in range(D) if c not in pcols]
    W = np.zeros((len(free), D), np.int64)
    for k, c in enumerate(free):
        W[k, c] = 1
        for r, pc in zip(prows, pcols):
            W[k, pc] = (-R[r, c]) % PRIME
    return W, len(pcols)


# --------------------------------------------------------------------------- random realisations
def _random_twists(motion: str, kind: str, f: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """Random twist bases (shape ``(count, f, D)``, mod p) of ``count`` joints of one type.

    Polynomial of degree at most 2 in the random data (module notes).
    """
    def r(*shape: int) -> np.ndarray:
        return rng.integers(0, PRIME, size=(count, *shape), dtype=np.int64)

    def cat(*parts: np.ndarray) -> np.ndarray:
        return np.concatenate(parts, axis=-1)

    zero = np.zeros((count, 3), np.int64)
    if motion == "spatial":
        if kind in ("R", "H", "C"):
            p, u = r(3), r(3)
            m = _cross(p, u)
            if kind == "H":
                m = (m + _mulmod(r(1), u)) % PRIME
            rows = [cat(u, m)]
            if kind == "C":
                rows.append(cat(zero, u))
            return np.stack(rows, axis=1)
        if kind == "P":
            return cat(zero, r(3))[:, None, :]
        if kind == "U":
            p, U = r(3), r(2, 3)
            return cat(U, _cross(p[:, None, :], U))
        if kind == "S":
            p = r(3)
            E = np.broadcast_to(np.eye(3, dtype=np.int64), (count, 3, 3))
            return cat(E, _cross(p[:, None, :], E))
        if kind == "E":
            n, ab = r(3), r(2, 3)
            return np.concatenate([cat(n, zero)[:, None, :], cat(np.zeros((count, 2, 3), np.int64),
                                                               _cross(n[:, None, :], ab))], axis=1)
    elif motion == "planar":
        if kind in ("R", "slot"):
            xy = r(2)
            rows = [np.stack([np.ones(count, np.int64), xy[:, 1], (-xy[:, 0]) % PRIME], axis=-1)]
            if kind == "slot":
                rows.append(cat(np.zeros((count, 1), np.int64), r(2)))
            return np.stack(rows, axis=1)
        if kind == "P":
            return cat(np.zeros((count, 1), np.int64), r(2))[:, None, :]
    elif motion == "spherical" and kind == "R":
        return r(1, 3)
    if kind == "twists":
        return r(f, 6 if motion == "spatial" else 3)
    raise AssertionError((motion, kind))  # pragma: no cover - the model validates the types


def _annihilators(S: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
    """:func:`_annihilator` of a batch ``S`` (``(B, f, D)``): rows ``(D - f, D)`` and ``rank(S)`` per joint.

    Gauss-Jordan on all joints at once, with the pivot columns of the first one (joints
    of one type share their zero pattern); a joint with a zero pivot there (probability
    at most ``f / p`` for a generic one) is eliminated alone.
    """
    B, f, D = S.shape
    orig, S = S, S.copy()
    alone = np.zeros(B, bool)
    pcols: list[int] = []
    for c in range(f):
        nz = np.flatnonzero(S[0, c])
        if nz.size == 0:
            alone[:] = True
            break
        col = int(nz[0])
        pcols.append(col)
        piv = S[:, c, col]
        alone |= piv == 0
        inv = np.array([pow(int(v), -1, PRIME) if v else 0 for v in piv], np.int64)
        S[:, c, :] = _mulmod(S[:, c, :], inv[:, None])
        for r in range(f):
            if r != c:
                fac = S[:, r, col].copy()
                S[:, r, :] = (S[:, r, :] - _mulmod(fac[:, None], S[:, c, :])) % PRIME
    out: list[np.ndarray] = []
    ranks = np.full(B, f)
    if len(pcols) == f:
        free = [c for c in range(D) if c not in pcols]
        W = np.zeros((B, D - f, D), np.int64)
        for k, c in enumerate(free):
            W[:, k, c] = 1
            W[:, k, pcols] = (-S[:, :, c]) % PRIME
        out = [W[i] for i in range(B)]
    else:
        out = [np.zeros((0, D), np.int64)] * B
    for i in np.flatnonzero(alone):
        out[i], ranks[i] = _annihilator(orig[i])
    return out, ranks


def _constraint_rows(mechanism: Mechanism, rng: np.random.Generator) -> tuple[list[np.ndarray], int, int]:
    """Per pair the constraint rows ``W`` (mod p) of one random realisation.

    Also returns the rows of the full system (``D`` per twist-type pair, one per
    line) and the joint freedoms that the realisation lost (``f - rank S``).
    Joints of one type are drawn together.
    """
    motion = mechanism.motion
    first: dict[int, int] = {}
    for k, pair in enumerate(mechanism.pairs):
        first.setdefault(pair.index, k)
    groups: dict[tuple[str, int], list[int]] = {}
    for i, k in first.items():
        j = mechanism.joints[i]
        size = len(j.lines) if j.type == "lines" else mechanism.pairs[k].f
        groups.setdefault((j.type, size), []).append(i)
    per_joint: dict[int, tuple[np.ndarray, int]] = {}
    for (kind, size), idx in groups.items():
        if kind == "lines":
            p, d = (rng.integers(0, PRIME, size=(len(idx), size, 3), dtype=np.int64) for _ in range(2))
            rows_ = np.concatenate([_cross(p, d), d], axis=-1)
            per_joint.update({i: (rows_[n], 0) for n, i in enumerate(idx)})
        else:
            Ws, ranks = _annihilators(_random_twists(motion, kind, size, len(idx), rng))
            per_joint.update({i: (Ws[n], size - int(ranks[n])) for n, i in enumerate(idx)})
    rows, lost, out = 0, 0, []
    for k, pair in enumerate(mechanism.pairs):
        j = mechanism.joints[pair.index]
        W, lo = per_joint[pair.index]
        out.append(W)
        rows += len(j.lines) if j.type == "lines" else mechanism.D
        lost += lo                      # every pair of a shared pin has the joint's rates
    return out, rows, lost


class _TooLarge(Exception):
    pass


def _frontal(mechanism: Mechanism, Ws: list[list[np.ndarray]], order: list[str],
             nulls: int, rng: np.random.Generator) -> tuple[int, np.ndarray | None]:
    """Rank of ``W_j (t_b - t_a) = 0`` mod p by frontal elimination in ``order``; ``nulls`` random null vectors.

    ``Ws`` holds the constraint rows of ``d`` draws (``Ws[k][j]`` those of pair ``j`` in draw ``k``),
    eliminated together (one stacked array, one pivot sequence: the numpy calls of a pivot
    serve every draw).  Returns their common rank and the null vectors (shape
    ``(d, D * len(order), nulls)``, or ``None``).  Raises ``_Diverged`` when the draws need
    different pivots (then their ranks may differ) or their stacked front would exceed
    :data:`MAX_FRONT_ENTRIES`; one draw alone never diverges.
    """
    D, d = mechanism.D, len(Ws)
    pos = {b: k for k, b in enumerate(order)}
    nb = len(order)
    by_lead: dict[int, list[tuple[np.ndarray, int | None, int | None]]] = {}
    for k, pair in enumerate(mechanism.pairs):
        h = Ws[0][k].shape[0]
        if any(W[k].shape[0] != h for W in Ws):
            raise _Diverged(f"pair {k}")
        if h == 0:
            continue
        pa, pb = pos.get(pair.a), pos.get(pair.b)
        lead = min(x for x in (pa, pb) if x is not None)
        by_lead.setdefault(lead, []).append((np.stack([W[k] for W in Ws]), pa, pb))
    carried = np.zeros((d, 0, 0), np.int64)
    rank = 0
    steps: list[tuple[int, list[int], np.ndarray, int]] = []
    for p in range(nb):
        new = by_lead.get(p, [])
        hi = p + max(1, carried.shape[2] // D) - 1 if carried.size else p
        for W, pa, pb in new:
            hi = max(hi, *(q for q in (pa, pb) if q is not None))
        width = hi - p + 1
        nrows = carried.shape[1] + sum(W.shape[1] for W, _, _ in new)
        if nrows * D * width > MAX_FRONT_ENTRIES:
            raise _TooLarge(f"the elimination front reaches {width} bodies")
        if d * nrows * D * width > MAX_FRONT_ENTRIES:
            raise _Diverged("the stacked front is too large")
        block = np.zeros((d, nrows, D * width), np.int64)
        block[:, :carried.shape[1], :carried.shape[2]] = carried
        r0 = carried.shape[1]
        for W, pa, pb in new:
            h = W.shape[1]
            for neg, q in ((True, pa), (False, pb)):
                if q is not None:
                    part = block[:, r0:r0 + h, D * (q - p):D * (q - p + 1)]
                    part += (-W) % PRIME if neg else W
                    part %= PRIME
            r0 += h
        if nrows == 0:
            steps.append((p, [], np.zeros((d, 0, D * width), np.int64), width))
            carried = np.zeros((d, 0, 0), np.int64)
            continue
        R, pcols, prows = _gauss_jordan(block, D, inplace=True)
        rank += len(pcols)
        steps.append((p, pcols, R[:, prows], width))
        keep = _OR(_OR(R[:, :, D:], axis=2), axis=0) != 0   # the rows left for the next bodies (not zero)
        keep[prows] = False
        carried = R[:, keep.nonzero()[0], D:]              # (an index array gathers faster than the mask)
        if carried.shape[1] > carried.shape[2] * (1 + ROW_SLACK):   # dependent rows: keep a basis
            Rc, _, pr = _gauss_jordan(carried, carried.shape[2])
            carried = Rc[:, pr]
        while carried.shape[2] > 0 and not carried[:, :, -D:].any():
            carried = carried[:, :, :-D]
        if carried.shape[1] == 0:
            carried = np.zeros((d, 0, 0), np.int64)
    if nulls == 0:
        return rank, None
    X = np.zeros((d, D * nb, nulls), np.int64)
    for p, pcols, PR, width in reversed(steps):
        free = [c for c in range(D) if c not in pcols]
        X[:, D * p + np.array(free, int)] = rng.integers(0, PRIME, size=(d, len(free), nulls), dtype=np.int64)
        if pcols:
            rows = PR.copy()
            rows[:, :, pcols] = 0                    # each pivot row: 1 at its pivot, 0 at the others
            live = _OR(_OR(rows, axis=0), axis=0).nonzero()[0]
            if live.size:                            # (the rows are sparse: only up to their last nonzero)
                seg = X[:, D * p:D * p + int(live[-1]) + 1]
                X[:, D * p + np.array(pcols, int)] = (-_matmul_mod(rows[:, :, :seg.shape[1]], seg)) % PRIME
    return rank, X


def _front_work(mechanism: Mechanism, order: list[str]) -> tuple[float, int]:
    """Estimated multiply-adds and largest block (numbers) of :func:`_frontal` with this order."""
    D = mechanism.D
    pos = {b: k for k, b in enumerate(order)}
    reach: dict[int, int] = {}
    for pair in mechanism.pairs:
        ps = [pos[x] for x in (pair.a, pair.b) if x in pos]
        lead = min(ps)
        reach[lead] = max(reach.get(lead, lead), max(ps))
    work, biggest, hi = 0.0, 0, -1
    for p in range(len(order)):
        hi = max(hi, p, reach.get(p, p))
        cols = D * (hi - p + 1)
        rows = cols
        work += D * rows * cols
        biggest = max(biggest, rows * cols)
    return work, biggest


def _elimination_order(mechanism: Mechanism) -> list[str]:
    """Non-fixed bodies in breadth-first order from a far body (a small band for chains and grids)."""
    adj: dict[str, list[str]] = {b: [] for b in mechanism.bodies}
    for p in mechanism.pairs:
        adj[p.a].append(p.b)
        adj[p.b].append(p.a)

    def bfs(start: str) -> list[str]:
        seen, queue = {start}, [start]
        for x in queue:
            for y in adj[x]:
                if y not in seen:
                    seen.add(y)
                    queue.append(y)
        return queue

    far = bfs(mechanism.ground)[-1]
    return [b for b in bfs(far) if b != mechanism.ground]


def modular_generic(mechanism: Mechanism, draws: int = DRAWS, seed: int = 0) -> GenericResult:
    """Generic mobility by the exact rank mod :data:`PRIME` at ``draws`` random realisations (module notes).

    Raises :class:`~mobilitylab.core.errors.MechanismError` when the elimination would exceed
    :data:`MAX_FRONT_ENTRIES` or :data:`MAX_FRONT_WORK`.

    >>> from mobilitylab.core.model import Joint, Mechanism
    >>> pin = Mechanism([Joint("R", ("B", "A", "C")), Joint("R", ("A", "C"))], motion="planar", ground="A")
    >>> g = modular_generic(pin)
    >>> g.mobility, g.rigid_subsystems
    (1, [['A', 'C']])
    """
    D, n = mechanism.D, mechanism.n
    order = _elimination_order(mechanism)
    rng = np.random.default_rng(seed)
    work, biggest = _front_work(mechanism, order)
    if work > MAX_FRONT_WORK or biggest > MAX_FRONT_ENTRIES:
        raise MechanismError(f"the exact generic rank is too large to compute here: {len(order)} bodies, "
                             f"elimination work about {work:.1e} (limit {MAX_FRONT_WORK:.0e}), "
                             f"largest front {biggest:.1e} numbers (limit {MAX_FRONT_ENTRIES:.0e})")
    solve = _frontal
    results = []
    rows = 0
    rates = sum(p.f for p in mechanism.pairs if mechanism.joints[p.index].type != "lines")
    try:
        drawn = [_constraint_rows(mechanism, rng) for _ in range(draws)]
        rows = drawn[-1][1]
        try:                                        # all draws in one stacked elimination
            rank, X = solve(mechanism, [Ws for Ws, _, _ in drawn], order, 2, rng)
            solved = [(rank, X[k]) for k in range(draws)]
        except _Diverged:                           # they need different pivots: one by one
            solved = [(r, X[0]) for r, X in (solve(mechanism, [Ws], order, 2, rng) for Ws, _, _ in drawn)]
        for (rank, X), (_, _, lost) in zip(solved, drawn):
            results.append((rank + rates - lost, X))     # rank of the full system of this draw
    except _TooLarge as err:
        raise MechanismError(f"the exact generic rank is too large to compute here ({err}; "
                             f"limit {MAX_FRONT_ENTRIES:,} numbers)") from None
    best = max(r for r, _ in results)
    good = [X for r, X in results if r == best]
    mobility = D * (n - 1) + rates - best
    # rigid subsystems: bodies whose twists agree in every null vector of every best draw
    sig: dict[tuple, list[str]] = {}
    zero = tuple([0] * (D * 2 * len(good)))
    keyed = {mechanism.ground: zero}
    stacked = np.hstack(good)
    for k, b in enumerate(order):
        keyed[b] = tuple(stacked[D * k:D * (k + 1)].ravel().tolist())
    for b in mechanism.bodies:
        sig.setdefault(keyed[b], []).append(b)
    comps = [g for g in sig.values() if len(g) > 1]
    ground = mechanism.ground
    comps.sort(key=lambda g: (ground not in g, mechanism.index(g[0])))
    immobile = next((g for g in comps if ground in g), [ground])
    per_draw = 2 * (rows + D) / PRIME
    bound = (2 * rows / PRIME) ** len(good) + n * n / 2 * (per_draw ** len(good) + PRIME ** -2.0)
    total = sum(max(p.constraints, 0) for p in mechanism.pairs)
    rank = D * (n - 1) - mobility
    return GenericResult(mobility=mobility, rank=rank, constraints=total, redundant=total - rank,
                         rigid_subsystems=comps, immobile=list(immobile),
                         method=f"exact rank mod p at random realisations (Schwartz-Zippel, error <= {bound:.0e})",
                         exact=True, error_bound=bound)
def _count(mechanism: Mechanism) -> GenericResult:
    """The pebble-game count (exact only where :func:`counting_theorem` says so)."""
    D = mechanism.D
    n = mechanism.n
    game = PebbleGame(n, D)
    idx = {b: k for k, b in enumerate(mechanism.bodies)}
    total = 0
    # bodies in breadth-first order, each joined to the earlier ones: a new body meets the rigid
    # component grown so far (one contracted vertex), so the pebble searches stay short
    adj: list[list[tuple[int, int]]] = [[] for _ in range(n)]
    for p in mechanism.pairs:
        c = max(p.constraints, 0)
        total += c
        if c:
            a, b = idx[p.a], idx[p.b]
            adj[a].append((b, c))
            adj[b].append((a, c))
    pos = [-1] * n
    queue = [idx[mechanism.ground]]
    pos[queue[0]] = 0
    for a in queue:
        for b, c in adj[a]:
            if pos[b] < 0:
                pos[b] = len(queue)
                queue.append(b)
            elif pos[b] < pos[a]:
                game.add_edges(b, a, c)             # every pair once, from its later body
    rank = game.accepted
    comps = [[mechanism.bodies[v] for v in g] for g in game.components()]
    ground = mechanism.ground
    comps.sort(key=lambda g: (ground not in g, mechanism.index(g[0])))
    immobile = next((g for g in comps if ground in g), [ground])
    return GenericResult(mobility=D * (n - 1) - rank, rank=rank, constraints=total,
                         redundant=total - rank, rigid_subsystems=comps, immobile=list(immobile))


COUNT_ONLY = "pebble game count: a lower bound of the generic mobility, no theorem makes it exact here"
"""Label of the count where it is not exact (asked for, or the exact rank too large)."""


def generic_mobility(mechanism: Mechanism, method: str = "auto", seed: int = 0) -> GenericResult:
    """Generic degree of freedom, idle freedoms included, with the rigid subsystems.

    Parameters
    ----------
    mechanism
        Any mechanism; its geometry is ignored (only joint types, bodies and
        shared pins matter).
    method
        ``"auto"`` (default): the pebble game where a theorem makes it exact
        (:func:`counting_theorem`), otherwise the exact rank mod p at random
        realisations (module notes).  ``"exact"``: always the rank mod p.
        ``"count"``: always a pebble game (the theorem's where one applies,
        otherwise the body count, labelled a lower bound).
    seed
        Seed of the random realisations.

    Returns
    -------
    GenericResult
        :attr:`~GenericResult.method` names the method and, for the random
        one, the Schwartz-Zippel bound of its error probability.

    Examples
    --------
    >>> from mobilitylab.core.model import Joint, Mechanism
    >>> wedge = Mechanism([Joint("P", ("g", "w1")), Joint("P", ("w1", "w2")), Joint("P", ("w2", "g"))],
    ...                   motion="planar")
    >>> generic_mobility(wedge).mobility, generic_mobility(wedge, method="count").mobility
    (1, 0)
    >>> pin = Mechanism([Joint("R", ("B", "A", "C")), Joint("R", ("A", "C"))], motion="planar", ground="A")
    >>> generic_mobility(pin).mobility, generic_mobility(pin).method == METHOD_LAMAN
    (1, True)
    """
    if method not in ("auto", "exact", "count"):
        raise MechanismError(f"method must be 'auto', 'exact' or 'count', got {method!r}")
    theorem = counting_theorem(mechanism)
    if method == "count" or (method == "auto" and theorem is not None):
        if theorem == METHOD_LAMAN:
            return laman_generic(mechanism)
        out = _count(mechanism)
        out.method = theorem or COUNT_ONLY
        out.exact = theorem is not None
        return out
    try:
        return modular_generic(mechanism, seed=seed)
    except MechanismError as err:
        if method == "exact":
            raise
        out = _count(mechanism)
        out.method = f"{COUNT_ONLY} ({err})"
        out.exact = False
        return out


@dataclass
class ContractedCount:
    """Grübler's count after every rigid subsystem is merged into one body."""

    n: int
    m: int
    sum_f: int
    mobility: int
    merged: list[list[str]]


def contract_rigid_subsystems(mechanism: Mechanism) -> ContractedCount:
    """Apply the book's subsystem rule: merge rigid subsystems, then count.

    Joints inside a rigid subsystem disappear; joints between two subsystems
    remain (a pin shared by several bodies joins each merged body it reaches
    once, as a pin of the merged bodies).  Several joints that end up between the same two merged bodies are
    counted with their combined constraints, capped at ``D`` (a rigid
    connection).  The resulting Grübler count equals the generic mobility
    where counting is exact (:func:`counting_theorem`); elsewhere it can be
    smaller (the wedge of three sliders: count 0, generic mobility 1).

    >>> from mobilitylab.mechanisms.catalogue import build
    >>> c = contract_rigid_subsystems(build("two systems sharing the fixed body"))
    >>> c.n, c.m, c.mobility
    (4, 4, 1)
    """
    g = generic_mobility(mechanism)
    label = {b: b for b in mechanism.bodies}
    for comp in g.rigid_subsystems:
        head = mechanism.ground if mechanism.ground in comp else comp[0]
        for b in comp:
            label[b] = head
    D = mechanism.D
    constraints = {p.index: max(p.constraints, 0) for p in mechanism.pairs}
    between: dict[frozenset, int] = {}
    for i, joint in enumerate(mechanism.joints):
        merged = list(dict.fromkeys(label[b] for b in joint.bodies))   # a shared pin joins merged bodies once
        for other in merged[1:]:
            key = frozenset((merged[0], other))
            between[key] = min(D, between.get(key, 0) + constraints[i])
    n = len(set(label.values()))
    m = len(between)
    sum_f = sum(D - c for c in between.values())
    return ContractedCount(n=n, m=m, sum_f=sum_f, mobility=D * (n - 1 - m) + sum_f,
                           merged=g.rigid_subsystems)
