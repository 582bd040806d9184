"""Numerics of :mod:`mobilitylab.analysis.finite`: ranks, least squares, Gauss-Newton, continuation."""

from __future__ import annotations

import numpy as np

from mobilitylab.analysis.finite import MAX_NEWTON
from mobilitylab.analysis.finite._model import LoopModel
from mobilitylab.core.linalg import numerical_rank


def _svd_rank(J: np.ndarray, rtol: float, left: bool = False) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Rank and SVD; the full ``U`` only when the left null space is wanted (``Vt`` is always complete)."""
    U, s, Vt = np.linalg.svd(J, full_matrices=left or J.shape[0] < J.shape[1])
    rank = int(np.sum(s > rtol * s[0])) if s.size and s[0] > 0 else 0
    return rank, U, s, Vt


def _lstsq(G: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Minimum-norm least-squares step (complete orthogonal factorization, rank-revealing)."""
    import scipy.linalg

    return scipy.linalg.lstsq(G, rhs, lapack_driver="gelsy", check_finite=False, cond=1e-12)[0]


class _Scaled:
    """The model in the dimensionless variables ``x = q / var_scale``."""

    def __init__(self, model: LoopModel) -> None:
        self.model = model
        self.vs = model.var_scale

    def eval(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r, J, _, _ = self.model._evaluate(x * self.vs)
        return r, J * self.vs[None, :]

    def forms(self, V: np.ndarray) -> np.ndarray:
        return self.model.second_order_forms(V * self.vs[:, None])

    # the linear algebra (the sparse path, :class:`~mobilitylab.analysis.finite._sparse.SparseScaled`,
    # has the same methods)
    sparse = False

    def step(self, J: np.ndarray, M: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """Minimum-norm least-squares solution of ``[J; M^T] dx = rhs``."""
        return _lstsq(np.vstack([J, M.T]), rhs)

    def rank_null(self, J: np.ndarray, rtol: float, hint: np.ndarray | None = None) -> tuple[int, np.ndarray]:
        """Rank of ``J`` and an orthonormal basis of its null space (SVD)."""
        if not J.size:
            return 0, np.eye(self.model.nvars)
        rank, _, _, Vt = _svd_rank(J, rtol)
        return rank, Vt[rank:].T

    def rank(self, J: np.ndarray, rtol: float, hint: np.ndarray | None = None) -> int:
        """Rank of ``J`` (SVD)."""
        return numerical_rank(J, rtol)

    def min_norm(self, J: np.ndarray, Z: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """Minimum-norm least-squares solution of ``J u = rhs`` (``Z`` the null basis, unused here)."""
        return _lstsq(J, rhs)


def _correct(sm: _Scaled, x: np.ndarray, M: np.ndarray, b: np.ndarray, tol: float,
             radius: float) -> tuple[bool, np.ndarray, float, int]:
    """Gauss-Newton on ``residual(x) = 0, M^T x = b``; returns (converged, x, residual norm, iterations)."""
    history: list[float] = []
    best = np.inf
    for it in range(MAX_NEWTON):
        r, J = sm.eval(x)
        lin = M.T @ x - b
        nr = float(np.linalg.norm(r))
        norm = nr + float(np.linalg.norm(lin))
        best = min(best, norm)
        if nr <= tol and float(np.linalg.norm(lin)) <= tol:
            # one more (quadratically convergent) step polishes the configuration to round-off
            dx = sm.step(J, M, -np.concatenate([r, lin]))
            r2 = float(np.linalg.norm(sm.eval(x + dx)[0]))
            if r2 < nr:
                return True, x + dx, r2, it + 1
            return True, x, nr, it
        history.append(norm)
        if it >= 6 and norm > 0.5 * history[-4]:
            return False, x, nr, it          # stagnates: no assembled configuration on this slice
        if not np.all(np.isfinite(x)) or np.linalg.norm(x) > radius:
            return False, x, nr, it
        dx = sm.step(J, M, -np.concatenate([r, lin]))
        x = x + dx
    r, _ = sm.eval(x)
    nr = float(np.linalg.norm(r))
    return nr <= tol, x, nr, MAX_NEWTON


def _continue(sm: _Scaled, x0: np.ndarray, t0: np.ndarray, steps: int, h: float, rtol: float,
              tol: float) -> tuple[list[np.ndarray], list[int], list[float], str | None]:
    """Predictor-corrector continuation (pseudo-arclength) from ``x0`` along ``t0``."""
    xs, ranks, residuals = [x0.copy()], [], [float(np.linalg.norm(sm.eval(x0)[0]))]
    x, t = x0.copy(), t0 / np.linalg.norm(t0)
    stopped = None
    N = getattr(sm, "flexes0", None)
    N = t[:, None] if N is None else N
    for _ in range(steps):
        r, J = sm.eval(x)
        rank, N = sm.rank_null(J, rtol, hint=N if N.shape[1] else t[:, None])
        if len(ranks) < len(xs):
            ranks.append(rank)
        if N.shape[1] == 0:
            stopped = "no first-order motion at this configuration"
            break
        tt = N @ (N.T @ t)
        if np.linalg.norm(tt) < 1e-6:
            stopped = "the direction of motion left the space of first-order motions"
            break
        tt /= np.linalg.norm(tt)
        hh = h
        Mt = tt[:, None]
        if sm.sparse:
            sm.prime(Mt, J)
        for _attempt in range(5):
            y = x + hh * tt
            ok, xn, res, _ = _correct(sm, y, Mt, np.array([tt @ y]), tol, radius=np.inf)
            if ok and np.linalg.norm(xn - y) < 0.5 * hh:
                break
            hh /= 2
        else:
            stopped = "the corrector found no assembled configuration ahead"
            break
        t = (xn - x) / np.linalg.norm(xn - x)
        x = xn
        xs.append(x.copy())
        residuals.append(res)
    if len(ranks) < len(xs):
        _, J = sm.eval(x)
        ranks.append(sm.rank(J, rtol, hint=N if N.shape[1] else t[:, None]))
    return xs, ranks, residuals, stopped


