"""Instantaneous (first-order) mobility from the rank of the loop closure equations.

Every joint contributes its freedom twists (:mod:`mobilitylab.core.model`).  A
spanning tree of the joint graph, grown from the fixed body, leaves one chord
per independent loop; around loop ``l`` the relative twists must add up to
zero,

.. math::  \\sum_{j \\in \\text{loop } l} \\pm S_j\\,\\dot q_j = 0
           \\qquad (D \\text{ rows per loop}).

With ``A`` the ``D L x sum(f)`` matrix of these equations, the instantaneous
degree of freedom is ``F = sum(f) - rank(A)`` and the defect of (4.1)/(4.2) is
``d = F - F_Grübler = D L - rank(A)``: the number of loop rows that depend on
the others.  The left null space of ``A`` holds the *self-stresses*: wrenches
that the joints can carry with no load applied.

Rank decisions (:func:`~mobilitylab.core.linalg.numerical_rank`)
----------------------------------------------------------------
Translational twist components are divided by the mechanism's length scale
(:meth:`~mobilitylab.core.model.Mechanism.length_scale`), so that rotation and
translation rows are of comparable size and scaling the whole mechanism does
not change any decision.  A singular value counts as zero when it is at most
``rtol * s_max`` with ``rtol = 1e-9`` by default (:data:`~mobilitylab.core.linalg.DEFAULT_RTOL`).
Geometry given to about six significant digits, such as hand-typed
coordinates, therefore still shows its exact dependencies; pass a larger
``rtol`` for measured, noisy geometry.

The sparse path (large mechanisms) decides each pivot of its elimination with
the absolute tolerance ``rtol * s_max`` of the whole (scaled) matrix
(:func:`mobilitylab.core.linalg.sparse_factor`).  It stays scale-aware for the same
two reasons: the rows are built from the same scaled twists, and orthogonal
eliminations keep norms, so multiplying the geometry by any unit factor
multiplies pivots and tolerance alike.

Examples
--------
>>> from mobilitylab.mechanisms.catalogue import build
>>> r = instantaneous_mobility(build("planar four-bar as spatial"))
>>> r.mobility, r.defect, r.dependent_rows
(1, 3, ['loop 1 (closed by joint #3): wx', 'loop 1 (closed by joint #3): wy', 'loop 1 (closed by joint #3): vz'])
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Callable

import numpy as np

from mobilitylab.analysis.grubler import grubler_of
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.linalg import DEFAULT_RTOL
from mobilitylab.core.model import Mechanism

DENSE_MAX_ENTRIES = 250_000
"""Above this many loop-matrix entries (``D * loops * sum_f``, nominal) ``method="auto"`` goes sparse.

