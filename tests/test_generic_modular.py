"""The exact rank mod p: the draws eliminated together (one stacked elimination) and one by one agree."""

from __future__ import annotations

import numpy as np
import pytest
from modular_reference import constraint_system, rank_mod_p
from random_mechanisms import random_body_bar

import mobilitylab.analysis.generic as G
from mobilitylab.core.model import Joint, Mechanism

P = G.PRIME


def _grid(N: int, seed: int, kinds: tuple = ("S", "P", "R"), probs: tuple = (0.4, 0.3, 0.3)) -> Mechanism:
    rng = np.random.default_rng(seed)
    name = lambda i, j: f"b{i}_{j}"  # noqa: E731
    pairs = ([((i, j), (i + 1, j)) for i in range(N - 1) for j in range(N)]
             + [((i, j), (i, j + 1)) for i in range(N) for j in range(N - 1)])
    chosen = rng.choice(list(kinds), size=len(pairs), p=list(probs))
    return Mechanism([Joint(str(k), (name(*a), name(*b))) for (a, b), k in zip(pairs, chosen)], ground=name(0, 0))


@pytest.mark.parametrize("seed, kinds", [(0, ("S", "P", "R")), (1, ("S", "P", "R")), (2, ("S",)), (3, ("S",))])
def test_stacked_draws_give_each_draw_its_own_rank_and_null_vectors(seed, kinds):
    m = _grid(4, seed, kinds, [1 / len(kinds)] * len(kinds))      # ball joints only: the grid moves
    order = G._elimination_order(m)
    rng = np.random.default_rng(seed)
    draws = [G._constraint_rows(m, rng)[0] for _ in range(3)]
    rank, X = G._frontal(m, draws, order, 2, rng)
    assert X.shape == (3, m.D * len(order), 2)
    for k, Ws in enumerate(draws):
        A = constraint_system(m, Ws, order)
        assert rank == rank_mod_p(A) == G._frontal(m, [Ws], order, 0, rng)[0]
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
    assert G._frontal(m, [good], order, 0, rng)[0] == rank_mod_p(constraint_system(m, good, order))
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
        assert len(pcols) == rank_mod_p(A[k])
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
        A = constraint_system(m, Ws, order)
        assert rank == rank_mod_p(A)
        assert not G._matmul_mod(A, X[k]).any()


def test_matmul_mod_of_stacks_and_of_long_sums():
    rng = np.random.default_rng(9)
    A = rng.integers(0, P, size=(2, 3, 5000), dtype=np.int64)   # more than one 4096-term partial sum
    B = rng.integers(0, P, size=(2, 5000, 2), dtype=np.int64)
    out = G._matmul_mod(A, B)
    assert out.dtype == np.int64 and out.shape == (2, 3, 2)      # exact integers mod p
    for k in range(2):
        want = [[sum(int(a) * int(b) for a, b in zip(A[k, i], B[k, :, j])) % P for j in range(2)]
                for i in range(3)]
        assert out[k].tolist() == want
        assert G._matmul_mod(A[k], B[k]).tolist() == want


# --------------------------------------------------------------------------- the constraint rows of one joint
def _check_annihilator(S: np.ndarray, W: np.ndarray, rank: int) -> None:
    """``W`` spans ``{w : S w = 0}`` mod p (plain Python): ``D - rank S`` rows, each solving S, independent."""
    f, D = S.shape
    assert rank == rank_mod_p(S)
    assert W.dtype == np.int64 and W.shape == (D - rank, D)
    assert all(sum(int(a) * int(b) for a, b in zip(w, s)) % P == 0 for w in W for s in S)
    assert rank_mod_p(W) == D - rank


