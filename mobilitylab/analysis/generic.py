"""Generic mobility: Grübler's count done right, with rigid subsystems found exactly.

Wittenburg warns (Sect. 4.1) that (4.1) and (4.2) give the true degree of
freedom only if no subsystem has ``F <= 0``; every such subsystem must first be
counted as one rigid body.  For generic geometry this rule has an exact,
fast form.  Replace every joint of freedom ``f`` by ``D - f`` independent bars
(constraints) between its two bodies.  By Tay's theorem :cite:`tay1984` a set
of bars is independent for generic geometry exactly when every subset of
``k`` bodies carries at most ``D (k - 1)`` of them; these sets are the
independent sets of the union of ``D`` graphic matroids.  The ``(D, D)``
pebble game of Lee and Streinu :cite:`lee2008pebble` finds a maximal
independent set (its size is the generic rank ``r``) and the *rigid
components*: maximal sets of bodies that the bars hold together rigidly.  Then

.. math::  F_\\text{generic} = D\\,(n - 1) - r .

Contracting each rigid component to one body and applying Grübler's formula to
what remains gives the same number (:func:`contract_rigid_subsystems`): this is
the book's subsystem rule.

The game runs in ``O(n m)`` time in the worst case and far faster in
practice, because every rigid component found is contracted into one vertex:
a bar whose bodies already lie in one rigid component is rejected at once.

Examples
--------
>>> from mobilitylab.mechanisms.catalogue import build
>>> g = generic_mobility(build("two systems sharing the fixed body"))
>>> g.mobility, g.redundant
(1, 1)
"""

from __future__ import annotations

from dataclasses import dataclass, field

from mobilitylab.core.model import Mechanism


@dataclass
class GenericResult:
    """Result of :func:`generic_mobility`.

    Attributes
    ----------
    mobility
        Generic degree of freedom ``D (n - 1) - rank``.
    rank
        Number of independent constraints (generic rank).
    constraints
        Total number of nominal constraints ``sum(D - f_i)``.
    redundant
        ``constraints - rank``: constraints that are dependent for every
        geometry (the generic part of the defect).
    rigid_subsystems
        Rigid components with two or more bodies, as lists of body names (the
        component with the fixed body first, if it has one).
    immobile
        Bodies that cannot move relative to the fixed body (the fixed body's
        rigid component, the fixed body itself included).
    """

    mobility: int
    rank: int
    constraints: int
    redundant: int
    rigid_subsystems: list[list[str]] = field(default_factory=list)
    immobile: list[str] = field(default_factory=list)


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
        self.members: dict[int, list[int]] = {v: [v] for v in range(n)}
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

    def _remove_edge(self, p: int, w: int) -> None:
        """Remove one edge p -> w (w a representative) from out[p]."""
        out = self._heads(p)
        for i, z in enumerate(out):
            if z == w:
                del out[i]
                return
        raise AssertionError("edge not found")  # pragma: no cover

    # -- pebble moves -------------------------------------------------------
    def _find_pebble(self, x: int, locked: int) -> bool:
        """Bring one free pebble to ``x`` along a directed path (never taking ``locked``'s)."""
        peb = self.pebbles
        seen = {x, locked}
        parent: dict[int, int] = {}
        stack = [x]
        while stack:
            y = stack.pop()
            for z in list(self._heads(y)):
                if z in seen:
                    continue
                seen.add(z)
                parent[z] = y
                if peb[z] > 0:
                    # reverse the path x -> ... -> z
                    peb[z] -= 1
                    w = z
                    while w != x:
                        p = parent[w]
                        self._remove_edge(p, w)
                        self.out[w].append(p)
                        w = p
                    peb[x] += 1
                    return True
                stack.append(z)
        return False

    def add_edge(self, u: int, v: int) -> bool:
        """Try to insert the edge ``u v``; True if accepted (independent)."""
        u, v = self.find(u), self.find(v)
        if u == v:
            return False
        k, peb = self.k, self.pebbles
        while peb[u] < k:
            if not self._find_pebble(u, v):
                break
        while peb[u] + peb[v] < k + 1:
            if not self._find_pebble(v, u):
                return False
        if peb[u] == 0:  # pragma: no cover - impossible: u holds k >= 1 pebbles or v holds k + 1
            u, v = v, u
        peb[u] -= 1
        self.out[u].append(v)
        self.accepted += 1
        if peb[u] + peb[v] == k:
            self._detect_component(u, v)
        return True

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
        r = max(vertices, key=lambda x: len(self.members[x]))
        group = self.members[r]
        for x in vertices:
            self.out[x] = []                 # every out-edge of the set is internal
            if x != r:
                group.extend(self.members.pop(x))
                self.pebbles[x] = 0
                self.rep[x] = r
        self.pebbles[r] = self.k
        self._expanded = False

    def _expand(self) -> None:
        """Add to each component the vertices without free pebbles whose edges all point into it.

        Such a vertex ``y`` makes the set larger and still tight (it brings no
        pebble and no out-edge); repeat until nothing changes.  Done once, when
        the components are asked for.
        """
        if self._expanded:
            return
        reps = [v for v in range(self.n) if self.rep[v] == v]
        tails: dict[int, list[int]] = {}
        for y in reps:
            for z in self._heads(y):
                tails.setdefault(z, []).append(y)
        queue = [r for r in reps if len(self.members[r]) > 1]
        while queue:
            r = self.find(queue.pop())
            for y in tails.get(r, []):
                y = self.find(y)
                if y == r or self.pebbles[y] > 0:
                    continue
                if all(z == r for z in self._heads(y)):
                    self._contract({r, y})
                    r = self.find(r)
                    queue.append(r)
                    for z in list(tails.pop(y, [])):
                        tails.setdefault(r, []).append(z)
        self._expanded = True

    def components(self) -> list[list[int]]:
        """Rigid components with two or more vertices (sorted vertex lists)."""
        self._expand()
        return sorted(sorted(g) for g in self.members.values() if len(g) > 1)