The dense SVD costs about ``rows * columns * min(rows, columns)``; the sparse
elimination a fraction of a millisecond per body and per joint.  They cross near a
few hundred thousand entries (a loop matrix of 300 x 800)."""

SELF_STRESS_MAX_ROWS = 1500
"""Above this many loop rows the self-stresses are not computed unless asked for."""

COMPONENTS = {
    "spatial": ["wx", "wy", "wz", "vx", "vy", "vz"],
    "planar": ["w", "vx", "vy"],
    "spherical": ["wx", "wy", "wz"],
}




def scale_vector(mechanism: Mechanism) -> np.ndarray:
    """Factors that make twist components dimensionless: 1 for rotations, 1/L for translations."""
    L = mechanism.length_scale()
    if mechanism.motion == "spatial":
        return np.array([1, 1, 1, 1 / L, 1 / L, 1 / L])
    if mechanism.motion == "planar":
        return np.array([1, 1 / L, 1 / L])
    return np.ones(3)


@dataclass
class LoopSystem:
    """The loop closure matrix and what its rows and columns mean.

    Attributes
    ----------
    A
        Scaled loop matrix, shape ``(D * loops, sum_f)``.
    row_names
        ``'loop 2 (closed by joint 'X' (#5)): wz'`` for every row.
    columns
        For every column the index into ``mechanism.pairs`` and the twist number.
    incidence
        ``(loops, m)`` matrix of signs ``C[l, j]``: joint ``j`` enters loop ``l``
        with twist ``C[l, j] * S_j``.
    scale
        The row scaling used (see :func:`scale_vector`).
    """

    A: np.ndarray
    row_names: list[str]
    columns: list[tuple[int, int]]
    incidence: np.ndarray
    scale: np.ndarray
    tree: list[int]
    chords: list[int]
    parent: dict


def loop_system(mechanism: Mechanism) -> LoopSystem:
    """Build the loop closure equations over a cycle basis (one loop per chord)."""
    if not mechanism.has_geometry:
        missing = [p.label for p in mechanism.pairs if p.twists is None]
        raise MechanismError(f"the rank analysis needs the geometry of every joint; "
                             f"{missing[0]} has none")
    D = mechanism.D
    tree, chords, parent = mechanism.spanning_tree()
    pairs = mechanism.pairs
    # orientation of tree joints: +1 if the joint's twist is child-relative-to-parent
    sign = {}
    child_of = {}
    for body, (par, k) in parent.items():
        if k is None:
            continue
        p = pairs[k]
        sign[k] = 1.0 if p.b == body else -1.0
        child_of[k] = body
    C = np.zeros((len(chords), len(pairs)))

    def path(body: str) -> list[int]:
        ks = []
        while True:
            par, k = parent[body]
            if k is None:
                return ks
            ks.append(k)
            body = par

    for l, c in enumerate(chords):
        pc = pairs[c]
        for k in path(pc.b):
            C[l, k] += sign[k]
        for k in path(pc.a):
            C[l, k] -= sign[k]
        C[l, c] = -1.0
    columns: list[tuple[int, int]] = []
    col_start = []
    for k, p in enumerate(pairs):
        col_start.append(len(columns))
        columns.extend((k, t) for t in range(p.twists.shape[0]))
    scale = scale_vector(mechanism)
    A = np.zeros((D * len(chords), len(columns)))
    for l in range(len(chords)):
        for k in np.nonzero(C[l])[0]:
            S = pairs[k].twists * scale       # (f, D)
            c0 = col_start[k]
            A[D * l:D * (l + 1), c0:c0 + S.shape[0]] += C[l, k] * S.T
    comp = COMPONENTS[mechanism.motion]
    names = [f"loop {l + 1} (closed by {pairs[c].key}): {comp[r]}"
             for l, c in enumerate(chords) for r in range(D)]
    return LoopSystem(A=A, row_names=names, columns=columns, incidence=C, scale=scale,
                      tree=tree, chords=chords, parent=parent)


@dataclass
class InstantaneousResult:
    """Result of :func:`instantaneous_mobility`.

    Attributes
    ----------
    mobility
        Instantaneous degree of freedom ``sum_f - rank`` (idle freedoms included).
    defect
        ``d = mobility - grubler``: dependent constraints at this geometry.
    grubler
        Grübler's count (4.1)/(4.2) with ``d = 0``.
    rank, rows, sum_f
        Rank of the loop matrix, its number of rows ``D * loops`` and columns
        (the joint freedoms at this geometry; for ``lines`` joints this may
        exceed the nominal freedom).
    dependent_rows
        Names of ``rows - rank`` loop rows that depend on the others (one valid
        choice, by column-pivoted QR).
    self_stresses
        One entry per independent self-stress: for every joint (by
        :attr:`~mobilitylab.core.model.PairJoint.key`: its label, plus the two
        bodies for a pin shared by more than two) the wrench ``(force, moment
        about the origin)`` it carries (planar: ``(fx, fy, moment)``), scaled so
        the largest component is 1.  Empty when there is none; ``None`` when
        not computed (very large systems).
    idle, idle_bodies
        Freedoms in which one body held by two or more joints, or a chain of
        two-joint bodies, moves as one rigid piece while every other body
        stands still (a rod spinning between two balls); in total, and per
        group of bodies (keys like ``'rod1'`` or ``'cylinder1 + piston1'``).
    rtol
        Tolerance used for the rank decisions.
    method
        ``"dense"`` or ``"sparse"`` (see :func:`instantaneous_mobility`).  The
        sparse path gives the same fields except ``system`` (``None``) and
        ``singular_values`` (empty); its ``self_stresses`` is a
        :class:`SelfStresses` sequence and its ``dependent_rows`` name rows of
        the joint equations (:func:`joint_equations`), such as
        ``'joint #4: wx'``, instead of loop rows.
    """

    mobility: int
    defect: int
    grubler: int
    rank: int
    rows: int
    sum_f: int
    dependent_rows: list[str] | None
    self_stresses: list[dict[str, np.ndarray]] | None
    idle: int
    idle_bodies: dict[str, int]
    rtol: float
    singular_values: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    system: LoopSystem | None = field(repr=False, default=None)
    method: str = "dense"
    _sparse_motions: Any = field(repr=False, default=None)

    @cached_property
    def motions(self) -> np.ndarray:
        """Basis (columns) of the joint rates allowed at first order (computed on first use)."""
        if self.system is None:                      # sparse path: back substitution
            return self._sparse_motions()
        A = self.system.A
        if A.shape[0] == 0:
            return np.eye(A.shape[1])
        _, _, vt = np.linalg.svd(A, full_matrices=True)
        return vt[self.rank:].T.copy()


def _intersection_basis(spans: list[np.ndarray], D: int, rtol: float) -> np.ndarray:
    """Orthonormal basis (rows) of the intersection of the row spaces of ``spans``."""
    blocks = []
    for S in spans:
        Q, _ = np.linalg.qr(S.T)
        blocks.append(np.eye(D) - Q @ Q.T)       # projector onto the complement of the span
    M = np.vstack(blocks)
    _, s, vt = np.linalg.svd(M)
    rank = int(np.sum(s > rtol * max(s[0], 1.0))) if s.size else 0
    return vt[rank:]


def _projectors(spans: list[np.ndarray], D: int) -> np.ndarray:
    """``I - Q Q^T`` for each span (rows), batched over spans of equal size: shape ``(len(spans), D, D)``."""
    out = np.empty((len(spans), D, D))
    by_f: dict[int, list[int]] = {}
    for i, S in enumerate(spans):
        by_f.setdefault(S.shape[0], []).append(i)
    for f, idx in by_f.items():
        if f == 0:
            out[idx] = np.eye(D)
            continue
        Q, _ = np.linalg.qr(np.stack([spans[i].T for i in idx]))      # (g, D, f)
        out[idx] = np.eye(D) - Q @ np.swapaxes(Q, 1, 2)
    return out


_SCREEN = 1e-12
"""A group whose summed projector has its smallest eigenvalue above this (times its number of
end joints ``e``) has no common twist.

