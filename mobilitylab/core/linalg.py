"""The one numerical rank of the package, and its tolerance.

Every rank decision of :mod:`mobilitylab` (loop matrices, linear complexes,
bar frameworks, finite-mobility Jacobians) counts the singular values above
``DEFAULT_RTOL`` times the largest one, after the caller has scaled its matrix
so that the columns are comparable (lengths divided by a length scale).  A
relative tolerance keeps the decision independent of units; ``1e-9`` sits far
above the round-off of double precision (about ``1e-16`` times the condition of
the small matrices used here) and far below any geometric defect that a
mechanism designer would call real.

>>> import numpy as np
>>> numerical_rank(np.diag([1.0, 1e-3, 1e-12]))
2
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

DEFAULT_RTOL = 1e-9
"""Relative tolerance on singular values for every rank decision."""


def numerical_rank(M: np.ndarray, rtol: float = DEFAULT_RTOL) -> int:
    """Rank of ``M``: singular values above ``rtol * s_max`` count.

    >>> numerical_rank(np.array([[1.0, 2.0], [2.0, 4.0 + 1e-13]]))
    1
    >>> numerical_rank(np.zeros((3, 2)))
    0
    """
    M = np.asarray(M, float)
    if M.size == 0:
        return 0
    s = np.linalg.svd(M, compute_uv=False)
    if s[0] == 0.0:
        return 0
    return int(np.sum(s > rtol * s[0]))


def rank_and_null_space(M: np.ndarray, rtol: float = DEFAULT_RTOL) -> tuple[int, np.ndarray, np.ndarray]:
    """Rank (as :func:`numerical_rank`), an orthonormal basis (rows) of the null space, and the singular values.

    >>> rank, null, s = rank_and_null_space(np.array([[1.0, 0.0, 0.0], [2.0, 0.0, 1e-13]]))
    >>> rank, null.shape, bool(np.allclose(null @ [1.0, 0.0, 0.0], 0))
    (1, (2, 3), True)
    """
    M = np.atleast_2d(np.asarray(M, float))
    _, s, vt = np.linalg.svd(M)
    rank = int(np.sum(s > rtol * s[0])) if s.size and s[0] > 0 else 0
    return rank, vt[rank:].copy(), s


def null_space(M: np.ndarray, rtol: float = DEFAULT_RTOL) -> np.ndarray:
    """Orthonormal basis (rows) of the null space of ``M`` (the rank decided as by :func:`numerical_rank`).

    >>> null_space(np.array([[1.0, 1.0]])).round(6).tolist() in ([[-0.707107, 0.707107]], [[0.707107, -0.707107]])
    True
    """
    return rank_and_null_space(M, rtol)[1]


def unit(v: Any) -> np.ndarray:
    """The vector ``v`` (any array-like) divided by its Euclidean norm (``v`` must not be zero).

    >>> unit(np.array([3.0, 4.0]))
    array([0.6, 0.8])
    """
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


# --------------------------------------------------------------------------- sparse rank
_SPARSE_POWER_STEPS = 40


def sparse_norm_estimate(M: Any) -> float:
    """An estimate of the largest singular value of the sparse matrix ``M`` (from below).

    The larger of the largest column norm and a power iteration on ``M^T M``
    (seeded, so the same matrix always gets the same estimate).  Both are lower
    bounds of ``s_max``, and the power iteration is within a few per cent of it
    for the matrices of this package.

    >>> import scipy.sparse as sps
    >>> round(sparse_norm_estimate(sps.diags([3.0, 1.0, 2.0])), 6)
    3.0
    >>> float(f"{sparse_norm_estimate(sps.diags([3e200, 1e200])):.3g}")   # no overflow
    3e+200
    """
    import scipy.sparse as sps

    M = sps.csr_matrix(M, dtype=float)
    big = float(abs(M).max()) if M.nnz else 0.0
    if big == 0.0:
        return 0.0
    M = M / big                          # squares of entries near 1e200 would overflow
    col = float(np.sqrt(np.max(np.asarray(M.multiply(M).sum(axis=0)))))
    est, _ = power_iteration(M, np.random.default_rng(0).standard_normal(M.shape[1]), _SPARSE_POWER_STEPS)
    return big * max(est, col)


def power_iteration(M: Any, x: np.ndarray, steps: int) -> tuple[float, np.ndarray]:
    """``steps`` power steps on ``M^T M`` from ``x``: the estimate of ``s_max(M)`` (from below) and the last vector.

    The estimate is ``sqrt(|M^T M x| / |x|)`` at the last step (0 if no step was taken, or when the
    product vanishes, which ends the iteration); the vector, of norm 1 after a step, can warm-start a
    later call.

    >>> import scipy.sparse as sps
    >>> est, x = power_iteration(sps.diags([3.0, 1.0]), np.array([1.0, 1.0]), 30)
    >>> round(est, 6), bool(abs(abs(x[0]) - 1.0) < 1e-9)
    (3.0, True)
    """
    est = 0.0
    for _ in range(steps):
        y = M.T @ (M @ x)
        nrm = float(np.linalg.norm(y))
        if nrm == 0.0:
            break
        est = float(np.sqrt(nrm / np.linalg.norm(x)))
        x = y / nrm
    return est, x


def elimination_order(M: Any, groups: np.ndarray) -> np.ndarray:
    """A fill-reducing order of the column groups of ``M`` (multiple minimum degree).

    The groups are the vertices of a graph in which two groups are adjacent when a
    row of ``M`` touches both; SuperLU's multiple-minimum-degree ordering of that
    graph (``scipy.sparse.linalg.splu`` with ``permc_spec="MMD_AT_PLUS_A"`` on the
    diagonally dominant matrix ``I * degree + adjacency``) is returned as the list
    of groups in elimination order.

    >>> import scipy.sparse as sps
    >>> sorted(elimination_order(sps.eye(3, format="csr"), np.arange(3)).tolist())
    [0, 1, 2]
    """
    import scipy.sparse as sps
    import scipy.sparse.linalg as spla

    M = sps.csr_matrix(M)
    G = int(groups.max()) + 1 if len(groups) else 0
    if G <= 2:
        return np.arange(G)
    rows, cols = M.nonzero()
    B = sps.csr_matrix((np.ones(len(rows)), (rows, groups[cols])), shape=(M.shape[0], G))
    B.data[:] = 1.0
    A = (B.T @ B).tocsc()
    A.data[:] = 1.0
    A = A + sps.diags(np.asarray(A.sum(axis=1)).ravel() + 1.0)
    lu = spla.splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A",
                   options=dict(SymmetricMode=True), diag_pivot_thresh=0.0)
    return np.asarray(lu.perm_c).argsort()


@dataclass
class SparseFactor:
    """A rank-revealing sparse orthogonal elimination of a matrix (see :func:`sparse_factor`).

    Attributes
    ----------
    rank
        The numerical rank.
    shape
        The shape of the matrix.
    tol
        The absolute tolerance used: ``rtol`` times the estimate of ``s_max``.
    steps
        For each step (one group; with ``supernodal=True`` one merged chain of
        groups), in order: its columns, ``solve`` (the inverse of its pivots, so
        that ``x_step = solve @ (-X @ x_later) + free @ z``), the pivot rows'
        entries ``X`` in the later columns, those later columns, and ``free``, the
        free directions of the step.
    pivots
        With ``pivot_columns=True``: the columns chosen as pivots (a set of
        ``rank`` linearly independent columns); otherwise empty.
    """

    rank: int
    shape: tuple[int, int]
    tol: float
    steps: list
    pivots: list[int]

    @property
    def nullity(self) -> int:
        """Dimension of the null space, ``columns - rank``."""
        return self.shape[1] - self.rank

    def null_vectors(self, ids: Any) -> np.ndarray:
        """Only the basis vectors ``ids`` of :meth:`null_space` (dense columns), one pass over the steps.

        >>> import scipy.sparse as sps
        >>> f = sparse_factor(sps.csr_matrix(np.array([[1.0, 1.0, 0.0, 0.0]])))
        >>> bool(np.allclose(f.null_vectors([1]), f.null_space()[:, [1]]))
        True
        """
        ids = np.atleast_1d(np.asarray(ids, int))
        n = self.shape[1]
        F = sum(st[4].shape[1] for st in self.steps)
        T = np.zeros((n, len(ids)))
        want = {int(i): j for j, i in enumerate(ids)}
        col = F
        for cols_g, solve, X, later, free in reversed(self.steps):
            f = free.shape[1]
            col -= f
            for i in range(col, col + f):
                if i in want:
                    T[cols_g, want[i]] = free[:, i - col]
            if later.size and solve.shape[1]:
                Tl = T[later]
                if Tl.any():
                    T[cols_g] += solve @ (-(X @ Tl))
        return T

    def null_space(self, sparse: bool = False) -> Any:
        """A basis (columns) of the null space, by back substitution through the steps.

        Each free direction of a step starts one basis vector on its group's
        columns; the groups eliminated before it follow from their pivot rows.  A
        vector therefore lives only on the groups below its step in the
        elimination tree, and ``sparse=True`` returns the basis as a
        ``scipy.sparse`` CSC matrix built that way (never a dense ``columns x
        nullity`` array).  The basis is not orthonormal.
        """
        import scipy.sparse as sps

        n = self.shape[1]
        F = sum(st[4].shape[1] for st in self.steps)
        # each step's solution: (vector ids, values over the step's columns)
        sol_ids: dict[int, np.ndarray] = {}
        sol_val: dict[int, np.ndarray] = {}
        step_of_col = np.empty(n, int)
        slot_of_col = np.empty(n, int)
        for p, st in enumerate(self.steps):
            step_of_col[st[0]] = p
            slot_of_col[st[0]] = np.arange(len(st[0]))
        col = F
        for p in range(len(self.steps) - 1, -1, -1):
            cols_g, solve, X, later, free = self.steps[p]
            f = free.shape[1]
            col -= f
            ids_parts, val_parts = [], []
            if later.size and solve.shape[1]:
                qs = step_of_col[later]
                uq = np.unique(qs)
                ids = np.unique(np.concatenate([sol_ids[q] for q in uq])) if uq.size else np.zeros(0, int)
                if ids.size:
                    Tl = np.zeros((len(later), len(ids)))
                    for q in uq:
                        sel = np.nonzero(qs == q)[0]
                        Tl[np.ix_(sel, np.searchsorted(ids, sol_ids[q]))] = sol_val[q][slot_of_col[later[sel]]]
                    ids_parts.append(ids)
                    val_parts.append(solve @ (-(X @ Tl)))
            if f:
                ids_parts.append(np.arange(col, col + f))
                val_parts.append(free)
            if not ids_parts:
                sol_ids[p], sol_val[p] = np.zeros(0, int), np.zeros((len(cols_g), 0))
                continue
            if len(ids_parts) == 1:
                sol_ids[p], sol_val[p] = ids_parts[0], val_parts[0]
            else:              # own vectors are new ids, larger than all inherited ones only by accident
                ids = np.concatenate(ids_parts)
                vals = np.hstack(val_parts)
                o = np.argsort(ids, kind="stable")
                sol_ids[p], sol_val[p] = ids[o], vals[:, o]
        ri, ci, vv = [], [], []
        for p, st in enumerate(self.steps):
            ids, vals = sol_ids[p], sol_val[p]
            if ids.size:
                ri.append(np.repeat(st[0], len(ids)))
                ci.append(np.tile(ids, len(st[0])))
                vv.append(vals.ravel())
        cat = (lambda xs, dt=float: np.concatenate(xs) if xs else np.zeros(0, dt))   # noqa: E731
        T = sps.csc_matrix((cat(vv), (cat(ri, int), cat(ci, int))), shape=(n, F))
        T.eliminate_zeros()
        return T if sparse else T.toarray()


_RELAX = 0.5
"""Relaxed amalgamation: a child joins its parent's step when the zeros this adds to its rows are at most
this fraction of the merged front's columns (or at most ``_RELAX_COLUMNS`` columns)."""
_RELAX_COLUMNS = 24
_MAX_WIDTH = 100
"""No merged step eliminates more columns than this (its pivot block gets a dense SVD or pivoted QR)."""


