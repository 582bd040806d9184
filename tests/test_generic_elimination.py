"""The exact rank mod p, piece by piece: ``_mulmod``, ``_gauss_jordan``, ``_constraint_rows``, ``_frontal``
and ``_elimination_order`` on small hand-made systems whose rank, pivots, front sizes and null vectors are
stated here or computed by a plain Python Gauss elimination mod p."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from modular_reference import constraint_system, rank_mod_p, solves

import mobilitylab.analysis.generic as G
from mobilitylab.core.model import Joint, Mechanism

P = G.PRIME


# --------------------------------------------------------------------------- _mulmod
def test_mulmod_takes_unsigned_residues_and_returns_int64():
    a = np.array([P - 1, 3, 0], np.uint64)
    b = np.array([P - 1, P - 2, 7], np.uint64)
    out = G._mulmod(a, b)
    assert out.dtype == np.int64
    assert out.tolist() == [1, P - 6, 0]                  # (-1)(-1), 3 (-2), 0
    assert G._mulmod(np.array([P - 1]), b[:1]).tolist() == [1]
    assert G._mulmod(a[:1], np.array([P - 1])).tolist() == [1]


def test_mulmod_of_numpy_scalars_raises_no_overflow_even_under_a_strict_caller():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with np.errstate(over="raise"):
            got = G._mulmod(np.int64(P - 1), np.int64(P - 1))
            big = G._mulmod(np.int64(P - 2), np.int64(P - 3))
    assert int(got) == 1 and int(big) == 6                 # (-2)(-3)


# --------------------------------------------------------------------------- _gauss_jordan
def test_gauss_jordan_copies_by_default_and_reduces_the_input_itself_in_place():
    M = np.array([[1, 2], [3, 4]], np.int64)
    R, pcols, prows = G._gauss_jordan(M, 2)
    assert (R.tolist(), pcols, prows) == ([[1, 0], [0, 1]], [0, 1], [0, 1])
    assert M.tolist() == [[1, 2], [3, 4]]                  # the input is untouched
    G._gauss_jordan(M, 2, inplace=True)
    assert M.tolist() == [[1, 0], [0, 1]]                  # the input is the reduced matrix
    S = np.array([[[1, 2], [3, 4]], [[2, 0], [0, 5]]], np.int64)
    RS, _, _ = G._gauss_jordan(S, 2)
    assert RS.tolist() == [[[1, 0], [0, 1]]] * 2 and S[1].tolist() == [[2, 0], [0, 5]]
    G._gauss_jordan(S, 2, inplace=True)
    assert S.tolist() == [[[1, 0], [0, 1]]] * 2


def test_gauss_jordan_of_a_stack_of_one_row_matrices():
    S = np.array([[[2, 4]], [[3, 1]]], np.int64)
    R, pcols, prows = G._gauss_jordan(S, 2)
    assert (pcols, prows) == ([0], [0])
    assert R[0].tolist() == [[1, 2]] and R[1, 0, 0] == 1 and (3 * int(R[1, 0, 1])) % P == 1
    with pytest.raises(G._Diverged, match="column 0"):      # a pivot in the first matrix only
        G._gauss_jordan(np.array([[[1, 2]], [[0, 3]]], np.int64), 2)
    with pytest.raises(G._Diverged, match="column 0"):
        G._gauss_jordan(np.array([[[0, 5]], [[7, 0]]], np.int64), 2)


def test_stacked_pivot_row_is_updated_where_any_matrix_has_a_nonzero():
    # the pivot row of column 0 is [1, 0, 0] in the first matrix, [1, 0, 5] in the second
    S = np.array([[[1, 0, 0], [1, 1, 1]], [[1, 0, 5], [1, 1, 1]]], np.int64)
    R, pcols, prows = G._gauss_jordan(S, 2)
    assert (pcols, prows) == ([0, 1], [0, 1])
    assert R[0].tolist() == [[1, 0, 0], [0, 1, 1]]
    assert R[1].tolist() == [[1, 0, 5], [0, 1, P - 4]]     # 1 - 5
    for k in range(2):                                      # each matrix alone agrees
        assert G._gauss_jordan(S[k], 2)[0].tolist() == R[k].tolist()


# --------------------------------------------------------------------------- _constraint_rows
class _Recording:
    """A generator that records the range of every draw (numpy's rules: ``integers(h)`` is ``[0, h)``)."""

    def __init__(self, seed: int) -> None:
        self.g, self.ranges = np.random.default_rng(seed), set()

    def integers(self, low, high=None, size=None, dtype=np.int64):
        if high is None:
            low, high = 0, low
        self.ranges.add((int(low), int(high)))
        return self.g.integers(low, high, size=size, dtype=dtype)


class _Origin:
    """A degenerate realisation: every random number is 0 (all points at the origin, zero directions)."""

    def integers(self, low, high=None, size=None, dtype=np.int64):
        return np.zeros(size, dtype)


def _spatial_with_lines() -> Mechanism:
    return Mechanism([Joint("R", ("g", "a")),
                      Joint("lines", ("a", "b"), lines=[((0, 0, 0), (1, 0, 0)), ((0, 1, 0), (0, 0, 1))]),
                      Joint("S", ("b", "g"))], ground="g")


def test_constraint_rows_count_d_per_pair_and_one_per_line():
    m = _spatial_with_lines()
    Ws, rows, lost = G._constraint_rows(m, np.random.default_rng(3))
    assert [W.shape for W in Ws] == [(5, 6), (2, 6), (3, 6)]
    assert rows == 6 + 2 + 6 and lost == 0


def test_a_degenerate_realisation_reports_the_lost_freedoms_of_all_pairs():
    # at the origin a planar P joint has the zero twist (rank 0: 1 freedom lost), an R joint (1, 0, 0) keeps its
    m = Mechanism([Joint("P", ("g", "a")), Joint("R", ("a", "b")), Joint("R", ("b", "g"))], motion="planar",
                  ground="g")
    Ws, rows, lost = G._constraint_rows(m, _Origin())
    assert lost == 1 and rows == 9
    assert [W.shape[0] for W in Ws] == [3, 2, 2]            # the zero twist is annihilated by everything


def test_every_random_number_is_drawn_from_the_whole_field():
    rng = _Recording(4)
    m = _spatial_with_lines()
    Ws, _, _ = G._constraint_rows(m, rng)
    order = G._elimination_order(m)
    rank, X = G._frontal(m, [Ws], order, 2, rng)
    assert rng.ranges == {(0, P)}                            # uniform on [0, p): the Schwartz-Zippel premise
    assert rank == rank_mod_p(constraint_system(m, Ws, order)) and solves(constraint_system(m, Ws, order), X[0])


# --------------------------------------------------------------------------- _frontal
def _two_on_ground() -> Mechanism:
    """Bodies a and b, each on the ground by a spatial R joint: 5 rows each, fronts of 5 x 6 numbers."""
    return Mechanism([Joint("R", ("g", "a")), Joint("R", ("g", "b"))], ground="g")


def test_a_front_exactly_at_the_memory_limit_is_eliminated(monkeypatch):
    m = _two_on_ground()
    rng = np.random.default_rng(1)
    draws = [G._constraint_rows(m, rng)[0] for _ in range(2)]
    monkeypatch.setattr(G, "MAX_FRONT_ENTRIES", 30)         # 5 rows x 6 columns, body by body
    rank, X = G._frontal(m, draws[:1], ["a", "b"], 0, rng)
    assert rank == 10 == rank_mod_p(constraint_system(m, draws[0], ["a", "b"]))
    with pytest.raises(G._Diverged, match=r"^the stacked front is too large$"):   # 2 x 30 > 30
        G._frontal(m, draws, ["a", "b"], 0, rng)
    monkeypatch.setattr(G, "MAX_FRONT_ENTRIES", 60)
    assert G._frontal(m, draws, ["a", "b"], 0, rng)[0] == 10
    monkeypatch.setattr(G, "MAX_FRONT_ENTRIES", 29)
    with pytest.raises(G._TooLarge, match=r"^the elimination front reaches 1 bodies$"):
        G._frontal(m, draws[:1], ["a", "b"], 0, rng)


def test_a_body_without_rows_gives_an_empty_step_and_the_rest_is_still_eliminated(monkeypatch):
    # planar: a on the ground (R, 2 rows), c joined to a by a joint of all 3 freedoms (no rows), b on the ground
    m = Mechanism([Joint("R", ("g", "a")), Joint("twists", ("a", "c"), twists=[[1, 0, 0], [0, 1, 0], [0, 0, 1]]),
                   Joint("R", ("b", "g"))], motion="planar", ground="g")
    order = ["a", "c", "b"]
    rng = np.random.default_rng(2)
    Ws = G._constraint_rows(m, rng)[0]
    assert [W.shape[0] for W in Ws] == [2, 0, 2]
    monkeypatch.setattr(G, "MAX_FRONT_ENTRIES", 6)          # every front: 2 rows x 3 columns (or empty)
    rank, X = G._frontal(m, [Ws], order, 3, rng)
    A = constraint_system(m, Ws, order)
    assert rank == 4 == rank_mod_p(A)
    assert X.shape == (1, 9, 3) and solves(A, X[0]) and rank_mod_p(X[0].T) == 3
    monkeypatch.setattr(G, "MAX_FRONT_ENTRIES", 5)
    with pytest.raises(G._TooLarge):
        G._frontal(m, [Ws], order, 0, rng)


def _carried_nine_rows() -> tuple[Mechanism, list[np.ndarray]]:
    """Spatial, order [a, b]: a fixed by 6 identity rows, 9 rows of rank 1 joining a to b, 24 rows on b.

    Front of a: 15 rows x 12 columns = 180; the identity rows are a's pivots, so the 9 rows (-w, w)
    come out as (0, w): 9 rows carried on 6 columns (exactly 1 + ROW_SLACK times as many: kept as they
    are).  Front of b: 9 + 24 = 33 rows x 6 columns = 198.
    """
    m = Mechanism([Joint("R", ("g", "a")), Joint("R", ("a", "b")), Joint("R", ("b", "g"))], ground="g")
    rng = np.random.default_rng(7)
    w = rng.integers(1, 1000, size=6)
    W2 = np.array([(k + 1) * w for k in range(9)], np.int64) % P
    W3 = rng.integers(0, P, size=(24, 6), dtype=np.int64)
    return m, [np.eye(6, dtype=np.int64), W2, W3]


def test_carried_rows_at_the_slack_limit_are_kept_and_the_fronts_have_their_stated_sizes(monkeypatch):
    m, Ws = _carried_nine_rows()
    order = ["a", "b"]
    rng = np.random.default_rng(8)
    A = constraint_system(m, Ws, order)
    monkeypatch.setattr(G, "MAX_FRONT_ENTRIES", 198)
    rank, X = G._frontal(m, [Ws], order, 1, rng)
    assert rank == 12 == rank_mod_p(A) and X.shape == (1, 12, 1)
    monkeypatch.setattr(G, "MAX_FRONT_ENTRIES", 197)        # the front of b, with all 9 carried rows, is too big
    with pytest.raises(G._TooLarge, match="reaches 1 bodies"):
        G._frontal(m, [Ws], order, 0, rng)


def test_constraint_rows_are_taken_mod_p_whatever_their_representatives():
    # rows written with p (= 0) and negatives: the residues are [0, 1, 0] and [p - 1, 0, 1] on body a
    m = Mechanism([Joint("R", ("g", "a"))], motion="planar", ground="g")
    W = np.array([[P, 1, 0], [-1, 0, 1 + P]], np.int64)
    rng = np.random.default_rng(0)
    rank, X = G._frontal(m, [[W]], ["a"], 2, rng)
    assert rank == 2
    A = [[0, 1, 0], [P - 1, 0, 1]]
    assert rank_mod_p(A) == 2 and solves(A, X[0]) and X[0].any()


def test_null_vectors_none_one_or_several_of_exact_integers_spanning_the_null_space():
    m = _two_on_ground()
    rng = np.random.default_rng(5)
    Ws = G._constraint_rows(m, rng)[0]
    A = constraint_system(m, Ws, ["a", "b"])                          # 10 rows, 12 columns: a 2-dimensional null space
    rank, X = G._frontal(m, [Ws], ["a", "b"], 0, rng)
    assert rank == 10 and X is None
    rank, X = G._frontal(m, [Ws], ["a", "b"], 1, rng)
    assert X.shape == (1, 12, 1) and X.dtype == np.int64 and X.any() and solves(A, X[0])
    rank, X = G._frontal(m, [Ws, Ws], ["a", "b"], 2, rng)
    assert X.shape == (2, 12, 2) and X.dtype == np.int64
    for k in range(2):
        assert solves(A, X[k]) and rank_mod_p(X[k].T) == 2       # two independent null vectors per draw
    assert not np.array_equal(X[0], X[1])                    # each draw its own random null vectors


# --------------------------------------------------------------------------- _elimination_order
def test_elimination_order_starts_at_the_body_farthest_from_the_ground():
    chain = Mechanism([Joint("R", ("g", "a")), Joint("R", ("a", "b")), Joint("R", ("b", "c"))], motion="planar",
                      ground="g")
    assert G._elimination_order(chain) == ["c", "b", "a"]
    lollipop = Mechanism([Joint("R", ("g", "a")), Joint("R", ("a", "b")), Joint("R", ("a", "d")),
                          Joint("R", ("d", "e"))], motion="planar", ground="g")
    assert G._elimination_order(lollipop) == ["e", "d", "a", "b"]