The singular values of the stacked projectors ``M`` of ``_intersection_basis`` are the
square roots of the eigenvalues of ``M^T M = sum P_k`` (each ``P_k`` has norm 1, so
``s_max <= sqrt(e)``); an eigenvalue above ``1e-12 e`` means a smallest singular value above
``1e-6``, far above the rank threshold ``rtol * max(s_max, 1) <= 1e-9 sqrt(e)`` and far above
the round-off of ``eigvalsh`` (about ``1e-16 e``).  The groups that pass this cheap screen get
the exact test, batched.  A larger ``rtol`` raises the bound to ``4 rtol^2 e``: the exact test keeps a
group only if its smallest singular value is at most ``rtol sqrt(e)``, an eigenvalue of at most
``rtol^2 e`` (at ``rtol = 1e-3`` two revolutes ``1e-4`` apart share their turn)."""


def _block_rank(rows: np.ndarray, cols: np.ndarray, vals: np.ndarray, shape: tuple[int, int],
                rtol: float) -> int:
    """``numerical_rank`` of the sparse matrix ``(vals, (rows, cols))``, one connected block at a time.

    The singular values of a matrix are those of its connected blocks (rows and
    columns linked by nonzeros) together, so the rank is the number of block
    singular values above ``rtol`` times the largest of them all.
    """
    import scipy.sparse as sps
    from scipy.sparse.csgraph import connected_components

    nr, nc = shape
    if nr == 0:
        return 0
    B = sps.coo_matrix((np.ones(len(rows)), (rows, nr + cols)), shape=(nr + nc, nr + nc)).tocsr()
    _, label = connected_components(B, directed=False)
    row_label = label[:nr]
    svals = []
    M = sps.csr_matrix((vals, (rows, cols)), shape=shape)
    for lab in np.unique(row_label):
        r_idx = np.nonzero(row_label == lab)[0]
        sub = M[r_idx]
        c_idx = np.unique(sub.indices)
        block = sub[:, c_idx].toarray()
        svals.append(np.linalg.svd(block, compute_uv=False))
    s = np.concatenate(svals)
    if s.size == 0 or s.max() == 0.0:
        return 0
    return int(np.sum(s > rtol * s.max()))


def _idle(mechanism: Mechanism, scale: np.ndarray, columns: list[tuple[int, int]],
          rtol: float) -> tuple[int, dict[str, int]]:
    """Idle freedoms: a body, or a chain of two-joint bodies, moving alone as one rigid piece.

    Candidates are every body held by two or more joints and every run of up
    to eight consecutive bodies that have exactly two joints each (the cylinder
    and piston of a telescopic leg).  A candidate group can move on its own,
    rigidly, with everything else standing still, with the twists common to the
    joints that tie it to the rest.  The idle count is the rank of all these
    motions in joint-rate space, so a motion found twice is counted once.

    The work grows linearly with the number of joints: the candidates are
    screened in batches (``_SCREEN``), and the motions, which live on the
    few joints of their group, are ranked one connected block at a time
    (``_block_rank``).
    """
    D = mechanism.D
    pairs = mechanism.pairs
    m = len(pairs)
    if m == 0:
        return 0, {}
    bodies = mechanism.bodies
    bidx = {b: i for i, b in enumerate(bodies)}
    pa = np.fromiter((bidx[p.a] for p in pairs), int, m)
    pb = np.fromiter((bidx[p.b] for p in pairs), int, m)
    incident: list[list[int]] = [[] for _ in bodies]
    for k in range(m):
        incident[pa[k]].append(k)
        incident[pb[k]].append(k)
    g = bidx[mechanism.ground]
    spans = [p.twists * scale for p in pairs]
    screen = _Screen(_projectors(spans, D), D, rtol)
    singles = [i for i in range(len(bodies)) if i != g and len(incident[i]) >= 2]
    by_e: dict[int, list[int]] = {}
    for i in singles:
        by_e.setdefault(len(incident[i]), []).append(i)
    for e, members in sorted(by_e.items()):
        screen(np.array([incident[i] for i in members], int).reshape(len(members), e),
               lambda r, members=members: ((0, members[r]), (members[r],)))
    _screen_runs(screen, incident, pa, pb, g)
    if not screen.candidates:
        return 0, {}
    return _idle_rank(screen.candidates, spans, columns, pb, bodies, D, rtol)


class _Screen:
    """The candidate groups of :func:`_idle` whose end joints share a twist, collected batch by batch."""

    def __init__(self, P: np.ndarray, D: int, rtol: float) -> None:
        self.P, self.D, self.rtol = P, D, rtol
        self.candidates: list[tuple[tuple, tuple[int, ...], list[int]]] = []   # (order key, bodies, ends)

    def __call__(self, ends: np.ndarray, group: Callable[[int], tuple[tuple, tuple[int, ...]]]) -> None:
        """Keep the groups whose end joints (rows of ``ends``) share a twist, as
        ``_intersection_basis`` decides it: a cheap screen, then the exact test, batched."""
        e = ends.shape[1]
        P, D, rtol = self.P, self.D, self.rtol
        for start in range(0, len(ends), 20000):
            chunk = ends[start:start + 20000]
            lam = np.linalg.eigvalsh(P[chunk].sum(axis=1))[:, 0]
            maybe = np.nonzero(lam <= max(_SCREEN, 4.0 * rtol * rtol) * e)[0]
            if not maybe.size:
                continue
            s = np.linalg.svd(P[chunk[maybe]].reshape(len(maybe), e * D, D), compute_uv=False)
            ranks = np.sum(s > rtol * np.maximum(s[:, :1], 1.0), axis=1)
            for i in maybe[ranks < D]:
                self.candidates.append((*group(start + int(i)), ends[start + int(i)].tolist()))


def _screen_runs(screen: _Screen, incident: list[list[int]], pa: np.ndarray, pb: np.ndarray, g: int) -> None:
    """Screen the runs of 2 to 8 consecutive two-joint bodies (paths in the graph restricted to them)."""
    n = len(incident)
    two = [len(ks) == 2 and i != g for i, ks in enumerate(incident)]

    def other(k: int, i: int) -> int:
        return int(pb[k] if pa[k] == i else pa[k])

    nbrs = {i: [other(k, i) for k in incident[i] if two[other(k, i)]] for i in range(n) if two[i]}
    seen = np.zeros(n, bool)
    for start in sorted(nbrs):                                        # bodies are in mechanism.index order
        if seen[start] or len(nbrs[start]) == 2:
            continue
        run, prev, cur = [], None, start
        while cur is not None and not seen[cur]:
            seen[cur] = True
            run.append(cur)
            nxt = [c for c in nbrs[cur] if c != prev and not seen[c]]
            prev, cur = cur, (nxt[0] if nxt else None)
        if len(run) < 2:
            continue
        # the joint of run[i] towards run[i + 1]; the groups run[i:j] (2 <= j - i <= 8) leave
        # through the other joint of run[i] and the other joint of run[j - 1]
        link = [next(k for k in incident[run[i]] if other(k, run[i]) == run[i + 1]) for i in range(len(run) - 1)]
        first = np.array([next(k for k in incident[run[i]] if k != link[i]) for i in range(len(run) - 1)])
        last = np.array([next(k for k in incident[run[j]] if k != link[j - 1]) for j in range(1, len(run))])
        for span in range(2, min(len(run), 8) + 1):
            i = np.arange(len(run) - span + 1)
            screen(np.column_stack([first[i], last[i + span - 2]]),
                   lambda r, span=span, run=run: ((1, run[0], r, span), tuple(run[r:r + span])))


def _idle_rank(candidates: list[tuple[tuple, tuple[int, ...], list[int]]], spans: list[np.ndarray],
               columns: list[tuple[int, int]], pb: np.ndarray, bodies: list[str], D: int,
               rtol: float) -> tuple[int, dict[str, int]]:
    """The rank of the candidates' idle motions in joint-rate space, and the idle freedoms per group."""
    col_of: list[list[int]] = [[] for _ in spans]
    for c, (k, _) in enumerate(columns):
        col_of[k].append(c)
    rows, cols, vals = [], [], []
    nvec = 0
    per_group: dict[str, int] = {}
    candidates.sort(key=lambda c: c[0])                 # singles by body, then runs in order
    for _, group, ends in candidates:
        basis = _intersection_basis([spans[k] for k in ends], D, rtol)
        if basis.shape[0] == 0:
            continue
        members = set(group)
        for t in basis:
            for k in ends:
                rel = t if pb[k] in members else -t                   # twist of b relative to a
                q = np.linalg.lstsq(spans[k].T, rel, rcond=None)[0]
                rows.extend([nvec] * len(q))
                cols.extend(col_of[k])
                vals.extend(q)
            nvec += 1
        per_group[" + ".join(bodies[i] for i in group)] = basis.shape[0]
    if not nvec:
        return 0, {}
    total = _block_rank(np.asarray(rows), np.asarray(cols), np.asarray(vals, float),
                        (nvec, len(columns)), rtol)
    return total, per_group