def supernodes(M: Any, groups: np.ndarray, order: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Amalgamated column groups: chains of the elimination tree eliminated in one step.

    A symbolic pass of :func:`sparse_factor`'s elimination (in ``order``, default
    :func:`elimination_order`) gives every group's front: the later groups that
    its rows reach.  The parent of a group, in the elimination tree, is the first
    of them.  A group joins its parent's step when its front is the parent's
    front with the parent added (a fundamental supernode: no new zeros), or when
    the zeros this adds are few (``_RELAX``, ``_RELAX_COLUMNS``), as long as the
    step stays under ``_MAX_WIDTH`` columns.  Returns the new group of every
    column and the new groups' elimination order (a step after all the steps
    below it in the tree), ready for :func:`sparse_factor`.

    >>> import scipy.sparse as sps
    >>> path = sps.csr_matrix(np.eye(6) + np.eye(6, k=1))          # a chain: one step
    >>> g, o = supernodes(path, np.arange(6))
    >>> g.tolist(), o.tolist()
    ([0, 0, 0, 0, 0, 0], [0])
    """
    import scipy.sparse as sps

    M = sps.csr_matrix(M)
    groups = np.asarray(groups, int)
    G = int(groups.max()) + 1 if len(groups) else 0
    if order is None:
        order = elimination_order(M, groups) if M.nnz else np.arange(G)
    order = np.asarray(order, int)
    if G <= 1 or not M.nnz:
        return groups.copy(), order
    pos = np.empty(G, int)
    pos[order] = np.arange(G)
    width = np.bincount(pos[groups], minlength=G)                  # columns per position
    rows, cols = M.nonzero()
    B = sps.csr_matrix((np.ones(len(rows)), (rows, pos[groups[cols]])), shape=(M.shape[0], G))
    lead = np.full(M.shape[0], G)
    nz = np.diff(B.indptr) > 0
    B.sort_indices()
    lead[nz] = B.indices[B.indptr[:-1][nz]]                        # the first position of every row
    keep = lead < G
    L = sps.csr_matrix((np.ones(int(keep.sum())), (lead[keep], np.nonzero(keep)[0])), shape=(G, M.shape[0]))
    S0 = sps.csr_matrix(L @ B)                                      # per position: what its own rows reach
    wl = width.tolist()
    parent, fcols = _symbolic(S0, wl)
    top = _amalgamate(parent, fcols, wl)
    new_of_pos = np.unique(top, return_inverse=True)[1]           # labels in order of the top positions
    k = int(new_of_pos.max()) + 1
    return new_of_pos[pos[groups]], np.arange(k)


def _symbolic(S0: Any, width: list[int]) -> tuple[list[int], list[int]]:
    """Parent (-1 for a root) and front width (columns of the later positions reached) of every position
    of the row-merge elimination."""
    G = len(width)
    parent = [-1] * G
    fcols = [0] * G
    front: list[set[int] | None] = [None] * G
    children: list[list[int]] = [[] for _ in range(G)]
    indptr, ind = S0.indptr.tolist(), S0.indices.tolist()
    for p in range(G):
        s = set(ind[indptr[p]:indptr[p + 1]])
        for c in children[p]:
            s |= front[c]             # type: ignore[operator]
            front[c] = None           # a child's front is needed only by its parent
        s.discard(p)
        front[p] = s
        if s:
            q = min(s)
            parent[p] = q
            children[q].append(p)
            fcols[p] = sum(map(width.__getitem__, s))
    return parent, fcols


def _amalgamate(parent: list[int], fcols: list[int], width: list[int]) -> np.ndarray:
    """The top position of the step of every position, after the merges of :func:`supernodes`."""
    G = len(parent)
    top = list(range(G))
    step_width = list(width)                                    # columns of the step topped by p
    for c in range(G):                                          # children before parents
        p = parent[c]
        if p < 0:
            continue
        merged = step_width[c] + step_width[p]
        zeros = fcols[p] + width[p] - fcols[c]                  # columns of the parent's front c misses
        if merged <= _MAX_WIDTH and (zeros <= _RELAX_COLUMNS or zeros <= _RELAX * (merged + fcols[p])):
            top[c] = p
            step_width[p] = merged
    # follow the merges to the top of every chain (parents come later, so one backward pass)
    for c in range(G - 1, -1, -1):
        if top[c] != c:
            top[c] = top[top[c]]
    return np.asarray(top, int)


def single_threaded_blas() -> Any:
    """A context in which BLAS and LAPACK use one thread (``threadpoolctl``, when installed).

    The sparse elimination makes thousands of LAPACK calls on small fronts; with
    several BLAS threads on a shared machine each call pays for thread wake-ups
    and contention (ten times slower on a loaded two-core machine), and one thread
    is always at least as fast for these sizes.

    >>> with single_threaded_blas():
    ...     pass
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:                                  # pragma: no cover - optional speed-up
        from contextlib import nullcontext
        return nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def sparse_factor(M: Any, groups: np.ndarray | None = None, rtol: float = DEFAULT_RTOL, *,
                  pivot_columns: bool = False, order: np.ndarray | None = None,
                  supernodal: bool = False) -> SparseFactor:
    """Rank-revealing multifrontal orthogonal elimination of the sparse matrix ``M``, one column group at a time.

    The column groups (``groups[c]`` is the group of column ``c``; default one
    group per column) are eliminated in a fill-reducing order
    (:func:`elimination_order`, or ``order``).  With ``supernodal=True`` the
    groups that the elimination tree chains together are merged first
    (:func:`supernodes`), and each step eliminates one such chain: far fewer
    steps, each one a larger LAPACK call, with pivoting over the whole chain.

    At each step the rows that touch the group -- original rows whose first group
    it is and the rows left over by earlier steps -- are gathered into one dense
    front and reduced to a triangle by a Householder QR (LAPACK ``geqrf``).  The
    triangle's block on the group's columns is split by an SVD (or, with
    ``pivot_columns``, a column-pivoted QR, ``geqp3``, that names the pivot
    columns) into pivot directions, whose singular values (pivoted-QR diagonal
    entries) exceed the tolerance, and free directions.  The rows left without
    the group (at most as many as the front's later columns) go on to the step
    of their next group.

    Tolerance: a pivot counts when its singular value exceeds
    ``tol = rtol * s_max(M)`` (``s_max`` from :func:`sparse_norm_estimate`).
    This is :func:`numerical_rank`'s relative rule with the singular values of
    the small pivot blocks in place of those of the whole matrix: every
    orthogonal step keeps the norm, so scaling ``M`` scales the pivots and
    ``tol`` alike and no decision changes, and every neglected direction (and
    every left-over row dropped because its norm is at most ``tol``) is below
    ``tol``.  Like any QR with restricted pivoting it can in principle miss a
    tiny singular value spread over many groups; the tests compare it with the
    SVD on the catalogue and on random mechanisms.

    >>> import scipy.sparse as sps
    >>> M = sps.csr_matrix(np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 3.0]]))
    >>> f = sparse_factor(M)
    >>> f.rank, f.nullity
    (2, 1)
    >>> bool(np.allclose(M @ f.null_space(), 0))
    True
    >>> sorted(sparse_factor(M, supernodal=True, pivot_columns=True).pivots) in ([0, 2], [1, 2])
    True
    """
    with single_threaded_blas():
        return _sparse_factor(M, groups, rtol, pivot_columns, order, supernodal)


