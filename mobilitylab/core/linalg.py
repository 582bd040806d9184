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


def unit(v: np.ndarray) -> np.ndarray:
    """The vector ``v`` divided by its Euclidean norm (``v`` must not be zero).

    >>> unit(np.array([3.0, 4.0]))
    array([0.6, 0.8])
    """
    return v / np.linalg.norm(v)
