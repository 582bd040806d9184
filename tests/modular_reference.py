"""Plain-Python references for the exact rank mod p of ``analysis/generic.py`` (shared by its tests)."""

from __future__ import annotations

import numpy as np

import mobilitylab.analysis.generic as G
from mobilitylab.core.model import Mechanism

P = G.PRIME


def rank_mod_p(M) -> int:
    """Rank of an integer matrix mod p by plain Python Gauss elimination (the reference)."""
    rows = [[int(x) % P for x in r] for r in M]
    rank, ncols = 0, len(rows[0]) if rows else 0
    for c in range(ncols):
        piv = next((i for i in range(rank, len(rows)) if rows[i][c]), None)
        if piv is None:
            continue
        rows[rank], rows[piv] = rows[piv], rows[rank]
        inv = pow(rows[rank][c], -1, P)
        rows[rank] = [x * inv % P for x in rows[rank]]
        for i in range(len(rows)):
            if i != rank and rows[i][c]:
                f = rows[i][c]
                rows[i] = [(x - f * y) % P for x, y in zip(rows[i], rows[rank])]
        rank += 1
    return rank


def constraint_system(m: Mechanism, Ws, order: list[str]) -> np.ndarray:
    """The whole system ``W_j (t_b - t_a) = 0`` mod p (columns: the bodies of ``order``, D each)."""
    D, pos = m.D, {b: k for k, b in enumerate(order)}
    out = []
    for pair, W in zip(m.pairs, Ws):
        for w in np.asarray(W, np.int64):
            row = np.zeros(D * len(order), np.int64)
            for sign, body in ((-1, pair.a), (1, pair.b)):
                if body in pos:
                    k = pos[body]
                    row[D * k:D * (k + 1)] = (row[D * k:D * (k + 1)] + sign * w) % P
            out.append(row)
    return np.array(out, np.int64).reshape(len(out), D * len(order))


def solves(A, X) -> bool:
    """Every column of ``X`` solves ``A x = 0`` mod p (exact Python arithmetic)."""
    rows, cols = np.asarray(A).tolist(), np.asarray(X).T.tolist()
    return all(sum(int(a) * int(x) for a, x in zip(row, col)) % P == 0 for row in rows for col in cols)
