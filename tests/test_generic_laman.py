"""Planar pins shared by several bodies: the (2,3) pebble game on the pins (Laman) against brute force and the
exact rank mod p."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from random_mechanisms import random_connected_pairs

from mobilitylab.analysis.generic import (
    COUNT_ONLY,
    METHOD_LAMAN,
    METHOD_TAY,
    LamanGame,
    _count,
    contract_rigid_subsystems,
    counting_theorem,
    generic_mobility,
    laman_generic,
    modular_generic,
    pin_framework,
)
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism


# --------------------------------------------------------------------------- the (2,3) game against brute force
def laman_rank(n: int, edges: list[tuple[int, int]]) -> int:
    """Greedy rank with the test |E'| <= 2|V'| - 3 on every vertex subset of two or more vertices."""
    chosen: list[tuple[int, int]] = []
    for e in edges:
        trial = chosen + [e]
        if all(sum(1 for a, b in trial if a in s and b in s) <= 2 * len(s) - 3
               for size in range(2, n + 1) for s in map(set, itertools.combinations(range(n), size))):
            chosen = trial
    return len(chosen)


edge_lists = st.integers(2, 7).flatmap(lambda n: st.tuples(st.just(n), st.lists(
    st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda e: e[0] != e[1]), max_size=3 * n)))


@settings(max_examples=80)
@given(edge_lists)
def test_laman_game_rank_and_components_match_brute_force(case):
    n, edges = case
    game = LamanGame(n)
    accepted = [game.add_edge(a, b) for a, b in edges]
    rank = laman_rank(n, edges)
    assert game.accepted == sum(accepted) == rank
    # two vertices share a component exactly when a bar between them would be dependent
    for x, y in itertools.combinations(range(n), 2):
        spanned = laman_rank(n, edges + [(x, y)]) == rank
        assert (game.common(x, y) is not None) == spanned, (x, y)
    for c in game.components():                       # components are maximal and meet in one vertex at most
        assert len(c) >= 2
    comps = [set(c) for c in game.components()]
    assert all(len(a & b) <= 1 for a, b in itertools.combinations(comps, 2))


def test_laman_game_on_known_graphs():
    k4 = LamanGame(4)                                     # K4: one bar too many, rigid
    assert [k4.add_edge(a, b) for a, b in itertools.combinations(range(4), 2)].count(False) == 1
    assert k4.components() == [[0, 1, 2, 3]]
    k33 = LamanGame(6)                                    # K_{3,3}: 9 = 2*6 - 3 bars, generically rigid
    assert all(k33.add_edge(a, b) for a in range(3) for b in range(3, 6))
    assert k33.components() == [[0, 1, 2, 3, 4, 5]]
    square = LamanGame(4)                                 # a 4-cycle: flexible, every bar its own component
    assert all(square.add_edge(a, (a + 1) % 4) for a in range(4))
    assert square.components() == [[0, 1], [0, 3], [1, 2], [2, 3]]
    hinge = LamanGame(5)                                  # two triangles sharing one vertex: a hinge
    for a, b in ((0, 1), (1, 2), (0, 2), (2, 3), (3, 4), (2, 4)):
        assert hinge.add_edge(a, b)
    assert hinge.components() == [[0, 1, 2], [2, 3, 4]] and hinge.common(0, 4) is None
    assert hinge.add_edge(0, 4) and hinge.components() == [[0, 1, 2, 3, 4]]
    assert not hinge.add_edge(1, 3)


# --------------------------------------------------------------------------- mechanisms
def bars_as_bodies(edges: list[tuple[int, int]], extra_bodies: list[list[int]] = (), ground: str | None = None
                   ) -> Mechanism:
    """Every bar (and every extra pin list) one body; every vertex one pin shared by its bodies."""
    bodies = [list(e) for e in edges] + [list(b) for b in extra_bodies]
    at: dict[int, list[str]] = {}
    for k, pins in enumerate(bodies):
        for x in pins:
            at.setdefault(x, []).append(f"bar{k}")
    return Mechanism([Joint("R", tuple(bs), name=f"pin{x}") for x, bs in sorted(at.items()) if len(bs) >= 2],
                     motion="planar", ground=ground)


def triangulated(N: int) -> list[tuple[int, int]]:
    name = lambda i, j: i * N + j  # noqa: E731
    edges = []
    for i in range(N):
        for j in range(N):
            if i + 1 < N:
                edges.append((name(i, j), name(i + 1, j)))
            if j + 1 < N:
                edges.append((name(i, j), name(i, j + 1)))
            if i + 1 < N and j + 1 < N:
                edges.append((name(i, j), name(i + 1, j + 1)))
    return edges


def test_three_bodies_on_one_pin_turn_freely():
    m = Mechanism([Joint("R", ("A", "B", "C"))], motion="planar")
    g = generic_mobility(m)
    assert g.mobility == 2 and g.rigid_subsystems == [] and g.immobile == ["A"]


def test_body_spinning_on_a_shared_pin_for_either_fixed_body():
    # B, A, C share pin 0; A and C also share pin 1: A and C are one rigid body, B spins about pin 0
    joints = [Joint("R", ("B", "A", "C")), Joint("R", ("A", "C"))]
    for ground, immobile in (("A", ["A", "C"]), ("C", ["A", "C"]), ("B", ["B"])):
        g = generic_mobility(Mechanism(joints, motion="planar", ground=ground))
        assert (g.mobility, g.rigid_subsystems, g.immobile, g.method) == (1, [["A", "C"]], immobile, METHOD_LAMAN)
        assert (g.rank, g.constraints, g.redundant) == (5, 6, 1)    # 3 (3 - 1) - 1 independent of 3 pairs x 2


def test_k4_of_bars_is_rigid_with_one_redundant_bar():
    m = bars_as_bodies(list(itertools.combinations(range(4), 2)))
    g = generic_mobility(m)
    assert g.mobility == 0 and g.rigid_subsystems == [m.bodies] and g.immobile == m.bodies
    assert g.redundant == 1             # 16 pin constraints, rank 3 (6 - 1) = 15: the sixth bar (2 V - 3 = 5)


def test_square_grid_of_bars_keeps_its_shear_freedoms():
    # 3 x 3 pins, 12 bars, no diagonals: 2 V - 3 - 12 = 3 shears, and no two bars rigidly joined
    N = 3
    edges = [(i * N + j, i * N + j + 1) for i in range(N) for j in range(N - 1)]
    edges += [(i * N + j, (i + 1) * N + j) for i in range(N - 1) for j in range(N)]
    g = generic_mobility(bars_as_bodies(edges))
    assert g.mobility == 3 and g.rigid_subsystems == [] and g.redundant == 0


def test_triangulated_framework_is_rigid_and_the_body_count_was_not_exact():
    m = bars_as_bodies(triangulated(6))
    g = generic_mobility(m)
    assert g.method == METHOD_LAMAN and g.exact
    assert g.mobility == 0 and g.rigid_subsystems == [m.bodies]
    assert g.redundant == len(triangulated(6)) - (2 * 36 - 3)        # one per bar beyond 2 V - 3
    e = modular_generic(m)
    assert (e.mobility, e.rigid_subsystems) == (g.mobility, g.rigid_subsystems)


def test_a_ternary_body_with_spinning_bars():
    # body T holds pins 0, 1, 2; bar B on pins 0, 1 doubles an edge of T (rigid with it); S0 holds only pin 0,
    # S2 and L only pin 2 (L's other end is no joint): S0, S2 and L turn about their pins
    m = Mechanism([Joint("R", ("S0", "T", "B")), Joint("R", ("T", "B")), Joint("R", ("T", "S2", "L"))],
                  motion="planar", ground="T")
    g = generic_mobility(m)
    assert g.method == METHOD_LAMAN and g.mobility == 3
    assert g.rigid_subsystems == [["T", "B"]] and g.immobile == ["T", "B"]
    e = modular_generic(m)
    assert (e.mobility, e.rigid_subsystems) == (3, [["T", "B"]])


def test_counting_theorem_needs_planar_revolute_pins():
    shared = [Joint("R", ("A", "B", "C")), Joint("R", ("A", "D")), Joint("R", ("D", "C"))]
    assert counting_theorem(Mechanism(shared, motion="planar")) == METHOD_LAMAN
    assert counting_theorem(Mechanism(shared, motion="spherical")) is None
    with_slider = shared[:2] + [Joint("P", ("D", "C"))]
    assert counting_theorem(Mechanism(with_slider, motion="planar")) is None
    unshared = [Joint("R", ("A", "B")), Joint("R", ("B", "C")), Joint("R", ("C", "D")), Joint("R", ("D", "A"))]
    assert counting_theorem(Mechanism(unshared, motion="planar")) == METHOD_TAY
    message = r"^Laman's theorem needs a planar mechanism whose joints are all type 'R'$"
    with pytest.raises(MechanismError, match=message):
        laman_generic(Mechanism(shared, motion="spherical"))
    with pytest.raises(MechanismError, match=message):
        laman_generic(Mechanism(with_slider, motion="planar"))


def test_count_method_uses_the_theorem_and_the_body_count_is_wrong_here():
    m = Mechanism([Joint("R", ("B", "A", "C")), Joint("R", ("A", "C"))], motion="planar", ground="A")
    assert generic_mobility(m, method="count").mobility == 1 == generic_mobility(m, method="count").mobility
    assert generic_mobility(m, method="count").method == METHOD_LAMAN
    assert _count(m).mobility == 0                      # bodies-and-bars count: every bar through one point
    assert COUNT_ONLY not in generic_mobility(m).method


def test_pin_framework_fans_and_breadth_first_order():
    # one body with four pins, each pin shared with a bar to the ground: the body is 2*4 - 3 = 5 bars
    joints = [Joint("R", ("T", f"b{k}")) for k in range(4)] + [Joint("R", tuple(f"b{k}" for k in range(4)) + ("G",))]
    m = Mechanism(joints, motion="planar", ground="G")
    V, pins, back = pin_framework(m)
    assert V == 5
    bars = sum(len(b) for b in back)
    assert bars == 5 + 4                     # T's fan + one bar per b_k (pins k and 4)
    assert sorted(len(p) for p in pins) == [1, 2, 2, 2, 2, 4]      # G holds one pin
    for v, ends in enumerate(back):
        assert all(a < v for a in ends)          # every bar goes back in the order
    g = generic_mobility(m)
    e = modular_generic(m)
    assert (g.mobility, g.rigid_subsystems, g.immobile) == (e.mobility, e.rigid_subsystems, e.immobile)


# --------------------------------------------------------------------------- random mechanisms vs the exact rank
def pin_joints(bodies: list[list[int]]) -> list[Joint] | None:
    """One joint per pin held by two bodies or more; each pin's first body (the hub) chosen so that no two
    bodies are joined twice by the star pairs (None when no choice does)."""
    at: dict[int, list[str]] = {}
    for k, pins in enumerate(bodies):
        for x in pins:
            at.setdefault(x, []).append(f"b{k}")
    joints, used = [], set()
    for x, bs in sorted(at.items()):
        if len(bs) < 2:
            continue
        for h in range(len(bs)):
            pairs = {frozenset((bs[h], o)) for o in bs if o != bs[h]}
            if not pairs & used:
                used |= pairs
                joints.append(Joint("R", (bs[h], *bs[:h], *bs[h + 1:]), name=f"pin{x}"))
                break
        else:
            return None
    return joints


@st.composite
def pin_mechanisms(draw):
    """A random connected planar mechanism of shared pins: bodies are random sets of one to four pins,
    each body after the first holding a pin of an earlier one."""
    V = draw(st.integers(2, 9))
    bodies: list[list[int]] = []
    for k in range(draw(st.integers(2, 14))):
        first = [draw(st.sampled_from(sorted({x for b in bodies for x in b})))] if bodies else []
        more = draw(st.lists(st.integers(0, V - 1), max_size=3))
        bodies.append(list(dict.fromkeys(first + more)) or [0])
    joints = pin_joints(bodies)
    if not joints:
        return None
    ground = draw(st.sampled_from(sorted({b for j in joints for b in j.bodies})))
    return Mechanism(joints, motion="planar", ground=ground)


@settings(max_examples=120)
@given(pin_mechanisms(), st.integers(0, 2 ** 16))
def test_laman_equals_the_exact_rank_on_random_pin_mechanisms(m, seed):
    if m is None:
        return
    if m.loops > 0:
        shared = any(len(j.bodies) > 2 for j in m.joints)
        assert generic_mobility(m).method == (METHOD_LAMAN if shared else METHOD_TAY)
    lam = laman_generic(m)
    e = modular_generic(m, seed=seed)
    assert (lam.mobility, lam.rank, lam.redundant) == (e.mobility, e.rank, e.redundant)
    assert lam.rigid_subsystems == e.rigid_subsystems and lam.immobile == e.immobile


@pytest.mark.parametrize("seed", range(30))
def test_laman_equals_the_exact_rank_on_random_bar_frameworks(seed):
    rng = np.random.default_rng(seed)
    V = int(rng.integers(4, 12))
    edges = random_connected_pairs(rng, V, extra=int(rng.integers(0, V + 3)))
    m = bars_as_bodies(edges)
    if seed % 2:                                  # and a body on three pins, which replaces the bars among them
        for _ in range(100):                      # (two bodies can share only one joint)
            pins = rng.choice(V, size=3, replace=False).tolist()
            kept = [e for e in edges if not (e[0] in pins and e[1] in pins)]
            if all(any(x in e for e in kept) for x in pins):       # each pin keeps a bar besides the body
                break
        m = bars_as_bodies(kept, [pins])
        assert sum(f"bar{len(kept)}" in j.bodies for j in m.joints) == 3     # the body on three pins is there
    lam, e = laman_generic(m), modular_generic(m, seed=seed)
    assert (lam.mobility, lam.rigid_subsystems, lam.immobile) == (e.mobility, e.rigid_subsystems, e.immobile)


def test_contraction_joins_merged_bodies_once_per_shared_pin():
    # b2, b4, b1 form a rigid triangle on pins 0, 1, 2; b3 and b0 spin on pins 0 and 1.  Pin 1's star pairs
    # are b0-b1 and b0-b2, both between b0 and the merged body: still one pin (2 constraints), not a weld
    m = Mechanism([Joint("R", ("b2", "b3", "b4")), Joint("R", ("b0", "b1", "b2")), Joint("R", ("b1", "b4"))],
                  motion="planar")
    g = generic_mobility(m)
    assert g.mobility == 2 and g.rigid_subsystems == [["b2", "b4", "b1"]]
    c = contract_rigid_subsystems(m)
    assert (c.n, c.m, c.sum_f, c.mobility) == (3, 2, 2, 2)


@settings(max_examples=80)
@given(pin_mechanisms())
def test_contraction_reproduces_laman(m):
    if m is None:
        return
    assert contract_rigid_subsystems(m).mobility == generic_mobility(m).mobility


def test_laman_game_brings_a_pebble_past_a_directed_cycle():
    # a Henneberg sequence (triangle 3 5 6, then 1 on 6 and 5, 7 on 5 and 1, 0 on 3 and 1) and two pendant
    # bars 4-0, 7-2, in an order whose pebble search from 0 meets a directed cycle before a free pebble
    # (a search that forgets a visited vertex goes round it for ever)
    edges = [(3, 6), (3, 5), (7, 2), (7, 5), (1, 6), (4, 0), (0, 3), (6, 5), (5, 1), (0, 1), (1, 7)]
    game = LamanGame(8)
    assert all(game.add_edge(a, b) for a, b in edges) and game.accepted == 11 == laman_rank(8, edges)
    assert game.components() == [[0, 1, 3, 5, 6, 7], [0, 4], [2, 7]]   # 6 vertices, 9 = 2 * 6 - 3 bars


def test_rigid_subsystems_come_ground_first_then_in_body_order():
    # three rigid triangles of bodies: the fixed body's z y x, then a d e and b c f, ordered by their first
    # body (a before b), not by name (z last) nor by their second body (c before d); by hand, 9 bodies and
    # 11 pins: F = 3 * 8 - 2 * 11 = 2 (the two triangles turn about the pins z-a and d-b)
    pin = lambda a, b: Joint("R", (a, b))  # noqa: E731
    m = Mechanism([pin("z", "a"), pin("b", "c"), pin("a", "d"), pin("d", "e"), pin("e", "a"), pin("c", "f"),
                   pin("f", "b"), pin("d", "b"), pin("z", "y"), pin("y", "x"), pin("x", "z")],
                  motion="planar", ground="z")
    assert m.bodies == ["z", "a", "b", "c", "d", "e", "f", "y", "x"]
    for g in (laman_generic(m), _count(m), modular_generic(m)):
        assert (g.mobility, g.rank, g.constraints, g.redundant) == (2, 22, 22, 0)
        assert g.rigid_subsystems == [["z", "y", "x"], ["a", "d", "e"], ["b", "c", "f"]]
        assert g.immobile == ["z", "y", "x"]
    moved = m.with_ground("b")                          # the fixed body's triangle first, then by first body
    assert moved.bodies == m.bodies
    for g in (laman_generic(moved), _count(moved), modular_generic(moved)):
        assert g.mobility == 2 and g.immobile == ["b", "c", "f"]
        assert g.rigid_subsystems == [["b", "c", "f"], ["z", "y", "x"], ["a", "d", "e"]]