def instantaneous_mobility(mechanism: Mechanism, rtol: float = DEFAULT_RTOL,
                           self_stress: bool | None = None, method: str = "auto") -> InstantaneousResult:
    """Rank-based mobility at the given geometry.

    Parameters
    ----------
    mechanism
        A mechanism with the geometry of every joint.
    rtol
        Relative singular-value tolerance (see the module notes).
    self_stress
        Compute the self-stresses (left null space).  Default: on the sparse
        path always, on the dense path when the loop matrix has at most
        :data:`SELF_STRESS_MAX_ROWS` rows.
    method
        ``"dense"``: SVD of the whole loop matrix (gives singular values,
        dependent loop rows and self-stresses).  ``"sparse"``: rank-revealing
        supernodal sparse elimination (:func:`mobilitylab.core.linalg.sparse_factor`)
        of the transposed joint equations with the reciprocity rows solved for
        (:func:`reduced_equations`) for ``rank``, ``mobility``, ``defect``, the
        self-stresses and the dependent rows, and (on first use) of the
        body-twist constraints (:func:`constraint_system`) for ``motions``; the
        same report fields, with dependent rows named by joint.  ``"auto"``
        (default): dense unless the loop matrix would exceed
        :data:`DENSE_MAX_ENTRIES` entries.

    Returns
    -------
    InstantaneousResult
    """
    if method not in ("auto", "dense", "sparse"):
        raise MechanismError(f"method must be 'auto', 'dense' or 'sparse', got {method!r}")
    if method == "auto":
        size = mechanism.D * mechanism.loops * mechanism.sum_f
        method = "sparse" if size > DENSE_MAX_ENTRIES else "dense"
    if method == "sparse":
        return _instantaneous_sparse(mechanism, rtol, self_stress)
    system = loop_system(mechanism)
    A = system.A
    rows, cols = A.shape
    grub = grubler_of(mechanism)
    if self_stress is None:
        self_stress = rows <= SELF_STRESS_MAX_ROWS
    U = np.zeros((rows, rows)) if self_stress else None
    if rows == 0:
        s = np.zeros(0)
    elif self_stress:
        # only U is used: the full V (cols x cols) is never formed
        U, s, _ = np.linalg.svd(A, full_matrices=rows > cols)
    else:
        s = np.linalg.svd(A, compute_uv=False)
    rank = int(np.sum(s > rtol * s[0])) if s.size and s[0] > 0 else 0
    mobility = cols - rank
    dependent: list[str] = []
    if rows > rank:
        import scipy.linalg

        _, piv = scipy.linalg.qr(A.T, mode="r", pivoting=True)
        dependent = [system.row_names[i] for i in sorted(piv[rank:])]
    stresses: list[dict[str, np.ndarray]] | None = None
    if self_stress:
        stresses = _dense_self_stresses(mechanism, system, U[:, rank:].T if rows else np.zeros((0, 0)))
    idle, idle_bodies = _idle(mechanism, system.scale, system.columns, rtol)
    return InstantaneousResult(mobility=mobility, defect=mobility - grub, grubler=grub, rank=rank,
                               rows=rows, sum_f=cols, dependent_rows=dependent,
                               self_stresses=stresses, idle=idle,
                               idle_bodies=idle_bodies, rtol=rtol,
                               singular_values=s, system=system)