@dataclass
class _Plan:
    """What :func:`_sparse_factor` needs to know about ``M`` before the first step.

    Columns are renamed by their elimination rank (``col_of_rank``); the group at
    position ``p`` owns the ranks ``start[p] .. start[p + 1] - 1``; the original
    rows whose first group is at position ``p`` are ``bounds[p] .. bounds[p + 1] - 1``
    of the CSR arrays ``indptr, ranks, data`` (column indices as ranks).
    """

    col_of_rank: np.ndarray
    pos_of_rank: np.ndarray
    start: np.ndarray
    bounds: np.ndarray
    indptr: np.ndarray
    ranks: np.ndarray
    data: np.ndarray


def _plan(M: Any, groups: np.ndarray, order: np.ndarray | None) -> _Plan:
    """The elimination order of the columns and the original rows sorted by their first step."""
    m, n = M.shape
    G = int(groups.max()) + 1 if n else 0
    if order is None:
        order = elimination_order(M, groups) if M.nnz else np.arange(G)
    pos_of_group = np.empty(G, int)
    pos_of_group[np.asarray(order, int)] = np.arange(G)
    colpos = pos_of_group[groups]
    col_of_rank = np.lexsort((np.arange(n), colpos))
    rank_of_col = np.empty(n, int)
    rank_of_col[col_of_rank] = np.arange(n)
    start = np.concatenate([[0], np.cumsum(np.bincount(colpos, minlength=G))])
    M = M.tocsr()
    lead = np.full(m, G)
    nz = np.diff(M.indptr) > 0
    if M.nnz:
        lead[nz] = np.minimum.reduceat(colpos[M.indices], M.indptr[:-1][nz])
    Ms = M[np.argsort(lead, kind="stable")]
    bounds = np.searchsorted(np.sort(lead), np.arange(G + 1))
    return _Plan(col_of_rank=col_of_rank, pos_of_rank=colpos[col_of_rank], start=start, bounds=bounds,
                 indptr=Ms.indptr, ranks=rank_of_col[Ms.indices], data=Ms.data)


