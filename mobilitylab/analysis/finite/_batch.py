"""Batched displacement-group operations for the sparse path of :mod:`mobilitylab.analysis.finite`.

The functions of :mod:`mobilitylab.core.kinematics` for arrays of twists and displacements
(leading axis ``N``): the same closed forms and the same series below the same angles, so that
each entry agrees with the scalar function to round-off (``tests/test_finite_sparse.py`` checks it).
"""

from __future__ import annotations

import numpy as np

from mobilitylab.core.kinematics import _SMALL, group


def skew_batch(w: np.ndarray) -> np.ndarray:
    """``[w]`` for every row of ``w`` (shape ``(N, 3)``), shape ``(N, 3, 3)``.

    >>> skew_batch(np.array([[1.0, 2.0, 3.0]]))[0] @ [4, 5, 6] - np.cross([1, 2, 3], [4, 5, 6])
    array([0., 0., 0.])
    """
    out = np.zeros(w.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -w[..., 2], w[..., 1]
    out[..., 1, 0], out[..., 1, 2] = w[..., 2], -w[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -w[..., 1], w[..., 0]
    return out


def _rodrigues(w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rotations ``exp([w])`` and the coefficients of ``W`` and ``W^2`` of ``V`` (spatial translation)."""
    a = np.linalg.norm(w, axis=1)
    W = skew_batch(w)
    W2 = W @ W
    small = a < _SMALL
    aa = np.where(small, 1.0, a)
    s, vers = np.sin(aa), 2.0 * np.sin(aa / 2.0) ** 2     # vers = 1 - cos(a), without its cancellation
    c1 = np.where(small, 1.0, s / aa)
    c2 = np.where(small, 0.5, vers / aa ** 2)
    c3 = np.where(small, 1.0 / 6.0, (aa - s) / aa ** 3)
    R = np.eye(3) + c1[:, None, None] * W + c2[:, None, None] * W2
    return R, W, W2, np.stack([c2, c3], axis=1)


def exp_batch(motion: str, S: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``exp(S_i theta_i)`` for every row ``S_i`` of ``S`` (the group's matrices, shape ``(N, s, s)``).

    >>> from mobilitylab.core.kinematics import exp_twist
    >>> S = np.array([[0.3, 0.1, -0.2, 1.0, 0.0, 0.5]])
    >>> bool(np.allclose(exp_batch("spatial", S, np.array([0.7]))[0], exp_twist(S[0], 0.7)))
    True
    """
    S = np.asarray(S, float)
    th = np.asarray(theta, float)[:, None]
    N = S.shape[0]
    if motion == "spatial":
        w, v = S[:, :3] * th, S[:, 3:] * th
        R, W, W2, cf = _rodrigues(w)
        a = np.linalg.norm(w, axis=1)
        small = a < _SMALL
        # below _SMALL the scalar function uses the series v + W v / 2 + W^2 v / 6
        c2 = np.where(small, 0.5, cf[:, 0])
        c3 = np.where(small, 1.0 / 6.0, cf[:, 1])
        R = np.where(small[:, None, None], np.eye(3) + W + 0.5 * W2, R)
        Vm = np.eye(3) + c2[:, None, None] * W + c3[:, None, None] * W2
        T = np.zeros((N, 4, 4))
        T[:, :3, :3] = R
        T[:, :3, 3] = np.einsum("nij,nj->ni", Vm, v)
        T[:, 3, 3] = 1.0
        return T
    if motion == "planar":
        a = S[:, 0] * th[:, 0]
        v = S[:, 1:] * th
        c, s = np.cos(a), np.sin(a)
        small = np.abs(a) < _SMALL
        aa = np.where(small, 1.0, a)
        sa = np.where(small, 1.0 - a * a / 6.0, s / aa)
        ca = np.where(small, a / 2.0, 2.0 * np.sin(aa / 2.0) ** 2 / aa)     # 1 - cos(a), without cancellation
        T = np.zeros((N, 3, 3))
        T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1] = c, -s, s, c
        T[:, 0, 2] = sa * v[:, 0] - ca * v[:, 1]
        T[:, 1, 2] = ca * v[:, 0] + sa * v[:, 1]
        T[:, 2, 2] = 1.0
        return T
    w = S * th
    a = np.linalg.norm(w, axis=1)
    small = a < _SMALL
    aa = np.where(small, 1.0, a)
    K = skew_batch(w / aa[:, None])
    R = np.eye(3) + np.sin(aa)[:, None, None] * K + (1.0 - np.cos(aa))[:, None, None] * (K @ K)
    W = skew_batch(w)
    return np.where(small[:, None, None], np.eye(3) + W + 0.5 * (W @ W), R)


def inverse_batch(motion: str, T: np.ndarray) -> np.ndarray:
    """Inverses of the displacements ``T`` (shape ``(N, s, s)``)."""
    if motion == "spherical":
        return np.swapaxes(T, 1, 2).copy()
    n = T.shape[1]
    out = np.zeros_like(T)
    Rt = np.swapaxes(T[:, :n - 1, :n - 1], 1, 2)
    out[:, :n - 1, :n - 1] = Rt
    out[:, :n - 1, n - 1] = -np.einsum("nij,nj->ni", Rt, T[:, :n - 1, n - 1])
    out[:, n - 1, n - 1] = 1.0
    return out


def adjoint_batch(motion: str, T: np.ndarray) -> np.ndarray:
    """The adjoint matrices (shape ``(N, D, D)``) of the displacements ``T``.

    >>> from mobilitylab.core.kinematics import adjoint, exp_twist
    >>> T = exp_twist([0.3, 0.1, -0.2, 1.0, 0.0, 0.5])
    >>> bool(np.allclose(adjoint_batch("spatial", T[None])[0], adjoint(T)))
    True
    """
    N = T.shape[0]
    if motion == "spatial":
        R, t = T[:, :3, :3], T[:, :3, 3]
        Ad = np.zeros((N, 6, 6))
        Ad[:, :3, :3] = R
        Ad[:, 3:, 3:] = R
        Ad[:, 3:, :3] = skew_batch(t) @ R
        return Ad
    if motion == "planar":
        Ad = np.zeros((N, 3, 3))
        Ad[:, 0, 0] = 1.0
        Ad[:, 1:, 1:] = T[:, :2, :2]
        Ad[:, 1, 0] = T[:, 1, 2]
        Ad[:, 2, 0] = -T[:, 0, 2]
        return Ad
    return T.copy()


def _rotation_vectors(R: np.ndarray) -> np.ndarray:
    """:func:`~mobilitylab.core.kinematics.rotation_vector` of every rotation (near a half turn: one by one)."""
    c = np.clip((np.trace(R, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(c)
    axial = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], axis=1) / 2.0
    tiny = angle < 1e-4
    half = np.pi - angle <= 1e-4
    sn = np.where(tiny | half, 1.0, np.sin(angle))
    f = np.where(tiny, 1.0 + angle * angle / 6.0, angle / sn)
    out = axial * f[:, None]
    if half.any():
        from mobilitylab.core.kinematics import rotation_vector

        for i in np.nonzero(half)[0]:
            out[i] = rotation_vector(R[i])
    return out


def log_batch(motion: str, T: np.ndarray) -> np.ndarray:
    """The twists (shape ``(N, D)``) whose exponentials are the displacements ``T``.

    >>> S = np.array([[0.1, -0.2, 0.3, 0.5, 0.4, -0.7], [0.0, 0.0, 1e-6, 1.0, 0.0, 0.0]])
    >>> bool(np.allclose(log_batch("spatial", exp_batch("spatial", S, np.ones(2))), S))
    True
    """
    if motion == "spatial":
        w = _rotation_vectors(T[:, :3, :3])
        a = np.linalg.norm(w, axis=1)
        W = skew_batch(w)
        small = a < 1e-4
        aa = np.where(small, 1.0, a)
        # a sin(a) / (2 (1 - cos a)) = (a/2) / tan(a/2), without the cancellation of 1 - cos(a)
        coef = np.where(small, 1.0 / 12.0 + a * a / 720.0, (1.0 - (aa / 2.0) / np.tan(aa / 2.0)) / aa ** 2)
        Vinv = np.eye(3) - 0.5 * W + coef[:, None, None] * (W @ W)
        return np.concatenate([w, np.einsum("nij,nj->ni", Vinv, T[:, :3, 3])], axis=1)
    if motion == "planar":
        a = np.arctan2(T[:, 1, 0], T[:, 0, 0])
        small = np.abs(a) < 1e-4
        aa = np.where(small, 1.0, a)
        sa = np.where(small, 1.0 - a * a / 6.0, np.sin(aa) / aa)
        ca = np.where(small, a / 2.0 - a ** 3 / 24.0, 2.0 * np.sin(aa / 2.0) ** 2 / aa)   # = (1 - cos a) / a
        det = sa * sa + ca * ca
        px, py = T[:, 0, 2], T[:, 1, 2]
        return np.stack([a, (sa * px + ca * py) / det, (-ca * px + sa * py) / det], axis=1)
    return _rotation_vectors(T)


def check_against_scalar(motion: str, S: np.ndarray, theta: np.ndarray) -> float:
    """Largest difference between the batched and the scalar exp, adjoint and log (for the tests)."""
    g = group(motion)
    Tb = exp_batch(motion, S, theta)
    err = 0.0
    for i in range(S.shape[0]):
        T = g.exp(S[i], float(theta[i]))
        err = max(err, float(np.abs(Tb[i] - T).max()), float(np.abs(adjoint_batch(motion, Tb[i:i + 1])[0]
                                                                       - g.adjoint(T)).max()),
                  float(np.abs(log_batch(motion, Tb[i:i + 1])[0] - g.log(T)).max()))
    return err