def _dense_self_stresses(mechanism: Mechanism, system: LoopSystem, Y: np.ndarray) -> list[dict[str, np.ndarray]]:
    """The self-stresses from the left null vectors ``Y`` (one per row) of the loop matrix.

    The joint wrenches of all of them in one product (a folded patch has hundreds of stresses and of
    pairs), then each one as ``_wrench_dict`` makes it for the sparse path: keyed by
    ``PairJoint.key``, ordered (force, moment), largest entry 1.
    """
    if len(Y) == 0:
        return []
    yl = Y.reshape(len(Y), len(system.chords), mechanism.D) * system.scale      # physical pairing with twists
    keys = [p.key for p in mechanism.pairs]
    return [_wrench_dict(w, keys, mechanism.motion) for w in system.incidence.T @ yl]   # (pairs, D) each


# --------------------------------------------------------------------------- sparse path
def _complements(spans: list[np.ndarray], D: int) -> list[np.ndarray]:
    """Orthonormal rows spanning the complement of each span's row space (the joint's constraints).

    Batched over spans of equal size; the rank cut is ``1e-12 * max(s_max, 1)`` (the
    twists of a joint are a basis, so this only removes round-off).
    """
    out: list[np.ndarray] = [np.eye(D)] * len(spans)
    by_f: dict[int, list[int]] = {}
    for i, S in enumerate(spans):
        if S.shape[0]:
            by_f.setdefault(S.shape[0], []).append(i)
    for f, idx in by_f.items():
        _, sv, vt = np.linalg.svd(np.stack([spans[i] for i in idx]), full_matrices=True)
        r = np.sum(sv > 1e-12 * np.maximum(sv[:, :1], 1.0), axis=1)
        for i, ri, v in zip(idx, r, vt):
            out[i] = v[ri:]
    return out


@dataclass
class ConstraintSystem:
    """The body-twist constraints ``W_j (t_b - t_a) = 0`` as a sparse matrix.

    Attributes
    ----------
    K
        ``(sum_j c_j, D * (n - 1))`` sparse matrix: joint ``j`` gives ``c_j = D - f_j``
        rows (``W_j``, orthonormal, the complement of its scaled twist span), body ``i``
        (in ``order``) the columns ``D i, ..., D i + D - 1``.
    order
        The non-fixed bodies.
    W
        ``W_j`` for every joint (rows).
    row_joint
        The joint of every row of ``K``.
    scale
        The twist scaling (:func:`scale_vector`).
    """

    K: Any
    order: list[str]
    W: list[np.ndarray]
    row_joint: np.ndarray
    scale: np.ndarray


def constraint_system(mechanism: Mechanism) -> ConstraintSystem:
    """Build :class:`ConstraintSystem` (vectorised: a few array operations per joint type).

    >>> from mobilitylab.mechanisms.catalogue import build
    >>> cs = constraint_system(build("planar four-bar"))
    >>> cs.K.shape
    (8, 9)
    """
    import scipy.sparse as sps

    D = mechanism.D
    scale = scale_vector(mechanism)
    order = [b for b in mechanism.bodies if b != mechanism.ground]
    pos = {b: k for k, b in enumerate(order)}
    pairs = mechanism.pairs
    W = _complements([p.twists * scale for p in pairs], D)
    ri, ci, vals, row_joint = [], [], [], []
    r0 = 0
    for k, (p, Wk) in enumerate(zip(pairs, W)):
        c = Wk.shape[0]
        if not c:
            continue
        rr = np.repeat(np.arange(r0, r0 + c), D)
        for sign, body in ((-1.0, p.a), (1.0, p.b)):
            q = pos.get(body)
            if q is None:
                continue
            ri.append(rr)
            ci.append(np.tile(np.arange(D * q, D * q + D), c))
            vals.append(sign * Wk.ravel())
        row_joint.append(np.full(c, k))
        r0 += c
    cat = (lambda xs, dt=float: np.concatenate(xs) if xs else np.zeros(0, dt))   # noqa: E731
    K = sps.csr_matrix((cat(vals), (cat(ri, int), cat(ci, int))), shape=(r0, D * len(order)))
    return ConstraintSystem(K=K, order=order, W=W, row_joint=cat(row_joint, int), scale=scale)


