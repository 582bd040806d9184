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
    x = np.random.default_rng(0).standard_normal(M.shape[1])
    est = 0.0
    for _ in range(_SPARSE_POWER_STEPS):
        y = M.T @ (M @ x)
        nrm = float(np.linalg.norm(y))
        if nrm == 0.0:
            break
        est = float(np.sqrt(nrm / np.linalg.norm(x)))
        x = y / nrm
    return big * max(est, col)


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
        For each eliminated group, in order: its columns, the right singular
        vectors and singular values of its pivots, the pivot rows' entries in the
        later columns and those columns, and the free directions of the group.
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


_COMPRESS = 1.5
"""Rows left over by a step are compressed to a triangle when they exceed this many times their columns."""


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
                  pivot_columns: bool = False, order: np.ndarray | None = None) -> SparseFactor:
    """Rank-revealing orthogonal elimination of the sparse matrix ``M``, one column group at a time.

    The column groups (``groups[c]`` is the group of column ``c``; default one
    group per column) are eliminated in a fill-reducing order
    (:func:`elimination_order`).  At each step the rows that touch the group --
    original rows whose first group it is and the rows left over by earlier steps
    -- are gathered into one dense front and reduced by a Householder QR; the
    front's block on the group's columns is split by an SVD (or, with
    ``pivot_columns``, a column-pivoted QR that names the pivot columns) into
    pivot directions, whose singular values exceed the tolerance, and free
    directions.  The rows left without the group go on to the step of their
    next group, compressed to at most as many rows as they have columns.

    Tolerance: a pivot counts when its singular value exceeds
    ``tol = rtol * s_max(M)`` (``s_max`` from :func:`sparse_norm_estimate`).
    This is :func:`numerical_rank`'s relative rule with the singular values of
    the small pivot blocks in place of those of the whole matrix: every
    orthogonal step keeps the norm, so scaling ``M`` scales the pivots and
    ``tol`` alike and no decision changes, and every neglected direction is
    below ``tol``.  Like any QR with restricted pivoting it can in principle
    miss a tiny singular value spread over many groups; the tests compare it
    with the SVD on the catalogue and on random mechanisms.

    >>> import scipy.sparse as sps
    >>> M = sps.csr_matrix(np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 3.0]]))
    >>> f = sparse_factor(M)
    >>> f.rank, f.nullity
    (2, 1)
    >>> bool(np.allclose(M @ f.null_space(), 0))
    True
    """
    with single_threaded_blas():
        return _sparse_factor(M, groups, rtol, pivot_columns, order)


