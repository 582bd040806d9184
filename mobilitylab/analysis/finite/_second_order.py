"""Second order and branches for :mod:`mobilitylab.analysis.finite`: prestress, tangent cone, confirmation."""

from __future__ import annotations

from typing import Any

import numpy as np

from mobilitylab.analysis.finite import CONE_ITERATIONS, CONE_STARTS, CONE_TOL
from mobilitylab.analysis.finite._numerics import _continue, _correct, _Scaled


def _prestress(Qs: np.ndarray, rng: np.random.Generator, iterations: int = 200) -> tuple[float, np.ndarray]:
    """Largest smallest eigenvalue of ``sum_j w_j Q_j`` over unit ``w`` found (concave ascent)."""
    c = Qs.shape[0]

    def lam(w: np.ndarray) -> tuple[float, np.ndarray]:
        vals, vecs = np.linalg.eigh(np.tensordot(w, Qs, axes=1))
        return float(vals[0]), vecs[:, 0]

    starts = [np.eye(c)[j] * s for j in range(c) for s in (1, -1)]
    starts += list(rng.normal(size=(min(32, 4 * c), c)))
    best_val, best_w = -np.inf, starts[0]
    for w in starts:
        w = w / np.linalg.norm(w)
        val = lam(w)[0]
        if val > best_val:
            best_val, best_w = val, w
    w = best_w.copy()
    size = max(float(np.abs(Qs).max()), 1e-300)
    for it in range(iterations):
        val, u = lam(w)
        if val > best_val:
            best_val, best_w = val, w.copy()
        grad = np.einsum("i,jik,k->j", u, Qs, u)
        step = 0.5 / np.sqrt(it + 1)
        w = w + step * grad / size
        w /= np.linalg.norm(w)
    return best_val, best_w