def test_annihilator_of_one_joint_by_hand():
    # S = (2, 4, 6): reduced (1, 2, 3), pivot column 0; the free columns 1, 2 give (-2, 1, 0), (-3, 0, 1)
    W, rank = G._annihilator(np.array([[2, 4, 6]], np.int64))
    assert rank == 1 and W.tolist() == [[P - 2, 1, 0], [P - 3, 0, 1]]
    W, rank = G._annihilator(np.array([[0, 0, 2]], np.int64))      # pivot in the last column
    assert rank == 1 and W.tolist() == [[1, 0, 0], [0, 1, 0]]
    W, rank = G._annihilator(np.array([[1, 2, 3], [2, 4, 6]], np.int64))   # two twists, one freedom
    assert rank == 1 and W.tolist() == [[P - 2, 1, 0], [P - 3, 0, 1]]
    W, rank = G._annihilator(np.array([[1, 0, 5], [0, 1, 7]], np.int64))
    assert rank == 2 and W.tolist() == [[P - 5, P - 7, 1]]


# joints of one batch (f = 2, D = 6): generic ones, one whose first row is zero in the first joint's pivot
# column (its second pivot is not zero), one of rank 1 (its second row a multiple of the first)
_GOOD = [[2, 1, 0, 3, 0, 5], [0, 4, 1, 0, 2, 0]]
_ZERO_FIRST_PIVOT = [[0, 3, 1, 0, 0, 1], [5, 1, 0, 0, 1, 2]]
_RANK_ONE = [[1, 2, 3, 4, 5, 6], [2, 4, 6, 8, 10, 12]]
_OTHER = [[7, 0, 0, 1, 1, 0], [3, 5, 0, 0, 0, 9]]


@pytest.mark.parametrize("batch, ranks", [
    ([_GOOD, _ZERO_FIRST_PIVOT, _RANK_ONE, _OTHER], [2, 2, 1, 2]),   # zero pivots: those joints alone
    ([_RANK_ONE, _GOOD, _ZERO_FIRST_PIVOT], [1, 2, 2]),              # the first joint has no second pivot: all alone
    ([_GOOD, _OTHER], [2, 2])])                                      # no zero pivot: the batch
def test_annihilators_of_a_batch_with_zero_pivots_span_each_null_space(batch, ranks):
    S = np.array(batch, np.int64)
    before = S.copy()
    Ws, got = G._annihilators(S)
    assert got.tolist() == ranks and len(Ws) == len(batch)
    assert np.array_equal(S, before)                                 # the batch is not changed
    for Sk, W, rank in zip(S, Ws, ranks):
        _check_annihilator(Sk, W, rank)


_KINDS = [("spatial", k, f) for k, f in (("R", 1), ("H", 1), ("C", 2), ("P", 1), ("U", 2), ("S", 3), ("E", 3),
                                         ("twists", 4))]
_KINDS += [("planar", k, f) for k, f in (("R", 1), ("slot", 2), ("P", 1), ("twists", 2))]
_KINDS += [("spherical", k, f) for k, f in (("R", 1), ("twists", 2))]


def _dot(a, b) -> int:
    return sum(int(x) * int(y) for x, y in zip(a, b)) % P


