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




def unit(v: np.ndarray) -> np.ndarray:
    """The vector ``v`` divided by its Euclidean norm (``v`` must not be zero).

    >>> unit(np.array([3.0, 4.0]))
    array([0.6, 0.8])
    """
    return v / np.linalg.norm(v)