def _sparse_factor(M: Any, groups: np.ndarray | None, rtol: float, pivot_columns: bool,
                   order: np.ndarray | None, supernodal: bool = False) -> SparseFactor:
    import scipy.sparse as sps

    M = sps.csr_matrix(M, dtype=float)
    M.sum_duplicates()
    m, n = M.shape
    groups = np.arange(n) if groups is None else np.asarray(groups, int)
    tol = rtol * sparse_norm_estimate(M)
    if supernodal:
        groups, order = supernodes(M, groups, order)
    plan = _plan(M, groups, order)
    pending: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}
    slot = np.zeros(n, int)                      # scratch: a column's place in the current front
    steps: list = []
    rank = 0
    for p in range(len(plan.start) - 1):
        own = np.arange(plan.start[p], plan.start[p + 1])
        front = _assemble(plan, p, own, pending.pop(p, []), slot)
        if front is None:
            w = len(own)
            steps.append((plan.col_of_rank[own], np.zeros((w, 0)), np.zeros((0, 0)), np.zeros(0, int),
                          np.eye(w), np.zeros(0, int)))
            continue
        F, cols = front
        step, gen = _reduce(F, len(own), tol, pivot_columns)
        rank += step[-1].shape[0]
        later = cols[len(own):]
        steps.append((plan.col_of_rank[own], step[0], step[1], plan.col_of_rank[later], step[2], step[3]))
        _pass_on(gen, later, tol, plan, pending)
    pivots = [int(st[0][j]) for st in steps for j in st[5]] if pivot_columns else []
    return SparseFactor(rank=rank, shape=(m, n), tol=tol, steps=[st[:5] for st in steps], pivots=pivots)