@pytest.mark.parametrize("motion, kind, f", _KINDS)
def test_random_twist_bases_have_their_type_s_shape_and_structure(motion, kind, f):
    D = {"spatial": 6, "planar": 3, "spherical": 3}[motion]
    S = G._random_twists(motion, kind, f, 3, np.random.default_rng(3))
    assert S.dtype == np.int64 and S.shape == (3, f, D)              # exact integers mod p, f twists each
    assert 0 <= S.min() and S.max() < P
    recip = lambda s, t: (_dot(s[:3], t[3:]) + _dot(s[3:], t[:3])) % P  # noqa: E731 (twice u.m for s = t)
    for T in S:
        assert rank_mod_p(T) == f
        if motion == "spatial" and kind in ("R", "C", "U", "S"):     # lines (u, p x u): u . m = 0
            assert all(recip(t, t) == 0 for t in T[:1 if kind == "C" else f])
        if kind == "H":
            assert recip(T[0], T[0]) != 0                            # (u, p x u + h u): a pitch
        if kind == "C":
            assert T[1, :3].tolist() == [0, 0, 0] and T[1, 3:].tolist() == T[0, :3].tolist()
        if kind in ("U", "S"):                                       # axes through one point meet
            assert all(recip(T[i], T[j]) == 0 for i in range(f) for j in range(i))
        if kind == "S":
            assert T[:, :3].tolist() == np.eye(3, dtype=int).tolist()
        if kind == "E":                                             # (n, 0), (0, n x a), (0, n x b)
            assert T[0, 3:].tolist() == [0, 0, 0] and not T[1:, :3].any()
            assert _dot(T[0, :3], T[1, 3:]) == _dot(T[0, :3], T[2, 3:]) == 0
        if motion == "spatial" and kind == "P":
            assert T[0, :3].tolist() == [0, 0, 0]
        if motion == "planar" and kind in ("R", "slot", "P"):        # R: (1, y, -x); slot adds (0, a); P: (0, a)
            assert [int(t[0]) for t in T] == ([0] if kind == "P" else [1, 0][:f])
    Ws, ranks = G._annihilators(S)
    assert ranks.tolist() == [f] * 3
    for T, W in zip(S, Ws):
        _check_annihilator(T, W, f)
        alone, rank = G._annihilator(T)                             # the zero-pivot path on the same draw
        assert rank == f and rank_mod_p(np.vstack([W, alone])) == D - f   # one null space


# --------------------------------------------------------------------------- modular_generic's bookkeeping
WEDGE = Mechanism([Joint("P", ("g", "w1")), Joint("P", ("w1", "w2")), Joint("P", ("w2", "g"))], motion="planar")


def test_a_draw_that_loses_a_joint_freedom_counts_the_lost_rate(monkeypatch):
    # a U joint drawn with its two axes equal (rank 1, one rate lost): the body's constraint rows are then 5,
    # and the full system (body twist 6 + rates 2) has rank 5 + 2 - 1 = 6, so F = 6 + 2 - 6 = 2 (a spin and an
    # idle pair of rates): the generic answer of a U joint, F = 2, rank 4
    real = G._random_twists

    def equal_axes(motion, kind, f, count, rng):
        S = real(motion, kind, f, count, rng)
        if kind == "U":
            S[:, 1] = S[:, 0]
        return S

    monkeypatch.setattr(G, "_random_twists", equal_axes)
    g = G.modular_generic(Mechanism([Joint("U", ("g", "b"))]))
    assert (g.mobility, g.rank, g.constraints, g.redundant) == (2, 4, 4, 0)


def test_one_draw_has_its_own_error_bound_by_hand():
    # one lines joint of two lines between two bodies, one draw: R = 2 rows, n = 2, D = 6:
    # 2R/p + n^2/2 (2(R + D)/p + 1/p^2) = 4/p + 2 (16/p + 1/p^2) = 36/p + 2/p^2
    m = Mechanism([Joint("lines", ("a", "b"), lines=[[[0, 0, 0], [1, 0, 0]], [[0, 1, 0], [0, 0, 1]]])])
    g = G.modular_generic(m, draws=1)
    assert g.mobility == 4 and g.rank == 2
    assert g.error_bound == pytest.approx(36 / P + 2 / P ** 2, rel=1e-12)


def test_a_free_joint_adds_no_constraint_to_the_exact_rank():
    # planar loop P, P and a free joint (three twists, 3 - 3 = 0 constraints): Grübler 3 (3 - 1 - 3) + 5 = 2,
    # no redundancy, 2 + 2 + 0 = 4 constraints
    m = Mechanism([Joint("P", ("g", "a")), Joint("P", ("a", "b")),
                   Joint("twists", ("b", "g"), twists=[[1, 0, 0], [0, 1, 0], [0, 0, 1]])], motion="planar")
    g = G.modular_generic(m)
    assert (g.mobility, g.rank, g.constraints, g.redundant) == (2, 4, 4, 0)