class SelfStresses(Sequence):
    """The self-stresses of the sparse path: the factorisation that found them, one stress at a time.

    ``len(stresses)`` is the number of independent self-stresses (the nullity of
    the transposed joint equations, known once they are factorised).
    ``stresses[i]`` is the dict of ``InstantaneousResult.self_stresses`` (for every
    joint by its key, the wrench it carries, scaled so that the largest component
    is 1), back-substituted from the factorisation when asked for (one pass over
    its steps); iterating, or :attr:`basis`, computes the whole sparse basis once.
    """

    def __init__(self, factor: Any, mechanism: Mechanism, scale: np.ndarray, lift: Any = None) -> None:
        self.factor = factor
        self._lift = lift             # factor coordinates -> D wrench components per joint (None: the same)
        self._keys = [p.key for p in mechanism.pairs]
        self._motion = mechanism.motion
        self._scale = scale
        self._D = mechanism.D
        self._basis: Any = None

    @property
    def basis(self) -> Any:
        """``scipy.sparse`` CSC matrix ``(D * m, count)``: for joint ``k`` the rows ``D k .. D k + D - 1``
        hold its wrench in scaled twist coordinates (left null space of :func:`joint_equations`)."""
        if self._basis is None:
            N = self.factor.null_space(sparse=True)
            self._basis = N if self._lift is None else (self._lift @ N).tocsc()
        return self._basis

    def __len__(self) -> int:
        return self.factor.nullity

    def __getitem__(self, i):  # type: ignore[override]
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        if not -len(self) <= i < len(self):
            raise IndexError("self-stress index out of range")
        i %= len(self)
        if self._basis is not None:
            col = self._basis[:, i].toarray()
        else:
            col = self.factor.null_vectors([i])
            col = col if self._lift is None else self._lift @ col
        return _wrench_dict(col.reshape(-1, self._D) * self._scale, self._keys, self._motion)

    def __iter__(self):
        B = self.basis
        for i in range(len(self)):
            yield _wrench_dict(B[:, i].toarray().reshape(-1, self._D) * self._scale, self._keys, self._motion)

    def __repr__(self) -> str:
        return f"SelfStresses({len(self)} independent)"


def _wrench_dict(wrench_rows: np.ndarray, keys: list[str], motion: str) -> dict[str, np.ndarray]:
    """Per joint ``(force, moment)`` (planar ``(fx, fy, moment)``) from twist-ordered rows, largest entry 1."""
    if motion == "spatial":
        W = np.concatenate([wrench_rows[:, 3:], wrench_rows[:, :3]], axis=1)
    elif motion == "planar":
        W = wrench_rows[:, [1, 2, 0]]
    else:
        W = wrench_rows.copy()
    big = float(np.max(np.abs(W))) if W.size else 0.0
    if big > 0:
        W = W / big
    return {k: W[i] for i, k in enumerate(keys)}


def joint_equations(mechanism: Mechanism, scale: np.ndarray) -> Any:
    """The transposed joint equations ``E^T``: ``E`` has ``D`` rows per joint, ``t_b - t_a - S_j^T q_j = 0``.

    Columns of ``E``: the twist ``t`` of every non-fixed body (``D`` each, in the
    order of ``ConstraintSystem.order``) and the rates ``q_j`` of every joint
    (scaled twists ``S_j`` as in :func:`scale_vector`).  ``rank E = D (n - 1) +
    rank A`` for the loop matrix ``A``, and the left null space of ``E`` is the
    space of self-stresses: one wrench ``y_j`` per joint, reciprocal to the joint's
    twists (``S_j y_j = 0``) and in equilibrium at every moving body.

    >>> from mobilitylab.mechanisms.catalogue import build
    >>> m = build("planar four-bar")
    >>> joint_equations(m, scale_vector(m)).shape      # 3 bodies x 3 + 4 rates, 4 joints x 3
    (13, 12)
    """
    import scipy.sparse as sps

    D = mechanism.D
    order = [b for b in mechanism.bodies if b != mechanism.ground]
    pos = {b: k for k, b in enumerate(order)}
    pairs = mechanism.pairs
    m, nb = len(pairs), len(order)
    eye = np.arange(D)
    ri, ci, vals = [], [], []
    for sign, side in ((-1.0, [pos.get(p.a, -1) for p in pairs]), (1.0, [pos.get(p.b, -1) for p in pairs])):
        q = np.asarray(side, int).reshape(m)
        k = np.nonzero(q >= 0)[0]                                     # the joints on a moving body
        ri.append((D * q[k, None] + eye).ravel())
        ci.append((D * k[:, None] + eye).ravel())
        vals.append(np.full(D * len(k), sign))
    f = np.fromiter((p.twists.shape[0] for p in pairs), int, m)
    if f.sum():
        S = np.concatenate([p.twists for p in pairs if p.twists.shape[0]]) * scale   # (sum f, D)
        joint_of_rate = np.repeat(np.arange(m), f)
        ri.append(np.repeat(D * nb + np.arange(int(f.sum())), D))
        ci.append((D * joint_of_rate[:, None] + eye).ravel())
        vals.append(-S.ravel())
    return sps.csr_matrix((np.concatenate(vals), (np.concatenate(ri), np.concatenate(ci))),
                          shape=(D * nb + int(f.sum()), D * m))


