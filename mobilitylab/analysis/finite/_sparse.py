"""The sparse path of :mod:`mobilitylab.analysis.finite`: batched loop closure and sparse least squares.

The decisions are those of the module notes; only the linear algebra changes.

Evaluation
    :class:`SparseScaled` evaluates the residual and the Jacobian of :class:`LoopModel`
    with the batched group operations of ``._batch``: the joint displacements
    all at once, the body poses one breadth-first level of the spanning tree at a
    time, and the Jacobian as a ``scipy.sparse`` matrix (tree coordinates, the
    same entries as the dense one).
Least squares
    A Gauss-Newton step ``min |J dx + r|^2 + |M^T dx - c|^2`` is solved in the
    *incidence form* of the linearised loop equations: the fixed-frame velocity
    ``xi_y`` of every body becomes an unknown, the tree joints give the exact
    constraints ``xi_y - xi_x - cur_k dx_k = 0`` and the chords the rows
    ``scale (xi_b - Ad_E (xi_a + Ad_{T_a} Z_c dx_c))`` of the least-squares
    objective.  Eliminating the ``xi`` gives back ``J`` exactly, so the step is
    the same; but every row touches at most three joints, and the augmented
    (KKT) system of the constrained problem factors with little fill
    (``scipy.sparse.linalg.splu``, minimum-degree order on ``A^T + A``).  This is
    valid when ``[J; M^T]`` has full column rank (the step is then unique); a
    rank-deficient step (a slice of positive dimension) needs the minimum-norm
    solution and goes to the dense ``lstsq`` (within :data:`MAX_DENSE_ENTRIES`).
Rank and flexes
    At a configuration expected to have ``F`` first-order motions (the ``F`` of
    ``x = 0``, or of the previous continuation step), ``F`` flexes ``Z`` are
    solved from the bordered system ``[J; B^T] z = [0; e_i]`` (``B`` the previous
    flexes, or a seeded random frame) and orthonormalised.  The rank is then
    ``n - F`` by the dense rule (singular values above ``rtol * s_max``, ``s_max``
    from :func:`~mobilitylab.core.linalg.sparse_norm_estimate`) when
    ``|J Z|_2 <= rtol * s_max`` (so ``s_{n-F+1} <= tol``, Courant-Fischer) and the
    smallest singular value of ``[J; Z^T]`` exceeds the tolerance (it is at most
    ``s_{n-F}(J)`` by interlacing), estimated by :data:`INVERSE_ITERATIONS`
    steps of seeded inverse iteration with the factorisation above.  The
    estimate is from above; a rank drop would need a start vector almost
    orthogonal to the smallest singular vector to go unseen.  When either test
    fails the rank and the flexes come from the rank-revealing sparse elimination
    :func:`~mobilitylab.core.linalg.sparse_factor` of ``J``.
Self-stresses
    The second-order forms are only ever used through ``W^T S`` with ``W`` an
    orthonormal basis of the self-stresses; ``W W^T s`` is the least-squares
    residual of ``J y = s``.  The sparse path projects the ``F (F + 1) / 2``
    forms ``S[:, a, b]`` so and takes an orthonormal basis of their span as
    ``W``: a stress orthogonal to all of them gives the zero form, which changes
    neither the prestress test (its margin is then computed on that span) nor
    the tangent cone (``sum_j Q_j(a, a)^2 = |W W^T H(a, a)|^2``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mobilitylab.analysis.finite._batch import adjoint_batch, exp_batch, inverse_batch, log_batch
from mobilitylab.analysis.finite._model import LoopModel

INVERSE_ITERATIONS = 4
"""Inverse-iteration steps of the smallest-singular-value estimate of the bordered Jacobian."""


WEIGHT = 1000.0
"""Weight ``omega`` of the tree rows in the least-squares problems of the incidence form."""


class SparseJacobian:
    """The Jacobian at one configuration: tree coordinates (``J``, CSR) and its incidence form.

    The least-squares problems are solved in the incidence form with the tree rows ``C`` weighted by
    :data:`WEIGHT` and the border rows ``Mt`` (dense, few) added through a bordered system, so that
    the normal matrix ``A^T A + omega^2 C^T C`` stays sparse.
    """

    def __init__(self, build: Any, shape: tuple[int, int], nxi: int, owner: "SparseScaled") -> None:
        self._build = build                     # the three matrices, built on first use
        self._mats: tuple | None = None
        self.nxi = nxi
        self.owner = owner
        self.shape = shape
        self.size = shape[0] * shape[1]
        self._P: Any = None
        self._lu: tuple | None = None

    def _get(self, i: int) -> Any:
        if self._mats is None:
            self._mats = self._build()
            self._build = None
        return self._mats[i]

    J = property(lambda self: self._get(0), doc="The Jacobian in tree coordinates (CSR).")
    C = property(lambda self: self._get(1), doc="The tree rows of the incidence form (CSR).")
    A = property(lambda self: self._get(2), doc="The loop rows of the incidence form (CSR).")

    def factor(self, Mt: np.ndarray) -> Any:
        """Factorisation of the bordered normal system for the border rows ``Mt`` (``k x n``)."""
        if self._lu is not None and self._lu[0] is Mt:
            return self._lu[1]
        import scipy.sparse as sps
        import scipy.sparse.linalg as spla

        if self._P is None:
            AC = sps.vstack([self.A, WEIGHT * self.C]).tocsc()
            self._P = (AC.T @ AC).tocsc()
        k = Mt.shape[0]
        Mf = sps.hstack([sps.csr_matrix((k, self.nxi)), sps.csr_matrix(Mt)]).tocsr()
        K = sps.bmat([[self._P, Mf.T], [Mf, -sps.identity(k)]], format="csc") if k else self._P
        key = (K.shape[0], K.nnz)                  # the pattern (exact zeros at x = 0 drop out of P)
        perm = self.owner._perm.get(key)
        opts = dict(options=dict(SymmetricMode=True), diag_pivot_thresh=0.0)
        if perm is None:
            lu = spla.splu(K, permc_spec="MMD_AT_PLUS_A", **opts)
            perm = (np.argsort(lu.perm_r), np.argsort(lu.perm_c))
            self.owner._perm[key] = perm
        else:
            lu = spla.splu(K[perm[0]][:, perm[1]].tocsc(), permc_spec="NATURAL", **opts)
            lu = _Permuted(lu, perm)
        self._lu = (Mt, lu)
        return lu

    def lstsq(self, Mt: np.ndarray, a: np.ndarray, c: np.ndarray) -> np.ndarray:
        """``dx`` minimising ``|J dx - a|_W^2 + |Mt dx - c|^2`` (``W`` the metric of the weighted tree rows)."""
        lu = self.factor(Mt)
        rhs = np.concatenate([self.A.T @ a, c])
        return lu.solve(rhs)[self.nxi:self.nxi + self.J.shape[1]]

    def normal_inverse(self, Mt: np.ndarray, g: np.ndarray) -> np.ndarray:
        """``(J^T W J + Mt^T Mt)^{-1} g`` (the joint block of the bordered system)."""
        lu = self.factor(Mt)
        rhs = np.zeros(self.nxi + self.J.shape[1] + Mt.shape[0])
        rhs[self.nxi:self.nxi + self.J.shape[1]] = g
        return lu.solve(rhs)[self.nxi:self.nxi + self.J.shape[1]]


class _Permuted:
    """A SuperLU factorisation of ``K[ir][:, ic]`` that solves with ``K``."""

    def __init__(self, lu: Any, perm: tuple[np.ndarray, np.ndarray]) -> None:
        self.lu, self.ir, self.ic = lu, perm[0], perm[1]

    def solve(self, b: np.ndarray) -> np.ndarray:
        out = np.empty_like(b)
        out[self.ic] = self.lu.solve(b[self.ir])
        return out


class SparseScaled:
    """:class:`~mobilitylab.analysis.finite._numerics._Scaled` with batched evaluation and a sparse Jacobian."""

    sparse = True

    def __init__(self, model: LoopModel) -> None:
        self.model = model
        self.vs = model.var_scale
        mech = model.mechanism
        self.motion = mech.motion
        pairs = mech.pairs
        D = self.D = model.D
        self.S = np.array([pairs[k].twists[t] for k, t in model.columns]).reshape(-1, D)
        self.var_pair = np.array([k for k, _ in model.columns], int)
        self.multi = [k for k, p in enumerate(pairs) if p.twists.shape[0] > 1]
        self.single_vars = np.array([model.col_start[k] for k, p in enumerate(pairs) if p.twists.shape[0] == 1],
                                    int)
        self.single_pairs = np.array([k for k, p in enumerate(pairs) if p.twists.shape[0] == 1], int)
        # bodies: 0 the ground, then the breadth-first order of the tree
        bodies = [mech.ground] + model.order
        self.index = {b: i for i, b in enumerate(bodies)}
        self.nb = len(bodies)
        depth = {mech.ground: 0}
        for y in model.order:
            depth[y] = depth[model.parent[y][0]] + 1
        self.levels = []
        for d in range(1, max(depth.values(), default=0) + 1):
            ys = [y for y in model.order if depth[y] == d]
            self.levels.append((np.array([self.index[y] for y in ys]),
                                np.array([self.index[model.parent[y][0]] for y in ys]),
                                np.array([model.parent[y][1] for y in ys]),
                                np.array([pairs[model.parent[y][1]].b == y for y in ys])))
        self._perm: dict[int, tuple] = {}
        self._patterns: dict[str, tuple] = {}   # CSR patterns of J, C and A
        self._power: np.ndarray | None = None    # dominant right singular vector of the last J
        self._ranks: dict = {}                   # rank decisions by configuration
        self._chord: tuple | None = None         # (slice, Jacobian, border) of the frozen-Jacobian steps
        self.nullity = 0                         # of the last configuration whose rank was taken
        self.flexes0: np.ndarray | None = None   # the flexes at x = 0, once known
        self.how: list[str] = []                 # how each rank was decided ("bordered" or "elimination")
        self._tree_structure(pairs)
        self._loop_structure(pairs)

    # ------------------------------------------------------------------ structure (once)
    def _vars(self, k: int) -> np.ndarray:
        c0 = self.model.col_start[k]
        return np.arange(c0, c0 + self.model.mechanism.pairs[k].twists.shape[0])

    def _tree_structure(self, pairs: list) -> None:
        """For every variable of a tree joint: the child body, the parent body, whether the child is ``b``."""
        model = self.model
        tv, child, par, isb = [], [], [], []
        for y in model.order:
            x, k = model.parent[y]
            for c in self._vars(k):
                tv.append(c)
                child.append(self.index[y])
                par.append(self.index[x])
                isb.append(pairs[k].b == y)
        self.tree_vars = np.array(tv, int)
        self.tree_child = np.array(child, int)
        self.tree_parent = np.array(par, int)
        self.tree_isb = np.array(isb, bool)
        self.tree_slot = np.full(model.nvars, -1)
        self.tree_slot[self.tree_vars] = np.arange(len(tv))

    def _loop_structure(self, pairs: list) -> None:
        """Index arrays of the Jacobian entries: (loop, tree variable) for the two sides, chord variables."""
        model = self.model
        f = np.array([p.twists.shape[0] for p in pairs], int)
        start = np.array(model.col_start, int)

        def expand(ks: list[int], l: int) -> tuple[np.ndarray, np.ndarray]:
            ks = np.asarray(ks, int)
            if not ks.size:
                return np.zeros(0, int), np.zeros(0, int)
            fk = f[ks]
            within = np.arange(int(fk.sum())) - np.repeat(np.cumsum(fk) - fk, fk)
            return np.full(int(fk.sum()), l), np.repeat(start[ks], fk) + within

        L = len(model._paths)
        if L and np.all(f == 1):                 # one variable per joint: the paths are the columns
            from itertools import chain

            def flat(paths: list) -> tuple[np.ndarray, np.ndarray]:
                lens = np.fromiter((len(p) for p in paths), int, count=L)
                ks = np.fromiter(chain.from_iterable(paths), int, count=int(lens.sum()))
                return np.repeat(np.arange(L), lens), start[ks]

            self.pb = flat([pb for pb, _ in model._paths])
            self.pa = flat([pa for _, pa in model._paths])
            self.ch = flat([[c] for c in model.chords])
            self.chord_a = np.array([self.index[pairs[c].a] for c in model.chords], int)
            self.chord_b = np.array([self.index[pairs[c].b] for c in model.chords], int)
            return
        sides = {"b": [], "a": [], "c": []}
        for l, (path_b, path_a) in enumerate(model._paths):
            sides["b"].append(expand(path_b, l))
            sides["a"].append(expand(path_a, l))
            sides["c"].append(expand([model.chords[l]], l))

        def cat(parts: list) -> tuple[np.ndarray, np.ndarray]:
            if not parts:
                return np.zeros(0, int), np.zeros(0, int)
            return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

        self.pb, self.pa, self.ch = cat(sides["b"]), cat(sides["a"]), cat(sides["c"])
        self.chord_a = np.array([self.index[pairs[c].a] for c in model.chords], int)
        self.chord_b = np.array([self.index[pairs[c].b] for c in model.chords], int)

    # ------------------------------------------------------------------ evaluation
    def _joints(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Displacement of every joint pair (``(m, s, s)``) and the twist ``Z`` of every variable (``(n, D)``)."""
        motion, model = self.motion, self.model
        pairs = model.mechanism.pairs
        s = 4 if motion == "spatial" else 3
        G = np.zeros((len(pairs), s, s))
        Z = self.S.copy()
        if self.single_pairs.size:
            G[self.single_pairs] = exp_batch(motion, self.S[self.single_vars], q[self.single_vars])
        for k in self.multi:
            cs = self._vars(k)
            E = exp_batch(motion, self.S[cs], q[cs])
            Gk = np.eye(s)
            for t, c in enumerate(cs):
                if t:
                    Z[c] = adjoint_batch(motion, Gk[None])[0] @ self.S[c]
                Gk = Gk @ E[t]
            G[k] = Gk
        return G, Z

    def eval(self, x: np.ndarray, jacobian: bool = True) -> tuple[np.ndarray, SparseJacobian | None]:
        """Scaled residual and the sparse Jacobian at ``x`` (dimensionless variables)."""

        model, motion, D = self.model, self.motion, self.D
        q = np.asarray(x, float) * self.vs
        if q.shape != (model.nvars,):
            raise ValueError(f"expected {model.nvars} variables, got shape {q.shape}")
        G, Z = self._joints(q)
        s = G.shape[1]
        T = np.zeros((self.nb, s, s))
        T[0] = np.eye(s)
        for ys, xs, ks, isb in self.levels:
            Gk = G[ks]
            Gk = np.where(isb[:, None, None], Gk, inverse_batch(motion, Gk))
            T[ys] = T[xs] @ Gk
        Ta, Tb = T[self.chord_a], T[self.chord_b]
        Gc = G[[model.chords[l] for l in range(len(model.chords))]] if model.chords else np.zeros((0, s, s))
        E = Tb @ inverse_batch(motion, Ta @ Gc)
        res = (log_batch(motion, E) * model.scale[None, :]).ravel() if len(E) else np.zeros(0)
        if not jacobian:
            return res, None
        # fixed-frame twists of the tree variables, signed child-from-parent
        AdT = adjoint_batch(motion, T)
        owner = np.where(self.tree_isb, self.tree_parent, self.tree_child)
        cur = np.einsum("nij,nj->ni", AdT[owner], Z[self.tree_vars])
        cur[~self.tree_isb] *= -1.0
        AdE = adjoint_batch(motion, E)
        cl, cc = self.ch
        chord_col = -np.einsum("nij,njk,nk->ni", AdE[cl], AdT[self.chord_a[cl]], Z[cc])
        bl, bc = self.pb
        al, ac = self.pa
        nxi = D * (self.nb - 1)

        def build() -> tuple:
            vals_b = cur[self.tree_slot[bc]]
            vals_a = -np.einsum("nij,nj->ni", AdE[al], cur[self.tree_slot[ac]])
            rows = np.arange(D)
            sc, vs = model.scale, self.vs
            ls = np.concatenate([bl, al, cl])
            cs = np.concatenate([bc, ac, cc])
            vals = np.concatenate([vals_b, vals_a, chord_col]) * sc[None, :] * vs[cs][:, None]
            J = self._assemble("J", vals.ravel(), lambda: ((D * ls[:, None] + rows).ravel(), np.repeat(cs, D)),
                               (model.nrows, model.nvars))
            # incidence form: unknowns (xi of bodies 1.., dx); tree rows C, chord rows A
            nt = len(self.tree_vars)
            Cr = [np.repeat(D * (self.tree_child - 1), D) + np.tile(rows, nt)]
            ri, ci, vv = [], [], []
            # one block of D rows per tree body: xi_y - xi_x - sum cur dx
            ys = np.arange(1, self.nb)
            ri.append((D * (ys - 1))[:, None] + rows)
            ci.append((D * (ys - 1))[:, None] + rows)
            vv.append(np.ones((len(ys), D)))
            par = np.array([self.index[model.parent[model.order[i - 1]][0]] for i in ys], int)
            keep = par > 0
            ri.append((D * (ys[keep] - 1))[:, None] + rows)
            ci.append((D * (par[keep] - 1))[:, None] + rows)
            vv.append(-np.ones((int(keep.sum()), D)))
            ri.append(Cr[0].reshape(nt, D))
            ci.append(np.repeat(nxi + self.tree_vars, D).reshape(nt, D))
            vv.append(-cur * vs[self.tree_vars][:, None])
            C = self._assemble("C", np.concatenate([v.ravel() for v in vv]),
                               lambda: (np.concatenate([r.ravel() for r in ri]),
                                        np.concatenate([c.ravel() for c in ci])),
                               (nxi, nxi + model.nvars))
            A = self._chord_rows(AdE, chord_col * vs[cc][:, None], nxi)
            return J, C, A

        out = SparseJacobian(build, (model.nrows, model.nvars), nxi, self)
        out.x_key = np.asarray(x, float).tobytes()
        return res, out

    def _chord_rows(self, AdE: np.ndarray, chord_col: np.ndarray, nxi: int) -> Any:
        """Rows ``scale (xi_b - Ad_E xi_a + chord columns)`` of the incidence form."""

        model, D = self.model, self.D
        L = len(model.chords)
        rows = np.arange(D)
        sc = model.scale
        ri, ci, vv = [], [], []
        ls = np.arange(L)
        kb = self.chord_b > 0
        ri.append((D * ls[kb])[:, None] + rows)
        ci.append((D * (self.chord_b[kb] - 1))[:, None] + rows)
        vv.append(np.broadcast_to(sc, (int(kb.sum()), D)))
        ka = self.chord_a > 0
        # -Ad_E xi_a: a full D x D block per chord
        blk_r = (D * ls[ka])[:, None, None] + rows[None, :, None] + 0 * rows[None, None, :]
        blk_c = (D * (self.chord_a[ka] - 1))[:, None, None] + 0 * rows[None, :, None] + rows[None, None, :]
        ri.append(blk_r)
        ci.append(blk_c)
        vv.append(-AdE[ka] * sc[None, :, None])
        cl, cc = self.ch
        ri.append((D * cl)[:, None] + rows)
        ci.append(np.repeat(nxi + cc, D).reshape(-1, D))
        vv.append(chord_col * sc[None, :])
        return self._assemble("A", np.concatenate([v.ravel() for v in vv]),
                              lambda: (np.concatenate([r.ravel() for r in ri]),
                                       np.concatenate([c.ravel() for c in ci])),
                              (model.nrows, nxi + model.nvars))

    def _assemble(self, name: str, vals: np.ndarray, index: Any, shape: tuple[int, int]) -> Any:
        """CSR matrix of the entries ``vals`` (duplicates summed) at the positions ``index()``, whose
        pattern is the same at every configuration: computed once, then only the values are summed."""
        import scipy.sparse as sps

        pat = self._patterns.get(name)
        if pat is None:
            r, c = (np.asarray(a, np.int64) for a in index())
            order = np.lexsort((c, r))
            rs, cs = r[order], c[order]
            new = np.ones(len(rs), bool)
            new[1:] = (rs[1:] != rs[:-1]) | (cs[1:] != cs[:-1])
            dest = np.empty(len(r), np.int64)
            dest[order] = np.cumsum(new) - 1
            indptr = np.searchsorted(rs[new], np.arange(shape[0] + 1))
            pat = (dest, cs[new].astype(np.int32), indptr.astype(np.int32), int(new.sum()))
            self._patterns[name] = pat
        dest, indices, indptr, nnz = pat
        data = np.bincount(dest, weights=vals, minlength=nnz)
        return sps.csr_matrix((data, indices, indptr), shape=shape)

    def forms(self, V: np.ndarray) -> np.ndarray:
        return self.model.second_order_forms(V * self.vs[:, None])

    # the linear algebra of :class:`~mobilitylab.analysis.finite._numerics._Scaled`, sparse
    def step(self, J: SparseJacobian, M: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """Gauss-Newton step for ``[J; M^T] dx = rhs`` (module notes, "Least squares")."""
        if M.shape[1] < self.nullity:
            from mobilitylab.analysis.finite import MAX_DENSE_ENTRIES
            from mobilitylab.analysis.finite._numerics import _lstsq
            from mobilitylab.core.errors import MechanismError

            if J.size > MAX_DENSE_ENTRIES:
                raise MechanismError(f"a slice of dimension {self.nullity - M.shape[1]} needs a minimum-norm "
                                     f"step, whose dense least squares would exceed {MAX_DENSE_ENTRIES:,} numbers")
            return _lstsq(np.vstack([J.J.toarray(), M.T]), rhs)
        m = J.shape[0]
        if self._chord is None or self._chord[0] is not M:
            self._chord = (M, J, np.ascontiguousarray(M.T))
        _, Jref, Bt = self._chord
        return exact_lstsq(J, Jref, Bt, np.ascontiguousarray(M.T), rhs[:m], rhs[m:])

    def prime(self, M: np.ndarray, J: SparseJacobian) -> None:
        """Let the steps for the slice ``M`` use the last factorisation of ``J`` (its border close to ``M``)."""
        if J._lu is not None and J._lu[0].shape[0] == M.shape[1]:
            self._chord = (M, J, J._lu[0])

    def rank_null(self, J: SparseJacobian, rtol: float, hint: np.ndarray | None = None) -> tuple[int, np.ndarray]:
        """Rank and orthonormal null basis (module notes, "Rank and flexes")."""
        hint = self.flexes0 if hint is None else hint
        key = (J.x_key, rtol)
        if key in self._ranks:              # the same configuration again (a hit continued, x = 0)
            rank, N, how = self._ranks[key]
        else:
            rank, N, how = rank_null(J, hint, rtol)
            self._ranks[key] = (rank, N, how)
        self.nullity = N.shape[1]
        self.how.append(how)
        return rank, N

    def rank(self, J: SparseJacobian, rtol: float, hint: np.ndarray | None = None) -> int:
        """Rank of ``J`` (as :meth:`rank_null`)."""
        nullity = self.nullity
        r = self.rank_null(J, rtol, hint)[0]
        self.nullity = nullity
        return r

    def min_norm(self, J: SparseJacobian, Z: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """Minimum-norm least-squares solution of ``J u = rhs``, ``Z`` an orthonormal null basis of ``J``."""
        return min_norm_lstsq(J, Z, rhs)


def _refined_null(J: SparseJacobian, Bt: np.ndarray, steps: int = 2) -> np.ndarray:
    """Solutions ``z_i`` of ``J z = 0, Bt z = e_i`` (least squares, refined twice with the true ``J``)."""
    F = Bt.shape[0]
    Z = np.zeros((J.shape[1], F))
    for _ in range(steps + 1):
        ra = -(J.J @ Z)
        rc = np.eye(F) - Bt @ Z
        Z = Z + np.column_stack([J.lstsq(Bt, ra[:, i], rc[:, i]) for i in range(F)])
    return Z


def smallest_singular_estimate(J: SparseJacobian, Zt: np.ndarray, seed: int = 0) -> float:
    """Estimate (from above) of the smallest singular value of ``[J; Zt]`` by inverse iteration.

    Each step applies the inverse of the weighted normal matrix and takes the Rayleigh quotient of
    the true ``G^T G``; the smallest quotient seen is returned (a quotient is never below
    ``s_min^2``).
    """
    v = np.random.default_rng([seed, 7]).standard_normal(J.shape[1])
    best = np.inf
    for _ in range(INVERSE_ITERATIONS):
        v = J.normal_inverse(Zt, v)
        nv = float(np.linalg.norm(v))
        if not np.isfinite(nv) or nv == 0.0:
            return 0.0
        v /= nv
        q = float(np.linalg.norm(J.J @ v) ** 2 + np.linalg.norm(Zt @ v) ** 2)
        best = min(best, q)
    return float(np.sqrt(best))


WARM_POWER_STEPS = 8
"""Power-iteration steps of the ``s_max`` estimate warm-started from the previous dominant vector."""


def _smax_estimate(J: SparseJacobian) -> float:
    """``s_max(J)`` from below, as :func:`~mobilitylab.core.linalg.sparse_norm_estimate` (the larger of
    the largest column norm and a power iteration on ``J^T J``), the power iteration started from the
    dominant vector of the previous estimate (:data:`WARM_POWER_STEPS` steps) once there is one."""
    from mobilitylab.core.linalg import power_iteration, sparse_norm_estimate

    M = J.J
    v = J.owner._power
    if v is None or v.shape[0] != M.shape[1]:
        smax = sparse_norm_estimate(M)          # the seeded estimate, then warm vectors from it
        v = np.random.default_rng(0).standard_normal(M.shape[1])
        steps = WARM_POWER_STEPS
    else:
        smax, steps = 0.0, WARM_POWER_STEPS
    col = float(np.sqrt(np.max(np.asarray(M.multiply(M).sum(axis=0)), initial=0.0)))
    est, v = power_iteration(M, v, steps)
    J.owner._power = v
    return max(smax, est, col)


def rank_null(J: SparseJacobian, hint: np.ndarray, rtol: float, seed: int = 0) -> tuple[int, np.ndarray, str]:
    """Rank and orthonormal null basis of ``J`` (module notes, "Rank and flexes").

    ``hint`` (``n x F``) spans the expected flexes (or any frame complementing the row space).
    Returns ``(rank, N, how)`` with ``how`` ``"bordered"`` when the two tests decided, else
    ``"elimination"`` (:func:`~mobilitylab.core.linalg.sparse_factor`).
    """
    from mobilitylab.core.linalg import sparse_factor

    n = J.shape[1]
    smax = _smax_estimate(J)
    tol = rtol * smax
    F = hint.shape[1]
    if smax > 0 and F < n:
        # one factorisation, bordered by the hint, serves both tests: s_min([J; B^T]) <= s_{n-F}(J)
        # for any n x F matrix B (Weyl), so it need not be the flexes themselves
        Bt = np.ascontiguousarray(np.linalg.qr(hint)[0].T) if F else np.zeros((0, n))
        try:
            Z = np.linalg.qr(_refined_null(J, Bt))[0] if F else np.zeros((n, 0))
            small = float(np.linalg.norm(J.J @ Z, 2)) if F else 0.0
            if small <= tol and smallest_singular_estimate(J, Bt, seed) > tol:
                return n - F, Z, "bordered"
        except RuntimeError:                 # a singular bordered system: the elimination decides
            pass
    f = sparse_factor(J.J, None, rtol)
    N = f.null_space()
    N = np.linalg.qr(N)[0] if N.shape[1] else N
    return f.rank, N, "elimination"


def _pcg(op: Any, b: np.ndarray, prec: Any, x: np.ndarray, rtol: float, maxiter: int) -> np.ndarray:
    """Preconditioned conjugate gradients for the positive definite ``op``, from ``x``, to ``|r| <= rtol |b|``."""
    nb = float(np.linalg.norm(b))
    if nb == 0.0:
        return np.zeros_like(b)
    r = b - op(x)
    if float(np.linalg.norm(r)) <= rtol * nb:
        return x
    z = prec(r)
    p = z.copy()
    rz = float(r @ z)
    for _ in range(maxiter):
        Ap = op(p)
        pAp = float(p @ Ap)
        if pAp <= 0.0:
            break
        alpha = rz / pAp
        x = x + alpha * p
        r = r - alpha * Ap
        if float(np.linalg.norm(r)) <= rtol * nb:
            break
        z = prec(r)
        rz_new = float(r @ z)
        p = z + (rz_new / rz) * p
        rz = rz_new
    return x


PCG_RTOL = 1e-13
"""Relative residual at which the conjugate gradients of the exact least-squares steps stop."""


def exact_lstsq(J: SparseJacobian, pre: SparseJacobian, Bt: np.ndarray, Mt: np.ndarray, a: np.ndarray,
                c: np.ndarray, maxiter: int = 100) -> np.ndarray:
    """``dx`` minimising ``|J dx - a|^2 + |Mt dx - c|^2`` (unweighted, as the dense ``lstsq``; full column rank).

    Conjugate gradients on the normal equations, preconditioned by the weighted bordered
    factorisation of ``pre`` (``J`` itself, or the Jacobian where the correction started) with the
    border ``Bt``, and started from the preconditioned right-hand side.
    """
    Jm = J.J

    def op(y: np.ndarray) -> np.ndarray:
        return Jm.T @ (Jm @ y) + Mt.T @ (Mt @ y)

    b = Jm.T @ a + Mt.T @ c

    def prec(g: np.ndarray) -> np.ndarray:
        return pre.normal_inverse(Bt, g)

    return _pcg(op, b, prec, prec(b), PCG_RTOL, maxiter)


def min_norm_lstsq(J: SparseJacobian, Z: np.ndarray, s: np.ndarray, rtol: float = 1e-14,
                   maxiter: int = 200) -> np.ndarray:
    """Minimum-norm least-squares solution ``y`` of ``J y = s`` when ``Z`` is an orthonormal null basis of ``J``.

    Preconditioned conjugate gradients on ``(J^T J + Z Z^T) y = J^T s`` (whose solution is orthogonal to
    ``Z``, hence the minimum-norm one), the preconditioner the weighted bordered factorisation (the last
    one of ``J``, whatever its border of as many rows, else one bordered by ``Z``); stops at a relative
    residual of ``rtol``.
    """
    Zt = np.ascontiguousarray(Z.T)
    Pt = J._lu[0] if J._lu is not None and J._lu[0].shape[0] == Z.shape[1] else Zt
    Jm = J.J

    def op(y: np.ndarray) -> np.ndarray:
        return Jm.T @ (Jm @ y) + Z @ (Zt @ y)

    b = Jm.T @ s
    return _pcg(op, b, lambda g: J.normal_inverse(Pt, g), np.zeros_like(b), rtol, maxiter)
