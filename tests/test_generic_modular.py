"""The exact rank mod p: the draws eliminated together (one stacked elimination) and one by one agree."""

from __future__ import annotations

import numpy as np
import pytest
from random_mechanisms import random_body_bar

import mobilitylab.analysis.generic as G
from mobilitylab.core.model import Joint, Mechanism

P = G.PRIME


def _rank_mod_p(M: np.ndarray) -> int:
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


def _grid(N: int, seed: int, kinds: tuple = ("S", "P", "R"), probs: tuple = (0.4, 0.3, 0.3)) -> Mechanism:
    rng = np.random.default_rng(seed)
    name = lambda i, j: f"b{i}_{j}"  # noqa: E731
    pairs = ([((i, j), (i + 1, j)) for i in range(N - 1) for j in range(N)]
             + [((i, j), (i, j + 1)) for i in range(N) for j in range(N - 1)])
    chosen = rng.choice(list(kinds), size=len(pairs), p=list(probs))
    return Mechanism([Joint(str(k), (name(*a), name(*b))) for (a, b), k in zip(pairs, chosen)], ground=name(0, 0))


def _system(m: Mechanism, Ws: list[np.ndarray], order: list[str]) -> np.ndarray:
    """The whole system ``W_j (t_b - t_a) = 0`` (columns: the bodies of ``order``, D each)."""
    D, pos = m.D, {b: k for k, b in enumerate(order)}
    out = []
    for pair, W in zip(m.pairs, Ws):
        for w in W:
            row = np.zeros(D * len(order), np.int64)
            for sign, body in ((-1, pair.a), (1, pair.b)):
                if body in pos:
                    k = pos[body]
                    row[D * k:D * (k + 1)] = (row[D * k:D * (k + 1)] + sign * w) % P
            out.append(row)
    return np.array(out, np.int64).reshape(len(out), D * len(order))


@pytest.mark.parametrize("seed, kinds", [(0, ("S", "P", "R")), (1, ("S", "P", "R")), (2, ("S",)), (3, ("S",))])
def test_stacked_draws_give_each_draw_its_own_rank_and_null_vectors(seed, kinds):
    m = _grid(4, seed, kinds, [1 / len(kinds)] * len(kinds))      # ball joints only: the grid moves
    order = G._elimination_order(m)
    rng = np.random.default_rng(seed)
    draws = [G._constraint_rows(m, rng)[0] for _ in range(3)]
    rank, X = G._frontal(m, draws, order, 2, rng)
    assert X.shape == (3, m.D * len(order), 2)
    for k, Ws in enumerate(draws):
        A = _system(m, Ws, order)
        assert rank == _rank_mod_p(A) == G._frontal(m, [Ws], order, 0, rng)[0]
        assert not G._matmul_mod(A, X[k]).any()               # both null vectors solve the draw's system
    assert X.any() == (rank < m.D * len(order))                  # nonzero exactly when the system has a null space


def test_draws_that_need_different_pivots_are_eliminated_one_by_one():
    m = _grid(3, 1, kinds=("S",), probs=(1.0,))
    order = G._elimination_order(m)
    rng = np.random.default_rng(5)
    good = G._constraint_rows(m, rng)[0]
    bad = [np.zeros_like(W) for W in good]        # a draw whose rows all vanish: rank 0
    with pytest.raises(G._Diverged):
        G._frontal(m, [good, bad], order, 2, rng)
    assert G._frontal(m, [bad], order, 0, rng)[0] == 0
    assert G._frontal(m, [good], order, 0, rng)[0] == _rank_mod_p(_system(m, good, order))
    short = [W[:1] for W in good]                  # one row per pair: the draws' shapes differ
    with pytest.raises(G._Diverged, match="pair 0"):
        G._frontal(m, [good, short], order, 0, rng)