def _tangent_cone(Qs: np.ndarray, size: float, rng: np.random.Generator) -> list[tuple[np.ndarray, float]]:
    """Unit ``a`` (flex coordinates) with ``Q_j(a, a) = 0`` for every ``j``, distinct up to sign.

    Minimises ``sum_j Q_j(a, a)^2`` on the unit sphere by Levenberg-Marquardt in
    the tangent plane of the sphere, from :data:`CONE_STARTS` random starts, the
    eigenvectors of every form and those of ``sum_j Q_j^2``, all at once.
    ``size`` is the scale of the forms: the largest Frobenius norm of the
    second-derivative forms ``S_i`` on the flex space, one per residual row,
    of which the ``Q_j`` are the combinations by the (orthonormal)
    self-stresses, so ``|Q_j| <= size``.  (The forms' own size would not do:
    when they vanish up to round-off, every direction is second order.)
    Returns ``(a, relative objective)`` for the accepted minima (objective
    ``sqrt(sum_j Q_j(a, a)^2) / size <= CONE_TOL``), best first.
    """
    F = Qs.shape[1]
    Qn = Qs / size if size > 0 else np.zeros_like(Qs)
    starts = [rng.normal(size=(CONE_STARTS, F))]
    eig = [np.linalg.eigh(Q)[1].T for Q in Qn]
    if len(eig) * F > 400:                               # keep the batch small for large patches
        eig = [eig[j] for j in sorted(rng.choice(len(eig), size=max(1, 400 // F), replace=False))]
    starts += eig
    starts.append(np.linalg.eigh(np.einsum("jab,jbc->ac", Qn, Qn))[1].T)
    A = np.concatenate(starts)
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    eye = np.eye(F)

    def objective(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g = np.einsum("jab,sa,sb->sj", Qn, A, A)
        return g, np.einsum("sj,sj->s", g, g)

    g, f = objective(A)
    lam = np.full(A.shape[0], 1e-6)
    for _ in range(CONE_ITERATIONS):
        if f.max() <= (0.01 * CONE_TOL) ** 2:
            break
        P = eye[None] - A[:, :, None] * A[:, None, :]            # tangent plane of the sphere
        JP = 2 * np.einsum("jab,sb->sja", Qn, A) @ P
        H = np.einsum("sja,sjb->sab", JP, JP) + A[:, :, None] * A[:, None, :] + lam[:, None, None] * eye
        d = np.linalg.solve(H, -np.einsum("sja,sj->sa", JP, g)[..., None])[..., 0]
        An = A + d
        An /= np.linalg.norm(An, axis=1, keepdims=True)
        gn, fn = objective(An)
        better = fn <= f
        A, g, f = np.where(better[:, None], An, A), np.where(better[:, None], gn, g), np.where(better, fn, f)
        lam = np.clip(np.where(better, lam / 10, lam * 10), 1e-15, 1e6)
    res = np.sqrt(f)
    out: list[tuple[np.ndarray, float]] = []
    for i in np.argsort(res, kind="stable"):
        if res[i] > CONE_TOL:
            break
        if all(abs(float(A[i] @ b)) < 1 - 1e-6 for b, _ in out):
            out.append((A[i].copy(), float(res[i])))
    return out


def _cone_branch(sm: _Scaled, J0: np.ndarray, v: np.ndarray, h: float, rtol: float, tol: float,
                 steps: int) -> dict[str, Any]:
    """Look for a branch of assembled configurations through ``x = 0`` with the tangent ``v``.

    Second-order predictor ``x = d v + (d^2 / 2) u`` with ``J0 u = -H(v, v)``
    (least squares), corrected by Gauss-Newton on the closure equations and the
    slice ``v . x = d``, for ``d = h`` and ``d = h / 2``; then ``steps`` steps of
    continuation from the point at ``h``.  ``ok`` when both corrections converge
    within ``4 d`` and the continuation goes all the way, moving away from ``x = 0``.
    """
    H = sm.model.second_derivative(v * sm.vs)
    u = sm.min_norm(J0, getattr(sm, "flexes0", None), -H)
    out: dict[str, Any] = {"ok": False, "x": None, "residual": np.inf, "distance": np.inf, "path": None}
    for d in (h, h / 2):
        ok, x, res, _ = _correct(sm, d * v + d * d / 2 * u, v[:, None], np.array([d]), tol, radius=4 * d)
        dist = float(np.linalg.norm(x))
        ok = ok and dist <= 4 * d
        if d == h:
            out.update(x=x, residual=res, distance=dist)
        if not ok:
            out["why"] = f"no assembled configuration on the slice at distance {d:g}"
            return out
    x1 = out["x"]
    xs, ranks, residuals, stopped = _continue(sm, x1, x1 / np.linalg.norm(x1), steps, h, rtol, tol)
    out["path"] = (xs, ranks, residuals)
    if stopped is not None:
        out["why"] = f"the continuation from it stopped: {stopped}"
        return out
    if np.linalg.norm(xs[-1]) < out["distance"] + steps * h / 2:
        out["why"] = "the continuation from it does not move away from the configuration"
        return out
    out["ok"] = True
    return out


def _confirm_hit(sm: _Scaled, x: np.ndarray, M: np.ndarray, b: np.ndarray, h: float, rtol: float, tol: float,
                 steps: int) -> str | None:
    """Confirm an ordinary slice hit ``x`` (``M^T x = b``, ``|b| = h``) as :func:`_cone_branch` confirms
    a branch; ``None`` when confirmed, else why not (module notes, step 4).

    The slice in the same direction at distance ``h / 2`` (``M^T x = b / 2``, from ``M b / 2``) must
    meet the assembled configurations too, within ``2 h``, and ``steps`` steps of continuation from
    ``x``, starting away from ``x = 0``, must all succeed and move away from it.  A residual that
    Gauss-Newton cannot remove but that is below ``RESIDUAL_FACTOR * rtol`` at ``h`` (an obstruction
    ``c h^p`` with a small ``c``) grows along the continuation, and the continuation stops or creeps.
    And the loop Jacobian at ``x`` must have at least ``k = M.shape[1]`` first-order motions (the
    dimension tested): the tangent space of a ``k``-dimensional set of assembled configurations lies in
    its null space.  A hit near a set of lower dimension, whose residual is below the tolerance only
    because the obstruction is small on the slice (a small ``c``, or an offset from that set that is a
    small part of ``h``), has the larger rank of the configurations just off that set.
    """
    ok, xh, _, _ = _correct(sm, M @ (b / 2), M, b / 2, tol, radius=2 * h)
    if not (ok and float(np.linalg.norm(xh)) <= 2 * h):
        return f"no assembled configuration on the same slice direction at distance {h / 2:g}"
    dist = float(np.linalg.norm(x))
    xs, ranks, _, stopped = _continue(sm, x, x / dist, steps, h, rtol, tol)
    if stopped is not None:
        return f"the continuation from it stopped: {stopped}"
    if x.size - ranks[0] < M.shape[1]:
        return (f"the loop Jacobian at it has {x.size - ranks[0]} first-order motion(s), fewer than the "
                f"dimension {M.shape[1]} tested")
    if np.linalg.norm(xs[-1]) < dist + steps * h / 2:
        return "the continuation from it does not move away from the configuration"
    return None