def generic_mobility(mechanism: Mechanism) -> GenericResult:
    """Generic degree of freedom with rigid subsystems counted as one body.

    Parameters
    ----------
    mechanism
        Any mechanism; its geometry is ignored.

    Returns
    -------
    GenericResult
    """
    D = mechanism.D
    n = mechanism.n
    game = PebbleGame(n, D)
    idx = mechanism.index
    total = 0
    for p in mechanism.pairs:
        c = max(p.constraints, 0)
        total += c
        a, b = idx(p.a), idx(p.b)
        for _ in range(c):
            if not game.add_edge(a, b):
                break       # the remaining copies of a rejected bar are dependent too
    rank = game.accepted
    comps = [[mechanism.bodies[v] for v in g] for g in game.components()]
    ground = mechanism.ground
    comps.sort(key=lambda g: (ground not in g, mechanism.index(g[0])))
    immobile = next((g for g in comps if ground in g), [ground])
    return GenericResult(mobility=D * (n - 1) - rank, rank=rank, constraints=total,
                         redundant=total - rank, rigid_subsystems=comps, immobile=list(immobile))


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
    remain.  Several joints that end up between the same two merged bodies are
    counted with their combined constraints, capped at ``D`` (a rigid
    connection).  The resulting Grübler count equals the generic mobility.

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
    between: dict[frozenset, int] = {}
    for p in mechanism.pairs:
        a, b = label[p.a], label[p.b]
        if a == b:
            continue
        key = frozenset((a, b))
        between[key] = min(D, between.get(key, 0) + max(p.constraints, 0))
    n = len(set(label.values()))
    m = len(between)
    sum_f = sum(D - c for c in between.values())
    return ContractedCount(n=n, m=m, sum_f=sum_f, mobility=D * (n - 1 - m) + sum_f,
                           merged=g.rigid_subsystems)