@dataclass
class ReducedEquations:
    """The transposed joint equations with each joint's reciprocity rows solved for (see :func:`reduced_equations`).

    Attributes
    ----------
    ET
        ``(D (n - 1), sum_j c_j)`` sparse matrix: one row per body twist component,
        one column per *free* wrench component of a joint (``c_j = D - f_j`` of them).
    component
        For every column, ``(joint, component)``: the wrench component it stands for.
    lift
        ``(D m, sum_j c_j)`` sparse matrix taking the free components to the joint's
        whole wrench (the others follow from reciprocity, ``S_j y_j = 0``).
    """

    ET: Any
    component: np.ndarray
    lift: Any


def reduced_equations(mechanism: Mechanism, scale: np.ndarray) -> ReducedEquations:
    """:func:`joint_equations` with the reciprocity rows ``S_j y_j = 0`` eliminated joint by joint.

    Joint ``j``'s wrench (scaled twist coordinates) is ``y_j = T_j z_j``: ``f_j``
    *basic* components, chosen by a column-pivoted QR of ``S_j`` (for one twist:
    its largest component), follow from the ``c_j = D - f_j`` others, so
    ``T_j`` holds the identity on the free components and ``-S_B^{-1} S_N`` on the
    basic ones (entries at most 1 in size for one twist).  The columns of the
    result are the free components: a column left out of the pivots names the
    joint-equation row ``(joint, component)`` that depends on the others, and the
    left null space is the space of self-stresses, in ``z`` (``lift`` maps it to
    ``y``).  It has ``f_j`` fewer columns per joint and ``sum f`` fewer rows than
    :func:`joint_equations`.

    >>> from mobilitylab.mechanisms.catalogue import build
    >>> m = build("planar four-bar")
    >>> reduced_equations(m, scale_vector(m)).ET.shape      # 3 bodies x 3, 4 joints x (3 - 1)
    (9, 8)
    """
    import scipy.sparse as sps

    D = mechanism.D
    order = [b for b in mechanism.bodies if b != mechanism.ground]
    pos = {b: k for k, b in enumerate(order)}
    pairs = mechanism.pairs
    m = len(pairs)
    batches = _free_components([p.twists * scale for p in pairs], D)
    c = np.zeros(m, int)
    for ks, _, N in batches:
        c[ks] = N.shape[1]
    c0 = np.concatenate([[0], np.cumsum(c)])
    qa = np.array([pos.get(p.a, -1) for p in pairs], int).reshape(m)
    qb = np.array([pos.get(p.b, -1) for p in pairs], int).reshape(m)
    eye = np.arange(D)[None, :, None]
    component = np.zeros((int(c0[-1]), 2), int)
    ri, ci, vals, li, lj, lv = [], [], [], [], [], []
    for ks, T, N in batches:                                          # T: (g, D, c), N: (g, c)
        cols = c0[ks][:, None] + np.arange(N.shape[1])                # (g, c)
        component[cols.ravel(), 0] = np.repeat(ks, N.shape[1])
        component[cols.ravel(), 1] = N.ravel()
        for sign, q in ((-1.0, qa[ks]), (1.0, qb[ks])):
            ok = q >= 0
            ri.append(np.broadcast_to(D * q[ok][:, None, None] + eye, T[ok].shape).ravel())
            ci.append(np.broadcast_to(cols[ok][:, None, :], T[ok].shape).ravel())
            vals.append(sign * T[ok].ravel())
        li.append(np.broadcast_to(D * ks[:, None, None] + eye, T.shape).ravel())
        lj.append(np.broadcast_to(cols[:, None, :], T.shape).ravel())
        lv.append(T.ravel())
    cat = (lambda xs, dt=float: np.concatenate(xs) if xs else np.zeros(0, dt))   # noqa: E731
    ET = sps.csr_matrix((cat(vals), (cat(ri, int), cat(ci, int))), shape=(D * len(order), int(c0[-1])))
    lift = sps.csr_matrix((cat(lv), (cat(li, int), cat(lj, int))), shape=(D * m, int(c0[-1])))
    return ReducedEquations(ET=ET, component=component, lift=lift)