@pytest.mark.parametrize("motion, f, mobility", [("spherical", 2, 1), ("spatial", 5, 1), ("spatial", 4, 0)])
def test_twists_joints_in_the_exact_rank(motion, f, mobility):
    # a loop of a twists joint (f twists) and two revolutes: D (3 - 1 - 3) + f + 2, no redundancy
    D = 6 if motion == "spatial" else 3
    twists = np.eye(D)[:f].tolist()
    m = Mechanism([Joint("twists", ("g", "a"), twists=twists), Joint("R", ("a", "b")), Joint("R", ("b", "g"))],
                  motion=motion)
    g = G.modular_generic(m)
    assert g.mobility == mobility == -D + f + 2
    assert g.redundant == 0 and g.rank == 2 * D - mobility


def test_front_work_of_one_body_and_of_a_band_that_must_not_shrink():
    # one body (D = 3): one front of 3 columns and 3 rows: 3 * 9 multiply-adds, 9 numbers
    assert G._front_work(Mechanism([Joint("P", ("g", "b"))], motion="planar"), ["b"]) == (27.0, 9)
    # x0 reaches x2, x1 only itself: the fronts span 3, 2 (x2 still reached), 1 bodies:
    # 3 (9^2 + 6^2 + 3^2) = 378 multiply-adds, largest 81 numbers
    m = Mechanism([Joint("P", ("g", "x1")), Joint("P", ("x0", "x1")), Joint("P", ("x0", "x2")),
                   Joint("P", ("x2", "g"))], motion="planar")
    assert G._front_work(m, ["x0", "x1", "x2"]) == (378.0, 81)


def test_largest_front_at_and_just_above_its_limit(monkeypatch):
    assert G._front_work(WEDGE, G._elimination_order(WEDGE))[1] == 36
    monkeypatch.setattr(G, "MAX_FRONT_ENTRIES", 36)                 # at the limit: the exact rank
    assert G.modular_generic(WEDGE).mobility == 1
    monkeypatch.setattr(G, "MAX_FRONT_ENTRIES", 35)
    with pytest.raises(G.MechanismError, match=r"largest front 3\.6e\+01 numbers \(limit 4e\+01\)"):
        G.modular_generic(WEDGE)


def test_a_front_larger_than_estimated_is_refused_with_its_width(monkeypatch):
    monkeypatch.setattr(G, "_front_work", lambda m, order: (0.0, 0))   # the estimate lets it through
    monkeypatch.setattr(G, "MAX_FRONT_ENTRIES", 10)
    msg = ("the exact generic rank is too large to compute here (the elimination front reaches 2 bodies; "
           "limit 10 numbers)")
    with pytest.raises(G.MechanismError) as err:
        G.modular_generic(WEDGE)
    assert str(err.value) == msg


def test_the_seed_names_the_realisation(monkeypatch):
    drawn = []
    real = G._constraint_rows

    def spy(m, rng):
        out = real(m, rng)
        drawn.append(out[0])
        return out

    monkeypatch.setattr(G, "_constraint_rows", spy)

    def rows(call):
        drawn.clear()
        call()
        assert len(drawn) == G.DRAWS
        return [W.tolist() for Ws in drawn for W in Ws]

    seed0 = rows(lambda: G.modular_generic(WEDGE, seed=0))
    seed3 = rows(lambda: G.modular_generic(WEDGE, seed=3))
    assert seed0 != seed3                                            # another seed, another realisation
    assert rows(lambda: G.modular_generic(WEDGE)) == seed0           # the default is seed 0, run after run
    assert rows(lambda: G.modular_generic(WEDGE, seed=3)) == seed3
    assert rows(lambda: G.generic_mobility(WEDGE)) == seed0          # generic_mobility passes its seed on
    assert rows(lambda: G.generic_mobility(WEDGE, seed=3)) == seed3