def _assemble(plan: _Plan, p: int, own: np.ndarray, parts: list[tuple[np.ndarray, np.ndarray]],
              slot: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The dense front of step ``p`` (Fortran order) and its columns (ranks, the step's own first), or None."""
    lo, hi = plan.bounds[p], plan.bounds[p + 1]
    if hi == lo and not parts:
        return None
    a, b = plan.indptr[lo], plan.indptr[hi]
    orig = plan.ranks[a:b]
    cols = np.unique(np.concatenate([own, orig] + [c for c, _ in parts]))     # ranks: own ones first
    slot[cols] = np.arange(len(cols))
    nrows = (hi - lo) + sum(d.shape[0] for _, d in parts)
    F = np.zeros((nrows, len(cols)), order="F")
    F[np.repeat(np.arange(hi - lo), np.diff(plan.indptr[lo:hi + 1])), slot[orig]] = plan.data[a:b]
    r0 = hi - lo
    for cc, d in parts:
        F[r0:r0 + d.shape[0], slot[cc]] = d
        r0 += d.shape[0]
    return F, cols


_COMPRESS = 1.5
"""Rows left over by a step are compressed to a triangle when they exceed this many times their columns."""


def _reduce(F: np.ndarray, w: int, tol: float, pivot_columns: bool) -> tuple[tuple, np.ndarray]:
    """Reduce the front ``F`` on its first ``w`` columns and split them into pivots and free directions.

    A Householder QR of the first ``w`` columns (``geqrf``), applied to the rest
    (``ormqr``), leaves a ``w``-row triangle; its block on the step's columns
    is split by an SVD or a pivoted QR (``geqp3``).  Returns the step ``(solve, X,
    free, pivot positions, pivot values)`` (see :class:`SparseFactor`) and the
    rows left for the later columns (compressed to a triangle when there are
    more than ``_COMPRESS`` times as many as columns).
    """
    from scipy.linalg.lapack import dgeqp3, dgeqrf, dormqr

    nrows = F.shape[0]
    if nrows > w:
        qr, tau, _, _ = dgeqrf(F[:, :w])
        C = F[:, w:]
        if C.shape[1]:
            C = dormqr("L", "T", qr, tau, C, max(1, 64 * C.shape[1]), overwrite_c=1)[0]
        Bg, rest, tail = np.triu(qr[:w]), C[:w], C[w:]
    else:
        Bg, rest, tail = F[:, :w], F[:, w:], F[:0, w:]
    kw = Bg.shape[0]
    if pivot_columns:
        qp, jpvt, tau2, _, _ = dgeqp3(np.asfortranarray(Bg))
        perm = jpvt - 1
        Rp = np.triu(qp[:kw])
        dg = np.abs(np.diag(Rp))
        r = int(np.sum(dg > tol))
        top = (dormqr("L", "T", qp[:, :min(kw, w)], tau2, np.asfortranarray(rest), max(1, 64 * rest.shape[1]))[0]
               if rest.size else rest)
        solve, free = _pivoted_solution(Rp, perm, r, w)
        piv, vals = perm[:r], dg[:r]
    else:
        U, s, vt = np.linalg.svd(Bg, full_matrices=True)
        r = int(np.sum(s > tol))
        top = U.T @ rest
        solve, free = vt[:r].T / s[:r], vt[r:].T.copy()
        piv, vals = np.zeros(0, int), s[:r]
    gen = np.vstack([top[r:], tail]) if tail.shape[0] else top[r:]
    if gen.shape[0] > _COMPRESS * gen.shape[1] > 0:
        gen = np.linalg.qr(gen, mode="r")
    return (solve, top[:r].copy(), free, piv, vals), gen


def _pivoted_solution(Rp: np.ndarray, perm: np.ndarray, r: int, w: int) -> tuple[np.ndarray, np.ndarray]:
    """From a column-pivoted triangle ``Rp`` with ``r`` pivots: ``solve`` and ``free`` with
    ``x_g = solve @ (-X x_later) + free z`` (``free`` the null space of the block)."""
    from scipy.linalg.lapack import dtrtri

    solve = np.zeros((w, r))
    free = np.zeros((w, w - r))
    free[perm[r:], np.arange(w - r)] = 1.0
    if r:
        R11inv = np.triu(dtrtri(Rp[:r, :r], lower=0)[0])            # the pivots exceed tol: invertible
        solve[perm[:r]] = R11inv
        free[perm[:r]] = -R11inv @ Rp[:r, r:w]
    return solve, free


def _pass_on(gen: np.ndarray, later: np.ndarray, tol: float, plan: _Plan,
             pending: dict[int, list[tuple[np.ndarray, np.ndarray]]]) -> None:
    """Hand the left-over rows ``gen`` (on the columns ``later``) to the step of their first column.

    Rows of norm at most ``tol`` are dropped (they are below the tolerance), and so
    are the columns on which no row is left."""
    if not gen.size:
        return
    gen = gen[np.einsum("ij,ij->i", gen, gen) > tol * tol]
    if not gen.shape[0]:
        return
    nonzero = np.any(gen != 0.0, axis=0)
    if not nonzero.all():
        later, gen = later[nonzero], gen[:, nonzero]
    pending.setdefault(int(plan.pos_of_rank[later[0]]), []).append((later, gen))


def sparse_numerical_rank(M: Any, rtol: float = DEFAULT_RTOL, groups: np.ndarray | None = None) -> int:
    """Rank of the sparse matrix ``M`` by :func:`sparse_factor` (same relative rule as :func:`numerical_rank`).

    >>> import scipy.sparse as sps
    >>> sparse_numerical_rank(sps.csr_matrix(np.diag([1.0, 1e-3, 1e-12])))
    2
    """
    return sparse_factor(M, groups, rtol).rank