def _free_components(spans: list[np.ndarray], D: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """For :func:`reduced_equations`: batches ``(joints, T, free components)`` of joints with equal freedom.

    ``T[i]`` is ``D x c`` (``y = T z``); joints with one twist are done in one
    vectorised pass (the basic component is the twist's largest), the others one
    by one (a batch each) with a column-pivoted QR of their twists' span.
    """
    import scipy.linalg

    by_f: dict[int, list[int]] = {}
    for k, S in enumerate(spans):
        by_f.setdefault(S.shape[0], []).append(k)
    out = []
    for f, idx in sorted(by_f.items()):
        ks = np.asarray(idx, int)
        if f == 0:
            out.append((ks, np.broadcast_to(np.eye(D), (len(ks), D, D)).copy(), np.tile(np.arange(D), (len(ks), 1))))
            continue
        S1 = np.concatenate([spans[k] for k in idx]) if f == 1 else None      # (g, D)
        if S1 is not None and np.all(np.abs(S1).max(axis=1) > 0.0):
            b = np.argmax(np.abs(S1), axis=1)
            mask = np.ones(S1.shape, bool)
            mask[np.arange(len(ks)), b] = False
            N = np.nonzero(mask)[1].reshape(len(ks), D - 1)
            g = np.arange(len(ks))[:, None]
            T = np.zeros((len(ks), D, D - 1))
            T[g, N, np.arange(D - 1)] = 1.0
            T[g, b[:, None], np.arange(D - 1)] = -S1[g, N] / S1[g, b[:, None]]
            out.append((ks, T, N))
            continue
        for k in idx:                                                  # one batch per joint
            S = spans[k]
            _, sv, vt = np.linalg.svd(S)
            r = int(np.sum(sv > 1e-12 * max(sv[0], 1.0)))             # as _complements: only round-off
            if r < f:
                S = vt[:r]                                             # dependent twists: their span
            B = scipy.linalg.qr(S, pivoting=True, mode="r", check_finite=False)[1][:r] if r else np.zeros(0, int)
            N = np.setdiff1d(np.arange(D), B)
            T = np.zeros((D, D - r))
            T[N, np.arange(D - r)] = 1.0
            T[B] = -np.linalg.solve(S[:, B], S[:, N])
            out.append((np.array([k]), T[None], N[None]))
    return out


def _instantaneous_sparse(mechanism: Mechanism, rtol: float, self_stress: bool | None) -> InstantaneousResult:
    """The sparse path: one factorisation of the reduced transposed joint equations decides everything.

    Its nullity is the number of self-stresses ``s`` (:func:`reduced_equations` has
    the left null space of :func:`joint_equations`), and since ``rank E = D (n - 1) +
    rank A`` the loop matrix has rank ``rows - s`` (so the two always agree).
    The motions (on first use) come from the body-twist constraints.
    """
    from mobilitylab.core.linalg import sparse_factor

    if not mechanism.has_geometry:
        missing = [p.label for p in mechanism.pairs if p.twists is None]
        raise MechanismError(f"the rank analysis needs the geometry of every joint; "
                             f"{missing[0]} has none")
    D = mechanism.D
    pairs = mechanism.pairs
    scale = scale_vector(mechanism)
    columns: list[tuple[int, int]] = [(k, t) for k, p in enumerate(pairs) for t in range(p.twists.shape[0])]
    cols = len(columns)
    rows = D * mechanism.loops
    grub = grubler_of(mechanism)
    red = reduced_equations(mechanism, scale)
    # one group per joint as given (a pin shared by p bodies is p - 1 pairs, eliminated together)
    joint_index = np.array([p.index for p in pairs], int)
    efac = sparse_factor(red.ET, joint_index[red.component[:, 0]] if len(pairs) else np.zeros(0, int), rtol,
                         pivot_columns=True, supernodal=True)
    rank = rows - efac.nullity                 # rank A = rank E - D (n - 1), rank E = D m - nullity
    mobility = cols - rank
    defect = mobility - grub
    comp = COMPONENTS[mechanism.motion]
    free = np.setdiff1d(np.arange(red.ET.shape[1]), efac.pivots)
    dependent = [f"{pairs[k].key}: {comp[i]}" for k, i in red.component[free]]
    stresses = SelfStresses(efac, mechanism, scale, red.lift) if self_stress is not False else None
    idle, idle_bodies = _idle(mechanism, scale, columns, rtol)

    def motions() -> np.ndarray:
        cs = constraint_system(mechanism)
        if not cs.K.shape[1]:
            return np.eye(cols)[:, :0] if mobility == 0 else np.eye(cols)
        Tb = sparse_factor(cs.K, np.repeat(np.arange(len(cs.order)), D), rtol, supernodal=True).null_space()
        pos = {b: k for k, b in enumerate(cs.order)}
        Q = np.zeros((cols, Tb.shape[1]))
        c = 0
        for p in pairs:
            S = (p.twists * scale).T                              # (D, f)
            tb = Tb[D * pos[p.b]:D * (pos[p.b] + 1)] if p.b in pos else 0.0
            ta = Tb[D * pos[p.a]:D * (pos[p.a] + 1)] if p.a in pos else 0.0
            Q[c:c + S.shape[1]] = np.linalg.lstsq(S, tb - ta, rcond=None)[0]
            c += S.shape[1]
        basis = np.linalg.qr(Q)[0] if Q.shape[1] else Q
        if basis.shape[1] != mobility:
            # the body-twist elimination fixes one group at a time and can miss a near-zero
            # direction spread over many groups: never return a basis that contradicts the rank
            raise MechanismError(f"the sparse elimination found {basis.shape[1]} first-order motions "
                                 f"where the rank gives {mobility}; compute the motions with "
                                 f"method='dense'")
        return basis

    return InstantaneousResult(mobility=mobility, defect=defect, grubler=grub, rank=rank,
                               rows=rows, sum_f=cols, dependent_rows=dependent, self_stresses=stresses,
                               idle=idle, idle_bodies=idle_bodies, rtol=rtol, system=None,
                               method="sparse", _sparse_motions=motions)