def _sparse_factor(M: Any, groups: np.ndarray | None, rtol: float, pivot_columns: bool,
                   order: np.ndarray | None) -> SparseFactor:
    import scipy.linalg
    import scipy.sparse as sps
    from scipy.linalg.lapack import dgeqrf, dormqr

    M = sps.csr_matrix(M, dtype=float)
    m, n = M.shape
    groups = np.arange(n) if groups is None else np.asarray(groups, int)
    G = int(groups.max()) + 1 if n else 0
    smax = sparse_norm_estimate(M)
    tol = rtol * smax
    if order is None:
        order = elimination_order(M, groups) if M.nnz else np.arange(G)
    pos_of_group = np.empty(G, int)
    pos_of_group[order] = np.arange(G)
    colpos = pos_of_group[groups]                       # elimination position of every column
    # sort columns by (position of their group, column)
    col_rank = np.lexsort((np.arange(n), colpos))       # columns in elimination order
    rank_of_col = np.empty(n, int)
    rank_of_col[col_rank] = np.arange(n)
    cols_at = np.split(col_rank, np.cumsum(np.bincount(colpos, minlength=G))[:-1])   # per position
    # original rows, assembled at the step of their first group
    Mc = M.tocsr()
    Mc.sort_indices()
    lead = np.full(m, G)
    nz_rows = np.diff(Mc.indptr) > 0
    if M.nnz:
        lead[nz_rows] = np.minimum.reduceat(colpos[Mc.indices], Mc.indptr[:-1][nz_rows])
    rows_at = np.argsort(lead, kind="stable")
    Ms = Mc[rows_at]
    bounds = np.searchsorted(lead[rows_at], np.arange(G + 1))
    indptr, indices, data = Ms.indptr, Ms.indices, Ms.data
    pending: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}
    steps: list = []
    pivots: list[int] = []
    rank = 0
    for p in range(G):
        cols_g = cols_at[p]
        parts = pending.pop(p, [])
        lo, hi = bounds[p], bounds[p + 1]
        if hi > lo:
            a, b = indptr[lo], indptr[hi]
            idx = indices[a:b]
            used = np.unique(idx)
            block = np.zeros((hi - lo, len(used)))
            block[np.repeat(np.arange(hi - lo), np.diff(indptr[lo:hi + 1])), np.searchsorted(used, idx)] = data[a:b]
            parts.append((used, block))
        w = len(cols_g)
        if not parts:
            steps.append((cols_g, np.zeros((w, 0)), np.zeros((0, 0)), np.zeros(0, int), np.eye(w),
                          np.zeros(0, int), None, 0))
            continue
        allcols = np.unique(np.concatenate([c for c, _ in parts] + [cols_g]))
        allcols = allcols[np.argsort(rank_of_col[allcols], kind="stable")]      # group's columns first
        key = rank_of_col[allcols]                                              # increasing
        nrows = sum(d.shape[0] for _, d in parts)
        if len(parts) == 1 and np.array_equal(parts[0][0], allcols):
            F = parts[0][1]
        else:
            F = np.zeros((nrows, len(allcols)))
            r0 = 0
            for cc, d in parts:
                F[r0:r0 + d.shape[0], np.searchsorted(key, rank_of_col[cc])] = d
                r0 += d.shape[0]
        if nrows > w:            # Householder QR of the group's columns only, applied to the rest
            qr, tau, _, _ = dgeqrf(np.asfortranarray(F[:, :w]))
            k = w
            C = np.asfortranarray(F[:, w:])
            if C.shape[1]:
                C, _, _ = dormqr("L", "T", qr, tau, C, max(1, 64 * C.shape[1]))
            Bg = np.triu(qr[:k])
            rest, tail = C[:k], C[k:]
        else:
            k = nrows
            Bg, rest, tail = F[:, :w], F[:, w:], F[:0, w:]
        if pivot_columns:
            Qp, Rp, perm = scipy.linalg.qr(Bg, pivoting=True, check_finite=False)
            dg = np.abs(np.diag(Rp))
            r = int(np.sum(dg > tol)) if dg.size else 0
            top = Qp.T @ rest
            kept = ("qr", Rp, perm, top[:r].copy(), dg[:r])
        else:
            U, s, vt = np.linalg.svd(Bg, full_matrices=True)
            r = int(np.sum(s > tol))
            top = U.T @ rest
            kept = ("svd", s, vt, top[:r].copy(), s[:r])
        rank += r
        later = allcols[w:]
        steps.append(_step(cols_g, later, kept, r))
        gen = np.vstack([top[r:], tail])
        if gen.size:
            keep = np.linalg.norm(gen, axis=1) > tol
            gen = gen[keep]
        if gen.shape[0] == 0 or gen.shape[1] == 0:
            continue
        if gen.shape[0] > _COMPRESS * gen.shape[1]:     # bound the rows: keep only a triangle
            gen = np.linalg.qr(gen, mode="r")
        nonzero = np.any(gen != 0.0, axis=0)
        if not nonzero.any():
            continue
        gcols, gen = later[nonzero], gen[:, nonzero]
        pending.setdefault(int(colpos[gcols[0]]), []).append((gcols, gen))
    if pivot_columns:
        pivots = [int(st[0][j]) for st in steps for j in st[5]]
    return SparseFactor(rank=rank, shape=(m, n), tol=tol, steps=[st[:5] for st in steps], pivots=pivots)


def _step(cols_g: np.ndarray, later: np.ndarray, kept: tuple, r: int) -> tuple:
    """One elimination step with ``r`` pivots: (columns, solve, pivot rows on later columns, later
    columns, free basis, pivot positions, kept data)."""
    w = len(cols_g)
    kind, a, b, top, _ = kept
    if kind == "svd":
        s, vt = a, b
        solve, free = vt[:r].T / s[:r], vt[r:].T.copy()
        piv = np.zeros(0, int)
    else:
        Rp, perm = a, b
        R11inv = np.linalg.inv(np.triu(Rp[:r, :r])) if r else np.zeros((0, 0))
        solve = np.zeros((w, r))
        solve[perm[:r]] = R11inv                                  # x_g = solve @ (-X x_later) + free z
        free = np.zeros((w, w - r))
        free[perm[r:], np.arange(w - r)] = 1.0
        if r:
            free[perm[:r]] = -R11inv @ Rp[:r, r:w]
        piv = perm[:r]
    return (cols_g, solve, top[:r], later, free, piv, kept, r)


def sparse_numerical_rank(M: Any, rtol: float = DEFAULT_RTOL, groups: np.ndarray | None = None) -> int:
    """Rank of the sparse matrix ``M`` by :func:`sparse_factor` (same relative rule as :func:`numerical_rank`).

    >>> import scipy.sparse as sps
    >>> sparse_numerical_rank(sps.csr_matrix(np.diag([1.0, 1e-3, 1e-12])))
    2
    """
    return sparse_factor(M, groups, rtol).rank