def test_stacked_gauss_jordan_matches_each_matrix_alone():
    rng = np.random.default_rng(2)
    A = rng.integers(0, P, size=(3, 7, 9), dtype=np.int64)
    A[:, 2] = 0                                    # a common zero row
    A[:, :, 1] = (2 * A[:, :, 0]) % P              # a dependent column: not a pivot in either
    R, pcols, prows = G._gauss_jordan(A, 9)
    for k in range(3):
        Rk, ck, rk = G._gauss_jordan(A[k], 9)
        assert (ck, rk) == (pcols, prows) and np.array_equal(Rk, R[k])
        assert len(pcols) == _rank_mod_p(A[k])
    B = A.copy()
    B[1, :, 0] = 0                                 # column 0: a pivot in two matrices, none in the third
    with pytest.raises(G._Diverged, match="column 0"):
        G._gauss_jordan(B, 9)
    C = np.array([[[1, 5], [0, 3]], [[0, 2], [4, 1]]], np.int64)   # no row is nonzero in both at column 0
    with pytest.raises(G._Diverged):
        G._gauss_jordan(C, 2)
    D = np.array([[[0, 5], [2, 3]], [[4, 2], [3, 1]]], np.int64)   # the first candidate is zero in one: skip it
    RD, pc, pr = G._gauss_jordan(D, 2)
    assert (pc, pr) == ([0, 1], [1, 0])
    for k in range(2):
        assert RD[k].tolist() == [[0, 1], [1, 0]]                 # row 1 holds the pivot of column 0


@pytest.mark.parametrize("seed", range(3))
def test_the_fall_back_gives_the_stacked_answer(monkeypatch, seed):
    m = _grid(5, seed)
    stacked = G.modular_generic(m, seed=seed)
    real = G._gauss_jordan

    def refuse_stacks(M, ncols, **kw):
        if M.ndim == 3 and M.shape[0] > 1:
            raise G._Diverged("forced")
        return real(M, ncols, **kw)

    monkeypatch.setattr(G, "_gauss_jordan", refuse_stacks)
    alone = G.modular_generic(m, seed=seed)
    assert (alone.mobility, alone.rank, alone.rigid_subsystems, alone.immobile) == (
        stacked.mobility, stacked.rank, stacked.rigid_subsystems, stacked.immobile)


def test_a_stack_beyond_the_memory_limit_is_eliminated_one_draw_at_a_time(monkeypatch):
    m = _grid(5, 0)
    order = G._elimination_order(m)
    rng = np.random.default_rng(0)
    draws = [G._constraint_rows(m, rng)[0] for _ in range(2)]
    sizes = []
    real = G._gauss_jordan
    monkeypatch.setattr(G, "_gauss_jordan",
                        lambda M, ncols, **kw: sizes.append(M.shape[1] * M.shape[2]) or real(M, ncols, **kw))
    alone = G._frontal(m, draws[:1], order, 0, rng)[0]
    monkeypatch.setattr(G, "MAX_FRONT_ENTRIES", max(sizes))     # one draw fits, two together do not
    with pytest.raises(G._Diverged, match="too large"):
        G._frontal(m, draws, order, 0, rng)
    assert G._frontal(m, draws[:1], order, 0, rng)[0] == G._frontal(m, draws[1:], order, 0, rng)[0] == alone
    monkeypatch.setattr(G, "MAX_FRONT_ENTRIES", max(sizes) - 1)  # one draw does not fit either
    with pytest.raises(G._TooLarge):
        G._frontal(m, draws[:1], order, 0, rng)


@pytest.mark.parametrize("motion", ["spatial", "planar"])
@pytest.mark.parametrize("seed", range(6))
def test_stacked_rank_equals_the_reference_rank_on_random_mechanisms(motion, seed):
    rng = np.random.default_rng(40 + seed)
    m = random_body_bar(rng, int(rng.integers(3, 8)), extra=int(rng.integers(0, 8)), motion=motion)
    order = G._elimination_order(m)
    draws = [G._constraint_rows(m, rng)[0] for _ in range(2)]
    rank, X = G._frontal(m, draws, order, 2, rng)
    for k, Ws in enumerate(draws):
        A = _system(m, Ws, order)
        assert rank == _rank_mod_p(A)
        assert not G._matmul_mod(A, X[k]).any()


def test_matmul_mod_of_stacks_and_of_long_sums():
    rng = np.random.default_rng(9)
    A = rng.integers(0, P, size=(2, 3, 5000), dtype=np.int64)   # more than one 4096-term partial sum
    B = rng.integers(0, P, size=(2, 5000, 2), dtype=np.int64)
    out = G._matmul_mod(A, B)
    for k in range(2):
        want = [[sum(int(a) * int(b) for a, b in zip(A[k, i], B[k, :, j])) % P for j in range(2)]
                for i in range(3)]
        assert out[k].tolist() == want
        assert G._matmul_mod(A[k], B[k]).tolist() == want
